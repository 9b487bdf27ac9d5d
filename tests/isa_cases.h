/* isa_cases.h - the mode table, the seeded vertex generator and the error measure shared by
 * tests/test_isa.c and bench/tier_errors.c, so that the error bounds the test enforces are the
 * ones the benchmark measures, on the same input distribution with the same measure.
 *
 * Header-only (static inline) because it is compiled into two programs in two directories.
 *
 * Input distribution ("ordinary" vertices), chosen so that no step of any mode is
 * ill-conditioned, which makes the maximum error a property of the tier and not of luck:
 *  - positions in [-1,1]^3; world/modelview = rotation x scale [0.5,2] (anisotropic unless the
 *    mode needs uniform scale) + translation [-1,1]; the camera 10 units away (D3D +z, GL -z),
 *    so |P| >= 4.8 and the eye vector is never short;
 *  - normals: random directions of length [0.5,1.5] (unit for the SDK mappings); the normal
 *    matrix has singular values in [0.5,2] (condition <= 4), so |N| >= 1/4;
 *  - blending: world_i = world_0 x (a rotation by <= 0.3 rad), weights positive with
 *    sum 1 (the last implied), so blended normals never cancel;
 *  - DIVIDE_W: the view has a projective column (0.01, 0.02, 0.03, 1): w in [0.69, 1.31];
 *  - PROJECTED: the divisor column of the texture matrix is (0.1, 0.1, cz, 1) with cz = 1 when
 *    the source vector's w is 0 (LH sphere map), else 0.1, and the sources are bounded
 *    (unit normals, sphere maps, texcoords in [-1,1]): divisor >= 0.7;
 *  - sphere maps: vertices whose reflection vector lies within IC_NEAR_DIST of the map's
 *    singular direction are classed "near" (their error grows without bound as R approaches
 *    the singularity, in every tier, since the mapping is discontinuous there) and are measured
 *    separately; a near-singular set is generated on purpose for those modes;
 *  - legacy SDK loop: vertices whose camera-space normal z is within 1e-4 of 0 are classed
 *    "near" (the skip decision may legitimately differ between tiers).
 * "Hard" vertices replace fields by 0, -0, denormals, 1e20, 1e-30, FLT_MAX, NaN, +-Inf and axis
 * vectors; they are compared bitwise in the exact tier and against the documented contracts
 * (NaN poisoning, [0,1] range, unit length) in every tier.
 */
#ifndef TG_TEST_ISA_CASES_H
#define TG_TEST_ISA_CASES_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "oracle.h"
#include "testutil.h"
#include "texgen_tools.h"

#define IC_MAX_MODES 160
#define IC_NEAR_DIST 0.1   /* sphere maps: |R - singular direction| below this is "near" */
#define IC_LEGACY_EPS 1e-4 /* legacy SDK: |nz'| below this is "near" */

enum { IC_ORDINARY = 0, IC_HARD = 1, IC_NEAR = 2 };

/* matrix-design flags */
enum {
    IC_F_DIVW = 1u << 0,     /* projective view column (DIVIDE_W) */
    IC_F_PROJ = 1u << 1,     /* safe divisor column in the texture matrix (PROJECTED) */
    IC_F_PROJ_W0 = 1u << 2,  /* ... for a source vector whose w is 0 */
    IC_F_SINGULAR = 1u << 3, /* world[0] (GL: modelview) with a zero third row */
    IC_F_IDENTITY = 1u << 4, /* every matrix identity: exact singular points are reachable */
    IC_F_UNIFORM = 1u << 5,  /* uniform scale only */
    IC_F_TEXID = 1u << 6,    /* identity texture matrix */
    IC_F_ROTONLY = 1u << 7,  /* world and view are rotations (+translation), no scale */
    IC_F_UNITNRM = 1u << 8,  /* unit-length object normals */
};

/* sphere flavour of a mode */
enum { IC_SPH_NONE, IC_SPH_D3D_LH, IC_SPH_D3D_GL, IC_SPH_GL };

typedef struct ic_mode {
    char name[80];
    tg_state st;     /* tier is set per run */
    uint32_t ncomp;  /* output components stored */
    uint32_t ncheck; /* components compared with the oracle (SDK mappings: 2) */
    uint32_t tex_count;
    uint32_t flags;
    int sphere;     /* IC_SPH_* */
    int unit;       /* unit-range mode (sphere maps, SDK): errors are also given in texels */
    int legacy;     /* the legacy SDK loop: skipped vertices keep the old output */
    int normalized; /* components 0..2 are a normalized vector (unit-length contract) */
    int reads_pos, reads_nrm, nweights; /* streams the mode reads (NaN-poisoning contract) */
} ic_mode;

typedef struct ic_data {
    size_t n;
    float *f[13]; /* x y z nx ny nz w0 w1 w2 t0 t1 t2 t3 */
    unsigned char *cls;
} ic_data;

enum { IC_X, IC_Y, IC_Z, IC_NX, IC_NY, IC_NZ, IC_W0, IC_W1, IC_W2, IC_T0, IC_T1, IC_T2, IC_T3 };

/* ---------------------------------------------------------------------------------------------
 * matrices
 */

/* a rotation by at most `amax` radians about a random axis, row-vector form */
static inline void ic_small_rotation(tu_rng *r, double amax, float m[16])
{
    double a[3];
    tu_unit_vector(r, a);
    double ang = tu_uniform(r, -amax, amax);
    double c = cos(ang), s = sin(ang), k = 1.0 - c;
    double rot[3][3] = {
        {c + a[0] * a[0] * k, a[0] * a[1] * k + a[2] * s, a[0] * a[2] * k - a[1] * s},
        {a[1] * a[0] * k - a[2] * s, c + a[1] * a[1] * k, a[1] * a[2] * k + a[0] * s},
        {a[2] * a[0] * k + a[1] * s, a[2] * a[1] * k - a[0] * s, c + a[2] * a[2] * k},
    };
    tu_identity(m);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[4 * i + j] = (float)rot[i][j];
}

/* the source vector's texture-matrix column c := (0.1, 0.1, cz, 1) */
static inline void ic_safe_column(float t[16], uint32_t c, float cz)
{
    t[c] = 0.1f;
    t[4 + c] = 0.1f;
    t[8 + c] = cz;
    t[12 + c] = 1.0f;
}

static inline void ic_make_matrices(ic_mode *m, tu_rng *r)
{
    tg_state *st = &m->st;
    int aniso = !(m->flags & IC_F_UNIFORM);
    double smin = (m->flags & IC_F_ROTONLY) ? 1.0 : 0.5;
    double smax = (m->flags & IC_F_ROTONLY) ? 1.0 : 2.0;
    if (m->flags & IC_F_IDENTITY)
        return; /* tg_state_init_* left identities */
    float view[16];
    tu_random_affine(r, view, 1.0, 1.0, 0.0, 0);
    view[12] = 0.0f, view[13] = 0.0f;
    view[14] = st->api == TG_API_D3D ? 10.0f : -10.0f;
    if (m->flags & IC_F_DIVW)
        view[3] = 0.01f, view[7] = 0.02f, view[11] = 0.03f;
    float base[16];
    tu_random_affine(r, base, smin, smax, 1.0, aniso);
    if (m->flags & IC_F_SINGULAR)
        base[8] = base[9] = base[10] = 0.0f;
    if (st->api == TG_API_D3D) {
        memcpy(st->view, view, sizeof view);
        memcpy(st->world[0], base, sizeof base);
        for (int i = 1; i < 4; i++) {
            float rot[16];
            ic_small_rotation(r, 0.3, rot);
            tu_mat_mul(rot, base, st->world[i]); /* a small object-space rotation first */
        }
    } else {
        tu_mat_mul(base, view, st->modelview);
        for (int c = 0; c < 4; c++)
            for (int j = 0; j < 4; j++) {
                st->stage[0].eye_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
                st->stage[0].object_plane[c][j] = (float)tu_uniform(r, -1.0, 1.0);
            }
    }
    if (m->flags & IC_F_TEXID) {
        tu_identity(st->stage[0].texture);
    } else {
        tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
        if (m->flags & IC_F_PROJ) {
            uint32_t n = st->stage[0].ttff & ~(uint32_t)TG_TTFF_PROJECTED;
            ic_safe_column(st->stage[0].texture, n - 1, (m->flags & IC_F_PROJ_W0) ? 1.0f : 0.1f);
        }
    }
}

/* ---------------------------------------------------------------------------------------------
 * the mode table
 */

typedef struct ic_table {
    ic_mode *m;
    size_t count;
    uint64_t seed;
} ic_table;

static inline const char *ic_tci_name(uint32_t tci)
{
    switch (tci) {
    case TG_TCI_PASSTHRU:
        return "passthru";
    case TG_TCI_CAMERASPACENORMAL:
        return "normal";
    case TG_TCI_CAMERASPACEPOSITION:
        return "position";
    case TG_TCI_CAMERASPACEREFLECTIONVECTOR:
        return "reflect";
    case TG_TCI_SPHEREMAP:
        return "spheremap";
    case TG_TCI_SDK_SPHEREMAP:
        return "sdk";
    case TG_TCI_LEGACY_SDK_SPHEREMAP:
        return "LEGACY-sdk";
    }
    return "?";
}

static inline const char *ic_gl_name(uint32_t g)
{
    switch (g) {
    case TG_GL_NONE:
        return "none";
    case TG_GL_EYE_LINEAR:
        return "eye";
    case TG_GL_OBJECT_LINEAR:
        return "obj";
    case TG_GL_SPHERE_MAP:
        return "sphere";
    case TG_GL_NORMAL_MAP:
        return "nmap";
    case TG_GL_REFLECTION_MAP:
        return "rmap";
    }
    return "?";
}

static inline void ic_finish(ic_table *t, ic_mode *m)
{
    if (t->count >= IC_MAX_MODES) {
        fprintf(stderr, "isa_cases: IC_MAX_MODES too small\n");
        abort();
    }
    tg_state *st = &m->st;
    if (st->api == TG_API_D3D) {
        uint32_t tci = st->stage[0].texcoord_index;
        int sdk = tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        int reflect = tci == TG_TCI_CAMERASPACEREFLECTIONVECTOR || tci == TG_TCI_SPHEREMAP;
        int local = st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
        m->reads_pos = tci == TG_TCI_CAMERASPACEPOSITION || (reflect && local);
        m->reads_nrm = sdk || reflect || tci == TG_TCI_CAMERASPACENORMAL;
        m->nweights = (m->reads_pos || m->reads_nrm) && !sdk ? st->vertex_blend : 0;
        m->legacy = tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        m->ncheck = sdk ? 2 : m->ncomp;
        if (tci == TG_TCI_SPHEREMAP && st->stage[0].ttff == TG_TTFF_DISABLE)
            m->sphere = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? IC_SPH_D3D_LH : IC_SPH_D3D_GL;
        else if (tci == TG_TCI_SPHEREMAP)
            m->sphere = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? -IC_SPH_D3D_LH : -IC_SPH_D3D_GL;
        m->unit = sdk || m->sphere > 0;
        m->normalized = tci == TG_TCI_CAMERASPACENORMAL && st->normalize_normals &&
                        (st->stage[0].ttff & ~(uint32_t)TG_TTFF_PROJECTED) <= 1 &&
                        !(st->stage[0].ttff == TG_TTFF_COUNT1 && st->count1 == TG_COUNT1_TRANSFORM);
        if (sdk)
            m->flags |= IC_F_ROTONLY | IC_F_UNITNRM;
    } else {
        int sph = 0, pos = 0, nrm = 0;
        for (int c = 0; c < 4; c++) {
            uint32_t g = st->stage[0].gl_texgen[c];
            sph |= g == TG_GL_SPHERE_MAP;
            pos |= g == TG_GL_EYE_LINEAR || g == TG_GL_OBJECT_LINEAR || g == TG_GL_SPHERE_MAP ||
                   g == TG_GL_REFLECTION_MAP;
            nrm |= g == TG_GL_SPHERE_MAP || g == TG_GL_REFLECTION_MAP || g == TG_GL_NORMAL_MAP;
        }
        m->reads_pos = pos;
        m->reads_nrm = nrm;
        m->ncheck = m->ncomp;
        if (sph)
            m->sphere = (m->flags & IC_F_TEXID) ? IC_SPH_GL : -IC_SPH_GL;
        m->unit = m->sphere > 0 && st->stage[0].gl_texgen[0] == TG_GL_SPHERE_MAP &&
                  st->stage[0].gl_texgen[1] == TG_GL_SPHERE_MAP;
        m->normalized = st->gl_normalize && (m->flags & IC_F_TEXID) &&
                        st->stage[0].gl_texgen[0] == TG_GL_NORMAL_MAP &&
                        st->stage[0].gl_texgen[1] == TG_GL_NORMAL_MAP &&
                        st->stage[0].gl_texgen[2] == TG_GL_NORMAL_MAP;
    }
    tu_rng r;
    tu_rng_init(&r, t->seed ^ (UINT64_C(0xA24BAED4963EE407) * (uint64_t)(t->count + 1)));
    ic_make_matrices(m, &r);
    t->m[t->count++] = *m;
}

static inline ic_mode ic_d3d(uint32_t tci)
{
    ic_mode m;
    memset(&m, 0, sizeof m);
    tg_state_init_d3d(&m.st);
    m.st.stage[0].texcoord_index = tci;
    m.ncomp = 4;
    return m;
}

static inline ic_mode ic_gl(uint32_t s, uint32_t t, uint32_t r, uint32_t q)
{
    ic_mode m;
    memset(&m, 0, sizeof m);
    tg_state_init_gl(&m.st);
    m.st.stage[0].gl_texgen[0] = s, m.st.stage[0].gl_texgen[1] = t, m.st.stage[0].gl_texgen[2] = r,
    m.st.stage[0].gl_texgen[3] = q;
    m.ncomp = 4;
    return m;
}

static inline const char *ic_nonlocal_name(const tg_state *st)
{
    if (st->local_viewer)
        return "local";
    switch (st->nonlocal) {
    case TG_NONLOCAL_VIEWER_MINUS_Z:
        return "nonlocal-minusz";
    case TG_NONLOCAL_DOC_FORMULA:
        return "nonlocal-doc";
    default:
        return "nonlocal-aslocal";
    }
}

/* Builds every mode; matrices are drawn from `seed` (each mode its own stream). */
static inline void ic_build(ic_table *t, uint64_t seed)
{
    t->m = calloc(IC_MAX_MODES, sizeof *t->m);
    if (!t->m)
        abort();
    t->count = 0;
    t->seed = seed;
    ic_mode m;

    /* D3D PASSTHRU with 0..4 texcoord components */
    for (uint32_t k = 0; k <= 4; k++) {
        m = ic_d3d(TG_TCI_PASSTHRU);
        m.tex_count = k;
        snprintf(m.name, sizeof m.name, "d3d passthru tex%u", (unsigned)k);
        ic_finish(t, &m);
    }
    /* CAMERASPACENORMAL, POSITION */
    for (int nn = 0; nn < 2; nn++) {
        m = ic_d3d(TG_TCI_CAMERASPACENORMAL);
        m.st.normalize_normals = nn;
        snprintf(m.name, sizeof m.name, "d3d normal%s", nn ? " normalize" : "");
        ic_finish(t, &m);
    }
    for (int dw = 0; dw < 2; dw++) {
        m = ic_d3d(TG_TCI_CAMERASPACEPOSITION);
        if (dw) {
            m.st.position = TG_POSITION_DIVIDE_W;
            m.flags |= IC_F_DIVW;
        }
        snprintf(m.name, sizeof m.name, "d3d position%s", dw ? " divide-w" : "");
        ic_finish(t, &m);
    }
    /* REFLECTIONVECTOR and SPHEREMAP: local viewer and each non-local policy, normalize on/off;
     * SPHEREMAP with both formulas */
    for (int sph = 0; sph < 3; sph++) {
        for (int v = 0; v < 4; v++) {
            for (int nn = 0; nn < 2; nn++) {
                m = ic_d3d(sph ? TG_TCI_SPHEREMAP : TG_TCI_CAMERASPACEREFLECTIONVECTOR);
                m.st.spheremap = sph == 2 ? TG_SPHEREMAP_GL_VERBATIM : TG_SPHEREMAP_LH_MIRROR;
                m.st.local_viewer = v == 0;
                m.st.nonlocal = v == 1   ? TG_NONLOCAL_VIEWER_MINUS_Z
                                : v == 2 ? TG_NONLOCAL_DOC_FORMULA
                                         : TG_NONLOCAL_AS_LOCAL;
                if (v == 0)
                    m.st.nonlocal = (tg_nonlocal_policy)(nn ? 1 : 2); /* ignored when local */
                m.st.normalize_normals = nn;
                snprintf(m.name, sizeof m.name, "d3d %s%s %s%s",
                         ic_tci_name(m.st.stage[0].texcoord_index),
                         sph == 1   ? "-lh"
                         : sph == 2 ? "-glverbatim"
                                    : "",
                         ic_nonlocal_name(&m.st), nn ? " normalize" : "");
                ic_finish(t, &m);
            }
        }
    }
    /* identity matrices: the sphere maps' exact singular points are reachable from axis
     * normals and a zero position */
    for (int sph = 0; sph < 2; sph++)
        for (int v = 0; v < 2; v++) {
            m = ic_d3d(TG_TCI_SPHEREMAP);
            m.st.spheremap = sph ? TG_SPHEREMAP_GL_VERBATIM : TG_SPHEREMAP_LH_MIRROR;
            m.st.local_viewer = v == 0;
            m.flags |= IC_F_IDENTITY;
            snprintf(m.name, sizeof m.name, "d3d spheremap-%s %s identity",
                     sph ? "glverbatim" : "lh", v ? "nonlocal-minusz" : "local");
            ic_finish(t, &m);
        }
    /* local reflection with DIVIDE_W */
    m = ic_d3d(TG_TCI_CAMERASPACEREFLECTIONVECTOR);
    m.st.position = TG_POSITION_DIVIDE_W;
    m.st.normalize_normals = 1;
    m.flags |= IC_F_DIVW;
    snprintf(m.name, sizeof m.name, "d3d reflect local normalize divide-w");
    ic_finish(t, &m);
    m = ic_d3d(TG_TCI_SPHEREMAP);
    m.st.position = TG_POSITION_DIVIDE_W;
    m.flags |= IC_F_DIVW;
    snprintf(m.name, sizeof m.name, "d3d spheremap-lh local divide-w");
    ic_finish(t, &m);
    /* SDK mappings */
    m = ic_d3d(TG_TCI_SDK_SPHEREMAP);
    snprintf(m.name, sizeof m.name, "d3d sdk-spheremap");
    ic_finish(t, &m);
    m = ic_d3d(TG_TCI_SDK_SPHEREMAP);
    m.ncomp = 2;
    snprintf(m.name, sizeof m.name, "d3d sdk-spheremap out2");
    ic_finish(t, &m);
    m = ic_d3d(TG_TCI_LEGACY_SDK_SPHEREMAP);
    snprintf(m.name, sizeof m.name, "d3d LEGACY-sdk-spheremap");
    ic_finish(t, &m);
    m = ic_d3d(TG_TCI_LEGACY_SDK_SPHEREMAP);
    m.ncomp = 2;
    snprintf(m.name, sizeof m.name, "d3d LEGACY-sdk-spheremap out2");
    ic_finish(t, &m);
    /* vertex blending: 1-3 weights x both normal policies */
    for (uint32_t k = 1; k <= 3; k++)
        for (int bn = 0; bn < 2; bn++) {
            static const uint32_t tcis[] = {TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_TCI_SPHEREMAP,
                                            TG_TCI_CAMERASPACENORMAL};
            for (int j = 0; j < 3; j++) {
                m = ic_d3d(tcis[j]);
                m.st.vertex_blend = k;
                m.st.blend_normal =
                    bn ? TG_BLEND_NORMAL_PLAIN_3X3 : TG_BLEND_NORMAL_INVERSE_TRANSPOSE;
                m.st.normalize_normals = j != 2;
                snprintf(m.name, sizeof m.name, "d3d %s%s local blend%u %s%s", ic_tci_name(tcis[j]),
                         j == 1 ? "-lh" : "", (unsigned)k, bn ? "plain3x3" : "invtranspose",
                         j != 2 ? " normalize" : "");
                ic_finish(t, &m);
            }
        }
    for (uint32_t k = 1; k <= 3; k++) {
        m = ic_d3d(TG_TCI_CAMERASPACEPOSITION);
        m.st.vertex_blend = k;
        snprintf(m.name, sizeof m.name, "d3d position blend%u", (unsigned)k);
        ic_finish(t, &m);
    }
    /* singular world-view, both policies */
    for (int sp = 0; sp < 2; sp++) {
        m = ic_d3d(TG_TCI_CAMERASPACEREFLECTIONVECTOR);
        m.st.singular = sp ? TG_SINGULAR_IDENTITY : TG_SINGULAR_PLAIN_3X3;
        m.flags |= IC_F_SINGULAR;
        snprintf(m.name, sizeof m.name, "d3d reflect local singular-%s",
                 sp ? "identity" : "plain3x3");
        ic_finish(t, &m);
    }
    /* texture transform: every count, COUNT1 under both policies, over three sources */
    for (int src = 0; src < 3; src++) {
        for (uint32_t c = 1; c <= 5; c++) {
            uint32_t count = c == 5 ? 1 : c;
            if (src == 0) {
                m = ic_d3d(TG_TCI_CAMERASPACENORMAL);
            } else if (src == 1) {
                m = ic_d3d(TG_TCI_SPHEREMAP);
            } else {
                m = ic_d3d(TG_TCI_PASSTHRU);
                m.tex_count = 2;
            }
            m.st.stage[0].ttff = count;
            m.st.count1 = c == 5 ? TG_COUNT1_TRANSFORM : TG_COUNT1_NO_TRANSFORM;
            m.ncomp = count == 1 ? 1 : count == 2 ? 2 : 4;
            snprintf(m.name, sizeof m.name, "d3d %s%s count%u%s",
                     ic_tci_name(m.st.stage[0].texcoord_index),
                     src == 1   ? "-lh"
                     : src == 2 ? " tex2"
                                : "",
                     (unsigned)count, count == 1 ? (c == 5 ? " transform" : " no-transform") : "");
            ic_finish(t, &m);
        }
    }
    /* PROJECTED with COUNT2-4 under both policies, over four sources */
    for (int src = 0; src < 4; src++)
        for (uint32_t count = 2; count <= 4; count++)
            for (int keep = 0; keep < 2; keep++) {
                if (src == 0) {
                    m = ic_d3d(TG_TCI_CAMERASPACENORMAL);
                    m.st.normalize_normals = 1;
                } else if (src == 1) {
                    m = ic_d3d(TG_TCI_SPHEREMAP);
                    m.flags |= IC_F_PROJ_W0; /* (u, v, 1, 0) */
                } else if (src == 2) {
                    m = ic_d3d(TG_TCI_SPHEREMAP);
                    m.st.spheremap = TG_SPHEREMAP_GL_VERBATIM; /* (u, v, 0, 1) */
                } else {
                    m = ic_d3d(TG_TCI_PASSTHRU);
                    m.tex_count = 3; /* (t0, t1, t2, 1) */
                }
                m.st.stage[0].ttff = count | TG_TTFF_PROJECTED;
                m.st.projected = keep ? TG_PROJECTED_KEEP : TG_PROJECTED_DIVIDE;
                m.flags |= IC_F_PROJ;
                m.ncomp = count == 3 ? 3 : 4;
                snprintf(m.name, sizeof m.name, "d3d %s%s count%u+projected %s",
                         ic_tci_name(m.st.stage[0].texcoord_index),
                         src == 0   ? " normalize"
                         : src == 1 ? "-lh"
                         : src == 2 ? "-glverbatim"
                                    : " tex3",
                         (unsigned)count, keep ? "keep" : "divide");
                ic_finish(t, &m);
            }

    /* OpenGL */
    static const struct {
        uint32_t g[4];
        uint32_t tex_count;
    } gl[] = {
        {{TG_GL_NONE, TG_GL_NONE, TG_GL_NONE, TG_GL_NONE}, 4},
        {{TG_GL_NONE, TG_GL_NONE, TG_GL_NONE, TG_GL_NONE}, 2},
        {{TG_GL_EYE_LINEAR, TG_GL_EYE_LINEAR, TG_GL_EYE_LINEAR, TG_GL_EYE_LINEAR}, 0},
        {{TG_GL_OBJECT_LINEAR, TG_GL_OBJECT_LINEAR, TG_GL_OBJECT_LINEAR, TG_GL_OBJECT_LINEAR}, 0},
        {{TG_GL_EYE_LINEAR, TG_GL_OBJECT_LINEAR, TG_GL_NONE, TG_GL_NONE}, 1},
        {{TG_GL_SPHERE_MAP, TG_GL_SPHERE_MAP, TG_GL_NONE, TG_GL_NONE}, 0},
        {{TG_GL_SPHERE_MAP, TG_GL_SPHERE_MAP, TG_GL_NONE, TG_GL_NONE}, 4},
        {{TG_GL_NORMAL_MAP, TG_GL_NORMAL_MAP, TG_GL_NORMAL_MAP, TG_GL_NONE}, 0},
        {{TG_GL_REFLECTION_MAP, TG_GL_REFLECTION_MAP, TG_GL_REFLECTION_MAP, TG_GL_NONE}, 0},
        {{TG_GL_SPHERE_MAP, TG_GL_REFLECTION_MAP, TG_GL_NORMAL_MAP, TG_GL_EYE_LINEAR}, 0},
        {{TG_GL_OBJECT_LINEAR, TG_GL_SPHERE_MAP, TG_GL_EYE_LINEAR, TG_GL_NONE}, 3},
    };
    for (size_t i = 0; i < sizeof gl / sizeof gl[0]; i++) {
        int normal_based = 0;
        for (int c = 0; c < 4; c++)
            normal_based |= gl[i].g[c] == TG_GL_SPHERE_MAP || gl[i].g[c] == TG_GL_NORMAL_MAP ||
                            gl[i].g[c] == TG_GL_REFLECTION_MAP;
        for (int nrm = 0; nrm < (normal_based ? 3 : 1); nrm++) /* none, normalize, rescale */
            for (int texid = 0; texid < 2; texid++) {
                m = ic_gl(gl[i].g[0], gl[i].g[1], gl[i].g[2], gl[i].g[3]);
                m.tex_count = gl[i].tex_count;
                m.st.gl_normalize = nrm == 1;
                m.st.gl_rescale_normal = nrm == 2;
                if (nrm == 2)
                    m.flags |= IC_F_UNIFORM; /* the rescale factor assumes uniform scale */
                if (texid)
                    m.flags |= IC_F_TEXID;
                snprintf(m.name, sizeof m.name, "gl %s/%s/%s/%s tex%u%s%s", ic_gl_name(gl[i].g[0]),
                         ic_gl_name(gl[i].g[1]), ic_gl_name(gl[i].g[2]), ic_gl_name(gl[i].g[3]),
                         (unsigned)gl[i].tex_count,
                         nrm == 1   ? " normalize"
                         : nrm == 2 ? " rescale"
                                    : "",
                         texid ? "" : " texmat");
                ic_finish(t, &m);
            }
    }
    /* GL identity modelview: exact singular points of the sphere map */
    m = ic_gl(TG_GL_SPHERE_MAP, TG_GL_SPHERE_MAP, TG_GL_NONE, TG_GL_NONE);
    m.flags |= IC_F_IDENTITY | IC_F_TEXID;
    snprintf(m.name, sizeof m.name, "gl sphere/sphere/none/none identity");
    ic_finish(t, &m);
    /* GL singular modelview, both policies */
    for (int sp = 0; sp < 2; sp++) {
        m = ic_gl(TG_GL_REFLECTION_MAP, TG_GL_REFLECTION_MAP, TG_GL_NORMAL_MAP, TG_GL_NONE);
        m.st.singular = sp ? TG_SINGULAR_IDENTITY : TG_SINGULAR_PLAIN_3X3;
        m.st.gl_normalize = 1;
        m.flags |= IC_F_SINGULAR | IC_F_TEXID;
        snprintf(m.name, sizeof m.name, "gl rmap/rmap/nmap/none normalize singular-%s",
                 sp ? "identity" : "plain3x3");
        ic_finish(t, &m);
    }
}

static inline void ic_table_free(ic_table *t)
{
    free(t->m);
    t->m = NULL;
    t->count = 0;
}

/* ---------------------------------------------------------------------------------------------
 * vertex data
 */

static inline void ic_data_alloc(ic_data *d, size_t n)
{
    d->n = n;
    for (int k = 0; k < 13; k++) {
        d->f[k] = calloc(n ? n : 1, sizeof(float));
        if (!d->f[k])
            abort();
    }
    d->cls = calloc(n ? n : 1, 1);
    if (!d->cls)
        abort();
}

static inline void ic_data_free(ic_data *d)
{
    for (int k = 0; k < 13; k++)
        free(d->f[k]);
    free(d->cls);
    memset(d, 0, sizeof *d);
}

static inline void ic_soa_in(const ic_mode *m, const ic_data *d, size_t first, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = d->f[IC_X] + first, in->y = d->f[IC_Y] + first, in->z = d->f[IC_Z] + first;
    in->nx = d->f[IC_NX] + first, in->ny = d->f[IC_NY] + first, in->nz = d->f[IC_NZ] + first;
    for (int k = 0; k < 3; k++)
        in->weight[k] = d->f[IC_W0 + k] + first;
    for (int k = 0; k < 4; k++)
        in->texcoord[0][k] = d->f[IC_T0 + k] + first;
    in->texcoord_size[0] = m->tex_count;
}

/* Vertex i of d as the oracle's input, tex_count texcoords, old the legacy loop's previous
 * output. */
static inline void ic_oracle_vertex_n(const ic_data *d, size_t i, uint32_t tex_count, double old,
                                      oracle_vertex *v)
{
    memset(v, 0, sizeof *v);
    v->x = (double)d->f[IC_X][i], v->y = (double)d->f[IC_Y][i], v->z = (double)d->f[IC_Z][i];
    v->nx = (double)d->f[IC_NX][i], v->ny = (double)d->f[IC_NY][i];
    v->nz = (double)d->f[IC_NZ][i];
    for (int k = 0; k < 3; k++)
        v->w[k] = (double)d->f[IC_W0 + k][i];
    for (int k = 0; k < 4; k++)
        v->tex[k] = (double)d->f[IC_T0 + k][i];
    v->tex_count = tex_count;
    v->old_uv[0] = v->old_uv[1] = old;
}

static inline void ic_oracle_vertex(const ic_mode *m, const ic_data *d, size_t i, double old,
                                    oracle_vertex *v)
{
    ic_oracle_vertex_n(d, i, m->tex_count, old, v);
}

/* The components of a mode that are sphere-map outputs (bit mask). */
static inline unsigned ic_sphere_comps(const ic_mode *m)
{
    if (m->sphere <= 0)
        return 0;
    if (m->st.api == TG_API_D3D)
        return 0x3;
    unsigned s = 0;
    for (int c = 0; c < 2; c++)
        if (m->st.stage[0].gl_texgen[c] == TG_GL_SPHERE_MAP)
            s |= 1u << c;
    return s;
}

/* The 3x3 of the camera matrix in double, row-vector form (D3D: world[0]*view; GL: modelview). */
static inline void ic_camera3(const tg_state *st, double a[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            if (st->api == TG_API_GL) {
                a[i][j] = (double)st->modelview[4 * i + j];
            } else {
                double s = 0.0;
                for (int k = 0; k < 4; k++)
                    s += (double)st->world[0][4 * i + k] * (double)st->view[4 * k + j];
                a[i][j] = s;
            }
        }
}

/* The camera-space position of object point p (w = 1), in double. */
static inline void ic_camera_pos(const tg_state *st, const double p[3], double out[4])
{
    double wv[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            if (st->api == TG_API_GL) {
                wv[i][j] = (double)st->modelview[4 * i + j];
            } else {
                double s = 0.0;
                for (int k = 0; k < 4; k++)
                    s += (double)st->world[0][4 * i + k] * (double)st->view[4 * k + j];
                wv[i][j] = s;
            }
        }
    for (int c = 0; c < 4; c++)
        out[c] = p[0] * wv[0][c] + p[1] * wv[1][c] + p[2] * wv[2][c] + wv[3][c];
}

static inline void ic_normalize(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0.0)
        v[0] /= l, v[1] /= l, v[2] /= l;
}

/* The singular direction of a sphere-map mode's reflection vector. */
static inline double ic_singular_z(const ic_mode *m)
{
    int s = m->sphere < 0 ? -m->sphere : m->sphere;
    return s == IC_SPH_D3D_LH ? 1.0 : -1.0;
}

/* A vertex whose camera-space reflection vector is close to the sphere map's singular direction
 * T (at a random distance 1e-7..0.05). Non-blended modes only; others get an ordinary vertex. */
static inline void ic_near_vertex(const ic_mode *m, tu_rng *r, ic_data *d, size_t i)
{
    const tg_state *st = &m->st;
    double p[3] = {tu_uniform(r, -1, 1), tu_uniform(r, -1, 1), tu_uniform(r, -1, 1)};
    double tz = ic_singular_z(m);
    double N[3];
    int local = st->api == TG_API_GL || st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
    if (local) {
        double P[4];
        ic_camera_pos(st, p, P);
        ic_normalize(P);
        N[0] = P[0], N[1] = P[1], N[2] = P[2] - tz; /* N = normalize(I - T): R = T */
        ic_normalize(N);
    } else {
        /* minus-z: R = (0,0,1) - 2 Nz N; doc: its negation */
        int want_nz0 = (st->nonlocal == TG_NONLOCAL_DOC_FORMULA) ? tz < 0 : tz > 0;
        double a = tu_uniform(r, 0, 6.283185307179586);
        if (want_nz0)
            N[0] = cos(a), N[1] = sin(a), N[2] = 0.0;
        else
            N[0] = 0.0, N[1] = 0.0, N[2] = (tu_next(r) & 1) ? 1.0 : -1.0;
    }
    double dir[3], mag = pow(10.0, tu_uniform(r, -7.0, -1.3));
    tu_unit_vector(r, dir);
    for (int k = 0; k < 3; k++)
        N[k] += mag * dir[k];
    ic_normalize(N);
    /* object normal n = N * A^T, so that n * (A^-1)^T = N */
    double a3[3][3];
    ic_camera3(st, a3);
    for (int k = 0; k < 3; k++)
        d->f[IC_NX + k][i] = (float)(N[0] * a3[k][0] + N[1] * a3[k][1] + N[2] * a3[k][2]);
    d->f[IC_X][i] = (float)p[0], d->f[IC_Y][i] = (float)p[1], d->f[IC_Z][i] = (float)p[2];
}

static inline float ic_hard_value(tu_rng *r)
{
    static const uint32_t bits[] = {
        0x00000000u, /* 0 */
        0x80000000u, /* -0 */
        0x00000001u, /* smallest denormal */
        0x80000001u, /* -smallest denormal */
        0x00400000u, /* a mid denormal */
        0x807FFFFFu, /* -largest denormal */
        0x00800000u, /* FLT_MIN */
        0x60AD78ECu, /* 1e20 */
        0xE0AD78ECu, /* -1e20 */
        0x0DA24260u, /* 1e-30 */
        0x8DA24260u, /* -1e-30 */
        0x7F7FFFFFu, /* FLT_MAX */
        0x7FC00000u, /* qNaN */
        0xFFC00001u, /* -qNaN with payload */
        0x7FA00000u, /* sNaN */
        0x7F800000u, /* +Inf */
        0xFF800000u, /* -Inf */
        0x3F800000u, /* 1 */
        0xBF800000u, /* -1 */
    };
    uint32_t b = bits[tu_next(r) % (sizeof bits / sizeof bits[0])];
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* Replaces some fields of vertex i by hard values: single fields, or whole vectors set to zero,
 * -0, an axis, or a uniform hard value. */
static inline void ic_hard_vertex(tu_rng *r, ic_data *d, size_t i)
{
    unsigned kind = (unsigned)(tu_next(r) % 4);
    if (kind == 0) {
        for (int k = 0; k < 13; k++)
            if (tu_next(r) % 3 == 0)
                d->f[k][i] = ic_hard_value(r);
    } else {
        int base = (tu_next(r) & 1) ? IC_NX : IC_X;
        unsigned which = (unsigned)(tu_next(r) % 4);
        float v = ic_hard_value(r);
        for (int k = 0; k < 3; k++) {
            float f;
            switch (which) {
            case 0:
                f = 0.0f;
                break;
            case 1:
                f = -0.0f;
                break;
            case 2: /* an axis, +-1 */
                f = (unsigned)k == (unsigned)(i % 3) ? ((i & 4) ? -1.0f : 1.0f) : 0.0f;
                break;
            default:
                f = v;
                break;
            }
            d->f[base + k][i] = f;
        }
        if (kind == 3) /* and a blend weight */
            d->f[IC_W0 + (int)(tu_next(r) % 3)][i] = ic_hard_value(r);
    }
}

/* vertex i of the ordinary distribution */
static inline void ic_ordinary_vertex(const ic_mode *m, tu_rng *r, ic_data *d, size_t i)
{
    d->f[IC_X][i] = (float)tu_uniform(r, -1.0, 1.0);
    d->f[IC_Y][i] = (float)tu_uniform(r, -1.0, 1.0);
    d->f[IC_Z][i] = (float)tu_uniform(r, -1.0, 1.0);
    double nv[3];
    tu_unit_vector(r, nv);
    double len = (m->flags & IC_F_UNITNRM) ? 1.0 : tu_uniform(r, 0.5, 1.5);
    for (int k = 0; k < 3; k++)
        d->f[IC_NX + k][i] = (float)(nv[k] * len);
    /* weights: k+1 positive parts of 1; the first k are given */
    double wp[4];
    for (int k = 0; k < 4; k++)
        wp[k] = tu_uniform(r, 0.05, 1.0);
    uint32_t nw = m->st.vertex_blend;
    double s2 = 0.0;
    for (uint32_t k = 0; k <= nw && k < 4; k++)
        s2 += wp[k];
    for (int k = 0; k < 3; k++)
        d->f[IC_W0 + k][i] = (float)(wp[k] / s2);
    for (int k = 0; k < 4; k++)
        d->f[IC_T0 + k][i] = (float)tu_uniform(r, -1.0, 1.0);
}

/* The legacy SDK loop's camera-space normal z, in double. */
static inline double ic_sdk_z(const ic_mode *m, const ic_data *d, size_t i)
{
    double a[3][3];
    ic_camera3(&m->st, a);
    return (double)d->f[IC_NX][i] * a[0][2] + (double)d->f[IC_NY][i] * a[1][2] +
           (double)d->f[IC_NZ][i] * a[2][2];
}

/* Distance of the (double) reflection vector of vertex i from the singular direction. */
static inline double ic_sphere_dist(const ic_mode *m, const ic_data *d, size_t i)
{
    tg_state st = m->st;
    if (st.api == TG_API_D3D) {
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        st.stage[0].ttff = TG_TTFF_DISABLE;
    } else {
        st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = st.stage[0].gl_texgen[2] =
            TG_GL_REFLECTION_MAP;
        st.stage[0].gl_texgen[3] = TG_GL_NONE;
        tu_identity(st.stage[0].texture);
    }
    oracle_vertex v;
    ic_oracle_vertex(m, d, i, 0.0, &v);
    double R[4];
    if (oracle_eval(&st, &v, R) != 0)
        return 0.0;
    double tz = ic_singular_z(m);
    return sqrt(R[0] * R[0] + R[1] * R[1] + (R[2] - tz) * (R[2] - tz));
}

/* Fills d (n vertices) from `seed`: 1 in hard_every vertices hard, 1 in near_every near the
 * sphere-map singularity (0: none; 1: all), the rest ordinary; then classifies every vertex. */
static inline void ic_generate_raw(const ic_mode *m, uint64_t seed, size_t n, unsigned hard_every,
                                   unsigned near_every, ic_data *d)
{
    tu_rng r;
    tu_rng_init(&r, seed);
    ic_data_alloc(d, n);
    int can_near =
        m->sphere != IC_SPH_NONE && m->st.vertex_blend == 0 && !(m->flags & IC_F_SINGULAR);
    for (size_t i = 0; i < n; i++) {
        ic_ordinary_vertex(m, &r, d, i);
        d->cls[i] = IC_ORDINARY;
        if (hard_every && tu_next(&r) % hard_every == 0) {
            ic_hard_vertex(&r, d, i);
            d->cls[i] = IC_HARD;
        } else if (near_every && can_near && tu_next(&r) % near_every == 0) {
            ic_near_vertex(m, &r, d, i);
        }
    }
}

/* Refines the classes of d: ordinary vertices near a sphere map's singularity or the legacy
 * loop's z = 0 become IC_NEAR. */
static inline void ic_classify(const ic_mode *m, ic_data *d)
{
    for (size_t i = 0; i < d->n; i++) {
        if (d->cls[i] == IC_HARD)
            continue;
        if (m->sphere != IC_SPH_NONE && ic_sphere_dist(m, d, i) < IC_NEAR_DIST)
            d->cls[i] = IC_NEAR;
        if (m->legacy && fabs(ic_sdk_z(m, d, i)) < IC_LEGACY_EPS)
            d->cls[i] = IC_NEAR;
    }
}

/* ic_generate_raw + ic_classify */
static inline void ic_generate(const ic_mode *m, uint64_t seed, size_t n, unsigned hard_every,
                               unsigned near_every, ic_data *d)
{
    ic_generate_raw(m, seed, n, hard_every, near_every, d);
    ic_classify(m, d);
}

/* ---------------------------------------------------------------------------------------------
 * error measure
 */

/* Scaled error of one vertex over the checked components: max |got - want| / max(1, |want|inf).
 * For the unit-range modes (|want| <= 1) this is the absolute error. */
static inline double ic_scaled_err(const ic_mode *m, const double want[4], const float *got)
{
    double mag = 1.0, e = 0.0;
    for (uint32_t c = 0; c < m->ncheck; c++)
        if (isfinite(want[c]) && fabs(want[c]) > mag)
            mag = fabs(want[c]);
    for (uint32_t c = 0; c < m->ncheck; c++) {
        double ec = tu_abs_err((double)got[c], want[c]);
        if (ec > e)
            e = ec;
    }
    return e / mag;
}

static inline double ic_abs_err(const ic_mode *m, const double want[4], const float *got)
{
    double e = 0.0;
    for (uint32_t c = 0; c < m->ncheck; c++) {
        double ec = tu_abs_err((double)got[c], want[c]);
        if (ec > e)
            e = ec;
    }
    return e;
}

/* Does vertex i read a non-finite input (the streams the mode reads)? */
static inline int ic_reads_nonfinite(const ic_mode *m, const ic_data *d, size_t i)
{
    for (int k = 0; k < 3; k++) {
        if (m->reads_pos && !isfinite(d->f[IC_X + k][i]))
            return 1;
        if (m->reads_nrm && !isfinite(d->f[IC_NX + k][i]))
            return 1;
    }
    for (int k = 0; k < m->nweights; k++)
        if (!isfinite(d->f[IC_W0 + k][i]))
            return 1;
    return 0;
}

static inline const char *ic_tier_name(tg_tier t)
{
    return t == TG_TIER_EXACT    ? "exact"
           : t == TG_TIER_FAST   ? "fast"
           : t == TG_TIER_APPROX ? "approx"
                                 : "precise";
}

#endif
