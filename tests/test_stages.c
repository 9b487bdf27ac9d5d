/* test_stages.c - several texture stages (D3D) / texture units (GL) in one plan
 * (tg_state.stage_count 1..8, out[] one output set per stage), against the double oracle
 * (tests/oracle.c, oracle_eval_stage) and against one-stage plans of the same stages.
 *
 * Inputs and states follow tests/isa_cases.h's "ordinary" distribution (positions in [-1,1]^3,
 * world = rotation x anisotropic scale [0.5,2] + translation, camera 10 units away, normals of
 * length [0.5,1.5], positive blend weights summing to 1), so no step is ill-conditioned;
 * PROJECTED texture matrices get a divisor column that weights the source component that is 1
 * (the padding 1 before the texture matrix, or a 4-component texcoord's w in [0.5,1.5]) by 1
 * and the others by 0.1/B, B a bound of the source vector, so the divisor is >= 0.2 (a missing
 * texcoord set is whatever the oracle pads it to, possibly a zero divisor; its rule applies). Sphere-map vertices whose reflection vector lies
 * within 0.1 of the map's singular direction, and legacy-SDK vertices with |nz'| < 1e-3, have
 * no error bound (the mappings are discontinuous there) and are left out of the tolerance
 * comparisons (not of the bitwise ones).
 *
 * Error measure (as tests/test_modes.c): |got - want| <= bound * mag per component, mag =
 * max(1, |want|inf, |src|inf), src the stage's vector before its texture transform. Bounds:
 * exact and fast 1e-5 (test_modes' TOL; test_isa measures 2.7e-6 on its own measure), approx
 * 4e-3 (sse2, avx2: rsqrtps) and 1e-3 (avx512: vrsqrt14ps) as test_isa, the scalar ISA 1e-5 in
 * every float tier (it computes exact), precise 3e-7 (one float rounding of the result, 6e-8,
 * with margin for the double oracle's own rounding and the mag measure).
 *
 * Tests:
 *  1. d3d_sources: every D3D TCI source (PASSTHRU over every input set 0..7 and size 0..4 and
 *     set indices 8 and 0xFFFF, which read as a missing set; CAMERASPACENORMAL, POSITION,
 *     REFLECTIONVECTOR local and non-local (both non-local formulas), SPHEREMAP under both
 *     spheremap policies, local and non-local, SDK_SPHEREMAP) on every stage index 0..7
 *     (stage_count = index + 1, the stages before it random other modes, also the legacy SDK
 *     loop) with TTFF DISABLE, COUNT2, COUNT3, COUNT4, COUNT3|PROJECTED and random texture
 *     matrices; every stage's output against oracle_eval_stage; every ISA and tier, SoA and AoS
 *     (bit-identical to each other in exact and precise), output counts 1..4 (2..4 for the SDK
 *     mapping), n in {0, 1, 15, 17, 128, 129, 300} (each state four of them, one per ISA);
 *     stores outside [0, n) and past each output's count are caught (prefilled outputs,
 *     canaries); the stages past stage_count hold invalid values about half the time.
 *  2. gl_units: 1..8 units, each coordinate of each unit through every mode valid for it
 *     (NONE, OBJECT_LINEAR, EYE_LINEAR, SPHERE_MAP on S/T, NORMAL_MAP and REFLECTION_MAP on
 *     S/T/R), own planes and texture matrix, unit i reading set i (sizes 0..4); as 1.
 *  3. multi_vs_single: random D3D and GL states of 2..8 stages; the multi-stage plan against,
 *     for each stage i, a one-stage state with the same device state and stage[0] = stage[i]
 *     (GL: its input set i passed as set 0): bit-identical (memcmp) in exact and precise,
 *     within 2x the bound in fast and approx; every ISA, SoA and AoS. And
 *     tg_plan_create_general of the multi-stage state against the minimal plan in exact:
 *     bit-identical except where texgen.h allows a difference (an identity texture matrix that
 *     the minimal plan skips, GL and D3D COUNT4: a zero's sign).
 *  4. exact_across_isas: multi-stage plans in the exact tier, inputs with hard values (0, -0,
 *     denormals, 1e20, FLT_MAX, NaN, +-Inf) on every field: every ISA's output bit-identical to
 *     the scalar ISA's, SoA and AoS (a NaN's sign and payload excepted, as texgen.h says;
 *     counted and printed).
 *  5. validation: overlapping outputs, an output over an input another stage reads (and over
 *     an input no stage reads: accepted), NULL outputs, bad counts, stage_count 0 and 9,
 *     invalid values in stage[3] (reason "stage[3]....") and ignored ones past stage_count,
 *     missing texcoord streams; nothing written on error. Which TTFF values are invalid is the
 *     oracle's call (a value it accepts must give TG_OK). AoS in place: two stages writing
 *     texcoord sets 0 and 1 of the vertex buffer they read positions and normals from.
 *  6. describe: tg_plan_describe of a multi-stage plan names the shared stages once
 *     ("shared: ... | stage 0: ... | stage 1: ...").
 *  7. profile_and_count: tg_run_soa_profile refuses a multi-stage plan (TG_ERR_UNSUPPORTED,
 *     nothing written); tg_plan_output_count.
 * Deterministic: tu_seed() (TEXGEN_SEED). TEXGEN_VERBOSE=1 prints the largest errors seen. */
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

#include "isa_cases.h"

#define NMAX 300
#define PAD 16             /* canary floats on each side of every SoA output */
#define CANARY 0x7FA1C0DEu /* a signalling NaN with a payload no kernel produces */
#define OLD (-7.0f)        /* every output is prefilled with it (the legacy loop keeps it) */
#define MAX_REPORTS 20
#define NEAR_DIST 0.1
#define LEGACY_EPS 1e-3

#define AIN_STRIDE 164  /* pos 0, normal 12, weights 24, set s at 36 + 16 s */
#define AOUT_STRIDE 132 /* stage s at 16 s (count floats), a canary float at 128 */
#define AOUT_CANARY 128

static const size_t g_ns[] = {0, 1, 15, 17, 128, 129, 300};
#define NNS (sizeof g_ns / sizeof g_ns[0])

static const tg_isa g_isas[4] = {TG_ISA_SCALAR, TG_ISA_SSE2, TG_ISA_AVX2, TG_ISA_AVX512};
static const uint32_t g_flag_rot[4] = {0, TG_OUT_STREAM, TG_OUT_CACHED, TG_OUT_WRITE_COMBINED};

static int g_verbose;

/* ---------------------------------------------------------------------------------------------
 * failures
 */

typedef struct ctx {
    const char *test;
    char state[1024];
    tg_isa isa;
    tg_tier tier;
    const char *path;
    size_t n;
} ctx;

static unsigned long g_failures;
static unsigned long g_max_reports = MAX_REPORTS;

static void report(const ctx *c, const char *fmt, ...)
{
    g_failures++;
    if (g_failures > g_max_reports) {
        if (g_failures == g_max_reports + 1)
            fprintf(stderr, "[%s] (further failures not printed)\n", c->test);
        return;
    }
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "[%s] FAIL isa %s tier %s %s n=%zu: %s\n    state: %s\n", c->test,
            tg_isa_name(c->isa), ic_tier_name(c->tier), c->path ? c->path : "-", c->n, msg,
            c->state);
}

static int skip_isa(tg_isa isa, const char *test)
{
    if (tg_isa_supported(isa))
        return 0;
    fprintf(stderr, "[%s] isa %s: skipped (CPU lacks it)\n", test, tg_isa_name(isa));
    return 1;
}

static uint32_t fbits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static float canary_f(void)
{
    uint32_t u = CANARY;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* ---------------------------------------------------------------------------------------------
 * vertex data
 */

typedef struct vdata {
    float x[NMAX], y[NMAX], z[NMAX], nx[NMAX], ny[NMAX], nz[NMAX];
    float w[3][NMAX];
    float t[TG_MAX_SETS][4][NMAX];
    uint32_t size[TG_MAX_SETS];
} vdata;

static vdata g_d;

/* ordinary vertices; 1 in hard_every (0: none) gets hard values in random fields */
static void gen_data(tu_rng *r, vdata *d, unsigned nweights, unsigned hard_every)
{
    for (size_t i = 0; i < NMAX; i++) {
        d->x[i] = (float)tu_uniform(r, -1.0, 1.0);
        d->y[i] = (float)tu_uniform(r, -1.0, 1.0);
        d->z[i] = (float)tu_uniform(r, -1.0, 1.0);
        double nv[3];
        tu_unit_vector(r, nv);
        double len = tu_uniform(r, 0.5, 1.5);
        d->nx[i] = (float)(nv[0] * len);
        d->ny[i] = (float)(nv[1] * len);
        d->nz[i] = (float)(nv[2] * len);
        double wp[4], s2 = 0.0;
        for (int k = 0; k < 4; k++)
            wp[k] = tu_uniform(r, 0.05, 1.0);
        for (unsigned k = 0; k <= nweights && k < 4; k++)
            s2 += wp[k];
        for (int k = 0; k < 3; k++)
            d->w[k][i] = (float)(wp[k] / s2);
        for (int s = 0; s < TG_MAX_SETS; s++) {
            for (int c = 0; c < 3; c++)
                d->t[s][c][i] = (float)tu_uniform(r, -1.0, 1.0);
            d->t[s][3][i] = (float)tu_uniform(r, 0.5, 1.5);
        }
        if (hard_every && tu_next(r) % hard_every == 0) {
            float *f[9 + 4 * TG_MAX_SETS];
            int nf = 0;
            f[nf++] = &d->x[i], f[nf++] = &d->y[i], f[nf++] = &d->z[i];
            f[nf++] = &d->nx[i], f[nf++] = &d->ny[i], f[nf++] = &d->nz[i];
            for (int k = 0; k < 3; k++)
                f[nf++] = &d->w[k][i];
            for (int s = 0; s < TG_MAX_SETS; s++)
                for (int c = 0; c < 4; c++)
                    f[nf++] = &d->t[s][c][i];
            unsigned kind = (unsigned)(tu_next(r) % 3);
            if (kind == 0) { /* scattered hard values */
                for (int k = 0; k < nf; k++)
                    if (tu_next(r) % 4 == 0)
                        *f[k] = ic_hard_value(r);
            } else { /* a whole position or normal: zero, or one hard value */
                int base = kind == 1 ? 0 : 3;
                float v = (tu_next(r) & 1) ? 0.0f : ic_hard_value(r);
                for (int k = 0; k < 3; k++)
                    *f[base + k] = v;
            }
        }
    }
}

static void random_sizes(tu_rng *r, vdata *d)
{
    for (int s = 0; s < TG_MAX_SETS; s++)
        d->size[s] = (uint32_t)(tu_next(r) % 5);
}

static uint32_t set_size(const vdata *d, uint32_t set)
{
    return set < TG_MAX_SETS ? d->size[set] : 0u;
}

static int is_sdk(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

/* the input set stage s reads */
static uint32_t stage_set(const tg_state *st, unsigned s)
{
    return st->api == TG_API_D3D ? TG_TCI_SET(st->stage[s].texcoord_index) : s;
}

static void ovtx(const vdata *d, uint32_t set, size_t i, oracle_vertex *v)
{
    memset(v, 0, sizeof *v);
    v->x = (double)d->x[i], v->y = (double)d->y[i], v->z = (double)d->z[i];
    v->nx = (double)d->nx[i], v->ny = (double)d->ny[i], v->nz = (double)d->nz[i];
    for (int k = 0; k < 3; k++)
        v->w[k] = (double)d->w[k][i];
    uint32_t k = set_size(d, set);
    v->tex_count = k;
    for (uint32_t c = 0; c < k && c < 4; c++)
        v->tex[c] = (double)d->t[set][c][i];
    v->old_uv[0] = v->old_uv[1] = (double)OLD;
}

static void soa_in_of(const vdata *d, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = d->x, in->y = d->y, in->z = d->z;
    in->nx = d->nx, in->ny = d->ny, in->nz = d->nz;
    for (int k = 0; k < 3; k++)
        in->weight[k] = d->w[k];
    for (int s = 0; s < TG_MAX_SETS; s++) {
        in->texcoord_size[s] = d->size[s];
        for (uint32_t c = 0; c < d->size[s] && c < 4; c++)
            in->texcoord[s][c] = d->t[s][c];
    }
}

static unsigned char g_ain[NMAX * AIN_STRIDE];

static void aos_in_of(const vdata *d, unsigned char *buf, tg_aos_in *in)
{
    for (size_t i = 0; i < NMAX; i++) {
        unsigned char *v = buf + i * AIN_STRIDE;
        float f[9] = {d->x[i],  d->y[i],  d->z[i],  d->nx[i], d->ny[i],
                      d->nz[i], d->w[0][i], d->w[1][i], d->w[2][i]};
        memcpy(v, f, sizeof f);
        for (int s = 0; s < TG_MAX_SETS; s++)
            for (int c = 0; c < 4; c++)
                memcpy(v + 36 + 16 * s + 4 * c, &d->t[s][c][i], sizeof(float));
    }
    memset(in, 0, sizeof *in);
    in->position = (tg_aos_stream){buf, 0, AIN_STRIDE};
    in->normal = (tg_aos_stream){buf, 12, AIN_STRIDE};
    in->weights = (tg_aos_stream){buf, 24, AIN_STRIDE};
    in->weight_count = 3;
    for (int s = 0; s < TG_MAX_SETS; s++) {
        in->texcoord_size[s] = d->size[s];
        if (d->size[s])
            in->texcoord[s] = (tg_aos_stream){buf, 36 + 16 * (size_t)s, AIN_STRIDE};
    }
}

/* ---------------------------------------------------------------------------------------------
 * states
 */

static void camera_matrices(tu_rng *r, int gl, float view[16], float base[16])
{
    tu_random_affine(r, view, 1.0, 1.0, 0.0, 0);
    view[12] = 0.0f, view[13] = 0.0f;
    view[14] = gl ? -10.0f : 10.0f;
    tu_random_affine(r, base, 0.5, 2.0, 1.0, 1);
}

static void d3d_device(tu_rng *r, tg_state *st, uint32_t blend)
{
    tg_state_init_d3d(st);
    float view[16], base[16];
    camera_matrices(r, 0, view, base);
    memcpy(st->view, view, sizeof view);
    memcpy(st->world[0], base, sizeof base);
    for (int i = 1; i < 4; i++) {
        float rot[16];
        ic_small_rotation(r, 0.3, rot);
        tu_mat_mul(rot, base, st->world[i]);
    }
    st->vertex_blend = blend;
    st->normalize_normals = (int)(tu_next(r) & 1);
    st->local_viewer = 1;
    st->count1 = (tg_count1_policy)(tu_next(r) & 1);
    st->projected = (tg_projected_policy)(tu_next(r) & 1);
    st->blend_normal = (tg_blend_normal_policy)(tu_next(r) & 1);
}

static void gl_device(tu_rng *r, tg_state *st, unsigned nrm)
{
    tg_state_init_gl(st);
    float view[16], base[16];
    camera_matrices(r, 1, view, base);
    tu_mat_mul(base, view, st->modelview);
    st->gl_normalize = nrm == 1;
    st->gl_rescale_normal = nrm == 2;
}

/* a random texture matrix: affine with a random last column */
static void random_texture(tu_rng *r, float t[16])
{
    tu_random_affine(r, t, 0.5, 2.0, 1.0, 1);
    for (int k = 0; k < 3; k++)
        t[4 * k + 3] = (float)tu_uniform(r, -0.5, 0.5);
}

/* PROJECTED: the divisor column count-1 weights the source component that is 1 (or in
 * [0.5,1.5]) by 1 and the others, each at most B, by 0.1 / B: divisor >= 0.2. (For a missing
 * set the guess is slot 2; the oracle decides what a missing set reads as.) */
static void d3d_proj_column(const tg_state *st, unsigned s, const vdata *d, float tex[16])
{
    const tg_stage_state *ss = &st->stage[s];
    uint32_t tci = TG_TCI_SOURCE(ss->texcoord_index);
    uint32_t col = (ss->ttff & ~(uint32_t)TG_TTFF_PROJECTED) - 1u;
    unsigned one = 3;
    double b = 1.0;
    switch (tci) {
    case TG_TCI_PASSTHRU: {
        uint32_t k = set_size(d, TG_TCI_SET(ss->texcoord_index));
        one = k == 0 ? 2u : k < 4 ? k : 3u;
        b = 1.0;
        break;
    }
    case TG_TCI_CAMERASPACENORMAL:
        b = 4.0;
        break;
    case TG_TCI_CAMERASPACEPOSITION:
        b = 16.0;
        break;
    case TG_TCI_CAMERASPACEREFLECTIONVECTOR:
        b = 20.0;
        break;
    case TG_TCI_SPHEREMAP:
        one = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 2u : 3u; /* (u,v,1,0) / (u,v,0,1) */
        b = 1.0;
        break;
    default:
        break;
    }
    for (unsigned k = 0; k < 4; k++)
        tex[4 * k + col] = k == one ? 1.0f : (float)(0.1 / b);
}

/* stage s: source tci reading `set`, ttff, a random texture matrix (identity 1 in 5 without
 * PROJECTED); d->size must be final */
static void d3d_stage(tu_rng *r, tg_state *st, unsigned s, uint32_t tci, uint32_t set,
                      uint32_t ttff, const vdata *d)
{
    tg_stage_state *ss = &st->stage[s];
    ss->texcoord_index = tci | (set & 0xFFFFu);
    ss->ttff = ttff;
    random_texture(r, ss->texture);
    if (!(ttff & TG_TTFF_PROJECTED) && tu_next(r) % 5 == 0)
        tu_identity(ss->texture);
    if (ttff & TG_TTFF_PROJECTED)
        d3d_proj_column(st, s, d, ss->texture);
}

static const uint32_t g_ttff_any[8] = {
    TG_TTFF_DISABLE, TG_TTFF_COUNT1, TG_TTFF_COUNT2, TG_TTFF_COUNT3, TG_TTFF_COUNT4,
    TG_TTFF_COUNT2 | TG_TTFF_PROJECTED, TG_TTFF_COUNT3 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT4 | TG_TTFF_PROJECTED};

static uint32_t random_set(tu_rng *r)
{
    uint64_t k = tu_next(r) % 20;
    return k < 16 ? (uint32_t)(k % 8) : k < 18 ? 8u + (uint32_t)(k - 16) : 0xFFFFu;
}

/* a random stage of any D3D source valid with the device state */
static void random_d3d_stage(tu_rng *r, tg_state *st, unsigned s, const vdata *d)
{
    static const uint32_t srcs[] = {TG_TCI_PASSTHRU,
                                    TG_TCI_CAMERASPACENORMAL,
                                    TG_TCI_CAMERASPACEPOSITION,
                                    TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                    TG_TCI_SPHEREMAP,
                                    TG_TCI_SDK_SPHEREMAP,
                                    TG_TCI_LEGACY_SDK_SPHEREMAP};
    unsigned nsrc = st->vertex_blend ? 5u : 7u;
    uint32_t tci = srcs[tu_next(r) % nsrc];
    uint32_t ttff = is_sdk(tci) ? TG_TTFF_DISABLE : g_ttff_any[tu_next(r) % 8];
    d3d_stage(r, st, s, tci, random_set(r), ttff, d);
}

static const uint32_t g_gl_st[6] = {TG_GL_NONE,       TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR,
                                    TG_GL_SPHERE_MAP, TG_GL_NORMAL_MAP,    TG_GL_REFLECTION_MAP};
static const uint32_t g_gl_r[5] = {TG_GL_NONE, TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR,
                                   TG_GL_NORMAL_MAP, TG_GL_REFLECTION_MAP};
static const uint32_t g_gl_q[3] = {TG_GL_NONE, TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR};

static uint32_t gl_mode_at(int c, unsigned k)
{
    return c < 2 ? g_gl_st[k % 6] : c == 2 ? g_gl_r[k % 5] : g_gl_q[k % 3];
}

static void gl_unit(tu_rng *r, tg_state *st, unsigned u, const uint32_t modes[4])
{
    tg_stage_state *ss = &st->stage[u];
    for (int c = 0; c < 4; c++) {
        ss->gl_texgen[c] = modes[c];
        for (int j = 0; j < 4; j++) {
            ss->eye_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
            ss->object_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
        }
    }
    random_texture(r, ss->texture);
    if (tu_next(r) % 5 == 0)
        tu_identity(ss->texture);
}

static void random_gl_unit(tu_rng *r, tg_state *st, unsigned u)
{
    uint32_t modes[4];
    for (int c = 0; c < 4; c++)
        modes[c] = gl_mode_at(c, (unsigned)(tu_next(r) % 30));
    gl_unit(r, st, u, modes);
}

/* invalid values in the stages past stage_count: they must be ignored */
static void poison_unused(tg_state *st)
{
    for (unsigned s = st->stage_count; s < TG_MAX_STAGES; s++) {
        tg_stage_state *ss = &st->stage[s];
        ss->texcoord_index = 0x50000u;
        ss->ttff = 0x205u;
        ss->gl_texgen[0] = 0x1234u;
        ss->gl_texgen[3] = TG_GL_SPHERE_MAP;
        ss->texture[5] = NAN;
        ss->eye_plane[1][1] = INFINITY;
    }
}

static uint32_t min_count(const tg_state *st, unsigned s)
{
    return st->api == TG_API_D3D && is_sdk(TG_TCI_SOURCE(st->stage[s].texcoord_index)) ? 2u : 1u;
}

static void describe_state(const tg_state *st, const vdata *d, const uint32_t cnt[],
                           char *buf, size_t len)
{
    size_t l = 0;
#define APP(...)                                                                                   \
    do {                                                                                           \
        if (l < len) {                                                                             \
            int k_ = snprintf(buf + l, len - l, __VA_ARGS__);                                      \
            if (k_ > 0)                                                                            \
                l += (size_t)k_;                                                                   \
        }                                                                                          \
    } while (0)
    if (st->api == TG_API_D3D)
        APP("d3d blend=%u normalize=%d local=%d nonlocal=%d spheremap=%d count1=%d projected=%d"
            " blend_normal=%d",
            (unsigned)st->vertex_blend, st->normalize_normals, st->local_viewer,
            (int)st->nonlocal, (int)st->spheremap, (int)st->count1, (int)st->projected,
            (int)st->blend_normal);
    else
        APP("gl normalize=%d rescale=%d", st->gl_normalize, st->gl_rescale_normal);
    APP(" sizes=");
    for (int s = 0; s < TG_MAX_SETS; s++)
        APP("%u", (unsigned)d->size[s]);
    APP(" stage_count=%u:", (unsigned)st->stage_count);
    for (unsigned s = 0; s < st->stage_count && s < TG_MAX_STAGES; s++) {
        const tg_stage_state *ss = &st->stage[s];
        if (st->api == TG_API_D3D)
            APP(" [%u] %s set=%u ttff=0x%x tex%s out=%u;", s,
                ic_tci_name(TG_TCI_SOURCE(ss->texcoord_index)),
                (unsigned)TG_TCI_SET(ss->texcoord_index), (unsigned)ss->ttff,
                ss->texture[0] == 1.0f && ss->texture[1] == 0.0f && ss->texture[5] == 1.0f &&
                        ss->texture[12] == 0.0f
                    ? "=id"
                    : "",
                cnt ? (unsigned)cnt[s] : 0u);
        else
            APP(" [%u] %s/%s/%s/%s out=%u;", s, ic_gl_name(ss->gl_texgen[0]),
                ic_gl_name(ss->gl_texgen[1]), ic_gl_name(ss->gl_texgen[2]),
                ic_gl_name(ss->gl_texgen[3]), cnt ? (unsigned)cnt[s] : 0u);
    }
#undef APP
}

/* ---------------------------------------------------------------------------------------------
 * expectations from the oracle
 */

typedef struct expect {
    double want[TG_MAX_STAGES][NMAX][4];
    double mag[TG_MAX_STAGES][NMAX];
    unsigned char loose[TG_MAX_STAGES][NMAX]; /* near a singularity: no error bound */
} expect;

static expect g_exp;

static int stage_sphere(const tg_state *st, unsigned s, double *sing_z)
{
    const tg_stage_state *ss = &st->stage[s];
    if (st->api == TG_API_D3D) {
        if (TG_TCI_SOURCE(ss->texcoord_index) != TG_TCI_SPHEREMAP)
            return 0;
        *sing_z = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 1.0 : -1.0;
        return 1;
    }
    *sing_z = -1.0;
    return ss->gl_texgen[0] == TG_GL_SPHERE_MAP || ss->gl_texgen[1] == TG_GL_SPHERE_MAP;
}

static double sdk_nz(const tg_state *st, const vdata *d, size_t i)
{
    double wv[3];
    for (int r = 0; r < 3; r++) {
        double m = 0.0;
        for (int k = 0; k < 4; k++)
            m += (double)st->world[0][4 * r + k] * (double)st->view[4 * k + 2];
        wv[r] = m;
    }
    return (double)d->nx[i] * wv[0] + (double)d->ny[i] * wv[1] + (double)d->nz[i] * wv[2];
}

/* want/mag/loose of every stage for vertices [0, n); 0, or -1 if the oracle rejects a stage */
static int compute_expect(const tg_state *st, const vdata *d, size_t n, expect *e)
{
    for (unsigned s = 0; s < st->stage_count; s++) {
        tg_state src = *st, refl = *st;
        double sz = 0.0;
        int sphere = stage_sphere(st, s, &sz);
        int legacy = st->api == TG_API_D3D &&
                     TG_TCI_SOURCE(st->stage[s].texcoord_index) == TG_TCI_LEGACY_SDK_SPHEREMAP;
        if (st->api == TG_API_D3D) {
            src.stage[s].ttff = TG_TTFF_DISABLE;
            refl.stage[s].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            refl.stage[s].ttff = TG_TTFF_DISABLE;
        } else {
            tu_identity(src.stage[s].texture);
            for (int c = 0; c < 3; c++)
                refl.stage[s].gl_texgen[c] = TG_GL_REFLECTION_MAP;
            refl.stage[s].gl_texgen[3] = TG_GL_NONE;
            tu_identity(refl.stage[s].texture);
        }
        uint32_t set = stage_set(st, s);
        for (size_t i = 0; i < n; i++) {
            oracle_vertex v;
            ovtx(d, set, i, &v);
            double *w = e->want[s][i], sv[4];
            if (oracle_eval_stage(st, s, &v, w) != 0 || oracle_eval_stage(&src, s, &v, sv) != 0)
                return -1;
            if (legacy && w[0] == (double)OLD && w[1] == (double)OLD)
                w[2] = w[3] = (double)OLD; /* a skipped vertex: every component kept */
            double mag = 1.0;
            for (int c = 0; c < 4; c++) {
                if (isfinite(w[c]) && fabs(w[c]) > mag)
                    mag = fabs(w[c]);
                if (isfinite(sv[c]) && fabs(sv[c]) > mag)
                    mag = fabs(sv[c]);
            }
            e->mag[s][i] = mag;
            e->loose[s][i] = 0;
            if (sphere) {
                double R[4];
                if (oracle_eval_stage(&refl, s, &v, R) != 0)
                    return -1;
                double dd = sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - sz) * (R[2] - sz));
                if (!(dd >= NEAR_DIST))
                    e->loose[s][i] = 1;
            }
            if (legacy && !(fabs(sdk_nz(st, d, i)) >= LEGACY_EPS))
                e->loose[s][i] = 1;
        }
    }
    return 0;
}

static double bound_for(tg_tier t, tg_isa isa)
{
    if (t == TG_TIER_PRECISE)
        return 3e-7;
    if (t != TG_TIER_APPROX || isa == TG_ISA_SCALAR)
        return 1e-5;
    return isa == TG_ISA_AVX512 ? 1e-3 : 4e-3;
}

/* ---------------------------------------------------------------------------------------------
 * runs
 */

typedef struct res {
    float v[TG_MAX_STAGES][4][NMAX];
} res;

static float g_sb[2][TG_MAX_STAGES][4][NMAX + 2 * PAD];
static unsigned char g_ab[2][NMAX * AOUT_STRIDE];
static res g_res[4];

static void soa_fill(int w)
{
    float cf = canary_f();
    for (int s = 0; s < TG_MAX_STAGES; s++)
        for (int c = 0; c < 4; c++) {
            float *b = g_sb[w][s][c];
            for (size_t i = 0; i < NMAX + 2 * PAD; i++)
                b[i] = (i < PAD || i >= PAD + NMAX) ? cf : OLD;
        }
}

static void soa_out_at(int w, unsigned slot, uint32_t count, uint32_t flags, tg_soa_out *o)
{
    memset(o, 0, sizeof *o);
    for (uint32_t c = 0; c < count && c < 4; c++)
        o->c[c] = &g_sb[w][slot][c][PAD];
    o->count = count;
    o->flags = flags;
}

/* Checks that nothing outside [0, n) x count of slots 0..nst-1 changed and copies the outputs
 * into r. Returns the number of problems. */
static unsigned soa_collect(const ctx *cx, int w, unsigned nst, const uint32_t cnt[], size_t n,
                            res *r)
{
    unsigned bad = 0;
    for (unsigned s = 0; s < TG_MAX_STAGES; s++)
        for (uint32_t c = 0; c < 4; c++) {
            const float *b = g_sb[w][s][c];
            int written = s < nst && c < cnt[s];
            for (size_t i = 0; i < NMAX + 2 * PAD; i++) {
                int in_pad = i < PAD || i >= PAD + NMAX;
                uint32_t want = in_pad ? CANARY : fbits(OLD);
                if (!in_pad && written && i - PAD < n)
                    continue;
                if (fbits(b[i]) != want) {
                    if (!bad)
                        report(cx, "soa output slot %u component %u: float %ld (vertex index) "
                                   "written, 0x%08x (count %u)",
                               s, (unsigned)c, (long)i - PAD, (unsigned)fbits(b[i]),
                               s < nst ? (unsigned)cnt[s] : 0u);
                    bad++;
                    break;
                }
            }
            if (s < nst && c < cnt[s])
                memcpy(r->v[s][c], b + PAD, n * sizeof(float));
        }
    return bad;
}

static void aos_fill(int w)
{
    float cf = canary_f();
    for (size_t i = 0; i < NMAX; i++) {
        unsigned char *v = g_ab[w] + i * AOUT_STRIDE;
        for (int k = 0; k < 32; k++)
            memcpy(v + 4 * k, &(float){OLD}, sizeof(float));
        memcpy(v + AOUT_CANARY, &cf, sizeof cf);
    }
}

static void aos_out_at(int w, unsigned slot, uint32_t count, uint32_t flags, tg_aos_out *o)
{
    o->base = g_ab[w];
    o->offset = 16u * slot;
    o->stride = AOUT_STRIDE;
    o->count = count;
    o->flags = flags;
}

static unsigned aos_collect(const ctx *cx, int w, unsigned nst, const uint32_t cnt[], size_t n,
                            res *r)
{
    unsigned bad = 0;
    for (size_t i = 0; i < NMAX; i++) {
        const unsigned char *v = g_ab[w] + i * AOUT_STRIDE;
        float f;
        memcpy(&f, v + AOUT_CANARY, sizeof f);
        if (fbits(f) != CANARY && bad++ == 0)
            report(cx, "aos canary of vertex %zu overwritten: 0x%08x", i, (unsigned)fbits(f));
        for (unsigned s = 0; s < TG_MAX_STAGES; s++)
            for (uint32_t c = 0; c < 4; c++) {
                memcpy(&f, v + 16 * s + 4 * c, sizeof f);
                if (s < nst && c < cnt[s] && i < n) {
                    r->v[s][c][i] = f;
                } else if (fbits(f) != fbits(OLD) && bad++ == 0) {
                    report(cx, "aos output slot %u component %u of vertex %zu written: 0x%08x "
                               "(count %u)",
                           s, (unsigned)c, i, (unsigned)fbits(f), s < nst ? (unsigned)cnt[s] : 0u);
                }
            }
    }
    return bad;
}

static tg_plan *make_plan(const ctx *cx, const tg_state *st, tg_tier tier, tg_isa isa, int general)
{
    tg_state s = *st;
    s.tier = tier;
    tg_plan *p = NULL;
    tg_status rc = general ? tg_plan_create_general(&s, &p) : tg_plan_create(&s, &p);
    if (rc != TG_OK) {
        char why[256];
        tg_state_check(&s, why, sizeof why);
        report(cx, "tg_plan_create%s: %s (%s)", general ? "_general" : "", tg_status_str(rc), why);
        return NULL;
    }
    if (tg_plan_set_isa(p, isa) != TG_OK) {
        report(cx, "tg_plan_set_isa refused a supported ISA");
        tg_plan_destroy(p);
        return NULL;
    }
    return p;
}

/* the multi-stage plan over SoA into slots 0..nst-1 of buffer w; collects into r */
static int run_soa(const ctx *cx, const tg_plan *p, const tg_soa_in *in, unsigned nst,
                   const uint32_t cnt[], size_t n, int w, unsigned rot, res *r)
{
    tg_soa_out out[TG_MAX_STAGES];
    soa_fill(w);
    for (unsigned s = 0; s < nst; s++)
        soa_out_at(w, s, cnt[s], g_flag_rot[(s + rot) % 4], &out[s]);
    tg_status rc = tg_run_soa(p, in, out, n);
    if (rc != TG_OK) {
        report(cx, "tg_run_soa: %s", tg_status_str(rc));
        return -1;
    }
    return soa_collect(cx, w, nst, cnt, n, r) ? -1 : 0;
}

static int run_aos(const ctx *cx, const tg_plan *p, const tg_aos_in *in, unsigned nst,
                   const uint32_t cnt[], size_t n, int w, unsigned rot, res *r)
{
    tg_aos_out out[TG_MAX_STAGES];
    aos_fill(w);
    for (unsigned s = 0; s < nst; s++)
        aos_out_at(w, s, cnt[s], g_flag_rot[(s + rot) % 4], &out[s]);
    tg_status rc = tg_run_aos(p, in, out, n);
    if (rc != TG_OK) {
        report(cx, "tg_run_aos: %s", tg_status_str(rc));
        return -1;
    }
    return aos_collect(cx, w, nst, cnt, n, r) ? -1 : 0;
}

/* one-stage plans of each stage into slot s of buffer w (GL: set s passed as set 0) */
static int run_singles(const ctx *cx, const tg_state *st, tg_tier tier, tg_isa isa, int aos,
                       const tg_soa_in *in, const tg_aos_in *ain, const uint32_t cnt[], size_t n,
                       int w, unsigned rot, res *r)
{
    tg_soa_out so;
    tg_aos_out ao;
    if (aos)
        aos_fill(w);
    else
        soa_fill(w);
    for (unsigned s = 0; s < st->stage_count; s++) {
        tg_state one = *st;
        one.stage_count = 1;
        one.stage[0] = st->stage[s];
        tg_plan *p = make_plan(cx, &one, tier, isa, 0);
        if (!p)
            return -1;
        tg_status rc;
        if (aos) {
            tg_aos_in a1 = *ain;
            if (st->api == TG_API_GL) {
                a1.texcoord[0] = ain->texcoord[s];
                a1.texcoord_size[0] = ain->texcoord_size[s];
            }
            aos_out_at(w, s, cnt[s], g_flag_rot[(s + rot) % 4], &ao);
            rc = tg_run_aos(p, &a1, &ao, n);
        } else {
            tg_soa_in i1 = *in;
            if (st->api == TG_API_GL) {
                memcpy(i1.texcoord[0], in->texcoord[s], sizeof i1.texcoord[0]);
                i1.texcoord_size[0] = in->texcoord_size[s];
            }
            soa_out_at(w, s, cnt[s], g_flag_rot[(s + rot) % 4], &so);
            rc = tg_run_soa(p, &i1, &so, n);
        }
        tg_plan_destroy(p);
        if (rc != TG_OK) {
            report(cx, "single-stage run of stage %u: %s", s, tg_status_str(rc));
            return -1;
        }
    }
    unsigned bad = aos ? aos_collect(cx, w, st->stage_count, cnt, n, r)
                       : soa_collect(cx, w, st->stage_count, cnt, n, r);
    return bad ? -1 : 0;
}

/* ---------------------------------------------------------------------------------------------
 * comparisons
 */

static double g_max_ratio[4]; /* per tier: max err / bound against the oracle */
static char g_max_where[4][1200];

static unsigned long cmp_oracle(const ctx *cx, const tg_state *st, const uint32_t cnt[],
                                const res *r, size_t n, const expect *e)
{
    unsigned long bad = 0;
    const double bound = bound_for(cx->tier, cx->isa);
    for (unsigned s = 0; s < st->stage_count; s++)
        for (size_t i = 0; i < n; i++) {
            if (e->loose[s][i])
                continue;
            for (uint32_t c = 0; c < cnt[s]; c++) {
                double got = (double)r->v[s][c][i], want = e->want[s][i][c];
                double err = tu_abs_err(got, want) / e->mag[s][i];
                if (err / bound > g_max_ratio[cx->tier]) {
                    g_max_ratio[cx->tier] = err / bound;
                    snprintf(g_max_where[cx->tier], sizeof g_max_where[0],
                             "%s isa %s %s stage %u vertex %zu comp %u: %s", cx->test,
                             tg_isa_name(cx->isa), cx->path, s, i, (unsigned)c, cx->state);
                }
                if (!(err <= bound)) {
                    if (bad++ < 3)
                        report(cx,
                               "stage %u vertex %zu component %u: got %.9g, oracle %.9g "
                               "(scaled error %.3g > %.3g)",
                               s, i, (unsigned)c, got, want, err, bound);
                }
            }
        }
    return bad;
}

/* bitwise over the stored components; two NaNs count as equal (their sign and payload are
 * unspecified), counted in *nan_only; zero_ok: stages whose zeros may differ in sign */
static unsigned long cmp_bits(const ctx *cx, const char *what, const res *a, const res *b,
                              unsigned nst, const uint32_t cnt[], size_t n, unsigned long *nan_only,
                              unsigned zero_ok)
{
    unsigned long bad = 0;
    for (unsigned s = 0; s < nst; s++)
        for (uint32_t c = 0; c < cnt[s]; c++)
            for (size_t i = 0; i < n; i++) {
                float x = a->v[s][c][i], y = b->v[s][c][i];
                if (fbits(x) == fbits(y))
                    continue;
                if (isnan(x) && isnan(y)) {
                    if (nan_only)
                        (*nan_only)++;
                    continue;
                }
                if (((zero_ok >> s) & 1u) && x == 0.0f && y == 0.0f)
                    continue;
                if (bad++ < 3)
                    report(cx, "%s: stage %u vertex %zu component %u: 0x%08x (%.9g) vs 0x%08x "
                               "(%.9g)",
                           what, s, i, (unsigned)c, (unsigned)fbits(x), (double)x,
                           (unsigned)fbits(y), (double)y);
            }
    return bad;
}

static unsigned long cmp_tol(const ctx *cx, const char *what, const res *a, const res *b,
                             unsigned nst, const uint32_t cnt[], size_t n, const expect *e,
                             double bound)
{
    unsigned long bad = 0;
    for (unsigned s = 0; s < nst; s++)
        for (size_t i = 0; i < n; i++) {
            if (e->loose[s][i])
                continue;
            for (uint32_t c = 0; c < cnt[s]; c++) {
                double x = (double)a->v[s][c][i], y = (double)b->v[s][c][i];
                double mag = fmax(1.0, fmax(isfinite(x) ? fabs(x) : 0.0,
                                            isfinite(y) ? fabs(y) : 0.0));
                mag = fmax(mag, e->mag[s][i]);
                double err = tu_abs_err(x, y) / mag;
                if (!(err <= bound) && bad++ < 3)
                    report(cx, "%s: stage %u vertex %zu component %u: %.9g vs %.9g (scaled "
                               "difference %.3g > %.3g)",
                           what, s, i, (unsigned)c, x, y, err, bound);
            }
        }
    return bad;
}

/* ---------------------------------------------------------------------------------------------
 * 1. every D3D source on every stage index
 */

typedef struct target {
    uint32_t tci;
    int variant; /* reflect: 0 local, 1 non-local; spheremap: 0 LH, 1 GL verbatim */
    const char *name;
} target;

static const target g_targets[] = {
    {TG_TCI_PASSTHRU, 0, "passthru"},
    {TG_TCI_CAMERASPACENORMAL, 0, "normal"},
    {TG_TCI_CAMERASPACEPOSITION, 0, "position"},
    {TG_TCI_CAMERASPACEREFLECTIONVECTOR, 0, "reflect local"},
    {TG_TCI_CAMERASPACEREFLECTIONVECTOR, 1, "reflect non-local"},
    {TG_TCI_SPHEREMAP, 0, "spheremap lh"},
    {TG_TCI_SPHEREMAP, 1, "spheremap glverbatim"},
    {TG_TCI_SDK_SPHEREMAP, 0, "sdk"},
};

static const uint32_t g_ttff5[5] = {TG_TTFF_DISABLE, TG_TTFF_COUNT2, TG_TTFF_COUNT3,
                                    TG_TTFF_COUNT4, TG_TTFF_COUNT3 | TG_TTFF_PROJECTED};

typedef struct run_stats {
    unsigned long configs, runs, skipped_isas;
} run_stats;

/* every ISA and tier, SoA and AoS, against the oracle */
static void check_against_oracle(ctx *cx, const tg_state *st, const uint32_t cnt[],
                                 unsigned long config, run_stats *rs)
{
    tg_soa_in in;
    tg_aos_in ain;
    soa_in_of(&g_d, &in);
    aos_in_of(&g_d, g_ain, &ain);
    size_t nmax = 0;
    for (int k = 0; k < 4; k++) {
        size_t n = g_ns[(config + 2u * (unsigned)k) % NNS];
        nmax = n > nmax ? n : nmax;
    }
    describe_state(st, &g_d, cnt, cx->state, sizeof cx->state);
    cx->isa = TG_ISA_SCALAR, cx->tier = TG_TIER_EXACT, cx->path = "oracle", cx->n = nmax;
    if (compute_expect(st, &g_d, nmax, &g_exp) != 0) {
        report(cx, "the oracle rejects the state");
        return;
    }
    rs->configs++;
    for (int k = 0; k < 4; k++) {
        tg_isa isa = g_isas[k];
        if (!tg_isa_supported(isa)) {
            rs->skipped_isas++;
            continue;
        }
        size_t n = g_ns[(config + 2u * (unsigned)k) % NNS];
        const tg_tier tiers[4] = {TG_TIER_EXACT, TG_TIER_FAST, TG_TIER_APPROX, TG_TIER_PRECISE};
        for (int t = 0; t < 4; t++) {
            cx->isa = isa, cx->tier = tiers[t], cx->n = n, cx->path = "plan";
            tg_plan *p = make_plan(cx, st, tiers[t], isa, 0);
            if (!p)
                continue;
            unsigned rot = (unsigned)(config + (unsigned)k);
            cx->path = "soa";
            int ok_s = run_soa(cx, p, &in, st->stage_count, cnt, n, 0, rot, &g_res[0]) == 0;
            if (ok_s)
                cmp_oracle(cx, st, cnt, &g_res[0], n, &g_exp);
            cx->path = "aos";
            int ok_a = run_aos(cx, p, &ain, st->stage_count, cnt, n, 0, rot + 1, &g_res[1]) == 0;
            if (ok_a)
                cmp_oracle(cx, st, cnt, &g_res[1], n, &g_exp);
            if (ok_s && ok_a && (tiers[t] == TG_TIER_EXACT || tiers[t] == TG_TIER_PRECISE)) {
                cx->path = "soa vs aos";
                cmp_bits(cx, "aos differs from soa (same plan)", &g_res[1], &g_res[0],
                         st->stage_count, cnt, n, NULL, 0);
            }
            rs->runs += 2;
            tg_plan_destroy(p);
        }
    }
}

static void print_max(const char *test)
{
    for (int t = 0; t < 4; t++)
        if (g_max_ratio[t] > 0.0) {
            fprintf(stderr, "[%s] tier %s: max error / bound vs oracle %.3f\n", test,
                    ic_tier_name((tg_tier)t), g_max_ratio[t]);
            if (g_verbose)
                fprintf(stderr, "    at %s\n", g_max_where[t]);
        }
    memset(g_max_ratio, 0, sizeof g_max_ratio);
}

static void test_d3d_sources(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "d3d_sources";
    for (int k = 0; k < 4; k++)
        (void)skip_isa(g_isas[k], cx.test);
    run_stats rs = {0, 0, 0};
    unsigned long config = 0;
    for (size_t ti = 0; ti < sizeof g_targets / sizeof g_targets[0]; ti++) {
        const target *tg = &g_targets[ti];
        const int sdk = tg->tci == TG_TCI_SDK_SPHEREMAP;
        /* PASSTHRU: sets 0..7 x sizes 0..4, then sets 8 and 0xFFFF (missing) */
        const unsigned nvar = tg->tci == TG_TCI_PASSTHRU ? 8u * 5u + 2u : 1u;
        for (unsigned si = 0; si < TG_MAX_STAGES; si++)
            for (unsigned var = 0; var < nvar; var++)
                for (unsigned tt = 0; tt < (sdk ? 1u : 5u); tt++, config++) {
                    tu_rng r;
                    tu_rng_init(&r, tu_seed() ^ (UINT64_C(0x9E3779B97F4A7C15) * (config + 1)));
                    uint32_t blend = sdk ? 0u : (uint32_t)(tu_next(&r) % 6);
                    blend = blend > 3 ? 0 : blend; /* half the states without blending */
                    tg_state st;
                    d3d_device(&r, &st, blend);
                    if (tg->tci == TG_TCI_CAMERASPACEREFLECTIONVECTOR && tg->variant) {
                        st.local_viewer = 0;
                        st.nonlocal = (config & 1) ? TG_NONLOCAL_DOC_FORMULA
                                                   : TG_NONLOCAL_VIEWER_MINUS_Z;
                    }
                    if (tg->tci == TG_TCI_SPHEREMAP) {
                        st.spheremap =
                            tg->variant ? TG_SPHEREMAP_GL_VERBATIM : TG_SPHEREMAP_LH_MIRROR;
                        st.local_viewer = (int)((si + tt) & 1);
                        st.nonlocal = (config & 2) ? TG_NONLOCAL_DOC_FORMULA
                                                   : TG_NONLOCAL_VIEWER_MINUS_Z;
                    }
                    gen_data(&r, &g_d, blend, 0);
                    random_sizes(&r, &g_d);
                    uint32_t set = 0;
                    if (tg->tci == TG_TCI_PASSTHRU) {
                        if (var < 40) {
                            set = var / 5;
                            g_d.size[set] = var % 5;
                        } else {
                            set = var == 40 ? 8u : 0xFFFFu;
                        }
                    } else {
                        set = (uint32_t)(tu_next(&r) % 8);
                    }
                    st.stage_count = si + 1;
                    uint32_t cnt[TG_MAX_STAGES];
                    for (unsigned s = 0; s < si; s++) {
                        random_d3d_stage(&r, &st, s, &g_d);
                        uint32_t mc = min_count(&st, s);
                        cnt[s] = mc + (uint32_t)(tu_next(&r) % (5 - mc));
                    }
                    d3d_stage(&r, &st, si, tg->tci, set, sdk ? TG_TTFF_DISABLE : g_ttff5[tt],
                              &g_d);
                    cnt[si] = sdk ? 2u + si % 3u : 1u + (uint32_t)(config % 4);
                    if (tu_next(&r) & 1)
                        poison_unused(&st);
                    check_against_oracle(&cx, &st, cnt, config, &rs);
                }
    }
    fprintf(stderr,
            "[%s] %lu states (every source x stage index 0..7 x ttff, passthru x set x size), "
            "%lu runs, %lu ISA runs skipped, %lu failures\n",
            cx.test, rs.configs, rs.runs, rs.skipped_isas, g_failures);
    print_max(cx.test);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 2. GL units
 */

static void test_gl_units(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "gl_units";
    for (int k = 0; k < 4; k++)
        (void)skip_isa(g_isas[k], cx.test);
    run_stats rs = {0, 0, 0};
    unsigned long config = 0;
    const unsigned per_count = 30; /* the first 6 rotate every mode through every coordinate */
    for (unsigned nu = 1; nu <= TG_MAX_STAGES; nu++)
        for (unsigned k = 0; k < per_count; k++, config++) {
            tu_rng r;
            tu_rng_init(&r, tu_seed() ^ (UINT64_C(0xD1B54A32D192ED03) * (config + 1)));
            tg_state st;
            gl_device(&r, &st, (unsigned)(config % 3));
            gen_data(&r, &g_d, 0, 0);
            random_sizes(&r, &g_d);
            st.stage_count = nu;
            uint32_t cnt[TG_MAX_STAGES];
            for (unsigned u = 0; u < nu; u++) {
                if (k < 6) {
                    uint32_t modes[4];
                    for (int c = 0; c < 4; c++)
                        modes[c] = gl_mode_at(c, k + u + (unsigned)c);
                    gl_unit(&r, &st, u, modes);
                } else {
                    random_gl_unit(&r, &st, u);
                }
                cnt[u] = 1u + (uint32_t)((k + u) % 4);
            }
            if (tu_next(&r) & 1)
                poison_unused(&st);
            check_against_oracle(&cx, &st, cnt, config, &rs);
        }
    fprintf(stderr, "[%s] %lu states (1..8 units), %lu runs, %lu ISA runs skipped, %lu failures\n",
            cx.test, rs.configs, rs.runs, rs.skipped_isas, g_failures);
    print_max(cx.test);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 3. multi-stage = single-stage, stage by stage; general = minimal
 */

/* a random D3D or GL state of nst stages, with its output counts; data in g_d */
static void random_multi(tu_rng *r, int gl, unsigned nst, tg_state *st, uint32_t cnt[],
                         unsigned hard_every)
{
    if (gl) {
        gl_device(r, st, (unsigned)(tu_next(r) % 3));
        gen_data(r, &g_d, 0, hard_every);
    } else {
        uint32_t blend = (uint32_t)(tu_next(r) % 6);
        blend = blend > 3 ? 0 : blend;
        d3d_device(r, st, blend);
        st->local_viewer = (int)(tu_next(r) & 1);
        st->nonlocal = (tg_nonlocal_policy)(tu_next(r) % 3);
        st->spheremap = (tg_spheremap_policy)(tu_next(r) & 1);
        gen_data(r, &g_d, blend, hard_every);
    }
    random_sizes(r, &g_d);
    st->stage_count = nst;
    for (unsigned s = 0; s < nst; s++) {
        if (gl)
            random_gl_unit(r, st, s);
        else
            random_d3d_stage(r, st, s, &g_d);
        uint32_t mc = min_count(st, s);
        cnt[s] = mc + (uint32_t)(tu_next(r) % (5 - mc));
    }
}

/* stages whose zeros may differ in sign between the general and the minimal plan: an identity
 * texture matrix the minimal plan skips (GL; D3D COUNT4) */
static unsigned zero_sign_stages(const tg_state *st)
{
    unsigned m = 0;
    float id[16];
    tu_identity(id);
    for (unsigned s = 0; s < st->stage_count; s++) {
        const tg_stage_state *ss = &st->stage[s];
        if (memcmp(ss->texture, id, sizeof id) != 0)
            continue;
        if (st->api == TG_API_GL || (ss->ttff & ~(uint32_t)TG_TTFF_PROJECTED) == TG_TTFF_COUNT4)
            m |= 1u << s;
    }
    return m;
}

static void test_multi_vs_single(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "multi_vs_single";
    for (int k = 0; k < 4; k++)
        (void)skip_isa(g_isas[k], cx.test);
    unsigned long states = 0, runs = 0, general_runs = 0;
    const unsigned nstates = 210;
    for (unsigned k = 0; k < nstates; k++) {
        tu_rng r;
        tu_rng_init(&r, tu_seed() ^ (UINT64_C(0xA0761D6478BD642F) * (k + 1)));
        const int gl = k % 3 == 2;
        const unsigned nst = 2u + k % 7u;
        tg_state st;
        uint32_t cnt[TG_MAX_STAGES];
        random_multi(&r, gl, nst, &st, cnt, 0);
        if (k & 1)
            poison_unused(&st);
        describe_state(&st, &g_d, cnt, cx.state, sizeof cx.state);
        size_t n = g_ns[1 + k % (NNS - 1)];
        cx.n = n, cx.isa = TG_ISA_SCALAR, cx.tier = TG_TIER_EXACT, cx.path = "oracle";
        if (compute_expect(&st, &g_d, n, &g_exp) != 0) {
            report(&cx, "the oracle rejects the state");
            continue;
        }
        states++;
        tg_soa_in in;
        tg_aos_in ain;
        soa_in_of(&g_d, &in);
        aos_in_of(&g_d, g_ain, &ain);
        for (int ik = 0; ik < 4; ik++) {
            tg_isa isa = g_isas[ik];
            if (!tg_isa_supported(isa))
                continue;
            for (int t = 0; t < 4; t++) {
                tg_tier tier = (tg_tier)t;
                cx.isa = isa, cx.tier = tier, cx.path = "plan";
                tg_plan *p = make_plan(&cx, &st, tier, isa, 0);
                if (!p)
                    continue;
                for (int aos = 0; aos < 2; aos++) {
                    cx.path = aos ? "aos multi" : "soa multi";
                    unsigned rot = k + (unsigned)t;
                    int okm = aos ? run_aos(&cx, p, &ain, nst, cnt, n, 0, rot, &g_res[0])
                                  : run_soa(&cx, p, &in, nst, cnt, n, 0, rot, &g_res[0]);
                    if (okm == 0)
                        cmp_oracle(&cx, &st, cnt, &g_res[0], n, &g_exp);
                    cx.path = aos ? "aos single" : "soa single";
                    int oks = run_singles(&cx, &st, tier, isa, aos, &in, &ain, cnt, n, 1,
                                          rot + 1, &g_res[1]);
                    runs += 1 + nst;
                    if (okm || oks)
                        continue;
                    cx.path = aos ? "aos multi vs single" : "soa multi vs single";
                    if (tier == TG_TIER_EXACT || tier == TG_TIER_PRECISE)
                        cmp_bits(&cx, "multi-stage plan differs from the one-stage plan",
                                 &g_res[0], &g_res[1], nst, cnt, n, NULL, 0);
                    else
                        cmp_tol(&cx, "multi-stage plan vs the one-stage plan", &g_res[0],
                                &g_res[1], nst, cnt, n, &g_exp, 2.0 * bound_for(tier, isa));
                }
                tg_plan_destroy(p);
            }
            /* the general pipeline of the same multi-stage state, exact tier */
            cx.tier = TG_TIER_EXACT, cx.path = "general";
            tg_plan *pm = make_plan(&cx, &st, TG_TIER_EXACT, isa, 0);
            tg_plan *pg = make_plan(&cx, &st, TG_TIER_EXACT, isa, 1);
            if (pm && pg) {
                unsigned zm = zero_sign_stages(&st);
                for (int aos = 0; aos < 2; aos++) {
                    cx.path = aos ? "aos general vs minimal" : "soa general vs minimal";
                    int a = aos ? run_aos(&cx, pm, &ain, nst, cnt, n, 0, k, &g_res[0])
                                : run_soa(&cx, pm, &in, nst, cnt, n, 0, k, &g_res[0]);
                    int b = aos ? run_aos(&cx, pg, &ain, nst, cnt, n, 1, k, &g_res[1])
                                : run_soa(&cx, pg, &in, nst, cnt, n, 1, k, &g_res[1]);
                    general_runs += 2;
                    if (a == 0 && b == 0)
                        cmp_bits(&cx, "tg_plan_create_general differs from tg_plan_create",
                                 &g_res[1], &g_res[0], nst, cnt, n, NULL, zm);
                }
            }
            tg_plan_destroy(pm);
            tg_plan_destroy(pg);
        }
    }
    fprintf(stderr,
            "[%s] %lu states (2..8 stages, D3D and GL) x every ISA x 4 tiers: %lu plan runs, "
            "%lu general-vs-minimal runs, %lu failures\n",
            cx.test, states, runs, general_runs, g_failures);
    print_max(cx.test);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 4. exact tier bit-identical across ISAs, hard inputs
 */

static void test_exact_across_isas(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "exact_across_isas";
    for (int k = 0; k < 4; k++)
        (void)skip_isa(g_isas[k], cx.test);
    unsigned long states = 0, compared = 0, nan_only = 0;
    const unsigned nstates = 180;
    for (unsigned k = 0; k < nstates; k++) {
        tu_rng r;
        tu_rng_init(&r, tu_seed() ^ (UINT64_C(0xE7037ED1A0B428DB) * (k + 1)));
        const int gl = k % 3 == 1;
        const unsigned nst = 2u + k % 7u;
        tg_state st;
        uint32_t cnt[TG_MAX_STAGES];
        random_multi(&r, gl, nst, &st, cnt, 6);
        describe_state(&st, &g_d, cnt, cx.state, sizeof cx.state);
        size_t n = (k & 1) ? 300 : 129;
        cx.n = n;
        tg_soa_in in;
        tg_aos_in ain;
        soa_in_of(&g_d, &in);
        aos_in_of(&g_d, g_ain, &ain);
        cx.isa = TG_ISA_SCALAR, cx.tier = TG_TIER_EXACT, cx.path = "scalar";
        tg_plan *ref = make_plan(&cx, &st, TG_TIER_EXACT, TG_ISA_SCALAR, 0);
        if (!ref)
            continue;
        states++;
        int ok_ref = run_soa(&cx, ref, &in, nst, cnt, n, 1, k, &g_res[2]) == 0;
        ok_ref &= run_aos(&cx, ref, &ain, nst, cnt, n, 1, k, &g_res[3]) == 0;
        tg_plan_destroy(ref);
        if (!ok_ref)
            continue;
        cx.path = "scalar soa vs aos";
        cmp_bits(&cx, "scalar aos differs from scalar soa", &g_res[3], &g_res[2], nst, cnt, n,
                 &nan_only, 0);
        for (int ik = 1; ik < 4; ik++) {
            tg_isa isa = g_isas[ik];
            if (!tg_isa_supported(isa))
                continue;
            cx.isa = isa, cx.path = "plan";
            tg_plan *p = make_plan(&cx, &st, TG_TIER_EXACT, isa, 0);
            if (!p)
                continue;
            cx.path = "soa";
            if (run_soa(&cx, p, &in, nst, cnt, n, 0, k + (unsigned)ik, &g_res[0]) == 0)
                cmp_bits(&cx, "differs from scalar", &g_res[0], &g_res[2], nst, cnt, n,
                         &nan_only, 0);
            cx.path = "aos";
            if (run_aos(&cx, p, &ain, nst, cnt, n, 0, k + (unsigned)ik, &g_res[1]) == 0)
                cmp_bits(&cx, "differs from scalar", &g_res[1], &g_res[3], nst, cnt, n,
                         &nan_only, 0);
            compared += 2;
            tg_plan_destroy(p);
        }
    }
    fprintf(stderr,
            "[%s] %lu states (2..8 stages, 1 vertex in 6 hard), %lu SIMD runs compared with "
            "scalar, %lu NaN outputs differing in sign/payload only (tolerated), %lu failures\n",
            cx.test, states, compared, nan_only, g_failures);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 5. validation
 */

#define VN 64 /* vertices of the validation runs */

static float g_pool[40][VN]; /* inputs: x y z nx ny nz w0..2, sets 0..7 x 4 at 9 + 4 s */

static void pool_fill(void)
{
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x5EEDu);
    for (int k = 0; k < 40; k++)
        for (int i = 0; i < VN; i++)
            g_pool[k][i] = (float)tu_uniform(&r, -1.0, 1.0);
    for (int i = 0; i < VN; i++)
        for (int k = 0; k < 3; k++)
            g_pool[6 + k][i] = 0.2f;
}

static void pool_in(tg_soa_in *in, uint32_t size)
{
    memset(in, 0, sizeof *in);
    in->x = g_pool[0], in->y = g_pool[1], in->z = g_pool[2];
    in->nx = g_pool[3], in->ny = g_pool[4], in->nz = g_pool[5];
    for (int k = 0; k < 3; k++)
        in->weight[k] = g_pool[6 + k];
    for (int s = 0; s < TG_MAX_SETS; s++) {
        in->texcoord_size[s] = size;
        for (uint32_t c = 0; c < size; c++)
            in->texcoord[s][c] = g_pool[9 + 4 * s + (int)c];
    }
}

static float g_vo[TG_MAX_STAGES][4][VN]; /* validation outputs */

static void vo_fill(void)
{
    for (int s = 0; s < TG_MAX_STAGES; s++)
        for (int c = 0; c < 4; c++)
            for (int i = 0; i < VN; i++)
                g_vo[s][c][i] = canary_f();
}

static int vo_untouched(void)
{
    for (int s = 0; s < TG_MAX_STAGES; s++)
        for (int c = 0; c < 4; c++)
            for (int i = 0; i < VN; i++)
                if (fbits(g_vo[s][c][i]) != CANARY)
                    return 0;
    return 1;
}

static void vo_outs(tg_soa_out out[], unsigned nst, uint32_t count)
{
    for (unsigned s = 0; s < nst; s++) {
        memset(&out[s], 0, sizeof out[s]);
        for (uint32_t c = 0; c < count; c++)
            out[s].c[c] = g_vo[s][c];
        out[s].count = count;
    }
}

static float g_pool_copy[40][VN];

/* a run that must fail with `want`, writing nothing (outputs and inputs unchanged) */
static void expect_soa_error(const ctx *cx, const char *what, const tg_state *st,
                             const tg_soa_in *in, const tg_soa_out *out, size_t n, tg_status want)
{
    tg_plan *p = NULL;
    tg_status rc = tg_plan_create(st, &p);
    if (rc != TG_OK) {
        report(cx, "%s: tg_plan_create: %s", what, tg_status_str(rc));
        return;
    }
    for (int k = 0; k < 4; k++) {
        if (!tg_isa_supported(g_isas[k]))
            continue;
        assert_int_equal(tg_plan_set_isa(p, g_isas[k]), TG_OK);
        memcpy(g_pool_copy, g_pool, sizeof g_pool);
        rc = tg_run_soa(p, in, out, n);
        if (rc != want)
            report(cx, "%s (isa %s): tg_run_soa returned %s, expected %s", what,
                   tg_isa_name(g_isas[k]), tg_status_str(rc), tg_status_str(want));
        if (want != TG_OK && !vo_untouched())
            report(cx, "%s (isa %s): an output was written on error", what,
                   tg_isa_name(g_isas[k]));
        if (want != TG_OK && memcmp(g_pool_copy, g_pool, sizeof g_pool) != 0) {
            report(cx, "%s (isa %s): an input was written on error", what,
                   tg_isa_name(g_isas[k]));
            memcpy(g_pool, g_pool_copy, sizeof g_pool);
        }
        if (want == TG_OK) /* the pool was written on purpose: restore it */
            memcpy(g_pool, g_pool_copy, sizeof g_pool);
    }
    tg_plan_destroy(p);
}

static void d3d3(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage_count = 3;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st->stage[1].texcoord_index = TG_TCI_PASSTHRU | 2u;
    st->stage[2].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->stage[2].ttff = TG_TTFF_COUNT2;
}

static void validation_soa(ctx *cx)
{
    tg_state st;
    tg_soa_in in;
    tg_soa_out out[TG_MAX_STAGES];
    d3d3(&st);
    pool_in(&in, 2);
    describe_state(&st, &g_d, NULL, cx->state, sizeof cx->state);
    cx->path = "soa", cx->n = VN;

    /* the accepted neighbour */
    vo_fill(), vo_outs(out, 3, 3);
    expect_soa_error(cx, "disjoint outputs", &st, &in, out, VN, TG_OK);
    /* out[1] over out[0], whole and by one float */
    vo_fill(), vo_outs(out, 3, 3);
    out[1].c[2] = g_vo[0][1];
    expect_soa_error(cx, "out[1].c[2] == out[0].c[1]", &st, &in, out, VN, TG_ERR_OVERLAP);
    vo_fill(), vo_outs(out, 3, 3);
    out[2].c[0] = g_vo[0][2] + (VN - 1);
    expect_soa_error(cx, "out[2].c[0] meets the last float of out[0].c[2]", &st, &in, out, VN,
                     TG_ERR_OVERLAP);
    {
        /* out[2].c[0] starts right after out[0].c[1] ends: adjacent, disjoint */
        float *flat = &g_vo[0][0][0];
        vo_fill(), vo_outs(out, 3, 3);
        out[0].c[2] = NULL;
        out[0].count = 2;
        out[2].c[0] = flat + VN + (VN - 1);
        expect_soa_error(cx, "adjacent outputs", &st, &in, out, VN - 1, TG_OK);
        vo_fill();
        out[2].c[0] = flat + VN + (VN - 2); /* one float shared */
        expect_soa_error(cx, "out[2].c[0] over the last float of out[0].c[1]", &st, &in, out,
                         VN - 1, TG_ERR_OVERLAP);
    }
    /* out[0] (stage 0 reads normals only) over stage 1's texcoord set 2 */
    vo_fill(), vo_outs(out, 3, 3);
    out[0].c[1] = (float *)(uintptr_t)in.texcoord[2][1];
    expect_soa_error(cx, "out[0].c[1] over stage 1's texcoord set 2", &st, &in, out, VN,
                     TG_ERR_OVERLAP);
    vo_fill(), vo_outs(out, 3, 3);
    out[0].c[0] = (float *)(uintptr_t)(in.texcoord[2][0] + (VN - 1));
    expect_soa_error(cx, "out[0].c[0] over the last float of stage 1's set 2", &st, &in, out, VN,
                     TG_ERR_OVERLAP);
    /* out[1] over the position, which only stage 2 (local reflection) reads */
    vo_fill(), vo_outs(out, 3, 3);
    out[1].c[0] = (float *)(uintptr_t)in.y;
    expect_soa_error(cx, "out[1].c[0] over y (read by stage 2 only)", &st, &in, out, VN,
                     TG_ERR_OVERLAP);
    /* over a set no stage reads: accepted */
    vo_fill(), vo_outs(out, 3, 3);
    out[0].c[0] = (float *)(uintptr_t)in.texcoord[5][0];
    expect_soa_error(cx, "out[0].c[0] over set 5, which no stage reads", &st, &in, out, VN, TG_OK);
    /* NULL outputs */
    vo_fill(), vo_outs(out, 3, 3);
    out[1].c[0] = NULL;
    expect_soa_error(cx, "out[1].c[0] NULL", &st, &in, out, VN, TG_ERR_NULL);
    vo_fill(), vo_outs(out, 3, 3);
    out[2].c[2] = NULL;
    expect_soa_error(cx, "out[2].c[2] NULL", &st, &in, out, VN, TG_ERR_NULL);
    vo_fill();
    expect_soa_error(cx, "out NULL", &st, &in, NULL, VN, TG_ERR_NULL);
    /* counts */
    vo_fill(), vo_outs(out, 3, 3);
    out[2].count = 0;
    expect_soa_error(cx, "out[2].count 0", &st, &in, out, VN, TG_ERR_COMPONENTS);
    vo_fill(), vo_outs(out, 3, 3);
    out[1].count = 5;
    expect_soa_error(cx, "out[1].count 5", &st, &in, out, VN, TG_ERR_COMPONENTS);
    {
        tg_state s2 = st;
        s2.stage[1].texcoord_index = TG_TCI_SDK_SPHEREMAP;
        vo_fill(), vo_outs(out, 3, 3);
        out[1].count = 1;
        expect_soa_error(cx, "SDK stage 1 with out[1].count 1", &s2, &in, out, VN,
                         TG_ERR_COMPONENTS);
    }
    /* bad output flags on stage 2 */
    vo_fill(), vo_outs(out, 3, 3);
    out[2].flags = 1u << 7;
    expect_soa_error(cx, "out[2].flags unknown bit", &st, &in, out, VN, TG_ERR_ENUM);
    /* missing texcoord pointer of the set the PASSTHRU stage reads */
    {
        tg_soa_in i2 = in;
        i2.texcoord[2][1] = NULL;
        vo_fill(), vo_outs(out, 3, 3);
        expect_soa_error(cx, "set 2 component 1 NULL (stage 1 PASSTHRU reads it)", &st, &i2, out,
                         VN, TG_ERR_MISSING_STREAM);
        i2 = in;
        i2.texcoord_size[2] = 5;
        vo_fill(), vo_outs(out, 3, 3);
        expect_soa_error(cx, "texcoord_size[2] 5", &st, &i2, out, VN, TG_ERR_COMPONENTS);
        /* a set no stage reads may be missing */
        i2 = in;
        i2.texcoord[4][0] = NULL;
        vo_fill(), vo_outs(out, 3, 3);
        expect_soa_error(cx, "set 4 NULL, no stage reads it", &st, &i2, out, VN, TG_OK);
        /* the position, read by stage 2 only */
        i2 = in;
        i2.z = NULL;
        vo_fill(), vo_outs(out, 3, 3);
        expect_soa_error(cx, "z NULL (stage 2 reads it)", &st, &i2, out, VN,
                         TG_ERR_MISSING_STREAM);
    }
    /* GL: unit 2 reads set 2 where a coordinate has no texgen */
    {
        tg_state g;
        tg_state_init_gl(&g);
        g.stage_count = 3;
        for (int u = 0; u < 3; u++)
            for (int c = 0; c < 4; c++)
                g.stage[u].gl_texgen[c] = TG_GL_OBJECT_LINEAR;
        g.stage[2].gl_texgen[1] = TG_GL_NONE;
        tg_soa_in i2 = in;
        i2.texcoord[2][1] = NULL;
        describe_state(&g, &g_d, NULL, cx->state, sizeof cx->state);
        vo_fill(), vo_outs(out, 3, 4);
        expect_soa_error(cx, "gl: set 2 component 1 NULL (unit 2's T has no texgen)", &g, &i2,
                         out, VN, TG_ERR_MISSING_STREAM);
        i2 = in;
        i2.texcoord[1][0] = NULL; /* unit 1 has texgen everywhere */
        vo_fill(), vo_outs(out, 3, 4);
        expect_soa_error(cx, "gl: set 1 NULL (unit 1 does not read it)", &g, &i2, out, VN, TG_OK);
        vo_fill(), vo_outs(out, 3, 4);
        out[0].c[3] = (float *)(uintptr_t)in.texcoord[2][0];
        expect_soa_error(cx, "gl: out[0].c[3] over set 2 (unit 2 reads it)", &g, &in, out, VN,
                         TG_ERR_OVERLAP);
    }
}

/* the oracle's verdict on a whole state: stage_count in range and every stage below it valid */
static int oracle_state_valid(const tg_state *st)
{
    int valid = st->stage_count >= 1 && st->stage_count <= TG_MAX_STAGES;
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.nz = 1.0, v.z = 0.5;
    for (unsigned s = 0; valid && s < st->stage_count; s++) {
        double o[4];
        valid = oracle_eval_stage(st, s, &v, o) == 0;
    }
    return valid;
}

static unsigned g_ttff_note;

static void check_state_error(const ctx *cx, const char *what, const tg_state *st,
                              tg_status want, const char *prefix, const char *contains)
{
    char why[256];
    tg_plan *p = (tg_plan *)(uintptr_t)1;
    tg_status rc = tg_plan_create(st, &p);
    tg_status rc2 = tg_state_check(st, why, sizeof why);
    tg_plan *pg = (tg_plan *)(uintptr_t)1;
    tg_status rc3 = tg_plan_create_general(st, &pg);
    if (rc != want || rc2 != want || rc3 != want)
        report(cx, "%s: tg_plan_create %s, tg_state_check %s, general %s; expected %s (\"%s\")",
               what, tg_status_str(rc), tg_status_str(rc2), tg_status_str(rc3),
               tg_status_str(want), why);
    if (want != TG_OK && (p != NULL || pg != NULL))
        report(cx, "%s: *plan not set to NULL on error", what);
    if (rc == TG_OK && p != (tg_plan *)(uintptr_t)1)
        tg_plan_destroy(p);
    if (rc3 == TG_OK && pg != (tg_plan *)(uintptr_t)1)
        tg_plan_destroy(pg);
    if (prefix && strncmp(why, prefix, strlen(prefix)) != 0)
        report(cx, "%s: reason \"%s\" does not start with \"%s\"", what, why, prefix);
    if (contains && !strstr(why, contains))
        report(cx, "%s: reason \"%s\" does not name \"%s\"", what, why, contains);
    if (want == TG_OK && why[0] != '\0')
        report(cx, "%s: reason \"%s\" for a valid state", what, why);
    /* the oracle's verdict on the whole state */
    int valid = oracle_state_valid(st);
    if (valid != (want == TG_OK))
        report(cx, "%s: the oracle calls the state %s", what, valid ? "valid" : "invalid");
}

static void validation_state(ctx *cx)
{
    cx->path = "state", cx->n = 0;
    snprintf(cx->state, sizeof cx->state, "(see the case)");
    for (int gl = 0; gl < 2; gl++) {
        tg_state base;
        if (gl)
            tg_state_init_gl(&base);
        else
            tg_state_init_d3d(&base);
        base.stage_count = 4;
        tg_state st = base;
        check_state_error(cx, "4 default stages", &st, TG_OK, NULL, NULL);
        st.stage_count = 0;
        check_state_error(cx, "stage_count 0", &st, TG_ERR_COMPONENTS, NULL, "stage_count");
        st.stage_count = 9;
        check_state_error(cx, "stage_count 9", &st, TG_ERR_COMPONENTS, NULL, "stage_count");
        st.stage_count = 0xFFFFFFFFu;
        check_state_error(cx, "stage_count 0xffffffff", &st, TG_ERR_COMPONENTS, NULL,
                          "stage_count");
        st.stage_count = 8;
        check_state_error(cx, "stage_count 8", &st, TG_OK, NULL, NULL);
        {
            tg_soa_in in;
            pool_in(&in, 2);
            tg_soa_out out[TG_MAX_STAGES];
            vo_fill(), vo_outs(out, 1, 2);
            tg_state s0 = base;
            s0.stage_count = 0;
            tg_status rc = tg_eval_soa(&s0, &in, out, VN);
            if (rc != TG_ERR_COMPONENTS || !vo_untouched())
                report(cx, "tg_eval_soa with stage_count 0: %s", tg_status_str(rc));
        }
        struct {
            const char *what;
            int field; /* which field of stage[k] */
            tg_status want;
        } cases_d3d[] = {
            {"ttff 0x205", 0, TG_ERR_ENUM},
            {"ttff COUNT1|PROJECTED", 1, TG_ERR_STATE},
            {"ttff PROJECTED alone", 2, TG_ERR_STATE},
            {"texcoord_index TCI 0x50000", 3, TG_ERR_ENUM},
            {"texture[5] NaN", 4, TG_ERR_MATRIX},
            {"texture[12] -Inf", 5, TG_ERR_MATRIX},
            {"SDK with ttff COUNT2", 6, TG_ERR_STATE},
        },
          cases_gl[] = {
              {"gl_texgen[0] 0x1234", 10, TG_ERR_ENUM},
              {"gl_texgen[2] SPHERE_MAP", 11, TG_ERR_STATE},
              {"gl_texgen[3] NORMAL_MAP", 12, TG_ERR_STATE},
              {"gl_texgen[3] REFLECTION_MAP", 13, TG_ERR_STATE},
              {"eye_plane[1][2] NaN", 14, TG_ERR_MATRIX},
              {"object_plane[3][0] Inf", 15, TG_ERR_MATRIX},
              {"texture[7] NaN", 16, TG_ERR_MATRIX},
          };
        const size_t ncases = gl ? sizeof cases_gl / sizeof cases_gl[0]
                                 : sizeof cases_d3d / sizeof cases_d3d[0];
        for (size_t ci = 0; ci < ncases; ci++) {
            const char *what = gl ? cases_gl[ci].what : cases_d3d[ci].what;
            const int field = gl ? cases_gl[ci].field : cases_d3d[ci].field;
            const tg_status want = gl ? cases_gl[ci].want : cases_d3d[ci].want;
            /* the bad value in stage[3] (active with stage_count 4..8), and in stage[5] with
             * stage_count 3 and in stage[3] with stage_count 3 (both inactive: ignored) */
            const struct {
                unsigned stage, count;
                int active;
            } where[] = {{3, 4, 1}, {3, 8, 1}, {5, 3, 0}, {3, 3, 0}};
            for (size_t wi = 0; wi < sizeof where / sizeof where[0]; wi++) {
                tg_state s = base;
                s.stage_count = where[wi].count;
                tg_stage_state *ss = &s.stage[where[wi].stage];
                switch (field) {
                case 0:
                    ss->ttff = 0x205;
                    break;
                case 1:
                    ss->ttff = TG_TTFF_COUNT1 | TG_TTFF_PROJECTED;
                    break;
                case 2:
                    ss->ttff = TG_TTFF_PROJECTED;
                    break;
                case 3:
                    ss->texcoord_index = 0x50000u | 1u;
                    break;
                case 4:
                    ss->texture[5] = NAN;
                    break;
                case 5:
                    ss->texture[12] = -INFINITY;
                    break;
                case 6:
                    ss->texcoord_index = TG_TCI_SDK_SPHEREMAP;
                    ss->ttff = TG_TTFF_COUNT2;
                    break;
                case 10:
                    ss->gl_texgen[0] = 0x1234u;
                    break;
                case 11:
                    ss->gl_texgen[2] = TG_GL_SPHERE_MAP;
                    break;
                case 12:
                    ss->gl_texgen[3] = TG_GL_NORMAL_MAP;
                    break;
                case 13:
                    ss->gl_texgen[3] = TG_GL_REFLECTION_MAP;
                    break;
                case 14:
                    ss->eye_plane[1][2] = NAN;
                    break;
                case 15:
                    ss->object_plane[3][0] = INFINITY;
                    break;
                default:
                    ss->texture[7] = NAN;
                    break;
                }
                char what2[160];
                snprintf(what2, sizeof what2, "%s %s in stage[%u], stage_count %u",
                         gl ? "gl" : "d3d", what, where[wi].stage, (unsigned)where[wi].count);
                char prefix[16];
                snprintf(prefix, sizeof prefix, "stage[%u].", where[wi].stage);
                tg_status want2 = want;
                if (field <= 2 && where[wi].active && oracle_state_valid(&s)) {
                    /* which TTFF values are valid is the oracle's call (Windows accepts every
                     * value; the library follows the oracle's rule) */
                    if (!(g_ttff_note & (1u << field)))
                        fprintf(stderr, "[%s] note: the oracle accepts d3d %s: expecting TG_OK\n",
                                cx->test, what);
                    g_ttff_note |= 1u << field;
                    want2 = TG_OK;
                }
                if (where[wi].active && want2 != TG_OK)
                    check_state_error(cx, what2, &s, want2, prefix, NULL);
                else
                    check_state_error(cx, what2, &s, TG_OK, NULL, NULL);
            }
        }
    }
    /* an SDK stage with blending: a device-wide verdict naming the stage */
    tg_state s;
    tg_state_init_d3d(&s);
    s.stage_count = 5;
    s.stage[3].texcoord_index = TG_TCI_SDK_SPHEREMAP;
    s.vertex_blend = TG_VBLEND_2WEIGHTS;
    check_state_error(cx, "d3d SDK in stage[3] with 2 blend weights", &s, TG_ERR_STATE, NULL,
                      "stage[3]");
    s.stage_count = 3;
    check_state_error(cx, "d3d SDK in inactive stage[3] with 2 blend weights", &s, TG_OK, NULL,
                      NULL);
}

/* AoS: validation and ProcessVertices into the buffer the positions and normals come from */
#define IPV 44 /* pos 0, normal 12, set 0 (2 floats) at 24, set 1 (3 floats) at 32 */

static unsigned char g_vb[VN * IPV], g_vb_copy[VN * IPV];

static void vb_fill(void)
{
    for (int i = 0; i < VN; i++) {
        float f[11];
        for (int k = 0; k < 11; k++)
            f[k] = k < 6 ? g_pool[k][i] : OLD;
        memcpy(g_vb + (size_t)i * IPV, f, sizeof f);
    }
    memcpy(g_vb_copy, g_vb, sizeof g_vb);
}

static void vb_in(tg_aos_in *in)
{
    memset(in, 0, sizeof *in);
    in->position = (tg_aos_stream){g_vb, 0, IPV};
    in->normal = (tg_aos_stream){g_vb, 12, IPV};
    in->texcoord[0] = (tg_aos_stream){g_vb, 24, IPV};
    in->texcoord_size[0] = 2;
    in->texcoord[1] = (tg_aos_stream){g_vb, 32, IPV};
    in->texcoord_size[1] = 3;
}

static void validation_aos(ctx *cx)
{
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage_count = 2;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st.stage[0].ttff = TG_TTFF_COUNT2;
    {
        tu_rng r;
        tu_rng_init(&r, tu_seed() ^ 0xA05u);
        float view[16], base[16];
        camera_matrices(&r, 0, view, base);
        memcpy(st.view, view, sizeof view);
        memcpy(st.world[0], base, sizeof base);
        random_texture(&r, st.stage[0].texture);
    }
    st.stage[1].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    describe_state(&st, &g_d, NULL, cx->state, sizeof cx->state);
    cx->path = "aos in place", cx->n = VN;
    for (int k = 0; k < 4; k++) {
        tg_isa isa = g_isas[k];
        if (!tg_isa_supported(isa))
            continue;
        cx->isa = isa;
        tg_plan *p = make_plan(cx, &st, TG_TIER_EXACT, isa, 0);
        if (!p)
            continue;
        /* SoA reference from the same data */
        tg_soa_in sin;
        pool_in(&sin, 0);
        tg_soa_out so[2];
        vo_fill(), vo_outs(so, 2, 3);
        so[0].count = 2, so[0].c[2] = NULL;
        tg_status rc = tg_run_soa(p, &sin, so, VN);
        if (rc != TG_OK)
            report(cx, "soa reference: %s", tg_status_str(rc));
        tg_aos_in in;
        tg_aos_out out[2];
        vb_fill();
        vb_in(&in);
        out[0] = (tg_aos_out){g_vb, 24, IPV, 2, 0};
        out[1] = (tg_aos_out){g_vb, 32, IPV, 3, 0};
        rc = tg_run_aos(p, &in, out, VN);
        if (rc != TG_OK) {
            report(cx, "in place, sets 0 and 1 written, positions/normals read: %s",
                   tg_status_str(rc));
        } else {
            for (int i = 0; i < VN; i++) {
                const unsigned char *v = g_vb + (size_t)i * IPV;
                if (memcmp(v, g_vb_copy + (size_t)i * IPV, 24) != 0)
                    report(cx, "in place: vertex %d's position or normal changed", i);
                for (int c = 0; c < 5; c++) {
                    float f;
                    memcpy(&f, v + 24 + 4 * c, sizeof f);
                    float want = c < 2 ? g_vo[0][c][i] : g_vo[1][c - 2][i];
                    if (fbits(f) != fbits(want)) {
                        report(cx, "in place: vertex %d float %d: 0x%08x, soa 0x%08x", i, 6 + c,
                               (unsigned)fbits(f), (unsigned)fbits(want));
                        break;
                    }
                }
            }
        }
        /* errors: nothing written. SEP: out[1] in a separate buffer */
#define SEP ((size_t)-1)
        struct {
            const char *what;
            size_t off0;
            uint32_t cnt0;
            size_t off1;
            uint32_t cnt1, pass_set;
            tg_status want;
        } bad[] = {
            {"out[1] (1 float at +20) over the normal's z", 24, 2, 20, 1, 99, TG_ERR_OVERLAP},
            {"out[0] (3 floats at +24) over out[1] (+32)", 24, 3, 32, 3, 99, TG_ERR_OVERLAP},
            {"out[1] at +28: 4 bytes over out[0] (+24, 2 floats)", 24, 2, 28, 3, 99,
             TG_ERR_OVERLAP},
            {"out[0] (+24, 3 floats) over set 1, which only stage 1 (PASSTHRU) reads", 24, 3, SEP,
             3, 1, TG_ERR_OVERLAP},
            {"out[0] (+24) over set 0, which only stage 1 (PASSTHRU) reads", 24, 2, SEP, 3, 0,
             TG_ERR_OVERLAP},
            {"out[1] over set 1, which stage 1 (PASSTHRU) itself reads", 24, 2, 32, 3, 1,
             TG_ERR_OVERLAP},
            {"out[0] over set 1, which no stage reads (stage 1 reads set 0)", 32, 3, SEP, 3, 0,
             TG_OK},
        };
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
            tg_state s2 = st;
            if (bad[b].pass_set != 99)
                s2.stage[1].texcoord_index = TG_TCI_PASSTHRU | bad[b].pass_set;
            tg_plan *p2 = make_plan(cx, &s2, TG_TIER_EXACT, isa, 0);
            if (!p2)
                continue;
            vb_fill();
            vb_in(&in);
            aos_fill(1);
            out[0] = (tg_aos_out){g_vb, bad[b].off0, IPV, bad[b].cnt0, 0};
            if (bad[b].off1 == SEP)
                aos_out_at(1, 1, bad[b].cnt1, 0, &out[1]);
            else
                out[1] = (tg_aos_out){g_vb, bad[b].off1, IPV, bad[b].cnt1, 0};
            rc = tg_run_aos(p2, &in, out, VN);
            if (rc != bad[b].want)
                report(cx, "%s: %s, expected %s", bad[b].what, tg_status_str(rc),
                       tg_status_str(bad[b].want));
            if (bad[b].want != TG_OK) {
                res tmp;
                const uint32_t zero[2] = {0, 0};
                if (memcmp(g_vb, g_vb_copy, sizeof g_vb) != 0 ||
                    aos_collect(cx, 1, 2, zero, 0, &tmp))
                    report(cx, "%s: an output was written on error", bad[b].what);
            }
            tg_plan_destroy(p2);
        }
#undef SEP
        /* separate buffers: NULL base, missing streams */
        {
            tg_state s3 = st;
            s3.stage_count = 3;
            s3.stage[2].texcoord_index = TG_TCI_PASSTHRU | 4u;
            tg_plan *p3 = make_plan(cx, &s3, TG_TIER_EXACT, isa, 0);
            if (p3) {
                vb_fill();
                vb_in(&in);
                in.texcoord[4] = (tg_aos_stream){NULL, 0, 16};
                in.texcoord_size[4] = 3;
                aos_fill(0);
                tg_aos_out o3[3];
                const uint32_t c3[3] = {2, 3, 4};
                for (unsigned s = 0; s < 3; s++)
                    aos_out_at(0, s, c3[s], 0, &o3[s]);
                rc = tg_run_aos(p3, &in, o3, VN);
                if (rc != TG_ERR_MISSING_STREAM)
                    report(cx, "aos: set 4 NULL with size 3 (stage 2 reads it): %s",
                           tg_status_str(rc));
                in.texcoord_size[4] = 0; /* a set the vertex does not have: zeros */
                rc = tg_run_aos(p3, &in, o3, VN);
                if (rc != TG_OK)
                    report(cx, "aos: set 4 absent (size 0): %s", tg_status_str(rc));
                in.position.base = NULL;
                aos_fill(0);
                rc = tg_run_aos(p3, &in, o3, VN);
                if (rc != TG_ERR_MISSING_STREAM)
                    report(cx, "aos: position NULL (stage 0 reads it): %s", tg_status_str(rc));
                in.position.base = g_vb;
                o3[2].base = NULL;
                rc = tg_run_aos(p3, &in, o3, VN);
                if (rc != TG_ERR_NULL)
                    report(cx, "aos: out[2].base NULL: %s", tg_status_str(rc));
                o3[2].base = g_ab[0];
                o3[1].offset = 16 * 0 + 4; /* out[1] (3 floats at +4) over out[0] (+0, 2) */
                rc = tg_run_aos(p3, &in, o3, VN);
                if (rc != TG_ERR_OVERLAP)
                    report(cx, "aos: out[1] over out[0] in one buffer: %s", tg_status_str(rc));
                res tmp;
                const uint32_t zero[3] = {0, 0, 0};
                if (aos_collect(cx, 0, 3, zero, 0, &tmp))
                    report(cx, "aos: outputs written on error");
                tg_plan_destroy(p3);
            }
        }
        tg_plan_destroy(p);
    }
}

static void test_validation(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "validation";
    memset(&g_d, 0, sizeof g_d);
    pool_fill();
    validation_soa(&cx);
    validation_state(&cx);
    validation_aos(&cx);
    fprintf(stderr, "[%s] %lu failures\n", cx.test, g_failures);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 6. describe
 */

/* the words of s[0 .. len) into w (at most 64 of 48 chars); returns their number */
static int words(const char *s, size_t len, char w[][48], int max)
{
    int k = 0;
    size_t i = 0;
    while (i < len && k < max) {
        while (i < len && s[i] == ' ')
            i++;
        size_t j = i;
        while (j < len && s[j] != ' ')
            j++;
        if (j > i) {
            size_t l = j - i < 47 ? j - i : 47;
            memcpy(w[k], s + i, l);
            w[k][l] = '\0';
            k++;
        }
        i = j;
    }
    return k;
}

static int has_word(char w[][48], int n, const char *x)
{
    for (int i = 0; i < n; i++)
        if (strcmp(w[i], x) == 0)
            return 1;
    return 0;
}

static void check_describe(ctx *cx, const tg_state *st)
{
    describe_state(st, &g_d, NULL, cx->state, sizeof cx->state);
    tg_plan *p = make_plan(cx, st, TG_TIER_EXACT, tg_isa_best(), 0);
    if (!p)
        return;
    const char *d = tg_plan_describe(p);
    if (strncmp(d, "shared:", 7) != 0) {
        report(cx, "describe \"%s\" does not start with \"shared:\"", d);
        tg_plan_destroy(p);
        return;
    }
    /* the parts: shared, then " | stage i:" for i = 0 .. stage_count-1 in order */
    const char *part[TG_MAX_STAGES + 1];
    size_t plen[TG_MAX_STAGES + 1];
    part[0] = d + 7;
    unsigned nst = st->stage_count;
    const char *pos = d;
    for (unsigned i = 0; i < nst; i++) {
        char head[32];
        snprintf(head, sizeof head, " | stage %u:", i);
        const char *h = strstr(pos, head);
        if (!h) {
            report(cx, "describe \"%s\" lacks \"%s\" (in order)", d, head);
            tg_plan_destroy(p);
            return;
        }
        plen[i] = (size_t)(h - part[i]);
        part[i + 1] = h + strlen(head);
        pos = part[i + 1];
    }
    plen[nst] = strlen(part[nst]);
    {
        char head[32];
        snprintf(head, sizeof head, " | stage %u:", nst);
        if (strstr(d, head) || strstr(pos, " | "))
            report(cx, "describe \"%s\": more parts than %u stages", d, nst);
    }
    static char sw[TG_MAX_STAGES + 1][64][48];
    int nw[TG_MAX_STAGES + 1];
    for (unsigned i = 0; i <= nst; i++)
        nw[i] = words(part[i], plen[i], sw[i], 64);
    if (nw[0] == 0)
        report(cx, "describe \"%s\": an empty shared part", d);
    /* each shared stage named once: not again in the shared part, nor in a stage's part */
    for (int a = 0; a < nw[0]; a++) {
        for (int b = a + 1; b < nw[0]; b++)
            if (strcmp(sw[0][a], sw[0][b]) == 0)
                report(cx, "describe \"%s\": shared stage %s named twice", d, sw[0][a]);
        for (unsigned i = 1; i <= nst; i++)
            if (strcmp(sw[0][a], "none") != 0 && has_word(sw[i], nw[i], sw[0][a]))
                report(cx, "describe \"%s\": shared stage %s named again in stage %u's part", d,
                       sw[0][a], i - 1);
    }
    /* each stage's part ends with its store, and with the shared part covers the stages of the
     * same stage's one-stage plan */
    for (unsigned i = 0; i < nst; i++) {
        if (nw[i + 1] == 0 || strcmp(sw[i + 1][nw[i + 1] - 1], "store") != 0)
            report(cx, "describe \"%s\": stage %u's part does not end with \"store\"", d, i);
        tg_state one = *st;
        one.stage_count = 1;
        one.stage[0] = st->stage[i];
        tg_plan *q = make_plan(cx, &one, TG_TIER_EXACT, tg_isa_best(), 0);
        if (!q)
            continue;
        const char *qd = tg_plan_describe(q);
        if (strncmp(qd, "shared:", 7) == 0)
            report(cx, "one-stage describe \"%s\" starts with \"shared:\"", qd);
        char qw[64][48];
        int nq = words(qd, strlen(qd), qw, 64);
        for (int a = 0; a < nq; a++)
            if (!has_word(sw[0], nw[0], qw[a]) && !has_word(sw[i + 1], nw[i + 1], qw[a]))
                report(cx, "describe \"%s\": stage %u's one-stage plan \"%s\" has %s, named in "
                           "neither the shared part nor the stage's",
                       d, i, qd, qw[a]);
        for (int a = 0; a < nw[i + 1]; a++)
            if (!has_word(qw, nq, sw[i + 1][a]))
                report(cx, "describe \"%s\": stage %u's part names %s, which its one-stage "
                           "plan \"%s\" does not",
                       d, i, sw[i + 1][a], qd);
        tg_plan_destroy(q);
    }
    if (g_verbose)
        fprintf(stderr, "[%s] %s\n", cx->test, d);
    tg_plan_destroy(p);
}

static void test_describe(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "describe";
    cx.path = "describe";
    memset(&g_d, 0, sizeof g_d);
    tg_state st;
    /* three camera-space stages sharing their transforms */
    tg_state_init_d3d(&st);
    st.normalize_normals = 1;
    st.stage_count = 3;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st.stage[0].ttff = TG_TTFF_COUNT2;
    st.stage[0].texture[12] = 0.5f;
    st.stage[1].texcoord_index = TG_TCI_SPHEREMAP;
    st.stage[2].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    check_describe(&cx, &st);
    /* blending, position and PASSTHRU */
    st.vertex_blend = TG_VBLEND_1WEIGHTS;
    st.stage_count = 4;
    st.stage[1].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.stage[3].texcoord_index = TG_TCI_PASSTHRU | 1u;
    st.stage[3].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    check_describe(&cx, &st);
    /* random states */
    for (unsigned k = 0; k < 24; k++) {
        tu_rng r;
        tu_rng_init(&r, tu_seed() ^ (0xDE5C0000u + k));
        uint32_t cnt[TG_MAX_STAGES];
        random_multi(&r, (int)(k & 1), 2u + k % 7u, &st, cnt, 0);
        check_describe(&cx, &st);
    }
    /* GL units */
    tg_state_init_gl(&st);
    st.stage_count = 2;
    for (int c = 0; c < 2; c++) {
        st.stage[0].gl_texgen[c] = TG_GL_SPHERE_MAP;
        st.stage[1].gl_texgen[c] = TG_GL_REFLECTION_MAP;
    }
    check_describe(&cx, &st);
    fprintf(stderr, "[%s] %lu failures\n", cx.test, g_failures);
    assert_int_equal(g_failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * 7. profiling and the output count
 */

static void test_profile_and_count(void **state)
{
    (void)state;
    g_failures = 0;
    ctx cx;
    memset(&cx, 0, sizeof cx);
    cx.test = "profile_and_count";
    cx.path = "profile";
    memset(&g_d, 0, sizeof g_d);
    pool_fill();
    assert_int_equal(tg_plan_output_count(NULL), 0);
    for (int gl = 0; gl < 2; gl++)
        for (uint32_t nst = 1; nst <= TG_MAX_STAGES; nst++) {
            tg_state st;
            if (gl)
                tg_state_init_gl(&st);
            else
                tg_state_init_d3d(&st);
            st.stage_count = nst;
            for (uint32_t s = 0; s < nst; s++) {
                if (gl)
                    st.stage[s].gl_texgen[0] = st.stage[s].gl_texgen[1] = TG_GL_SPHERE_MAP;
                else
                    st.stage[s].texcoord_index =
                        s % 2 ? TG_TCI_CAMERASPACEREFLECTIONVECTOR : TG_TCI_PASSTHRU | s;
            }
            describe_state(&st, &g_d, NULL, cx.state, sizeof cx.state);
            for (int general = 0; general < 2; general++) {
                tg_plan *p = make_plan(&cx, &st, TG_TIER_EXACT, TG_ISA_SCALAR, general);
                if (!p)
                    continue;
                if (tg_plan_output_count(p) != nst)
                    report(&cx, "tg_plan_output_count %u, stage_count %u",
                           (unsigned)tg_plan_output_count(p), (unsigned)nst);
                tg_soa_in in;
                pool_in(&in, 2);
                tg_soa_out out[TG_MAX_STAGES];
                vo_fill(), vo_outs(out, nst, 2);
                double ns[64];
                for (int k = 0; k < 64; k++)
                    ns[k] = 0.0;
                tg_status rc = tg_run_soa_profile(p, &in, out, VN, ns);
                tg_status want = nst > 1 ? TG_ERR_UNSUPPORTED : TG_OK;
                if (rc != want)
                    report(&cx, "tg_run_soa_profile (%s plan, %u stages): %s, expected %s",
                           general ? "general" : "minimal", (unsigned)nst, tg_status_str(rc),
                           tg_status_str(want));
                if (want != TG_OK) {
                    if (!vo_untouched())
                        report(&cx, "tg_run_soa_profile wrote an output on error");
                    for (int k = 0; k < 64; k++)
                        if (ns[k] != 0.0) {
                            report(&cx, "tg_run_soa_profile wrote stage_ns on error");
                            break;
                        }
                }
                tg_plan_destroy(p);
            }
        }
    fprintf(stderr, "[%s] %lu failures\n", cx.test, g_failures);
    assert_int_equal(g_failures, 0);
}

int main(void)
{
    const char *v = getenv("TEXGEN_VERBOSE");
    g_verbose = v && *v && strcmp(v, "0") != 0;
    const char *mr = getenv("TEXGEN_REPORTS"); /* failures printed per test (default 20) */
    if (mr && *mr)
        g_max_reports = strtoul(mr, NULL, 10);
    (void)tu_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_d3d_sources),    cmocka_unit_test(test_gl_units),
        cmocka_unit_test(test_multi_vs_single), cmocka_unit_test(test_exact_across_isas),
        cmocka_unit_test(test_validation),     cmocka_unit_test(test_describe),
        cmocka_unit_test(test_profile_and_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
