/* test_modes.c - every D3D TCI mode and every GL texgen mode against the double oracle.
 *
 * Random seeded inputs (tu_seed(), printed once), random affine world/view/modelview matrices
 * (uniform and anisotropic scale), 0-3 blend weights, with and without normalization, every TTFF
 * value and policy, output counts 1-4, through tg_eval_soa and tg_plan_create + tg_run_soa (the
 * two must also agree bit for bit), and the AoS path (tg_run_aos) with a 32-byte D3D vertex
 * (and a 44-byte skinned one), which must give bitwise the SoA results for the same plan.
 *
 * Error bound. Every output is compared as |got - want| <= TOL * mag, where want is the double
 * oracle and mag = max(1, |want|_inf, |src|_inf) over the vertex's 4 components, src being the
 * vector that enters the texture transform. Why TOL = 1e-5 suffices and is still tight:
 *  - the exact tier is float arithmetic with round-to-nearest, unit roundoff u = 2^-24 = 6e-8;
 *  - the longest chain (blend 4 matrices: world*view product, inverse-transpose, 4 weighted
 *    matrix-vector products, normalize, reflect, sphere map, texture transform, projection)
 *    has about 40 roundings, each of at most u relative to the magnitude of the values in
 *    flight, which mag bounds (the inputs are generated so that intermediate values are not
 *    much larger than src: positions <= 2, scales <= 2, translations <= 2, the camera 20 units
 *    away);
 *  - conditioning is bounded by rejecting vertices: the normal matrix of a scale in [0.5,2]
 *    times [0.7,1.3] has condition <= 6; vertices are regenerated if the raw normal is < 0.2
 *    long before normalization, the eye vector < 1 long, the sphere-map denominator
 *    (|R' | or m) < 0.25 |R|, the projective divisor < 0.25 |src|, so no step amplifies
 *    relative errors more than ~5x;
 *  - 40 * 6e-8 * 5 = 1.2e-5 is a worst case that needs every rounding to line up; the observed
 *    maximum over 60 seeds is 0.35 * TOL * mag (reflection vectors of 4-matrix blends through
 *    a projected texture transform whose divisor is near the 0.25 limit), typically 0.1-0.2;
 *    set TEXGEN_VERBOSE=1 to print it and where it occurred. A wrong formula, matrix order, sign,
 * padding or component is off by >= 1e-2 * mag on random inputs.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

#define TOL 1e-5

/* The bound in use (TOL for the exact tier; see test_tiers for the others). */
static double g_tol = TOL;

/* ---------------------------------------------------------------------------------------------
 * vertex batches
 */
enum {
    S_X,
    S_Y,
    S_Z,
    S_NX,
    S_NY,
    S_NZ,
    S_W0,
    S_W1,
    S_W2,
    S_T0,
    S_T1,
    S_T2,
    S_T3,
    S_OLD0,
    S_OLD1,
    S_COUNT
};

typedef struct batch {
    size_t n;
    float *a[S_COUNT];
    uint32_t tex_count;
} batch;

/* input texcoord dimension for the next run_case (> 4: random) */
static uint32_t g_tex_count_override = 0xFFFFFFFFu;

static double g_max_ratio; /* max err / (TOL * mag) seen, for calibration */
static unsigned long g_compared;
static char g_max_where[640];

static void batch_alloc(batch *b, size_t n)
{
    b->n = n;
    b->tex_count = 0;
    for (int s = 0; s < S_COUNT; s++) {
        b->a[s] = calloc(n ? n : 1, sizeof(float));
        assert_non_null(b->a[s]);
    }
}

static void batch_free(batch *b)
{
    for (int s = 0; s < S_COUNT; s++)
        free(b->a[s]);
}

static void batch_soa(const batch *b, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = b->a[S_X];
    in->y = b->a[S_Y];
    in->z = b->a[S_Z];
    in->nx = b->a[S_NX];
    in->ny = b->a[S_NY];
    in->nz = b->a[S_NZ];
    for (int i = 0; i < 3; i++)
        in->weight[i] = b->a[S_W0 + i];
    for (int i = 0; i < 4; i++)
        in->texcoord[0][i] = b->a[S_T0 + i];
    in->texcoord_size[0] = b->tex_count;
}

static void batch_vertex(const batch *b, size_t i, oracle_vertex *v)
{
    memset(v, 0, sizeof *v);
    v->x = (double)b->a[S_X][i];
    v->y = (double)b->a[S_Y][i];
    v->z = (double)b->a[S_Z][i];
    v->nx = (double)b->a[S_NX][i];
    v->ny = (double)b->a[S_NY][i];
    v->nz = (double)b->a[S_NZ][i];
    for (int k = 0; k < 3; k++)
        v->w[k] = (double)b->a[S_W0 + k][i];
    for (int k = 0; k < 4; k++)
        v->tex[k] = (double)b->a[S_T0 + k][i];
    v->tex_count = b->tex_count;
    v->old_uv[0] = (double)b->a[S_OLD0][i];
    v->old_uv[1] = (double)b->a[S_OLD1][i];
}

/* random raw values of vertex i */
static void gen_vertex(tu_rng *r, batch *b, size_t i, unsigned nweights, int positive_tex)
{
    b->a[S_X][i] = (float)tu_uniform(r, -2.0, 2.0);
    b->a[S_Y][i] = (float)tu_uniform(r, -2.0, 2.0);
    b->a[S_Z][i] = (float)tu_uniform(r, -2.0, 2.0);
    double nv[3];
    tu_unit_vector(r, nv);
    double len = tu_uniform(r, 0.5, 1.5); /* not unit: normalization must matter */
    b->a[S_NX][i] = (float)(nv[0] * len);
    b->a[S_NY][i] = (float)(nv[1] * len);
    b->a[S_NZ][i] = (float)(nv[2] * len);
    for (unsigned k = 0; k < 3; k++)
        b->a[S_W0 + k][i] = k < nweights ? (float)tu_uniform(r, 0.0, 1.0 / nweights) : 0.0f;
    for (int k = 0; k < 4; k++)
        b->a[S_T0 + k][i] =
            positive_tex ? (float)tu_uniform(r, 0.2, 1.0) : (float)tu_uniform(r, -1.0, 1.0);
    b->a[S_OLD0][i] = (float)tu_uniform(r, -3.0, -2.0); /* never a valid tu/tv */
    b->a[S_OLD1][i] = (float)tu_uniform(r, 2.0, 3.0);
}

static int is_identity(const float m[16])
{
    for (int i = 0; i < 16; i++)
        if (m[i] != ((i % 5 == 0) ? 1.0f : 0.0f))
            return 0;
    return 1;
}

static double inf_norm4(const double v[4])
{
    double m = 0.0;
    for (int c = 0; c < 4; c++)
        if (fabs(v[c]) > m)
            m = fabs(v[c]);
    return m;
}

static double len3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int oracle_ok(const tg_state *st, const oracle_vertex *v, double out[4])
{
    int rc = oracle_eval(st, v, out);
    assert_int_equal(rc, 0);
    return rc;
}

/* the source vector that enters the texture transform */
static void src_vector(const tg_state *st, const oracle_vertex *v, double src[4])
{
    tg_state s = *st;
    if (s.api == TG_API_D3D)
        s.stage[0].ttff = TG_TTFF_DISABLE;
    else
        tu_identity(s.stage[0].texture);
    oracle_ok(&s, v, src);
}

/* The legacy SDK z-check in double: n . [m13 m23 m33] of world[0]*view. */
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

/* Is vertex v well conditioned for st (see the bound at the top)? */
static int d3d_vertex_ok(const tg_state *st, const oracle_vertex *v)
{
    const uint32_t tci = st->stage[0].texcoord_index;
    tg_state s;
    double o[4];
    if (tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP)
        return fabs(sdk_nz(st, v)) > 1e-3; /* the float and double z-checks agree */
    const int refl = tci == TG_TCI_CAMERASPACEREFLECTIONVECTOR || tci == TG_TCI_SPHEREMAP;
    const int local = st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
    if (refl || tci == TG_TCI_CAMERASPACENORMAL) {
        s = *st;
        s.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        s.normalize_normals = 0;
        s.stage[0].ttff = TG_TTFF_DISABLE;
        oracle_ok(&s, v, o);
        if (len3(o) < 0.2)
            return 0;
    }
    if (refl && local) {
        s = *st;
        s.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
        s.stage[0].ttff = TG_TTFF_DISABLE;
        oracle_ok(&s, v, o);
        if (len3(o) < 1.0)
            return 0;
    }
    if (tci == TG_TCI_SPHEREMAP) {
        s = *st;
        s.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        s.stage[0].ttff = TG_TTFF_DISABLE;
        oracle_ok(&s, v, o);
        double lr = len3(o);
        double q[3] = {o[0], o[1], o[2] + (st->spheremap == TG_SPHEREMAP_LH_MIRROR ? -1.0 : 1.0)};
        if (len3(q) < 0.25 * fmax(1.0, lr))
            return 0;
    }
    /* (PASSTHRU of a set the vertex does not have reads zeros: every divisor is 0, and the
     * result the constant (0, 1, 0, 1) or zeros, which need no condition) */
    if ((st->stage[0].ttff & TG_TTFF_PROJECTED) && !(tci == TG_TCI_PASSTHRU && v->tex_count == 0)) {
        uint32_t cnt = st->stage[0].ttff & 7u;
        double src[4];
        src_vector(st, v, src);
        s = *st;
        s.projected = TG_PROJECTED_KEEP;
        oracle_ok(&s, v, o);
        if (fabs(o[cnt - 1]) < 0.25 * fmax(1.0, inf_norm4(src)))
            return 0;
    }
    return 1;
}

static int uses_gl(const tg_state *st, uint32_t mode)
{
    for (int c = 0; c < 4; c++)
        if (st->stage[0].gl_texgen[c] == mode)
            return 1;
    return 0;
}

static int gl_vertex_ok(const tg_state *st, const oracle_vertex *v)
{
    tg_state s;
    double o[4];
    const int sph = uses_gl(st, TG_GL_SPHERE_MAP);
    const int refl = sph || uses_gl(st, TG_GL_REFLECTION_MAP);
    if (refl || uses_gl(st, TG_GL_NORMAL_MAP)) {
        s = *st;
        s.gl_normalize = 0;
        s.gl_rescale_normal = 0;
        for (int c = 0; c < 3; c++)
            s.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
        s.stage[0].gl_texgen[3] = TG_GL_NONE;
        tu_identity(s.stage[0].texture);
        oracle_ok(&s, v, o);
        if (len3(o) < 0.2)
            return 0;
    }
    if (refl) {
        s = *st;
        for (int c = 0; c < 3; c++) {
            s.stage[0].gl_texgen[c] = TG_GL_EYE_LINEAR;
            for (int j = 0; j < 4; j++)
                s.stage[0].eye_plane[c][j] = c == j ? 1.0f : 0.0f;
        }
        s.stage[0].gl_texgen[3] = TG_GL_NONE;
        tu_identity(s.stage[0].texture);
        oracle_ok(&s, v, o);
        if (len3(o) < 1.0)
            return 0;
    }
    if (sph) {
        s = *st;
        for (int c = 0; c < 3; c++)
            s.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        s.stage[0].gl_texgen[3] = TG_GL_NONE;
        tu_identity(s.stage[0].texture);
        oracle_ok(&s, v, o);
        double q[3] = {o[0], o[1], o[2] + 1.0};
        if (len3(q) < 0.25 * fmax(1.0, len3(o)))
            return 0;
    }
    return 1;
}

static int vertex_ok(const tg_state *st, const oracle_vertex *v)
{
    return st->api == TG_API_D3D ? d3d_vertex_ok(st, v) : gl_vertex_ok(st, v);
}

static void describe(const tg_state *st, uint32_t count, char *buf, size_t len);
static void reroll_matrices(tu_rng *r, tg_state *st);
static unsigned long g_rerolls;

/* Fill b with n well-conditioned vertices for st; want/mag receive the oracle's answers. Some
 * random matrix sets admit no well-conditioned vertex (e.g. bones that all scale by ~2 give
 * normals too short for a projective divisor): then the state's matrices are drawn again,
 * keeping every enum and policy, and the batch restarts. */
static void gen_batch(tu_rng *r, tg_state *st, batch *b, double (*want)[4], double *mag)
{
    const unsigned nw = st->api == TG_API_D3D ? st->vertex_blend : 0u;
    const int positive_tex = st->api == TG_API_D3D && (st->stage[0].ttff & TG_TTFF_PROJECTED) != 0;
    int rerolls = 0;
restart:
    for (size_t i = 0; i < b->n; i++) {
        oracle_vertex v;
        int tries = 0;
        for (;;) {
            gen_vertex(r, b, i, nw, positive_tex);
            batch_vertex(b, i, &v);
            if (vertex_ok(st, &v))
                break;
            if (++tries > 500) {
                if (++rerolls > 20) {
                    char d[512];
                    describe(st, 4, d, sizeof d);
                    fail_msg("could not generate a well-conditioned vertex for %s", d);
                }
                g_rerolls++;
                reroll_matrices(r, st);
                goto restart;
            }
        }
        oracle_ok(st, &v, want[i]);
        double src[4];
        src_vector(st, &v, src);
        mag[i] = fmax(1.0, fmax(inf_norm4(want[i]), inf_norm4(src)));
        if (st->api == TG_API_GL && uses_gl(st, TG_GL_EYE_LINEAR)) {
            /* eye planes see P (|P| ~ 20): cancellation happens relative to |P| */
            tg_state s = *st;
            for (int c = 0; c < 4; c++) {
                s.stage[0].gl_texgen[c] = TG_GL_EYE_LINEAR;
                for (int j = 0; j < 4; j++)
                    s.stage[0].eye_plane[c][j] = c == j ? 1.0f : 0.0f;
            }
            tu_identity(s.stage[0].texture);
            double pe[4];
            oracle_ok(&s, &v, pe);
            mag[i] = fmax(mag[i], inf_norm4(pe));
        }
    }
}

/* ---------------------------------------------------------------------------------------------
 * state descriptions for failure messages
 */
static void describe(const tg_state *st, uint32_t count, char *buf, size_t len)
{
    if (st->api == TG_API_D3D)
        snprintf(buf, len,
                 "D3D tci=0x%x ttff=0x%x blend=%u normalize=%d local=%d count=%u "
                 "policies(sph=%d nonlocal=%d count1=%d blend_normal=%d singular=%d "
                 "position=%d projected=%d)",
                 (unsigned)st->stage[0].texcoord_index, (unsigned)st->stage[0].ttff,
                 (unsigned)st->vertex_blend, st->normalize_normals, st->local_viewer,
                 (unsigned)count, (int)st->spheremap, (int)st->nonlocal, (int)st->count1,
                 (int)st->blend_normal, (int)st->singular, (int)st->position, (int)st->projected);
    else
        snprintf(buf, len, "GL texgen=(0x%x,0x%x,0x%x,0x%x) normalize=%d rescale=%d count=%u",
                 (unsigned)st->stage[0].gl_texgen[0], (unsigned)st->stage[0].gl_texgen[1],
                 (unsigned)st->stage[0].gl_texgen[2], (unsigned)st->stage[0].gl_texgen[3],
                 st->gl_normalize, st->gl_rescale_normal, (unsigned)count);
}

/* ---------------------------------------------------------------------------------------------
 * running and comparing
 */
#define CANARY_BITS 0x7FC0DEADu

static float canary(void)
{
    float f;
    uint32_t u = CANARY_BITS;
    memcpy(&f, &u, sizeof f);
    return f;
}

static int is_sdk(const tg_state *st)
{
    return st->api == TG_API_D3D && (st->stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP ||
                                     st->stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP);
}

static void prefill(const tg_state *st, const batch *b, float **out, uint32_t count)
{
    for (uint32_t c = 0; c < count; c++)
        for (size_t i = 0; i < b->n; i++)
            out[c][i] = (is_sdk(st) && c < 2) ? b->a[S_OLD0 + c][i] : canary();
}

static void check_outputs(const tg_state *st, const batch *b, float *const *out, uint32_t count,
                          const double (*want)[4], const double *mag, const char *how)
{
    const int legacy = is_sdk(st) && st->stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP;
    for (size_t i = 0; i < b->n; i++) {
        /* the legacy loop skipped this vertex: the oracle returned its old (tu, tv) */
        const int skipped = legacy && want[i][0] == (double)b->a[S_OLD0][i] &&
                            want[i][1] == (double)b->a[S_OLD1][i];
        for (uint32_t c = 0; c < count; c++) {
            double got = (double)out[c][i];
            if (skipped && c >= 2) {
                /* all `count` components of a skipped vertex stay untouched */
                if (!tu_same_bits(out[c][i], canary()))
                    fail_msg("%s: legacy SDK wrote component %u of skipped vertex %zu (%.9g)", how,
                             (unsigned)c, i, got);
                continue;
            }
            double err = tu_abs_err(got, want[i][c]);
            double tol = g_tol * mag[i];
            if (skipped)
                tol = 0.0; /* a skipped vertex keeps its old value exactly */
            g_compared++;
            if (tol > 0.0 && err / tol > g_max_ratio) {
                g_max_ratio = err / tol;
                describe(st, count, g_max_where, sizeof g_max_where);
                snprintf(g_max_where + strlen(g_max_where),
                         sizeof g_max_where - strlen(g_max_where),
                         " component %u got %.9g want %.9g mag %.3g", (unsigned)c, got, want[i][c],
                         mag[i]);
            }
            if (!(err <= tol)) {
                char d[512];
                oracle_vertex v;
                batch_vertex(b, i, &v);
                describe(st, count, d, sizeof d);
                fail_msg("%s: %s\n  vertex %zu p=(%.9g %.9g %.9g) n=(%.9g %.9g %.9g) "
                         "w=(%.9g %.9g %.9g) tex=(%.9g %.9g %.9g %.9g)/%u\n"
                         "  component %u: got %.9g want %.9g (err %.3g > tol %.3g)",
                         how, d, i, v.x, v.y, v.z, v.nx, v.ny, v.nz, v.w[0], v.w[1], v.w[2],
                         v.tex[0], v.tex[1], v.tex[2], v.tex[3], v.tex_count, (unsigned)c, got,
                         want[i][c], err, tol);
            }
        }
    }
}

/* Output flags to cycle through: the values written must not depend on them. */
static const uint32_t k_out_flags[] = {0u, TG_OUT_STREAM, TG_OUT_CACHED, TG_OUT_WRITE_COMBINED};

/* Runs st over a fresh random batch of n vertices: tg_eval_soa (the active ISA), then a plan
 * forced onto every ISA the CPU supports (tg_plan_set_isa), each with other output flags.
 * Every run is compared to the oracle; the eval run and the plan run on the active ISA must
 * agree bit for bit, and in the exact tier every ISA must agree with scalar bit for bit. */
static void run_case(tu_rng *r, const tg_state *st0, uint32_t count, size_t n)
{
    tg_state cur = *st0; /* gen_batch may draw new matrices */
    const tg_state *st = &cur;
    batch b;
    batch_alloc(&b, n);
    /* PASSTHRU and GL NONE read tex_count components; the other modes ignore them */
    b.tex_count = g_tex_count_override <= 4u ? g_tex_count_override : (uint32_t)(tu_next(r) % 5u);
    double(*want)[4] = malloc((n ? n : 1) * sizeof *want);
    double *mag = malloc((n ? n : 1) * sizeof *mag);
    assert_non_null(want);
    assert_non_null(mag);
    gen_batch(r, &cur, &b, want, mag);

    tg_soa_in in;
    batch_soa(&b, &in);
    /* run 0: tg_eval_soa; run 1 + isa: a plan forced onto isa */
    enum { RUNS = 5 };
    float *o[RUNS][4];
    int ran[RUNS] = {0};
    memset(o, 0, sizeof o);
    for (int k = 0; k < RUNS; k++) {
        const tg_isa isa = (tg_isa)(k - 1);
        if (k > 0 && !tg_isa_supported(isa))
            continue;
        for (uint32_t c = 0; c < count; c++) {
            o[k][c] = tu_guard_alloc_end(n);
            assert_non_null(o[k][c]);
        }
        prefill(st, &b, o[k], count);
        tg_soa_out out;
        memset(&out, 0, sizeof out);
        for (uint32_t c = 0; c < count; c++)
            out.c[c] = o[k][c];
        out.count = count;
        out.flags = k == 0 ? 0u : k_out_flags[(size_t)(k - 1 + (int)(tu_next(r) % 4u)) % 4u];
        tg_status s;
        char how[64];
        if (k == 0) {
            s = tg_eval_soa(st, &in, &out, n);
            snprintf(how, sizeof how, "tg_eval_soa");
        } else {
            tg_plan *plan = NULL;
            assert_int_equal(tg_plan_create(st, &plan), TG_OK);
            assert_int_equal(tg_plan_set_isa(plan, isa), TG_OK);
            s = tg_run_soa(plan, &in, &out, n);
            tg_plan_destroy(plan);
            snprintf(how, sizeof how, "tg_run_soa isa=%s flags=0x%x", tg_isa_name(isa),
                     (unsigned)out.flags);
        }
        if (s != TG_OK) {
            char d[512];
            describe(st, count, d, sizeof d);
            fail_msg("%s: %s: %s", how, tg_status_str(s), d);
        }
        check_outputs(st, &b, o[k], count, (const double(*)[4])want, mag, how);
        ran[k] = 1;
    }

    const int active = 1 + (int)tg_isa_active();
    for (int k = 1; k < RUNS; k++) {
        if (!ran[k])
            continue;
        /* eval == the active ISA (any tier); exact tier: every ISA == scalar */
        const int ref = k == active ? 0 : (st->tier == TG_TIER_EXACT ? 1 : -1);
        if (ref < 0 || ref == k)
            continue;
        for (uint32_t c = 0; c < count; c++)
            for (size_t i = 0; i < n; i++)
                if (!tu_same_bits(o[k][c][i], o[ref][c][i])) {
                    char d[512];
                    describe(st, count, d, sizeof d);
                    fail_msg("%s: isa %s differs from %s at vertex %zu component %u: %a vs %a", d,
                             tg_isa_name((tg_isa)(k - 1)), ref == 0 ? "tg_eval_soa" : "scalar", i,
                             (unsigned)c, (double)o[k][c][i], (double)o[ref][c][i]);
                }
    }

    for (int k = 0; k < RUNS; k++)
        for (uint32_t c = 0; c < count; c++)
            tu_guard_free(o[k][c]);
    free(want);
    free(mag);
    batch_free(&b);
}

/* ---------------------------------------------------------------------------------------------
 * random states
 */
static void random_view(tu_rng *r, float m[16], int aniso)
{
    tu_random_affine(r, m, 0.7, 1.3, 1.0, aniso);
    m[14] = (float)tu_uniform(r, 19.0, 21.0); /* camera 20 units away along z */
}

static void random_texture(tu_rng *r, float m[16], uint32_t ttff)
{
    tu_random_affine(r, m, 0.5, 2.0, 1.0, 1);
    /* a little projective part as well */
    m[3] = (float)tu_uniform(r, -0.2, 0.2);
    m[7] = (float)tu_uniform(r, -0.2, 0.2);
    m[11] = (float)tu_uniform(r, -0.2, 0.2);
    m[15] = (float)tu_uniform(r, 0.5, 1.5);
    if (ttff & TG_TTFF_PROJECTED) {
        /* keep the divisor (component count-1) away from 0: column ~ 0.5*(1,1,1,1) */
        uint32_t c = (ttff & 7u) - 1u;
        for (int row = 0; row < 4; row++)
            m[4 * row + c] = (float)(0.5 + tu_uniform(r, -0.1, 0.1));
    }
}

static void random_d3d(tu_rng *r, tg_state *st, uint32_t tci, uint32_t blend, int normalize,
                       uint32_t ttff, unsigned variant)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = tci;
    st->vertex_blend = blend;
    st->normalize_normals = normalize;
    st->stage[0].ttff = ttff;
    const int aniso = (variant & 1u) != 0;
    const int projective = (variant % 3u) == 2u;
    for (uint32_t i = 0; i <= blend; i++) {
        tu_random_affine(r, st->world[i], 0.5, 2.0, 2.0, aniso);
        if (projective)
            st->world[i][15] = (float)tu_uniform(r, 0.5, 2.0); /* w != 1, last column (0,0,0,s) */
    }
    random_view(r, st->view, aniso && (variant & 2u));
    random_texture(r, st->stage[0].texture, ttff);
    st->local_viewer = (int)((variant >> 1) & 1u);
    st->spheremap = (tg_spheremap_policy)((variant >> 2) & 1u);
    st->nonlocal = (tg_nonlocal_policy)(variant % 3u);
    st->count1 = (tg_count1_policy)((variant >> 3) & 1u);
    st->blend_normal = (tg_blend_normal_policy)((variant >> 4) & 1u);
    st->position = (tg_position_policy)((variant >> 5) & 1u);
    st->projected = (tg_projected_policy)((variant >> 6) & 1u);
}

static const uint32_t k_ttffs[] = {
    TG_TTFF_DISABLE,
    TG_TTFF_COUNT1,
    TG_TTFF_COUNT2,
    TG_TTFF_COUNT3,
    TG_TTFF_COUNT4,
    TG_TTFF_COUNT2 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT3 | TG_TTFF_PROJECTED,
    TG_TTFF_COUNT4 | TG_TTFF_PROJECTED,
};
#define N_TTFF (sizeof k_ttffs / sizeof k_ttffs[0])

static size_t random_n(tu_rng *r)
{
    /* odd sizes around SIMD widths (4, 8, 16) and a long run */
    static const size_t sizes[] = {1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 64, 67};
    return sizes[tu_next(r) % (sizeof sizes / sizeof sizes[0])];
}

/* The SDK mappings produce (tu, tv): an output of 1 component is TG_ERR_COMPONENTS, and
 * nothing is written. */
static void sdk_count1_rejected(uint32_t tci)
{
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = tci;
    float nx[3] = {0, 0, 0}, ny[3] = {0, 0, 0}, nz[3] = {-1, -1, -1}, o[3] = {7, 7, 7};
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = in.y = in.z = nx;
    in.nx = nx;
    in.ny = ny;
    in.nz = nz;
    tg_soa_out out;
    memset(&out, 0, sizeof out);
    out.c[0] = o;
    out.count = 1;
    assert_int_equal(tg_eval_soa(&st, &in, &out, 3), TG_ERR_COMPONENTS);
    for (int i = 0; i < 3; i++)
        assert_true(o[i] == 7.0f);
}

static void d3d_mode_sweep(uint32_t tci, uint64_t salt)
{
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ salt);
    const int sdk = tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
    unsigned variant = 0;
    for (uint32_t blend = 0; blend <= (sdk ? 0u : 3u); blend++)
        for (int normalize = 0; normalize <= 1; normalize++)
            for (size_t t = 0; t < (sdk ? 1u : N_TTFF); t++)
                for (uint32_t count = sdk ? 2u : 1u; count <= 4; count++) {
                    /* two variants (policies, aniso, local viewer) per combination */
                    for (int rep = 0; rep < 2; rep++) {
                        tg_state st;
                        random_d3d(&r, &st, tci, blend, normalize, k_ttffs[t],
                                   variant + (unsigned)(tu_next(&r) & 0x7Fu));
                        variant++;
                        run_case(&r, &st, count, random_n(&r));
                    }
                }
    if (sdk)
        sdk_count1_rejected(tci);
}

static void test_d3d_passthru(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x1001u);
    unsigned variant = 0;
    for (uint32_t tc = 0; tc <= 4; tc++)
        for (uint32_t blend = 0; blend <= 3u; blend += 3u)
            for (int normalize = 0; normalize <= 1; normalize++)
                for (size_t t = 0; t < N_TTFF; t++)
                    for (uint32_t count = 1; count <= 4; count++) {
                        tg_state st;
                        random_d3d(&r, &st, TG_TCI_PASSTHRU, blend, normalize, k_ttffs[t],
                                   variant++);
                        g_tex_count_override = tc;
                        run_case(&r, &st, count, random_n(&r));
                    }
    g_tex_count_override = 0xFFFFFFFFu;
}

static void test_d3d_cameraspacenormal(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_CAMERASPACENORMAL, 0x1002u);
}

static void test_d3d_cameraspaceposition(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_CAMERASPACEPOSITION, 0x1003u);
}

static void test_d3d_reflectionvector(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_CAMERASPACEREFLECTIONVECTOR, 0x1004u);
}

static void test_d3d_spheremap(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_SPHEREMAP, 0x1005u);
}

static void test_d3d_sdk_spheremap(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_SDK_SPHEREMAP, 0x1006u);
}

static void test_d3d_legacy_sdk_spheremap(void **state)
{
    (void)state;
    d3d_mode_sweep(TG_TCI_LEGACY_SDK_SPHEREMAP, 0x1007u);
}

/* ---------------------------------------------------------------------------------------------
 * OpenGL
 */
static const uint32_t k_gl_modes[] = {TG_GL_NONE,       TG_GL_EYE_LINEAR, TG_GL_OBJECT_LINEAR,
                                      TG_GL_SPHERE_MAP, TG_GL_NORMAL_MAP, TG_GL_REFLECTION_MAP};

static int gl_mode_valid(uint32_t m, int c)
{
    if (m == TG_GL_SPHERE_MAP)
        return c < 2;
    if (m == TG_GL_NORMAL_MAP || m == TG_GL_REFLECTION_MAP)
        return c < 3;
    return 1;
}

static void random_gl(tu_rng *r, tg_state *st, unsigned variant)
{
    tg_state_init_gl(st);
    const int aniso = (variant & 1u) != 0;
    float w[16], v[16];
    tu_random_affine(r, w, 0.5, 2.0, 2.0, aniso);
    if (variant % 3u == 2u)
        w[15] = (float)tu_uniform(r, 0.5, 2.0); /* w != 1 (GL never divides it out) */
    random_view(r, v, 0);
    v[14] = -v[14]; /* GL looks along -z */
    tu_mat_mul(w, v, st->modelview);
    if ((variant >> 1) % 3u == 0u)
        tu_identity(st->stage[0].texture); /* the common case: identity is skipped */
    else
        random_texture(r, st->stage[0].texture, 0);
    for (int c = 0; c < 4; c++)
        for (int j = 0; j < 4; j++) {
            st->stage[0].eye_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
            st->stage[0].object_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
        }
    st->gl_normalize = (int)((variant >> 2) & 1u);
    st->gl_rescale_normal = (int)((variant >> 3) & 1u);
}

/* New random matrices (and planes) for st, keeping every enum, flag and policy. */
static void reroll_matrices(tu_rng *r, tg_state *st)
{
    const int aniso = (int)(tu_next(r) & 1u);
    if (st->api == TG_API_D3D) {
        const int projective = st->world[0][15] != 1.0f;
        for (uint32_t i = 0; i <= st->vertex_blend; i++) {
            tu_random_affine(r, st->world[i], 0.5, 2.0, 2.0, aniso);
            if (projective)
                st->world[i][15] = (float)tu_uniform(r, 0.5, 2.0);
        }
        random_view(r, st->view, aniso && (tu_next(r) & 1u));
        random_texture(r, st->stage[0].texture, st->stage[0].ttff);
    } else {
        float w[16], v[16];
        const int projective = st->modelview[15] != 1.0f;
        tu_random_affine(r, w, 0.5, 2.0, 2.0, aniso);
        if (projective)
            w[15] = (float)tu_uniform(r, 0.5, 2.0);
        random_view(r, v, 0);
        v[14] = -v[14];
        tu_mat_mul(w, v, st->modelview);
        if (!is_identity(st->stage[0].texture))
            random_texture(r, st->stage[0].texture, 0);
        for (int c = 0; c < 4; c++)
            for (int j = 0; j < 4; j++) {
                st->stage[0].eye_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
                st->stage[0].object_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
            }
    }
}

static void gl_mode_sweep(uint32_t mode, uint64_t salt)
{
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ salt);
    unsigned variant = 0;
    for (unsigned rep = 0; rep < 64; rep++)
        for (uint32_t count = 1; count <= 4; count++) {
            tg_state st;
            random_gl(&r, &st, variant++);
            for (int c = 0; c < 4; c++) {
                if (gl_mode_valid(mode, c) && (rep & 3u) != 3u)
                    st.stage[0].gl_texgen[c] = mode;
                else /* the other coordinates: a random valid mode */
                    for (;;) {
                        uint32_t m = k_gl_modes[tu_next(&r) % 6u];
                        if (gl_mode_valid(m, c)) {
                            st.stage[0].gl_texgen[c] = m;
                            break;
                        }
                    }
            }
            g_tex_count_override = rep % 5u;
            run_case(&r, &st, count, random_n(&r));
        }
    g_tex_count_override = 0xFFFFFFFFu;
}

static void test_gl_none(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_NONE, 0x2001u);
}

static void test_gl_eye_linear(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_EYE_LINEAR, 0x2002u);
}

static void test_gl_object_linear(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_OBJECT_LINEAR, 0x2003u);
}

static void test_gl_sphere_map(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_SPHERE_MAP, 0x2004u);
}

static void test_gl_normal_map(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_NORMAL_MAP, 0x2005u);
}

static void test_gl_reflection_map(void **state)
{
    (void)state;
    gl_mode_sweep(TG_GL_REFLECTION_MAP, 0x2006u);
}

/* ---------------------------------------------------------------------------------------------
 * AoS vs SoA: bitwise the same results for the same plan
 */
typedef struct d3d_vertex32 {
    float x, y, z;
    float nx, ny, nz;
    float tu, tv;
} d3d_vertex32;

typedef struct d3d_vertex44 {
    float x, y, z;
    float w0, w1, w2;
    float nx, ny, nz;
    float tu, tv;
} d3d_vertex44;

_Static_assert(sizeof(d3d_vertex32) == 32, "32-byte vertex");
_Static_assert(sizeof(d3d_vertex44) == 44, "44-byte vertex");

/* Runs plan over b both ways on one ISA; AoS input is built from the same floats. */
static void aos_vs_soa_isa(const tg_state *st, const batch *b, uint32_t count, int skinned,
                           tg_isa isa, uint32_t flags)
{
    const size_t n = b->n;
    const size_t vsize = skinned ? sizeof(d3d_vertex44) : sizeof(d3d_vertex32);
    unsigned char *vb = calloc(n ? n : 1, vsize);
    assert_non_null(vb);
    for (size_t i = 0; i < n; i++) {
        float f[11];
        int k = 0;
        f[k++] = b->a[S_X][i];
        f[k++] = b->a[S_Y][i];
        f[k++] = b->a[S_Z][i];
        if (skinned) {
            f[k++] = b->a[S_W0][i];
            f[k++] = b->a[S_W1][i];
            f[k++] = b->a[S_W2][i];
        }
        f[k++] = b->a[S_NX][i];
        f[k++] = b->a[S_NY][i];
        f[k++] = b->a[S_NZ][i];
        f[k++] = b->a[S_T0][i];
        f[k++] = b->a[S_T1][i];
        memcpy(vb + i * vsize, f, (size_t)k * sizeof(float));
    }
    tg_aos_in ain;
    memset(&ain, 0, sizeof ain);
    ain.position.base = vb;
    ain.position.offset = 0;
    ain.position.stride = vsize;
    ain.normal.base = vb;
    ain.normal.offset = skinned ? 24u : 12u;
    ain.normal.stride = vsize;
    if (skinned) {
        ain.weights.base = vb;
        ain.weights.offset = 12;
        ain.weights.stride = vsize;
        ain.weight_count = 3;
    }
    ain.texcoord[0].base = vb;
    ain.texcoord[0].offset = skinned ? 36u : 24u;
    ain.texcoord[0].stride = vsize;
    ain.texcoord_size[0] = b->tex_count;

    /* output: count floats per vertex with a 4-byte gap before and after */
    const size_t ostride = 4u * count + 8u;
    unsigned char *ob = malloc((n ? n : 1) * ostride);
    assert_non_null(ob);
    for (size_t i = 0; i < n; i++) {
        float g[6];
        g[0] = canary();
        for (uint32_t c = 0; c < count; c++)
            g[1 + c] = (is_sdk(st) && c < 2) ? b->a[S_OLD0 + c][i] : canary();
        g[1 + count] = canary();
        memcpy(ob + i * ostride, g, ostride);
    }
    tg_aos_out aout;
    memset(&aout, 0, sizeof aout);
    aout.base = ob;
    aout.offset = 4;
    aout.stride = ostride;
    aout.count = count;

    tg_soa_in in;
    batch_soa(b, &in);
    float *so[4] = {NULL, NULL, NULL, NULL};
    for (uint32_t c = 0; c < count; c++) {
        so[c] = tu_guard_alloc_end(n);
        assert_non_null(so[c]);
    }
    prefill(st, b, so, count);
    tg_soa_out sout;
    memset(&sout, 0, sizeof sout);
    for (uint32_t c = 0; c < count; c++)
        sout.c[c] = so[c];
    sout.count = count;

    tg_plan *plan = NULL;
    assert_int_equal(tg_plan_create(st, &plan), TG_OK);
    assert_int_equal(tg_plan_set_isa(plan, isa), TG_OK);
    assert_int_equal(tg_run_soa(plan, &in, &sout, n), TG_OK);
    aout.flags = flags;
    tg_status s = tg_run_aos(plan, &ain, &aout, n);
    tg_plan_destroy(plan);
    if (s != TG_OK) {
        char d[512];
        describe(st, count, d, sizeof d);
        fail_msg("tg_run_aos: %s: %s", tg_status_str(s), d);
    }
    for (size_t i = 0; i < n; i++) {
        float g[6];
        memcpy(g, ob + i * ostride, ostride);
        if (!tu_same_bits(g[0], canary()) || !tu_same_bits(g[1 + count], canary()))
            fail_msg("tg_run_aos wrote outside its %u components at vertex %zu", (unsigned)count,
                     i);
        for (uint32_t c = 0; c < count; c++)
            if (!tu_same_bits(g[1 + c], so[c][i])) {
                char d[512];
                describe(st, count, d, sizeof d);
                fail_msg("AoS != SoA (isa %s, flags 0x%x): %s\n  vertex %zu component %u: "
                         "aos %.9g soa %.9g",
                         tg_isa_name(isa), (unsigned)flags, d, i, (unsigned)c, (double)g[1 + c],
                         (double)so[c][i]);
            }
    }
    for (uint32_t c = 0; c < count; c++)
        tu_guard_free(so[c]);
    free(ob);
    free(vb);
}

/* ... on every ISA the CPU supports, with varying output flags. */
static void aos_vs_soa(const tg_state *st, const batch *b, uint32_t count, int skinned)
{
    static unsigned rot;
    for (int i = 0; i < 4; i++)
        if (tg_isa_supported((tg_isa)i))
            aos_vs_soa_isa(st, b, count, skinned, (tg_isa)i, k_out_flags[(rot++) % 4u]);
}

static void aos_sweep(int skinned, uint64_t salt)
{
    static const uint32_t tcis[] = {TG_TCI_PASSTHRU,
                                    TG_TCI_CAMERASPACENORMAL,
                                    TG_TCI_CAMERASPACEPOSITION,
                                    TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                    TG_TCI_SPHEREMAP,
                                    TG_TCI_SDK_SPHEREMAP,
                                    TG_TCI_LEGACY_SDK_SPHEREMAP};
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ salt);
    unsigned variant = 0;
    for (size_t m = 0; m < sizeof tcis / sizeof tcis[0]; m++) {
        const int sdk = tcis[m] >= TG_TCI_SDK_SPHEREMAP;
        if (sdk && skinned)
            continue;
        for (size_t t = 0; t < (sdk ? 1u : N_TTFF); t++)
            for (uint32_t count = sdk ? 2u : 1u; count <= 4; count++)
                for (int normalize = 0; normalize <= 1; normalize++) {
                    tg_state st;
                    uint32_t blend = skinned ? 1u + (uint32_t)(tu_next(&r) % 3u) : 0u;
                    random_d3d(&r, &st, tcis[m], blend, normalize, k_ttffs[t], variant++);
                    batch b;
                    batch_alloc(&b, random_n(&r));
                    b.tex_count = (uint32_t)(tu_next(&r) % 3u); /* the vertex has tu, tv */
                    double(*want)[4] = malloc(b.n * sizeof *want);
                    double *mag = malloc(b.n * sizeof *mag);
                    assert_non_null(want);
                    assert_non_null(mag);
                    gen_batch(&r, &st, &b, want, mag);
                    aos_vs_soa(&st, &b, count, skinned);
                    free(want);
                    free(mag);
                    batch_free(&b);
                }
    }
    /* GL through the same vertex */
    if (!skinned)
        for (unsigned rep = 0; rep < 48; rep++) {
            tg_state st;
            random_gl(&r, &st, variant++);
            for (int c = 0; c < 4; c++)
                for (;;) {
                    uint32_t md = k_gl_modes[tu_next(&r) % 6u];
                    if (gl_mode_valid(md, c)) {
                        st.stage[0].gl_texgen[c] = md;
                        break;
                    }
                }
            batch b;
            batch_alloc(&b, random_n(&r));
            b.tex_count = (uint32_t)(tu_next(&r) % 3u);
            double(*want)[4] = malloc(b.n * sizeof *want);
            double *mag = malloc(b.n * sizeof *mag);
            assert_non_null(want);
            assert_non_null(mag);
            gen_batch(&r, &st, &b, want, mag);
            aos_vs_soa(&st, &b, 1u + rep % 4u, 0);
            free(want);
            free(mag);
            batch_free(&b);
        }
}

static void test_aos_vertex32(void **state)
{
    (void)state;
    aos_sweep(0, 0x3001u);
}

static void test_aos_vertex44_skinned(void **state)
{
    (void)state;
    aos_sweep(1, 0x3002u);
}

/* ProcessVertices into place: the legacy SDK loop writes tu/tv of the same 32-byte vertices it
 * reads position and normal from (no overlap), keeping tu/tv of skipped vertices. */
static void test_aos_in_place_sdk(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x3003u);
    for (int legacy = 0; legacy <= 1; legacy++)
        for (int rep = 0; rep < 16; rep++) {
            tg_state st;
            random_d3d(&r, &st, legacy ? TG_TCI_LEGACY_SDK_SPHEREMAP : TG_TCI_SDK_SPHEREMAP, 0, 0,
                       TG_TTFF_DISABLE, (unsigned)rep);
            batch b;
            batch_alloc(&b, random_n(&r));
            double(*want)[4] = malloc(b.n * sizeof *want);
            double *mag = malloc(b.n * sizeof *mag);
            assert_non_null(want);
            assert_non_null(mag);
            gen_batch(&r, &st, &b, want, mag);
            d3d_vertex32 *vb = calloc(b.n, sizeof *vb);
            assert_non_null(vb);
            for (size_t i = 0; i < b.n; i++) {
                vb[i].x = b.a[S_X][i];
                vb[i].y = b.a[S_Y][i];
                vb[i].z = b.a[S_Z][i];
                vb[i].nx = b.a[S_NX][i];
                vb[i].ny = b.a[S_NY][i];
                vb[i].nz = b.a[S_NZ][i];
                vb[i].tu = b.a[S_OLD0][i];
                vb[i].tv = b.a[S_OLD1][i];
            }
            tg_aos_in ain;
            memset(&ain, 0, sizeof ain);
            ain.position = (tg_aos_stream){vb, 0, 32};
            ain.normal = (tg_aos_stream){vb, 12, 32};
            tg_aos_out aout;
            memset(&aout, 0, sizeof aout);
            aout.base = vb;
            aout.offset = 24;
            aout.stride = 32;
            aout.count = 2;
            aout.flags = (rep & 1) ? TG_OUT_WRITE_COMBINED : 0u;
            tg_soa_in in;
            batch_soa(&b, &in);
            float *so[2];
            for (int c = 0; c < 2; c++) {
                so[c] = tu_guard_alloc_end(b.n);
                assert_non_null(so[c]);
            }
            prefill(&st, &b, so, 2);
            tg_soa_out sout;
            memset(&sout, 0, sizeof sout);
            sout.c[0] = so[0];
            sout.c[1] = so[1];
            sout.count = 2;
            sout.flags = (rep & 2) ? TG_OUT_STREAM : 0u;
            tg_plan *plan = NULL;
            assert_int_equal(tg_plan_create(&st, &plan), TG_OK);
            assert_int_equal(tg_run_soa(plan, &in, &sout, b.n), TG_OK);
            assert_int_equal(tg_run_aos(plan, &ain, &aout, b.n), TG_OK);
            tg_plan_destroy(plan);
            check_outputs(&st, &b, so, 2, (const double(*)[4])want, mag, "in-place soa");
            for (size_t i = 0; i < b.n; i++) {
                if (!tu_same_bits(vb[i].tu, so[0][i]) || !tu_same_bits(vb[i].tv, so[1][i]))
                    fail_msg("in-place AoS != SoA at vertex %zu: (%.9g %.9g) vs (%.9g %.9g)", i,
                             (double)vb[i].tu, (double)vb[i].tv, (double)so[0][i],
                             (double)so[1][i]);
                if (vb[i].x != b.a[S_X][i] || vb[i].nz != b.a[S_NZ][i])
                    fail_msg("in-place AoS changed the input at vertex %zu", i);
            }
            for (int c = 0; c < 2; c++)
                tu_guard_free(so[c]);
            free(vb);
            free(want);
            free(mag);
            batch_free(&b);
        }
}

/* ---------------------------------------------------------------------------------------------
 * The other tiers, with their own bounds.
 *  FAST: FMA changes where products round (at most one rounding fewer per mad) and the rsqrt
 *        estimate + one Newton-Raphson step is within a few ulp of 1/sqrt: the exact-tier
 *        analysis holds with a couple more roundings, bound 2 * TOL.
 *  APPROX: raw rsqrt/rcp estimates, relative error <= 1.5 * 2^-12 = 3.7e-4 each (SSE/AVX2;
 *        AVX-512's are 2^-14). A sphere map uses at most 3 (eye vector, normal, R'), a
 *        projected coordinate one more; each is amplified at most ~3x by the conditioning the
 *        generator enforces: 4 * 3.7e-4 * 3 = 4.4e-3, bound 5e-3. (Under TEXGEN_ISA=scalar
 *        both tiers compute exact results.)
 */
static void tier_sweep(tg_tier tier, double tol, uint64_t salt)
{
    static const uint32_t tcis[] = {TG_TCI_PASSTHRU, TG_TCI_CAMERASPACENORMAL,
                                    TG_TCI_CAMERASPACEPOSITION, TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                    TG_TCI_SPHEREMAP};
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ salt);
    g_tol = tol;
    unsigned variant = 0;
    for (size_t m = 0; m < sizeof tcis / sizeof tcis[0]; m++)
        for (uint32_t blend = 0; blend <= 3u; blend += 3u)
            for (int normalize = 0; normalize <= 1; normalize++)
                for (size_t t = 0; t < N_TTFF; t++) {
                    tg_state st;
                    random_d3d(&r, &st, tcis[m], blend, normalize, k_ttffs[t], variant++);
                    st.tier = tier;
                    run_case(&r, &st, 1u + (uint32_t)(variant % 4u), random_n(&r));
                }
    for (size_t m = 0; m < sizeof k_gl_modes / sizeof k_gl_modes[0]; m++)
        for (unsigned rep = 0; rep < 16; rep++) {
            tg_state st;
            random_gl(&r, &st, variant++);
            st.tier = tier;
            for (int c = 0; c < 4; c++)
                st.stage[0].gl_texgen[c] =
                    gl_mode_valid(k_gl_modes[m], c) ? k_gl_modes[m] : TG_GL_NONE;
            g_tex_count_override = rep % 5u;
            run_case(&r, &st, 1u + rep % 4u, random_n(&r));
        }
    g_tex_count_override = 0xFFFFFFFFu;
    g_tol = TOL;
}

static void test_tiers(void **state)
{
    (void)state;
    tier_sweep(TG_TIER_FAST, 2.0 * TOL, 0x4001u);
    tier_sweep(TG_TIER_APPROX, 5e-3, 0x4002u);
}

static int report(void **state)
{
    (void)state;
    if (getenv("TEXGEN_VERBOSE"))
        fprintf(stderr,
                "compared %lu values (%lu matrix rerolls), max err/(tol*mag) = %.3g at %s\n",
                g_compared, g_rerolls, g_max_ratio, g_max_where);
    return 0;
}

int main(void)
{
    (void)tu_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_d3d_passthru),
        cmocka_unit_test(test_d3d_cameraspacenormal),
        cmocka_unit_test(test_d3d_cameraspaceposition),
        cmocka_unit_test(test_d3d_reflectionvector),
        cmocka_unit_test(test_d3d_spheremap),
        cmocka_unit_test(test_d3d_sdk_spheremap),
        cmocka_unit_test(test_d3d_legacy_sdk_spheremap),
        cmocka_unit_test(test_gl_none),
        cmocka_unit_test(test_gl_eye_linear),
        cmocka_unit_test(test_gl_object_linear),
        cmocka_unit_test(test_gl_sphere_map),
        cmocka_unit_test(test_gl_normal_map),
        cmocka_unit_test(test_gl_reflection_map),
        cmocka_unit_test(test_aos_vertex32),
        cmocka_unit_test(test_aos_vertex44_skinned),
        cmocka_unit_test(test_aos_in_place_sdk),
        cmocka_unit_test(test_tiers),
    };
    return cmocka_run_group_tests(tests, NULL, report);
}
