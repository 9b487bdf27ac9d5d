/* vec_avx512.h - texgen's vector layer for AVX-512 F/VL/DQ: 16 floats, k-register masks.
 * See vec_sse2.h. */
#ifndef TG_VEC_AVX512_H
#define TG_VEC_AVX512_H
#if !defined(__AVX512F__) || !defined(__AVX512VL__) || !defined(__AVX512DQ__)
#error "vec_avx512.h needs -mavx512f -mavx512vl -mavx512dq"
#endif
#include <immintrin.h>

#define TG_VW 16
#define TG_ISA_SUFFIX avx512
#define TG_HAVE_FMA 1
#define TG_HAVE_MASKED 1
typedef __m512 tg_v;
typedef __mmask16 tg_m;

static inline tg_v v_set1(float a) { return _mm512_set1_ps(a); }
static inline tg_v v_load(const float *p) { return _mm512_load_ps(p); }
static inline tg_v v_loadu(const float *p) { return _mm512_loadu_ps(p); }
static inline void v_store(float *p, tg_v a) { _mm512_store_ps(p, a); }
static inline void v_storeu(float *p, tg_v a) { _mm512_storeu_ps(p, a); }
static inline tg_v v_add(tg_v a, tg_v b) { return _mm512_add_ps(a, b); }
static inline tg_v v_sub(tg_v a, tg_v b) { return _mm512_sub_ps(a, b); }
static inline tg_v v_mul(tg_v a, tg_v b) { return _mm512_mul_ps(a, b); }
static inline tg_v v_div(tg_v a, tg_v b) { return _mm512_div_ps(a, b); }
static inline tg_v v_sqrt(tg_v a) { return _mm512_sqrt_ps(a); }
/* VMAXPS/VMINPS keep the SSE semantics: a > b ? a : b, second operand on NaN. */
static inline tg_v v_max(tg_v a, tg_v b) { return _mm512_max_ps(a, b); }
static inline tg_v v_min(tg_v a, tg_v b) { return _mm512_min_ps(a, b); }
static inline tg_v v_abs(tg_v a) { return _mm512_abs_ps(a); }
static inline tg_m v_gt(tg_v a, tg_v b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
static inline tg_m v_lt(tg_v a, tg_v b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline tg_m v_mand(tg_m a, tg_m b) { return (tg_m)(a & b); }
static inline tg_v v_sel(tg_m m, tg_v a, tg_v b) { return _mm512_mask_blend_ps(m, b, a); }
static inline unsigned v_mask_bits(tg_m m) { return (unsigned)m; }
static inline tg_v v_rsqrt_est(tg_v a) { return _mm512_rsqrt14_ps(a); }
static inline tg_v v_rcp_est(tg_v a) { return _mm512_rcp14_ps(a); }
static inline tg_v v_madd(tg_v a, tg_v b, tg_v c) { return _mm512_fmadd_ps(a, b, c); }
/* Tail: the first n (< 16) lanes. */
static inline tg_m v_first(unsigned n) { return (tg_m)((1u << n) - 1u); }
static inline tg_v v_loadu_n(const float *p, unsigned n) { return _mm512_maskz_loadu_ps(v_first(n), p); }
static inline void v_storeu_n(float *p, tg_v a, unsigned n) { _mm512_mask_storeu_ps(p, v_first(n), a); }
static inline void v_storeu_mask(float *p, tg_m m, tg_v a) { _mm512_mask_storeu_ps(p, m, a); }

static inline tg_v v_nmadd(tg_v a, tg_v b, tg_v c) { return _mm512_fnmadd_ps(a, b, c); }

static inline tg_m v_ngt(tg_v a, tg_v b) { return _mm512_cmp_ps_mask(a, b, _CMP_NGT_UQ); }

/* 2^(128-E) for s with biased exponent E (vec_sse2.h) */
static inline tg_v v_exp_scale(tg_v s)
{
    __m512i e = _mm512_and_si512(_mm512_castps_si512(s), _mm512_set1_epi32(0x7F800000));
    return _mm512_castsi512_ps(_mm512_sub_epi32(_mm512_set1_epi32(0x7F800000), e));
}

static inline void v_stream(float *p, tg_v a) { _mm512_stream_ps(p, a); }
/* Clear the upper vector state before returning to non-AVX code: GCC leaves it out of local
 * functions called directly (it inserts it only where the ABI boundary is visible to it). */
static inline void v_zeroupper(void) { _mm256_zeroupper(); }

#define TG_HAVE_PARTIAL 1

/* Doubles, for the precise tier (vec_sse2.h, src/precise_body.h): 8 lanes. */
#define TG_DW 8
typedef __m512d tg_d;
typedef __mmask8 tg_dm;
static inline tg_d d_loadf(const float *p) { return _mm512_cvtps_pd(_mm256_load_ps(p)); }
static inline void d_storef(float *p, tg_d a) { _mm256_store_ps(p, _mm512_cvtpd_ps(a)); }
static inline tg_d d_loadfu(const float *p) { return _mm512_cvtps_pd(_mm256_loadu_ps(p)); }
static inline void d_storefu(float *p, tg_d a) { _mm256_storeu_ps(p, _mm512_cvtpd_ps(a)); }
static inline void d_streamf(float *p, tg_d a) { _mm256_stream_ps(p, _mm512_cvtpd_ps(a)); } /* 32 B */
static inline void d_sfence(void) { _mm_sfence(); }
static inline tg_d d_set1(double a) { return _mm512_set1_pd(a); }
static inline tg_d d_add(tg_d a, tg_d b) { return _mm512_add_pd(a, b); }
static inline tg_d d_sub(tg_d a, tg_d b) { return _mm512_sub_pd(a, b); }
static inline tg_d d_mul(tg_d a, tg_d b) { return _mm512_mul_pd(a, b); }
static inline tg_d d_div(tg_d a, tg_d b) { return _mm512_div_pd(a, b); }
static inline tg_d d_sqrt(tg_d a) { return _mm512_sqrt_pd(a); }
static inline tg_d d_max(tg_d a, tg_d b) { return _mm512_max_pd(a, b); }
static inline tg_d d_min(tg_d a, tg_d b) { return _mm512_min_pd(a, b); }
static inline tg_d d_abs(tg_d a) { return _mm512_abs_pd(a); }
static inline tg_dm d_gt(tg_d a, tg_d b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
static inline tg_dm d_lt(tg_d a, tg_d b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
static inline tg_dm d_mand(tg_dm a, tg_dm b) { return (tg_dm)(a & b); }
static inline tg_d d_sel(tg_dm m, tg_d a, tg_d b) { return _mm512_mask_blend_pd(m, b, a); }
static inline unsigned d_mask_bits(tg_dm m) { return (unsigned)m; }
static inline tg_d d_exp_scale(tg_d s)
{
    const __m512i ex = _mm512_set1_epi64(0x7FF0000000000000LL);
    return _mm512_castsi512_pd(_mm512_sub_epi64(ex, _mm512_and_si512(_mm512_castpd_si512(s), ex)));
}

#endif
