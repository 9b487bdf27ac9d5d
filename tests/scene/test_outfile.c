/* test_outfile.c - the one writer of the tool's files (src/scene/outfile.c): what each kind of
 * path becomes (regular files staged and renamed keeping their mode, new files 0666 & ~umask,
 * symbolic links followed, FIFOs, devices and /dev/fd names written directly, directories
 * refused), failures that leave the target alone and no temporary file, the signal handler
 * (a signal removes the temporary file and the created directories, and still ends the
 * process), sc_out_mkdirs and sc_out_remove_dirs, and the PNG writer going through it. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "scene/image.h"
#include "scene/outfile.h"
#include "testutil.h"

static char tmpdir[256];

/* A fresh empty directory for each test. */
static int setup(void **state)
{
    (void)state;
    return tu_make_tmpdir(tmpdir, sizeof tmpdir, "outfile");
}

static int teardown(void **state)
{
    (void)state;
    tu_remove_tree(tmpdir);
    return 0;
}

static const char *at(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

/* The names in tmpdir/sub ("" for tmpdir), sorted, joined by '|'. */
static const char *listing(const char *sub)
{
    static char out[32 * 257];
    char names[32][256];
    int n = 0;
    DIR *d = opendir(*sub ? at(sub) : tmpdir);
    out[0] = '\0';
    if (!d)
        return "(no directory)";
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < 32)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    closedir(d);
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char t[256];
            memcpy(t, names[j], sizeof t);
            memcpy(names[j], names[j - 1], sizeof t);
            memcpy(names[j - 1], t, sizeof t);
        }
    for (int i = 0; i < n; i++) {
        if (i)
            strcat(out, "|");
        strcat(out, names[i]);
    }
    return out;
}

static void put(const char *path, const char *text, mode_t mode)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(chmod(path, mode), 0);
}

static const char *get(const char *path)
{
    static char buf[256];
    FILE *f = fopen(path, "r");
    if (!f)
        return "(unreadable)";
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Opens path, writes text, commits; returns the commit's result (the open must succeed). */
static int write_text(const char *path, const char *text, int *direct)
{
    sc_out o;
    char err[512];
    if (sc_out_open(&o, path, err, sizeof err) != 0) {
        print_error("sc_out_open(%s): %s\n", path, err);
        fail();
    }
    if (direct)
        *direct = sc_out_direct(&o);
    fputs(text, o.f);
    return sc_out_commit(&o, err, sizeof err);
}

static mode_t mode_of(const char *path)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return st.st_mode & 07777;
}

/* Regular files: a new one gets 0666 & ~umask, an existing one keeps its mode, and the data
 * arrives by rename (another name for the old file keeps the old content). */
static void test_regular_files(void **state)
{
    (void)state;
    int direct = -1;
    mode_t old_mask = umask(027);
    assert_int_equal(write_text(at("new"), "one", &direct), 0);
    umask(old_mask);
    assert_int_equal(direct, 0);
    assert_string_equal(get(at("new")), "one");
    assert_int_equal(mode_of(at("new")), 0640);

    put(at("private"), "old", 0600);
    assert_int_equal(link(at("private"), at("hardlink")), 0);
    assert_int_equal(write_text(at("private"), "two", NULL), 0);
    assert_string_equal(get(at("private")), "two");
    assert_int_equal(mode_of(at("private")), 0600);
    assert_string_equal(get(at("hardlink")), "old"); /* replaced by rename, not rewritten */
    put(at("exec"), "old", 0751);
    assert_int_equal(write_text(at("exec"), "three", NULL), 0);
    assert_int_equal(mode_of(at("exec")), 0751);
    assert_string_equal(listing(""), "exec|hardlink|new|private");
}

/* Symbolic links: followed (relative ones from their own directory, chains too) and kept; the
 * final target is replaced, or created when it does not exist yet; a loop is an error. */
static void test_symlinks(void **state)
{
    (void)state;
    assert_int_equal(mkdir(at("d"), 0755), 0);
    put(at("d/target"), "old", 0640);
    assert_int_equal(symlink("target", at("d/link1")), 0);
    assert_int_equal(symlink("d/link1", at("link2")), 0);
    assert_int_equal(write_text(at("link2"), "via two links", NULL), 0);
    struct stat st;
    assert_int_equal(lstat(at("link2"), &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(lstat(at("d/link1"), &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_string_equal(get(at("d/target")), "via two links");
    assert_int_equal(mode_of(at("d/target")), 0640);
    assert_string_equal(listing("d"), "link1|target");

    assert_int_equal(symlink(at("d/created"), at("dangling")), 0); /* absolute */
    assert_int_equal(write_text(at("dangling"), "new", NULL), 0);
    assert_int_equal(lstat(at("dangling"), &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_string_equal(get(at("d/created")), "new");

    assert_int_equal(symlink("loop_b", at("loop_a")), 0);
    assert_int_equal(symlink("loop_a", at("loop_b")), 0);
    sc_out o;
    char err[512];
    assert_int_equal(sc_out_open(&o, at("loop_a"), err, sizeof err), -1);
    assert_non_null(strstr(err, strerror(ELOOP)));
    assert_string_equal(listing(""), "d|dangling|link2|loop_a|loop_b");
}

/* FIFOs, devices and /dev/fd names are written directly; a directory is refused. */
static void test_direct_targets(void **state)
{
    (void)state;
    assert_int_equal(mkfifo(at("fifo"), 0644), 0);
    int rd = open(at("fifo"), O_RDONLY | O_NONBLOCK); /* a reader, so opening to write returns */
    assert_true(rd >= 0);
    int direct = -1;
    assert_int_equal(write_text(at("fifo"), "through the fifo", &direct), 0);
    assert_int_equal(direct, 1);
    char buf[64] = {0};
    assert_int_equal(read(rd, buf, sizeof buf - 1), 16);
    assert_string_equal(buf, "through the fifo");
    close(rd);
    struct stat st;
    assert_int_equal(lstat(at("fifo"), &st), 0);
    assert_true(S_ISFIFO(st.st_mode));

    assert_int_equal(write_text("/dev/null", "discarded", &direct), 0);
    assert_int_equal(direct, 1);
    assert_int_equal(stat("/dev/null", &st), 0);
    assert_true(S_ISCHR(st.st_mode));

    int p[2];
    assert_int_equal(pipe(p), 0);
    char name[64];
    snprintf(name, sizeof name, "/dev/fd/%d", p[1]);
    assert_int_equal(write_text(name, "by descriptor", &direct), 0);
    assert_int_equal(direct, 1);
    memset(buf, 0, sizeof buf);
    assert_int_equal(read(p[0], buf, sizeof buf - 1), 13);
    assert_string_equal(buf, "by descriptor");
    close(p[0]);
    close(p[1]);
    sc_out o;
    char err[512];
    snprintf(name, sizeof name, "/proc/self/fd/%d", 1000); /* not open */
    assert_int_equal(sc_out_open(&o, name, err, sizeof err), -1);

    assert_int_equal(mkdir(at("dir"), 0755), 0);
    assert_int_equal(sc_out_open(&o, at("dir"), err, sizeof err), -1);
    assert_non_null(strstr(err, strerror(EISDIR)));
    assert_string_equal(listing(""), "dir|fifo");
    assert_string_equal(listing("dir"), "");
}

/* Abort and failed writes: the target keeps its content and no temporary file is left. */
static void test_failures(void **state)
{
    (void)state;
    put(at("kept"), "old", 0644);
    sc_out o;
    char err[512];
    assert_int_equal(sc_out_open(&o, at("kept"), err, sizeof err), 0);
    fputs("half", o.f);
    fflush(o.f);
    assert_true(strncmp(listing(""), "kept|kept.tmp.", 14) == 0); /* staged beside it */
    sc_out_abort(&o);
    sc_out_abort(&o); /* twice is fine */
    assert_string_equal(get(at("kept")), "old");
    assert_string_equal(listing(""), "kept");

    assert_int_equal(sc_out_open(&o, at("no/such/dir/x"), err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot create a temporary file beside it"));
    assert_string_equal(listing(""), "kept");

    /* a write that fails (file size limit, SIGXFSZ ignored: EFBIG), in a child process */
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {4096, 4096};
        setrlimit(RLIMIT_FSIZE, &rl);
        if (sc_out_open(&o, at("kept"), err, sizeof err) != 0)
            _exit(10);
        for (int i = 0; i < 10000; i++)
            fputs("0123456789", o.f);
        int rc = sc_out_commit(&o, err, sizeof err);
        _exit(rc == -1 && strstr(err, "write error: ") && strstr(err, strerror(EFBIG)) ? 0 : 11);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_string_equal(get(at("kept")), "old");
    assert_string_equal(listing(""), "kept");
}

/* A signal while a file is staged: the temporary file and the directories sc_out_mkdirs made go,
 * and the process still ends by the signal; a signal the process ignores stays ignored. */
static void test_signals(void **state)
{
    (void)state;
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGXFSZ, SIGPIPE};
    put(at("kept"), "old", 0644);
    assert_int_equal(mkdir(at("existing"), 0755), 0);
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++) {
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            sc_out o;
            char err[512];
            if (sc_out_mkdirs(at("existing/made/deeper")) != 0 ||
                sc_out_open(&o, at("kept"), err, sizeof err) != 0)
                _exit(10);
            fputs("new", o.f);
            fflush(o.f);
            raise(sigs[k]);
            _exit(11); /* not reached */
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        if (!WIFSIGNALED(status) || WTERMSIG(status) != sigs[k]) {
            print_error("signal %d: status 0x%x\n", sigs[k], (unsigned)status);
            fail();
        }
        assert_string_equal(get(at("kept")), "old");
        assert_string_equal(listing(""), "existing|kept");
        assert_string_equal(listing("existing"), "");
    }
    /* ignored in a process: the write goes on and the signal does nothing (a signal ignored
     * from the start, as `trap '' XFSZ` leaves it, is kept ignored: tests/test_cli.sh) */
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGTERM, SIG_IGN);
        _exit(write_text(at("kept"), "new", NULL) == 0 && raise(SIGTERM) == 0 ? 0 : 12);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_string_equal(get(at("kept")), "new");
}

/* sc_out_mkdirs creates the missing levels; sc_out_remove_dirs removes only those, deepest
 * first, and only while they are empty; sc_out_keep_dirs forgets them. */
static void test_mkdirs(void **state)
{
    (void)state;
    assert_int_equal(mkdir(at("a"), 0755), 0);
    assert_int_equal(sc_out_mkdirs(at("a/b/c/")), 0);
    assert_string_equal(listing("a/b"), "c");
    sc_out_remove_dirs();
    assert_string_equal(listing("a"), "");

    assert_int_equal(sc_out_mkdirs(at("a/b/c")), 0);
    put(at("a/b/file"), "x", 0644);
    sc_out_remove_dirs(); /* c goes, b holds a file */
    assert_string_equal(listing("a/b"), "file");
    sc_out_remove_dirs(); /* nothing remembered any more */
    assert_string_equal(listing("a/b"), "file");

    assert_int_equal(sc_out_mkdirs(at("a/x/y")), 0);
    sc_out_keep_dirs();
    sc_out_remove_dirs();
    assert_string_equal(listing("a/x"), "y");
    assert_int_equal(sc_out_mkdirs(at("a/x/y")), 0); /* existing: fine, nothing remembered */
    sc_out_remove_dirs();
    assert_string_equal(listing("a/x"), "y");

    errno = 0;
    assert_int_equal(sc_out_mkdirs(at("a/b/file")), -1);
    assert_int_equal(errno, ENOTDIR);
    assert_int_equal(sc_out_mkdirs(at("a/b/file/under")), -1);
    assert_int_equal(errno, ENOTDIR);
    assert_string_equal(listing("a"), "b|x");
}

/* The PNG writer goes through sc_out: a symbolic link keeps pointing at the picture, a 0600
 * picture stays 0600. */
static void test_png_through_outfile(void **state)
{
    (void)state;
    sc_image im, back;
    char err[512];
    assert_int_equal(sc_image_alloc(&im, 3, 2), 0);
    sc_image_fill(&im, 10, 20, 30);
    put(at("real.png"), "old", 0600);
    assert_int_equal(symlink("real.png", at("pic.png")), 0);
    assert_int_equal(sc_image_write_png(&im, at("pic.png"), err, sizeof err), 0);
    struct stat st;
    assert_int_equal(lstat(at("pic.png"), &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(mode_of(at("real.png")), 0600);
    assert_int_equal(sc_image_read_png(&back, at("real.png"), err, sizeof err), 0);
    assert_int_equal(back.w, 3);
    assert_memory_equal(back.rgb, im.rgb, 18);
    assert_string_equal(listing(""), "pic.png|real.png");
    sc_image_free(&back);
    sc_image_free(&im);
}

int main(void)
{
    /* a test run in the background of a shell inherits SIGINT ignored (and the handler keeps an
     * ignored signal ignored): start from the default actions */
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGXFSZ, SIGPIPE};
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
        signal(sigs[k], SIG_DFL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_regular_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_symlinks, setup, teardown),
        cmocka_unit_test_setup_teardown(test_direct_targets, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failures, setup, teardown),
        cmocka_unit_test_setup_teardown(test_signals, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mkdirs, setup, teardown),
        cmocka_unit_test_setup_teardown(test_png_through_outfile, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
