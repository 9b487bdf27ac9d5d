/* floor_avx512.c - the memory floor with AVX-512 (64-byte, one full line) loads and stores,
 * normal or streaming (_mm512_stream_ps), and the in-place interleaved copy with masked
 * stores. Compiled with -mavx512f; called only where tg_isa_supported(AVX512). */
#include <immintrin.h>
#include <stdint.h>

#include "bench.h"

#define V __m512
#define VW 16
#define VLOADU(p) _mm512_loadu_ps(p)
#define VSTOREU(p, v) _mm512_storeu_ps(p, v)
#define VSTREAM(p, v) _mm512_stream_ps(p, v)
#define VADD(a, b) _mm512_add_ps(a, b)
#define FLOOR_FN bench_floor_avx512
#include "floor_body.h"

/* tu, tv := nx, ny in place, two vertices (one 64-byte line) per masked store */
void bench_aos_inplace_avx512(float *vb, size_t n)
{
    const __m512i idx = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 3, 4, 8, 9, 10, 11, 12, 13, 11, 12);
    const __mmask16 k = 0xC0C0;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        __m512 a = _mm512_loadu_ps(vb + 8 * i), b = _mm512_loadu_ps(vb + 8 * i + 16);
        _mm512_mask_storeu_ps(vb + 8 * i, k, _mm512_permutexvar_ps(idx, a));
        _mm512_mask_storeu_ps(vb + 8 * i + 16, k, _mm512_permutexvar_ps(idx, b));
    }
    for (; i < n; i++) {
        vb[8 * i + 6] = vb[8 * i + 3];
        vb[8 * i + 7] = vb[8 * i + 4];
    }
}
