/* test_indexed.c - indexed vertex blending (D3DRS_INDEXEDVERTEXBLENDENABLE): a palette of up
 * to 256 world matrices, 0-3 weights and 4 indices per vertex in UBYTE4 or D3DCOLOR order.
 *
 * And a whole draw over FVF vertex buffers whose every stream touches a guard page.
 *
 * Oracle: tests/oracle.c (double precision, from the formulas of texgen.h: matrix i of a
 * vertex is palette[index i] * view). Tolerance: the library computes in float a blend of at
 * most four products of a few roundings each; |got - oracle| <= TOL * max(1, |components|)
 * with TOL = 1e-5 (about 80 ulp of the largest component: the sums of up to four weighted
 * rows, then normalization and a reflection), as test_modes.c bounds its float results. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "oracle.h"
#include "testutil.h"

#define TOL 1e-5
#define NV 300 /* vertices: more than two blocks of 128 */
#define PAL 256

static float g_palette[PAL][16];

/* The palette: random affine matrices (anisotropic scale in [0.5, 2], translation in
 * [-3, 3]); entry i also translates by (i / 64, 0, 0) so that every index matters. */
static void make_palette(tu_rng *r, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        tu_random_affine(r, g_palette[i], 0.5, 2.0, 3.0, 1);
        g_palette[i][12] += (float)i / 64.0f;
    }
}

typedef struct mesh {
    float x[NV], y[NV], z[NV], nx[NV], ny[NV], nz[NV], w[3][NV];
    uint8_t idx[NV][4]; /* in the buffer's byte order (UBYTE4 or D3DCOLOR) */
    unsigned logical[NV][4]; /* index k of vertex i */
} mesh;

/* Byte position of index k in each type: UBYTE4 k; D3DCOLOR (R, G, B, A) = bytes 2, 1, 0, 3. */
static int byte_of(uint32_t type, int k)
{
    static const int d3dcolor[4] = {2, 1, 0, 3};
    return type == TG_VF_INDICES_D3DCOLOR ? d3dcolor[k] : k;
}

static void make_mesh(tu_rng *r, mesh *m, uint32_t type, uint32_t palette_size)
{
    for (size_t i = 0; i < NV; i++) {
        m->x[i] = (float)tu_uniform(r, -1, 1);
        m->y[i] = (float)tu_uniform(r, -1, 1);
        m->z[i] = (float)tu_uniform(r, 4, 6); /* in front of the eye: |P| well away from 0 */
        double n[3];
        tu_unit_vector(r, n);
        m->nx[i] = (float)n[0], m->ny[i] = (float)n[1], m->nz[i] = (float)n[2];
        for (int j = 0; j < 3; j++)
            m->w[j][i] = (float)tu_uniform(r, 0.05, 0.3);
        for (int k = 0; k < 4; k++) {
            /* the extremes 0 and palette_size - 1 (255 for a full palette) on the first
             * vertices, random ones after */
            unsigned v = i < 4 ? (unsigned)((i + (size_t)k) % 2 ? palette_size - 1 : 0)
                               : (unsigned)(tu_next(r) % palette_size);
            m->logical[i][k] = v;
            m->idx[i][byte_of(type, k)] = (uint8_t)v;
        }
    }
}

static void state_for(tg_state *st, uint32_t tci, uint32_t blend, uint32_t palette_size)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = tci;
    st->vertex_blend = blend;
    st->indexed_vertex_blend = 1;
    st->palette = (const float (*)[16])g_palette;
    st->palette_size = palette_size;
    st->normalize_normals = 1;
    /* a view that keeps the mesh in front of the eye */
    tu_identity(st->view);
    st->view[14] = 4.0f;
}

static void soa_in(const mesh *m, uint32_t type, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = m->x, in->y = m->y, in->z = m->z;
    in->nx = m->nx, in->ny = m->ny, in->nz = m->nz;
    for (int j = 0; j < 3; j++)
        in->weight[j] = m->w[j];
    in->blend_indices = &m->idx[0][0];
    in->blend_indices_type = type;
}

static void oracle_of(const tg_state *st, const mesh *m, size_t i, double want[4])
{
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.x = (double)m->x[i], v.y = (double)m->y[i], v.z = (double)m->z[i];
    v.nx = (double)m->nx[i], v.ny = (double)m->ny[i], v.nz = (double)m->nz[i];
    for (int j = 0; j < 3; j++)
        v.w[j] = (double)m->w[j][i];
    for (int k = 0; k < 4; k++)
        v.idx[k] = m->logical[i][k];
    assert_int_equal(oracle_eval(st, &v, want), 0);
}

static double compare(const tg_state *st, const mesh *m, float (*out)[NV], uint32_t count,
                      const char *what)
{
    double worst = 0;
    for (size_t i = 0; i < NV; i++) {
        double want[4];
        oracle_of(st, m, i, want);
        double mag = 1.0;
        for (uint32_t c = 0; c < count; c++)
            mag = fmax(mag, fabs(want[c]));
        for (uint32_t c = 0; c < count; c++) {
            double e = tu_abs_err((double)out[c][i], want[c]) / mag;
            worst = fmax(worst, e);
            if (!(e <= TOL))
                fail_msg("%s: vertex %zu component %u: got %.9g, oracle %.9g (scaled error %.3g)",
                         what, i, (unsigned)c, (double)out[c][i], want[c], e);
        }
    }
    return worst;
}

/* Every mode that reads camera space, every VERTEXBLEND value with indices, both index
 * types, every tier and ISA (indexed plans run the scalar stages whatever the ISA: the runs
 * must agree bit for bit), SoA against the oracle. */
static void test_indexed_vs_oracle(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1D3Bu);
    make_palette(&r, PAL);
    static mesh m;
    static const uint32_t tcis[] = {TG_TCI_CAMERASPACENORMAL, TG_TCI_CAMERASPACEPOSITION,
                                    TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_TCI_SPHEREMAP};
    static const uint32_t blends[] = {TG_VBLEND_0WEIGHTS, TG_VBLEND_1WEIGHTS,
                                      TG_VBLEND_2WEIGHTS, TG_VBLEND_3WEIGHTS};
    static const uint32_t types[] = {TG_VF_INDICES_UBYTE4, TG_VF_INDICES_D3DCOLOR};
    static const uint32_t sizes[] = {PAL, 7};
    double worst = 0;
    unsigned runs = 0, skipped = 0;
    for (size_t ty = 0; ty < 2; ty++)
        for (size_t sz = 0; sz < 2; sz++) {
            make_mesh(&r, &m, types[ty], sizes[sz]);
            for (size_t t = 0; t < sizeof tcis / sizeof tcis[0]; t++)
                for (size_t b = 0; b < sizeof blends / sizeof blends[0]; b++)
                    for (int tier = 0; tier < 4; tier++) {
                        tg_state st;
                        state_for(&st, tcis[t], blends[b], sizes[sz]);
                        st.tier = (tg_tier)tier;
                        tg_soa_in in;
                        soa_in(&m, types[ty], &in);
                        static float ref[4][NV];
                        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
                            tg_plan *p = NULL;
                            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                            if (tg_plan_set_isa(p, (tg_isa)isa) != TG_OK) {
                                skipped++;
                                tg_plan_destroy(p);
                                continue;
                            }
                            static float o[4][NV];
                            tg_soa_out out = {{o[0], o[1], o[2], o[3]}, 4, 0};
                            assert_int_equal(tg_run_soa(p, &in, &out, NV), TG_OK);
                            tg_plan_destroy(p);
                            runs++;
                            char what[160];
                            snprintf(what, sizeof what,
                                     "tci 0x%x blend %u %s palette %u tier %d isa %s",
                                     (unsigned)tcis[t], (unsigned)blends[b],
                                     ty ? "D3DCOLOR" : "UBYTE4", (unsigned)sizes[sz], tier,
                                     tg_isa_name((tg_isa)isa));
                            worst = fmax(worst, compare(&st, &m, o, 4, what));
                            if (isa == TG_ISA_SCALAR)
                                memcpy(ref, o, sizeof ref);
                            else if (memcmp(ref, o, sizeof ref) != 0)
                                fail_msg("%s: not bit-identical to the scalar ISA's", what);
                        }
                    }
        }
    printf("indexed blending: %u runs against the oracle (%u ISA runs skipped: the CPU lacks "
           "them), worst scaled error %.3g (bound %.0e)\n",
           runs, skipped, worst, TOL);
}

/* "When this render state is disabled and vertex blending is enabled, it is equivalent to
 * having the matrix indices 0, 1, 2, and 3" (D3D9 documentation, Using Indexed Vertex
 * Blending): indexed blending through indices (0,1,2,3) of a palette holding world[0..3] gives
 * the non-indexed result bit for bit in the exact and precise tiers, and within the tolerance
 * in the others (whose non-indexed SIMD paths may use FMA and estimates; indexed plans run
 * the scalar stages, which compute the exact tier's values). */
static void test_indexed_equals_plain_blending(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1D3Cu);
    make_palette(&r, 4);
    static mesh m;
    make_mesh(&r, &m, TG_VF_INDICES_UBYTE4, 4);
    for (size_t i = 0; i < NV; i++)
        for (int k = 0; k < 4; k++)
            m.idx[i][k] = (uint8_t)k, m.logical[i][k] = (unsigned)k;
    static const uint32_t tcis[] = {TG_TCI_CAMERASPACENORMAL, TG_TCI_CAMERASPACEPOSITION,
                                    TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_TCI_SPHEREMAP};
    for (size_t t = 0; t < 4; t++)
        for (uint32_t b = 1; b <= 3; b++)
            for (int tier = 0; tier < 4; tier++) {
                tg_state ix, plain;
                state_for(&ix, tcis[t], b, 4);
                ix.tier = (tg_tier)tier;
                plain = ix;
                plain.indexed_vertex_blend = 0;
                for (int j = 0; j < 4; j++)
                    memcpy(plain.world[j], g_palette[j], sizeof plain.world[j]);
                tg_soa_in in;
                soa_in(&m, TG_VF_INDICES_UBYTE4, &in);
                static float a[4][NV], c[4][NV];
                tg_soa_out oa = {{a[0], a[1], a[2], a[3]}, 4, 0};
                tg_soa_out oc = {{c[0], c[1], c[2], c[3]}, 4, 0};
                assert_int_equal(tg_eval_soa(&ix, &in, &oa, NV), TG_OK);
                assert_int_equal(tg_eval_soa(&plain, &in, &oc, NV), TG_OK);
                if (tier == TG_TIER_EXACT || tier == TG_TIER_PRECISE) {
                    if (memcmp(a, c, sizeof a) != 0)
                        fail_msg("tci 0x%x blend %u tier %d: indexed (0,1,2,3) differs from "
                                 "plain blending",
                                 (unsigned)tcis[t], (unsigned)b, tier);
                } else {
                    /* (approx: raw reciprocal square-root estimates, test_isa.c's 4e-3) */
                    double tol = tier == TG_TIER_APPROX ? 4e-3 : TOL;
                    for (int k = 0; k < 4; k++)
                        for (size_t i = 0; i < NV; i++)
                            assert_true(fabs((double)a[k][i] - (double)c[k][i]) <=
                                        tol * fmax(1.0, fabs((double)c[k][i])));
                }
            }
}

/* Hand-worked: palette[i] translates by (i, 0, 0) (identity otherwise), view identity, one
 * weight w0 = 0.25, indices (5, 9): P = 0.25 (p + (5,0,0)) + 0.75 (p + (9,0,0)) = p + (8,0,0).
 * In D3DCOLOR order the same indices are bytes {x, 9, 5, x} (index 0 in byte 2, the colour's
 * R, index 1 in byte 1, G). 0WEIGHTS: one matrix, index 0 alone: p + (5, 0, 0). With
 * VERTEXBLEND DISABLE the vertex's indices are not read: the palette's matrix 0. */
static void test_indexed_hand_worked(void **state)
{
    (void)state;
    for (int i = 0; i < 16; i++) {
        tu_identity(g_palette[i]);
        g_palette[i][12] = (float)i;
    }
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.indexed_vertex_blend = 1;
    st.palette = (const float (*)[16])g_palette;
    st.palette_size = 16;
    float x = 1, y = 2, z = 3, w0 = 0.25f;
    uint8_t ub[4] = {5, 9, 0, 0}, dc[4] = {7, 9, 5, 0};
    float o[4][1];
    tg_soa_out out = {{o[0], o[1], o[2], o[3]}, 4, 0};
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = &x, in.y = &y, in.z = &z, in.weight[0] = &w0;
    const struct {
        uint32_t blend, type;
        const uint8_t *idx;
        float want_x;
        const char *what;
    } cases[] = {
        {TG_VBLEND_1WEIGHTS, TG_VF_INDICES_UBYTE4, ub, 9.0f, "1 weight, UBYTE4 (5, 9)"},
        {TG_VBLEND_1WEIGHTS, TG_VF_INDICES_D3DCOLOR, dc, 9.0f, "1 weight, D3DCOLOR (5, 9)"},
        {TG_VBLEND_0WEIGHTS, TG_VF_INDICES_UBYTE4, ub, 6.0f, "0WEIGHTS, index 5"},
        {TG_VBLEND_0WEIGHTS, TG_VF_INDICES_D3DCOLOR, dc, 6.0f, "0WEIGHTS, D3DCOLOR index 5"},
        {TG_VBLEND_DISABLE, TG_VF_INDICES_UBYTE4, ub, 1.0f, "DISABLE: the palette's matrix 0"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        st.vertex_blend = cases[k].blend;
        in.blend_indices = cases[k].idx;
        in.blend_indices_type = cases[k].type;
        assert_int_equal(tg_eval_soa(&st, &in, &out, 1), TG_OK);
        if (!(o[0][0] == cases[k].want_x && o[1][0] == 2.0f && o[2][0] == 3.0f &&
              o[3][0] == 0.0f))
            fail_msg("%s: got (%g, %g, %g, %g), want (%g, 2, 3, 0)", cases[k].what,
                     (double)o[0][0], (double)o[1][0], (double)o[2][0], (double)o[3][0],
                     (double)cases[k].want_x);
    }
}

/* An index at or past palette_size is TG_ERR_INDEX before anything is written (SoA and
 * interleaved, on the last vertex of several blocks, in an index the blend reads); an index
 * the blend does not read (past vertex_blend + 1) is never checked. */
static void test_index_out_of_range(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1D3Du);
    make_palette(&r, PAL);
    static mesh m;
    make_mesh(&r, &m, TG_VF_INDICES_UBYTE4, 10);
    tg_state st;
    state_for(&st, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_2WEIGHTS, 10);
    tg_soa_in in;
    soa_in(&m, TG_VF_INDICES_UBYTE4, &in);
    static float o[4][NV];
    tg_soa_out out = {{o[0], o[1], o[2], o[3]}, 4, 0};
    for (int c = 0; c < 4; c++)
        for (size_t i = 0; i < NV; i++)
            o[c][i] = -7.0f;
    m.idx[NV - 1][2] = 10; /* index 2 is read with 2 weights (3 matrices) */
    assert_int_equal(tg_eval_soa(&st, &in, &out, NV), TG_ERR_INDEX);
    /* interleaved: a vertex buffer of position, 2 weights, indices, normal */
    struct vtx {
        float p[3], w[2];
        uint8_t ix[4];
        float n[3];
    };
    static struct vtx vb[NV];
    for (size_t i = 0; i < NV; i++) {
        vb[i].p[0] = m.x[i], vb[i].p[1] = m.y[i], vb[i].p[2] = m.z[i];
        vb[i].w[0] = m.w[0][i], vb[i].w[1] = m.w[1][i];
        memcpy(vb[i].ix, m.idx[i], 4);
        vb[i].n[0] = m.nx[i], vb[i].n[1] = m.ny[i], vb[i].n[2] = m.nz[i];
    }
    static float ao[NV][4];
    for (size_t i = 0; i < NV; i++)
        for (int c = 0; c < 4; c++)
            ao[i][c] = -7.0f;
    tg_vertex_format vf;
    assert_int_equal(tg_fvf_decode(TG_FVF_XYZB3 | TG_FVF_LASTBETA_UBYTE4 | TG_FVF_NORMAL, &vf),
                     TG_OK);
    assert_int_equal(vf.stride, sizeof(struct vtx));
    tg_aos_in ai;
    assert_int_equal(tg_aos_in_from_format(&vf, vb, &ai), TG_OK);
    assert_int_equal(ai.blend_indices_type, TG_VF_INDICES_UBYTE4);
    tg_aos_out aout = {ao, 0, 16, 4, 0};
    assert_int_equal(tg_eval_aos(&st, &ai, &aout, NV), TG_ERR_INDEX);
    for (int c = 0; c < 4; c++)
        for (size_t i = 0; i < NV; i++)
            assert_true(o[c][i] == -7.0f && ao[i][c] == -7.0f);
    /* index 3 is not read with 2 weights: 200 there is never looked at */
    m.idx[NV - 1][2] = 9;
    vb[NV - 1].ix[2] = 9;
    m.idx[NV - 1][3] = 200;
    vb[NV - 1].ix[3] = 200;
    assert_int_equal(tg_eval_soa(&st, &in, &out, NV), TG_OK);
    assert_int_equal(tg_eval_aos(&st, &ai, &aout, NV), TG_OK);
    /* and the interleaved run gives the SoA one's bits */
    for (size_t i = 0; i < NV; i++)
        for (int c = 0; c < 4; c++)
            assert_true(tu_same_bits(ao[i][c], o[c][i]));
    /* 9 = palette_size - 1 is valid; a palette of 9 makes it past the end */
    st.palette_size = 9;
    assert_int_equal(tg_eval_soa(&st, &in, &out, NV), TG_ERR_INDEX);
}

/* The state's and the streams' errors, each with its reason. */
static void test_indexed_errors(void **state)
{
    (void)state;
    tg_state st;
    char why[256];
    state_for(&st, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_1WEIGHTS, 4);
    st.palette = NULL;
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_NULL);
    assert_non_null(strstr(why, "palette"));
    state_for(&st, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_1WEIGHTS, 0);
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_COMPONENTS);
    assert_string_equal(why, "palette_size: 0 is not 1..256");
    st.palette_size = 257;
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_COMPONENTS);
    state_for(&st, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_1WEIGHTS, 4);
    float saved = g_palette[2][5];
    g_palette[2][5] = NAN;
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_MATRIX);
    assert_string_equal(why, "palette[2]: element 5 (_22) is NaN");
    g_palette[2][5] = saved;
    st.vertex_blend = TG_VBLEND_TWEENING;
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_UNSUPPORTED);
    state_for(&st, TG_TCI_SDK_SPHEREMAP, TG_VBLEND_DISABLE, 4);
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_ERR_STATE);
    assert_non_null(strstr(why, "indexed_vertex_blend"));
    /* the streams */
    state_for(&st, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_1WEIGHTS, 4);
    float x = 0, y = 0, z = 5, n0 = 0, n1 = 0, n2 = 1, w0 = 0.5f;
    uint8_t ix[4] = {0, 1, 2, 3};
    float o[4];
    tg_soa_out out = {{&o[0], &o[1], &o[2], &o[3]}, 4, 0};
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = &x, in.y = &y, in.z = &z, in.nx = &n0, in.ny = &n1, in.nz = &n2, in.weight[0] = &w0;
    in.blend_indices_type = TG_VF_INDICES_UBYTE4;
    assert_int_equal(tg_eval_soa(&st, &in, &out, 1), TG_ERR_MISSING_STREAM);
    in.blend_indices = ix;
    in.blend_indices_type = TG_VF_INDICES_NONE;
    assert_int_equal(tg_eval_soa(&st, &in, &out, 1), TG_ERR_ENUM);
    in.blend_indices_type = TG_VF_INDICES_D3DCOLOR;
    assert_int_equal(tg_eval_soa(&st, &in, &out, 1), TG_OK);
    /* the indices may not be an output's bytes */
    float buf[4];
    memcpy(buf, ix, 4);
    in.blend_indices = (const uint8_t *)&buf[0];
    tg_soa_out clash = {{&buf[0], &o[1], &o[2], &o[3]}, 4, 0};
    assert_int_equal(tg_eval_soa(&st, &in, &clash, 1), TG_ERR_OVERLAP);
    /* a mode that reads no camera-space vector reads no indices */
    st.stage[0].texcoord_index = TG_TCI_PASSTHRU;
    in.blend_indices = NULL;
    assert_int_equal(tg_eval_soa(&st, &in, &out, 1), TG_OK);
}

/* Two stages over indexed blending: each equal to its one-stage run, bit for bit (exact). */
static void test_indexed_two_stages(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1D3Eu);
    make_palette(&r, PAL);
    static mesh m;
    make_mesh(&r, &m, TG_VF_INDICES_D3DCOLOR, PAL);
    tg_state st;
    state_for(&st, TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_VBLEND_3WEIGHTS, PAL);
    st.stage_count = 2;
    st.stage[1].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.stage[1].ttff = TG_TTFF_COUNT2;
    tg_soa_in in;
    soa_in(&m, TG_VF_INDICES_D3DCOLOR, &in);
    static float a[2][4][NV], b[4][NV];
    tg_soa_out out[2] = {{{a[0][0], a[0][1], a[0][2], a[0][3]}, 4, 0},
                         {{a[1][0], a[1][1], a[1][2], a[1][3]}, 4, 0}};
    assert_int_equal(tg_eval_soa(&st, &in, out, NV), TG_OK);
    for (int s = 0; s < 2; s++) {
        tg_state one = st;
        one.stage_count = 1;
        one.stage[0] = st.stage[s];
        tg_soa_out ob = {{b[0], b[1], b[2], b[3]}, 4, 0};
        assert_int_equal(tg_eval_soa(&one, &in, &ob, NV), TG_OK);
        if (memcmp(a[s], b, sizeof b) != 0)
            fail_msg("stage %d of the two-stage run differs from its one-stage run", s);
    }
}

/* A whole draw over FVF vertex buffers, every stream of both buffers flush against a PROT_NONE
 * page (at the end of the buffer, then at its start): source XYZB3 | LASTBETA_UBYTE4 | NORMAL
 * | DIFFUSE | TEX8 with every TEXCOORDSIZE, indexed blending with two weights, eight stages
 * (every source, set indices 0..7 and one past them) into an XYZRHW | SPECULAR | TEX8
 * destination with its own sizes. Every ISA and tier; the interleaved run must give the bits
 * of the same run over SoA copies of the streams, and no byte of the destination but its
 * texcoord sets may change. A read or write outside either buffer faults. */
static void test_fvf_draw_guarded(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1D3Fu);
    make_palette(&r, 32);
    const uint32_t sfvf = TG_FVF_XYZB3 | TG_FVF_LASTBETA_UBYTE4 | TG_FVF_NORMAL |
                          TG_FVF_DIFFUSE | TG_FVF_TEX(8) | TG_FVF_TEXCOORDSIZE1(0) |
                          TG_FVF_TEXCOORDSIZE3(2) | TG_FVF_TEXCOORDSIZE4(3) |
                          TG_FVF_TEXCOORDSIZE1(5) | TG_FVF_TEXCOORDSIZE3(6) |
                          TG_FVF_TEXCOORDSIZE4(7);
    const uint32_t dfvf = TG_FVF_XYZRHW | TG_FVF_SPECULAR | TG_FVF_TEX(8) |
                          TG_FVF_TEXCOORDSIZE4(0) | TG_FVF_TEXCOORDSIZE1(1) |
                          TG_FVF_TEXCOORDSIZE3(2) | TG_FVF_TEXCOORDSIZE4(4) |
                          TG_FVF_TEXCOORDSIZE3(5) | TG_FVF_TEXCOORDSIZE4(6) |
                          TG_FVF_TEXCOORDSIZE1(7);
    tg_vertex_format sv, dv;
    assert_int_equal(tg_fvf_decode(sfvf, &sv), TG_OK);
    assert_int_equal(tg_fvf_decode_dest(dfvf, &dv), TG_OK);
    assert_int_equal(sv.weight_count, 2);
    assert_int_equal(sv.indices, TG_VF_INDICES_UBYTE4);
    static const uint32_t srcs[8] = {TG_TCI_PASSTHRU,
                                     TG_TCI_CAMERASPACENORMAL,
                                     TG_TCI_CAMERASPACEPOSITION,
                                     TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                     TG_TCI_SPHEREMAP,
                                     TG_TCI_PASSTHRU,
                                     TG_TCI_PASSTHRU,
                                     TG_TCI_CAMERASPACENORMAL};
    static const uint32_t sets[8] = {3, 0, 1, 2, 4, 7, 9, 6};
    static const uint32_t ttffs[8] = {TG_TTFF_COUNT2, TG_TTFF_DISABLE,
                                      TG_TTFF_COUNT3 | TG_TTFF_PROJECTED, TG_TTFF_COUNT3,
                                      TG_TTFF_COUNT2, TG_TTFF_COUNT4 | TG_TTFF_PROJECTED,
                                      TG_TTFF_COUNT3, TG_TTFF_PROJECTED};
    static const size_t counts[] = {1, 17, 129};
    unsigned runs = 0;
    for (size_t ci = 0; ci < sizeof counts / sizeof counts[0]; ci++) {
        const size_t n = counts[ci];
        const size_t sfl = sv.stride / 4 * n, dfl = dv.stride / 4 * n;
        for (int at_start = 0; at_start < 2; at_start++) {
            float *src = at_start ? tu_guard_alloc_start(sfl) : tu_guard_alloc_end(sfl);
            float *dst = at_start ? tu_guard_alloc_start(dfl) : tu_guard_alloc_end(dfl);
            float *ref = malloc(dfl * sizeof(float));
            assert_non_null(src);
            assert_non_null(dst);
            assert_non_null(ref);
            unsigned char *sb = (unsigned char *)src;
            for (size_t i = 0; i < n; i++) {
                unsigned char *v = sb + i * sv.stride;
                for (size_t b = 0; b < sv.stride; b += 4) {
                    float f = (float)tu_uniform(&r, -1, 1);
                    memcpy(v + b, &f, 4);
                }
                float p[3] = {(float)tu_uniform(&r, -1, 1), (float)tu_uniform(&r, -1, 1),
                              (float)tu_uniform(&r, 4, 6)};
                memcpy(v + sv.position_offset, p, sizeof p);
                for (int k = 0; k < 4; k++)
                    v[sv.indices_offset + (size_t)k] = (uint8_t)(tu_next(&r) % 32);
                float w[2] = {(float)tu_uniform(&r, 0.1, 0.4), (float)tu_uniform(&r, 0.1, 0.4)};
                memcpy(v + sv.weight_offset, w, sizeof w);
            }
            tg_aos_in in;
            assert_int_equal(tg_aos_in_from_format(&sv, src, &in), TG_OK);
            tg_aos_out out[TG_MAX_STAGES];
            uint32_t nout = 0;
            assert_int_equal(tg_aos_out_from_format(&dv, dst, 0, out, &nout), TG_OK);
            assert_int_equal(nout, 8);
            /* SoA copies of the source's streams, and the SoA outputs */
            static float soa[13 + 32][129];
            static uint8_t ix[129][4];
            tg_soa_in si;
            memset(&si, 0, sizeof si);
            const float *const *fields[] = {&si.x, &si.y, &si.z, &si.nx, &si.ny, &si.nz,
                                            &si.weight[0], &si.weight[1]};
            for (size_t i = 0; i < n; i++) {
                const unsigned char *v = sb + i * sv.stride;
                for (int k = 0; k < 3; k++)
                    memcpy(&soa[k][i], v + sv.position_offset + 4 * (size_t)k, 4);
                for (int k = 0; k < 3; k++)
                    memcpy(&soa[3 + k][i], v + sv.normal_offset + 4 * (size_t)k, 4);
                for (int k = 0; k < 2; k++)
                    memcpy(&soa[6 + k][i], v + sv.weight_offset + 4 * (size_t)k, 4);
                memcpy(ix[i], v + sv.indices_offset, 4);
                for (uint32_t t = 0; t < 8; t++)
                    for (uint32_t c = 0; c < sv.tex_components[t]; c++)
                        memcpy(&soa[13 + 4 * t + c][i], v + sv.tex_offset[t] + 4 * c, 4);
            }
            for (int k = 0; k < 8; k++)
                *(const float **)fields[k] = soa[k];
            for (uint32_t t = 0; t < 8; t++) {
                si.texcoord_size[t] = sv.tex_components[t];
                for (uint32_t c = 0; c < sv.tex_components[t]; c++)
                    si.texcoord[t][c] = soa[13 + 4 * t + c];
            }
            si.blend_indices = &ix[0][0];
            si.blend_indices_type = TG_VF_INDICES_UBYTE4;
            for (int tier = 0; tier < 4; tier++) {
                tg_state st;
                state_for(&st, TG_TCI_PASSTHRU, TG_VBLEND_2WEIGHTS, 32);
                st.tier = (tg_tier)tier;
                st.stage_count = 8;
                for (int k = 0; k < 8; k++) {
                    st.stage[k].texcoord_index = srcs[k] | sets[k];
                    st.stage[k].ttff = ttffs[k];
                    tu_random_affine(&r, st.stage[k].texture, 0.5, 2.0, 1.0, 1);
                }
                for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
                    if (!tg_isa_supported((tg_isa)isa))
                        continue;
                    tg_plan *p = NULL;
                    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                    assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
                    /* the destination: a pattern, then the run */
                    for (size_t b = 0; b < dfl * 4; b++)
                        ((unsigned char *)dst)[b] = (unsigned char)(0xA5 ^ b);
                    assert_int_equal(tg_run_aos(p, &in, out, n), TG_OK);
                    static float so[8][4][129];
                    tg_soa_out sout[8];
                    for (int k = 0; k < 8; k++) {
                        sout[k].count = dv.tex_components[k];
                        sout[k].flags = 0;
                        for (int c = 0; c < 4; c++)
                            sout[k].c[c] = so[k][c];
                    }
                    assert_int_equal(tg_run_soa(p, &si, sout, n), TG_OK);
                    tg_plan_destroy(p);
                    runs++;
                    /* the expected destination: the pattern with the SoA results in the sets */
                    for (size_t b = 0; b < dfl * 4; b++)
                        ((unsigned char *)ref)[b] = (unsigned char)(0xA5 ^ b);
                    for (size_t i = 0; i < n; i++)
                        for (int k = 0; k < 8; k++)
                            for (uint32_t c = 0; c < dv.tex_components[k]; c++)
                                memcpy((unsigned char *)ref + i * dv.stride + dv.tex_offset[k] +
                                           4 * c,
                                       &so[k][c][i], 4);
                    if (memcmp(ref, dst, dfl * 4) != 0)
                        fail_msg("n %zu %s guard, tier %d, isa %s: the interleaved draw differs "
                                 "from the SoA one or wrote outside the texcoord sets",
                                 n, at_start ? "start" : "end", tier,
                                 tg_isa_name((tg_isa)isa));
                }
            }
            /* an index past the palette in the last vertex: TG_ERR_INDEX, nothing written
             * (the indices are checked once for all stages, before any of them runs) */
            unsigned char *last = sb + (n - 1) * sv.stride + sv.indices_offset;
            unsigned char saved = last[1];
            last[1] = 32; /* index 1, read with two weights */
            for (size_t b = 0; b < dfl * 4; b++)
                ((unsigned char *)dst)[b] = (unsigned char)(0x5A ^ b);
            tg_state bad;
            state_for(&bad, TG_TCI_CAMERASPACENORMAL, TG_VBLEND_2WEIGHTS, 32);
            bad.stage_count = 2;
            bad.stage[1].texcoord_index = TG_TCI_PASSTHRU | 3;
            assert_int_equal(tg_eval_aos(&bad, &in, out, n), TG_ERR_INDEX);
            for (size_t b = 0; b < dfl * 4; b++)
                assert_int_equal(((unsigned char *)dst)[b], (unsigned char)(0x5A ^ b));
            last[1] = saved;
            assert_int_equal(tg_eval_aos(&bad, &in, out, n), TG_OK);
            tu_guard_free(src);
            tu_guard_free(dst);
            free(ref);
        }
    }
    printf("FVF draws with guard pages: %u runs (8 stages, indexed blending, XYZRHW "
           "destination), each interleaved run equal to its SoA run\n",
           runs);
}

/* Several stages over indexed blending: the shared stages read the blend indices for every
 * stage, so an output of a stage that itself reads none (PASSTHRU) may not overlap them
 * either (it would overwrite the indices of later blocks after they were checked): SoA and
 * interleaved, TG_ERR_OVERLAP and nothing written. Found by review: the SoA run returned
 * TG_OK and then read past the palette. */
static void test_indexed_multi_overlap(void **state)
{
    (void)state;
    static float pal[1][16] = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}};
    tg_state st;
    tg_state_init_d3d(&st);
    st.indexed_vertex_blend = 1;
    st.palette = (const float (*)[16])pal;
    st.palette_size = 1;
    st.vertex_blend = TG_VBLEND_0WEIGHTS;
    st.stage_count = 2;
    st.stage[0].texcoord_index = 0; /* PASSTHRU of set 0: reads no index */
    st.stage[1].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    enum { NN = 512 };
    float *buf = calloc(NN + 1024, sizeof(float)); /* the indices, and room past them */
    static float x[NN], y[NN], z[NN], nx[NN], ny[NN], nz[NN], u[NN], o1[4][NN];
    assert_non_null(buf);
    for (size_t i = 0; i < NN; i++)
        z[i] = 5.0f, nz[i] = -1.0f, u[i] = 0.5f;
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = x, in.y = y, in.z = z, in.nx = nx, in.ny = ny, in.nz = nz;
    in.texcoord[0][0] = u;
    in.texcoord_size[0] = 1;
    in.blend_indices = (const uint8_t *)buf; /* every index 0 */
    in.blend_indices_type = TG_VF_INDICES_UBYTE4;
    tg_soa_out out[2] = {{{buf + 200}, 1, 0}, {{o1[0], o1[1], o1[2]}, 3, 0}};
    assert_int_equal(tg_eval_soa(&st, &in, out, NN), TG_ERR_OVERLAP);
    for (size_t i = 0; i < NN + 1024; i++)
        assert_true(buf[i] == 0.0f);
    /* apart from the indices: runs */
    out[0].c[0] = buf + NN;
    assert_int_equal(tg_eval_soa(&st, &in, out, NN), TG_OK);
    assert_true(buf[NN] == 0.5f && o1[2][0] == -1.0f);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_indexed_vs_oracle),
        cmocka_unit_test(test_indexed_equals_plain_blending),
        cmocka_unit_test(test_indexed_hand_worked),
        cmocka_unit_test(test_index_out_of_range),
        cmocka_unit_test(test_indexed_errors),
        cmocka_unit_test(test_indexed_two_stages),
        cmocka_unit_test(test_fvf_draw_guarded),
        cmocka_unit_test(test_indexed_multi_overlap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
