/* patterns.c - z-sign patterns for the SDK loop's `if (nz' > 0) continue;` and the meshes.
 *
 * Synthetic patterns: unit normals with |nz| >= 0.05 and World*View a rotation about z, so the
 * camera-space z is exactly nz and its sign is set per vertex: front (nz' < 0, computed), back
 * (nz' > 0, skipped), sorted (the back half first), or random with P(back) = 50%, 10%, 1%. A
 * random pattern is drawn afresh for every pass (bench_pattern_next), so no predictor can learn
 * it; the best any predictor can do is to guess the majority, which mispredicts the minority:
 * min(p, 1-p) N branches (the realized minority count is used as the expected count).
 *
 * Meshes in draw order (no teapot: Newell's patch data is not available offline here, so a
 * torus and a lathe (a surface of revolution with a teapot-body profile) are generated). Each
 * pass looks at the mesh from a fresh random yaw at a fixed elevation (0, 45 or 90 degrees),
 * as a moving camera would. The expected count for a mesh is the number of sign changes along
 * the draw order: a predictor that follows runs mispredicts about once per change; one that
 * learns the mesh's periodic structure can do better, so this is not a lower bound. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"

static const char *const names[PAT_COUNT] = {
    "front", "back", "sorted", "rand50", "rand10", "rand1",
    "torus-e0", "torus-e45", "torus-e90", "lathe-e0", "lathe-e45", "lathe-e90",
};

const char *bench_pattern_name(int pat)
{
    return pat >= 0 && pat < PAT_COUNT ? names[pat] : "?";
}

int bench_pattern_find(const char *name)
{
    for (int i = 0; i < PAT_COUNT; i++)
        if (strcmp(names[i], name) == 0)
            return i;
    return -1;
}

static int is_mesh(int pat)
{
    return pat >= PAT_TORUS_0;
}

static double pat_p(int pat)
{
    return pat == PAT_RAND50 ? 0.5 : pat == PAT_RAND10 ? 0.1 : pat == PAT_RAND1 ? 0.01 : 0.0;
}

static float with_sign(float v, int negative)
{
    uint32_t b;
    memcpy(&b, &v, 4);
    b = (b & 0x7FFFFFFFu) | ((uint32_t)negative << 31);
    memcpy(&v, &b, 4);
    return v;
}

/* torus about z (R = 1, r = 0.4) and lathe about y, rings x sides vertices, draw order:
 * ring by ring, around each ring */
static void mesh_normals(bench_patdata *pd)
{
    size_t n = pd->n;
    size_t sides = (size_t)sqrt((double)n);
    while (sides > 1 && n % sides)
        sides--;
    size_t rings = n / sides;
    const double tau = 6.283185307179586;
    int torus = pd->pat <= PAT_TORUS_90;
    for (size_t i = 0; i < rings; i++)
        for (size_t j = 0; j < sides; j++) {
            size_t k = i * sides + j;
            double a[3];
            if (torus) {
                double u = tau * (double)i / (double)rings, v = tau * (double)j / (double)sides;
                a[0] = cos(v) * cos(u), a[1] = cos(v) * sin(u), a[2] = sin(v);
            } else {
                /* profile rho(t) = 0.75 + 0.3 sin(pi t) - 0.2 t^2, h(t) = 1.4 t */
                double t = ((double)i + 0.5) / (double)rings, ph = tau * (double)j / (double)sides;
                double drho = 0.3 * 3.141592653589793 * cos(3.141592653589793 * t) - 0.4 * t;
                double dh = 1.4;
                double l = sqrt(drho * drho + dh * dh);
                a[0] = dh * cos(ph) / l, a[1] = -drho / l, a[2] = dh * sin(ph) / l;
            }
            /* cos(pi/2) is 6e-17, not 0: snap such residues to 0, or their products
             * underflow and the FP assists they take would be measured as branch costs */
            for (int c = 0; c < 3; c++)
                if (fabs(a[c]) < 1e-7)
                    a[c] = 0.0;
            pd->bnx[k] = (float)a[0], pd->bny[k] = (float)a[1], pd->bnz[k] = (float)a[2];
        }
}

/* World*View whose camera-space z axis (the view direction) is d, in object space */
static void camera(float m[16], double d[3], const double up[3])
{
    double c0[3] = {up[1] * d[2] - up[2] * d[1], up[2] * d[0] - up[0] * d[2],
                    up[0] * d[1] - up[1] * d[0]};
    double l = sqrt(c0[0] * c0[0] + c0[1] * c0[1] + c0[2] * c0[2]);
    if (l < 1e-6) { /* looking along the up axis */
        double alt[3] = {up[1], up[2], up[0]};
        c0[0] = alt[1] * d[2] - alt[2] * d[1], c0[1] = alt[2] * d[0] - alt[0] * d[2];
        c0[2] = alt[0] * d[1] - alt[1] * d[0];
        l = sqrt(c0[0] * c0[0] + c0[1] * c0[1] + c0[2] * c0[2]);
    }
    for (int k = 0; k < 3; k++)
        c0[k] /= l;
    double c1[3] = {d[1] * c0[2] - d[2] * c0[1], d[2] * c0[0] - d[0] * c0[2],
                    d[0] * c0[1] - d[1] * c0[0]};
    memset(m, 0, 16 * sizeof(float));
    for (int r = 0; r < 3; r++) { /* snap rounding residues (see mesh_normals) */
        c0[r] = fabs(c0[r]) < 1e-7 ? 0.0 : c0[r];
        c1[r] = fabs(c1[r]) < 1e-7 ? 0.0 : c1[r];
        d[r] = fabs(d[r]) < 1e-7 ? 0.0 : d[r];
    }
    for (int r = 0; r < 3; r++) {
        m[4 * r + 0] = (float)c0[r];
        m[4 * r + 1] = (float)c1[r];
        m[4 * r + 2] = (float)d[r];
    }
    m[14] = 5.0f;
    m[15] = 1.0f;
}

static void count_signs(bench_patdata *pd)
{
    const float *m = pd->m;
    size_t back = 0, changes = 0;
    int prev = -1;
    for (size_t i = 0; i < pd->n; i++) {
        /* the z-check exactly as ref.c computes it */
        float z = ((pd->nx[i] * m[2]) + (pd->ny[i] * m[6])) + (pd->nz[i] * m[10]);
        int b = z > 0.0f;
        back += (size_t)b;
        if (prev >= 0 && b != prev)
            changes++;
        prev = b;
    }
    pd->back = (double)back;
    if (is_mesh(pd->pat))
        pd->expected = (double)changes;
    else if (pd->pat == PAT_SORTED)
        pd->expected = (double)changes;
    else
        pd->expected = (double)(back < pd->n - back ? back : pd->n - back);
}

void bench_pattern_next(bench_patdata *pd)
{
    size_t n = pd->n;
    if (is_mesh(pd->pat)) {
        int e = (pd->pat - PAT_TORUS_0) % 3;
        double elev = e == 0 ? 0.0 : e == 1 ? 0.7853981633974483 : 1.5707963267948966;
        double yaw = 6.283185307179586 * bench_rng_unit(&pd->rng);
        int torus = pd->pat <= PAT_TORUS_90;
        double up[3] = {0, 0, 0}, e1[3] = {0, 0, 0}, e2[3] = {0, 0, 0};
        if (torus)
            up[2] = 1, e1[0] = 1, e2[1] = 1;
        else
            up[1] = 1, e1[2] = 1, e2[0] = 1;
        double d[3];
        for (int k = 0; k < 3; k++)
            d[k] = cos(elev) * (cos(yaw) * e1[k] + sin(yaw) * e2[k]) - sin(elev) * up[k];
        camera(pd->m, d, up);
        count_signs(pd);
        return;
    }
    double p = pat_p(pd->pat);
    if (p > 0.0) {
        /* P(back) = p; branch-free, so the generator trains no predictor entry */
        uint64_t thr = (uint64_t)(p * 18446744073709551616.0);
        for (size_t i = 0; i < n; i++) {
            int back = bench_rng_next(&pd->rng) < thr;
            pd->nz[i] = with_sign(pd->bnz[i], !back);
        }
    }
    count_signs(pd);
}

int bench_pattern_init(bench_patdata *pd, int pat, size_t n, uint64_t seed)
{
    memset(pd, 0, sizeof *pd);
    if (pat < 0 || pat >= PAT_COUNT || n == 0)
        return -1;
    pd->pat = pat;
    pd->n = n;
    bench_rng_init(&pd->rng, seed);
    float **arr[] = {&pd->nx, &pd->ny, &pd->nz, &pd->bnx, &pd->bny, &pd->bnz, &pd->tu, &pd->tv};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) {
        *arr[k] = bench_alloc(n * sizeof(float) + 64 * (k + 1));
        if (!*arr[k])
            return -1;
        *arr[k] += 16 * k + 16; /* stagger the streams (4 KiB aliasing) */
    }
    if (is_mesh(pat)) {
        mesh_normals(pd);
    } else {
        for (size_t i = 0; i < n; i++) {
            double d[3];
            do
                bench_rng_dir(&pd->rng, d);
            while (fabs(d[2]) < 0.05);
            pd->bnx[i] = (float)d[0], pd->bny[i] = (float)d[1], pd->bnz[i] = (float)d[2];
        }
        /* World*View: a rotation by 0.3 rad about z, so nz' = nz exactly */
        memset(pd->m, 0, sizeof pd->m);
        pd->m[0] = (float)cos(0.3), pd->m[1] = (float)sin(0.3);
        pd->m[4] = -(float)sin(0.3), pd->m[5] = (float)cos(0.3);
        pd->m[10] = 1.0f, pd->m[14] = 5.0f, pd->m[15] = 1.0f;
    }
    memcpy(pd->nx, pd->bnx, n * sizeof(float));
    memcpy(pd->ny, pd->bny, n * sizeof(float));
    for (size_t i = 0; i < n; i++) {
        int neg;
        if (is_mesh(pat))
            neg = pd->bnz[i] < 0.0f;
        else if (pat == PAT_BACK)
            neg = 0;
        else if (pat == PAT_SORTED)
            neg = i >= n / 2;
        else
            neg = 1; /* front, and the random patterns before their first draw */
        pd->nz[i] = is_mesh(pat) ? pd->bnz[i] : with_sign(pd->bnz[i], neg);
    }
    bench_pattern_next(pd);
    return 0;
}

void bench_pattern_free(bench_patdata *pd)
{
    float *arr[] = {pd->nx, pd->ny, pd->nz, pd->bnx, pd->bny, pd->bnz, pd->tu, pd->tv};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        if (arr[k])
            bench_free(arr[k] - (16 * k + 16), pd->n * sizeof(float) + 64 * (k + 1));
    memset(pd, 0, sizeof *pd);
}
