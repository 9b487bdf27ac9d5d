/* test_precise.c - the precise tier (TG_TIER_PRECISE; issue 15, items 2 and 5) against the
 * long-double oracle (tests/oracle_ld.c: tests/oracle.c computed in long double), and bit for
 * bit across ISAs.
 *
 * The contract (include/texgen.h): the float inputs converted to double, every per-vertex
 * operation in double, the plan's matrices in double, each output rounded to float once;
 * bit-identical on every ISA; within about one float ulp where the result is well-conditioned.
 * The goal (issue 15): max |error| <= 1.2e-7 scaled, i.e. |got - want| <= PB * max(1, |want|inf)
 * over a vertex's checked components: 2^-24 of the output's own rounding plus one more float
 * ulp. Since the oracle sees the same float inputs, the rounding of the inputs costs nothing;
 * what is left is the library's double arithmetic (unit UD = 2^-53) amplified by the condition
 * of the result in the values the library rounds, and the output's rounding. Where that
 * condition is large the bound is PB + CC * UD * cond, with cond named per class:
 *  - sphere maps near the rim: (1 + 2|N|^2) / dist, dist = |R - R_s| (the mapping is the
 *    direction of R - R_s; the rounding of R, up to ~(1 + 2|N|^2) UD, moves it by that / dist);
 *  - nearly singular world-view matrices: kappa(WV) (the normal matrix, the eye vector and the
 *    rescale factor carry relative errors ~kappa UD), times the sphere map's or the
 *    reflection's own amplification;
 *  - reflections with long unnormalized normals nearly perpendicular to the eye vector, and the
 *    mixed-scale classes: componentwise, cond_k = |I_k| + 2 |N_k| sum_j |N_j I_j| (the terms
 *    that cancel in R_k); there every component is held to its own relative accuracy,
 *    PB |want_k| + CC UD cond_k + 2^-150 (a component that rounds to a subnormal float).
 * Each class prints its worst error / bound and its worst error / PB (the plain goal).
 *
 * Tests:
 *  - ld_oracle: the long-double oracle really computes in long double (a hand-worked
 *    cancellation where double and long double differ); skipped where long double is no wider
 *    than double at run time (valgrind emulates x87 in double precision);
 *  - catalogue/oracle: every mode of tests/isa_cases.h (D3D TCI modes, TTFF counts and
 *    PROJECTED under both policies, blending with 1-3 weights and both normal policies,
 *    NORMALIZENORMALS, local and non-local viewer under every policy, both sphere-map formulas,
 *    SDK and legacy SDK mappings; GL modes per coordinate: sphere, reflection and normal map,
 *    eye and object linear, GL_NORMALIZE / GL_RESCALE_NORMAL, texture matrix; singular
 *    matrices), seeded well-conditioned states and vertices, on the scalar ISA: ordinary
 *    vertices within PB, vertices near a sphere map's singular direction within PB + the rim
 *    term, hard vertices (0, -0, denormals, 1e20, FLT_MAX, NaN, Inf, axes) held to the
 *    contracts (sphere maps NaN exactly when a read input is not finite, else in [0,1]);
 *    worst error / bound per mode family;
 *  - catalogue/<isa>: the same inputs on every ISA the CPU has (others print as skipped),
 *    SoA (all vertices and a short prefix) and AoS, bit-identical to the scalar ISA's SoA
 *    output (NaN against NaN counted apart: their sign and payload are unspecified);
 *  - the hard classes, each against the long-double oracle and bit-identical on every ISA:
 *    rim (sphere maps within 1e-8..1 of the singular direction, with the 1e-6 band filled),
 *    near-singular world-view (kappa up to ~1e6), mixed scales (axis scales and components
 *    2^-60..2^60 apart), long normals nearly perpendicular to the eye vector, zero vectors,
 *    the singular point, NaN/Inf inputs (sphere-map outputs of that vertex NaN, other vertices
 *    unchanged), denormal inputs.
 * Deterministic: tu_seed() (TEXGEN_SEED). */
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

#define PB 1.2e-7     /* issue 15's goal, scaled by max(1, |want|) */
#define UD 0x1p-53    /* unit roundoff of double: the precise tier's arithmetic */
#define CC 16.0       /* constant of the condition terms */
#define SUBH 0x1p-150 /* half the smallest subnormal float: a subnormal output's rounding */
#define OLD (-7.0f)   /* every output is prefilled with it: the legacy SDK loop's kept value */
#define CANARY 0x7FA1C0DEu
#define PI 3.14159265358979323846

static const tg_isa g_isas[4] = {TG_ISA_SCALAR, TG_ISA_SSE2, TG_ISA_AVX2, TG_ISA_AVX512};

/* ---------------------------------------------------------------------------------------------
 * oracle, plans, runs
 */

static void want_ld(const tg_state *st, const oracle_vertex *v, double out[4])
{
    if (oracle_eval_ld(st, v, out) != 0)
        fail_msg("the long-double oracle rejects a state the test thinks valid");
}

static void ov_of(const ic_data *d, size_t i, uint32_t tex_count, oracle_vertex *v)
{
    ic_oracle_vertex_n(d, i, tex_count, (double)OLD, v);
}

static tg_plan *plan_on(const tg_state *st0, tg_isa isa)
{
    tg_state st = *st0;
    st.tier = TG_TIER_PRECISE;
    tg_plan *p = NULL;
    tg_status s = tg_plan_create(&st, &p);
    if (s != TG_OK)
        fail_msg("tg_plan_create (tier precise): %s", tg_status_str(s));
    s = tg_plan_set_isa(p, isa);
    if (s != TG_OK)
        fail_msg("tg_plan_set_isa(%s): %s", tg_isa_name(isa), tg_status_str(s));
    assert_int_equal(tg_plan_tier(p), TG_TIER_PRECISE);
    assert_int_equal(tg_plan_isa(p), isa);
    return p;
}

static void soa_of(const ic_data *d, uint32_t tex_count, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = d->f[IC_X], in->y = d->f[IC_Y], in->z = d->f[IC_Z];
    in->nx = d->f[IC_NX], in->ny = d->f[IC_NY], in->nz = d->f[IC_NZ];
    for (int k = 0; k < 3; k++)
        in->weight[k] = d->f[IC_W0 + k];
    for (int k = 0; k < 4; k++)
        in->texcoord[0][k] = d->f[IC_T0 + k];
    in->texcoord_size[0] = tex_count;
}

static void fill(float *p, size_t n, float v)
{
    for (size_t i = 0; i < n; i++)
        p[i] = v;
}

/* cross-ISA bookkeeping of one test */
typedef struct xrun {
    unsigned long runs, compared, nan_only, mismatches;
    int ran[4];
} xrun;

static void print_inputs(const ic_data *d, size_t i)
{
    static const char *const fn[13] = {"x",  "y",  "z",  "nx", "ny", "nz", "w0",
                                       "w1", "w2", "t0", "t1", "t2", "t3"};
    fprintf(stderr, "    inputs of vertex %zu:", i);
    for (int k = 0; k < 13; k++)
        fprintf(stderr, "%s %s=%a", k % 5 == 0 ? "\n     " : "", fn[k], (double)d->f[k][i]);
    fprintf(stderr, "\n");
}

static uint32_t fbits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* Output component c of vertex i is got[c * cs + i * vs]; compared with the scalar ISA's
 * ref[c][i] for vertices 0..n-1. */
static void compare(xrun *xr, const char *what, tg_isa isa, const char *path, const ic_data *d,
                    size_t n, uint32_t ncomp, float *const ref[4], const float *got, size_t cs,
                    size_t vs)
{
    for (size_t i = 0; i < n; i++)
        for (uint32_t c = 0; c < ncomp; c++) {
            float g = got[c * cs + i * vs], r = ref[c][i];
            xr->compared++;
            if (tu_same_bits(g, r))
                continue;
            if (isnan(g) && isnan(r)) {
                xr->nan_only++;
                continue;
            }
            if (xr->mismatches++ < 6) {
                fprintf(stderr,
                        "FAIL %s: %s %s vertex %zu component %u: 0x%08x (%.9g), scalar soa "
                        "0x%08x (%.9g): not bit-identical\n",
                        what, tg_isa_name(isa), path, i, (unsigned)c, (unsigned)fbits(g), (double)g,
                        (unsigned)fbits(r), (double)r);
                print_inputs(d, i);
            }
        }
}

/* The scalar ISA's SoA output of st over d (ncomp components, prefilled with OLD). */
static void scalar_ref(const tg_state *st, const ic_data *d, uint32_t tex_count, uint32_t ncomp,
                       float *out[4])
{
    tg_plan *p = plan_on(st, TG_ISA_SCALAR);
    tg_soa_in in;
    soa_of(d, tex_count, &in);
    tg_soa_out so;
    memset(&so, 0, sizeof so);
    so.count = ncomp;
    for (uint32_t c = 0; c < ncomp; c++) {
        fill(out[c], d->n, OLD);
        so.c[c] = out[c];
    }
    tg_status s = tg_run_soa(p, &in, &so, d->n);
    if (s != TG_OK)
        fail_msg("tg_run_soa (precise, scalar): %s", tg_status_str(s));
    tg_plan_destroy(p);
}

/* Runs st on isa: SoA over all of d (streaming stores forced on SIMD ISAs), SoA over a prefix,
 * AoS (13 floats per vertex in, ncomp + 1 out with a canary slot) over all of d; each compared
 * bit for bit with ref (the scalar ISA's SoA output). */
static void check_isa(const tg_state *st, const ic_data *d, uint32_t tex_count, uint32_t ncomp,
                      float *const ref[4], tg_isa isa, xrun *xr, const char *what)
{
    const size_t n = d->n;
    tg_plan *p = plan_on(st, isa);
    tg_soa_in in;
    soa_of(d, tex_count, &in);
    float *buf = malloc((n ? n : 1) * 4 * sizeof(float));
    assert_non_null(buf);
    const size_t pre = n > 1 ? 1 + n % 29 : n;
    const size_t counts[2] = {n, pre};
    for (int k = 0; k < (pre < n ? 2 : 1); k++) {
        tg_soa_out so;
        memset(&so, 0, sizeof so);
        so.count = ncomp;
        so.flags = k == 0 && isa != TG_ISA_SCALAR ? TG_OUT_STREAM : 0;
        fill(buf, n * 4, OLD);
        for (uint32_t c = 0; c < ncomp; c++)
            so.c[c] = buf + c * n;
        tg_status s = tg_run_soa(p, &in, &so, counts[k]);
        if (s != TG_OK)
            fail_msg("%s: tg_run_soa on %s: %s", what, tg_isa_name(isa), tg_status_str(s));
        compare(xr, what, isa, k ? "soa (prefix)" : "soa", d, counts[k], ncomp, ref, buf, n, 1);
        xr->runs++;
    }
    free(buf);
    /* AoS */
    const size_t os = ncomp + 1;
    float *ib = malloc((n ? n : 1) * 13 * sizeof(float));
    float *ob = malloc((n ? n : 1) * os * sizeof(float));
    assert_non_null(ib);
    assert_non_null(ob);
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 13; k++)
            ib[i * 13 + (size_t)k] = d->f[k][i];
    uint32_t cu = CANARY;
    for (size_t i = 0; i < n; i++) {
        fill(ob + i * os, ncomp, OLD);
        memcpy(ob + i * os + ncomp, &cu, sizeof cu);
    }
    tg_aos_in ai;
    memset(&ai, 0, sizeof ai);
    ai.position = (tg_aos_stream){ib, 0, 13 * sizeof(float)};
    ai.normal = (tg_aos_stream){ib, 3 * sizeof(float), 13 * sizeof(float)};
    ai.weights = (tg_aos_stream){ib, 6 * sizeof(float), 13 * sizeof(float)};
    ai.weight_count = 3;
    ai.texcoord[0] = (tg_aos_stream){ib, 9 * sizeof(float), 13 * sizeof(float)};
    ai.texcoord_size[0] = tex_count;
    tg_aos_out ao = {ob, 0, os * sizeof(float), ncomp, 0};
    tg_status s = tg_run_aos(p, &ai, &ao, n);
    if (s != TG_OK)
        fail_msg("%s: tg_run_aos on %s: %s", what, tg_isa_name(isa), tg_status_str(s));
    for (size_t i = 0; i < n; i++)
        if (memcmp(ob + i * os + ncomp, &cu, sizeof cu) != 0)
            fail_msg("%s: %s aos: the slot after vertex %zu's output was written", what,
                     tg_isa_name(isa), i);
    compare(xr, what, isa, "aos", d, n, ncomp, ref, ob, 1, os);
    xr->runs++;
    free(ib);
    free(ob);
    tg_plan_destroy(p);
    xr->ran[isa] = 1;
}

/* scalar_ref, then check_isa on every ISA the CPU has. */
static void run_all(const tg_state *st, const ic_data *d, uint32_t tex_count, uint32_t ncomp,
                    float *out[4], xrun *xr, const char *what)
{
    scalar_ref(st, d, tex_count, ncomp, out);
    for (int k = 0; k < 4; k++)
        if (tg_isa_supported(g_isas[k]))
            check_isa(st, d, tex_count, ncomp, out, g_isas[k], xr, what);
}

/* The cross-ISA summary line of a hard class; fails on a mismatch. */
static void xrun_report(const xrun *xr, const char *cls)
{
    char ran[64] = "", skipped[64] = "";
    for (int k = 0; k < 4; k++) {
        char *b = xr->ran[k] ? ran : skipped;
        size_t l = strlen(b);
        snprintf(b + l, 64 - l, "%s%s", l ? " " : "", tg_isa_name(g_isas[k]));
    }
    print_message("%s: %s (SoA, SoA prefix, AoS: %lu runs, %lu outputs) against the scalar ISA's "
                  "SoA output: %lu not bit-identical, %lu NaN-only differences (tolerated)%s%s\n",
                  cls, ran, xr->runs, xr->compared, xr->mismatches, xr->nan_only,
                  *skipped ? "; skipped (CPU lacks it): " : "", skipped);
    if (xr->mismatches)
        fail_msg("%s: %lu outputs not bit-identical across ISAs", cls, xr->mismatches);
}

/* output buffers */
typedef struct obuf {
    float *c[4];
} obuf;

static void obuf_alloc(obuf *o, size_t n)
{
    for (int c = 0; c < 4; c++) {
        o->c[c] = malloc((n ? n : 1) * sizeof(float));
        assert_non_null(o->c[c]);
    }
}

static void obuf_free(obuf *o)
{
    for (int c = 0; c < 4; c++)
        free(o->c[c]);
}

/* ---------------------------------------------------------------------------------------------
 * geometry from the oracle
 */

/* The state's camera-space reflection vector R and normal N (as the state makes it: normalized
 * or rescaled), before any sphere map or texture transform. */
static void cam_rn(const tg_state *st, const oracle_vertex *v, double R[3], double N[3])
{
    tg_state s2 = *st;
    double o[4];
    if (st->api == TG_API_D3D) {
        s2.stage[0].ttff = TG_TTFF_DISABLE;
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        want_ld(&s2, v, o);
        memcpy(R, o, 3 * sizeof(double));
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        want_ld(&s2, v, o);
        memcpy(N, o, 3 * sizeof(double));
    } else {
        tu_identity(s2.stage[0].texture);
        for (int c = 0; c < 3; c++)
            s2.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        s2.stage[0].gl_texgen[3] = TG_GL_NONE;
        want_ld(&s2, v, o);
        memcpy(R, o, 3 * sizeof(double));
        for (int c = 0; c < 3; c++)
            s2.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
        want_ld(&s2, v, o);
        memcpy(N, o, 3 * sizeof(double));
    }
}

/* the z of the singular direction R_s of a sphere-map state */
static double rs_z(const tg_state *st)
{
    return st->api == TG_API_D3D && st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 1.0 : -1.0;
}

static double dist_rs(const tg_state *st, const double R[3])
{
    double z = rs_z(st);
    return sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - z) * (R[2] - z));
}

static double len3(const double v[3])
{
    double mx = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    if (mx == 0.0 || !isfinite(mx))
        return mx;
    double a = v[0] / mx, b = v[1] / mx, c = v[2] / mx;
    return mx * sqrt(a * a + b * b + c * c);
}

/* The sphere map's condition term: (1 + 2|N|^2) / dist. */
static double rim_cond(double dist, const double N[3])
{
    double l = len3(N);
    return (1.0 + 2.0 * l * l) / dist;
}

/* scaled error over components 0..nc-1 */
static double scaled_err(const double *want, const float *got, uint32_t nc)
{
    double mag = 1.0, e = 0.0;
    for (uint32_t c = 0; c < nc; c++)
        if (isfinite(want[c]))
            mag = fmax(mag, fabs(want[c]));
    for (uint32_t c = 0; c < nc; c++)
        e = fmax(e, tu_abs_err((double)got[c], want[c]));
    return e / mag;
}

/* worst error/bound and error/PB of a class */
typedef struct worst {
    double eb, ep;
    size_t n;
} worst;

static void worst_add(worst *w, double err, double bound)
{
    w->eb = fmax(w->eb, err / bound);
    w->ep = fmax(w->ep, err / PB);
    w->n++;
}

/* A class's check: err (scaled) against bound, with a report on failure. */
static int g_fail_reports;

static int expect_within(const char *what, const ic_data *d, size_t i, const float *got,
                         const double *want, uint32_t nc, double err, double bound)
{
    if (err <= bound)
        return 1;
    if (g_fail_reports++ < 12) {
        fprintf(stderr, "FAIL %s, vertex %zu: error %.3g > bound %.3g:", what, i, err, bound);
        for (uint32_t c = 0; c < nc; c++)
            fprintf(stderr, " [%u] %.9g vs %.17g", (unsigned)c, (double)got[c], want[c]);
        fprintf(stderr, " (got vs oracle)\n");
        print_inputs(d, i);
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * the long-double oracle
 */

/* Does long double carry more precision than double at run time? (No under valgrind, which
 * emulates x87 in double precision, nor where long double is double.) */
static int ld_is_wider(void)
{
    volatile long double one = 1.0L, tiny = 0x1p-60L;
    return LDBL_MANT_DIG > DBL_MANT_DIG && one + tiny != one;
}

static void test_ld_oracle(void **state)
{
    (void)state;
    if (!ld_is_wider()) {
        print_message("long double carries no more precision than double at run time "
                      "(LDBL_MANT_DIG %d; e.g. under valgrind): the long-double oracle is the "
                      "double one here\n",
                      LDBL_MANT_DIG);
        skip();
    }
    /* D3D CAMERASPACEPOSITION, P.x = ((x m00 + y m10) + z m20) + m30 with x = 2^24, m00 = 1,
     * y = 1, m10 = 2^-30, m30 = -2^24: 2^24 + 2^-30 needs 55 bits, so double loses the 2^-30
     * (P.x = 0) and long double keeps it (P.x = 2^-30 exactly). */
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.world[0][4] = 0x1p-30f;
    st.world[0][12] = -0x1p24f;
    oracle_vertex v;
    memset(&v, 0, sizeof v);
    v.x = 0x1p24;
    v.y = 1.0;
    double od[4], ol[4];
    assert_int_equal(oracle_eval(&st, &v, od), 0);
    assert_int_equal(oracle_eval_ld(&st, &v, ol), 0);
    print_message("P.x of 2^24 * 1 + 1 * 2^-30 - 2^24: double oracle %a, long-double oracle %a "
                  "(LDBL_MANT_DIG %d)\n",
                  od[0], ol[0], LDBL_MANT_DIG);
    assert_true(od[0] == 0.0);
    assert_true(ol[0] == 0x1p-30);
    /* and a normalization: |(1, 2^-40, 0)| = 1 + 2^-81, whose reciprocal only long double
     * sees: n.y / |n| = 2^-40 (1 - 2^-81) in long double, 2^-40 in double */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.normalize_normals = 1;
    v.nx = 1.0;
    v.ny = 0x1p-40;
    assert_int_equal(oracle_eval(&st, &v, od), 0);
    assert_int_equal(oracle_eval_ld(&st, &v, ol), 0);
    print_message("NORMALIZENORMALS (1, 2^-40, 0): y = %a (double), %a (long double)\n", od[1],
                  ol[1]);
    assert_true(od[1] == 0x1p-40);
    /* the long double result rounded to double: 2^-40 (1 - 2^-81) rounds back to 2^-40 */
    assert_true(ol[1] == 0x1p-40);
}

/* ---------------------------------------------------------------------------------------------
 * the mode catalogue
 */

#define NV 701 /* vertices per mode (not a multiple of any vector width) */

static ic_table g_modes;

typedef struct mcache {
    int built;
    ic_data d;
    double (*want)[4];
    obuf ref;
} mcache;

static mcache g_mc[IC_MAX_MODES];

static const mcache *mode_get(size_t mi)
{
    mcache *mc = &g_mc[mi];
    if (mc->built)
        return mc;
    const ic_mode *m = &g_modes.m[mi];
    ic_generate(m, tu_seed() ^ (UINT64_C(0x9EC15E00D) * (uint64_t)(mi + 1)), NV, 8, 5, &mc->d);
    mc->want = calloc(NV, sizeof *mc->want);
    assert_non_null(mc->want);
    for (size_t i = 0; i < NV; i++) {
        oracle_vertex v;
        ov_of(&mc->d, i, m->tex_count, &v);
        want_ld(&m->st, &v, mc->want[i]);
    }
    obuf_alloc(&mc->ref, NV);
    scalar_ref(&m->st, &mc->d, m->tex_count, m->ncomp, mc->ref.c);
    mc->built = 1;
    return mc;
}

static void mode_cache_free(void)
{
    for (size_t i = 0; i < IC_MAX_MODES; i++)
        if (g_mc[i].built) {
            ic_data_free(&g_mc[i].d);
            free(g_mc[i].want);
            obuf_free(&g_mc[i].ref);
            g_mc[i].built = 0;
        }
}

/* the family of a mode, for the summary */
static void family_of(const ic_mode *m, char *buf, size_t len)
{
    const tg_state *st = &m->st;
    if (st->api == TG_API_GL) {
        const char *e = strstr(m->name, " tex");
        size_t l = e ? (size_t)(e - m->name) : strlen(m->name);
        snprintf(buf, len, "%.*s", (int)l, m->name);
        return;
    }
    const char *base = ic_tci_name(st->stage[0].texcoord_index);
    const char *sph = st->stage[0].texcoord_index != TG_TCI_SPHEREMAP ? ""
                      : st->spheremap == TG_SPHEREMAP_LH_MIRROR       ? "-lh"
                                                                      : "-glverbatim";
    const char *extra = st->vertex_blend                          ? " blend"
                        : (st->stage[0].ttff & TG_TTFF_PROJECTED) ? " projected"
                        : st->stage[0].ttff                       ? " texture transform"
                                                                  : "";
    snprintf(buf, len, "d3d %s%s%s", base, sph, extra);
}



/* the largest absolute row sum of the texture matrix (|v * T|inf <= it * |v|inf) */
static double tex_norm(const tg_state *st)
{
    double mx = 0.0;
    for (int c = 0; c < 4; c++) {
        double s = 0.0;
        for (int r = 0; r < 4; r++)
            s += fabs((double)st->stage[0].texture[4 * r + c]);
        mx = fmax(mx, s);
    }
    return mx;
}

typedef struct fam {
    char name[64];
    int modes;
    worst ord, near, hard_in;
    size_t hard;
} fam;

static void test_catalogue_oracle(void **state)
{
    (void)state;
    static fam fams[IC_MAX_MODES];
    int nf = 0, bad = 0;
    g_fail_reports = 0;
    for (size_t mi = 0; mi < g_modes.count; mi++) {
        const ic_mode *m = &g_modes.m[mi];
        const mcache *mc = mode_get(mi);
        char fname[64];
        family_of(m, fname, sizeof fname);
        int f = 0;
        while (f < nf && strcmp(fams[f].name, fname) != 0)
            f++;
        if (f == nf) {
            memset(&fams[nf], 0, sizeof fams[nf]);
            snprintf(fams[nf].name, sizeof fams[nf].name, "%s", fname);
            nf++;
        }
        fam *fm = &fams[f];
        fm->modes++;
        unsigned sc = ic_sphere_comps(m);
        double tn = m->sphere < 0 ? tex_norm(&m->st) : 1.0;
        for (size_t i = 0; i < NV; i++) {
            float got[4];
            for (uint32_t c = 0; c < m->ncomp; c++)
                got[c] = mc->ref.c[c][i];
            const double *want = mc->want[i];
            int cls = mc->d.cls[i];
            if (cls == IC_HARD) {
                /* the contracts */
                int nonfin = ic_reads_nonfinite(m, &mc->d, i);
                for (int c = 0; c < 2; c++) {
                    if (!(sc & (1u << c)))
                        continue;
                    if (nonfin ? !isnan(got[c])
                               : !isnan(got[c]) && !(got[c] >= 0.0f && got[c] <= 1.0f)) {
                        if (g_fail_reports++ < 12) {
                            fprintf(
                                stderr, "FAIL %s: hard vertex %zu: sphere map [%d] = %.9g (%s)\n",
                                m->name, i, c, (double)got[c],
                                nonfin ? "a read input is not finite: want NaN" : "outside [0,1]");
                            print_inputs(&mc->d, i);
                        }
                        bad++;
                    }
                }
                fm->hard++;
                double e = scaled_err(want, got, m->ncheck);
                if (e <= PB)
                    fm->hard_in.n++;
                continue;
            }
            if (m->legacy && fabs(ic_sdk_z(m, &mc->d, i)) < 1e-12)
                continue; /* the skip decision at nz' = 0 may go either way */
            double e = scaled_err(want, got, m->ncheck);
            double bound = PB;
            int near = cls == IC_NEAR && m->sphere != IC_SPH_NONE;
            if (near) {
                oracle_vertex v;
                ov_of(&mc->d, i, m->tex_count, &v);
                double R[3], N[3];
                cam_rn(&m->st, &v, R, N);
                bound = PB + CC * UD * tn * rim_cond(dist_rs(&m->st, R), N);
            }
            if (!expect_within(m->name, &mc->d, i, got, want, m->ncheck, e, bound))
                bad++;
            worst_add(near ? &fm->near : &fm->ord, e, bound);
        }
    }
    print_message("precise tier, scalar ISA, against the long-double oracle: %zu modes x %d "
                  "vertices; error scaled by max(1, |want|); PB = %.1e\n",
                  g_modes.count, NV, PB);
    print_message(
        "| family | modes | ordinary: n, worst err/PB | near the rim: n, worst err/bound, "
        "err/PB | hard: n, within PB |\n");
    print_message("|---|---|---|---|---|\n");
    double wo = 0.0, wn = 0.0;
    for (int f = 0; f < nf; f++) {
        print_message("| %s | %d | %zu, %.3f | %zu, %.3f, %.3f | %zu, %zu |\n", fams[f].name,
                      fams[f].modes, fams[f].ord.n, fams[f].ord.ep, fams[f].near.n, fams[f].near.eb,
                      fams[f].near.ep, fams[f].hard, fams[f].hard_in.n);
        wo = fmax(wo, fams[f].ord.ep);
        wn = fmax(wn, fams[f].near.eb);
    }
    print_message("worst: ordinary err/PB %.3f, near-rim err/bound %.3f (hard vertices: contracts "
                  "only; those within PB are counted)\n",
                  wo, wn);
    if (bad)
        fail_msg("%d vertices outside their bound or contract", bad);
}

static void test_catalogue_isa(void **state)
{
    tg_isa isa = *(const tg_isa *)*state;
    if (!tg_isa_supported(isa)) {
        fprintf(stderr, "isa %s: skipped (CPU lacks it)\n", tg_isa_name(isa));
        skip();
    }
    xrun xr;
    memset(&xr, 0, sizeof xr);
    for (size_t mi = 0; mi < g_modes.count; mi++) {
        const ic_mode *m = &g_modes.m[mi];
        const mcache *mc = mode_get(mi);
        check_isa(&m->st, &mc->d, m->tex_count, m->ncomp, mc->ref.c, isa, &xr, m->name);
    }
    fprintf(stderr,
            "isa %s: %zu modes x %d vertices, precise tier: %lu runs (SoA, SoA prefix, AoS), %lu "
            "outputs compared with the scalar ISA's SoA output, %lu mismatches, %lu NaN-only "
            "differences (tolerated)\n",
            tg_isa_name(isa), g_modes.count, NV, xr.runs, xr.compared, xr.mismatches, xr.nan_only);
    assert_int_equal(xr.mismatches, 0);
}

/* ---------------------------------------------------------------------------------------------
 * hard vertices: a small vertex type
 */

typedef struct hv {
    float f[13];
} hv;

static hv mkv(double px, double py, double pz, double nx, double ny, double nz)
{
    hv v;
    const double d[13] = {px, py, pz, nx, ny, nz, 0.25, 0.125, 0.375, 0.25, 0.5, 0.75, 1.25};
    for (int k = 0; k < 13; k++)
        v.f[k] = (float)d[k];
    return v;
}

static void data_of(const hv *v, size_t n, ic_data *d)
{
    ic_data_alloc(d, n);
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 13; k++)
            d->f[k][i] = v[i].f[k];
}

/* Runs st over v on every ISA (bit-identical), and the oracle: out[i][c], want[i][c]. */
static void eval_hv(const tg_state *st, const hv *v, size_t n, uint32_t tex_count, float (*out)[4],
                    double (*want)[4], xrun *xr, const char *what)
{
    ic_data d;
    data_of(v, n, &d);
    obuf o;
    obuf_alloc(&o, n);
    run_all(st, &d, tex_count, 4, o.c, xr, what);
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 4; c++)
            out[i][c] = o.c[c][i];
        oracle_vertex ov;
        ov_of(&d, i, tex_count, &ov);
        want_ld(st, &ov, want[i]);
    }
    obuf_free(&o);
    ic_data_free(&d);
}

static int is_sphere_state(const tg_state *st)
{
    if (st->api == TG_API_D3D)
        return st->stage[0].texcoord_index == TG_TCI_SPHEREMAP;
    return st->stage[0].gl_texgen[0] == TG_GL_SPHERE_MAP ||
           st->stage[0].gl_texgen[1] == TG_GL_SPHERE_MAP;
}

typedef enum conv { CONV_GL, CONV_LH, CONV_VERBATIM } conv;
static const char *const conv_name[] = {"GL", "D3D LH-mirror", "D3D GL-verbatim"};

static void st_conv(tg_state *st, conv c, int normalize)
{
    if (c == CONV_GL) {
        tg_state_init_gl(st);
        st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
        st->gl_normalize = normalize;
    } else {
        tg_state_init_d3d(st);
        st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
        st->spheremap = c == CONV_LH ? TG_SPHEREMAP_LH_MIRROR : TG_SPHEREMAP_GL_VERBATIM;
        st->normalize_normals = normalize;
    }
    st->tier = TG_TIER_PRECISE;
}

/* Checks n vertices of a state against the oracle with the scaled bound PB (+ the rim term for
 * sphere maps, whose s and t are the checked components); accumulates into w. Returns the
 * number of violations. */
static int check_block(const tg_state *st, const hv *v, size_t n, uint32_t tex_count,
                       const float (*out)[4], const double (*want)[4], uint32_t nc, worst *w,
                       const char *what)
{
    int bad = 0;
    ic_data d;
    data_of(v, n, &d);
    for (size_t i = 0; i < n; i++) {
        double bound = PB;
        uint32_t k = nc;
        if (is_sphere_state(st) && (st->api == TG_API_GL || st->stage[0].ttff == TG_TTFF_DISABLE)) {
            oracle_vertex ov;
            ov_of(&d, i, tex_count, &ov);
            double R[3], N[3];
            cam_rn(st, &ov, R, N);
            double dist = dist_rs(st, R);
            if (isfinite(dist) && dist > 0.0)
                bound += CC * UD * rim_cond(dist, N);
            k = 2;
        }
        double e = scaled_err(want[i], out[i], k);
        bad += !expect_within(what, &d, i, out[i], want[i], k, e, bound);
        worst_add(w, e, bound);
    }
    ic_data_free(&d);
    return bad;
}

/* ---------------------------------------------------------------------------------------------
 * rim: sphere maps near the singular direction (test_fidelity.c's construction: a camera-space
 * position in front of the eye, a normal that reflects it to a target R at a chosen distance
 * from R_s, mapped back to object space through the camera; everything sees the rounded float
 * inputs, and the distance that counts is the oracle's)
 */

typedef struct rim_class {
    const char *name;
    conv c;
    int normalize;  /* the state normalizes (random normal lengths) */
    int rescale;    /* GL_RESCALE_NORMAL, uniform scale */
    int rigid;      /* rotation-only camera, unit normals */
    int off_sphere; /* non-unit normals, not normalized: R off the unit sphere */
} rim_class;

static const rim_class rim_classes[] = {
    {"GL sphere map, unit normals", CONV_GL, 0, 0, 1, 0},
    {"GL sphere map, GL_NORMALIZE", CONV_GL, 1, 0, 0, 0},
    {"GL sphere map, GL_RESCALE_NORMAL", CONV_GL, 0, 1, 0, 0},
    {"GL sphere map, non-unit normals", CONV_GL, 0, 0, 0, 1},
    {"D3D LH-mirror, NORMALIZENORMALS", CONV_LH, 1, 0, 0, 0},
    {"D3D LH-mirror, unit normals", CONV_LH, 0, 0, 1, 0},
    {"D3D GL-verbatim, NORMALIZENORMALS", CONV_VERBATIM, 1, 0, 0, 0},
};

typedef struct rcam {
    double a[3][3], t[3], ainv[3][3], f; /* camera = object * a + t; f: GL rescale factor */
} rcam;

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
            o[r][q] = c[q][r] / det;
}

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

static void rim_scene(tu_rng *r, const rim_class *rc, tg_state *st, rcam *cam)
{
    st_conv(st, rc->c, rc->normalize);
    float m[16];
    int uni = rc->rigid || rc->rescale;
    tu_random_affine(r, m, rc->rigid ? 1.0 : 0.5, rc->rigid ? 1.0 : 2.0, 1.0, !uni);
    m[14] += rc->c == CONV_GL ? -4.0f : 4.0f; /* a few units in front of the eye */
    if (rc->c == CONV_GL) {
        memcpy(st->modelview, m, sizeof m);
        st->gl_rescale_normal = rc->rescale;
    } else {
        memcpy(st->world[0], m, sizeof m); /* view: identity */
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            cam->a[i][j] = (double)m[4 * i + j];
        cam->t[i] = (double)m[12 + i];
    }
    inv3(cam->a, cam->ainv);
    /* GL_RESCALE_NORMAL: f = 1 / |row 2 of the normal matrix| = 1 / |column 2 of a^-1| */
    cam->f = 1.0 / sqrt(cam->ainv[0][2] * cam->ainv[0][2] + cam->ainv[1][2] * cam->ainv[1][2] +
                        cam->ainv[2][2] * cam->ainv[2][2]);
}

/* one vertex of the class: dist log-uniform in [1e-8, 1] for 7 in 8, else an unconstrained
 * normal */
static hv rim_vertex(tu_rng *r, const rim_class *rc, const tg_state *st, const rcam *cam)
{
    double front = rc->c == CONV_GL ? -1.0 : 1.0, rs[3] = {0.0, 0.0, rs_z(st)};
    double P[3], u[3], N[3], R[3];
    double z = tu_uniform(r, 2.0, 8.0);
    P[0] = tu_uniform(r, -0.6, 0.6) * z;
    P[1] = tu_uniform(r, -0.6, 0.6) * z;
    P[2] = front * z;
    memcpy(u, P, sizeof u);
    unit(u);
    if (tu_next(r) % 8 != 0) {
        double dist = exp(tu_uniform(r, log(1e-8), 0.0));
        for (int tries = 0;; tries++) {
            double w[3];
            tu_unit_vector(r, w);
            if (rc->off_sphere) {
                for (int k = 0; k < 3; k++)
                    R[k] = rs[k] + dist * w[k];
            } else {
                double dw = dot(w, rs);
                for (int k = 0; k < 3; k++)
                    w[k] -= dw * rs[k];
                if (dot(w, w) < 1e-2)
                    continue;
                unit(w);
                double th = 2.0 * asin(fmin(dist, 2.0) / 2.0); /* |R - R_s| = 2 sin(th/2) */
                for (int k = 0; k < 3; k++)
                    R[k] = cos(th) * rs[k] + sin(th) * w[k];
            }
            for (int k = 0; k < 3; k++)
                N[k] = u[k] - R[k];
            double wu = dot(N, u), w2 = dot(N, N);
            if (wu > 1e-3 * sqrt(w2) || tries > 100) {
                /* R = u - 2 (N.u) N for N = l w/|w|, l^2 = |w|^2 / (2 w.u) (1 on the sphere) */
                double l = rc->off_sphere ? sqrt(w2 / (2.0 * wu)) : 1.0;
                unit(N);
                for (int k = 0; k < 3; k++)
                    N[k] *= -l;
                break;
            }
        }
    } else {
        tu_unit_vector(r, N);
        if (rc->off_sphere)
            for (int k = 0; k < 3; k++)
                N[k] *= exp(tu_uniform(r, log(0.25), log(4.0)));
    }
    if (rc->normalize) {
        double l = exp(tu_uniform(r, log(0.25), log(4.0)));
        for (int k = 0; k < 3; k++)
            N[k] *= l;
    }
    double g = rc->rescale ? 1.0 / cam->f : 1.0; /* GL_RESCALE_NORMAL multiplies by f */
    hv v = mkv(0, 0, 0, 0, 0, 0);
    for (int k = 0; k < 3; k++) {
        double po = 0.0, no = 0.0;
        for (int j = 0; j < 3; j++) {
            po += (P[j] - cam->t[j]) * cam->ainv[j][k]; /* (P - t) a^-1 */
            no += N[j] * cam->a[k][j];                  /* N a^T: n (a^-1)^T = N */
        }
        v.f[IC_X + k] = (float)po;
        v.f[IC_NX + k] = (float)(no * g);
    }
    return v;
}

#define RIM_BINS 9
static int rim_bin(double d)
{
    int b = 0;
    while (b < RIM_BINS - 1 && d < pow(10.0, -b))
        b++;
    return b; /* 0: >= 1; b: [10^-b, 10^-(b-1)); 8: < 1e-7 */
}

static void test_rim(void **state)
{
    (void)state;
    enum { SCENES = 16, PER = 160 };
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x5EC1A2E0u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    static hv v[PER];
    static float out[PER][4];
    static double want[PER][4];
    double worst_all = 0.0, worst_b6 = 0.0;
    size_t within6 = 0;
    for (size_t ci = 0; ci < sizeof rim_classes / sizeof rim_classes[0]; ci++) {
        const rim_class *rc = &rim_classes[ci];
        worst bins[RIM_BINS];
        memset(bins, 0, sizeof bins);
        double dmin = (double)INFINITY;
        for (int s = 0; s < SCENES; s++) {
            tg_state st;
            rcam cam;
            rim_scene(&r, rc, &st, &cam);
            for (int i = 0; i < PER; i++)
                v[i] = rim_vertex(&r, rc, &st, &cam);
            eval_hv(&st, v, PER, 0, out, want, &xr, rc->name);
            ic_data d;
            data_of(v, PER, &d);
            for (int i = 0; i < PER; i++) {
                oracle_vertex ov;
                ov_of(&d, (size_t)i, 0, &ov);
                double R[3], N[3];
                cam_rn(&st, &ov, R, N);
                double dist = dist_rs(&st, R);
                double bound = PB + (dist > 0.0 ? CC * UD * rim_cond(dist, N) : 0.0);
                double e = scaled_err(want[i], out[i], 2);
                bad += !expect_within(rc->name, &d, (size_t)i, out[i], want[i], 2, e, bound);
                worst_add(&bins[rim_bin(dist)], e, bound);
                dmin = fmin(dmin, dist);
                if (dist < 1e-6) {
                    within6++;
                    worst_b6 = fmax(worst_b6, e / PB);
                }
            }
            ic_data_free(&d);
        }
        char line[512];
        int len = snprintf(line, sizeof line,
                           "%s: %d vertices, min dist %.1e; worst err/PB by "
                           "dist [n]:",
                           rc->name, SCENES * PER, dmin);
        static const char *const bn[RIM_BINS] = {">=1",  "1e-1", "1e-2", "1e-3", "1e-4",
                                                 "1e-5", "1e-6", "1e-7", "<1e-7"};
        double eb = 0.0;
        for (int b = 0; b < RIM_BINS; b++) {
            eb = fmax(eb, bins[b].eb);
            worst_all = fmax(worst_all, bins[b].ep);
            if (bins[b].n && len > 0 && (size_t)len < sizeof line)
                len += snprintf(line + len, sizeof line - (size_t)len, " %s %.3f [%zu]", bn[b],
                                bins[b].ep, bins[b].n);
        }
        print_message("%s; worst err/bound %.3f\n", line, eb);
    }
    print_message("rim: worst err/PB %.3f overall, %.3f over the %zu vertices within 1e-6 of the "
                  "rim (bound: PB + %g UD (1 + 2|N|^2) / dist)\n",
                  worst_all, worst_b6, within6, CC);
    xrun_report(&xr, "rim");
    assert_true(within6 >= 200);
    if (bad)
        fail_msg("%d rim vertices outside the bound", bad);
}

/* ---------------------------------------------------------------------------------------------
 * nearly singular world-view matrices
 */

static void rot3(tu_rng *r, double m[3][3])
{
    double a[3];
    tu_unit_vector(r, a);
    double ang = tu_uniform(r, -PI, PI), c = cos(ang), s = sin(ang), k = 1.0 - c;
    double rot[3][3] = {
        {c + a[0] * a[0] * k, a[0] * a[1] * k + a[2] * s, a[0] * a[2] * k - a[1] * s},
        {a[1] * a[0] * k - a[2] * s, c + a[1] * a[1] * k, a[1] * a[2] * k + a[0] * s},
        {a[2] * a[0] * k + a[1] * s, a[2] * a[1] * k - a[0] * s, c + a[2] * a[2] * k},
    };
    memcpy(m, rot, sizeof rot);
}

/* kappa_F = |A|_F |A^-1|_F of the 3x3 of a float 4x4 (D3D: world * view, in long double) */
static double kappa_of(const tg_state *st)
{
    long double a[3][3], c[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            if (st->api == TG_API_GL) {
                a[i][j] = (long double)st->modelview[4 * i + j];
            } else {
                long double s = 0.0L;
                for (int k = 0; k < 4; k++)
                    s += (long double)st->world[0][4 * i + k] * (long double)st->view[4 * k + j];
                a[i][j] = s;
            }
        }
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, q1 = (q + 1) % 3, q2 = (q + 2) % 3;
            c[r][q] = a[r1][q1] * a[r2][q2] - a[r1][q2] * a[r2][q1];
        }
    long double det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
    long double na = 0.0L, ni = 0.0L;
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            na += a[r][q] * a[r][q];
            ni += (c[r][q] / det) * (c[r][q] / det);
        }
    return (double)sqrtl(na * ni);
}

typedef enum ns_mode {
    NS_D3D_NORMAL,
    NS_D3D_NORMAL_NORM,
    NS_D3D_REFL,
    NS_D3D_REFL_NORM,
    NS_D3D_LH_NORM,
    NS_D3D_VERBATIM_NORM,
    NS_GL_NMAP,
    NS_GL_NMAP_RESCALE,
    NS_GL_RMAP_NORM,
    NS_GL_SPHERE_NORM,
    NS_GL_SPHERE_RESCALE,
    NS_MODES
} ns_mode;

static const char *const ns_name[NS_MODES] = {"D3D normal",
                                              "D3D normal, NORMALIZENORMALS",
                                              "D3D reflection",
                                              "D3D reflection, NORMALIZENORMALS",
                                              "D3D LH-mirror, NORMALIZENORMALS",
                                              "D3D GL-verbatim, NORMALIZENORMALS",
                                              "GL normal map",
                                              "GL normal map, GL_RESCALE_NORMAL",
                                              "GL reflection map, GL_NORMALIZE",
                                              "GL sphere map, GL_NORMALIZE",
                                              "GL sphere map, GL_RESCALE_NORMAL"};

static void ns_state(tg_state *st, ns_mode m, const float mat[16], const float view[16])
{
    if (m >= NS_GL_NMAP) {
        tg_state_init_gl(st);
        tu_mat_mul(mat, view, st->modelview);
        uint32_t g = m == NS_GL_RMAP_NORM     ? TG_GL_REFLECTION_MAP
                     : m >= NS_GL_SPHERE_NORM ? TG_GL_SPHERE_MAP
                                              : TG_GL_NORMAL_MAP;
        for (int c = 0; c < 3; c++)
            st->stage[0].gl_texgen[c] = g == TG_GL_SPHERE_MAP && c == 2 ? TG_GL_NONE : g;
        st->gl_normalize = m == NS_GL_RMAP_NORM || m == NS_GL_SPHERE_NORM;
        st->gl_rescale_normal = m == NS_GL_NMAP_RESCALE || m == NS_GL_SPHERE_RESCALE;
    } else {
        tg_state_init_d3d(st);
        memcpy(st->world[0], mat, 16 * sizeof(float));
        memcpy(st->view, view, 16 * sizeof(float));
        st->stage[0].texcoord_index = m <= NS_D3D_NORMAL_NORM ? TG_TCI_CAMERASPACENORMAL
                                      : m <= NS_D3D_REFL_NORM ? TG_TCI_CAMERASPACEREFLECTIONVECTOR
                                                              : TG_TCI_SPHEREMAP;
        st->spheremap =
            m == NS_D3D_VERBATIM_NORM ? TG_SPHEREMAP_GL_VERBATIM : TG_SPHEREMAP_LH_MIRROR;
        st->normalize_normals = m != NS_D3D_NORMAL && m != NS_D3D_REFL;
    }
    st->tier = TG_TIER_PRECISE;
}

static void test_near_singular_matrices(void **state)
{
    (void)state;
    /* the oracle's own inverse of a matrix of condition 1e6 is accurate to the float output
     * only in long double: in double its cofactors lose as much as the library's did */
    if (!ld_is_wider()) {
        print_message("long double is no wider than double at run time (e.g. under valgrind): "
                      "the near-singular class needs the long-double oracle; skipped\n");
        skip();
    }
    enum { NVX = 64, PERSIG = 4 };
    static const double sig3[] = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6};
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x5146u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    static hv v[NVX];
    static float out[NVX][4];
    static double want[NVX][4];
    for (int m = 0; m < NS_MODES; m++) {
        worst w;
        memset(&w, 0, sizeof w);
        double kmax = 0.0;
        for (size_t si = 0; si < sizeof sig3 / sizeof sig3[0]; si++)
            for (int rep = 0; rep < PERSIG; rep++) {
                /* world = Ra diag(1, s2, s3) Rb + translation (row vectors), view: a rotation
                 * 6 units away */
                double ra[3][3], rb[3][3], dg[3];
                rot3(&r, ra);
                rot3(&r, rb);
                dg[0] = 1.0;
                dg[2] = sig3[si];
                dg[1] = exp(tu_uniform(&r, log(sig3[si]), 0.0));
                float mat[16], view[16];
                tu_identity(mat);
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++) {
                        double s = 0.0;
                        for (int k = 0; k < 3; k++)
                            s += ra[i][k] * dg[k] * rb[k][j];
                        mat[4 * i + j] = (float)s;
                    }
                for (int j = 0; j < 3; j++)
                    mat[12 + j] = (float)tu_uniform(&r, -1.0, 1.0);
                tu_random_affine(&r, view, 1.0, 1.0, 0.0, 0);
                view[12] = view[13] = 0.0f;
                view[14] = m >= NS_GL_NMAP ? -6.0f : 6.0f;
                tg_state st;
                ns_state(&st, (ns_mode)m, mat, view);
                double kappa = kappa_of(&st);
                kmax = fmax(kmax, kappa);
                int shown = 0;
                for (int i = 0; i < NVX; i++) {
                    double p[3], n[3];
                    tu_unit_vector(&r, n);
                    for (int k = 0; k < 3; k++)
                        p[k] = tu_uniform(&r, -1.0, 1.0);
                    if (i % 4 == 1) {
                        /* n along the direction the normal matrix stretches by 1/s3:
                         * n Ra diag(1/s) Rb with n ~ row 2 of Ra^T... i.e. n = Ra[.][2] */
                        for (int k = 0; k < 3; k++)
                            n[k] = ra[k][2] + 1e-3 * n[k];
                    } else if (i % 4 == 2) {
                        /* p along the direction the matrix shrinks: p = Ra[.][2] */
                        for (int k = 0; k < 3; k++)
                            p[k] = ra[k][2] * tu_uniform(&r, 0.5, 1.5) + 1e-3 * p[k];
                    }
                    v[i] = mkv(p[0], p[1], p[2], n[0], n[1], n[2]);
                }
                eval_hv(&st, v, NVX, 0, out, want, &xr, ns_name[m]);
                ic_data d;
                data_of(v, NVX, &d);
                for (int i = 0; i < NVX; i++) {
                    oracle_vertex ov;
                    ov_of(&d, (size_t)i, 0, &ov);
                    double R[3], N[3];
                    cam_rn(&st, &ov, R, N);
                    double g = 1.0; /* the mode's own amplification of relative errors */
                    uint32_t nc = 3;
                    int sph = is_sphere_state(&st);
                    if (sph) {
                        g = rim_cond(dist_rs(&st, R), N);
                        nc = 2;
                    } else if (m == NS_D3D_REFL || m == NS_D3D_REFL_NORM || m == NS_GL_RMAP_NORM) {
                        double l = len3(N);
                        g = (1.0 + 2.0 * l * l) / fmax(1.0, len3(R));
                    }
                    double bound = PB + CC * UD * kappa * g;
                    double e = scaled_err(want[i], out[i], nc);
                    int ok =
                        expect_within(ns_name[m], &d, (size_t)i, out[i], want[i], nc, e, bound);
                    if (!ok && !shown++) { /* the state, once per matrix, for a reproduction */
                        const float *wm = st.api == TG_API_GL ? st.modelview : st.world[0];
                        fprintf(stderr, "    %s of that vertex (kappa %.3g, s2 %.3g, s3 %.3g):",
                                st.api == TG_API_GL ? "modelview" : "world[0]", kappa, dg[1],
                                dg[2]);
                        for (int k = 0; k < 16; k++)
                            fprintf(stderr, "%s%a", k % 4 ? " " : "\n     ", (double)wm[k]);
                        if (st.api == TG_API_D3D) {
                            fprintf(stderr, "\n    view:");
                            for (int k = 0; k < 16; k++)
                                fprintf(stderr, "%s%a", k % 4 ? " " : "\n     ",
                                        (double)st.view[k]);
                        }
                        fprintf(stderr, "\n");
                    }
                    bad += !ok;
                    worst_add(&w, e, bound);
                }
                ic_data_free(&d);
            }
        print_message("%s: %zu vertices, kappa up to %.2g: worst err/bound %.3f, err/PB %.3f\n",
                      ns_name[m], w.n, kmax, w.eb, w.ep);
    }
    print_message("near-singular world-view: bound PB + %g UD kappa g, g = 1 (normals), "
                  "(1 + 2|N|^2) / max(1, |R|) (reflection), (1 + 2|N|^2) / dist (sphere maps)\n",
                  CC);
    xrun_report(&xr, "near-singular world-view");
    if (bad)
        fail_msg("%d vertices outside the bound", bad);
}

/* ---------------------------------------------------------------------------------------------
 * componentwise bounds: mixed scales and long normals
 */

/* cond_k of R_k = I_k - 2 (N.I) N_k: the magnitude of the terms that cancel in it */
static double refl_cond(const double P[3], const double N[3], int k)
{
    double lp = len3(P), sni = 0.0;
    if (lp == 0.0)
        return 0.0;
    for (int j = 0; j < 3; j++)
        sni += fabs(N[j] * (P[j] / lp));
    return fabs(P[k] / lp) + 2.0 * fabs(N[k]) * sni;
}

/* camera-space position of a state (D3D: P.xyz; GL: eye coordinates), from the oracle */
static void cam_p(const tg_state *st, const oracle_vertex *v, double P[3])
{
    tg_state s2 = *st;
    double o[4];
    if (st->api == TG_API_D3D) {
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
        s2.stage[0].ttff = TG_TTFF_DISABLE;
    } else {
        tu_identity(s2.stage[0].texture);
        for (int k = 0; k < 3; k++) {
            s2.stage[0].gl_texgen[k] = TG_GL_EYE_LINEAR;
            for (int e = 0; e < 4; e++)
                s2.stage[0].eye_plane[k][e] = k == e ? 1.0f : 0.0f;
        }
        s2.stage[0].gl_texgen[3] = TG_GL_NONE;
    }
    want_ld(&s2, v, o);
    memcpy(P, o, 3 * sizeof(double));
}

/* Component k within PB |want_k| + CC UD cond_k + SUBH; or, where want_k is beyond the float
 * range, +-Inf of its sign. Returns error / tolerance (0 for a correct overflow), or -1 on a
 * violation (reported). */
static double comp_check(const char *what, const ic_data *d, size_t i, int k, float got,
                         double want, double cond)
{
    if (fabs(want) >= (double)FLT_MAX * (1.0 + 0x1p-24)) {
        if (isinf(got) && (got > 0.0f) == (want > 0.0))
            return 0.0;
    } else {
        double tol = PB * fabs(want) + CC * UD * cond + SUBH;
        double err = tu_abs_err((double)got, want);
        if (err <= tol)
            return err / tol;
    }
    if (g_fail_reports++ < 12) {
        fprintf(stderr, "FAIL %s, vertex %zu component %d: %.9g, oracle %.17g (cond %.3g)\n", what,
                i, k, (double)got, want, cond);
        print_inputs(d, i);
    }
    return -1.0;
}

static float mix_float(tu_rng *r, int e)
{
    double m = tu_uniform(r, 1.0, 2.0);
    return (float)((tu_next(r) & 1 ? -1.0 : 1.0) * ldexp(m, e));
}

/* test_hardcases.c's mixed-scale matrix: object axis i to camera axis perm(i), scale +-2^e_i
 * (e_i in -60..60) or 10^d_i (d_i in -18..18) */
static void mix_matrix(tu_rng *r, float m[16])
{
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    const int *pm = perms[tu_next(r) % 6];
    memset(m, 0, 16 * sizeof(float));
    for (int i = 0; i < 3; i++)
        m[4 * i + pm[i]] = tu_next(r) % 3 == 0
                               ? (float)pow(10.0, (double)((int)(tu_next(r) % 37) - 18))
                               : mix_float(r, (int)(tu_next(r) % 121) - 60);
    m[15] = 1.0f;
}

typedef enum mix_mode {
    MIX_D3D_NORMAL,    /* CAMERASPACENORMAL, NORMALIZENORMALS */
    MIX_D3D_REFL,      /* CAMERASPACEREFLECTIONVECTOR, local viewer, raw N */
    MIX_D3D_REFL_NORM, /* the same, NORMALIZENORMALS */
    MIX_GL_NORMAL,     /* NORMAL_MAP, GL_NORMALIZE */
    MIX_GL_REFL,       /* REFLECTION_MAP, raw N */
    MIX_GL_REFL_NORM,  /* REFLECTION_MAP, GL_NORMALIZE */
    MIX_D3D_LH_NORM,   /* SPHEREMAP LH-mirror, NORMALIZENORMALS */
    MIX_GL_SPHERE_NORM,
    MIX_MODES
} mix_mode;

static const char *const mix_name[MIX_MODES] = {"D3D normal, normalized",
                                                "D3D reflection",
                                                "D3D reflection, normalized",
                                                "GL normal map, normalized",
                                                "GL reflection map",
                                                "GL reflection map, normalized",
                                                "D3D LH-mirror sphere map, normalized",
                                                "GL sphere map, normalized"};

static void mix_state(tg_state *st, mix_mode m, const float mat[16])
{
    int gl =
        m == MIX_GL_NORMAL || m == MIX_GL_REFL || m == MIX_GL_REFL_NORM || m == MIX_GL_SPHERE_NORM;
    int norm = m != MIX_D3D_REFL && m != MIX_GL_REFL;
    if (gl) {
        tg_state_init_gl(st);
        memcpy(st->modelview, mat, 16 * sizeof(float));
        uint32_t g = m == MIX_GL_NORMAL        ? TG_GL_NORMAL_MAP
                     : m == MIX_GL_SPHERE_NORM ? TG_GL_SPHERE_MAP
                                               : TG_GL_REFLECTION_MAP;
        for (int c = 0; c < 3; c++)
            st->stage[0].gl_texgen[c] = g == TG_GL_SPHERE_MAP && c == 2 ? TG_GL_NONE : g;
        st->gl_normalize = norm;
    } else {
        tg_state_init_d3d(st);
        memcpy(st->world[0], mat, 16 * sizeof(float));
        st->stage[0].texcoord_index = m == MIX_D3D_NORMAL    ? TG_TCI_CAMERASPACENORMAL
                                      : m == MIX_D3D_LH_NORM ? TG_TCI_SPHEREMAP
                                                             : TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st->normalize_normals = norm;
    }
    st->tier = TG_TIER_PRECISE;
}

static void test_mixed_scales(void **state)
{
    (void)state;
    enum { NVX = 128, NMAT = 16 };
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x3A11u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    static hv v[NVX];
    static float out[NVX][4];
    static double want[NVX][4];
    for (int m = 0; m < MIX_MODES; m++) {
        int normal = m == MIX_D3D_NORMAL || m == MIX_GL_NORMAL;
        int sph = m == MIX_D3D_LH_NORM || m == MIX_GL_SPHERE_NORM;
        double wc = 0.0, wp = 0.0;
        size_t checked = 0, overflow = 0, illc = 0;
        for (int t = 0; t < NMAT; t++) {
            float mat[16];
            if (t == 0)
                tu_identity(mat);
            else
                mix_matrix(&r, mat);
            tg_state st;
            mix_state(&st, (mix_mode)m, mat);
            for (int i = 0; i < NVX; i++) {
                int base = (int)(tu_next(&r) % 61) - 30;
                v[i] = mkv(0, 0, 0, 0, 0, 0);
                for (int k = 0; k < 3; k++) {
                    v[i].f[IC_X + k] = tu_next(&r) % 16 == 0
                                           ? 0.0f
                                           : mix_float(&r, base + (int)(tu_next(&r) % 121) - 60);
                    v[i].f[IC_NX + k] =
                        tu_next(&r) % 16 == 0 ? 0.0f : mix_float(&r, (int)(tu_next(&r) % 121) - 60);
                }
            }
            eval_hv(&st, v, NVX, 0, out, want, &xr, mix_name[m]);
            ic_data d;
            data_of(v, NVX, &d);
            for (int i = 0; i < NVX; i++) {
                oracle_vertex ov;
                ov_of(&d, (size_t)i, 0, &ov);
                double R[3], N[3], P[3];
                cam_rn(&st, &ov, R, N);
                checked++;
                if (sph) {
                    double dist = dist_rs(&st, R);
                    double ct = dist > 0.0 ? CC * UD * rim_cond(dist, N) : 0.0;
                    double e = scaled_err(want[i], out[i], 2);
                    bad +=
                        !expect_within(mix_name[m], &d, (size_t)i, out[i], want[i], 2, e, PB + ct);
                    wc = fmax(wc, e / (PB + ct));
                    if (ct <= PB)
                        wp = fmax(wp, e / PB);
                    else
                        illc++;
                    continue;
                }
                cam_p(&st, &ov, P);
                for (int k = 0; k < 3; k++) {
                    double cond = normal ? fabs(want[i][k]) : refl_cond(P, N, k);
                    double q =
                        comp_check(mix_name[m], &d, (size_t)i, k, out[i][k], want[i][k], cond);
                    if (q < 0.0)
                        bad++;
                    wc = fmax(wc, q);
                    overflow += fabs(want[i][k]) >= (double)FLT_MAX;
                }
                double mag =
                    fmax(1.0, fmax(fabs(want[i][0]), fmax(fabs(want[i][1]), fabs(want[i][2]))));
                if (isfinite(mag) && mag < (double)FLT_MAX)
                    wp = fmax(wp, scaled_err(want[i], out[i], 3) / PB);
            }
            ic_data_free(&d);
        }
        if (sph)
            print_message("%s: %zu vertices over %d mixed-scale matrices, worst err/bound %.3f "
                          "(PB + rim term); err/PB %.3f where the rim term is below PB; %zu "
                          "vertices where it is above (dist < ~5e-8 of R_s)\n",
                          mix_name[m], checked, NMAT, wc, wp, illc);
        else
            print_message("%s: %zu vertices over %d mixed-scale matrices (%zu components beyond "
                          "FLT_MAX: +-Inf), worst err/bound %.3f (componentwise), scaled err/PB "
                          "%.3f\n",
                          mix_name[m], checked, NMAT, overflow, wc, wp);
    }
    xrun_report(&xr, "mixed scales");
    if (bad)
        fail_msg("%d mixed-scale outputs outside the bound", bad);
}

/* Long unnormalized normals nearly perpendicular to the eye vector (test_hardcases.c's
 * test_long_normal_cancellation family): R = I - 2 (N.I) N is ill-conditioned in N there
 * (cond_k up to ~2 L^2 |cos|... ~ 1 + 2 L^2 relative to |R| ~ 1). */
static void test_long_normals(void **state)
{
    (void)state;
    enum { NVX = 96 };
    static const double lens[] = {4.0, 30.0, 150.0, 1000.0, 1e4};
    static const double coss[] = {1e-1, 1e-3, 1e-5, 0.0};
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x10A6u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    static hv v[NVX];
    static float out[NVX][4];
    static double want[NVX][4];
    static const char *const cname[3] = {"D3D reflection", "GL reflection map",
                                         "D3D reflection, world scale 1/150, unit normals"};
    for (int cfg = 0; cfg < 3; cfg++) {
        int gl = cfg == 1;
        tg_state st;
        if (gl) {
            tg_state_init_gl(&st);
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
        } else {
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        }
        st.tier = TG_TIER_PRECISE;
        double scale = 1.0;
        if (cfg == 2) { /* N = n / s: a unit object normal 150 long in camera space */
            scale = 1.0 / 150.0;
            for (int k = 0; k < 3; k++)
                st.world[0][5 * k] = (float)scale;
        }
        double wc = 0.0, wp = 0.0, cmax = 0.0;
        size_t checked = 0;
        for (size_t li = 0; li < sizeof lens / sizeof lens[0]; li++)
            for (size_t ci = 0; ci < sizeof coss / sizeof coss[0]; ci++) {
                if (cfg == 2 && li != 2)
                    continue;
                for (int i = 0; i < NVX; i++) {
                    double p[3], w[3], lp = 0.0, lw = 0.0, dw = 0.0;
                    for (int k = 0; k < 3; k++)
                        p[k] = tu_uniform(&r, -1.0, 1.0);
                    p[2] = gl ? -tu_uniform(&r, 1.0, 2.0) : tu_uniform(&r, 1.0, 2.0);
                    lp = sqrt(dot(p, p));
                    double dst = tu_uniform(&r, 2.0, 8.0);
                    for (int k = 0; k < 3; k++)
                        p[k] *= dst / lp;
                    for (int k = 0; k < 3; k++)
                        w[k] = tu_uniform(&r, -1.0, 1.0);
                    for (int k = 0; k < 3; k++)
                        dw += w[k] * p[k] / dst;
                    for (int k = 0; k < 3; k++) {
                        w[k] -= dw * p[k] / dst;
                        lw += w[k] * w[k];
                    }
                    lw = sqrt(lw);
                    double cs = coss[ci] * (tu_next(&r) & 1 ? 1.0 : -1.0), sn = sqrt(1.0 - cs * cs);
                    /* camera-space P = object p * s (cfg 2), N = n / s */
                    v[i] = mkv(p[0] / scale, p[1] / scale, p[2] / scale, 0, 0, 0);
                    for (int k = 0; k < 3; k++)
                        v[i].f[IC_NX + k] =
                            (float)(lens[li] * scale * (cs * p[k] / dst + sn * w[k] / lw));
                }
                eval_hv(&st, v, NVX, 0, out, want, &xr, cname[cfg]);
                ic_data d;
                data_of(v, NVX, &d);
                for (int i = 0; i < NVX; i++) {
                    oracle_vertex ov;
                    ov_of(&d, (size_t)i, 0, &ov);
                    double R[3], N[3], P[3];
                    cam_rn(&st, &ov, R, N);
                    cam_p(&st, &ov, P);
                    for (int k = 0; k < 3; k++) {
                        double cond = refl_cond(P, N, k);
                        cmax = fmax(cmax, cond / fmax(1.0, len3(R)));
                        double q =
                            comp_check(cname[cfg], &d, (size_t)i, k, out[i][k], want[i][k], cond);
                        if (q < 0.0)
                            bad++;
                        wc = fmax(wc, q);
                    }
                    wp = fmax(wp, scaled_err(want[i], out[i], 3) / PB);
                    checked++;
                }
                ic_data_free(&d);
            }
        print_message("%s, long normals nearly perpendicular to I: %zu vertices, condition "
                      "(cancelling terms / max(1, |R|)) up to %.3g: worst err/bound %.3f "
                      "(componentwise), scaled err/PB %.3f\n",
                      cname[cfg], checked, cmax, wc, wp);
    }
    xrun_report(&xr, "long normals");
    if (bad)
        fail_msg("%d long-normal outputs outside the bound", bad);
}

/* ---------------------------------------------------------------------------------------------
 * zero vectors, the singular point, non-finite and denormal inputs
 */

/* Evaluates a block of a state and checks every vertex against the oracle (PB scaled; rim term
 * for sphere maps); returns the violations. */
static int block_ok(const tg_state *st, const hv *v, size_t n, uint32_t tex_count, uint32_t nc,
                    worst *w, xrun *xr, const char *what, float (*out)[4])
{
    double(*want)[4] = malloc(n * sizeof *want);
    assert_non_null(want);
    eval_hv(st, v, n, tex_count, out, want, xr, what);
    int bad = check_block(st, v, n, tex_count, (const float(*)[4])out, (const double(*)[4])want, nc,
                          w, what);
    free(want);
    return bad;
}

static void expect_exact(const char *what, size_t i, const float *got, const float *want, int nc,
                         int *bad)
{
    for (int k = 0; k < nc; k++)
        if (!(got[k] == want[k])) {
            fprintf(stderr, "FAIL %s, vertex %zu component %d: %.9g, want %.9g exactly\n", what, i,
                    k, (double)got[k], (double)want[k]);
            (*bad)++;
        }
}

static void random_camera(tu_rng *r, tg_state *st)
{
    float m[16];
    tu_random_affine(r, m, 0.5, 2.0, 0.5, 1);
    memcpy(st->api == TG_API_GL ? st->modelview : st->world[0], m, sizeof m);
}

static void test_zero_vectors(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x2E40u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    worst w;
    memset(&w, 0, sizeof w);
    /* zero normal (D3D at +z, GL at -z), vertex at the eye, both zero */
    const hv vd[] = {mkv(3, 0, 4, 0, 0, 0), mkv(0, 0, 0, 0.6, 0.8, 0), mkv(0, 0, 0, 0, 0, 0),
                     mkv(-1, 2, 5, 0, 0, 0)};
    const hv vg[] = {mkv(3, 0, -4, 0, 0, 0), mkv(0, 0, 0, 0.6, 0.8, 0), mkv(0, 0, 0, 0, 0, 0),
                     mkv(-1, 2, -5, 0, 0, 0)};
    float out[4][4];
    for (int cam = 0; cam < 2; cam++)
        for (int norm = 0; norm < 2; norm++) {
            tg_state st;
            /* D3D normal: (0, 0, 0, 0) exactly for a zero normal (w = 0: no texture matrix) */
            tg_state_init_d3d(&st);
            st.tier = TG_TIER_PRECISE;
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            st.normalize_normals = norm;
            if (cam)
                random_camera(&r, &st);
            bad += block_ok(&st, vd, 4, 0, 4, &w, &xr, "zero: D3D normal", out);
            const float z4[4] = {0, 0, 0, 0};
            expect_exact("zero: D3D normal", 0, out[0], z4, 4, &bad);
            /* reflection: local (zero normal: R = I; at the eye: R = 0), non-local
             * (zero normal: (0, 0, +-1) exactly) */
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            for (int nl = 0; nl < 3; nl++) {
                st.local_viewer = nl == 0;
                st.nonlocal = nl == 2 ? TG_NONLOCAL_DOC_FORMULA : TG_NONLOCAL_VIEWER_MINUS_Z;
                bad += block_ok(&st, vd, 4, 0, 4, &w, &xr, "zero: D3D reflection", out);
                if (nl) {
                    const float ez[4] = {0, 0, nl == 1 ? 1.0f : -1.0f, 0};
                    expect_exact("zero: D3D non-local reflection, zero normal", 0, out[0], ez, 4,
                                 &bad);
                } else if (!cam) {
                    const float z0[4] = {0, 0, 0, 0};
                    expect_exact("zero: D3D reflection at the eye", 1, out[1], z0, 4, &bad);
                    expect_exact("zero: D3D reflection at the eye", 2, out[2], z0, 4, &bad);
                }
            }
            /* sphere maps: the centre at the eye (identity camera; local: R = 0; non-local: R
             * = (0,0,1) from N = (0.6, 0.8, 0) or 0, the LH singular point and the verbatim
             * map's s = t = 0 / 4 + 0.5) */
            for (int ci = 0; ci < 3; ci++)
                for (int nonlocal = 0; nonlocal < (ci ? 2 : 1); nonlocal++) {
                    st_conv(&st, (conv)ci, norm);
                    st.local_viewer = !nonlocal;
                    if (cam)
                        random_camera(&r, &st);
                    const hv *vv = ci == CONV_GL ? vg : vd;
                    bad += block_ok(&st, vv, 4, 0, 2, &w, &xr, "zero: sphere map", out);
                    if (!cam)
                        for (size_t i = 1; i <= 2; i++) {
                            const float c5[2] = {0.5f, 0.5f};
                            expect_exact("zero: sphere map at the eye", i, out[i], c5, 2, &bad);
                        }
                }
            /* GL normal map (none, normalize, rescale) and reflection map */
            for (int mode = 0; mode < 3; mode++) {
                tg_state_init_gl(&st);
                st.tier = TG_TIER_PRECISE;
                if (cam)
                    random_camera(&r, &st);
                for (int c = 0; c < 3; c++)
                    st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
                st.gl_normalize = mode == 1;
                st.gl_rescale_normal = mode == 2;
                bad += block_ok(&st, vg, 4, 0, 3, &w, &xr, "zero: GL normal map", out);
                const float z3[3] = {0, 0, 0};
                expect_exact("zero: GL normal map", 0, out[0], z3, 3, &bad);
                for (int c = 0; c < 3; c++)
                    st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
                bad += block_ok(&st, vg, 4, 0, 3, &w, &xr, "zero: GL reflection map", out);
                if (!cam)
                    expect_exact("zero: GL reflection map at the eye", 2, out[2], z3, 3, &bad);
            }
        }
    print_message("zero vectors: %zu vertex checks, worst err/bound %.3f, err/PB %.3f; hand-worked "
                  "values exact\n",
                  w.n, w.eb, w.ep);
    xrun_report(&xr, "zero vectors");
    if (bad)
        fail_msg("%d zero-vector checks failed", bad);
}

static void test_singular_point(void **state)
{
    (void)state;
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    worst w;
    memset(&w, 0, sizeof w);
    /* identity matrices: R exactly at R_s */
    const hv gl[] = {
        mkv(0, 0, -1, 1, 0, 0),    mkv(0, 0, -3, 0, 1, 0),     mkv(0, 0, -2, 0.6, -0.8, 0),
        mkv(0, 0, 2, 0, 0, 1),     mkv(0, 0, -5, 0, 0, 0),     mkv(0, 0, -1, 3, 0, 0),
        mkv(0, 0, -1e20, 0, 1, 0), mkv(0, 0, -1e-30, 1, 0, 0), mkv(0, 0, -1e-40, 0, 1, 0)};
    const hv lh[] = {mkv(0, 0, 5, 1, 0, 0),    mkv(0, 0, 1, 0.8, 0.6, 0), mkv(0, 0, 3, 0, 0, 0),
                     mkv(0, 0, -5, 0, 0, 1),   mkv(0, 0, 1e20, 0, 1, 0),  mkv(0, 0, 1e-30, 1, 0, 0),
                     mkv(0, 0, 1e-41, 0, 1, 0)};
    const hv lh_nl[] = {mkv(1, 2, 3, 0, 1, 0), mkv(1, 2, 3, -0.6, 0.8, 0), mkv(1, 2, 3, 0, 0, 0)};
    const hv vb[] = {mkv(0, 0, 5, 0, 0, -1), mkv(0, 0, 5, 0, 0, 1),     mkv(0, 0, -5, 1, 0, 0),
                     mkv(0, 0, -2, 0, 0, 0), mkv(0, 0, 1e20, 0, 0, -1), mkv(0, 0, 1e-30, 0, 0, -1)};
    const hv vb_nl[] = {mkv(1, 2, 3, 0, 0, -1), mkv(1, 2, 3, 0, 0, 1)};
    const struct {
        conv c;
        int local;
        const hv *v;
        size_t n;
        float z2, z3;
    } cases[] = {
        {CONV_GL, 1, gl, sizeof gl / sizeof gl[0], 0, 0},
        {CONV_LH, 1, lh, sizeof lh / sizeof lh[0], 0, 0},
        {CONV_LH, 0, lh_nl, sizeof lh_nl / sizeof lh_nl[0], 0, 0},
        {CONV_VERBATIM, 1, vb, sizeof vb / sizeof vb[0], 0, 0},
        {CONV_VERBATIM, 0, vb_nl, sizeof vb_nl / sizeof vb_nl[0], 0, 0},
    };
    float out[16][4];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
        for (int norm = 0; norm < 2; norm++) {
            tg_state st;
            st_conv(&st, cases[k].c, norm);
            st.local_viewer = cases[k].local;
            char what[96];
            snprintf(what, sizeof what, "singular point, %s%s%s", conv_name[cases[k].c],
                     cases[k].local ? "" : " non-local", norm ? " normalized" : "");
            bad += block_ok(&st, cases[k].v, cases[k].n, 0, 2, &w, &xr, what, out);
            for (size_t i = 0; i < cases[k].n; i++) {
                /* the non-unit grazing GL normal is singular with or without normalization;
                 * the verbatim ones are unit */
                const float want[4] = {0.5f, 0.5f, cases[k].z2, cases[k].z3};
                expect_exact(what, i, out[i], want, cases[k].c == CONV_GL ? 2 : 4, &bad);
            }
        }
    print_message("singular point: %zu vertices at R = R_s exactly: (0.5, 0.5) (and the D3D "
                  "padding) exactly; worst err/PB %.3f\n",
                  w.n, w.ep);
    xrun_report(&xr, "singular point");
    if (bad)
        fail_msg("%d singular-point checks failed", bad);
}

/* ---- NaN and Inf inputs ---- */

static void dense(tu_rng *r, float m[16])
{
    for (int i = 0; i < 16; i++) {
        double x = tu_uniform(r, 0.25, 1.0);
        m[i] = (float)((tu_next(r) & 1) ? x : -x);
    }
}

/* kinds: sphere maps 0 GL, 1 LH local blend 3, 2 verbatim local blend 2, 3 LH non-local blend 1,
 * 4 LH + COUNT4 texture; other modes 5 D3D position blend 3 + COUNT4, 6 D3D normal normalized,
 * 7 D3D reflection + COUNT4, 8 GL eye/object/normal/none with a dense texture matrix */
#define NF_KINDS 9
#define NF_SPHERE_KINDS 5
static const char *const nf_name[NF_KINDS] = {"GL sphere map",
                                              "D3D LH-mirror, blend 3",
                                              "D3D GL-verbatim, blend 2",
                                              "D3D LH-mirror non-local, blend 1",
                                              "D3D LH-mirror + COUNT4",
                                              "D3D position, blend 3 + COUNT4",
                                              "D3D normal, normalized",
                                              "D3D reflection + COUNT4",
                                              "GL eye/object/normal/none, texture matrix"};

static void nf_make(tu_rng *r, int kind, tg_state *st)
{
    if (kind == 0 || kind == 8) {
        tg_state_init_gl(st);
        tu_random_affine(r, st->modelview, 0.5, 2.0, 0.0, 1);
        st->modelview[14] = -25.0f;
        st->gl_normalize = 1;
        st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
        if (kind == 8) {
            st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
            st->stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
            st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
            st->stage[0].gl_texgen[3] = TG_GL_NONE;
            for (int c = 0; c < 4; c++)
                for (int e = 0; e < 4; e++) {
                    st->stage[0].eye_plane[c][e] = (float)tu_uniform(r, 0.25, 1.0);
                    st->stage[0].object_plane[c][e] = (float)tu_uniform(r, 0.25, 1.0);
                }
            dense(r, st->stage[0].texture);
        }
    } else {
        tg_state_init_d3d(st);
        for (int i = 0; i < 4; i++)
            tu_random_affine(r, st->world[i], 0.5, 2.0, 1.0, 1);
        tu_random_affine(r, st->view, 1.0, 1.0, 0.0, 0);
        st->view[12] = st->view[13] = 0.0f;
        st->view[14] = 25.0f;
        static const uint32_t tci[NF_KINDS] = {0,
                                               TG_TCI_SPHEREMAP,
                                               TG_TCI_SPHEREMAP,
                                               TG_TCI_SPHEREMAP,
                                               TG_TCI_SPHEREMAP,
                                               TG_TCI_CAMERASPACEPOSITION,
                                               TG_TCI_CAMERASPACENORMAL,
                                               TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                               0};
        static const uint32_t blend[NF_KINDS] = {0, 3, 2, 1, 0, 3, 0, 0, 0};
        st->stage[0].texcoord_index = tci[kind];
        st->vertex_blend = blend[kind];
        st->spheremap = kind == 2 ? TG_SPHEREMAP_GL_VERBATIM : TG_SPHEREMAP_LH_MIRROR;
        st->local_viewer = kind != 3;
        st->normalize_normals = kind != 2;
        if (kind == 4 || kind == 5 || kind == 7) {
            st->stage[0].ttff = TG_TTFF_COUNT4;
            dense(r, st->stage[0].texture);
        }
    }
    st->tier = TG_TIER_PRECISE;
}

static void test_nonfinite(void **state)
{
    (void)state;
    enum { B = 37 };
    static const int bad_idx[] = {0, 17, 18, 36};
    const float bads[] = {NAN, INFINITY, -INFINITY, -NAN};
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x7A7u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    worst w;
    memset(&w, 0, sizeof w);
    size_t poisoned = 0;
    for (int kind = 0; kind < NF_KINDS; kind++)
        for (int field = 0; field < 13; field++) {
            tg_state st;
            nf_make(&r, kind, &st);
            uint32_t tex_count = kind == 8 ? 4 : 0;
            int sphere = kind < NF_SPHERE_KINDS;
            int nonlocal_pos = kind == 3 && field <= IC_Z; /* not read */
            int weight_unread = field >= IC_W0 && field <= IC_W2 &&
                                (st.api == TG_API_GL || field - IC_W0 >= (int)st.vertex_blend);
            int tex_unread = field >= IC_T0 && !(kind == 8 && field == IC_T3);
            hv v[B];
            for (int i = 0; i < B; i++) {
                double n[3];
                tu_unit_vector(&r, n);
                v[i] = mkv(tu_uniform(&r, -1, 1), tu_uniform(&r, -1, 1), tu_uniform(&r, -1, 1),
                           n[0], n[1], n[2]);
                for (int k = 0; k < 3; k++)
                    v[i].f[IC_W0 + k] = (float)tu_uniform(&r, 0.0, 0.3);
                for (int k = 0; k < 4; k++)
                    v[i].f[IC_T0 + k] = (float)tu_uniform(&r, -2.0, 2.0);
            }
            float clean[B][4], dirty[B][4];
            double want[B][4], wdirty[B][4];
            eval_hv(&st, v, B, tex_count, clean, want, &xr, nf_name[kind]);
            bad += check_block(&st, v, B, tex_count, (const float(*)[4])clean,
                               (const double(*)[4])want, 4, &w, nf_name[kind]);
            for (size_t bi = 0; bi < sizeof bads / sizeof bads[0]; bi++) {
                hv pv[B];
                memcpy(pv, v, sizeof v);
                for (size_t b = 0; b < sizeof bad_idx / sizeof bad_idx[0]; b++)
                    pv[bad_idx[b]].f[field] = bads[bi];
                eval_hv(&st, pv, B, tex_count, dirty, wdirty, &xr, nf_name[kind]);
                for (int i = 0; i < B; i++) {
                    int is_bad = 0;
                    for (size_t b = 0; b < sizeof bad_idx / sizeof bad_idx[0]; b++)
                        is_bad |= bad_idx[b] == i;
                    char what[160];
                    snprintf(what, sizeof what, "%s, field %d = %g, vertex %d", nf_name[kind],
                             field, (double)bads[bi], i);
                    int unread = nonlocal_pos || weight_unread || tex_unread ||
                                 (sphere && field >= IC_T0) ||
                                 (kind == 5 && field >= IC_NX && field <= IC_NZ) ||
                                 (kind == 6 && field <= IC_Z);
                    if (!is_bad || unread) {
                        /* unaffected: the clean run's bits */
                        for (int k = 0; k < 4; k++)
                            if (!tu_same_bits(dirty[i][k], clean[i][k]) &&
                                !(isnan(dirty[i][k]) && isnan(clean[i][k]))) {
                                if (g_fail_reports++ < 12)
                                    fprintf(
                                        stderr, "FAIL %s: component %d changed %.9g -> %.9g (%s)\n",
                                        what, k, (double)clean[i][k], (double)dirty[i][k],
                                        is_bad ? "an input it does not read" : "a bad neighbour");
                                bad++;
                            }
                        continue;
                    }
                    poisoned++;
                    for (int k = 0; k < 4; k++) {
                        float g = dirty[i][k];
                        double o = wdirty[i][k];
                        int ok;
                        if (sphere)
                            /* the policy: every sphere-map output NaN; D3D's constant padding
                             * (u, v, 1, 0) stays unless a texture matrix mixes it in */
                            ok = (k < 2 || kind == 4) ? isnan(g) : tu_same_bits(g, clean[i][k]);
                        else
                            /* IEEE: non-finite exactly where the oracle is (dense matrices:
                             * every output that depends on the input), NaN from a NaN input
                             * (an Inf may become Inf or NaN, depending on the formula) */
                            ok = isfinite(o) ? tu_abs_err((double)g, o) <= PB * fmax(1.0, fabs(o))
                                 : isnan(bads[bi]) ? isnan(g)
                                                   : !isfinite(g);
                        if (!ok) {
                            if (g_fail_reports++ < 12)
                                fprintf(stderr, "FAIL %s: component %d = %.9g, oracle %.9g%s\n",
                                        what, k, (double)g, o, sphere ? " (the policy: NaN)" : "");
                            bad++;
                        }
                    }
                }
            }
        }
    print_message("NaN/Inf inputs: %zu poisoned vertex runs over %d states x 13 fields x 4 values: "
                  "sphere maps NaN, other modes as IEEE (as the oracle), neighbours and unread "
                  "inputs unchanged bit for bit; clean vertices worst err/bound %.3f\n",
                  poisoned, NF_KINDS, w.eb);
    xrun_report(&xr, "NaN/Inf inputs");
    if (bad)
        fail_msg("%d non-finite-input checks failed", bad);
}

static void test_denormals(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xDE11u);
    xrun xr;
    memset(&xr, 0, sizeof xr);
    int bad = 0;
    g_fail_reports = 0;
    worst w;
    memset(&w, 0, sizeof w);
    const float dn[] = {0x1p-149f, -0x1p-149f, 1e-40f, -3e-41f, 0x1.fffffcp-127f, 5e-39f};
    enum { NDV = 12 };
    hv v[NDV];
    for (int i = 0; i < NDV; i++) {
        v[i] = mkv(0, 0, 0, 0, 0, 0);
        for (int k = 0; k < 3; k++) {
            v[i].f[IC_X + k] = dn[(i + k) % 6];
            v[i].f[IC_NX + k] = i < 6 ? dn[(i + 2 * k + 1) % 6] : (k == i % 3 ? 0.5f : dn[i % 6]);
        }
        for (int k = 0; k < 4; k++)
            v[i].f[IC_T0 + k] = dn[(i + k + 3) % 6];
        if (i >= 9) /* an ordinary position with a denormal normal */
            for (int k = 0; k < 3; k++)
                v[i].f[IC_X + k] = (float)(k + 1) * (i == 10 ? -1.0f : 1.0f);
    }
    float out[NDV][4];
    for (int cam = 0; cam < 2; cam++) {
        tg_state st;
        /* passthrough and the identity position: exact */
        tg_state_init_d3d(&st);
        st.tier = TG_TIER_PRECISE;
        bad += block_ok(&st, v, NDV, 4, 4, &w, &xr, "denormal passthrough", out);
        for (int i = 0; i < NDV; i++)
            expect_exact("denormal passthrough", (size_t)i, out[i], &v[i].f[IC_T0], 4, &bad);
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
        if (cam)
            random_camera(&r, &st);
        bad += block_ok(&st, v, NDV, 0, 3, &w, &xr, "denormal position", out);
        if (!cam)
            for (int i = 0; i < NDV; i++)
                expect_exact("denormal position, identity", (size_t)i, out[i], &v[i].f[IC_X], 3,
                             &bad);
        /* normals, normalized and raw; reflections */
        for (int norm = 0; norm < 2; norm++) {
            tg_state_init_d3d(&st);
            st.tier = TG_TIER_PRECISE;
            if (cam)
                random_camera(&r, &st);
            st.normalize_normals = norm;
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
            bad += block_ok(&st, v, NDV, 0, 3, &w, &xr, "denormal D3D normal", out);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            bad += block_ok(&st, v, NDV, 0, 3, &w, &xr, "denormal D3D reflection", out);
            tg_state_init_gl(&st);
            st.tier = TG_TIER_PRECISE;
            if (cam)
                random_camera(&r, &st);
            st.gl_normalize = norm;
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_NORMAL_MAP;
            bad += block_ok(&st, v, NDV, 0, 3, &w, &xr, "denormal GL normal map", out);
            for (int c = 0; c < 3; c++)
                st.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
            bad += block_ok(&st, v, NDV, 0, 3, &w, &xr, "denormal GL reflection map", out);
            for (int ci = 0; ci < 3; ci++) {
                st_conv(&st, (conv)ci, norm);
                if (cam)
                    random_camera(&r, &st);
                bad += block_ok(&st, v, NDV, 0, 2, &w, &xr, "denormal sphere map", out);
            }
        }
    }
    /* denormal blend weights */
    tg_state st;
    tg_state_init_d3d(&st);
    st.tier = TG_TIER_PRECISE;
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st.vertex_blend = TG_VBLEND_2WEIGHTS;
    st.world[1][12] = 1.0f;
    st.world[2][13] = 2.0f;
    hv bw[3] = {mkv(1, 2, 3, 0, 0, 1), mkv(-1, 0.5, 2, 0, 1, 0), mkv(4, 4, 4, 1, 0, 0)};
    bw[0].f[IC_W0] = 1e-40f, bw[0].f[IC_W1] = 0x1p-149f;
    bw[1].f[IC_W0] = -2e-39f, bw[1].f[IC_W1] = 0.5f;
    bw[2].f[IC_W0] = 0.5f, bw[2].f[IC_W1] = 3e-41f;
    bad += block_ok(&st, bw, 3, 0, 4, &w, &xr, "denormal blend weights", out);
    print_message("denormal inputs: %zu vertex checks, worst err/bound %.3f, err/PB %.3f; "
                  "passthrough and identity positions exact (no flush to zero)\n",
                  w.n, w.eb, w.ep);
    xrun_report(&xr, "denormal inputs");
    if (bad)
        fail_msg("%d denormal checks failed", bad);
}

/* ---------------------------------------------------------------------------------------------
 */

static int group_setup(void **state)
{
    (void)state;
    ic_build(&g_modes, tu_seed());
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    mode_cache_free();
    ic_table_free(&g_modes);
    return 0;
}

int main(void)
{
    (void)tu_seed(); /* prints the seed */
    const struct CMUnitTest tests[] = {
        {"ld_oracle", test_ld_oracle, NULL, NULL, NULL},
        {"catalogue/oracle", test_catalogue_oracle, NULL, NULL, NULL},
        {"catalogue/scalar", test_catalogue_isa, NULL, NULL, (void *)&g_isas[0]},
        {"catalogue/sse2", test_catalogue_isa, NULL, NULL, (void *)&g_isas[1]},
        {"catalogue/avx2", test_catalogue_isa, NULL, NULL, (void *)&g_isas[2]},
        {"catalogue/avx512", test_catalogue_isa, NULL, NULL, (void *)&g_isas[3]},
        {"rim", test_rim, NULL, NULL, NULL},
        {"near_singular_matrices", test_near_singular_matrices, NULL, NULL, NULL},
        {"mixed_scales", test_mixed_scales, NULL, NULL, NULL},
        {"long_normals", test_long_normals, NULL, NULL, NULL},
        {"zero_vectors", test_zero_vectors, NULL, NULL, NULL},
        {"singular_point", test_singular_point, NULL, NULL, NULL},
        {"nonfinite", test_nonfinite, NULL, NULL, NULL},
        {"denormals", test_denormals, NULL, NULL, NULL},
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
