/* test_policies.c - every policy of tg_state does what its doc in texgen.h says.
 *
 * Each case is a small vertex whose answer is worked out by hand in the comment next to it. The
 * library's output must match the hand value, and so must the double oracle (which checks the
 * oracle too). The vertex is replicated 19 times so that SIMD bodies and tails both see it.
 * Also: the defaults of tg_state_init_d3d / tg_state_init_gl are the documented ones, and states
 * the oracle calls invalid are rejected by tg_plan_create with the documented status.
 *
 * Bound: the hand values are O(1) and the library computes in float, a handful of roundings of
 * at most 2^-24 relative each: |got - hand| <= 1e-6 (about 8 ulp of 1). The oracle computes in
 * double from the same float inputs: |oracle - hand| <= 1e-12 (the hand values are exact
 * decimals or short expressions; float inputs such as 0.6f differ from 0.6 by < 3e-8, so where
 * such inputs are used the oracle bound is 1e-7 and it says so).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"

#define NREP 19
#define LIB_TOL 1e-6

typedef struct vtx {
    float p[3], n[3], w[3], t[4];
    uint32_t tex_count;
} vtx;

/* Runs st on NREP copies of v through tg_eval_soa with 4 outputs; all copies must agree. */
static tg_status lib_eval(const tg_state *st, const vtx *v, float out[4])
{
    float a[17][NREP];
    for (int i = 0; i < NREP; i++) {
        for (int k = 0; k < 3; k++) {
            a[k][i] = v->p[k];
            a[3 + k][i] = v->n[k];
            a[6 + k][i] = v->w[k];
        }
        for (int k = 0; k < 4; k++)
            a[9 + k][i] = v->t[k];
    }
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = a[0];
    in.y = a[1];
    in.z = a[2];
    in.nx = a[3];
    in.ny = a[4];
    in.nz = a[5];
    for (int k = 0; k < 3; k++)
        in.weight[k] = a[6 + k];
    for (int k = 0; k < 4; k++)
        in.texcoord[0][k] = a[9 + k];
    in.texcoord_size[0] = v->tex_count;
    tg_soa_out out4;
    memset(&out4, 0, sizeof out4);
    for (int c = 0; c < 4; c++) {
        out4.c[c] = a[13 + c];
        for (int i = 0; i < NREP; i++)
            a[13 + c][i] = -12345.0f;
    }
    out4.count = 4;
    tg_status s = tg_eval_soa(st, &in, &out4, NREP);
    if (s != TG_OK)
        return s;
    for (int c = 0; c < 4; c++) {
        out[c] = a[13 + c][0];
        for (int i = 1; i < NREP; i++)
            if (!tu_same_bits(a[13 + c][i], out[c]))
                fail_msg("copies of the same vertex differ (component %d, copy %d)", c, i);
    }
    /* every ISA the CPU has gives the same bits (the exact tier is bit-identical) */
    for (int isa = 0; isa < 4; isa++) {
        if (!tg_isa_supported((tg_isa)isa))
            continue;
        tg_plan *plan = NULL;
        assert_int_equal(tg_plan_create(st, &plan), TG_OK);
        assert_int_equal(tg_plan_set_isa(plan, (tg_isa)isa), TG_OK);
        for (int c = 0; c < 4; c++)
            for (int i = 0; i < NREP; i++)
                a[13 + c][i] = -12345.0f;
        s = tg_run_soa(plan, &in, &out4, NREP);
        tg_plan_destroy(plan);
        if (s != TG_OK)
            return s;
        for (int c = 0; c < 4; c++)
            for (int i = 0; i < NREP; i++)
                if (!tu_same_bits(a[13 + c][i], out[c]))
                    fail_msg("isa %s: component %d copy %d = %.9g, tg_eval_soa gave %.9g",
                             tg_isa_name((tg_isa)isa), c, i, (double)a[13 + c][i], (double)out[c]);
    }
    return TG_OK;
}

static void to_oracle(const vtx *v, oracle_vertex *o)
{
    memset(o, 0, sizeof *o);
    o->x = (double)v->p[0];
    o->y = (double)v->p[1];
    o->z = (double)v->p[2];
    o->nx = (double)v->n[0];
    o->ny = (double)v->n[1];
    o->nz = (double)v->n[2];
    for (int k = 0; k < 3; k++)
        o->w[k] = (double)v->w[k];
    for (int k = 0; k < 4; k++)
        o->tex[k] = (double)v->t[k];
    o->tex_count = v->tex_count;
}

/* The library and the oracle both give `hand` (components 0..ncomp-1). */
static void check_case(const char *what, const tg_state *st, const vtx *v, const double hand[4],
                       int ncomp, double oracle_tol)
{
    float got[4];
    tg_status s = lib_eval(st, v, got);
    if (s != TG_OK)
        fail_msg("%s: tg_eval_soa returned %s", what, tg_status_str(s));
    oracle_vertex ov;
    to_oracle(v, &ov);
    double want[4];
    if (oracle_eval(st, &ov, want) != 0)
        fail_msg("%s: the oracle rejects the state", what);
    for (int c = 0; c < ncomp; c++) {
        if (!(tu_abs_err(want[c], hand[c]) <= oracle_tol))
            fail_msg("%s: ORACLE component %d = %.12g, hand-worked %.12g", what, c, want[c],
                     hand[c]);
        if (!(tu_abs_err((double)got[c], hand[c]) <= LIB_TOL))
            fail_msg("%s: component %d = %.9g, hand-worked %.9g (oracle %.9g)", what, c,
                     (double)got[c], hand[c], want[c]);
    }
}

static void set_diag(float m[16], float a, float b, float c)
{
    tu_identity(m);
    m[0] = a;
    m[5] = b;
    m[10] = c;
}

/* ---------------------------------------------------------------------------------------------
 * spheremap
 */
static void test_spheremap_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st.normalize_normals = 1;
    /* Vertex on the view axis, P = (0,0,5): I = (0,0,1). N = (0,0.6,-0.8) (unit).
     * N.I = -0.8, R = I - 2(N.I)N = (0,0,1) + 1.6*(0,0.6,-0.8) = (0, 0.96, -0.28).
     * LH_MIRROR: R - (0,0,1) = (0,0.96,-1.28), length 1.6, R' = (0,0.6,-0.8):
     *   u = 0.5*0 + 0.5 = 0.5, v = 0.5*0.6 + 0.5 = 0.8; the vector (0.5, 0.8, 1, 0).
     * GL_VERBATIM: R + (0,0,1) = (0,0.96,0.72), length 1.2, m = 2.4:
     *   u = 0/2.4 + 0.5 = 0.5, v = 0.96/2.4 + 0.5 = 0.9; the vector (0.5, 0.9, 0, 1).
     * Without a texture matrix components 2 and 3 are 0 in the output (Windows: a mode's
     * unwritten components are 0; the policy's padding is the input of a texture matrix). */
    vtx v = {{0, 0, 5}, {0, 0.6f, -0.8f}, {0}, {0}, 0};
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("spheremap LH_MIRROR", &st, &v, (double[4]){0.5, 0.8, 0, 0}, 4, 1e-7);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("spheremap GL_VERBATIM", &st, &v, (double[4]){0.5, 0.9, 0, 0}, 4, 1e-7);

    /* The same with N = (0.6,0,-0.8): the mapping is symmetric in x and y.
     * LH (0.8, 0.5), GL (0.9, 0.5), components 2, 3 = 0. */
    vtx vx = {{0, 0, 5}, {0.6f, 0, -0.8f}, {0}, {0}, 0};
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("spheremap LH_MIRROR x", &st, &vx, (double[4]){0.8, 0.5, 0, 0}, 4, 1e-7);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("spheremap GL_VERBATIM x", &st, &vx, (double[4]){0.9, 0.5, 0, 0}, 4, 1e-7);

    /* Head-on N = (0,0,-1): R = (0,0,1) + 2*(0,0,-1) = (0,0,-1).
     * LH: R - (0,0,1) = (0,0,-2), R' = (0,0,-1): (0.5, 0.5), the centre of the map.
     * GL: R + (0,0,1) = 0, m = 0: the singular point, (0.5, 0.5) by definition. */
    vtx h = {{0, 0, 5}, {0, 0, -1}, {0}, {0}, 0};
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("spheremap LH_MIRROR head-on", &st, &h, (double[4]){0.5, 0.5, 0, 0}, 4, 1e-12);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("spheremap GL_VERBATIM head-on (singular)", &st, &h, (double[4]){0.5, 0.5, 0, 0}, 4,
               1e-12);

    /* Grazing N = (1,0,0): N.I = 0, R = I = (0,0,1).
     * LH: R - (0,0,1) = 0: singular, (0.5, 0.5). GL: m = 2*2 = 4, (0.5, 0.5). */
    vtx g = {{0, 0, 5}, {1, 0, 0}, {0}, {0}, 0};
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("spheremap LH_MIRROR grazing (singular)", &st, &g, (double[4]){0.5, 0.5, 0, 0}, 4,
               1e-12);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("spheremap GL_VERBATIM grazing", &st, &g, (double[4]){0.5, 0.5, 0, 0}, 4, 1e-12);

    /* The output layout decides which texture-matrix row translates a 2D lookup (COUNT2):
     * texture = identity with _31 = 0.25, _41 = 0.125. For the first vertex:
     * LH (u,v,1,0): u' = 0.5 + 1*_31 = 0.75, v' = 0.8 + 1*_32(0) = 0.8; components 2,3 = 0.
     * GL (u,v,0,1): u' = 0.5 + 1*_41 = 0.625, v' = 0.9. */
    st.stage[0].ttff = TG_TTFF_COUNT2;
    tu_identity(st.stage[0].texture);
    st.stage[0].texture[8] = 0.25f;
    st.stage[0].texture[12] = 0.125f;
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("spheremap LH_MIRROR + texture", &st, &v, (double[4]){0.75, 0.8, 0, 0}, 4, 1e-7);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("spheremap GL_VERBATIM + texture", &st, &v, (double[4]){0.625, 0.9, 0, 0}, 4, 1e-7);
}

/* ---------------------------------------------------------------------------------------------
 * nonlocal
 */
static void test_nonlocal_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st.local_viewer = 0;
    /* Vertex off axis, P = (3,0,4): the local eye vector is I = (0.6, 0, 0.8).
     * N = (0, 0.6, -0.8).
     * MINUS_Z: R = (-2NzNx, -2NzNy, 1 - 2Nz^2) = (0, 0.96, 1 - 1.28) = (0, 0.96, -0.28).
     * DOC_FORMULA: R = 2NzN - (0,0,1) = (0, -0.96, 0.28).
     * AS_LOCAL: N.I = -0.64, R = I - 2(N.I)N = (0.6, 0, 0.8) + 1.28*(0, 0.6, -0.8)
     *         = (0.6, 0.768, -0.224). */
    /* (no texture matrix: w is 0, Windows) */
    vtx v = {{3, 0, 4}, {0, 0.6f, -0.8f}, {0}, {0}, 0};
    st.nonlocal = TG_NONLOCAL_VIEWER_MINUS_Z;
    check_case("nonlocal VIEWER_MINUS_Z", &st, &v, (double[4]){0, 0.96, -0.28, 0}, 4, 1e-7);
    st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
    check_case("nonlocal DOC_FORMULA", &st, &v, (double[4]){0, -0.96, 0.28, 0}, 4, 1e-7);
    st.nonlocal = TG_NONLOCAL_AS_LOCAL;
    check_case("nonlocal AS_LOCAL", &st, &v, (double[4]){0.6, 0.768, -0.224, 0}, 4, 1e-7);

    /* With LOCALVIEWER TRUE the policy does not matter: always the local formula. */
    st.local_viewer = 1;
    for (int p = 0; p <= 2; p++) {
        st.nonlocal = (tg_nonlocal_policy)p;
        check_case("local viewer ignores nonlocal", &st, &v, (double[4]){0.6, 0.768, -0.224, 0}, 4,
                   1e-7);
    }

    /* Head-on N = (0,0,-1), non-local: MINUS_Z gives (0,0,1-2) = (0,0,-1) (back at the viewer,
     * as the local formula gives for a vertex on the axis); DOC gives (0,0,1). */
    vtx h = {{0, 0, 5}, {0, 0, -1}, {0}, {0}, 0};
    st.local_viewer = 0;
    st.nonlocal = TG_NONLOCAL_VIEWER_MINUS_Z;
    check_case("nonlocal MINUS_Z head-on", &st, &h, (double[4]){0, 0, -1, 0}, 4, 1e-12);
    st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
    check_case("nonlocal DOC head-on", &st, &h, (double[4]){0, 0, 1, 0}, 4, 1e-12);

    /* The non-local reflection feeds SPHEREMAP too: MINUS_Z, LH, first vertex: R as above
     * (0,0.96,-0.28) -> (0.5, 0.8, 0, 0) (worked in test_spheremap_policy). DOC:
     * R = (0,-0.96,0.28), R - (0,0,1) = (0,-0.96,-0.72), length 1.2, R'y = -0.8, v = 0.1. */
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st.nonlocal = TG_NONLOCAL_VIEWER_MINUS_Z;
    check_case("nonlocal MINUS_Z spheremap", &st, &v, (double[4]){0.5, 0.8, 0, 0}, 4, 1e-7);
    st.nonlocal = TG_NONLOCAL_DOC_FORMULA;
    check_case("nonlocal DOC spheremap", &st, &v, (double[4]){0.5, 0.1, 0, 0}, 4, 1e-7);
}

/* ---------------------------------------------------------------------------------------------
 * count1
 */
static void test_count1_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.stage[0].ttff = TG_TTFF_COUNT1;
    /* texture: identity with _11 = 2, _21 = 3, _41 = 0.25. N = (0.5, 0.25, -1), v = (N, 1).
     * NO_TRANSFORM (NVIDIA, Windows today): like DISABLE: (0.5, 0.25, -1, 0), w = 0.
     * TRANSFORM (AMD: "behaves like COUNT2", Wine's d3d9 texture_transform_flags_test):
     *   t0 = 0.5*2 + 0.25*3 + (-1)*0 + 1*0.25 = 2, t1 = 0.25*1 = 0.25 (_22 = 1); 2, 3 = 0. */
    tu_identity(st.stage[0].texture);
    st.stage[0].texture[0] = 2.0f;
    st.stage[0].texture[4] = 3.0f;
    st.stage[0].texture[12] = 0.25f;
    vtx v = {{0, 0, 5}, {0.5f, 0.25f, -1}, {0}, {0}, 0};
    st.count1 = TG_COUNT1_NO_TRANSFORM;
    check_case("count1 NO_TRANSFORM", &st, &v, (double[4]){0.5, 0.25, -1, 0}, 4, 1e-12);
    st.count1 = TG_COUNT1_TRANSFORM;
    check_case("count1 TRANSFORM", &st, &v, (double[4]){2, 0.25, 0, 0}, 4, 1e-12);
    /* COUNT2 is unaffected by the policy: t0 = 2 (as above), t1 = 0.25*1 = 0.25 (_22 = 1). */
    st.stage[0].ttff = TG_TTFF_COUNT2;
    for (int p = 0; p <= 1; p++) {
        st.count1 = (tg_count1_policy)p;
        check_case("count2 ignores count1", &st, &v, (double[4]){2, 0.25, 0, 0}, 4, 1e-12);
    }
}

/* ---------------------------------------------------------------------------------------------
 * blend_normal
 */
static void test_blend_normal_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.vertex_blend = TG_VBLEND_1WEIGHTS;
    /* world[0] = diag(2,1,1) (non-uniform), world[1] = identity, view = identity.
     * w0 = 0.25, implicit w1 = 0.75. n = (1, 1, 0).
     * INVERSE_TRANSPOSE: NM0 = diag(0.5,1,1): n*NM0 = (0.5,1,0); NM1 = I: (1,1,0).
     *   N = 0.25*(0.5,1,0) + 0.75*(1,1,0) = (0.875, 1, 0).
     * PLAIN_3X3: NM0 = diag(2,1,1): (2,1,0). N = 0.25*(2,1,0) + 0.75*(1,1,0) = (1.25, 1, 0). */
    set_diag(st.world[0], 2, 1, 1);
    vtx v = {{1, 1, 1}, {1, 1, 0}, {0.25f, 0, 0}, {0}, 0};
    st.blend_normal = TG_BLEND_NORMAL_INVERSE_TRANSPOSE;
    check_case("blend_normal INVERSE_TRANSPOSE", &st, &v, (double[4]){0.875, 1, 0, 0}, 4, 1e-12);
    st.blend_normal = TG_BLEND_NORMAL_PLAIN_3X3;
    check_case("blend_normal PLAIN_3X3", &st, &v, (double[4]){1.25, 1, 0, 0}, 4, 1e-12);

    /* The positions blend with the plain matrices either way: p = (1,1,1):
     * 0.25*(2,1,1) + 0.75*(1,1,1) = (1.25, 1, 1). */
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    check_case("blended position", &st, &v, (double[4]){1.25, 1, 1, 0}, 4, 1e-12);

    /* With NORMALIZENORMALS the blend sum is normalized afterwards:
     * (0.875,1,0)/sqrt(0.765625+1) = (0.875, 1, 0)/1.3287682 = (0.6585046, 0.7525767, 0). */
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.normalize_normals = 1;
    st.blend_normal = TG_BLEND_NORMAL_INVERSE_TRANSPOSE;
    double l = sqrt(0.875 * 0.875 + 1.0);
    check_case("blend then normalize", &st, &v, (double[4]){0.875 / l, 1 / l, 0, 0}, 4, 1e-12);
    st.normalize_normals = 0;

    /* Three weights: world[i] = diag(1,1,s_i) with s = 2, 4, 8, 0.5 (last implicit);
     * w = 0.125, 0.25, 0.5, implicit 1 - 0.125 - 0.25 - 0.5 = 0.125. n = (0,0,1).
     * INVERSE_TRANSPOSE: Nz = 0.125/2 + 0.25/4 + 0.5/8 + 0.125/0.5 = 0.0625*3 + 0.25 = 0.4375.
     * PLAIN_3X3: Nz = 0.125*2 + 0.25*4 + 0.5*8 + 0.125*0.5 = 0.25 + 1 + 4 + 0.0625 = 5.3125. */
    st.vertex_blend = TG_VBLEND_3WEIGHTS;
    set_diag(st.world[0], 1, 1, 2);
    set_diag(st.world[1], 1, 1, 4);
    set_diag(st.world[2], 1, 1, 8);
    set_diag(st.world[3], 1, 1, 0.5f);
    vtx v3 = {{0, 0, 0}, {0, 0, 1}, {0.125f, 0.25f, 0.5f}, {0}, 0};
    st.blend_normal = TG_BLEND_NORMAL_INVERSE_TRANSPOSE;
    check_case("3 weights INVERSE_TRANSPOSE", &st, &v3, (double[4]){0, 0, 0.4375, 0}, 4, 1e-12);
    st.blend_normal = TG_BLEND_NORMAL_PLAIN_3X3;
    check_case("3 weights PLAIN_3X3", &st, &v3, (double[4]){0, 0, 5.3125, 0}, 4, 1e-12);

    /* Without blending the inverse-transpose is always used: world[0] = diag(2,1,1),
     * n = (1,1,0) -> (0.5, 1, 0) under both policies. */
    st.vertex_blend = TG_VBLEND_DISABLE;
    set_diag(st.world[0], 2, 1, 1);
    for (int p = 0; p <= 1; p++) {
        st.blend_normal = (tg_blend_normal_policy)p;
        check_case("no blend ignores blend_normal", &st, &v, (double[4]){0.5, 1, 0, 0}, 4, 1e-12);
    }
}

/* ---------------------------------------------------------------------------------------------
 * singular
 */
static void test_singular_policy(void **state)
{
    (void)state;
    tg_state st;
    /* Rank-deficient 3x3, memory rows (1,2,0), (1,2,0), (0,0,1): det = 0 exactly.
     * n = (1,2,3): PLAIN_3X3: n*M = (1+2, 2+4, 3) = (3, 6, 3). IDENTITY: (1, 2, 3). */
    float sing[16];
    tu_identity(sing);
    sing[0] = 1;
    sing[1] = 2;
    sing[4] = 1;
    sing[5] = 2;
    sing[6] = 0;
    vtx v = {{0, 0, 0}, {1, 2, 3}, {0}, {0}, 0};

    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    memcpy(st.world[0], sing, sizeof sing);
    check_case("D3D default singular (PLAIN_3X3)", &st, &v, (double[4]){3, 6, 3, 0}, 4, 1e-12);
    st.singular = TG_SINGULAR_PLAIN_3X3;
    check_case("D3D singular PLAIN_3X3", &st, &v, (double[4]){3, 6, 3, 0}, 4, 1e-12);
    st.singular = TG_SINGULAR_IDENTITY;
    check_case("D3D singular IDENTITY", &st, &v, (double[4]){1, 2, 3, 0}, 4, 1e-12);

    /* Singular through the view instead: world = I, view = diag(1,0,1): PLAIN (1,0,3). */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    set_diag(st.view, 1, 0, 1);
    check_case("D3D singular view PLAIN_3X3", &st, &v, (double[4]){1, 0, 3, 0}, 4, 1e-12);
    st.singular = TG_SINGULAR_IDENTITY;
    check_case("D3D singular view IDENTITY", &st, &v, (double[4]){1, 2, 3, 0}, 4, 1e-12);

    /* det != 0 but the inverse is not finite in float: diag(1, 1e-39, 1) (a denormal scale;
     * 1/1e-39 = 1e39 > FLT_MAX). PLAIN: (1, 2*1e-39, 3) ~ (1, 2e-39, 3). IDENTITY: (1,2,3). */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    set_diag(st.world[0], 1, 1e-39f, 1);
    check_case("D3D inverse not finite, PLAIN_3X3", &st, &v,
               (double[4]){1, 2.0 * (double)1e-39f, 3, 0}, 4, 1e-12);
    st.singular = TG_SINGULAR_IDENTITY;
    check_case("D3D inverse not finite, IDENTITY", &st, &v, (double[4]){1, 2, 3, 0}, 4, 1e-12);

    /* An invertible matrix is not affected by the policy: diag(2,4,0.5):
     * n*inverse-transpose = (1/2, 2/4, 3/0.5) = (0.5, 0.5, 6). */
    set_diag(st.world[0], 2, 4, 0.5f);
    for (int p = 0; p <= 1; p++) {
        st.singular = (tg_singular_policy)p;
        check_case("D3D invertible ignores singular", &st, &v, (double[4]){0.5, 0.5, 6, 0}, 4,
                   1e-12);
    }

    /* GL, NORMAL_MAP on S, T, R: same matrix as the modelview (the same arithmetic on the same
     * memory layout). Default IDENTITY: (1,2,3); PLAIN_3X3: (3,6,3). Q = NONE: the texcoord's q,
     * padded to 1. */
    tg_state_init_gl(&st);
    memcpy(st.modelview, sing, sizeof sing);
    for (int c = 0; c < 3; c++)
        st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
    check_case("GL default singular (IDENTITY)", &st, &v, (double[4]){1, 2, 3, 1}, 4, 1e-12);
    st.singular = TG_SINGULAR_PLAIN_3X3;
    check_case("GL singular PLAIN_3X3", &st, &v, (double[4]){3, 6, 3, 1}, 4, 1e-12);
}

/* ---------------------------------------------------------------------------------------------
 * position
 */
static void test_position_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    /* world = identity with _44 = -2: P = (x, y, z, -2).
     * p = (3, 0, 4): RAW: CAMERASPACEPOSITION (3, 0, 4, 1). DIVIDE_W: (-1.5, 0, -2, 1). */
    st.world[0][15] = -2.0f;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    vtx v = {{3, 0, 4}, {0, 0, -1}, {0}, {0}, 0};
    st.position = TG_POSITION_RAW;
    check_case("position RAW", &st, &v, (double[4]){3, 0, 4, 0}, 4, 1e-12);
    st.position = TG_POSITION_DIVIDE_W;
    check_case("position DIVIDE_W", &st, &v, (double[4]){-1.5, 0, -2, 0}, 4, 1e-12);

    /* The eye vector follows: N = (0,0,-1), local viewer.
     * RAW: I = (0.6,0,0.8), N.I = -0.8, R = I - 2(N.I)N = (0.6,0,0.8) + 1.6*(0,0,-1)
     *   = (0.6, 0, -0.8).
     * DIVIDE_W: I = normalize(-1.5,0,-2) = (-0.6,0,-0.8), N.I = 0.8,
     *   R = (-0.6,0,-0.8) - 1.6*(0,0,-1) = (-0.6, 0, 0.8). */
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st.position = TG_POSITION_RAW;
    check_case("position RAW reflection", &st, &v, (double[4]){0.6, 0, -0.8, 0}, 4, 1e-12);
    st.position = TG_POSITION_DIVIDE_W;
    check_case("position DIVIDE_W reflection", &st, &v, (double[4]){-0.6, 0, 0.8, 0}, 4, 1e-12);

    /* w = 1 (affine): the policy changes nothing. p = (1,2,3) -> (1,2,3,1) both ways. */
    st.world[0][15] = 1.0f;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    vtx a = {{1, 2, 3}, {0, 0, -1}, {0}, {0}, 0};
    for (int p = 0; p <= 1; p++) {
        st.position = (tg_position_policy)p;
        check_case("position w=1", &st, &a, (double[4]){1, 2, 3, 0}, 4, 1e-12);
    }
}

/* ---------------------------------------------------------------------------------------------
 * projected
 */
static void test_projected_policy(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    vtx v = {{2, 4, 8}, {0, 0, -1}, {0}, {0}, 0};
    /* texture = identity, v = (2,4,8,1).
     * COUNT3|PROJECTED: t = (2,4,8,0) (component 3 zeroed), divisor t2 = 8, which Windows
     * also writes into w (Wine's d3d9 test_texture_transform_flags: texcoords[3] =
     * texcoords[2]).
     *   DIVIDE: (2/8, 4/8, 1, 1) = (0.25, 0.5, 1, 1). KEEP: (2, 4, 8, 8). */
    st.stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("COUNT3|PROJECTED DIVIDE", &st, &v, (double[4]){0.25, 0.5, 1, 1}, 4, 1e-12);
    st.projected = TG_PROJECTED_KEEP;
    check_case("COUNT3|PROJECTED KEEP", &st, &v, (double[4]){2, 4, 8, 8}, 4, 1e-12);
    /* COUNT2|PROJECTED: t = (2,4,0,0), divisor t1 = 4 (into w): DIVIDE (0.5, 1, 0, 1);
     * KEEP (2, 4, 0, 4). */
    st.stage[0].ttff = TG_TTFF_COUNT2 | TG_TTFF_PROJECTED;
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("COUNT2|PROJECTED DIVIDE", &st, &v, (double[4]){0.5, 1, 0, 1}, 4, 1e-12);
    st.projected = TG_PROJECTED_KEEP;
    check_case("COUNT2|PROJECTED KEEP", &st, &v, (double[4]){2, 4, 0, 4}, 4, 1e-12);
    /* COUNT4|PROJECTED with _44 = 4: t = (2,4,8,4): DIVIDE (0.5, 1, 2, 1); KEEP (2,4,8,4). */
    st.stage[0].ttff = TG_TTFF_COUNT4 | TG_TTFF_PROJECTED;
    st.stage[0].texture[15] = 4.0f;
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("COUNT4|PROJECTED DIVIDE", &st, &v, (double[4]){0.5, 1, 2, 1}, 4, 1e-12);
    st.projected = TG_PROJECTED_KEEP;
    check_case("COUNT4|PROJECTED KEEP", &st, &v, (double[4]){2, 4, 8, 4}, 4, 1e-12);
    /* Without PROJECTED the policy does nothing: COUNT4: (2,4,8,4). */
    st.stage[0].ttff = TG_TTFF_COUNT4;
    for (int p = 0; p <= 1; p++) {
        st.projected = (tg_projected_policy)p;
        check_case("COUNT4 ignores projected", &st, &v, (double[4]){2, 4, 8, 4}, 4, 1e-12);
    }
    /* The divisor is the transformed component: texture maps z to component 2 as z/2 + 1:
     * _33 = 0.5, _43 = 1: t = (2, 4, 8*0.5 + 1 = 5, 0); COUNT3|PROJECTED DIVIDE:
     * (0.4, 0.8, 1, 1). */
    tu_identity(st.stage[0].texture);
    st.stage[0].texture[10] = 0.5f;
    st.stage[0].texture[14] = 1.0f;
    st.stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("COUNT3|PROJECTED DIVIDE transformed", &st, &v, (double[4]){0.4, 0.8, 1, 1}, 4,
               1e-12);
}

/* ---------------------------------------------------------------------------------------------
 * Windows' results, the D3D default. Source of every fact: Wine's d3d9 visual tests, which
 * pass on native Windows (dlls/d3d9/tests/visual.c: test_texture_transform_flags, a table of
 * flags x texcoord sizes 1..4 read back raw with "mov oC0, t0"; the older
 * texture_transform_flags_test and projected_textures_test).
 */
static void test_windows_texture_transform(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    /* The texcoord (0.8, 0.2), a 2-component set; texture = the identity with _31 = 0.5 and
     * _32 = 0.25 (the row the padding 1 of a 2D texcoord meets). */
    vtx t2 = {{0, 0, 5}, {0, 0, -1}, {0}, {0.8f, 0.2f, 0, 0}, 2};
    tu_identity(st.stage[0].texture);
    st.stage[0].texture[8] = 0.5f;
    st.stage[0].texture[9] = 0.25f;

    /* "Construct a pseudo attribute with 1 in the first unused component, which is then
     * transformed by the texture matrix": COUNT2: (0.8 + 1*0.5, 0.2 + 1*0.25) = (1.3, 0.45);
     * the components from the count on are 0 ("memset(&texcoords, 0, ...)"). */
    st.stage[0].ttff = TG_TTFF_COUNT2;
    check_case("windows: the padding 1 is the matrix input", &st, &t2,
               (double[4]){1.3, 0.45, 0, 0}, 4, 1e-7);
    /* DISABLE: the raw texcoord, "For some reason this does *not* fill the W component with
     * 1": (0.8, 0.2, 0, 0). COUNT1 (NVIDIA, and the current test): the same. */
    st.stage[0].ttff = TG_TTFF_DISABLE;
    check_case("windows: DISABLE writes no padding", &st, &t2, (double[4]){0.8, 0.2, 0, 0}, 4,
               1e-7);
    st.stage[0].ttff = TG_TTFF_COUNT1;
    check_case("windows: COUNT1 as DISABLE (NVIDIA)", &st, &t2, (double[4]){0.8, 0.2, 0, 0}, 4,
               1e-7);
    /* COUNT1 on ATI "behaves like COUNT2 because normal textures require 2 coords"
     * (texture_transform_flags_test): the matrix applied, two components kept. */
    st.count1 = TG_COUNT1_TRANSFORM;
    check_case("windows: COUNT1 as COUNT2 (AMD policy)", &st, &t2, (double[4]){1.3, 0.45, 0, 0},
               4, 1e-7);
    st.count1 = TG_COUNT1_NO_TRANSFORM;
    /* Flags outside COUNT2..COUNT4 by their whole value (the test's
     * (flags & ~PROJECTED) >= COUNT2 && <= COUNT4): 5, 0xff and 0xffffff03 apply no matrix. */
    static const uint32_t raw[] = {5u, 0xFFu, 0xFFFFFEFFu};
    for (size_t i = 0; i < sizeof raw / sizeof raw[0]; i++) {
        st.stage[0].ttff = raw[i];
        check_case("windows: out-of-range flags apply no matrix", &st, &t2,
                   (double[4]){0.8, 0.2, 0, 0}, 4, 1e-7);
    }
    /* PROJECTED without a matrix (DISABLE|PROJECTED, COUNT1|PROJECTED, PROJECTED alone,
     * 0xffffff03, 0xffffffff): "texcoords[3] = quad[0].texcoord[attrib_count - 1]", the raw
     * texcoord with w = its last component, 0.2; sampled at (0.8/0.2, 0.2/0.2). KEEP writes
     * the first, DIVIDE (texgen's default) the second: (4, 1, 0, 1). */
    static const uint32_t proj[] = {TG_TTFF_DISABLE | TG_TTFF_PROJECTED,
                                    TG_TTFF_COUNT1 | TG_TTFF_PROJECTED, 0xFFFFFF03u, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof proj / sizeof proj[0]; i++) {
        st.stage[0].ttff = proj[i];
        st.projected = TG_PROJECTED_KEEP;
        check_case("windows: PROJECTED without a matrix, KEEP", &st, &t2,
                   (double[4]){0.8, 0.2, 0, 0.2}, 4, 1e-7);
        st.projected = TG_PROJECTED_DIVIDE;
        check_case("windows: PROJECTED without a matrix, DIVIDE", &st, &t2,
                   (double[4]){4, 1, 0, 1}, 4, 1e-6);
    }
    /* A 3-component set under DISABLE|PROJECTED divides by its third: (0.8, 0.2, 0.4) ->
     * KEEP (0.8, 0.2, 0.4, 0.4), DIVIDE (2, 0.5, 1, 1). */
    vtx t3 = {{0, 0, 5}, {0, 0, -1}, {0}, {0.8f, 0.2f, 0.4f, 0}, 3};
    st.stage[0].ttff = TG_TTFF_PROJECTED;
    st.projected = TG_PROJECTED_KEEP;
    check_case("windows: PROJECTED alone, 3 components, KEEP", &st, &t3,
               (double[4]){0.8, 0.2, 0.4, 0.4}, 4, 1e-7);
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("windows: PROJECTED alone, 3 components, DIVIDE", &st, &t3,
               (double[4]){2, 0.5, 1, 1}, 4, 1e-6);
    /* COUNT2|PROJECTED "texcoords[3] = texcoords[1]", COUNT3|PROJECTED "texcoords[3] =
     * texcoords[2]": the divisor copied into w. COUNT3 of (0.8, 0.2) padded (0.8, 0.2, 1, 0):
     * identity except _31/_32: (1.3, 0.45, 1), w = 1. */
    st.stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    st.projected = TG_PROJECTED_KEEP;
    check_case("windows: COUNT3|PROJECTED writes the divisor into w", &st, &t2,
               (double[4]){1.3, 0.45, 1, 1}, 4, 1e-7);
    st.stage[0].ttff = TG_TTFF_COUNT2 | TG_TTFF_PROJECTED;
    check_case("windows: COUNT2|PROJECTED writes the divisor into w", &st, &t2,
               (double[4]){1.3, 0.45, 0, 0.45}, 4, 1e-7);
    /* A zero divisor: "if (texcoords[3]) ... else expect = (0, 0)", Windows samples (0, 0).
     * A 1-component set (0.8), padded (0.8, 1, 0, 0), with COUNT2|PROJECTED and the identity
     * but _22 = 0: t = (0.8, 0), divisor 0 -> KEEP (0.8, 0, 0, 0), DIVIDE (0, 1, 0, 1): the
     * lookup (0, 0), not 0.8/0 = inf. */
    vtx t1 = {{0, 0, 5}, {0, 0, -1}, {0}, {0.8f, 0, 0, 0}, 1};
    tu_identity(st.stage[0].texture);
    st.stage[0].texture[5] = 0.0f;
    st.projected = TG_PROJECTED_KEEP;
    check_case("windows: zero divisor, KEEP", &st, &t1, (double[4]){0.8, 0, 0, 0}, 4, 1e-7);
    st.projected = TG_PROJECTED_DIVIDE;
    check_case("windows: zero divisor samples (0, 0)", &st, &t1, (double[4]){0, 1, 0, 1}, 4,
               0.0);
    /* A stage whose texcoord set the vertex does not have: "None passed", FVF XYZ, identity
     * COUNT3: black, (0, 0, 0) (texture_transform_flags_test); not (0, 0, 1). */
    vtx none = {{0, 0, 5}, {0, 0, -1}, {0}, {0.8f, 0.2f, 0, 0}, 0};
    tu_identity(st.stage[0].texture);
    st.stage[0].ttff = TG_TTFF_COUNT3;
    check_case("windows: a missing set reads zeros", &st, &none, (double[4]){0, 0, 0, 0}, 4,
               0.0);
    /* The camera-space vectors: VS_MODE_FFP_NORMAL feeds (nx, ny, nz, 1) to the matrix, and
     * without one writes w = 0 (the same "does not fill W" branch). View = identity, normal
     * (0, 0.6, -0.8). */
    vtx nv = {{0, 0, 5}, {0, 0.6f, -0.8f}, {0}, {0}, 0};
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.stage[0].ttff = TG_TTFF_DISABLE;
    check_case("windows: camera-space normal w = 0", &st, &nv, (double[4]){0, 0.6, -0.8, 0}, 4,
               1e-7);
    /* ... and into a matrix the 1 is there: COUNT4 with _44 = 2: w = 1*2 = 2. */
    st.stage[0].ttff = TG_TTFF_COUNT4;
    st.stage[0].texture[15] = 2.0f;
    check_case("windows: camera-space normal into a matrix has w = 1", &st, &nv,
               (double[4]){0, 0.6, -0.8, 2}, 4, 1e-7);
    /* The sphere map's third component (and fourth) are 0 without a matrix (both
     * policies): on the view axis, N = (0, 0.6, -0.8) -> LH (0.5, 0.8), GL (0.5, 0.9)
     * (test_spheremap_policy). */
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st.stage[0].ttff = TG_TTFF_DISABLE;
    st.normalize_normals = 1;
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    check_case("windows: sphere map components 2, 3 are 0 (LH)", &st, &nv,
               (double[4]){0.5, 0.8, 0, 0}, 4, 1e-7);
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    check_case("windows: sphere map components 2, 3 are 0 (GL verbatim)", &st, &nv,
               (double[4]){0.5, 0.9, 0, 0}, 4, 1e-7);
}

/* ---------------------------------------------------------------------------------------------
 * other documented behaviour the policies interact with: padding, normalization, GL formulas,
 * zero-vector rules
 */
static void test_documented_formulas(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    /* D3D PASSTHRU without a texture matrix: the k components given, zeros after (Windows
     * writes no 1: Wine's d3d9 test_texture_transform_flags, "does *not* fill the W
     * component with 1"); a set the vertex does not have reads as zeros. */
    vtx v = {{0, 0, 0}, {0, 0, 1}, {0}, {0.25f, 0.75f, 0.5f, 2}, 0};
    v.tex_count = 0;
    check_case("D3D raw 0 -> (0,0,0,0)", &st, &v, (double[4]){0, 0, 0, 0}, 4, 1e-12);
    v.tex_count = 1;
    check_case("D3D raw 1 -> (s,0,0,0)", &st, &v, (double[4]){0.25, 0, 0, 0}, 4, 1e-12);
    v.tex_count = 2;
    check_case("D3D raw 2 -> (s,t,0,0)", &st, &v, (double[4]){0.25, 0.75, 0, 0}, 4, 1e-12);
    v.tex_count = 3;
    check_case("D3D raw 3 -> (s,t,r,0)", &st, &v, (double[4]){0.25, 0.75, 0.5, 0}, 4, 1e-12);
    v.tex_count = 4;
    check_case("D3D raw 4", &st, &v, (double[4]){0.25, 0.75, 0.5, 2}, 4, 1e-12);
    /* Into a texture matrix the input is padded: k components, a 1 in slot k, zeros after
     * (the same test's "pseudo attribute with 1 in the first unused component"); through the
     * COUNT4 identity that vector is the output. A missing set stays zeros. */
    st.stage[0].ttff = TG_TTFF_COUNT4;
    v.tex_count = 0;
    check_case("D3D pad 0 -> (0,0,0,0)", &st, &v, (double[4]){0, 0, 0, 0}, 4, 1e-12);
    v.tex_count = 1;
    check_case("D3D pad 1 -> (s,1,0,0)", &st, &v, (double[4]){0.25, 1, 0, 0}, 4, 1e-12);
    v.tex_count = 2;
    check_case("D3D pad 2 -> (s,t,1,0)", &st, &v, (double[4]){0.25, 0.75, 1, 0}, 4, 1e-12);
    v.tex_count = 3;
    check_case("D3D pad 3 -> (s,t,r,1)", &st, &v, (double[4]){0.25, 0.75, 0.5, 1}, 4, 1e-12);
    v.tex_count = 4;
    check_case("D3D pad 4", &st, &v, (double[4]){0.25, 0.75, 0.5, 2}, 4, 1e-12);
    /* ... so a 2D texcoord takes its COUNT2 translation from _31/_32: _31 = 0.5, _41 = 8:
     * u = 0.25 + 1*0.5 = 0.75 (the _41 row is multiplied by the padded 0). */
    st.stage[0].ttff = TG_TTFF_COUNT2;
    st.stage[0].texture[8] = 0.5f;
    st.stage[0].texture[12] = 8.0f;
    v.tex_count = 2;
    check_case("D3D 2D translation row", &st, &v, (double[4]){0.75, 0.75, 0, 0}, 4, 1e-12);

    /* GL padding (0,0,0,1). */
    tg_state_init_gl(&st);
    v.tex_count = 0;
    check_case("GL pad 0", &st, &v, (double[4]){0, 0, 0, 1}, 4, 1e-12);
    v.tex_count = 2;
    check_case("GL pad 2", &st, &v, (double[4]){0.25, 0.75, 0, 1}, 4, 1e-12);
    v.tex_count = 3;
    check_case("GL pad 3", &st, &v, (double[4]){0.25, 0.75, 0.5, 1}, 4, 1e-12);

    /* NORMALIZENORMALS: world = 2*I, n = (0,3,4): N = n*(I/2) = (0, 1.5, 2);
     * normalized (0, 0.6, 0.8). A zero normal stays zero. */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    set_diag(st.world[0], 2, 2, 2);
    vtx n = {{0, 0, 0}, {0, 3, 4}, {0}, {0}, 0};
    check_case("no NORMALIZENORMALS", &st, &n, (double[4]){0, 1.5, 2, 0}, 4, 1e-12);
    st.normalize_normals = 1;
    check_case("NORMALIZENORMALS", &st, &n, (double[4]){0, 0.6, 0.8, 0}, 4, 1e-7);
    vtx z = {{0, 0, 0}, {0, 0, 0}, {0}, {0}, 0};
    check_case("NORMALIZENORMALS zero", &st, &z, (double[4]){0, 0, 0, 0}, 4, 0.0);

    /* GL_NORMALIZE and GL_RESCALE_NORMAL, NORMAL_MAP. Modelview = uniform scale 2 (memory
     * diag(2,2,2,1)), n = (0,3,4): N = (MV^-1)^T n = (0, 1.5, 2).
     * GL_NORMALIZE: (0, 0.6, 0.8). RESCALE: f = 1/|third row of MV^-1| = 1/0.5 = 2:
     * (0, 3, 4). */
    tg_state_init_gl(&st);
    set_diag(st.modelview, 2, 2, 2);
    for (int c = 0; c < 3; c++)
        st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
    check_case("GL no normalize", &st, &n, (double[4]){0, 1.5, 2, 1}, 4, 1e-12);
    st.gl_rescale_normal = 1;
    check_case("GL_RESCALE_NORMAL uniform", &st, &n, (double[4]){0, 3, 4, 1}, 4, 1e-12);
    st.gl_normalize = 1;
    check_case("GL_NORMALIZE wins over RESCALE", &st, &n, (double[4]){0, 0.6, 0.8, 1}, 4, 1e-7);

    /* RESCALE under a non-uniform, non-symmetric modelview picks the spec's row. In GL terms
     * M = [[1,0,0],[0,1,0],[0,3,4]]-like: memory (glLoadMatrixf order, column-major)
     * m[0]=1, m[5]=1, m[6]=3 (column 1, row 2), m[10]=4. GL math: M = |1 0 0|
     *                                                                |0 1 0|
     *                                                                |0 3 4|.
     * M^-1 = |1  0     0  |   third row (0, -0.75, 0.25), length sqrt(0.5625+0.0625)
     *        |0  1     0  |   = sqrt(0.625) = 0.790569; f = 1.264911.
     *        |0 -0.75 0.25|
     * N = (M^-1)^T n for n = (0,0,1): (M^-1)^T = |1 0  0   |, N = (0, -0.75, 0.25);
     *                                          |0 1 -0.75|
     *                                          |0 0  0.25|
     * rescaled: f*N = (0, -0.9486833, 0.3162278), unit length here since n = (0,0,1) picks
     * exactly the row that f normalizes. (Using the third column instead, (0,0,0.25), would
     * give f = 4 and (0, -3, 1).) */
    tg_state_init_gl(&st);
    st.modelview[6] = 3.0f;
    st.modelview[10] = 4.0f;
    for (int c = 0; c < 3; c++)
        st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
    st.gl_rescale_normal = 1;
    vtx nz = {{0, 0, 0}, {0, 0, 1}, {0}, {0}, 0};
    double f = 1.0 / sqrt(0.625);
    check_case("GL_RESCALE_NORMAL non-uniform", &st, &nz, (double[4]){0, -0.75 * f, 0.25 * f, 1}, 4,
               1e-12);

    /* GL_SPHERE_MAP on S and T, vertex in front of the GL camera at (0,0,-5): u = (0,0,-1).
     * N = (0,0,1) (facing the viewer): N.u = -1, r = u + 2N = (0,0,1), m = 2|(0,0,2)| = 4:
     *   (0.5, 0.5), the centre. R, Q = NONE: (0, 1) from the GL padding.
     * N = (0,0.6,0.8): N.u = -0.8, r = (0,0,-1) + 1.6*(0,0.6,0.8) = (0, 0.96, 0.28),
     *   m = 2*sqrt(0.9216 + 1.6384) = 3.2, t = 0.96/3.2 + 0.5 = 0.8: (0.5, 0.8).
     * N = (1,0,0) (grazing): r = u = (0,0,-1), m = 0: the singular point, (0.5, 0.5). */
    tg_state_init_gl(&st);
    st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    vtx s1 = {{0, 0, -5}, {0, 0, 1}, {0}, {0}, 0};
    check_case("GL sphere map centre", &st, &s1, (double[4]){0.5, 0.5, 0, 1}, 4, 1e-12);
    vtx s2 = {{0, 0, -5}, {0, 0.6f, 0.8f}, {0}, {0}, 0};
    check_case("GL sphere map t", &st, &s2, (double[4]){0.5, 0.8, 0, 1}, 4, 1e-7);
    vtx s3 = {{0, 0, -5}, {1, 0, 0}, {0}, {0}, 0};
    check_case("GL sphere map singular", &st, &s3, (double[4]){0.5, 0.5, 0, 1}, 4, 1e-12);
    /* REFLECTION_MAP on S, T, R for the second vertex: (0, 0.96, 0.28), Q = 1. */
    st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = st.stage[0].gl_texgen[2] =
        TG_GL_REFLECTION_MAP;
    check_case("GL reflection map", &st, &s2, (double[4]){0, 0.96, 0.28, 1}, 4, 1e-7);

    /* A vertex at the eye: I = normalize(0) = 0 (zero vectors normalize to zero), so the local
     * reflection R = I - 2(N.I)N = 0: (0, 0, 0, 1). Its LH sphere map: R' = normalize(0,0,-1),
     * (0.5, 0.5, 1, 0). */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    vtx e = {{0, 0, 0}, {0, 0.6f, -0.8f}, {0}, {0}, 0};
    check_case("D3D reflection at the eye", &st, &e, (double[4]){0, 0, 0, 0}, 4, 0.0);
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    check_case("D3D LH sphere map at the eye", &st, &e, (double[4]){0.5, 0.5, 0, 0}, 4, 0.0);
}

/* ---------------------------------------------------------------------------------------------
 * "A non-finite input (NaN, +-Inf) makes every sphere-map output of that vertex NaN ... Other
 * vertices are never affected." 19 copies of the spheremap vertex of test_spheremap_policy
 * (P = (0,0,5), N = (0,0.6,-0.8): LH (0.5, 0.8), GL verbatim (0.5, 0.9), normalized), with a
 * NaN normal x at vertex 3, an infinite position at vertex 8, a NaN normal y at vertex 12 and
 * an infinite normal y at vertex 16.
 * Under a non-local viewer the position is not an input (it is not read), so vertex 8 stays
 * finite there.
 * GL SPHERE_MAP: the same vertex mirrored to z = -5 with N = (0,0.6,0.8): (0.5, 0.8).
 */
static void run_nonfinite(const char *what, const tg_state *st, float pz, float nz,
                          const double good[2])
{
    const int reads_position =
        st->api == TG_API_GL || st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
    float a[8][NREP];
    for (int i = 0; i < NREP; i++) {
        a[0][i] = 0.0f, a[1][i] = 0.0f, a[2][i] = pz;
        a[3][i] = 0.0f, a[4][i] = 0.6f, a[5][i] = nz;
        a[6][i] = a[7][i] = -1.0f;
    }
    a[3][3] = NAN;
    a[2][8] = INFINITY;
    a[4][16] = -INFINITY;
    a[4][12] = NAN;
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = a[0], in.y = a[1], in.z = a[2];
    in.nx = a[3], in.ny = a[4], in.nz = a[5];
    for (int isa = -1; isa < 4; isa++) {
        if (isa >= 0 && !tg_isa_supported((tg_isa)isa))
            continue;
        tg_soa_out out;
        memset(&out, 0, sizeof out);
        out.c[0] = a[6];
        out.c[1] = a[7];
        out.count = 2;
        tg_plan *plan = NULL;
        assert_int_equal(tg_plan_create(st, &plan), TG_OK);
        if (isa >= 0)
            assert_int_equal(tg_plan_set_isa(plan, (tg_isa)isa), TG_OK);
        assert_int_equal(tg_run_soa(plan, &in, &out, NREP), TG_OK);
        tg_plan_destroy(plan);
        for (int i = 0; i < NREP; i++) {
            const int bad = i == 3 || (i == 8 && reads_position) || i == 12 || i == 16;
            oracle_vertex ov;
            memset(&ov, 0, sizeof ov);
            ov.x = (double)a[0][i], ov.y = (double)a[1][i], ov.z = (double)a[2][i];
            ov.nx = (double)a[3][i], ov.ny = (double)a[4][i], ov.nz = (double)a[5][i];
            double o[4];
            assert_int_equal(oracle_eval(st, &ov, o), 0);
            for (int c = 0; c < 2; c++) {
                const float got = a[6 + c][i];
                if (bad ? !(isnan(got) && isnan(o[c]))
                        : !(fabs((double)got - good[c]) <= LIB_TOL && fabs(o[c] - good[c]) <= 1e-7))
                    fail_msg("%s (isa %d): vertex %d component %d = %.9g (oracle %.9g), want %s",
                             what, isa, i, c, (double)got, o[c], bad ? "NaN" : "finite");
            }
        }
    }
}

static void test_nonfinite_spheremap(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st.normalize_normals = 1;
    run_nonfinite("D3D LH_MIRROR", &st, 5.0f, -0.8f, (double[2]){0.5, 0.8});
    st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    run_nonfinite("D3D GL_VERBATIM", &st, 5.0f, -0.8f, (double[2]){0.5, 0.9});
    /* non-local and unnormalized: a NaN in Nx reaches only Rx = -2NzNx, yet u and v are NaN */
    st.local_viewer = 0;
    st.normalize_normals = 0;
    run_nonfinite("D3D GL_VERBATIM non-local", &st, 5.0f, -0.8f, (double[2]){0.5, 0.9});
    st.spheremap = TG_SPHEREMAP_LH_MIRROR;
    run_nonfinite("D3D LH_MIRROR non-local", &st, 5.0f, -0.8f, (double[2]){0.5, 0.8});
    tg_state_init_gl(&st);
    st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st.gl_normalize = 1;
    run_nonfinite("GL SPHERE_MAP", &st, -5.0f, 0.8f, (double[2]){0.5, 0.8});
}

/* ---------------------------------------------------------------------------------------------
 * defaults
 */
static int is_identity(const float m[16])
{
    for (int i = 0; i < 16; i++)
        if (m[i] != ((i % 5 == 0) ? 1.0f : 0.0f))
            return 0;
    return 1;
}

static void test_defaults_d3d(void **state)
{
    (void)state;
    tg_state st;
    memset(&st, 0xA5, sizeof st); /* init must set every documented field */
    tg_state_init_d3d(&st);
    assert_int_equal(st.api, TG_API_D3D);
    for (int i = 0; i < 4; i++)
        assert_true(is_identity(st.world[i]));
    assert_true(is_identity(st.view));
    assert_true(is_identity(st.stage[0].texture));
    assert_int_equal(st.vertex_blend, TG_VBLEND_DISABLE);
    assert_int_equal(st.stage[0].texcoord_index, TG_TCI_PASSTHRU);
    assert_int_equal(st.stage[0].ttff, TG_TTFF_DISABLE);
    assert_int_equal(st.normalize_normals, 0);
    assert_int_equal(st.local_viewer, 1);
    assert_int_equal(st.tier, TG_TIER_EXACT);
    assert_int_equal(st.spheremap, TG_SPHEREMAP_LH_MIRROR);
    assert_int_equal(st.nonlocal, TG_NONLOCAL_VIEWER_MINUS_Z);
    assert_int_equal(st.count1, TG_COUNT1_NO_TRANSFORM);
    assert_int_equal(st.blend_normal, TG_BLEND_NORMAL_INVERSE_TRANSPOSE);
    assert_int_equal(st.singular, TG_SINGULAR_PLAIN_3X3);
    assert_int_equal(st.position, TG_POSITION_RAW);
    assert_int_equal(st.projected, TG_PROJECTED_DIVIDE);

    /* and it runs: PASSTHRU of (0.25, 0.75) -> (0.25, 0.75, 0, 0) */
    vtx v = {{0, 0, 0}, {0, 0, 1}, {0}, {0.25f, 0.75f, 0, 0}, 2};
    check_case("D3D defaults", &st, &v, (double[4]){0.25, 0.75, 0, 0}, 4, 1e-12);
}

static void test_defaults_gl(void **state)
{
    (void)state;
    tg_state st;
    memset(&st, 0xA5, sizeof st);
    tg_state_init_gl(&st);
    assert_int_equal(st.api, TG_API_GL);
    assert_true(is_identity(st.modelview));
    assert_true(is_identity(st.stage[0].texture));
    for (int c = 0; c < 4; c++) {
        assert_int_equal(st.stage[0].gl_texgen[c], TG_GL_NONE);
        for (int j = 0; j < 4; j++) {
            float want = (c < 2 && j == c) ? 1.0f : 0.0f; /* S=(1,0,0,0), T=(0,1,0,0), R=Q=0 */
            assert_true(st.stage[0].eye_plane[c][j] == want);
            assert_true(st.stage[0].object_plane[c][j] == want);
        }
    }
    assert_int_equal(st.gl_normalize, 0);
    assert_int_equal(st.gl_rescale_normal, 0);
    assert_int_equal(st.tier, TG_TIER_EXACT);
    assert_int_equal(st.singular, TG_SINGULAR_IDENTITY);

    /* and it runs: no texgen, (0.25, 0.75) -> (0.25, 0.75, 0, 1) */
    vtx v = {{0, 0, 0}, {0, 0, 1}, {0}, {0.25f, 0.75f, 0, 0}, 2};
    check_case("GL defaults", &st, &v, (double[4]){0.25, 0.75, 0, 1}, 4, 1e-12);
    /* the default planes with OBJECT_LINEAR give s = x, t = y; EYE_LINEAR with an identity
     * modelview the same: p = (3, 5, 7) -> (3, 5, 0, 0) with R, Q planes = 0. */
    vtx p = {{3, 5, 7}, {0, 0, 1}, {0}, {0}, 0};
    for (int c = 0; c < 4; c++)
        st.stage[0].gl_texgen[c] = TG_GL_OBJECT_LINEAR;
    check_case("GL default object planes", &st, &p, (double[4]){3, 5, 0, 0}, 4, 1e-12);
    for (int c = 0; c < 4; c++)
        st.stage[0].gl_texgen[c] = TG_GL_EYE_LINEAR;
    check_case("GL default eye planes", &st, &p, (double[4]){3, 5, 0, 0}, 4, 1e-12);
}

/* ---------------------------------------------------------------------------------------------
 * states that must be rejected: the oracle says -1 and tg_plan_create the documented status
 */
static void expect_reject(const char *what, const tg_state *st, tg_status want)
{
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    double o[4];
    if (oracle_eval(st, &v, o) != -1)
        fail_msg("%s: the oracle accepts the state", what);
    tg_plan *plan = (tg_plan *)(uintptr_t)1;
    tg_status s = tg_plan_create(st, &plan);
    if (s != want)
        fail_msg("%s: tg_plan_create returned %s (%d), want %s (%d)", what, tg_status_str(s),
                 (int)s, tg_status_str(want), (int)want);
    if (plan != NULL)
        fail_msg("%s: *plan not set to NULL on error", what);
}

static void expect_accept(const char *what, const tg_state *st)
{
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.z = 5;
    v.nz = -1;
    double o[4];
    if (oracle_eval(st, &v, o) != 0)
        fail_msg("%s: the oracle rejects the state", what);
    tg_plan *plan = NULL;
    tg_status s = tg_plan_create(st, &plan);
    if (s != TG_OK)
        fail_msg("%s: tg_plan_create returned %s", what, tg_status_str(s));
    tg_plan_destroy(plan);
}

/* GL_TEXTURE_GEN_x enables (gl_texgen_enable, bits S..Q): GL's own defaults passed through
 * (EYE_LINEAR everywhere, nothing enabled) generate nothing: the texcoord (0.25, 0.75, 0, 1)
 * padded comes out. Enabling S alone with EYE_LINEAR and GL's default S plane (1,0,0,0) makes
 * s the eye-space x: vertex (3, 2, 1) through an identity modelview -> s = 3, t r q from the
 * texcoord. A mode on a disabled coordinate is still checked (glTexGen refuses SPHERE_MAP for
 * R at the call). */
static void test_gl_texgen_enable(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_gl(&st);
    assert_int_equal(st.stage[0].gl_texgen_enable, 0xF);
    for (int c = 0; c < 4; c++)
        st.stage[0].gl_texgen[c] = TG_GL_EYE_LINEAR;
    st.stage[0].gl_texgen_enable = 0;
    vtx v = {{3, 2, 1}, {0, 0, 1}, {0}, {0.25f, 0.75f, 0, 0}, 2};
    check_case("GL defaults passed through: no coordinate enabled", &st, &v,
               (double[4]){0.25, 0.75, 0, 1}, 4, 1e-12);
    st.stage[0].gl_texgen_enable = 1u; /* GL_TEXTURE_GEN_S */
    check_case("GL_TEXTURE_GEN_S alone", &st, &v, (double[4]){3, 0.75, 0, 1}, 4, 1e-12);
    st.stage[0].gl_texgen_enable = 0xFu; /* S, T: x, y; R, Q: GL's default planes are 0 */
    check_case("every coordinate enabled", &st, &v, (double[4]){3, 2, 0, 0}, 4, 1e-12);
    st.stage[0].gl_texgen_enable = 0;
    st.stage[0].gl_texgen[2] = TG_GL_SPHERE_MAP;
    expect_reject("SPHERE_MAP on a disabled R", &st, TG_ERR_STATE);
}

static void test_rejected_states(void **state)
{
    (void)state;
    tg_state d, st;
    tg_state_init_d3d(&d);

    /* every TEXTURETRANSFORMFLAGS value is accepted, as the Direct3D runtime accepts them
     * (what each gives: test_windows_texture_transform) */
    static const uint32_t any_ttff[] = {TG_TTFF_COUNT1 | TG_TTFF_PROJECTED, TG_TTFF_PROJECTED,
                                     5u, 0xFFu, TG_TTFF_COUNT2 | 0x200u, 0xFFFFFF03u,
                                     0xFFFFFFFFu};
    for (int k = 0; k < 2; k++)
        for (size_t i = 0; i < sizeof any_ttff / sizeof any_ttff[0]; i++) {
            st = d;
            st.count1 = k ? TG_COUNT1_TRANSFORM : TG_COUNT1_NO_TRANSFORM;
            st.stage[0].ttff = any_ttff[i];
            expect_accept("any TTFF value", &st);
        }
    st = d;
    st.stage[0].texcoord_index = 0x50000u;
    expect_reject("tci 0x50000", &st, TG_ERR_ENUM);
    st.stage[0].texcoord_index = 0x7F030000u;
    expect_reject("tci 0x7F030000", &st, TG_ERR_ENUM);
    st = d;
    st.vertex_blend = 4;
    expect_reject("vertex_blend 4", &st, TG_ERR_ENUM);

    static const uint32_t sdk[] = {TG_TCI_SDK_SPHEREMAP, TG_TCI_LEGACY_SDK_SPHEREMAP};
    for (int i = 0; i < 2; i++) {
        st = d;
        st.stage[0].texcoord_index = sdk[i];
        expect_accept("SDK mapping, plain state", &st);
        st.vertex_blend = TG_VBLEND_1WEIGHTS;
        expect_reject("SDK mapping with blending", &st, TG_ERR_STATE);
        st.vertex_blend = 0;
        st.stage[0].ttff = TG_TTFF_COUNT2;
        expect_reject("SDK mapping with COUNT2", &st, TG_ERR_STATE);
        st.stage[0].ttff = TG_TTFF_COUNT1;
        expect_reject("SDK mapping with COUNT1", &st, TG_ERR_STATE);
        st.stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
        expect_reject("SDK mapping with COUNT3|PROJECTED", &st, TG_ERR_STATE);
        /* NORMALIZENORMALS is ignored, not rejected */
        st.stage[0].ttff = 0;
        st.normalize_normals = 1;
        expect_accept("SDK mapping with NORMALIZENORMALS", &st);
    }

    /* out-of-range policies and tier */
    st = d;
    st.spheremap = (tg_spheremap_policy)2;
    expect_reject("spheremap 2", &st, TG_ERR_ENUM);
    st = d;
    st.nonlocal = (tg_nonlocal_policy)3;
    expect_reject("nonlocal 3", &st, TG_ERR_ENUM);
    st = d;
    st.count1 = (tg_count1_policy)2;
    expect_reject("count1 2", &st, TG_ERR_ENUM);
    st = d;
    st.blend_normal = (tg_blend_normal_policy)2;
    expect_reject("blend_normal 2", &st, TG_ERR_ENUM);
    st = d;
    st.singular = (tg_singular_policy)2;
    expect_reject("singular 2", &st, TG_ERR_ENUM);
    st = d;
    st.position = (tg_position_policy)2;
    expect_reject("position 2", &st, TG_ERR_ENUM);
    st = d;
    st.projected = (tg_projected_policy)2;
    expect_reject("projected 2", &st, TG_ERR_ENUM);
    st = d;
    st.tier = (tg_tier)4;
    expect_reject("tier 4", &st, TG_ERR_ENUM);
    st = d;
    st.api = (tg_api)2;
    expect_reject("api 2", &st, TG_ERR_ENUM);

    /* non-finite matrices */
    st = d;
    st.world[0][5] = NAN;
    expect_reject("world NaN", &st, TG_ERR_MATRIX);
    st = d;
    st.view[12] = INFINITY;
    expect_reject("view Inf", &st, TG_ERR_MATRIX);
    st = d;
    st.stage[0].ttff = TG_TTFF_COUNT2;
    st.stage[0].texture[0] = -INFINITY;
    expect_reject("texture -Inf", &st, TG_ERR_MATRIX);
    st = d;
    st.vertex_blend = 2;
    st.world[2][0] = NAN;
    expect_reject("blend world[2] NaN", &st, TG_ERR_MATRIX);

    /* every valid combination of ttff and tci is accepted */
    static const uint32_t ttffs[] = {0, 1, 2, 3, 4, 2 | 256, 3 | 256, 4 | 256};
    static const uint32_t tcis[] = {0, 0x10000, 0x20000, 0x30000, 0x40000};
    for (size_t i = 0; i < sizeof ttffs / sizeof ttffs[0]; i++)
        for (size_t j = 0; j < sizeof tcis / sizeof tcis[0]; j++)
            for (uint32_t b = 0; b <= 3; b++) {
                st = d;
                st.stage[0].ttff = ttffs[i];
                st.stage[0].texcoord_index = tcis[j];
                st.vertex_blend = b;
                expect_accept("valid D3D combination", &st);
            }

    /* GL */
    tg_state g;
    tg_state_init_gl(&g);
    st = g;
    st.stage[0].gl_texgen[2] = TG_GL_SPHERE_MAP;
    expect_reject("GL SPHERE_MAP on R", &st, TG_ERR_STATE);
    st = g;
    st.stage[0].gl_texgen[3] = TG_GL_SPHERE_MAP;
    expect_reject("GL SPHERE_MAP on Q", &st, TG_ERR_STATE);
    st = g;
    st.stage[0].gl_texgen[3] = TG_GL_NORMAL_MAP;
    expect_reject("GL NORMAL_MAP on Q", &st, TG_ERR_STATE);
    st = g;
    st.stage[0].gl_texgen[3] = TG_GL_REFLECTION_MAP;
    expect_reject("GL REFLECTION_MAP on Q", &st, TG_ERR_STATE);
    st = g;
    st.stage[0].gl_texgen[1] = 0x2403u;
    expect_reject("GL unknown mode", &st, TG_ERR_ENUM);
    st = g;
    st.modelview[3] = NAN;
    expect_reject("GL modelview NaN", &st, TG_ERR_MATRIX);
    st = g;
    st.stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
    st.stage[0].eye_plane[0][1] = INFINITY;
    expect_reject("GL eye plane Inf", &st, TG_ERR_MATRIX);
    st = g;
    st.stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
    st.stage[0].object_plane[1][3] = NAN;
    expect_reject("GL object plane NaN", &st, TG_ERR_MATRIX);
    st = g;
    st.stage[0].texture[7] = NAN;
    expect_reject("GL texture NaN", &st, TG_ERR_MATRIX);
    st = g;
    st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st.stage[0].gl_texgen[2] = TG_GL_REFLECTION_MAP;
    st.stage[0].gl_texgen[3] = TG_GL_EYE_LINEAR;
    expect_accept("GL S,T sphere R reflection Q eye", &st);
    st.stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
    st.stage[0].gl_texgen[3] = TG_GL_OBJECT_LINEAR;
    expect_accept("GL R normal Q object", &st);
}

/* GL sphere-map s and t do not depend on the other coordinates' modes: S, T = SPHERE_MAP with
 * R = REFLECTION_MAP (R computed on its own) gives the same bits as S, T alone, on every ISA,
 * and both are within the oracle's bound. */
static void test_gl_sphere_st_independent_of_r(void **state)
{
    (void)state;
    enum { N = 97 };
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x5717u);
    float x[N], y[N], z[N], nx[N], ny[N], nz[N];
    for (int i = 0; i < N; i++) {
        double n[3];
        tu_unit_vector(&r, n);
        x[i] = (float)tu_uniform(&r, -1, 1), y[i] = (float)tu_uniform(&r, -1, 1);
        z[i] = (float)tu_uniform(&r, -1, 1);
        nx[i] = (float)n[0], ny[i] = (float)n[1], nz[i] = (float)n[2];
    }
    tg_state a, b;
    tg_state_init_gl(&a);
    tu_random_affine(&r, a.modelview, 0.5, 2.0, 1.0, 0);
    a.modelview[14] -= 6.0f; /* the object in front of the eye */
    a.stage[0].gl_texgen[0] = a.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    b = a;
    b.stage[0].gl_texgen[2] = TG_GL_REFLECTION_MAP;
    for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
        if (!tg_isa_supported((tg_isa)isa))
            continue;
        float oa[4][N], ob[4][N];
        tg_soa_in in = {.x = x, .y = y, .z = z, .nx = nx, .ny = ny, .nz = nz};
        tg_plan *pa, *pb;
        assert_int_equal(tg_plan_create(&a, &pa), TG_OK);
        assert_int_equal(tg_plan_create(&b, &pb), TG_OK);
        assert_int_equal(tg_plan_set_isa(pa, (tg_isa)isa), TG_OK);
        assert_int_equal(tg_plan_set_isa(pb, (tg_isa)isa), TG_OK);
        tg_soa_out outa = {.c = {oa[0], oa[1], oa[2], oa[3]}, .count = 4};
        tg_soa_out outb = {.c = {ob[0], ob[1], ob[2], ob[3]}, .count = 4};
        assert_int_equal(tg_run_soa(pa, &in, &outa, N), TG_OK);
        assert_int_equal(tg_run_soa(pb, &in, &outb, N), TG_OK);
        assert_memory_equal(oa[0], ob[0], sizeof oa[0]);
        assert_memory_equal(oa[1], ob[1], sizeof oa[1]);
        for (int i = 0; i < N; i++) {
            oracle_vertex ov;
            memset(&ov, 0, sizeof ov);
            ov.x = (double)x[i], ov.y = (double)y[i], ov.z = (double)z[i];
            ov.nx = (double)nx[i], ov.ny = (double)ny[i], ov.nz = (double)nz[i];
            double want[4];
            assert_int_equal(oracle_eval(&b, &ov, want), 0);
            for (int c = 0; c < 3; c++)
                assert_true(fabs((double)ob[c][i] - want[c]) < 1e-5);
        }
        tg_plan_destroy(pa);
        tg_plan_destroy(pb);
    }
}

int main(void)
{
    (void)tu_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gl_sphere_st_independent_of_r),
        cmocka_unit_test(test_spheremap_policy),    cmocka_unit_test(test_nonlocal_policy),
        cmocka_unit_test(test_count1_policy),       cmocka_unit_test(test_blend_normal_policy),
        cmocka_unit_test(test_singular_policy),     cmocka_unit_test(test_position_policy),
        cmocka_unit_test(test_projected_policy),    cmocka_unit_test(test_documented_formulas),
        cmocka_unit_test(test_nonfinite_spheremap), cmocka_unit_test(test_defaults_d3d),
        cmocka_unit_test(test_defaults_gl),         cmocka_unit_test(test_rejected_states),
        cmocka_unit_test(test_windows_texture_transform),
        cmocka_unit_test(test_gl_texgen_enable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
