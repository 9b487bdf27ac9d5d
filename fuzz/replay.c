/* replay.c - runs fuzz inputs through the fuzz targets' entry functions in a normal program (no
 * libFuzzer): `fuzz_replay TARGET PATH...` with TARGET scene|obj|eval|kernels and each PATH a
 * file or a directory (every regular file in it, sorted by name; README* files are skipped; a
 * missing directory counts as empty). The tests `fuzz-replay-*` (meson test, suite fuzz) replay
 * fuzz/corpus/<target>/ and fuzz/regress/<target>/ so that every crash ever found stays fixed.
 * A failed property aborts (the target's FUZZ_CHECK), with the input's path printed first. */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz_common.h"

typedef int (*target_fn)(const uint8_t *, size_t);

static const struct {
    const char *name;
    target_fn fn;
} targets[] = {
    {"scene", fuzz_scene_one},
    {"obj", fuzz_obj_one},
    {"eval", fuzz_eval_one},
    {"kernels", fuzz_kernels_one},
};

static int run_file(target_fn fn, const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fuzz_replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = malloc(cap);
    for (;;) {
        if (!buf) {
            fclose(f);
            fprintf(stderr, "fuzz_replay: out of memory\n");
            return -1;
        }
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        cap *= 2;
        uint8_t *nb = realloc(buf, cap);
        if (!nb)
            free(buf);
        buf = nb;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        fprintf(stderr, "fuzz_replay: %s: read error\n", path);
        free(buf);
        return -1;
    }
    /* libFuzzer hands the target a buffer of exactly the input's size: do the same, so that
     * ASan sees reads past it. */
    uint8_t *exact = malloc(n ? n : 1);
    if (!exact) {
        free(buf);
        return -1;
    }
    memcpy(exact, buf, n);
    free(buf);
    fprintf(stderr, "fuzz_replay: %s\n", path); /* kept in the log if the target aborts */
    fn(exact, n);
    free(exact);
    return 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int run_path(target_fn fn, const char *path, unsigned long *count)
{
    struct stat sb;
    if (stat(path, &sb) != 0)
        return errno == ENOENT ? 0 : -1;
    if (!S_ISDIR(sb.st_mode)) {
        ++*count;
        return run_file(fn, path);
    }
    DIR *d = opendir(path);
    if (!d)
        return -1;
    char **names = NULL;
    size_t nn = 0, cap = 0;
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.' || strncmp(e->d_name, "README", 6) == 0)
            continue;
        if (nn == cap) {
            cap = cap ? 2 * cap : 64;
            char **nb = realloc(names, cap * sizeof *names);
            if (!nb) {
                rc = -1;
                break;
            }
            names = nb;
        }
        names[nn] = strdup(e->d_name);
        if (!names[nn]) {
            rc = -1;
            break;
        }
        nn++;
    }
    closedir(d);
    if (nn)
        qsort(names, nn, sizeof *names, cmp_str);
    for (size_t i = 0; i < nn; i++) {
        char full[4096];
        snprintf(full, sizeof full, "%s/%s", path, names[i]);
        if (rc == 0 && stat(full, &sb) == 0 && S_ISREG(sb.st_mode)) {
            ++*count;
            if (run_file(fn, full) != 0)
                rc = -1;
        }
        free(names[i]);
    }
    free(names);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: fuzz_replay scene|obj|eval|kernels PATH...\n");
        return 2;
    }
    target_fn fn = NULL;
    for (size_t i = 0; i < sizeof targets / sizeof targets[0]; i++)
        if (strcmp(argv[1], targets[i].name) == 0)
            fn = targets[i].fn;
    if (!fn) {
        fprintf(stderr, "fuzz_replay: unknown target '%s'\n", argv[1]);
        return 2;
    }
    unsigned long count = 0;
    int rc = 0;
    for (int i = 2; i < argc; i++)
        if (run_path(fn, argv[i], &count) != 0) {
            fprintf(stderr, "fuzz_replay: %s: cannot read\n", argv[i]);
            rc = 1;
        }
    printf("fuzz_replay %s: %lu inputs, no failure\n", argv[1], count);
    return rc;
}
