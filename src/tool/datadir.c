/* datadir.c - where the tool's data (the bundled scenes) is: the search order of
 * tool_data_dir (tool.h), the same in `texgen run --help` and texgen(1).
 *
 * No path of the source tree is compiled in: an uninstalled build finds its source tree through
 * the file texgen-uninstalled that meson writes beside the executable in the build directory
 * (never installed); an installed texgen finds its data directory relative to its own
 * executable (/proc/self/exe), so a DESTDIR staging or a moved prefix works, and falls back to
 * the configured one. */
/* realpath is XSI: glibc declares it with _XOPEN_SOURCE (POSIX 2008 alone hides it). */
#ifndef _XOPEN_SOURCE
#define _XOPEN_SOURCE 700
#endif
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tool.h"

/* From src/meson.build: the data directory relative to the executable's directory ("" when the
 * bindir or datadir option is absolute and no relative path is known), and as configured. */
#ifndef TG_DATADIR_REL
#define TG_DATADIR_REL "../share/texgen"
#endif
#ifndef TG_DATADIR_ABS
#define TG_DATADIR_ABS "/usr/local/share/texgen"
#endif

const char tool_default_scene_name[] = "scenes/teapot.scene";
const char tool_datadir_configured[] = TG_DATADIR_ABS;
const char tool_datadir_relative[] = TG_DATADIR_REL;

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* dir + "/" + rel into buf; 0, or -1 if it does not fit. */
static int join(char *buf, size_t n, const char *dir, const char *rel)
{
    int w = snprintf(buf, n, "%s/%s", dir, rel);
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

/* The directory of the running executable into buf; 0 or -1. */
static int exe_dir(char *buf, size_t n)
{
    ssize_t len = readlink("/proc/self/exe", buf, n - 1);
    if (len <= 0 || (size_t)len >= n - 1)
        return -1;
    buf[len] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
        return -1;
    if (slash == buf)
        slash[1] = '\0';
    else
        *slash = '\0';
    return 0;
}

/* The source tree named by BUILD/src/texgen-uninstalled (its first line that is neither empty
 * nor a # comment), into buf; 0 or -1 if there is no such file. */
static int uninstalled_root(const char *dir, char *buf, size_t n)
{
    char marker[TOOL_PATH_MAX];
    if (join(marker, sizeof marker, dir, "texgen-uninstalled") != 0 || !is_file(marker))
        return -1;
    FILE *f = fopen(marker, "r");
    if (!f)
        return -1;
    char line[TOOL_PATH_MAX];
    int rc = -1;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] == '\0' || line[0] == '#')
            continue;
        if (strlen(line) < n) {
            memcpy(buf, line, strlen(line) + 1);
            rc = 0;
        }
        break;
    }
    fclose(f);
    return rc;
}

int tool_data_dir(tool_datadir *d)
{
    memset(d, 0, sizeof *d);
    char exe[TOOL_PATH_MAX], cand[TOOL_PATH_MAX], scene[TOOL_PATH_MAX];
    size_t used = 0;
#define LOOKED(...)                                                                                \
    do {                                                                                           \
        if (used < sizeof d->looked) {                                                             \
            int w_ = snprintf(d->looked + used, sizeof d->looked - used, __VA_ARGS__);             \
            used += w_ > 0 ? (size_t)w_ : 0;                                                       \
        }                                                                                          \
    } while (0)

    /* 1. TEXGEN_DATA_DIR, when set and not empty: that directory and no other */
    const char *env = getenv("TEXGEN_DATA_DIR");
    if (env && *env) {
        d->source = "TEXGEN_DATA_DIR";
        LOOKED("%s (TEXGEN_DATA_DIR)", env);
        if (strlen(env) >= sizeof d->dir)
            return -1;
        memcpy(d->dir, env, strlen(env) + 1);
        if (join(scene, sizeof scene, d->dir, tool_default_scene_name) == 0 && is_file(scene))
            return 0;
        return -1;
    }

    int have_exe = exe_dir(exe, sizeof exe) == 0;
    /* 2. an uninstalled build: the source tree its texgen-uninstalled names */
    if (have_exe && uninstalled_root(exe, cand, sizeof cand) == 0) {
        LOOKED("%s (the source tree of this build)", cand);
        if (join(scene, sizeof scene, cand, tool_default_scene_name) == 0 && is_file(scene)) {
            memcpy(d->dir, cand, strlen(cand) + 1);
            d->source = "the source tree of this uninstalled build";
            return 0;
        }
    }
    /* 3. installed: the data directory relative to the executable */
    if (have_exe && tool_datadir_relative[0] &&
        join(cand, sizeof cand, exe, tool_datadir_relative) == 0) {
        /* BINDIR/../share/texgen as the directory it is, when it exists */
        char *real = realpath(cand, NULL);
        if (real && strlen(real) < sizeof cand)
            memcpy(cand, real, strlen(real) + 1);
        free(real);
        LOOKED("%s%s (beside the executable)", used ? ", " : "", cand);
        if (join(scene, sizeof scene, cand, tool_default_scene_name) == 0 && is_file(scene)) {
            memcpy(d->dir, cand, strlen(cand) + 1);
            d->source = "installed, found relative to the executable";
            return 0;
        }
    }
    /* 4. installed: the data directory as configured */
    LOOKED("%s%s (as configured)", used ? ", " : "", tool_datadir_configured);
    if (join(scene, sizeof scene, tool_datadir_configured, tool_default_scene_name) == 0 &&
        is_file(scene)) {
        memcpy(d->dir, tool_datadir_configured, sizeof tool_datadir_configured);
        d->source = "installed, the configured data directory";
        return 0;
    }
#undef LOOKED
    d->dir[0] = '\0';
    d->source = NULL;
    return -1;
}

int tool_default_scene(const char *cmd, char *path, size_t n)
{
    tool_datadir d;
    if (tool_data_dir(&d) != 0 && !(d.source && d.dir[0])) {
        if (d.source) {
            fprintf(stderr, "texgen %s: TEXGEN_DATA_DIR is too long\n", cmd);
            return TOOL_EXIT_USAGE;
        }
        fprintf(stderr,
                "texgen %s: no default scene: %s is in none of the data directories searched "
                "(%s); give a SCENE file or set TEXGEN_DATA_DIR\n",
                cmd, tool_default_scene_name, d.looked);
        return TOOL_EXIT_FAIL;
    }
    /* found; or TEXGEN_DATA_DIR without it: the loader then says what is wrong with the path */
    if (join(path, n, d.dir, tool_default_scene_name) != 0) {
        fprintf(stderr, "texgen %s: the data directory's path is too long\n", cmd);
        return d.source && strcmp(d.source, "TEXGEN_DATA_DIR") == 0 ? TOOL_EXIT_USAGE
                                                                     : TOOL_EXIT_FAIL;
    }
    return 0;
}
