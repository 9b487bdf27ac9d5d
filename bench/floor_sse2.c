/* floor_sse2.c - the memory floor with SSE2 (16-byte) loads and stores, normal or streaming
 * (_mm_stream_ps, MOVNTPS), and the interleaved 32-byte vertex copies. Compiled with -msse2. */
#include <emmintrin.h>
#include <stdint.h>
#include <string.h>

#include "bench.h"

#define V __m128
#define VW 4
#define VLOADU(p) _mm_loadu_ps(p)
#define VSTOREU(p, v) _mm_storeu_ps(p, v)
#define VSTREAM(p, v) _mm_stream_ps(p, v)
#define VADD(a, b) _mm_add_ps(a, b)
#define FLOOR_FN bench_floor_sse2
#include "floor_body.h"

/* tu, tv := nx, ny of every vertex, in place: 8 bytes read and written per 32-byte vertex */
void bench_aos_inplace_scalar(float *vb, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t t;
        memcpy(&t, vb + 8 * i + 3, 8);
        memcpy(vb + 8 * i + 6, &t, 8);
    }
}

/* whole 32-byte vertices: every destination line written in full */
void bench_aos_full_sse2(const float *src, float *dst, size_t n, int stream)
{
    if (stream && ((uintptr_t)dst % 16) == 0) {
        for (size_t i = 0; i < n; i++) {
            _mm_stream_ps(dst + 8 * i, _mm_loadu_ps(src + 8 * i));
            _mm_stream_ps(dst + 8 * i + 4, _mm_loadu_ps(src + 8 * i + 4));
        }
        _mm_sfence();
    } else {
        for (size_t i = 0; i < n; i++) {
            _mm_storeu_ps(dst + 8 * i, _mm_loadu_ps(src + 8 * i));
            _mm_storeu_ps(dst + 8 * i + 4, _mm_loadu_ps(src + 8 * i + 4));
        }
    }
}

/* only tu, tv (8 of every 32 bytes): partial lines; streaming with MOVNTI */
void bench_aos_partial_sse2(const float *src, float *dst, size_t n, int stream)
{
    if (stream) {
        for (size_t i = 0; i < n; i++) {
            long long t;
            memcpy(&t, src + 8 * i + 6, 8);
            _mm_stream_si64((long long *)(void *)(dst + 8 * i + 6), t);
        }
        _mm_sfence();
    } else {
        for (size_t i = 0; i < n; i++) {
            uint64_t t;
            memcpy(&t, src + 8 * i + 6, 8);
            memcpy(dst + 8 * i + 6, &t, 8);
        }
    }
}
