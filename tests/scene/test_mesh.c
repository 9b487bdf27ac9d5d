/* test_mesh.c - the scene layer's meshes against independent oracles: the analytic surfaces
 * (sphere, torus, cylinder) recomputed here from their equations, the teapot against a few of
 * Newell's patches copied by hand and evaluated here in double with their own Bernstein code,
 * hand-derived vertex and triangle counts, the winding convention (geometric normal against
 * the vertex normals), blend weights, OBJ fixtures in tests/scene/data and every rejection. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene/mesh.h"

#ifndef TG_SOURCE_ROOT
#error "TG_SOURCE_ROOT must be defined"
#endif
#define DATA_DIR TG_SOURCE_ROOT "/tests/scene/data/"

/* ---- generic checks -------------------------------------------------------------------------- */

static int is_zero_mesh(const sc_mesh *m)
{
    static const sc_mesh zero;
    return memcmp(m, &zero, sizeof zero) == 0;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double len3(const double a[3])
{
    return sqrt(dot3(a, a));
}

static void pos(const sc_mesh *m, uint32_t v, double p[3])
{
    p[0] = (double)m->x[v];
    p[1] = (double)m->y[v];
    p[2] = (double)m->z[v];
}

static void nrm(const sc_mesh *m, uint32_t v, double n[3])
{
    n[0] = (double)m->nx[v];
    n[1] = (double)m->ny[v];
    n[2] = (double)m->nz[v];
}

static int aligned64(const void *p)
{
    return ((uintptr_t)p & 63u) == 0;
}

/* Structure: arrays present and 64-byte aligned, indices in range, positions finite, normals
 * finite and unit length. */
static void check_common(const sc_mesh *m)
{
    assert_true(m->nverts > 0);
    assert_true(m->ntris > 0);
    assert_non_null(m->x);
    assert_non_null(m->y);
    assert_non_null(m->z);
    assert_non_null(m->nx);
    assert_non_null(m->ny);
    assert_non_null(m->nz);
    assert_non_null(m->idx);
    assert_non_null(m->u);
    assert_non_null(m->v);
    assert_true(aligned64(m->u) && aligned64(m->v));
    for (uint32_t v = 0; v < m->nverts; v++)
        if (!(m->u[v] >= 0.0f && m->u[v] <= 1.0f && m->v[v] >= 0.0f && m->v[v] <= 1.0f)) {
            print_error("%s: vertex %u (u, v) = (%g, %g) outside [0, 1]\n", m->name, v,
                        (double)m->u[v], (double)m->v[v]);
            fail();
        }
    assert_true(aligned64(m->x) && aligned64(m->y) && aligned64(m->z));
    assert_true(aligned64(m->nx) && aligned64(m->ny) && aligned64(m->nz));
    assert_true(aligned64(m->idx));
    assert_true(m->nweights <= 3);
    for (uint32_t i = 0; i < 3; i++) {
        if (i < m->nweights) {
            assert_non_null(m->w[i]);
            assert_true(aligned64(m->w[i]));
        } else {
            assert_null(m->w[i]);
        }
    }
    assert_true(m->name[0] != '\0');
    assert_non_null(memchr(m->name, '\0', sizeof m->name));
    for (uint64_t i = 0; i < 3ull * m->ntris; i++)
        assert_true(m->idx[i] < m->nverts);
    for (uint32_t v = 0; v < m->nverts; v++) {
        double p[3], n[3];
        pos(m, v, p);
        nrm(m, v, n);
        assert_true(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]));
        assert_true(isfinite(n[0]) && isfinite(n[1]) && isfinite(n[2]));
        if (fabs(len3(n) - 1.0) > 1e-6) {
            print_error("%s: vertex %u normal (%g %g %g) has length %.9g\n", m->name, v, n[0],
                        n[1], n[2], len3(n));
            fail();
        }
    }
}

/* Winding: (b - a) x (c - a) must point to the side of the vertex normals (dot with their sum
 * > 0) for every triangle that is not degenerate (|cross| <= 1e-12 * longest edge^2). Returns
 * the number of degenerate triangles. */
static uint32_t check_winding(const sc_mesh *m)
{
    uint32_t degenerate = 0, wrong = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        const uint32_t *ix = m->idx + 3u * t;
        double a[3], b[3], c[3], e1[3], e2[3], e3[3], g[3], ns[3] = {0, 0, 0};
        pos(m, ix[0], a);
        pos(m, ix[1], b);
        pos(m, ix[2], c);
        for (int k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = c[k] - a[k];
            e3[k] = c[k] - b[k];
        }
        cross3(e1, e2, g);
        double lmax = fmax(dot3(e1, e1), fmax(dot3(e2, e2), dot3(e3, e3)));
        if (len3(g) <= 1e-12 * lmax || lmax == 0.0) {
            degenerate++;
            continue;
        }
        for (int k = 0; k < 3; k++) {
            double n[3];
            nrm(m, ix[k], n);
            ns[0] += n[0];
            ns[1] += n[1];
            ns[2] += n[2];
        }
        if (!(dot3(g, ns) > 0.0)) {
            if (wrong < 5)
                print_error("%s: triangle %u (%u %u %u) wound against its normals\n", m->name, t,
                            ix[0], ix[1], ix[2]);
            wrong++;
        }
    }
    assert_int_equal(wrong, 0);
    return degenerate;
}

static double mesh_area(const sc_mesh *m)
{
    double area = 0.0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        const uint32_t *ix = m->idx + 3u * t;
        double a[3], b[3], c[3], e1[3], e2[3], g[3];
        pos(m, ix[0], a);
        pos(m, ix[1], b);
        pos(m, ix[2], c);
        for (int k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = c[k] - a[k];
        }
        cross3(e1, e2, g);
        area += 0.5 * len3(g);
    }
    return area;
}

/* Index of the vertex nearest to p (and its distance). */
static uint32_t nearest(const sc_mesh *m, const double p[3], double *dist)
{
    uint32_t best = 0;
    double bd = (double)INFINITY;
    for (uint32_t v = 0; v < m->nverts; v++) {
        double q[3];
        pos(m, v, q);
        double d = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                   (q[2] - p[2]) * (q[2] - p[2]);
        if (d < bd) {
            bd = d;
            best = v;
        }
    }
    *dist = sqrt(bd);
    return best;
}

/* ---- sphere ---------------------------------------------------------------------------------- */

static void test_sphere(void **state)
{
    (void)state;
    static const struct {
        float r;
        int seg, rings;
    } cases[] = {{1.0f, 3, 2}, {2.5f, 17, 9}, {0.01f, 64, 32}, {100.0f, 5, 3}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sc_mesh m;
        char err[256] = "";
        assert_int_equal(sc_mesh_sphere(&m, cases[c].r, cases[c].seg, cases[c].rings, err,
                                        sizeof err), 0);
        check_common(&m);
        /* one vertex per pole, segments on each of the rings - 1 inner latitude circles;
         * segments triangles per cap, 2 * segments per inner band (rings - 2 of them) */
        uint32_t S = (uint32_t)cases[c].seg, N = (uint32_t)cases[c].rings;
        assert_int_equal(m.nverts, S * (N - 1) + 2);
        assert_int_equal(m.ntris, S + 2 * S * (N - 2) + S);
        assert_int_equal(m.nweights, 0);
        double r = (double)cases[c].r;
        int npole = 0, spole = 0;
        for (uint32_t v = 0; v < m.nverts; v++) {
            double p[3], n[3];
            pos(&m, v, p);
            nrm(&m, v, n);
            assert_true(fabs(len3(p) - r) <= 1e-6 * r);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(n[k] - p[k] / r) <= 1e-6);
            if (p[1] == r)
                npole++;
            if (p[1] == -r)
                spole++;
        }
        assert_int_equal(npole, 1);
        assert_int_equal(spole, 1);
        assert_int_equal(check_winding(&m), 0);
        sc_mesh_free(&m);
        assert_true(is_zero_mesh(&m));
    }
}

/* ---- torus ----------------------------------------------------------------------------------- */

static void test_torus(void **state)
{
    (void)state;
    static const struct {
        float R, r;
        int seg, rings;
    } cases[] = {{2.0f, 0.5f, 24, 12}, {1.0f, 0.9f, 3, 3}, {10.0f, 0.1f, 7, 40}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sc_mesh m;
        char err[256] = "";
        assert_int_equal(sc_mesh_torus(&m, cases[c].R, cases[c].r, cases[c].seg, cases[c].rings,
                                       err, sizeof err), 0);
        check_common(&m);
        uint32_t S = (uint32_t)cases[c].seg, N = (uint32_t)cases[c].rings;
        assert_int_equal(m.nverts, S * N);
        assert_int_equal(m.ntris, 2 * S * N);
        double R = (double)cases[c].R, r = (double)cases[c].r;
        for (uint32_t v = 0; v < m.nverts; v++) {
            double p[3], n[3];
            pos(&m, v, p);
            nrm(&m, v, n);
            /* nearest point of the centre circle (radius R in y = 0) */
            double rho = sqrt(p[0] * p[0] + p[2] * p[2]);
            assert_true(rho > 0.0);
            double q[3] = {R * p[0] / rho, 0.0, R * p[2] / rho};
            double d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
            assert_true(fabs(len3(d) - r) <= 1e-6 * R);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(n[k] - d[k] / r) <= 2e-6 * R / r);
        }
        assert_int_equal(check_winding(&m), 0);
        sc_mesh_free(&m);
    }
}

/* ---- cylinder -------------------------------------------------------------------------------- */

static void test_cylinder(void **state)
{
    (void)state;
    for (int bones = 2; bones <= 4; bones++) {
        sc_mesh m;
        char err[256] = "";
        const float radius = 0.5f, height = 4.0f;
        const int S = 16, N = 2 * bones; /* rows at the bone centres (h (b + 0.5) / bones) */
        assert_int_equal(sc_mesh_cylinder_skinned(&m, radius, height, S, N, bones, err,
                                                  sizeof err), 0);
        check_common(&m);
        /* side: N + 1 rows of S; caps: a ring of S and a centre each.
         * triangles: 2 S per band, S per cap */
        assert_int_equal(m.nverts, (uint32_t)((N + 1) * S + 2 * (S + 1)));
        assert_int_equal(m.ntris, (uint32_t)(2 * S * N + 2 * S));
        assert_int_equal(m.nweights, (uint32_t)(bones - 1));
        int at_centre[4] = {0, 0, 0, 0};
        for (uint32_t v = 0; v < m.nverts; v++) {
            double p[3], n[3];
            pos(&m, v, p);
            nrm(&m, v, n);
            double rho = sqrt(p[0] * p[0] + p[2] * p[2]);
            assert_true(p[1] >= 0.0 && p[1] <= (double)height);
            if (fabs(n[1]) < 0.5) { /* side */
                assert_true(fabs(rho - (double)radius) <= 1e-6);
                assert_true(fabs(n[0] - p[0] / rho) <= 1e-6 && n[1] == 0.0 &&
                            fabs(n[2] - p[2] / rho) <= 1e-6);
            } else { /* caps */
                assert_true(rho <= (double)radius * (1.0 + 1e-6));
                if (n[1] > 0.0)
                    assert_true(p[1] == (double)height && n[1] == 1.0);
                else
                    assert_true(p[1] == 0.0 && n[1] == -1.0);
            }
            /* weights: stored ones in [0, 1]; D3D's implied last one = 1 - sum in float */
            float sum = 0.0f;
            double w[4];
            int nonzero = 0;
            for (int b = 0; b < bones - 1; b++) {
                float wb = m.w[b][v];
                assert_true(wb >= 0.0f && wb <= 1.0f);
                sum += wb;
                w[b] = (double)wb;
            }
            float last = 1.0f - sum;
            assert_true(last >= 0.0f && last <= 1.0f);
            w[bones - 1] = (double)last;
            double total = 0.0;
            for (int b = 0; b < bones; b++) {
                total += w[b];
                if (w[b] != 0.0)
                    nonzero++;
            }
            assert_true(fabs(total - 1.0) <= 1e-6);
            assert_true(nonzero >= 1 && nonzero <= 3);
            /* a vertex at a bone's centre belongs to that bone alone; one below bone 0's
             * centre to bone 0, above the last centre to the last bone */
            for (int b = 0; b < bones; b++) {
                if (p[1] == (double)sc_mesh_cylinder_bone_y(height, bones, b)) {
                    assert_true(w[b] == 1.0);
                    at_centre[b]++;
                }
            }
            if (p[1] < (double)sc_mesh_cylinder_bone_y(height, bones, 0))
                assert_true(w[0] == 1.0);
            if (p[1] > (double)sc_mesh_cylinder_bone_y(height, bones, bones - 1))
                assert_true(w[bones - 1] == 1.0);
            /* in between: the two nearest bones only, weights decreasing with the distance */
            for (int b = 0; b + 1 < bones; b++) {
                double y0 = (double)sc_mesh_cylinder_bone_y(height, bones, b);
                double y1 = (double)sc_mesh_cylinder_bone_y(height, bones, b + 1);
                if (p[1] > y0 && p[1] < y1) {
                    /* the pair sums to exactly 1 in float (mesh.h) */
                    assert_true((float)w[b] + (float)w[b + 1] == 1.0f);
                    if (p[1] - y0 < y1 - p[1])
                        assert_true(w[b] > w[b + 1]);
                }
            }
        }
        for (int b = 0; b < bones; b++)
            assert_int_equal(at_centre[b], S); /* one side row per bone centre */
        assert_int_equal(check_winding(&m), 0);
        /* the bone centres are evenly spaced along the axis */
        for (int b = 0; b < bones; b++)
            assert_true(fabs((double)sc_mesh_cylinder_bone_y(height, bones, b) -
                             (double)height * (b + 0.5) / bones) <= 1e-6);
        assert_true(isnan(sc_mesh_cylinder_bone_y(height, bones, bones)));
        assert_true(isnan(sc_mesh_cylinder_bone_y(height, bones, -1)));
        sc_mesh_free(&m);
    }
    assert_true(isnan(sc_mesh_cylinder_bone_y(1.0f, 1, 0)));
    assert_true(isnan(sc_mesh_cylinder_bone_y(1.0f, 5, 0)));

    /* a smooth sweep: weights change continuously with y (dense rings) */
    sc_mesh m;
    assert_int_equal(sc_mesh_cylinder_skinned(&m, 1.0f, 3.0f, 3, 300, 3, NULL, 0), 0);
    for (uint32_t k = 0; k < 300; k++) {
        /* side rows k and k + 1, column 0: vertex order is not part of the API, so find
         * them by position */
        double pa[3] = {1.0, 3.0 * k / 300.0, 0.0}, pb[3] = {1.0, 3.0 * (k + 1) / 300.0, 0.0};
        double da, db;
        uint32_t va = nearest(&m, pa, &da), vb = nearest(&m, pb, &db);
        assert_true(da < 1e-5 && db < 1e-5);
        for (uint32_t b = 0; b < m.nweights; b++)
            assert_true(fabs((double)m.w[b][va] - (double)m.w[b][vb]) < 0.02);
    }
    sc_mesh_free(&m);
}

/* ---- teapot ---------------------------------------------------------------------------------- */

/* A few of Newell's patches, copied by hand from the data (z up, as in the data). */
static const double tp_body[16][3] = { /* patch 4, upper body */
    {1.5, 0, 2.4}, {1.5, -0.84, 2.4}, {0.84, -1.5, 2.4}, {0, -1.5, 2.4},
    {1.75, 0, 1.875}, {1.75, -0.98, 1.875}, {0.98, -1.75, 1.875}, {0, -1.75, 1.875},
    {2, 0, 1.35}, {2, -1.12, 1.35}, {1.12, -2, 1.35}, {0, -2, 1.35},
    {2, 0, 0.9}, {2, -1.12, 0.9}, {1.12, -2, 0.9}, {0, -2, 0.9}};
static const double tp_rim[16][3] = { /* patch 0 */
    {1.4, 0, 2.4}, {1.4, -0.784, 2.4}, {0.784, -1.4, 2.4}, {0, -1.4, 2.4},
    {1.3375, 0, 2.53125}, {1.3375, -0.749, 2.53125}, {0.749, -1.3375, 2.53125},
    {0, -1.3375, 2.53125},
    {1.4375, 0, 2.53125}, {1.4375, -0.805, 2.53125}, {0.805, -1.4375, 2.53125},
    {0, -1.4375, 2.53125},
    {1.5, 0, 2.4}, {1.5, -0.84, 2.4}, {0.84, -1.5, 2.4}, {0, -1.5, 2.4}};
static const double tp_knob[16][3] = { /* patch 20 */
    {0, 0, 3.15}, {0, 0, 3.15}, {0, 0, 3.15}, {0, 0, 3.15},
    {0.8, 0, 3.15}, {0.8, -0.45, 3.15}, {0.45, -0.8, 3.15}, {0, -0.8, 3.15},
    {0, 0, 2.85}, {0, 0, 2.85}, {0, 0, 2.85}, {0, 0, 2.85},
    {0.2, 0, 2.7}, {0.2, -0.112, 2.7}, {0.112, -0.2, 2.7}, {0, -0.2, 2.7}};
static const double tp_bottom[16][3] = { /* patch 28 */
    {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0},
    {1.425, 0, 0}, {1.425, 0.798, 0}, {0.798, 1.425, 0}, {0, 1.425, 0},
    {1.5, 0, 0.075}, {1.5, 0.84, 0.075}, {0.84, 1.5, 0.075}, {0, 1.5, 0.075},
    {1.5, 0, 0.15}, {1.5, 0.84, 0.15}, {0.84, 1.5, 0.15}, {0, 1.5, 0.15}};
static const double tp_handle[16][3] = { /* patch 12 */
    {-1.6, 0, 2.025}, {-1.6, -0.3, 2.025}, {-1.5, -0.3, 2.25}, {-1.5, 0, 2.25},
    {-2.3, 0, 2.025}, {-2.3, -0.3, 2.025}, {-2.5, -0.3, 2.25}, {-2.5, 0, 2.25},
    {-2.7, 0, 2.025}, {-2.7, -0.3, 2.025}, {-3, -0.3, 2.25}, {-3, 0, 2.25},
    {-2.7, 0, 1.8}, {-2.7, -0.3, 1.8}, {-3, -0.3, 1.8}, {-3, 0, 1.8}};
static const double tp_spout[16][3] = { /* patch 18, the tip */
    {2.7, 0, 2.4}, {2.7, -0.25, 2.4}, {3.3, -0.25, 2.4}, {3.3, 0, 2.4},
    {2.8, 0, 2.475}, {2.8, -0.25, 2.475}, {3.525, -0.25, 2.49375}, {3.525, 0, 2.49375},
    {2.9, 0, 2.475}, {2.9, -0.15, 2.475}, {3.45, -0.15, 2.5125}, {3.45, 0, 2.5125},
    {2.8, 0, 2.4}, {2.8, -0.15, 2.4}, {3.2, -0.15, 2.4}, {3.2, 0, 2.4}};

/* The documented frame: data (x, y, z) -> mesh (x, z, -y). */
static void to_mesh_frame(const double d[3], double p[3])
{
    p[0] = d[0];
    p[1] = d[2];
    p[2] = -d[1];
}

/* Bezier patch at (u, v), u along the rows of the 4 x 4 array, in the mesh frame. */
static void bezier(const double cp[16][3], double u, double v, double out[3])
{
    double bu[4], bv[4];
    double su = 1.0 - u, sv = 1.0 - v;
    bu[0] = su * su * su;
    bu[1] = 3.0 * u * su * su;
    bu[2] = 3.0 * u * u * su;
    bu[3] = u * u * u;
    bv[0] = sv * sv * sv;
    bv[1] = 3.0 * v * sv * sv;
    bv[2] = 3.0 * v * v * sv;
    bv[3] = v * v * v;
    double d[3] = {0, 0, 0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < 3; k++)
                d[k] += bu[i] * bv[j] * cp[4 * i + j][k];
    to_mesh_frame(d, out);
}

static void check_teapot_counts(int L)
{
    sc_mesh m;
    char err[256] = "";
    assert_int_equal(sc_mesh_teapot(&m, L, err, sizeof err), 0);
    check_common(&m);
    /* Welded counts, by hand. Rim, body and bottom form one grid of 4 L columns around
     * (cyclic) by 4 L + 1 rows (rim 0..L, upper body, lower body, bottom up to its centre),
     * whose last row collapses into the bottom centre: 16 L^2 + 1 vertices; 32 L^2 triangles
     * less one per quad touching the centre (4 L). Knob + lid: 4 L columns, 2 L + 1 rows, the
     * knob's top collapses: 8 L^2 + 1 vertices, 16 L^2 - 4 L triangles. Handle and spout: two
     * half tubes (2 L columns, cyclic) of 2 patches (2 L + 1 rows): 4 L^2 + 2 L vertices and
     * 8 L^2 triangles each. */
    uint32_t V = (uint32_t)(16 * L * L + 1 + 8 * L * L + 1 + 2 * (4 * L * L + 2 * L));
    uint32_t T = (uint32_t)(32 * L * L - 4 * L + 16 * L * L - 4 * L + 2 * 8 * L * L);
    assert_int_equal(m.nverts, V);
    assert_int_equal(m.ntris, T);
    assert_int_equal(m.nweights, 0);
    sc_mesh_free(&m);
}

static void test_teapot_counts(void **state)
{
    (void)state;
    check_teapot_counts(1); /* 38 vertices, 56 triangles */
    check_teapot_counts(8); /* 2082 vertices, 4032 triangles */
    check_teapot_counts(3);
    check_teapot_counts(64);
}

static void test_teapot_corners(void **state)
{
    (void)state;
    /* control points that are patch corners (data frame): on the mesh at every level */
    static const double corners[][3] = {
        {1.4, 0, 2.4},    /* rim, inner edge */
        {0, -1.5, 2.4},   /* rim / body */
        {2, 0, 0.9},      /* upper / lower body */
        {0, 2, 0.9},
        {1.5, 0, 0.15},   /* lower body / bottom */
        {0, 0, 0},        /* bottom centre */
        {0, 0, 3.15},     /* knob top */
        {0.2, 0, 2.7},    /* knob / lid */
        {1.3, 0, 2.4},    /* lid edge */
        {-1.6, 0, 2.025}, /* handle, upper end */
        {-3, 0, 1.8},     /* handle, outer corner */
        {-1.9, 0, 0.6},   /* handle, lower end */
        {1.7, 0, 0.6},    /* spout base */
        {3.2, 0, 2.4},    /* spout tip */
    };
    for (int L = 1; L <= 8; L *= 2) {
        sc_mesh m;
        assert_int_equal(sc_mesh_teapot(&m, L, NULL, 0), 0);
        for (size_t c = 0; c < sizeof corners / sizeof corners[0]; c++) {
            double p[3], d;
            to_mesh_frame(corners[c], p);
            nearest(&m, p, &d);
            if (d > 1e-6)
                print_error("level %d: corner (%g %g %g) missing (nearest %g away)\n", L,
                            corners[c][0], corners[c][1], corners[c][2], d);
            assert_true(d <= 1e-6);
        }
        sc_mesh_free(&m);
    }
}

/* Normals perpendicular to the patch tangents (central differences of the patch evaluated
 * here) at every interior grid point (i / L, j / L) of a few patches. */
static void test_teapot_normals(void **state)
{
    (void)state;
    const int L = 8;
    const double (*patches[])[3] = {tp_body, tp_rim, tp_knob, tp_bottom, tp_handle, tp_spout};
    sc_mesh m;
    assert_int_equal(sc_mesh_teapot(&m, L, NULL, 0), 0);
    check_common(&m);
    const double h = 1e-5;
    int checked = 0;
    for (size_t pi = 0; pi < sizeof patches / sizeof patches[0]; pi++) {
        for (int i = 1; i < L; i++) {
            for (int j = 1; j < L; j++) {
                double u = (double)i / L, v = (double)j / L;
                double p[3], a[3], b[3], c[3], d[3], tu[3], tv[3], n[3], dist;
                bezier(patches[pi], u, v, p);
                bezier(patches[pi], u + h, v, a);
                bezier(patches[pi], u - h, v, b);
                bezier(patches[pi], u, v + h, c);
                bezier(patches[pi], u, v - h, d);
                for (int k = 0; k < 3; k++) {
                    tu[k] = a[k] - b[k];
                    tv[k] = c[k] - d[k];
                }
                double lu = len3(tu), lv = len3(tv);
                for (int k = 0; k < 3; k++) {
                    tu[k] /= lu;
                    tv[k] /= lv;
                }
                uint32_t vx = nearest(&m, p, &dist);
                assert_true(dist <= 2e-6);
                nrm(&m, vx, n);
                if (fabs(dot3(n, tu)) > 2e-5 || fabs(dot3(n, tv)) > 2e-5) {
                    print_error("patch %zu (%d,%d): n.tu %g n.tv %g\n", pi, i, j, dot3(n, tu),
                                dot3(n, tv));
                    fail();
                }
                checked++;
            }
        }
    }
    assert_int_equal(checked, 6 * (L - 1) * (L - 1));

    /* The poles: one vertex each, with the limit normal. */
    double top[3] = {0, 3.15, 0}, bot[3] = {0, 0, 0}, dist;
    uint32_t vt = nearest(&m, top, &dist);
    assert_true(dist <= 1e-6);
    assert_true(m.nx[vt] == 0.0f && m.ny[vt] == 1.0f && m.nz[vt] == 0.0f);
    uint32_t vb = nearest(&m, bot, &dist);
    assert_true(dist == 0.0);
    assert_true(m.nx[vb] == 0.0f && m.ny[vb] == -1.0f && m.nz[vb] == 0.0f);
    int ntop = 0, nbot = 0;
    for (uint32_t v = 0; v < m.nverts; v++) {
        ntop += m.x[v] == 0.0f && m.y[v] == 3.15f && m.z[v] == 0.0f;
        nbot += m.x[v] == 0.0f && m.y[v] == 0.0f && m.z[v] == 0.0f;
    }
    assert_int_equal(ntop, 1);
    assert_int_equal(nbot, 1);
    sc_mesh_free(&m);
}

static void test_teapot_orientation(void **state)
{
    (void)state;
    for (int L = 2; L <= 16; L *= 2) {
        sc_mesh m;
        assert_int_equal(sc_mesh_teapot(&m, L, NULL, 0), 0);
        int body = 0, lid = 0, bottom = 0, outward = 0;
        float ymin = INFINITY;
        for (uint32_t v = 0; v < m.nverts; v++)
            ymin = fminf(ymin, m.y[v]);
        assert_true(ymin == 0.0f);
        for (uint32_t v = 0; v < m.nverts; v++) {
            double p[3], n[3];
            pos(&m, v, p);
            nrm(&m, v, n);
            double rho = sqrt(p[0] * p[0] + p[2] * p[2]);
            /* "most vertices": away from the body axis, measured at the vertex's height */
            double radial[3] = {p[0], 0.0, p[2]};
            if (dot3(n, radial) > 0.0)
                outward++;
            /* the body, away from the handle (|z| <= 0.3) and the spout (|z| <= 0.66): every
             * normal points away from the axis */
            if (fabs(p[2]) > 0.7 && p[1] > 0.2 && p[1] < 2.35) {
                body++;
                assert_true(dot3(n, radial) > 0.0);
            }
            /* the lid, between the knob and its edge: up */
            if (rho > 0.45 && rho < 1.29 && p[1] > 2.39 && p[1] < 2.56) {
                lid++;
                assert_true(n[1] > 0.0);
            }
            /* the bottom: the lowest vertices exist and face down */
            if (p[1] < 0.01 && rho < 1.0) {
                bottom++;
                assert_true(n[1] < -0.99);
            }
            if (p[1] == (double)ymin)
                assert_true(n[1] == -1.0);
        }
        assert_true(body > 0 && lid > 0 && bottom > 0);
        assert_true(outward > (int)(m.nverts * 3 / 4));
        sc_mesh_free(&m);
    }
}

static void test_teapot_bbox(void **state)
{
    (void)state;
    /* mesh.h: x in [-3, 3.43408] (3.43315 sampled at L = 8), y in [0, 3.15], z in [-2, 2] */
    sc_mesh m;
    assert_int_equal(sc_mesh_teapot(&m, 8, NULL, 0), 0);
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < m.nverts; v++) {
        float p[3] = {m.x[v], m.y[v], m.z[v]};
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], p[k]);
            hi[k] = fmaxf(hi[k], p[k]);
        }
    }
    assert_true(fabs((double)lo[0] + 3.0) <= 1e-6);
    assert_true(fabs((double)hi[0] - 3.43315) <= 1e-5);
    assert_true(fabs((double)lo[1]) <= 1e-6 && fabs((double)hi[1] - 3.15) <= 1e-6);
    assert_true(fabs((double)lo[2] + 2.0) <= 1e-6 && fabs((double)hi[2] - 2.0) <= 1e-6);
    sc_mesh_free(&m);
    /* the spout's lip: the largest x of its outer edge curve, found here by sampling */
    double xmax = 0.0;
    for (int k = 0; k <= 100000; k++) {
        double p[3];
        bezier(tp_spout, k / 100000.0, 1.0, p);
        xmax = fmax(xmax, p[0]);
    }
    assert_true(fabs(xmax - 3.43408) <= 1e-5);
    assert_int_equal(sc_mesh_teapot(&m, 64, NULL, 0), 0);
    float x64 = -INFINITY;
    for (uint32_t v = 0; v < m.nverts; v++)
        x64 = fmaxf(x64, m.x[v]);
    assert_true((double)x64 <= xmax + 1e-6 && (double)x64 >= xmax - 1e-4);
    sc_mesh_free(&m);
}

static void test_teapot_winding(void **state)
{
    (void)state;
    /* levels 1 and 2 are too coarse for the rim's lip (mesh.h); from 4 on every triangle */
    for (int L = 4; L <= 16; L *= 2) {
        sc_mesh m;
        assert_int_equal(sc_mesh_teapot(&m, L, NULL, 0), 0);
        assert_int_equal(check_winding(&m), 0);
        sc_mesh_free(&m);
    }
}

/* ---- OBJ ------------------------------------------------------------------------------------- */

static void load_ok(sc_mesh *m, const char *file)
{
    char path[1024], err[512] = "";
    snprintf(path, sizeof path, "%s%s", DATA_DIR, file);
    int rc = sc_mesh_load_obj(m, path, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    check_common(m);
    assert_string_equal(m->name, file);
}

static void test_obj_cube_normals(void **state)
{
    (void)state;
    sc_mesh m;
    load_ok(&m, "cube_normals.obj");
    assert_int_equal(m.nverts, 24);
    assert_int_equal(m.ntris, 12);
    assert_int_equal(m.nweights, 0);
    for (uint32_t v = 0; v < m.nverts; v++) {
        double p[3], n[3];
        pos(&m, v, p);
        nrm(&m, v, n);
        for (int k = 0; k < 3; k++)
            assert_true(fabs(p[k]) == 1.0);
        /* an axis normal, on the face the vertex is on */
        int axis = -1;
        for (int k = 0; k < 3; k++)
            if (fabs(n[k]) == 1.0)
                axis = k;
        assert_true(axis >= 0);
        assert_true(n[axis] == p[axis]);
    }
    /* each triangle's vertex normals equal its geometric normal */
    for (uint32_t t = 0; t < m.ntris; t++) {
        double a[3], b[3], c[3], e1[3], e2[3], g[3];
        pos(&m, m.idx[3 * t], a);
        pos(&m, m.idx[3 * t + 1], b);
        pos(&m, m.idx[3 * t + 2], c);
        for (int k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = c[k] - a[k];
        }
        cross3(e1, e2, g);
        double lg = len3(g);
        for (int j = 0; j < 3; j++) {
            double n[3];
            nrm(&m, m.idx[3 * t + j], n);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(n[k] - g[k] / lg) <= 1e-12);
        }
    }
    assert_true(fabs(mesh_area(&m) - 24.0) <= 1e-9);
    assert_int_equal(check_winding(&m), 0);
    sc_mesh_free(&m);
}

static void test_obj_cube_computed_normals(void **state)
{
    (void)state;
    sc_mesh m;
    load_ok(&m, "cube_nonormals.obj");
    assert_int_equal(m.nverts, 8);
    assert_int_equal(m.ntris, 12);
    /* area-weighted normals recomputed here from the triangles */
    double acc[8][3] = {{0}};
    for (uint32_t t = 0; t < m.ntris; t++) {
        double a[3], b[3], c[3], e1[3], e2[3], g[3];
        pos(&m, m.idx[3 * t], a);
        pos(&m, m.idx[3 * t + 1], b);
        pos(&m, m.idx[3 * t + 2], c);
        for (int k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = c[k] - a[k];
        }
        cross3(e1, e2, g);
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                acc[m.idx[3 * t + j]][k] += g[k];
    }
    for (uint32_t v = 0; v < m.nverts; v++) {
        double p[3], n[3];
        pos(&m, v, p);
        nrm(&m, v, n);
        double l = len3(acc[v]);
        for (int k = 0; k < 3; k++) {
            assert_true(fabs(n[k] - acc[v][k] / l) <= 1e-6);
            /* outward: each component has the sign of the corner's coordinate */
            assert_true(n[k] * p[k] > 0.3);
        }
    }
    assert_true(fabs(mesh_area(&m) - 24.0) <= 1e-9);
    assert_int_equal(check_winding(&m), 0);
    sc_mesh_free(&m);
}

static void test_obj_polygons(void **state)
{
    (void)state;
    sc_mesh m;
    load_ok(&m, "quad.obj");
    assert_int_equal(m.nverts, 4);
    assert_int_equal(m.ntris, 2);
    assert_true(fabs(mesh_area(&m) - 6.0) <= 1e-9);
    for (uint32_t v = 0; v < m.nverts; v++) {
        assert_true(m.z[v] == 0.5f);
        assert_true(m.nx[v] == 0.0f && m.ny[v] == 0.0f && m.nz[v] == 1.0f);
    }
    assert_int_equal(check_winding(&m), 0);
    sc_mesh_free(&m);

    load_ok(&m, "pentagon.obj"); /* CRLF line ends */
    assert_int_equal(m.nverts, 5);
    assert_int_equal(m.ntris, 3);
    /* regular pentagon of circumradius 2: (5 / 2) R^2 sin 72 degrees */
    assert_true(fabs(mesh_area(&m) - 2.5 * 4.0 * sin(72.0 * 3.14159265358979323846 / 180.0)) <=
                1e-5);
    for (uint32_t v = 0; v < m.nverts; v++)
        assert_true(fabs((double)m.ny[v] - 1.0) <= 1e-7);
    assert_int_equal(check_winding(&m), 0);
    sc_mesh_free(&m);

    load_ok(&m, "partial_normals.obj");
    assert_int_equal(m.nverts, 4);
    assert_int_equal(m.ntris, 2);
    for (uint32_t v = 0; v < m.nverts; v++)
        assert_true(m.nx[v] == 0.0f && m.ny[v] == 0.0f && m.nz[v] == 1.0f);
    sc_mesh_free(&m);

    load_ok(&m, "zero_normal.obj");
    assert_int_equal(m.nverts, 3);
    for (uint32_t v = 0; v < m.nverts; v++)
        assert_true(m.nx[v] == 0.0f && m.ny[v] == 0.0f && m.nz[v] == 1.0f);
    sc_mesh_free(&m);
}

static void load_bad(const char *path, const char *needle1, const char *needle2)
{
    sc_mesh m;
    char err[512] = "";
    memset(&m, 0xA5, sizeof m);
    assert_int_equal(sc_mesh_load_obj(&m, path, err, sizeof err), -1);
    assert_true(is_zero_mesh(&m));
    if (strncmp(err, path, strlen(path)) != 0 || (needle1 && !strstr(err, needle1)) ||
        (needle2 && !strstr(err, needle2))) {
        print_error("message \"%s\" (wanted the path, \"%s\", \"%s\")\n", err,
                    needle1 ? needle1 : "", needle2 ? needle2 : "");
        fail();
    }
}

static void test_obj_rejected(void **state)
{
    (void)state;
    load_bad(DATA_DIR "bad_index.obj", ":5: vertex index 4", "tinyobjloader: Vertex indices out");
    load_bad(DATA_DIR "bad_negative_index.obj", ":5: vertex index -4", "out of range");
    load_bad(DATA_DIR "bad_normal_index.obj", ":6: normal index 2", "out of range");
    load_bad(DATA_DIR "zero_index.obj", ":5: vertex index 0",
             "tinyobjloader: Failed parse `f' line");
    load_bad(DATA_DIR "garbage_number.obj", ":3: malformed number 'abc'", NULL);
    load_bad(DATA_DIR "nonfinite.obj", ":4: non-finite number '1e999'", NULL);
    load_bad(DATA_DIR "short_face.obj", ":5: face with 2 vertices", NULL);
    load_bad(DATA_DIR "empty.obj", ": no faces", NULL);
    load_bad(DATA_DIR "nofaces.obj", ": no faces", NULL);
    load_bad(DATA_DIR "does_not_exist.obj", ": cannot open", "No such file");
    load_bad(TG_SOURCE_ROOT "/tests/scene/data", ": not a regular file", NULL);

    /* larger than 256 MiB: refused before reading (a sparse file) */
    char tmpl[] = "/tmp/test_mesh_big_XXXXXX";
    int fd = mkstemp(tmpl);
    assert_true(fd >= 0);
    int trunc = ftruncate(fd, (off_t)SC_MESH_MAX_OBJ_BYTES + 1);
    close(fd);
    if (trunc == 0)
        load_bad(tmpl, "larger than the limit", NULL);
    unlink(tmpl);

    /* the message is truncated to errlen, NUL-terminated; err may be NULL */
    sc_mesh m;
    char small[10];
    memset(small, 'x', sizeof small);
    assert_int_equal(sc_mesh_load_obj(&m, DATA_DIR "empty.obj", small, sizeof small), -1);
    assert_int_equal(strlen(small), sizeof small - 1);
    assert_int_equal(sc_mesh_load_obj(&m, DATA_DIR "empty.obj", NULL, 0), -1);
    assert_true(is_zero_mesh(&m));
    assert_int_equal(sc_mesh_load_obj(&m, NULL, NULL, 0), -1);
    assert_int_equal(sc_mesh_load_obj(NULL, DATA_DIR "quad.obj", NULL, 0), -1);
}

/* ---- invalid arguments ----------------------------------------------------------------------- */

#define EXPECT_INVALID(call, what)                                                               \
    do {                                                                                         \
        sc_mesh m_;                                                                              \
        char err_[256] = "";                                                                     \
        memset(&m_, 0xA5, sizeof m_);                                                            \
        sc_mesh *m = &m_;                                                                        \
        char *err = err_;                                                                        \
        size_t errlen = sizeof err_;                                                             \
        assert_int_equal((call), -1);                                                            \
        assert_true(is_zero_mesh(&m_));                                                          \
        if (strncmp(err_, what, strlen(what)) != 0) {                                            \
            print_error("message \"%s\" does not start with \"%s\"\n", err_, what);              \
            fail();                                                                              \
        }                                                                                        \
        (void)m;                                                                                 \
        (void)err;                                                                               \
        (void)errlen;                                                                            \
    } while (0)

static void test_invalid_arguments(void **state)
{
    (void)state;
    const float nan = NAN, inf = INFINITY;
    EXPECT_INVALID(sc_mesh_teapot(m, 0, err, errlen), "teapot: level");
    EXPECT_INVALID(sc_mesh_teapot(m, 65, err, errlen), "teapot: level");
    EXPECT_INVALID(sc_mesh_teapot(m, -3, err, errlen), "teapot: level");

    EXPECT_INVALID(sc_mesh_torus(m, 0.0f, 0.5f, 8, 8, err, errlen), "torus: major");
    EXPECT_INVALID(sc_mesh_torus(m, -1.0f, 0.5f, 8, 8, err, errlen), "torus: major");
    EXPECT_INVALID(sc_mesh_torus(m, nan, 0.5f, 8, 8, err, errlen), "torus: major");
    EXPECT_INVALID(sc_mesh_torus(m, inf, 0.5f, 8, 8, err, errlen), "torus: major");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 0.0f, 8, 8, err, errlen), "torus: minor");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, nan, 8, 8, err, errlen), "torus: minor");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 1.0f, 8, 8, err, errlen), "torus: minor");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 0.5f, 2, 8, err, errlen), "torus: segments");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 0.5f, 4097, 8, err, errlen), "torus: segments");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 0.5f, 8, 2, err, errlen), "torus: rings");
    EXPECT_INVALID(sc_mesh_torus(m, 1.0f, 0.5f, 8, 4097, err, errlen), "torus: rings");

    EXPECT_INVALID(sc_mesh_sphere(m, 0.0f, 8, 8, err, errlen), "sphere: radius");
    EXPECT_INVALID(sc_mesh_sphere(m, -inf, 8, 8, err, errlen), "sphere: radius");
    EXPECT_INVALID(sc_mesh_sphere(m, nan, 8, 8, err, errlen), "sphere: radius");
    EXPECT_INVALID(sc_mesh_sphere(m, 1.0f, 2, 8, err, errlen), "sphere: segments");
    EXPECT_INVALID(sc_mesh_sphere(m, 1.0f, 8, 1, err, errlen), "sphere: rings");
    EXPECT_INVALID(sc_mesh_sphere(m, 1.0f, 8, 4097, err, errlen), "sphere: rings");
    EXPECT_INVALID(sc_mesh_sphere(m, 1.0f, -8, 8, err, errlen), "sphere: segments");

    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 0.0f, 1.0f, 8, 4, 2, err, errlen),
                   "cylinder: radius");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, nan, 8, 4, 2, err, errlen),
                   "cylinder: height");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, -1.0f, 8, 4, 2, err, errlen),
                   "cylinder: height");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 2, 4, 2, err, errlen),
                   "cylinder: segments");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 8, 1, 2, err, errlen),
                   "cylinder: rings");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 8, 4, 1, err, errlen),
                   "cylinder: bones");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 8, 4, 5, err, errlen),
                   "cylinder: bones");
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 8, 4, 0, err, errlen),
                   "cylinder: bones");
    /* within every parameter range but above the 16M vertex cap: refused before allocating
     * ((4096 + 3) * 4096 + 2 vertices) */
    EXPECT_INVALID(sc_mesh_cylinder_skinned(m, 1.0f, 1.0f, 4096, 4096, 4, err, errlen),
                   "cylinder: 16789506 vertices exceed the limit");

    /* NULL mesh, NULL or short err */
    assert_int_equal(sc_mesh_teapot(NULL, 4, NULL, 0), -1);
    assert_int_equal(sc_mesh_torus(NULL, 1.0f, 0.5f, 8, 8, NULL, 0), -1);
    assert_int_equal(sc_mesh_sphere(NULL, 1.0f, 8, 8, NULL, 0), -1);
    assert_int_equal(sc_mesh_cylinder_skinned(NULL, 1.0f, 1.0f, 8, 4, 2, NULL, 0), -1);
    sc_mesh m;
    assert_int_equal(sc_mesh_teapot(&m, 0, NULL, 0), -1);
    assert_true(is_zero_mesh(&m));
    char small[6];
    memset(small, 'x', sizeof small);
    assert_int_equal(sc_mesh_sphere(&m, 1.0f, 8, 0, small, sizeof small), -1);
    assert_string_equal(small, "spher");
    memset(small, 'x', sizeof small);
    assert_int_equal(sc_mesh_sphere(&m, 1.0f, 8, 0, small, 0), -1);
    assert_true(small[0] == 'x');
}

static void test_free_twice(void **state)
{
    (void)state;
    sc_mesh m;
    memset(&m, 0, sizeof m);
    sc_mesh_free(&m); /* zeroed mesh */
    assert_true(is_zero_mesh(&m));
    assert_int_equal(sc_mesh_cylinder_skinned(&m, 1.0f, 2.0f, 8, 4, 4, NULL, 0), 0);
    sc_mesh_free(&m);
    assert_true(is_zero_mesh(&m));
    sc_mesh_free(&m);
    assert_true(is_zero_mesh(&m));
    sc_mesh_free(NULL);
    load_ok(&m, "cube_normals.obj");
    sc_mesh_free(&m);
    sc_mesh_free(&m);
    assert_true(is_zero_mesh(&m));
}

/* Texture coordinates (mesh.h), by hand: the sphere's parametrization (u = j / segments from
 * +x, v = 1 - ring / rings, poles (0.5, 1) and (0.5, 0)); the torus's (i / segments, j /
 * rings); the cylinder's side (j / segments, y / height) and caps (the disc onto [0,1]^2);
 * the cylindrical projection of the teapot and OBJ meshes (u from atan2(-z, x), v over the
 * height). */
static void test_uv(void **state)
{
    (void)state;
    sc_mesh m;
    /* sphere 8 x 4: vertex 1 + (k - 1) 8 + j at ring k, column j */
    assert_int_equal(sc_mesh_sphere(&m, 2.0f, 8, 4, NULL, 0), 0);
    assert_true(m.u[0] == 0.5f && m.v[0] == 1.0f);                       /* north pole */
    assert_true(m.u[m.nverts - 1] == 0.5f && m.v[m.nverts - 1] == 0.0f); /* south pole */
    assert_true(m.u[1] == 0.0f && m.v[1] == 0.75f);                      /* k 1, j 0: +x side */
    assert_true(m.u[1 + 8 + 2] == 0.25f && m.v[1 + 8 + 2] == 0.5f);      /* k 2, j 2 */
    /* j 2 is theta = 90 degrees: towards -z (x = r sin phi cos theta, z = -r sin phi sin theta) */
    assert_true(fabsf(m.z[1 + 8 + 2] + 2.0f) < 1e-6f && fabsf(m.x[1 + 8 + 2]) < 1e-6f);
    sc_mesh_free(&m);
    /* torus 8 x 4: vertex i 4 + j */
    assert_int_equal(sc_mesh_torus(&m, 1.0f, 0.25f, 8, 4, NULL, 0), 0);
    assert_true(m.u[3 * 4 + 1] == 0.375f && m.v[3 * 4 + 1] == 0.25f);
    sc_mesh_free(&m);
    /* cylinder 8 segments, 2 rings, height 2: side vertex k 8 + j; caps from (2 + 1) 8 */
    assert_int_equal(sc_mesh_cylinder_skinned(&m, 0.5f, 2.0f, 8, 2, 2, NULL, 0), 0);
    assert_true(m.u[1 * 8 + 6] == 0.75f && m.v[1 * 8 + 6] == 0.5f); /* y = 1 of 2 */
    assert_true(m.u[2 * 8 + 0] == 0.0f && m.v[2 * 8 + 0] == 1.0f);
    uint32_t cap0 = 3 * 8;
    assert_true(m.u[cap0 + 0] == 1.0f && m.v[cap0 + 0] == 0.5f);         /* (+r, 0, 0) */
    assert_true(fabsf(m.u[cap0 + 2] - 0.5f) < 1e-6f && m.v[cap0 + 2] == 1.0f); /* (0, 0, -r) */
    assert_true(m.u[m.nverts - 1] == 0.5f && m.v[m.nverts - 1] == 0.5f); /* a cap centre */
    sc_mesh_free(&m);
    /* quad.obj: z = 0.5 everywhere, x 0..4, y 0..2: u = atan2(-0.5, x) / 2 pi + 1 (below 0),
     * v = y / 2 */
    load_ok(&m, "quad.obj");
    for (uint32_t i = 0; i < m.nverts; i++) {
        double u = atan2(-0.5, (double)m.x[i]) / (2.0 * 3.14159265358979323846) + 1.0;
        assert_true(fabs((double)m.u[i] - u) < 1e-6);
        assert_true(fabs((double)m.v[i] - (double)m.y[i] / 2.0) < 1e-6);
    }
    sc_mesh_free(&m);
    /* teapot: v 0 at the bottom (y = 0), 1 at the knob's top (y = 3.15); the spout tip (+x,
     * z = 0) at u = 0 */
    assert_int_equal(sc_mesh_teapot(&m, 4, NULL, 0), 0);
    uint32_t top = 0, tip = 0;
    for (uint32_t i = 1; i < m.nverts; i++) {
        top = m.y[i] > m.y[top] ? i : top;
        tip = m.x[i] > m.x[tip] ? i : tip;
    }
    assert_true(m.v[top] == 1.0f);
    assert_true(fabsf(m.z[tip]) < 1e-6f && m.u[tip] == 0.0f);
    sc_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_uv),
        cmocka_unit_test(test_torus),
        cmocka_unit_test(test_cylinder),
        cmocka_unit_test(test_teapot_counts),
        cmocka_unit_test(test_teapot_corners),
        cmocka_unit_test(test_teapot_normals),
        cmocka_unit_test(test_teapot_orientation),
        cmocka_unit_test(test_teapot_bbox),
        cmocka_unit_test(test_teapot_winding),
        cmocka_unit_test(test_obj_cube_normals),
        cmocka_unit_test(test_obj_cube_computed_normals),
        cmocka_unit_test(test_obj_polygons),
        cmocka_unit_test(test_obj_rejected),
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_free_twice),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
