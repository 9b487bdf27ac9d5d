/* test_fidelity.c - the exact tier is no less accurate than a plain float evaluation in Mesa's
 * order of operations (tests/mesa_order.c), per case class and per distance from the rim of the
 * sphere map, both measured against the double-precision oracle (tests/oracle.c).
 *
 * The rim is where the sphere map's m goes to 0 (|(s, t) - (0.5, 0.5)| -> 0.5): the reflection
 * vector R at the map's singular direction R_s (GL and D3D GL-verbatim (0,0,-1), D3D LH-mirror
 * (0,0,1)). The distance from the rim is dist = |R - R_s| with R from the oracle (m = 2 dist in
 * GL; test_hardcases.c uses the same measure). Bins: off the rim (dist >= 1), then [1e-1, 1),
 * [1e-2, 1e-1), ... [1e-5, 1e-4) and "1e-6" = [0, 1e-5). Near the rim every float evaluation's
 * error grows like u/dist; what is compared is whose rounding is smaller.
 *
 * Each class draws camera-space configurations (a position in front of the eye and a normal
 * chosen so that the reflection lands at a target distance from R_s, log-uniform over the
 * class's range, plus a share of unconstrained ones), maps them back to object space through a
 * random camera matrix (rounded to float; the oracle, texgen and the comparator all see the
 * same float inputs), runs texgen's exact tier on the active ISA (test_isa.c checks every ISA
 * gives the same bits) and the comparator, and takes the maximum absolute error of s, t (the
 * reflection classes: max |got - want| / max(1, |want|inf) over x, y, z) per bin. It requires
 * texgen's maximum <= the comparator's in every bin with at least MIN_BIN samples and prints
 * both. The exact tier evaluates this order itself (README, "ISAs, dispatch and tiers"), so
 * where its lean formulas apply the two agree bit for bit; the test prints how often, and
 * compares only errors, so that another order is allowed as long as it is no less accurate.
 * Deterministic: tu_seed() (TEXGEN_SEED). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesa_order.h"
#include "oracle.h"
#include "testutil.h"
#include "texgen.h"

#define PI 3.14159265358979323846
#define NBINS 7
#define SCENES 160
#define PER_SCENE 128 /* 20480 vertices per class */
#define MIN_BIN 200

static const char *const bin_name[NBINS] = {"off rim", "1e-1", "1e-2", "1e-3",
                                            "1e-4",    "1e-5", "1e-6"};

static int bin_of(double dist)
{
    if (dist >= 1.0)
        return 0;
    for (int b = 1; b < NBINS - 1; b++)
        if (dist >= pow(10.0, -b))
            return b;
    return NBINS - 1;
}

typedef enum kind { K_REFLECT, K_SPHERE } kind;
typedef enum normals {
    NRM_NONUNIT,     /* camera-space N of random length, not normalized */
    NRM_RIM_NONUNIT, /* R off the unit sphere: N's length follows (not normalized) */
    NRM_NORMALIZE,   /* object normals of random length, normalized by the state */
    NRM_UNIT,        /* rigid camera, unit object normals, not normalized */
    NRM_UVSPHERE,    /* rigid camera, a unit-sphere mesh: position = radius * normal */
} normals;

typedef struct fclass {
    const char *name;
    tg_api api;
    kind kind;
    normals nrm;
    int spheremap;    /* D3D: tg_spheremap_policy */
    double dmin;      /* rim-targeted samples: dist log-uniform in [dmin, 1] */
} fclass;

static const fclass classes[] = {
    {"GL reflection map, non-unit normals", TG_API_GL, K_REFLECT, NRM_NONUNIT, 0, 0},
    {"GL sphere map, non-unit normals, no normalize", TG_API_GL, K_SPHERE, NRM_RIM_NONUNIT, 0,
     1e-2},
    {"GL sphere map, UV-sphere mesh", TG_API_GL, K_SPHERE, NRM_UVSPHERE, 0, 1e-6},
    {"GL sphere map, GL_NORMALIZE", TG_API_GL, K_SPHERE, NRM_NORMALIZE, 0, 1e-6},
    {"GL sphere map, unit normals", TG_API_GL, K_SPHERE, NRM_UNIT, 0, 1e-6},
    {"D3D reflection vector, local viewer, NORMALIZENORMALS", TG_API_D3D, K_REFLECT,
     NRM_NORMALIZE, 0, 0},
    {"D3D SPHEREMAP LH-mirror, NORMALIZENORMALS", TG_API_D3D, K_SPHERE, NRM_NORMALIZE,
     TG_SPHEREMAP_LH_MIRROR, 1e-6},
    {"D3D SPHEREMAP GL-verbatim, NORMALIZENORMALS", TG_API_D3D, K_SPHERE, NRM_NORMALIZE,
     TG_SPHEREMAP_GL_VERBATIM, 1e-6},
};
#define NCLASSES (sizeof classes / sizeof classes[0])

/* ---- small double vector helpers ---- */

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void unit(double v[3])
{
    double l = sqrt(dot(v, v));
    for (int k = 0; k < 3; k++)
        v[k] /= l;
}

/* a random unit vector perpendicular to the unit vector a */
static void perp(tu_rng *r, const double a[3], double w[3])
{
    double v[3];
    for (;;) {
        tu_unit_vector(r, v);
        double d = dot(v, a);
        for (int k = 0; k < 3; k++)
            w[k] = v[k] - d * a[k];
        if (dot(w, w) > 1e-2)
            break;
    }
    unit(w);
}

/* ---- scenes: the camera matrix and its inverse ---- */

typedef struct scene {
    tg_state st;
    double a[3][3], t[3]; /* camera = object * a + t (the double matrix the oracle uses) */
    double ainv[3][3];
    float sgn;            /* the comparator's sphere-map sign */
    double rs[3];         /* the singular direction R_s */
    double front;         /* +1: D3D (the eye looks along +z), -1: GL */
} scene;

static void inv3(const double a[3][3], double o[3][3])
{
    double c[3][3];
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, q1 = (q + 1) % 3, q2 = (q + 2) % 3;
            c[r][q] = a[r1][q1] * a[r2][q2] - a[r1][q2] * a[r2][q1];
        }
    double det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++)
            o[r][q] = c[q][r] / det; /* inverse = adjugate / det */
}

static void make_scene(tu_rng *r, const fclass *fc, scene *sc)
{
    int rigid = fc->nrm == NRM_UNIT || fc->nrm == NRM_UVSPHERE;
    float m[16];
    double d4[4][4];
    if (fc->api == TG_API_GL) {
        tg_state_init_gl(&sc->st);
        if (fc->kind == K_SPHERE) {
            sc->st.stage[0].gl_texgen[0] = sc->st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
        } else {
            for (int c = 0; c < 3; c++)
                sc->st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        }
        sc->st.gl_normalize = fc->nrm == NRM_NORMALIZE;
        tu_random_affine(r, m, rigid ? 1.0 : 0.5, rigid ? 1.0 : 2.0, 2.0, 0);
        m[14] = (float)(m[14] - 4.0f); /* the object a few units in front of the eye */
        memcpy(sc->st.modelview, m, sizeof m);
        for (int i = 0; i < 16; i++)
            d4[i / 4][i % 4] = (double)m[i];
        sc->front = -1.0;
    } else {
        tg_state_init_d3d(&sc->st);
        sc->st.stage[0].texcoord_index =
            fc->kind == K_SPHERE ? TG_TCI_SPHEREMAP : TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        sc->st.spheremap = (tg_spheremap_policy)fc->spheremap;
        sc->st.normalize_normals = fc->nrm == NRM_NORMALIZE;
        float w[16], v[16];
        tu_random_affine(r, w, rigid ? 1.0 : 0.5, rigid ? 1.0 : 2.0, 1.0, !rigid);
        tu_random_affine(r, v, 1.0, 1.0, 1.0, 0);
        v[14] = (float)(v[14] + 4.0f);
        memcpy(sc->st.world[0], w, sizeof w);
        memcpy(sc->st.view, v, sizeof v);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0.0;
                for (int q = 0; q < 4; q++)
                    s += (double)w[4 * i + q] * (double)v[4 * q + j];
                d4[i][j] = s;
            }
        sc->front = 1.0;
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            sc->a[i][j] = d4[i][j];
        sc->t[i] = d4[3][i];
    }
    inv3(sc->a, sc->ainv);
    int lh = fc->api == TG_API_D3D && fc->spheremap == TG_SPHEREMAP_LH_MIRROR;
    sc->sgn = lh ? -1.0f : 1.0f;
    sc->rs[0] = sc->rs[1] = 0.0;
    sc->rs[2] = lh ? 1.0 : -1.0;
}

/* object-space float inputs of a camera-space position P and normal N */
static void to_object(const scene *sc, const double P[3], const double N[3], float p[3], float n[3])
{
    for (int k = 0; k < 3; k++) {
        double po = 0.0, no = 0.0;
        for (int j = 0; j < 3; j++) {
            po += (P[j] - sc->t[j]) * sc->ainv[j][k]; /* (P - t) * a^-1 */
            no += N[j] * sc->a[k][j];                 /* N * a^T: n * (a^-1)^T = N */
        }
        p[k] = (float)po;
        n[k] = (float)no;
    }
}

/* a camera-space position in front of the eye */
static void random_position(tu_rng *r, const scene *sc, double P[3])
{
    double z = tu_uniform(r, 2.0, 8.0);
    P[0] = tu_uniform(r, -0.6, 0.6) * z;
    P[1] = tu_uniform(r, -0.6, 0.6) * z;
    P[2] = sc->front * z;
}

/* A target reflection vector at distance dist from R_s: on the unit sphere, or (off_sphere)
 * anywhere at that distance. */
static void target_r(tu_rng *r, const scene *sc, double dist, int off_sphere, double R[3])
{
    double w[3];
    if (off_sphere) {
        tu_unit_vector(r, w);
        for (int k = 0; k < 3; k++)
            R[k] = sc->rs[k] + dist * w[k];
        return;
    }
    perp(r, sc->rs, w);
    double th = 2.0 * asin(fmin(dist, 2.0) / 2.0); /* |R - R_s| = 2 sin(th/2) */
    for (int k = 0; k < 3; k++)
        R[k] = cos(th) * sc->rs[k] + sin(th) * w[k];
}

/* One vertex of the class: object-space position and normal. */
static void make_vertex(tu_rng *r, const fclass *fc, const scene *sc, float p[3], float n[3])
{
    double P[3], N[3], u[3], R[3];
    int rim = fc->kind == K_SPHERE && tu_uniform(r, 0.0, 1.0) < 0.875;
    double dist = rim ? exp(tu_uniform(r, log(fc->dmin), 0.0)) : 0.0;
    if (fc->nrm == NRM_UVSPHERE) {
        /* the sphere |p| = rho about the object origin, at the camera translation C; the
         * vertex at C + rho N with N the outward unit normal whose reflection is the target (a
         * fixed point: u depends on N) */
        const double *C = sc->t;
        double rho = tu_uniform(r, 0.1, 0.3) * sqrt(dot(C, C));
        if (rim) {
            /* damped iteration; a vertex whose reflection misses the target is drawn again */
            for (int tries = 0;; tries++) {
                target_r(r, sc, dist, 0, R);
                for (int k = 0; k < 3; k++)
                    u[k] = C[k];
                unit(u);
                for (int k = 0; k < 3; k++)
                    N[k] = R[k] - u[k]; /* front-facing: N.u < 0 */
                unit(N);
                for (int it = 0; it < 200; it++) {
                    for (int k = 0; k < 3; k++)
                        u[k] = C[k] + rho * N[k];
                    unit(u);
                    double t[3];
                    for (int k = 0; k < 3; k++)
                        t[k] = R[k] - u[k];
                    unit(t);
                    for (int k = 0; k < 3; k++)
                        N[k] = 0.5 * (N[k] + t[k]);
                    unit(N);
                }
                double d2 = 2.0 * dot(N, u), e[3];
                for (int k = 0; k < 3; k++)
                    e[k] = u[k] - d2 * N[k] - R[k];
                if (sqrt(dot(e, e)) <= 1e-3 * dist || tries > 100)
                    break;
            }
        } else {
            tu_unit_vector(r, N);
        }
        /* object space: n = N * a^T (unit: the camera is rigid), p = rho n */
        double no[3];
        for (int k = 0; k < 3; k++) {
            no[k] = 0.0;
            for (int j = 0; j < 3; j++)
                no[k] += N[j] * sc->a[k][j];
        }
        for (int k = 0; k < 3; k++) {
            n[k] = (float)no[k];
            p[k] = (float)(rho * no[k]);
        }
        return;
    }
    random_position(r, sc, P);
    for (int k = 0; k < 3; k++)
        u[k] = P[k];
    unit(u);
    if (rim) {
        int off = fc->nrm == NRM_RIM_NONUNIT;
        for (int tries = 0;; tries++) {
            target_r(r, sc, dist, off, R);
            for (int k = 0; k < 3; k++)
                N[k] = u[k] - R[k];
            double wu = dot(N, u), w2 = dot(N, N);
            /* N = -l w/|w| (front-facing; R is even in N) */
            if (wu > 1e-3 * sqrt(w2) || tries > 100) {
                /* R = u - 2 (N.u) N for N = l w/|w| with l^2 = |w|^2 / (2 w.u) */
                double l = off ? sqrt(w2 / (2.0 * wu)) : 1.0;
                unit(N);
                for (int k = 0; k < 3; k++)
                    N[k] *= -l;
                break;
            }
        }
    } else {
        tu_unit_vector(r, N);
        if (fc->nrm == NRM_NONUNIT || fc->nrm == NRM_RIM_NONUNIT) {
            double l = exp(tu_uniform(r, log(0.25), log(4.0)));
            for (int k = 0; k < 3; k++)
                N[k] *= l;
        }
    }
    if (fc->nrm == NRM_NORMALIZE) { /* the state normalizes: any length */
        double l = exp(tu_uniform(r, log(0.25), log(4.0)));
        for (int k = 0; k < 3; k++)
            N[k] *= l;
    }
    if (fc->nrm == NRM_UNIT) /* the camera is rigid: a unit N is a unit n */
        unit(N);
    to_object(sc, P, N, p, n);
}

/* ---- measurement ---- */

typedef struct bins {
    size_t same; /* vertices where texgen and the comparator agree bit for bit */
    size_t n[NBINS];
    double tg[NBINS], mo[NBINS];
    double dist_lo[NBINS]; /* smallest dist seen in the bin */
} bins;

static oracle_vertex ov(const float p[3], const float n[3])
{
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.x = (double)p[0], v.y = (double)p[1], v.z = (double)p[2];
    v.nx = (double)n[0], v.ny = (double)n[1], v.nz = (double)n[2];
    return v;
}

/* |R - R_s| of the oracle's reflection vector */
static double oracle_dist(const scene *sc, const oracle_vertex *v)
{
    tg_state s2 = sc->st;
    if (s2.api == TG_API_GL) {
        for (int c = 0; c < 3; c++)
            s2.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        s2.stage[0].gl_texgen[3] = TG_GL_NONE;
    } else {
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    }
    double R[4];
    assert_int_equal(oracle_eval(&s2, v, R), 0);
    double d[3] = {R[0] - sc->rs[0], R[1] - sc->rs[1], R[2] - sc->rs[2]};
    return sqrt(dot(d, d));
}

static double err_of(const fclass *fc, const double want[4], const float got[3])
{
    if (fc->kind == K_SPHERE)
        return fmax(tu_abs_err((double)got[0], want[0]), tu_abs_err((double)got[1], want[1]));
    double scale = 1.0, e = 0.0;
    for (int c = 0; c < 3; c++)
        scale = fmax(scale, fabs(want[c]));
    for (int c = 0; c < 3; c++)
        e = fmax(e, tu_abs_err((double)got[c], want[c]));
    return e / scale;
}

static void measure_class(size_t ci, bins *b)
{
    const fclass *fc = &classes[ci];
    memset(b, 0, sizeof *b);
    for (int k = 0; k < NBINS; k++)
        b->dist_lo[k] = HUGE_VAL;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ (UINT64_C(0xF1DE11A7) * (ci + 1)));
    static float x[PER_SCENE], y[PER_SCENE], z[PER_SCENE], nx[PER_SCENE], ny[PER_SCENE],
        nz[PER_SCENE], o[3][PER_SCENE];
    for (int s = 0; s < SCENES; s++) {
        scene sc;
        make_scene(&r, fc, &sc);
        mo_consts mk;
        assert_int_equal(mo_consts_of(&sc.st, &mk), 0);
        for (int i = 0; i < PER_SCENE; i++) {
            float p[3], n[3];
            make_vertex(&r, fc, &sc, p, n);
            x[i] = p[0], y[i] = p[1], z[i] = p[2];
            nx[i] = n[0], ny[i] = n[1], nz[i] = n[2];
        }
        tg_soa_in in = {.x = x, .y = y, .z = z, .nx = nx, .ny = ny, .nz = nz};
        tg_soa_out out = {.c = {o[0], o[1], o[2]}, .count = fc->kind == K_SPHERE ? 2 : 3};
        assert_int_equal(tg_eval_soa(&sc.st, &in, &out, PER_SCENE), TG_OK);
        for (int i = 0; i < PER_SCENE; i++) {
            float p[3] = {x[i], y[i], z[i]}, n[3] = {nx[i], ny[i], nz[i]};
            oracle_vertex v = ov(p, n);
            double want[4];
            assert_int_equal(oracle_eval(&sc.st, &v, want), 0);
            float got[3] = {o[0][i], o[1][i], fc->kind == K_SPHERE ? 0.0f : o[2][i]};
            float cmp[3];
            int bin = 0;
            if (fc->kind == K_SPHERE) {
                mo_sphere(&mk, p, n, sc.sgn, cmp);
                double dist = oracle_dist(&sc, &v);
                bin = bin_of(dist);
                b->dist_lo[bin] = fmin(b->dist_lo[bin], dist);
            } else {
                mo_reflect(&mk, p, n, cmp);
            }
            b->n[bin]++;
            b->same += tu_same_bits(got[0], cmp[0]) && tu_same_bits(got[1], cmp[1]) &&
                       (fc->kind == K_SPHERE || tu_same_bits(got[2], cmp[2]));
            b->tg[bin] = fmax(b->tg[bin], err_of(fc, want, got));
            b->mo[bin] = fmax(b->mo[bin], err_of(fc, want, cmp));
        }
    }
}

static void test_exact_no_worse_than_mesa_order(void **state)
{
    (void)state;
    int bad = 0;
    print_message("max |error| against the double oracle, texgen exact tier (active ISA %s) "
                  "vs Mesa's float order; bins by dist = |R - R_s|\n",
                  tg_isa_name(tg_isa_active()));
    print_message("| class | dist | vertices | texgen exact | Mesa order | ratio |\n");
    print_message("|---|---|---|---|---|---|\n");
    for (size_t ci = 0; ci < NCLASSES; ci++) {
        bins b;
        measure_class(ci, &b);
        size_t total = 0;
        for (int k = 0; k < NBINS; k++) {
            if (!b.n[k])
                continue;
            total += b.n[k];
            int enough = b.n[k] >= MIN_BIN;
            int worse = enough && b.tg[k] > b.mo[k];
            bad += worse;
            print_message("| %s | %s | %zu | %.2e | %.2e | %.2f%s |\n", classes[ci].name,
                          classes[ci].kind == K_SPHERE ? bin_name[k] : "all", b.n[k], b.tg[k],
                          b.mo[k], b.mo[k] > 0.0 ? b.tg[k] / b.mo[k] : 0.0,
                          worse ? " WORSE" : enough ? "" : " (few samples, not checked)");
        }
        print_message("(%s: texgen and the comparator agree bit for bit on %zu of %zu vertices)\n",
                      classes[ci].name, b.same, total);
    }
    if (bad) {
        print_error("texgen's exact tier is less accurate than Mesa's float order in %d bin%s\n",
                    bad, bad > 1 ? "s" : "");
        fail();
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_no_worse_than_mesa_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
