/* ref.c - the scalar reference stages: the `exact` tier, in portable C.
 *
 * Every stage has a fixed order of operations written out with explicit parentheses; with
 * -ffp-contract=off and IEEE sqrt/division this is what each SIMD table reproduces bit for bit.
 * Helpers are written so that their SIMD forms are single instructions:
 *   tg_max(a, b) = a > b ? a : b   (MAXPS a, b: returns b when either is NaN)
 *   tg_min(a, b) = a < b ? a : b   (MINPS a, b)
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "internal.h"

static inline float tg_max(float a, float b)
{
    return a > b ? a : b;
}

static inline float tg_min(float a, float b)
{
    return a < b ? a : b;
}

/* Mesa's float order of operations (README, "Tiers"): a position row
 * (((x*m0) + (y*m1)) + (z*m2)) + m3 (w = 1), a normal row and every 3-dot summed z, y, x. */
static inline float tg_row4(float x, float y, float z, const float *m, int c)
{
    return (((x * m[c]) + (y * m[4 + c])) + (z * m[8 + c])) + m[12 + c];
}

static inline float tg_row3(float x, float y, float z, const float *m, int c)
{
    return ((z * m[6 + c]) + (y * m[3 + c])) + (x * m[c]);
}

static inline float tg_dot3(float ax, float ay, float az, float bx, float by, float bz)
{
    return ((az * bz) + (ay * by)) + (ax * bx);
}

/* The one scale of every length texgen takes. With s = max(FLT_MIN, |x|, |y|, |z|) and E the
 * biased exponent of s, k = 2^(128-E), built from the exponent bits (0x7F800000 minus them: a
 * normal float for every E in 1..254, as the SIMD kernels build it). The scaled largest
 * component s * k lies in [2, 4) (in [2^-22, 2) when s is subnormal), so the sum of squares
 * lies in [2^-44, 48] and neither overflows nor underflows, and a component whose normalized
 * value is a normal float stays a normal float: the scale follows the vector's own magnitude,
 * whatever its exponent. Multiplying by k is exact (except for components more than 2^126
 * below the largest, which vanish in the normalized result too), and k cancels in every
 * quotient that uses it. Non-finite input: an infinite largest component, or a NaN where the
 * max chain keeps it (MAXPS order: a NaN z), has E = 255 and k = 0, which leaves the vector
 * NaN or 0, as the callers expect. */
static inline float tg_prescale(float x, float y, float z)
{
    float s = tg_max(FLT_MIN, tg_max(tg_max(fabsf(x), fabsf(y)), fabsf(z)));
    uint32_t bits;
    memcpy(&bits, &s, sizeof bits);
    bits = 0x7F800000u - (bits & 0x7F800000u);
    float k;
    memcpy(&k, &bits, sizeof k);
    return k;
}

/* Prescale to unit size: (v * k) * 0.25 with tg_prescale's k has its largest component in
 * [0.5, 1) (any finite v with a normal largest component; [2^-24, 0.5) for a subnormal one;
 * both steps exact). Where a product of the vector with a large normal must not overflow
 * sooner than it would for a unit vector, this is the prescale to use. */
static inline void tg_prescale_unit(float *x, float *y, float *z)
{
    float k = tg_prescale(*x, *y, *z);
    *x = (*x * k) * 0.25f;
    *y = (*y * k) * 0.25f;
    *z = (*z * k) * 0.25f;
}

/* 1/|v| for an already prescaled v; 0 for the zero vector (and for +inf). */
static inline float tg_rlen(float x, float y, float z)
{
    float l2 = tg_dot3(x, y, z, x, y, z);
    float r = 1.0f / sqrtf(l2);
    return l2 > 0.0f ? r : 0.0f;
}

/* The lean range of a squared length: neither it nor any square in it overflows, and it is
 * far enough from the subnormals for 1/sqrt of it to be a normal float. Inside it every
 * normalization takes the plain formula (v * (1/sqrt(v.v)), one rounding less than through
 * the prescale); outside it (tiny, huge, zero, non-finite: the comparison fails for NaN) the
 * prescaled one. The SIMD kernels take the same choice lane by lane, from the same l2. */
static inline int tg_lean(float l2)
{
    return l2 > 0x1p-100f && l2 < 0x1p100f;
}

/* v = normalize(v); 0 stays 0; non-finite components give NaN. */
static inline void tg_normalize3(float *x, float *y, float *z)
{
    float l2 = tg_dot3(*x, *y, *z, *x, *y, *z);
    if (tg_lean(l2)) {
        float r = 1.0f / sqrtf(l2);
        *x = *x * r;
        *y = *y * r;
        *z = *z * r;
        return;
    }
    float k = tg_prescale(*x, *y, *z);
    float sx = *x * k, sy = *y * k, sz = *z * k;
    float r = tg_rlen(sx, sy, sz);
    *x = sx * r;
    *y = sy * r;
    *z = sz * r;
}

/* 0 for finite a, b, c; NaN if any is NaN or infinite. */
static inline float tg_poison(float a, float b, float c)
{
    return ((a - a) + (b - b)) + (c - c);
}

/* Clamp to [0, 1], keeping NaN (MAXPS/MINPS with the variable as second operand). */
static inline float tg_clamp01(float v)
{
    return tg_min(1.0f, tg_max(0.0f, v));
}

static void st_position(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->wv[0];
    for (size_t i = 0; i < n; i++) {
        float x = b->x[i], y = b->y[i], z = b->z[i];
        b->px[i] = tg_row4(x, y, z, m, 0);
        b->py[i] = tg_row4(x, y, z, m, 1);
        b->pz[i] = tg_row4(x, y, z, m, 2);
        b->pw[i] = tg_row4(x, y, z, m, 3);
    }
}

static void st_normal(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->nm[0];
    for (size_t i = 0; i < n; i++) {
        float x = b->nx[i], y = b->ny[i], z = b->nz[i];
        b->cx[i] = tg_row3(x, y, z, m, 0);
        b->cy[i] = tg_row3(x, y, z, m, 1);
        b->cz[i] = tg_row3(x, y, z, m, 2);
    }
}

/* The last blend weight: 1 - w0 - w1 - ..., subtracted in order. */
static inline float tg_last_weight(const tg_block *b, uint32_t k, size_t i)
{
    float wl = 1.0f;
    for (uint32_t j = 0; j < k; j++)
        wl = wl - b->w[j][i];
    return wl;
}

static void st_blend_position(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->nweights;
    for (size_t i = 0; i < n; i++) {
        float x = b->x[i], y = b->y[i], z = b->z[i];
        float ax = 0.0f, ay = 0.0f, az = 0.0f, aw = 0.0f;
        float wl = tg_last_weight(b, k, i);
        for (uint32_t j = 0; j <= k; j++) {
            const float *m = p->indexed ? p->pal_wv[b->mi[i][j]] : p->wv[j];
            float wj = j < k ? b->w[j][i] : wl;
            float qx = tg_row4(x, y, z, m, 0);
            float qy = tg_row4(x, y, z, m, 1);
            float qz = tg_row4(x, y, z, m, 2);
            float qw = tg_row4(x, y, z, m, 3);
            if (j == 0) {
                ax = wj * qx, ay = wj * qy, az = wj * qz, aw = wj * qw;
            } else {
                ax = ax + wj * qx, ay = ay + wj * qy, az = az + wj * qz, aw = aw + wj * qw;
            }
        }
        b->px[i] = ax, b->py[i] = ay, b->pz[i] = az, b->pw[i] = aw;
    }
}

static void st_blend_normal(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->nweights;
    for (size_t i = 0; i < n; i++) {
        float x = b->nx[i], y = b->ny[i], z = b->nz[i];
        float ax = 0.0f, ay = 0.0f, az = 0.0f;
        float wl = tg_last_weight(b, k, i);
        for (uint32_t j = 0; j <= k; j++) {
            const float *m = p->indexed ? p->pal_nm[b->mi[i][j]] : p->nm[j];
            float wj = j < k ? b->w[j][i] : wl;
            float qx = tg_row3(x, y, z, m, 0);
            float qy = tg_row3(x, y, z, m, 1);
            float qz = tg_row3(x, y, z, m, 2);
            if (j == 0) {
                ax = wj * qx, ay = wj * qy, az = wj * qz;
            } else {
                ax = ax + wj * qx, ay = ay + wj * qy, az = az + wj * qz;
            }
        }
        b->cx[i] = ax, b->cy[i] = ay, b->cz[i] = az;
    }
}

static void st_divide_w(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++) {
        float w = b->pw[i];
        b->px[i] = b->px[i] / w;
        b->py[i] = b->py[i] / w;
        b->pz[i] = b->pz[i] / w;
    }
}

static void st_normalize(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++)
        tg_normalize3(&b->cx[i], &b->cy[i], &b->cz[i]);
}

static void st_rescale(const tg_plan *p, tg_block *b, size_t n)
{
    float f = p->rescale;
    for (size_t i = 0; i < n; i++) {
        b->cx[i] = b->cx[i] * f;
        b->cy[i] = b->cy[i] * f;
        b->cz[i] = b->cz[i] * f;
    }
}

static void st_eye(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++) {
        float x = b->px[i], y = b->py[i], z = b->pz[i];
        tg_normalize3(&x, &y, &z);
        b->ix[i] = x, b->iy[i] = y, b->iz[i] = z;
    }
}

static void st_reflect(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++) {
        float nx = b->cx[i], ny = b->cy[i], nz = b->cz[i];
        float ix = b->ix[i], iy = b->iy[i], iz = b->iz[i];
        float d = tg_dot3(nx, ny, nz, ix, iy, iz);
        float d2 = d + d;
        b->rx[i] = ix - (d2 * nx);
        b->ry[i] = iy - (d2 * ny);
        b->rz[i] = iz - (d2 * nz);
    }
}

static void st_reflect_minus_z(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++) {
        float nx = b->cx[i], ny = b->cy[i], nz = b->cz[i];
        float d2 = nz + nz;
        b->rx[i] = 0.0f - (d2 * nx);
        b->ry[i] = 0.0f - (d2 * ny);
        b->rz[i] = 1.0f - (d2 * nz);
    }
}

static void st_reflect_doc(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < n; i++) {
        float nx = b->cx[i], ny = b->cy[i], nz = b->cz[i];
        float d2 = nz + nz;
        b->rx[i] = (d2 * nx) - 0.0f;
        b->ry[i] = (d2 * ny) - 0.0f;
        b->rz[i] = (d2 * nz) - 1.0f;
    }
}

/* u = a/|(a,b,c)|, v = b/|(a,b,c)| mapped to [0,1] as 0.5*u + 0.5, with (0.5, 0.5) for the zero
 * vector and NaN when R is not finite. The length keeps all three squares: near the singular
 * point c -> 0 and a^2 + b^2 carries the length accurately, where the shortcut
 * |R + (0,0,1)|^2 = 2(1 + rz) (valid only for unit R) loses every bit to cancellation. */
static inline void tg_sphere(float a, float b, float c, float poison, float *u, float *v)
{
    float l2 = tg_dot3(a, b, c, a, b, c);
    if (tg_lean(l2)) {
        float r = 1.0f / sqrtf(l2);
        *u = tg_clamp01((0.5f * (a * r)) + 0.5f) + poison;
        *v = tg_clamp01((0.5f * (b * r)) + 0.5f) + poison;
        return;
    }
    float k = tg_prescale(a, b, c);
    float sa = a * k, sb = b * k, sc = c * k;
    float r = tg_rlen(sa, sb, sc);
    *u = tg_clamp01((0.5f * (sa * r)) + 0.5f) + poison;
    *v = tg_clamp01((0.5f * (sb * r)) + 0.5f) + poison;
}

static void st_sphere_gl(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        float rx = b->rx[i], ry = b->ry[i], rz = b->rz[i];
        tg_sphere(rx, ry, rz + 1.0f, tg_poison(rx, ry, rz), &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = p->sphere_zw[0];
        b->o[3][i] = p->sphere_zw[1];
    }
}

static void st_sphere_lh(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        float rx = b->rx[i], ry = b->ry[i], rz = b->rz[i];
        tg_sphere(rx, ry, rz - 1.0f, tg_poison(rx, ry, rz), &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = p->sphere_zw[0];
        b->o[3][i] = p->sphere_zw[1];
    }
}

/* Eye vector, local reflection and sphere map in one. With L = |P|, I = P/L and
 * R = I - 2(N.I)N = R'/L for R' = P - 2(N.P)N, so R +- (0,0,1) = (R' +- L(0,0,1))/L and L
 * cancels in the normalized sphere-map vector: one square root and one division fewer. P is
 * prescaled to unit size (the result is scale-invariant in P), so R' overflows only where R
 * itself would. */
static inline void tg_sphere_local_robust(float px, float py, float pz, float nx, float ny,
                                          float nz, float sgn, float *u, float *v)
{
    float x = px, y = py, z = pz;
    tg_prescale_unit(&x, &y, &z);
    float len = sqrtf(tg_dot3(x, y, z, x, y, z));
    float d = tg_dot3(nx, ny, nz, x, y, z);
    float d2 = d + d;
    float rx = x - (d2 * nx), ry = y - (d2 * ny), rz = z - (d2 * nz);
    float c = rz + (sgn * len);
    tg_sphere(rx, ry, c, tg_poison(rx, ry, c), u, v);
}

/* The sphere map of (rx, ry, c) with q = |(rx, ry, c)|^2 > 0 and no scaling: r = 1/sqrt(q),
 * u = 0.5 (rx r) + 0.5, clamped. */
static inline void tg_sphere_lean_uv(float rx, float ry, float q, float *u, float *v)
{
    float r = 1.0f / sqrtf(q);
    *u = tg_clamp01((0.5f * (rx * r)) + 0.5f);
    *v = tg_clamp01((0.5f * (ry * r)) + 0.5f);
}

/* The exact tier's local-viewer sphere map, piecewise. Where |P|^2 is in (2^-100, 2^100) and
 * q = |v|^2 in (2^-100, 2^100), nothing can overflow or underflow, and the lean formula is
 * Mesa's float order (README, "Tiers"): u = P * (1/sqrt(P.P)), t = 2 (N.u), v = (ux - t nx,
 * uy - t ny, (sgn - t nz) + uz), s = 0.5 (vx/sqrt(q)) + 0.5 (the same bits as
 * vx (0.5/sqrt(q)) + 0.5: the factors 0.5 are exact). Elsewhere (near the eye, near the
 * singular direction, huge or non-finite values) tg_sphere_local_robust. The SIMD kernels make
 * the same choice lane by lane with the same comparisons, so the result is bit-identical on
 * every ISA. */
static inline void tg_sphere_local(const tg_block *b, size_t i, float sgn, float *u, float *v)
{
    float px = b->px[i], py = b->py[i], pz = b->pz[i];
    float nx = b->cx[i], ny = b->cy[i], nz = b->cz[i];
    float l2 = tg_dot3(px, py, pz, px, py, pz);
    float inv = 1.0f / sqrtf(l2);
    float ux = px * inv, uy = py * inv, uz = pz * inv;
    float d = tg_dot3(nx, ny, nz, ux, uy, uz);
    float t = d + d;
    float vx = ux - (t * nx), vy = uy - (t * ny), vz = (sgn - (t * nz)) + uz;
    float q = tg_dot3(vx, vy, vz, vx, vy, vz);
    if (l2 > 0x1p-100f && l2 < 0x1p100f && q > 0x1p-100f && q < 0x1p100f)
        tg_sphere_lean_uv(vx, vy, q, u, v);
    else
        tg_sphere_local_robust(px, py, pz, nx, ny, nz, sgn, u, v);
}

static void st_sphere_gl_local(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        tg_sphere_local(b, i, 1.0f, &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = p->sphere_zw[0];
        b->o[3][i] = p->sphere_zw[1];
    }
}

static void st_sphere_lh_local(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        tg_sphere_local(b, i, -1.0f, &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = p->sphere_zw[0];
        b->o[3][i] = p->sphere_zw[1];
    }
}

static void st_src_tex(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (int c = 0; c < 4; c++)
        for (size_t i = 0; i < n; i++)
            b->o[c][i] = b->t[c][i];
}

static void st_src_vec(const tg_plan *p, tg_block *b, size_t n, const float *x, const float *y,
                       const float *z)
{
    const float w = p->src_w;
    for (size_t i = 0; i < n; i++) {
        b->o[0][i] = x[i];
        b->o[1][i] = y[i];
        b->o[2][i] = z[i];
        b->o[3][i] = w;
    }
}

static void st_src_normal(const tg_plan *p, tg_block *b, size_t n)
{
    st_src_vec(p, b, n, b->cx, b->cy, b->cz);
}

static void st_src_position(const tg_plan *p, tg_block *b, size_t n)
{
    st_src_vec(p, b, n, b->px, b->py, b->pz);
}

static void st_src_reflect(const tg_plan *p, tg_block *b, size_t n)
{
    st_src_vec(p, b, n, b->rx, b->ry, b->rz);
}

/* The DirectX 7 SDK sample's mapping, as in ApplySphereMapToObject():
 *   tu = 0.5f * (1.0f + (nx*m11 + ny*m21 + nz*m31));
 *   tv = 0.5f * (1.0f - (nx*m12 + ny*m22 + nz*m32));  with m = the 3x3 of World*View. */
static inline void tg_sdk_uv(const float *m, float nx, float ny, float nz, float *tu, float *tv)
{
    *tu = 0.5f * (1.0f + (((nx * m[0]) + (ny * m[4])) + (nz * m[8])));
    *tv = 0.5f * (1.0f - (((nx * m[1]) + (ny * m[5])) + (nz * m[9])));
}

/* The same mapping from the halved matrix h = 0.5*m (TG_TCI_SDK_SPHEREMAP):
 *   tu = (((nx*h11) + (ny*h21)) + (nz*h31)) + 0.5;  tv = 0.5 - (((nx*h12) + (ny*h22)) + (nz*h32)) */
static inline void tg_sdk_uv_half(const float *h, float nx, float ny, float nz, float *tu,
                                  float *tv)
{
    *tu = (((nx * h[0]) + (ny * h[4])) + (nz * h[8])) + 0.5f;
    *tv = 0.5f - (((nx * h[1]) + (ny * h[5])) + (nz * h[9]));
}

static void st_sdk(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->sdk_half;
    for (size_t i = 0; i < n; i++) {
        tg_sdk_uv_half(m, b->nx[i], b->ny[i], b->nz[i], &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = 0.0f;
        b->o[3][i] = 1.0f;
    }
}

/* LEGACY: the published loop including its z-check, which is wrong (vertices do not face away;
 * polygons do) and costs a mispredicted branch. Skipped vertices keep their old output. */
static void st_sdk_legacy(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->wv[0];
    for (size_t i = 0; i < n; i++) {
        float nx = b->nx[i], ny = b->ny[i], nz = b->nz[i];
        if (((nx * m[2]) + (ny * m[6])) + (nz * m[10]) > 0.0f) {
            b->skip[i] = 1;
            continue;
        }
        b->skip[i] = 0;
        tg_sdk_uv(m, nx, ny, nz, &b->o[0][i], &b->o[1][i]);
        b->o[2][i] = 0.0f;
        b->o[3][i] = 1.0f;
    }
}

static void st_gl_coords(const tg_plan *p, tg_block *b, size_t n)
{
    for (int c = 0; c < 4; c++) {
        const float *pl = p->planes[c];
        float *o = b->o[c];
        switch (p->gl_mode[c]) {
        case TG_GL_NONE:
            for (size_t i = 0; i < n; i++)
                o[i] = b->t[c][i];
            break;
        case TG_GL_OBJECT_LINEAR:
            for (size_t i = 0; i < n; i++)
                o[i] = ((b->x[i] * pl[0]) + (b->y[i] * pl[1])) + ((b->z[i] * pl[2]) + pl[3]);
            break;
        case TG_GL_EYE_LINEAR:
            for (size_t i = 0; i < n; i++)
                o[i] = ((b->px[i] * pl[0]) + (b->py[i] * pl[1])) +
                       ((b->pz[i] * pl[2]) + (b->pw[i] * pl[3]));
            break;
        case TG_GL_SPHERE_MAP:
            break; /* written by TG_ST_SPHERE_GL */
        case TG_GL_NORMAL_MAP: {
            const float *src = c == 0 ? b->cx : c == 1 ? b->cy : b->cz;
            for (size_t i = 0; i < n; i++)
                o[i] = src[i];
            break;
        }
        case TG_GL_REFLECTION_MAP: {
            const float *src = c == 0 ? b->rx : c == 1 ? b->ry : b->rz;
            for (size_t i = 0; i < n; i++)
                o[i] = src[i];
            break;
        }
        default:
            break;
        }
    }
}

static void st_texmat(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->tex;
    uint32_t k = p->tex_outputs;
    for (size_t i = 0; i < n; i++) {
        float v0 = b->o[0][i], v1 = b->o[1][i], v2 = b->o[2][i], v3 = b->o[3][i];
        for (uint32_t c = 0; c < 4; c++)
            b->o[c][i] =
                c < k ? ((v0 * m[c]) + (v1 * m[4 + c])) + ((v2 * m[8 + c]) + (v3 * m[12 + c]))
                      : 0.0f;
    }
}

static void st_project(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->project_count;
    for (size_t i = 0; i < n; i++) {
        float q = b->o[k - 1][i];
        if (p->project_keep) {
            b->o[3][i] = q;
            continue;
        }
        /* a zero divisor samples (0, 0) (Windows): the divided components are 0 */
        for (uint32_t c = 0; c + 1 < k; c++)
            b->o[c][i] = q == 0.0f ? 0.0f : b->o[c][i] / q;
        b->o[k - 1][i] = 1.0f;
        b->o[3][i] = 1.0f;
    }
}

/* Fused: the SDK mapping straight over caller SoA memory. */
static void fused_sdk(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                      int stream)
{
    (void)stream; /* portable C: normal stores only */
    const float *m = p->sdk_half;
    float pad[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    for (size_t i = 0; i < n; i++) {
        tg_sdk_uv_half(m, in->nx[i], in->ny[i], in->nz[i], &pad[0], &pad[1]);
        for (uint32_t c = 0; c < out->count; c++)
            out->c[c][i] = pad[c];
    }
}

/* LEGACY: ApplySphereMapToObject() as published, over SoA: a real branch per vertex. */
static void fused_sdk_legacy(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                             int stream)
{
    (void)stream;
    const float *m = p->wv[0];
    float pad[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    for (size_t i = 0; i < n; i++) {
        float nx = in->nx[i], ny = in->ny[i], nz = in->nz[i];
        /* Check the z-component, to skip any vertices that face backwards */
        if (((nx * m[2]) + (ny * m[6])) + (nz * m[10]) > 0.0f)
            continue;
        tg_sdk_uv(m, nx, ny, nz, &pad[0], &pad[1]);
        for (uint32_t c = 0; c < out->count; c++)
            out->c[c][i] = pad[c];
    }
}

static void copy_in(float *dst, const float *src, size_t m)
{
    memcpy(dst, src, m * sizeof(float));
    for (size_t i = m; i % TG_LANES; i++)
        dst[i] = 0.0f;
}

static void copy_out(float *dst, const float *src, size_t m)
{
    memcpy(dst, src, m * sizeof(float));
}

#define TG_REF_STAGES                                                                              \
    .copy_in = copy_in, .copy_out = copy_out,                                                      \
    .stage = {                                                                                     \
        [TG_ST_POSITION] = st_position,                                                            \
        [TG_ST_NORMAL] = st_normal,                                                                \
        [TG_ST_BLEND_POSITION] = st_blend_position,                                                \
        [TG_ST_BLEND_NORMAL] = st_blend_normal,                                                    \
        [TG_ST_DIVIDE_W] = st_divide_w,                                                            \
        [TG_ST_NORMALIZE] = st_normalize,                                                          \
        [TG_ST_RESCALE] = st_rescale,                                                              \
        [TG_ST_EYE] = st_eye,                                                                      \
        [TG_ST_REFLECT] = st_reflect,                                                              \
        [TG_ST_REFLECT_MINUS_Z] = st_reflect_minus_z,                                              \
        [TG_ST_REFLECT_DOC] = st_reflect_doc,                                                      \
        [TG_ST_SPHERE_GL] = st_sphere_gl,                                                          \
        [TG_ST_SPHERE_LH] = st_sphere_lh,                                                          \
        [TG_ST_SPHERE_GL_LOCAL] = st_sphere_gl_local,                                              \
        [TG_ST_SPHERE_LH_LOCAL] = st_sphere_lh_local,                                              \
        [TG_ST_SRC_TEX] = st_src_tex,                                                              \
        [TG_ST_SRC_NORMAL] = st_src_normal,                                                        \
        [TG_ST_SRC_POSITION] = st_src_position,                                                    \
        [TG_ST_SRC_REFLECT] = st_src_reflect,                                                      \
        [TG_ST_SDK] = st_sdk,                                                                      \
        [TG_ST_SDK_LEGACY] = st_sdk_legacy,                                                        \
        [TG_ST_GL_COORDS] = st_gl_coords,                                                          \
        [TG_ST_TEXMAT] = st_texmat,                                                                \
        [TG_ST_PROJECT] = st_project,                                                              \
    }

const tg_kernels tg_kernels_scalar = {TG_REF_STAGES,
                                      .fused = {
                                          [TG_FUSED_SDK] = fused_sdk,
                                          [TG_FUSED_SDK_LEGACY] = fused_sdk_legacy,
                                      }};

/* The precise tier: precise_scalar.c's kernel (its stage entries, never run, are the exact
 * tier's). */
const tg_kernels tg_kernels_scalar_precise = {
    TG_REF_STAGES, .whole = tg_precise_scalar_precise,
    .fused = {[TG_FUSED_PIPE] = tg_precise_soa_scalar_precise}};

const char *const tg_stage_names[TG_ST_COUNT_] = {
    [TG_ST_POSITION] = "transform-position",
    [TG_ST_NORMAL] = "transform-normal",
    [TG_ST_BLEND_POSITION] = "blend-position",
    [TG_ST_BLEND_NORMAL] = "blend-normal",
    [TG_ST_DIVIDE_W] = "divide-w",
    [TG_ST_NORMALIZE] = "normalize",
    [TG_ST_RESCALE] = "rescale-normal",
    [TG_ST_EYE] = "eye-vector",
    [TG_ST_REFLECT] = "reflect-local",
    [TG_ST_REFLECT_MINUS_Z] = "reflect-nonlocal",
    [TG_ST_REFLECT_DOC] = "reflect-nonlocal-doc",
    [TG_ST_SPHERE_GL] = "spheremap-gl",
    [TG_ST_SPHERE_LH] = "spheremap-lh",
    [TG_ST_SPHERE_GL_LOCAL] = "eye-reflect-spheremap-gl",
    [TG_ST_SPHERE_LH_LOCAL] = "eye-reflect-spheremap-lh",
    [TG_ST_SRC_TEX] = "passthru",
    [TG_ST_SRC_NORMAL] = "camera-normal",
    [TG_ST_SRC_POSITION] = "camera-position",
    [TG_ST_SRC_REFLECT] = "camera-reflection",
    [TG_ST_SDK] = "sdk-spheremap",
    [TG_ST_SDK_LEGACY] = "LEGACY-sdk-spheremap-zcheck",
    [TG_ST_GL_COORDS] = "gl-coords",
    [TG_ST_TEXMAT] = "texture-matrix",
    [TG_ST_PROJECT] = "project",
};
