/* uncached.c - the article's vertex-buffer read-back, simulated on write-back memory.
 *
 * A vertex buffer in AGP or local video memory is uncached (or write-combined): every load the
 * CPU makes from it is a bus round trip. User space cannot map such memory here, so the loop
 * below evicts each line with CLFLUSHOPT and waits for it with MFENCE before it loads from the
 * line, which makes that load a DRAM round trip that no prefetch can hide (the fence also keeps
 * younger loads from running ahead). Compiled with -mclflushopt; CLFLUSH (older CPUs) is used
 * where CPUID lacks CLFLUSHOPT.
 *
 * The loops are the SDK mapping without the z-check, scalar, so the study measures memory and
 * not branches. Kept out of auto-vectorization (-fno-tree-vectorize) so the flush really comes
 * before each line's first load. */
#include <cpuid.h>
#include <emmintrin.h>
#include <immintrin.h>
#include <stdint.h>
#include <string.h>

#include "bench.h"

int bench_have_clflushopt(void)
{
    static int have = -1;
    if (have < 0) {
        unsigned a, b, c, d;
        have = __get_cpuid_count(7, 0, &a, &b, &c, &d) ? (int)((b >> 23) & 1u) : 0;
    }
    return have;
}

static inline void evict(const void *p, int opt)
{
    if (opt)
        _mm_clflushopt((void *)(uintptr_t)p);
    else
        _mm_clflush(p);
    _mm_mfence();
    __asm__ volatile("" ::: "memory");
}

void bench_readback_loop(float *vb, size_t n, const float *m, int flush)
{
    const float m11 = m[0], m21 = m[4], m31 = m[8];
    const float m12 = m[1], m22 = m[5], m32 = m[9];
    const int opt = bench_have_clflushopt();
    for (size_t i = 0; i < n; i++) {
        float *v = vb + 8 * i;
        if (flush == 1 && (i & 1u) == 0)
            evict(v, opt);
        else if (flush == 2)
            evict(v, opt);
        else if (flush == 3 && (i & 1u) == 0) {
            _mm_mfence();
            __asm__ volatile("" ::: "memory");
        }
        float nx = v[3], ny = v[4], nz = v[5];
        v[6] = 0.5f * (1.0f + (nx * m11 + ny * m21 + nz * m31));
        v[7] = 0.5f * (1.0f - (nx * m12 + ny * m22 + nz * m32));
    }
}

void bench_sysmem_loop(const float *nrm12, float *vb, size_t n, const float *m, int stream)
{
    const float m11 = m[0], m21 = m[4], m31 = m[8];
    const float m12 = m[1], m22 = m[5], m32 = m[9];
    for (size_t i = 0; i < n; i++) {
        float nx = nrm12[3 * i], ny = nrm12[3 * i + 1], nz = nrm12[3 * i + 2];
        float uv[2];
        uv[0] = 0.5f * (1.0f + (nx * m11 + ny * m21 + nz * m31));
        uv[1] = 0.5f * (1.0f - (nx * m12 + ny * m22 + nz * m32));
        if (stream) {
            long long t;
            memcpy(&t, uv, 8);
            _mm_stream_si64((long long *)(void *)(vb + 8 * i + 6), t);
        } else {
            memcpy(vb + 8 * i + 6, uv, 8);
        }
    }
    if (stream)
        _mm_sfence();
}
