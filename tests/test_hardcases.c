/* test_hardcases.c - singularities, extreme magnitudes and non-finite inputs, each a named test,
 * checked against the double-precision oracle or against hand-worked values, in GL and D3D
 * conventions.
 *
 * Sphere-map error bound. Let R_s be the singular reflection vector of a convention (GL and
 * D3D GL-verbatim: (0,0,-1); D3D LH-mirror: (0,0,1)) and dist = |R - R_s| (GL: m = 2 dist;
 * LH: |R'| before normalization = dist). Both mappings are (up to a constant) the direction of
 * w = R - R_s, and d(w_x/|w|)/dw has norm <= 1/|w|, so an error dR in the float reflection
 * vector moves s, t by at most |dR| / (2 dist). R = I - 2 (N.I) N is computed from the
 * camera-space P and N (each a few roundings away from exact) with about ten more roundings on
 * quantities of size <= 1 + 2|N|^2, so |dR| <= 32 u (1 + 2|N|^2) with u = 2^-24 is a
 * comfortable budget (a correct float evaluation stays well inside it; the measured worst
 * case is printed). The final division and additions add a few u. The bound used throughout
 * is therefore
 *
 *     |s_lib - s_oracle| <= 16 u (1 + 2|N|^2) / dist + 16 u,
 *
 * which grows like eps/m (in the fast and approx tiers u is that tier's unit, see UT()). The
 * measured worst error/bound ratio is about 0.06 in the exact tier. In the precise tier R is
 * computed in double and only the output is rounded to float, so the first term's u is double's
 * (UA() = 2^-53) and the second is the output's rounding (UT() = 2^-24); its measured ratio is
 * about 0.03 (half an output ulp against 16 u). The naive forms (m from 1 + rz assuming |r| = 1,
 * lengths from unscaled squares) lose to cancellation and overflow instead: their error grows
 * like eps/m^2 and becomes Inf/NaN, and the tests show them failing this same bound where the
 * library meets it. test_sphere_continuity_sweep shows the jump of the mapping at the singular
 * direction and no other. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "texgen.h"
#include "testutil.h"

#define U 0x1p-24 /* unit roundoff of float */
#define PI 3.14159265358979323846
#define DINF ((double)INFINITY)
#define DNAN ((double)NAN)

/* ---- tiers ------------------------------------------------------------------------------------
 * The suite runs once per precision tier (texgen.h: the numerical policy holds in every tier);
 * every state is made through init_d3d / init_gl, which set the tier under test, and every
 * tolerance on a library result is in units of that tier's rounding unit UT(): exact 2^-24,
 * fast (FMA, rsqrt + one Newton step) 2^-21, approx (raw 12-bit rsqrt estimates) 2^-11, precise
 * 2^-24 (its arithmetic is double, so what remains is the rounding of the output to float).
 * Where a bound amplifies the rounding of intermediate values by a condition number (the
 * sphere map's 1/dist, the reflection's cancellation in N.I), it uses UA(), the unit of the
 * tier's arithmetic: UT() in the float tiers, 2^-53 in the precise tier. The precise tier is
 * checked against the long-double oracle (oracle_eval_ld), the others against the double one. */
static tg_tier g_tier = TG_TIER_EXACT;

static double UT(void)
{
    return g_tier == TG_TIER_APPROX ? 0x1p-11 : g_tier == TG_TIER_FAST ? 0x1p-21 : U;
}

static double UA(void)
{
    return g_tier == TG_TIER_PRECISE ? 0x1p-53 : UT();
}

static void init_d3d(tg_state *st)
{
    tg_state_init_d3d(st);
    st->tier = g_tier;
}

static void init_gl(tg_state *st)
{
    tg_state_init_gl(st);
    st->tier = g_tier;
}

/* ---- vertices and evaluation ---------------------------------------------------------------- */

typedef struct hv {
    float p[3], n[3], w[3], t[4];
} hv;

static hv mkv(double px, double py, double pz, double nx, double ny, double nz)
{
    hv v;
    v.p[0] = (float)px;
    v.p[1] = (float)py;
    v.p[2] = (float)pz;
    v.n[0] = (float)nx;
    v.n[1] = (float)ny;
    v.n[2] = (float)nz;
    v.w[0] = 0.25f;
    v.w[1] = 0.125f;
    v.w[2] = 0.375f;
    v.t[0] = 0.25f;
    v.t[1] = 0.5f;
    v.t[2] = 0.75f;
    v.t[3] = 1.25f;
    return v;
}

static oracle_vertex ov_of(const hv *v, uint32_t tex_count)
{
    oracle_vertex o;
    memset(&o, 0, sizeof o);
    o.x = (double)v->p[0];
    o.y = (double)v->p[1];
    o.z = (double)v->p[2];
    o.nx = (double)v->n[0];
    o.ny = (double)v->n[1];
    o.nz = (double)v->n[2];
    for (int k = 0; k < 3; k++)
        o.w[k] = (double)v->w[k];
    for (int k = 0; k < 4; k++)
        o.tex[k] = (double)v->t[k];
    o.tex_count = tex_count;
    return o;
}

static void oracle4(const tg_state *st, const hv *v, uint32_t tex_count, double out[4])
{
    oracle_vertex o = ov_of(v, tex_count);
    int rc = g_tier == TG_TIER_PRECISE ? oracle_eval_ld(st, &o, out) : oracle_eval(st, &o, out);
    if (rc != 0) {
        print_error("the oracle rejects a state the test thinks valid\n");
        fail();
    }
}

static int same_or_both_nan(float a, float b)
{
    return (isnan(a) && isnan(b)) || tu_same_bits(a, b);
}

/* Run the library on n vertices through tg_eval_soa (all streams given, count 4), once as one
 * batch and once vertex by vertex; in the exact and precise tiers both must agree bit for bit
 * (texgen.h: every kernel reproduces the scalar reference), so the SIMD body and the tail paths
 * are both held to every check made on the result. */
static void eval_lib(const tg_state *st, const hv *v, size_t n, uint32_t tex_count, float (*out)[4])
{
    float *a[13], *o[4];
    for (int s = 0; s < 13; s++) {
        a[s] = malloc((n + 1) * sizeof(float));
        assert_non_null(a[s]);
    }
    for (int k = 0; k < 4; k++) {
        o[k] = malloc((n + 1) * sizeof(float));
        assert_non_null(o[k]);
    }
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            a[k][i] = v[i].p[k];
            a[3 + k][i] = v[i].n[k];
            a[6 + k][i] = v[i].w[k];
        }
        for (int k = 0; k < 4; k++)
            a[9 + k][i] = v[i].t[k];
    }
    tg_soa_in in = {a[0],
                    a[1],
                    a[2],
                    a[3],
                    a[4],
                    a[5],
                    {a[6], a[7], a[8]},
                    {{a[9], a[10], a[11], a[12]}},
                    {tex_count},
                    NULL,
                    0};
    tg_soa_out so = {{o[0], o[1], o[2], o[3]}, 4, 0};
    tg_status s = tg_eval_soa(st, &in, &so, n);
    if (s != TG_OK) {
        print_error("tg_eval_soa: %d (%s)\n", (int)s, tg_status_str(s));
        fail();
    }
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 4; k++)
            out[i][k] = o[k][i];
    /* one at a time */
    for (size_t i = 0; i < n; i++) {
        tg_soa_in in1 = in;
        in1.x = a[0] + i;
        in1.y = a[1] + i;
        in1.z = a[2] + i;
        in1.nx = a[3] + i;
        in1.ny = a[4] + i;
        in1.nz = a[5] + i;
        for (int k = 0; k < 3; k++)
            in1.weight[k] = a[6 + k] + i;
        for (int k = 0; k < 4; k++)
            in1.texcoord[0][k] = a[9 + k] + i;
        float one[4];
        tg_soa_out so1 = {{&one[0], &one[1], &one[2], &one[3]}, 4, 0};
        assert_int_equal(tg_eval_soa(st, &in1, &so1, 1), TG_OK);
        if (st->tier == TG_TIER_EXACT || st->tier == TG_TIER_PRECISE)
            for (int k = 0; k < 4; k++)
                if (!same_or_both_nan(one[k], out[i][k])) {
                    print_error("vertex %zu component %d: batch %.9g, alone %.9g (the %s tier "
                                "must be bit-identical)\n",
                                i, k, (double)out[i][k], (double)one[k],
                                st->tier == TG_TIER_EXACT ? "exact" : "precise");
                    fail();
                }
    }
    for (int s2 = 0; s2 < 13; s2++)
        free(a[s2]);
    for (int k = 0; k < 4; k++)
        free(o[k]);
}

static void eval1(const tg_state *st, const hv *v, uint32_t tex_count, float out[4])
{
    float o[1][4];
    eval_lib(st, v, 1, tex_count, o);
    memcpy(out, o[0], sizeof o[0]);
}

/* ---- sphere-map geometry from the oracle ------------------------------------------------------
 */

typedef enum conv { CONV_GL, CONV_LH, CONV_VERBATIM } conv;
static const char *const conv_name[] = {"GL", "D3D LH-mirror", "D3D GL-verbatim"};

static int is_sphere_state(const tg_state *st)
{
    if (st->api == TG_API_D3D)
        return st->stage[0].texcoord_index == TG_TCI_SPHEREMAP;
    return st->stage[0].gl_texgen[0] == TG_GL_SPHERE_MAP ||
           st->stage[0].gl_texgen[1] == TG_GL_SPHERE_MAP;
}

static conv conv_of(const tg_state *st)
{
    if (st->api == TG_API_GL)
        return CONV_GL;
    return st->spheremap == TG_SPHEREMAP_LH_MIRROR ? CONV_LH : CONV_VERBATIM;
}

/* The camera-space reflection vector R and normal N of a sphere-map state, from the oracle. */
static void oracle_rn(const tg_state *st, const hv *v, double R[3], double N[3])
{
    tg_state s2 = *st;
    double o[4];
    if (st->api == TG_API_D3D) {
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        s2.stage[0].ttff = TG_TTFF_DISABLE;
        oracle4(&s2, v, 0, o);
        memcpy(R, o, 3 * sizeof(double));
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        oracle4(&s2, v, 0, o);
        memcpy(N, o, 3 * sizeof(double));
    } else {
        tu_identity(s2.stage[0].texture);
        for (int c = 0; c < 3; c++)
            s2.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        s2.stage[0].gl_texgen[3] = TG_GL_NONE;
        oracle4(&s2, v, 0, o);
        memcpy(R, o, 3 * sizeof(double));
        for (int c = 0; c < 3; c++)
            s2.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
        oracle4(&s2, v, 0, o);
        memcpy(N, o, 3 * sizeof(double));
    }
}

/* The camera-space position P (xyz) and the normal N before any normalization or rescaling,
 * from the oracle. */
static void oracle_pn(const tg_state *st, const hv *v, double P[4], double Nraw[4])
{
    tg_state s2 = *st;
    if (st->api == TG_API_D3D) {
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
        s2.stage[0].ttff = TG_TTFF_DISABLE;
        oracle4(&s2, v, 0, P);
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        s2.normalize_normals = 0;
        oracle4(&s2, v, 0, Nraw);
    } else {
        tu_identity(s2.stage[0].texture);
        for (int k = 0; k < 3; k++)
            s2.stage[0].gl_texgen[k] = TG_GL_EYE_LINEAR;
        s2.stage[0].gl_texgen[3] = TG_GL_NONE;
        for (int k = 0; k < 3; k++)
            for (int e = 0; e < 4; e++)
                s2.stage[0].eye_plane[k][e] = k == e ? 1.0f : 0.0f;
        oracle4(&s2, v, 0, P);
        for (int k = 0; k < 3; k++)
            s2.stage[0].gl_texgen[k] = TG_GL_NORMAL_MAP;
        s2.gl_normalize = 0;
        s2.gl_rescale_normal = 0;
        oracle4(&s2, v, 0, Nraw);
    }
}

static double sing_dist_of(conv c, const double R[3])
{
    double zs = c == CONV_LH ? 1.0 : -1.0;
    return sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - zs) * (R[2] - zs));
}

/* The bound of the file comment. */
static double sphere_bound(double dist, const double N[3])
{
    double scale = 1.0 + 2.0 * (N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
    if (dist == 0.0)
        return 16.0 * UT();
    return 16.0 * UA() * scale / dist + 16.0 * UT();
}

/* Checks s, t of a sphere-map state: finite, in [0,1], within the bound of the oracle. Returns
 * the error (max over s, t); fails the test on a violation. */
static double check_sphere(const tg_state *st, const hv *v, const float got[4], const char *what)
{
    double want[4], R[3], N[3];
    oracle4(st, v, 0, want);
    oracle_rn(st, v, R, N);
    double dist = sing_dist_of(conv_of(st), R);
    double bound = sphere_bound(dist, N);
    double err = 0.0;
    for (int k = 0; k < 2; k++) {
        if (!isfinite(got[k]) || got[k] < 0.0f || got[k] > 1.0f) {
            print_error("%s (%s): component %d = %.9g is not finite in [0,1] (dist %.3g)\n", what,
                        conv_name[conv_of(st)], k, (double)got[k], dist);
            fail();
        }
        double e = fabs((double)got[k] - want[k]);
        if (!(e <= bound)) {
            print_error("%s (%s): component %d = %.9g, oracle %.17g, err %.3g > bound %.3g "
                        "(dist %.3g); vertex p=(%a,%a,%a) n=(%a,%a,%a)\n",
                        what, conv_name[conv_of(st)], k, (double)got[k], want[k], e, bound, dist,
                        (double)v->p[0], (double)v->p[1], (double)v->p[2], (double)v->n[0],
                        (double)v->n[1], (double)v->n[2]);
            fail();
        }
        err = fmax(err, e);
    }
    return err;
}

/* ---- states ------------------------------------------------------------------------------------
 */

static void st_gl_sphere(tg_state *st, int normalize)
{
    init_gl(st);
    st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st->gl_normalize = normalize;
}

static void st_d3d_sphere(tg_state *st, tg_spheremap_policy pol, int local, int normalize)
{
    init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st->spheremap = pol;
    st->local_viewer = local;
    st->normalize_normals = normalize;
}

static void st_conv(tg_state *st, conv c, int normalize)
{
    if (c == CONV_GL)
        st_gl_sphere(st, normalize);
    else
        st_d3d_sphere(st, c == CONV_LH ? TG_SPHEREMAP_LH_MIRROR : TG_SPHEREMAP_GL_VERBATIM, 1,
                      normalize);
}

/* ---- exact singular points ----------------------------------------------------------------- */

typedef struct sing_case {
    const char *what;
    hv v;
} sing_case;

static void expect_center(const tg_state *st, const sing_case *c, size_t nc, float z2, float z3)
{
    hv *v = malloc(nc * sizeof *v);
    float(*out)[4] = malloc(nc * sizeof *out);
    assert_non_null(v);
    assert_non_null(out);
    for (size_t i = 0; i < nc; i++)
        v[i] = c[i].v;
    eval_lib(st, v, nc, 0, out);
    for (size_t i = 0; i < nc; i++) {
        double want[4];
        oracle4(st, &v[i], 0, want);
        /* hand-worked: the singular point maps to the centre; D3D without a texture matrix
         * writes 0 into components 2 and 3 */
        if (!(out[i][0] == 0.5f && out[i][1] == 0.5f && want[0] == 0.5 && want[1] == 0.5)) {
            print_error("%s (%s): got (%.9g, %.9g), oracle (%.9g, %.9g), want (0.5, 0.5)\n",
                        c[i].what, conv_name[conv_of(st)], (double)out[i][0], (double)out[i][1],
                        want[0], want[1]);
            fail();
        }
        if (st->api == TG_API_D3D && !(out[i][2] == z2 && out[i][3] == z3)) {
            print_error("%s: components 2, 3 = (%g, %g), want (%g, %g)\n", c[i].what,
                        (double)out[i][2], (double)out[i][3], (double)z2, (double)z3);
            fail();
        }
    }
    free(v);
    free(out);
}

/* GL: r = (0,0,-1). */
static void test_sphere_singular_gl(void **state)
{
    (void)state;
    const sing_case c[] = {
        {"grazing normal, vertex on the view axis", mkv(0, 0, -1, 1, 0, 0)},
        {"grazing normal (y), vertex at z=-3", mkv(0, 0, -3, 0, 1, 0)},
        {"grazing normal, oblique", mkv(0, 0, -2, 0.6, -0.8, 0)},
        {"vertex behind the eye, normal along the axis", mkv(0, 0, 2, 0, 0, 1)},
        {"vertex behind the eye, normal negated", mkv(0, 0, 2, 0, 0, -1)},
        {"zero normal on the view axis", mkv(0, 0, -5, 0, 0, 0)},
        {"non-unit grazing normal", mkv(0, 0, -1, 3, 0, 0)},
        {"huge distance on the axis", mkv(0, 0, -1e20, 0, 1, 0)},
        {"tiny distance on the axis", mkv(0, 0, -1e-30, 1, 0, 0)},
        {"denormal distance on the axis", mkv(0, 0, -1e-40, 0, 1, 0)},
    };
    const size_t nc = sizeof c / sizeof c[0];
    for (int norm = 0; norm < 2; norm++) {
        tg_state st;
        st_gl_sphere(&st, norm);
        expect_center(&st, c, nc, 0, 0);
        /* a modelview that scales by 2 (exactly): P = 2p, N = n/2, still singular */
        for (int k = 0; k < 3; k++)
            st.modelview[5 * k] = 2.0f;
        expect_center(&st, c, nc, 0, 0);
        /* rescale normal: the same */
        st.gl_rescale_normal = 1;
        expect_center(&st, c, nc, 0, 0);
    }
}

/* D3D LH-mirror: R = (0,0,1); output (0.5, 0.5, 1, 0). */
static void test_sphere_singular_d3d_lh(void **state)
{
    (void)state;
    const sing_case local[] = {
        {"grazing normal, vertex on the view axis", mkv(0, 0, 5, 1, 0, 0)},
        {"grazing normal (oblique)", mkv(0, 0, 1, 0.8, 0.6, 0)},
        {"zero normal on the view axis", mkv(0, 0, 3, 0, 0, 0)},
        {"vertex behind the eye, normal along the axis", mkv(0, 0, -5, 0, 0, 1)},
        {"vertex behind the eye, normal negated", mkv(0, 0, -5, 0, 0, -1)},
        {"huge distance on the axis", mkv(0, 0, 1e20, 0, 1, 0)},
        {"tiny distance on the axis", mkv(0, 0, 1e-30, 1, 0, 0)},
        {"denormal distance on the axis", mkv(0, 0, 1e-41, 0, 1, 0)},
    };
    const sing_case minus_z[] = {
        /* R = (-2NzNx, -2NzNy, 1 - 2Nz^2) = (0,0,1) for Nz = 0 */
        {"non-local, grazing normal", mkv(1, 2, 3, 0, 1, 0)},
        {"non-local, grazing oblique normal", mkv(1, 2, 3, -0.6, 0.8, 0)},
        {"non-local, zero normal", mkv(1, 2, 3, 0, 0, 0)},
    };
    const sing_case doc[] = {
        /* R = 2NzN - (0,0,1) = (0,0,1) for N = (0,0,+-1) */
        {"non-local doc formula, N = +z", mkv(1, 2, 3, 0, 0, 1)},
        {"non-local doc formula, N = -z", mkv(1, 2, 3, 0, 0, -1)},
    };
    for (int norm = 0; norm < 2; norm++) {
        tg_state st;
        st_d3d_sphere(&st, TG_SPHEREMAP_LH_MIRROR, 1, norm);
        expect_center(&st, local, sizeof local / sizeof local[0], 0, 0);
        st.local_viewer = 0;
        st.nonlocal = TG_NONLOCAL_AS_LOCAL;
        expect_center(&st, local, sizeof local / sizeof local[0], 0, 0);
        st.nonlocal = TG_NONLOCAL_VIEWER_MINUS_Z;
        expect_center(&st, minus_z, sizeof minus_z / sizeof minus_z[0], 0, 0);
        st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
        expect_center(&st, doc, sizeof doc / sizeof doc[0], 0, 0);
    }
}

/* D3D GL-verbatim: R = (0,0,-1), the centre of a camera-facing surface; output (0.5,0.5,0,1). */
static void test_sphere_singular_d3d_verbatim(void **state)
{
    (void)state;
    const sing_case local[] = {
        {"camera-facing normal on the view axis", mkv(0, 0, 5, 0, 0, -1)},
        {"back-facing normal on the view axis", mkv(0, 0, 5, 0, 0, 1)},
        {"vertex behind the eye, grazing normal", mkv(0, 0, -5, 1, 0, 0)},
        {"vertex behind the eye, zero normal", mkv(0, 0, -2, 0, 0, 0)},
        {"huge distance, camera-facing", mkv(0, 0, 1e20, 0, 0, -1)},
        {"tiny distance, camera-facing", mkv(0, 0, 1e-30, 0, 0, -1)},
        {"non-unit camera-facing normal", mkv(0, 0, 5, 0, 0, -4)},
    };
    const sing_case minus_z[] = {
        {"non-local, N = -z", mkv(1, 2, 3, 0, 0, -1)},
        {"non-local, N = +z", mkv(1, 2, 3, 0, 0, 1)},
    };
    const sing_case doc[] = {
        {"non-local doc formula, grazing normal", mkv(1, 2, 3, 1, 0, 0)},
        {"non-local doc formula, zero normal", mkv(1, 2, 3, 0, 0, 0)},
    };
    for (int norm = 0; norm < 2; norm++) {
        tg_state st;
        st_d3d_sphere(&st, TG_SPHEREMAP_GL_VERBATIM, 1, norm);
        size_t nl = sizeof local / sizeof local[0];
        /* the non-unit normal is singular only once normalized */
        expect_center(&st, local, norm ? nl : nl - 1, 0, 0);
        st.local_viewer = 0;
        st.nonlocal = TG_NONLOCAL_VIEWER_MINUS_Z;
        expect_center(&st, minus_z, sizeof minus_z / sizeof minus_z[0], 0, 0);
        st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
        expect_center(&st, doc, sizeof doc / sizeof doc[0], 0, 0);
    }
}

/* ---- the neighbourhood of the singular point ------------------------------------------------ */

/* Near-singular vertices of a convention, identity matrices. Family A tilts the normal out of
 * the grazing (GL, LH) or facing (verbatim) position by an angle giving |R - R_s| = d, in
 * direction phi; family B keeps the normal and moves the vertex off the view axis by d; family
 * C is the vertex-behind-the-eye configuration tilted. `hand` gets the exact (s, t) of the
 * double-precision configuration where it has a closed form (family A), else NAN. */
typedef struct near_case {
    hv v;
    double d;
    double hand[2];
} near_case;

static size_t near_cases(conv c, near_case *out, size_t max)
{
    static const double ds[] = {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4,
                                3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7};
    size_t n = 0;
    for (size_t di = 0; di < sizeof ds / sizeof ds[0]; di++)
        for (int dir = 0; dir < 16; dir++) {
            double d = ds[di];
            double phi = 2.0 * PI * (dir / 2) / 8.0 + 0.1;
            double sg = (dir & 1) ? -1.0 : 1.0;
            double cp = cos(phi), sp = sin(phi);
            double th = sg * asin(d / 2.0); /* |R - R_s| = 2 |sin th| = d */
            near_case nc;
            nc.hand[0] = nc.hand[1] = (double)NAN;
            /* family A */
            if (c == CONV_GL) {
                /* u = (0,0,-1); N = (cos th cos phi, cos th sin phi, sin th);
                 * r = u + 2 sin th N; s = 0.5 + sgn(th) cos th cos phi / 2 */
                nc.v = mkv(0, 0, -1, cos(th) * cp, cos(th) * sp, sin(th));
                nc.hand[0] = 0.5 + sg * cos(th) * cp / 2.0;
                nc.hand[1] = 0.5 + sg * cos(th) * sp / 2.0;
            } else if (c == CONV_LH) {
                /* I = (0,0,1); R = I - 2 sin th N; R - ez = -2 sin th N; u = 0.5 - sgn N.x/2 */
                nc.v = mkv(0, 0, 1, cos(th) * cp, cos(th) * sp, sin(th));
                double l = sqrt(cos(th) * cos(th) + sin(th) * sin(th));
                nc.hand[0] = 0.5 - 0.5 * sg * cos(th) * cp / l;
                nc.hand[1] = 0.5 - 0.5 * sg * cos(th) * sp / l;
            } else {
                /* I = (0,0,1); N = (sin th cos phi, sin th sin phi, -cos th);
                 * R = ez + 2 cos th N = (sin 2th cp, sin 2th sp, -cos 2th); m = 4 |sin th|;
                 * s = 0.5 + sgn cos th cos phi / 2 */
                nc.v = mkv(0, 0, 1, sin(th) * cp, sin(th) * sp, -cos(th));
                nc.hand[0] = 0.5 + sg * cos(th) * cp / 2.0;
                nc.hand[1] = 0.5 + sg * cos(th) * sp / 2.0;
            }
            nc.d = d;
            if (n < max)
                out[n++] = nc;
            /* family B: the vertex moves off the axis by d (the normal stays grazing/facing) */
            nc.hand[0] = nc.hand[1] = (double)NAN;
            double z = c == CONV_GL ? -1.0 : 1.0;
            if (c == CONV_VERBATIM)
                nc.v = mkv(d * cp, d * sp, z, 0, 0, -1);
            else
                nc.v = mkv(d * cp, d * sp, z, (dir & 1) ? 1 : 0, (dir & 1) ? 0 : 1, 0);
            if (n < max)
                out[n++] = nc;
            /* family C: vertex behind the eye (GL, LH) or grazing behind the eye (verbatim) */
            if (c == CONV_GL)
                nc.v = mkv(0, 0, 2, sin(th) * cp, sin(th) * sp, cos(th));
            else if (c == CONV_LH)
                nc.v = mkv(0, 0, -2, sin(th) * cp, sin(th) * sp, cos(th));
            else
                nc.v = mkv(0, 0, -2, cos(th) * cp, cos(th) * sp, sin(th));
            if (n < max)
                out[n++] = nc;
        }
    return n;
}

#define MAX_NEAR 1024

static void near_singular(conv c)
{
    static near_case nc[MAX_NEAR];
    size_t n = near_cases(c, nc, MAX_NEAR);
    hv *v = malloc(n * sizeof *v);
    float(*out)[4] = malloc(n * sizeof *out);
    assert_non_null(v);
    assert_non_null(out);
    for (size_t i = 0; i < n; i++)
        v[i] = nc[i].v;
    for (int norm = 0; norm < 2; norm++) {
        tg_state st;
        st_conv(&st, c, norm);
        eval_lib(&st, v, n, 0, out);
        double worst_ratio = 0.0;
        for (size_t i = 0; i < n; i++) {
            char what[96];
            snprintf(what, sizeof what, "near-singular case %zu (d = %.0e)", i, nc[i].d);
            double err = check_sphere(&st, &v[i], out[i], what);
            double R[3], N[3];
            oracle_rn(&st, &v[i], R, N);
            double b = sphere_bound(sing_dist_of(c, R), N);
            worst_ratio = fmax(worst_ratio, err / b);
            /* the hand-worked closed form (the float rounding of the inputs moves the exact
             * answer by about u/d, which the bound covers once more) */
            if (!isnan(nc[i].hand[0]))
                for (int k = 0; k < 2; k++)
                    if (!(fabs((double)out[i][k] - nc[i].hand[k]) <= 2.0 * b + 4.0 * U / nc[i].d)) {
                        print_error("%s: component %d = %.9g, hand-worked %.17g\n", what, k,
                                    (double)out[i][k], nc[i].hand[k]);
                        fail();
                    }
        }
        print_message("%s%s: %zu near-singular vertices, worst error / bound = %.3g\n",
                      conv_name[c], norm ? " (normalized)" : "", n, worst_ratio);
    }
    /* the same vertices behind a rotated, scaled, translated camera: object-space inputs are
     * the camera-space ones mapped back (and rounded to float; the oracle sees the rounded
     * values, so the bound uses its dist) */
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ (0x5EA5u + (unsigned)c));
    for (int trial = 0; trial < 4; trial++) {
        tg_state st;
        st_conv(&st, c, 1);
        float m[16];
        tu_random_affine(&r, m, 0.5, 2.0, 0.0, 0);
        double s2 =
            (double)m[0] * (double)m[0] + (double)m[1] * (double)m[1] + (double)m[2] * (double)m[2];
        /* m = s * Rot; camera = object * m + t, so object = (camera - t) * Rot^T / s */
        double t[3] = {tu_uniform(&r, -3, 3), tu_uniform(&r, -3, 3), tu_uniform(&r, -3, 3)};
        for (int k = 0; k < 3; k++)
            m[12 + k] = (float)t[k];
        if (c == CONV_GL)
            memcpy(st.modelview, m, sizeof m);
        else
            memcpy(st.view, m, sizeof m); /* world stays identity */
        for (size_t i = 0; i < n; i++) {
            double pc[3], nn[3];
            for (int k = 0; k < 3; k++) {
                pc[k] = (double)nc[i].v.p[k] - (double)m[12 + k];
                nn[k] = (double)nc[i].v.n[k];
            }
            for (int k = 0; k < 3; k++) {
                /* row vector times the transpose of the 3x3, divided by s^2: the inverse */
                double po = 0, no = 0;
                for (int j = 0; j < 3; j++) {
                    po += pc[j] * (double)m[4 * k + j];
                    no += nn[j] * (double)m[4 * k + j];
                }
                v[i].p[k] = (float)(po / s2);
                /* NM = (m^-1)^T = m / s^2, so n = N * NM^-1 = N * m^T (up to the length,
                 * which the normalization removes) */
                v[i].n[k] = (float)no;
            }
        }
        eval_lib(&st, v, n, 0, out);
        double worst_ratio = 0.0;
        for (size_t i = 0; i < n; i++) {
            char what[96];
            snprintf(what, sizeof what, "near-singular, transformed camera %d, case %zu", trial, i);
            double err = check_sphere(&st, &v[i], out[i], what);
            double R[3], N[3];
            oracle_rn(&st, &v[i], R, N);
            worst_ratio = fmax(worst_ratio, err / sphere_bound(sing_dist_of(c, R), N));
        }
        print_message("%s, transformed camera %d: worst error / bound = %.3g\n", conv_name[c],
                      trial, worst_ratio);
    }
    free(v);
    free(out);
}

static void test_sphere_near_singular_gl(void **state)
{
    (void)state;
    near_singular(CONV_GL);
}

static void test_sphere_near_singular_d3d_lh(void **state)
{
    (void)state;
    near_singular(CONV_LH);
}

static void test_sphere_near_singular_d3d_verbatim(void **state)
{
    (void)state;
    near_singular(CONV_VERBATIM);
}

/* ---- continuity through the singular direction -------------------------------------------
 * One-parameter families whose reflection vector passes through R_s at t = 0 (identity
 * matrices, and the same vertices behind a rotated, scaled, translated camera): A tilts the
 * normal out of the grazing (GL, LH) or facing (verbatim) position by the angle t (family A of
 * near_cases), B moves the vertex off the view axis by t with the normal kept grazing/facing
 * (family B). The exact mapping is continuous for t != 0 and jumps at t = 0: (s, t) goes from
 * near one edge of the map through the centre (0.5, 0.5) at the singular point to the opposite
 * edge (a jump of ~0.5 on each side of t = 0). The sweep runs t = 0 and +-0.5 * 10^(-k/8),
 * k = 0..64 (down to |t| = 5e-9), and compares consecutive samples: wherever the two samples'
 * error bounds (sphere_bound) sum to less than 0.1, the library's step must follow the oracle's
 * within that sum, so the library jumps (a step above 0.25) exactly where the oracle does and
 * nowhere else. In a float tier the bound exceeds 0.1 close to t = 0 (its rounding of R is
 * ~eps, comparable to dist there) and those pairs are only held to check_sphere's per-sample
 * bound; in the precise tier every pair is resolved, with identity matrices down to the jump
 * itself. */

#define SWEEP_K 65
#define SWEEP_N (2 * SWEEP_K + 1)

/* t of sample j (sorted: -0.5 .. -5e-9, 0, 5e-9 .. 0.5) */
static double sweep_t(int j)
{
    if (j == SWEEP_K)
        return 0.0;
    int k = j < SWEEP_K ? j : 2 * SWEEP_K - j; /* 0 at the ends, SWEEP_K - 1 next to t = 0 */
    double t = 0.5 * pow(10.0, -(double)k / 8.0);
    return j < SWEEP_K ? -t : t;
}

static hv sweep_vertex(conv c, int family, double phi, double t)
{
    double cp = cos(phi), sp = sin(phi);
    if (family == 0) {
        if (c == CONV_GL)
            return mkv(0, 0, -1, cos(t) * cp, cos(t) * sp, sin(t));
        if (c == CONV_LH)
            return mkv(0, 0, 1, cos(t) * cp, cos(t) * sp, sin(t));
        return mkv(0, 0, 1, sin(t) * cp, sin(t) * sp, -cos(t));
    }
    if (c == CONV_VERBATIM)
        return mkv(t * cp, t * sp, 1, 0, 0, -1);
    /* the grazing normal perpendicular to the direction of motion's x part */
    return mkv(t * cp, t * sp, c == CONV_GL ? -1 : 1, 0, 1, 0);
}

static void test_sphere_continuity_sweep(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xC0471u);
    hv v[SWEEP_N];
    float out[SWEEP_N][4];
    double want[SWEEP_N][4], b[SWEEP_N];
    int sweeps = 0, resolved_all = 1, total_oracle = 0, total_lib = 0;
    double smallest_resolved = 1.0; /* the smallest |t| of a resolved pair next to the jump */
    for (int ci = 0; ci < 3; ci++)
        for (int norm = 0; norm < 2; norm++)
            for (int family = 0; family < 2; family++)
                for (int cam = 0; cam < 2; cam++)
                    for (int dir = 0; dir < 2; dir++) {
                        conv c = (conv)ci;
                        /* family B moves along x with a y normal (or the facing normal): phi
                         * near 0 keeps the x part, whose sign flips, dominant */
                        double phi = family ? 0.3 * dir : 0.3 + PI * dir;
                        tg_state st;
                        st_conv(&st, c, norm);
                        float m[16];
                        tu_identity(m);
                        if (cam)
                            tu_random_affine(&r, m, 0.5, 2.0, 0.0, 0);
                        double s2 = (double)m[0] * (double)m[0] + (double)m[1] * (double)m[1] +
                                    (double)m[2] * (double)m[2];
                        double tr[3] = {0, 0, 0};
                        if (cam)
                            for (int k = 0; k < 3; k++)
                                m[12 + k] = (float)(tr[k] = tu_uniform(&r, -3, 3));
                        memcpy(c == CONV_GL ? st.modelview : st.view, m, sizeof m);
                        for (int j = 0; j < SWEEP_N; j++) {
                            hv cv = sweep_vertex(c, family, phi, sweep_t(j));
                            v[j] = cv;
                            if (cam) /* object space: (camera - t) * Rot^T / s, n * m^T */
                                for (int k = 0; k < 3; k++) {
                                    double po = 0, no = 0;
                                    for (int q = 0; q < 3; q++) {
                                        po += ((double)cv.p[q] - tr[q]) * (double)m[4 * k + q];
                                        no += (double)cv.n[q] * (double)m[4 * k + q];
                                    }
                                    v[j].p[k] = (float)(po / s2);
                                    v[j].n[k] = (float)no;
                                }
                        }
                        eval_lib(&st, v, SWEEP_N, 0, out);
                        char what[128];
                        snprintf(what, sizeof what, "%s%s continuity sweep, family %c%s, dir %d",
                                 conv_name[c], norm ? " normalized" : "", family ? 'B' : 'A',
                                 cam ? ", camera" : "", dir);
                        for (int j = 0; j < SWEEP_N; j++) {
                            double R[3], N[3];
                            check_sphere(&st, &v[j], out[j], what);
                            oracle4(&st, &v[j], 0, want[j]);
                            oracle_rn(&st, &v[j], R, N);
                            b[j] = sphere_bound(sing_dist_of(c, R), N);
                        }
                        int jumps_oracle = 0, jumps_lib = 0, unresolved = 0;
                        for (int j = 0; j + 1 < SWEEP_N; j++) {
                            double dw = fmax(fabs(want[j + 1][0] - want[j][0]),
                                             fabs(want[j + 1][1] - want[j][1]));
                            double dg = fmax(fabs((double)out[j + 1][0] - (double)out[j][0]),
                                             fabs((double)out[j + 1][1] - (double)out[j][1]));
                            int ow = dw > 0.25, lw = dg > 0.25;
                            jumps_oracle += ow;
                            double tol = b[j] + b[j + 1];
                            if (!(tol < 0.1)) {
                                unresolved++;
                                continue;
                            }
                            jumps_lib += lw;
                            if (fabs(sweep_t(j)) < 1e-3 || fabs(sweep_t(j + 1)) < 1e-3)
                                smallest_resolved = fmin(
                                    smallest_resolved,
                                    fmax(fabs(sweep_t(j)), fabs(sweep_t(j + 1))));
                            for (int k = 0; k < 2; k++) {
                                double e = fabs(((double)out[j + 1][k] - (double)out[j][k]) -
                                                (want[j + 1][k] - want[j][k]));
                                if (!(e <= tol) || ow != lw) {
                                    print_error("%s: t %.3g -> %.3g, component %d: library "
                                                "step %.9g, oracle step %.9g (allowed %.3g)%s\n",
                                                what, sweep_t(j), sweep_t(j + 1), k,
                                                (double)out[j + 1][k] - (double)out[j][k],
                                                want[j + 1][k] - want[j][k], tol,
                                                ow != lw ? ": a jump the mapping does not make, or "
                                                           "a jump it makes missing"
                                                         : "");
                                    fail();
                                }
                            }
                        }
                        /* the mapping itself jumps at t = 0, twice with identity matrices:
                         * into the centre and out of it (behind the camera, the rounding of the
                         * object-space inputs, ~1e-7, makes the family pass R_s at about that
                         * distance, so the samples near t = 0 swing round the centre with or
                         * without a step above 0.25: there the library just follows the
                         * oracle) */
                        if (!cam && jumps_oracle != 2) {
                            print_error("%s: the oracle jumps %d times: the sweep does not cross "
                                        "the singular direction as intended\n",
                                        what, jumps_oracle);
                            fail();
                        }
                        if (!cam && g_tier == TG_TIER_PRECISE && unresolved) {
                            print_error("%s: %d pairs not resolved in the precise tier\n", what,
                                        unresolved);
                            fail();
                        }
                        resolved_all &= unresolved == 0;
                        total_oracle += jumps_oracle;
                        total_lib += jumps_lib;
                        sweeps++;
                    }
    char near[64];
    if (smallest_resolved < 1.0)
        snprintf(near, sizeof near, "at |t| = %.2g", smallest_resolved);
    else
        snprintf(near, sizeof near, "none with |t| < 1e-3");
    print_message("%d continuity sweeps of %d samples through the singular direction (|t| >= "
                  "5e-9): the oracle jumps %d times, the library %d times on the pairs the bound "
                  "resolves, each where the oracle does; nearest resolved pair to t = 0: %s%s\n",
                  sweeps, SWEEP_N, total_oracle, total_lib, near,
                  resolved_all ? " (every pair resolved)" : "");
}

/* ---- the naive forms ----------------------------------------------------------------------- */

/* v / sqrtf(x*x + y*y + z*z): overflows for |v| > ~1.8e19, underflows below ~1e-19. */
static void naive_normalize(const float v[3], float o[3])
{
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        o[k] = v[k] / l;
}

/* The naive float sphere map with identity matrices: I = naive_normalize(P), R = I - 2(N.I)N,
 * and m from |R| = 1: GL / verbatim m = 2 sqrt(2 (1 + Rz)), LH |R - ez| = sqrt(2 (1 - Rz)). */
static void naive_sphere(conv c, const hv *v, int normalize, float st[2])
{
    float I[3], N[3] = {v->n[0], v->n[1], v->n[2]}, R[3];
    naive_normalize(v->p, I);
    if (normalize)
        naive_normalize(v->n, N);
    float d = N[0] * I[0] + N[1] * I[1] + N[2] * I[2];
    for (int k = 0; k < 3; k++)
        R[k] = I[k] - 2.0f * d * N[k];
    if (c == CONV_LH) {
        float m = sqrtf(2.0f * (1.0f - R[2]));
        st[0] = 0.5f * (R[0] / m) + 0.5f;
        st[1] = 0.5f * (R[1] / m) + 0.5f;
    } else {
        float m = 2.0f * sqrtf(2.0f * (1.0f + R[2]));
        st[0] = R[0] / m + 0.5f;
        st[1] = R[1] / m + 0.5f;
    }
}

/* Does (s, t) meet the bound against the oracle? */
static int meets_bound(const tg_state *st, const hv *v, const float s[2])
{
    double want[4], R[3], N[3];
    oracle4(st, v, 0, want);
    oracle_rn(st, v, R, N);
    double b = sphere_bound(sing_dist_of(conv_of(st), R), N);
    for (int k = 0; k < 2; k++)
        if (!isfinite(s[k]) || !(fabs((double)s[k] - want[k]) <= b))
            return 0;
    return 1;
}

/* Near the singular point the naive m loses everything to the cancellation in 1 + rz (and
 * rounds to 0 once |r + ez| < ~2^-12): for every near-singular vertex with d <= 1e-4 the
 * naive form misses the bound (usually by orders of magnitude, or with Inf/NaN) while the
 * library meets it; over d <= 1e-3 it misses it for most. */
static void test_naive_sphere_fails_near_singular(void **state)
{
    (void)state;
    static near_case nc[MAX_NEAR];
    for (int ci = 0; ci < 3; ci++) {
        conv c = (conv)ci;
        size_t n = near_cases(c, nc, MAX_NEAR);
        tg_state st;
        st_conv(&st, c, 1);
        size_t tried3 = 0, failed3 = 0, tried4 = 0, failed4 = 0, nonfinite = 0;
        for (size_t i = 0; i < n; i++) {
            if (nc[i].d > 1e-3)
                continue;
            float lib[4], naive[2];
            eval1(&st, &nc[i].v, 0, lib);
            naive_sphere(c, &nc[i].v, 1, naive);
            if (!meets_bound(&st, &nc[i].v, lib)) {
                print_error("%s: the library misses the bound at case %zu\n", conv_name[c], i);
                fail();
            }
            int nf = !meets_bound(&st, &nc[i].v, naive);
            nonfinite += !isfinite(naive[0]) || !isfinite(naive[1]);
            tried3++;
            failed3 += (size_t)nf;
            if (nc[i].d <= 1e-4) {
                tried4++;
                failed4 += (size_t)nf;
                if (!nf) {
                    print_error("%s: the naive form meets the bound at d = %g (case %zu): the "
                                "test no longer demonstrates anything\n",
                                conv_name[c], nc[i].d, i);
                    fail();
                }
            }
        }
        print_message("%s: naive form misses the bound in %zu of %zu cases with d <= 1e-3 (%zu "
                      "Inf/NaN), %zu of %zu with d <= 1e-4; the library in none\n",
                      conv_name[c], failed3, tried3, nonfinite, failed4, tried4);
        assert_true(tried4 > 0);
        assert_true(failed3 * 10 >= tried3 * 7);
    }
}

/* Normalizing vectors whose squares overflow or underflow: the naive form returns 0 or Inf,
 * the library unit vectors (texgen.h: "(1e20,0,0) and (1e-30,0,0) and denormal vectors
 * normalize to unit length"). Through D3D CAMERASPACENORMAL + NORMALIZENORMALS and GL
 * NORMAL_MAP + GL_NORMALIZE, identity matrices. */
static void test_naive_normalize_fails_extremes(void **state)
{
    (void)state;
    const float vecs[][3] = {
        {1e20f, 0, 0},        {3e19f, 4e19f, 0},
        {0, -1e30f, 1e30f},   {FLT_MAX, FLT_MAX, FLT_MAX},
        {1e-30f, 0, 0},       {0, 3e-25f, -4e-25f},
        {1e-40f, 0, 0},       {1e-40f, 2e-40f, -3e-40f},
        {0, 0, 0x1p-149f},    {0x1p-149f, 0x1p-149f, 0},
        {-5e-39f, 0, 5e-39f}, {1e20f, 1e-20f, 0},
    };
    const size_t nvec = sizeof vecs / sizeof vecs[0];
    for (int api = 0; api < 2; api++) {
        tg_state st;
        if (api == 0) {
            init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            st.normalize_normals = 1;
        } else {
            init_gl(&st);
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
            st.gl_normalize = 1;
        }
        hv v[16];
        float out[16][4];
        for (size_t i = 0; i < nvec; i++) {
            v[i] = mkv(1, 2, 3, 0, 0, 0);
            memcpy(v[i].n, vecs[i], sizeof vecs[i]);
        }
        eval_lib(&st, v, nvec, 0, out);
        for (size_t i = 0; i < nvec; i++) {
            double want[4];
            oracle4(&st, &v[i], 0, want);
            float naive[3];
            naive_normalize(vecs[i], naive);
            double len = 0.0, nerr = 0.0;
            for (int k = 0; k < 3; k++) {
                double e = fabs((double)out[i][k] - want[k]);
                if (!(e <= 8.0 * UT())) {
                    print_error("%s normalize (%a, %a, %a): component %d = %.9g, oracle %.17g\n",
                                api ? "GL" : "D3D", (double)vecs[i][0], (double)vecs[i][1],
                                (double)vecs[i][2], k, (double)out[i][k], want[k]);
                    fail();
                }
                len += (double)out[i][k] * (double)out[i][k];
                double ne = tu_abs_err((double)naive[k], want[k]);
                nerr = fmax(nerr, ne);
            }
            assert_true(fabs(sqrt(len) - 1.0) <= 8.0 * UT());
            if (!(nerr > 8.0 * U)) {
                print_error("naive normalize of vector %zu meets the bound: not a demonstration\n",
                            i);
                fail();
            }
        }
    }
}

/* Sphere maps with camera-space vectors whose squares overflow or underflow in float: huge
 * and tiny positions, and an unnormalized huge normal that makes |R| ~ 1e20 (finite, so the
 * policy applies). The naive form gives 0.5 (from a zeroed I), Inf or NaN. */
static void test_naive_sphere_fails_extremes(void **state)
{
    (void)state;
    /* naive_fails: 1 where the naive form must miss the bound, 0 for the control case (a tiny
     * raw normal: (N.I)N underflows harmlessly to 0 and R = I is unit, so both forms agree) */
    const struct {
        hv v;
        int naive_fails;
    } cases[] = {
        {mkv(1e20, 2e20, -3e20, 0.6, 0, 0.8), 1}, /* |P|^2 overflows: I = 0 */
        {mkv(-3e20, 1e20, 2e20, 0, 0.8, -0.6), 1},
        {mkv(1e-30, -2e-30, 2e-30, 0.6, 0, 0.8), 1}, /* |P|^2 underflows: I = Inf/NaN */
        {mkv(2e-40, 1e-40, -2e-40, 0, 0.6, 0.8), 1}, /* denormal P */
        {mkv(0.3, 0.4, -1, 1e10, 0, 0), 1},          /* raw huge N: |R| ~ 1e20, 1 + Rz < 0 */
        {mkv(0.3, -0.4, 1, 3e9, 4e9, 0), 1},
        {mkv(1e20, 2e20, -3e20, 1e10, -2e10, 0), 1},
        {mkv(0.3, 0.4, -1, 1e-25, 2e-25, 0), 0},
    };
    const size_t nc = sizeof cases / sizeof cases[0];
    hv v[8];
    for (size_t i = 0; i < nc; i++)
        v[i] = cases[i].v;
    for (int ci = 0; ci < 3; ci++) {
        conv c = (conv)ci;
        tg_state st;
        st_conv(&st, c, 0);
        float out[8][4];
        eval_lib(&st, v, nc, 0, out);
        for (size_t i = 0; i < nc; i++) {
            char what[64];
            snprintf(what, sizeof what, "extreme sphere-map case %zu", i);
            check_sphere(&st, &v[i], out[i], what);
            float naive[2];
            naive_sphere(c, &v[i], 0, naive);
            int failed = !meets_bound(&st, &v[i], naive);
            if (failed != cases[i].naive_fails) {
                print_error("%s, case %zu: the naive form %s the bound (naive (%g, %g)); the "
                            "demonstration is wrong\n",
                            conv_name[c], i, failed ? "misses" : "meets", (double)naive[0],
                            (double)naive[1]);
                fail();
            }
        }
    }
}

/* ---- zero-length normal, vertex at the eye --------------------------------------------------- */

static void expect_vec(const float *got, const double *want, int ncomp, double tol,
                       const char *what)
{
    for (int k = 0; k < ncomp; k++)
        if (!(tu_abs_err((double)got[k], want[k]) <= tol)) {
            print_error("%s: component %d = %.9g, want %.17g\n", what, k, (double)got[k], want[k]);
            fail();
        }
}

/* Compare components with a tolerance relative to the largest |oracle component| (at least
 * `floor`); the result must be finite. */
static void expect_rel(const float *got, const double *want, int ncomp, double rel, double floor_,
                       const char *what)
{
    double mx = floor_;
    for (int k = 0; k < ncomp; k++)
        mx = fmax(mx, fabs(want[k]));
    for (int k = 0; k < ncomp; k++)
        if (!(tu_abs_err((double)got[k], want[k]) <= rel * mx) || !isfinite(got[k])) {
            print_error("%s: component %d = %.9g, want %.17g (tol %.3g)\n", what, k, (double)got[k],
                        want[k], rel * mx);
            fail();
        }
}

static void test_zero_normal(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x2E40u);
    const hv v = mkv(3, 0, 4, 0, 0, 0);
    const hv vgl = mkv(3, 0, -4, 0, 0, 0);
    for (int norm = 0; norm < 2; norm++)
        for (int cam = 0; cam < 2; cam++) {
            tg_state st;
            float out[4];
            double want[4];
            /* D3D CAMERASPACENORMAL: exactly (0, 0, 0, 0) (no texture matrix: w = 0), any
             * matrices */
            init_d3d(&st);
            if (cam)
                tu_random_affine(&r, st.world[0], 0.5, 2.0, 0.5, 1);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            st.normalize_normals = norm;
            eval1(&st, &v, 0, out);
            const double zero_n[4] = {0, 0, 0, 0};
            expect_vec(out, zero_n, 4, 0.0, "D3D zero normal");
            oracle4(&st, &v, 0, want);
            expect_vec(out, want, 4, 0.0, "D3D zero normal vs oracle");

            /* GL NORMAL_MAP: (0, 0, 0), with normalize, rescale or neither */
            for (int mode = 0; mode < 3; mode++) {
                init_gl(&st);
                if (cam)
                    tu_random_affine(&r, st.modelview, 0.5, 2.0, 0.5, 1);
                for (int c = 0; c < 3; c++)
                    st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
                st.gl_normalize = mode == 1;
                st.gl_rescale_normal = mode == 2;
                eval1(&st, &vgl, 0, out);
                const double zero_gl[4] = {0, 0, 0, 0};
                expect_vec(out, zero_gl, 3, 0.0, "GL zero normal");
            }

            /* reflection with a zero normal: R = I (local viewer, identity camera: I =
             * (0.6, 0, 0.8)); non-local: R = (0,0,1) (viewer at -z) or (0,0,-1) (doc) */
            init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            st.normalize_normals = norm;
            if (cam) {
                tu_random_affine(&r, st.world[0], 0.5, 2.0, 0.5, 1);
                eval1(&st, &v, 0, out);
                oracle4(&st, &v, 0, want);
                expect_vec(out, want, 4, 8 * UT(), "D3D zero-normal reflection, random camera");
                /* and it is unit length: R = I */
                double l = sqrt((double)out[0] * (double)out[0] + (double)out[1] * (double)out[1] +
                                (double)out[2] * (double)out[2]);
                assert_true(fabs(l - 1.0) <= 8 * UT());
            } else {
                eval1(&st, &v, 0, out);
                const double i_vec[4] = {0.6, 0, 0.8, 0};
                expect_vec(out, i_vec, 4, 2 * UT(), "D3D zero-normal reflection = I");
                st.local_viewer = 0;
                eval1(&st, &v, 0, out);
                const double ez[4] = {0, 0, 1, 0};
                expect_vec(out, ez, 4, 0.0, "D3D zero-normal reflection, viewer at -z");
                st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
                eval1(&st, &v, 0, out);
                const double mez[4] = {0, 0, -1, 0};
                expect_vec(out, mez, 4, 0.0, "D3D zero-normal reflection, doc formula");
                st.nonlocal = TG_NONLOCAL_AS_LOCAL;
                eval1(&st, &v, 0, out);
                expect_vec(out, i_vec, 4, 2 * UT(), "D3D zero-normal reflection, as local");
                /* GL: r = u = (0.6, 0, -0.8) */
                init_gl(&st);
                for (int c = 0; c < 3; c++)
                    st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
                st.gl_normalize = norm;
                eval1(&st, &vgl, 0, out);
                const double u_vec[4] = {0.6, 0, -0.8, 0};
                expect_vec(out, u_vec, 3, 2 * UT(), "GL zero-normal reflection = u");
            }

            /* sphere maps with a zero normal: finite, in [0,1], within the bound; GL at
             * u = (0.6, 0, -0.8): s = 0.6 / (2 sqrt(0.36 + 0.04)) + 0.5 */
            for (int ci = 0; ci < 3; ci++) {
                st_conv(&st, (conv)ci, norm);
                if (cam) {
                    if (ci == CONV_GL)
                        tu_random_affine(&r, st.modelview, 0.5, 2.0, 0.5, 1);
                    else
                        tu_random_affine(&r, st.world[0], 0.5, 2.0, 0.5, 1);
                }
                const hv *vv = ci == CONV_GL ? &vgl : &v;
                eval1(&st, vv, 0, out);
                check_sphere(&st, vv, out, "sphere map, zero normal");
                if (!cam && ci == CONV_GL) {
                    const double hand[4] = {0.6 / (2.0 * sqrt(0.4)) + 0.5, 0.5, 0, 0};
                    expect_vec(out, hand, 2, 4 * UT(), "GL sphere map, zero normal, hand-worked");
                }
            }
        }
}

/* The vertex exactly at the eye: I = normalize(0) = 0, so R = 0 - 2 (N.0) N = 0; sphere maps
 * give the centre (GL m = 2|0 + ez| = 2; LH R' = normalize(0,0,-1)). */
static void test_vertex_at_eye(void **state)
{
    (void)state;
    const hv at_origin[] = {mkv(0, 0, 0, 0, 0, -1), mkv(0, 0, 0, 0.6, 0.8, 0),
                            mkv(0, 0, 0, 0, 0, 0), mkv(0, 0, 0, 3, -4, 12)};
    const hv shifted[] = {mkv(0, 0, -5, 0, 0, -1), mkv(0, 0, -5, 0.6, 0.8, 0),
                          mkv(0, 0, -5, 0, 0, 0), mkv(0, 0, -5, 3, -4, 12)};
    const size_t nv = sizeof at_origin / sizeof at_origin[0];
    for (int cam = 0; cam < 2; cam++)
        for (int norm = 0; norm < 2; norm++) {
            const hv *v = cam ? shifted : at_origin;
            tg_state st;
            float out[4][4];
            /* D3D: view translates by +5 on z, so p = (0,0,-5) lands exactly on the eye */
            init_d3d(&st);
            if (cam)
                st.view[14] = 5.0f;
            st.normalize_normals = norm;
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
            eval_lib(&st, v, nv, 0, out);
            for (size_t i = 0; i < nv; i++) {
                const double zero_p[4] = {0, 0, 0, 0};
                expect_vec(out[i], zero_p, 4, 0.0, "D3D position at the eye");
            }
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            eval_lib(&st, v, nv, 0, out);
            for (size_t i = 0; i < nv; i++) {
                const double zero_r[4] = {0, 0, 0, 0};
                expect_vec(out[i], zero_r, 4, 0.0, "D3D reflection at the eye");
                double want[4];
                oracle4(&st, &v[i], 0, want);
                expect_vec(out[i], want, 4, 0.0, "D3D reflection at the eye vs oracle");
            }
            st.position = TG_POSITION_DIVIDE_W;
            eval_lib(&st, v, nv, 0, out);
            for (size_t i = 0; i < nv; i++) {
                const double zero_r[4] = {0, 0, 0, 0};
                expect_vec(out[i], zero_r, 4, 0.0, "D3D reflection at the eye, divide w");
            }
            /* GL reflection map: r = 0 */
            init_gl(&st);
            if (cam)
                st.modelview[14] = 5.0f;
            st.gl_normalize = norm;
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
            eval_lib(&st, v, nv, 0, out);
            for (size_t i = 0; i < nv; i++) {
                const double zero_g[4] = {0, 0, 0, 0};
                expect_vec(out[i], zero_g, 3, 0.0, "GL reflection at the eye");
            }
            /* sphere maps: the centre */
            for (int ci = 0; ci < 3; ci++) {
                st_conv(&st, (conv)ci, norm);
                if (cam) {
                    if (ci == CONV_GL)
                        st.modelview[14] = 5.0f;
                    else
                        st.view[14] = 5.0f;
                }
                eval_lib(&st, v, nv, 0, out);
                for (size_t i = 0; i < nv; i++) {
                    if (!(out[i][0] == 0.5f && out[i][1] == 0.5f)) {
                        print_error("%s sphere map at the eye, vertex %zu: (%.9g, %.9g), want "
                                    "(0.5, 0.5)\n",
                                    conv_name[ci], i, (double)out[i][0], (double)out[i][1]);
                        fail();
                    }
                    check_sphere(&st, &v[i], out[i], "sphere map at the eye");
                }
            }
        }
}

/* ---- non-unit normals ------------------------------------------------------------------------ */

static void test_nonunit_normals(void **state)
{
    (void)state;
    /* D3D: world = uniform scale 3, then diag(1, 2, 4); normal matrix = the inverse:
     * diag(1/3) and diag(1, 1/2, 1/4). */
    struct {
        float scale[3];
        float n[3];
        double raw[3]; /* n * NM */
    } d3d[] = {
        {{3, 3, 3}, {0, 0, -1}, {0, 0, -1.0 / 3}},
        {{3, 3, 3}, {0, 0, 2}, {0, 0, 2.0 / 3}},
        {{1, 2, 4}, {1, 1, 1}, {1, 0.5, 0.25}},
        {{1, 2, 4}, {0, 2, 0}, {0, 1, 0}},
        {{0.5f, 0.5f, 0.5f}, {0.6f, 0.8f, 0}, {1.2, 1.6, 0}},
    };
    for (size_t i = 0; i < sizeof d3d / sizeof d3d[0]; i++)
        for (int norm = 0; norm < 2; norm++) {
            tg_state st;
            init_d3d(&st);
            for (int k = 0; k < 3; k++)
                st.world[0][5 * k] = d3d[i].scale[k];
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            st.normalize_normals = norm;
            hv v = mkv(1, 2, 3, (double)d3d[i].n[0], (double)d3d[i].n[1], (double)d3d[i].n[2]);
            float out[4];
            eval1(&st, &v, 0, out);
            double l = sqrt(d3d[i].raw[0] * d3d[i].raw[0] + d3d[i].raw[1] * d3d[i].raw[1] +
                            d3d[i].raw[2] * d3d[i].raw[2]);
            double want[4] = {d3d[i].raw[0], d3d[i].raw[1], d3d[i].raw[2], 0};
            if (norm)
                for (int k = 0; k < 3; k++)
                    want[k] /= l;
            expect_vec(out, want, 4, 4 * UT(), norm ? "D3D NORMALIZENORMALS" : "D3D raw normal");
            double ow[4];
            oracle4(&st, &v, 0, ow);
            expect_vec(out, ow, 4, 4 * UT(), "D3D normal vs oracle");
            /* reflection and sphere map with that (non-unit or normalized) normal */
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            eval1(&st, &v, 0, out);
            oracle4(&st, &v, 0, ow);
            expect_rel(out, ow, 3, 32 * UT(), 1.0, "D3D reflection, scaled world");
            for (int pol = 0; pol < 2; pol++) {
                st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
                st.spheremap = (tg_spheremap_policy)pol;
                eval1(&st, &v, 0, out);
                check_sphere(&st, &v, out, "D3D sphere map, scaled world");
            }
        }
    /* GL: modelview diag(s); N = (MV^-1)^T n = n / s; GL_RESCALE_NORMAL multiplies by
     * f = 1 / |third row of MV^-1| = s_z; GL_NORMALIZE makes it unit (and wins over rescale). */
    struct {
        float scale[3];
        float n[3];
    } gl[] = {
        {{3, 3, 3}, {0, 0, 1}},
        {{3, 3, 3}, {0, 0, 2}},
        {{1, 2, 4}, {1, 1, 1}},
        {{0.25f, 0.25f, 0.25f}, {0.6f, 0, 0.8f}},
    };
    for (size_t i = 0; i < sizeof gl / sizeof gl[0]; i++)
        for (int mode = 0; mode < 4; mode++) {
            tg_state st;
            init_gl(&st);
            for (int k = 0; k < 3; k++)
                st.modelview[5 * k] = gl[i].scale[k];
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
            st.gl_normalize = mode == 1 || mode == 3;
            st.gl_rescale_normal = mode >= 2;
            hv v = mkv(1, 2, -3, (double)gl[i].n[0], (double)gl[i].n[1], (double)gl[i].n[2]);
            double raw[3], l = 0;
            for (int k = 0; k < 3; k++) {
                raw[k] = (double)gl[i].n[k] / (double)gl[i].scale[k];
                l += raw[k] * raw[k];
            }
            l = sqrt(l);
            double want[4] = {raw[0], raw[1], raw[2], 0};
            for (int k = 0; k < 3; k++) {
                if (st.gl_normalize)
                    want[k] /= l;
                else if (st.gl_rescale_normal)
                    want[k] *= (double)gl[i].scale[2];
            }
            float out[4];
            eval1(&st, &v, 0, out);
            expect_vec(out, want, 3, 4 * UT(), "GL normal map, scaled modelview");
            double ow[4];
            oracle4(&st, &v, 0, ow);
            expect_vec(out, ow, 3, 4 * UT(), "GL normal map vs oracle");
            st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
            eval1(&st, &v, 0, out);
            check_sphere(&st, &v, out, "GL sphere map, scaled modelview");
        }
}

/* ---- non-invertible world-view ------------------------------------------------------------- */

static void test_singular_worldview(void **state)
{
    (void)state;
    /* world = diag(1, 0, 1): scale 0 on y. PLAIN_3X3: N = n * WV3 = (nx, 0, nz);
     * IDENTITY: N = n. Also a rank-2 matrix with dependent rows, and diag(1, 1e-39, 1) whose
     * determinant is not 0 but whose inverse (1e39) is not finite in float. */
    struct {
        const char *what;
        float m3[9];
    } mats[] = {
        {"scale 0 on y", {1, 0, 0, 0, 0, 0, 0, 0, 1}},
        {"scale 0 on all axes", {0, 0, 0, 0, 0, 0, 0, 0, 0}},
        {"dependent rows", {1, 2, 0, 2, 4, 0, 0, 0, 1}},
        {"inverse not finite in float", {1, 0, 0, 0, 1e-39f, 0, 0, 0, 1}},
        {"inverse not finite in float, z", {1, 0, 0, 0, 1, 0, 0, 0, 2.9e-39f}},
    };
    const float ns[][3] = {{0.6f, 0.8f, 0}, {1, 0, 0}, {0, 1, 0}, {0.48f, 0.6f, -0.64f}};
    for (size_t mi = 0; mi < sizeof mats / sizeof mats[0]; mi++)
        for (int pol = 0; pol < 2; pol++)
            for (int api = 0; api < 2; api++)
                /* norm: 0 none, 1 NORMALIZENORMALS / GL_NORMALIZE, 2 GL_RESCALE_NORMAL (GL only:
                 * texgen.h says its factor is 1 without an inverse, so N is as with none) */
                for (int norm = 0; norm < (api ? 3 : 2); norm++)
                    for (size_t ni = 0; ni < sizeof ns / sizeof ns[0]; ni++) {
                        tg_state st;
                        float *m;
                        if (api == 0) {
                            init_d3d(&st);
                            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
                            st.normalize_normals = norm;
                            m = st.world[0];
                        } else {
                            init_gl(&st);
                            for (int c = 0; c < 3; c++)
                                st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
                            st.gl_normalize = norm == 1;
                            st.gl_rescale_normal = norm == 2;
                            m = st.modelview;
                        }
                        st.singular = (tg_singular_policy)pol;
                        for (int r = 0; r < 3; r++)
                            for (int c = 0; c < 3; c++)
                                m[4 * r + c] = mats[mi].m3[3 * r + c];
                        hv v =
                            mkv(1, 2, 3, (double)ns[ni][0], (double)ns[ni][1], (double)ns[ni][2]);
                        /* hand-worked: N_c = sum_r n_r M[r][c] (plain) or n (identity) */
                        double want[4] = {0, 0, 0, 0}; /* D3D w = 0: no texture matrix */
                        for (int c = 0; c < 3; c++) {
                            if (pol == TG_SINGULAR_PLAIN_3X3)
                                for (int r = 0; r < 3; r++)
                                    want[c] += (double)ns[ni][r] * (double)mats[mi].m3[3 * r + c];
                            else
                                want[c] = (double)ns[ni][c];
                        }
                        if (norm == 1) {
                            double mx = fmax(fabs(want[0]), fmax(fabs(want[1]), fabs(want[2])));
                            if (mx > 0) {
                                double l = 0;
                                for (int c = 0; c < 3; c++)
                                    l += (want[c] / mx) * (want[c] / mx);
                                l = sqrt(l) * mx;
                                for (int c = 0; c < 3; c++)
                                    want[c] /= l;
                            }
                        }
                        float out[4];
                        eval1(&st, &v, 0, out);
                        char what[160];
                        snprintf(what, sizeof what, "%s, %s, %s policy, normalize %d, normal %zu",
                                 mats[mi].what, api ? "GL" : "D3D", pol ? "identity" : "plain 3x3",
                                 norm, ni);
                        expect_rel(out, want, api == 0 ? 4 : 3, 4 * UT(), 1.0, what);
                        double ow[4];
                        oracle4(&st, &v, 0, ow);
                        expect_rel(out, ow, api == 0 ? 4 : 3, 4 * UT(), 1.0, what);
                        /* every other mode stays finite, sphere maps in [0,1] */
                        if (api == 0) {
                            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
                            st.view[14] = 4.0f;
                            eval1(&st, &v, 0, out);
                            oracle4(&st, &v, 0, ow);
                            expect_rel(out, ow, 3, 32 * UT(), 1.0, what);
                            for (int sp = 0; sp < 2; sp++) {
                                st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
                                st.spheremap = (tg_spheremap_policy)sp;
                                eval1(&st, &v, 0, out);
                                check_sphere(&st, &v, out, what);
                            }
                        } else {
                            st.modelview[14] = -4.0f;
                            st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
                            st.stage[0].gl_texgen[2] = TG_GL_REFLECTION_MAP;
                            eval1(&st, &v, 0, out);
                            check_sphere(&st, &v, out, what);
                            oracle4(&st, &v, 0, ow);
                            expect_rel(out + 2, ow + 2, 1, 32 * UT(), 1.0, what);
                        }
                    }
    /* Blending where one of the world matrices is singular: its normal matrix follows the
     * policy, the others are inverted (checked against the oracle). */
    for (int pol = 0; pol < 2; pol++) {
        tg_state st;
        init_d3d(&st);
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        st.vertex_blend = TG_VBLEND_1WEIGHTS;
        st.singular = (tg_singular_policy)pol;
        st.world[1][5] = 0.0f;
        st.world[0][0] = 2.0f;
        hv v = mkv(1, 2, 3, (double)0.48f, (double)0.6f, (double)-0.64f);
        v.w[0] = 0.25f;
        float out[4];
        eval1(&st, &v, 0, out);
        double ow[4];
        oracle4(&st, &v, 0, ow);
        expect_vec(out, ow, 4, 4 * UT(), "blend with a singular world matrix");
    }
    /* Nearly singular but invertible with a finite inverse: diag(1, 1e-20, 1e-20) (det 1e-40,
     * a float denormal): the inverse-transpose diag(1, 1e20, 1e20) is used. */
    tg_state st;
    init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.world[0][5] = 1e-20f;
    st.world[0][10] = 1e-20f;
    hv v = mkv(1, 2, 3, 0.5, 0.25, -0.75);
    float out[4];
    eval1(&st, &v, 0, out);
    double ow[4];
    oracle4(&st, &v, 0, ow);
    for (int k = 0; k < 3; k++)
        if (!(fabs((double)out[k] - ow[k]) <= 4 * UT() * fabs(ow[k]))) {
            print_error("diag(1, 1e-20, 1e-20): component %d = %.9g, want %.9g\n", k,
                        (double)out[k], ow[k]);
            fail();
        }
    assert_true(fabs((double)out[1] - 0.25e20) <= 4 * UT() * 0.25e20);
}

/* ---- huge, tiny and denormal inputs ---------------------------------------------------------- */

static void test_huge_tiny_inputs(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x4B16u);
    const double mags[] = {1e20, 1e15, 1e-30, 1e-20};
    for (size_t mi = 0; mi < sizeof mags / sizeof mags[0]; mi++)
        for (int cam = 0; cam < 2; cam++) {
            double g = mags[mi];
            /* positions and normals of magnitude g (and the other one ordinary) */
            hv v[6];
            v[0] = mkv(g, -2 * g, 3 * g, 0.48, 0.6, -0.64);
            v[1] = mkv(0.5, 1, -2, 3 * g, g, -2 * g);
            v[2] = mkv(g, 2 * g, -2 * g, -2 * g, g, 3 * g);
            v[3] = mkv(-g, 0, 0, 0, g, 0);
            v[4] = mkv(0, 0, g, g, 0, 0);
            v[5] = mkv(2 * g, g, 0, 0, 0, -g);
            const size_t nv = 6;
            float out[6][4];
            tg_state st;
            /* camera: identity, or a rotation with a unit translation (the translation is
             * then negligible against 1e20 and dominant against 1e-30) */
            float cm[16];
            tu_identity(cm);
            if (cam)
                tu_random_affine(&r, cm, 1.0, 1.0, 1.0, 0);
            char what[96];

            /* D3D position, normal (normalized), reflection (normalized) */
            init_d3d(&st);
            memcpy(st.view, cm, sizeof cm);
            st.normalize_normals = 1;
            const uint32_t tcis[] = {TG_TCI_CAMERASPACEPOSITION, TG_TCI_CAMERASPACENORMAL,
                                     TG_TCI_CAMERASPACEREFLECTIONVECTOR};
            for (int t = 0; t < 3; t++) {
                st.stage[0].texcoord_index = tcis[t];
                eval_lib(&st, v, nv, 0, out);
                for (size_t i = 0; i < nv; i++) {
                    double want[4];
                    oracle4(&st, &v[i], 0, want);
                    snprintf(what, sizeof what, "D3D tci 0x%x, magnitude %g, camera %d, vertex %zu",
                             (unsigned)tcis[t], g, cam, i);
                    expect_rel(out[i], want, 3, 16 * UT(), 0.0, what);
                }
            }
            /* unnormalized tiny normals: reflection R = I - 2(N.I)N ~ I */
            if (g < 1) {
                st.normalize_normals = 0;
                st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
                eval_lib(&st, v, nv, 0, out);
                for (size_t i = 0; i < nv; i++) {
                    double want[4];
                    oracle4(&st, &v[i], 0, want);
                    snprintf(what, sizeof what, "D3D reflection, tiny raw normal, vertex %zu", i);
                    expect_rel(out[i], want, 3, 16 * UT(), 0.0, what);
                }
            }
            /* GL normal map, reflection map */
            init_gl(&st);
            memcpy(st.modelview, cm, sizeof cm);
            st.gl_normalize = 1;
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
            eval_lib(&st, v, nv, 0, out);
            for (size_t i = 0; i < nv; i++) {
                double want[4];
                oracle4(&st, &v[i], 0, want);
                snprintf(what, sizeof what, "GL reflection map, magnitude %g, vertex %zu", g, i);
                expect_rel(out[i], want, 3, 16 * UT(), 0.0, what);
            }
            /* sphere maps, normalized and (for 1e15 and below: |R| ~ 1e30 stays finite) not */
            for (int ci = 0; ci < 3; ci++)
                for (int norm = 0; norm < 2; norm++) {
                    if (!norm && g > 1e16)
                        continue;
                    st_conv(&st, (conv)ci, norm);
                    memcpy(ci == CONV_GL ? st.modelview : st.view, cm, sizeof cm);
                    eval_lib(&st, v, nv, 0, out);
                    for (size_t i = 0; i < nv; i++) {
                        snprintf(what, sizeof what, "sphere map, magnitude %g, norm %d, vertex %zu",
                                 g, norm, i);
                        check_sphere(&st, &v[i], out[i], what);
                    }
                }
        }
}

/* Denormal inputs, identity matrices (so the camera-space vectors are the denormals
 * themselves): they pass through exactly where the arithmetic is exact (no flush to zero),
 * normalize to unit vectors, and give accurate sphere maps. */
static void test_denormal_inputs(void **state)
{
    (void)state;
    const float dn[] = {0x1p-149f, -0x1p-149f, 1e-40f, -3e-41f, 0x1.fffffcp-127f, 5e-39f};
    hv v[6];
    for (int i = 0; i < 6; i++) {
        v[i] = mkv(0, 0, 0, 0, 0, 0);
        for (int k = 0; k < 3; k++) {
            v[i].p[k] = dn[(i + k) % 6];
            v[i].n[k] = dn[(i + 2 * k + 1) % 6];
        }
        for (int k = 0; k < 4; k++)
            v[i].t[k] = dn[(i + k + 3) % 6];
    }
    float out[6][4];
    tg_state st;
    /* passthrough: exact */
    init_d3d(&st);
    for (uint32_t tt = 0; tt <= 4; tt += 2) {
        st.stage[0].ttff =
            tt; /* DISABLE; COUNT2 and COUNT4 with the identity matrix: still exact */
        eval_lib(&st, v, 6, 4, out);
        for (int i = 0; i < 6; i++)
            for (uint32_t k = 0; k < (tt ? tt : 4); k++)
                if (!tu_same_bits(out[i][k], v[i].t[k])) {
                    print_error("denormal passthrough (ttff %u), vertex %d component %u: %a, want "
                                "%a (flushed to zero?)\n",
                                (unsigned)tt, i, k, (double)out[i][k], (double)v[i].t[k]);
                    fail();
                }
    }
    /* camera-space position with the identity world-view: exact */
    st.stage[0].ttff = TG_TTFF_DISABLE;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    eval_lib(&st, v, 6, 0, out);
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 3; k++)
            if (!(out[i][k] == v[i].p[k])) {
                print_error("denormal position, vertex %d component %d: %a, want %a\n", i, k,
                            (double)out[i][k], (double)v[i].p[k]);
                fail();
            }
    /* GL no texgen: exact too */
    init_gl(&st);
    eval_lib(&st, v, 6, 4, out);
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 4; k++)
            assert_true(tu_same_bits(out[i][k], v[i].t[k]));
    /* normalization: unit */
    for (int api = 0; api < 2; api++) {
        if (api == 0) {
            init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            st.normalize_normals = 1;
        } else {
            init_gl(&st);
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
            st.gl_normalize = 1;
        }
        eval_lib(&st, v, 6, 0, out);
        for (int i = 0; i < 6; i++) {
            double want[4];
            oracle4(&st, &v[i], 0, want);
            expect_vec(out[i], want, 3, 8 * UT(),
                       api ? "GL denormal normalize"
                           : "D3D denormal "
                             "normalize");
        }
        /* reflection: I from a denormal position */
        if (api == 0) {
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        } else {
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        }
        eval_lib(&st, v, 6, 0, out);
        for (int i = 0; i < 6; i++) {
            double want[4];
            oracle4(&st, &v[i], 0, want);
            expect_vec(out[i], want, 3, 32 * UT(), "denormal reflection");
        }
    }
    /* sphere maps, normalized and raw (raw: R = I - 2(N.I)N with N.I underflowing: R = I) */
    for (int ci = 0; ci < 3; ci++)
        for (int norm = 0; norm < 2; norm++) {
            st_conv(&st, (conv)ci, norm);
            eval_lib(&st, v, 6, 0, out);
            for (int i = 0; i < 6; i++)
                check_sphere(&st, &v[i], out[i], "denormal sphere map");
        }
    /* denormal blend weights */
    init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.vertex_blend = TG_VBLEND_2WEIGHTS;
    st.world[1][12] = 1.0f;
    st.world[2][13] = 2.0f;
    hv w[3] = {mkv(1, 2, 3, 0, 0, 1), mkv(-1, 0.5, 2, 0, 1, 0), mkv(4, 4, 4, 1, 0, 0)};
    w[0].w[0] = 1e-40f;
    w[0].w[1] = 0x1p-149f;
    w[1].w[0] = -2e-39f;
    w[1].w[1] = 0.5f;
    w[2].w[0] = 0.5f;
    w[2].w[1] = 3e-41f;
    eval_lib(&st, w, 3, 0, out);
    for (int i = 0; i < 3; i++) {
        double want[4];
        oracle4(&st, &w[i], 0, want);
        expect_rel(out[i], want, 4, 8 * UT(), 0.0, "denormal blend weights");
    }
}

/* ---- NaN and Inf in the inputs ----------------------------------------------------------------
 */

enum { F_PX, F_PY, F_PZ, F_NX, F_NY, F_NZ, F_W0, F_W1, F_W2, F_T0, F_T1, F_T2, F_T3, F_COUNT };

static float *field(hv *v, int f)
{
    if (f <= F_PZ)
        return &v->p[f - F_PX];
    if (f <= F_NZ)
        return &v->n[f - F_NX];
    if (f <= F_W2)
        return &v->w[f - F_W0];
    return &v->t[f - F_T0];
}

#define BLOCK 37

/* expectation on the poisoned vertex's 4 components */
typedef enum expect {
    E_ANY,    /* not checked */
    E_NAN,    /* NaN */
    E_NONFIN, /* NaN or +-Inf */
    E_ORACLE, /* finite, equal to the oracle (does not depend on the bad input) */
} expect;

typedef struct bad_case {
    const char *name;
    void (*setup)(tg_state *st, tu_rng *r);
    uint32_t tex_count;
    int field;
    expect e[4];
} bad_case;

static void dense(tu_rng *r, float m[16])
{
    /* a random matrix without zero entries, so every output depends on every input */
    for (int i = 0; i < 16; i++) {
        double x = tu_uniform(r, 0.25, 1.0);
        m[i] = (float)((tu_next(r) & 1) ? x : -x);
    }
}

/* Well-conditioned camera matrices (random rotations with scale 0.5..2 have no zero entries,
 * so every camera-space component depends on every input component) that keep the vertices
 * (|p| <= 1.8) at least 18 units from the eye. */
static void camera_d3d(tu_rng *r, tg_state *st)
{
    for (int i = 0; i < 4; i++)
        tu_random_affine(r, st->world[i], 0.5, 2.0, 1.0, 1);
    tu_random_affine(r, st->view, 1.0, 1.0, 0.0, 0);
    st->view[12] = st->view[13] = 0.0f;
    st->view[14] = 25.0f;
}

static void b_d3d_sphere_lh(tg_state *st, tu_rng *r)
{
    st_d3d_sphere(st, TG_SPHEREMAP_LH_MIRROR, 1, 1);
    camera_d3d(r, st);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
}
static void b_d3d_sphere_verbatim(tg_state *st, tu_rng *r)
{
    st_d3d_sphere(st, TG_SPHEREMAP_GL_VERBATIM, 1, 0);
    camera_d3d(r, st);
    st->vertex_blend = TG_VBLEND_2WEIGHTS;
}
static void b_d3d_sphere_nonlocal(tg_state *st, tu_rng *r)
{
    st_d3d_sphere(st, TG_SPHEREMAP_LH_MIRROR, 0, 1);
    camera_d3d(r, st);
    st->vertex_blend = TG_VBLEND_1WEIGHTS;
}
static void b_d3d_sphere_tex(tg_state *st, tu_rng *r)
{
    st_d3d_sphere(st, TG_SPHEREMAP_LH_MIRROR, 1, 1);
    camera_d3d(r, st);
    st->stage[0].ttff = TG_TTFF_COUNT4;
    dense(r, st->stage[0].texture);
}
static void b_gl_sphere(tg_state *st, tu_rng *r)
{
    st_gl_sphere(st, 1);
    tu_random_affine(r, st->modelview, 0.5, 2.0, 0.0, 1);
    st->modelview[14] = -25.0f;
}
static void b_d3d_position(tg_state *st, tu_rng *r)
{
    init_d3d(st);
    camera_d3d(r, st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
}
static void b_d3d_normal(tg_state *st, tu_rng *r)
{
    init_d3d(st);
    camera_d3d(r, st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
}
static void b_d3d_normal_normalized(tg_state *st, tu_rng *r)
{
    b_d3d_normal(st, r);
    st->normalize_normals = 1;
}
static void b_d3d_reflection(tg_state *st, tu_rng *r)
{
    init_d3d(st);
    camera_d3d(r, st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->normalize_normals = 1;
    st->stage[0].ttff = TG_TTFF_COUNT4;
    dense(r, st->stage[0].texture);
}
static void b_d3d_passthru(tg_state *st, tu_rng *r)
{
    (void)r;
    init_d3d(st);
}
static void b_d3d_passthru_tex(tg_state *st, tu_rng *r)
{
    init_d3d(st);
    st->stage[0].ttff = TG_TTFF_COUNT4;
    dense(r, st->stage[0].texture);
}
static void b_gl_linear(tg_state *st, tu_rng *r)
{
    init_gl(st);
    b_gl_sphere(st, r);
    st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
    st->stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
    st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
    st->stage[0].gl_texgen[3] = TG_GL_NONE;
    for (int c = 0; c < 4; c++)
        for (int e = 0; e < 4; e++) {
            st->stage[0].eye_plane[c][e] = (float)tu_uniform(r, 0.25, 1.0);
            st->stage[0].object_plane[c][e] = (float)tu_uniform(r, 0.25, 1.0);
        }
}
static void b_gl_none(tg_state *st, tu_rng *r)
{
    (void)r;
    init_gl(st);
}

#define ALL(x)                                                                                     \
    {                                                                                              \
        x, x, x, x                                                                                 \
    }

static const bad_case bad_cases[] = {
    /* sphere maps: every sphere-map output of the vertex is NaN (components 0 and 1; 2 and 3
     * are the constant padding) */
    {"D3D LH sphere, blend 3, bad position x", b_d3d_sphere_lh, 0, F_PX, {E_NAN, E_NAN}},
    {"D3D LH sphere, blend 3, bad position z", b_d3d_sphere_lh, 0, F_PZ, {E_NAN, E_NAN}},
    {"D3D LH sphere, blend 3, bad normal y", b_d3d_sphere_lh, 0, F_NY, {E_NAN, E_NAN}},
    {"D3D LH sphere, blend 3, bad weight 0", b_d3d_sphere_lh, 0, F_W0, {E_NAN, E_NAN}},
    {"D3D LH sphere, blend 3, bad weight 2", b_d3d_sphere_lh, 0, F_W2, {E_NAN, E_NAN}},
    {"D3D verbatim sphere, blend 2, bad position y",
     b_d3d_sphere_verbatim,
     0,
     F_PY,
     {E_NAN, E_NAN}},
    {"D3D verbatim sphere, blend 2, bad normal z", b_d3d_sphere_verbatim, 0, F_NZ, {E_NAN, E_NAN}},
    {"D3D verbatim sphere, blend 2, bad weight 1", b_d3d_sphere_verbatim, 0, F_W1, {E_NAN, E_NAN}},
    {"D3D non-local sphere, bad normal x", b_d3d_sphere_nonlocal, 0, F_NX, {E_NAN, E_NAN}},
    {"D3D non-local sphere, bad weight 0", b_d3d_sphere_nonlocal, 0, F_W0, {E_NAN, E_NAN}},
    {"D3D sphere + COUNT4, bad normal z", b_d3d_sphere_tex, 0, F_NZ, ALL(E_NAN)},
    {"D3D sphere + COUNT4, bad position x", b_d3d_sphere_tex, 0, F_PX, ALL(E_NAN)},
    {"GL sphere, bad position x", b_gl_sphere, 0, F_PX, {E_NAN, E_NAN}},
    {"GL sphere, bad position z", b_gl_sphere, 0, F_PZ, {E_NAN, E_NAN}},
    {"GL sphere, bad normal x", b_gl_sphere, 0, F_NX, {E_NAN, E_NAN}},
    {"GL sphere, bad normal z", b_gl_sphere, 0, F_NZ, {E_NAN, E_NAN}},
    /* sphere map with a bad texcoord, which it does not read: unaffected */
    {"D3D LH sphere, bad texcoord (unread)", b_d3d_sphere_lh, 4, F_T1, ALL(E_ORACLE)},
    /* other modes: IEEE (dense matrices, so every dependent output is non-finite; NaN stays
     * NaN); the constant w = 1 does not depend on the input */
    {"D3D position, blend 3, bad position y",
     b_d3d_position,
     0,
     F_PY,
     {E_NONFIN, E_NONFIN, E_NONFIN, E_ORACLE}},
    {"D3D position, blend 3, bad weight 1",
     b_d3d_position,
     0,
     F_W1,
     {E_NONFIN, E_NONFIN, E_NONFIN, E_ORACLE}},
    {"D3D position, bad normal (unread)", b_d3d_position, 0, F_NX, ALL(E_ORACLE)},
    {"D3D normal, bad normal x", b_d3d_normal, 0, F_NX, {E_NONFIN, E_NONFIN, E_NONFIN, E_ORACLE}},
    {"D3D normal, bad position (unread)", b_d3d_normal, 0, F_PZ, ALL(E_ORACLE)},
    {"D3D normal normalized, bad normal y",
     b_d3d_normal_normalized,
     0,
     F_NY,
     {E_NONFIN, E_NONFIN, E_NONFIN, E_ORACLE}},
    {"D3D reflection + COUNT4, bad position z", b_d3d_reflection, 0, F_PZ, ALL(E_NONFIN)},
    {"D3D reflection + COUNT4, bad normal x", b_d3d_reflection, 0, F_NX, ALL(E_NONFIN)},
    {"D3D passthru, bad texcoord 2",
     b_d3d_passthru,
     4,
     F_T2,
     {E_ORACLE, E_ORACLE, E_NONFIN, E_ORACLE}},
    {"D3D passthru + COUNT4, bad texcoord 0", b_d3d_passthru_tex, 4, F_T0, ALL(E_NONFIN)},
    {"D3D passthru + COUNT4, bad texcoord 3", b_d3d_passthru_tex, 4, F_T3, ALL(E_NONFIN)},
    {"GL eye/object/normal/none, bad position x",
     b_gl_linear,
     4,
     F_PX,
     {E_NONFIN, E_NONFIN, E_ORACLE, E_ORACLE}},
    {"GL eye/object/normal/none, bad normal y",
     b_gl_linear,
     4,
     F_NY,
     {E_ORACLE, E_ORACLE, E_NONFIN, E_ORACLE}},
    {"GL eye/object/normal/none, bad texcoord 3",
     b_gl_linear,
     4,
     F_T3,
     {E_ORACLE, E_ORACLE, E_ORACLE, E_NONFIN}},
    /* GL with the identity texture matrix (skipped): only the coordinate read is affected */
    {"GL no texgen, bad texcoord 1", b_gl_none, 4, F_T1, {E_ORACLE, E_NONFIN, E_ORACLE, E_ORACLE}},
};

/* For non-finite checks the oracle cannot be used component-wise where IEEE propagation
 * differs between "skip the identity" and "multiply by it": E_ORACLE components are compared
 * against the oracle run on the vertex with the bad input replaced by a finite value (they do
 * not depend on it). */
static void nonfinite_case(const bad_case *bc, float bad, tu_rng *r)
{
    tg_state st;
    bc->setup(&st, r);
    hv v[BLOCK];
    for (int i = 0; i < BLOCK; i++) {
        double n[3];
        tu_unit_vector(r, n);
        v[i] =
            mkv(tu_uniform(r, -1, 1), tu_uniform(r, -1, 1), tu_uniform(r, -1, 1), n[0], n[1], n[2]);
        for (int k = 0; k < 3; k++)
            v[i].w[k] = (float)tu_uniform(r, 0.0, 0.3);
        for (int k = 0; k < 4; k++)
            v[i].t[k] = (float)tu_uniform(r, -2.0, 2.0);
    }
    float clean[BLOCK][4], dirty[BLOCK][4];
    eval_lib(&st, v, BLOCK, bc->tex_count, clean);
    /* poison vertices 0, 17, 18 and 36 (block start, middle, a neighbouring pair, end) */
    static const int bad_idx[] = {0, 17, 18, 36};
    hv pv[BLOCK];
    memcpy(pv, v, sizeof v);
    for (size_t b = 0; b < sizeof bad_idx / sizeof bad_idx[0]; b++)
        *field(&pv[bad_idx[b]], bc->field) = bad;
    eval_lib(&st, pv, BLOCK, bc->tex_count, dirty);
    char what[160];
    for (int i = 0; i < BLOCK; i++) {
        int is_bad = 0;
        for (size_t b = 0; b < sizeof bad_idx / sizeof bad_idx[0]; b++)
            is_bad |= bad_idx[b] == i;
        double want[4];
        oracle4(&st, &v[i], bc->tex_count, want);
        snprintf(what, sizeof what, "%s = %g, vertex %d", bc->name, (double)bad, i);
        if (!is_bad) {
            /* neighbours: identical to the clean run, and right */
            for (int k = 0; k < 4; k++)
                if (!same_or_both_nan(dirty[i][k], clean[i][k])) {
                    print_error("%s: a good vertex changed (%.9g -> %.9g) because of a bad "
                                "neighbour\n",
                                what, (double)clean[i][k], (double)dirty[i][k]);
                    fail();
                }
            if (is_sphere_state(&st) && st.stage[0].ttff == TG_TTFF_DISABLE) {
                check_sphere(&st, &v[i], dirty[i], what);
            } else {
                for (int k = 0; k < 4; k++)
                    if (!(tu_abs_err((double)dirty[i][k], want[k]) <=
                          fmax(1e-4, 64.0 * UT()) * fmax(1.0, fabs(want[k])))) {
                        print_error("%s: component %d = %.9g, oracle %.9g\n", what, k,
                                    (double)dirty[i][k], want[k]);
                        fail();
                    }
            }
            continue;
        }
        for (int k = 0; k < 4; k++) {
            float g = dirty[i][k];
            int ok = 1;
            switch (bc->e[k]) {
            case E_NAN:
                ok = isnan(g);
                break;
            case E_NONFIN:
                ok = isnan(bad) ? isnan(g) : !isfinite(g);
                break;
            case E_ORACLE:
                ok = isfinite(g) && tu_abs_err((double)g, want[k]) <=
                                        fmax(1e-4, 64.0 * UT()) * fmax(1.0, fabs(want[k]));
                break;
            default:
                break;
            }
            if (!ok) {
                static const char *const en[] = {"any", "NaN", "non-finite",
                                                 "finite, as without the bad input"};
                print_error("%s: component %d = %.9g, want %s (oracle without the bad input: "
                            "%.9g)\n",
                            what, k, (double)g, en[bc->e[k]], want[k]);
                fail();
            }
        }
    }
}

static void test_nonfinite_inputs(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x7A7u);
    const float bads[] = {NAN, INFINITY, -INFINITY, -NAN};
    for (size_t c = 0; c < sizeof bad_cases / sizeof bad_cases[0]; c++)
        for (size_t b = 0; b < sizeof bads / sizeof bads[0]; b++)
            nonfinite_case(&bad_cases[c], bads[b], &r);
}

/* The policy applied to the sphere map of a vertex the oracle says is bad, hand-checked: an
 * Inf position has a perfectly good direction limit ((1,0,0) for (Inf, 0, 0)), but the policy
 * says NaN, not the limit; likewise an Inf normal under normalization. */
static void test_nonfinite_sphere_policy_not_limit(void **state)
{
    (void)state;
    hv v[4] = {mkv(DINF, 0, 0, 0, 0, 1), mkv(0, 0, 5, DINF, 0, 0), mkv(0, 0, -DINF, 0, 1, 0),
               mkv(0, 0, 5, 0, 0, -DINF)};
    for (int ci = 0; ci < 3; ci++) {
        tg_state st;
        st_conv(&st, (conv)ci, 1);
        float out[4][4];
        eval_lib(&st, v, 4, 0, out);
        for (int i = 0; i < 4; i++)
            if (!(isnan(out[i][0]) && isnan(out[i][1]))) {
                print_error("%s: Inf input %d gives (%g, %g), want NaN\n", conv_name[ci], i,
                            (double)out[i][0], (double)out[i][1]);
                fail();
            }
    }
    /* Non-local viewer (R from N alone), raw and normalized normals with one bad component:
     * both s and t NaN, whichever of them the bad component reaches arithmetically. */
    hv w[4] = {mkv(1, 2, 3, DINF, 0, 1), mkv(1, 2, 3, 0, -DINF, 0.5), mkv(1, 2, 3, DNAN, 0, 1),
               mkv(1, 2, 3, 0.5, 0, -DINF)};
    for (int pol = 0; pol < 2; pol++)
        for (int nl = 0; nl < 2; nl++)
            for (int norm = 0; norm < 2; norm++) {
                tg_state st;
                st_d3d_sphere(&st, (tg_spheremap_policy)pol, 0, norm);
                st.nonlocal = nl ? TG_NONLOCAL_DOC_FORMULA : TG_NONLOCAL_VIEWER_MINUS_Z;
                float out[4][4];
                eval_lib(&st, w, 4, 0, out);
                for (int i = 0; i < 4; i++)
                    if (!(isnan(out[i][0]) && isnan(out[i][1]))) {
                        print_error("non-local sphere map (policy %d, nonlocal %d, normalize %d): "
                                    "bad normal %d gives (%g, %g), want NaN\n",
                                    pol, (int)st.nonlocal, norm, i, (double)out[i][0],
                                    (double)out[i][1]);
                        fail();
                    }
            }
}

/* ---- wide exponent range ----------------------------------------------------------------------
 */

static float wide_float(tu_rng *r)
{
    if (tu_next(r) % 64 == 0)
        return 0.0f;
    int e = -140 + (int)(tu_next(r) % 261); /* 2^-140 .. 2^120 */
    double m = tu_uniform(r, 1.0, 2.0);
    return (float)((tu_next(r) & 1 ? -1.0 : 1.0) * ldexp(m, e));
}

static int vec_fits(const double v[3], double limit)
{
    for (int k = 0; k < 3; k++)
        if (!(fabs(v[k]) <= limit))
            return 0;
    return 1;
}

static double vlen(const double v[3])
{
    double mx = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    if (mx == 0.0)
        return 0.0;
    double a = v[0] / mx, b = v[1] / mx, c = v[2] / mx;
    return mx * sqrt(a * a + b * b + c * c);
}

/* The policy: sphere-map s and t are finite and in [0,1] whenever the camera-space vectors
 * (P, the unnormalized N, R) are finite (checked in double by the oracle, with a margin of 16
 * below FLT_MAX so that a correct float evaluation cannot overflow). Where all of them are of
 * moderate size (2^-100 .. 2^60) the eps/m bound of the file comment is checked too. */
static void test_sphere_wide_exponents(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x81DEu);
    enum { NW = 10000 };
    hv *v = malloc(NW * sizeof *v);
    float(*out)[4] = malloc(NW * sizeof *out);
    assert_non_null(v);
    assert_non_null(out);
    for (int config = 0; config < 12; config++) {
        conv c = (conv)(config % 3);
        int norm = (config / 3) % 2;
        int cam = config / 6; /* 0: identity, 1: random rotation * scale + translation */
        tg_state st;
        st_conv(&st, c, norm);
        if (c != CONV_GL && config % 4 == 1)
            st.local_viewer = 0;
        if (cam) {
            float m[16];
            tu_random_affine(&r, m, 0.7, 1.4, 4.0, 1);
            memcpy(c == CONV_GL ? st.modelview : st.world[0], m, sizeof m);
        }
        for (int i = 0; i < NW; i++) {
            v[i] = mkv(0, 0, 0, 0, 0, 0);
            for (int k = 0; k < 3; k++) {
                v[i].p[k] = wide_float(&r);
                v[i].n[k] = wide_float(&r);
            }
        }
        eval_lib(&st, v, NW, 0, out);
        int checked = 0, bounded = 0, cancel_nan = 0;
        double worst = 0.0;
        for (int i = 0; i < NW; i++) {
            double P[4], Nraw[4], R[3], N[3];
            oracle_pn(&st, &v[i], P, Nraw);
            oracle_rn(&st, &v[i], R, N);
            /* |R| <= 1 + 2|N|^2 bounds every correctly rounded evaluation of R; an exact R
             * that is small only through cancellation in N.I (N nearly perpendicular to I) is
             * not enough, since the float N.I need not cancel */
            double lim = (double)FLT_MAX / 16.0;
            double ln2 = vlen(N);
            if (!vec_fits(P, lim) || !vec_fits(Nraw, lim) || !vec_fits(R, lim) ||
                !(1.0 + 2.0 * ln2 * ln2 <= lim)) {
                if (vec_fits(P, lim) && vec_fits(Nraw, lim) && vec_fits(R, lim) &&
                    !(isfinite(out[i][0]) && isfinite(out[i][1])))
                    cancel_nan++;
                continue;
            }
            checked++;
            for (int k = 0; k < 2; k++)
                if (!isfinite(out[i][k]) || out[i][k] < 0.0f || out[i][k] > 1.0f) {
                    print_error("%s%s%s: vertex p=(%a,%a,%a) n=(%a,%a,%a): component %d = %.9g "
                                "(camera-space vectors finite: must be finite in [0,1])\n",
                                conv_name[c], norm ? " normalized" : "", cam ? " camera" : "",
                                (double)v[i].p[0], (double)v[i].p[1], (double)v[i].p[2],
                                (double)v[i].n[0], (double)v[i].n[1], (double)v[i].n[2], k,
                                (double)out[i][k]);
                    fail();
                }
            double lp = vlen(P), ln = vlen(Nraw);
            if (lp >= 0x1p-100 && lp <= 0x1p60 && ln >= 0x1p-100 && ln <= 0x1p60) {
                bounded++;
                double err = check_sphere(&st, &v[i], out[i], "wide exponents");
                double b = sphere_bound(sing_dist_of(c, R), N);
                worst = fmax(worst, err / b);
            }
        }
        print_message("%s%s%s%s: %d of %d vertices with finite camera-space vectors, all in "
                      "[0,1]; %d within the eps/m bound (worst error/bound %.3g); %d not "
                      "finite where only the exact R is finite\n",
                      conv_name[c], norm ? " normalized" : "", cam ? " camera" : "",
                      st.api == TG_API_D3D && !st.local_viewer ? " non-local" : "", checked, NW,
                      bounded, worst, cancel_nan);
        assert_true(checked >= NW / 4);
        assert_true(bounded >= NW / 20);
    }
    free(v);
    free(out);
}

/* ---- mixed scales ----------------------------------------------------------------------------
 * Vectors whose components lie up to 2^120 apart, from world matrices that scale each axis by
 * its own power of ten or two (2^-60 .. 2^60) and vertices whose components are 2^-60 .. 2^60
 * apart. Every normalization must keep each component to its own relative accuracy (a
 * component whose normalized value is a normal float must not be lost because another one is
 * large), so the checks are per component, not relative to the largest one.
 *
 * Bounds, with the exact (double) camera-space vectors: for v = normalize(V),
 *     |dv_k| <= C UT |v_k| + C 2^-149 (1 + 1/|V|)
 * (relative rounding of each component, plus the absolute error of a component that is a
 * subnormal float); for R = I - 2 (N.I) N with I = normalize(P) and N as the state makes it,
 *     |dR_k| <= C UT (|I_k| + 2 |N_k| sum_j |N_j I_j|)
 *               + C (eI + 2 |N_k| sum_j (|N_j| eI + |I_j| eN) + 2 |N.I| eN)
 * with eI = 2^-149 (1 + 1/|P|) and eN = 2^-149 (1 + 1/|N_raw|) when N is normalized, 2^-149
 * when not: the condition of R_k (the magnitude of the terms that cancel in it), and the
 * subnormal floors carried through (a camera-space component that is a subnormal float holds
 * an absolute error up to 2^-150, which normalization divides by the vector's length).
 * C = 16. In the precise tier the cancellation is in double: C UA cond + C UT |R_k| (the
 * output's rounding) instead of C UT cond. */

#define MIX_C 16.0
#define SUB 0x1p-149

static double mix_norm_tol(const double *V, int k)
{
    double l = vlen(V);
    return MIX_C * UT() * fabs(V[k]) / l + MIX_C * SUB * (1.0 + 1.0 / l);
}

static double mix_refl_tol(const double P[3], const double N[3], double eN, int k)
{
    double lp = vlen(P), I[3], sn = 0.0, sni = 0.0, si = 0.0, d = 0.0;
    for (int j = 0; j < 3; j++) {
        I[j] = P[j] / lp;
        sn += fabs(N[j]);
        si += fabs(I[j]);
        sni += fabs(N[j] * I[j]);
        d += N[j] * I[j];
    }
    double eI = SUB * (1.0 + 1.0 / lp);
    double cond = fabs(I[k]) + 2.0 * fabs(N[k]) * sni;
    double flo = eI + 2.0 * fabs(N[k]) * (sn * eI + si * eN) + 2.0 * fabs(d) * eN;
    if (g_tier == TG_TIER_PRECISE)
        return MIX_C * (UA() * cond + UT() * fabs(I[k] - 2.0 * d * N[k])) + MIX_C * flo;
    return MIX_C * UT() * cond + MIX_C * flo;
}

/* Component k of got against want within tol; returns the error/tolerance ratio. */
static double mix_expect(float got, double want, double tol, const char *what, int k)
{
    double err = tu_abs_err((double)got, want);
    if (!(err <= tol)) {
        print_error("%s: component %d = %.9g, want %.9g (error %.3g, tolerance %.3g)\n", what, k,
                    (double)got, want, err, tol);
        fail();
    }
    return err / tol;
}

/* The reproductions: each value worked out by hand. */
static void test_mixed_scale_reproductions(void **state)
{
    (void)state;
    tg_state st;
    float out[4];
    double tol = 8 * UT();
    /* P = (1e-21, 0, 1e16), N = (1e20, 0, 0) unnormalized: I = (1e-37, 0, 1), N.I = 1e-17,
     * R = (1e-37 - 2e3, 0, 1) */
    hv v = mkv(1e-21, 0, 1e16, 1e20, 0, 0);
    init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    eval1(&st, &v, 0, out);
    const double r1[4] = {-2000.0, 0.0, 1.0, 0.0};
    for (int k = 0; k < 4; k++)
        mix_expect(out[k], r1[k], tol * fmax(1.0, fabs(r1[k])), "D3D reflection, P.x 1e-37 of P.z", k);
    /* GL: the same with z = -1e16, R = (-2e3, 0, -1) */
    v = mkv(1e-21, 0, -1e16, 1e20, 0, 0);
    init_gl(&st);
    for (int c = 0; c < 3; c++)
        st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
    eval1(&st, &v, 0, out);
    const double r2[3] = {-2000.0, 0.0, -1.0};
    for (int k = 0; k < 3; k++)
        mix_expect(out[k], r2[k], tol * fmax(1.0, fabs(r2[k])), "GL reflection map, u.x 1e-37", k);
    /* NORMALIZENORMALS of (1e16, 1e-18, 0) and (1e16, 1e-14, 0): (1, 1e-34, 0), (1, 1e-30, 0) */
    const double small[2] = {1e-18, 1e-14};
    for (int i = 0; i < 2; i++) {
        v = mkv(0, 0, 5, 1e16, small[i], 0);
        init_d3d(&st);
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        st.normalize_normals = 1;
        eval1(&st, &v, 0, out);
        double want[3] = {1.0, (double)(float)small[i] / (double)1e16f, 0.0};
        for (int k = 0; k < 3; k++)
            mix_expect(out[k], want[k], tol * fabs(want[k]) + SUB, "NORMALIZENORMALS, N.y 1e-34", k);
    }
}

/* A float 2^e * m, m uniform in [1, 2), random sign. */
static float mix_float(tu_rng *r, int e)
{
    double m = tu_uniform(r, 1.0, 2.0);
    return (float)((tu_next(r) & 1 ? -1.0 : 1.0) * ldexp(m, e));
}

/* A world (D3D) or modelview (GL) matrix that sends object axis i to camera axis perm(i) with
 * scale +-2^e_i (or 10^d_i), e_i in -60..60: no cancellation in the transforms, condition of
 * the normal matrix up to 2^120. */
static void mix_matrix(tu_rng *r, float m[16])
{
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    const int *pm = perms[tu_next(r) % 6];
    memset(m, 0, 16 * sizeof(float));
    for (int i = 0; i < 3; i++) {
        float sc = tu_next(r) % 3 == 0 ? (float)pow(10.0, (double)((int)(tu_next(r) % 37) - 18))
                                       : mix_float(r, (int)(tu_next(r) % 121) - 60);
        m[4 * i + pm[i]] = sc;
    }
    m[15] = 1.0f;
}

typedef enum mix_mode {
    MIX_D3D_NORMAL,       /* CAMERASPACENORMAL, NORMALIZENORMALS */
    MIX_D3D_REFL,         /* CAMERASPACEREFLECTIONVECTOR, local viewer, raw N */
    MIX_D3D_REFL_NORM,    /* the same with NORMALIZENORMALS */
    MIX_GL_NORMAL,        /* NORMAL_MAP, GL_NORMALIZE */
    MIX_GL_REFL,          /* REFLECTION_MAP, raw N */
    MIX_GL_REFL_NORM,     /* REFLECTION_MAP, GL_NORMALIZE */
    MIX_MODES
} mix_mode;

static const char *const mix_name[MIX_MODES] = {
    "D3D normal, normalized", "D3D reflection", "D3D reflection, normalized",
    "GL normal map, normalized", "GL reflection map", "GL reflection map, normalized"};

static void mix_state(tg_state *st, mix_mode m, const float mat[16])
{
    int gl = m >= MIX_GL_NORMAL;
    int norm = m == MIX_D3D_NORMAL || m == MIX_D3D_REFL_NORM || m == MIX_GL_NORMAL ||
               m == MIX_GL_REFL_NORM;
    int normal = m == MIX_D3D_NORMAL || m == MIX_GL_NORMAL;
    if (gl) {
        init_gl(st);
        memcpy(st->modelview, mat, 16 * sizeof(float));
        for (int c = 0; c < 3; c++)
            st->stage[0].gl_texgen[c] = normal ? TG_GL_NORMAL_MAP : TG_GL_REFLECTION_MAP;
        st->gl_normalize = norm;
    } else {
        init_d3d(st);
        memcpy(st->world[0], mat, 16 * sizeof(float));
        st->stage[0].texcoord_index =
            normal ? TG_TCI_CAMERASPACENORMAL : TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st->normalize_normals = norm;
    }
}

static void test_mixed_scales(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x3A11u);
    enum { NV = 256, NMAT = 24 };
    hv *v = malloc(NV * sizeof *v);
    float(*out)[4] = malloc(NV * sizeof *out);
    assert_non_null(v);
    assert_non_null(out);
    for (int m = 0; m < MIX_MODES; m++) {
        int normal = m == MIX_D3D_NORMAL || m == MIX_GL_NORMAL;
        int norm = m != MIX_D3D_REFL && m != MIX_GL_REFL;
        int checked = 0;
        double worst = 0.0;
        for (int t = 0; t < NMAT; t++) {
            float mat[16];
            if (t == 0) { /* the identity: the vertices' own scales */
                tu_identity(mat);
            } else {
                mix_matrix(&r, mat);
            }
            tg_state st;
            mix_state(&st, (mix_mode)m, mat);
            for (int i = 0; i < NV; i++) {
                /* a base exponent, and each component 2^-60..2^60 from it; a few zeros */
                int base = (int)(tu_next(&r) % 61) - 30;
                v[i] = mkv(0, 0, 0, 0, 0, 0);
                for (int k = 0; k < 3; k++) {
                    v[i].p[k] = tu_next(&r) % 16 == 0
                                    ? 0.0f
                                    : mix_float(&r, base + (int)(tu_next(&r) % 121) - 60);
                    v[i].n[k] = tu_next(&r) % 16 == 0
                                    ? 0.0f
                                    : mix_float(&r, (int)(tu_next(&r) % 121) - 60);
                }
            }
            eval_lib(&st, v, NV, 0, out);
            for (int i = 0; i < NV; i++) {
                double P[4], Nraw[4], R[3], N[3];
                oracle_pn(&st, &v[i], P, Nraw);
                oracle_rn(&st, &v[i], R, N);
                double lp = vlen(P), ln = vlen(Nraw);
                /* camera-space vectors of normal size, whose float evaluation cannot
                 * overflow (R's terms: 1 + 2|N|^2) */
                double lim = (double)FLT_MAX / 16.0, lnn = vlen(N);
                if (!(lp >= 0x1p-100 && ln >= 0x1p-100 && vec_fits(P, lim) &&
                      vec_fits(Nraw, lim) && 1.0 + 2.0 * lnn * lnn <= lim))
                    continue;
                checked++;
                char what[400];
                int len = snprintf(what, sizeof what, "%s, matrix rows", mix_name[m]);
                for (int e = 0; e < 12; e++)
                    if (mat[e] != 0.0f && len > 0 && (size_t)len < sizeof what)
                        len += snprintf(what + len, sizeof what - (size_t)len, " m[%d]=%a", e,
                                        (double)mat[e]);
                if (len > 0 && (size_t)len < sizeof what)
                    snprintf(what + len, sizeof what - (size_t)len,
                             ", p=(%a,%a,%a) n=(%a,%a,%a)", (double)v[i].p[0],
                             (double)v[i].p[1], (double)v[i].p[2], (double)v[i].n[0],
                             (double)v[i].n[1], (double)v[i].n[2]);
                double eN = norm ? SUB * (1.0 + 1.0 / ln) : SUB;
                for (int k = 0; k < 3; k++) {
                    double tol = normal ? mix_norm_tol(Nraw, k) : mix_refl_tol(P, N, eN, k);
                    double want = normal ? N[k] : R[k];
                    worst = fmax(worst, mix_expect(out[i][k], want, tol, what, k));
                }
            }
        }
        print_message("%s: %d vertices over %d mixed-scale matrices, worst error/bound %.3g\n",
                      mix_name[m], checked, NMAT, worst);
        assert_true(checked >= NV * NMAT / 4);
    }
    free(v);
    free(out);
}

/* ---- long normals nearly perpendicular to the eye vector ----------------------------------
 * R = I - 2 (N.I) N with an unnormalized N of length L and N.I small: N.I cancels (its terms
 * are up to L, its value L cos) and R amplifies the rounding of its own operands by about
 * 1 + 2 L^2, whatever the order of operations. The fast tier's fused multiply-adds round N.I
 * and R differently from the exact tier's separate products, and the two differ by up to that
 * much (the kernel fuzzer's fuzz/regress/kernels/fast-tier-long-normal-avx2, issue 15 item 3):
 * a float evaluation has no better guarantee there, so every tier is held to the bound that
 * follows R's componentwise condition in its operands (mix_refl_tol, as for the mixed scales),
 * here against the double oracle for L up to 1000 and cos(N, I) down to 0. */
static void test_long_normal_cancellation(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x10A6u);
    enum { NV = 192 };
    static const double lens[] = {4.0, 30.0, 150.0, 1000.0};
    static const double coss[] = {1e-1, 1e-3, 1e-5, 0.0};
    hv *v = malloc(NV * sizeof *v);
    float(*out)[4] = malloc(NV * sizeof *out);
    assert_non_null(v);
    assert_non_null(out);
    for (int gl = 0; gl < 2; gl++) {
        double worst = 0.0;
        int checked = 0;
        tg_state st;
        if (gl) {
            init_gl(&st);
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        } else {
            init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            st.local_viewer = 1;
        }
        for (size_t li = 0; li < sizeof lens / sizeof lens[0]; li++)
            for (size_t ci = 0; ci < sizeof coss / sizeof coss[0]; ci++) {
                for (int i = 0; i < NV; i++) {
                    /* P in front of the camera (D3D +z, GL -z), at distance 2..8 */
                    double p[3], w[3], lp = 0.0, lw = 0.0, dw = 0.0;
                    for (int k = 0; k < 3; k++)
                        p[k] = tu_uniform(&r, -1.0, 1.0);
                    p[2] = gl ? -tu_uniform(&r, 1.0, 2.0) : tu_uniform(&r, 1.0, 2.0);
                    for (int k = 0; k < 3; k++)
                        lp += p[k] * p[k];
                    lp = sqrt(lp);
                    double dist = tu_uniform(&r, 2.0, 8.0);
                    for (int k = 0; k < 3; k++)
                        p[k] *= dist / lp;
                    /* N = L (cos I + sin W), W a unit vector perpendicular to I */
                    for (int k = 0; k < 3; k++)
                        w[k] = tu_uniform(&r, -1.0, 1.0);
                    for (int k = 0; k < 3; k++)
                        dw += w[k] * p[k] / dist;
                    for (int k = 0; k < 3; k++) {
                        w[k] -= dw * p[k] / dist;
                        lw += w[k] * w[k];
                    }
                    lw = sqrt(lw);
                    double cs = coss[ci] * (tu_next(&r) & 1 ? 1.0 : -1.0);
                    double sn = sqrt(1.0 - cs * cs);
                    v[i] = mkv(p[0], p[1], p[2], 0, 0, 0);
                    for (int k = 0; k < 3; k++)
                        v[i].n[k] = (float)(lens[li] * (cs * p[k] / dist + sn * w[k] / lw));
                }
                eval_lib(&st, v, NV, 0, out);
                for (int i = 0; i < NV; i++) {
                    double P[4], Nraw[4], R[3], N[3];
                    oracle_pn(&st, &v[i], P, Nraw);
                    oracle_rn(&st, &v[i], R, N);
                    char what[200];
                    snprintf(what, sizeof what,
                             "%s reflection, |N| = %g, cos(N, I) = %g, p=(%a,%a,%a) n=(%a,%a,%a)",
                             gl ? "GL" : "D3D", lens[li], coss[ci], (double)v[i].p[0],
                             (double)v[i].p[1], (double)v[i].p[2], (double)v[i].n[0],
                             (double)v[i].n[1], (double)v[i].n[2]);
                    for (int k = 0; k < 3; k++)
                        worst = fmax(worst, mix_expect(out[i][k], R[k],
                                                       mix_refl_tol(P, N, SUB, k), what, k));
                    checked++;
                }
            }
        print_message("%s reflection, long normals nearly perpendicular to I: %d vertices, worst "
                      "error/bound %.3g\n",
                      gl ? "GL" : "D3D", checked, worst);
    }
    free(v);
    free(out);
}

static int tier_exact(void **state)
{
    (void)state;
    g_tier = TG_TIER_EXACT;
    return 0;
}

static int tier_fast(void **state)
{
    (void)state;
    g_tier = TG_TIER_FAST;
    return 0;
}

static int tier_approx(void **state)
{
    (void)state;
    g_tier = TG_TIER_APPROX;
    return 0;
}

static int tier_precise(void **state)
{
    (void)state;
    g_tier = TG_TIER_PRECISE;
    return 0;
}

int main(void)
{
    /* every hard case in every tier */
    const struct CMUnitTest tiered[] = {
        cmocka_unit_test(test_sphere_singular_gl),
        cmocka_unit_test(test_sphere_singular_d3d_lh),
        cmocka_unit_test(test_sphere_singular_d3d_verbatim),
        cmocka_unit_test(test_sphere_near_singular_gl),
        cmocka_unit_test(test_sphere_near_singular_d3d_lh),
        cmocka_unit_test(test_sphere_near_singular_d3d_verbatim),
        cmocka_unit_test(test_sphere_continuity_sweep),
        cmocka_unit_test(test_naive_normalize_fails_extremes),
        cmocka_unit_test(test_zero_normal),
        cmocka_unit_test(test_vertex_at_eye),
        cmocka_unit_test(test_nonunit_normals),
        cmocka_unit_test(test_singular_worldview),
        cmocka_unit_test(test_huge_tiny_inputs),
        cmocka_unit_test(test_denormal_inputs),
        cmocka_unit_test(test_nonfinite_inputs),
        cmocka_unit_test(test_nonfinite_sphere_policy_not_limit),
        cmocka_unit_test(test_sphere_wide_exponents),
        cmocka_unit_test(test_mixed_scale_reproductions),
        cmocka_unit_test(test_mixed_scales),
        cmocka_unit_test(test_long_normal_cancellation),
    };
    /* the naive-form demonstrations compare against the exact tier's bound */
    const struct CMUnitTest exact_only[] = {
        cmocka_unit_test(test_naive_sphere_fails_near_singular),
        cmocka_unit_test(test_naive_sphere_fails_extremes),
    };
    int rc = 0;
    rc |= cmocka_run_group_tests_name("exact tier", tiered, tier_exact, NULL);
    rc |= cmocka_run_group_tests_name("exact tier, naive forms", exact_only, tier_exact, NULL);
    rc |= cmocka_run_group_tests_name("fast tier", tiered, tier_fast, NULL);
    rc |= cmocka_run_group_tests_name("approx tier", tiered, tier_approx, NULL);
    rc |= cmocka_run_group_tests_name("precise tier", tiered, tier_precise, NULL);
    return rc;
}
