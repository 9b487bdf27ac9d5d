/*
 * texgen.h - fixed-function texture-coordinate generation on the CPU.
 *
 * texgen computes the texture coordinates that Direct3D 7-9 and OpenGL fixed-function
 * hardware generate (camera-space normal, position, reflection vector, sphere maps, the
 * texture matrix and projection, vertex blending, normal normalization) over
 * structure-of-arrays (SoA) or interleaved (AoS) vertex streams. It is a drop-in software
 * fallback for hardware without T&L and a reference that gives the same answers on every ISA.
 *
 * This header holds what an application calls: the state, plans, runs, vertex formats, status
 * codes and the ISA cap. texgen_tools.h adds what tools, tests and benchmarks use: forcing an
 * ISA on a plan, per-stage profiling, general plans and the plan's explanations.
 *
 * Usage:
 *     tg_state st;
 *     tg_state_init_d3d(&st);                 // D3D defaults: identity matrices, PASSTHRU
 *     st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR; // D3DTSS_TEXCOORDINDEX
 *     st.stage[0].ttff = TG_TTFF_COUNT2;      // D3DTSS_TEXTURETRANSFORMFLAGS
 *     memcpy(st.stage[0].texture, my_matrix, sizeof st.stage[0].texture);
 *     tg_plan *plan;
 *     if (tg_plan_create(&st, &plan) != TG_OK) ...; // validates and precomputes once
 *     tg_run_soa(plan, &in, out, n);   // out[stage_count]; any number of times, any thread
 *     tg_plan_destroy(plan);
 *
 * Conventions
 *  - Matrices are 16 floats in memory order. D3D: _11,_12,...,_44 with row vectors (p' = p*M,
 *    translation in _41.._43). OpenGL: glLoadMatrixf order (column-major) with column vectors
 *    (p' = M*p). Both memory layouts describe the same linear map, so texgen stores either one
 *    unchanged and applies it as out[c] = sum_r in[r] * m[4*r + c].
 *  - D3D camera space is whatever the view matrix produces; the non-local viewer and the
 *    sphere-map variants assume the usual left-handed space (eye at the origin looking along +z).
 *    OpenGL eye space is right-handed, the viewer looks along -z.
 *  - World-view is WV = World * View (world applied first).
 *
 * Numerical policy (every tier, every ISA):
 *  - Lengths are computed with power-of-two prescaling, so normalizing a finite vector never
 *    overflows or underflows: (1e20,0,0) and (1e-30,0,0) and denormal vectors normalize to unit
 *    length. A zero vector normalizes to zero (the D3D9 legacy rule 0*inf = 0).
 *  - Sphere-map s and t are finite and inside [0,1] for every input whose camera-space vectors
 *    (P, N and the reflection vector R, as computed in float) are finite. At the singular
 *    point (m = 0) they are (0.5, 0.5). Near it they follow the exact mapping, which is
 *    discontinuous there; everywhere else they are continuous.
 *  - A non-finite input (NaN, +-Inf) makes every sphere-map output of that vertex NaN; in the
 *    other modes, the outputs that depend on it follow IEEE arithmetic (NaN or +-Inf). Other
 *    vertices are never affected.
 *  - The scalar reference is the `exact` tier: no FMA, IEEE sqrt and division, a fixed order of
 *    operations. Every SIMD kernel reproduces it bit for bit in that tier, except that where a
 *    result is NaN its sign and payload are unspecified (it is NaN on every ISA; which NaN
 *    operand propagates depends on operand order, which C leaves to the compiler).
 *
 * Threads: a tg_plan is immutable after tg_plan_create; any number of threads may run the same
 * plan concurrently on disjoint outputs. tg_state is plain data owned by the caller.
 *
 * Stack: a call uses at most 18 KiB of its thread's stack (runs on the block path: a 15.6 KiB
 * scratch block of 128 vertices; SIMD SoA runs of programs with intermediates: a 14 KiB
 * scratch; the fused kernels and programs without intermediates at most 9 KiB;
 * tg_plan_create about 4 KiB; x86-64 release builds with gcc or clang, tests/test_stack.c);
 * in the precise tier, interleaved runs, profiling and one-shot calls at most 22 KiB,
 * and a run allocates nothing. The first call of a process into a lazily bound libc function
 * (memcpy, sqrtf, ...) adds the dynamic linker's frame, about 3 KiB with AVX-512 register
 * state, unless the program is linked with -z now. README.md, "Concurrency".
 */
#ifndef TEXGEN_H
#define TEXGEN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Exported symbols: on Windows the DLL exports them (the build defines TG_BUILDING_DLL) and
 * programs import them, unless they link the static library and define TG_STATIC; elsewhere
 * they are the library's only symbols of default visibility. */
#if defined(_WIN32) || defined(__CYGWIN__)
#if defined(TG_BUILDING_DLL)
#define TG_API __declspec(dllexport)
#elif defined(TG_STATIC)
#define TG_API
#else
#define TG_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define TG_API __attribute__((visibility("default")))
#else
#define TG_API
#endif

/* TG_VERSION_MAJOR, _MINOR, _PATCH and TG_VERSION_STRING, generated from the meson project's
 * version (tg_version() returns the string). */
#include "texgen_version.h"

/* ---------------------------------------------------------------------------------------------
 * Status codes. Every public function that can fail returns one; on failure nothing is written
 * to any output.
 */
typedef enum tg_status {
    TG_OK = 0,
    TG_ERR_NULL = -1,     /* a required pointer is NULL */
    TG_ERR_ENUM = -2,     /* an enum or flag value is not one texgen knows */
    TG_ERR_STATE = -3,    /* a combination of valid values that is invalid (an SDK mapping with
                             blending) */
    TG_ERR_MATRIX = -4,   /* a matrix or plane holds NaN or Inf */
    TG_ERR_STRIDE = -5,   /* an AoS stride is smaller than its element, or a SoA pointer is
                             not aligned to float */
    TG_ERR_OVERFLOW = -6, /* count * stride (or count * 4) overflows the address space, or a SoA
                             count exceeds SIZE_MAX / 16 */
    TG_ERR_OVERLAP = -7,  /* an output overlaps an input or another output */
    TG_ERR_MISSING_STREAM = -8, /* the state needs an input stream that was not given */
    TG_ERR_COMPONENTS =
        -9,             /* a component count is outside 1..4 (or outside 2..4 where 2 are needed) */
    TG_ERR_NOMEM = -10, /* allocation failed */
    TG_ERR_UNSUPPORTED = -11, /* the request is valid but this CPU or build cannot do it */
    TG_ERR_INDEX = -12,       /* a vertex's blend index is past the state's palette */
} tg_status;

/* A static English message for a status, never NULL ("unknown status" for foreign values). */
TG_API const char *tg_status_str(tg_status s);

/* ---------------------------------------------------------------------------------------------
 * Enumerations. D3D and GL values are the documented numeric values, so a wrapper can pass its
 * state straight through. Values marked "texgen extension" live outside the ranges D3D and GL use.
 */

typedef enum tg_api {
    TG_API_D3D = 0, /* Direct3D 7-9 fixed-function conventions */
    TG_API_GL = 1,  /* OpenGL 1.x fixed-function conventions */
} tg_api;

/* D3DTSS_TCI_* (the high word of D3DTSS_TEXCOORDINDEX). */
enum {
    TG_TCI_PASSTHRU = 0x00000,
    TG_TCI_CAMERASPACENORMAL = 0x10000,
    TG_TCI_CAMERASPACEPOSITION = 0x20000,
    TG_TCI_CAMERASPACEREFLECTIONVECTOR = 0x30000,
    TG_TCI_SPHEREMAP = 0x40000, /* D3D9 only; formula chosen by tg_state.spheremap */
    /* texgen extensions: the DirectX 7 SDK SPHEREMAP sample's mapping (the article's Listing 1).
     * tu = 0.5*(1 + n.[m11,m21,m31]), tv = 0.5*(1 - n.[m12,m22,m32]) with m = the plain 3x3 of
     * World*View, the normal neither inverse-transposed nor normalized. Both ignore blending,
     * NORMALIZENORMALS and the texture transform (the state must have blend DISABLE and
     * ttff DISABLE), and produce the vector (tu, tv, 0, 1), of which the output takes its
     * first `count` (2..4: TG_ERR_COMPONENTS for 1) components. */
    TG_TCI_SDK_SPHEREMAP = 0x7F010000, /* the mapping without the z-check: correct, branchless */
    TG_TCI_LEGACY_SDK_SPHEREMAP = 0x7F020000, /* LEGACY, kept for comparison only: exactly the
        published loop, including `if (nz' > 0) continue;` which leaves the old output values of
        vertices whose camera-space normal z is positive in place (all `count` components
        untouched). Never chosen by default. */
};

/* D3DTEXTURETRANSFORMFLAGS. */
enum {
    TG_TTFF_DISABLE = 0,
    TG_TTFF_COUNT1 = 1,
    TG_TTFF_COUNT2 = 2,
    TG_TTFF_COUNT3 = 3,
    TG_TTFF_COUNT4 = 4,
    TG_TTFF_PROJECTED = 256,
};

/* D3DVERTEXBLENDFLAGS: 1WEIGHTS..3WEIGHTS: number of weights per vertex; 1 more world matrix
 * than weights is used, the last weight being 1 - (sum of the others). 0WEIGHTS: one matrix
 * with the weight 1 (with indexed blending: the vertex's index 0; without: world[0], as
 * DISABLE). TWEENING (vertex tweening, two positions per vertex) is refused with
 * TG_ERR_UNSUPPORTED. */
enum {
    TG_VBLEND_DISABLE = 0,
    TG_VBLEND_1WEIGHTS = 1,
    TG_VBLEND_2WEIGHTS = 2,
    TG_VBLEND_3WEIGHTS = 3,
    TG_VBLEND_TWEENING = 255,
    TG_VBLEND_0WEIGHTS = 256,
};

/* GL texgen modes (values from gl.h). */
enum {
    TG_GL_NONE = 0, /* no texgen: the coordinate comes from the input texcoord */
    TG_GL_EYE_LINEAR = 0x2400,
    TG_GL_OBJECT_LINEAR = 0x2401,
    TG_GL_SPHERE_MAP = 0x2402,
    TG_GL_NORMAL_MAP = 0x8511,
    TG_GL_REFLECTION_MAP = 0x8512,
};

/* Precision tiers. The scalar path computes `exact` for exact, fast and approx; the SIMD
 * kernels may use the freedom a lower tier gives. `precise` is computed the same way on every
 * ISA: each vertex's float inputs converted to double, every per-vertex operation in double
 * (IEEE, no FMA, one fixed order), the plan's matrices in double (never rounded to float), and
 * each output rounded to float once at the end; bit-identical on every ISA, within about one
 * float ulp of the true result where the result is well-conditioned in its float inputs. */
typedef enum tg_tier {
    TG_TIER_EXACT = 0,   /* no FMA, IEEE sqrt/div, Mesa's float order, bit-identical on every ISA */
    TG_TIER_FAST = 1,    /* FMA, rsqrt estimate + one Newton-Raphson step */
    TG_TIER_APPROX = 2,  /* raw rsqrt/rcp estimates */
    TG_TIER_PRECISE = 3, /* per-vertex arithmetic in double, rounded once; bit-identical */
} tg_tier;

/* ---------------------------------------------------------------------------------------------
 * Policies: where real implementations disagree, texgen makes the choice explicit. Each has a
 * default set by tg_state_init_d3d / tg_state_init_gl.
 */

/* D3D9 SPHEREMAP formula. R is the camera-space reflection vector (tg_state.nonlocal and
 * local_viewer apply to it). Without a texture matrix components 2 and 3 of the output are 0
 * (Windows writes what a mode computes and 0 for the rest); the vectors below are what a
 * texture matrix reads.
 *  TG_SPHEREMAP_LH_MIRROR (default): the GL mapping mirrored for left-handed camera space,
 *      the formula Windows uses, as SwiftShader's D3D9 pipeline does it (and, as reported,
 *      Wine from 11.1): R' = normalize(Rx, Ry, Rz - 1), u = 0.5*R'x + 0.5, v = 0.5*R'y + 0.5,
 *      the vector (u, v, 1, 0) (a 2D texcoord, so a texture matrix takes its translation from
 *      _31/_32). Singular at R = (0,0,1): a reflection that points away from the viewer, the
 *      rim of the map, as in GL.
 *  TG_SPHEREMAP_GL_VERBATIM: the GL formula applied verbatim in D3D camera space, as DXVK and
 *      Wine before 11.1 do: m = 2|R + (0,0,1)|, u = Rx/m + 0.5, v = Ry/m + 0.5, the vector
 *      (u, v, 0, 1). Singular at R = (0,0,-1): the centre of a camera-facing surface. */
typedef enum tg_spheremap_policy {
    TG_SPHEREMAP_LH_MIRROR = 0,
    TG_SPHEREMAP_GL_VERBATIM = 1,
} tg_spheremap_policy;

/* Camera-space reflection vector when LOCALVIEWER is FALSE (D3D only).
 *  TG_NONLOCAL_VIEWER_MINUS_Z (default): the viewer at -z infinity, I = (0,0,1):
 *      R = I - 2 Nz N = (-2NzNx, -2NzNy, 1 - 2Nz^2). SwiftShader; consistent with the local
 *      formula and with Wine's and DXVK's non-local specular.
 *  TG_NONLOCAL_DOC_FORMULA: the documented R = 2 Nz N - I, the negation of the above.
 *  TG_NONLOCAL_AS_LOCAL: LOCALVIEWER is ignored and the local formula is always used (Wine,
 *      DXVK). */
typedef enum tg_nonlocal_policy {
    TG_NONLOCAL_VIEWER_MINUS_Z = 0,
    TG_NONLOCAL_DOC_FORMULA = 1,
    TG_NONLOCAL_AS_LOCAL = 2,
} tg_nonlocal_policy;

/* D3DTTFF_COUNT1 (with or without PROJECTED).
 *  TG_COUNT1_NO_TRANSFORM (default): COUNT1 behaves like DISABLE (NVIDIA and Windows' current
 *      drivers in Wine's d3d9 test_texture_transform_flags; Wine, DXVK).
 *  TG_COUNT1_TRANSFORM: COUNT1 behaves like COUNT2: the matrix applied, two components kept
 *      (ATI/AMD: "behaves like COUNT2 because normal textures require 2 coords", Wine's
 *      texture_transform_flags_test). */
typedef enum tg_count1_policy {
    TG_COUNT1_NO_TRANSFORM = 0,
    TG_COUNT1_TRANSFORM = 1,
} tg_count1_policy;

/* How blended normals are transformed (D3D vertex blending).
 *  TG_BLEND_NORMAL_INVERSE_TRANSPOSE (default): each normal goes through the inverse-transpose
 *      of its World_i * View, as the D3D documentation and SwiftShader do.
 *  TG_BLEND_NORMAL_PLAIN_3X3: through the plain 3x3 of World_i * View (upstream Wine, DXVK);
 *      wrong under non-uniform scale. Without blending the inverse-transpose is always used. */
typedef enum tg_blend_normal_policy {
    TG_BLEND_NORMAL_INVERSE_TRANSPOSE = 0,
    TG_BLEND_NORMAL_PLAIN_3X3 = 1,
} tg_blend_normal_policy;

/* Normal matrix when World*View (GL: the modelview) is not invertible, i.e. its 3x3 determinant
 * is 0 or its inverse is not finite in float.
 *  TG_SINGULAR_PLAIN_3X3: use the plain 3x3 (reported native D3D9 behaviour; D3D default).
 *  TG_SINGULAR_IDENTITY: use the identity (DXVK, Mesa; GL default). */
typedef enum tg_singular_policy {
    TG_SINGULAR_PLAIN_3X3 = 0,
    TG_SINGULAR_IDENTITY = 1,
} tg_singular_policy;

/* D3D CAMERASPACEPOSITION (and the eye vector) when the camera-space w is not 1.
 *  TG_POSITION_RAW (default): use P.xyz as transformed (DXVK, Mesa).
 *  TG_POSITION_DIVIDE_W: divide by w first (Wine). */
typedef enum tg_position_policy {
    TG_POSITION_RAW = 0,
    TG_POSITION_DIVIDE_W = 1,
} tg_position_policy;

/* D3DTTFF_PROJECTED: the divisor is component d-1, d the matrix's count (or, without a
 * matrix, the components the source supplies; "What is computed", step 5).
 *  TG_PROJECTED_DIVIDE (default): components 0..d-2 are divided by component d-1 (0 where it
 *      is +-0: Windows samples (0, 0) there, not 0/0), and components d-1 and 3 are written as
 *      1: the per-vertex lookup coordinates Windows samples (a rasterizer that divides again
 *      sees the same values).
 *  TG_PROJECTED_KEEP: the undivided components, and the divisor copied into component 3, as
 *      Windows' vertex pipeline writes them (COUNT2|PROJECTED and COUNT3|PROJECTED copy it into
 *      w), for a rasterizer that divides per pixel (perspective-correct projective
 *      texturing). */
typedef enum tg_projected_policy {
    TG_PROJECTED_DIVIDE = 0,
    TG_PROJECTED_KEEP = 1,
} tg_projected_policy;

/* ---------------------------------------------------------------------------------------------
 * What is computed, per vertex (object-space position p = (x,y,z,1), normal n).
 *
 * Direct3D (per stage i < stage_count; step 1 is shared by all stages):
 *  1. Camera space. Without blending: P = p * WV, N = n * NM with WV = world[0]*view and NM
 *     the inverse-transpose of WV's upper 3x3 (policy `singular` when that 3x3 is not
 *     invertible). With k = vertex_blend weights w0..w(k-1) and wk = 1 - w0 - ... - w(k-1)
 *     (subtracted in that order):
 *     P = sum_i wi * (p * WV_i), N = sum_i wi * (n * NM_i), with WV_i = world[i]*view and NM_i
 *     per `blend_normal`; the sum is accumulated from i = 0 upwards. With indexed blending
 *     (indexed_vertex_blend, VERTEXBLEND 1..3 or 0WEIGHTS) WV_i = palette[index i]*view, the
 *     vertex's indices; 0WEIGHTS is k = 0, one matrix of weight 1.
 *     `position` policy: with TG_POSITION_DIVIDE_W, P.xyz /= P.w.
 *  2. N = normalize(N) if normalize_normals.
 *  3. The texture matrix applies when the stage's ttff without PROJECTED is COUNT2..COUNT4
 *     (the whole value: other bits mean no matrix), or COUNT1 under TG_COUNT1_TRANSFORM (as
 *     COUNT2): n = the count. Every other value (DISABLE, COUNT1, 5, 0xff, ...) applies none.
 *     The source vector v (4 components) by the TCI source of texcoord_index, with a = 1 when
 *     a matrix applies and a = 0 when none does (Windows writes no padding 1):
 *     PASSTHRU: input set TG_TCI_SET(texcoord_index) of k components: (t0..t(k-1), a, 0...)
 *       (the a in slot k); a set the vertex does not have (k = 0, or a set index >= 8) reads
 *       as (0, 0, 0, 0).
 *     CAMERASPACENORMAL: (N, a). CAMERASPACEPOSITION: (P.xyz, a).
 *     CAMERASPACEREFLECTIONVECTOR: (R, a) with, if local_viewer (or nonlocal == AS_LOCAL),
 *       I = normalize(P.xyz), R = I - 2 (N.I) N; else R per `nonlocal`.
 *     SPHEREMAP: (u, v) from R as above, per `spheremap`, then the policy's (z, w) times a.
 *  4. With a matrix: t = v * texture (row vector), components n..3 set to 0. Without: t = v.
 *  5. PROJECTED (the flag bit, with any count): the divisor q = t[d-1], d = n with a matrix,
 *     else the components the source supplies (PASSTHRU k, SPHEREMAP 2, the others 3); none
 *     for k = 0. Per `projected`: KEEP writes q into component 3 too (Windows' vertex output:
 *     COUNT2|PROJECTED and COUNT3|PROJECTED copy the divisor into w); DIVIDE divides
 *     components 0..d-2 by q (0 where q is +-0: Windows samples (0, 0) there) and sets
 *     components d-1 and 3 to 1.
 *  6. Store components 0..count-1 of t into output set i.
 *
 * OpenGL (per unit i < stage_count, step 1 shared; column vectors; the same arithmetic on
 * the same memory layout):
 *  1. P = MV * p (4 components, w not divided out), N = (MV^-1)^T n (3x3), then
 *     N = normalize(N) if gl_normalize, else N *= f if gl_rescale_normal, where f = 1/length of
 *     the third row of MV^-1's 3x3 (the spec's rescale factor), computed in double and rounded
 *     once. f is defined through the inverse: when MV's 3x3 is not invertible (policy
 *     `singular`), or when f is not a finite float, f = 1 (N stays as the normal matrix makes
 *     it, so N is finite wherever n is and the normal matrix does not overflow it).
 *  2. u = normalize(P.xyz), r = u - 2 (N.u) N (only if a coordinate needs it).
 *  3. Per coordinate c in S,T,R,Q by the unit's gl_texgen[c]:
 *     NONE: component c of input texcoord set i (missing components padded (0,0,0,1)).
 *     OBJECT_LINEAR: object_plane[c] . p. EYE_LINEAR: eye_plane[c] . P.
 *     SPHERE_MAP (S, T): m = 2 sqrt(rx^2 + ry^2 + (rz+1)^2), s = rx/m + 0.5, t = ry/m + 0.5.
 *     REFLECTION_MAP (S, T, R): r.x, r.y, r.z. NORMAL_MAP (S, T, R): N.x, N.y, N.z.
 *  4. t = texture * (s,t,r,q) (the unit's; always; identity is skipped); 5. store into
 *     output set i.
 *
 * Sphere maps at the singular point (m = 0 or |R'| = 0) give (0.5, 0.5).
 */

/* ---------------------------------------------------------------------------------------------
 * State: plain data mirroring fixed-function state. Initialise it with tg_state_init_d3d or
 * tg_state_init_gl, then change fields. Fields of the other API are ignored.
 */
/* The most texture stages (D3D) / texture units (GL) a state holds, and the most input
 * texcoord sets a vertex has. */
#define TG_MAX_STAGES 8
#define TG_MAX_SETS 8

/* One D3D texture stage / GL texture unit. Stage (unit) i writes output set i. */
typedef struct tg_stage_state {
    /* --- Direct3D --- */
    uint32_t texcoord_index; /* D3DTSS_TEXCOORDINDEX as the API has it: TG_TCI_* in the high
                                word, the input texcoord set in the low word (PASSTHRU reads
                                it; a set the vertex does not have reads as zeros) */
    uint32_t ttff;           /* D3DTSS_TEXTURETRANSFORMFLAGS: TG_TTFF_COUNTn, | PROJECTED */

    /* --- OpenGL: unit i reads input texcoord set i --- */
    uint32_t gl_texgen[4];    /* GL_TEXTURE_GEN_MODE (TG_GL_*) for S, T, R, Q; TG_GL_NONE: no
                                 texgen. SPHERE_MAP is valid for S and T only; NORMAL_MAP and
                                 REFLECTION_MAP for S, T and R only (checked enabled or not,
                                 as glTexGen checks them). */
    uint32_t gl_texgen_enable; /* glEnable(GL_TEXTURE_GEN_S .. Q) as bits 0..3: coordinate c
                                  is generated when bit c is set and gl_texgen[c] is not
                                  TG_GL_NONE. The init functions set every bit, so setting a
                                  mode alone enables it; a wrapper passing GL's state through
                                  sets both (GL's defaults: EYE_LINEAR, all disabled). */
    float eye_plane[4][4];    /* per coordinate, in eye space (as GL stores it after multiplying
                                 by the inverse modelview in effect at glTexGen time; see
                                 tg_gl_eye_plane) */
    float object_plane[4][4]; /* per coordinate, in object space */

    /* --- both --- */
    float texture[16]; /* D3DTS_TEXTUREi / unit i's GL_TEXTURE matrix */
} tg_stage_state;

/* The TCI source and the texcoord set of a D3DTSS_TEXCOORDINDEX value. */
#define TG_TCI_SOURCE(texcoord_index) ((uint32_t)(texcoord_index)&0xFFFF0000u)
#define TG_TCI_SET(texcoord_index) ((uint32_t)(texcoord_index)&0xFFFFu)

typedef struct tg_state {
    tg_api api;

    /* --- Direct3D device state (api == TG_API_D3D) --- */
    float world[4][16];    /* D3DTS_WORLDMATRIX(0..3); world[0] alone without blending */
    float view[16];        /* D3DTS_VIEW */
    uint32_t vertex_blend; /* TG_VBLEND_* (number of weights in the blend-weight stream) */
    /* D3DRS_INDEXEDVERTEXBLENDENABLE (default 0): world matrices come from `palette` by the
     * vertex's blend indices (the first vertex_blend + 1 of its 4; one for 0WEIGHTS and
     * DISABLE), not from world[]. palette holds palette_size (1..256) matrices,
     * D3DTS_WORLDMATRIX(0 .. palette_size-1); it is read by tg_plan_create only (the plan
     * keeps what it derives). A vertex index >= palette_size: TG_ERR_INDEX from tg_run_*. */
    int indexed_vertex_blend;
    const float (*palette)[16];
    uint32_t palette_size;
    int normalize_normals; /* D3DRS_NORMALIZENORMALS (default 0) */
    int local_viewer;      /* D3DRS_LOCALVIEWER (default 1) */

    /* --- OpenGL state shared by the units (api == TG_API_GL) --- */
    float modelview[16];   /* glLoadMatrixf order */
    int gl_normalize;      /* GL_NORMALIZE */
    int gl_rescale_normal; /* GL_RESCALE_NORMAL (ignored when gl_normalize is set) */

    /* --- texture stages / units --- */
    uint32_t stage_count; /* 1..TG_MAX_STAGES: stages 0 .. stage_count-1 run, each writing its
                             output set; camera-space P, N, I and R are computed once per vertex
                             for all of them */
    tg_stage_state stage[TG_MAX_STAGES];

    /* policies (see above) */
    tg_spheremap_policy spheremap;
    tg_nonlocal_policy nonlocal;
    tg_count1_policy count1;
    tg_blend_normal_policy blend_normal;
    tg_singular_policy singular;
    tg_position_policy position;
    tg_projected_policy projected;

    tg_tier tier;
} tg_state;

/* D3D defaults: identity matrices, blend DISABLE, TCI PASSTHRU, TTFF DISABLE,
 * NORMALIZENORMALS FALSE, LOCALVIEWER TRUE, tier exact, the default of every policy
 * (singular: TG_SINGULAR_PLAIN_3X3). */
TG_API void tg_state_init_d3d(tg_state *st);

/* GL defaults: identity matrices, no texgen on any coordinate, planes S=(1,0,0,0), T=(0,1,0,0),
 * R=Q=(0,0,0,0) (the GL initial values), GL_NORMALIZE and GL_RESCALE_NORMAL off, tier exact,
 * singular: TG_SINGULAR_IDENTITY. */
TG_API void tg_state_init_gl(tg_state *st);

/* The eye-space plane GL stores for glTexGenfv(GL_EYE_PLANE, plane) while `modelview` is current:
 * out = plane * modelview^-1. Returns TG_ERR_MATRIX if the modelview is not invertible. */
TG_API tg_status tg_gl_eye_plane(const float plane[4], const float modelview[16], float out[4]);

/* The article's texture matrix for "normal" sphere mapping from a normal copied into a
 * 3-component texcoord (D3D, COUNT2): _11,_21,_31 = 0.5*L_11,L_21,L_31, _41 = 0.5,
 * _12,_22,_32 = -0.5*L_12,L_22,L_32, _42 = bias42, the rest of the identity kept. With
 * bias42 = +0.5 it reproduces the SDK loop's (tu, tv); the article prints -0.5, which gives
 * tv - 1. `local_to_eye` is Local*World(*View), D3D memory order. */
TG_API void tg_article_texture_matrix(const float local_to_eye[16], float bias42, float out[16]);

/* ---------------------------------------------------------------------------------------------
 * Streams.
 *
 * SoA input: separate float arrays. Which ones are needed depends on the state:
 *  - x, y, z: object-space position (w = 1). D3D POSITION/REFLECTION/SPHEREMAP (local viewer),
 *    GL EYE/OBJECT_LINEAR, SPHERE_MAP and REFLECTION_MAP.
 *  - nx, ny, nz: object-space normal. Every normal-based mode and the SDK mappings.
 *  - weight[0..vertex_blend-1]: blend weights (D3D vertex blending).
 *  - blend_indices: indexed vertex blending's 4 bytes per vertex (vertex i at 4 i), in the
 *    order blend_indices_type says (TG_VF_INDICES_UBYTE4: index k in byte k;
 *    TG_VF_INDICES_D3DCOLOR: a D3DCOLOR read as (R, G, B, A), indices 0..3 in bytes 2, 1, 0,
 *    3). No alignment needed.
 *  - texcoord[s][0..texcoord_size[s]-1]: input texcoord set s (TG_MAX_SETS sets of 1..4
 *    floats; size 0: the vertex does not have set s). Read by D3D PASSTHRU stages (the set in
 *    the low word of texcoord_index) and GL coordinates without texgen (unit i reads set i).
 *    Missing components are padded the D3D way (k components: a 1 in slot k, zeros after) or
 *    the GL way (0,0,0,1). A set the vertex does not have reads as (0,0,0,0) in D3D (no
 *    padding 1 either) and (0,0,0,1) in GL.
 * Unneeded pointers may be NULL. Pointers must be aligned to float (4 bytes; TG_ERR_STRIDE
 * otherwise); no further alignment is required.
 */
typedef struct tg_soa_in {
    const float *x, *y, *z;
    const float *nx, *ny, *nz;
    const float *weight[3];
    const float *texcoord[TG_MAX_SETS][4];
    uint32_t texcoord_size[TG_MAX_SETS]; /* 0..4 */
    const uint8_t *blend_indices;
    uint32_t blend_indices_type; /* TG_VF_INDICES_UBYTE4 or TG_VF_INDICES_D3DCOLOR */
} tg_soa_in;

/* Output flags: where the destination lives and which kind of store to use.
 *  0 (default): texgen chooses: normal stores for small outputs, streaming (non-temporal)
 *      stores from TG_STREAM_MIN_BYTES of output per call on, where they avoid reading the
 *      destination lines into the cache.
 *  TG_OUT_WRITE_COMBINED: the destination is write-combined (AGP or video memory): always
 *      streaming stores, and never read back.
 *  TG_OUT_STREAM / TG_OUT_CACHED: force streaming / normal stores (at most one of the two).
 * Streaming stores are used on SIMD ISAs by the SDK mapping and the per-vertex modes (D3D
 * camera-space normal/position/reflection, non-local sphere maps, PASSTHRU, blending, GL
 * linear, normal and reflection maps) over SoA outputs that share one alignment, for calls of
 * two vectors or more; the local-viewer sphere maps, interleaved outputs and general plans
 * store normally. Either way the values written are the same. Unknown bits give
 * TG_ERR_ENUM; CACHED together with STREAM or with WRITE_COMBINED (a write-combined destination
 * must not take normal stores) TG_ERR_STATE. */
enum {
    TG_OUT_WRITE_COMBINED = 1u << 0,
    TG_OUT_STREAM = 1u << 1,
    TG_OUT_CACHED = 1u << 2,
};
#define TG_STREAM_MIN_BYTES ((size_t)1 << 20)

/* SoA output: `count` (1..4) float arrays, one per texture-coordinate component. Component c of
 * the generated 4-vector goes to out[c]. TG_TCI_LEGACY_SDK_SPHEREMAP leaves out[0][i], out[1][i]
 * untouched for the vertices it skips. */
typedef struct tg_soa_out {
    float *c[4];
    uint32_t count; /* 1..4 */
    uint32_t flags; /* TG_OUT_* */
} tg_soa_out;

/* Interleaved (AoS) input, D3D vertex-buffer style: element i of a stream is at
 * base + offset + i*stride (bytes). A stream with a NULL base is absent. Bases, offsets and
 * strides need no alignment (elements are copied bytewise); a stride must be at least the
 * element size. Position and normal are
 * 3 floats; weights `vertex_blend` floats of the weight_count the stream holds; texcoord set
 * s texcoord_size[s] floats. */
typedef struct tg_aos_stream {
    const void *base;
    size_t offset;
    size_t stride;
} tg_aos_stream;

typedef struct tg_aos_in {
    tg_aos_stream position, normal, weights;
    uint32_t weight_count; /* floats per vertex in `weights` (0..5): a plan that blends k
                              weights reads k of them, TG_ERR_COMPONENTS if it holds fewer
                              (VERTEXBLEND 3WEIGHTS over an XYZB1 vertex) */
    tg_aos_stream texcoord[TG_MAX_SETS]; /* set s: texcoord_size[s] floats (0..4) */
    uint32_t texcoord_size[TG_MAX_SETS];
    tg_aos_stream blend_indices; /* 4 bytes, in the order of blend_indices_type */
    uint32_t blend_indices_type; /* TG_VF_INDICES_UBYTE4 or TG_VF_INDICES_D3DCOLOR */
} tg_aos_in;

/* Interleaved output: `count` floats per vertex at base + offset + i*stride. The destination may
 * be the same vertex buffer as the input (ProcessVertices into place) as long as the bytes
 * written do not overlap bytes read: the bytes of the n elements of each stream the plan reads
 * (not the gaps between them, not unread streams), with equal or different strides, e.g.
 * normals at +12 with stride 32 and (tu, tv) at +24 with stride 64. The test is exact
 * (TG_ERR_OVERLAP exactly when a byte written is also read); it costs two comparisons per stream
 * for separate buffers and a few divisions for equal strides; different strides whose spans
 * meet add a gcd and at most min(n, min(strides) / gcd + 2) steps of a short loop. */
typedef struct tg_aos_out {
    void *base;
    size_t offset;
    size_t stride;
    uint32_t count; /* 1..4 */
    uint32_t flags; /* TG_OUT_* */
} tg_aos_out;

/* ---------------------------------------------------------------------------------------------
 * Vertex formats: the layout of one vertex of an interleaved (AoS) buffer, decoded from a D3D
 * FVF code (tg_fvf_decode) or a D3D9 vertex declaration (tg_decl_decode). An element at offset
 * OFF is, in vertex i, at base + OFF + i*stride: a tg_aos_stream with that offset and stride.
 *
 * Errors (tg_fvf_decode): TG_ERR_NULL (out), TG_ERR_ENUM (a reserved bit: 0x1, 0x2000; position
 * bits that are no D3DFVF position), TG_ERR_COMPONENTS (TEXCOUNT above 8), TG_ERR_STATE
 * (LASTBETA_UBYTE4 together with LASTBETA_D3DCOLOR; a LASTBETA flag without XYZB1..XYZB5; XYZW),
 * TG_ERR_MISSING_STREAM (no position; XYZRHW). Only XYZ and XYZB1..XYZB5 positions are inputs
 * texgen transforms: XYZRHW vertices are already transformed to screen space (Direct3D runs no
 * vertex processing on them, and there is no object-space position to take to camera space),
 * and XYZW is a clip-space position that D3D9 allows only with programmable vertex processing.
 * The TEXCOORDSIZE bits of the sets past TEXCOUNT describe no data and are ignored, as Wine's
 * D3D9 FVF conversion ignores them (vdecl_convert_fvf reads the first TEXCOUNT sets only).
 *
 * Errors (tg_decl_decode): TG_ERR_NULL (out; elems with count > 0), TG_ERR_ENUM (a stream
 * above 15 other than 0xFF, a type above UNUSED (17), a method above LOOKUPPRESAMPLED (6), a
 * usage above SAMPLE (13)), TG_ERR_STATE (an element texgen reads on a stream other than 0,
 * with a method other than DEFAULT or a type it cannot read for that element, or given twice),
 * TG_ERR_STRIDE (an element described ends past `stride`), TG_ERR_MISSING_STREAM (no POSITION
 * 0, or a POSITIONT element: transformed vertices, as XYZRHW).
 *
 * On error *out is not written; with several faults, which status is returned is not
 * specified. tg_fvf_check / tg_decl_check run the same code without an output and say why, as
 * tg_state_check does.
 */

/* FVF bits (D3DFVF_*, the documented values). */
enum {
    TG_FVF_XYZ = 0x002,
    TG_FVF_XYZRHW = 0x004, /* refused: transformed vertices */
    TG_FVF_XYZB1 = 0x006,  /* XYZBn: the position then n floats ("betas") */
    TG_FVF_XYZB2 = 0x008,
    TG_FVF_XYZB3 = 0x00A,
    TG_FVF_XYZB4 = 0x00C,
    TG_FVF_XYZB5 = 0x00E,
    TG_FVF_XYZW = 0x4002, /* refused: programmable vertex processing only */
    TG_FVF_POSITION_MASK = 0x400E,
    TG_FVF_NORMAL = 0x010,
    TG_FVF_PSIZE = 0x020,
    TG_FVF_DIFFUSE = 0x040,
    TG_FVF_SPECULAR = 0x080,
    TG_FVF_TEXCOUNT_MASK = 0xF00,
    TG_FVF_TEXCOUNT_SHIFT = 8,
    TG_FVF_LASTBETA_UBYTE4 = 0x1000,   /* the last beta holds 4 blend indices, UBYTE4 */
    TG_FVF_LASTBETA_D3DCOLOR = 0x8000, /* the last beta holds 4 blend indices, D3DCOLOR */
};
/* TEXn: n texture coordinate sets (0..8). TEXCOORDSIZEk(set): set `set` has k floats; a set
 * without one has 2 (TEXCOORDSIZE2 is 0). */
#define TG_FVF_TEX(n) ((uint32_t)(n) << TG_FVF_TEXCOUNT_SHIFT)
#define TG_FVF_TEXCOORDSIZE1(set) (3u << ((set) * 2 + 16))
#define TG_FVF_TEXCOORDSIZE2(set) (0u)
#define TG_FVF_TEXCOORDSIZE3(set) (1u << ((set) * 2 + 16))
#define TG_FVF_TEXCOORDSIZE4(set) (2u << ((set) * 2 + 16))

/* The offset of an element the vertex does not have. */
#define TG_VF_ABSENT ((size_t)-1)
/* The most texture coordinate sets a vertex has (TEX8; TEXCOORD0..7). */
#define TG_VF_MAX_TEX 8

/* tg_vertex_format.position: how the position is stored. */
enum {
    TG_VF_POSITION_XYZ = 1, /* 3 floats, object space (w = 1): D3DFVF_XYZ(Bn), POSITION FLOAT3 */
    TG_VF_POSITION_XYZRHW = 2, /* 4 floats, transformed (screen space): D3DFVF_XYZRHW, from
                                  tg_fvf_decode_dest only (a destination's layout) */
};

/* tg_vertex_format.indices: how the 4 blend indices (indexed vertex blending) are stored. */
enum {
    TG_VF_INDICES_NONE = 0,
    TG_VF_INDICES_UBYTE4 = 1,   /* 4 bytes, index k in byte k */
    TG_VF_INDICES_D3DCOLOR = 2, /* a D3DCOLOR DWORD 0xAARRGGBB read as (R, G, B, A): indices 0..3
                                   in bytes 2, 1, 0, 3 (little-endian) */
};

/* One vertex of an interleaved buffer. Offsets are in bytes from the start of the vertex;
 * TG_VF_ABSENT for an element the vertex does not have. The decoders write every field and
 * the struct has no padding, so two formats compare equal with memcmp exactly when they
 * describe the same layout. */
typedef struct tg_vertex_format {
    size_t stride;          /* bytes from one vertex to the next: the FVF's vertex size, or the
                               stride given to tg_decl_decode */
    size_t position_offset; /* the position (tg_vertex_format.position); always present */
    size_t weight_offset;   /* weight_count floats of blend weights; TG_VF_ABSENT for none */
    size_t indices_offset;  /* 4 blend indices (tg_vertex_format.indices); TG_VF_ABSENT for none */
    size_t normal_offset;   /* 3 floats, object space */
    size_t psize_offset;    /* 1 float, the point size (not read by texgen; for copying) */
    size_t diffuse_offset;  /* 1 D3DCOLOR DWORD (not read by texgen; for copying) */
    size_t specular_offset; /* 1 D3DCOLOR DWORD (not read by texgen; for copying) */
    uint32_t position;      /* TG_VF_POSITION_XYZ */
    uint32_t weight_count;  /* FVF: the betas of XYZB1..XYZB5 (1..5), one fewer with a LASTBETA
                               flag (the last beta is then the indices); 0 for XYZ. Declaration:
                               BLENDWEIGHT 0 as FLOAT1..FLOAT4 (1..4), 0 without one. */
    uint32_t indices;       /* TG_VF_INDICES_*: FVF LASTBETA_UBYTE4 / LASTBETA_D3DCOLOR;
                               declaration BLENDINDICES 0 as UBYTE4 / D3DCOLOR */
    uint32_t tex_count;     /* texture coordinate sets: 0..8, sets 0..tex_count-1. FVF: TEXn.
                               Declaration: 1 + the highest TEXCOORD 0..7 usage index given
                               (0 without one) */
    size_t tex_offset[TG_VF_MAX_TEX];       /* set k: tex_components[k] floats at tex_offset[k];
                                               TG_VF_ABSENT for k >= tex_count and for a set a
                                               declaration leaves out */
    uint32_t tex_components[TG_VF_MAX_TEX]; /* 1..4; 0 where tex_offset[k] is TG_VF_ABSENT */
} tg_vertex_format;

/* Decodes a D3D FVF code. The elements follow each other in the documented FVF order, with no
 * padding: position (12 bytes), the blend weights (4 each), the blend indices (4), normal (12),
 * point size (4), diffuse (4), specular (4), then the texture coordinate sets in order
 * (4 per float, TEXCOORDSIZEn). D3DFVF_XYZ | D3DFVF_NORMAL | D3DFVF_TEX1: normal at 12, set 0
 * (2 floats) at 24, stride 32. Errors above; on error *out is not written. */
TG_API tg_status tg_fvf_decode(uint32_t fvf, tg_vertex_format *out);
/* tg_fvf_decode's checks without an output: the status tg_fvf_decode returns for fvf (never
 * TG_ERR_NULL), and one line in why naming the fault, e.g. "fvf 0x00009006: LASTBETA_UBYTE4
 * and LASTBETA_D3DCOLOR together (the last beta has one type)"; "" for TG_OK. why may be NULL;
 * otherwise at most len bytes are written, NUL-terminated (truncated if need be). */
TG_API tg_status tg_fvf_check(uint32_t fvf, char *why, size_t len);
/* The layout of a destination vertex buffer (ProcessVertices), whose vertices are usually
 * transformed: tg_fvf_decode that also accepts XYZRHW (16 bytes of position, position
 * TG_VF_POSITION_XYZRHW), for tg_aos_out_from_format; tg_aos_in_from_format refuses such a
 * format (TG_ERR_MISSING_STREAM: no object-space position to read). The same errors
 * otherwise; tg_fvf_check_dest says why. */
TG_API tg_status tg_fvf_decode_dest(uint32_t fvf, tg_vertex_format *out);
TG_API tg_status tg_fvf_check_dest(uint32_t fvf, char *why, size_t len);

/* One element of a D3D9 vertex declaration: the members, order, types and size (8 bytes) of
 * D3DVERTEXELEMENT9, so an array of those can be copied into an array of these with memcpy.
 * Values are D3D9's: */
typedef struct tg_vertex_element {
    uint16_t stream;     /* 0..15; 0xFF (TG_DECL_END_STREAM) ends the declaration (D3DDECL_END) */
    uint16_t offset;     /* bytes from the start of the vertex in its stream */
    uint8_t type;        /* TG_DECLTYPE_* (D3DDECLTYPE) */
    uint8_t method;      /* TG_DECLMETHOD_* (D3DDECLMETHOD) */
    uint8_t usage;       /* TG_DECLUSAGE_* (D3DDECLUSAGE) */
    uint8_t usage_index; /* which one of that usage (TEXCOORD k, COLOR 0 diffuse / 1 specular) */
} tg_vertex_element;

#define TG_DECL_END_STREAM 0xFF

/* D3DDECLTYPE. */
enum {
    TG_DECLTYPE_FLOAT1 = 0,
    TG_DECLTYPE_FLOAT2 = 1,
    TG_DECLTYPE_FLOAT3 = 2,
    TG_DECLTYPE_FLOAT4 = 3,
    TG_DECLTYPE_D3DCOLOR = 4,
    TG_DECLTYPE_UBYTE4 = 5,
    TG_DECLTYPE_SHORT2 = 6,
    TG_DECLTYPE_SHORT4 = 7,
    TG_DECLTYPE_UBYTE4N = 8,
    TG_DECLTYPE_SHORT2N = 9,
    TG_DECLTYPE_SHORT4N = 10,
    TG_DECLTYPE_USHORT2N = 11,
    TG_DECLTYPE_USHORT4N = 12,
    TG_DECLTYPE_UDEC3 = 13,
    TG_DECLTYPE_DEC3N = 14,
    TG_DECLTYPE_FLOAT16_2 = 15,
    TG_DECLTYPE_FLOAT16_4 = 16,
    TG_DECLTYPE_UNUSED = 17,
};

/* D3DDECLMETHOD. texgen reads elements with DEFAULT only (the others are computed by the
 * tessellator, not stored in the vertex). */
enum {
    TG_DECLMETHOD_DEFAULT = 0,
    TG_DECLMETHOD_PARTIALU = 1,
    TG_DECLMETHOD_PARTIALV = 2,
    TG_DECLMETHOD_CROSSUV = 3,
    TG_DECLMETHOD_UV = 4,
    TG_DECLMETHOD_LOOKUP = 5,
    TG_DECLMETHOD_LOOKUPPRESAMPLED = 6,
};

/* D3DDECLUSAGE. */
enum {
    TG_DECLUSAGE_POSITION = 0,
    TG_DECLUSAGE_BLENDWEIGHT = 1,
    TG_DECLUSAGE_BLENDINDICES = 2,
    TG_DECLUSAGE_NORMAL = 3,
    TG_DECLUSAGE_PSIZE = 4,
    TG_DECLUSAGE_TEXCOORD = 5,
    TG_DECLUSAGE_TANGENT = 6,
    TG_DECLUSAGE_BINORMAL = 7,
    TG_DECLUSAGE_TESSFACTOR = 8,
    TG_DECLUSAGE_POSITIONT = 9,
    TG_DECLUSAGE_COLOR = 10,
    TG_DECLUSAGE_FOG = 11,
    TG_DECLUSAGE_DEPTH = 12,
    TG_DECLUSAGE_SAMPLE = 13,
};

/* Decodes the stream-0 vertex of a D3D9 vertex declaration into the same description as
 * tg_fvf_decode. Reads elems[0 .. count-1], stopping early at the first element with stream
 * 0xFF (D3DDECL_END); elems may be NULL when count is 0. A declaration holds no stride: pass
 * the stream's (SetStreamSource); every element described must end within it.
 * The elements texgen reads, with usage index 0 unless said, must be on stream 0 with method
 * DEFAULT, each at most once, as:
 *   POSITION FLOAT3; NORMAL FLOAT3; BLENDWEIGHT FLOAT1..FLOAT4; BLENDINDICES UBYTE4 or
 *   D3DCOLOR; TEXCOORD 0..7 FLOAT1..FLOAT4.
 * PSIZE 0 (FLOAT1), COLOR 0 (diffuse) and COLOR 1 (specular) (D3DCOLOR) are described where
 * they have these types, stream 0 and method DEFAULT, and are otherwise left absent (texgen
 * does not read them; each may still be given once only). Every other element (TEXCOORD 8 and
 * up, POSITION 1 and NORMAL 1 of tweening, TANGENT, FOG, any element of another stream that
 * texgen does not read, ...) is ignored. A POSITIONT element is refused like XYZRHW. Errors
 * above; on error *out is not written. */
TG_API tg_status tg_decl_decode(const tg_vertex_element *elems, size_t count, size_t stride,
                                tg_vertex_format *out);
/* tg_decl_decode's checks without an output, with the reason in why as tg_fvf_check, e.g.
 * "element 1 (NORMAL 0): type FLOAT16_4: texgen reads NORMAL as FLOAT3". */
TG_API tg_status tg_decl_check(const tg_vertex_element *elems, size_t count, size_t stride,
                               char *why, size_t len);

/* The input streams of an interleaved vertex buffer at `base` laid out as vf: position,
 * normal, blend weights, blend indices (and their type) and every texcoord set vf has (the
 * others absent). Errors: TG_ERR_NULL, TG_ERR_MISSING_STREAM (an XYZRHW layout of
 * tg_fvf_decode_dest), TG_ERR_COMPONENTS (a format no decoder makes). On error *in is not
 * written. */
TG_API tg_status tg_aos_in_from_format(const tg_vertex_format *vf, const void *base,
                                       tg_aos_in *in);
/* The outputs of a destination vertex buffer at `base` laid out as vf (ProcessVertices): one
 * per texcoord set of vf, out[k] = set k with vf's component count and `flags`, *count =
 * vf->tex_count: a plan with stage_count = *count writes the destination's texcoord sets and
 * no other byte of it. Errors: TG_ERR_NULL, TG_ERR_MISSING_STREAM (a declaration that leaves
 * out a set below tex_count), TG_ERR_COMPONENTS. On error nothing is written. */
TG_API tg_status tg_aos_out_from_format(const tg_vertex_format *vf, void *base, uint32_t flags,
                                        tg_aos_out out[TG_MAX_STAGES], uint32_t *count);

/* ---------------------------------------------------------------------------------------------
 * Plans.
 */
typedef struct tg_plan tg_plan;

/* Validates `st` and precomputes everything that does not depend on the vertices (world-view
 * products, normal matrices, the list of stages). Every TEXTURETRANSFORMFLAGS value is valid
 * (as Direct3D accepts them); stages from stage_count on are not read. Errors: TG_ERR_NULL (a
 * NULL palette with indexed blending), TG_ERR_ENUM (unknown api, TCI source, blend, GL mode,
 * policy or tier), TG_ERR_STATE (GL SPHERE_MAP on R or Q, NORMAL/REFLECTION_MAP on Q, an SDK
 * mapping with blending or a texture transform), TG_ERR_COMPONENTS (stage_count outside 1..8,
 * palette_size outside 1..256), TG_ERR_MATRIX (a non-finite matrix or plane),
 * TG_ERR_UNSUPPORTED (VERTEXBLEND TWEENING), TG_ERR_NOMEM.
 * On error *plan is set to NULL. tg_state_check says which field is at fault. */
TG_API tg_status tg_plan_create(const tg_state *st, tg_plan **plan);
/* Runs tg_plan_create's checks of `st` (the same code) without making a plan: returns the status
 * tg_plan_create would return for it (TG_OK, TG_ERR_NULL for a NULL st, TG_ERR_ENUM,
 * TG_ERR_STATE, TG_ERR_COMPONENTS, TG_ERR_MATRIX or TG_ERR_UNSUPPORTED; never TG_ERR_NOMEM)
 * and writes into why one line naming the field at fault and its value, e.g.
 * "stage[1].ttff: TCI SDK_SPHEREMAP takes no texture transform (DISABLE), got COUNT2",
 * "stage[0].gl_texgen[2] (R): SPHERE_MAP is only valid for S and T", "world[1]: element 5
 * (_22) is NaN"; "" for TG_OK. why may be NULL; otherwise at most len bytes are
 * written, NUL-terminated (truncated if need be). Thread-safe; reads st only. */
TG_API tg_status tg_state_check(const tg_state *st, char *why, size_t len);
TG_API void tg_plan_destroy(tg_plan *plan);

/* The number of outputs a run of the plan writes: the state's stage_count (one output set per
 * texture stage / unit); 0 for NULL. */
TG_API uint32_t tg_plan_output_count(const tg_plan *plan);

/* Run a plan over n vertices. `out` points to tg_plan_output_count(plan) outputs: out[i]
 * receives the output set of stage i (each with its own count and flags). No output may
 * overlap another or an input any stage reads (blend indices included). Errors (nothing is
 * written): TG_ERR_NULL, TG_ERR_MISSING_STREAM, TG_ERR_COMPONENTS, TG_ERR_STRIDE,
 * TG_ERR_OVERFLOW, TG_ERR_OVERLAP, TG_ERR_INDEX (a blend index past the palette), TG_ERR_ENUM
 * (unknown output flags or blend-index type), TG_ERR_STATE (conflicting output flags).
 * n = 0 is valid and writes nothing. */
TG_API tg_status tg_run_soa(const tg_plan *plan, const tg_soa_in *in, const tg_soa_out *out,
                            size_t n);
TG_API tg_status tg_run_aos(const tg_plan *plan, const tg_aos_in *in, const tg_aos_out *out,
                            size_t n);

/* One-shot conveniences: create a plan, run it, destroy it. */
TG_API tg_status tg_eval_soa(const tg_state *st, const tg_soa_in *in, const tg_soa_out *out,
                             size_t n);
TG_API tg_status tg_eval_aos(const tg_state *st, const tg_aos_in *in, const tg_aos_out *out,
                             size_t n);

/* ---------------------------------------------------------------------------------------------
 * CPU and ISA information.
 */
typedef enum tg_isa {
    TG_ISA_SCALAR = 0, /* portable C, the exact reference */
    TG_ISA_SSE2 = 1,
    TG_ISA_AVX2 = 2,   /* AVX2 + FMA */
    TG_ISA_AVX512 = 3, /* AVX-512 F, VL, DQ */
} tg_isa;

/* CPU feature bits reported by tg_cpu_flags. The OS bits say that the OS saves the YMM / ZMM
 * state (XGETBV); an ISA is usable only with its OS bit. */
enum {
    TG_CPU_SSE2 = 1u << 0,
    TG_CPU_SSE41 = 1u << 1,
    TG_CPU_AVX = 1u << 2,
    TG_CPU_FMA = 1u << 3,
    TG_CPU_AVX2 = 1u << 4,
    TG_CPU_AVX512F = 1u << 5,
    TG_CPU_AVX512VL = 1u << 6,
    TG_CPU_AVX512DQ = 1u << 7,
    TG_CPU_AVX512BW = 1u << 8,
    TG_CPU_OS_YMM = 1u << 9,
    TG_CPU_OS_ZMM = 1u << 10,
};

/* Features of the running CPU (detected once, thread-safe). */
TG_API uint32_t tg_cpu_flags(void);
/* Is `isa` usable on this CPU and OS? SSE2: SSE2. AVX2: AVX, AVX2 and FMA (FMA is checked
 * apart from AVX2) with the OS saving YMM state. AVX512: F, VL and DQ with ZMM state, plus
 * everything AVX2 needs. Scalar: always. */
TG_API int tg_isa_supported(tg_isa isa);
/* The best ISA this CPU supports. */
TG_API tg_isa tg_isa_best(void);
/* The ISA that tg_run_* use: min(tg_isa_best(), cap). */
TG_API tg_isa tg_isa_active(void);
/* The cap: at first use it is read from the environment variable TEXGEN_ISA
 * (scalar|sse2|avx2|avx512; unset or unknown values mean no cap), and tg_isa_set_cap changes
 * it. Cumulative: `avx2` means "at most AVX2"; a cap above what the CPU has changes nothing.
 * tg_isa_set_cap returns TG_ERR_ENUM for values outside tg_isa. Thread-safe: runs already in
 * progress finish on the ISA they started with. */
TG_API tg_isa tg_isa_cap(void);
TG_API tg_status tg_isa_set_cap(tg_isa cap);
/* "scalar", "sse2", "avx2", "avx512"; "unknown" for other values. */
TG_API const char *tg_isa_name(tg_isa isa);

/* TG_VERSION_STRING, the library's version ("0.1.0"). */
TG_API const char *tg_version(void);

#ifdef __cplusplus
}
#endif

#endif /* TEXGEN_H */
