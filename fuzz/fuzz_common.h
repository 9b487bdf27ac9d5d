/* fuzz_common.h - shared by the fuzz targets (fuzz/fuzz_*.c) and fuzz/replay.c.
 *
 * Every target is written as `int fuzz_<target>_one(const uint8_t *data, size_t size)`, which
 * returns 0 and calls abort() (through FUZZ_CHECK) when a property fails. Built as a libFuzzer
 * target (no TG_FUZZ_REPLAY), the file also defines LLVMFuzzerTestOneInput; built into
 * fuzz/replay.c (-DTG_FUZZ_REPLAY=1), the four entry functions sit side by side in one normal
 * program. */
#ifndef TG_FUZZ_COMMON_H
#define TG_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int fuzz_scene_one(const uint8_t *data, size_t size);
int fuzz_obj_one(const uint8_t *data, size_t size);
int fuzz_eval_one(const uint8_t *data, size_t size);
int fuzz_kernels_one(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifdef TG_FUZZ_REPLAY
#define FUZZ_ENTRY(fn)
#else
#define FUZZ_ENTRY(fn)                                                                           \
    int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)                                 \
    {                                                                                            \
        return fn(data, size);                                                                   \
    }
#endif

/* A failed property: message on stderr, then abort() (libFuzzer saves the input as a crash). */
#define FUZZ_CHECK(cond, ...)                                                                    \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            fprintf(stderr, "fuzz check failed at %s:%d: %s\n  ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                                        \
            fputc('\n', stderr);                                                                 \
            abort();                                                                             \
        }                                                                                        \
    } while (0)

/* Writes data to an anonymous in-memory file (memfd; a temporary file where memfd_create is
 * missing) and returns a path that opens it ("/proc/self/fd/N"), or NULL. The file is reused by
 * the next call of the same slot (0 or 1); the contents are replaced each time. */
const char *fuzz_file_path(int slot, const uint8_t *data, size_t size);

#endif
