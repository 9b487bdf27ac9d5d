/* tier_errors.c - the error of every tier on every ISA against the oracle, per mode.
 *
 * For every mode of tests/isa_cases.h (the table test_isa.c checks), runs many seeded ordinary
 * vertices (default 200000) through a plan forced onto each ISA the CPU supports, at each tier
 * (exact, fast, approx, precise; the scalar ISA computes exact in the fast and approx tiers and
 * has its own precise one), and measures against tests/oracle.c (the precise tier, whose
 * errors are near float's own rounding, against its long-double build, oracle_eval_ld):
 *  - the maximum absolute error over the compared components;
 *  - the maximum scaled error max|got - want| / max(1, |want|inf), the measure whose bound
 *    test_isa.c enforces (equal to the absolute error for unit-range modes);
 *  - for the unit-range modes (sphere maps, SDK mappings), the absolute error in texels of a
 *    1024x1024 map (abs * 1024);
 *  - for sphere maps, the same over a near-singular set (default 50000 vertices whose
 *    reflection vector is within 0.1 of the singular direction, down to 1e-7), where the
 *    mapping is discontinuous and no tier can be accurate; only range and finiteness are
 *    guaranteed there.
 * Prints Markdown tables, the last one the rows of README.md's tier table. Options: -n N,
 * -near N, -m SUBSTRING (only modes whose name contains it). TEXGEN_SEED sets the seed.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isa_cases.h"

#define NTIERS 4 /* exact, fast, approx, precise: the tg_tier values */
#define NISAS 4
#define PRECISE TG_TIER_PRECISE

/* The oracle the precise tier is measured against, and its name in the output; the bound
 * tests/test_precise.c enforces on it (PB: scaled, ordinary vertices). */
#define PRECISE_ORACLE oracle_eval_ld
#define PRECISE_ORACLE_NAME "the long-double oracle (tests/oracle_ld.c)"
#define PRECISE_BOUND "1.2e-7"

static const char *tier_name(int t)
{
    return t == TG_TIER_EXACT    ? "exact"
           : t == TG_TIER_FAST   ? "fast"
           : t == TG_TIER_APPROX ? "approx"
                                 : "precise";
}

/* the scalar ISA runs this tier's own code (exact and precise), not exact in its place */
static int scalar_runs(int ti)
{
    return ti == TG_TIER_EXACT || ti == PRECISE;
}

typedef struct cell {
    int run;
    double abs, scaled, near_abs;
    int near_out_of_range; /* near-set outputs NaN or outside [0,1] */
    int bits_differ;       /* exact and precise tiers: not bit-identical to scalar's */
} cell;

typedef struct mode_result {
    cell c[NTIERS][NISAS];
    size_t n_ordinary, n_near;
} mode_result;

static void fill_nan(float *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        p[i] = NAN;
}

/* runs d through (mode, tier, isa) into out[4] (n floats each, pre-filled with NaN) */
static int run(const ic_mode *m, tg_tier tier, tg_isa isa, const ic_data *d, float *out[4])
{
    tg_state st = m->st;
    st.tier = tier;
    tg_plan *p;
    if (tg_plan_create(&st, &p) != TG_OK)
        return -1;
    if (tg_plan_set_isa(p, isa) != TG_OK) {
        tg_plan_destroy(p);
        return -1;
    }
    tg_soa_in in;
    ic_soa_in(m, d, 0, &in);
    tg_soa_out o;
    memset(&o, 0, sizeof o);
    o.count = m->ncomp;
    for (uint32_t c = 0; c < m->ncomp; c++) {
        fill_nan(out[c], d->n);
        o.c[c] = out[c];
    }
    tg_status s = tg_run_soa(p, &in, &o, d->n);
    tg_plan_destroy(p);
    return s == TG_OK ? 0 : -1;
}

static void oracle_all(const ic_mode *m, const ic_data *d, double (*want)[4],
                       int (*eval)(const tg_state *, const oracle_vertex *, double[4]))
{
    for (size_t i = 0; i < d->n; i++) {
        oracle_vertex v;
        ic_oracle_vertex(m, d, i, (double)NAN, &v);
        if (eval(&m->st, &v, want[i]) != 0) {
            fprintf(stderr, "oracle rejects mode %s\n", m->name);
            exit(1);
        }
    }
}

static const char *fmt_err(char *buf, size_t len, double e)
{
    if (e == 0.0)
        snprintf(buf, len, "0");
    else
        snprintf(buf, len, "%.1e", e);
    return buf;
}

/* texels of a 1024x1024 map: three decimals, or two digits where those would read 0.000 */
static const char *fmt_texels(char *buf, size_t len, double abs_err)
{
    double t = abs_err * 1024.0;
    if (t == 0.0 || t >= 0.0005)
        snprintf(buf, len, "%.3f", t);
    else
        snprintf(buf, len, "%.1e", t);
    return buf;
}

/* the maximum over all modes of (tier ti, ISA k): scaled error (and its mode), unit-range abs */
static void tier_max(const mode_result *res, const ic_table *t, int ti, int k, double *ms,
                     double *mu, const char **worst)
{
    *ms = 0, *mu = 0, *worst = "-";
    for (size_t mi = 0; mi < t->count; mi++) {
        const cell *c = &res[mi].c[ti][k];
        if (!c->run)
            continue;
        if (c->scaled > *ms)
            *ms = c->scaled, *worst = t->m[mi].name;
        if (t->m[mi].unit && c->abs > *mu)
            *mu = c->abs;
    }
}

int main(int argc, char **argv)
{
    size_t n = 200000, nn = 50000;
    const char *filter = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-n") == 0 && i + 1 < argc)
            n = (size_t)strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "-near") == 0 && i + 1 < argc)
            nn = (size_t)strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "-m") == 0 && i + 1 < argc)
            filter = argv[++i];
        else {
            fprintf(stderr, "usage: %s [-n vertices] [-near vertices] [-m mode-substring]\n",
                    argv[0]);
            return 2;
        }
    }
    uint64_t seed = tu_seed();
    ic_table t;
    ic_build(&t, seed);
    int have[NISAS];
    for (int k = 0; k < NISAS; k++)
        have[k] = tg_isa_supported((tg_isa)k);

    mode_result *res = calloc(t.count, sizeof *res);
    size_t nmax = n > nn ? n : nn;
    float *out[4], *ref[4];
    for (int c = 0; c < 4; c++) {
        out[c] = malloc((nmax ? nmax : 1) * sizeof(float));
        ref[c] = malloc((nmax ? nmax : 1) * sizeof(float));
        if (!out[c] || !ref[c])
            return 1;
    }
    double(*want)[4] = malloc((nmax ? nmax : 1) * sizeof *want);
    double(*want_p)[4] = malloc((nmax ? nmax : 1) * sizeof *want_p); /* PRECISE_ORACLE */
    if (!res || !want || !want_p)
        return 1;

    for (size_t mi = 0; mi < t.count; mi++) {
        const ic_mode *m = &t.m[mi];
        if (filter && !strstr(m->name, filter))
            continue;
        mode_result *r = &res[mi];
        uint64_t ms = seed ^ (UINT64_C(0x9FB21C651E98DF25) * (uint64_t)(mi + 1));
        for (int set = 0; set < 2; set++) {
            if (set == 1 && (m->sphere <= 0 || !m->unit || nn == 0))
                break;
            ic_data d;
            ic_generate(m, ms ^ (uint64_t)set, set ? nn : n, 0, set ? 1 : 0, &d);
            oracle_all(m, &d, want, oracle_eval);
            oracle_all(m, &d, want_p, PRECISE_ORACLE);
            for (size_t i = 0; i < d.n; i++) {
                if (d.cls[i] == IC_ORDINARY && set == 0)
                    r->n_ordinary++;
                if (d.cls[i] == IC_NEAR && set == 1)
                    r->n_near++;
            }
            for (int ti = 0; ti < NTIERS; ti++) {
                double(*w)[4] = ti == PRECISE ? want_p : want;
                for (int k = 0; k < NISAS; k++) {
                    if (!have[k])
                        continue;
                    cell *c = &r->c[ti][k];
                    if (run(m, (tg_tier)ti, (tg_isa)k, &d, out) != 0) {
                        fprintf(stderr, "mode %s tier %s isa %s: run failed\n", m->name,
                                tier_name(ti), tg_isa_name((tg_isa)k));
                        return 1;
                    }
                    c->run = 1;
                    /* the bit-identical tiers: every ISA against the scalar ISA's bits */
                    if (scalar_runs(ti) && k == 0)
                        for (uint32_t cc = 0; cc < m->ncomp; cc++)
                            memcpy(ref[cc], out[cc], d.n * sizeof(float));
                    if (scalar_runs(ti) && k > 0 && have[0])
                        for (uint32_t cc = 0; cc < m->ncomp; cc++)
                            if (memcmp(ref[cc], out[cc], d.n * sizeof(float)) != 0)
                                c->bits_differ = 1;
                    for (size_t i = 0; i < d.n; i++) {
                        float got[4];
                        for (uint32_t cc = 0; cc < m->ncomp; cc++)
                            got[cc] = out[cc][i];
                        if (set == 0 && d.cls[i] == IC_ORDINARY) {
                            double ea = ic_abs_err(m, w[i], got);
                            double es = ic_scaled_err(m, w[i], got);
                            if (ea > c->abs)
                                c->abs = ea;
                            if (es > c->scaled)
                                c->scaled = es;
                        } else if (set == 1 && d.cls[i] == IC_NEAR) {
                            for (int cc = 0; cc < 2; cc++) {
                                double e = tu_abs_err((double)got[cc], w[i][cc]);
                                if (e > c->near_abs)
                                    c->near_abs = e;
                                if (!(got[cc] >= 0.0f && got[cc] <= 1.0f))
                                    c->near_out_of_range = 1;
                            }
                        }
                    }
                }
            }
            ic_data_free(&d);
        }
    }

    /* ---- tables ---- */
    printf("# texgen tier errors against the oracle\n\n");
    printf("seed %llu (TEXGEN_SEED), %zu ordinary vertices per mode, %zu near-singular per "
           "sphere-map mode; ISAs:",
           (unsigned long long)seed, n, nn);
    for (int k = 0; k < NISAS; k++)
        printf(" %s%s", tg_isa_name((tg_isa)k), have[k] ? "" : " (not on this CPU)");
    printf(".\n\n");
    printf("Oracle: exact, fast and approx against the double oracle (tests/oracle.c); precise "
           "against %s.\n\n", PRECISE_ORACLE_NAME);
    for (int ti = 0; ti < NTIERS; ti++) {
        if (!scalar_runs(ti))
            continue;
        int same = 1;
        for (size_t mi = 0; mi < t.count; mi++)
            for (int k = 1; k < NISAS; k++)
                same &= !res[mi].c[ti][k].bits_differ;
        char what[64];
        snprintf(what, sizeof what, "%c%s tier", tier_name(ti)[0] - 'a' + 'A', tier_name(ti) + 1);
        if (!have[0])
            printf("%s: not compared (no scalar run).\n\n", what);
        else
            printf("%s: %s.\n\n", what,
                   same ? "bit-identical to the scalar ISA's bits on every ISA and mode"
                        : "NOT bit-identical to scalar somewhere (see the per-mode table)");
    }

    /* summary per tier x ISA */
    printf("## Summary: maximum over all modes\n\n");
    printf("Scaled error = max|got - want| / max(1, |want|inf) over ordinary vertices (the "
           "measure test_isa bounds); unit-range modes (sphere maps, SDK) also as absolute "
           "error and texels of a 1024x1024 map. The scalar ISA computes exact in the fast and "
           "approx tiers.\n\n");
    printf("| tier | ISA | max scaled error (mode) | unit-range max abs error | texels |\n");
    printf("|---|---|---|---|---|\n");
    for (int ti = 0; ti < NTIERS; ti++)
        for (int k = 0; k < NISAS; k++) {
            if (!have[k])
                continue;
            double ms, mu;
            const char *worst;
            tier_max(res, &t, ti, k, &ms, &mu, &worst);
            char b1[32], b2[32], b3[32];
            printf("| %s | %s | %s (%s) | %s | %s |\n", tier_name(ti), tg_isa_name((tg_isa)k),
                   fmt_err(b1, sizeof b1, ms), worst, fmt_err(b2, sizeof b2, mu),
                   fmt_texels(b3, sizeof b3, mu));
        }

    /* per mode */
    printf("\n## Per mode: maximum absolute error (texels of 1024x1024 for unit-range modes)\n\n");
    printf("`exact` and `precise` are one column each when every ISA gives the scalar ISA's bits "
           "(marked `!=` where not; the maximum over the ISAs). The scalar ISA computes exact in "
           "the fast and approx tiers, so they have no scalar column.\n\n");
    printf("| mode | exact | precise |");
    for (int ti = 1; ti < NTIERS; ti++)
        for (int k = 1; k < NISAS; k++)
            if (have[k] && !scalar_runs(ti))
                printf(" %s %s |", tier_name(ti), tg_isa_name((tg_isa)k));
    printf("\n|---|---|---|");
    for (int ti = 1; ti < NTIERS; ti++)
        for (int k = 1; k < NISAS; k++)
            if (have[k] && !scalar_runs(ti))
                printf("---|");
    printf("\n");
    for (size_t mi = 0; mi < t.count; mi++) {
        const ic_mode *m = &t.m[mi];
        const mode_result *r = &res[mi];
        int any = 0;
        for (int k = 0; k < NISAS; k++)
            any |= r->c[0][k].run;
        if (!any)
            continue;
        char b[32];
        printf("| %s |", m->name);
        for (int ti = 0; ti < NTIERS; ti += PRECISE) { /* exact, then precise */
            double ex = 0;
            int differ = 0;
            for (int k = 0; k < NISAS; k++)
                if (have[k]) {
                    ex = fmax(ex, r->c[ti][k].abs);
                    differ |= r->c[ti][k].bits_differ;
                }
            printf(" %s%s", differ ? "!= " : "", fmt_err(b, sizeof b, ex));
            if (m->unit)
                printf(" (%.4f)", ex * 1024.0);
            printf(" |");
        }
        for (int ti = 1; ti < NTIERS; ti++)
            for (int k = 1; k < NISAS; k++) {
                if (!have[k] || scalar_runs(ti))
                    continue;
                const cell *c = &r->c[ti][k];
                printf(" %s", fmt_err(b, sizeof b, c->abs));
                if (m->unit)
                    printf(" (%.4f)", c->abs * 1024.0);
                printf(" |");
            }
        printf("\n");
    }

    /* near-singular */
    printf("\n## Sphere maps near the singular direction: maximum absolute error of s, t\n\n");
    printf("Vertices whose reflection vector is within 0.1 of the singular direction (built down "
           "to 1e-7 from it). The mapping is discontinuous there, so the error is not bounded "
           "in any tier; what is guaranteed is s, t finite in [0,1] (`range!` marks a "
           "violation).\n\n");
    printf("| mode | near vertices | exact | precise |");
    for (int ti = 1; ti < NTIERS; ti++)
        for (int k = 1; k < NISAS; k++)
            if (have[k] && !scalar_runs(ti))
                printf(" %s %s |", tier_name(ti), tg_isa_name((tg_isa)k));
    printf("\n|---|---|---|---|");
    for (int ti = 1; ti < NTIERS; ti++)
        for (int k = 1; k < NISAS; k++)
            if (have[k] && !scalar_runs(ti))
                printf("---|");
    printf("\n");
    for (size_t mi = 0; mi < t.count; mi++) {
        const ic_mode *m = &t.m[mi];
        const mode_result *r = &res[mi];
        int any = 0;
        for (int k = 0; k < NISAS; k++)
            any |= r->c[0][k].run;
        if (!any || m->sphere <= 0 || !m->unit || !r->n_near)
            continue;
        char b[32];
        printf("| %s | %zu |", m->name, r->n_near);
        for (int ti = 0; ti < NTIERS; ti += PRECISE) {
            double ex = 0;
            int oor = 0;
            for (int k = 0; k < NISAS; k++)
                if (have[k]) {
                    ex = fmax(ex, r->c[ti][k].near_abs);
                    oor |= r->c[ti][k].near_out_of_range;
                }
            printf(" %s%s |", fmt_err(b, sizeof b, ex), oor ? " range!" : "");
        }
        for (int ti = 1; ti < NTIERS; ti++)
            for (int k = 1; k < NISAS; k++) {
                if (!have[k] || scalar_runs(ti))
                    continue;
                const cell *c = &r->c[ti][k];
                printf(" %s%s |", fmt_err(b, sizeof b, c->near_abs),
                       c->near_out_of_range ? " range!" : "");
            }
        printf("\n");
    }

    /* README.md's tier table: the ISAs of a tier with the same printed figures share a row */
    printf("\n## README.md's tier table (ISAs with the same figures in one row)\n\n");
    printf("The enforced bounds: test_isa.c's for exact, fast and approx (not read here), "
           "test_precise.c's for precise.\n\n");
    printf("| tier | ISA | max scaled error, all modes | unit-range max abs | in texels of "
           "1024x1024 | enforced bound (scaled) |\n");
    printf("|---|---|---|---|---|---|\n");
    static const int readme_order[NTIERS] = {TG_TIER_EXACT, TG_TIER_FAST, TG_TIER_APPROX,
                                             TG_TIER_PRECISE};
    for (int oi = 0; oi < NTIERS; oi++) {
        int ti = readme_order[oi];
        char fs[NISAS][3][32];
        int done[NISAS] = {0}, nhave = 0;
        for (int k = 0; k < NISAS; k++) {
            double ms, mu;
            const char *worst;
            nhave += have[k];
            tier_max(res, &t, ti, k, &ms, &mu, &worst);
            fmt_err(fs[k][0], sizeof fs[k][0], ms);
            fmt_err(fs[k][1], sizeof fs[k][1], mu);
            fmt_texels(fs[k][2], sizeof fs[k][2], mu);
        }
        for (int k = 0; k < NISAS; k++) {
            if (!have[k] || done[k])
                continue;
            char isas[96] = "";
            int cnt = 0;
            for (int j = k; j < NISAS; j++)
                if (have[j] && !done[j] && strcmp(fs[j][0], fs[k][0]) == 0 &&
                    strcmp(fs[j][1], fs[k][1]) == 0 && strcmp(fs[j][2], fs[k][2]) == 0) {
                    done[j] = 1;
                    snprintf(isas + strlen(isas), sizeof isas - strlen(isas), "%s%s",
                             cnt++ ? ", " : "", tg_isa_name((tg_isa)j));
                }
            printf("| %s | %s | %s | %s | %s | %s |\n", tier_name(ti),
                   cnt == nhave && nhave == NISAS ? "every ISA" : isas, fs[k][0], fs[k][1],
                   fs[k][2], ti == PRECISE ? PRECISE_BOUND " (test_precise.c)" : "-");
        }
    }
    for (int c = 0; c < 4; c++) {
        free(out[c]);
        free(ref[c]);
    }
    free(want);
    free(want_p);
    free(res);
    ic_table_free(&t);
    return 0;
}
