/* outfile.c - the one way the texgen tool and the scene layer write files (see outfile.h). */
#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum {
    OUT_SLOTS = 4,             /* files staged at the same time */
    OUT_PATH_MAX = 4096 + 16,  /* longest path handled, with the temporary suffix */
    OUT_LINK_DEPTH = 40        /* symbolic links followed before ELOOP, as the kernel does */
};

static const char tmp_suffix[] = ".tmp.XXXXXX";

/* ---- what the signal handler removes ----------------------------------------------------------
 * Written only with the cleanup signals blocked, so the handler never sees half a path. */
static char slot_path[OUT_SLOTS][OUT_PATH_MAX];
static volatile sig_atomic_t slot_used[OUT_SLOTS];
static char dir_path[OUT_PATH_MAX];       /* the deepest directory sc_out_mkdirs created */
static volatile sig_atomic_t dir_first;   /* length of the shallowest one; 0: none */

static const int cleanup_signals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGPIPE,
                                      SIGTERM, SIGXCPU, SIGXFSZ};
enum { N_CLEANUP_SIGNALS = sizeof cleanup_signals / sizeof cleanup_signals[0] };

/* rmdir path, then its parents, as long as they are at least `first` bytes long and empty.
 * Edits path in place. Async-signal-safe. */
static void rmdir_chain(char *path, size_t first)
{
    size_t n = strlen(path);
    while (first && n >= first) {
        if (rmdir(path) != 0)
            return;
        while (n > 0 && path[n - 1] != '/')
            n--;
        while (n > 0 && path[n - 1] == '/')
            n--;
        path[n] = '\0';
    }
}

static void on_cleanup_signal(int sig)
{
    for (int k = 0; k < OUT_SLOTS; k++)
        if (slot_used[k])
            unlink(slot_path[k]);
    rmdir_chain(dir_path, (size_t)dir_first);
    dir_first = 0;
    /* the default action, delivered when the handler returns (the signal is blocked until
     * then): the process ends as the signal would have ended it */
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_handlers(void)
{
    static int installed;
    if (installed)
        return;
    installed = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_cleanup_signal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < N_CLEANUP_SIGNALS; k++)
        sigaddset(&sa.sa_mask, cleanup_signals[k]);
    for (int k = 0; k < N_CLEANUP_SIGNALS; k++) {
        struct sigaction old;
        /* a signal the process inherited as ignored (nohup, trap '' XFSZ) stays ignored */
        if (sigaction(cleanup_signals[k], NULL, &old) == 0 && !(old.sa_flags & SA_SIGINFO) &&
            old.sa_handler == SIG_DFL)
            sigaction(cleanup_signals[k], &sa, NULL);
    }
}

static void block_signals(sigset_t *old)
{
    sigset_t s;
    sigemptyset(&s);
    for (int k = 0; k < N_CLEANUP_SIGNALS; k++)
        sigaddset(&s, cleanup_signals[k]);
    sigprocmask(SIG_BLOCK, &s, old);
}

static void restore_signals(const sigset_t *old)
{
    sigprocmask(SIG_SETMASK, old, NULL);
}

/* ---- messages ---------------------------------------------------------------------------- */

#if defined(__GNUC__)
static int fail(char *err, size_t errlen, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#endif
/* "path: reason" into err; returns -1. */
static int fail(char *err, size_t errlen, const char *path, const char *fmt, ...)
{
    if (err && errlen) {
        int n = snprintf(err, errlen, "%s: ", path ? path : "(null)");
        if (n >= 0 && (size_t)n < errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
            va_end(ap);
        }
    }
    return -1;
}

/* ---- where a path leads ------------------------------------------------------------------ */

/* The descriptor a name like /dev/stdout or /dev/fd/N stands for, or -1. */
static int fd_alias(const char *p)
{
    if (strcmp(p, "/dev/stdout") == 0)
        return STDOUT_FILENO;
    if (strcmp(p, "/dev/stderr") == 0)
        return STDERR_FILENO;
    const char *digits = NULL;
    if (strncmp(p, "/dev/fd/", 8) == 0)
        digits = p + 8;
    else if (strncmp(p, "/proc/self/fd/", 14) == 0)
        digits = p + 14;
    if (!digits || *digits < '0' || *digits > '9')
        return -1;
    long v = 0;
    for (; *digits >= '0' && *digits <= '9'; digits++) {
        v = 10 * v + (*digits - '0');
        if (v > INT_MAX)
            return -1;
    }
    return *digits == '\0' ? (int)v : -1;
}

/* Follows symbolic links from path to the final target into buf. Sets *alias to a descriptor
 * (fd_alias) or -1; else *exists, and *st for an existing target. Returns 0, or -1 with errno. */
static int resolve(const char *path, char buf[OUT_PATH_MAX], int *alias, int *exists,
                   struct stat *st)
{
    size_t n = strlen(path);
    if (n >= OUT_PATH_MAX - sizeof tmp_suffix) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(buf, path, n + 1);
    *alias = -1;
    *exists = 0;
    for (int depth = 0;; depth++) {
        if ((*alias = fd_alias(buf)) >= 0)
            return 0;
        if (lstat(buf, st) != 0) {
            if (errno != ENOENT)
                return -1;
            return 0; /* a new file (or a missing directory: creating it says so) */
        }
        if (!S_ISLNK(st->st_mode)) {
            *exists = 1;
            return 0;
        }
        if (depth == OUT_LINK_DEPTH) {
            errno = ELOOP;
            return -1;
        }
        char link[OUT_PATH_MAX];
        ssize_t l = readlink(buf, link, sizeof link);
        if (l < 0)
            return -1;
        /* a relative link is relative to the directory holding it */
        size_t keep = 0;
        if (link[0] != '/')
            for (size_t k = strlen(buf); k > 0 && !keep; k--)
                if (buf[k - 1] == '/')
                    keep = k;
        if ((size_t)l >= sizeof link || keep + (size_t)l >= OUT_PATH_MAX - sizeof tmp_suffix) {
            errno = ENAMETOOLONG;
            return -1;
        }
        memcpy(buf + keep, link, (size_t)l);
        buf[keep + (size_t)l] = '\0';
    }
}

/* fsync the directory holding path, so that a rename is durable. Best effort. */
static void sync_parent_dir(const char *path)
{
    char dir[OUT_PATH_MAX];
    const char *slash = strrchr(path, '/');
    size_t n = !slash ? 0 : slash == path ? 1 : (size_t)(slash - path);
    if (n >= sizeof dir)
        return;
    if (n == 0)
        memcpy(dir, ".", 2);
    else {
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    int fd = open(dir, O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

/* ---- outputs ----------------------------------------------------------------------------- */

static void reset(sc_out *o, const char *path)
{
    o->f = NULL;
    o->slot = -1;
    o->target = NULL;
    o->name = path;
}

/* Writes fd directly (no staging). */
static int open_direct(sc_out *o, int fd, char *err, size_t errlen)
{
    if (fd < 0)
        return fail(err, errlen, o->name, "%s", strerror(errno));
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        int e = errno;
        close(fd);
        return fail(err, errlen, o->name, "%s", strerror(e));
    }
    return 0;
}

int sc_out_open(sc_out *o, const char *path, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    reset(o, path);
    if (!path || !*path)
        return fail(err, errlen, path, "no path");

    char target[OUT_PATH_MAX];
    struct stat st;
    int alias, exists;
    if (resolve(path, target, &alias, &exists, &st) != 0)
        return fail(err, errlen, path, "%s", strerror(errno));
    if (alias >= 0)
        return open_direct(o, fcntl(alias, F_DUPFD_CLOEXEC, 3), err, errlen);
    if (exists && S_ISDIR(st.st_mode))
        return fail(err, errlen, path, "%s", strerror(EISDIR));
    if (exists && !S_ISREG(st.st_mode)) /* FIFO, device, socket: never replaced */
        return open_direct(o, open(target, O_WRONLY | O_NOCTTY | O_CLOEXEC), err, errlen);

    int k = 0;
    while (k < OUT_SLOTS && slot_used[k])
        k++;
    if (k == OUT_SLOTS)
        return fail(err, errlen, path, "more than %d files written at once", OUT_SLOTS);
    o->target = strdup(target);
    if (!o->target)
        return fail(err, errlen, path, "out of memory");
    install_handlers();

    /* the temporary name is in the handler's table from the moment the file exists */
    sigset_t old;
    size_t tl = strlen(target);
    block_signals(&old);
    memcpy(slot_path[k], target, tl);
    memcpy(slot_path[k] + tl, tmp_suffix, sizeof tmp_suffix);
    int fd = mkstemp(slot_path[k]);
    int e = errno;
    if (fd >= 0) {
        slot_used[k] = 1;
        o->slot = k;
    }
    restore_signals(&old);
    if (fd < 0) {
        free(o->target);
        o->target = NULL;
        return fail(err, errlen, path, "cannot create a temporary file beside it: %s",
                    strerror(e));
    }

    mode_t mode;
    if (exists) {
        /* the file's owner and group where the process may set them (root, or a group it is
         * in), then its permission bits */
        if ((st.st_uid != geteuid() || st.st_gid != getegid()) &&
            fchown(fd, st.st_uid, st.st_gid) != 0 && fchown(fd, (uid_t)-1, st.st_gid) != 0) {
            /* keeps the process's own: not an error */
        }
        mode = st.st_mode & 0777;
    } else {
        mode_t mask = umask(0);
        umask(mask);
        mode = 0666 & ~mask;
    }
    if (fchmod(fd, mode) != 0) {
        e = errno;
        close(fd);
        sc_out_abort(o);
        return fail(err, errlen, path, "chmod of the temporary file: %s", strerror(e));
    }
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        e = errno;
        close(fd);
        sc_out_abort(o);
        return fail(err, errlen, path, "%s", strerror(e));
    }
    return 0;
}

int sc_out_direct(const sc_out *o)
{
    return o->slot < 0;
}

int sc_out_commit(sc_out *o, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!o->f) {
        sc_out_abort(o);
        return fail(err, errlen, o->name, "not open");
    }
    errno = 0;
    int bad = fflush(o->f) != 0 || ferror(o->f);
    int e = errno;
    if (!bad && o->slot >= 0 && fsync(fileno(o->f)) != 0)
        bad = 1, e = errno;
    if (fclose(o->f) != 0 && !bad)
        bad = 1, e = errno;
    o->f = NULL;
    if (bad) {
        sc_out_abort(o);
        return e ? fail(err, errlen, o->name, "write error: %s", strerror(e))
                 : fail(err, errlen, o->name, "write error");
    }
    if (o->slot < 0)
        return 0;

    sigset_t old;
    block_signals(&old);
    int r = rename(slot_path[o->slot], o->target);
    e = errno;
    if (r == 0)
        slot_used[o->slot] = 0;
    restore_signals(&old);
    if (r != 0) {
        sc_out_abort(o);
        return fail(err, errlen, o->name, "cannot rename the temporary file onto it: %s",
                    strerror(e));
    }
    sync_parent_dir(o->target);
    free(o->target);
    reset(o, o->name);
    return 0;
}

void sc_out_abort(sc_out *o)
{
    if (o->f)
        fclose(o->f);
    o->f = NULL;
    if (o->slot >= 0 && o->slot < OUT_SLOTS) {
        sigset_t old;
        block_signals(&old);
        if (slot_used[o->slot])
            unlink(slot_path[o->slot]);
        slot_used[o->slot] = 0;
        restore_signals(&old);
    }
    free(o->target);
    reset(o, o->name);
}

/* ---- directories ------------------------------------------------------------------------- */

int sc_out_mkdirs(const char *dir)
{
    size_t n = dir ? strlen(dir) : 0;
    while (n > 1 && dir[n - 1] == '/')
        n--;
    if (n == 0) {
        errno = ENOENT;
        return -1;
    }
    if (n >= OUT_PATH_MAX) {
        errno = ENAMETOOLONG;
        return -1;
    }
    char buf[OUT_PATH_MAX];
    memcpy(buf, dir, n);
    buf[n] = '\0';

    install_handlers();
    sigset_t old;
    block_signals(&old); /* a directory is in the handler's record from the moment it exists */
    size_t first = 0;
    int rc = 0, e = 0;
    for (size_t i = 1; i <= n && rc == 0; i++) {
        if (i < n && (buf[i] != '/' || buf[i - 1] == '/'))
            continue;
        char c = buf[i];
        buf[i] = '\0';
        struct stat st;
        if (mkdir(buf, 0755) == 0) {
            if (!first)
                first = i;
        } else if (errno != EEXIST) {
            rc = -1, e = errno;
        } else if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
            rc = -1, e = ENOTDIR;
        }
        buf[i] = c;
        if (rc != 0 && first) { /* undo this call's directories */
            buf[i] = '\0';
            while (i > 0 && buf[i - 1] != '/')
                i--;
            while (i > 0 && buf[i - 1] == '/')
                i--;
            buf[i] = '\0';
            rmdir_chain(buf, first);
        }
    }
    if (rc == 0 && first && !dir_first) {
        memcpy(dir_path, buf, n + 1);
        dir_first = (sig_atomic_t)first;
    }
    restore_signals(&old);
    errno = e;
    return rc;
}

void sc_out_remove_dirs(void)
{
    sigset_t old;
    block_signals(&old);
    rmdir_chain(dir_path, (size_t)dir_first);
    dir_first = 0;
    restore_signals(&old);
}

void sc_out_keep_dirs(void)
{
    dir_first = 0;
}
