/* data.c - random numbers, aligned pre-faulted allocation and the shared vertex pool.
 *
 * Every sweep case and every floor copy reads and writes prefixes of the same pool, so a
 * kernel and its floor copy touch exactly the same addresses. The streams are staggered by
 * 9 cache lines each so that no two of them alias in the 4 KiB store-forwarding check. */
#define _DEFAULT_SOURCE 1 /* MAP_ANONYMOUS, madvise */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "bench.h"

void bench_rng_init(bench_rng *r, uint64_t seed)
{
    r->s = seed ? seed : 0x9E3779B97F4A7C15u;
}

uint64_t bench_rng_next(bench_rng *r)
{
    /* splitmix64 */
    uint64_t z = (r->s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

double bench_rng_unit(bench_rng *r)
{
    return (double)(bench_rng_next(r) >> 11) * 0x1p-53;
}

void bench_rng_dir(bench_rng *r, double v[3])
{
    double z = 2.0 * bench_rng_unit(r) - 1.0;
    double a = 6.283185307179586 * bench_rng_unit(r);
    double s = sqrt(1.0 - z * z);
    v[0] = s * cos(a), v[1] = s * sin(a), v[2] = z;
}

void *bench_alloc(size_t bytes)
{
    size_t len = (bytes + 4095u) & ~(size_t)4095u;
    if (len == 0)
        len = 4096;
    void *p = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        return NULL;
#ifdef MADV_HUGEPAGE
    if (len >= (2u << 20))
        madvise(p, len, MADV_HUGEPAGE);
#endif
    memset(p, 0, len); /* pre-fault: no page faults inside a timed pass */
    return p;
}

void bench_free(void *p, size_t bytes)
{
    if (p)
        munmap(p, (bytes + 4095u) & ~(size_t)4095u);
}

static bench_pool pool;
static size_t reserve;
static unsigned char *arena;
static size_t arena_bytes;

void bench_pool_reserve(size_t n)
{
    if (n > reserve)
        reserve = n;
}

static void fill(bench_pool *p)
{
    bench_rng r, r2;
    bench_rng_init(&r, 0x7E47E11u);
    bench_rng_init(&r2, 0x7E47E12u); /* the third texcoord component: its own sequence, so that
                                        the other streams keep their values */
    for (size_t i = 0; i < p->cap; i++) {
        double d[3];
        bench_rng_dir(&r, d);
        p->s[BP_X][i] = (float)(2.0 * bench_rng_unit(&r) - 1.0);
        p->s[BP_Y][i] = (float)(2.0 * bench_rng_unit(&r) - 1.0);
        p->s[BP_Z][i] = (float)(2.0 * bench_rng_unit(&r) - 1.0);
        p->s[BP_NX][i] = (float)d[0];
        p->s[BP_NY][i] = (float)d[1];
        p->s[BP_NZ][i] = (float)d[2];
        p->s[BP_T0][i] = (float)bench_rng_unit(&r);
        p->s[BP_T1][i] = (float)bench_rng_unit(&r);
        p->s[BP_T2][i] = (float)bench_rng_unit(&r2);
        for (int k = 0; k < 3; k++)
            p->nrm12[3 * i + (size_t)k] = (float)d[k];
    }
    bench_pool_reset_vb(p->cap);
}

void bench_pool_reset_vb(size_t n)
{
    bench_pool *p = &pool;
    if (n > p->cap)
        n = p->cap;
    for (size_t i = 0; i < n; i++) {
        float *v = p->vb + 8 * i;
        v[0] = p->s[BP_X][i], v[1] = p->s[BP_Y][i], v[2] = p->s[BP_Z][i];
        v[3] = p->s[BP_NX][i], v[4] = p->s[BP_NY][i], v[5] = p->s[BP_NZ][i];
        v[6] = 0.0f, v[7] = 0.0f;
        memcpy(p->vb2 + 8 * i, v, 8 * sizeof(float));
    }
}

const bench_pool *bench_pool_get(size_t n)
{
    if (n <= pool.cap)
        return &pool;
    if (arena) {
        bench_free(arena, arena_bytes);
        arena = NULL;
    }
    size_t cap = n > reserve ? n : reserve;
    cap = (cap + 63u) & ~(size_t)63u;
    const size_t stagger = 9 * 64;
    size_t stream_bytes = cap * sizeof(float) + BP_STREAMS * stagger + 64;
    stream_bytes = (stream_bytes + 4095u) & ~(size_t)4095u;
    size_t vb_bytes = cap * 32u + 4096u;
    size_t n12 = (cap * 12u + 4096u + 4095u) & ~(size_t)4095u;
    arena_bytes = BP_STREAMS * stream_bytes + 2 * vb_bytes + n12;
    arena = bench_alloc(arena_bytes);
    if (!arena)
        abort();
    for (int k = 0; k < BP_STREAMS; k++)
        pool.s[k] = (float *)(void *)(arena + (size_t)k * stream_bytes + (size_t)k * stagger);
    unsigned char *q = arena + BP_STREAMS * stream_bytes;
    pool.vb = (float *)(void *)q;
    pool.vb2 = (float *)(void *)(q + vb_bytes + 37 * 64);
    pool.nrm12 = (float *)(void *)(q + 2 * vb_bytes + 11 * 64);
    pool.cap = cap;
    fill(&pool);
    return &pool;
}
