/* vec_sse2.h - texgen's vector layer for SSE2: 4 floats, masks as all-ones/zero lanes.
 * Each operation is one IEEE-exact instruction (or an exact bit operation), so a kernel body
 * written with these computes what the scalar reference computes, lane by lane. */
#ifndef TG_VEC_SSE2_H
#define TG_VEC_SSE2_H
#ifndef __SSE2__
#error "vec_sse2.h needs -msse2"
#endif
#include <emmintrin.h>

#define TG_VW 4
#define TG_ISA_SUFFIX sse2
#define TG_HAVE_FMA 0
typedef __m128 tg_v;
typedef __m128 tg_m;

static inline tg_v v_set1(float a) { return _mm_set1_ps(a); }
static inline tg_v v_load(const float *p) { return _mm_load_ps(p); }   /* aligned (block) */
static inline tg_v v_loadu(const float *p) { return _mm_loadu_ps(p); } /* caller memory */
static inline void v_store(float *p, tg_v a) { _mm_store_ps(p, a); }
static inline void v_storeu(float *p, tg_v a) { _mm_storeu_ps(p, a); }
static inline tg_v v_add(tg_v a, tg_v b) { return _mm_add_ps(a, b); }
static inline tg_v v_sub(tg_v a, tg_v b) { return _mm_sub_ps(a, b); }
static inline tg_v v_mul(tg_v a, tg_v b) { return _mm_mul_ps(a, b); }
static inline tg_v v_div(tg_v a, tg_v b) { return _mm_div_ps(a, b); }
static inline tg_v v_sqrt(tg_v a) { return _mm_sqrt_ps(a); }
/* a > b ? a : b and a < b ? a : b, exactly (MAXPS/MINPS return the second operand on NaN). */
static inline tg_v v_max(tg_v a, tg_v b) { return _mm_max_ps(a, b); }
static inline tg_v v_min(tg_v a, tg_v b) { return _mm_min_ps(a, b); }
static inline tg_v v_abs(tg_v a) { return _mm_andnot_ps(_mm_set1_ps(-0.0f), a); }
static inline tg_m v_gt(tg_v a, tg_v b) { return _mm_cmpgt_ps(a, b); }
static inline tg_m v_lt(tg_v a, tg_v b) { return _mm_cmplt_ps(a, b); }
static inline tg_m v_mand(tg_m a, tg_m b) { return _mm_and_ps(a, b); }
/* m ? a : b */
static inline tg_v v_sel(tg_m m, tg_v a, tg_v b)
{
    return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));
}
static inline unsigned v_mask_bits(tg_m m) { return (unsigned)_mm_movemask_ps(m); }
/* Estimates (about 12 bits). */
static inline tg_v v_rsqrt_est(tg_v a) { return _mm_rsqrt_ps(a); }
static inline tg_v v_rcp_est(tg_v a) { return _mm_rcp_ps(a); }
/* a*b + c: fused where the ISA has FMA, otherwise two rounded operations. Used only by the
 * fast and approx tiers. */
static inline tg_v v_madd(tg_v a, tg_v b, tg_v c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }

static inline tg_v v_nmadd(tg_v a, tg_v b, tg_v c) { return _mm_sub_ps(c, _mm_mul_ps(a, b)); }
/* Masked store of the lanes of m: SSE2 has no masked store, so read, blend, write back. */
static inline void v_storeu_mask(float *p, tg_m m, tg_v a) { _mm_storeu_ps(p, v_sel(m, a, _mm_loadu_ps(p))); }

static inline tg_m v_ngt(tg_v a, tg_v b) { return _mm_cmpngt_ps(a, b); } /* !(a > b) */

/* bits 0x7F800000 - (bits(s) & 0x7F800000): 2^(128-E) for s with biased exponent E (s * it
 * in [2, 4); a normal float for E in 1..254, 0 for E = 255) */
static inline tg_v v_exp_scale(tg_v s)
{
    __m128i e = _mm_and_si128(_mm_castps_si128(s), _mm_set1_epi32(0x7F800000));
    return _mm_castsi128_ps(_mm_sub_epi32(_mm_set1_epi32(0x7F800000), e));
}

static inline void v_stream(float *p, tg_v a) { _mm_stream_ps(p, a); } /* aligned */
/* Nothing to clear without AVX (see vec_avx2.h). */
static inline void v_zeroupper(void) {}


/* Partial vectors from plain 8- and 4-byte loads and stores (vec_part.h). */
#include "vec_part.h"
#define TG_HAVE_PARTIAL 1
/* n in 1..3 (a full vector uses v_loadu / v_storeu) */
static inline tg_v v_loadu_n(const float *p, unsigned n) { return tg_sse_load3(p, n); }
static inline void v_storeu_n(float *p, tg_v a, unsigned n) { tg_sse_store3(p, a, n); }

/* Doubles, for the precise tier (src/precise_body.h): TG_DW lanes. d_loadf / d_storef convert
 * TG_DW floats of a block array (exact / rounded to nearest, as a C cast). Each operation is
 * one IEEE-exact instruction (or an exact bit operation), as for floats. */
#define TG_DW 2
typedef __m128d tg_d;
typedef __m128d tg_dm;
static inline tg_d d_loadf(const float *p) { return _mm_cvtps_pd(tg_sse_load2(p)); }
static inline void d_storef(float *p, tg_d a) { tg_sse_store3(p, _mm_cvtpd_ps(a), 2); }
/* the same at any float-aligned address (caller memory) */
static inline tg_d d_loadfu(const float *p) { return d_loadf(p); }
static inline void d_storefu(float *p, tg_d a) { d_storef(p, a); }
/* Streaming (non-temporal) store of the two floats, as two 4-byte MOVNTIs (SSE2 has no 8-byte
 * float one); d_sfence orders them before what follows. */
static inline void d_streamf(float *p, tg_d a)
{
    __m128i c = _mm_castps_si128(_mm_cvtpd_ps(a));
    int lo = _mm_cvtsi128_si32(c), hi = _mm_cvtsi128_si32(_mm_srli_si128(c, 4));
    int w[2] = {lo, hi};
    int *q = (int *)(void *)p;
    _mm_stream_si32(q, w[0]);
    _mm_stream_si32(q + 1, w[1]);
}
static inline void d_sfence(void) { _mm_sfence(); }
static inline tg_d d_set1(double a) { return _mm_set1_pd(a); }
static inline tg_d d_add(tg_d a, tg_d b) { return _mm_add_pd(a, b); }
static inline tg_d d_sub(tg_d a, tg_d b) { return _mm_sub_pd(a, b); }
static inline tg_d d_mul(tg_d a, tg_d b) { return _mm_mul_pd(a, b); }
static inline tg_d d_div(tg_d a, tg_d b) { return _mm_div_pd(a, b); }
static inline tg_d d_sqrt(tg_d a) { return _mm_sqrt_pd(a); }
/* a > b ? a : b and a < b ? a : b (MAXPD/MINPD: the second operand on NaN) */
static inline tg_d d_max(tg_d a, tg_d b) { return _mm_max_pd(a, b); }
static inline tg_d d_min(tg_d a, tg_d b) { return _mm_min_pd(a, b); }
static inline tg_d d_abs(tg_d a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }
static inline tg_dm d_gt(tg_d a, tg_d b) { return _mm_cmpgt_pd(a, b); }
static inline tg_dm d_lt(tg_d a, tg_d b) { return _mm_cmplt_pd(a, b); }
static inline tg_dm d_mand(tg_dm a, tg_dm b) { return _mm_and_pd(a, b); }
/* m ? a : b */
static inline tg_d d_sel(tg_dm m, tg_d a, tg_d b)
{
    return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b));
}
static inline unsigned d_mask_bits(tg_dm m) { return (unsigned)_mm_movemask_pd(m); }
/* 2^(1024-E) for s with biased exponent E (s * it in [2, 4); 0 for E = 2047), v_exp_scale's
 * double */
static inline tg_d d_exp_scale(tg_d s)
{
    const __m128i ex = _mm_set1_epi64x(0x7FF0000000000000LL);
    return _mm_castsi128_pd(_mm_sub_epi64(ex, _mm_and_si128(_mm_castpd_si128(s), ex)));
}

#endif
