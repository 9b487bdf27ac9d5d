/* naive.c - what a user would write instead of calling texgen: the plain loops, compiled in
 * their own object with gcc -O3 -march=native -fno-math-errno -ffp-contract=fast (the flags a
 * performance-minded user gives gcc; -ffp-contract=fast is GCC's own default outside ISO C
 * mode, so FMAs are allowed as in any gnu17 build). Auto-vectorized where gcc can. First the
 * SDK loop, the GL sphere map and the two loops in Mesa's float order; then one loop per sweep
 * mode (bench_naive_args), each checked against texgen's exact tier by the harness
 * (bench_naive_check) before it is timed.
 *
 * Matrices use texgen's memory convention: out[c] = sum_r in[r] * m[4r + c] (D3D row vectors,
 * or glLoadMatrixf order read as GL's column vectors: the same arithmetic). */
#include <math.h>
#include <stddef.h>

#include "bench.h"

/* The DirectX 7 SDK sample's mapping (ApplySphereMapToObject) without the z-check. */
void naive_sdk(const float *m, const float *restrict nx, const float *restrict ny,
               const float *restrict nz, float *restrict tu, float *restrict tv, size_t n)
{
    const float m11 = m[0], m21 = m[4], m31 = m[8];
    const float m12 = m[1], m22 = m[5], m32 = m[9];
    for (size_t i = 0; i < n; i++) {
        tu[i] = 0.5f * (1.0f + (nx[i] * m11 + ny[i] * m21 + nz[i] * m31));
        tv[i] = 0.5f * (1.0f - (nx[i] * m12 + ny[i] * m22 + nz[i] * m32));
    }
}

/* The same loop as published, z-check included (gcc may if-convert it into masked stores). */
void naive_sdk_legacy(const float *m, const float *restrict nx, const float *restrict ny,
                      const float *restrict nz, float *restrict tu, float *restrict tv, size_t n)
{
    const float m11 = m[0], m21 = m[4], m31 = m[8];
    const float m12 = m[1], m22 = m[5], m32 = m[9];
    const float m13 = m[2], m23 = m[6], m33 = m[10];
    for (size_t i = 0; i < n; i++) {
        float x = nx[i], y = ny[i], z = nz[i];
        if (x * m13 + y * m23 + z * m33 > 0.0f)
            continue;
        tu[i] = 0.5f * (1.0f + (x * m11 + y * m21 + z * m31));
        tv[i] = 0.5f * (1.0f - (x * m12 + y * m22 + z * m32));
    }
}

/* GL_SPHERE_MAP with the local viewer, straight from the spec: P = MV p, u = P / |P|,
 * N = (MV^-1)^T n (precomputed nm, no GL_NORMALIZE), r = u - 2 (N.u) N,
 * m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), s = rx/m + 1/2, t = ry/m + 1/2. */
void naive_gl_sphere(const float *mv, const float *nm, const float *restrict x,
                     const float *restrict y, const float *restrict z, const float *restrict nx,
                     const float *restrict ny, const float *restrict nz, float *restrict s,
                     float *restrict t, size_t n)
{
    const float a0 = mv[0], a1 = mv[1], a2 = mv[2], b0 = mv[4], b1 = mv[5], b2 = mv[6];
    const float c0 = mv[8], c1 = mv[9], c2 = mv[10], d0 = mv[12], d1 = mv[13], d2 = mv[14];
    const float n0 = nm[0], n1 = nm[1], n2 = nm[2], n3 = nm[3], n4 = nm[4], n5 = nm[5];
    const float n6 = nm[6], n7 = nm[7], n8 = nm[8];
    for (size_t i = 0; i < n; i++) {
        float px = x[i] * a0 + y[i] * b0 + z[i] * c0 + d0;
        float py = x[i] * a1 + y[i] * b1 + z[i] * c1 + d1;
        float pz = x[i] * a2 + y[i] * b2 + z[i] * c2 + d2;
        float il = 1.0f / sqrtf(px * px + py * py + pz * pz);
        float ux = px * il, uy = py * il, uz = pz * il;
        float ex = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;
        float ey = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;
        float ez = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;
        float d = ex * ux + ey * uy + ez * uz;
        float rx = ux - 2.0f * d * ex, ry = uy - 2.0f * d * ey, rz = uz - 2.0f * d * ez;
        float mm = 2.0f * sqrtf(rx * rx + ry * ry + (rz + 1.0f) * (rz + 1.0f));
        s[i] = rx / mm + 0.5f;
        t[i] = ry / mm + 0.5f;
    }
}

/* Mesa's float order of operations (tests/mesa_order.h's formula, written again here as a user
 * would write it): all in float, every operation rounded, no FMA. The object is compiled with
 * -ffp-contract=fast, which would fuse a product into the add after it and so change that
 * order; these two functions turn contraction off for themselves (GCC's optimize attribute),
 * and keep the rest of the object's flags (-O3 -march=native, auto-vectorized: gcc keeps the
 * order of float operations when it vectorizes). eye_c = (((x m[c]) + (y m[4+c])) + (z m[8+c]))
 * + m[12+c]; N_c = ((nz nm[6+c]) + (ny nm[3+c])) + (nx nm[c]) (no GL_NORMALIZE); every 3-dot
 * summed z, y, x; u = eye (1/sqrt(eye.eye)); t = 2 (N.u); r = u - t N. */
#define MESA_ORDER __attribute__((optimize("fp-contract=off")))

MESA_ORDER void naive_gl_reflection_mesa(const float *mv, const float *nm,
                                         const float *restrict x, const float *restrict y,
                                         const float *restrict z, const float *restrict nx,
                                         const float *restrict ny, const float *restrict nz,
                                         float *restrict rx, float *restrict ry,
                                         float *restrict rz, size_t n)
{
    const float a0 = mv[0], a1 = mv[1], a2 = mv[2], b0 = mv[4], b1 = mv[5], b2 = mv[6];
    const float c0 = mv[8], c1 = mv[9], c2 = mv[10], d0 = mv[12], d1 = mv[13], d2 = mv[14];
    const float n0 = nm[0], n1 = nm[1], n2 = nm[2], n3 = nm[3], n4 = nm[4], n5 = nm[5];
    const float n6 = nm[6], n7 = nm[7], n8 = nm[8];
    for (size_t i = 0; i < n; i++) {
        float ex = ((x[i] * a0 + y[i] * b0) + z[i] * c0) + d0;
        float ey = ((x[i] * a1 + y[i] * b1) + z[i] * c1) + d1;
        float ez = ((x[i] * a2 + y[i] * b2) + z[i] * c2) + d2;
        float Nx = (nz[i] * n6 + ny[i] * n3) + nx[i] * n0;
        float Ny = (nz[i] * n7 + ny[i] * n4) + nx[i] * n1;
        float Nz = (nz[i] * n8 + ny[i] * n5) + nx[i] * n2;
        float il = 1.0f / sqrtf((ez * ez + ey * ey) + ex * ex);
        float ux = ex * il, uy = ey * il, uz = ez * il;
        float t = 2.0f * ((Nz * uz + Ny * uy) + Nx * ux);
        rx[i] = ux - t * Nx;
        ry[i] = uy - t * Ny;
        rz[i] = uz - t * Nz;
    }
}

/* GL_SPHERE_MAP in that order: v = (rx, ry, (1 - t Nz) + uz), s = rx (0.5/sqrt(v.v)) + 0.5,
 * t likewise. */
MESA_ORDER void naive_gl_sphere_mesa(const float *mv, const float *nm, const float *restrict x,
                                     const float *restrict y, const float *restrict z,
                                     const float *restrict nx, const float *restrict ny,
                                     const float *restrict nz, float *restrict s,
                                     float *restrict t, size_t n)
{
    const float a0 = mv[0], a1 = mv[1], a2 = mv[2], b0 = mv[4], b1 = mv[5], b2 = mv[6];
    const float c0 = mv[8], c1 = mv[9], c2 = mv[10], d0 = mv[12], d1 = mv[13], d2 = mv[14];
    const float n0 = nm[0], n1 = nm[1], n2 = nm[2], n3 = nm[3], n4 = nm[4], n5 = nm[5];
    const float n6 = nm[6], n7 = nm[7], n8 = nm[8];
    for (size_t i = 0; i < n; i++) {
        float ex = ((x[i] * a0 + y[i] * b0) + z[i] * c0) + d0;
        float ey = ((x[i] * a1 + y[i] * b1) + z[i] * c1) + d1;
        float ez = ((x[i] * a2 + y[i] * b2) + z[i] * c2) + d2;
        float Nx = (nz[i] * n6 + ny[i] * n3) + nx[i] * n0;
        float Ny = (nz[i] * n7 + ny[i] * n4) + nx[i] * n1;
        float Nz = (nz[i] * n8 + ny[i] * n5) + nx[i] * n2;
        float il = 1.0f / sqrtf((ez * ez + ey * ey) + ex * ex);
        float ux = ex * il, uy = ey * il, uz = ez * il;
        float tt = 2.0f * ((Nz * uz + Ny * uy) + Nx * ux);
        float vx = ux - tt * Nx, vy = uy - tt * Ny, vz = (1.0f - tt * Nz) + uz;
        float m = 0.5f / sqrtf((vz * vz + vy * vy) + vx * vx);
        s[i] = vx * m + 0.5f;
        t[i] = vy * m + 0.5f;
    }
}

/* ---------------------------------------------------------------------------------------------
 * One loop per sweep mode, each written from the formula texgen.h documents for it ("What is
 * computed, per vertex"), as a user who needs that mode and nothing else would write it: a
 * function of restrict-qualified array parameters (gcc vectorizes a loop over them; restrict
 * on local copies of pointers read from a struct would not tell it that the arrays are
 * disjoint), the matrices' entries loaded into locals, one pass over the vertices, the
 * products with the padding's constant 1 and 0 written out by hand (u * m + 1 * m' is written
 * u * m + m'), nothing else specialised to the bench's matrices. Normalizations are
 * 1 / sqrtf(...) times the vector (gcc -fno-math-errno keeps sqrt and division IEEE without
 * -ffast-math); no guards for zero vectors, which the bench's data does not have. Camera-space
 * vectors: D3D P = p * WV, N = n * NM (a->m, a->nm); GL P = MV p, N = NM n, the same
 * arithmetic on the same memory order. Each naive_<mode>(args, n) passes its arguments to its
 * loop, loop_<mode>, which is kept out of line (a user's loop is a function of its own).
 */
#define LOOP static __attribute__((noinline)) void
#define CF const float *restrict
#define OF float *restrict

/* The matrix entries: position m[4r + c], normal nm[3r + c] */
#define LOAD_M(m)                                                                              \
    const float a0 = (m)[0], a1 = (m)[1], a2 = (m)[2], b0 = (m)[4], b1 = (m)[5], b2 = (m)[6];  \
    const float c0 = (m)[8], c1 = (m)[9], c2 = (m)[10], d0 = (m)[12], d1 = (m)[13],           \
                d2 = (m)[14]
#define LOAD_NM(nm)                                                                            \
    const float n0 = (nm)[0], n1 = (nm)[1], n2 = (nm)[2], n3 = (nm)[3], n4 = (nm)[4];          \
    const float n5 = (nm)[5], n6 = (nm)[6], n7 = (nm)[7], n8 = (nm)[8]
/* A texture matrix's first three columns, rows 0..3: t[4r + c] as tRC */
#define LOAD_T3(t)                                                                             \
    const float t00 = (t)[0], t01 = (t)[1], t02 = (t)[2], t10 = (t)[4], t11 = (t)[5];          \
    const float t12 = (t)[6], t20 = (t)[8], t21 = (t)[9], t22 = (t)[10], t30 = (t)[12];        \
    const float t31 = (t)[13], t32 = (t)[14]

/* The local viewer's camera-space reflection vector with NORMALIZENORMALS, for vertex i:
 * P = p * WV, I = normalize(P.xyz), N = normalize(n * NM) (ex, ey, ez), R = I - 2 (N.I) N
 * (rx, ry, rz) (texgen.h, step 3) */
#define REFLECT_LOCAL(i)                                                                       \
    float px = x[i] * a0 + y[i] * b0 + z[i] * c0 + d0;                                         \
    float py = x[i] * a1 + y[i] * b1 + z[i] * c1 + d1;                                         \
    float pz = x[i] * a2 + y[i] * b2 + z[i] * c2 + d2;                                         \
    float ip = 1.0f / sqrtf(px * px + py * py + pz * pz);                                      \
    float ix = px * ip, iy = py * ip, iz = pz * ip;                                            \
    float ex = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;                                           \
    float ey = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;                                           \
    float ez = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;                                           \
    float il = 1.0f / sqrtf(ex * ex + ey * ey + ez * ez);                                      \
    ex *= il, ey *= il, ez *= il;                                                              \
    float dd = 2.0f * (ex * ix + ey * iy + ez * iz);                                           \
    float rx = ix - dd * ex, ry = iy - dd * ey, rz = iz - dd * ez

#define A_POS a->x, a->y, a->z
#define A_NRM a->nx, a->ny, a->nz

void naive_args_sdk(const bench_naive_args *a, size_t n)
{
    naive_sdk(a->m, A_NRM, a->out[0], a->out[1], n);
}

void naive_args_sdk_legacy(const bench_naive_args *a, size_t n)
{
    naive_sdk_legacy(a->m, A_NRM, a->out[0], a->out[1], n);
}

void naive_args_gl_sphere(const bench_naive_args *a, size_t n)
{
    naive_gl_sphere(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], n);
}

void naive_args_gl_sphere_mesa(const bench_naive_args *a, size_t n)
{
    naive_gl_sphere_mesa(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], n);
}

void naive_args_gl_reflection_mesa(const bench_naive_args *a, size_t n)
{
    naive_gl_reflection_mesa(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* PASSTHRU, no texture matrix: (u, v) copied */
LOOP loop_d3d_passthru(CF u, CF v, OF s, OF t, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        s[i] = u[i];
        t[i] = v[i];
    }
}

void naive_d3d_passthru(const bench_naive_args *a, size_t n)
{
    loop_d3d_passthru(a->t[0], a->t[1], a->out[0], a->out[1], n);
}

/* CAMERASPACENORMAL with NORMALIZENORMALS: N = normalize(n * NM) */
LOOP loop_d3d_normal(const float *nm, CF nx, CF ny, CF nz, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        float ex = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;
        float ey = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;
        float ez = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;
        float il = 1.0f / sqrtf(ex * ex + ey * ey + ez * ez);
        o0[i] = ex * il;
        o1[i] = ey * il;
        o2[i] = ez * il;
    }
}

void naive_d3d_normal(const bench_naive_args *a, size_t n)
{
    loop_d3d_normal(a->nm, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* CAMERASPACEPOSITION: P.xyz = p * WV */
LOOP loop_d3d_position(const float *m, CF x, CF y, CF z, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_M(m);
    for (size_t i = 0; i < n; i++) {
        o0[i] = x[i] * a0 + y[i] * b0 + z[i] * c0 + d0;
        o1[i] = x[i] * a1 + y[i] * b1 + z[i] * c1 + d1;
        o2[i] = x[i] * a2 + y[i] * b2 + z[i] * c2 + d2;
    }
}

void naive_d3d_position(const bench_naive_args *a, size_t n)
{
    loop_d3d_position(a->m, A_POS, a->out[0], a->out[1], a->out[2], n);
}

/* CAMERASPACEREFLECTIONVECTOR, local viewer, NORMALIZENORMALS */
LOOP loop_d3d_reflect_local(const float *m, const float *nm, CF x, CF y, CF z, CF nx, CF ny,
                            CF nz, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        REFLECT_LOCAL(i);
        o0[i] = rx;
        o1[i] = ry;
        o2[i] = rz;
    }
}

void naive_d3d_reflect_local(const bench_naive_args *a, size_t n)
{
    loop_d3d_reflect_local(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* The non-local viewer (texgen's default policy, the viewer at -z infinity, I = (0,0,1)):
 * R = (-2 Nz Nx, -2 Nz Ny, 1 - 2 Nz^2), N normalized */
LOOP loop_d3d_reflect_nonlocal(const float *nm, CF nx, CF ny, CF nz, OF o0, OF o1, OF o2,
                               size_t n)
{
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        float ex = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;
        float ey = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;
        float ez = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;
        float il = 1.0f / sqrtf(ex * ex + ey * ey + ez * ez);
        ex *= il, ey *= il, ez *= il;
        o0[i] = -2.0f * ez * ex;
        o1[i] = -2.0f * ez * ey;
        o2[i] = 1.0f - 2.0f * ez * ez;
    }
}

void naive_d3d_reflect_nonlocal(const bench_naive_args *a, size_t n)
{
    loop_d3d_reflect_nonlocal(a->nm, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* D3D9 SPHEREMAP, texgen's default (LH mirror): R' = normalize(Rx, Ry, Rz - 1),
 * u = 0.5 R'x + 0.5, v = 0.5 R'y + 0.5 (R as for the local reflection vector) */
LOOP loop_d3d_sphere_lh(const float *m, const float *nm, CF x, CF y, CF z, CF nx, CF ny, CF nz,
                        OF s, OF t, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        REFLECT_LOCAL(i);
        float qz = rz - 1.0f;
        float iq = 1.0f / sqrtf(rx * rx + ry * ry + qz * qz);
        s[i] = 0.5f * (rx * iq) + 0.5f;
        t[i] = 0.5f * (ry * iq) + 0.5f;
    }
}

void naive_d3d_sphere_lh(const bench_naive_args *a, size_t n)
{
    loop_d3d_sphere_lh(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], n);
}

/* SPHEREMAP, the GL formula verbatim: m = 2 |R + (0,0,1)|, u = Rx/m + 0.5, v = Ry/m + 0.5 */
LOOP loop_d3d_sphere_glv(const float *m, const float *nm, CF x, CF y, CF z, CF nx, CF ny,
                         CF nz, OF s, OF t, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        REFLECT_LOCAL(i);
        float mm = 2.0f * sqrtf(rx * rx + ry * ry + (rz + 1.0f) * (rz + 1.0f));
        s[i] = rx / mm + 0.5f;
        t[i] = ry / mm + 0.5f;
    }
}

void naive_d3d_sphere_glv(const bench_naive_args *a, size_t n)
{
    loop_d3d_sphere_glv(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], n);
}

/* The article's path: the normal as a 3-component texcoord (u, v, w, 1) times the texture
 * matrix, COUNT2: out[c] = u T[c] + v T[4+c] + w T[8+c] + T[12+c] */
LOOP loop_d3d_texmat_sdk(const float *tm, CF u, CF v, CF w, OF s, OF t, size_t n)
{
    LOAD_T3(tm);
    (void)t02, (void)t12, (void)t22, (void)t32;
    for (size_t i = 0; i < n; i++) {
        s[i] = u[i] * t00 + v[i] * t10 + w[i] * t20 + t30;
        t[i] = u[i] * t01 + v[i] * t11 + w[i] * t21 + t31;
    }
}

void naive_d3d_texmat_sdk(const bench_naive_args *a, size_t n)
{
    loop_d3d_texmat_sdk(a->tex[0], a->t[0], a->t[1], a->t[2], a->out[0], a->out[1], n);
}

/* GL_REFLECTION_MAP from the spec (no GL_NORMALIZE): u = normalize(P.xyz), N = NM n,
 * r = u - 2 (N.u) N */
LOOP loop_gl_reflection(const float *m, const float *nm, CF x, CF y, CF z, CF nx, CF ny, CF nz,
                        OF o0, OF o1, OF o2, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        float px = x[i] * a0 + y[i] * b0 + z[i] * c0 + d0;
        float py = x[i] * a1 + y[i] * b1 + z[i] * c1 + d1;
        float pz = x[i] * a2 + y[i] * b2 + z[i] * c2 + d2;
        float ip = 1.0f / sqrtf(px * px + py * py + pz * pz);
        float ux = px * ip, uy = py * ip, uz = pz * ip;
        float ex = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;
        float ey = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;
        float ez = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;
        float dd = 2.0f * (ex * ux + ey * uy + ez * uz);
        o0[i] = ux - dd * ex;
        o1[i] = uy - dd * ey;
        o2[i] = uz - dd * ez;
    }
}

void naive_gl_reflection(const bench_naive_args *a, size_t n)
{
    loop_gl_reflection(a->m, a->nm, A_POS, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* GL_NORMAL_MAP (no GL_NORMALIZE): N = NM n */
LOOP loop_gl_normal(const float *nm, CF nx, CF ny, CF nz, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_NM(nm);
    for (size_t i = 0; i < n; i++) {
        o0[i] = nx[i] * n0 + ny[i] * n3 + nz[i] * n6;
        o1[i] = nx[i] * n1 + ny[i] * n4 + nz[i] * n7;
        o2[i] = nx[i] * n2 + ny[i] * n5 + nz[i] * n8;
    }
}

void naive_gl_normal(const bench_naive_args *a, size_t n)
{
    loop_gl_normal(a->nm, A_NRM, a->out[0], a->out[1], a->out[2], n);
}

/* Texture animation: PASSTHRU (u, v) padded (u, v, 1, 0) times a COUNT2 matrix:
 * out[c] = u T[c] + v T[4+c] + T[8+c] */
LOOP loop_d3d_passthru_tm2(const float *tm, CF u, CF v, OF s, OF t, size_t n)
{
    const float t00 = tm[0], t01 = tm[1], t10 = tm[4], t11 = tm[5], t20 = tm[8], t21 = tm[9];
    for (size_t i = 0; i < n; i++) {
        s[i] = u[i] * t00 + v[i] * t10 + t20;
        t[i] = u[i] * t01 + v[i] * t11 + t21;
    }
}

void naive_d3d_passthru_tm2(const bench_naive_args *a, size_t n)
{
    loop_d3d_passthru_tm2(a->tex[0], a->t[0], a->t[1], a->out[0], a->out[1], n);
}

/* PASSTHRU (u, v, w) padded (u, v, w, 1) times a COUNT3 matrix:
 * out[c] = u T[c] + v T[4+c] + w T[8+c] + T[12+c] */
LOOP loop_d3d_passthru_tm3(const float *tm, CF u, CF v, CF w, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_T3(tm);
    for (size_t i = 0; i < n; i++) {
        o0[i] = u[i] * t00 + v[i] * t10 + w[i] * t20 + t30;
        o1[i] = u[i] * t01 + v[i] * t11 + w[i] * t21 + t31;
        o2[i] = u[i] * t02 + v[i] * t12 + w[i] * t22 + t32;
    }
}

void naive_d3d_passthru_tm3(const bench_naive_args *a, size_t n)
{
    loop_d3d_passthru_tm3(a->tex[0], a->t[0], a->t[1], a->t[2], a->out[0], a->out[1], a->out[2],
                          n);
}

/* The cube map: the local viewer's reflection vector (R, 1) times a COUNT3 matrix */
LOOP loop_d3d_reflect_tm3(const float *m, const float *nm, const float *tm, CF x, CF y, CF z,
                          CF nx, CF ny, CF nz, OF o0, OF o1, OF o2, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    LOAD_T3(tm);
    for (size_t i = 0; i < n; i++) {
        REFLECT_LOCAL(i);
        o0[i] = rx * t00 + ry * t10 + rz * t20 + t30;
        o1[i] = rx * t01 + ry * t11 + rz * t21 + t31;
        o2[i] = rx * t02 + ry * t12 + rz * t22 + t32;
    }
}

void naive_d3d_reflect_tm3(const bench_naive_args *a, size_t n)
{
    loop_d3d_reflect_tm3(a->m, a->nm, a->tex[0], A_POS, A_NRM, a->out[0], a->out[1], a->out[2],
                         n);
}

/* The four planes' coefficients: p[c][k] as pCK */
#define LOAD_PLANES(p)                                                                         \
    const float s0 = (p)[0][0], s1 = (p)[0][1], s2 = (p)[0][2], s3 = (p)[0][3];                \
    const float q0 = (p)[1][0], q1 = (p)[1][1], q2 = (p)[1][2], q3 = (p)[1][3];                \
    const float r0 = (p)[2][0], r1 = (p)[2][1], r2 = (p)[2][2], r3 = (p)[2][3];                \
    const float w0 = (p)[3][0], w1 = (p)[3][1], w2 = (p)[3][2], w3 = (p)[3][3]

/* GL_OBJECT_LINEAR on S, T, R, Q: out[c] = plane[c] . (x, y, z, 1) */
LOOP loop_gl_object_linear(const float (*p)[4], CF x, CF y, CF z, OF o0, OF o1, OF o2, OF o3,
                           size_t n)
{
    LOAD_PLANES(p);
    for (size_t i = 0; i < n; i++) {
        o0[i] = s0 * x[i] + s1 * y[i] + s2 * z[i] + s3;
        o1[i] = q0 * x[i] + q1 * y[i] + q2 * z[i] + q3;
        o2[i] = r0 * x[i] + r1 * y[i] + r2 * z[i] + r3;
        o3[i] = w0 * x[i] + w1 * y[i] + w2 * z[i] + w3;
    }
}

void naive_gl_object_linear(const bench_naive_args *a, size_t n)
{
    loop_gl_object_linear((const float(*)[4])a->plane, A_POS, a->out[0], a->out[1], a->out[2],
                          a->out[3], n);
}

/* GL_EYE_LINEAR on S, T, R, Q: P = MV p (all four components, w not divided out),
 * out[c] = eye_plane[c] . P */
LOOP loop_gl_eye_linear(const float *m, const float (*p)[4], CF x, CF y, CF z, OF o0, OF o1,
                        OF o2, OF o3, size_t n)
{
    LOAD_M(m);
    const float a3 = m[3], b3 = m[7], c3 = m[11], d3 = m[15];
    LOAD_PLANES(p);
    for (size_t i = 0; i < n; i++) {
        float px = x[i] * a0 + y[i] * b0 + z[i] * c0 + d0;
        float py = x[i] * a1 + y[i] * b1 + z[i] * c1 + d1;
        float pz = x[i] * a2 + y[i] * b2 + z[i] * c2 + d2;
        float pw = x[i] * a3 + y[i] * b3 + z[i] * c3 + d3;
        o0[i] = s0 * px + s1 * py + s2 * pz + s3 * pw;
        o1[i] = q0 * px + q1 * py + q2 * pz + q3 * pw;
        o2[i] = r0 * px + r1 * py + r2 * pz + r3 * pw;
        o3[i] = w0 * px + w1 * py + w2 * pz + w3 * pw;
    }
}

void naive_gl_eye_linear(const bench_naive_args *a, size_t n)
{
    loop_gl_eye_linear(a->m, (const float(*)[4])a->plane, A_POS, a->out[0], a->out[1],
                       a->out[2], a->out[3], n);
}

/* Mix (a) in one loop: stage 0 the texture animation of (u, v) (COUNT2), stage 1 the cube map
 * (the local viewer's reflection vector, NORMALIZENORMALS, times a COUNT3 matrix). */
LOOP loop_mix2(const float *m, const float *nm, const float *tm0, const float *tm1, CF x, CF y,
               CF z, CF nx, CF ny, CF nz, CF u, CF v, OF o0, OF o1, OF o2, OF o3, OF o4,
               size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    const float k00 = tm0[0], k01 = tm0[1], k10 = tm0[4], k11 = tm0[5], k20 = tm0[8];
    const float k21 = tm0[9];
    LOAD_T3(tm1);
    for (size_t i = 0; i < n; i++) {
        o0[i] = u[i] * k00 + v[i] * k10 + k20;
        o1[i] = u[i] * k01 + v[i] * k11 + k21;
        REFLECT_LOCAL(i);
        o2[i] = rx * t00 + ry * t10 + rz * t20 + t30;
        o3[i] = rx * t01 + ry * t11 + rz * t21 + t31;
        o4[i] = rx * t02 + ry * t12 + rz * t22 + t32;
    }
}

void naive_mix2(const bench_naive_args *a, size_t n)
{
    float *const *o = a->out;
    loop_mix2(a->m, a->nm, a->tex[0], a->tex[1], A_POS, A_NRM, a->t[0], a->t[1], o[0], o[1],
              o[2], o[3], o[4], n);
}

/* Mix (b) in one loop: stage 0 (u, v) copied; stage 1 the normalized camera-space normal
 * (N, 1) times the article's matrix (COUNT2); stage 2 the cube map (R, 1) times a COUNT3
 * matrix; stage 3 the projected light map: (P, 1) times a COUNT4 matrix, components 0..2
 * divided by component 3 (PROJECTED, texgen's default DIVIDE; the bench's divisors are 7 or
 * more, so no guard for 0), component 3 written as 1. */
LOOP loop_mix4(const float *m, const float *nm, const float *tm1, const float *tm2,
               const float *tm3, CF x, CF y, CF z, CF nx, CF ny, CF nz, CF u, CF v, OF o0, OF o1,
               OF o2, OF o3, OF o4, OF o5, OF o6, OF o7, OF o8, OF o9, OF o10, size_t n)
{
    LOAD_M(m);
    LOAD_NM(nm);
    const float k00 = tm1[0], k01 = tm1[1], k10 = tm1[4], k11 = tm1[5], k20 = tm1[8];
    const float k21 = tm1[9], k30 = tm1[12], k31 = tm1[13];
    LOAD_T3(tm2);
    const float l00 = tm3[0], l01 = tm3[1], l02 = tm3[2], l03 = tm3[3], l10 = tm3[4];
    const float l11 = tm3[5], l12 = tm3[6], l13 = tm3[7], l20 = tm3[8], l21 = tm3[9];
    const float l22 = tm3[10], l23 = tm3[11], l30 = tm3[12], l31 = tm3[13], l32 = tm3[14];
    const float l33 = tm3[15];
    for (size_t i = 0; i < n; i++) {
        o0[i] = u[i];
        o1[i] = v[i];
        REFLECT_LOCAL(i);
        o2[i] = ex * k00 + ey * k10 + ez * k20 + k30;
        o3[i] = ex * k01 + ey * k11 + ez * k21 + k31;
        o4[i] = rx * t00 + ry * t10 + rz * t20 + t30;
        o5[i] = rx * t01 + ry * t11 + rz * t21 + t31;
        o6[i] = rx * t02 + ry * t12 + rz * t22 + t32;
        float ls = px * l00 + py * l10 + pz * l20 + l30;
        float lt = px * l01 + py * l11 + pz * l21 + l31;
        float lr = px * l02 + py * l12 + pz * l22 + l32;
        float lq = px * l03 + py * l13 + pz * l23 + l33;
        float iq = 1.0f / lq;
        o7[i] = ls * iq;
        o8[i] = lt * iq;
        o9[i] = lr * iq;
        o10[i] = 1.0f;
    }
}

void naive_mix4(const bench_naive_args *a, size_t n)
{
    float *const *o = a->out;
    loop_mix4(a->m, a->nm, a->tex[1], a->tex[2], a->tex[3], A_POS, A_NRM, a->t[0], a->t[1],
              o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8], o[9], o[10], n);
}
