/* naive.c - what a user would write instead of calling texgen: the plain loops, compiled in
 * their own object with gcc -O3 -march=native -fno-math-errno -ffp-contract=fast (the flags a
 * performance-minded user gives gcc; -ffp-contract=fast is GCC's own default outside ISO C
 * mode, so FMAs are allowed as in any gnu17 build). Auto-vectorized where gcc can.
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
