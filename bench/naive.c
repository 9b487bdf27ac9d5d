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
