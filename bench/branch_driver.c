/* branch_driver.c - a small driver for scripts/branch_sim.sh: runs the SDK kernels over fresh
 * z-sign patterns so that `valgrind --tool=cachegrind --branch-sim=yes` can count the simulated
 * mispredictions per function (cg_annotate), next to the expected count printed here.
 *
 *   branch_driver [-n N] [-p PASSES] [-k KERNEL] PATTERN...
 *
 * For each pattern and each kernel, PASSES passes over N vertices, each with a fresh pattern
 * (bench_pattern_next). Kernels (the function cachegrind attributes them to):
 *   legacy-scalar  fused_sdk_legacy          the published loop, a real branch per vertex
 *   sdk-scalar     fused_sdk                 the branchless mapping, scalar
 *   sdk-simd       fused_sdk_<isa>_0         the branchless mapping on tg_isa_active()
 *   legacy-simd    fused_sdk_legacy_<isa>_0  the z-check as a lane mask (masked stores)
 * -k runs only that kernel (one valgrind run per kernel attributes every SIMD helper the
 * compiler split out, e.g. sdk_vec_<isa>_0.constprop.0, to the right kernel).
 * Valgrind 3.19 has no AVX-512: run with TEXGEN_ISA=avx2 (or sse2, scalar).
 * Output, one line per pattern and kernel:
 *   pattern kernel isa n passes branches expected skipped
 * where branches = n * passes z-checks and expected = the sum over passes of the best
 * predictor's mispredictions (the minority count for random patterns, sign changes for meshes). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"

static const char *const kernels[] = {"legacy-scalar", "sdk-scalar", "sdk-simd", "legacy-simd"};

static tg_plan *plan_for(const float *m, int legacy, tg_isa isa)
{
    tg_state st;
    tg_state_init_d3d(&st);
    memcpy(st.world[0], m, sizeof st.world[0]);
    st.stage[0].texcoord_index = legacy ? TG_TCI_LEGACY_SDK_SPHEREMAP : TG_TCI_SDK_SPHEREMAP;
    tg_plan *p;
    if (tg_plan_create(&st, &p) != TG_OK || tg_plan_set_isa(p, isa) != TG_OK) {
        fprintf(stderr, "branch_driver: cannot create the plan\n");
        exit(1);
    }
    return p;
}

int main(int argc, char **argv)
{
    size_t n = 16384;
    int passes = 8;
    const char *only = NULL;
    int i = 1;
    for (; i < argc && argv[i][0] == '-'; i++) {
        if (strcmp(argv[i], "-n") == 0 && i + 1 < argc)
            n = (size_t)strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "-p") == 0 && i + 1 < argc)
            passes = atoi(argv[++i]);
        else if (strcmp(argv[i], "-k") == 0 && i + 1 < argc)
            only = argv[++i];
        else {
            fprintf(stderr, "usage: branch_driver [-n N] [-p PASSES] [-k KERNEL] PATTERN...\n");
            return 2;
        }
    }
    if (i == argc) {
        fprintf(stderr, "patterns:");
        for (int p = 0; p < PAT_COUNT; p++)
            fprintf(stderr, " %s", bench_pattern_name(p));
        fprintf(stderr, "\n");
        return 2;
    }
    tg_isa simd = tg_isa_active();
    for (; i < argc; i++) {
        int pat = bench_pattern_find(argv[i]);
        if (pat < 0) {
            fprintf(stderr, "branch_driver: unknown pattern %s\n", argv[i]);
            return 2;
        }
        for (int k = 0; k < 4; k++) {
            if (only && strcmp(only, kernels[k]) != 0)
                continue;
            bench_patdata pd;
            if (bench_pattern_init(&pd, pat, n, 0xB7A9C4u + n + (uint64_t)k) != 0)
                return 1;
            int legacy = k == 0 || k == 3;
            tg_isa isa = k < 2 ? TG_ISA_SCALAR : simd;
            tg_plan *plan = plan_for(pd.m, legacy, isa);
            tg_soa_in in;
            memset(&in, 0, sizeof in);
            in.nx = pd.nx, in.ny = pd.ny, in.nz = pd.nz;
            tg_soa_out out;
            memset(&out, 0, sizeof out);
            out.c[0] = pd.tu, out.c[1] = pd.tv, out.count = 2;
            double expected = 0.0, skipped = 0.0;
            for (int p = 0; p < passes; p++) {
                bench_pattern_next(&pd);
                if (pat >= PAT_TORUS_0) {
                    tg_plan_destroy(plan);
                    plan = plan_for(pd.m, legacy, isa);
                }
                expected += pd.expected;
                skipped += pd.back;
                if (tg_run_soa(plan, &in, &out, n) != TG_OK)
                    return 1;
            }
            printf("%s %s %s %zu %d %.0f %.0f %.0f\n", argv[i], kernels[k], tg_isa_name(isa), n,
                   passes, (double)n * passes, expected, skipped);
            tg_plan_destroy(plan);
            bench_pattern_free(&pd);
        }
    }
    return 0;
}
