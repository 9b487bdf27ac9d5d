/* cases.c - the benchmark cases, as a table of {name, group, mode, isa, tier, layout, size,
 * variant, setup/run/prepare/teardown}. register.cc turns every row into a Google Benchmark.
 *
 * Names are '/'-separated fields, fixed per group (scripts/bench_report.py parses them):
 *   sweep/<mode>/<isa>/<tier>/<soa|aos>/<n>        every mode x ISA x tier x layout x size
 *   floor/copy<r>x<w>/<isa>/<cached|stream>/<n>     the memory floor (r reads, w writes)
 *   floor/aos-inplace/<scalar|avx512>/cached/<n>    the interleaved floor (same bytes, layout)
 *   stores/<mode>/<isa>/<default|cached|stream|wc>/<soa|aos>/<n>   store kinds (TG_OUT_*)
 *   wc/<aos-full|aos-partial>/sse2/<cached|stream>/<n>   write-combining: full vs partial lines
 *   wc/texgen-aos/<isa>/<default|cached|stream|wc>/<n>   texgen into a separate vertex buffer
 *   readback/<variant>/<n>                          uncached read-back and the article's fix
 *   branch/<kernel>/<pattern>/<n>                   z-check mispredictions (fresh patterns)
 *   naive/<loop>/native/<n>                         gcc -O3 -march=native loops: one per mode
 *                                                   (named after it), and gl-sphere-mesa,
 *                                                   gl-reflection-mesa in Mesa's float order
 *   call/<mode>/<isa>/<n>                           per-call overhead, 0 and 1..64 vertices
 *   pair/direct-vs-call-<mode>/<n>                  the plan's kernel called directly against
 *                                                   tg_run_soa: validation and dispatch alone
 *   pair/naive-vs-<exact|fast>-<mode>/<n>           the mode's naive loop against texgen
 *   pair/scalar-vs-<isa>-<mode>/1024                texgen's scalar path against an ISA
 *   pair/perstage-vs-<exact|fast>-<mix>/<n>         a mix's stages, one call each (separate
 *                                                   one-stage plans), against one call
 *   clock/dep-add/na/na/<n>                         the core clock (dependent adds)
 *   pair/<goal>/<n>                                 two cases alternated, for the goal ratios
 *   pair/exact-vs-precise-<mode>/<n>                the exact tier against the precise one
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "internal.h" /* the plan's kernel, called directly by the direct-vs-call pairs */

/* ---------------------------------------------------------------------------------------------
 * counters
 */
void bench_counter_set(bench_ctx *ctx, const char *name, double value, int kind)
{
    for (int i = 0; i < ctx->ncounters; i++)
        if (strcmp(ctx->counters[i].name, name) == 0) {
            ctx->counters[i].value = value;
            ctx->counters[i].kind = kind;
            return;
        }
    if (ctx->ncounters < BENCH_MAX_COUNTERS) {
        bench_counter *c = &ctx->counters[ctx->ncounters++];
        c->name = name, c->value = value, c->kind = kind;
    }
}

void bench_counter_add(bench_ctx *ctx, const char *name, double value)
{
    for (int i = 0; i < ctx->ncounters; i++)
        if (strcmp(ctx->counters[i].name, name) == 0) {
            ctx->counters[i].value += value;
            return;
        }
    bench_counter_set(ctx, name, value, BC_PER_PASS);
}

static const char *tier_name(int t)
{
    return t == TG_TIER_EXACT    ? "exact"
           : t == TG_TIER_FAST   ? "fast"
           : t == TG_TIER_APPROX ? "approx"
                                 : "precise";
}

static const bench_mode *mode_of(const bench_case *c)
{
    const bench_mode *modes;
    bench_modes(&modes);
    return &modes[c->mode];
}

/* the best ISA the run may use (tg_isa_active honours TEXGEN_ISA) */
static tg_isa best_isa(void)
{
    return tg_isa_active();
}

/* A plan for state st at (isa, tier); ctx->error on failure. */
static tg_plan *make_plan(bench_ctx *ctx, tg_state st, int isa, int tier)
{
    tg_plan *p;
    if (tier >= 0)
        st.tier = (tg_tier)tier;
    tg_status s = tg_plan_create(&st, &p);
    if (s != TG_OK) {
        ctx->error = tg_status_str(s);
        return NULL;
    }
    if (isa >= 0 && tg_plan_set_isa(p, (tg_isa)isa) != TG_OK) {
        ctx->error = "isa unsupported";
        tg_plan_destroy(p);
        return NULL;
    }
    return p;
}

/* ---------------------------------------------------------------------------------------------
 * texgen runs over the pool: sweep, stores, wc/texgen-aos, call
 */
typedef struct run_priv {
    tg_plan *plan;
    tg_soa_in in;
    tg_soa_out out[TG_MAX_STAGES]; /* one per stage */
    tg_aos_in ain;
    tg_aos_out aout;
    int aos;
    /* setup_call_direct: the engine tg_run_soa dispatches to, the plan and programs it
     * passes it (the shared stages' and each stage's for several stages) */
    tg_engine_fn engine;
    const tg_plan *direct_plan;
    const tg_prog *progs[TG_MAX_STAGES + 1];
    int oi[TG_MAX_STAGES + 1];
    uint32_t np;
} run_priv;

static uint32_t flags_of(int v)
{
    return v == 1 ? TG_OUT_CACHED : v == 2 ? TG_OUT_STREAM : v == 3 ? TG_OUT_WRITE_COMBINED : 0;
}

static const char *flags_name(int v)
{
    return v == 1 ? "cached" : v == 2 ? "stream" : v == 3 ? "wc" : "default";
}

static void run_texgen(bench_ctx *ctx)
{
    run_priv *r = ctx->priv;
    if (r->aos)
        tg_run_aos(r->plan, &r->ain, &r->aout, ctx->n);
    else
        tg_run_soa(r->plan, &r->in, r->out, ctx->n);
}

static void teardown_texgen(bench_ctx *ctx)
{
    run_priv *r = ctx->priv;
    if (r) {
        tg_plan_destroy(r->plan);
        free(r);
    }
    ctx->priv = NULL;
}

/* texgen over the pool; dest: 0 SoA outputs, 1 the vertex buffer in place, 2 a separate
 * vertex buffer (vb2) with normals read from the packed system-memory copy, 3 the same into
 * the vertex buffer itself (the article's fix) */
static int setup_texgen(bench_ctx *ctx, int dest, uint32_t flags)
{
    const bench_case *c = ctx->c;
    const bench_mode *m = mode_of(c);
    const bench_pool *p = bench_pool_get(c->size);
    run_priv *r = calloc(1, sizeof *r);
    if (!r) {
        ctx->error = "out of memory";
        return -1;
    }
    ctx->priv = r;
    r->plan = make_plan(ctx, m->st, c->isa, c->tier);
    if (!r->plan)
        return -1;
    ctx->n = c->size;
    ctx->label = tg_plan_describe(r->plan);
    uint32_t reads = bench_mode_reads(m);
    if (dest == 0) {
        bench_mode_soa_in(m, p, &r->in);
        bench_mode_soa_out(m, p->s + BP_O0, r->out);
        for (uint32_t k = 0; k < m->stages; k++)
            r->out[k].flags = flags;
        ctx->bytes_per_vertex = 4.0 * (reads + m->outs);
        bench_counter_set(ctx, "streams_in", reads, BC_VALUE);
        bench_counter_set(ctx, "streams_out", m->outs, BC_VALUE);
    } else if (m->stages > 1) {
        ctx->error = "several stages: SoA outputs only in the harness";
        return -1;
    } else {
        r->aos = 1;
        if (dest == 1) {
            bench_mode_aos_in(m, p, &r->ain);
            r->aout.base = p->vb;
        } else {
            memset(&r->ain, 0, sizeof r->ain);
            r->ain.normal.base = p->nrm12, r->ain.normal.stride = 12;
            r->aout.base = dest == 2 ? p->vb2 : p->vb;
        }
        r->aout.offset = 24, r->aout.stride = 32, r->aout.count = 2, r->aout.flags = flags;
        ctx->bytes_per_vertex = 4.0 * reads + 8.0;
    }
    tg_status s = r->aos ? tg_run_aos(r->plan, &r->ain, &r->aout, ctx->n)
                         : tg_run_soa(r->plan, &r->in, r->out, ctx->n);
    if (s != TG_OK) {
        ctx->error = tg_status_str(s);
        return -1;
    }
    return 0;
}

static int setup_sweep(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    if (setup_texgen(ctx, c->layout == BL_AOS ? 1 : 0, 0) != 0)
        return -1;
    if (c->layout == BL_SOA && c->size == 1024) {
        bench_acc a = bench_accuracy(c->mode, (tg_isa)c->isa, (tg_tier)c->tier);
        if (a.valid) {
            bench_counter_set(ctx, "err_abs", a.max_abs, BC_VALUE);
            bench_counter_set(ctx, "err_scaled", a.max_scaled, BC_VALUE);
            if (mode_of(c)->unit)
                bench_counter_set(ctx, "err_texels", a.max_abs * 1024.0, BC_VALUE);
        }
    }
    return 0;
}

static int setup_stores(bench_ctx *ctx)
{
    return setup_texgen(ctx, ctx->c->layout == BL_AOS ? 1 : 0, flags_of(ctx->c->variant));
}

static int setup_wc_texgen(bench_ctx *ctx)
{
    return setup_texgen(ctx, 2, flags_of(ctx->c->variant));
}

static int setup_call(bench_ctx *ctx)
{
    int rc = setup_texgen(ctx, 0, 0);
    if (rc == 0 && ctx->c->variant == 1)
        ctx->n = 0; /* validation and dispatch alone (the arrays are those of 64 vertices) */
    return rc;
}

/* The same call without tg_run_soa: the engine it dispatches to, called directly with the
 * programs it would pass (api.c's choice for these calls: no output flags, too small to
 * stream: the plan for the run's texcoord size, its program for that size; several stages:
 * the shared stages' program, then each stage's), so that a pair against setup_call measures
 * validation and dispatch alone. Plans the engine does not run (the scalar ISA's, which run
 * the reference over blocks) fail the case. */
static int setup_call_direct(bench_ctx *ctx)
{
    if (setup_texgen(ctx, 0, 0) != 0)
        return -1;
    run_priv *r = ctx->priv;
    const tg_plan *p = r->plan;
    const tg_kernels *kern = tg_kernels_for(p);
    if (!kern->engine || (!p->prog[0] && !p->front)) {
        ctx->error = "the plan runs on the block path: no engine to call directly";
        return -1;
    }
    r->engine = kern->engine;
    r->direct_plan = p;
    if (p->nout > 1) {
        r->progs[0] = p->front, r->oi[0] = -1;
        for (uint32_t i = 0; i < p->nout; i++) {
            uint32_t k = tg_in_tex_size(p->sub[i], &r->in);
            const tg_plan *q = tg_plan_for_size(p->sub[i], k);
            r->progs[i + 1] = q->prog[k <= 4 ? k : 0], r->oi[i + 1] = (int)i;
        }
        r->np = p->nout + 1;
        return 0;
    }
    uint32_t k = tg_in_tex_size(p, &r->in);
    p = tg_plan_for_size(p, k);
    r->direct_plan = p;
    r->progs[0] = p->prog[k <= 4 ? k : 0], r->oi[0] = 0, r->np = 1;
    return 0;
}

static void run_call_direct(bench_ctx *ctx)
{
    run_priv *r = ctx->priv;
    r->engine(r->direct_plan, r->progs, r->oi, r->np, &r->in, r->out, ctx->n, 0);
}

/* ---------------------------------------------------------------------------------------------
 * one call per stage: a mix's stages as separate one-stage plans, called one after the other
 * over the same inputs into the same outputs (what a wrapper without several-stage plans does)
 */
typedef struct perstage_priv {
    tg_plan *plan[TG_MAX_STAGES];
    uint32_t nplans;
    tg_soa_in in;
    tg_soa_out out[TG_MAX_STAGES];
} perstage_priv;

static void teardown_perstage(bench_ctx *ctx)
{
    perstage_priv *q = ctx->priv;
    if (q) {
        for (uint32_t s = 0; s < q->nplans; s++)
            tg_plan_destroy(q->plan[s]);
        free(q);
    }
    ctx->priv = NULL;
}

static int setup_perstage(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    const bench_mode *m = mode_of(c);
    const bench_pool *p = bench_pool_get(c->size);
    perstage_priv *q = calloc(1, sizeof *q);
    if (!q) {
        ctx->error = "out of memory";
        return -1;
    }
    ctx->priv = q;
    bench_mode_soa_in(m, p, &q->in);
    bench_mode_soa_out(m, p->s + BP_O0, q->out);
    for (uint32_t s = 0; s < m->stages; s++) {
        q->plan[s] = make_plan(ctx, bench_mode_stage_state(m, s), c->isa, c->tier);
        if (!q->plan[s])
            return -1;
        q->nplans = s + 1;
        tg_status st = tg_run_soa(q->plan[s], &q->in, &q->out[s], c->size);
        if (st != TG_OK) {
            ctx->error = tg_status_str(st);
            return -1;
        }
    }
    ctx->n = c->size;
    ctx->bytes_per_vertex = 4.0 * (bench_mode_reads(m) + m->outs);
    return 0;
}

static void run_perstage(bench_ctx *ctx)
{
    perstage_priv *q = ctx->priv;
    for (uint32_t s = 0; s < q->nplans; s++)
        tg_run_soa(q->plan[s], &q->in, &q->out[s], ctx->n);
}

/* ---------------------------------------------------------------------------------------------
 * memory floor
 */
typedef struct floor_priv {
    bench_floor_fn fn;
    const float *in[BENCH_FLOOR_MAX_R];
    float *out[BENCH_FLOOR_MAX_W];
    int r, w, stream;
} floor_priv;

static floor_priv floor_state;

static bench_floor_fn floor_fn(int isa)
{
    return isa == TG_ISA_SSE2 ? bench_floor_sse2 : isa == TG_ISA_AVX2 ? bench_floor_avx2
                                                                       : bench_floor_avx512;
}

/* variant: r * 1000 + w * 10 + stream */
static int setup_floor(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    if (!tg_isa_supported((tg_isa)c->isa)) {
        ctx->error = "isa unsupported";
        return -1;
    }
    const bench_pool *p = bench_pool_get(c->size);
    floor_priv *f = &floor_state;
    f->r = c->variant / 1000, f->w = (c->variant / 10) % 100, f->stream = c->variant % 10;
    f->fn = floor_fn(c->isa);
    static const int r2[] = {BP_NX, BP_NY}, r3[] = {BP_NX, BP_NY, BP_NZ},
                     r6[] = {BP_X, BP_Y, BP_Z, BP_NX, BP_NY, BP_NZ},
                     r8[] = {BP_X, BP_Y, BP_Z, BP_NX, BP_NY, BP_NZ, BP_T0, BP_T1};
    const int *src = f->r == 2 ? r2 : f->r == 3 ? r3 : f->r == 6 ? r6 : r8;
    for (int k = 0; k < f->r; k++)
        f->in[k] = p->s[src[k]];
    for (int k = 0; k < f->w; k++)
        f->out[k] = p->s[BP_O0 + k];
    ctx->priv = f;
    ctx->n = c->size;
    ctx->bytes_per_vertex = 4.0 * (f->r + f->w);
    return 0;
}

static void run_floor(bench_ctx *ctx)
{
    floor_priv *f = ctx->priv;
    f->fn(f->in, f->r, f->out, f->w, ctx->n, f->stream);
}

static int setup_aos_inplace(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    if (c->isa == TG_ISA_AVX512 && !tg_isa_supported(TG_ISA_AVX512)) {
        ctx->error = "isa unsupported";
        return -1;
    }
    bench_pool_get(c->size);
    ctx->n = c->size;
    ctx->bytes_per_vertex = 16.0;
    return 0;
}

static void run_aos_inplace(bench_ctx *ctx)
{
    const bench_pool *p = bench_pool_get(0);
    if (ctx->c->isa == TG_ISA_AVX512)
        bench_aos_inplace_avx512(p->vb, ctx->n);
    else
        bench_aos_inplace_scalar(p->vb, ctx->n);
}

/* ---------------------------------------------------------------------------------------------
 * write-combining: whole vs partial lines (variant: 0/1 = full cached/stream, 2/3 = partial)
 */
static int setup_wc_copy(bench_ctx *ctx)
{
    bench_pool_get(ctx->c->size);
    ctx->n = ctx->c->size;
    ctx->bytes_per_vertex = ctx->c->variant < 2 ? 64.0 : 16.0;
    return 0;
}

static void run_wc_copy(bench_ctx *ctx)
{
    const bench_pool *p = bench_pool_get(0);
    int v = ctx->c->variant;
    if (v < 2)
        bench_aos_full_sse2(p->vb, p->vb2, ctx->n, v & 1);
    else
        bench_aos_partial_sse2(p->vb, p->vb2, ctx->n, v & 1);
}

/* ---------------------------------------------------------------------------------------------
 * uncached read-back (variant: 0 cached, 1 flush per line, 2 flush per vertex, 3 fence only,
 * 4 the fix with normal stores, 5 the fix with streaming stores, 6 texgen in place (cached),
 * 7 texgen with the fix: normals from the system copy, TG_OUT_WRITE_COMBINED)
 */
static const char *const readback_names[8] = {
    "cached", "uncached-line", "uncached-vertex", "fence-only",
    "fix-sysmem", "fix-sysmem-stream", "texgen-inplace", "texgen-fix-wc",
};

static float readback_wv[16];

static int setup_readback(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    const bench_mode *m = mode_of(c);
    bench_pool_get(c->size);
    bench_pool_reset_vb(c->size);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += (double)m->st.world[0][4 * i + k] * (double)m->st.view[4 * k + j];
            readback_wv[4 * i + j] = (float)s;
        }
    ctx->n = c->size;
    ctx->bytes_per_vertex = 20.0;
    if (c->variant >= 6) {
        if (setup_texgen(ctx, c->variant == 6 ? 1 : 3, c->variant == 7 ? TG_OUT_WRITE_COMBINED
                                                                        : 0) != 0)
            return -1;
    }
    return 0;
}

static void run_readback(bench_ctx *ctx)
{
    const bench_pool *p = bench_pool_get(0);
    int v = ctx->c->variant;
    if (v <= 3)
        bench_readback_loop(p->vb, ctx->n, readback_wv, v);
    else if (v <= 5)
        bench_sysmem_loop(p->nrm12, p->vb, ctx->n, readback_wv, v - 4);
    else
        run_texgen(ctx);
}

static void teardown_readback(bench_ctx *ctx)
{
    if (ctx->c->variant >= 6)
        teardown_texgen(ctx);
}

/* ---------------------------------------------------------------------------------------------
 * branch study
 */
enum {
    BK_LEGACY_SCALAR, BK_SDK_SCALAR, BK_SDK_SSE2, BK_SDK_AVX2, BK_SDK_AVX512,
    BK_LEGACY_AVX2, BK_LEGACY_AVX512, BK_NAIVE_SDK, BK_NAIVE_LEGACY, BK_COUNT
};
static const char *const bk_names[BK_COUNT] = {
    "legacy-scalar", "sdk-scalar", "sdk-sse2", "sdk-avx2", "sdk-avx512",
    "legacy-avx2", "legacy-avx512", "naive-sdk", "naive-legacy",
};

typedef struct branch_priv {
    bench_patdata pd;
    tg_plan *plan;
    tg_soa_in in;
    tg_soa_out out;
    int kernel, isa, legacy, texgen;
} branch_priv;

static int branch_plan(bench_ctx *ctx, branch_priv *b)
{
    tg_state st;
    tg_state_init_d3d(&st);
    memcpy(st.world[0], b->pd.m, sizeof st.world[0]);
    st.stage[0].texcoord_index = b->legacy ? TG_TCI_LEGACY_SDK_SPHEREMAP : TG_TCI_SDK_SPHEREMAP;
    tg_plan_destroy(b->plan);
    b->plan = make_plan(ctx, st, b->isa, TG_TIER_EXACT);
    return b->plan ? 0 : -1;
}

static int setup_branch(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    branch_priv *b = calloc(1, sizeof *b);
    if (!b) {
        ctx->error = "out of memory";
        return -1;
    }
    ctx->priv = b;
    b->kernel = c->variant;
    /* branch cases keep the pattern in the tier field (the SDK kernels run the exact tier) */
    if (bench_pattern_init(&b->pd, c->tier, c->size, 0xB7A9C4u + c->size) != 0) {
        ctx->error = "pattern allocation failed";
        return -1;
    }
    b->texgen = b->kernel < BK_NAIVE_SDK;
    b->legacy = b->kernel == BK_LEGACY_SCALAR || b->kernel == BK_LEGACY_AVX2 ||
                b->kernel == BK_LEGACY_AVX512 || b->kernel == BK_NAIVE_LEGACY;
    b->isa = c->isa;
    ctx->n = c->size;
    ctx->bytes_per_vertex = 20.0;
    if (b->texgen) {
        if (branch_plan(ctx, b) != 0)
            return -1;
        ctx->label = tg_plan_describe(b->plan);
        b->in.nx = b->pd.nx, b->in.ny = b->pd.ny, b->in.nz = b->pd.nz;
        b->out.c[0] = b->pd.tu, b->out.c[1] = b->pd.tv, b->out.count = 2;
    }
    return 0;
}

static void prepare_branch(bench_ctx *ctx)
{
    branch_priv *b = ctx->priv;
    bench_pattern_next(&b->pd);
    if (b->texgen && b->pd.pat >= PAT_TORUS_0)
        branch_plan(ctx, b); /* the camera moved */
    bench_counter_add(ctx, "exp_mispredicts", b->pd.expected);
    bench_counter_add(ctx, "skipped", b->pd.back);
}

static void run_branch(bench_ctx *ctx)
{
    branch_priv *b = ctx->priv;
    if (b->texgen)
        tg_run_soa(b->plan, &b->in, &b->out, ctx->n);
    else
        (b->legacy ? naive_sdk_legacy : naive_sdk)(b->pd.m, b->pd.nx, b->pd.ny, b->pd.nz,
                                                   b->pd.tu, b->pd.tv, ctx->n);
}

static void teardown_branch(bench_ctx *ctx)
{
    branch_priv *b = ctx->priv;
    if (b) {
        tg_plan_destroy(b->plan);
        bench_pattern_free(&b->pd);
        free(b);
    }
    ctx->priv = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * naive loops (variant: BENCH_NAIVE_*)
 */
typedef struct naive_priv {
    bench_naive_args a;
    bench_naive_fn fn;
} naive_priv;

static naive_priv naive_state;

/* The loop against texgen's exact tier on the scalar path and on the best ISA
 * (bench_naive_check), once per loop: NULL when it computes texgen's results within
 * BENCH_NAIVE_TOL, else the reason its cases fail with (said once on standard error too, with
 * the vertex and output where it differs most), so that a wrong loop is never timed. */
static const char *naive_verify(int which)
{
    static int done[BENCH_NAIVE_MAX];
    static char msg[BENCH_NAIVE_MAX][160];
    if (done[which])
        return msg[which][0] ? msg[which] : NULL;
    done[which] = 1;
    const tg_isa isas[2] = {TG_ISA_SCALAR, best_isa()};
    for (int k = 0; k < 2; k++) {
        bench_naive_diff d = bench_naive_check(which, isas[k]);
        if (d.ok)
            continue;
        snprintf(msg[which], sizeof msg[which],
                 "naive loop differs from texgen's exact tier (%s): max relative difference "
                 "%.3g > %g", tg_isa_name(isas[k]), d.max_rel, BENCH_NAIVE_TOL);
        fprintf(stderr,
                "texgen_bench: naive/%s: %s%s at vertex %zu, output %u: naive %.9g, texgen "
                "%.9g (%zu vertices compared, %zu excluded)\n",
                bench_naive_name(which), msg[which], d.valid ? "" : " (texgen's run failed)",
                d.vertex, d.output, d.naive, d.texgen, d.compared, d.excluded);
        return msg[which];
    }
    return NULL;
}

int bench_check_naive_loops(FILE *out)
{
    int bad = 0;
    const tg_isa isas[2] = {TG_ISA_SCALAR, best_isa()};
    for (int w = 0; w < bench_naive_count(); w++)
        for (int k = 0; k < 2; k++) {
            if (k == 1 && isas[1] == TG_ISA_SCALAR)
                break;
            bench_naive_diff d = bench_naive_check(w, isas[k]);
            fprintf(out, "%-22s %-6s %s: max relative difference %.3g (vertex %zu, output %u: "
                         "naive %.9g, texgen %.9g; %zu compared, %zu excluded)\n",
                    bench_naive_name(w), tg_isa_name(isas[k]), d.ok ? "ok  " : "FAIL",
                    d.max_rel, d.vertex, d.output, d.naive, d.texgen, d.compared, d.excluded);
            bad += !d.ok;
        }
    return bad;
}

static int setup_naive(bench_ctx *ctx)
{
    const bench_case *c = ctx->c;
    const bench_mode *m = mode_of(c);
    naive_priv *q = &naive_state;
    const bench_pool *p = bench_pool_get(c->size);
    const char *bad = naive_verify(c->variant);
    if (bad) {
        ctx->error = bad;
        return -1;
    }
    bench_naive_setup(m, p, p->s + BP_O0, &q->a);
    q->fn = bench_naive_loop(c->variant);
    ctx->bytes_per_vertex = 4.0 * (bench_mode_reads(m) + m->outs);
    ctx->priv = q;
    ctx->n = c->size;
    if (c->size == 1024) {
        bench_acc a = bench_accuracy_naive(c->variant);
        if (a.valid) {
            bench_counter_set(ctx, "err_abs", a.max_abs, BC_VALUE);
            bench_counter_set(ctx, "err_scaled", a.max_scaled, BC_VALUE);
            if (m->unit)
                bench_counter_set(ctx, "err_texels", a.max_abs * 1024.0, BC_VALUE);
        }
    }
    return 0;
}

static void run_naive(bench_ctx *ctx)
{
    naive_priv *q = ctx->priv;
    q->fn(&q->a, ctx->n);
}

/* ---------------------------------------------------------------------------------------------
 * clock
 */
static int setup_clock(bench_ctx *ctx)
{
    ctx->n = ctx->c->size;
    ctx->bytes_per_vertex = 0.0;
    return 0;
}

static void run_clock(bench_ctx *ctx)
{
    bench_dep_adds(ctx->n);
}

static void teardown_none(bench_ctx *ctx)
{
    ctx->priv = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * pairs: a reference A and a candidate B alternated sample by sample (K passes of A, K passes
 * of B, then B before A, and so on), so both see the same machine. On a shared host with a noisy neighbour this
 * is what makes a ratio such as 1.15 meaningful; the separate cases above give the same
 * ratios with more noise. Counters: a_ns_per_vertex, b_ns_per_vertex (medians over samples),
 * ratio_median (median of the per-sample B/A) and its quartiles ratio_p25, ratio_p75 (the
 * middle half of the samples' B/A: the report's spread); for the direct-vs-call pairs
 * added_ns_per_call ((B - A) x n per sample, median) and added_ns_p25, added_ns_p75.
 */
#define PAIR_MAX_SAMPLES 4096

typedef struct pair_priv {
    bench_case ca, cb;
    bench_ctx xa, xb;
    int k; /* passes per sample */
    int ns;
    double a[PAIR_MAX_SAMPLES], b[PAIR_MAX_SAMPLES];
} pair_priv;

/* the two sub-cases of a pair case, by pair variant */
static void pair_parts(const bench_case *c, bench_case *a, bench_case *b);

static int setup_pair(bench_ctx *ctx)
{
    pair_priv *q = calloc(1, sizeof *q);
    if (!q) {
        ctx->error = "out of memory";
        return -1;
    }
    ctx->priv = q;
    pair_parts(ctx->c, &q->ca, &q->cb);
    q->xa.c = &q->ca, q->xb.c = &q->cb;
    if (q->ca.setup(&q->xa) != 0 || q->cb.setup(&q->xb) != 0) {
        ctx->error = q->xa.error ? q->xa.error : q->xb.error ? q->xb.error : "setup failed";
        return -1;
    }
    ctx->n = q->xb.n;
    ctx->bytes_per_vertex = q->xb.bytes_per_vertex;
    ctx->label = q->xb.label;
    size_t k = 40000 / (ctx->n ? ctx->n : 1);
    q->k = k < 1 ? 1 : (int)k;
    for (int i = 0; i < q->k; i++) { /* warm both */
        q->ca.run(&q->xa);
        q->cb.run(&q->xb);
    }
    return 0;
}

static double pair_time(const bench_case *c, bench_ctx *x, int k)
{
    uint64_t t0 = bench_ticks();
    for (int i = 0; i < k; i++)
        c->run(x);
    uint64_t t1 = bench_ticks();
    double t = (double)(t1 - t0) - bench_timer_overhead_ticks();
    return (t > 0.0 ? t : 0.0) / bench_ticks_per_sec() / (double)k / (double)x->n * 1e9;
}

/* Samples alternate the order (A B, B A, ...), so neither side always runs first. */
static void prepare_pair(bench_ctx *ctx)
{
    pair_priv *q = ctx->priv;
    if (q->ns >= PAIR_MAX_SAMPLES)
        return;
    if (q->ns % 2 == 0)
        q->a[q->ns] = pair_time(&q->ca, &q->xa, q->k);
    else
        q->b[q->ns] = pair_time(&q->cb, &q->xb, q->k);
}

static void run_pair(bench_ctx *ctx)
{
    pair_priv *q = ctx->priv;
    if (q->ns >= PAIR_MAX_SAMPLES)
        return;
    if (q->ns % 2 == 0)
        q->b[q->ns] = pair_time(&q->cb, &q->xb, q->k);
    else
        q->a[q->ns] = pair_time(&q->ca, &q->xa, q->k);
    q->ns++;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n ? v[n / 2] : 0.0;
}

/* The median and the quartiles (the middle half of the samples) as counters NAME_median,
 * NAME_p25 and NAME_p75 (med: the median's own name); sorts v. */
static void quartile_counters(bench_ctx *ctx, double *v, int n, const char *med,
                              const char *p25, const char *p75)
{
    bench_counter_set(ctx, med, median(v, n), BC_VALUE);
    bench_counter_set(ctx, p25, n ? v[n / 4] : 0.0, BC_VALUE);
    bench_counter_set(ctx, p75, n ? v[(3 * n) / 4] : 0.0, BC_VALUE);
}

static void finish_pair(bench_ctx *ctx)
{
    pair_priv *q = ctx->priv;
    static double r[PAIR_MAX_SAMPLES];
    /* the per-sample statistics first: median() sorts its array in place */
    for (int i = 0; i < q->ns; i++)
        r[i] = q->a[i] > 0.0 ? q->b[i] / q->a[i] : 0.0;
    quartile_counters(ctx, r, q->ns, "ratio_median", "ratio_p25", "ratio_p75");
    if (q->ca.run == run_call_direct) {
        /* each sample's B minus its own A, per call: what tg_run_soa adds to the kernel */
        for (int i = 0; i < q->ns; i++)
            r[i] = (q->b[i] - q->a[i]) * (double)q->xb.n;
        quartile_counters(ctx, r, q->ns, "added_ns_per_call", "added_ns_p25", "added_ns_p75");
    }
    bench_counter_set(ctx, "a_ns_per_vertex", median(q->a, q->ns), BC_VALUE);
    bench_counter_set(ctx, "b_ns_per_vertex", median(q->b, q->ns), BC_VALUE);
    bench_counter_set(ctx, "passes_per_sample", q->k, BC_VALUE);
}

static void teardown_pair(bench_ctx *ctx)
{
    pair_priv *q = ctx->priv;
    if (q) {
        if (q->ca.teardown)
            q->ca.teardown(&q->xa);
        if (q->cb.teardown)
            q->cb.teardown(&q->xb);
        free(q);
    }
    ctx->priv = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * the table
 */
static bench_case *table;
static size_t ntable, captable;

static bench_case *add(const char *group, int mode, int isa, int tier, int layout, size_t size,
                       int variant, int (*setup)(bench_ctx *), void (*run)(bench_ctx *),
                       void (*teardown)(bench_ctx *))
{
    if (ntable == captable) {
        captable = captable ? 2 * captable : 1024;
        table = realloc(table, captable * sizeof *table);
        if (!table)
            abort();
    }
    bench_case *c = &table[ntable++];
    memset(c, 0, sizeof *c);
    c->group = group, c->mode = mode, c->isa = isa, c->tier = tier, c->layout = layout;
    c->size = size, c->variant = variant;
    c->setup = setup, c->run = run, c->teardown = teardown;
    return c;
}

static const char *isa_str(int isa)
{
    return tg_isa_name((tg_isa)isa);
}

static bench_case row(const char *group, int mode, int isa, int tier, int layout, size_t size,
                      int variant, int (*setup)(bench_ctx *), void (*run)(bench_ctx *),
                      void (*teardown)(bench_ctx *))
{
    bench_case c;
    memset(&c, 0, sizeof c);
    c.group = group, c.mode = mode, c.isa = isa, c.tier = tier, c.layout = layout;
    c.size = size, c.variant = variant;
    c.setup = setup, c.run = run, c.teardown = teardown;
    return c;
}

enum {
    PG_COPY_SDK, PG_COPYSTREAM_SDK, PG_NAIVE_SDK, PG_SCALAR_SDK, PG_NAIVE_GL_FAST,
    PG_NAIVE_GL_EXACT, PG_AOSCOPY_SDK, PG_AOSCOPY_GL, PG_CACHED_DEFAULT, PG_STREAM_DEFAULT,
    PG_NULL, PG_COPY_SDK_FAST, PG_NAIVE_SDK_FAST, PG_DIRECT, PG_EXACT_PRECISE,
    PG_NAIVE_MODE, PG_SCALAR_ISA, PG_PERSTAGE, PG_COUNT
};
/* the pairs' names; those of a mode take its name (and the tier or ISA) after them */
static const char *const pair_names[PG_COUNT] = {
    "copy-vs-sdk", "copystream-vs-sdk", "naive-vs-sdk", "scalar-vs-sdk", "naive-vs-gl-fast",
    "naive-vs-gl-exact", "aoscopy-vs-sdk-aos", "aoscopy-vs-gl-aos", "cached-vs-default",
    "stream-vs-default", "null-sdk-vs-sdk", "copy-vs-sdk-fast", "naive-vs-sdk-fast",
    "direct-vs-call",   /* -<mode> */
    "exact-vs-precise", /* -<mode> */
    "naive-vs",         /* -<tier>-<mode>: the mode's naive loop against texgen, best ISA */
    "scalar-vs",        /* -<isa>-<mode>: texgen's scalar path against an ISA, exact tier */
    "perstage-vs",      /* -<tier>-<mix>: one call per stage against one call, best ISA */
};

/* the modes of the precise tier's speed goals: the sphere maps and the reflections */
static const char *const precise_pair_modes[] = {
    "gl-sphere", "d3d-sphere-lh", "d3d-sphere-glv", "d3d-reflect-local", "gl-reflection",
};

static void pair_parts(const bench_case *c, bench_case *a, bench_case *b)
{
    int best = (int)best_isa();
    int fisa = best < TG_ISA_SSE2 ? TG_ISA_SSE2 : best; /* the floor's width */
    int sdk = bench_mode_find("sdk"), gls = bench_mode_find("gl-sphere");
    size_t n = c->size;
    bench_case sdk_b = row("sweep", sdk, best, TG_TIER_EXACT, BL_SOA, n, 0, setup_sweep,
                           run_texgen, teardown_texgen);
    bench_case naive_gl = row("naive", gls, -1, -1, BL_SOA, n, 2, setup_naive, run_naive,
                              teardown_none);
    bench_case aoscopy = row("floor", -1, best >= TG_ISA_AVX512 ? TG_ISA_AVX512 : TG_ISA_SCALAR,
                             -1, BL_AOS, n, 0, setup_aos_inplace, run_aos_inplace,
                             teardown_none);
    bench_case sdk_fast = row("sweep", sdk, best, TG_TIER_FAST, BL_SOA, n, 0, setup_sweep,
                              run_texgen, teardown_texgen);
    switch (c->variant) {
    case PG_EXACT_PRECISE: /* the same mode, exact against precise, on the best ISA */
        *a = row("sweep", c->mode, best, TG_TIER_EXACT, BL_SOA, n, 0, setup_sweep, run_texgen,
                 teardown_texgen);
        *b = row("sweep", c->mode, best, TG_TIER_PRECISE, BL_SOA, n, 0, setup_sweep,
                 run_texgen, teardown_texgen);
        break;
    case PG_DIRECT: /* the case's mode: its kernel called directly against tg_run_soa */
        *a = row("call", c->mode, best, TG_TIER_EXACT, BL_SOA, n, 2, setup_call_direct,
                 run_call_direct, teardown_texgen);
        *b = row("call", c->mode, best, TG_TIER_EXACT, BL_SOA, n, 0, setup_call, run_texgen,
                 teardown_texgen);
        break;
    case PG_NAIVE_MODE: { /* the mode's naive loop against texgen at the case's tier */
        const bench_mode *modes;
        bench_modes(&modes);
        *a = row("naive", c->mode, -1, -1, BL_SOA, n, modes[c->mode].naive, setup_naive,
                 run_naive, teardown_none);
        *b = row("sweep", c->mode, best, c->tier, BL_SOA, n, 0, setup_sweep, run_texgen,
                 teardown_texgen);
        break;
    }
    case PG_SCALAR_ISA: /* the scalar path against the case's ISA, exact tier */
        *a = row("sweep", c->mode, TG_ISA_SCALAR, TG_TIER_EXACT, BL_SOA, n, 0, setup_sweep,
                 run_texgen, teardown_texgen);
        *b = row("sweep", c->mode, c->isa, TG_TIER_EXACT, BL_SOA, n, 0, setup_sweep, run_texgen,
                 teardown_texgen);
        break;
    case PG_PERSTAGE: /* a mix: one call per stage against one call */
        *a = row("perstage", c->mode, best, c->tier, BL_SOA, n, 0, setup_perstage, run_perstage,
                 teardown_perstage);
        *b = row("sweep", c->mode, best, c->tier, BL_SOA, n, 0, setup_sweep, run_texgen,
                 teardown_texgen);
        break;
    case PG_COPY_SDK_FAST:
        *a = row("floor", -1, fisa, -1, BL_SOA, n, 3020, setup_floor, run_floor, teardown_none);
        *b = sdk_fast;
        break;
    case PG_NAIVE_SDK_FAST:
        *a = row("naive", sdk, -1, -1, BL_SOA, n, 0, setup_naive, run_naive, teardown_none);
        *b = sdk_fast;
        break;
    case PG_COPY_SDK:
    case PG_COPYSTREAM_SDK:
        *a = row("floor", -1, fisa, -1, BL_SOA, n, 3020 + (c->variant == PG_COPYSTREAM_SDK),
                 setup_floor, run_floor, teardown_none);
        *b = sdk_b;
        break;
    case PG_NAIVE_SDK:
        *a = row("naive", sdk, -1, -1, BL_SOA, n, 0, setup_naive, run_naive, teardown_none);
        *b = sdk_b;
        break;
    case PG_SCALAR_SDK:
        *a = row("sweep", sdk, TG_ISA_SCALAR, TG_TIER_EXACT, BL_SOA, n, 0, setup_sweep,
                 run_texgen, teardown_texgen);
        *b = sdk_b;
        break;
    case PG_NAIVE_GL_FAST:
    case PG_NAIVE_GL_EXACT:
        *a = naive_gl;
        *b = row("sweep", gls, best, c->variant == PG_NAIVE_GL_FAST ? TG_TIER_FAST
                                                                     : TG_TIER_EXACT,
                 BL_SOA, n, 0, setup_sweep, run_texgen, teardown_texgen);
        break;
    case PG_NULL: /* the same case twice: the pair method's own bias, ideally 1.00 */
        *a = sdk_b;
        *b = sdk_b;
        break;
    case PG_AOSCOPY_SDK:
    case PG_AOSCOPY_GL:
        *a = aoscopy;
        *b = row("sweep", c->variant == PG_AOSCOPY_SDK ? sdk : gls, best, TG_TIER_EXACT, BL_AOS,
                 n, 0, setup_sweep, run_texgen, teardown_texgen);
        break;
    default: /* store kinds: cached or stream against texgen's own choice */
        *a = row("stores", sdk, best, TG_TIER_EXACT, BL_SOA, n,
                 c->variant == PG_CACHED_DEFAULT ? 1 : 2, setup_stores, run_texgen,
                 teardown_texgen);
        *b = row("stores", sdk, best, TG_TIER_EXACT, BL_SOA, n, 0, setup_stores, run_texgen,
                 teardown_texgen);
        break;
    }
}

size_t bench_cases(int full, const bench_case **out)
{
    if (table) {
        *out = table;
        return ntable;
    }
    const bench_mode *modes;
    size_t nm = bench_modes(&modes);
    static const size_t quick_sizes[] = {1024, 16384, 262144};
    static const size_t full_sizes[] = {1024, 16384, 262144, 16777216};
    const size_t *sizes = full ? full_sizes : quick_sizes;
    size_t nsizes = full ? 4 : 3;
    bench_pool_reserve(sizes[nsizes - 1]);
    const tg_isa best = best_isa();
    bench_case *c;

    /* the clock first: every later case converts ns to cycles with it */
    c = add("clock", -1, -1, -1, BL_NONE, 1u << 16, 0, setup_clock, run_clock, teardown_none);
    snprintf(c->name, sizeof c->name, "clock/dep-add/na/na/%zu", c->size);

    for (size_t si = 0; si < nsizes; si++) {
        size_t n = sizes[si];
        /* memory floor */
        static const int rw[][2] = {{3, 2}, {2, 2}, {3, 3}, {6, 2}, {6, 3}, {3, 4}, {8, 5},
                                    {8, 11}};
        for (size_t k = 0; k < sizeof rw / sizeof rw[0]; k++)
            for (int isa = TG_ISA_SSE2; isa <= TG_ISA_AVX512; isa++)
                for (int st = 0; st < 2; st++) {
                    c = add("floor", -1, isa, -1, BL_SOA, n, rw[k][0] * 1000 + rw[k][1] * 10 + st,
                            setup_floor, run_floor, teardown_none);
                    snprintf(c->name, sizeof c->name, "floor/copy%dx%d/%s/%s/%zu", rw[k][0],
                             rw[k][1], isa_str(isa), st ? "stream" : "cached", n);
                }
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa += 3) {
            c = add("floor", -1, isa, -1, BL_AOS, n, 0, setup_aos_inplace, run_aos_inplace,
                    teardown_none);
            snprintf(c->name, sizeof c->name, "floor/aos-inplace/%s/cached/%zu", isa_str(isa), n);
        }
        /* the sweep: scalar computes the exact tier for every float tier, so it runs exact
         * and precise; the mixes of several stages SoA only (one output per stage) */
        for (size_t mi = 0; mi < nm; mi++)
            for (int layout = BL_SOA; layout <= (modes[mi].stages > 1 ? BL_SOA : BL_AOS);
                 layout++)
                for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++)
                    for (int tier = 0; tier <= TG_TIER_PRECISE; tier++) {
                        if (isa == TG_ISA_SCALAR && tier != TG_TIER_EXACT &&
                            tier != TG_TIER_PRECISE)
                            continue;
                        c = add("sweep", (int)mi, isa, tier, layout, n, 0, setup_sweep,
                                run_texgen, teardown_texgen);
                        snprintf(c->name, sizeof c->name, "sweep/%s/%s/%s/%s/%zu",
                                 modes[mi].name, isa_str(isa), tier_name(tier),
                                 layout == BL_SOA ? "soa" : "aos", n);
                    }
        /* store kinds */
        static const char *const store_modes[] = {"sdk", "gl-sphere", "d3d-sphere-lh"};
        for (size_t k = 0; k < 3; k++) {
            int mi = bench_mode_find(store_modes[k]);
            for (int layout = BL_SOA; layout <= BL_AOS; layout++)
                for (int v = 0; v < 4; v++) {
                    c = add("stores", mi, best, TG_TIER_EXACT, layout, n, v, setup_stores,
                            run_texgen, teardown_texgen);
                    snprintf(c->name, sizeof c->name, "stores/%s/%s/%s/%s/%zu", store_modes[k],
                             isa_str(best), flags_name(v), layout == BL_SOA ? "soa" : "aos", n);
                }
        }
        /* write-combining */
        for (int v = 0; v < 4; v++) {
            c = add("wc", -1, TG_ISA_SSE2, -1, BL_AOS, n, v, setup_wc_copy, run_wc_copy,
                    teardown_none);
            snprintf(c->name, sizeof c->name, "wc/%s/sse2/%s/%zu",
                     v < 2 ? "aos-full" : "aos-partial", (v & 1) ? "stream" : "cached", n);
        }
        for (int v = 0; v < 4; v++) {
            c = add("wc", bench_mode_find("sdk"), best, TG_TIER_EXACT, BL_AOS, n, v,
                    setup_wc_texgen, run_texgen, teardown_texgen);
            snprintf(c->name, sizeof c->name, "wc/texgen-aos/%s/%s/%zu", isa_str(best),
                     flags_name(v), n);
        }
        /* naive loops */
        for (int v = 0; v < bench_naive_count(); v++) {
            c = add("naive", bench_mode_find(bench_naive_mode(v)), -1, -1, BL_SOA, n, v,
                    setup_naive, run_naive, teardown_none);
            snprintf(c->name, sizeof c->name, "naive/%s/native/%zu", bench_naive_name(v), n);
        }
    }

    /* uncached read-back (DRAM-sized cases only in the full sweep) */
    static const size_t rb_quick[] = {16384}, rb_full[] = {16384, 262144};
    for (size_t si = 0; si < (full ? 2u : 1u); si++) {
        size_t n = full ? rb_full[si] : rb_quick[si];
        for (int v = 0; v < 8; v++) {
            c = add("readback", bench_mode_find("sdk"), v >= 6 ? (int)best : -1, TG_TIER_EXACT,
                    BL_AOS, n, v, setup_readback, run_readback, teardown_readback);
            snprintf(c->name, sizeof c->name, "readback/%s/%zu", readback_names[v], n);
        }
    }

    /* branch study: fresh patterns every pass, timed by hand */
    static const size_t br_quick[] = {1024, 16384}, br_full[] = {1024, 16384, 262144};
    for (size_t si = 0; si < (full ? 3u : 2u); si++) {
        size_t n = full ? br_full[si] : br_quick[si];
        int iters = n <= 1024 ? 400 : n <= 16384 ? 60 : 10;
        for (int pat = 0; pat < PAT_COUNT; pat++)
            for (int k = 0; k < BK_COUNT; k++) {
                int isa = k == BK_LEGACY_SCALAR || k == BK_SDK_SCALAR ? TG_ISA_SCALAR
                          : k == BK_SDK_SSE2                          ? TG_ISA_SSE2
                          : k == BK_SDK_AVX2 || k == BK_LEGACY_AVX2   ? TG_ISA_AVX2
                          : k == BK_SDK_AVX512 || k == BK_LEGACY_AVX512 ? TG_ISA_AVX512
                                                                        : -1;
                c = add("branch", -1, isa, pat, BL_SOA, n, k, setup_branch, run_branch,
                        teardown_branch);
                c->prepare = prepare_branch;
                c->iterations = iters;
                snprintf(c->name, sizeof c->name, "branch/%s/%s/%zu", bk_names[k],
                         bench_pattern_name(pat), n);
            }
    }

    /* pairs for the speed goals */
    for (int v = 0; v < PG_COUNT; v++) {
        if (v == PG_DIRECT) {
            /* the per-call sizes: one process, kernel and tg_run_soa alternated; every mode
             * of one stage (the quick sweep: n = 1, 8 and 64 but for the first three modes,
             * whose rows predate the others; the full sweep every n) */
            static const char *const first[] = {"sdk", "gl-sphere", "d3d-normal"};
            for (size_t k = 0; k < nm + 3; k++) {
                int mi = k < 3 ? bench_mode_find(first[k]) : (int)(k - 3);
                if (k >= 3 && (strcmp(modes[mi].name, first[0]) == 0 ||
                               strcmp(modes[mi].name, first[1]) == 0 ||
                               strcmp(modes[mi].name, first[2]) == 0))
                    continue;
                if (modes[mi].stages > 1)
                    continue;
                for (size_t n = 1; n <= 64; n *= 2) {
                    if (!full && k >= 3 && n != 1 && n != 8 && n != 64)
                        continue;
                    c = add("pair", mi, (int)best, TG_TIER_EXACT, BL_SOA, n, v, setup_pair,
                            run_pair, teardown_pair);
                    c->prepare = prepare_pair;
                    c->finish = finish_pair;
                    c->iterations = 200;
                    snprintf(c->name, sizeof c->name, "pair/%s-%s/%zu", pair_names[v],
                             modes[mi].name, n);
                }
            }
            continue;
        }
        if (v == PG_NAIVE_MODE || v == PG_PERSTAGE) {
            /* every mode against its naive loop; the mixes' stages as one call each; exact
             * and fast tiers, every size */
            for (size_t mi = 0; mi < nm; mi++) {
                if (v == PG_NAIVE_MODE ? modes[mi].naive < 0 : modes[mi].stages < 2)
                    continue;
                for (int tier = TG_TIER_EXACT; tier <= TG_TIER_FAST; tier++)
                    for (size_t si = 0; si < nsizes; si++) {
                        size_t n = sizes[si];
                        c = add("pair", (int)mi, (int)best, tier, BL_SOA, n, v, setup_pair,
                                run_pair, teardown_pair);
                        c->prepare = prepare_pair;
                        c->finish = finish_pair;
                        c->iterations = n <= 16384 ? 200 : n <= 262144 ? 40 : 8;
                        snprintf(c->name, sizeof c->name, "pair/%s-%s-%s/%zu", pair_names[v],
                                 tier_name(tier), modes[mi].name, n);
                    }
            }
            continue;
        }
        if (v == PG_SCALAR_ISA) {
            /* every mode on every SIMD ISA against the scalar path, L1 */
            for (size_t mi = 0; mi < nm; mi++)
                for (int isa = TG_ISA_SSE2; isa <= TG_ISA_AVX512; isa++) {
                    c = add("pair", (int)mi, isa, TG_TIER_EXACT, BL_SOA, 1024, v, setup_pair,
                            run_pair, teardown_pair);
                    c->prepare = prepare_pair;
                    c->finish = finish_pair;
                    c->iterations = 100;
                    snprintf(c->name, sizeof c->name, "pair/%s-%s-%s/1024", pair_names[v],
                             isa_str(isa), modes[mi].name);
                }
            continue;
        }
        if (v == PG_EXACT_PRECISE) {
            /* L1, L3 (256k) and, in the full sweep, DRAM (16M) */
            for (size_t k = 0; k < sizeof precise_pair_modes / sizeof precise_pair_modes[0]; k++)
                for (size_t si = 0; si < nsizes; si++) {
                    size_t n = sizes[si];
                    if (n == 16384)
                        continue;
                    c = add("pair", bench_mode_find(precise_pair_modes[k]), (int)best,
                            TG_TIER_PRECISE, BL_SOA, n, v, setup_pair, run_pair, teardown_pair);
                    c->prepare = prepare_pair;
                    c->finish = finish_pair;
                    c->iterations = n <= 16384 ? 200 : n <= 262144 ? 40 : 16;
                    snprintf(c->name, sizeof c->name, "pair/%s-%s/%zu", pair_names[v],
                             precise_pair_modes[k], n);
                }
            continue;
        }
        for (size_t si = 0; si < nsizes; si++) {
            size_t n = sizes[si];
            int l1_only = v == PG_SCALAR_SDK || v == PG_NAIVE_GL_FAST ||
                          v == PG_NAIVE_GL_EXACT || v == PG_AOSCOPY_GL;
            if ((l1_only && n != 1024) || (v == PG_COPYSTREAM_SDK && n < 262144) ||
                ((v == PG_COPY_SDK_FAST || v == PG_NAIVE_SDK_FAST) && n > 16384))
                continue;
            c = add("pair", -1, (int)best, TG_TIER_EXACT, BL_SOA, n, v, setup_pair, run_pair,
                    teardown_pair);
            c->prepare = prepare_pair;
            c->finish = finish_pair;
            c->iterations = n <= 16384 ? 200 : n <= 262144 ? 40 : 8;
            snprintf(c->name, sizeof c->name, "pair/%s/%zu", pair_names[v], n);
        }
    }

    /* per-call overhead, every mode (the first three first, as before) */
    static const char *const call_modes[] = {"sdk", "gl-sphere", "d3d-normal"};
    for (size_t k = 0; k < nm + 3; k++) {
        int mi = k < 3 ? bench_mode_find(call_modes[k]) : (int)(k - 3);
        if (k >= 3 && (strcmp(modes[mi].name, call_modes[0]) == 0 ||
                       strcmp(modes[mi].name, call_modes[1]) == 0 ||
                       strcmp(modes[mi].name, call_modes[2]) == 0))
            continue;
        c = add("call", mi, best, TG_TIER_EXACT, BL_SOA, 64, 1, setup_call, run_texgen,
                teardown_texgen);
        snprintf(c->name, sizeof c->name, "call/%s/%s/0", modes[mi].name, isa_str(best));
        for (size_t n = 1; n <= 64; n *= 2) {
            c = add("call", mi, best, TG_TIER_EXACT, BL_SOA, n, 0, setup_call, run_texgen,
                    teardown_texgen);
            snprintf(c->name, sizeof c->name, "call/%s/%s/%zu", modes[mi].name, isa_str(best), n);
        }
    }

    *out = table;
    return ntable;
}
