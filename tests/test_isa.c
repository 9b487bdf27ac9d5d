/* test_isa.c - checkasm-style test of every SIMD kernel table against the scalar reference.
 *
 * For every mode in tests/isa_cases.h (every D3D TCI including both SDK mappings, every
 * reflection/sphere-map policy, blending with 1-3 weights and both normal policies,
 * NORMALIZENORMALS, DIVIDE_W, every TTFF including PROJECTED under both policies, every GL
 * texgen mode with and without GL_NORMALIZE / GL_RESCALE_NORMAL), every tier, and every ISA the
 * CPU supports (the others are reported as skipped), the same seeded inputs (regenerated from
 * the seed for each ISA; TEXGEN_SEED overrides) are run through a plan forced onto that ISA
 * with tg_plan_set_isa, over counts 0..65, 255..257, 1000 and 4099, via tg_run_soa and
 * tg_run_aos:
 *  - exact tier: the output must be bitwise identical (memcmp: NaN payloads, signs of zero) to
 *    the scalar ISA's, over inputs that include hard values (0, -0, denormals, 1e20, 1e-30,
 *    FLT_MAX, NaN, +-Inf, axis vectors);
 *  - every tier, against the double oracle (tests/oracle.c), on ordinary vertices: the scaled
 *    error max|got - want| / max(1, |want|inf) must be within the tier's bound (below); and
 *    on every vertex the documented contracts: sphere maps NaN exactly when a read input is
 *    non-finite, else in [0,1]; normalized normals of unit length; the legacy SDK loop leaves
 *    skipped outputs untouched;
 *  - outputs (and inputs) sit against guard pages (tu_guard_alloc_end / _start), with canary
 *    floats on the other side, so a SIMD tail that touches anything past n or before 0 faults
 *    or is caught; interleaved outputs have a canary slot in every vertex;
 *  - after every run on avx2 / avx512: XGETBV(1) must show no dirty upper YMM/ZMM state (a
 *    missing VZEROUPPER), when the CPU reports XGETBV1 and tracks XINUSE;
 *  - the fused sphere-map kernel's vector boundaries (test_sphere_boundaries): lean vertices
 *    with outliers at the lanes where its pipelined loop, last vector and tail meet;
 *  - the ISA cap (TEXGEN_ISA, tg_isa_set_cap) and tg_plan_set_isa's refusals.
 *
 * Bounds (scaled error against the double oracle, ordinary vertices), per tier and ISA.
 * Measured with bench/tier_errors: 200k ordinary vertices per mode, every mode and ISA, eight
 * seeds (the default and 1..7); each bound is about 2x the largest maximum seen:
 *   exact, fast (all ISAs)  max 2.7e-06 -> 6e-06  float rounding through ~40 operations, no
 *                                                 step amplifying by more than ~20x (the
 *                                                 sphere-map distance floor IC_NEAR_DIST)
 *   approx sse2, avx2       max 1.6e-03 -> 4e-03  rsqrtps, relative error <= 1.5 * 2^-12 =
 *                                                 3.7e-4 per normalization; a reflection
 *                                                 vector carries ~1 + 2*2 of them, a texture
 *                                                 matrix up to ~2x more
 *   approx avx512           max 4.3e-04 -> 1e-03  vrsqrt14ps, 2^-14 = 6.1e-5 per normalization
 *   scalar ISA, every tier  = exact (the scalar table computes exact in every tier)
 * Unit length of normalized normals from hard inputs, |len - 1|: exact/fast 1e-6 (a few
 * roundings of a unit vector), approx 1e-3 (the rsqrtps estimate's 3.7e-4, with margin).
 * Near-singular sphere-map vertices and hard vertices have no error bound (see
 * tests/isa_cases.h); only the contracts above apply to them.
 *
 * NaN payloads. texgen.h's contract: the exact tier is bit-identical to scalar, except that a
 * NaN result's sign and payload are unspecified (a NaN must stay a NaN). When two NaNs meet in
 * one operation, x86 returns the first operand's, and C leaves the operand order of + and * to
 * the compiler, so no C reference could pin them down. Such differences are counted and
 * printed separately ("NaN payload/sign only"); with -DTI_NAN_PAYLOAD_STRICT=1 they fail.
 */
#ifdef __AVX__
#error "test_isa.c must be compiled without AVX flags: it checks the upper AVX state itself"
#endif

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <signal.h>
#include <unistd.h>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define TI_X86 1
#else
#define TI_X86 0
#endif

#include "isa_cases.h"

/* [tier][isa], see the header comment; the scalar ISA computes exact in every tier */
static const double g_bound[3][4] = {
    {6e-6, 6e-6, 6e-6, 6e-6}, /* exact */
    {6e-6, 6e-6, 6e-6, 6e-6}, /* fast */
    {6e-6, 4e-3, 4e-3, 1e-3}, /* approx: rsqrtps (sse2, avx2) vs vrsqrt14ps (avx512) */
};
static const double g_len_bound[3] = {1e-6, 1e-6, 1e-3};

/* 1: the exact tier must reproduce NaN payloads and signs too (memcmp), as the contract says.
 * 0: two NaN outputs count as equal whatever their bits (the differences are still counted
 * and printed). */
#ifndef TI_NAN_PAYLOAD_STRICT
#define TI_NAN_PAYLOAD_STRICT 0
#endif

#define NMAX 4099
#define PAD 16             /* canary floats beside every SoA output (one AVX-512 vector) */
#define CANARY 0x7FA1C0DEu /* a signalling NaN with a payload no kernel produces */
#define MAX_REPORTS 12

static const size_t g_counts[] = {
    0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12,  13,  14,  15,   16,   17,
    18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,  31,  32,  33,   34,   35,
    36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48,  49,  50,  51,   52,   53,
    54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64, 65, 127, 128, 129, 255, 256, 257, 1000, NMAX,
};
#define NCOUNTS (sizeof g_counts / sizeof g_counts[0])

/* output flags, rotated over the runs: default, forced streaming, forced normal stores,
 * write-combined destination */
static const uint32_t g_out_flags[4] = {0, TG_OUT_STREAM, TG_OUT_CACHED, TG_OUT_WRITE_COMBINED};

static const char *const g_field[13] = {"x",  "y",  "z",  "nx", "ny", "nz", "w0",
                                        "w1", "w2", "t0", "t1", "t2", "t3"};

static ic_table g_modes;

/* ---------------------------------------------------------------------------------------------
 * small helpers
 */

static uint32_t fbits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static float canary(void)
{
    uint32_t u = CANARY;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static void fill_canary(float *p, size_t n)
{
    uint32_t u = CANARY;
    for (size_t i = 0; i < n; i++)
        memcpy(p + i, &u, sizeof u);
}

static int is_canary(const float *p)
{
    uint32_t u;
    memcpy(&u, p, sizeof u);
    return u == CANARY;
}

/* What is being run, for the fault handler and failure reports. */
static char g_case[256];

static struct sigaction g_old_act[3];
static const int g_sigs[3] = {SIGSEGV, SIGBUS, SIGILL};

static void fault_handler(int sig)
{
    static const char msg[] = "\nfault while running: ";
    ssize_t r = write(2, msg, sizeof msg - 1);
    r = write(2, g_case, strlen(g_case));
    r = write(2, "\n", 1);
    (void)r;
    for (int k = 0; k < 3; k++)
        if (g_sigs[k] == sig) {
            /* chain to cmocka's handler, which fails the test */
            if (g_old_act[k].sa_handler != SIG_DFL && g_old_act[k].sa_handler != SIG_IGN &&
                g_old_act[k].sa_handler)
                g_old_act[k].sa_handler(sig);
            signal(sig, SIG_DFL);
            raise(sig);
        }
}

static void faults_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = fault_handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_NODEFER;
    for (int k = 0; k < 3; k++)
        sigaction(g_sigs[k], &sa, &g_old_act[k]);
}

static void faults_restore(void)
{
    for (int k = 0; k < 3; k++)
        sigaction(g_sigs[k], &g_old_act[k], NULL);
}

/* ---------------------------------------------------------------------------------------------
 * upper AVX state (a missing VZEROUPPER). XGETBV with ECX = 1 returns XCR0 & XINUSE; bit 2 is
 * the upper halves of YMM0-15, bit 6 the upper halves of ZMM0-15. Plain inline asm: this file
 * is compiled without AVX flags, so the compiler itself never dirties that state here.
 */

enum { XU_UNKNOWN, XU_OK, XU_NO_XGETBV1, XU_UNTRACKED };
static int g_xu_state = XU_UNKNOWN;
static uint64_t g_xu_mask;

#if TI_X86
static uint64_t xgetbv1(void)
{
    uint32_t lo, hi;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(1u));
    return ((uint64_t)hi << 32) | lo;
}

static void clear_upper(void)
{
    __asm__ volatile("vzeroupper" ::: "memory");
}

static int has_xgetbv1(void)
{
    unsigned a, b, c, d;
    if (__get_cpuid_max(0, NULL) < 0xD)
        return 0;
    __cpuid(1, a, b, c, d);
    if (!(c & (1u << 27))) /* OSXSAVE */
        return 0;
    __cpuid_count(0xD, 1, a, b, c, d);
    return (a >> 2) & 1u;
}
#endif

/* Decides, for an AVX ISA, whether the check can run, and prints the decision. */
static void xu_setup(tg_isa isa)
{
    g_xu_state = XU_NO_XGETBV1;
    g_xu_mask = 0;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TI_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define TI_SANITIZED 1
#endif
#endif
#ifdef TI_SANITIZED
    /* the sanitizer's instrumentation (stack poisoning epilogues, runtime calls) is placed
     * outside the compiler's VZEROUPPER insertion: only the uninstrumented build can tell */
    fprintf(stderr, "isa %s: vzeroupper check: skipped (sanitizer build)\n", tg_isa_name(isa));
    return;
#endif
#if TI_X86
    if (!has_xgetbv1()) {
        fprintf(stderr, "isa %s: vzeroupper check: skipped (CPU lacks XGETBV1)\n",
                tg_isa_name(isa));
        return;
    }
    clear_upper();
    uint64_t base = xgetbv1();
    if (base & 0x4) {
        g_xu_state = XU_UNTRACKED;
        fprintf(stderr,
                "isa %s: vzeroupper check: skipped (XINUSE reports YMM state in use right after "
                "VZEROUPPER: not tracked, e.g. under emulation)\n",
                tg_isa_name(isa));
        return;
    }
    g_xu_state = XU_OK;
    g_xu_mask = 0x4;
    if (isa == TG_ISA_AVX512 && !(base & 0x40))
        g_xu_mask |= 0x40;
    fprintf(stderr, "isa %s: vzeroupper check: on (XGETBV(1) mask 0x%llx after every run)\n",
            tg_isa_name(isa), (unsigned long long)g_xu_mask);
#else
    fprintf(stderr, "isa %s: vzeroupper check: skipped (not x86)\n", tg_isa_name(isa));
#endif
}

static void xu_before(void)
{
#if TI_X86
    if (g_xu_state == XU_OK)
        clear_upper();
#endif
}

/* 0 if clean (or not checked), else the dirty bits */
static uint64_t xu_after(void)
{
#if TI_X86
    if (g_xu_state == XU_OK)
        return xgetbv1() & g_xu_mask;
#endif
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * guarded buffers per count
 */

typedef struct gset {
    size_t n;
    int at_end;          /* 1: everything ends at a guard page; 0: everything starts at one */
    float *in[13];       /* n floats each */
    float *obuf[4];      /* n + PAD floats each */
    float *out[4];       /* where the outputs go inside obuf */
    float *canary_at[4]; /* PAD canary floats beside the outputs */
} gset;

static gset g_sets[NCOUNTS][2];

static void gset_alloc(gset *g, size_t n, int at_end)
{
    g->n = n;
    g->at_end = at_end;
    for (int k = 0; k < 13; k++) {
        g->in[k] = at_end ? tu_guard_alloc_end(n) : tu_guard_alloc_start(n);
        assert_non_null(g->in[k]);
    }
    for (int c = 0; c < 4; c++) {
        g->obuf[c] = at_end ? tu_guard_alloc_end(n + PAD) : tu_guard_alloc_start(n + PAD);
        assert_non_null(g->obuf[c]);
        g->out[c] = at_end ? g->obuf[c] + PAD : g->obuf[c];
        g->canary_at[c] = at_end ? g->obuf[c] : g->obuf[c] + n;
    }
}

static void gset_free(gset *g)
{
    for (int k = 0; k < 13; k++)
        tu_guard_free(g->in[k]);
    for (int c = 0; c < 4; c++)
        tu_guard_free(g->obuf[c]);
}

/* ---------------------------------------------------------------------------------------------
 * per-mode data: inputs, classes and the oracle
 */

typedef struct mode_data {
    ic_data d;
    double (*want)[4];
} mode_data;

static uint64_t mode_seed(size_t mi)
{
    return tu_seed() ^ (UINT64_C(0xD1B54A32D192ED03) * (uint64_t)(mi + 1));
}

/* The data of every mode is regenerated from the seed for every ISA (checkasm's reseeding) and
 * must come out identical; the classes and the oracle are computed the first time only. */
static mode_data g_cache[IC_MAX_MODES];

static void mode_data_get(const ic_mode *m, size_t mi, mode_data *md)
{
    ic_data raw;
    ic_generate_raw(m, mode_seed(mi), NMAX, 5, 6, &raw);
    mode_data *c = &g_cache[mi];
    if (!c->want) {
        ic_classify(m, &raw);
        c->d = raw;
        c->want = calloc(NMAX, sizeof *c->want);
        assert_non_null(c->want);
        for (size_t i = 0; i < NMAX; i++) {
            oracle_vertex v;
            ic_oracle_vertex(m, &c->d, i, (double)canary(), &v);
            if (oracle_eval(&m->st, &v, c->want[i]) != 0)
                fail_msg("oracle rejects mode %s", m->name);
        }
    } else {
        for (int k = 0; k < 13; k++)
            if (memcmp(raw.f[k], c->d.f[k], NMAX * sizeof(float)) != 0)
                fail_msg("mode %s: reseeded inputs differ between ISAs", m->name);
        ic_data_free(&raw);
    }
    *md = *c;
}

static void mode_cache_free(void)
{
    for (size_t i = 0; i < IC_MAX_MODES; i++)
        if (g_cache[i].want) {
            ic_data_free(&g_cache[i].d);
            free(g_cache[i].want);
            g_cache[i].want = NULL;
        }
}

/* ---------------------------------------------------------------------------------------------
 * checks
 */

typedef struct run_ctx {
    const ic_mode *m;
    const mode_data *md;
    tg_tier tier;
    tg_isa isa;
    const char *path; /* "soa" / "aos" */
    size_t n;
    uint32_t flags; /* TG_OUT_* of this run */
    unsigned long failures;
    unsigned long reported;
    double max_err[3];        /* per tier, over ordinary vertices */
    unsigned long nan_only;   /* exact: outputs that differ from scalar only in NaN bits */
    int nan_only_min_special; /* ... the fewest NaN sources such a vertex read */
} run_ctx;

static void print_inputs(const ic_data *d, size_t i)
{
    fprintf(stderr, "    inputs of vertex %zu:", i);
    for (int k = 0; k < 13; k++)
        fprintf(stderr, "%s %s=0x%08x(%.9g)", k % 5 == 0 ? "\n     " : "", g_field[k],
                (unsigned)fbits(d->f[k][i]), (double)d->f[k][i]);
    fprintf(stderr, "\n");
}

static void report(run_ctx *rc, size_t i, const char *fmt, ...)
{
    rc->failures++;
    if (rc->reported++ >= MAX_REPORTS)
        return;
    va_list ap;
    fprintf(stderr, "FAIL %s isa=%s tier=%s mode=\"%s\" n=%zu flags=0x%x i=%zu: ", rc->path,
            tg_isa_name(rc->isa), ic_tier_name(rc->tier), rc->m->name, rc->n, (unsigned)rc->flags,
            i);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n");
    if (i != (size_t)-1)
        print_inputs(&rc->md->d, i);
}


/* the largest |input| among the normal and weights of vertex i */
static double normal_inputs_max(const ic_mode *m, const ic_data *d, size_t i)
{
    double mx = 0.0;
    for (int k = 0; k < 3; k++)
        mx = fmax(mx, fabs((double)d->f[IC_NX + k][i]));
    for (int k = 0; k < m->nweights; k++)
        mx = fmax(mx, fabs((double)d->f[IC_W0 + k][i]));
    return mx;
}

static int is_axis_value(float f)
{
    return f == 0.0f || f == 1.0f || f == -1.0f;
}


/* Checks vertex i's output (got[0..ncomp-1]) against the oracle and the contracts. */
static void check_vertex(run_ctx *rc, size_t i, const float *got)
{
    const ic_mode *m = rc->m;
    const ic_data *d = &rc->md->d;
    const double *want = rc->md->want[i];
    int cls = d->cls[i];

    if (m->legacy) {
        unsigned nc = 0;
        for (uint32_t c = 0; c < m->ncomp; c++)
            nc += (unsigned)is_canary(&got[c]);
        if (nc != 0 && nc != m->ncomp) {
            report(rc, i, "legacy SDK loop wrote %u of %u components", m->ncomp - nc,
                   (unsigned)m->ncomp);
            return;
        }
        if (cls == IC_HARD)
            return;
        double z = ic_sdk_z(m, d, i);
        if (nc) {
            if (cls == IC_ORDINARY && z < 0.0)
                report(rc, i, "legacy SDK loop skipped a vertex with nz' = %g < 0", z);
            return;
        }
        if (cls == IC_ORDINARY && z > 0.0) {
            report(rc, i, "legacy SDK loop overwrote a vertex with nz' = %g > 0 (got 0x%08x)", z,
                   (unsigned)fbits(got[0]));
            return;
        }
        /* written: fall through to the bound */
    }

    if (cls == IC_ORDINARY) {
        double e = ic_scaled_err(m, want, got);
        if (e > rc->max_err[rc->tier])
            rc->max_err[rc->tier] = e;
        double bound = g_bound[rc->tier][rc->isa];
        if (!(e <= bound)) {
            char buf[256];
            int len = 0;
            for (uint32_t c = 0; c < m->ncheck; c++)
                len += snprintf(buf + len, sizeof buf - (size_t)len, " [%u] %.9g vs %.9g", c,
                                (double)got[c], want[c]);
            report(rc, i, "scaled error %.3g > bound %.3g:%s (got vs oracle)", e, bound, buf);
            return;
        }
    }

    unsigned sc = ic_sphere_comps(m);
    if (sc) {
        int bad = ic_reads_nonfinite(m, d, i);
        int nans = 0;
        for (int c = 0; c < 2; c++) {
            if (!(sc & (1u << c)))
                continue;
            float g = got[c];
            nans += isnan(g) != 0;
            if (bad && !isnan(g))
                report(rc, i, "sphere map [%d] = %.9g (0x%08x) from a non-finite input, want NaN",
                       c, (double)g, (unsigned)fbits(g));
            else if (!isnan(g) && !(g >= 0.0f && g <= 1.0f))
                report(rc, i, "sphere map [%d] = %.9g outside [0,1]", c, (double)g);
            else if (isnan(g) && cls != IC_HARD)
                report(rc, i, "sphere map [%d] is NaN for a finite, ordinary vertex", c);
        }
        if (sc == 0x3 && nans == 1)
            report(rc, i, "sphere map: one of (s, t) is NaN, the other not");
        /* exact singular points: identity matrices, non-local viewer, an axis normal */
        if ((m->flags & IC_F_IDENTITY) && m->st.api == TG_API_D3D && !m->reads_pos &&
            cls == IC_HARD && want[0] == 0.5 && want[1] == 0.5 && !bad &&
            is_axis_value(d->f[IC_NX][i]) && is_axis_value(d->f[IC_NY][i]) &&
            is_axis_value(d->f[IC_NZ][i]) && (got[0] != 0.5f || got[1] != 0.5f))
            report(rc, i, "singular point gives (%.9g, %.9g), want (0.5, 0.5)", (double)got[0],
                   (double)got[1]);
    }

    if (m->normalized && !ic_reads_nonfinite(m, d, i) && normal_inputs_max(m, d, i) <= 1e20) {
        double l2 = 0.0;
        int fin = 1;
        for (int c = 0; c < 3; c++) {
            fin &= isfinite(got[c]) != 0;
            l2 += (double)got[c] * (double)got[c];
        }
        if (!fin)
            report(rc, i, "normalized normal not finite (%.9g, %.9g, %.9g)", (double)got[0],
                   (double)got[1], (double)got[2]);
        else if (l2 != 0.0 && !(fabs(sqrt(l2) - 1.0) <= g_len_bound[rc->tier]))
            report(rc, i, "normalized normal has length %.9g", sqrt(l2));
    }
}

/* Does the mode read the input texcoord? */
static int reads_tex(const ic_mode *m)
{
    if (m->st.api == TG_API_D3D)
        return m->st.stage[0].texcoord_index == TG_TCI_PASSTHRU;
    for (int c = 0; c < 4; c++)
        if (m->st.stage[0].gl_texgen[c] == TG_GL_NONE)
            return 1;
    return 0;
}

/* The NaN sources among the inputs vertex i reads: NaN, +-Inf, and magnitudes of 1e18 or more,
 * whose products overflow to Inf on the way. */
static int nan_sources(const ic_mode *m, const ic_data *d, size_t i)
{
    int k = 0;
    for (int j = 0; j < 3; j++) {
        k += m->reads_pos && !(fabsf(d->f[IC_X + j][i]) < 1e18f);
        k += m->reads_nrm && !(fabsf(d->f[IC_NX + j][i]) < 1e18f);
    }
    for (int j = 0; j < m->nweights; j++)
        k += !(fabsf(d->f[IC_W0 + j][i]) < 1e18f);
    if (reads_tex(m))
        for (uint32_t j = 0; j < m->tex_count; j++)
            k += !(fabsf(d->f[IC_T0 + j][i]) < 1e18f);
    return k;
}

/* Exact tier: output `what` of vertex i must have the scalar reference's bits. */
static void compare_bits(run_ctx *rc, size_t i, const char *what, float got, float want,
                         int *reported)
{
    uint32_t gb = fbits(got), wb = fbits(want);
    if (gb == wb)
        return;
    int nan_only = isnan(got) && isnan(want);
    if (nan_only) {
        int k = nan_sources(rc->m, &rc->md->d, i);
        if (!rc->nan_only++ || k < rc->nan_only_min_special)
            rc->nan_only_min_special = k;
        if (!TI_NAN_PAYLOAD_STRICT)
            return;
    }
    if (*reported)
        return;
    *reported = 1;
    report(rc, i, "%s not bit-identical to scalar: scalar 0x%08x (%.9g), %s 0x%08x (%.9g)%s", what,
           (unsigned)wb, (double)want, tg_isa_name(rc->isa), (unsigned)gb, (double)got,
           nan_only ? " [NaN payload/sign only]" : "");
}

/* ---------------------------------------------------------------------------------------------
 * plans and runs
 */

static tg_plan *make_plan(const ic_mode *m, tg_tier tier, tg_isa isa)
{
    tg_state st = m->st;
    st.tier = tier;
    tg_plan *p = NULL;
    tg_status s = tg_plan_create(&st, &p);
    if (s != TG_OK)
        fail_msg("mode %s tier %s: tg_plan_create: %s", m->name, ic_tier_name(tier),
                 tg_status_str(s));
    s = tg_plan_set_isa(p, isa);
    if (s != TG_OK)
        fail_msg("tg_plan_set_isa(%s): %s", tg_isa_name(isa), tg_status_str(s));
    assert_int_equal(tg_plan_isa(p), isa);
    assert_int_equal(tg_plan_tier(p), tier);
    return p;
}

static void check_status(run_ctx *rc, tg_status s, uint64_t dirty)
{
    if (s != TG_OK)
        report(rc, (size_t)-1, "run returned %s", tg_status_str(s));
    if (dirty)
        report(rc, (size_t)-1,
               "upper AVX state dirty after the run (XINUSE bits 0x%llx): a "
               "missing VZEROUPPER",
               (unsigned long long)dirty);
}

static void set_case(const run_ctx *rc, const char *what)
{
    snprintf(g_case, sizeof g_case, "%s isa=%s tier=%s mode=\"%s\" n=%zu flags=0x%x %s", rc->path,
             tg_isa_name(rc->isa), ic_tier_name(rc->tier), rc->m->name, rc->n, (unsigned)rc->flags,
             what);
}

/* One SoA run of n vertices on guard set g; compares with the scalar reference (exact) or the
 * oracle and contracts (every tier). */
static void soa_run(run_ctx *rc, tg_plan *plan, tg_plan *ref, gset *g, float *refbuf[4])
{
    const ic_mode *m = rc->m;
    const ic_data *d = &rc->md->d;
    size_t n = rc->n;
    for (int k = 0; k < 13; k++)
        memcpy(g->in[k], d->f[k], n * sizeof(float));
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = g->in[IC_X], in.y = g->in[IC_Y], in.z = g->in[IC_Z];
    in.nx = g->in[IC_NX], in.ny = g->in[IC_NY], in.nz = g->in[IC_NZ];
    for (int k = 0; k < 3; k++)
        in.weight[k] = g->in[IC_W0 + k];
    for (int k = 0; k < 4; k++)
        in.texcoord[0][k] = g->in[IC_T0 + k];
    in.texcoord_size[0] = m->tex_count;
    tg_soa_out out;
    memset(&out, 0, sizeof out);
    out.count = m->ncomp;
    out.flags = rc->flags;
    for (uint32_t c = 0; c < 4; c++) {
        fill_canary(g->obuf[c], n + PAD);
        if (c < m->ncomp)
            out.c[c] = g->out[c];
    }
    set_case(rc, g->at_end ? "(soa, guard pages after)" : "(soa, guard pages before)");
    xu_before();
    tg_status s = tg_run_soa(plan, &in, &out, n);
    uint64_t dirty = xu_after();
    check_status(rc, s, dirty);

    for (uint32_t c = 0; c < 4; c++)
        for (size_t j = 0; j < PAD; j++)
            if (!is_canary(&g->canary_at[c][j])) {
                report(rc, (size_t)-1, "output %u: canary %s the outputs overwritten at %zu", c,
                       g->at_end ? "before" : "after", j);
                break;
            }

    if (rc->tier == TG_TIER_EXACT) {
        for (uint32_t c = 0; c < m->ncomp; c++)
            fill_canary(refbuf[c], n);
        tg_soa_out ro = out;
        for (uint32_t c = 0; c < m->ncomp; c++)
            ro.c[c] = refbuf[c];
        set_case(rc, "(soa, scalar reference)");
        s = tg_run_soa(ref, &in, &ro, n);
        assert_int_equal(s, TG_OK);
        for (uint32_t c = 0; c < m->ncomp; c++) {
            if (memcmp(out.c[c], refbuf[c], n * sizeof(float)) == 0)
                continue;
            char what[32];
            snprintf(what, sizeof what, "component %u", (unsigned)c);
            int reported = 0;
            for (size_t i = 0; i < n; i++)
                compare_bits(rc, i, what, out.c[c][i], refbuf[c][i], &reported);
        }
    }
    float got[4];
    for (size_t i = 0; i < n; i++) {
        for (uint32_t c = 0; c < m->ncomp; c++)
            memcpy(&got[c], &out.c[c][i], sizeof(float));
        check_vertex(rc, i, got);
    }
}

/* AoS layout: 13 input floats per vertex (position, normal, 3 weights, 4 texcoords); outputs
 * ncomp floats plus one canary slot, first (variant 0: the buffer ends at a guard page) or last
 * (variant 1: it starts at one). */
#define AOS_IN 13

typedef struct aos_bufs {
    float *in;     /* n * AOS_IN floats, ending at a guard page */
    float *out[5]; /* per ncomp: n * (ncomp + 1) floats against a guard page */
} aos_bufs;

static aos_bufs g_aos[NCOUNTS];
static float g_aos_ref[NMAX * 5];

static void aos_run(run_ctx *rc, tg_plan *plan, tg_plan *ref, size_t ci)
{
    const ic_mode *m = rc->m;
    const ic_data *d = &rc->md->d;
    size_t n = rc->n;
    size_t os = m->ncomp + 1;
    int variant = (int)(ci & 1);
    if (!g_aos[ci].in)
        g_aos[ci].in = tu_guard_alloc_end(n * AOS_IN);
    if (!g_aos[ci].out[m->ncomp])
        g_aos[ci].out[m->ncomp] =
            variant == 0 ? tu_guard_alloc_end(n * os) : tu_guard_alloc_start(n * os);
    float *ib = g_aos[ci].in, *ob = g_aos[ci].out[m->ncomp], *rb = g_aos_ref;
    assert_non_null(ib);
    assert_non_null(ob);
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < AOS_IN; k++)
            ib[i * AOS_IN + (size_t)k] = d->f[k][i];
    tg_aos_in in;
    memset(&in, 0, sizeof in);
    in.position = (tg_aos_stream){ib, 0, AOS_IN * sizeof(float)};
    in.normal = (tg_aos_stream){ib, 3 * sizeof(float), AOS_IN * sizeof(float)};
    in.weights = (tg_aos_stream){ib, 6 * sizeof(float), AOS_IN * sizeof(float)};
    in.weight_count = 3;
    in.texcoord[0] = (tg_aos_stream){ib, 9 * sizeof(float), AOS_IN * sizeof(float)};
    in.texcoord_size[0] = m->tex_count;
    size_t off = variant == 0 ? 1 : 0, can = variant == 0 ? 0 : m->ncomp;
    tg_aos_out out = {ob, off * sizeof(float), os * sizeof(float), m->ncomp, rc->flags};
    fill_canary(ob, n * os);
    set_case(rc, variant ? "(aos, guard page before)" : "(aos, guard page after)");
    xu_before();
    tg_status s = tg_run_aos(plan, &in, &out, n);
    uint64_t dirty = xu_after();
    check_status(rc, s, dirty);
    for (size_t i = 0; i < n; i++)
        if (!is_canary(&ob[i * os + can])) {
            report(rc, i, "aos: canary slot of vertex %zu overwritten", i);
            break;
        }
    if (rc->tier == TG_TIER_EXACT) {
        fill_canary(rb, n * os);
        tg_aos_out ro = out;
        ro.base = rb;
        set_case(rc, "(aos, scalar reference)");
        s = tg_run_aos(ref, &in, &ro, n);
        assert_int_equal(s, TG_OK);
        if (memcmp(ob, rb, n * os * sizeof(float)) != 0) {
            int reported = 0;
            for (size_t j = 0; j < n * os; j++) {
                char what[32];
                snprintf(what, sizeof what, "aos slot %zu", j % os);
                compare_bits(rc, j / os, what, ob[j], rb[j], &reported);
            }
        }
    }
    for (size_t i = 0; i < n; i++)
        check_vertex(rc, i, &ob[i * os + off]);
}

/* Runs vertex i alone (n = 1) on the plan and on the scalar reference; if they differ, prints
 * it as the minimal failing case and returns 1. */
static int minimal_case(run_ctx *rc, tg_plan *plan, tg_plan *ref, size_t i)
{
    const ic_data *d = &rc->md->d;
    tg_soa_in in;
    ic_soa_in(rc->m, d, i, &in);
    float o[4], r[4];
    fill_canary(o, 4);
    fill_canary(r, 4);
    tg_soa_out out = {{&o[0], &o[1], &o[2], &o[3]}, rc->m->ncomp, 0};
    tg_soa_out ro = {{&r[0], &r[1], &r[2], &r[3]}, rc->m->ncomp, 0};
    if (tg_run_soa(plan, &in, &out, 1) != TG_OK || tg_run_soa(ref, &in, &ro, 1) != TG_OK)
        return 0;
    if (memcmp(o, r, rc->m->ncomp * sizeof(float)) == 0)
        return 0;
    fprintf(stderr, "    minimal case: mode \"%s\" isa %s tier exact, n = 1, vertex %zu:\n",
            rc->m->name, tg_isa_name(rc->isa), i);
    print_inputs(d, i);
    fprintf(stderr, "    outputs:");
    for (uint32_t c = 0; c < rc->m->ncomp; c++)
        fprintf(stderr, " [%u] %s 0x%08x scalar 0x%08x (oracle %.9g)", c, tg_isa_name(rc->isa),
                (unsigned)fbits(o[c]), (unsigned)fbits(r[c]), rc->md->want[i][c]);
    fprintf(stderr, "\n");
    return 1;
}

/* ---------------------------------------------------------------------------------------------
 * the per-ISA kernel tests
 */

static int isa_skip(tg_isa isa)
{
    if (tg_isa_supported(isa))
        return 0;
    fprintf(stderr, "isa %s: skipped (CPU lacks it)\n", tg_isa_name(isa));
    return 1;
}

static void run_kernels(tg_isa isa, int aos)
{
    const char *path = aos ? "aos" : "soa";
    if (isa == TG_ISA_AVX2 || isa == TG_ISA_AVX512)
        xu_setup(isa);
    else
        g_xu_state = XU_UNKNOWN;
    faults_install();
    float *refbuf[4];
    for (int c = 0; c < 4; c++) {
        refbuf[c] = malloc(NMAX * sizeof(float));
        assert_non_null(refbuf[c]);
    }
    unsigned long failures = 0, runs = 0, nan_only = 0;
    int nan_min = 99;
    double maxe[3] = {0, 0, 0};
    for (size_t mi = 0; mi < g_modes.count; mi++) {
        const ic_mode *m = &g_modes.m[mi];
        mode_data md;
        mode_data_get(m, mi, &md); /* reseeded: every ISA sees the same data */
        for (int t = 0; t < 3; t++) {
            tg_tier tier = (tg_tier)t;
            tg_plan *plan = make_plan(m, tier, isa);
            tg_plan *ref = make_plan(m, TG_TIER_EXACT, TG_ISA_SCALAR);
            run_ctx rc;
            memset(&rc, 0, sizeof rc);
            rc.m = m, rc.md = &md, rc.tier = tier, rc.isa = isa, rc.path = path;
            for (size_t ci = 0; ci < NCOUNTS; ci++) {
                rc.n = g_counts[ci];
                if (aos) {
                    rc.flags = g_out_flags[(ci / 2) % 4];
                    aos_run(&rc, plan, ref, ci);
                    runs++;
                } else {
                    for (int e = 0; e < 2; e++) {
                        rc.flags = g_out_flags[(ci + (size_t)e) % 4];
                        soa_run(&rc, plan, ref, &g_sets[ci][e], refbuf);
                        runs++;
                    }
                }
            }
            if (rc.failures && tier == TG_TIER_EXACT) {
                /* the smallest reproduction: the first vertex that differs alone (n = 1) */
                size_t i = 0;
                while (i < NMAX && !minimal_case(&rc, plan, ref, i))
                    i++;
                if (i == NMAX)
                    fprintf(stderr, "    no vertex differs when run alone (n = 1): the "
                                    "difference depends on n or on the vertex's lane\n");
            }
            failures += rc.failures;
            if (rc.nan_only) {
                nan_only += rc.nan_only;
                if (rc.nan_only_min_special < nan_min)
                    nan_min = rc.nan_only_min_special;
            }
            for (int k = 0; k < 3; k++)
                maxe[k] = fmax(maxe[k], rc.max_err[k]);
            tg_plan_destroy(plan);
            tg_plan_destroy(ref);
        }
    }
    for (int c = 0; c < 4; c++)
        free(refbuf[c]);
    faults_restore();
    fprintf(stderr,
            "isa %s: %s: %zu modes x 3 tiers x %zu counts: %lu runs, %lu failures; max scaled "
            "error vs oracle: exact %.2e fast %.2e approx %.2e (bounds %.1e %.1e %.1e)\n",
            tg_isa_name(isa), path, g_modes.count, NCOUNTS, runs, failures, maxe[0], maxe[1],
            maxe[2], g_bound[0][isa], g_bound[1][isa], g_bound[2][isa]);
    if (nan_only)
        fprintf(stderr,
                "isa %s: %s: %lu exact-tier outputs differ from scalar only in the payload or "
                "sign of a NaN (%s); each such vertex read at least %d NaN sources (NaN, Inf, "
                "|x| >= 1e18)\n",
                tg_isa_name(isa), path, nan_only,
                TI_NAN_PAYLOAD_STRICT ? "counted as failures" : "tolerated", nan_min);
    assert_int_equal(failures, 0);
}

static void test_soa(void **state)
{
    tg_isa isa = *(const tg_isa *)*state;
    if (isa_skip(isa))
        skip();
    run_kernels(isa, 0);
}

static void test_aos(void **state)
{
    tg_isa isa = *(const tg_isa *)*state;
    if (isa_skip(isa))
        skip();
    run_kernels(isa, 1);
}

/* ---------------------------------------------------------------------------------------------
 * the fused sphere-map kernel at its vector boundaries
 *
 * fused_sphere (src/x86/stages_body.h) runs calls of 2 or more vectors software-pipelined: the
 * lean core (transforms, normalization, R', q, the lanes in the lean range) of vector i + 1 is
 * computed before vector i is finished (sphere_finish_at), the last full vector is finished
 * after the loop and the partial tail goes through sphere_soa_vec; a vector with any lane
 * outside the lean range (|P|^2 outside (2^-40, 2^40), q outside (2^-100, 2^100), NaN) is
 * recomputed from its inputs by sphere_redo. The runs above make one vertex in five hard, so
 * that most vectors there are redone; here every vertex is ordinary (lean) except outliers
 * placed exactly where the loop's bookkeeping changes: the first and last lane of the first
 * vector, the first lane of the second (the first core computed inside the loop), the last
 * lane of the last vector finished inside the loop, the first and last lane of the vector
 * finished after it, and the first and last lane of the tail; none, each alone, and all at
 * once. Counts around two and three vectors of the ISA's width (2W-1 takes the small-call
 * path), 32, 33, 47, 48, 100 and 1000, over every mode that takes the fused sphere kernel
 * (GL sphere map and both D3D formulas, local viewer; none / normalize / rescale; identity
 * matrices, where a zero-length P and the exact singular direction q = 0 are reachable).
 * Outliers: |P| ~ 2^24 (> 2^20), |P| ~ 7e19 (|P|^2 overflows), NaN normal, infinite position,
 * and with identity matrices |P| ~ 4e-7 (< 2^-20) and R exactly at the singular direction.
 * Exact tier: bitwise against the scalar reference (NaN against NaN); every tier: the oracle
 * bound and the contracts of check_vertex. Outputs end at a guard page with canaries before.
 */
#define SB_NMAX 1000
#define SB_MAXB 8

enum { SB_HUGE, SB_OVERFLOW, SB_NAN_NORMAL, SB_INF_POSITION, SB_TINY, SB_SINGULAR };

/* Makes vertex i an outlier of the given kind (kinds 4 and 5 need identity matrices). */
static void sb_outlier(const ic_mode *m, ic_data *d, size_t i, int kind)
{
    float sg = (i & 1) ? -1.0f : 1.0f;
    switch (kind) {
    case SB_HUGE:
        d->f[IC_X][i] = sg * 0.6f * 0x1p24f, d->f[IC_Y][i] = -0.5f * 0x1p24f;
        d->f[IC_Z][i] = sg * 0.7f * 0x1p24f;
        break;
    case SB_OVERFLOW:
        d->f[IC_X][i] = 4e19f, d->f[IC_Y][i] = sg * -4e19f, d->f[IC_Z][i] = 4e19f;
        break;
    case SB_NAN_NORMAL:
        d->f[IC_NX + (int)(i % 3)][i] = NAN;
        break;
    case SB_INF_POSITION:
        d->f[IC_X + (int)(i % 3)][i] = sg * INFINITY;
        break;
    case SB_TINY:
        d->f[IC_X][i] = 1e-7f, d->f[IC_Y][i] = sg * -2e-7f, d->f[IC_Z][i] = 3e-7f;
        break;
    default: /* P = the singular direction, N perpendicular: R' = P, c = 0, q = 0 */
        d->f[IC_X][i] = 0.0f, d->f[IC_Y][i] = 0.0f, d->f[IC_Z][i] = (float)ic_singular_z(m);
        d->f[IC_NX][i] = 1.0f, d->f[IC_NY][i] = 0.0f, d->f[IC_NZ][i] = 0.0f;
        break;
    }
    /* the finite kinds are outside the lean range by a margin (double camera-space |P|^2) */
    if (kind == SB_HUGE || kind == SB_OVERFLOW || kind == SB_TINY) {
        /* (SB_OVERFLOW: |P|^2 > 2^130 in double: the float sum of squares overflows) */
        double p[3] = {(double)d->f[IC_X][i], (double)d->f[IC_Y][i], (double)d->f[IC_Z][i]}, P[4];
        ic_camera_pos(&m->st, p, P);
        double l2 = P[0] * P[0] + P[1] * P[1] + P[2] * P[2];
        if (kind == SB_TINY ? !(l2 < 0x1p-42) : !(l2 > (kind == SB_OVERFLOW ? 0x1p130 : 0x1p42)))
            fail_msg("mode %s: outlier kind %d at %zu has |P|^2 = %g, inside the lean range",
                     m->name, kind, i, l2);
    }
}

/* The lanes of n where fused_sphere's bookkeeping changes, for vectors of w lanes (sorted,
 * without repeats). */
static size_t sb_boundaries(size_t n, size_t w, size_t b[SB_MAXB])
{
    size_t f = n / w, k = 0;
    size_t c[SB_MAXB] = {0, w - 1, w, (f - 1) * w - 1, (f - 1) * w, f * w - 1, f * w, n - 1};
    size_t nc = n % w ? 8 : 6;
    if (f < 2) { /* the small-call path: first and last lane of each vector */
        size_t s[4] = {0, w - 1, w, n - 1};
        memcpy(c, s, sizeof s);
        nc = 4;
    }
    for (size_t j = 0; j < nc; j++) {
        if (c[j] >= n || (k && c[j] <= b[k - 1]))
            continue;
        b[k++] = c[j];
    }
    return k;
}

static void test_sphere_boundaries(void **state)
{
    tg_isa isa = *(const tg_isa *)*state;
    if (isa_skip(isa))
        skip();
    const size_t w = (size_t)4 << (isa - TG_ISA_SSE2); /* lanes: sse2 4, avx2 8, avx512 16 */
    if (isa == TG_ISA_AVX2 || isa == TG_ISA_AVX512)
        xu_setup(isa);
    else
        g_xu_state = XU_UNKNOWN;
    faults_install();

    /* the modes that take the fused sphere kernel */
    const ic_mode *modes[IC_MAX_MODES];
    size_t nm = 0;
    for (size_t mi = 0; mi < g_modes.count; mi++) {
        const ic_mode *m = &g_modes.m[mi];
        /* (GL with R, Q from a texcoord runs the general program instead) */
        if (m->sphere <= 0 || (m->st.api == TG_API_GL && m->tex_count > 2 && m->ncomp > 2))
            continue;
        tg_plan *p = make_plan(m, TG_TIER_EXACT, isa);
        if (strstr(tg_plan_explain(p), "fused sphere-map kernel"))
            modes[nm++] = m;
        tg_plan_destroy(p);
    }
    fprintf(stderr,
            "isa %s: sphere boundaries: %zu modes take the fused sphere kernel:", tg_isa_name(isa),
            nm);
    for (size_t k = 0; k < nm; k++)
        fprintf(stderr, "%s \"%s\"", k ? "," : "", modes[k]->name);
    fprintf(stderr, "\n");
    assert_true(nm >= 8);

    size_t counts[16], nc = 0;
    const size_t cand[] = {2 * w - 1, 2 * w, 2 * w + 1, 3 * w - 1, 3 * w, 3 * w + 1, 4 * w - 1,
                           32,        33,    47,        48,        100,   1000};
    for (size_t j = 0; j < sizeof cand / sizeof cand[0]; j++) {
        int dup = 0;
        for (size_t k = 0; k < nc; k++)
            dup |= counts[k] == cand[j];
        if (!dup)
            counts[nc++] = cand[j];
    }

    float *refbuf[4];
    for (int c = 0; c < 4; c++) {
        refbuf[c] = malloc(SB_NMAX * sizeof(float));
        assert_non_null(refbuf[c]);
    }
    ic_data work;
    ic_data_alloc(&work, SB_NMAX);
    double(*want)[4] = calloc(SB_NMAX, sizeof *want);
    assert_non_null(want);
    unsigned long failures = 0, runs = 0, outliers = 0;
    for (size_t k = 0; k < nm; k++) {
        const ic_mode *m = modes[k];
        ic_data base;
        ic_generate(m, tu_seed() ^ 0x5B0DA7 ^ (uint64_t)k, SB_NMAX, 0, 0, &base);
        double(*bwant)[4] = calloc(SB_NMAX, sizeof *bwant);
        assert_non_null(bwant);
        for (size_t i = 0; i < SB_NMAX; i++) {
            oracle_vertex v;
            ic_oracle_vertex(m, &base, i, (double)canary(), &v);
            if (oracle_eval(&m->st, &v, bwant[i]) != 0)
                fail_msg("oracle rejects mode %s", m->name);
        }
        const int nkinds = (m->flags & IC_F_IDENTITY) ? 6 : 4;
        tg_plan *ref = make_plan(m, TG_TIER_EXACT, TG_ISA_SCALAR);
        for (int t = 0; t < 3; t++) {
            tg_tier tier = (tg_tier)t;
            tg_plan *plan = make_plan(m, tier, isa);
            mode_data md = {work, want};
            run_ctx rc;
            memset(&rc, 0, sizeof rc);
            rc.m = m, rc.md = &md, rc.tier = tier, rc.isa = isa, rc.path = "soa sphere-boundaries";
            for (size_t ci = 0; ci < nc; ci++) {
                const size_t n = counts[ci];
                size_t b[SB_MAXB];
                const size_t nb = sb_boundaries(n, w, b);
                float *in[13], *obuf[4];
                for (int f = 0; f < 13; f++) {
                    in[f] = tu_guard_alloc_end(n);
                    assert_non_null(in[f]);
                }
                for (int c = 0; c < 4; c++) {
                    obuf[c] = tu_guard_alloc_end(n + PAD);
                    assert_non_null(obuf[c]);
                }
                /* pattern 0: none; 1: all boundary lanes; 2 + j: boundary lane j alone */
                for (size_t pat = 0; pat < 2 + nb; pat++) {
                    for (int f = 0; f < 13; f++)
                        memcpy(work.f[f], base.f[f], n * sizeof(float));
                    memcpy(work.cls, base.cls, n);
                    memcpy(want, bwant, n * sizeof *want);
                    for (size_t j = 0; j < nb; j++) {
                        if (pat == 0 || (pat >= 2 && pat - 2 != j))
                            continue;
                        size_t i = b[j];
                        sb_outlier(m, &work, i, (int)((j + pat + (size_t)t) % (size_t)nkinds));
                        oracle_vertex v;
                        ic_oracle_vertex(m, &work, i, (double)canary(), &v);
                        assert_int_equal(oracle_eval(&m->st, &v, want[i]), 0);
                        work.cls[i] = ic_reads_nonfinite(m, &work, i)                 ? IC_HARD
                                      : ic_sphere_dist(m, &work, i) < IC_NEAR_DIST ? IC_NEAR
                                                                                   : IC_ORDINARY;
                        outliers++;
                    }
                    rc.n = n;
                    rc.flags = g_out_flags[pat % 4];
                    for (int f = 0; f < 13; f++)
                        memcpy(in[f], work.f[f], n * sizeof(float));
                    tg_soa_in si;
                    memset(&si, 0, sizeof si);
                    si.x = in[IC_X], si.y = in[IC_Y], si.z = in[IC_Z];
                    si.nx = in[IC_NX], si.ny = in[IC_NY], si.nz = in[IC_NZ];
                    for (int f = 0; f < 3; f++)
                        si.weight[f] = in[IC_W0 + f];
                    for (int f = 0; f < 4; f++)
                        si.texcoord[0][f] = in[IC_T0 + f];
                    si.texcoord_size[0] = m->tex_count;
                    tg_soa_out out;
                    memset(&out, 0, sizeof out);
                    out.count = m->ncomp;
                    out.flags = rc.flags;
                    for (uint32_t c = 0; c < 4; c++) {
                        fill_canary(obuf[c], n + PAD);
                        if (c < m->ncomp)
                            out.c[c] = obuf[c] + PAD;
                    }
                    char what[64];
                    snprintf(what, sizeof what, "(pattern %zu of %zu)", pat, 2 + nb);
                    set_case(&rc, what);
                    xu_before();
                    tg_status s = tg_run_soa(plan, &si, &out, n);
                    uint64_t dirty = xu_after();
                    check_status(&rc, s, dirty);
                    runs++;
                    for (uint32_t c = 0; c < 4; c++)
                        for (size_t j = 0; j < PAD; j++)
                            if (!is_canary(&obuf[c][j])) {
                                report(&rc, (size_t)-1,
                                       "output %u: canary before the outputs overwritten at %zu", c,
                                       j);
                                break;
                            }
                    if (tier == TG_TIER_EXACT) {
                        tg_soa_out ro = out;
                        for (uint32_t c = 0; c < m->ncomp; c++) {
                            fill_canary(refbuf[c], n);
                            ro.c[c] = refbuf[c];
                        }
                        ro.flags = 0;
                        assert_int_equal(tg_run_soa(ref, &si, &ro, n), TG_OK);
                        for (uint32_t c = 0; c < m->ncomp; c++) {
                            char cw[32];
                            snprintf(cw, sizeof cw, "component %u", (unsigned)c);
                            int reported = 0;
                            for (size_t i = 0; i < n; i++) {
                                float g = out.c[c][i], r = refbuf[c][i];
                                if (isnan(g) && isnan(r))
                                    continue; /* NaN against NaN */
                                compare_bits(&rc, i, cw, g, r, &reported);
                            }
                        }
                    }
                    for (size_t i = 0; i < n; i++) {
                        float got[4];
                        for (uint32_t c = 0; c < m->ncomp; c++)
                            memcpy(&got[c], &out.c[c][i], sizeof(float));
                        check_vertex(&rc, i, got);
                    }
                }
                for (int f = 0; f < 13; f++)
                    tu_guard_free(in[f]);
                for (int c = 0; c < 4; c++)
                    tu_guard_free(obuf[c]);
            }
            failures += rc.failures;
            tg_plan_destroy(plan);
        }
        tg_plan_destroy(ref);
        free(bwant);
        ic_data_free(&base);
    }
    ic_data_free(&work);
    free(want);
    for (int c = 0; c < 4; c++)
        free(refbuf[c]);
    faults_restore();
    fprintf(stderr,
            "isa %s: sphere boundaries: %zu modes x 3 tiers x %zu counts: %lu runs (%lu "
            "outliers), %lu failures\n",
            tg_isa_name(isa), nm, nc, runs, outliers, failures);
    assert_int_equal(failures, 0);
}

/* ---------------------------------------------------------------------------------------------
 * the ISA cap and tg_plan_set_isa
 */

static int parse_isa_name(const char *s, tg_isa *out)
{
    static const char *const names[] = {"scalar", "sse2", "avx2", "avx512"};
    for (int i = 0; i < 4; i++)
        if (strcmp(s, names[i]) == 0) {
            *out = (tg_isa)i;
            return 1;
        }
    return 0;
}

/* Runs first, before any tg_isa_set_cap: the cap read from TEXGEN_ISA. */
static void test_env_cap(void **state)
{
    (void)state;
    tg_isa best = tg_isa_best(), active = tg_isa_active();
    assert_true(tg_isa_supported(TG_ISA_SCALAR));
    assert_true(tg_isa_supported(best));
    for (int i = 0; i <= TG_ISA_AVX512; i++) {
        int sup = tg_isa_supported((tg_isa)i);
        fprintf(stderr, "isa %s: %s\n", tg_isa_name((tg_isa)i),
                sup ? "supported" : "not supported");
        assert_int_equal(sup, i <= (int)best); /* the ISAs nest: each needs the one below */
    }
    assert_false(tg_isa_supported((tg_isa)4));
    const char *e = getenv("TEXGEN_ISA");
    tg_isa cap;
    if (e && parse_isa_name(e, &cap)) {
        tg_isa want = cap < best ? cap : best;
        fprintf(stderr, "TEXGEN_ISA=%s: best %s, active %s\n", e, tg_isa_name(best),
                tg_isa_name(active));
        assert_int_equal(tg_isa_cap(), cap);
        assert_true(active <= cap);
        assert_int_equal(active, want);
    } else {
        if (e)
            fprintf(stderr, "TEXGEN_ISA=\"%s\" (not an ISA name): no cap; best %s, active %s\n", e,
                    tg_isa_name(best), tg_isa_name(active));
        else
            fprintf(stderr, "TEXGEN_ISA unset: no cap; best %s, active %s\n", tg_isa_name(best),
                    tg_isa_name(active));
        assert_int_equal(active, best);
    }
    /* an unforced plan runs on the active ISA */
    tg_state st;
    tg_state_init_d3d(&st);
    tg_plan *p;
    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
    assert_int_equal(tg_plan_isa(p), active);
    tg_plan_destroy(p);
}

/* the mode used for dispatch checks: approx tier, where ISAs differ in their estimates */
static const ic_mode *dispatch_mode(void)
{
    for (size_t i = 0; i < g_modes.count; i++)
        if (strcmp(g_modes.m[i].name, "d3d spheremap-lh local normalize") == 0)
            return &g_modes.m[i];
    return &g_modes.m[0];
}

static void run_small(tg_plan *p, const ic_mode *m, const ic_data *d, float out[4][64])
{
    tg_soa_in in;
    ic_soa_in(m, d, 0, &in);
    tg_soa_out o = {{out[0], out[1], out[2], out[3]}, m->ncomp, 0};
    assert_int_equal(tg_run_soa(p, &in, &o, 64), TG_OK);
}

static void test_isa_cap(void **state)
{
    (void)state;
    tg_isa orig = tg_isa_cap(), best = tg_isa_best();
    const ic_mode *m = dispatch_mode();
    ic_data d;
    ic_generate(m, tu_seed() ^ 0xCAB, 64, 0, 0, &d);
    tg_state st = m->st;
    st.tier = TG_TIER_APPROX;
    for (int i = 0; i <= TG_ISA_AVX512; i++) {
        tg_isa cap = (tg_isa)i;
        assert_int_equal(tg_isa_set_cap(cap), TG_OK);
        assert_int_equal(tg_isa_cap(), cap);
        tg_isa want = cap < best ? cap : best; /* cumulative: "at most cap" */
        fprintf(stderr, "cap %s on a CPU whose best is %s: active %s\n", tg_isa_name(cap),
                tg_isa_name(best), tg_isa_name(tg_isa_active()));
        assert_int_equal(tg_isa_active(), want);
        /* an unforced plan follows the cap, and computes what a plan forced there computes */
        tg_plan *p, *f;
        assert_int_equal(tg_plan_create(&st, &p), TG_OK);
        assert_int_equal(tg_plan_create(&st, &f), TG_OK);
        assert_int_equal(tg_plan_isa(p), want);
        assert_int_equal(tg_plan_set_isa(f, want), TG_OK);
        float a[4][64], b[4][64];
        run_small(p, m, &d, a);
        run_small(f, m, &d, b);
        assert_memory_equal(a, b, m->ncomp * sizeof a[0]);
        /* a forced plan ignores the cap */
        assert_int_equal(tg_plan_set_isa(f, best), TG_OK);
        assert_int_equal(tg_plan_isa(f), best);
        tg_plan_destroy(p);
        tg_plan_destroy(f);
    }
    /* the three cases by name */
    assert_int_equal(tg_isa_set_cap(TG_ISA_SCALAR), TG_OK);
    assert_int_equal(tg_isa_active(), TG_ISA_SCALAR);
    assert_int_equal(tg_isa_set_cap(TG_ISA_AVX512), TG_OK); /* above or at the CPU: best */
    assert_int_equal(tg_isa_active(), best);
    if (tg_isa_supported(TG_ISA_AVX512)) {
        assert_int_equal(tg_isa_set_cap(TG_ISA_AVX2), TG_OK);
        assert_int_equal(tg_isa_active(), TG_ISA_AVX2);
    } else {
        fprintf(stderr, "cap avx2 on an avx512 CPU: skipped (CPU lacks avx512)\n");
    }
    /* invalid caps are refused and change nothing */
    assert_int_equal(tg_isa_set_cap(TG_ISA_SSE2), TG_OK);
    assert_int_equal(tg_isa_set_cap((tg_isa)4), TG_ERR_ENUM);
    assert_int_equal(tg_isa_set_cap((tg_isa)-1), TG_ERR_ENUM);
    assert_int_equal(tg_isa_set_cap((tg_isa)0x7FFFFFFF), TG_ERR_ENUM);
    assert_int_equal(tg_isa_cap(), TG_ISA_SSE2);
    assert_int_equal(tg_isa_set_cap(orig), TG_OK);
    assert_int_equal(tg_isa_cap(), orig);
    ic_data_free(&d);
}

static void test_plan_set_isa(void **state)
{
    (void)state;
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    tg_plan *p;
    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
    tg_isa last = tg_plan_isa(p);
    for (int i = 0; i <= TG_ISA_AVX512; i++) {
        tg_status s = tg_plan_set_isa(p, (tg_isa)i);
        if (tg_isa_supported((tg_isa)i)) {
            assert_int_equal(s, TG_OK);
            last = (tg_isa)i;
        } else {
            fprintf(stderr, "tg_plan_set_isa(%s): %s (CPU lacks it)\n", tg_isa_name((tg_isa)i),
                    tg_status_str(s));
            assert_int_equal(s, TG_ERR_UNSUPPORTED);
        }
        assert_int_equal(tg_plan_isa(p), last); /* unchanged on refusal */
    }
    static const int bad[] = {4, 5, 100, -1, 0x7FFFFFFF};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(tg_plan_set_isa(p, (tg_isa)bad[i]), TG_ERR_ENUM);
        assert_int_equal(tg_plan_isa(p), last);
    }
    assert_int_equal(tg_plan_set_isa(NULL, TG_ISA_SCALAR), TG_ERR_NULL);
    assert_string_equal(tg_isa_name((tg_isa)4), "unknown");
    tg_plan_destroy(p);
}

/* ---------------------------------------------------------------------------------------------
 */

static int group_setup(void **state)
{
    (void)state;
    ic_build(&g_modes, tu_seed());
    for (size_t ci = 0; ci < NCOUNTS; ci++)
        for (int e = 0; e < 2; e++)
            gset_alloc(&g_sets[ci][e], g_counts[ci], e == 0);
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    for (size_t ci = 0; ci < NCOUNTS; ci++)
        for (int e = 0; e < 2; e++)
            gset_free(&g_sets[ci][e]);
    for (size_t ci = 0; ci < NCOUNTS; ci++) {
        tu_guard_free(g_aos[ci].in);
        for (int k = 0; k < 5; k++)
            if (g_aos[ci].out[k])
                tu_guard_free(g_aos[ci].out[k]);
    }
    mode_cache_free();
    ic_table_free(&g_modes);
    return 0;
}

static const tg_isa g_isas[4] = {TG_ISA_SCALAR, TG_ISA_SSE2, TG_ISA_AVX2, TG_ISA_AVX512};

int main(void)
{
    (void)tu_seed(); /* prints the seed */
    const struct CMUnitTest tests[] = {
        {"env_cap", test_env_cap, NULL, NULL, NULL},
        {"isa_cap", test_isa_cap, NULL, NULL, NULL},
        {"plan_set_isa", test_plan_set_isa, NULL, NULL, NULL},
        {"soa/scalar", test_soa, NULL, NULL, (void *)&g_isas[0]},
        {"soa/sse2", test_soa, NULL, NULL, (void *)&g_isas[1]},
        {"soa/avx2", test_soa, NULL, NULL, (void *)&g_isas[2]},
        {"soa/avx512", test_soa, NULL, NULL, (void *)&g_isas[3]},
        {"aos/scalar", test_aos, NULL, NULL, (void *)&g_isas[0]},
        {"aos/sse2", test_aos, NULL, NULL, (void *)&g_isas[1]},
        {"aos/avx2", test_aos, NULL, NULL, (void *)&g_isas[2]},
        {"aos/avx512", test_aos, NULL, NULL, (void *)&g_isas[3]},
        {"sphere_boundaries/sse2", test_sphere_boundaries, NULL, NULL, (void *)&g_isas[1]},
        {"sphere_boundaries/avx2", test_sphere_boundaries, NULL, NULL, (void *)&g_isas[2]},
        {"sphere_boundaries/avx512", test_sphere_boundaries, NULL, NULL, (void *)&g_isas[3]},
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
