/* outfile.h - how the texgen tool and the scene layer write files: every file they write (eval
 * --output, the PNG pictures, reports) is opened and finished here, so that all of them follow
 * the same rules.
 *
 * Where the path leads (symbolic links are followed to their final target, which need not
 * exist yet):
 *  - a regular file, or nothing: the data is staged in "TARGET.tmp.XXXXXX" beside the final
 *    target and renamed onto it by sc_out_commit, so the target changes all at once or not at
 *    all; a symbolic link stays a link and the file it points to gets the data. An existing file
 *    keeps its permission bits (and, where the process may set them, its owner and group); a new
 *    one gets 0666 & ~umask, as open(2) would give it;
 *  - a FIFO, a character or block device, or /dev/stdout, /dev/stderr, /dev/fd/N,
 *    /proc/self/fd/N: written directly (no staging; the node is never replaced; the /dev/fd
 *    names write to the process's own descriptor, at its current offset);
 *  - a directory: refused (EISDIR).
 *
 * Interruption: while a file is staged its temporary name is kept in static storage, and a
 * handler for SIGHUP, SIGINT, SIGQUIT, SIGPIPE, SIGTERM, SIGXCPU and SIGXFSZ (installed at the
 * first staged file or created directory, for the signals whose action is the default) removes
 * it, removes the directories sc_out_mkdirs created (if still empty), restores the default
 * action and raises the signal again, so the process ends as the signal would have ended it.
 * Signals the process inherited as ignored stay ignored.
 *
 * The tool and the scene layer are single-threaded; so is this. */
#ifndef SC_OUTFILE_H
#define SC_OUTFILE_H

#include <stddef.h>
#include <stdio.h>

/* An output being written. */
typedef struct sc_out {
    FILE *f;            /* write the content here */
    int slot;           /* >= 0: staged (the temporary file's slot); -1: written directly */
    char *target;       /* staged: the regular file the temporary file becomes */
    const char *name;   /* the path as given, for messages */
} sc_out;

/* Opens `path` for writing (see above). Returns 0, or -1 with "path: reason" in err (errlen
 * bytes, always NUL-terminated when errlen > 0; err may be NULL), nothing created. */
int sc_out_open(sc_out *o, const char *path, char *err, size_t errlen);
/* 1 if o writes its target directly (FIFO, device, a descriptor), 0 if it is staged. */
int sc_out_direct(const sc_out *o);
/* Finishes o: flushes and closes it; a staged file is fsync'ed and renamed onto its target, and
 * the directory fsync'ed (best effort). Returns 0, or -1 with "path: reason" in err; on -1 a
 * staged target is unchanged and the temporary file removed. o is closed either way. */
int sc_out_commit(sc_out *o, char *err, size_t errlen);
/* Gives o up: closes it and removes the temporary file (a direct target keeps what was written
 * to it). Does nothing for an sc_out already committed or aborted. */
void sc_out_abort(sc_out *o);

/* mkdir -p dir (mode 0755 & ~umask). The directories it creates are remembered until
 * sc_out_keep_dirs or sc_out_remove_dirs (and removed by the signal handler above). Returns 0,
 * or -1 with errno set (ENOTDIR when dir or a parent exists but is not a directory). */
int sc_out_mkdirs(const char *dir);
/* Removes the directories sc_out_mkdirs created, deepest first, each only if it is empty (a
 * failed run leaves no empty folder of its own behind, but keeps the files it wrote). */
void sc_out_remove_dirs(void);
/* Forgets them: they stay (the run succeeded). */
void sc_out_keep_dirs(void);

#endif
