/* vec_avx2.h - texgen's vector layer for AVX2 + FMA: 8 floats. See vec_sse2.h. */
#ifndef TG_VEC_AVX2_H
#define TG_VEC_AVX2_H
#if !defined(__AVX2__) || !defined(__FMA__)
#error "vec_avx2.h needs -mavx2 -mfma"
#endif
#include <immintrin.h>

#define TG_VW 8
#define TG_ISA_SUFFIX avx2
#define TG_HAVE_FMA 1
typedef __m256 tg_v;
typedef __m256 tg_m;

static inline tg_v v_set1(float a) { return _mm256_set1_ps(a); }
static inline tg_v v_load(const float *p) { return _mm256_load_ps(p); }
static inline tg_v v_loadu(const float *p) { return _mm256_loadu_ps(p); }
static inline void v_store(float *p, tg_v a) { _mm256_store_ps(p, a); }
static inline void v_storeu(float *p, tg_v a) { _mm256_storeu_ps(p, a); }
static inline tg_v v_add(tg_v a, tg_v b) { return _mm256_add_ps(a, b); }
static inline tg_v v_sub(tg_v a, tg_v b) { return _mm256_sub_ps(a, b); }
static inline tg_v v_mul(tg_v a, tg_v b) { return _mm256_mul_ps(a, b); }
static inline tg_v v_div(tg_v a, tg_v b) { return _mm256_div_ps(a, b); }
static inline tg_v v_sqrt(tg_v a) { return _mm256_sqrt_ps(a); }
static inline tg_v v_max(tg_v a, tg_v b) { return _mm256_max_ps(a, b); }
static inline tg_v v_min(tg_v a, tg_v b) { return _mm256_min_ps(a, b); }
static inline tg_v v_abs(tg_v a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
static inline tg_m v_gt(tg_v a, tg_v b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
static inline tg_m v_lt(tg_v a, tg_v b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline tg_m v_mand(tg_m a, tg_m b) { return _mm256_and_ps(a, b); }
static inline tg_v v_sel(tg_m m, tg_v a, tg_v b) { return _mm256_blendv_ps(b, a, m); }
static inline unsigned v_mask_bits(tg_m m) { return (unsigned)_mm256_movemask_ps(m); }
static inline tg_v v_rsqrt_est(tg_v a) { return _mm256_rsqrt_ps(a); }
static inline tg_v v_rcp_est(tg_v a) { return _mm256_rcp_ps(a); }
static inline tg_v v_madd(tg_v a, tg_v b, tg_v c) { return _mm256_fmadd_ps(a, b, c); }

static inline tg_v v_nmadd(tg_v a, tg_v b, tg_v c) { return _mm256_fnmadd_ps(a, b, c); }
static inline void v_storeu_mask(float *p, tg_m m, tg_v a) { _mm256_maskstore_ps(p, _mm256_castps_si256(m), a); }

static inline tg_m v_ngt(tg_v a, tg_v b) { return _mm256_cmp_ps(a, b, _CMP_NGT_UQ); }

/* 2^(128-E) for s with biased exponent E (vec_sse2.h) */
static inline tg_v v_exp_scale(tg_v s)
{
    __m256i e = _mm256_and_si256(_mm256_castps_si256(s), _mm256_set1_epi32(0x7F800000));
    return _mm256_castsi256_ps(_mm256_sub_epi32(_mm256_set1_epi32(0x7F800000), e));
}

static inline void v_stream(float *p, tg_v a) { _mm256_stream_ps(p, a); }
/* Clear the upper vector state before returning to non-AVX code: GCC leaves it out of local
 * functions called directly (it inserts it only where the ABI boundary is visible to it). */
static inline void v_zeroupper(void) { _mm256_zeroupper(); }

/* Partial vectors from plain 16-, 8- and 4-byte loads and stores, not VMASKMOVPS: masked-out
 * lanes of VMASKMOVPS never fault on hardware, but qemu-user, which the test command runs,
 * emulates it with full-width accesses that fault at a guard page. n in 1..7. */
#define TG_HAVE_PARTIAL 1
#include "vec_part.h"

static inline tg_v v_loadu_n(const float *p, unsigned n)
{
    if (n < 4)
        return _mm256_set_m128(_mm_setzero_ps(), tg_sse_load3(p, n));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), tg_sse_load3(p + 4, n - 4),
                                1);
}

static inline void v_storeu_n(float *p, tg_v a, unsigned n)
{
    __m128 lo = _mm256_castps256_ps128(a);
    if (n < 4) {
        tg_sse_store3(p, lo, n);
        return;
    }
    _mm_storeu_ps(p, lo);
    tg_sse_store3(p + 4, _mm256_extractf128_ps(a, 1), n - 4);
}

/* Doubles, for the precise tier (vec_sse2.h, src/precise_body.h): 4 lanes. */
#define TG_DW 4
typedef __m256d tg_d;
typedef __m256d tg_dm;
static inline tg_d d_loadf(const float *p) { return _mm256_cvtps_pd(_mm_load_ps(p)); }
static inline void d_storef(float *p, tg_d a) { _mm_store_ps(p, _mm256_cvtpd_ps(a)); }
static inline tg_d d_loadfu(const float *p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }
static inline void d_storefu(float *p, tg_d a) { _mm_storeu_ps(p, _mm256_cvtpd_ps(a)); }
static inline void d_streamf(float *p, tg_d a) { _mm_stream_ps(p, _mm256_cvtpd_ps(a)); } /* 16 B */
static inline void d_sfence(void) { _mm_sfence(); }
static inline tg_d d_set1(double a) { return _mm256_set1_pd(a); }
static inline tg_d d_add(tg_d a, tg_d b) { return _mm256_add_pd(a, b); }
static inline tg_d d_sub(tg_d a, tg_d b) { return _mm256_sub_pd(a, b); }
static inline tg_d d_mul(tg_d a, tg_d b) { return _mm256_mul_pd(a, b); }
static inline tg_d d_div(tg_d a, tg_d b) { return _mm256_div_pd(a, b); }
static inline tg_d d_sqrt(tg_d a) { return _mm256_sqrt_pd(a); }
static inline tg_d d_max(tg_d a, tg_d b) { return _mm256_max_pd(a, b); }
static inline tg_d d_min(tg_d a, tg_d b) { return _mm256_min_pd(a, b); }
static inline tg_d d_abs(tg_d a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
static inline tg_dm d_gt(tg_d a, tg_d b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
static inline tg_dm d_lt(tg_d a, tg_d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
static inline tg_dm d_mand(tg_dm a, tg_dm b) { return _mm256_and_pd(a, b); }
static inline tg_d d_sel(tg_dm m, tg_d a, tg_d b) { return _mm256_blendv_pd(b, a, m); }
static inline unsigned d_mask_bits(tg_dm m) { return (unsigned)_mm256_movemask_pd(m); }
static inline tg_d d_exp_scale(tg_d s)
{
    const __m256i ex = _mm256_set1_epi64x(0x7FF0000000000000LL);
    return _mm256_castsi256_pd(_mm256_sub_epi64(ex, _mm256_and_si256(_mm256_castpd_si256(s), ex)));
}

#endif
