/* fuzz_file.c - fuzz_file_path (fuzz_common.h): fuzz inputs as files for path-based loaders. */
#define _GNU_SOURCE 1

#include <errno.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz_common.h"

const char *fuzz_file_path(int slot, const uint8_t *data, size_t size)
{
    static int fds[2] = {-1, -1};
    static char paths[2][64];
    if (slot < 0 || slot > 1)
        return NULL;
    if (fds[slot] < 0) {
        int fd = memfd_create("texgen-fuzz", MFD_CLOEXEC);
        if (fd < 0) {
            char tmpl[] = "/tmp/texgen-fuzz-XXXXXX";
            fd = mkstemp(tmpl);
            if (fd < 0)
                return NULL;
            unlink(tmpl);
        }
        fds[slot] = fd;
        snprintf(paths[slot], sizeof paths[slot], "/proc/self/fd/%d", fd);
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

