/* internal.h - texgen's internal pipeline: plans, SoA blocks and the stage tables.
 *
 * A tg_state compiles into a tg_plan: precomputed matrices and a short list of stage ids.
 * tg_run_* cut the vertex range into blocks of TG_BLOCK vertices, load each block into SoA
 * scratch arrays (small enough to stay in L1), run the plan's stages over it in order, and
 * store the result. Each ISA provides a table of stage functions indexed by stage id; the
 * scalar table (ref.c) is the exact reference that every other table reproduces bit for bit in
 * the exact tier.
 */
#ifndef TG_INTERNAL_H
#define TG_INTERNAL_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "texgen_tools.h"

/* Vertices per block: the block below (15.6 KiB) is the block path's stack frame
 * (README, "Concurrency"; tests/test_stack.c). 128 runs as fast as 256 did (bench sweeps of the
 * interleaved and scalar modes) with half the stack. A multiple of TG_LANES. */
#define TG_BLOCK 128

/* Scratch for one block. Arrays are 64-byte aligned so SIMD stages can use aligned access. */
typedef struct tg_block {
    _Alignas(64) float x[TG_BLOCK], y[TG_BLOCK], z[TG_BLOCK];    /* object-space position */
    _Alignas(64) float nx[TG_BLOCK], ny[TG_BLOCK], nz[TG_BLOCK]; /* object-space normal */
    _Alignas(64) float w[3][TG_BLOCK];                           /* blend weights */
    _Alignas(64) float t[4][TG_BLOCK];                           /* input texcoord, padded */
    _Alignas(64) float px[TG_BLOCK], py[TG_BLOCK], pz[TG_BLOCK], pw[TG_BLOCK]; /* camera P */
    _Alignas(64) float cx[TG_BLOCK], cy[TG_BLOCK], cz[TG_BLOCK]; /* camera-space normal N */
    _Alignas(64) float ix[TG_BLOCK], iy[TG_BLOCK], iz[TG_BLOCK]; /* eye vector I */
    _Alignas(64) float rx[TG_BLOCK], ry[TG_BLOCK], rz[TG_BLOCK]; /* reflection vector R */
    _Alignas(64) float o[4][TG_BLOCK];                           /* output vector */
    _Alignas(64) unsigned char skip[TG_BLOCK]; /* legacy SDK loop: 1 = vertex left untouched */
    unsigned char mi[TG_BLOCK][4];             /* indexed blending: the vertex's palette indices */
} tg_block;

/* Stage ids, in the order a plan may list them. */
typedef enum tg_stage {
    TG_ST_POSITION,        /* P = p * WV (4 components) */
    TG_ST_NORMAL,          /* N = n * NM */
    TG_ST_BLEND_POSITION,  /* P = sum wi * (p * WV_i) */
    TG_ST_BLEND_NORMAL,    /* N = sum wi * (n * NM_i) */
    TG_ST_DIVIDE_W,        /* P.xyz /= P.w */
    TG_ST_NORMALIZE,       /* N = normalize(N) */
    TG_ST_RESCALE,         /* N *= rescale */
    TG_ST_EYE,             /* I = normalize(P.xyz) */
    TG_ST_REFLECT,         /* R = I - 2 (N.I) N */
    TG_ST_REFLECT_MINUS_Z, /* R = (0,0,1) - 2 Nz N */
    TG_ST_REFLECT_DOC,     /* R = 2 Nz N - (0,0,1) */
    TG_ST_SPHERE_GL,       /* o = (R.xy / (2|R + (0,0,1)|) + 0.5, sphere_zw) */
    TG_ST_SPHERE_LH,       /* o = (0.5 normalize(R - (0,0,1)).xy + 0.5, sphere_zw) */
    TG_ST_SPHERE_GL_LOCAL, /* EYE + REFLECT + SPHERE_GL in one, from P and N: exact tier
                              in Mesa's order (u = P/|P|, a = R + (0,0,1) as
                              (rx, ry, (1 - t nz) + uz)); fast and approx with the eye
                              vector's length cancelled, R' = P - 2(N.P)N, a = R' + |P| (0,0,1) */
    TG_ST_SPHERE_LH_LOCAL, /* the same for SPHERE_LH: a = R - (0,0,1) */
    TG_ST_SRC_TEX,         /* o = t */
    TG_ST_SRC_NORMAL,      /* o = (N, 1) */
    TG_ST_SRC_POSITION,    /* o = (P.xyz, 1) */
    TG_ST_SRC_REFLECT,     /* o = (R, 1) */
    TG_ST_SDK,             /* o = (tu, tv, 0, 1) from the SDK sample's formula */
    TG_ST_SDK_LEGACY,      /* the same behind the SDK's z-check; sets skip[] */
    TG_ST_GL_COORDS,       /* per-coordinate GL texgen into o */
    TG_ST_TEXMAT,          /* o = o * T, components >= count set to 0 */
    TG_ST_PROJECT,         /* o[0..n-2] /= o[n-1], o[n-1] = 1 */
    TG_ST_COUNT_
} tg_stage;

/* Fused kernels: whole plans with their own loop over caller memory. */
typedef enum tg_fused {
    TG_FUSED_NONE,
    TG_FUSED_SDK,        /* TG_ST_SDK alone */
    TG_FUSED_SDK_LEGACY, /* TG_ST_SDK_LEGACY alone: masked store keeps skipped outputs */
    TG_FUSED_SPHERE,     /* position, normal, [normalize|rescale], SPHERE_*_LOCAL, constant
                            components 2 and 3 (SoA only) */
    TG_FUSED_PIPE,       /* per-vertex stages on positions and normals, a vector at a time in
                            registers (SoA only; SIMD tables: the scalar one runs the blocks) */
    TG_FUSED_COUNT_
} tg_fused;

#define TG_MAX_PLAN_STAGES 16
/* tg_soa_in members a plan reads (positions, normals, weights) and the largest SoA count. */
#define TG_MAX_SLOTS 9
/* Block lanes past n are cleared up to a multiple of this (the widest vector). */
#define TG_LANES 16
#define TG_MAX_VERTICES (SIZE_MAX / 16)

/* Which input streams a plan reads. */
enum {
    TG_NEED_POSITION = 1u << 0,
    TG_NEED_NORMAL = 1u << 1,
    TG_NEED_WEIGHTS = 1u << 2,
    TG_NEED_TEX = 1u << 3,
    TG_NEED_INDICES = 1u << 4, /* indexed vertex blending: blend_indices */
};

typedef struct tg_prog tg_prog;

struct tg_plan {
    tg_api api;
    uint32_t needs;           /* TG_NEED_* */
    uint32_t nweights;        /* blend weights read per vertex (0..3) */
    uint32_t nmat;            /* matrices blended (1..4) */
    float wv[4][16];          /* camera matrices: world_i*view (D3D) or the modelview (GL) */
    float nm[4][9];           /* normal matrices, 3x3 row-vector: N_c = sum_r n_r nm[3r+c] */
    float rescale;            /* GL_RESCALE_NORMAL factor */
    /* TG_TIER_PRECISE: wv, nm and rescale in double, never rounded to float */
    double dwv[4][16];
    double dnm[4][9];
    double drescale;
    float tex[16];            /* texture matrix */
    float sdk_half[12]; /* TG_TCI_SDK_SPHEREMAP: 0.5 * the first 3 rows of wv[0] (exact) */
    uint32_t tex_outputs;     /* TEXMAT: components computed (the rest set to 0) */
    uint32_t project_count;   /* PROJECT: n, the divisor's index + 1 (1..4) */
    int project_keep;         /* PROJECT: TG_PROJECTED_KEEP (copy the divisor into w, no
                                 division); else divide 0..n-2 by n-1 (0 where it is 0), and
                                 components n-1 and 3 are 1 */
    float src_w;              /* w of the camera-space vectors (SRC_NORMAL/POSITION/REFLECT): 1
                                 into a texture matrix, 0 where none applies (D3D) */
    int pad_zero;             /* D3D without a texture matrix: the texcoord's missing
                                 components read 0 (no padding 1) */
    float sphere_zw[2];       /* components 2, 3 written by the sphere stages */
    uint32_t gl_mode[4];      /* GL: TG_GL_* per coordinate */
    float planes[4][4];       /* GL: the plane used by each linear coordinate */
    float sphere_sign;        /* TG_FUSED_SPHERE: +1 (GL formula) or -1 (LH mirror) */
    int sphere_norm;          /* TG_FUSED_SPHERE: 0 none, 1 normalize, 2 rescale */
    float sphere_fused_zw[2]; /* TG_FUSED_SPHERE: components 2 and 3 */
    int sphere_fused_gl_tex;  /* TG_FUSED_SPHERE: components 2, 3 come from the GL texcoord */
    int legacy;               /* the legacy SDK loop: store honours skip[] */
    uint32_t min_count;       /* smallest output count the plan accepts (1, or 2 for SDK) */
    int gl_pad;               /* pad the input texcoord the GL way (0,0,0,1) instead of D3D's */
    tg_tier tier;
    int forced_isa; /* -1, or the tg_isa this plan must run on */
    tg_fused fused; /* a fused kernel that replaces the stages for SoA runs */
    uint32_t nslots;                     /* tg_soa_in pointers the plan reads ... */
    uint16_t slot_off[TG_MAX_SLOTS];     /* ... as offsets into tg_soa_in (tg_run_soa) */
    uint32_t nstages;
    tg_stage stages[TG_MAX_PLAN_STAGES];
    char desc[1024];
    int general;     /* tg_plan_create_general: nothing omitted, nothing fused */
    char why[2048];  /* tg_plan_explain */
    int tex_set;     /* the input texcoord set the stage reads (tg_soa_in.texcoord[tex_set]);
                        -1: one no vertex has (D3D set indices >= TG_MAX_SETS) */
    /* Several texture stages (nout > 1): sub[i] is stage i's own plan; this plan's stages are
     * the camera-space ones they share (computed once per block), and sub[i]'s stages from
     * back[i] on are stage i's own. nout == 1: the plan is its one stage's, sub[] NULL. */
    uint32_t nout;
    struct tg_plan *sub[TG_MAX_STAGES];
    /* D3D PASSTHRU with PROJECTED and no texture matrix divides by the last component the
     * vertex supplies, which the run's texcoord size says: kvar[k] is the plan for size k
     * (0..4), NULL for every other plan (tg_plan_for_size). */
    struct tg_plan *kvar[5];
    uint8_t back[TG_MAX_STAGES];
    /* Programs (tg_prog_compile): prog[k] for texcoord size k (one-stage plans, sub-plans:
     * their tail), front (several stages: the shared stages). NULL where the engine does not
     * run the plan (scalar-only plans, the precise tier, general plans). */
    tg_prog *prog[5];
    tg_prog *front;
    /* Indexed vertex blending (D3DRS_INDEXEDVERTEXBLENDENABLE with per-vertex indices): the
     * palette's camera and normal matrices, palette_size of each, in one allocation: owned
     * by the plan that made it (pal_owned), borrowed by the sub-plans and size variants of the
     * same state, which share it (pal_holder: at creation, the plan that holds it). Such
     * plans run on the scalar tables (tg_kernels_for) over blocks. */
    int indexed;
    int pal_owned;
    struct tg_plan *pal_holder;
    uint32_t palette_size;
    float (*pal_wv)[16];
    float (*pal_nm)[9];
    double (*pal_dwv)[16];
    double (*pal_dnm)[9];
};

/* ----------------------------------------------------------------------------------------- */
/* Programs (src/program.c) and the engine that runs them (src/x86/engine_body.h).
 *
 * tg_plan_create compiles each plan into programs: the per-vector operations in order, every
 * decision taken there (what is computed, which value goes to which output, which components
 * are constants, what folds into one matrix). A program's operations read and write value
 * slots: the caller's input streams, the current stage's texcoord set and outputs (caller
 * memory, indexed by the vertex), or scratch arrays of TG_CHUNK floats (indexed within the
 * chunk). The engine runs the operations chunk by chunk over [0, n), or, when no operation
 * reads a scratch slot, each operation over the whole range. The stage list stays the
 * program's meaning: the scalar reference runs it, and in the exact tier every program gives
 * its bits. */
/* The engine's scratch: TG_SCRATCH floats, cut into as many arrays as the programs use at
 * once (tg_prog.nphys), each of chunk = TG_SCRATCH / nphys vertices (a multiple of TG_LANES,
 * at most TG_CHUNK_MAX): programs with few intermediates take long chunks, so that the cost of
 * starting an operation (its loop's set-up and exit) is spread over many vertices. */
#define TG_SCRATCH 3584
#define TG_CHUNK_MAX 1024
enum {
    TG_SL_X, TG_SL_Y, TG_SL_Z, TG_SL_NX, TG_SL_NY, TG_SL_NZ, TG_SL_W0, TG_SL_W1, TG_SL_W2,
    TG_SL_T0, TG_SL_T1, TG_SL_T2, TG_SL_T3,         /* the stage's texcoord set */
    TG_SL_OUT0, TG_SL_OUT1, TG_SL_OUT2, TG_SL_OUT3, /* the stage's outputs (NULL: not written) */
    TG_SL_SCRATCH, /* scratch from here: P (4), N (3), R (3) of the shared stages, then temps */
    TG_SL_PX = TG_SL_SCRATCH, TG_SL_PY, TG_SL_PZ, TG_SL_PW, TG_SL_CX, TG_SL_CY, TG_SL_CZ,
    TG_SL_RX, TG_SL_RY, TG_SL_RZ,
    TG_SL_TMP,
    TG_SL_COUNT = TG_SL_TMP + 14,
    TG_SL_NONE = TG_SL_COUNT /* a destination nobody reads: not written */
};
#define TG_NSCRATCH (TG_SL_COUNT - TG_SL_SCRATCH)

/* Operations. src[] / dst[] are slots; m is a matrix in the plan's layout (out_c = sum_r
 * in_r m[w*r + c], w = 4, or 3 for NRM). */
typedef enum tg_opk {
    TG_OP_POS,      /* dst = (x, y, z, 1) * m (3 or 4 columns; flag DIVW: xyz / w) */
    TG_OP_BLENDPOS, /* the same, blended: src x, y, z, w0..w(k-1); mats = tg_plan.wv */
    TG_OP_NRM,      /* dst = n * m (3x3); flag NORMALIZE, or RESCALE by f */
    TG_OP_BLENDNRM, /* blended: src nx, ny, nz, w0..; mats = tg_plan.nm; the same flags */
    TG_OP_REFL,     /* src P(3), N(3): dst R = I - 2 (N.I) N, I = normalize(P) */
    TG_OP_REFLMZ,   /* src N: R = (0,0,1) - 2 nz N; flag DOC: 2 nz N - (0,0,1) */
    TG_OP_SPHERE,   /* src R: dst (u, v) of R + f (0,0,1) */
    TG_OP_SPHLOCAL, /* src P, N: dst (u, v), the local-viewer sphere map, sign f */
    TG_OP_AFFINE,   /* src k slots then 4 - k constants: dst column c =
                       ((v0 m0c + v1 m1c) + (v2 m2c + v3 m3c)), constant leaves folded */
    TG_OP_PROJECT,  /* src k slots: dst c < k - 1 = src_c / src_(k-1) (0 for a zero divisor) */
    TG_OP_COPY,     /* dst[j] = src[j] */
    TG_OP_FILL,     /* dst[j] = c[j] */
    TG_OP_SDK,      /* src N: dst (tu, tv) (tg_plan.sdk_half) */
    TG_OP_SDK_LEGACY, /* src N: dst (tu, tv, 0, 1) where the z-check passes (tg_plan.wv[0]) */
    TG_OP_CAMREFL,  /* src p, n: POS (m), NRM (m2, flags), REFL in registers: dst R */
    TG_OP_FUSED,    /* the whole program is one fused kernel (k: tg_fused) over the streams */
    TG_OP_COUNT_
} tg_opk;

/* TG_OPF_REFLMZ: NRM / BLENDNRM go on to REFLMZ's reflection (DOC its variant) in registers;
 * TG_OPF_POST: the 3-vector result (POS with 4 destinations: the 4-vector) goes through an
 * AFFINE of k = 3 (4) (pm, pchi, pcols columns) before it is stored, as the AFFINE that read
 * it would. */
enum {
    TG_OPF_DIVW = 1,
    TG_OPF_NORMALIZE = 2,
    TG_OPF_RESCALE = 4,
    TG_OPF_DOC = 8,
    TG_OPF_REFLMZ = 16,
    TG_OPF_POST = 32
};

typedef struct tg_op {
    uint8_t kind, nsrc, ndst, flags;
    uint8_t k;          /* AFFINE: stream inputs; PROJECT: divisor index + 1; BLEND: weights */
    uint8_t slot[13];   /* src [0, nsrc), then dst [nsrc, nsrc + ndst) */
    float f;            /* RESCALE factor, SPHERE / SPHLOCAL sign */
    float m[16];        /* POS, NRM, AFFINE (rows r < k) */
    float clo[4], chi[4]; /* AFFINE: constant parts of column c (k = 1: lo = v0 m0 + clo;
                             k <= 3: hi = v2 m2 + chi (k = 3), chi (k < 3)); FILL: values */
    const float *mats;  /* BLEND*: the plan's matrices */
    float m2[9];        /* CAMREFL: the normal matrix */
    uint8_t pcols;      /* TG_OPF_POST: the epilogue's columns */
    float pm[16], pchi[4];
} tg_op;

struct tg_prog {
    int set;        /* the texcoord set bound to T0..T3, -1 none */
    int scratch;    /* some operation reads a scratch slot: run chunk by chunk */
    uint32_t nphys; /* scratch arrays its slots are mapped to (with the shared program's) */
    uint32_t nops;
    tg_op ops[];
};

/* The engine of one ISA and tier: runs progs[0..np) over [0, n); prog j binds T and OUT to
 * set progs[j]->set and outputs out[oi[j]] (oi[j] < 0: none, the shared stages). */
typedef void (*tg_engine_fn)(const tg_plan *p, const tg_prog *const *progs, const int *oi,
                             uint32_t np, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                             int stream);

/* Compiles the programs of a plan (plan.c calls it last): one-stage plans get prog[k] for
 * each texcoord size k they may read (the same program for every k when they read none);
 * several stages: the plan's front program and each sub-plan's tail (from back[i] on).
 * Returns TG_ERR_NOMEM or TG_OK; plans the engine does not run get none. */
tg_status tg_prog_compile(tg_plan *p);
void tg_prog_free(tg_plan *p);
/* The program's text for tg_plan_explain / describe (one line). */
void tg_prog_text(const tg_prog *g, char *buf, size_t cap);

/* The texcoord size and components a (one-stage) plan reads from a SoA input. */
static inline uint32_t tg_in_tex_size(const struct tg_plan *p, const tg_soa_in *in)
{
    return p->tex_set < 0 ? 0u : in->texcoord_size[p->tex_set];
}
static inline const float *tg_in_tex(const struct tg_plan *p, const tg_soa_in *in, uint32_t c)
{
    return p->tex_set < 0 ? NULL : in->texcoord[p->tex_set][c];
}

/* The value of padded texcoord component c (c >= k) of a k-component input texcoord: D3D puts
 * a 1 after the last given component into a texture matrix (a set the vertex does not have,
 * k = 0, reads as zeros), and zeros where no matrix applies; GL fills (0,0,0,1). */
static inline float tg_tex_pad(const struct tg_plan *p, uint32_t k, uint32_t c)
{
    if (p->gl_pad)
        return c == 3 ? 1.0f : 0.0f;
    return !p->pad_zero && k > 0 && c == k ? 1.0f : 0.0f;
}

/* The plan that runs for a SoA / interleaved texcoord size k (tg_plan.kvar). */
static inline const struct tg_plan *tg_plan_for_size(const struct tg_plan *p, uint32_t k)
{
    return p->kvar[0] && k <= 4 ? p->kvar[k] : p;
}

/* What the fused sphere-map kernel reads of a plan, copied to its stack per call (a few dozen
 * bytes rather than the whole plan). */
typedef struct tg_sphere_consts {
    float wv[16], nm[9], rescale, zw[2];
    int norm;
} tg_sphere_consts;

typedef void (*tg_stage_fn)(const tg_plan *p, tg_block *b, size_t n);
/* A fused kernel runs a whole plan straight from caller SoA memory to caller SoA memory,
 * tails included (arguments already validated). With `stream` set it may use streaming
 * (non-temporal) stores, followed by a store fence. */
typedef void (*tg_fused_fn)(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                            int stream);

/* A fused kernel over interleaved memory: normals (3 floats) at nrm + i*nstride, `count`
 * output floats at dst + i*dstride (ProcessVertices style; validated, disjoint bytes). */
typedef struct tg_aos_io {
    const unsigned char *nrm;
    size_t nstride;
    unsigned char *dst;
    size_t dstride;
    uint32_t count;
} tg_aos_io;
typedef void (*tg_fused_aos_fn)(const tg_plan *p, const tg_aos_io *io, size_t n);

/* One ISA's kernels for one tier. Every stage entry is non-NULL. */
/* Block copies: copy_in copies m floats of caller memory into a block array and clears its
 * lanes up to the next multiple of 16 (TG_LANES); copy_out copies m floats of a block array to
 * caller memory, touching nothing past them. SIMD tables use whole-vector stores into the
 * block, so that the stages' vector loads take their data straight from the store buffer. */
typedef void (*tg_copy_fn)(float *dst, const float *src, size_t m);

typedef struct tg_kernels {
    tg_copy_fn copy_in, copy_out;
    tg_stage_fn stage[TG_ST_COUNT_];
    /* The precise tier: the whole stage list over a block in one function (precise_body.h);
     * NULL in the float tiers' tables. Where set, runs call it instead of the stages (which
     * are the exact tier's, so that every entry stays non-NULL) and no fused kernel. */
    tg_stage_fn whole;
    tg_fused_fn fused[TG_FUSED_COUNT_];
    tg_engine_fn engine; /* the SIMD float tiers' program engine; NULL elsewhere */
    tg_fused_aos_fn fused_aos[TG_FUSED_COUNT_];
} tg_kernels;

/* The scalar reference (ref.c): the exact tier, used for every float tier; and the scalar
 * precise tier (precise_scalar.c: precise_body.h over one double lane). */
extern const tg_kernels tg_kernels_scalar;
extern const tg_kernels tg_kernels_scalar_precise;
void tg_precise_scalar_precise(const tg_plan *p, tg_block *b, size_t n);
void tg_precise_soa_scalar_precise(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                                   size_t n, int stream);
/* Per-ISA tables, one per tier (src/x86/stages_isa.c, compiled once per ISA). */
extern const tg_kernels tg_kernels_sse2[4];
extern const tg_kernels tg_kernels_avx2[4];
extern const tg_kernels tg_kernels_avx512[4];
/* Stage names for tg_plan_describe. */
extern const char *const tg_stage_names[TG_ST_COUNT_];

/* Kernel tables by [isa][tier] (cpu.c); the scalar row serves every float tier, and on other
 * architectures every row is scalar. */
extern const tg_kernels *const tg_kernels_table[4][4];
/* The active ISA as cpu.c publishes it: min(best, cap), -1 until first computed. */
extern _Atomic int tg_active_isa_published;

/* The kernels a plan runs with: its forced ISA if set, else the active one, at its tier.
 * Inline, so the hot path pays one atomic load and one table lookup. */
static inline const tg_kernels *tg_kernels_for(const tg_plan *p)
{
    int isa = p->forced_isa;
    if (p->indexed) /* indexed blending: the scalar stages only (per-vertex matrices) */
        isa = TG_ISA_SCALAR;
    else if (isa < 0) {
        isa = atomic_load_explicit(&tg_active_isa_published, memory_order_acquire);
        if (isa < 0)
            isa = (int)tg_isa_active();
    }
    return tg_kernels_table[isa][p->tier];
}

/* Writes the reason (printf-style) into why when why and len allow, and returns s: the
 * reason strings of tg_state_check, tg_fvf_check and tg_decl_check (plan.c). */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
tg_status
tg_reject(tg_status s, char *why, size_t len, const char *fmt, ...);

/* Matrix helpers (mat.c). Row-vector convention: c = a * b applies a first. */
int tg_mat_finite(const float *m, size_t n);
/* c = a * b, computed in double and rounded once; returns 0 if the result is not finite. */
int tg_mat_mul(const float a[16], const float b[16], float c[16]);
/* The 3x3 of (A^-1)^T for the 3x3 of A = a (b NULL) or of the product A = a * b computed in
 * double and never rounded (the world-view matrix: the normal matrix is rounded once, not
 * derived from the rounded product), in double, rounded once; returns 0 if A's 3x3 is
 * singular or the result is not finite in float (out and row2 are then unchanged). row2 (may
 * be NULL) gets the double length of the result's third row before rounding (the
 * GL_RESCALE_NORMAL factor is its inverse); dout (may be NULL) the double result itself. */
int tg_normal_matrix(const float a[16], const float *b, float out[9], double *row2,
                     double dout[9]);
/* c = a * b (b NULL: c = a) in double, not rounded (the precise tier's camera matrices; the
 * same sums as tg_mat_mul's). */
void tg_mat_mul_d(const float a[16], const float *b, double c[16]);
/* The plain 3x3 of a. */
void tg_mat3(const float a[16], float out[9]);
int tg_mat_is_identity(const float m[16]);

#endif
