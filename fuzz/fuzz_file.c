/* fuzz_file.c - fuzz_file_path (fuzz_common.h): fuzz inputs as files for path-based loaders. */
#define _GNU_SOURCE 1

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_common.h"

/* The inputs live in a private directory of their own: a path-based loader resolves relative
 * names (a scene's @include) against the input's directory, and under /proc/self/fd those
 * would be the process's open files (@include "2" read the fuzzer's growing log). */
static char dir[64];
static char paths[2][96];

static void remove_files(void)
{
    for (int k = 0; k < 2; k++)
        if (paths[k][0])
            unlink(paths[k]);
    if (dir[0])
        rmdir(dir);
}

const char *fuzz_file_path(int slot, const uint8_t *data, size_t size)
{
    static int fds[2] = {-1, -1};
    if (slot < 0 || slot > 1)
        return NULL;
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/texgen-fuzz-XXXXXX");
        if (!mkdtemp(dir)) {
            dir[0] = 0;
            return NULL;
        }
        atexit(remove_files);
    }
    if (fds[slot] < 0) {
        snprintf(paths[slot], sizeof paths[slot], "%s/input%d", dir, slot);
        int fd = open(paths[slot], O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
        if (fd < 0)
            return NULL;
        fds[slot] = fd;
    }
    int fd = fds[slot];
    if (ftruncate(fd, 0) != 0)
        return NULL;
    size_t off = 0;
    while (off < size) {
        ssize_t w = pwrite(fd, data + off, size - off, (off_t)off);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return NULL;
        }
        off += (size_t)w;
    }
    return paths[slot];
}

