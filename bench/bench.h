/* bench.h - texgen's benchmark harness: cases described in C, registered with Google Benchmark
 * by register.cc (the only C++ file).
 *
 * A case is a row of a table: {name, group, mode, isa, tier, layout, size, variant, fns}. The
 * C++ side runs, for each case and each Google Benchmark run of it:
 *     setup(ctx)          once (may fail: ctx->error, reported with SkipWithError)
 *     for each pass:      [prepare(ctx) untimed, then] run(ctx) timed
 *     teardown(ctx)
 * With a prepare function the pass is timed by hand (UseManualTime, TSC ticks around run()),
 * so work that must happen between passes (a fresh random z-sign pattern, a new camera angle)
 * is never timed. Items are vertices.
 */
#ifndef TG_BENCH_H
#define TG_BENCH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "texgen_tools.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BL_SOA = 0, BL_AOS = 1, BL_NONE = 2 }; /* layout */

/* counter kinds (mapped to benchmark::Counter flags by register.cc) */
enum {
    BC_VALUE = 0, /* a plain value, the same every pass (errors, sizes) */
    BC_PER_PASS,  /* value is a sum over passes: reported divided by the iteration count */
};

#define BENCH_MAX_COUNTERS 10

typedef struct bench_counter {
    const char *name;
    double value;
    int kind;
} bench_counter;

struct bench_case;

typedef struct bench_ctx {
    const struct bench_case *c;
    size_t n;                /* vertices per pass (items) */
    double bytes_per_vertex; /* logical bytes read + written per vertex (bytes/s counter) */
    void *priv;              /* the case's own state */
    const char *error;       /* set by a failing setup */
    const char *label;       /* optional label (e.g. the plan description) */
    int ncounters;
    bench_counter counters[BENCH_MAX_COUNTERS];
} bench_ctx;

typedef struct bench_case {
    char name[120];
    const char *group; /* sweep floor stores wc readback branch naive call clock */
    int mode;          /* index into the mode table, or -1 */
    int isa;           /* tg_isa, or -1 where it does not apply */
    int tier;          /* tg_tier, or -1 */
    int layout;        /* BL_* */
    size_t size;       /* vertices per pass */
    int variant;       /* group-specific */
    int iterations;    /* 0: Google Benchmark decides; else a fixed pass count */
    int (*setup)(bench_ctx *ctx);
    void (*run)(bench_ctx *ctx);
    void (*prepare)(bench_ctx *ctx); /* NULL: automatic timing */
    void (*teardown)(bench_ctx *ctx);
    void (*finish)(bench_ctx *ctx); /* optional: after the last pass, before counters are read */
} bench_case;

/* The case table (built once). full: include the full-sweep cases (16M vertices, more
 * patterns and sizes). */
size_t bench_cases(int full, const bench_case **out);

/* Every naive loop against texgen's exact tier (bench_naive_check) on the scalar path and
 * the best ISA, one line each to out; returns the number that differ by more than
 * BENCH_NAIVE_TOL (texgen_bench --check-naive). */
int bench_check_naive_loops(FILE *out);

/* Adds or accumulates a counter. */
void bench_counter_set(bench_ctx *ctx, const char *name, double value, int kind);
void bench_counter_add(bench_ctx *ctx, const char *name, double value);

/* ---------------------------------------------------------------------------------------------
 * Timer (timer.c): TSC ticks where there is an invariant TSC, else CLOCK_MONOTONIC ns.
 */
uint64_t bench_ticks(void);
double bench_ticks_per_sec(void);
double bench_timer_overhead_ticks(void); /* min cost of an empty bench_ticks pair */
double bench_measure_ghz(void);          /* core clock from a dependent-add chain */
void bench_dep_adds(uint64_t n);         /* n dependent adds (8 per loop iteration) */

/* ---------------------------------------------------------------------------------------------
 * Data (data.c): random numbers, allocation, the shared vertex pool.
 */
typedef struct bench_rng {
    uint64_t s;
} bench_rng;
void bench_rng_init(bench_rng *r, uint64_t seed);
uint64_t bench_rng_next(bench_rng *r);
double bench_rng_unit(bench_rng *r); /* [0, 1) */
void bench_rng_dir(bench_rng *r, double v[3]); /* uniform unit vector */

/* 64-byte aligned, zeroed, pre-faulted, transparent huge pages where possible. */
void *bench_alloc(size_t bytes);
void bench_free(void *p, size_t bytes);

/* The most output streams a case writes (the four-stage mix: 2 + 2 + 3 + 4). */
#define BENCH_MAX_OUT 12

/* SoA streams of the pool: position, normal, three texcoord components (set 0), then
 * BENCH_MAX_OUT outputs */
enum {
    BP_X, BP_Y, BP_Z, BP_NX, BP_NY, BP_NZ, BP_T0, BP_T1, BP_T2,
    BP_O0, BP_O1, BP_O2, BP_O3,
    BP_STREAMS = BP_O0 + BENCH_MAX_OUT
};
typedef struct bench_pool {
    size_t cap;
    float *s[BP_STREAMS];
    float *vb;     /* 32-byte interleaved vertices x y z nx ny nz tu tv (the vertex buffer) */
    float *vb2;    /* a second vertex buffer (a separate, e.g. write-combined, destination) */
    float *nrm12;  /* packed normals (12 bytes each): a system-memory copy */
} bench_pool;
/* The pool, allocated and filled at first use with room for at least n vertices. */
const bench_pool *bench_pool_get(size_t n);
void bench_pool_reserve(size_t n); /* the size the pool will be allocated with */
/* Restores vb's x..nz fields and zeroes tu, tv (vb2: zeroed). */
void bench_pool_reset_vb(size_t n);

/* ---------------------------------------------------------------------------------------------
 * Modes (modes.c): the sweep's states.
 */
#define BENCH_MAX_MODES 32

typedef struct bench_mode {
    const char *name;
    tg_state st;      /* tier set per case */
    uint32_t count;   /* SoA output components (of stage 0) */
    uint32_t ncheck;  /* components compared with the oracle (of stage 0) */
    uint32_t tex_count;
    int tex_is_normal; /* the input texcoord is the normal (the article's texture-matrix path) */
    int reads_pos, reads_nrm;
    int unit;         /* unit-range output (sphere maps, SDK): errors also in texels */
    int legacy;       /* skipped vertices keep their old output */
    int sphere;       /* 0, or the z of the singular reflection direction (+1 / -1) */
    uint32_t stages;  /* texture stages (st.stage_count): 1, or a stage mix */
    uint32_t counts[TG_MAX_STAGES]; /* SoA output components of each stage (counts[0] = count) */
    uint32_t outs;    /* output streams in all: the sum of counts[] */
    int naive;        /* the mode's own naive loop (bench_naive_*), -1 for none */
} bench_mode;
size_t bench_modes(const bench_mode **out);
int bench_mode_find(const char *name);
/* Fills a tg_soa_in / tg_aos_in for mode m over the pool (AoS: from the vertex buffer, in place). */
void bench_mode_soa_in(const bench_mode *m, const bench_pool *p, tg_soa_in *in);
void bench_mode_aos_in(const bench_mode *m, const bench_pool *p, tg_aos_in *in);
/* The mode's SoA outputs, stage after stage, over the arrays out[0 .. m->outs - 1]
 * (o[0 .. m->stages - 1]; flags 0). */
void bench_mode_soa_out(const bench_mode *m, float *const *out, tg_soa_out *o);
/* input streams the mode reads (floats per vertex) */
uint32_t bench_mode_reads(const bench_mode *m);
/* The state of stage s of mode m alone: the same device state, stage_count 1, stage[0] the
 * mode's stage s (one call per stage, as separate one-stage plans). */
tg_state bench_mode_stage_state(const bench_mode *m, uint32_t s);

/* ---------------------------------------------------------------------------------------------
 * The naive loops (naive.c): what a user would write for each mode, from the formulas of
 * texgen.h. Every loop takes the same arguments: */
typedef struct bench_naive_args {
    const float *x, *y, *z, *nx, *ny, *nz; /* object-space position and normal */
    const float *t[3];                     /* texcoord set 0's components */
    float *out[BENCH_MAX_OUT];             /* the outputs, stage after stage */
    float m[16];   /* D3D World*View, GL the modelview (texgen's memory order) */
    float nm[9];   /* the normal matrix: the inverse-transpose of m's 3x3 (bench_normal_matrix) */
    float tex[TG_MAX_STAGES][16]; /* each stage's texture matrix */
    float plane[4][4];            /* GL linear texgen: stage 0's planes for S, T, R, Q */
} bench_naive_args;
typedef void (*bench_naive_fn)(const bench_naive_args *a, size_t n);

/* The naive loops as the naive cases' variant (naive/<name>/native/<n>): the first five
 * existed before the per-mode loops (the SDK loop, its z-check, the GL sphere map from the
 * spec and the two in Mesa's float order); then one loop per sweep mode that has none of
 * them. bench_mode.naive is the index of a mode's own loop (from the spec). */
enum {
    BENCH_NAIVE_SDK, BENCH_NAIVE_LEGACY, BENCH_NAIVE_GL_SPHERE, BENCH_NAIVE_GL_SPHERE_MESA,
    BENCH_NAIVE_GL_REFLECTION_MESA, BENCH_NAIVE_MAX = 40
};
int bench_naive_count(void);
const char *bench_naive_name(int which); /* sdk legacy-sdk gl-sphere gl-sphere-mesa ... */
const char *bench_naive_mode(int which); /* the sweep mode the loop computes */
bench_naive_fn bench_naive_loop(int which);
/* The arguments of mode m's loops over the pool's inputs, writing out[0 .. m->outs - 1]. */
void bench_naive_setup(const bench_mode *m, const bench_pool *p, float *const *out,
                       bench_naive_args *a);

/* ---------------------------------------------------------------------------------------------
 * Accuracy (accuracy.c): max error against the double oracle (tests/oracle.c).
 */
typedef struct bench_acc {
    double max_abs;    /* max |got - want| over the compared components */
    double max_scaled; /* max |got - want| / max(1, |want|inf) */
    size_t used, excluded;
    int valid;
} bench_acc;
/* texgen on (mode, isa, tier); cached per triple. */
bench_acc bench_accuracy(int mode, tg_isa isa, tg_tier tier);
/* the naive loops (naive.c), by BENCH_NAIVE_*; cached. */
bench_acc bench_accuracy_naive(int which);
#define BENCH_ACC_N 16384

/* The naive loop `which` against texgen's exact tier on `isa`, over the first BENCH_ACC_N
 * vertices of the pool (the vertices the accuracy measure excludes are skipped here too):
 * the largest |naive - texgen| / max(1, |texgen|) over every output component of every stage
 * (infinity for a NaN on one side only), where it is, and whether it is within
 * BENCH_NAIVE_TOL. Cached per (loop, isa). */
#define BENCH_NAIVE_TOL 1e-4
typedef struct bench_naive_diff {
    double max_rel;
    size_t vertex, compared, excluded;
    uint32_t output; /* the output stream (stage after stage) */
    double naive, texgen;
    int ok;          /* max_rel <= BENCH_NAIVE_TOL */
    int valid;       /* 0: the texgen run failed (the check fails too) */
} bench_naive_diff;
bench_naive_diff bench_naive_check(int which, tg_isa isa);

/* ---------------------------------------------------------------------------------------------
 * Memory floor (floor_<isa>.c): copies with a kernel's access pattern.
 * r input streams, w output streams ((r, w): (2,2), (3,2), (3,3), (6,2), (6,3), (3,4), (8,5),
 * (8,11)); o_k = the sum of inputs k, k+w, ... (k < r), input k mod r (k >= r): r loads and w
 * stores per vertex, one add per extra input. stream: non-temporal stores.
 */
typedef void (*bench_floor_fn)(const float *const *in, int r, float *const *out, int w,
                               size_t n, int stream);
/* The largest copy: 8 reads (position, normal, a 2-component texcoord), 11 writes (the
 * four-stage mix's outputs). The pairs (r, w) copied: */
#define BENCH_FLOOR_MAX_R 8
#define BENCH_FLOOR_MAX_W 11
void bench_floor_sse2(const float *const *in, int r, float *const *out, int w, size_t n,
                      int stream);
void bench_floor_avx2(const float *const *in, int r, float *const *out, int w, size_t n,
                      int stream);
void bench_floor_avx512(const float *const *in, int r, float *const *out, int w, size_t n,
                        int stream);
/* Interleaved 32-byte vertices. In place: tu,tv := nx,ny of each vertex (reads the vertex's
 * line, writes the same 8 bytes the kernels write). */
void bench_aos_inplace_scalar(float *vb, size_t n);
void bench_aos_inplace_avx512(float *vb, size_t n);
/* To a separate destination: whole 32-byte vertices (full lines) or only tu, tv (8 bytes of
 * every 32: partial lines); normal or streaming stores. */
void bench_aos_full_sse2(const float *src, float *dst, size_t n, int stream);
void bench_aos_partial_sse2(const float *src, float *dst, size_t n, int stream);

/* ---------------------------------------------------------------------------------------------
 * Uncached read-back simulation (uncached.c).
 */
int bench_have_clflushopt(void);
/* The SDK mapping over a 32-byte vertex buffer (normals read from it, tu, tv written to it).
 * flush: 0 cached; 1 clflushopt + mfence on each line before its first load; 2 before every
 * vertex's load; 3 mfence only (the fence's cost without the round trip). m: D3D WV. */
void bench_readback_loop(float *vb, size_t n, const float *m, int flush);
/* The article's fix: normals from a packed system-memory copy, tu, tv to the vertex buffer
 * with normal (stream = 0) or streaming (1) stores. */
void bench_sysmem_loop(const float *nrm12, float *vb, size_t n, const float *m, int stream);

/* ---------------------------------------------------------------------------------------------
 * Naive loops (naive.c, compiled -O3 -march=native -fno-math-errno -ffp-contract=fast; the two
 * in Mesa's order without contraction).
 */
void naive_sdk(const float *m, const float *nx, const float *ny, const float *nz, float *tu,
               float *tv, size_t n);
void naive_sdk_legacy(const float *m, const float *nx, const float *ny, const float *nz,
                      float *tu, float *tv, size_t n);
void naive_gl_sphere(const float *mv, const float *nm, const float *x, const float *y,
                     const float *z, const float *nx, const float *ny, const float *nz, float *s,
                     float *t, size_t n);
/* The GL reflection map and sphere map (local viewer, no GL_NORMALIZE) in Mesa's float order of
 * operations (tests/mesa_order.h), no FMA: what a plain float implementation such as Mesa's
 * computes. nm as for naive_gl_sphere. */
void naive_gl_reflection_mesa(const float *mv, const float *nm, const float *x, const float *y,
                              const float *z, const float *nx, const float *ny, const float *nz,
                              float *rx, float *ry, float *rz, size_t n);
void naive_gl_sphere_mesa(const float *mv, const float *nm, const float *x, const float *y,
                          const float *z, const float *nx, const float *ny, const float *nz,
                          float *s, float *t, size_t n);
/* One loop per sweep mode (bench_naive_args; the outputs in the mode's stage order). */
void naive_args_sdk(const bench_naive_args *a, size_t n);
void naive_args_sdk_legacy(const bench_naive_args *a, size_t n);
void naive_args_gl_sphere(const bench_naive_args *a, size_t n);
void naive_args_gl_sphere_mesa(const bench_naive_args *a, size_t n);
void naive_args_gl_reflection_mesa(const bench_naive_args *a, size_t n);
void naive_d3d_passthru(const bench_naive_args *a, size_t n);
void naive_d3d_normal(const bench_naive_args *a, size_t n);
void naive_d3d_position(const bench_naive_args *a, size_t n);
void naive_d3d_reflect_local(const bench_naive_args *a, size_t n);
void naive_d3d_reflect_nonlocal(const bench_naive_args *a, size_t n);
void naive_d3d_sphere_lh(const bench_naive_args *a, size_t n);
void naive_d3d_sphere_glv(const bench_naive_args *a, size_t n);
void naive_d3d_texmat_sdk(const bench_naive_args *a, size_t n);
void naive_gl_reflection(const bench_naive_args *a, size_t n);
void naive_gl_normal(const bench_naive_args *a, size_t n);
void naive_d3d_passthru_tm2(const bench_naive_args *a, size_t n);
void naive_d3d_passthru_tm3(const bench_naive_args *a, size_t n);
void naive_d3d_reflect_tm3(const bench_naive_args *a, size_t n);
void naive_gl_object_linear(const bench_naive_args *a, size_t n);
void naive_gl_eye_linear(const bench_naive_args *a, size_t n);
void naive_mix2(const bench_naive_args *a, size_t n);
void naive_mix4(const bench_naive_args *a, size_t n);
/* The 3x3 of (A^-1)^T for the 3x3 of a (row-vector form N_c = sum_r n_r nm[3r+c]), in double. */
void bench_normal_matrix(const float a[16], float nm[9]);

/* ---------------------------------------------------------------------------------------------
 * Z-sign patterns and meshes (patterns.c), for the branch study and the valgrind driver.
 */
enum {
    PAT_FRONT, PAT_BACK, PAT_SORTED, PAT_RAND50, PAT_RAND10, PAT_RAND1,
    PAT_TORUS_0, PAT_TORUS_45, PAT_TORUS_90, PAT_LATHE_0, PAT_LATHE_45, PAT_LATHE_90,
    PAT_COUNT
};
const char *bench_pattern_name(int pat);
int bench_pattern_find(const char *name);

typedef struct bench_patdata {
    int pat;
    size_t n;
    float *nx, *ny, *nz;    /* the normals the kernels read (this pass) */
    float *bnx, *bny, *bnz; /* base normals (object space) */
    float *tu, *tv;         /* outputs */
    float m[16];            /* World*View for this pass (D3D row-vector memory order) */
    double expected;        /* expected mispredicts of the z-check this pass (at best) */
    double back;            /* vertices skipped this pass */
    bench_rng rng;
} bench_patdata;
int bench_pattern_init(bench_patdata *pd, int pat, size_t n, uint64_t seed);
void bench_pattern_next(bench_patdata *pd); /* a fresh pattern (new signs or camera yaw) */
void bench_pattern_free(bench_patdata *pd);

#ifdef __cplusplus
}
#endif

#endif
