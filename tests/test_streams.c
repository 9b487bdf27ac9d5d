/* test_streams.c - tails and memory safety of the stream loops.
 *
 * Every input and output array sits against a PROT_NONE guard page (after its last float, or
 * before its first), so any access outside [0, n) faults; counts cover every tail length of
 * every vector width up to 64 and a few block-boundary sizes. Also: SoA arrays misaligned
 * against each other, odd AoS strides and offsets, output counts 1..4 with the unwritten
 * components and stride gaps checked byte for byte, AoS bases misaligned to float (rejected
 * with TG_ERR_STRIDE, as texgen.h requires float alignment), and in-place ProcessVertices on a
 * 32-byte vertex. All results are checked against the double-precision oracle. */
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

#include "texgen_tools.h"
#include "testutil.h"

/* ---- modes ------------------------------------------------------------------------------------
 */

enum { NEED_P = 1, NEED_N = 2, NEED_T = 4 };

typedef struct mode {
    const char *name;
    void (*setup)(tg_state *st, tu_rng *r);
    uint32_t weights;   /* blend weights read */
    uint32_t tex_count; /* texcoords read */
    int needs;          /* NEED_* */
    uint32_t ncomp;     /* specified output components (the SDK mappings: tu, tv only) */
} mode;

/* D3D camera matrices that keep every camera-space position at least ~4 units from the eye,
 * so I = normalize(P) is well conditioned: |p * World| <= 16 and the view moves it 25 away. */
static void d3d_camera(tg_state *st, tu_rng *r, int aniso)
{
    for (int i = 0; i < 4; i++)
        tu_random_affine(r, st->world[i], 0.5, 2.0, 1.0, aniso);
    tu_random_affine(r, st->view, 1.0, 1.0, 0.0, 0);
    st->view[12] = 0.0f;
    st->view[13] = 0.0f;
    st->view[14] = 25.0f;
}

static void setup_blend3_reflect(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 1);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->normalize_normals = 1;
    st->stage[0].ttff = TG_TTFF_COUNT4;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}

static void setup_blend1_position(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 0);
    st->vertex_blend = TG_VBLEND_1WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st->stage[0].ttff = TG_TTFF_COUNT3;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 0);
}

static void setup_passthru4(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    st->stage[0].ttff = TG_TTFF_COUNT4;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}

static void setup_passthru3(tg_state *st, tu_rng *r)
{
    (void)r;
    tg_state_init_d3d(st);
}

static void setup_sphere_lh(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 1);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st->normalize_normals = 1;
}

static void setup_sphere_verbatim_nonlocal(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 0);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st->spheremap = TG_SPHEREMAP_GL_VERBATIM;
    st->local_viewer = 0;
    st->normalize_normals = 1;
}

static void setup_legacy_sdk(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 1);
    st->stage[0].texcoord_index = TG_TCI_LEGACY_SDK_SPHEREMAP;
}

static void gl_camera(tg_state *st, tu_rng *r)
{
    tu_random_affine(r, st->modelview, 0.5, 2.0, 0.0, 1);
    st->modelview[12] = 0.0f;
    st->modelview[13] = 0.0f;
    st->modelview[14] = -25.0f;
}

static void setup_gl_sphere(tg_state *st, tu_rng *r)
{
    tg_state_init_gl(st);
    gl_camera(st, r);
    st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
    st->stage[0].gl_texgen[3] = TG_GL_NONE;
    st->gl_normalize = 1;
}

static void setup_gl_linear(tg_state *st, tu_rng *r)
{
    tg_state_init_gl(st);
    gl_camera(st, r);
    st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
    st->stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
    st->stage[0].gl_texgen[2] = TG_GL_REFLECTION_MAP;
    st->stage[0].gl_texgen[3] = TG_GL_NONE;
    st->gl_rescale_normal = 1;
    for (int c = 0; c < 4; c++)
        for (int e = 0; e < 4; e++) {
            st->stage[0].eye_plane[c][e] = (float)tu_uniform(r, -1.0, 1.0);
            st->stage[0].object_plane[c][e] = (float)tu_uniform(r, -1.0, 1.0);
        }
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}

static const mode modes[] = {
    {"D3D blend3 reflection normalize COUNT4", setup_blend3_reflect, 3, 0, NEED_P | NEED_N, 4},
    {"D3D blend1 position COUNT3", setup_blend1_position, 1, 0, NEED_P, 4},
    {"D3D passthru 4 COUNT4", setup_passthru4, 0, 4, NEED_T, 4},
    {"D3D passthru 3 DISABLE", setup_passthru3, 0, 3, NEED_T, 4},
    {"D3D spheremap LH", setup_sphere_lh, 0, 0, NEED_P | NEED_N, 4},
    {"D3D spheremap GL-verbatim non-local", setup_sphere_verbatim_nonlocal, 0, 0, NEED_N, 4},
    {"D3D legacy SDK spheremap", setup_legacy_sdk, 0, 0, NEED_N, 2},
    {"GL sphere/normal map/none", setup_gl_sphere, 0, 4, NEED_P | NEED_N | NEED_T, 4},
    {"GL eye/object/reflection/none", setup_gl_linear, 0, 4, NEED_P | NEED_N | NEED_T, 4},
};
#define N_MODES (sizeof modes / sizeof modes[0])

static const tg_tier tiers[] = {TG_TIER_EXACT, TG_TIER_FAST, TG_TIER_APPROX, TG_TIER_PRECISE};

/* ---- oracle comparison ------------------------------------------------------------------------
 */

/* Relative rounding unit of a tier: exact and fast are IEEE float (fast may differ by a few
 * ulps: FMA and one Newton step), approx uses raw 12-bit estimates (rsqrtps: 1.5 * 2^-12);
 * precise rounds once (2^-24 is generous for it). */
static double tier_unit(tg_tier t)
{
    return t == TG_TIER_APPROX ? 0x1p-11 : t == TG_TIER_FAST ? 0x1p-22 : 0x1p-24;
}

/* m of the sphere map this state computes for the vertex (the distance to the singular point,
 * up to a constant), from the oracle's reflection vector; +inf if there is no sphere map. */
static double sphere_m(const tg_state *st, const oracle_vertex *ov)
{
    tg_state s2 = *st;
    double r[4];
    if (st->api == TG_API_D3D) {
        if (st->stage[0].texcoord_index != TG_TCI_SPHEREMAP)
            return (double)INFINITY;
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        s2.stage[0].ttff = TG_TTFF_DISABLE;
        if (oracle_eval(&s2, ov, r) != 0)
            return (double)INFINITY;
        if (st->spheremap == TG_SPHEREMAP_LH_MIRROR)
            return sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] - 1.0) * (r[2] - 1.0));
        return 2.0 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) * (r[2] + 1.0));
    }
    if (st->stage[0].gl_texgen[0] != TG_GL_SPHERE_MAP &&
        st->stage[0].gl_texgen[1] != TG_GL_SPHERE_MAP)
        return (double)INFINITY;
    for (int c = 0; c < 3; c++)
        s2.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
    tu_identity(s2.stage[0].texture);
    if (oracle_eval(&s2, ov, r) != 0)
        return (double)INFINITY;
    return 2.0 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) * (r[2] + 1.0));
}

/* Allowed error for one output component. The inputs here are of order 1..30 and the
 * matrices' entries of order 1, so a few dozen rounding units of the largest magnitude in play
 * cover every float evaluation order; the sphere map adds the eps/m growth near its singular
 * point (see test_hardcases.c for the derivation: |ds| <= 2 |dr| / m). */
static double tolerance(double want, tg_tier tier, double m)
{
    double u = tier_unit(tier);
    double mag = fmax(30.0, fabs(want));
    double tol = 64.0 * u * mag;
    if (isfinite(m))
        tol += 64.0 * u / fmax(m, 1e-30) * 4.0; /* times the texture matrix' gain (<= 4) */
    return tol;
}

static int check_vertex(const tg_state *st, const oracle_vertex *ov, const float *got,
                        uint32_t count, const char *what, size_t i)
{
    double want[4];
    if (oracle_eval(st, ov, want) != 0) {
        print_error("%s: oracle rejects the state\n", what);
        return 0;
    }
    double m = sphere_m(st, ov);
    for (uint32_t k = 0; k < count; k++) {
        double err = tu_abs_err((double)got[k], want[k]);
        if (!(err <= tolerance(want[k], st->tier, m))) {
            print_error("%s (tier %d): vertex %zu component %u: got %.9g, oracle %.17g, err %.3g,"
                        " tol %.3g\n",
                        what, (int)st->tier, i, k, (double)got[k], want[k], err,
                        tolerance(want[k], st->tier, m));
            return 0;
        }
    }
    return 1;
}

/* ---- SoA over guarded buffers ------------------------------------------------------------------
 */

typedef struct soa_set {
    float *in[13]; /* x y z nx ny nz w0 w1 w2 t0 t1 t2 t3, NULL when not read */
    float *out[4];
    int at_end;
} soa_set;

static float *galloc(size_t n, int at_end)
{
    float *p = at_end ? tu_guard_alloc_end(n) : tu_guard_alloc_start(n);
    assert_non_null(p);
    return p;
}

static int stream_read(const mode *md, int s)
{
    if (s < 3)
        return (md->needs & NEED_P) != 0;
    if (s < 6)
        return (md->needs & NEED_N) != 0;
    if (s < 9)
        return (uint32_t)(s - 6) < md->weights;
    return (uint32_t)(s - 9) < md->tex_count;
}

static void fill_inputs(tu_rng *r, float *const *in, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double nrm[3];
        tu_unit_vector(r, nrm);
        double len = tu_uniform(r, 0.5, 2.0);
        for (int k = 0; k < 3; k++) {
            if (in[k])
                in[k][i] = (float)tu_uniform(r, -4.0, 4.0);
            if (in[3 + k])
                in[3 + k][i] = (float)(nrm[k] * len);
            if (in[6 + k])
                in[6 + k][i] = (float)tu_uniform(r, 0.0, 0.45);
        }
        for (int k = 0; k < 4; k++)
            if (in[9 + k])
                in[9 + k][i] = (float)tu_uniform(r, -2.0, 2.0);
    }
}

static void vertex_from(oracle_vertex *ov, float *const *in, size_t i, uint32_t tex_count)
{
    memset(ov, 0, sizeof *ov);
    double *dst[13] = {&ov->x,      &ov->y,      &ov->z,     &ov->nx,   &ov->ny,
                       &ov->nz,     &ov->w[0],   &ov->w[1],  &ov->w[2], &ov->tex[0],
                       &ov->tex[1], &ov->tex[2], &ov->tex[3]};
    for (int s = 0; s < 13; s++)
        *dst[s] = in[s] ? (double)in[s][i] : 0.0;
    ov->tex_count = tex_count;
}

static void soa_in_from(tg_soa_in *in, float *const *a, uint32_t tex_count)
{
    memset(in, 0, sizeof *in);
    in->x = a[0];
    in->y = a[1];
    in->z = a[2];
    in->nx = a[3];
    in->ny = a[4];
    in->nz = a[5];
    for (int k = 0; k < 3; k++)
        in->weight[k] = a[6 + k];
    for (int k = 0; k < 4; k++)
        in->texcoord[0][k] = a[9 + k];
    in->texcoord_size[0] = tex_count;
}

/* Prefilled output value (finite, so the legacy loop's untouched vertices compare cleanly). */
static float prefill(size_t i, int k)
{
    return (float)(100.0 + (double)k + 0.001 * (double)(i % 1000));
}

static void run_soa_guarded(const mode *md, tg_tier tier, size_t n, int at_end, tu_rng *r)
{
    tg_state st;
    md->setup(&st, r);
    st.tier = tier;
    tg_plan *plan = NULL;
    assert_int_equal(tg_plan_create(&st, &plan), TG_OK);

    float *in[13];
    for (int s = 0; s < 13; s++)
        in[s] = stream_read(md, s) ? galloc(n, at_end) : NULL;
    float *out[4];
    for (int k = 0; k < 4; k++) {
        out[k] = galloc(n, at_end);
        for (size_t i = 0; i < n; i++)
            out[k][i] = prefill(i, k);
    }
    fill_inputs(r, in, n);
    tg_soa_in si;
    soa_in_from(&si, in, md->tex_count);
    tg_soa_out so = {{out[0], out[1], out[2], out[3]}, 4, 0};
    tg_status s = tg_run_soa(plan, &si, &so, n);
    if (s != TG_OK) {
        print_error("%s n=%zu: tg_run_soa returned %d (%s)\n", md->name, n, (int)s,
                    tg_status_str(s));
        fail();
    }
    char what[160];
    snprintf(what, sizeof what, "%s, n=%zu, guard at %s", md->name, n, at_end ? "end" : "start");
    for (size_t i = 0; i < n; i++) {
        oracle_vertex ov;
        vertex_from(&ov, in, i, md->tex_count);
        ov.old_uv[0] = (double)prefill(i, 0);
        ov.old_uv[1] = (double)prefill(i, 1);
        float got[4] = {out[0][i], out[1][i], out[2][i], out[3][i]};
        if (!check_vertex(&st, &ov, got, md->ncomp, what, i))
            fail();
    }
    for (int s2 = 0; s2 < 13; s2++)
        tu_guard_free(in[s2]);
    for (int k = 0; k < 4; k++)
        tu_guard_free(out[k]);
    tg_plan_destroy(plan);
}

static const size_t big_counts[] = {127, 128, 129, 255, 256, 257, 1000};

static void soa_guarded(int at_end)
{
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ (at_end ? 0x5EA1u : 0x5EA2u));
    for (size_t m = 0; m < N_MODES; m++)
        for (size_t t = 0; t < sizeof tiers / sizeof tiers[0]; t++) {
            for (size_t n = 0; n <= 65; n++)
                run_soa_guarded(&modes[m], tiers[t], n, at_end, &r);
            for (size_t b = 0; b < sizeof big_counts / sizeof big_counts[0]; b++)
                run_soa_guarded(&modes[m], tiers[t], big_counts[b], at_end, &r);
        }
}

static void test_soa_tails_guard_end(void **state)
{
    (void)state;
    soa_guarded(1);
}

static void test_soa_tails_guard_start(void **state)
{
    (void)state;
    soa_guarded(0);
}

/* ---- SoA arrays misaligned against each other --------------------------------------------------
 */

static void test_soa_misaligned(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x3A11u);
    const size_t counts[] = {1, 3, 7, 8, 9, 15, 16, 17, 31, 33, 63, 64, 65, 100, 257};
    for (size_t m = 0; m < N_MODES; m++)
        for (size_t t = 0; t < sizeof tiers / sizeof tiers[0]; t++)
            for (size_t ci = 0; ci < sizeof counts / sizeof counts[0]; ci++)
                for (int shift = 0; shift < 3; shift++) {
                    const mode *md = &modes[m];
                    size_t n = counts[ci];
                    tg_state st;
                    md->setup(&st, &r);
                    st.tier = tiers[t];
                    /* each array offset by 1..3 floats from a 64-byte boundary, differently */
                    void *blocks[17];
                    float *in[13], *out[4];
                    for (int s = 0; s < 17; s++) {
                        blocks[s] = aligned_alloc(64, ((n + 16) * sizeof(float) + 63) / 64 * 64);
                        assert_non_null(blocks[s]);
                        float *p = (float *)blocks[s] + 1 + (s + shift) % 3;
                        if (s < 13)
                            in[s] = stream_read(md, s) ? p : NULL;
                        else
                            out[s - 13] = p;
                    }
                    fill_inputs(&r, in, n);
                    for (int k = 0; k < 4; k++)
                        for (size_t i = 0; i < n; i++)
                            out[k][i] = prefill(i, k);
                    tg_soa_in si;
                    soa_in_from(&si, in, md->tex_count);
                    tg_soa_out so = {{out[0], out[1], out[2], out[3]}, 4, 0};
                    assert_int_equal(tg_eval_soa(&st, &si, &so, n), TG_OK);
                    char what[160];
                    snprintf(what, sizeof what, "%s misaligned shift %d n=%zu", md->name, shift, n);
                    for (size_t i = 0; i < n; i++) {
                        oracle_vertex ov;
                        vertex_from(&ov, in, i, md->tex_count);
                        ov.old_uv[0] = (double)prefill(i, 0);
                        ov.old_uv[1] = (double)prefill(i, 1);
                        float got[4] = {out[0][i], out[1][i], out[2][i], out[3][i]};
                        if (!check_vertex(&st, &ov, got, md->ncomp, what, i))
                            fail();
                    }
                    for (int s = 0; s < 17; s++)
                        free(blocks[s]);
                }
}

/* ---- SoA output counts 1..4 -------------------------------------------------------------------
 */

static void test_soa_output_counts(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xC0u);
    const size_t counts[] = {1, 5, 17, 64, 65, 257};
    for (size_t m = 0; m < N_MODES; m++) {
        const mode *md = &modes[m];
        uint32_t min_count = md->ncomp == 2 ? 2 : 1; /* the SDK mappings need 2 */
        for (uint32_t count = min_count; count <= 4; count++)
            for (size_t ci = 0; ci < sizeof counts / sizeof counts[0]; ci++)
                for (int null_unused = 0; null_unused < 2; null_unused++) {
                    size_t n = counts[ci];
                    tg_state st;
                    md->setup(&st, &r);
                    float *in[13], *out[4];
                    for (int s = 0; s < 13; s++)
                        in[s] = stream_read(md, s) ? galloc(n, 1) : NULL;
                    for (int k = 0; k < 4; k++) {
                        out[k] = galloc(n, (int)(k & 1));
                        for (size_t i = 0; i < n; i++)
                            out[k][i] = prefill(i, k);
                    }
                    fill_inputs(&r, in, n);
                    tg_soa_in si;
                    soa_in_from(&si, in, md->tex_count);
                    tg_soa_out so = {{out[0], out[1], out[2], out[3]}, count, 0};
                    if (null_unused)
                        for (uint32_t k = count; k < 4; k++)
                            so.c[k] = NULL;
                    assert_int_equal(tg_eval_soa(&st, &si, &so, n), TG_OK);
                    char what[160];
                    snprintf(what, sizeof what, "%s count %u n=%zu", md->name, count, n);
                    uint32_t cmp = count < md->ncomp ? count : md->ncomp;
                    for (size_t i = 0; i < n; i++) {
                        oracle_vertex ov;
                        vertex_from(&ov, in, i, md->tex_count);
                        ov.old_uv[0] = (double)prefill(i, 0);
                        ov.old_uv[1] = (double)prefill(i, 1);
                        float got[4] = {out[0][i], out[1][i], out[2][i], out[3][i]};
                        if (!check_vertex(&st, &ov, got, cmp, what, i))
                            fail();
                        for (uint32_t k = count; k < 4; k++)
                            if (!tu_same_bits(got[k], prefill(i, (int)k))) {
                                print_error("%s: component %u (beyond count) written at vertex "
                                            "%zu\n",
                                            what, k, i);
                                fail();
                            }
                    }
                    for (int s = 0; s < 13; s++)
                        tu_guard_free(in[s]);
                    for (int k = 0; k < 4; k++)
                        tu_guard_free(out[k]);
                }
    }
}

/* ---- AoS: odd strides and offsets, guarded ----------------------------------------------------
 */

static unsigned char gap_byte(size_t i)
{
    return (unsigned char)(0x3Cu + 7u * i);
}

/* A guarded byte buffer for an AoS stream of n elements of `elem` bytes; returns the base and
 * its size in bytes (a multiple of 4). n = 0 gets a buffer of `offset` bytes. */
static unsigned char *aos_alloc(size_t n, size_t offset, size_t stride, size_t elem, int at_end,
                                size_t *bytes)
{
    size_t b = n ? offset + (n - 1) * stride + elem : offset;
    *bytes = b;
    return (unsigned char *)galloc(b / 4, at_end);
}

static void put_f(unsigned char *p, float f)
{
    memcpy(p, &f, 4);
}

static float get_f(const unsigned char *p)
{
    float f;
    memcpy(&f, p, 4);
    return f;
}

static void run_aos_case(const mode *md, size_t n, const size_t in_stride[4],
                         const size_t in_off[4], size_t out_stride, size_t out_off, uint32_t count,
                         int at_end, tu_rng *r)
{
    tg_state st;
    md->setup(&st, r);
    /* streams: position (12 bytes), normal (12), weights (4 * weights), tex (4 * tex_count) */
    size_t elem[4] = {12, 12, 4 * (size_t)md->weights, 4 * (size_t)md->tex_count};
    int used[4] = {(md->needs & NEED_P) != 0, (md->needs & NEED_N) != 0, md->weights > 0,
                   md->tex_count > 0};
    unsigned char *buf[4] = {NULL, NULL, NULL, NULL};
    size_t bytes[4];
    for (int s = 0; s < 4; s++)
        if (used[s]) {
            buf[s] = aos_alloc(n, in_off[s], in_stride[s], elem[s], at_end, &bytes[s]);
            memset(buf[s], 0xEE, bytes[s]);
        }
    /* the values, also kept in SoA form for the oracle */
    float *soa[13];
    for (int s = 0; s < 13; s++)
        soa[s] = stream_read(md, s) ? malloc((n + 1) * sizeof(float)) : NULL;
    fill_inputs(r, soa, n);
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            if (buf[0])
                put_f(buf[0] + in_off[0] + i * in_stride[0] + 4 * (size_t)k, soa[k][i]);
            if (buf[1])
                put_f(buf[1] + in_off[1] + i * in_stride[1] + 4 * (size_t)k, soa[3 + k][i]);
        }
        for (uint32_t k = 0; k < md->weights; k++)
            put_f(buf[2] + in_off[2] + i * in_stride[2] + 4 * k, soa[6 + k][i]);
        for (uint32_t k = 0; k < md->tex_count; k++)
            put_f(buf[3] + in_off[3] + i * in_stride[3] + 4 * k, soa[9 + k][i]);
    }
    size_t ob;
    unsigned char *obuf = aos_alloc(n, out_off, out_stride, 4 * (size_t)count, at_end, &ob);
    for (size_t i = 0; i < ob; i++)
        obuf[i] = gap_byte(i);
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < count; k++)
            put_f(obuf + out_off + i * out_stride + 4 * k, prefill(i, (int)k));

    tg_aos_in ai = {
        .position = {buf[0], in_off[0], in_stride[0]},
        .normal = {buf[1], in_off[1], in_stride[1]},
        .weights = {buf[2], in_off[2], in_stride[2]},
        .weight_count = 3,
        .texcoord = {{buf[3], in_off[3], in_stride[3]}},
        .texcoord_size = {md->tex_count},
    };
    tg_aos_out ao = {obuf, out_off, out_stride, count, 0};
    tg_status s = tg_eval_aos(&st, &ai, &ao, n);
    char what[200];
    snprintf(what, sizeof what,
             "%s AoS n=%zu strides %zu/%zu/%zu/%zu offsets %zu/%zu/%zu/%zu out %zu+%zu x%u %s",
             md->name, n, in_stride[0], in_stride[1], in_stride[2], in_stride[3], in_off[0],
             in_off[1], in_off[2], in_off[3], out_off, out_stride, count,
             at_end ? "guard end" : "guard start");
    if (s != TG_OK) {
        print_error("%s: status %d (%s)\n", what, (int)s, tg_status_str(s));
        fail();
    }
    uint32_t cmp = count < md->ncomp ? count : md->ncomp;
    for (size_t i = 0; i < n; i++) {
        oracle_vertex ov;
        vertex_from(&ov, soa, i, md->tex_count);
        ov.old_uv[0] = (double)prefill(i, 0);
        ov.old_uv[1] = (double)prefill(i, 1);
        float got[4] = {0, 0, 0, 0};
        for (uint32_t k = 0; k < count; k++)
            got[k] = get_f(obuf + out_off + i * out_stride + 4 * k);
        if (!check_vertex(&st, &ov, got, cmp, what, i))
            fail();
    }
    /* bytes outside the written elements are untouched */
    for (size_t b = 0; b < ob; b++) {
        int inside = 0;
        if (b >= out_off && n > 0) {
            size_t rel = b - out_off;
            inside = rel / out_stride < n && rel % out_stride < 4 * (size_t)count;
        }
        if (!inside && obuf[b] != gap_byte(b)) {
            print_error("%s: output byte %zu (outside every element) written\n", what, b);
            fail();
        }
    }
    for (int k = 0; k < 4; k++)
        if (buf[k])
            tu_guard_free((float *)(void *)buf[k]);
    tu_guard_free((float *)(void *)obuf);
    for (int k = 0; k < 13; k++)
        free(soa[k]);
}

static void test_aos_odd_strides(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xA05u);
    static const size_t strides[] = {12, 20, 28, 36, 44};
    const size_t counts[] = {0, 1, 2, 3, 5, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 64, 65, 257};
    int variant = 0;
    for (size_t m = 0; m < N_MODES; m++) {
        const mode *md = &modes[m];
        size_t elem[4] = {12, 12, 4 * (size_t)md->weights, 4 * (size_t)md->tex_count};
        for (size_t ci = 0; ci < sizeof counts / sizeof counts[0]; ci++)
            for (size_t os = 0; os < sizeof strides / sizeof strides[0]; os++)
                for (uint32_t count = md->ncomp == 2 ? 2 : 1; count <= 4; count++, variant++) {
                    size_t out_stride = strides[os];
                    if (4 * (size_t)count > out_stride)
                        continue;
                    /* output element at the start or at the end of its stride */
                    size_t out_off = (variant & 1) ? out_stride - 4 * count : 0;
                    size_t in_stride[4], in_off[4];
                    for (int s = 0; s < 4; s++) {
                        /* rotate through the odd strides, skipping ones smaller than the
                         * element; the offset puts the element anywhere inside the stride */
                        size_t k = (size_t)(variant + 2 * s) % 5;
                        while (strides[k] < elem[s])
                            k = (k + 1) % 5;
                        in_stride[s] = strides[k];
                        size_t slack = in_stride[s] - elem[s];
                        in_off[s] = slack ? 4 * ((size_t)(variant + s) % (slack / 4 + 1)) : 0;
                    }
                    run_aos_case(md, counts[ci], in_stride, in_off, out_stride, out_off, count,
                                 variant % 3 != 0, &r);
                }
    }
}

/* AoS bases, offsets and strides misaligned to float. texgen.h: TG_ERR_STRIDE is "a stride is
 * smaller than its element, or misaligned to float" (and the SoA streams need "no alignment
 * beyond that of float"), so the library must reject them and write nothing. Should the
 * contract change to "AoS streams may have any byte alignment" (the element access is by
 * memcpy), build with -DAOS_FLOAT_ALIGNED=0: the same cases must then succeed and match the
 * oracle, with no byte outside the output elements written. */
#ifndef AOS_FLOAT_ALIGNED
#define AOS_FLOAT_ALIGNED 0 /* texgen.h: AoS bases, offsets and strides need no alignment */
#endif

static void test_aos_misaligned(void **state)
{
    (void)state;
    enum { NV = 9 };
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xA11Cu);
    /* streams: position (12 bytes), normal (12), 2 weights (8), 2 texcoords (8); output 16 */
    const size_t elem[5] = {12, 12, 8, 8, 16};
    const size_t def_stride[5] = {16, 16, 8, 8, 32};
    static _Alignas(64) unsigned char buf[5][NV * 64 + 64];
    const size_t mis[] = {1, 2, 3, 5, 7};
    for (int field = 0; field < 5; field++)
        for (size_t k = 0; k < sizeof mis / sizeof mis[0]; k++)
            for (int how = 0; how < 3; how++) { /* base, offset, stride */
                int tex_mode = field == 3;      /* the texcoord stream is read by PASSTHRU */
                tg_state st;
                tg_state_init_d3d(&st);
                if (!tex_mode) {
                    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
                    st.vertex_blend = TG_VBLEND_2WEIGHTS;
                    d3d_camera(&st, &r, 1);
                }
                const unsigned char *base[5];
                size_t off[5], stride[5];
                for (int f = 0; f < 5; f++) {
                    base[f] = buf[f];
                    off[f] = 4;
                    stride[f] = def_stride[f];
                }
                if (how == 0)
                    base[field] += mis[k];
                else if (how == 1)
                    off[field] += mis[k];
                else
                    stride[field] += mis[k];
                /* fill: gap bytes everywhere, then the elements (memcpy, any alignment) */
                float *soa[13] = {NULL};
                for (int s2 = 0; s2 < 13; s2++) {
                    int read = tex_mode ? (s2 == 9 || s2 == 10) : (s2 < 8);
                    if (read) {
                        soa[s2] = malloc(NV * sizeof(float));
                        assert_non_null(soa[s2]);
                    }
                }
                fill_inputs(&r, soa, NV);
                for (int f = 0; f < 5; f++)
                    for (size_t i = 0; i < sizeof buf[f]; i++)
                        buf[f][i] = gap_byte(i + (size_t)f);
                for (size_t i = 0; i < NV; i++)
                    for (int f = 0; f < 4; f++) {
                        const int first[4] = {0, 3, 6, 9};
                        for (size_t c = 0; c < elem[f] / 4; c++) {
                            float *src = soa[first[f] + (int)c];
                            if (src)
                                memcpy((unsigned char *)base[f] + off[f] + i * stride[f] + 4 * c,
                                       &src[i], 4);
                        }
                    }
                tg_aos_in ai = {
                    .position = {tex_mode ? NULL : base[0], off[0], stride[0]},
                    .normal = {tex_mode ? NULL : base[1], off[1], stride[1]},
                    .weights = {tex_mode ? NULL : base[2], off[2], stride[2]},
                    .weight_count = 3,
                    .texcoord = {{tex_mode ? base[3] : NULL, off[3], stride[3]}},
                    .texcoord_size = {tex_mode ? 2 : 0},
                };
                unsigned char *obase = (unsigned char *)base[4];
                tg_aos_out ao = {obase, off[4], stride[4], 4, 0};
                tg_status s = tg_eval_aos(&st, &ai, &ao, NV);
                char what[96];
                snprintf(what, sizeof what, "stream %d misaligned by %zu (%s)", field, mis[k],
                         how == 0   ? "base"
                         : how == 1 ? "offset"
                                    : "stride");
                if (s != (AOS_FLOAT_ALIGNED ? TG_ERR_STRIDE : TG_OK)) {
                    print_error("%s: got %d (%s), want %s\n", what, (int)s, tg_status_str(s),
                                AOS_FLOAT_ALIGNED ? "TG_ERR_STRIDE" : "TG_OK");
                    fail();
                }
                for (size_t b = 0; b < sizeof buf[4]; b++) {
                    unsigned char *p = buf[4] + b;
                    int inside = 0;
                    if (!AOS_FLOAT_ALIGNED && p >= obase + off[4]) {
                        size_t rel = (size_t)(p - (obase + off[4]));
                        inside = rel / stride[4] < NV && rel % stride[4] < elem[4];
                    }
                    if (!inside && buf[4][b] != gap_byte(b + 4)) {
                        print_error("%s: output byte %zu written\n", what, b);
                        fail();
                    }
                }
                if (!AOS_FLOAT_ALIGNED)
                    for (size_t i = 0; i < NV; i++) {
                        oracle_vertex ov;
                        vertex_from(&ov, soa, i, tex_mode ? 2 : 0);
                        float got[4];
                        for (int c = 0; c < 4; c++)
                            got[c] = get_f(obase + off[4] + i * stride[4] + 4 * (size_t)c);
                        if (!check_vertex(&st, &ov, got, 4, what, i))
                            fail();
                    }
                for (int s2 = 0; s2 < 13; s2++)
                    free(soa[s2]);
            }
}

/* ---- in-place ProcessVertices on a 32-byte vertex ---------------------------------------------
 */

static void in_place_state(tg_state *st, int which, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r, 1);
    switch (which) {
    case 0:
        st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
        st->normalize_normals = 1;
        break;
    case 1:
        st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st->stage[0].ttff = TG_TTFF_COUNT2;
        tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
        break;
    case 2:
        st->stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP;
        break;
    default:
        st->stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        st->stage[0].ttff = TG_TTFF_COUNT2;
        tg_article_texture_matrix(st->view, 0.5f, st->stage[0].texture); /* any matrix will do */
        break;
    }
}

static void test_aos_in_place_32(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1F1Au);
    for (int which = 0; which < 4; which++)
        for (size_t n = 0; n <= 70; n++)
            for (int at_end = 0; at_end < 2; at_end++) {
                size_t nn = n == 70 ? 1000 : n;
                tg_state st;
                in_place_state(&st, which, &r);
                float *vb = galloc(nn * 8, at_end);
                float *copy = malloc((nn * 8 + 1) * sizeof(float));
                assert_non_null(copy);
                float *soa[13] = {NULL};
                for (int s = 0; s < 6; s++) {
                    soa[s] = malloc((nn + 1) * sizeof(float));
                    assert_non_null(soa[s]);
                }
                fill_inputs(&r, soa, nn);
                for (size_t i = 0; i < nn; i++) {
                    for (int s = 0; s < 6; s++)
                        vb[8 * i + (size_t)s] = soa[s][i];
                    vb[8 * i + 6] = prefill(i, 0);
                    vb[8 * i + 7] = prefill(i, 1);
                }
                memcpy(copy, vb, nn * 8 * sizeof(float));
                tg_aos_in ai = {.position = {vb, 0, 32}, .normal = {vb, 12, 32}};
                tg_aos_out ao = {vb, 24, 32, 2, 0};
                tg_status s = tg_eval_aos(&st, &ai, &ao, nn);
                if (s != TG_OK) {
                    print_error("in place (state %d, n=%zu): status %d (%s)\n", which, nn, (int)s,
                                tg_status_str(s));
                    fail();
                }
                char what[96];
                snprintf(what, sizeof what, "in-place 32-byte vertex, state %d, n=%zu", which, nn);
                for (size_t i = 0; i < nn; i++) {
                    if (memcmp(vb + 8 * i, copy + 8 * i, 6 * sizeof(float)) != 0) {
                        print_error("%s: vertex %zu position/normal changed\n", what, i);
                        fail();
                    }
                    oracle_vertex ov;
                    vertex_from(&ov, soa, i, 0);
                    float got[2] = {vb[8 * i + 6], vb[8 * i + 7]};
                    if (!check_vertex(&st, &ov, got, 2, what, i))
                        fail();
                }
                tu_guard_free(vb);
                free(copy);
                for (int s2 = 0; s2 < 6; s2++)
                    free(soa[s2]);
            }
}

/* The D3D vertex layout with the normal at the start of the buffer (records of normal, (tu, tv)
 * and 12 bytes of something else, stride 32): the record's first 12 bytes lie before the
 * buffer, against a guard page, and must never be touched. Every ISA the CPU has gives the
 * scalar reference's bits, and the bytes after (tu, tv) stay as they were. */
static void test_aos_normal_first_32(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x32F1u);
    for (size_t n = 0; n <= 40; n++) {
        size_t nn = n == 40 ? 777 : n;
        tg_state st;
        in_place_state(&st, 2, &r); /* the SDK mapping */
        float *want = NULL;
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
            if (!tg_isa_supported((tg_isa)isa))
                continue;
            for (int at_end = 0; at_end < 2; at_end++) {
                /* nn records of 8 floats, the last one cut after its (tu, tv) */
                size_t len = nn ? 8 * nn - 3 : 0;
                float *vb = galloc(len, at_end);
                tu_rng rr;
                tu_rng_init(&rr, 77 + nn);
                for (size_t i = 0; i < len; i++)
                    vb[i] = (float)tu_uniform(&rr, -1.0, 1.0);
                float *copy = malloc((len + 1) * sizeof(float));
                assert_non_null(copy);
                memcpy(copy, vb, len * sizeof(float));
                tg_plan *p;
                assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
                tg_aos_in ai = {.normal = {vb, 0, 32}};
                tg_aos_out ao = {vb, 12, 32, 2, 0};
                assert_int_equal(tg_run_aos(p, &ai, &ao, nn), TG_OK);
                tg_plan_destroy(p);
                for (size_t i = 0; i < nn; i++) {
                    if (memcmp(vb + 8 * i, copy + 8 * i, 3 * sizeof(float)) != 0 ||
                        (i + 1 < nn &&
                         memcmp(vb + 8 * i + 5, copy + 8 * i + 5, 3 * sizeof(float)) != 0)) {
                        print_error("isa %d n=%zu: bytes outside (tu, tv) of vertex %zu changed\n",
                                    isa, nn, i);
                        fail();
                    }
                }
                if (!want) {
                    want = malloc((2 * nn + 1) * sizeof(float));
                    assert_non_null(want);
                    for (size_t i = 0; i < nn; i++)
                        want[2 * i] = vb[8 * i + 3], want[2 * i + 1] = vb[8 * i + 4];
                    /* the scalar reference against the double-precision oracle */
                    for (size_t i = 0; i < nn; i++) {
                        oracle_vertex ov;
                        memset(&ov, 0, sizeof ov);
                        ov.nx = (double)copy[8 * i], ov.ny = (double)copy[8 * i + 1],
                        ov.nz = (double)copy[8 * i + 2];
                        if (!check_vertex(&st, &ov, &want[2 * i], 2, "normal-first 32", i))
                            fail();
                    }
                } else {
                    for (size_t i = 0; i < nn; i++)
                        if (memcmp(&want[2 * i], vb + 8 * i + 3, 2 * sizeof(float)) != 0) {
                            print_error("isa %d n=%zu vertex %zu: (%.9g, %.9g), scalar (%.9g, "
                                        "%.9g)\n",
                                        isa, nn, i, (double)vb[8 * i + 3], (double)vb[8 * i + 4],
                                        (double)want[2 * i], (double)want[2 * i + 1]);
                            fail();
                        }
                }
                tu_guard_free(vb);
                free(copy);
            }
        }
        free(want);
    }
}

/* Every tier: the SDK mapping over D3D 32-byte vertices gives the same bits as over SoA arrays
 * on the same ISA (the AVX-512 record kernel follows each tier's arithmetic). */
static void test_aos_32_matches_soa_every_tier(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x3232u);
    static const size_t ns[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 31, 100};
    for (int tier = TG_TIER_EXACT; tier <= TG_TIER_PRECISE; tier++)
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
            if (!tg_isa_supported((tg_isa)isa))
                continue;
            for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
                size_t n = ns[k];
                tg_state st;
                in_place_state(&st, 2, &r);
                st.tier = (tg_tier)tier;
                float *vb = malloc(n * 8 * sizeof(float)), *nrm[3], *o[2];
                assert_non_null(vb);
                for (int c = 0; c < 3; c++) {
                    nrm[c] = malloc(n * sizeof(float));
                    assert_non_null(nrm[c]);
                }
                for (int c = 0; c < 2; c++) {
                    o[c] = malloc(n * sizeof(float));
                    assert_non_null(o[c]);
                }
                for (size_t i = 0; i < n; i++)
                    for (int c = 0; c < 8; c++) {
                        vb[8 * i + (size_t)c] = (float)tu_uniform(&r, -1.5, 1.5);
                        if (c >= 3 && c < 6)
                            nrm[c - 3][i] = vb[8 * i + (size_t)c];
                    }
                tg_plan *p;
                assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
                tg_aos_in ai = {.position = {vb, 0, 32}, .normal = {vb, 12, 32}};
                tg_aos_out ao = {vb, 24, 32, 2, 0};
                tg_soa_in si = {.nx = nrm[0], .ny = nrm[1], .nz = nrm[2]};
                tg_soa_out so = {.c = {o[0], o[1]}, .count = 2};
                assert_int_equal(tg_run_aos(p, &ai, &ao, n), TG_OK);
                assert_int_equal(tg_run_soa(p, &si, &so, n), TG_OK);
                for (size_t i = 0; i < n; i++)
                    if (memcmp(&vb[8 * i + 6], &o[0][i], 4) || memcmp(&vb[8 * i + 7], &o[1][i], 4)) {
                        print_error("tier %d isa %d n=%zu vertex %zu: AoS (%.9g, %.9g), SoA (%.9g, "
                                    "%.9g)\n",
                                    tier, isa, n, i, (double)vb[8 * i + 6], (double)vb[8 * i + 7],
                                    (double)o[0][i], (double)o[1][i]);
                        fail();
                    }
                tg_plan_destroy(p);
                free(vb);
                for (int c = 0; c < 3; c++)
                    free(nrm[c]);
                for (int c = 0; c < 2; c++)
                    free(o[c]);
            }
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_soa_tails_guard_end), cmocka_unit_test(test_soa_tails_guard_start),
        cmocka_unit_test(test_soa_misaligned),      cmocka_unit_test(test_soa_output_counts),
        cmocka_unit_test(test_aos_odd_strides),     cmocka_unit_test(test_aos_misaligned),
        cmocka_unit_test(test_aos_in_place_32),     cmocka_unit_test(test_aos_normal_first_32),
        cmocka_unit_test(test_aos_32_matches_soa_every_tier),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
