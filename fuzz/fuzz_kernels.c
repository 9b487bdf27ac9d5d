/* fuzz_kernels.c - libFuzzer target: differential fuzzing of every kernel on every ISA this CPU
 * has against the scalar reference (TG_ISA_SCALAR), on arbitrary float bit patterns.
 *
 * The input chooses (see decode() for the byte layout):
 *  - the state: API; D3D TCI, TTFF (with PROJECTED), vertex blend, NORMALIZENORMALS,
 *    LOCALVIEWER; GL texgen modes of S, T, R, Q, GL_NORMALIZE, GL_RESCALE_NORMAL; every policy;
 *    the tier; optionally one field replaced by a raw 32-bit value; every matrix and plane kept
 *    at its default, read from the input (raw float bits, or "tame" bytes: int8 / 16) or the
 *    default with one entry replaced. A state tg_plan_create rejects is skipped;
 *  - n (0..70), SoA or AoS (strides with padding, unaligned offsets), the output count (1..4)
 *    and flags (default, WRITE_COMBINED, STREAM, CACHED);
 *  - the vertex data: raw float bits (NaN, Inf, denormals, huge, tiny) or tame bytes.
 * Every buffer is allocated to its exact size (ASan catches any read or write past it).
 *
 * Checks, on every ISA (the scalar run included where it applies):
 *  - status TG_OK for a plan tg_plan_create accepted and valid buffers (TG_ERR_COMPONENTS only
 *    for an output count of 1 where the mode needs 2, then on every ISA alike);
 *  - nothing written past n: canaries after each SoA output array, in every byte of an AoS
 *    output record that is not an output float, after the last record, and in the arrays of
 *    components >= count, which must stay untouched;
 *  - exact tier: bit-identical to scalar (where the scalar value is NaN: NaN; README, "ISAs,
 *    dispatch and tiers": a NaN's sign and payload are unspecified);
 *  - fast / approx: scaled error |got - want| / max(1, max |want|) against the scalar result,
 *    where every compared scalar component is finite, within tests/test_isa.c's bound for the
 *    tier and ISA plus the exact tier's own bound (both are bounds against the true value).
 *    test_isa.c enforces its bound on well-conditioned "ordinary" vertices only (see
 *    tests/isa_cases.h), and arbitrary inputs are mostly not: the check here runs where the
 *    double-precision oracle (tests/oracle.c) says the vertex is well conditioned: every input
 *    read (vertex values and matrix entries) zero or of magnitude in [2^-20, 2^20], the oracle's
 *    result finite, and a relative perturbation of all inputs by 2^-12 and by 2^-20 (plus an
 *    absolute one of that size times |p| and |n| on position and normal) changing
 *    the oracle's result by at most KAPPA_MAX times as much (scaled), and for sphere maps the
 *    reflection vector at least IC_NEAR_DIST (0.1) from the map's singular direction, which is
 *    where test_isa.c draws its line too (README: the error of every tier grows like eps/m
 *    there; the mapping is discontinuous at the singular point), and for PROJECTED (divide) the
 *    undivided divisor at least MIN_DIVISOR relative to the components it divides (a rounding
 *    error in a small divisor is amplified while the result barely depends on the inputs'
 *    perturbation, e.g. v = 0.5 + 0.5 R'y near R'y = -1), and the camera-space normal's length
 *    at least MIN_NORMAL (or 0) as test_isa.c's ordinary normals are. The bound is multiplied
 *    by (1 + 2 |N|^2) / (1 + 2 MAX_NORMAL^2) where a reflection vector is computed from a
 *    normal longer than MAX_NORMAL (R = I - 2 (N.I) N amplifies the rounding of its own
 *    operands by 1 + 2 |N|^2, which FMA and separate products round differently), by what the
 *    texture transform can amplify (max(1, its infinity norm)) and by max|s..q| / |q| for the
 *    division: test_isa.c's matrices are rotations x scales in [0.5, 2] and its divisors
 *    >= 0.7, the fuzzer's are anything tame; and by SLACK (4) on top. Last, the scalar result
 *    must itself be within the exact tier's bound (times the amplification) of the oracle:
 *    where it is not, rounding is amplified by the algorithm, the vertex lies outside the
 *    domain any tier's bound is about. The legacy SDK loop's skip
 *    decision is exempt where the two ISAs decided differently;
 *  - the scalar reference against the double-precision oracle on any input, with a bound that
 *    follows the input's componentwise condition (mixed scales and nearly singular matrices
 *    included): see check_oracle(). The differential checks cannot see a defect of the
 *    reference's own algorithm, which every ISA shares;
 *  - sphere maps (D3D SPHEREMAP, GL SPHERE_MAP on S/T) where no texture transform follows: s and
 *    t in [0,1] or NaN, every tier and ISA. Not the SDK mappings: 0.5 * (1 + n.m) with the
 *    normal neither normalized nor inverse-transposed leaves [0,1] by design for a non-unit
 *    normal or a scaling world-view. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "oracle.h"
#include "texgen_tools.h"

#define MAX_N 70
#define KAPPA_MAX 4.0
#define NEAR_DIST 0.1 /* tests/isa_cases.h's IC_NEAR_DIST */
/* The fuzzer's tame inputs are less well conditioned than test_isa.c's ordinary ones (any
 * matrix of entries k/16 up to 8, unnormalized normals of any length), so the bound gets this
 * much slack: the check catches gross errors (a wrong lane, formula or missing Newton step),
 * test_isa.c the rounding-level ones. */
#define SLACK 4.0
#define MIN_DIVISOR 0.25 /* PROJECTED: |q| / max(1, |s|, |t|, ...) at least this */
#define MIN_NORMAL 0.125 /* camera-space |N| (test_isa.c: >= 1/4) */
#define MAX_NORMAL 8.0   /* the bound's calibration (test_isa.c: <= 3); longer: amplified */
#define CANARY_FLOATS 8
#define CANARY_BITS 0x7fa5a5a5u /* a NaN pattern no kernel produces */
#define CANARY_BYTE 0xa5
#define PREFILL 0.5f /* what the legacy SDK loop leaves in the outputs of skipped vertices */

/* tests/test_isa.c's g_bound[tier][isa] (keep in sync) */
static const double g_bound[3][4] = {
    {6e-6, 6e-6, 6e-6, 6e-6},
    {6e-6, 6e-6, 6e-6, 6e-6},
    {6e-6, 4e-3, 4e-3, 1e-3},
};

/* ---------------------------------------------------------------------------------------------
 * input decoding
 */

typedef struct reader {
    const uint8_t *p;
    size_t left;
} reader;

static uint8_t u8(reader *r)
{
    if (!r->left)
        return 0;
    r->left--;
    return *r->p++;
}

static uint32_t u32(reader *r)
{
    uint32_t v = 0;
    for (int k = 0; k < 4; k++)
        v |= (uint32_t)u8(r) << (8 * k);
    return v;
}

static float fbits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

static uint32_t bitsf(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

static float value(reader *r, int tame)
{
    if (tame)
        return (float)(int8_t)u8(r) / 16.0f;
    return fbits(u32(r));
}

static void read_floats(reader *r, float *m, int count, int tame)
{
    uint8_t sel = u8(r) & 3u;
    if (sel == 0)
        return; /* the default */
    if (sel == 2) {
        m[u8(r) % (unsigned)count] = value(r, tame);
        return;
    }
    for (int k = 0; k < count; k++)
        m[k] = value(r, tame);
}

static const uint32_t k_tci[] = {TG_TCI_PASSTHRU,
                                 TG_TCI_CAMERASPACENORMAL,
                                 TG_TCI_CAMERASPACEPOSITION,
                                 TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                 TG_TCI_SPHEREMAP,
                                 TG_TCI_SDK_SPHEREMAP,
                                 TG_TCI_LEGACY_SDK_SPHEREMAP};
static const uint32_t k_ttff[] = {TG_TTFF_DISABLE,
                                  TG_TTFF_COUNT1,
                                  TG_TTFF_COUNT2,
                                  TG_TTFF_COUNT3,
                                  TG_TTFF_COUNT4,
                                  TG_TTFF_COUNT2 | TG_TTFF_PROJECTED,
                                  TG_TTFF_COUNT3 | TG_TTFF_PROJECTED,
                                  TG_TTFF_COUNT4 | TG_TTFF_PROJECTED,
                                  TG_TTFF_COUNT1 | TG_TTFF_PROJECTED,
                                  TG_TTFF_PROJECTED};
static const uint32_t k_gl[] = {TG_GL_NONE,       TG_GL_EYE_LINEAR,  TG_GL_OBJECT_LINEAR,
                                TG_GL_SPHERE_MAP, TG_GL_NORMAL_MAP, TG_GL_REFLECTION_MAP};

enum { S_X, S_Y, S_Z, S_NX, S_NY, S_NZ, S_W0, S_W1, S_W2, S_T0, S_T1, S_T2, S_T3, S_COUNT };

typedef struct fcase {
    tg_state st;
    int aos;
    size_t n;
    uint32_t count, flags, tex_count, blend;
    size_t ipad, ioff, opad, ooff;
    int tame_vert, tame_mat;
    float *v[S_COUNT]; /* exactly n floats each */
} fcase;

/* The input texcoord set the case's stage reads (D3D: the low word of texcoord_index; GL:
 * unit 0's, set 0); TG_MAX_SETS and above: a set no vertex has, which reads as missing. The
 * case's texcoords go into that set. */
static uint32_t case_set(const fcase *c)
{
    return c->st.api == TG_API_D3D ? TG_TCI_SET(c->st.stage[0].texcoord_index) : 0u;
}

static uint32_t case_tex_count(const fcase *c)
{
    return case_set(c) < TG_MAX_SETS ? c->tex_count : 0u;
}

/* Returns 0 when the input describes a case. */
static int decode(const uint8_t *data, size_t size, fcase *c)
{
    reader r = {data, size};
    memset(c, 0, sizeof *c);
    uint8_t b0 = u8(&r), b1 = u8(&r), b2 = u8(&r);
    int gl = b0 & 1;
    c->aos = (b0 >> 1) & 1;
    uint32_t tier = (b0 >> 2) & 3u;
    c->tame_mat = (b0 >> 4) & 1;
    c->tame_vert = (b0 >> 5) & 1;
    int raw_field = (b0 >> 6) & 1;
    c->n = b1 % (MAX_N + 1);
    c->count = (b2 & 3u) + 1;
    c->tex_count = (b2 >> 2) % 5u;
    static const uint32_t flags[4] = {0, TG_OUT_WRITE_COMBINED, TG_OUT_STREAM, TG_OUT_CACHED};
    c->flags = flags[(b2 >> 5) & 3u];

    tg_state *st = &c->st;
    if (gl)
        tg_state_init_gl(st);
    else
        tg_state_init_d3d(st);
    st->tier = (tg_tier)tier; /* exact, fast, approx, precise */

    uint8_t b3 = u8(&r), b4 = u8(&r), b5 = u8(&r), b6 = u8(&r), b7 = u8(&r);
    if (!gl) {
        st->stage[0].texcoord_index = k_tci[b3 % 7u];
        st->stage[0].ttff = k_ttff[b4 % 10u];
        st->vertex_blend = b5 & 3u;
        st->normalize_normals = (b5 >> 2) & 1;
        st->local_viewer = (b5 >> 3) & 1;
    } else {
        uint32_t g = (uint32_t)b3 | (uint32_t)b4 << 8;
        for (int k = 0; k < 4; k++)
            st->stage[0].gl_texgen[k] = k_gl[((g >> (3 * k)) & 7u) % 6u];
        st->gl_normalize = b5 & 1;
        st->gl_rescale_normal = (b5 >> 1) & 1;
    }
    st->spheremap = (tg_spheremap_policy)(b6 & 1);
    st->nonlocal = (tg_nonlocal_policy)(((b6 >> 1) & 3u) % 3u);
    st->count1 = (tg_count1_policy)((b6 >> 3) & 1);
    st->blend_normal = (tg_blend_normal_policy)((b6 >> 4) & 1);
    st->singular = (tg_singular_policy)((b6 >> 5) & 1);
    st->position = (tg_position_policy)((b6 >> 6) & 1);
    st->projected = (tg_projected_policy)((b6 >> 7) & 1);
    if (b7 & 1)
        st->tier = (tg_tier)((b7 >> 1) % 3u);
    if (raw_field) {
        uint8_t which = u8(&r);
        uint32_t v = u32(&r);
        switch (which % 12u) {
        case 0: st->api = (tg_api)v; break;
        case 1:
            st->stage[0].texcoord_index = v;
            break;
        case 2:
            st->stage[0].ttff = v;
            break;
        case 3: st->vertex_blend = v; break;
        case 4:
            st->stage[0].gl_texgen[v & 3u] = v >> 2;
            break;
        case 5: st->spheremap = (tg_spheremap_policy)v; break;
        case 6: st->nonlocal = (tg_nonlocal_policy)v; break;
        case 7: st->singular = (tg_singular_policy)v; break;
        case 8: st->projected = (tg_projected_policy)v; break;
        case 9: st->tier = (tg_tier)v; break;
        case 10: st->count1 = (tg_count1_policy)v; break;
        default: st->position = (tg_position_policy)v; break;
        }
    }
    c->blend = st->vertex_blend <= 3 ? st->vertex_blend : 0;

    /* matrices and planes */
    if (!gl) {
        for (uint32_t k = 0; k < 1 + c->blend; k++)
            read_floats(&r, st->world[k], 16, c->tame_mat);
        read_floats(&r, st->view, 16, c->tame_mat);
    } else {
        read_floats(&r, st->modelview, 16, c->tame_mat);
        read_floats(&r, &st->stage[0].eye_plane[0][0], 16, c->tame_mat);
        read_floats(&r, &st->stage[0].object_plane[0][0], 16, c->tame_mat);
    }
    read_floats(&r, st->stage[0].texture, 16, c->tame_mat);

    uint8_t b8 = u8(&r);
    c->ipad = b8 & 7u;
    c->ioff = (b8 >> 3) & 3u;
    c->opad = (b8 >> 5) & 7u;
    c->ooff = (size_t)(b8 & 3u) ^ ((b8 >> 6) & 3u);

    /* vertex data, stream by stream; zeros once the input runs out */
    for (int s = 0; s < S_COUNT; s++) {
        c->v[s] = malloc(c->n ? c->n * sizeof(float) : 1);
        if (!c->v[s])
            return -1;
        for (size_t i = 0; i < c->n; i++)
            c->v[s][i] = value(&r, c->tame_vert);
    }
    return 0;
}

static void fcase_free(fcase *c)
{
    for (int s = 0; s < S_COUNT; s++)
        free(c->v[s]);
}

/* ---------------------------------------------------------------------------------------------
 * runs
 */

typedef struct result {
    tg_status status;
    float out[4][MAX_N];
} result;

static int is_legacy(const tg_state *st)
{
    return st->api == TG_API_D3D && st->stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

/* Runs plan over the case, checks canaries, returns the outputs. */
static void run(const fcase *c, const tg_plan *plan, result *res, const char *who)
{
    size_t n = c->n;
    memset(res, 0, sizeof *res);
    if (!c->aos) {
        float *o[4];
        tg_soa_out out;
        memset(&out, 0, sizeof out);
        for (int k = 0; k < 4; k++) {
            o[k] = malloc((n + CANARY_FLOATS) * sizeof(float));
            FUZZ_CHECK(o[k] != NULL, "out of memory");
            for (size_t i = 0; i < n + CANARY_FLOATS; i++)
                o[k][i] = (k < (int)c->count && i < n) ? PREFILL : fbits(CANARY_BITS);
            out.c[k] = o[k];
        }
        out.count = c->count;
        out.flags = c->flags;
        tg_soa_in in;
        memset(&in, 0, sizeof in);
        in.x = c->v[S_X], in.y = c->v[S_Y], in.z = c->v[S_Z];
        in.nx = c->v[S_NX], in.ny = c->v[S_NY], in.nz = c->v[S_NZ];
        for (int k = 0; k < 3; k++)
            in.weight[k] = c->v[S_W0 + k];
        const uint32_t set = case_set(c);
        for (int k = 0; k < 4 && set < TG_MAX_SETS; k++)
            in.texcoord[set][k] = c->v[S_T0 + k];
        if (set < TG_MAX_SETS)
            in.texcoord_size[set] = c->tex_count;
        res->status = tg_run_soa(plan, &in, &out, n);
        for (int k = 0; k < 4; k++) {
            size_t from = k < (int)c->count ? n : 0;
            for (size_t i = from; i < n + CANARY_FLOATS; i++)
                FUZZ_CHECK(i < n || bitsf(o[k][i]) == CANARY_BITS,
                           "%s: SoA output %d written at index %zu (n = %zu)", who, k, i, n);
            for (size_t i = from; i < n; i++)
                FUZZ_CHECK(bitsf(o[k][i]) == CANARY_BITS,
                           "%s: SoA output %d >= count %u written at index %zu", who, k,
                           c->count, i);
            if (k < (int)c->count)
                memcpy(res->out[k], o[k], n * sizeof(float));
            free(o[k]);
        }
        return;
    }

    /* AoS: one input buffer with interleaved records, one output buffer */
    size_t rec = 24 + 4 * (size_t)c->blend + 4 * (size_t)c->tex_count;
    size_t istride = rec + c->ipad;
    size_t isize = n ? c->ioff + (n - 1) * istride + rec : 1;
    unsigned char *ib = malloc(isize);
    FUZZ_CHECK(ib != NULL, "out of memory");
    memset(ib, 0, isize);
    for (size_t i = 0; i < n; i++) {
        unsigned char *p = ib + c->ioff + i * istride;
        for (int s = 0; s < 6; s++)
            memcpy(p + 4 * (size_t)s, &c->v[S_X + s][i], 4);
        for (uint32_t k = 0; k < c->blend; k++)
            memcpy(p + 24 + 4 * k, &c->v[S_W0 + k][i], 4);
        for (uint32_t k = 0; k < c->tex_count; k++)
            memcpy(p + 24 + 4 * c->blend + 4 * k, &c->v[S_T0 + k][i], 4);
    }
    tg_aos_in in;
    memset(&in, 0, sizeof in);
    in.position = (tg_aos_stream){ib, c->ioff, istride};
    in.normal = (tg_aos_stream){ib, c->ioff + 12, istride};
    if (c->blend)
        in.weights = (tg_aos_stream){ib, c->ioff + 24, istride};
    in.weight_count = c->blend;
    const uint32_t set = case_set(c);
    if (c->tex_count && set < TG_MAX_SETS)
        in.texcoord[set] = (tg_aos_stream){ib, c->ioff + 24 + 4 * (size_t)c->blend, istride};
    if (set < TG_MAX_SETS)
        in.texcoord_size[set] = c->tex_count;

    size_t ostride = 4 * (size_t)c->count + c->opad;
    size_t osize = c->ooff + n * ostride + 4 * CANARY_FLOATS;
    unsigned char *ob = malloc(osize);
    FUZZ_CHECK(ob != NULL, "out of memory");
    memset(ob, CANARY_BYTE, osize);
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < c->count; k++) {
            float f = PREFILL;
            memcpy(ob + c->ooff + i * ostride + 4 * k, &f, 4);
        }
    tg_aos_out out = {ob, c->ooff, ostride, c->count, c->flags};
    res->status = tg_run_aos(plan, &in, &out, n);
    for (size_t b = 0; b < osize; b++) {
        int inside = 0;
        if (b >= c->ooff && b < c->ooff + n * ostride)
            inside = (b - c->ooff) % ostride < 4 * (size_t)c->count;
        FUZZ_CHECK(inside || ob[b] == CANARY_BYTE,
                   "%s: AoS output byte %zu written outside the output floats (n %zu, offset %zu, "
                   "stride %zu, count %u)",
                   who, b, n, c->ooff, ostride, c->count);
    }
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < c->count; k++)
            memcpy(&res->out[k][i], ob + c->ooff + i * ostride + 4 * k, 4);
    free(ob);
    free(ib);
}

/* ---------------------------------------------------------------------------------------------
 * conditioning (fast / approx check)
 */

static int tame_value(float f)
{
    float a = fabsf(f);
    return a == 0.0f || (a >= 0x1p-20f && a <= 0x1p20f);
}

/* The 4x4 matrices and planes the state reads (D3D: world 0..blend, view; GL: modelview, eye
 * and object planes; then the texture matrix) into m; returns their count. */
static int state_matrices(const tg_state *st, uint32_t blend, const float *m[6])
{
    int nm = 0;
    if (st->api == TG_API_D3D) {
        for (uint32_t k = 0; k < 1 + blend; k++)
            m[nm++] = st->world[k];
        m[nm++] = st->view;
    } else {
        m[nm++] = st->modelview;
        m[nm++] = &st->stage[0].eye_plane[0][0];
        m[nm++] = &st->stage[0].object_plane[0][0];
    }
    m[nm++] = st->stage[0].texture;
    return nm;
}

static int state_tame(const tg_state *st, uint32_t blend)
{
    const float *m[6];
    int nm = state_matrices(st, blend, m);
    for (int j = 0; j < nm; j++)
        for (int k = 0; k < 16; k++)
            if (!tame_value(m[j][k]))
                return 0;
    return 1;
}

static void perturb(float *m, int count, double delta, uint32_t *seed)
{
    for (int k = 0; k < count; k++) {
        *seed = *seed * 1664525u + 1013904223u;
        m[k] = (float)((double)m[k] * (1.0 + ((*seed >> 31) ? delta : -delta)));
    }
}

static void oracle_in(const fcase *c, size_t i, oracle_vertex *v)
{
    memset(v, 0, sizeof *v);
    v->x = (double)c->v[S_X][i], v->y = (double)c->v[S_Y][i], v->z = (double)c->v[S_Z][i];
    v->nx = (double)c->v[S_NX][i], v->ny = (double)c->v[S_NY][i], v->nz = (double)c->v[S_NZ][i];
    for (int k = 0; k < 3; k++)
        v->w[k] = (double)c->v[S_W0 + k][i];
    for (int k = 0; k < 4; k++)
        v->tex[k] = (double)c->v[S_T0 + k][i];
    v->tex_count = case_tex_count(c);
    v->old_uv[0] = v->old_uv[1] = (double)PREFILL;
}

static double scaled_diff(const double *a, const double *b, uint32_t count)
{
    double mag = 1.0, e = 0.0;
    for (uint32_t k = 0; k < count; k++)
        if (fabs(b[k]) > mag)
            mag = fabs(b[k]);
    for (uint32_t k = 0; k < count; k++) {
        double d = fabs(a[k] - b[k]);
        if (!(d <= e)) /* NaN counts as infinite */
            e = isnan(d) ? (double)INFINITY : d;
    }
    return e / mag;
}

/* Sphere maps: distance of the oracle's camera-space reflection vector from the map's singular
 * direction (as tests/isa_cases.h's ic_sphere_dist), or INFINITY for other modes. */
static double sphere_dist(const fcase *c, const oracle_vertex *v)
{
    tg_state st = c->st;
    double tz;
    if (st.api == TG_API_D3D) {
        if (st.stage[0].texcoord_index != TG_TCI_SPHEREMAP)
            return (double)INFINITY;
        tz = st.spheremap == TG_SPHEREMAP_LH_MIRROR ? 1.0 : -1.0;
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st.stage[0].ttff = TG_TTFF_DISABLE;
    } else {
        if (st.stage[0].gl_texgen[0] != TG_GL_SPHERE_MAP &&
            st.stage[0].gl_texgen[1] != TG_GL_SPHERE_MAP)
            return (double)INFINITY;
        tz = -1.0;
        st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = st.stage[0].gl_texgen[2] =
            TG_GL_REFLECTION_MAP;
        st.stage[0].gl_texgen[3] = TG_GL_NONE;
        for (int k = 0; k < 16; k++)
            st.stage[0].texture[k] = (k % 5 == 0) ? 1.0f : 0.0f;
    }
    double R[4];
    if (oracle_eval(&st, v, R) != 0)
        return 0.0;
    return sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - tz) * (R[2] - tz));
}

static int is_identity(const float m[16]);

/* Does the texture matrix apply? */
static int applies_texture(const tg_state *st)
{
    if (st->api == TG_API_GL)
        return !is_identity(st->stage[0].texture);
    uint32_t cnt = st->stage[0].ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (cnt == TG_TTFF_COUNT1)
        return st->count1 == TG_COUNT1_TRANSFORM;
    return cnt >= TG_TTFF_COUNT2 && cnt <= TG_TTFF_COUNT4;
}

/* PROJECTED's divisor (texgen.h, "What is computed", step 5): component d-1 with d the
 * matrix's count, or without a matrix the components the source supplies (PASSTHRU: the
 * texcoord's size); -1 for none (a PASSTHRU of a missing set). */
static int divisor_index(const fcase *c)
{
    const tg_state *st = &c->st;
    uint32_t cnt = st->stage[0].ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (cnt >= TG_TTFF_COUNT2 && cnt <= TG_TTFF_COUNT4)
        return (int)cnt - 1;
    if (cnt == TG_TTFF_COUNT1 && st->count1 == TG_COUNT1_TRANSFORM)
        return 1;
    uint32_t tci = TG_TCI_SOURCE(st->stage[0].texcoord_index);
    uint32_t d = tci == TG_TCI_PASSTHRU ? case_tex_count(c) : tci == TG_TCI_SPHEREMAP ? 2u : 3u;
    return (int)d - 1;
}

/* Does the state's output depend on the camera-space reflection vector (D3D camera-space
 * reflection and SPHEREMAP, GL REFLECTION_MAP and SPHERE_MAP on any coordinate)? */
static int reads_reflection(const tg_state *st)
{
    if (st->api == TG_API_D3D)
        return st->stage[0].texcoord_index == TG_TCI_CAMERASPACEREFLECTIONVECTOR ||
               st->stage[0].texcoord_index == TG_TCI_SPHEREMAP;
    for (int k = 0; k < 4; k++)
        if (st->stage[0].gl_texgen[k] == TG_GL_REFLECTION_MAP ||
            st->stage[0].gl_texgen[k] == TG_GL_SPHERE_MAP)
            return 1;
    return 0;
}

/* Is vertex i of the case well conditioned (see the header comment)? *amp is set to the factor
 * by which the texture transform and a PROJECTED division may amplify a tier's error. */
static int well_conditioned(const fcase *c, size_t i, const double *scalar, double *amp)
{
    *amp = 1.0;
    if (!state_tame(&c->st, c->blend))
        return 0;
    for (int s = 0; s < S_COUNT; s++)
        if (!tame_value(c->v[s][i]))
            return 0;
    oracle_vertex v0;
    oracle_in(c, i, &v0);
    double o0[4];
    if (oracle_eval(&c->st, &v0, o0) != 0)
        return 0;
    for (uint32_t k = 0; k < c->count; k++)
        if (!isfinite(o0[k]))
            return 0;
    if (!(sphere_dist(c, &v0) >= NEAR_DIST))
        return 0;
    {
        /* the camera-space normal's length: at least test_isa.c's ordinary range (its normal
         * matrices have singular values in [0.5, 2] and its normals lengths in [0.5, 1.5]).
         * Longer than MAX_NORMAL, the bound grows with the condition of R = I - 2 (N.I) N in
         * the rounding of its own operands: an error e in I (unit) or e |N| in N.I moves R by
         * up to e (1 + 2 |N|^2), where the bound is calibrated for |N| <= MAX_NORMAL; the FMA
         * of the fast tier and the separate products of the exact tier round N.I and I
         * differently, so their results differ by that much (issue 15, item 3:
         * fuzz/regress/kernels/fast-tier-long-normal-avx2, |N| about 1000). */
        tg_state ns = c->st;
        if (ns.api == TG_API_D3D) {
            ns.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            ns.stage[0].ttff = TG_TTFF_DISABLE;
        } else {
            ns.stage[0].gl_texgen[0] = ns.stage[0].gl_texgen[1] = ns.stage[0].gl_texgen[2] =
                TG_GL_NORMAL_MAP;
            ns.stage[0].gl_texgen[3] = TG_GL_NONE;
            for (int k = 0; k < 16; k++)
                ns.stage[0].texture[k] = (k % 5 == 0) ? 1.0f : 0.0f;
        }
        double nv[4];
        if (oracle_eval(&ns, &v0, nv) != 0)
            return 0;
        double nl = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        if (!(nl >= MIN_NORMAL) && nl != 0.0)
            return 0;
        if (nl > MAX_NORMAL && reads_reflection(&c->st))
            *amp *= (1.0 + 2.0 * nl * nl) / (1.0 + 2.0 * MAX_NORMAL * MAX_NORMAL);
    }
    if (c->st.api == TG_API_D3D && (c->st.stage[0].ttff & TG_TTFF_PROJECTED) &&
        c->st.projected == TG_PROJECTED_DIVIDE) {
        /* the divisor, undivided: well away from 0 relative to what it divides (test_isa.c's
         * ordinary inputs keep it >= 0.7) */
        tg_state keep = c->st;
        keep.projected = TG_PROJECTED_KEEP;
        double k4[4];
        int qi = divisor_index(c);
        if (qi < 0 || oracle_eval(&keep, &v0, k4) != 0)
            return 0;
        uint32_t q = (uint32_t)qi;
        double mag = 1.0;
        for (uint32_t k = 0; k <= q; k++)
            if (fabs(k4[k]) > mag)
                mag = fabs(k4[k]);
        if (!(fabs(k4[q]) >= MIN_DIVISOR * mag))
            return 0;
        *amp *= mag / fabs(k4[q]);
    }
    if (applies_texture(&c->st)) {
        /* rounding (and rsqrt) errors of the source vector pass through the texture matrix:
         * scale by its infinity norm (rows of the row-vector form), as test_isa.c's matrices
         * are rotations x scales in [0.5, 2] */
        double norm = 0.0;
        for (int r = 0; r < 4; r++) {
            double row = 0.0;
            for (int k = 0; k < 4; k++)
                row += fabs((double)c->st.stage[0].texture[4 * r + k]);
            if (row > norm)
                norm = row;
        }
        if (norm > 1.0)
            *amp *= norm;
    }
    /* the exact tier itself within its bound of the oracle: otherwise the vertex is outside the
     * domain the bounds are about (rounding amplified by the algorithm, not by the inputs) */
    if (!(scaled_diff(scalar, o0, c->count) <= g_bound[TG_TIER_EXACT][TG_ISA_SCALAR] * *amp))
        return 0;
    static const double deltas[2] = {0x1p-12, 0x1p-20};
    uint32_t seed = 12345u + (uint32_t)i;
    for (int d = 0; d < 2; d++) {
        for (int rep = 0; rep < 2; rep++) {
            tg_state st = c->st;
            perturb(&st.world[0][0], 64, deltas[d], &seed);
            perturb(st.view, 16, deltas[d], &seed);
            perturb(st.modelview, 16, deltas[d], &seed);
            perturb(&st.stage[0].eye_plane[0][0], 16, deltas[d], &seed);
            perturb(&st.stage[0].object_plane[0][0], 16, deltas[d], &seed);
            perturb(st.stage[0].texture, 16, deltas[d], &seed);
            float vf[S_COUNT];
            for (int s = 0; s < S_COUNT; s++)
                vf[s] = c->v[s][i];
            perturb(vf, S_COUNT, deltas[d], &seed);
            /* absolute perturbations too, of the size of each vector: relative ones keep zeros
             * and so structural relations (n.p = 0 for n = (a,0,0), p = (0,b,c) survives
             * every matrix, since N.P = n.p), while the float arithmetic breaks them */
            for (int g = 0; g < 2; g++) {
                float *q = vf + 3 * g;
                float mag = fmaxf(fabsf(q[0]), fmaxf(fabsf(q[1]), fabsf(q[2])));
                for (int k = 0; k < 3; k++) {
                    seed = seed * 1664525u + 1013904223u;
                    q[k] += (float)((seed >> 31) ? deltas[d] : -deltas[d]) * mag;
                }
            }
            oracle_vertex v = v0;
            v.x = (double)vf[S_X], v.y = (double)vf[S_Y], v.z = (double)vf[S_Z];
            v.nx = (double)vf[S_NX], v.ny = (double)vf[S_NY], v.nz = (double)vf[S_NZ];
            for (int k = 0; k < 3; k++)
                v.w[k] = (double)vf[S_W0 + k];
            for (int k = 0; k < 4; k++)
                v.tex[k] = (double)vf[S_T0 + k];
            double o[4];
            if (oracle_eval(&st, &v, o) != 0)
                return 0;
            if (!(scaled_diff(o, o0, c->count) <= KAPPA_MAX * deltas[d]))
                return 0;
        }
    }
    return 1;
}

/* ---------------------------------------------------------------------------------------------
 * checks
 */

static int is_identity(const float m[16])
{
    for (int k = 0; k < 16; k++)
        if (m[k] != ((k % 5 == 0) ? 1.0f : 0.0f))
            return 0;
    return 1;
}

/* Which output components are sphere-map s/t with no texture transform after them. */
static unsigned sphere_components(const tg_state *st)
{
    if (st->api == TG_API_D3D) {
        /* The SDK mappings are not in the list: they neither normalize the normal nor use an
         * orthonormal matrix (0.5 * (1 + n.m)), so [0,1] holds only for unit n and a rotation. */
        if (st->stage[0].texcoord_index == TG_TCI_SPHEREMAP &&
            (st->stage[0].ttff == TG_TTFF_DISABLE ||
             (st->stage[0].ttff == TG_TTFF_COUNT1 && st->count1 == TG_COUNT1_NO_TRANSFORM)))
            return 3u;
        return 0;
    }
    unsigned m = 0;
    if (is_identity(st->stage[0].texture))
        for (int k = 0; k < 2; k++)
            if (st->stage[0].gl_texgen[k] == TG_GL_SPHERE_MAP)
                m |= 1u << k;
    return m;
}

static void check_sphere(const fcase *c, const result *r, const char *who)
{
    unsigned m = sphere_components(&c->st);
    for (uint32_t k = 0; k < c->count && k < 2; k++) {
        if (!(m & (1u << k)))
            continue;
        for (size_t i = 0; i < c->n; i++) {
            float g = r->out[k][i];
            FUZZ_CHECK(isnan(g) || (g >= 0.0f && g <= 1.0f),
                       "%s: sphere-map component %u of vertex %zu = %.9g (0x%08x) outside [0,1]",
                       who, k, i, (double)g, (unsigned)bitsf(g));
        }
    }
}

/* On stderr, before a failed check: the case (state fields, layout, vertex i's inputs). */
static void describe(const fcase *c, size_t i)
{
    const tg_state *st = &c->st;
    fprintf(stderr,
            "case: api %d tier %d %s n %zu count %u flags 0x%x tex_count %u | d3d tci 0x%x ttff "
            "0x%x blend %u normalize %d local_viewer %d | gl texgen 0x%x 0x%x 0x%x 0x%x "
            "normalize %d rescale %d | policies sph %d nonlocal %d count1 %d blendn %d singular "
            "%d position %d projected %d\n",
            (int)st->api, (int)st->tier, c->aos ? "AoS" : "SoA", c->n, c->count, c->flags,
            c->tex_count, st->stage[0].texcoord_index, st->stage[0].ttff, st->vertex_blend,
            st->normalize_normals, st->local_viewer, st->stage[0].gl_texgen[0],
            st->stage[0].gl_texgen[1], st->stage[0].gl_texgen[2], st->stage[0].gl_texgen[3],
            st->gl_normalize, st->gl_rescale_normal, (int)st->spheremap, (int)st->nonlocal,
            (int)st->count1, (int)st->blend_normal, (int)st->singular, (int)st->position,
            (int)st->projected);
    if (i < c->n) {
        fprintf(stderr, "vertex %zu:", i);
        for (int s = 0; s < S_COUNT; s++)
            fprintf(stderr, " %a", (double)c->v[s][i]);
        fputc('\n', stderr);
    }
    const int d3d = st->api == TG_API_D3D;
    const float *m[6] = {d3d ? st->world[0] : st->modelview,
                         d3d ? st->view : &st->stage[0].eye_plane[0][0],
                         st->stage[0].texture,
                         d3d ? st->world[1] : &st->stage[0].object_plane[0][0],
                         st->world[2],
                         st->world[3]};
    static const char *const names[6] = {"world0|modelview", "view|eye_plane", "texture",
                                         "world1|object_plane", "world2", "world3"};
    int nm = d3d ? 3 + (int)st->vertex_blend : 4;
    for (int j = 0; j < nm; j++) {
        fprintf(stderr, "%s:", names[j]);
        for (int k = 0; k < 16; k++)
            fprintf(stderr, " %.9g", (double)m[j][k]);
        fputc('\n', stderr);
    }
}

/* ---------------------------------------------------------------------------------------------
 * the scalar reference against the oracle, with a bound that follows the condition
 *
 * The differential checks above compare ISAs with the scalar reference, so a defect of the
 * reference's own algorithm (shared by every ISA) passes them. Here the scalar result of up to
 * ORACLE_VERTICES vertices of every case is held against the double-precision oracle, on any
 * input (raw bits included: mixed scales, nearly singular matrices), with a bound from the
 * input's componentwise condition:
 *     |scalar_k - oracle_k| <= ORACLE_C u (cond_k + |oracle_k|) + ORACLE_C 2^-126
 * with u = 2^-24 and cond_k = sum_j |d oracle_k / d x_j| |x_j| over every input float x_j
 * (vertex values and matrix entries): what relative rounding of the inputs alone can move
 * component k, estimated by finite differences (x_j (1 + ORACLE_DELTA)) in the oracle. A quick
 * estimate (the whole input perturbed at once with random signs, twice) decides most vertices;
 * only where it would fail is cond_k taken input by input. Checked only where the estimate
 * means something: the oracle's result finite; the change under perturbation small against
 * the result (the linear regime: not at a discontinuity such as the sphere map's singular
 * point or the legacy loop's skip decision, which is exempt); no camera-space value (P with
 * its w, before any division, and each blended term of it, N
 * before and after normalization, the eye vector I = P / |P|, R, the products N_j I_j, the source vector before the
 * texture matrix and the transformed one before a PROJECTED division, the outputs, and the
 * entries of world*view and of the normal matrices the plan rounds to float) nonzero below
 * 2^-125 (and no world*view near singular, where rounding it to float decides between the
 * inverse and the policy's substitute: plan_matrices_normal; no blend weights summing in
 * magnitude beyond 16, where the float last weight loses their sum; and inside oracle_domain:
 * matrix and plane entries 0 or within [2^-40, 2^40], vertex values within [2^-100, 2^100]),
 * where a correct float evaluation holds absolute subnormal errors that no relative
 * perturbation of the inputs models; none above 2^120 (float need not represent them: the
 * README promises finite results only where the camera-space vectors are finite in float).
 * The bound's second term is the size of the terms that make the output (term_size: for
 * sphere maps the constant 0.5 that cancels near the rim, through the texture matrix). The
 * condition includes the rounding of the matrices the library computes per plan (world*view,
 * the normal matrices: oracle_set_jitter), which breaks structural relations such as
 * N.P = n.p that relative perturbations of the state alone keep. A non-finite scalar component
 * is a failure where every component of the oracle's result is well determined
 * (ORACLE_C u cond below max(1, |oracle|)), no texture matrix mixes them, and every
 * camera-space value is at most 2^100 (no float evaluation of it needs to overflow). */

#define ORACLE_VERTICES 5
#define ORACLE_C 64.0
#define ORACLE_DELTA 0x1p-20
#define ORACLE_TINY 0x1p-125
#define ORACLE_HUGE 0x1p100
#define ORACLE_RANGE 0x1p120 /* camera-space values beyond: float need not represent them */
#define ORACLE_MATRIX 0x1p40  /* matrix and plane entries: 0 or in [2^-40, 2^40] */
#define ORACLE_VERTEX 0x1p100 /* vertex values: 0 or in [2^-100, 2^100] */
#define ORACLE_WEIGHTS 16.0   /* the blend weights' magnitudes, the last one's included */

/* Every input float of a case: the state's matrices and planes and one vertex's values. */
typedef struct oinputs {
    tg_state st;
    float v[S_COUNT];
    float *x[6 * 16 + 4 * 16 + S_COUNT];
    int n;
} oinputs;

/* in->x: every nonzero input float of in itself (after a copy or a change of its state). */
static void oinputs_index(oinputs *in)
{
    in->n = 0;
    float *m[9] = {in->st.world[0],
                   in->st.world[1],
                   in->st.world[2],
                   in->st.world[3],
                   in->st.view,
                   in->st.modelview,
                   &in->st.stage[0].eye_plane[0][0],
                   &in->st.stage[0].object_plane[0][0],
                   in->st.stage[0].texture};
    for (int j = 0; j < 9; j++)
        for (int k = 0; k < 16; k++)
            if (m[j][k] != 0.0f)
                in->x[in->n++] = &m[j][k];
    for (int s = 0; s < S_COUNT; s++)
        if (in->v[s] != 0.0f)
            in->x[in->n++] = &in->v[s];
}

static void oinputs_init(oinputs *in, const fcase *c, size_t i)
{
    in->st = c->st;
    for (int s = 0; s < S_COUNT; s++)
        in->v[s] = c->v[s][i];
    oinputs_index(in);
}

/* The state that outputs the camera-space reflection vector R of st (no texture matrix). */
static void to_reflection(tg_state *st)
{
    for (int k = 0; k < 16; k++)
        st->stage[0].texture[k] = (k % 5 == 0) ? 1.0f : 0.0f;
    if (st->api == TG_API_D3D) {
        st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st->stage[0].ttff = TG_TTFF_DISABLE;
    } else {
        for (int k = 0; k < 3; k++)
            st->stage[0].gl_texgen[k] = TG_GL_REFLECTION_MAP;
        st->stage[0].gl_texgen[3] = TG_GL_NONE;
    }
}

static int oinputs_eval(const fcase *c, const oinputs *in, double o[4])
{
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.x = (double)in->v[S_X], v.y = (double)in->v[S_Y], v.z = (double)in->v[S_Z];
    v.nx = (double)in->v[S_NX], v.ny = (double)in->v[S_NY], v.nz = (double)in->v[S_NZ];
    for (int k = 0; k < 3; k++)
        v.w[k] = (double)in->v[S_W0 + k];
    for (int k = 0; k < 4; k++)
        v.tex[k] = (double)in->v[S_T0 + k];
    v.tex_count = case_tex_count(c);
    v.old_uv[0] = v.old_uv[1] = (double)PREFILL;
    return oracle_eval(&in->st, &v, o);
}

/* Perturbations beyond the inputs: the 16 entries of each world*view and the 9 of each normal
 * matrix, which the library rounds to float once per plan, and the last blend weight
 * (oracle_set_jitter). */
#define ORACLE_JITTER (64 + 36 + 1)

/* The oracle with every input j (and jitter entry j - in->n) scaled by (1 + sign_j delta), or
 * only the one j1 >= 0. The perturbed inputs are doubles rounded to float: delta = 2^-20
 * survives the rounding. */
static int perturbed(const fcase *c, oinputs *in, int j1, uint32_t *seed, double o[4])
{
    float keep[sizeof in->x / sizeof in->x[0]];
    double jit[ORACLE_JITTER] = {0};
    for (int j = 0; j < in->n + ORACLE_JITTER; j++) {
        double sg = 1.0;
        if (j1 < 0) {
            *seed = *seed * 1664525u + 1013904223u;
            sg = (*seed >> 31) ? 1.0 : -1.0;
        } else if (j != j1) {
            continue;
        }
        if (j >= in->n) {
            jit[j - in->n] = sg * ORACLE_DELTA;
            continue;
        }
        keep[j] = *in->x[j];
        *in->x[j] = (float)((double)keep[j] * (1.0 + sg * ORACLE_DELTA));
    }
    oracle_set_jitter(jit, jit + 64, jit + 100);
    int rc = oinputs_eval(c, in, o);
    oracle_set_jitter(NULL, NULL, NULL);
    for (int j = 0; j < in->n; j++)
        if (j1 < 0 || j == j1)
            *in->x[j] = keep[j];
    return rc;
}

/* Is v a value a float evaluation holds to its own relative precision: 0, or of magnitude in
 * [ORACLE_TINY, ORACLE_RANGE] (false for NaN and infinities)? */
static int normal_size(double v)
{
    double a = fabs(v);
    return a <= ORACLE_RANGE && !(a != 0.0 && a < ORACLE_TINY);
}

/* The determinant of wv's 3x3 (cofactor expansion, as src/mat.c and the oracle compute it),
 * with wv's entries first rounded to float if `rounded`; *rows = the product of its rows'
 * lengths. */
static double det3(const double wv[16], int rounded, double cof[3][3], double *rows)
{
    double m[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            m[r][c] = rounded ? (double)(float)wv[4 * r + c] : wv[4 * r + c];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1];
        }
    *rows = 1.0;
    for (int r = 0; r < 3; r++)
        *rows *= sqrt(m[r][0] * m[r][0] + m[r][1] * m[r][1] + m[r][2] * m[r][2]);
    return m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
}

/* Are the matrices the library makes once per plan from world*view (or the modelview) wv,
 * rounded to float, ones the oracle's double evaluation agrees with? wv itself and its normal
 * matrix (the inverse-transpose of its 3x3: cofactors / determinant) free of subnormal entries
 * (a subnormal entry keeps only a few bits, an absolute rounding no relative perturbation
 * models), and the 3x3 either singular in both the float-rounded and the double wv (the
 * policy's substitute on both sides) or, rounded to float, clear of singular: |det| above 2^-20
 * times its rows' lengths (nearer, rounding wv to float moves the inverse by more than a
 * sixteenth, or makes it singular where the double one is not, and the normal matrix jumps
 * between the inverse and the substitute). */
static int plan_matrices_normal(const double wv[16])
{
    for (int k = 0; k < 16; k++)
        if (!normal_size(wv[k]))
            return 0;
    double cof[3][3], cd[3][3], rows, rd;
    double det = det3(wv, 1, cof, &rows), dd = det3(wv, 0, cd, &rd);
    if ((det == 0.0 || !isfinite(det)) && (dd == 0.0 || !isfinite(dd)))
        return 1; /* not invertible on either side: the policy's substitute, wv's own entries */
    if (!(fabs(det) > 0x1p-20 * rows))
        return 0;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            if (!normal_size(cof[r][c] / det))
                return 0;
        }
    return 1;
}

/* The camera-space values of vertex i (see above): 0 if one is nonzero below ORACLE_TINY (or
 * the oracle fails), else 1; *big = their largest magnitude. */
static int camera_values(const fcase *c, const oinputs *in, double *big, double *lnn)
{
    oinputs q = *in;
    double P[4], Nr[4], N[4], R[4], V[4];
    tg_state *st = &q.st;
    *big = 0.0;
    if (st->api == TG_API_D3D && (st->stage[0].ttff & TG_TTFF_PROJECTED)) {
        /* the transformed vector before the PROJECTED division */
        st->projected = TG_PROJECTED_KEEP;
        if (oinputs_eval(c, &q, V) != 0)
            return 0;
        for (int k = 0; k < 4; k++)
            if (!normal_size(V[k]))
                return 0;
    }
    /* the source vector before the texture matrix */
    for (int k = 0; k < 16; k++)
        st->stage[0].texture[k] = (k % 5 == 0) ? 1.0f : 0.0f;
    st->stage[0].ttff = TG_TTFF_DISABLE;
    if (oinputs_eval(c, &q, V) != 0)
        return 0;
    for (int k = 0; k < 4; k++) {
        if (!normal_size(V[k]))
            return 0;
        *big = fmax(*big, fabs(V[k]));
    }
    if (st->api == TG_API_D3D) {
        /* P = sum_i w_i (p * world_i * view), all four components, before any division by w,
         * and each blended term */
        uint32_t nb = st->stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP ? 0 : st->vertex_blend;
        double wl = 1.0, P4[4] = {0, 0, 0, 0};
        const double p[4] = {(double)in->v[S_X], (double)in->v[S_Y], (double)in->v[S_Z], 1.0};
        for (uint32_t b = 0; b <= nb; b++) {
            double wb = wl;
            if (b < nb) {
                wb = (double)in->v[S_W0 + b];
                wl -= wb;
            }
            double wv[16];
            for (int j = 0; j < 4; j++)
                for (int k = 0; k < 4; k++) {
                    double a = 0.0;
                    for (int e = 0; e < 4; e++)
                        a += (double)in->st.world[b][4 * j + e] * (double)in->st.view[4 * e + k];
                    wv[4 * j + k] = a;
                }
            if (!plan_matrices_normal(wv))
                return 0;
            for (int k = 0; k < 4; k++) {
                double t = 0.0;
                for (int j = 0; j < 4; j++)
                    t += p[j] * wv[4 * j + k];
                /* the float evaluation forms t before it weights it (0 * inf is NaN) */
                double a = fabs(t * wb);
                if (fabs(t) > ORACLE_RANGE || a > ORACLE_RANGE || (a != 0.0 && a < ORACLE_TINY))
                    return 0;
                P4[k] += t * wb;
            }
            if (nb > 0 && in->st.blend_normal == TG_BLEND_NORMAL_PLAIN_3X3) {
                /* each matrix's normal n * WV_b (plain 3x3), unweighted and weighted */
                for (int k = 0; k < 3; k++) {
                    double t = 0.0;
                    for (int j = 0; j < 3; j++)
                        t += (double)in->v[S_NX + j] * wv[4 * j + k];
                    if (!(fabs(t) <= ORACLE_RANGE && fabs(t * wb) <= ORACLE_RANGE))
                        return 0;
                }
            } else if (nb > 0) { /* each matrix's normal n * NM_b, unweighted and weighted */
                oinputs one = *in;
                double nbv[4];
                one.st.vertex_blend = TG_VBLEND_DISABLE;
                memcpy(one.st.world[0], in->st.world[b], sizeof one.st.world[0]);
                one.st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
                one.st.stage[0].ttff = TG_TTFF_DISABLE;
                one.st.normalize_normals = 0;
                for (int k = 0; k < 16; k++)
                    one.st.stage[0].texture[k] = (k % 5 == 0) ? 1.0f : 0.0f;
                if (oinputs_eval(c, &one, nbv) != 0)
                    return 0;
                for (int k = 0; k < 3; k++)
                    if (!(fabs(nbv[k]) <= ORACLE_RANGE && fabs(nbv[k] * wb) <= ORACLE_RANGE))
                        return 0;
            }
        }
        for (int k = 0; k < 4; k++)
            if (!normal_size(P4[k]))
                return 0;
        if (st->stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP) {
            *lnn = 0.0;
            return 1; /* no camera-space vectors: n times the world-view, then the outputs */
        }
        st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
        if (oinputs_eval(c, &q, P) != 0)
            return 0;
        {
            oinputs r = q;
            to_reflection(&r.st);
            if (oinputs_eval(c, &r, R) != 0)
                return 0;
        }
        st->stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        if (oinputs_eval(c, &q, N) != 0)
            return 0;
        st->normalize_normals = 0;
        if (oinputs_eval(c, &q, Nr) != 0)
            return 0;
    } else {
        double mv[16];
        for (int k = 0; k < 16; k++)
            mv[k] = (double)in->st.modelview[k];
        if (!plan_matrices_normal(mv))
            return 0;
        for (int k = 0; k < 4; k++) {
            st->stage[0].gl_texgen[k] = TG_GL_EYE_LINEAR;
            for (int e = 0; e < 4; e++)
                st->stage[0].eye_plane[k][e] = k == e ? 1.0f : 0.0f;
        }
        if (oinputs_eval(c, &q, P) != 0) /* P, w included */
            return 0;
        if (!normal_size(P[3]))
            return 0;
        st->stage[0].gl_texgen[3] = TG_GL_NONE;
        {
            oinputs r = q;
            to_reflection(&r.st);
            if (oinputs_eval(c, &r, R) != 0)
                return 0;
        }
        for (int k = 0; k < 3; k++)
            st->stage[0].gl_texgen[k] = TG_GL_NORMAL_MAP;
        if (oinputs_eval(c, &q, N) != 0)
            return 0;
        st->gl_normalize = st->gl_rescale_normal = 0;
        if (oinputs_eval(c, &q, Nr) != 0)
            return 0;
    }
    double lp = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
    *lnn = sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
    double vals[18];
    for (int k = 0; k < 3; k++) {
        vals[k] = P[k];
        vals[3 + k] = Nr[k];
        vals[6 + k] = N[k];
        vals[9 + k] = R[k];
        vals[12 + k] = lp > 0.0 ? N[k] * (P[k] / lp) : 0.0;
        vals[15 + k] = lp > 0.0 ? P[k] / lp : 0.0; /* the eye vector I */
    }
    for (int k = 0; k < 18; k++) {
        if (!normal_size(vals[k]))
            return 0;
        *big = fmax(*big, fabs(vals[k]));
    }
    return 1;
}

/* Does the oracle's result for the state of `in` stay in its linear regime under two random
 * perturbations of every input (see perturbed())? which = 0: the vector (0..2) as a whole
 * moves by at most 2^-8 of its length; which = k + 1: component k moves by at most 2^-8 of
 * itself. in->x is rebuilt for in's own state. */
static int linear_regime(const fcase *c, oinputs *in, int which, uint32_t *seed)
{
    oinputs_index(in);
    double r0[4], r1[4];
    if (oinputs_eval(c, in, r0) != 0)
        return 0;
    for (int rep = 0; rep < 2; rep++) {
        if (perturbed(c, in, -1, seed, r1) != 0)
            return 0;
        double d, l;
        if (which == 0) {
            d = sqrt((r1[0] - r0[0]) * (r1[0] - r0[0]) + (r1[1] - r0[1]) * (r1[1] - r0[1]) +
                     (r1[2] - r0[2]) * (r1[2] - r0[2]));
            l = sqrt(r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2]);
        } else {
            d = fabs(r1[which - 1] - r0[which - 1]);
            l = fabs(r0[which - 1]);
        }
        if (!(d <= 0x1p-8 * l))
            return 0;
    }
    return 1;
}

/* The size of the terms that make output component k besides what the condition counts: the
 * value itself, and for sphere maps (s = 0.5 + 0.5 R'x / |R'|, the SDK's 0.5 (1 + N.m)) the
 * constants 0.5 that cancel near the rim, carried through a texture matrix's column k. NaN
 * where no bound applies: a PROJECTED division of sphere-map values (the absolute error of s, t
 * amplified by 1 / q). */
static int sphere_state(const tg_state *st)
{
    if (st->api == TG_API_D3D)
        return st->stage[0].texcoord_index == TG_TCI_SPHEREMAP ||
               st->stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP;
    return st->stage[0].gl_texgen[0] == TG_GL_SPHERE_MAP ||
           st->stage[0].gl_texgen[1] == TG_GL_SPHERE_MAP;
}

static double term_size(const fcase *c, const double o[4], uint32_t k, double amp)
{
    const tg_state *st = &c->st;
    if (!sphere_state(st))
        return fabs(o[k]);
    if (st->api == TG_API_D3D && (st->stage[0].ttff & TG_TTFF_PROJECTED))
        return (double)NAN;
    double col = 1.0;
    if (applies_texture(st)) {
        col = 0.0;
        for (int r = 0; r < 4; r++)
            col += fabs((double)st->stage[0].texture[4 * r + k]);
    }
    return fmax(fabs(o[k]), col) * amp;
}

/* The check's domain: every matrix and plane entry the state reads 0 or of magnitude in
 * [2^-40, 2^40], and vertex i's positions, normals and texcoords 0 or in [2^-100, 2^100].
 * Mixed scales (components 2^200 apart), mixed-scale and nearly singular matrices are inside;
 * outside are the matrices whose products with each other or with the vertex reach the float
 * range's ends (entries of 2^-107 times 2^-107, 5e33 rows that round to singular), where a
 * float evaluation's own overflow, underflow and rounding to singular decide the result and the
 * gates above would have to model every one. */
static int oracle_domain(const fcase *c, size_t i)
{
    const float *m[6];
    int nm = state_matrices(&c->st, c->blend, m);
    for (int j = 0; j < nm; j++)
        for (int k = 0; k < 16; k++) {
            double a = fabs((double)m[j][k]);
            if (a != 0.0 && !(a >= 1.0 / ORACLE_MATRIX && a <= ORACLE_MATRIX))
                return 0;
        }
    for (int s = 0; s < S_COUNT; s++) {
        if (s >= S_W0 && s <= S_W2)
            continue;
        double a = fabs((double)c->v[s][i]);
        if (a != 0.0 && !(a >= 1.0 / ORACLE_VERTEX && a <= ORACLE_VERTEX))
            return 0;
    }
    return 1;
}

static void check_oracle(const fcase *c, const result *want)
{
    if (is_legacy(&c->st) || want->status != TG_OK)
        return;
    for (size_t i = 0; i < c->n; i++) {
        if (i >= ORACLE_VERTICES - 1 && i != c->n - 1)
            continue;
        /* blend weights far from [0, 1]: the float last weight 1 - w0 - ... keeps the sum of
         * the weights only to |w| 2^-24 (w0 = 2^51: 1 - w0 rounds to -w0, the sum is 0, not 1),
         * a discrete loss that no first-order perturbation shows */
        if (c->st.api == TG_API_D3D && c->blend > 0 &&
            c->st.stage[0].texcoord_index != TG_TCI_SDK_SPHEREMAP) {
            double wsum = 0.0, last = 1.0;
            for (uint32_t b = 0; b < c->blend; b++) {
                wsum += fabs((double)c->v[S_W0 + b][i]);
                last -= (double)c->v[S_W0 + b][i];
            }
            if (!(wsum + fabs(last) <= ORACLE_WEIGHTS))
                continue;
        }
        if (!oracle_domain(c, i))
            continue;
        oinputs in;
        oinputs_init(&in, c, i);
        double o[4];
        if (oinputs_eval(c, &in, o) != 0)
            continue;
        int ok = 1;
        for (uint32_t k = 0; k < c->count; k++)
            ok &= normal_size(o[k]);
        double big, lnn;
        if (!ok || !camera_values(c, &in, &big, &lnn))
            continue;
        /* sphere maps: the error of a float evaluation grows like eps / dist near the singular
         * direction (README; tests/test_hardcases.c's bound 16 u (1 + 2 |N|^2) / dist), where
         * R's own rounding, not the inputs', decides the direction of R - R_s */
        double amp = 1.0;
        if (sphere_state(&c->st) && c->st.stage[0].texcoord_index != TG_TCI_SDK_SPHEREMAP) {
            oracle_vertex ov;
            oracle_in(c, i, &ov);
            amp = 1.0 + (1.0 + 2.0 * lnn * lnn) / sphere_dist(c, &ov);
            if (!(amp < (double)INFINITY))
                continue; /* at the singular point: (0.5, 0.5) by policy, tested elsewhere */
        }
        /* quick estimate: two random-sign perturbations of every input */
        double cond[4] = {0, 0, 0, 0}, po[4];
        uint32_t seed = 0x9E3779B9u ^ (uint32_t)i;
        for (int rep = 0; rep < 2 && ok; rep++) {
            ok = perturbed(c, &in, -1, &seed, po) == 0;
            for (uint32_t k = 0; k < c->count && ok; k++)
                cond[k] = fmax(cond[k], fabs(po[k] - o[k]) / ORACLE_DELTA);
        }
        /* a sphere map is a nonlinear function of R, a PROJECTED division of the undivided
         * vector: those in their linear regime too (an R or a divisor whose float evaluation is
         * noise, e.g. N.I or N.z cancelling to far below its terms, may land where the map is
         * steep or the divisor 0 although the oracle's is not there) */
        if (ok && sphere_state(&c->st) && c->st.stage[0].texcoord_index != TG_TCI_SDK_SPHEREMAP) {
            oinputs rin = in;
            to_reflection(&rin.st);
            ok = linear_regime(c, &rin, 0, &seed);
        }
        if (ok && c->st.api == TG_API_D3D && (c->st.stage[0].ttff & TG_TTFF_PROJECTED) &&
            c->st.projected == TG_PROJECTED_DIVIDE) {
            oinputs kin = in;
            kin.st.projected = TG_PROJECTED_KEEP;
            ok = divisor_index(c) >= 0 && linear_regime(c, &kin, 1 + divisor_index(c), &seed);
        }
        if (!ok)
            continue;
        int pass = 1;
        for (uint32_t k = 0; k < c->count; k++) {
            double g = (double)want->out[k][i];
            double b = ORACLE_C * 0x1p-24 * (cond[k] + term_size(c, o, k, amp)) + ORACLE_C * 0x1p-126;
            pass &= isfinite(g) && fabs(g - o[k]) <= b; /* (false for a NaN bound) */
        }
        if (pass)
            continue;
        /* precise: input by input */
        double sum[4] = {0, 0, 0, 0};
        for (int j = 0; j < in.n + ORACLE_JITTER && ok; j++) {
            ok = perturbed(c, &in, j, &seed, po) == 0;
            for (uint32_t k = 0; k < c->count && ok; k++)
                sum[k] += fabs(po[k] - o[k]) / ORACLE_DELTA;
        }
        if (!ok)
            continue;
        /* a non-finite component is judged only where no other one can carry a float
         * overflow into it: every component well determined, and no texture matrix mixing
         * them (a source component that overflows times a 0 entry is NaN, as IEEE says) */
        int determined = !applies_texture(&c->st) || is_identity(c->st.stage[0].texture);
        for (uint32_t k = 0; k < c->count; k++)
            determined &= ORACLE_C * 0x1p-24 * fmax(cond[k], sum[k]) < fmax(1.0, fabs(o[k]));
        for (uint32_t k = 0; k < c->count; k++) {
            double cd = fmax(cond[k], sum[k]);
            /* the linear regime: the perturbation moves the result by a small fraction of it */
            if (!(cd * ORACLE_DELTA <= 0x1p-8 * fmax(1.0, fabs(o[k]))))
                continue;
            double ts = term_size(c, o, k, amp);
            if (isnan(ts))
                continue;
            double g = (double)want->out[k][i];
            double b = ORACLE_C * 0x1p-24 * (cd + ts) + ORACLE_C * 0x1p-126;
            if (!isfinite(g) && !(big <= ORACLE_HUGE && determined))
                continue;
            if (fabs(g - o[k]) <= b)
                continue;
            describe(c, i);
            FUZZ_CHECK(fabs(g - o[k]) <= b,
                       "scalar reference vs oracle, vertex %zu component %u: %.9g, oracle %.9g "
                       "(error %.3g > bound %.3g; condition %.3g)",
                       i, k, g, o[k], fabs(g - o[k]), b, cd);
        }
    }
}

static void compare(const fcase *c, const result *want, const result *got, tg_isa isa)
{
    const char *name = tg_isa_name(isa);
    tg_tier tier = c->st.tier;
    for (size_t i = 0; i < c->n; i++) {
        if (tier == TG_TIER_EXACT || tier == TG_TIER_PRECISE) { /* bit-identical tiers */
            for (uint32_t k = 0; k < c->count; k++) {
                float w = want->out[k][i], g = got->out[k][i];
                FUZZ_CHECK(bitsf(w) == bitsf(g) || (isnan(w) && isnan(g)),
                           "%s tier, %s vs scalar, vertex %zu component %u: scalar %.9g "
                           "(0x%08x), %s %.9g (0x%08x)",
                           tier == TG_TIER_EXACT ? "exact" : "precise", name, i, k, (double)w,
                           (unsigned)bitsf(w), name, (double)g, (unsigned)bitsf(g));
            }
            continue;
        }
        double w[4], g[4];
        int finite = 1, untouched_w = 1, untouched_g = 1;
        for (uint32_t k = 0; k < c->count; k++) {
            w[k] = (double)want->out[k][i];
            g[k] = (double)got->out[k][i];
            finite &= isfinite(w[k]) != 0;
            if (k < 2) {
                untouched_w &= want->out[k][i] == PREFILL;
                untouched_g &= got->out[k][i] == PREFILL;
            }
        }
        if (!finite)
            continue;
        if (is_legacy(&c->st) && untouched_w != untouched_g)
            continue; /* the skip decision (nz' > 0) may differ between tiers */
        double e = scaled_diff(g, w, c->count);
        double bound = g_bound[tier][isa] + g_bound[TG_TIER_EXACT][isa];
        if (e <= bound)
            continue;
        double amp;
        if (!well_conditioned(c, i, w, &amp))
            continue;
        bound *= amp * SLACK;
        if (e <= bound)
            continue;
        describe(c, i);
        {
            oracle_vertex ov;
            oracle_in(c, i, &ov);
            double o[4] = {0, 0, 0, 0};
            oracle_eval(&c->st, &ov, o);
            fprintf(stderr,
                    "oracle (%.9g %.9g %.9g %.9g): scalar's scaled error %.3g, %s's %.3g "
                    "(amplification %.3g)\n",
                    o[0], o[1], o[2], o[3], scaled_diff(w, o, c->count), name,
                    scaled_diff(g, o, c->count), amp);
        }
        FUZZ_CHECK(e <= bound,
                   "%s tier, %s vs scalar, vertex %zu: scaled error %.3g > bound %.3g: scalar "
                   "(%.9g %.9g %.9g %.9g) %s (%.9g %.9g %.9g %.9g)",
                   tier == TG_TIER_FAST ? "fast" : "approx", name, i, e, bound, w[0],
                   c->count > 1 ? w[1] : 0.0, c->count > 2 ? w[2] : 0.0,
                   c->count > 3 ? w[3] : 0.0, name, g[0], c->count > 1 ? g[1] : 0.0,
                   c->count > 2 ? g[2] : 0.0, c->count > 3 ? g[3] : 0.0);
    }
}

int fuzz_kernels_one(const uint8_t *data, size_t size)
{
    fcase c;
    static result want, got; /* 1.1 KiB each */
    if (decode(data, size, &c) != 0) {
        fcase_free(&c);
        return 0;
    }
    tg_plan *ref = NULL;
    if (tg_plan_create(&c.st, &ref) != TG_OK) {
        FUZZ_CHECK(ref == NULL, "rejected state left a plan");
        fcase_free(&c);
        return 0;
    }
    FUZZ_CHECK(tg_plan_set_isa(ref, TG_ISA_SCALAR) == TG_OK, "scalar refused");
    FUZZ_CHECK(tg_plan_tier(ref) == c.st.tier, "plan tier");
    run(&c, ref, &want, "scalar");
    tg_plan_destroy(ref);
    if (want.status == TG_ERR_COMPONENTS) {
        FUZZ_CHECK(c.count == 1, "scalar: TG_ERR_COMPONENTS for count %u", c.count);
    } else {
        FUZZ_CHECK(want.status == TG_OK, "scalar: status %s (%d) for a valid plan and buffers",
                   tg_status_str(want.status), (int)want.status);
        check_sphere(&c, &want, "scalar");
        check_oracle(&c, &want);
    }

    static const tg_isa isas[] = {TG_ISA_SSE2, TG_ISA_AVX2, TG_ISA_AVX512};
    for (size_t j = 0; j < sizeof isas / sizeof isas[0]; j++) {
        tg_isa isa = isas[j];
        if (!tg_isa_supported(isa))
            continue;
        tg_plan *p = NULL;
        FUZZ_CHECK(tg_plan_create(&c.st, &p) == TG_OK, "second tg_plan_create failed");
        FUZZ_CHECK(tg_plan_set_isa(p, isa) == TG_OK, "tg_plan_set_isa(%s) refused",
                   tg_isa_name(isa));
        FUZZ_CHECK(tg_plan_isa(p) == isa, "tg_plan_isa");
        run(&c, p, &got, tg_isa_name(isa));
        tg_plan_destroy(p);
        FUZZ_CHECK(got.status == want.status, "%s: status %s, scalar %s", tg_isa_name(isa),
                   tg_status_str(got.status), tg_status_str(want.status));
        if (got.status != TG_OK)
            continue;
        check_sphere(&c, &got, tg_isa_name(isa));
        compare(&c, &want, &got, isa);
    }
    fcase_free(&c);
    return 0;
}

FUZZ_ENTRY(fuzz_kernels_one)
