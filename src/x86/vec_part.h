/* vec_part.h - partial SSE vectors (0..3 floats) from plain loads and stores, shared by the
 * SSE2 and AVX2 vector layers: nothing outside [p, p + n) is touched. */
#ifndef TG_VEC_PART_H
#define TG_VEC_PART_H

#include <emmintrin.h>
#include <string.h>

/* Two floats as one 64-bit lane. Through memcpy, not a (double *) cast: p is only float-aligned,
 * and a misaligned double access is undefined behaviour (UBSan reports _mm_load_sd's). Compiles
 * to the same movsd / movq. */
static inline __m128 tg_sse_load2(const float *p)
{
    double d;
    memcpy(&d, p, sizeof d);
    return _mm_castpd_ps(_mm_set_sd(d));
}

static inline __m128 tg_sse_load3(const float *p, unsigned n)
{
    switch (n) {
    case 1:
        return _mm_load_ss(p);
    case 2:
        return tg_sse_load2(p);
    case 3:
        return _mm_movelh_ps(tg_sse_load2(p), _mm_load_ss(p + 2));
    default:
        return _mm_setzero_ps();
    }
}

static inline void tg_sse_store3(float *p, __m128 a, unsigned n)
{
    if (n & 2) {
        double d = _mm_cvtsd_f64(_mm_castps_pd(a));
        memcpy(p, &d, sizeof d);
        if (n & 1)
            _mm_store_ss(p + 2, _mm_movehl_ps(a, a));
    } else if (n & 1) {
        _mm_store_ss(p, a);
    }
}

#endif
