/* accuracy.c - max error of each (mode, ISA, tier: exact, fast, approx, precise) and of the
 * naive loops (gcc's from the spec, and the two in Mesa's float order) against the
 * double-precision oracle of the tests (tests/oracle.c, compiled into the harness); and each
 * naive loop against texgen's exact tier (bench_naive_check), so that a wrong loop is never
 * timed.
 *
 * Over the first BENCH_ACC_N vertices of the pool (the sweep's inputs). Excluded, as in
 * tests/isa_cases.h: sphere-map vertices whose reflection vector lies within 0.1 of the map's
 * singular direction (the mapping is discontinuous there and no tier can be accurate), and
 * legacy-loop vertices with |camera-space normal z| < 1e-4 (the skip decision may differ). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "oracle.h"

static bench_acc cache[BENCH_MAX_MODES][4][4];
static bench_acc cache_naive[BENCH_NAIVE_MAX];

static int excluded(const bench_mode *m, const oracle_vertex *v)
{
    if (m->sphere) {
        tg_state st = m->st;
        if (st.api == TG_API_D3D) {
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
            st.stage[0].ttff = TG_TTFF_DISABLE;
        } else {
            st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = st.stage[0].gl_texgen[2] =
                TG_GL_REFLECTION_MAP;
            st.stage[0].gl_texgen[3] = TG_GL_NONE;
        }
        double r[4];
        if (oracle_eval(&st, v, r) != 0)
            return 1;
        double dz = r[2] - (double)m->sphere;
        if (sqrt(r[0] * r[0] + r[1] * r[1] + dz * dz) < 0.1)
            return 1;
    }
    if (m->legacy) {
        const float *w = m->st.world[0], *vw = m->st.view;
        double z = 0.0;
        for (int r = 0; r < 3; r++) {
            double wv = 0.0; /* (World*View)[r][2] */
            for (int k = 0; k < 4; k++)
                wv += (double)w[4 * r + k] * (double)vw[4 * k + 2];
            z += (r == 0 ? v->nx : r == 1 ? v->ny : v->nz) * wv;
        }
        if (fabs(z) < 1e-4)
            return 1;
    }
    return 0;
}

static void load_vertex(const bench_mode *m, const bench_pool *p, size_t i, oracle_vertex *v)
{
    memset(v, 0, sizeof *v);
    v->x = (double)p->s[BP_X][i], v->y = (double)p->s[BP_Y][i], v->z = (double)p->s[BP_Z][i];
    v->nx = (double)p->s[BP_NX][i], v->ny = (double)p->s[BP_NY][i];
    v->nz = (double)p->s[BP_NZ][i];
    if (m->tex_is_normal) {
        v->tex[0] = v->nx, v->tex[1] = v->ny, v->tex[2] = v->nz;
    } else {
        v->tex[0] = (double)p->s[BP_T0][i], v->tex[1] = (double)p->s[BP_T1][i];
        v->tex[2] = (double)p->s[BP_T2][i];
    }
    v->tex_count = m->tex_count;
    v->old_uv[0] = v->old_uv[1] = 0.0; /* outputs are pre-filled with 0 */
}

/* errors of the outputs against the oracle: out[c][i] for c < m->ncheck (one stage), or every
 * stage's outputs, stage after stage (a mix; each stage reads texcoord set 0, the only set the
 * mixes have) */
static bench_acc measure(const bench_mode *m, const bench_pool *p, float *const *out, size_t n)
{
    bench_acc a;
    memset(&a, 0, sizeof a);
    for (size_t i = 0; i < n; i++) {
        oracle_vertex v;
        load_vertex(m, p, i, &v);
        if (excluded(m, &v)) {
            a.excluded++;
            continue;
        }
        double mag = 1.0, e = 0.0;
        uint32_t k = 0;
        for (uint32_t s = 0; s < m->stages; s++) {
            double want[4];
            if (oracle_eval_stage(&m->st, s, &v, want) != 0)
                return a; /* invalid */
            uint32_t nc = m->stages > 1 ? m->counts[s] : m->ncheck;
            for (uint32_t c = 0; c < nc; c++) {
                double g = (double)out[k + c][i];
                double d = isnan(g) || isnan(want[c]) ? (double)INFINITY : fabs(g - want[c]);
                if (d > e)
                    e = d;
                if (fabs(want[c]) > mag)
                    mag = fabs(want[c]);
            }
            k += m->counts[s];
        }
        if (e > a.max_abs)
            a.max_abs = e;
        if (e / mag > a.max_scaled)
            a.max_scaled = e / mag;
        a.used++;
    }
    a.valid = 1;
    return a;
}

/* two sets of output arrays: texgen's and a naive loop's */
static float *outs[BENCH_MAX_OUT], *outs2[BENCH_MAX_OUT];

static void alloc_outs(void)
{
    if (!outs[0])
        for (int c = 0; c < BENCH_MAX_OUT; c++) {
            outs[c] = malloc(BENCH_ACC_N * sizeof(float));
            outs2[c] = malloc(BENCH_ACC_N * sizeof(float));
            if (!outs[c] || !outs2[c])
                abort();
        }
}

static void clear_outs(float *const *o)
{
    for (int c = 0; c < BENCH_MAX_OUT; c++)
        memset(o[c], 0, BENCH_ACC_N * sizeof(float));
}

/* texgen on (mode, isa, tier) over the first BENCH_ACC_N vertices into o (cleared first) */
static int run_texgen(const bench_mode *m, const bench_pool *p, tg_isa isa, tg_tier tier,
                      float *const *o)
{
    tg_state st = m->st;
    st.tier = tier;
    tg_plan *plan;
    if (tg_plan_create(&st, &plan) != TG_OK)
        return -1;
    if (tg_plan_set_isa(plan, isa) != TG_OK) {
        tg_plan_destroy(plan);
        return -1;
    }
    clear_outs(o);
    tg_soa_in in;
    bench_mode_soa_in(m, p, &in);
    tg_soa_out so[TG_MAX_STAGES];
    bench_mode_soa_out(m, o, so);
    tg_status s = tg_run_soa(plan, &in, so, BENCH_ACC_N);
    tg_plan_destroy(plan);
    return s == TG_OK ? 0 : -1;
}

bench_acc bench_accuracy(int mode, tg_isa isa, tg_tier tier)
{
    bench_acc none;
    memset(&none, 0, sizeof none);
    if (mode < 0 || mode >= BENCH_MAX_MODES || (unsigned)isa > 3u || (unsigned)tier > 3u)
        return none;
    bench_acc *slot = &cache[mode][isa][tier];
    if (slot->valid)
        return *slot;
    const bench_mode *modes;
    bench_modes(&modes);
    const bench_mode *m = &modes[mode];
    const bench_pool *p = bench_pool_get(BENCH_ACC_N);
    alloc_outs();
    if (run_texgen(m, p, isa, tier, outs) != 0)
        return none;
    *slot = measure(m, p, outs, BENCH_ACC_N);
    return *slot;
}

/* the naive loop `which` over the first BENCH_ACC_N vertices into o (cleared first) */
static const bench_mode *run_naive(int which, const bench_pool *p, float *const *o)
{
    const bench_mode *modes;
    bench_modes(&modes);
    int mi = bench_mode_find(bench_naive_mode(which));
    if (mi < 0)
        return NULL;
    const bench_mode *m = &modes[mi];
    bench_naive_args a;
    bench_naive_setup(m, p, o, &a);
    clear_outs(o);
    bench_naive_loop(which)(&a, BENCH_ACC_N);
    return m;
}

bench_acc bench_accuracy_naive(int which)
{
    bench_acc none;
    memset(&none, 0, sizeof none);
    if (which < 0 || which >= bench_naive_count())
        return none;
    if (cache_naive[which].valid)
        return cache_naive[which];
    const bench_pool *p = bench_pool_get(BENCH_ACC_N);
    alloc_outs();
    const bench_mode *m = run_naive(which, p, outs);
    if (!m)
        return none;
    cache_naive[which] = measure(m, p, outs, BENCH_ACC_N);
    return cache_naive[which];
}

static bench_naive_diff cache_check[BENCH_NAIVE_MAX][4];

bench_naive_diff bench_naive_check(int which, tg_isa isa)
{
    bench_naive_diff r;
    memset(&r, 0, sizeof r);
    if (which < 0 || which >= bench_naive_count() || (unsigned)isa > 3u)
        return r;
    bench_naive_diff *slot = &cache_check[which][isa];
    if (slot->valid)
        return *slot;
    const bench_pool *p = bench_pool_get(BENCH_ACC_N);
    alloc_outs();
    const bench_mode *m = run_naive(which, p, outs2);
    if (!m || run_texgen(m, p, isa, TG_TIER_EXACT, outs) != 0)
        return r; /* not valid, not ok */
    for (size_t i = 0; i < BENCH_ACC_N; i++) {
        oracle_vertex v;
        load_vertex(m, p, i, &v);
        if (excluded(m, &v)) {
            r.excluded++;
            continue;
        }
        for (uint32_t k = 0; k < m->outs; k++) {
            double g = (double)outs2[k][i], w = (double)outs[k][i];
            double d = isnan(g) && isnan(w) ? 0.0
                       : isnan(g) || isnan(w) ? (double)INFINITY
                                              : fabs(g - w) / fmax(1.0, fabs(w));
            if (d > r.max_rel)
                r.max_rel = d, r.vertex = i, r.output = k, r.naive = g, r.texgen = w;
        }
        r.compared++;
    }
    r.valid = 1;
    r.ok = r.compared > 0 && r.max_rel <= BENCH_NAIVE_TOL;
    *slot = r;
    return r;
}
