/* accuracy.c - max error of each (mode, ISA, tier: exact, fast, approx, precise) and of the
 * naive loops (gcc's from the spec, and the two in Mesa's float order) against the
 * double-precision oracle of the tests (tests/oracle.c, compiled into the harness).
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

static bench_acc cache[16][4][4];
static bench_acc cache_naive[BENCH_NAIVE_COUNT];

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
    }
    v->tex_count = m->tex_count;
    v->old_uv[0] = v->old_uv[1] = 0.0; /* outputs are pre-filled with 0 */
}

/* errors of out[c][i] (c < m->ncheck) against the oracle */
static bench_acc measure(const bench_mode *m, const bench_pool *p, float *const out[4], size_t n)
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
        double want[4];
        if (oracle_eval(&m->st, &v, want) != 0)
            return a; /* invalid */
        double mag = 1.0, e = 0.0;
        for (uint32_t c = 0; c < m->ncheck; c++) {
            double g = (double)out[c][i];
            double d = isnan(g) || isnan(want[c]) ? (double)INFINITY : fabs(g - want[c]);
            if (d > e)
                e = d;
            if (fabs(want[c]) > mag)
                mag = fabs(want[c]);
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

static float *outs[4];

static void alloc_outs(void)
{
    if (!outs[0])
        for (int c = 0; c < 4; c++)
            outs[c] = malloc(BENCH_ACC_N * sizeof(float));
}

static void clear_outs(void)
{
    for (int c = 0; c < 4; c++)
        memset(outs[c], 0, BENCH_ACC_N * sizeof(float));
}

bench_acc bench_accuracy(int mode, tg_isa isa, tg_tier tier)
{
    bench_acc none;
    memset(&none, 0, sizeof none);
    if (mode < 0 || mode >= 16 || (unsigned)isa > 3u || (unsigned)tier > 3u)
        return none;
    bench_acc *slot = &cache[mode][isa][tier];
    if (slot->valid)
        return *slot;
    const bench_mode *modes;
    bench_modes(&modes);
    const bench_mode *m = &modes[mode];
    const bench_pool *p = bench_pool_get(BENCH_ACC_N);
    tg_state st = m->st;
    st.tier = tier;
    tg_plan *plan;
    if (tg_plan_create(&st, &plan) != TG_OK)
        return none;
    if (tg_plan_set_isa(plan, isa) != TG_OK) {
        tg_plan_destroy(plan);
        return none;
    }
    alloc_outs();
    clear_outs();
    tg_soa_in in;
    bench_mode_soa_in(m, p, &in);
    tg_soa_out o;
    memset(&o, 0, sizeof o);
    o.count = m->count;
    for (uint32_t c = 0; c < m->count; c++)
        o.c[c] = outs[c];
    tg_status s = tg_run_soa(plan, &in, &o, BENCH_ACC_N);
    tg_plan_destroy(plan);
    if (s != TG_OK)
        return none;
    *slot = measure(m, p, outs, BENCH_ACC_N);
    return *slot;
}

bench_acc bench_accuracy_naive(int which)
{
    bench_acc none;
    memset(&none, 0, sizeof none);
    if (which < 0 || which >= BENCH_NAIVE_COUNT)
        return none;
    if (cache_naive[which].valid)
        return cache_naive[which];
    const bench_mode *modes;
    bench_modes(&modes);
    int mi = bench_mode_find(bench_naive_mode(which));
    const bench_mode *m = &modes[mi];
    const bench_pool *p = bench_pool_get(BENCH_ACC_N);
    alloc_outs();
    clear_outs();
    if (which < 2) {
        float wv[16];
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0.0;
                for (int k = 0; k < 4; k++)
                    s += (double)m->st.world[0][4 * i + k] * (double)m->st.view[4 * k + j];
                wv[4 * i + j] = (float)s;
            }
        (which == 0 ? naive_sdk : naive_sdk_legacy)(wv, p->s[BP_NX], p->s[BP_NY], p->s[BP_NZ],
                                                    outs[0], outs[1], BENCH_ACC_N);
    } else {
        float nm[9];
        bench_normal_matrix(m->st.modelview, nm);
        const float *const *s = (const float *const *)p->s;
        if (which == BENCH_NAIVE_GL_SPHERE)
            naive_gl_sphere(m->st.modelview, nm, s[BP_X], s[BP_Y], s[BP_Z], s[BP_NX], s[BP_NY],
                            s[BP_NZ], outs[0], outs[1], BENCH_ACC_N);
        else if (which == BENCH_NAIVE_GL_SPHERE_MESA)
            naive_gl_sphere_mesa(m->st.modelview, nm, s[BP_X], s[BP_Y], s[BP_Z], s[BP_NX],
                                 s[BP_NY], s[BP_NZ], outs[0], outs[1], BENCH_ACC_N);
        else
            naive_gl_reflection_mesa(m->st.modelview, nm, s[BP_X], s[BP_Y], s[BP_Z], s[BP_NX],
                                     s[BP_NY], s[BP_NZ], outs[0], outs[1], outs[2],
                                     BENCH_ACC_N);
    }
    cache_naive[which] = measure(m, p, outs, BENCH_ACC_N);
    return cache_naive[which];
}
