/* test_article.c - the DirectX 7 SDK sphere-map loop (Rob Wyatt's article, Listing 1) and the
 * article's two texture-matrix facts.
 *
 *  (a) TG_TCI_LEGACY_SDK_SPHEREMAP reproduces Listing 1 bit for bit, including which vertices
 *      are skipped and that skipped vertices keep their previous tu/tv (SoA and in-place AoS).
 *  (b) TG_TCI_SDK_SPHEREMAP equals the loop on the vertices the loop writes, and writes every
 *      vertex (with the loop's formula, minus the z-check).
 *  (c) PASSTHRU of the normal copied into a 3-component texcoord, COUNT2, with
 *      tg_article_texture_matrix(L, +0.5f) reproduces the loop's (tu, tv) within 2 ulp of 1;
 *      the article's printed -0.5f gives (tu, tv - 1).
 *  (d) CAMERASPACENORMAL with the constant matrix _11 = .5, _22 = -.5, _41 = .5, _42 = .5
 *      equals (b) when World*View is orthonormal (and does not when it is anisotropic).
 *
 * The loop below is transcribed from the listing as printed, in float, with the DX7
 * D3DMath_MatrixMultiply it calls. The bitwise tests use world/view pairs whose product is exact
 * in float (view = identity, a signed axis permutation, or small dyadic entries), so they do not
 * depend on how the library rounds its own World*View product.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

/* ---------------------------------------------------------------------------------------------
 * The SDK, transcribed
 */
typedef float FLOAT;
typedef uint16_t WORD;

typedef struct D3DMATRIX {
    FLOAT _11, _12, _13, _14;
    FLOAT _21, _22, _23, _24;
    FLOAT _31, _32, _33, _34;
    FLOAT _41, _42, _43, _44;
} D3DMATRIX;

typedef struct D3DVERTEX {
    FLOAT x, y, z;
    FLOAT nx, ny, nz;
    FLOAT tu, tv;
} D3DVERTEX;

_Static_assert(sizeof(D3DMATRIX) == 64, "D3DMATRIX");
_Static_assert(sizeof(D3DVERTEX) == 32, "D3DVERTEX");

static void to_d3dmatrix(const float m[16], D3DMATRIX *d)
{
    memcpy(d, m, sizeof *d);
}

static void from_d3dmatrix(const D3DMATRIX *d, float m[16])
{
    memcpy(m, d, sizeof *d);
}

/* DX7 framework D3DMath.cpp: "Does the matrix operation: [Q] = [A] * [B]." */
static void D3DMath_MatrixMultiply(D3DMATRIX *q, const D3DMATRIX *a, const D3DMATRIX *b)
{
    FLOAT pA[16], pB[16], pM[16];
    memcpy(pA, a, sizeof pA);
    memcpy(pB, b, sizeof pB);
    memset(pM, 0, sizeof pM);
    for (WORD i = 0; i < 4; i++)
        for (WORD j = 0; j < 4; j++)
            for (WORD k = 0; k < 4; k++)
                pM[4 * i + j] += pA[4 * i + k] * pB[4 * k + j];
    memcpy(q, pM, sizeof pM);
}

/* Listing 1 (ApplySphereMapToObject), GetTransform replaced by parameters. With
 * `check` = 0 the z-check line is dropped (the article's corrected loop). */
static void listing1(const D3DMATRIX *pmatWorld, const D3DMATRIX *pmatView, D3DVERTEX *pvVertices,
                     size_t dwNumVertices, int check)
{
    // Get the current world-view matrix
    D3DMATRIX matWorld = *pmatWorld, matView = *pmatView, matWV;
    D3DMath_MatrixMultiply(&matWV, &matWorld, &matView);
    // Extract world-view matrix elements for speed
    FLOAT m11 = matWV._11, m21 = matWV._21, m31 = matWV._31;
    FLOAT m12 = matWV._12, m22 = matWV._22, m32 = matWV._32;
    FLOAT m13 = matWV._13, m23 = matWV._23, m33 = matWV._33;
    // Loop through the vertices, transforming each one and calculating
    // the correct texture coordinates.
    for (size_t i = 0; i < dwNumVertices; i++) { /* WORD in the SDK; n < 65536 here */
        FLOAT nx = pvVertices[i].nx;
        FLOAT ny = pvVertices[i].ny;
        FLOAT nz = pvVertices[i].nz;
        // Check the z-component, to skip any vertices that face backwards
        if (check && nx * m13 + ny * m23 + nz * m33 > 0.0f)
            continue;
        // Assign the spheremap's texture coordinates
        pvVertices[i].tu = 0.5f * (1.0f + (nx * m11 + ny * m21 + nz * m31));
        pvVertices[i].tv = 0.5f * (1.0f - (nx * m12 + ny * m22 + nz * m32));
    }
}

/* The article's texture-matrix code as printed (with the declared name `tex_mat`; the article's
 * first line says `tex` by mistake), _42 as a parameter. */
static void article_tex_mat(const D3DMATRIX *pLocalToEyeMat, FLOAT bias42, D3DMATRIX *out)
{
    D3DMATRIX LocalToEyeMat = *pLocalToEyeMat;
    D3DMATRIX tex_mat = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; /* IdentityMatrix */
    tex_mat._11 = 0.5f * LocalToEyeMat._11;
    tex_mat._21 = 0.5f * LocalToEyeMat._21;
    tex_mat._31 = 0.5f * LocalToEyeMat._31;
    tex_mat._41 = 0.5f;
    tex_mat._12 = -0.5f * LocalToEyeMat._12;
    tex_mat._22 = -0.5f * LocalToEyeMat._22;
    tex_mat._32 = -0.5f * LocalToEyeMat._32;
    tex_mat._42 = bias42;
    *out = tex_mat;
}

/* ---------------------------------------------------------------------------------------------
 * scenes
 */
enum { SCENE_VIEW_IDENTITY, SCENE_VIEW_PERMUTATION, SCENE_DYADIC, SCENE_COUNT };

/* World and view with an exact float product (see the header). */
static void exact_scene(tu_rng *r, int kind, float world[16], float view[16])
{
    switch (kind) {
    case SCENE_VIEW_IDENTITY:
        tu_random_affine(r, world, 0.5, 2.0, 3.0, (int)(tu_next(r) & 1u));
        tu_identity(view);
        break;
    case SCENE_VIEW_PERMUTATION: {
        tu_random_affine(r, world, 0.5, 2.0, 3.0, (int)(tu_next(r) & 1u));
        /* view: camera axes are a signed permutation of world axes, plus a translation */
        static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                        {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        const int *p = perms[tu_next(r) % 6u];
        memset(view, 0, 16 * sizeof(float));
        for (int row = 0; row < 3; row++)
            view[4 * row + p[row]] = (tu_next(r) & 1u) ? -1.0f : 1.0f;
        view[12] = (float)tu_uniform(r, -2.0, 2.0);
        view[13] = (float)tu_uniform(r, -2.0, 2.0);
        view[14] = (float)tu_uniform(r, 5.0, 10.0);
        view[15] = 1.0f;
        break;
    }
    default: /* dyadic: entries k/8, |k| <= 16, so every product and sum is exact */
        for (int i = 0; i < 16; i++) {
            world[i] = (float)((int)(tu_next(r) % 33u) - 16) / 8.0f;
            view[i] = (float)((int)(tu_next(r) % 33u) - 16) / 8.0f;
        }
        for (int i = 0; i < 3; i++)
            world[4 * i + 3] = view[4 * i + 3] = 0.0f;
        world[15] = view[15] = 1.0f;
        break;
    }
}

static void random_vertices(tu_rng *r, D3DVERTEX *v, size_t n, int dyadic)
{
    for (size_t i = 0; i < n; i++) {
        v[i].x = (float)tu_uniform(r, -2.0, 2.0);
        v[i].y = (float)tu_uniform(r, -2.0, 2.0);
        v[i].z = (float)tu_uniform(r, -2.0, 2.0);
        if (dyadic) {
            /* small dyadic normals: n.[m13 m23 m33] is exactly 0 for some of them */
            v[i].nx = (float)((int)(tu_next(r) % 5u) - 2) / 4.0f;
            v[i].ny = (float)((int)(tu_next(r) % 5u) - 2) / 4.0f;
            v[i].nz = (float)((int)(tu_next(r) % 5u) - 2) / 4.0f;
        } else {
            double u[3];
            tu_unit_vector(r, u);
            double len = (i % 3u == 0u) ? 1.0 : tu_uniform(r, 0.25, 2.0);
            v[i].nx = (float)(u[0] * len);
            v[i].ny = (float)(u[1] * len);
            v[i].nz = (float)(u[2] * len);
        }
        /* previous outputs: values the mapping cannot produce */
        v[i].tu = (float)tu_uniform(r, 100.0, 200.0);
        v[i].tv = (float)tu_uniform(r, -200.0, -100.0);
    }
    /* a few special normals: zero (0 > 0 is false: written as (0.5, 0.5)), negative zero */
    if (n > 2) {
        v[0].nx = v[0].ny = v[0].nz = 0.0f;
        v[1].nx = v[1].ny = v[1].nz = -0.0f;
    }
}

/* Runs the library over v (SoA, outputs prefilled with v's tu/tv) and returns the outputs:
 * through tg_eval_soa for isa < 0, else a plan forced onto isa. */
static void lib_sdk_soa_isa(const tg_state *st, const D3DVERTEX *v, size_t n, float *tu, float *tv,
                            int isa, uint32_t flags)
{
    float *a[6];
    for (int k = 0; k < 6; k++) {
        a[k] = malloc(n * sizeof(float));
        assert_non_null(a[k]);
    }
    for (size_t i = 0; i < n; i++) {
        a[0][i] = v[i].x;
        a[1][i] = v[i].y;
        a[2][i] = v[i].z;
        a[3][i] = v[i].nx;
        a[4][i] = v[i].ny;
        a[5][i] = v[i].nz;
        tu[i] = v[i].tu;
        tv[i] = v[i].tv;
    }
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = a[0];
    in.y = a[1];
    in.z = a[2];
    in.nx = a[3];
    in.ny = a[4];
    in.nz = a[5];
    tg_soa_out out;
    memset(&out, 0, sizeof out);
    out.c[0] = tu;
    out.c[1] = tv;
    out.count = 2;
    out.flags = flags;
    tg_status s;
    if (isa < 0) {
        s = tg_eval_soa(st, &in, &out, n);
    } else {
        tg_plan *plan = NULL;
        assert_int_equal(tg_plan_create(st, &plan), TG_OK);
        assert_int_equal(tg_plan_set_isa(plan, (tg_isa)isa), TG_OK);
        s = tg_run_soa(plan, &in, &out, n);
        tg_plan_destroy(plan);
    }
    if (s != TG_OK)
        fail_msg("tg_run_soa (isa %d): %s", isa, tg_status_str(s));
    for (int k = 0; k < 6; k++)
        free(a[k]);
}

static void lib_sdk_soa(const tg_state *st, const D3DVERTEX *v, size_t n, float *tu, float *tv)
{
    lib_sdk_soa_isa(st, v, n, tu, tv, -1, 0u);
}

/* The same, AoS, in place into the vertices' tu/tv (isa < 0: tg_eval_aos). */
static void lib_sdk_aos_in_place(const tg_state *st, D3DVERTEX *v, size_t n, int isa,
                                 uint32_t flags)
{
    tg_aos_in in;
    memset(&in, 0, sizeof in);
    in.position = (tg_aos_stream){v, offsetof(D3DVERTEX, x), sizeof(D3DVERTEX)};
    in.normal = (tg_aos_stream){v, offsetof(D3DVERTEX, nx), sizeof(D3DVERTEX)};
    tg_aos_out out;
    memset(&out, 0, sizeof out);
    out.base = v;
    out.offset = offsetof(D3DVERTEX, tu);
    out.stride = sizeof(D3DVERTEX);
    out.count = 2;
    out.flags = flags;
    tg_status s;
    if (isa < 0) {
        s = tg_eval_aos(st, &in, &out, n);
    } else {
        tg_plan *plan = NULL;
        assert_int_equal(tg_plan_create(st, &plan), TG_OK);
        assert_int_equal(tg_plan_set_isa(plan, (tg_isa)isa), TG_OK);
        s = tg_run_aos(plan, &in, &out, n);
        tg_plan_destroy(plan);
    }
    if (s != TG_OK)
        fail_msg("tg_run_aos (isa %d): %s", isa, tg_status_str(s));
}

static void sdk_state(tg_state *st, uint32_t tci, const float world[16], const float view[16])
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = tci;
    memcpy(st->world[0], world, 16 * sizeof(float));
    memcpy(st->view, view, 16 * sizeof(float));
}

#define NV 203 /* not a multiple of any SIMD width */

static void check_sdk(int legacy, int kind, int isa, const D3DVERTEX *orig, const D3DVERTEX *loop,
                      const D3DVERTEX *full, const D3DVERTEX *aos, const float *tu, const float *tv,
                      size_t *skipped_total, size_t *written_total);

/* (a) and (b) */
static void run_sdk(int legacy)
{
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ (legacy ? 0xA001u : 0xB001u));
    size_t skipped_total = 0, written_total = 0;
    for (int rep = 0; rep < 48; rep++) {
        const int kind = rep % SCENE_COUNT;
        float world[16], view[16];
        exact_scene(&r, kind, world, view);
        D3DVERTEX *orig = malloc(NV * sizeof *orig), *loop = malloc(NV * sizeof *loop),
                  *full = malloc(NV * sizeof *full), *aos = malloc(NV * sizeof *aos);
        float *tu = malloc(NV * sizeof(float)), *tv = malloc(NV * sizeof(float));
        assert_true(orig && loop && full && aos && tu && tv);
        random_vertices(&r, orig, NV, kind == SCENE_DYADIC);
        memcpy(loop, orig, NV * sizeof *orig);
        memcpy(full, orig, NV * sizeof *orig);
        memcpy(aos, orig, NV * sizeof *orig);
        D3DMATRIX W, V;
        to_d3dmatrix(world, &W);
        to_d3dmatrix(view, &V);
        listing1(&W, &V, loop, NV, 1); /* as published */
        listing1(&W, &V, full, NV, 0); /* without the z-check */

        tg_state st;
        sdk_state(&st, legacy ? TG_TCI_LEGACY_SDK_SPHEREMAP : TG_TCI_SDK_SPHEREMAP, world, view);
        /* NORMALIZENORMALS is ignored by the SDK mappings: alternate it */
        st.normalize_normals = rep & 1;
        /* isa -1: tg_eval_*; then every ISA the CPU has, with varying output flags */
        for (int isa = -1; isa < 4; isa++) {
            if (isa >= 0 && !tg_isa_supported((tg_isa)isa))
                continue;
            static const uint32_t flags[] = {0u, TG_OUT_STREAM, TG_OUT_CACHED,
                                             TG_OUT_WRITE_COMBINED};
            const uint32_t fl = isa < 0 ? 0u : flags[(size_t)(isa + rep) % 4u];
            memcpy(aos, orig, NV * sizeof *orig);
            lib_sdk_soa_isa(&st, orig, NV, tu, tv, isa, fl);
            lib_sdk_aos_in_place(&st, aos, NV, isa, fl);
            check_sdk(legacy, kind, isa, orig, loop, full, aos, tu, tv, &skipped_total,
                      &written_total);
        }
        free(orig);
        free(loop);
        free(full);
        free(aos);
        free(tu);
        free(tv);
    }
    /* the scenes must exercise both branches of the z-check */
    assert_true(skipped_total > 1000);
    assert_true(written_total > 1000);
}

static void check_sdk(int legacy, int kind, int isa, const D3DVERTEX *orig, const D3DVERTEX *loop,
                      const D3DVERTEX *full, const D3DVERTEX *aos, const float *tu, const float *tv,
                      size_t *skipped_total, size_t *written_total)
{
    {
        for (size_t i = 0; i < NV; i++) {
            const int skipped = tu_same_bits(loop[i].tu, orig[i].tu);
            *skipped_total += (size_t)skipped;
            *written_total += (size_t)!skipped;
            /* (a): the published loop, or (b): the loop on the vertices it writes and the
             * check-free loop everywhere */
            const D3DVERTEX *want = legacy ? &loop[i] : &full[i];
            if (!legacy && !skipped &&
                (!tu_same_bits(full[i].tu, loop[i].tu) || !tu_same_bits(full[i].tv, loop[i].tv)))
                fail_msg("test bug: the loop with and without the check disagree");
            if (!tu_same_bits(tu[i], want->tu) || !tu_same_bits(tv[i], want->tv))
                fail_msg("%s isa %d scene %d vertex %zu n=(%a %a %a) %s: got (%a, %a) want "
                         "(%a, %a)",
                         legacy ? "LEGACY_SDK" : "SDK", isa, kind, i, (double)orig[i].nx,
                         (double)orig[i].ny, (double)orig[i].nz,
                         skipped ? "(skipped by the loop)" : "", (double)tu[i], (double)tv[i],
                         (double)want->tu, (double)want->tv);
            if (!tu_same_bits(aos[i].tu, want->tu) || !tu_same_bits(aos[i].tv, want->tv))
                fail_msg("in-place AoS isa %d, scene %d vertex %zu: got (%a, %a) want (%a, %a)",
                         isa, kind, i, (double)aos[i].tu, (double)aos[i].tv, (double)want->tu,
                         (double)want->tv);
            if (memcmp(&aos[i], &orig[i], offsetof(D3DVERTEX, tu)) != 0)
                fail_msg("in-place AoS modified position or normal of vertex %zu", i);
            if (!legacy && skipped && (tu[i] == orig[i].tu || tv[i] == orig[i].tv))
                fail_msg("SDK did not write vertex %zu", i);
        }
    }
}

static void test_a_legacy_reproduces_listing1(void **state)
{
    (void)state;
    run_sdk(1);
}

static void test_b_sdk_writes_all(void **state)
{
    (void)state;
    run_sdk(0);
}

/* The hand-checked values of Listing 1 itself (validates the transcription):
 * WV = identity: tu = 0.5(1 + nx), tv = 0.5(1 - ny); skipped iff nz > 0.
 * n = (0.5, -0.5, -0.5): tu = 0.75, tv = 0.75. n = (0,0,1): skipped. n = (1,0,0): nz = 0, not
 * skipped: (1, 0.5). The library must agree. */
static void test_listing1_hand_values(void **state)
{
    (void)state;
    float I[16];
    tu_identity(I);
    D3DMATRIX W, V;
    to_d3dmatrix(I, &W);
    to_d3dmatrix(I, &V);
    D3DVERTEX v[3] = {
        {0, 0, 0, 0.5f, -0.5f, -0.5f, 7, 7},
        {0, 0, 0, 0, 0, 1, 7, 7},
        {0, 0, 0, 1, 0, 0, 7, 7},
    };
    D3DVERTEX l[3];
    memcpy(l, v, sizeof v);
    listing1(&W, &V, l, 3, 1);
    assert_true(l[0].tu == 0.75f && l[0].tv == 0.75f);
    assert_true(l[1].tu == 7.0f && l[1].tv == 7.0f);
    assert_true(l[2].tu == 1.0f && l[2].tv == 0.5f);
    tg_state st;
    sdk_state(&st, TG_TCI_LEGACY_SDK_SPHEREMAP, I, I);
    float tu[3], tv[3];
    lib_sdk_soa(&st, v, 3, tu, tv);
    assert_true(tu[0] == 0.75f && tv[0] == 0.75f);
    assert_true(tu[1] == 7.0f && tv[1] == 7.0f);
    assert_true(tu[2] == 1.0f && tv[2] == 0.5f);
    sdk_state(&st, TG_TCI_SDK_SPHEREMAP, I, I);
    lib_sdk_soa(&st, v, 3, tu, tv);
    /* n = (0,0,1) is written: (0.5, 0.5) */
    assert_true(tu[1] == 0.5f && tv[1] == 0.5f);
}

/* ---------------------------------------------------------------------------------------------
 * (c) the article's texture matrix
 */

/* Bound for (c). Both sides compute 0.5*(1 + p1 + p2 + p3) from the same float products p_i
 * (tg_article_texture_matrix halves the matrix entries, and halving is exact, so the texture
 * transform's products are exactly half the loop's). Only the order and scale of the three or
 * four additions may differ. With a unit normal and orthonormal L every partial sum is at most
 * 2 in magnitude (at most 1 after halving), so each addition rounds by at most 2^-24 on the
 * output scale, three of them on each side: |difference| <= 6 * 2^-24 < 2 * FLT_EPSILON
 * (FLT_EPSILON = 2^-23: 2 ulp of 1.0). A sequential dot product gives bitwise equality. */
#define C_TOL (2.0 * (double)FLT_EPSILON)

static void test_c_article_texture_matrix(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xC001u);
    for (int rep = 0; rep < 32; rep++) {
        /* unit scale local-to-eye (the article's precondition), arbitrary translation */
        float world[16], view[16];
        tu_random_affine(&r, world, 1.0, 1.0, 3.0, 0);
        tu_random_affine(&r, view, 1.0, 1.0, 3.0, 0);
        D3DMATRIX W, V, L;
        to_d3dmatrix(world, &W);
        to_d3dmatrix(view, &V);
        D3DMath_MatrixMultiply(&L, &W, &V); /* LocalToEyeMat = Local*World(*View) */
        float l16[16];
        from_d3dmatrix(&L, l16);

        for (int b = 0; b < 2; b++) {
            const float bias = b == 0 ? 0.5f : -0.5f;
            /* the library's matrix is the printed code's */
            D3DMATRIX printed;
            article_tex_mat(&L, bias, &printed);
            float lib_m[16], printed16[16];
            tg_article_texture_matrix(l16, bias, lib_m);
            from_d3dmatrix(&printed, printed16);
            for (int i = 0; i < 16; i++)
                if (!tu_same_bits(lib_m[i], printed16[i]))
                    fail_msg("tg_article_texture_matrix element %d = %a, the article's code %a", i,
                             (double)lib_m[i], (double)printed16[i]);

            /* the normal copied into a 3-component texcoord, PASSTHRU, COUNT2 */
            D3DVERTEX vtx[NV], loop[NV];
            random_vertices(&r, vtx, NV, 0);
            for (size_t i = 0; i < NV; i++) {
                double u[3];
                tu_unit_vector(&r, u);
                vtx[i].nx = (float)u[0];
                vtx[i].ny = (float)u[1];
                vtx[i].nz = (float)u[2];
            }
            memcpy(loop, vtx, sizeof vtx);
            listing1(&W, &V, loop, NV, 0); /* the loop's (tu, tv), on every vertex */

            float t0[NV], t1[NV], t2[NV], o0[NV], o1[NV];
            for (size_t i = 0; i < NV; i++) {
                t0[i] = vtx[i].nx;
                t1[i] = vtx[i].ny;
                t2[i] = vtx[i].nz;
            }
            tg_state st;
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_PASSTHRU;
            st.stage[0].ttff = TG_TTFF_COUNT2;
            memcpy(st.stage[0].texture, printed16, sizeof st.stage[0].texture);
            tg_soa_in in;
            memset(&in, 0, sizeof in);
            in.texcoord[0][0] = t0;
            in.texcoord[0][1] = t1;
            in.texcoord[0][2] = t2;
            in.texcoord_size[0] = 3; /* padded to (nx, ny, nz, 1): the translation row is _41/_42 */
            tg_soa_out out;
            memset(&out, 0, sizeof out);
            out.c[0] = o0;
            out.c[1] = o1;
            out.count = 2;
            assert_int_equal(tg_eval_soa(&st, &in, &out, NV), TG_OK);
            for (size_t i = 0; i < NV; i++) {
                const double want_u = (double)loop[i].tu;
                const double want_v = b == 0 ? (double)loop[i].tv : (double)loop[i].tv - 1.0;
                if (!(tu_abs_err((double)o0[i], want_u) <= C_TOL) ||
                    !(tu_abs_err((double)o1[i], want_v) <= C_TOL))
                    fail_msg("(c) bias %g vertex %zu: got (%.9g, %.9g), loop (%.9g, %.9g)%s",
                             (double)bias, i, (double)o0[i], (double)o1[i], (double)loop[i].tu,
                             (double)loop[i].tv, b ? " - (0, 1)" : "");
                /* the printed -0.5 is not the loop: it is off by exactly one in v */
                if (b == 1 && !(fabs((double)o1[i] - (double)loop[i].tv) > 0.99))
                    fail_msg("(c) bias -0.5 should give tv - 1");
            }
        }
    }
}

/* ---------------------------------------------------------------------------------------------
 * (d) CAMERASPACENORMAL and a constant matrix
 */

/* Bound for (d). The library computes N = n * inverse-transpose(WV) and u = 0.5 Nx + 0.5,
 * (b) computes 0.5(1 + n.[m11 m21 m31]) with the plain WV. For a float WV that is orthonormal
 * to within its rounding (|WV^T WV - I| <= ~4 * 2^-24) the inverse-transpose differs from WV by
 * about that much, its float computation adds ~10 roundings, the matrix-vector product and the
 * final scale-and-add a few more: about 20 * 2^-24 on N for a unit normal, half that on u, plus
 * the SDK side's 3 * 2^-24: < 16 * 2^-24 = 8 * FLT_EPSILON ~= 9.5e-7. */
#define D_TOL (8.0 * (double)FLT_EPSILON)

static void run_d(tu_rng *r, int aniso, double *max_diff)
{
    float world[16], view[16];
    if (aniso)
        tu_random_affine(r, world, 0.5, 2.0, 3.0, 1);
    else
        tu_random_affine(r, world, 1.0, 1.0, 3.0, 0);
    tu_random_affine(r, view, 1.0, 1.0, 3.0, 0);
    view[14] += 10.0f;
    D3DVERTEX vtx[NV];
    random_vertices(r, vtx, NV, 0);
    for (size_t i = 0; i < NV; i++) { /* unit normals: (b) does not normalize */
        double u[3];
        tu_unit_vector(r, u);
        vtx[i].nx = (float)u[0];
        vtx[i].ny = (float)u[1];
        vtx[i].nz = (float)u[2];
    }
    float sdk_u[NV], sdk_v[NV];
    tg_state st;
    sdk_state(&st, TG_TCI_SDK_SPHEREMAP, world, view);
    lib_sdk_soa(&st, vtx, NV, sdk_u, sdk_v);

    float a[6][NV], o0[NV], o1[NV];
    for (size_t i = 0; i < NV; i++) {
        a[0][i] = vtx[i].x;
        a[1][i] = vtx[i].y;
        a[2][i] = vtx[i].z;
        a[3][i] = vtx[i].nx;
        a[4][i] = vtx[i].ny;
        a[5][i] = vtx[i].nz;
    }
    sdk_state(&st, TG_TCI_CAMERASPACENORMAL, world, view);
    st.stage[0].ttff = TG_TTFF_COUNT2;
    memset(st.stage[0].texture, 0, sizeof st.stage[0].texture);
    st.stage[0].texture[0] = 0.5f;  /* _11 */
    st.stage[0].texture[5] = -0.5f; /* _22 */
    st.stage[0].texture[12] = 0.5f; /* _41 */
    st.stage[0].texture[13] = 0.5f; /* _42 */
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = a[0];
    in.y = a[1];
    in.z = a[2];
    in.nx = a[3];
    in.ny = a[4];
    in.nz = a[5];
    tg_soa_out out;
    memset(&out, 0, sizeof out);
    out.c[0] = o0;
    out.c[1] = o1;
    out.count = 2;
    assert_int_equal(tg_eval_soa(&st, &in, &out, NV), TG_OK);

    /* the SDK side against the transcribed loop (no z-check) as well */
    D3DVERTEX loop[NV];
    memcpy(loop, vtx, sizeof vtx);
    D3DMATRIX W, V;
    to_d3dmatrix(world, &W);
    to_d3dmatrix(view, &V);
    listing1(&W, &V, loop, NV, 0);
    for (size_t i = 0; i < NV; i++) {
        double du = fabs((double)o0[i] - (double)sdk_u[i]);
        double dv = fabs((double)o1[i] - (double)sdk_v[i]);
        double d = fmax(du, dv);
        if (!(d <= *max_diff))
            *max_diff = d;
        /* (b) vs the loop: WV here is not exact in float, so allow the product's rounding */
        if (!aniso && (fabs((double)sdk_u[i] - (double)loop[i].tu) > D_TOL ||
                       fabs((double)sdk_v[i] - (double)loop[i].tv) > D_TOL))
            fail_msg("(b) vs loop, vertex %zu: (%.9g %.9g) vs (%.9g %.9g)", i, (double)sdk_u[i],
                     (double)sdk_v[i], (double)loop[i].tu, (double)loop[i].tv);
        if (!aniso && !(d <= D_TOL))
            fail_msg("(d) vertex %zu n=(%.9g %.9g %.9g): CAMERASPACENORMAL (%.9g, %.9g) vs "
                     "SDK (%.9g, %.9g), diff %.3g > %.3g",
                     i, (double)vtx[i].nx, (double)vtx[i].ny, (double)vtx[i].nz, (double)o0[i],
                     (double)o1[i], (double)sdk_u[i], (double)sdk_v[i], d, D_TOL);
    }
}

static void test_d_cameraspacenormal_constant_matrix(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xD001u);
    for (int rep = 0; rep < 32; rep++) {
        double max_diff = 0.0;
        run_d(&r, 0, &max_diff);
    }
    /* The equivalence needs orthonormal WV: under anisotropic scale CAMERASPACENORMAL uses the
     * inverse-transpose and the SDK the plain matrix, and they differ visibly (P11). */
    for (int rep = 0; rep < 8; rep++) {
        double max_diff = 0.0;
        run_d(&r, 1, &max_diff);
        if (!(max_diff > 1e-2))
            fail_msg("(d) anisotropic WV: CAMERASPACENORMAL and SDK agree (max diff %.3g); "
                     "the normal is not inverse-transposed?",
                     max_diff);
    }
}

int main(void)
{
    (void)tu_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_listing1_hand_values),
        cmocka_unit_test(test_a_legacy_reproduces_listing1),
        cmocka_unit_test(test_b_sdk_writes_all),
        cmocka_unit_test(test_c_article_texture_matrix),
        cmocka_unit_test(test_d_cameraspacenormal_constant_matrix),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
