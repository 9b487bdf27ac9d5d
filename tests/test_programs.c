/* test_programs.c - a table-driven sweep over the fixed-function state a wrapper passes through,
 * checking that every plan (tg_plan_create's, and tg_plan_create_general's: nothing folded or
 * fused, the block path) gives what the double-precision oracle (tests/oracle.c, written from
 * texgen.h) says, on every ISA, tier, vertex count and stream layout.
 *
 * Families (one cmocka test each, named so that a failure says which part of the state space
 * failed):
 *  d3d_passthru    PASSTHRU x TTFF (DISABLE, COUNT1..4, each with and without PROJECTED) x
 *                  texture matrix (identity, affine, zeros-and-ones, projective) x size of the
 *                  set read 0..4 x output count 1..4 x LOCALVIEWER 0/1 x NORMALIZENORMALS 0/1 x
 *                  VERTEXBLEND (DISABLE, 0WEIGHTS, 1..3WEIGHTS): the full product;
 *  d3d_normal, d3d_position, d3d_reflection, d3d_spheremap
 *                  the same product without the size (the set read has a random size);
 *  d3d_sdk         SDK_SPHEREMAP and LEGACY_SDK_SPHEREMAP over the same product: the states
 *                  texgen.h refuses (a texture transform, blending) must be refused by
 *                  tg_plan_create and tg_plan_create_general alike (the oracle says which), an
 *                  output count of 1 must be TG_ERR_COMPONENTS with nothing written;
 *  gl_linear       S,T,R,Q each NONE, OBJECT_LINEAR or EYE_LINEAR (81 mixes) x GL_NORMALIZE /
 *                  GL_RESCALE_NORMAL (none, normalize, rescale, both) x texture matrix
 *                  (identity, general) (full product), the size of set 0 rotating through
 *                  0..4 so that every mix meets every size;
 *  gl_maps         the mixes with SPHERE_MAP (S, T), REFLECTION_MAP and NORMAL_MAP (S, T, R)
 *                  (459 mixes), otherwise as gl_linear;
 *  stages_d3d, stages_gl
 *                  random states of 2..8 stages (units), each stage drawn from the D3D (GL)
 *                  space above, every output checked.
 * Secondary dimensions are drawn per state from the state's own seeded RNG and printed with
 * it: the sphere-map, non-local-viewer, COUNT1, PROJECTED and blended-normal policies; the view
 * (affine, or projective with POSITION_RAW or POSITION_DIVIDE_W); the input set a D3D stage
 * reads (0..7, and 8 or 0xFFFF for a missing set); the other sets' sizes; GL's enable bits (a
 * quarter of the states disable random coordinates); invalid values in the stages past
 * stage_count (half the states); the output flags (default, STREAM, CACHED, WRITE_COMBINED,
 * rotated over the runs); n in {1, 3, 17, 64, 100, 1000}; and whether the precise tier runs
 * (a quarter of the states).
 *
 * Vertices: positions in [-1,1]^3; normals of random direction, half of unit length, half of
 * length [0.5,1.5], 1 in 64 the zero vector; blend weights positive, summing (with the implied
 * last one) to 1; texcoords in [-1,1] (w in [0.5,1.5]). World = rotation x anisotropic scale
 * [0.5,2] + translation [-1,1], worlds 1..3 small rotations of world 0, camera 10 units away
 * (as tests/isa_cases.h's "ordinary" distribution, so no step but the ones bounded below is
 * ill-conditioned). SoA inputs are arrays of exactly n floats that end at a PROT_NONE page
 * (tu_guard_alloc_end), the interleaved input (position, the weights the blend reads, normal,
 * each set's floats, packed like an FVF) too: a read past vertex n-1 faults.
 *
 * For every state, every ISA the CPU has (the others print "isa X: skipped"), tiers exact, fast
 * and approx (and precise for a quarter of the states), both plans, tg_run_soa and tg_run_aos:
 *  1. exact: every ISA's output equals the scalar ISA's bit for bit (planned and general plan
 *     each), the general plan's equals the planned one's bit for bit except where
 *     texgen_tools.h allows it (an identity texture matrix the planned plan skips, GL and D3D
 *     COUNT4: the sign of a zero), SoA equals AoS bit for bit; precise likewise across ISAs
 *     and paths (texgen.h: bit-identical on every ISA);
 *  2. every tier against the oracle: |got - want| <= B * mag per component, with
 *       mag = max(1, |want|, cond): cond is the component's condition under rounding of its
 *       inputs: without a texture matrix V = max(1, max_r m_r), m_r = |v_r| of the source
 *       vector v, or for GL's linear planes the sum of |plane_j * p_j| (cancellation); with a
 *       matrix V * sum_r |T_rc|; after PROJECTED DIVIDE's division by q, the perturbation
 *       bound (cond_c + |t_c / q| cond_q) / (|q| - dq) with dq the divisor's possible error
 *       (0 for a copied texcoord, float rounding 6e-6 cond_q where no estimate touches it, else
 *       B cond_q); where dq >= |q| / 2 the quotient has no bound (counted and printed);
 *     B from README's tier table ("enforced bound (scaled)"): exact and fast 6e-6 (every
 *     ISA; the scalar ISA computes exact in every float tier), approx 4e-3 (sse2, avx2:
 *     rsqrtps) and 1e-3 (avx512: vrsqrt14ps), precise 1.2e-7 (tests/test_precise.c's bound;
 *     the double oracle's own error is far below it). Sphere-map vertices whose reflection
 *     vector lies within 0.1 of the map's singular direction, and legacy-SDK vertices with
 *     |nz'| < 1e-3, have no bound (the mappings are discontinuous there): left out of 2 and 3,
 *     not of 1;
 *  3. the components the state makes constant, by texgen.h's "What is computed" (written here
 *     from it, and cross-checked against the oracle): D3D's padding zeros without a matrix
 *     ((t0..tk-1, 0...), (N, 0), the sphere map's (u, v, 0, 0)), COUNTn's zeroed components
 *     n..3, PROJECTED DIVIDE's 1 in the divisor's slot and in w, KEEP's copy of the divisor
 *     into w where it is itself constant, a missing set's zeros, the SDK mappings' (0, 1), the
 *     legacy loop's untouched outputs, GL's (0,0,0,1) padding through an identity texture
 *     matrix: exactly those bits (+0, 1) in every tier; and components that are copies of an
 *     input (D3D PASSTHRU without a matrix or PROJECTED, GL NONE through an identity matrix):
 *     exactly the input;
 *  4. SoA outputs have canary zones of 16 floats before and after, interleaved outputs a
 *     canary float before and after every vertex's slots and 64 bytes before and after the
 *     buffer, every other float is prefilled: nothing outside [0, n) x count may change, and a
 *     refused run changes nothing.
 * Each family prints its state count (accepted, refused), the cases and runs per ISA and tier,
 * the largest error / bound per tier, the documented exceptions it met and its time. Failures
 * print the state, ISA, tier, plan, path, n, vertex (and its inputs), component, expected and
 * got (the first 12 per family; TEXGEN_REPORTS=N for more); a fault (a read past an input's
 * guard page) prints the case running before cmocka fails the test. Deterministic: tu_seed()
 * (TEXGEN_SEED; passes on other seeds too). TEXGEN_VERBOSE=1 adds where each largest error
 * occurred. Runtime: about 20 s natively (-O2 or -O3), 1.5 min under ASan+UBSan, 4.5-7.5 min
 * under qemu-user. TEXGEN_PROGRAMS_SAMPLE=N runs 1 state in N (the same states a full sweep
 * runs, chosen by a hash of the case); under valgrind (its LD_PRELOAD) N defaults to 8
 * (2 min instead of about 20), and every family prints how many states it left out.
 *
 * The suite was checked to fail, each time in the families concerned, on 17 mutations of the
 * library made in a scratch copy: COUNT3|PROJECTED's 1 missing (SIMD), a zero-divisor
 * threshold of 1e-3 (SIMD), a tail store one lane short, Q of GL NONE forced to 1 (SIMD), the
 * documented non-local formula's sign (scalar reference), the general plan skipping GL's
 * texture matrix, interleaved count-3 outputs writing a 4th float, the camera-space normal's w
 * as 1 without a matrix (SIMD), an identity COUNT3 matrix folded away, the streaming head of
 * one vertex skipped, several stages blending with stage 0's weight count, FMA in the exact
 * tier, fast without its Newton step, a 1-ulp change of the block path's padding 1, a 2^-25
 * change of the precise tier's SIMD stores, the legacy loop's skipped vertices written by
 * interleaved runs, a tail loading a whole vector (faults on the guard page). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "isa_cases.h"

#define NMAX 1000
#define PAD 16             /* canary floats on each side of every SoA output */
#define CANARY 0x7FA1C0DEu /* a signalling NaN with a payload no kernel produces */
#define OLD (-7.0f)        /* every output float is prefilled with it (the legacy loop keeps it) */
#define NEAR_DIST 0.1
#define LEGACY_EPS 1e-3
#define AOS_GUARD 64                    /* bytes of canaries before and after the AoS output */
#define AOS_MAXSTRIDE (8 + 16 * TG_MAX_STAGES) /* canary, 8 slots of 4 floats, canary */
#define AIN_MAXF (9 + 4 * TG_MAX_SETS)  /* floats per interleaved input vertex at most */

static const size_t g_ns[] = {1, 3, 17, 64, 100, 1000};
#define NNS (sizeof g_ns / sizeof g_ns[0])

static const tg_isa g_isas[4] = {TG_ISA_SCALAR, TG_ISA_SSE2, TG_ISA_AVX2, TG_ISA_AVX512};
static const tg_tier g_tiers[4] = {TG_TIER_EXACT, TG_TIER_FAST, TG_TIER_APPROX, TG_TIER_PRECISE};
static const uint32_t g_flag_rot[4] = {0, TG_OUT_STREAM, TG_OUT_CACHED, TG_OUT_WRITE_COMBINED};

static const uint32_t g_ttff10[10] = {
    TG_TTFF_DISABLE,
    TG_TTFF_COUNT1,
    TG_TTFF_COUNT2,
    TG_TTFF_COUNT3,
    TG_TTFF_COUNT4,
    TG_TTFF_DISABLE | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT1 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT2 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT3 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT4 | TG_TTFF_PROJECTED,
};
static const uint32_t g_blend5[5] = {TG_VBLEND_DISABLE, TG_VBLEND_0WEIGHTS, TG_VBLEND_1WEIGHTS,
                                     TG_VBLEND_2WEIGHTS, TG_VBLEND_3WEIGHTS};

enum { MK_IDENTITY, MK_AFFINE, MK_ZERO_ONE, MK_PROJECTIVE, MK_COUNT };
static const char *const g_mk_name[MK_COUNT] = {"identity", "affine", "zeros-ones", "projective"};

static int g_verbose;
static unsigned long g_max_reports = 12;
/* 1 state in g_sample runs (TEXGEN_PROGRAMS_SAMPLE; 8 under valgrind, whose memcheck of
 * scripts/sanitize.sh would take half an hour over the whole product) */
static unsigned long g_sample = 1;

/* ---------------------------------------------------------------------------------------------
 * small helpers
 */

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

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int is_sdk(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

static const char *ttff_name(uint32_t ttff, char *buf, size_t len)
{
    uint32_t c = ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    const char *p = (ttff & TG_TTFF_PROJECTED) ? "|PROJECTED" : "";
    if (c == 0)
        snprintf(buf, len, "DISABLE%s", p);
    else if (c <= 4)
        snprintf(buf, len, "COUNT%u%s", (unsigned)c, p);
    else
        snprintf(buf, len, "0x%x", (unsigned)ttff);
    return buf;
}

static const char *blend_name(uint32_t b)
{
    switch (b) {
    case TG_VBLEND_DISABLE:
        return "DISABLE";
    case TG_VBLEND_0WEIGHTS:
        return "0WEIGHTS";
    case TG_VBLEND_1WEIGHTS:
        return "1WEIGHTS";
    case TG_VBLEND_2WEIGHTS:
        return "2WEIGHTS";
    case TG_VBLEND_3WEIGHTS:
        return "3WEIGHTS";
    }
    return "?";
}

/* weights per vertex that a blend reads */
static unsigned blend_weights(uint32_t b)
{
    return b >= 1u && b <= 3u ? (unsigned)b : 0u;
}

static int mat_is_identity(const float t[16])
{
    for (int k = 0; k < 16; k++)
        if (fbits(t[k]) != fbits((k % 5 == 0) ? 1.0f : 0.0f))
            return 0;
    return 1;
}

/* ---------------------------------------------------------------------------------------------
 * input buffers: one set per n, each array exactly n floats ending at a guard page
 */

enum { F_X, F_Y, F_Z, F_NX, F_NY, F_NZ, F_W0, F_W1, F_W2, F_T0, F_COUNT = F_T0 + 4 * TG_MAX_SETS };
#define FT(set, c) (F_T0 + 4 * (set) + (c))

typedef struct inbuf {
    size_t n;
    float *f[F_COUNT];
    float *aos; /* AIN_MAXF * n floats; the used part ends at the guard page */
} inbuf;

static inbuf g_in[NNS];

static void inbufs_alloc(void)
{
    for (size_t k = 0; k < NNS; k++) {
        if (g_in[k].aos)
            continue;
        g_in[k].n = g_ns[k];
        for (int j = 0; j < F_COUNT; j++) {
            g_in[k].f[j] = tu_guard_alloc_end(g_ns[k]);
            if (!g_in[k].f[j])
                abort();
        }
        g_in[k].aos = tu_guard_alloc_end(AIN_MAXF * g_ns[k]);
        if (!g_in[k].aos)
            abort();
    }
}

static void inbufs_free(void)
{
    for (size_t k = 0; k < NNS; k++) {
        for (int j = 0; j < F_COUNT; j++)
            tu_guard_free(g_in[k].f[j]);
        tu_guard_free(g_in[k].aos);
        memset(&g_in[k], 0, sizeof g_in[k]);
    }
}

/* n random vertices, k blend weights each (the implied last one positive too) */
static void gen_vertices(tu_rng *r, inbuf *b, unsigned k)
{
    for (size_t i = 0; i < b->n; i++) {
        b->f[F_X][i] = (float)tu_uniform(r, -1.0, 1.0);
        b->f[F_Y][i] = (float)tu_uniform(r, -1.0, 1.0);
        b->f[F_Z][i] = (float)tu_uniform(r, -1.0, 1.0);
        double nv[3];
        tu_unit_vector(r, nv);
        uint64_t kind = tu_next(r) % 64;
        double len = kind == 0 ? 0.0 : (kind & 1) ? 1.0 : tu_uniform(r, 0.5, 1.5);
        for (int c = 0; c < 3; c++)
            b->f[F_NX + c][i] = (float)(nv[c] * len);
        double wp[4], s2 = 0.0;
        for (int j = 0; j < 4; j++)
            wp[j] = tu_uniform(r, 0.05, 1.0);
        for (unsigned j = 0; j <= k && j < 4; j++)
            s2 += wp[j];
        for (int j = 0; j < 3; j++)
            b->f[F_W0 + j][i] = (float)(wp[j] / s2);
        for (int s = 0; s < TG_MAX_SETS; s++) {
            for (int c = 0; c < 3; c++)
                b->f[FT(s, c)][i] = (float)tu_uniform(r, -1.0, 1.0);
            b->f[FT(s, 3)][i] = (float)tu_uniform(r, 0.5, 1.5);
        }
    }
}

static void soa_in_of(const inbuf *b, const uint32_t size[], unsigned k, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = b->f[F_X], in->y = b->f[F_Y], in->z = b->f[F_Z];
    in->nx = b->f[F_NX], in->ny = b->f[F_NY], in->nz = b->f[F_NZ];
    for (unsigned j = 0; j < k && j < 3; j++)
        in->weight[j] = b->f[F_W0 + j];
    for (int s = 0; s < TG_MAX_SETS; s++) {
        in->texcoord_size[s] = size[s];
        for (uint32_t c = 0; c < size[s] && c < 4; c++)
            in->texcoord[s][c] = b->f[FT(s, c)];
    }
}

/* The same vertices interleaved, packed like an FVF vertex: position, the k weights, normal,
 * each set's size[s] floats; the last vertex ends at the guard page. */
static void aos_in_of(inbuf *b, const uint32_t size[], unsigned k, tg_aos_in *in)
{
    size_t sf = 6 + k;
    for (int s = 0; s < TG_MAX_SETS; s++)
        sf += size[s];
    float *base = b->aos + (AIN_MAXF - sf) * b->n;
    const size_t stride = sf * sizeof(float);
    for (size_t i = 0; i < b->n; i++) {
        float *v = base + i * sf;
        size_t o = 0;
        for (int c = 0; c < 3; c++)
            v[o++] = b->f[F_X + c][i];
        for (unsigned j = 0; j < k; j++)
            v[o++] = b->f[F_W0 + j][i];
        for (int c = 0; c < 3; c++)
            v[o++] = b->f[F_NX + c][i];
        for (int s = 0; s < TG_MAX_SETS; s++)
            for (uint32_t c = 0; c < size[s]; c++)
                v[o++] = b->f[FT(s, c)][i];
    }
    memset(in, 0, sizeof *in);
    in->position = (tg_aos_stream){base, 0, stride};
    if (k)
        in->weights = (tg_aos_stream){base, 12, stride};
    in->weight_count = k;
    in->normal = (tg_aos_stream){base, 12 + 4 * (size_t)k, stride};
    size_t off = 4 * (6 + (size_t)k);
    for (int s = 0; s < TG_MAX_SETS; s++) {
        in->texcoord_size[s] = size[s];
        if (size[s])
            in->texcoord[s] = (tg_aos_stream){base, off, stride};
        off += 4 * (size_t)size[s];
    }
}

/* ---------------------------------------------------------------------------------------------
 * cases
 */

typedef struct tcase {
    tg_state st;
    uint32_t cnt[TG_MAX_STAGES];  /* output count per stage */
    uint32_t size[TG_MAX_SETS];   /* input set sizes */
    int mk[TG_MAX_STAGES];        /* texture matrix kind per stage */
    unsigned k;                   /* weights per vertex in the streams */
    size_t ni;                    /* index into g_ns */
    int precise;                  /* the precise tier runs too */
    int view_kind;                /* 0 affine, 1 projective (RAW), 2 projective (DIVIDE_W) */
    unsigned long id;
    unsigned rot;
} tcase;

/* the input set stage s reads and its size */
static uint32_t stage_set(const tcase *tc, unsigned s)
{
    return tc->st.api == TG_API_D3D ? TG_TCI_SET(tc->st.stage[s].texcoord_index) : s;
}

static uint32_t stage_set_size(const tcase *tc, unsigned s)
{
    uint32_t set = stage_set(tc, s);
    return set < TG_MAX_SETS ? tc->size[set] : 0u;
}

static void describe(const tcase *tc, char *buf, size_t len)
{
    const tg_state *st = &tc->st;
    size_t l = 0;
#define APP(...)                                                                                   \
    do {                                                                                           \
        if (l < len) {                                                                             \
            int k_ = snprintf(buf + l, len - l, __VA_ARGS__);                                      \
            if (k_ > 0)                                                                            \
                l += (size_t)k_;                                                                   \
        }                                                                                          \
    } while (0)
    static const char *const vk[3] = {"affine", "projective/raw", "projective/divide-w"};
    if (st->api == TG_API_D3D)
        APP("d3d blend=%s local_viewer=%d normalize_normals=%d spheremap=%s nonlocal=%s "
            "count1=%s projected=%s blend_normal=%s view=%s",
            blend_name(st->vertex_blend), st->local_viewer, st->normalize_normals,
            st->spheremap == TG_SPHEREMAP_LH_MIRROR ? "lh-mirror" : "gl-verbatim",
            st->nonlocal == TG_NONLOCAL_VIEWER_MINUS_Z ? "minus-z"
            : st->nonlocal == TG_NONLOCAL_DOC_FORMULA  ? "doc"
                                                       : "as-local",
            st->count1 == TG_COUNT1_TRANSFORM ? "transform" : "no-transform",
            st->projected == TG_PROJECTED_KEEP ? "keep" : "divide",
            st->blend_normal == TG_BLEND_NORMAL_PLAIN_3X3 ? "plain3x3" : "inverse-transpose",
            vk[tc->view_kind]);
    else
        APP("gl normalize=%d rescale=%d", st->gl_normalize, st->gl_rescale_normal);
    APP(" set_sizes=");
    for (int s = 0; s < TG_MAX_SETS; s++)
        APP("%u", (unsigned)tc->size[s]);
    APP(" n=%zu stage_count=%u:", g_ns[tc->ni], (unsigned)st->stage_count);
    for (unsigned s = 0; s < st->stage_count && s < TG_MAX_STAGES; s++) {
        const tg_stage_state *ss = &st->stage[s];
        if (st->api == TG_API_D3D) {
            char tb[32];
            APP(" [%u] TCI=%s set=%u (size %u) TTFF=%s matrix=%s count=%u;", s,
                ic_tci_name(TG_TCI_SOURCE(ss->texcoord_index)),
                (unsigned)TG_TCI_SET(ss->texcoord_index), (unsigned)stage_set_size(tc, s),
                ttff_name(ss->ttff, tb, sizeof tb), g_mk_name[tc->mk[s]], (unsigned)tc->cnt[s]);
        } else {
            APP(" [%u] %s/%s/%s/%s enable=0x%x set %u (size %u) matrix=%s count=%u;", s,
                ic_gl_name(ss->gl_texgen[0]), ic_gl_name(ss->gl_texgen[1]),
                ic_gl_name(ss->gl_texgen[2]), ic_gl_name(ss->gl_texgen[3]),
                (unsigned)ss->gl_texgen_enable, s, (unsigned)stage_set_size(tc, s),
                g_mk_name[tc->mk[s]], (unsigned)tc->cnt[s]);
        }
    }
#undef APP
}

/* ---------------------------------------------------------------------------------------------
 * family statistics and failure reports
 */

typedef struct fam {
    const char *name;
    unsigned long states, accepted, refused, refused_runs, sampled_out;
    unsigned long runs[4][4];  /* [isa][tier], each a checked tg_run_* call */
    unsigned long cases[4][4]; /* [isa][tier], states run there */
    unsigned long aos_soa_diff[4]; /* [tier] fast/approx: components where AoS != SoA (info) */
    unsigned long skipped[4]; /* [isa] runs not made: the CPU lacks the ISA */
    unsigned long n_hist[NNS];
    unsigned long stages_hist[TG_MAX_STAGES + 1];
    unsigned long failures;
    unsigned long zero_sign; /* general vs planned: a zero's sign, where texgen_tools.h allows */
    unsigned long loose, consts, copies, vertices;
    unsigned long unbounded_div; /* components divided by a q within the tier's error of 0 */
    double max_ratio[4];
    char max_where[4][1400];
    double t0;
} fam;

typedef struct where {
    fam *f;
    const tcase *tc;
    tg_isa isa;
    tg_tier tier;
    const char *plan; /* "planned" / "general" */
    const char *path; /* "soa" / "aos" */
    char state[1200];
} where;

static void report(where *w, const char *fmt, ...)
{
    fam *f = w->f;
    f->failures++;
    if (f->failures > g_max_reports) {
        if (f->failures == g_max_reports + 1)
            fprintf(stderr, "[%s] (further failures not printed; TEXGEN_REPORTS=N for more)\n",
                    f->name);
        return;
    }
    char msg[700];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "[%s] FAIL case %lu isa=%s tier=%s plan=%s path=%s: %s\n    state: %s\n",
            f->name, w->tc->id, tg_isa_name(w->isa), ic_tier_name(w->tier),
            w->plan ? w->plan : "-", w->path ? w->path : "-", msg, w->state);
}

/* A fault (a read past an input's guard page, a write past an output) names the case that was
 * running, then goes to cmocka's handler, which fails the test. */
static const where *g_cur;
static struct sigaction g_old_act[3];
static const int g_sigs[3] = {SIGSEGV, SIGBUS, SIGILL};
static int g_faults_on;

static void faults_restore(void)
{
    if (!g_faults_on)
        return;
    for (int k = 0; k < 3; k++)
        sigaction(g_sigs[k], &g_old_act[k], NULL);
    g_faults_on = 0;
}

static void fault_handler(int sig)
{
    /* (not async-signal-safe formatting: the process is going down anyway) */
    char msg[1700];
    const where *w = g_cur;
    int l = w ? snprintf(msg, sizeof msg,
                         "\n[%s] fault (signal %d) in case %lu isa=%s tier=%s plan=%s path=%s\n"
                         "    state: %s\n",
                         w->f->name, sig, w->tc->id, tg_isa_name(w->isa), ic_tier_name(w->tier),
                         w->plan ? w->plan : "-", w->path ? w->path : "-", w->state)
              : snprintf(msg, sizeof msg, "\nfault (signal %d) outside a case\n", sig);
    if (l > 0) {
        ssize_t r = write(2, msg, (size_t)l < sizeof msg ? (size_t)l : sizeof msg - 1);
        (void)r;
    }
    int k = 0;
    while (k < 3 && g_sigs[k] != sig)
        k++;
    struct sigaction old = g_old_act[k < 3 ? k : 0];
    faults_restore();
    if (old.sa_handler != SIG_DFL && old.sa_handler != SIG_IGN && old.sa_handler)
        old.sa_handler(sig); /* cmocka's: fails the test */
    signal(sig, SIG_DFL);
    raise(sig);
}

static void faults_install(void)
{
    if (g_faults_on)
        return;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = fault_handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_NODEFER;
    for (int k = 0; k < 3; k++)
        sigaction(g_sigs[k], &sa, &g_old_act[k]);
    g_faults_on = 1;
}

static void print_vertex(const where *w, unsigned s, size_t i)
{
    const tcase *tc = w->tc;
    if (w->f->failures > g_max_reports)
        return;
    const inbuf *b = &g_in[tc->ni];
    fprintf(stderr,
            "    vertex %zu: p=(%.9g, %.9g, %.9g) n=(%.9g, %.9g, %.9g) w=(%.9g, %.9g, %.9g)",
            i, (double)b->f[F_X][i], (double)b->f[F_Y][i], (double)b->f[F_Z][i],
            (double)b->f[F_NX][i], (double)b->f[F_NY][i], (double)b->f[F_NZ][i],
            (double)b->f[F_W0][i], (double)b->f[F_W1][i], (double)b->f[F_W2][i]);
    uint32_t set = stage_set(tc, s), k = stage_set_size(tc, s);
    if (k) {
        fprintf(stderr, " set %u=(", (unsigned)set);
        for (uint32_t c = 0; c < k; c++)
            fprintf(stderr, "%s%.9g", c ? ", " : "", (double)b->f[FT(set, c)][i]);
        fprintf(stderr, ")");
    }
    fprintf(stderr, "\n");
}

/* ---------------------------------------------------------------------------------------------
 * states
 */

static void make_texture(tu_rng *r, int kind, float t[16])
{
    switch (kind) {
    case MK_IDENTITY:
        tu_identity(t);
        break;
    case MK_AFFINE:
        tu_random_affine(r, t, 0.5, 2.0, 1.0, 1);
        break;
    case MK_ZERO_ONE:
        for (int k = 0; k < 16; k++)
            t[k] = tu_next(r) % 5 < 2 ? 1.0f : 0.0f;
        break;
    default: /* projective: an affine one with a random last column */
        tu_random_affine(r, t, 0.5, 2.0, 1.0, 1);
        for (int k = 0; k < 3; k++)
            t[4 * k + 3] = (float)tu_uniform(r, -0.5, 0.5);
        t[15] = (float)tu_uniform(r, 0.5, 1.5);
        break;
    }
}

/* texgen.h, D3D step 3: the number of components the texture matrix computes, 0 for none */
static uint32_t d3d_ncomp(const tg_state *st, uint32_t ttff)
{
    uint32_t count = ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (count >= 2u && count <= 4u)
        return count;
    if (count == 1u && st->count1 == TG_COUNT1_TRANSFORM)
        return 2u;
    return 0u;
}

/* PROJECTED through a non-identity matrix: the divisor column weights the source component
 * that is 1 (the padding 1, a 4-component set's w in [0.5,1.5], the LH sphere map's z) by 1 and
 * the others, each at most B, by +-0.1/B (zeros-and-ones: 0), so the divisor is >= 0.3. An
 * identity matrix stays the identity: the divisor is then the source's own component, and the
 * bound takes its condition. */
static void d3d_divisor_column(tu_rng *r, const tg_state *st, unsigned s, uint32_t k, int kind,
                               float t[16])
{
    const tg_stage_state *ss = &st->stage[s];
    uint32_t n = d3d_ncomp(st, ss->ttff);
    if (!(ss->ttff & TG_TTFF_PROJECTED) || n == 0 || kind == MK_IDENTITY)
        return;
    uint32_t col = n - 1;
    unsigned one = 3;
    double b = 1.5;
    switch (TG_TCI_SOURCE(ss->texcoord_index)) {
    case TG_TCI_PASSTHRU:
        one = k == 0 ? 3u : k < 4 ? k : 3u;
        break;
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
        one = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 2u : 3u;
        break;
    default:
        break;
    }
    for (unsigned j = 0; j < 4; j++) {
        float v = j == one ? 1.0f : kind == MK_ZERO_ONE ? 0.0f : (float)(0.1 / b);
        if (j != one && (tu_next(r) & 1))
            v = -v;
        t[4 * j + col] = v;
    }
}

static void d3d_device(tu_rng *r, tcase *tc, uint32_t blend, int lv, int nn)
{
    tg_state *st = &tc->st;
    tg_state_init_d3d(st);
    float view[16], base[16];
    tu_random_affine(r, view, 1.0, 1.0, 0.0, 0);
    view[12] = 0.0f, view[13] = 0.0f, view[14] = 10.0f;
    tc->view_kind = (int)(tu_next(r) % 4);
    tc->view_kind = tc->view_kind == 3 ? 2 : tc->view_kind == 2 ? 1 : 0;
    if (tc->view_kind) {
        view[3] = (float)tu_uniform(r, -0.03, 0.03);
        view[7] = (float)tu_uniform(r, -0.03, 0.03);
        view[11] = (float)tu_uniform(r, -0.03, 0.03);
        st->position = tc->view_kind == 2 ? TG_POSITION_DIVIDE_W : TG_POSITION_RAW;
    }
    tu_random_affine(r, base, 0.5, 2.0, 1.0, 1);
    memcpy(st->view, view, sizeof view);
    memcpy(st->world[0], base, sizeof base);
    for (int i = 1; i < 4; i++) {
        float rot[16];
        ic_small_rotation(r, 0.3, rot);
        tu_mat_mul(rot, base, st->world[i]);
    }
    st->vertex_blend = blend;
    st->local_viewer = lv;
    st->normalize_normals = nn;
    st->spheremap = (tg_spheremap_policy)(tu_next(r) & 1);
    st->nonlocal = (tg_nonlocal_policy)(tu_next(r) % 3);
    st->count1 = (tg_count1_policy)(tu_next(r) & 1);
    st->projected = (tg_projected_policy)(tu_next(r) & 1);
    st->blend_normal = (tg_blend_normal_policy)(tu_next(r) & 1);
    tc->k = blend_weights(blend);
}

static void gl_device(tu_rng *r, tcase *tc, unsigned nrm)
{
    tg_state *st = &tc->st;
    tg_state_init_gl(st);
    float view[16], base[16];
    tu_random_affine(r, view, 1.0, 1.0, 0.0, 0);
    view[12] = 0.0f, view[13] = 0.0f, view[14] = -10.0f;
    tu_random_affine(r, base, 0.5, 2.0, 1.0, 1);
    tu_mat_mul(base, view, st->modelview);
    st->gl_normalize = nrm & 1u;
    st->gl_rescale_normal = (nrm >> 1) & 1u;
    tc->k = 0;
    tc->view_kind = 0;
}

/* the stage's set index: the one whose size the caller fixed, or for a missing set one of
 * size 0 or an index past the sets */
static uint32_t pick_set(tu_rng *r, tcase *tc, int fixed_size, uint32_t size)
{
    uint32_t set = (uint32_t)(tu_next(r) % TG_MAX_SETS);
    if (fixed_size) {
        if (size == 0 && (tu_next(r) % 3) == 0)
            return (tu_next(r) & 1) ? 8u : 0xFFFFu;
        tc->size[set] = size;
    }
    return set;
}

static void d3d_stage(tu_rng *r, tcase *tc, unsigned s, uint32_t tci, uint32_t set,
                      uint32_t ttff, int mk, uint32_t cnt)
{
    tg_stage_state *ss = &tc->st.stage[s];
    ss->texcoord_index = tci | (set & 0xFFFFu);
    ss->ttff = ttff;
    tc->mk[s] = mk;
    tc->cnt[s] = cnt;
    make_texture(r, mk, ss->texture);
    d3d_divisor_column(r, &tc->st, s, stage_set_size(tc, s), mk, ss->texture);
}

static void gl_unit(tu_rng *r, tcase *tc, unsigned u, const uint32_t modes[4], int mk,
                    uint32_t cnt)
{
    tg_stage_state *ss = &tc->st.stage[u];
    for (int c = 0; c < 4; c++) {
        ss->gl_texgen[c] = modes[c];
        for (int j = 0; j < 4; j++) {
            ss->eye_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
            ss->object_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
        }
    }
    ss->gl_texgen_enable = (tu_next(r) % 4) == 0 ? (uint32_t)(tu_next(r) % 16) : 0xFu;
    tc->mk[u] = mk;
    tc->cnt[u] = cnt;
    make_texture(r, mk, ss->texture);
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

static void random_sizes(tu_rng *r, tcase *tc)
{
    for (int s = 0; s < TG_MAX_SETS; s++)
        tc->size[s] = (uint32_t)(tu_next(r) % 5);
}

/* the common part of every case: n, precise, poison */
static void case_common(tu_rng *r, tcase *tc)
{
    tc->ni = (size_t)(tu_next(r) % NNS);
    tc->precise = (tu_next(r) % 4) == 0;
    tc->rot = (unsigned)(tu_next(r) % 4);
    if (tu_next(r) & 1)
        poison_unused(&tc->st);
}

/* ---------------------------------------------------------------------------------------------
 * expectations
 */

/* What the divisor's error can be: none (a texcoord copied, no matrix), float rounding in every
 * tier (no estimate on its way: a texcoord through the matrix, the position, an unnormalized
 * normal), or the tier's (a normalization, the reflection vector, a sphere map, DIVIDE_W's
 * division: the approx tier's estimates). */
enum { QK_EXACT, QK_ROUNDING, QK_TIER };

typedef struct expect {
    double want[TG_MAX_STAGES][NMAX][4];
    double mag[TG_MAX_STAGES][NMAX][4]; /* divided components: the numerator's part */
    double qcond[TG_MAX_STAGES][NMAX];  /* PROJECTED DIVIDE: the divisor's condition, |q| */
    double qabs[TG_MAX_STAGES][NMAX];
    unsigned char dmask[TG_MAX_STAGES][NMAX]; /* components divided by q */
    unsigned char qkind[TG_MAX_STAGES];       /* the divisor's error: QK_* */
    unsigned char loose[TG_MAX_STAGES][NMAX];
    unsigned char cmask[TG_MAX_STAGES][NMAX]; /* constant components: exactly cval's bits */
    unsigned char xmask[TG_MAX_STAGES][NMAX]; /* copies of an input: exactly want */
    unsigned char zmask[TG_MAX_STAGES][NMAX]; /* constants whose zero's sign is IEEE's */
    float cval[TG_MAX_STAGES][NMAX][4];
} expect;

static expect g_exp;

/* The components of D3D stage s's output that the state makes constant, by texgen.h's "What is
 * computed" (steps 3-5), for a stage reading a set of k components; bit c, value val[c]. The
 * legacy SDK loop is per vertex (the caller). */
static unsigned d3d_const_comps(const tg_state *st, unsigned s, uint32_t k, float val[4],
                                unsigned *anysign)
{
    const tg_stage_state *ss = &st->stage[s];
    const uint32_t tci = TG_TCI_SOURCE(ss->texcoord_index);
    for (int c = 0; c < 4; c++)
        val[c] = 0.0f;
    if (is_sdk(tci)) { /* (tu, tv, 0, 1) */
        val[3] = 1.0f;
        return 0xCu;
    }
    const uint32_t n = d3d_ncomp(st, ss->ttff);
    const int proj = (ss->ttff & TG_TTFF_PROJECTED) != 0;
    unsigned mask = 0;
    uint32_t supplied = 3;
    if (tci == TG_TCI_PASSTHRU)
        supplied = k;
    else if (tci == TG_TCI_SPHEREMAP)
        supplied = 2;
    *anysign = 0;
    if (tci == TG_TCI_PASSTHRU && k == 0) {
        /* a missing set reads (0,0,0,0), no padding 1: zero through any matrix; the
         * components the matrix computes are sums of 0 * T[r][c], whose sign IEEE gives
         * (-0 where every product is -0), so only their value is fixed */
        mask = 0xFu;
        for (uint32_t c = 0; c < n; c++)
            *anysign |= 1u << c;
    } else if (n) {
        for (uint32_t c = n; c < 4; c++) /* step 4: components n..3 set to 0 */
            mask |= 1u << c;
    } else {
        for (uint32_t c = supplied; c < 4; c++) /* without a matrix a = 0: zeros */
            mask |= 1u << c;
    }
    const uint32_t q = n ? n : supplied;
    if (proj && q > 0) {
        if (st->projected == TG_PROJECTED_DIVIDE) {
            /* components 0..q-2 divided (0 by a zero divisor: the missing set's), q-1 and 3
             * set to 1 */
            val[q - 1] = 1.0f, val[3] = 1.0f;
            mask |= (1u << (q - 1)) | 8u;
            *anysign &= ~((1u << (q - 1)) | 8u);
        } else {
            /* KEEP: the divisor copied into component 3 */
            mask = (mask & 7u) | (((mask >> (q - 1)) & 1u) << 3);
            *anysign = (*anysign & 7u) | (((*anysign >> (q - 1)) & 1u) << 3);
            val[3] = val[q - 1];
        }
    }
    return mask;
}

/* Components of D3D stage s that are copies of input components: PASSTHRU without a matrix and
 * without PROJECTED, components 0..k-1. */
static unsigned d3d_copy_comps(const tg_state *st, unsigned s, uint32_t k)
{
    const tg_stage_state *ss = &st->stage[s];
    if (TG_TCI_SOURCE(ss->texcoord_index) != TG_TCI_PASSTHRU || d3d_ncomp(st, ss->ttff) ||
        (ss->ttff & TG_TTFF_PROJECTED))
        return 0;
    return (1u << k) - 1u;
}

static int gl_generated(const tg_stage_state *ss, int c)
{
    return ((ss->gl_texgen_enable >> c) & 1u) && ss->gl_texgen[c] != TG_GL_NONE;
}

/* GL: through an identity texture matrix (skipped), a coordinate without texgen is component c
 * of the input set (copied) or its (0,0,0,1) padding (constant) */
static unsigned gl_const_comps(const tg_state *st, unsigned u, uint32_t k, float val[4],
                               unsigned *copies)
{
    const tg_stage_state *ss = &st->stage[u];
    unsigned mask = 0;
    *copies = 0;
    for (int c = 0; c < 4; c++)
        val[c] = c == 3 ? 1.0f : 0.0f;
    if (!mat_is_identity(ss->texture))
        return 0;
    for (int c = 0; c < 4; c++)
        if (!gl_generated(ss, c)) {
            if ((uint32_t)c >= k)
                mask |= 1u << c;
            else
                *copies |= 1u << c;
        }
    return mask;
}

static void ovtx(const tcase *tc, unsigned s, size_t i, oracle_vertex *v)
{
    const inbuf *b = &g_in[tc->ni];
    memset(v, 0, sizeof *v);
    v->x = (double)b->f[F_X][i], v->y = (double)b->f[F_Y][i], v->z = (double)b->f[F_Z][i];
    v->nx = (double)b->f[F_NX][i], v->ny = (double)b->f[F_NY][i], v->nz = (double)b->f[F_NZ][i];
    for (int j = 0; j < 3; j++)
        v->w[j] = (double)b->f[F_W0 + j][i];
    uint32_t set = stage_set(tc, s), k = stage_set_size(tc, s);
    v->tex_count = k;
    for (uint32_t c = 0; c < k; c++)
        v->tex[c] = (double)b->f[FT(set, c)][i];
    v->old_uv[0] = v->old_uv[1] = (double)OLD;
}

static double sdk_nz(const tg_state *st, const oracle_vertex *v)
{
    double wv[3];
    for (int r = 0; r < 3; r++) {
        double m = 0.0;
        for (int k = 0; k < 4; k++)
            m += (double)st->world[0][4 * r + k] * (double)st->view[4 * k + 2];
        wv[r] = m;
    }
    return v->nx * wv[0] + v->ny * wv[1] + v->nz * wv[2];
}

/* GL: the condition of each coordinate before the texture matrix, per texgen.h's step 3 (the
 * linear planes' sum |plane_j * p_j|, P in double from the modelview) */
static void gl_coord_cond(const tg_state *st, unsigned u, const oracle_vertex *v, const double s[4],
                          double cond[4])
{
    const tg_stage_state *ss = &st->stage[u];
    const double p[4] = {v->x, v->y, v->z, 1.0};
    double P[4];
    for (int c = 0; c < 4; c++) {
        double a = 0.0;
        for (int r = 0; r < 4; r++)
            a += p[r] * (double)st->modelview[4 * r + c];
        P[c] = a;
    }
    for (int c = 0; c < 4; c++) {
        double m = isfinite(s[c]) ? fabs(s[c]) : 0.0;
        if (gl_generated(ss, c)) {
            double a = 0.0;
            if (ss->gl_texgen[c] == TG_GL_OBJECT_LINEAR)
                for (int j = 0; j < 4; j++)
                    a += fabs((double)ss->object_plane[c][j] * p[j]);
            else if (ss->gl_texgen[c] == TG_GL_EYE_LINEAR)
                for (int j = 0; j < 4; j++)
                    a += fabs((double)ss->eye_plane[c][j] * P[j]);
            m = fmax(m, a);
        }
        cond[c] = m;
    }
}

/* want, mag, loose, constants and copies of every stage for the case's n vertices; 0, or -1 if
 * the oracle rejects a stage (after an accepted vertex 0: a test defect) */
static int compute_expect(where *w, const tcase *tc, expect *e)
{
    const tg_state *st = &tc->st;
    const size_t n = g_ns[tc->ni];
    for (unsigned s = 0; s < st->stage_count; s++) {
        const tg_stage_state *ss = &st->stage[s];
        const int d3d = st->api == TG_API_D3D;
        const uint32_t tci = d3d ? TG_TCI_SOURCE(ss->texcoord_index) : 0u;
        const int sdk = d3d && is_sdk(tci);
        const int legacy = d3d && tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        const uint32_t ncomp = d3d ? d3d_ncomp(st, ss->ttff) : 4u;
        const int mat = d3d ? ncomp > 0 : 1;
        const int proj = d3d && (ss->ttff & TG_TTFF_PROJECTED) != 0;
        const uint32_t k = stage_set_size(tc, s);
        uint32_t supplied = tci == TG_TCI_PASSTHRU ? k : tci == TG_TCI_SPHEREMAP ? 2u : 3u;
        const uint32_t q = ncomp ? ncomp : supplied;
        int sphere = 0;
        double sing_z = -1.0;
        tg_state src = *st, pre = *st, refl = *st;
        if (d3d) {
            sphere = tci == TG_TCI_SPHEREMAP;
            sing_z = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 1.0 : -1.0;
            src.stage[s].ttff = TG_TTFF_COUNT4; /* t = v, with the padding 1 */
            tu_identity(src.stage[s].texture);
            pre.stage[s].ttff &= ~(uint32_t)TG_TTFF_PROJECTED;
            refl.stage[s].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            refl.stage[s].ttff = TG_TTFF_DISABLE;
        } else {
            sphere = (gl_generated(ss, 0) && ss->gl_texgen[0] == TG_GL_SPHERE_MAP) ||
                     (gl_generated(ss, 1) && ss->gl_texgen[1] == TG_GL_SPHERE_MAP);
            tu_identity(src.stage[s].texture);
            for (int c = 0; c < 3; c++)
                refl.stage[s].gl_texgen[c] = TG_GL_REFLECTION_MAP;
            refl.stage[s].gl_texgen[3] = TG_GL_NONE;
            refl.stage[s].gl_texgen_enable = 0xFu;
            tu_identity(refl.stage[s].texture);
        }
        float cval[4];
        unsigned copies = 0, cmask, anysign = 0;
        if (d3d) {
            cmask = d3d_const_comps(st, s, k, cval, &anysign);
            copies = d3d_copy_comps(st, s, k);
        } else {
            cmask = gl_const_comps(st, s, k, cval, &copies);
        }
        e->qkind[s] = QK_TIER;
        if (tci == TG_TCI_PASSTHRU)
            e->qkind[s] = ncomp ? QK_ROUNDING : QK_EXACT;
        else if ((tci == TG_TCI_CAMERASPACEPOSITION && st->position == TG_POSITION_RAW) ||
                 (tci == TG_TCI_CAMERASPACENORMAL && !st->normalize_normals))
            e->qkind[s] = QK_ROUNDING;
        double colsum[4];
        for (int c = 0; c < 4; c++)
            colsum[c] = fabs((double)ss->texture[c]) + fabs((double)ss->texture[4 + c]) +
                        fabs((double)ss->texture[8 + c]) + fabs((double)ss->texture[12 + c]);
        for (size_t i = 0; i < n; i++) {
            oracle_vertex v;
            ovtx(tc, s, i, &v);
            double *want = e->want[s][i], sv[4], pr[4];
            if (oracle_eval_stage(st, s, &v, want) != 0) {
                report(w, "the oracle rejects stage %u at vertex %zu after accepting the state",
                       s, i);
                return -1;
            }
            int skipped = legacy && want[0] == (double)OLD && want[1] == (double)OLD;
            if (skipped)
                want[2] = want[3] = (double)OLD; /* every component kept */
            if (sdk)
                memcpy(sv, want, sizeof sv);
            else if (oracle_eval_stage(&src, s, &v, sv) != 0)
                return -1;
            /* the condition of each component */
            double cond[4], tm[4], vmax = 1.0;
            if (d3d) {
                for (int c = 0; c < 4; c++)
                    cond[c] = isfinite(sv[c]) ? fabs(sv[c]) : 0.0;
            } else {
                gl_coord_cond(st, s, &v, sv, cond);
            }
            for (int c = 0; c < 4; c++)
                vmax = fmax(vmax, cond[c]);
            for (int c = 0; c < 4; c++)
                tm[c] = mat ? vmax * colsum[c] : vmax;
            unsigned dm = 0;
            if (proj && q > 0) {
                if (oracle_eval_stage(&pre, s, &v, pr) != 0)
                    return -1;
                double dq = pr[q - 1];
                if (st->projected == TG_PROJECTED_DIVIDE) {
                    /* t/q from t and q with errors up to B cond_t and B cond_q: within
                     * B (cond_t + |t/q| cond_q) / (|q| - B cond_q); cmp_oracle applies it with
                     * its tier's B (mag: the numerator) */
                    e->qcond[s][i] = tm[q - 1];
                    e->qabs[s][i] = fabs(dq);
                    for (uint32_t c = 0; c + 1 < q; c++)
                        if (dq != 0.0) {
                            tm[c] = tm[c] + fabs(pr[c] / dq) * tm[q - 1];
                            dm |= 1u << c;
                        }
                    tm[q - 1] = tm[3] = 1.0;
                } else {
                    tm[3] = tm[q - 1];
                }
            }
            e->dmask[s][i] = (unsigned char)dm;
            for (int c = 0; c < 4; c++)
                e->mag[s][i][c] = ((dm >> c) & 1u) ? tm[c]
                                  : fmax(fmax(1.0, tm[c]), isfinite(want[c]) ? fabs(want[c]) : 0.0);
            /* no bound near the sphere map's singular direction or the legacy loop's z = 0 */
            e->loose[s][i] = 0;
            if (sphere) {
                double R[4];
                if (oracle_eval_stage(&refl, s, &v, R) != 0)
                    return -1;
                double dd = sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - sing_z) * (R[2] - sing_z));
                if (!(dd >= NEAR_DIST))
                    e->loose[s][i] = 1;
            }
            if (legacy && !(fabs(sdk_nz(st, &v)) >= LEGACY_EPS))
                e->loose[s][i] = 1;
            /* constants and copies */
            unsigned cm = cmask;
            float cv[4] = {cval[0], cval[1], cval[2], cval[3]};
            if (legacy) {
                if (e->loose[s][i])
                    cm = 0;
                else if (skipped)
                    cm = 0xFu, cv[0] = cv[1] = cv[2] = cv[3] = OLD;
            }
            cm &= (1u << tc->cnt[s]) - 1u;
            unsigned xm = copies & ((1u << tc->cnt[s]) - 1u) & ~cm;
            e->cmask[s][i] = (unsigned char)cm;
            e->zmask[s][i] = (unsigned char)(legacy ? 0u : cm & anysign);
            e->xmask[s][i] = (unsigned char)xm;
            memcpy(e->cval[s][i], cv, sizeof cv);
            for (int c = 0; c < 4; c++)
                if (((cm >> c) & 1u) && want[c] != (double)cv[c]) {
                    report(w,
                           "test defect: stage %u component %d is constant %.9g by texgen.h's "
                           "rules here, the oracle says %.17g (vertex %zu)",
                           s, c, (double)cv[c], want[c], i);
                    return -1;
                }
        }
    }
    return 0;
}

/* README's tier table, "enforced bound (scaled)" */
static double bound_for(tg_tier t, tg_isa isa)
{
    if (t == TG_TIER_PRECISE)
        return 1.2e-7;
    if (t != TG_TIER_APPROX || isa == TG_ISA_SCALAR)
        return 6e-6;
    return isa == TG_ISA_AVX512 ? 1e-3 : 4e-3;
}

/* ---------------------------------------------------------------------------------------------
 * runs
 */

typedef struct res {
    float v[TG_MAX_STAGES][4][NMAX];
} res;

#define SOA_LEN (PAD + 16 + NMAX + PAD)
static float g_so[TG_MAX_STAGES][4][SOA_LEN] __attribute__((aligned(64)));
/* where each SoA output starts in its buffer: PAD + 0..15 floats, so that every alignment
 * (and the streaming stores' misaligned head) is met */
static size_t g_soff[TG_MAX_STAGES][4];

static void soa_offsets(unsigned nst, unsigned rot)
{
    const size_t base = (size_t)(rot * 7u) % 16u;
    const int apart = rot % 5u == 4u; /* components of different alignments: no streaming */
    for (unsigned s = 0; s < nst; s++)
        for (unsigned c = 0; c < 4; c++)
            g_soff[s][c] = PAD + (apart ? (base + 3u * c + s) % 16u : base);
}
static unsigned char g_ao[AOS_GUARD + NMAX * AOS_MAXSTRIDE + AOS_GUARD];
static res g_run_soa, g_run_aos;
static res g_ref[2][2]; /* [exact, precise][planned, general]: the scalar ISA's SoA output */
static int g_ref_ok[2][2];

static void soa_prefill(unsigned nst, size_t n)
{
    const float cf = canary_f();
    for (unsigned s = 0; s < nst; s++)
        for (int c = 0; c < 4; c++) {
            float *b = g_so[s][c];
            const size_t o = g_soff[s][c];
            for (size_t i = 0; i < o + n + PAD; i++)
                b[i] = (i < o || i >= o + n) ? cf : OLD;
        }
}

/* nothing outside [0, n) x written counts changed; the outputs into r */
static int soa_collect(where *w, unsigned nst, const uint32_t wr[], size_t n, res *r)
{
    int bad = 0;
    for (unsigned s = 0; s < nst; s++)
        for (uint32_t c = 0; c < 4; c++) {
            const float *b = g_so[s][c];
            const size_t o = g_soff[s][c];
            const int written = c < wr[s];
            for (size_t i = 0; i < o + n + PAD; i++) {
                const int in_pad = i < o || i >= o + n;
                if (!in_pad && written)
                    continue;
                const uint32_t want = in_pad ? CANARY : fbits(OLD);
                if (fbits(b[i]) != want) {
                    report(w,
                           "soa output of stage %u component %u (count %u): float %ld written "
                           "(0x%08x), %s",
                           s, (unsigned)c, (unsigned)wr[s], (long)i - (long)o,
                           (unsigned)fbits(b[i]),
                           in_pad ? "a guard zone" : "a component past the output's count");
                    bad = 1;
                    break;
                }
            }
            if (written)
                memcpy(r->v[s][c], b + o, n * sizeof(float));
        }
    return bad;
}

static size_t aos_stride(unsigned nst)
{
    return 8 + 16 * (size_t)nst;
}

static void aos_prefill(unsigned nst, size_t n)
{
    const float cf = canary_f();
    const size_t stride = aos_stride(nst);
    const size_t total = AOS_GUARD + n * stride + AOS_GUARD;
    for (size_t o = 0; o < total; o += 4) {
        int can = o < AOS_GUARD || o >= AOS_GUARD + n * stride;
        if (!can) {
            size_t in_v = (o - AOS_GUARD) % stride;
            can = in_v == 0 || in_v == stride - 4;
        }
        memcpy(g_ao + o, can ? &cf : &(float){OLD}, sizeof(float));
    }
}

static int aos_collect(where *w, unsigned nst, const uint32_t wr[], size_t n, res *r)
{
    const float cf = canary_f();
    const size_t stride = aos_stride(nst);
    const size_t total = AOS_GUARD + n * stride + AOS_GUARD;
    for (size_t o = 0; o < total; o += 4) {
        float f;
        memcpy(&f, g_ao + o, sizeof f);
        int can = o < AOS_GUARD || o >= AOS_GUARD + n * stride;
        size_t i = 0, in_v = 0;
        if (!can) {
            i = (o - AOS_GUARD) / stride;
            in_v = (o - AOS_GUARD) % stride;
            can = in_v == 0 || in_v == stride - 4;
        }
        if (!can) {
            unsigned s = (unsigned)((in_v - 4) / 16), c = (unsigned)(((in_v - 4) % 16) / 4);
            if (c < wr[s]) {
                r->v[s][c][i] = f;
                continue;
            }
            if (fbits(f) != fbits(OLD)) {
                report(w,
                       "aos output of stage %u component %u (count %u) of vertex %zu written "
                       "(0x%08x): a component past the output's count",
                       s, c, (unsigned)wr[s], i, (unsigned)fbits(f));
                return 1;
            }
        } else if (fbits(f) != fbits(cf)) {
            report(w, "aos canary at byte %ld from vertex 0 written (0x%08x)",
                   (long)o - AOS_GUARD, (unsigned)fbits(f));
            return 1;
        }
    }
    return 0;
}

/* one run of plan p over the case's inputs into the prefilled outputs; `want_rc` the status
 * it must return (on error nothing may be written). 0 when the outputs are in r. */
static int run_one(where *w, const tcase *tc, const tg_plan *p, int aos, const tg_soa_in *in,
                   const tg_aos_in *ain, tg_status want_rc, unsigned rot, res *r)
{
    const unsigned nst = tc->st.stage_count;
    const size_t n = g_ns[tc->ni];
    uint32_t wr[TG_MAX_STAGES];
    tg_status rc;
    w->path = aos ? "aos" : "soa";
    if (aos) {
        tg_aos_out out[TG_MAX_STAGES];
        aos_prefill(nst, n);
        for (unsigned s = 0; s < nst; s++) {
            out[s].base = g_ao + AOS_GUARD;
            out[s].offset = 4 + 16 * (size_t)s;
            out[s].stride = aos_stride(nst);
            out[s].count = tc->cnt[s];
            out[s].flags = g_flag_rot[(s + rot) % 4];
        }
        rc = tg_run_aos(p, ain, out, n);
    } else {
        tg_soa_out out[TG_MAX_STAGES];
        soa_offsets(nst, rot);
        soa_prefill(nst, n);
        for (unsigned s = 0; s < nst; s++) {
            memset(&out[s], 0, sizeof out[s]);
            for (uint32_t c = 0; c < tc->cnt[s]; c++)
                out[s].c[c] = &g_so[s][c][g_soff[s][c]];
            out[s].count = tc->cnt[s];
            out[s].flags = g_flag_rot[(s + rot) % 4];
        }
        rc = tg_run_soa(p, in, out, n);
    }
    for (unsigned s = 0; s < nst; s++)
        wr[s] = rc == TG_OK ? tc->cnt[s] : 0u;
    if (rc != want_rc)
        report(w, "tg_run_%s: %s, expected %s", aos ? "aos" : "soa", tg_status_str(rc),
               tg_status_str(want_rc));
    int bad = aos ? aos_collect(w, nst, wr, n, r) : soa_collect(w, nst, wr, n, r);
    return rc == TG_OK && rc == want_rc && !bad ? 0 : -1;
}

/* ---------------------------------------------------------------------------------------------
 * comparisons
 */

static void cmp_oracle(where *w, const tcase *tc, const res *r)
{
    fam *f = w->f;
    const double bound = bound_for(w->tier, w->isa);
    const size_t n = g_ns[tc->ni];
    unsigned shown = 0;
    for (unsigned s = 0; s < tc->st.stage_count; s++)
        for (size_t i = 0; i < n; i++) {
            const unsigned cm = g_exp.cmask[s][i], xm = g_exp.xmask[s][i];
            for (uint32_t c = 0; c < tc->cnt[s]; c++) {
                const float got = r->v[s][c][i];
                const double want = g_exp.want[s][i][c];
                if ((cm >> c) & 1u) {
                    f->consts++;
                    const int same = ((g_exp.zmask[s][i] >> c) & 1u)
                                         ? got == g_exp.cval[s][i][c]
                                         : fbits(got) == fbits(g_exp.cval[s][i][c]);
                    if (!same && shown++ < 2) {
                        report(w,
                               "stage %u vertex %zu component %u is constant by the state: "
                               "expected %.9g (0x%08x), got %.9g (0x%08x)",
                               s, i, (unsigned)c, (double)g_exp.cval[s][i][c],
                               (unsigned)fbits(g_exp.cval[s][i][c]), (double)got,
                               (unsigned)fbits(got));
                        print_vertex(w, s, i);
                    }
                    continue;
                }
                if ((xm >> c) & 1u) {
                    f->copies++;
                    if (!((double)got == want) && shown++ < 2) {
                        report(w,
                               "stage %u vertex %zu component %u copies an input: expected "
                               "%.9g, got %.9g (0x%08x)",
                               s, i, (unsigned)c, want, (double)got, (unsigned)fbits(got));
                        print_vertex(w, s, i);
                    }
                    continue;
                }
                if (g_exp.loose[s][i])
                    continue;
                double mag = g_exp.mag[s][i][c];
                if ((g_exp.dmask[s][i] >> c) & 1u) {
                    const int qk = g_exp.qkind[s];
                    const double qb = qk == QK_EXACT      ? 0.0
                                      : qk == QK_ROUNDING ? fmin(bound, bound_for(TG_TIER_EXACT, w->isa))
                                                          : bound;
                    const double dq = qb * g_exp.qcond[s][i], aq = g_exp.qabs[s][i];
                    if (!(dq < 0.5 * aq)) { /* the divisor is within its error of 0 */
                        f->unbounded_div++;
                        continue;
                    }
                    mag = fmax(fmax(1.0, mag / (aq - dq)), isfinite(want) ? fabs(want) : 0.0);
                }
                const double err = tu_abs_err((double)got, want) / mag;
                if (err / bound > f->max_ratio[w->tier]) {
                    f->max_ratio[w->tier] = err / bound;
                    snprintf(f->max_where[w->tier], sizeof f->max_where[0],
                             "case %lu isa %s %s %s stage %u vertex %zu comp %u: %s", tc->id,
                             tg_isa_name(w->isa), w->plan, w->path, s, i, (unsigned)c, w->state);
                }
                if (!(err <= bound) && shown++ < 2) {
                    report(w,
                           "stage %u vertex %zu component %u: expected %.9g (oracle), got %.9g "
                           "(0x%08x): error %.3g of magnitude %.3g, %.3g > %.3g",
                           s, i, (unsigned)c, want, (double)got, (unsigned)fbits(got),
                           tu_abs_err((double)got, want), mag, err, bound);
                    print_vertex(w, s, i);
                }
            }
        }
}

/* bitwise over the stored components (two NaNs equal: texgen.h leaves their bits open).
 * zero_ok: stages where a's +0 may be b's -0 (the general plan's multiply by an identity the
 * planned plan skips: -0*1 + 0 = +0); zero_any: stages where a zero's sign may differ either
 * way (that zero then divided by PROJECTED's divisor). Counted in *zeros. */
static int cmp_bits(where *w, const char *what, const tcase *tc, const res *a, const res *b,
                    unsigned zero_ok, unsigned zero_any, unsigned long *zeros)
{
    const size_t n = g_ns[tc->ni];
    int bad = 0;
    for (unsigned s = 0; s < tc->st.stage_count; s++)
        for (uint32_t c = 0; c < tc->cnt[s]; c++)
            for (size_t i = 0; i < n; i++) {
                const float x = a->v[s][c][i], y = b->v[s][c][i];
                if (fbits(x) == fbits(y) || (isnan(x) && isnan(y)))
                    continue;
                if (x == 0.0f && y == 0.0f &&
                    ((((zero_ok >> s) & 1u) && fbits(x) == 0u) || ((zero_any >> s) & 1u))) {
                    if (zeros)
                        (*zeros)++;
                    continue;
                }
                if (bad++ < 2) {
                    report(w,
                           "%s: stage %u vertex %zu component %u: got %.9g (0x%08x), expected "
                           "%.9g (0x%08x) (oracle %.9g)",
                           what, s, i, (unsigned)c, (double)x, (unsigned)fbits(x), (double)y,
                           (unsigned)fbits(y), g_exp.want[s][i][c]);
                    print_vertex(w, s, i);
                }
            }
    return bad;
}

static unsigned long count_diff(const tcase *tc, const res *a, const res *b)
{
    unsigned long d = 0;
    for (unsigned s = 0; s < tc->st.stage_count; s++)
        for (uint32_t c = 0; c < tc->cnt[s]; c++)
            for (size_t i = 0; i < g_ns[tc->ni]; i++)
                d += fbits(a->v[s][c][i]) != fbits(b->v[s][c][i]);
    return d;
}

/* stages whose identity texture matrix tg_plan_create skips (texgen_tools.h: GL, D3D COUNT4):
 * there the general plan's multiply makes a -0 component +0; *divided: those of them that
 * PROJECTED then divides (the zero's sign passes through the division) */
static unsigned identity_skip_stages(const tg_state *st, unsigned *divided)
{
    unsigned m = 0;
    *divided = 0;
    for (unsigned s = 0; s < st->stage_count; s++) {
        const tg_stage_state *ss = &st->stage[s];
        if (!mat_is_identity(ss->texture))
            continue;
        if (st->api == TG_API_GL || (ss->ttff & ~(uint32_t)TG_TTFF_PROJECTED) == TG_TTFF_COUNT4) {
            m |= 1u << s;
            if (st->api == TG_API_D3D && (ss->ttff & TG_TTFF_PROJECTED) &&
                st->projected == TG_PROJECTED_DIVIDE)
                *divided |= 1u << s;
        }
    }
    return m;
}

/* ---------------------------------------------------------------------------------------------
 * one case
 */

static tg_status make_plan(const tcase *tc, tg_tier tier, int general, tg_plan **p)
{
    tg_state s = tc->st;
    s.tier = tier;
    *p = NULL;
    return general ? tg_plan_create_general(&s, p) : tg_plan_create(&s, p);
}

/* Does the state need a run to fail? (an SDK mapping into one component) */
static tg_status expected_run_status(const tcase *tc)
{
    if (tc->st.api == TG_API_D3D)
        for (unsigned s = 0; s < tc->st.stage_count; s++)
            if (is_sdk(TG_TCI_SOURCE(tc->st.stage[s].texcoord_index)) && tc->cnt[s] < 2)
                return TG_ERR_COMPONENTS;
    return TG_OK;
}

static int sampled_out(const fam *f, unsigned long id)
{
    if (g_sample <= 1)
        return 0;
    uint64_t h = UINT64_C(0x5A3B1E);
    for (const char *c = f->name; *c; c++)
        h = (h ^ (unsigned char)*c) * UINT64_C(0x100000001B3);
    tu_rng r;
    tu_rng_init(&r, h ^ (UINT64_C(0xD1B54A32D192ED03) * ((uint64_t)id + 1)));
    return tu_next(&r) % g_sample != 0;
}

/* (the families ask before they generate a state: the same states run as in a full sweep) */
static int skip_case(fam *f, unsigned long id)
{
    if (!sampled_out(f, id))
        return 0;
    f->sampled_out++;
    return 1;
}

static void run_case(fam *f, tcase *tc)
{
    where w;
    memset(&w, 0, sizeof w);
    w.f = f, w.tc = tc, w.isa = TG_ISA_SCALAR, w.tier = TG_TIER_EXACT;
    describe(tc, w.state, sizeof w.state);
    g_cur = &w;
    f->states++;
    inbuf *b = &g_in[tc->ni];
    const size_t n = b->n;

    /* validity: the oracle's verdict (vertex 0) against both plans' */
    int valid = 1;
    for (unsigned s = 0; s < tc->st.stage_count; s++) {
        oracle_vertex v;
        ovtx(tc, s, 0, &v);
        double o[4];
        if (oracle_eval_stage(&tc->st, s, &v, o) != 0)
            valid = 0;
    }
    for (int general = 0; general < 2; general++) {
        tg_plan *p;
        tg_status rc = make_plan(tc, TG_TIER_EXACT, general, &p);
        w.plan = general ? "general" : "planned";
        if (valid && rc != TG_OK) {
            char why[256];
            tg_state st2 = tc->st;
            tg_state_check(&st2, why, sizeof why);
            report(&w, "plan creation refused a state the oracle accepts: %s (%s)",
                   tg_status_str(rc), why);
        } else if (!valid && rc == TG_OK) {
            report(&w, "plan creation accepted a state the oracle (texgen.h) refuses");
        }
        if (!valid && p != NULL)
            report(&w, "refused plan creation left *plan non-NULL");
        tg_plan_destroy(p);
    }
    if (!valid) {
        f->refused++;
        g_cur = NULL;
        return;
    }
    f->accepted++;
    f->n_hist[tc->ni]++;
    f->stages_hist[tc->st.stage_count]++;
    f->vertices += n * tc->st.stage_count;

    tg_soa_in in;
    tg_aos_in ain;
    soa_in_of(b, tc->size, tc->k, &in);
    aos_in_of(b, tc->size, tc->k, &ain);
    const tg_status want_rc = expected_run_status(tc);
    if (want_rc == TG_OK) {
        if (compute_expect(&w, tc, &g_exp) != 0) {
            g_cur = NULL;
            return;
        }
        for (unsigned s = 0; s < tc->st.stage_count; s++)
            for (size_t i = 0; i < n; i++)
                f->loose += g_exp.loose[s][i];
    }
    unsigned zero_any;
    const unsigned zero_ok = identity_skip_stages(&tc->st, &zero_any);
    memset(g_ref_ok, 0, sizeof g_ref_ok);
    unsigned rot = tc->rot;
    for (int t = 0; t < 4; t++) {
        const tg_tier tier = g_tiers[t];
        if (tier == TG_TIER_PRECISE && !tc->precise)
            continue;
        const int bitwise = tier == TG_TIER_EXACT ? 0 : tier == TG_TIER_PRECISE ? 1 : -1;
        for (int general = 0; general < 2; general++) {
            w.isa = TG_ISA_SCALAR, w.tier = tier, w.plan = general ? "general" : "planned",
            w.path = "-";
            tg_plan *p;
            tg_status rc = make_plan(tc, tier, general, &p);
            if (rc != TG_OK) {
                report(&w, "plan creation: %s", tg_status_str(rc));
                continue;
            }
            for (int ik = 0; ik < 4; ik++) {
                const tg_isa isa = g_isas[ik];
                w.isa = isa;
                if (!tg_isa_supported(isa)) {
                    f->skipped[ik] += 2;
                    continue;
                }
                if (tg_plan_set_isa(p, isa) != TG_OK) {
                    report(&w, "tg_plan_set_isa refused a supported ISA");
                    continue;
                }
                int ok_s = run_one(&w, tc, p, 0, &in, &ain, want_rc, rot++, &g_run_soa) == 0;
                w.path = "soa";
                if (ok_s)
                    cmp_oracle(&w, tc, &g_run_soa);
                int ok_a = run_one(&w, tc, p, 1, &in, &ain, want_rc, rot++, &g_run_aos) == 0;
                w.path = "aos";
                if (ok_a)
                    cmp_oracle(&w, tc, &g_run_aos);
                f->runs[ik][t] += 2;
                f->cases[ik][t] += !general;
                if (want_rc != TG_OK)
                    f->refused_runs += 2;
                if (bitwise < 0) {
                    /* fast and approx: no contract makes the two paths' bits equal; each is
                     * held to the oracle above. How often they differ, for information. */
                    if (ok_s && ok_a)
                        f->aos_soa_diff[t] += count_diff(tc, &g_run_aos, &g_run_soa);
                    continue;
                }
                /* exact and precise: bit-identical across ISAs and paths */
                if (ok_s && ok_a) {
                    w.path = "aos vs soa";
                    cmp_bits(&w, "tg_run_aos differs from tg_run_soa (same plan, same ISA)", tc,
                             &g_run_aos, &g_run_soa, 0, 0, NULL);
                }
                if (!ok_s)
                    continue;
                if (isa == TG_ISA_SCALAR) {
                    g_ref[bitwise][general] = g_run_soa;
                    g_ref_ok[bitwise][general] = 1;
                    if (general && bitwise == 0 && g_ref_ok[0][0]) {
                        w.path = "general vs planned";
                        cmp_bits(&w, "the general plan differs from the planned one", tc,
                                 &g_run_soa, &g_ref[0][0], zero_ok, zero_any, &f->zero_sign);
                    }
                } else if (g_ref_ok[bitwise][general]) {
                    w.path = "soa vs scalar";
                    cmp_bits(&w, "differs from the scalar ISA (same plan kind and tier)", tc,
                             &g_run_soa, &g_ref[bitwise][general], 0, 0, NULL);
                }
            }
            tg_plan_destroy(p);
        }
    }
    g_cur = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * families
 */

static void fam_begin(fam *f, const char *name)
{
    memset(f, 0, sizeof *f);
    f->name = name;
    f->t0 = now_s();
    inbufs_alloc();
    g_cur = NULL; /* (a case a fault left in the previous family is gone) */
    faults_install();
    for (int k = 0; k < 4; k++)
        if (!tg_isa_supported(g_isas[k]))
            fprintf(stderr, "[%s] isa %s: skipped (the CPU lacks it)\n", name,
                    tg_isa_name(g_isas[k]));
}

static void fam_end(fam *f)
{
    faults_restore();
    double dt = now_s() - f->t0;
    if (f->sampled_out)
        fprintf(stderr, "[%s] SAMPLED: %lu states of %lu not run (1 in %lu runs; "
                        "TEXGEN_PROGRAMS_SAMPLE=1 runs every state)\n",
                f->name, f->sampled_out, f->sampled_out + f->states, g_sample);
    fprintf(stderr, "[%s] %lu states: %lu accepted, %lu refused (as texgen.h says); n:", f->name,
            f->states, f->accepted, f->refused);
    for (size_t k = 0; k < NNS; k++)
        fprintf(stderr, " %zu x%lu", g_ns[k], f->n_hist[k]);
    if (f->stages_hist[2] || f->stages_hist[8]) {
        fprintf(stderr, "; stages:");
        for (int k = 1; k <= TG_MAX_STAGES; k++)
            if (f->stages_hist[k])
                fprintf(stderr, " %d x%lu", k, f->stages_hist[k]);
    }
    fprintf(stderr, "\n[%s] cases / runs (tg_run_soa + tg_run_aos of the planned and the general"
                    " plan) per isa and tier:",
            f->name);
    for (int k = 0; k < 4; k++) {
        if (!tg_isa_supported(g_isas[k])) {
            fprintf(stderr, " %s skipped (%lu runs not made)", tg_isa_name(g_isas[k]),
                    f->skipped[k]);
            continue;
        }
        fprintf(stderr, " %s", tg_isa_name(g_isas[k]));
        for (int t = 0; t < 4; t++)
            fprintf(stderr, "%s%s %lu/%lu", t ? ", " : " [", ic_tier_name(g_tiers[t]),
                    f->cases[k][t], f->runs[k][t]);
        fprintf(stderr, "]");
    }
    fprintf(stderr,
            "\n[%s] %lu stage-vertices, %lu without an error bound (near a singularity), %lu "
            "constant and %lu copied components checked exactly, %lu refused runs checked, %lu "
            "zero-sign differences general vs planned (allowed: identity texture matrix "
            "skipped)\n",
            f->name, f->vertices, f->loose, f->consts, f->copies, f->refused_runs, f->zero_sign);
    fprintf(stderr,
            "[%s] %lu run components without an error bound: PROJECTED's divisor within the "
            "tier's error of 0\n",
            f->name, f->unbounded_div);
    fprintf(stderr,
            "[%s] for information (no contract): AoS and SoA differ in %lu fast and %lu approx "
            "components\n",
            f->name, f->aos_soa_diff[1], f->aos_soa_diff[2]);
    for (int t = 0; t < 4; t++)
        if (f->max_ratio[t] > 0.0) {
            fprintf(stderr, "[%s] tier %s: largest error / bound %.3f\n", f->name,
                    ic_tier_name(g_tiers[t]), f->max_ratio[t]);
            if (g_verbose)
                fprintf(stderr, "    at %s\n", f->max_where[t]);
        }
    fprintf(stderr, "[%s] %lu failures, %.1f s\n", f->name, f->failures, dt);
}

static uint64_t case_seed(uint64_t salt, unsigned long id)
{
    return tu_seed() ^ salt ^ (UINT64_C(0x9E3779B97F4A7C15) * ((uint64_t)id + 1));
}

/* The D3D product for one TCI source: TTFF (10) x matrix kind (4) x [set size 0..4, PASSTHRU
 * only] x output count (4) x LOCALVIEWER (2) x NORMALIZENORMALS (2) x VERTEXBLEND (5). */
static void d3d_family(const char *name, const uint32_t *tcis, unsigned ntci, uint64_t salt)
{
    fam f;
    fam_begin(&f, name);
    unsigned long id = 0;
    for (unsigned ti = 0; ti < ntci; ti++) {
        const uint32_t tci = tcis[ti];
        const unsigned nsize = tci == TG_TCI_PASSTHRU ? 5u : 1u;
        for (unsigned tt = 0; tt < 10; tt++)
            for (int mk = 0; mk < MK_COUNT; mk++)
                for (unsigned sz = 0; sz < nsize; sz++)
                    for (uint32_t cnt = 1; cnt <= 4; cnt++)
                        for (int lv = 0; lv < 2; lv++)
                            for (int nn = 0; nn < 2; nn++)
                                for (unsigned bl = 0; bl < 5; bl++, id++) {
                                    if (skip_case(&f, id))
                                        continue;
                                    tu_rng r;
                                    tu_rng_init(&r, case_seed(salt, id));
                                    tcase tc;
                                    memset(&tc, 0, sizeof tc);
                                    tc.id = id;
                                    d3d_device(&r, &tc, g_blend5[bl], lv, nn);
                                    random_sizes(&r, &tc);
                                    uint32_t set = pick_set(&r, &tc, tci == TG_TCI_PASSTHRU, sz);
                                    tc.st.stage_count = 1;
                                    d3d_stage(&r, &tc, 0, tci, set, g_ttff10[tt], mk, cnt);
                                    case_common(&r, &tc);
                                    gen_vertices(&r, &g_in[tc.ni], tc.k);
                                    run_case(&f, &tc);
                                }
    }
    fam_end(&f);
    assert_int_equal(f.failures, 0);
}

static void test_d3d_passthru(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_PASSTHRU};
    d3d_family("d3d_passthru", t, 1, UINT64_C(0x1111));
}

static void test_d3d_normal(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_CAMERASPACENORMAL};
    d3d_family("d3d_normal", t, 1, UINT64_C(0x2222));
}

static void test_d3d_position(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_CAMERASPACEPOSITION};
    d3d_family("d3d_position", t, 1, UINT64_C(0x3333));
}

static void test_d3d_reflection(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_CAMERASPACEREFLECTIONVECTOR};
    d3d_family("d3d_reflection", t, 1, UINT64_C(0x4444));
}

static void test_d3d_spheremap(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_SPHEREMAP};
    d3d_family("d3d_spheremap", t, 1, UINT64_C(0x5555));
}

static void test_d3d_sdk(void **state)
{
    (void)state;
    static const uint32_t t[] = {TG_TCI_SDK_SPHEREMAP, TG_TCI_LEGACY_SDK_SPHEREMAP};
    d3d_family("d3d_sdk", t, 2, UINT64_C(0x6666));
}

/* GL modes valid per coordinate */
static const uint32_t g_gl_st[6] = {TG_GL_NONE,       TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR,
                                    TG_GL_SPHERE_MAP, TG_GL_REFLECTION_MAP, TG_GL_NORMAL_MAP};
static const uint32_t g_gl_r[5] = {TG_GL_NONE, TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR,
                                   TG_GL_REFLECTION_MAP, TG_GL_NORMAL_MAP};
static const uint32_t g_gl_q[3] = {TG_GL_NONE, TG_GL_OBJECT_LINEAR, TG_GL_EYE_LINEAR};

/* The GL product: S (6) x T (6) x R (5) x Q (3) mixes, the linear ones (modes < 3 everywhere)
 * or the others, x normal handling (none, NORMALIZE, RESCALE, both) x texture matrix
 * (identity, general: projective, or 1 in 4 affine / zeros-and-ones); the size of set 0
 * rotates 0..4 over the 8 inner cases, so every mix meets every size. */
static void gl_family(const char *name, int maps, uint64_t salt)
{
    fam f;
    fam_begin(&f, name);
    unsigned long id = 0;
    for (unsigned a = 0; a < 6; a++)
        for (unsigned bb = 0; bb < 6; bb++)
            for (unsigned c = 0; c < 5; c++)
                for (unsigned d = 0; d < 3; d++) {
                    const int linear = a < 3 && bb < 3 && c < 3;
                    if (linear == maps)
                        continue;
                    const uint32_t modes[4] = {g_gl_st[a], g_gl_st[bb], g_gl_r[c], g_gl_q[d]};
                    for (unsigned nrm = 0; nrm < 4; nrm++)
                        for (int tm = 0; tm < 2; tm++, id++) {
                            if (skip_case(&f, id))
                                continue;
                            tu_rng r;
                            tu_rng_init(&r, case_seed(salt, id));
                            tcase tc;
                            memset(&tc, 0, sizeof tc);
                            tc.id = id;
                            gl_device(&r, &tc, nrm);
                            random_sizes(&r, &tc);
                            tc.size[0] = (uint32_t)(id % 5);
                            int mk = MK_IDENTITY;
                            if (tm) {
                                uint64_t x = tu_next(&r) % 8;
                                mk = x == 0 ? MK_AFFINE : x == 1 ? MK_ZERO_ONE : MK_PROJECTIVE;
                            }
                            tc.st.stage_count = 1;
                            gl_unit(&r, &tc, 0, modes, mk, 1u + (uint32_t)(tu_next(&r) % 4));
                            case_common(&r, &tc);
                            gen_vertices(&r, &g_in[tc.ni], 0);
                            run_case(&f, &tc);
                        }
                }
    fam_end(&f);
    assert_int_equal(f.failures, 0);
}

static void test_gl_linear(void **state)
{
    (void)state;
    gl_family("gl_linear", 0, UINT64_C(0x7777));
}

static void test_gl_maps(void **state)
{
    (void)state;
    gl_family("gl_maps", 1, UINT64_C(0x8888));
}

/* Several stages: random states of 2..8 stages, each drawn from its family's space. */
static void stages_family(const char *name, int gl, unsigned long count, uint64_t salt)
{
    static const uint32_t srcs[7] = {TG_TCI_PASSTHRU,
                                     TG_TCI_CAMERASPACENORMAL,
                                     TG_TCI_CAMERASPACEPOSITION,
                                     TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                     TG_TCI_SPHEREMAP,
                                     TG_TCI_SDK_SPHEREMAP,
                                     TG_TCI_LEGACY_SDK_SPHEREMAP};
    fam f;
    fam_begin(&f, name);
    for (unsigned long id = 0; id < count; id++) {
        if (skip_case(&f, id))
            continue;
        tu_rng r;
        tu_rng_init(&r, case_seed(salt, id));
        tcase tc;
        memset(&tc, 0, sizeof tc);
        tc.id = id;
        const unsigned nst = 2u + (unsigned)(id % 7);
        if (gl) {
            gl_device(&r, &tc, (unsigned)(tu_next(&r) % 4));
            random_sizes(&r, &tc);
            tc.st.stage_count = nst;
            for (unsigned u = 0; u < nst; u++) {
                uint32_t modes[4] = {g_gl_st[tu_next(&r) % 6], g_gl_st[tu_next(&r) % 6],
                                     g_gl_r[tu_next(&r) % 5], g_gl_q[tu_next(&r) % 3]};
                gl_unit(&r, &tc, u, modes, (int)(tu_next(&r) % MK_COUNT),
                        1u + (uint32_t)(tu_next(&r) % 4));
            }
        } else {
            uint32_t blend = g_blend5[tu_next(&r) % 5];
            /* the SDK mappings take no blending: a third of the states without it may use them */
            int sdk_ok = blend == TG_VBLEND_DISABLE;
            d3d_device(&r, &tc, blend, (int)(tu_next(&r) & 1), (int)(tu_next(&r) & 1));
            random_sizes(&r, &tc);
            tc.st.stage_count = nst;
            for (unsigned s = 0; s < nst; s++) {
                uint32_t tci = srcs[tu_next(&r) % (sdk_ok ? 7u : 5u)];
                uint32_t ttff = is_sdk(tci) ? TG_TTFF_DISABLE : g_ttff10[tu_next(&r) % 10];
                uint32_t set = pick_set(&r, &tc, 0, 0);
                if (tu_next(&r) % 8 == 0)
                    set = (tu_next(&r) & 1) ? 8u : 0xFFFFu;
                uint32_t mc = is_sdk(tci) ? 2u : 1u;
                d3d_stage(&r, &tc, s, tci, set, ttff, (int)(tu_next(&r) % MK_COUNT),
                          mc + (uint32_t)(tu_next(&r) % (5u - mc)));
            }
        }
        case_common(&r, &tc);
        gen_vertices(&r, &g_in[tc.ni], tc.k);
        run_case(&f, &tc);
    }
    fam_end(&f);
    assert_int_equal(f.failures, 0);
}

static void test_stages_d3d(void **state)
{
    (void)state;
    stages_family("stages_d3d", 0, 700, UINT64_C(0x9999));
}

static void test_stages_gl(void **state)
{
    (void)state;
    stages_family("stages_gl", 1, 500, UINT64_C(0xAAAA));
}

static int teardown(void **state)
{
    (void)state;
    inbufs_free();
    return 0;
}

int main(void)
{
    const char *v = getenv("TEXGEN_VERBOSE");
    g_verbose = v && *v && strcmp(v, "0") != 0;
    const char *mr = getenv("TEXGEN_REPORTS");
    if (mr && *mr)
        g_max_reports = strtoul(mr, NULL, 10);
    const char *pre = getenv("LD_PRELOAD"), *smp = getenv("TEXGEN_PROGRAMS_SAMPLE");
    if (pre && strstr(pre, "vgpreload"))
        g_sample = 8;
    if (smp && *smp)
        g_sample = strtoul(smp, NULL, 10);
    if (g_sample > 1)
        fprintf(stderr, "test_programs: 1 state in %lu runs (%s; TEXGEN_PROGRAMS_SAMPLE=1 for "
                        "every state)\n",
                g_sample, smp && *smp ? "TEXGEN_PROGRAMS_SAMPLE" : "under valgrind");
    (void)tu_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_d3d_passthru),  cmocka_unit_test(test_d3d_normal),
        cmocka_unit_test(test_d3d_position),  cmocka_unit_test(test_d3d_reflection),
        cmocka_unit_test(test_d3d_spheremap), cmocka_unit_test(test_d3d_sdk),
        cmocka_unit_test(test_gl_linear),     cmocka_unit_test(test_gl_maps),
        cmocka_unit_test(test_stages_d3d),    cmocka_unit_test(test_stages_gl),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
