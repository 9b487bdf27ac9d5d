/* testutil.h - helpers shared by the cmocka tests: seeded RNG, matrices, error measures,
 * guarded buffers. */
#ifndef TG_TEST_UTIL_H
#define TG_TEST_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "texgen_tools.h"
#include "oracle.h"

/* The suite's seed: TEXGEN_SEED from the environment if set (decimal or 0x hex), else a fixed
 * default. Printed once to stderr ("seed: N (set TEXGEN_SEED to override)") on first call. */
uint64_t tu_seed(void);

/* A small deterministic RNG (splitmix64/xoshiro-style); tu_rng_init(tu_seed() ^ salt). */
typedef struct tu_rng {
    uint64_t s;
} tu_rng;
void tu_rng_init(tu_rng *r, uint64_t seed);
uint64_t tu_next(tu_rng *r);
double tu_uniform(tu_rng *r, double lo, double hi);
void tu_unit_vector(tu_rng *r, double v[3]);

/* Matrices in texgen memory order (16 floats). */
void tu_identity(float m[16]);
/* A random affine matrix: rotation (random axis/angle) times uniform scale in [smin,smax],
 * translation components in [-t,t]. If aniso, each axis gets its own scale. */
void tu_random_affine(tu_rng *r, float m[16], double smin, double smax, double t, int aniso);
/* c = a * b in the row-vector convention (apply a first), in double, rounded to float. */
void tu_mat_mul(const float a[16], const float b[16], float c[16]);

/* Errors. */
double tu_abs_err(double got, double want); /* |got - want|, inf if exactly one is NaN, 0 if both NaN */
int tu_same_bits(float a, float b);         /* bitwise equality (NaN payloads compared too) */

/* Buffers of n floats placed so that the byte after the last float is the first byte of a
 * PROT_NONE page (tu_guard_alloc_end) or the byte before the first is (tu_guard_alloc_start).
 * Any access outside [p, p+n) faults. Free with tu_guard_free. */
float *tu_guard_alloc_end(size_t n);
float *tu_guard_alloc_start(size_t n);
void tu_guard_free(float *p);

/* A fresh empty directory $TMPDIR/tg_TAG_XXXXXX (or under /tmp) in buf; 0, or -1 on failure. */
int tu_make_tmpdir(char *buf, size_t len, const char *tag);
/* Remove path and, if it is a directory, everything below it (links are not followed). */
void tu_remove_tree(const char *path);

#endif
