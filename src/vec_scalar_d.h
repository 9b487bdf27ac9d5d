/* vec_scalar_d.h - the precise tier's double "vector" of one lane, for the scalar table
 * (precise_scalar.c): the operations of the SIMD layers' double part (src/x86/vec_sse2.h) in
 * portable C, with the same results (IEEE double operations, the SSE rule for max and min on
 * NaN, the same exponent bits). */
#ifndef TG_VEC_SCALAR_D_H
#define TG_VEC_SCALAR_D_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#define TG_DW 1
#define TG_ISA_SUFFIX scalar
typedef double tg_d;
typedef int tg_dm;

static inline tg_d d_loadf(const float *p) { return (double)*p; }
static inline void d_storef(float *p, tg_d a) { *p = (float)a; }
static inline tg_d d_loadfu(const float *p) { return (double)*p; }
static inline void d_storefu(float *p, tg_d a) { *p = (float)a; }
static inline void d_streamf(float *p, tg_d a) { *p = (float)a; } /* portable C: normal stores */
static inline void d_sfence(void) {}
static inline tg_d d_set1(double a) { return a; }
static inline tg_d d_add(tg_d a, tg_d b) { return a + b; }
static inline tg_d d_sub(tg_d a, tg_d b) { return a - b; }
static inline tg_d d_mul(tg_d a, tg_d b) { return a * b; }
static inline tg_d d_div(tg_d a, tg_d b) { return a / b; }
static inline tg_d d_sqrt(tg_d a) { return sqrt(a); }
static inline tg_d d_max(tg_d a, tg_d b) { return a > b ? a : b; }
static inline tg_d d_min(tg_d a, tg_d b) { return a < b ? a : b; }
static inline tg_d d_abs(tg_d a) { return fabs(a); }
static inline tg_dm d_gt(tg_d a, tg_d b) { return a > b; }
static inline tg_dm d_lt(tg_d a, tg_d b) { return a < b; }
static inline tg_dm d_mand(tg_dm a, tg_dm b) { return a & b; }
static inline tg_d d_sel(tg_dm m, tg_d a, tg_d b) { return m ? a : b; }
static inline unsigned d_mask_bits(tg_dm m) { return (unsigned)m; }
static inline tg_d d_exp_scale(tg_d s)
{
    uint64_t bits;
    memcpy(&bits, &s, sizeof bits);
    bits = 0x7FF0000000000000u - (bits & 0x7FF0000000000000u);
    double k;
    memcpy(&k, &bits, sizeof k);
    return k;
}

#endif
