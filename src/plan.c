/* plan.c - state defaults, validation, and compilation of a tg_state into a tg_plan. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static void identity(float m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = (i % 5 == 0) ? 1.0f : 0.0f;
}

static void init_common(tg_state *st)
{
    memset(st, 0, sizeof *st);
    for (int i = 0; i < 4; i++)
        identity(st->world[i]);
    identity(st->view);
    identity(st->modelview);
    st->local_viewer = 1;
    st->stage_count = 1;
    for (int i = 0; i < TG_MAX_STAGES; i++) {
        tg_stage_state *ss = &st->stage[i];
        identity(ss->texture);
        /* D3D: stage i reads texcoord set i (D3DTSS_TEXCOORDINDEX's default); GL's unit i
         * always reads set i */
        ss->texcoord_index = (uint32_t)i;
        ss->gl_texgen_enable = 0xFu; /* (with every mode TG_GL_NONE: no texgen) */
        ss->eye_plane[0][0] = ss->object_plane[0][0] = 1.0f;
        ss->eye_plane[1][1] = ss->object_plane[1][1] = 1.0f;
    }
}

void tg_state_init_d3d(tg_state *st)
{
    if (!st)
        return;
    init_common(st);
    st->api = TG_API_D3D;
    st->singular = TG_SINGULAR_PLAIN_3X3;
}

void tg_state_init_gl(tg_state *st)
{
    if (!st)
        return;
    init_common(st);
    st->api = TG_API_GL;
    st->singular = TG_SINGULAR_IDENTITY;
}

tg_status tg_gl_eye_plane(const float plane[4], const float modelview[16], float out[4])
{
    if (!plane || !modelview || !out)
        return TG_ERR_NULL;
    if (!tg_mat_finite(plane, 4) || !tg_mat_finite(modelview, 16))
        return TG_ERR_MATRIX;
    /* GL: p_eye_plane = p * M^-1 (row vector times the inverse of the math matrix M, whose
     * memory is column-major). In texgen's row-vector view of the same memory (A = M^T) this is
     * out_c = sum_r plane_r * Minv[r][c], computed by Gauss-Jordan in double. */
    double a[4][8];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            a[r][c] = (double)modelview[4 * c + r]; /* M[r][c] */
            a[r][4 + c] = r == c ? 1.0 : 0.0;
        }
    for (int col = 0; col < 4; col++) {
        int piv = col;
        for (int r = col + 1; r < 4; r++)
            if (fabs(a[r][col]) > fabs(a[piv][col]))
                piv = r;
        if (a[piv][col] == 0.0)
            return TG_ERR_MATRIX;
        if (piv != col)
            for (int c = 0; c < 8; c++) {
                double t = a[col][c];
                a[col][c] = a[piv][c];
                a[piv][c] = t;
            }
        double d = a[col][col];
        for (int c = 0; c < 8; c++)
            a[col][c] /= d;
        for (int r = 0; r < 4; r++)
            if (r != col) {
                double f = a[r][col];
                for (int c = 0; c < 8; c++)
                    a[r][c] -= f * a[col][c];
            }
    }
    float res[4];
    for (int c = 0; c < 4; c++) {
        double s = 0.0;
        for (int r = 0; r < 4; r++)
            s += (double)plane[r] * a[r][4 + c];
        res[c] = (float)s;
    }
    if (!tg_mat_finite(res, 4))
        return TG_ERR_MATRIX;
    memcpy(out, res, sizeof res);
    return TG_OK;
}

void tg_article_texture_matrix(const float local_to_eye[16], float bias42, float out[16])
{
    if (!local_to_eye || !out)
        return;
    float t[16];
    identity(t);
    t[0] = 0.5f * local_to_eye[0];  /* _11 */
    t[4] = 0.5f * local_to_eye[4];  /* _21 */
    t[8] = 0.5f * local_to_eye[8];  /* _31 */
    t[12] = 0.5f;                   /* _41 */
    t[1] = -0.5f * local_to_eye[1]; /* _12 */
    t[5] = -0.5f * local_to_eye[5]; /* _22 */
    t[9] = -0.5f * local_to_eye[9]; /* _32 */
    t[13] = bias42;                 /* _42 */
    memcpy(out, t, sizeof t);
}

/* ---- validation: the one place a tg_state is checked (tg_plan_create, tg_state_check) ---- */

/* Writes the reason into why (when there is room) and returns s (internal.h). */
tg_status tg_reject(tg_status s, char *why, size_t len, const char *fmt, ...)
{
    if (why && len) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(why, len, fmt, ap);
        va_end(ap);
    }
    return s;
}

/* The index of the first element of m[0..n) that is NaN or infinite, or -1. */
static int first_nonfinite(const float *m, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(m[i]))
            return i;
    return -1;
}

static const char *nonfinite_name(float v)
{
    return isnan(v) ? "NaN" : v > 0.0f ? "+Inf" : "-Inf";
}

/* A D3D matrix (row vectors, _11.._44): TG_OK, or TG_ERR_MATRIX naming the element. */
static tg_status check_d3d_matrix(const char *name, const float m[16], char *why, size_t len)
{
    int e = first_nonfinite(m, 16);
    if (e < 0)
        return TG_OK;
    return tg_reject(TG_ERR_MATRIX, why, len, "%s: element %d (_%d%d) is %s", name, e, e / 4 + 1,
                     e % 4 + 1, nonfinite_name(m[e]));
}

/* A GL matrix or plane (n elements, glLoadMatrixf order): TG_OK, or TG_ERR_MATRIX. */
static tg_status check_gl_floats(const char *name, const float *m, int n, char *why, size_t len)
{
    int e = first_nonfinite(m, n);
    if (e < 0)
        return TG_OK;
    return tg_reject(TG_ERR_MATRIX, why, len, "%s: element %d is %s", name, e,
                     nonfinite_name(m[e]));
}

/* The D3DTTFF flags as text: "COUNT2|PROJECTED", "PROJECTED", "DISABLE", or hex. */
static const char *ttff_text(uint32_t ttff, char *buf, size_t n)
{
    static const char *const counts[] = {"DISABLE", "COUNT1", "COUNT2", "COUNT3", "COUNT4"};
    uint32_t count = ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (count > TG_TTFF_COUNT4)
        snprintf(buf, n, "0x%x", (unsigned)ttff);
    else if (!(ttff & TG_TTFF_PROJECTED))
        snprintf(buf, n, "%s", counts[count]);
    else if (count == TG_TTFF_DISABLE)
        snprintf(buf, n, "PROJECTED");
    else
        snprintf(buf, n, "%s|PROJECTED", counts[count]);
    return buf;
}

static const char *tci_text(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP ? "SDK_SPHEREMAP" : "LEGACY_SDK_SPHEREMAP";
}

static const char *gl_mode_text(uint32_t m)
{
    switch (m) {
    case TG_GL_SPHERE_MAP:
        return "SPHERE_MAP";
    case TG_GL_NORMAL_MAP:
        return "NORMAL_MAP";
    default:
        return "REFLECTION_MAP";
    }
}

/* The camera matrices of a D3D state: World_0 * View, and World_1..3 * View with blending; the
 * SDK mappings read World_0 * View only. */
static int tci_is_sdk(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

/* Weights per vertex: VERTEXBLEND 1..3; 0 for DISABLE and 0WEIGHTS. */
static uint32_t blend_weights(const tg_state *st)
{
    return st->vertex_blend <= TG_VBLEND_3WEIGHTS ? st->vertex_blend : 0u;
}

/* Indexed blending with per-vertex indices (VERTEXBLEND 1..3 or 0WEIGHTS; DISABLE blends
 * nothing and takes the palette's matrix 0, the device's WORLD). */
static int per_vertex_indices(const tg_state *st)
{
    return st->api == TG_API_D3D && st->indexed_vertex_blend &&
           st->vertex_blend != TG_VBLEND_DISABLE;
}

/* World matrix i: world[i], or the palette's with indexed blending. */
static const float *world_matrix(const tg_state *st, uint32_t i)
{
    return st->indexed_vertex_blend ? st->palette[i] : st->world[i];
}

static uint32_t d3d_matrix_count(const tg_state *st)
{
    int all_sdk = 1;
    for (uint32_t i = 0; i < st->stage_count; i++)
        all_sdk &= tci_is_sdk(TG_TCI_SOURCE(st->stage[i].texcoord_index));
    if (all_sdk || per_vertex_indices(st) || st->indexed_vertex_blend)
        return 1; /* (indexed: the palette's matrices, apart; DISABLE: its matrix 0) */
    return blend_weights(st) + 1;
}

static int gl_mode_valid(uint32_t m)
{
    switch (m) {
    case TG_GL_NONE:
    case TG_GL_EYE_LINEAR:
    case TG_GL_OBJECT_LINEAR:
    case TG_GL_SPHERE_MAP:
    case TG_GL_NORMAL_MAP:
    case TG_GL_REFLECTION_MAP:
        return 1;
    default:
        return 0;
    }
}

/* Every check of a state, in the order tg_plan_create runs them: the status it returns for st,
 * with a one-line reason naming the field in why (len bytes; may be NULL). The D3D world-view
 * products are computed here (an overflowing product is TG_ERR_MATRIX) into wv[0 ..
 * d3d_matrix_count). */
static tg_status check_state(const tg_state *st, float wv[4][16], char *why, size_t len)
{
    if (why && len)
        why[0] = '\0';
    if (!st)
        return tg_reject(TG_ERR_NULL, why, len, "the state is NULL");
    if ((unsigned)st->api > TG_API_GL)
        return tg_reject(TG_ERR_ENUM, why, len,
                         "api: %u is neither TG_API_D3D (0) nor TG_API_GL (1)", (unsigned)st->api);
    const struct {
        const char *name;
        unsigned value, last;
    } enums[] = {
        {"spheremap", (unsigned)st->spheremap, TG_SPHEREMAP_GL_VERBATIM},
        {"nonlocal", (unsigned)st->nonlocal, TG_NONLOCAL_AS_LOCAL},
        {"count1", (unsigned)st->count1, TG_COUNT1_TRANSFORM},
        {"blend_normal", (unsigned)st->blend_normal, TG_BLEND_NORMAL_PLAIN_3X3},
        {"singular", (unsigned)st->singular, TG_SINGULAR_IDENTITY},
        {"position", (unsigned)st->position, TG_POSITION_DIVIDE_W},
        {"projected", (unsigned)st->projected, TG_PROJECTED_KEEP},
        {"tier", (unsigned)st->tier, TG_TIER_PRECISE},
    };
    for (size_t k = 0; k < sizeof enums / sizeof enums[0]; k++)
        if (enums[k].value > enums[k].last)
            return tg_reject(TG_ERR_ENUM, why, len, "%s: %u is not a valid value (0..%u)",
                             enums[k].name, enums[k].value, enums[k].last);
    if (st->stage_count < 1 || st->stage_count > TG_MAX_STAGES)
        return tg_reject(TG_ERR_COMPONENTS, why, len, "stage_count: %u is not 1..%d",
                         (unsigned)st->stage_count, TG_MAX_STAGES);
    tg_status s;
    char name[64];
    if (st->api == TG_API_D3D) {
        if (st->vertex_blend == TG_VBLEND_TWEENING)
            return tg_reject(TG_ERR_UNSUPPORTED, why, len,
                             "vertex_blend: TWEENING (255): texgen does not tween vertices");
        if (st->vertex_blend > TG_VBLEND_3WEIGHTS && st->vertex_blend != TG_VBLEND_0WEIGHTS)
            return tg_reject(TG_ERR_ENUM, why, len,
                             "vertex_blend: %u is not DISABLE or 1..3 WEIGHTS (0..3) or "
                             "0WEIGHTS (256)",
                             (unsigned)st->vertex_blend);
        if (st->indexed_vertex_blend) {
            if (!st->palette)
                return tg_reject(TG_ERR_NULL, why, len,
                                 "palette: NULL with indexed_vertex_blend set");
            if (st->palette_size < 1 || st->palette_size > 256)
                return tg_reject(TG_ERR_COMPONENTS, why, len, "palette_size: %u is not 1..256",
                                 (unsigned)st->palette_size);
            for (uint32_t i = 0; i < st->palette_size; i++) {
                snprintf(name, sizeof name, "palette[%u]", (unsigned)i);
                if ((s = check_d3d_matrix(name, st->palette[i], why, len)) != TG_OK)
                    return s;
            }
        }
        for (uint32_t i = 0; i < st->stage_count; i++) {
            const tg_stage_state *ss = &st->stage[i];
            uint32_t tci = TG_TCI_SOURCE(ss->texcoord_index);
            char tt[32];
            if (tci != TG_TCI_PASSTHRU && tci != TG_TCI_CAMERASPACENORMAL &&
                tci != TG_TCI_CAMERASPACEPOSITION && tci != TG_TCI_CAMERASPACEREFLECTIONVECTOR &&
                tci != TG_TCI_SPHEREMAP && !tci_is_sdk(tci))
                return tg_reject(TG_ERR_ENUM, why, len,
                                 "stage[%u].texcoord_index: TCI 0x%x is not a D3DTSS_TCI_* mode "
                                 "(0x0, 0x10000 .. 0x40000) or an SDK mapping (0x7f010000, "
                                 "0x7f020000)",
                                 (unsigned)i, (unsigned)tci);
            /* every TEXTURETRANSFORMFLAGS value is accepted, as the runtime does: values
             * outside COUNT2..COUNT4 (and COUNT1, by policy) apply no matrix (compile_d3d) */
            int sdk = tci_is_sdk(tci);
            if (sdk && st->indexed_vertex_blend)
                return tg_reject(TG_ERR_STATE, why, len,
                                 "indexed_vertex_blend: stage[%u]'s TCI %s takes no vertex "
                                 "blending",
                                 (unsigned)i, tci_text(tci));
            if (sdk && st->vertex_blend != TG_VBLEND_DISABLE)
                return tg_reject(TG_ERR_STATE, why, len,
                                 "vertex_blend: stage[%u]'s TCI %s takes no vertex blending, "
                                 "got %u weight%s",
                                 (unsigned)i, tci_text(tci), (unsigned)st->vertex_blend,
                                 st->vertex_blend > 1 ? "s" : "");
            if (sdk && ss->ttff != TG_TTFF_DISABLE)
                return tg_reject(TG_ERR_STATE, why, len,
                                 "stage[%u].ttff: TCI %s takes no texture transform (DISABLE), "
                                 "got %s",
                                 (unsigned)i, tci_text(tci), ttff_text(ss->ttff, tt, sizeof tt));
        }
        static const char *const worlds[4] = {"world[0]", "world[1]", "world[2]", "world[3]"};
        for (int i = 0; i < 4; i++)
            if ((s = check_d3d_matrix(worlds[i], st->world[i], why, len)) != TG_OK)
                return s;
        if ((s = check_d3d_matrix("view", st->view, why, len)) != TG_OK)
            return s;
        for (uint32_t i = 0; i < st->stage_count; i++) {
            snprintf(name, sizeof name, "stage[%u].texture", (unsigned)i);
            if ((s = check_d3d_matrix(name, st->stage[i].texture, why, len)) != TG_OK)
                return s;
        }
        for (uint32_t i = 0; i < d3d_matrix_count(st); i++)
            if (!tg_mat_mul(world_matrix(st, i), st->view, wv[i]))
                return tg_reject(TG_ERR_MATRIX, why, len,
                                 "%s[%u] * view: the product overflows float",
                                 st->indexed_vertex_blend ? "palette" : "world", (unsigned)i);
        if (per_vertex_indices(st))
            for (uint32_t i = 0; i < st->palette_size; i++) {
                float m[16];
                if (!tg_mat_mul(st->palette[i], st->view, m))
                    return tg_reject(TG_ERR_MATRIX, why, len,
                                     "palette[%u] * view: the product overflows float",
                                     (unsigned)i);
            }
        return TG_OK;
    }

    static const char *const coords = "STRQ";
    for (uint32_t i = 0; i < st->stage_count; i++) {
        const tg_stage_state *ss = &st->stage[i];
        for (int c = 0; c < 4; c++)
            if (!gl_mode_valid(ss->gl_texgen[c]))
                return tg_reject(TG_ERR_ENUM, why, len,
                                 "stage[%u].gl_texgen[%d] (%c): 0x%x is not a GL texgen mode (0 "
                                 "none, 0x2400..0x2402, 0x8511, 0x8512)",
                                 (unsigned)i, c, coords[c], (unsigned)ss->gl_texgen[c]);
        for (int c = 0; c < 4; c++) {
            uint32_t m = ss->gl_texgen[c];
            if (m == TG_GL_SPHERE_MAP && c >= 2)
                return tg_reject(TG_ERR_STATE, why, len,
                                 "stage[%u].gl_texgen[%d] (%c): SPHERE_MAP is only valid for S "
                                 "and T",
                                 (unsigned)i, c, coords[c]);
            if ((m == TG_GL_NORMAL_MAP || m == TG_GL_REFLECTION_MAP) && c == 3)
                return tg_reject(TG_ERR_STATE, why, len,
                                 "stage[%u].gl_texgen[%d] (%c): %s is only valid for S, T and R",
                                 (unsigned)i, c, coords[c], gl_mode_text(m));
        }
    }
    if ((s = check_gl_floats("modelview", st->modelview, 16, why, len)) != TG_OK)
        return s;
    for (uint32_t i = 0; i < st->stage_count; i++) {
        const tg_stage_state *ss = &st->stage[i];
        snprintf(name, sizeof name, "stage[%u].texture", (unsigned)i);
        if ((s = check_gl_floats(name, ss->texture, 16, why, len)) != TG_OK)
            return s;
        for (int k = 0; k < 2; k++)
            for (int c = 0; c < 4; c++) {
                snprintf(name, sizeof name, "stage[%u].%s[%d] (%c)", (unsigned)i,
                         k ? "object_plane" : "eye_plane", c, coords[c]);
                if ((s = check_gl_floats(name, k ? ss->object_plane[c] : ss->eye_plane[c], 4, why,
                                         len)) != TG_OK)
                    return s;
            }
    }
    return TG_OK;
}

tg_status tg_state_check(const tg_state *st, char *why, size_t len)
{
    float wv[4][16];
    return check_state(st, wv, why, len);
}

static void add(tg_plan *p, tg_stage s)
{
    p->stages[p->nstages++] = s;
}

/* Record why a stage of the full pipeline is not in the plan (tg_plan_explain). */
static void omit(tg_plan *p, const char *stage, const char *reason)
{
    if (p->general) /* a general plan omits nothing */
        return;
    size_t len = strlen(p->why), sl = strlen(stage), rl = strlen(reason);
    if (len + sl + rl + 4 > sizeof p->why)
        return;
    memcpy(p->why + len, stage, sl);
    memcpy(p->why + len + sl, ": ", 2);
    memcpy(p->why + len + sl + 2, reason, rl);
    p->why[len + sl + 2 + rl] = '\n';
    p->why[len + sl + 3 + rl] = '\0';
}

/* The normal matrix of camera matrix i (policy `singular` when it is not invertible), from the
 * double world_i * view product (D3D) or the modelview (GL), rounded once. Returns 1 when it is
 * the inverse-transpose, 0 when it is the plain 3x3 or the policy's substitute; *row2 gets the
 * double length of the inverse-transpose's third row (GL_RESCALE_NORMAL), 1 otherwise. */
static int normal_matrix_of(const tg_state *st, const float *a, const float wv[16],
                            const double dwv[16], int plain, double *row2, float nm[9],
                            double dnm[9])
{
    *row2 = 1.0;
    const float *b = st->api == TG_API_D3D ? st->view : NULL;
    if (!plain && tg_normal_matrix(a, b, nm, row2, dnm))
        return 1;
    if (!plain && st->singular == TG_SINGULAR_IDENTITY) {
        memset(nm, 0, 9 * sizeof nm[0]);
        nm[0] = nm[4] = nm[8] = 1.0f;
        for (int k = 0; k < 9; k++)
            dnm[k] = k % 4 == 0 ? 1.0 : 0.0;
    } else {
        tg_mat3(wv, nm);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                dnm[3 * r + c] = dwv[4 * r + c];
    }
    return 0;
}

static int normal_matrix(const tg_state *st, tg_plan *p, uint32_t i, int plain, double *row2)
{
    const float *a = st->api == TG_API_D3D ? world_matrix(st, i) : st->modelview;
    return normal_matrix_of(st, a, p->wv[i], p->dwv[i], plain, row2, p->nm[i], p->dnm[i]);
}

/* Indexed blending: the palette's camera and normal matrices (every entry: which ones the
 * vertices index is known at run time only). TG_OK, or TG_ERR_NOMEM. */
static tg_status build_palette(const tg_state *st, tg_plan *p)
{
    uint32_t n = st->palette_size;
    tg_plan *h = p->pal_holder;
    if (h && h != p) { /* one palette for every plan of the state: made once, by its holder */
        if (!h->pal_dwv) {
            h->pal_holder = NULL;
            tg_status s = build_palette(st, h);
            if (s != TG_OK)
                return s;
            h->indexed = 0; /* (the holder's own runs decide that for themselves) */
        }
        p->pal_wv = h->pal_wv, p->pal_nm = h->pal_nm;
        p->pal_dwv = h->pal_dwv, p->pal_dnm = h->pal_dnm;
        p->indexed = 1;
        p->palette_size = n;
        return TG_OK;
    }
    size_t bytes = n * (sizeof p->pal_wv[0] + sizeof p->pal_nm[0] + sizeof p->pal_dwv[0] +
                        sizeof p->pal_dnm[0]);
    unsigned char *mem = malloc(bytes);
    if (!mem)
        return TG_ERR_NOMEM;
    /* doubles first: every part stays aligned */
    p->pal_dwv = (double(*)[16])(void *)mem;
    p->pal_dnm = (double(*)[9])(void *)(mem + n * sizeof p->pal_dwv[0]);
    p->pal_wv = (float(*)[16])(void *)(mem + n * (sizeof p->pal_dwv[0] + sizeof p->pal_dnm[0]));
    p->pal_nm = (float(*)[9])(void *)((unsigned char *)p->pal_wv + n * sizeof p->pal_wv[0]);
    p->indexed = 1;
    p->pal_owned = 1;
    p->palette_size = n;
    int plain = st->blend_normal == TG_BLEND_NORMAL_PLAIN_3X3;
    for (uint32_t i = 0; i < n; i++) {
        (void)tg_mat_mul(st->palette[i], st->view, p->pal_wv[i]); /* finite: check_state */
        tg_mat_mul_d(st->palette[i], st->view, p->pal_dwv[i]);
        double row2;
        normal_matrix_of(st, st->palette[i], p->pal_wv[i], p->pal_dwv[i], plain, &row2,
                         p->pal_nm[i], p->pal_dnm[i]);
    }
    return TG_OK;
}

/* GL_RESCALE_NORMAL's factor f = 1 / |third row of the inverse modelview's 3x3|; in texgen's
 * row-vector view the inverse modelview is the normal matrix nm, so this is nm's third row,
 * taken from the double inverse (row2, its length) and rounded once. The factor is defined
 * through the inverse: when the modelview is not invertible (nm is the `singular` policy's
 * substitute), or when f is not a finite float (the inverse's third row shorter than
 * 1/FLT_MAX), f = 1 and N is left as the normal matrix makes it. */
static float rescale_factor(double row2, int inverse, double *df)
{
    double f = inverse && row2 > 0.0 ? 1.0 / row2 : 1.0;
    *df = f <= (double)FLT_MAX ? f : 1.0; /* the precise tier's, the same decision */
    return f <= (double)FLT_MAX ? (float)f : 1.0f;
}

static tg_status compile_d3d(const tg_state *st, const tg_stage_state *ss, tg_plan *p)
{
    /* check_state has validated st and put the world-view products into p->wv */
    uint32_t tci = TG_TCI_SOURCE(ss->texcoord_index);
    uint32_t set = TG_TCI_SET(ss->texcoord_index);
    p->tex_set = set < TG_MAX_SETS ? (int)set : -1;
    uint32_t count = ss->ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    int projected = (ss->ttff & TG_TTFF_PROJECTED) != 0;
    /* the texture matrix applies for COUNT2..COUNT4 (the whole value: 0xffffff03 is not
     * COUNT3, Windows), and for COUNT1 under TG_COUNT1_TRANSFORM as for COUNT2 (AMD); n
     * components computed. Every other value passes the vector through untransformed, its
     * unwritten components 0 (Windows writes no 1 into them). */
    uint32_t n = count >= TG_TTFF_COUNT2 && count <= TG_TTFF_COUNT4 ? count
                 : count == TG_TTFF_COUNT1 && st->count1 == TG_COUNT1_TRANSFORM ? 2u
                                                                               : 0u;
    int transform = n != 0;
    p->src_w = transform ? 1.0f : 0.0f;
    p->pad_zero = !transform;
    int sdk = tci_is_sdk(tci);

    p->nweights = blend_weights(st);
    p->nmat = d3d_matrix_count(st);

    if (sdk) {
        omit(p, "transform-position, transform-normal, eye-vector, reflect, texture-matrix",
             "the SDK mapping reads only the object-space normal, through the world-view "
             "matrix's first three rows");
        p->needs = TG_NEED_NORMAL;
        p->min_count = 2; /* (tu, tv) */
        p->legacy = tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        /* 0.5*(1 +- d) == 0.5 +- 0.5*d, with 0.5*m exact: two multiplies fewer per vertex
         * (identical results unless a product is subnormal or overflows only unhalved) */
        for (int i = 0; i < 12; i++)
            p->sdk_half[i] = 0.5f * p->wv[0][i];
        add(p, p->legacy ? TG_ST_SDK_LEGACY : TG_ST_SDK);
        return TG_OK;
    }

    int local = st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
    int reflect = tci == TG_TCI_CAMERASPACEREFLECTIONVECTOR || tci == TG_TCI_SPHEREMAP;
    int need_pos = tci == TG_TCI_CAMERASPACEPOSITION || (reflect && local);
    int need_nrm = tci == TG_TCI_CAMERASPACENORMAL || reflect;
    /* indexed: per-vertex matrices from the palette (VERTEXBLEND 1..3, 0WEIGHTS) */
    const int indexed = per_vertex_indices(st);
    int blend = indexed || (!st->indexed_vertex_blend && blend_weights(st) > 0);
    const int general = p->general;
    if (!blend)
        omit(p, "vertex-blend",
             st->vertex_blend == TG_VBLEND_0WEIGHTS
                 ? "VERTEXBLEND is 0WEIGHTS: one world matrix, weight 1"
                 : "VERTEXBLEND is DISABLE: one world matrix");
    else if (!need_pos && !need_nrm && !general)
        omit(p, "vertex-blend", "the mode reads neither the position nor the normal");
    if (!need_pos && !general)
        omit(p, "transform-position",
             tci == TG_TCI_PASSTHRU ? "PASSTHRU reads only the input texcoord"
             : reflect              ? "non-local viewer: the reflection does not read the position"
                                    : "the mode does not read the position");
    if (!need_nrm && !general)
        omit(p, "transform-normal", tci == TG_TCI_PASSTHRU ? "PASSTHRU reads only the input texcoord"
                                                          : "the mode does not read the normal");
    if ((need_nrm || general) && !st->normalize_normals)
        omit(p, "normalize", "NORMALIZENORMALS is FALSE");
    if (reflect && !local)
        omit(p, "eye-vector", "non-local viewer: the eye vector is the constant (0,0,1)");
    if (!reflect && !general)
        omit(p, "eye-vector, reflect", "the mode does not read the reflection vector");
    if (general)
        need_pos = need_nrm = 1;

    p->needs = (need_pos ? TG_NEED_POSITION : 0) | (need_nrm ? TG_NEED_NORMAL : 0) |
               (blend && p->nweights && (need_pos || need_nrm) ? TG_NEED_WEIGHTS : 0) |
               (indexed && (need_pos || need_nrm) ? TG_NEED_INDICES : 0) |
               (tci == TG_TCI_PASSTHRU ? TG_NEED_TEX : 0);
    if (!(p->needs & TG_NEED_WEIGHTS))
        p->nweights = 0;
    if (p->needs & TG_NEED_INDICES) {
        p->nweights = blend_weights(st); /* (0 for 0WEIGHTS: one index, weight 1) */
        tg_status ps = build_palette(st, p);
        if (ps != TG_OK)
            return ps;
    }

    if (need_pos) {
        add(p, blend ? TG_ST_BLEND_POSITION : TG_ST_POSITION);
        if (st->position == TG_POSITION_DIVIDE_W)
            add(p, TG_ST_DIVIDE_W);
    }
    if (need_nrm) {
        int plain = blend && st->blend_normal == TG_BLEND_NORMAL_PLAIN_3X3;
        for (uint32_t i = 0; i < p->nmat; i++) {
            double row2;
            normal_matrix(st, p, i, plain, &row2);
        }
        add(p, blend ? TG_ST_BLEND_NORMAL : TG_ST_NORMAL);
        if (st->normalize_normals)
            add(p, TG_ST_NORMALIZE);
    }
    /* SPHEREMAP with a local viewer needs neither I nor R on their own: one fused stage. */
    int fused_sphere = tci == TG_TCI_SPHEREMAP && local;
    if (fused_sphere && !general)
        omit(p, "eye-vector, reflect",
             "not computed on their own: the local-viewer sphere map needs only R + (0,0,1) "
             "up to a factor, in which the eye vector's length cancels");
    if ((reflect && !fused_sphere) || general) {
        if (local) {
            add(p, TG_ST_EYE);
            add(p, TG_ST_REFLECT);
        } else {
            add(p, st->nonlocal == TG_NONLOCAL_DOC_FORMULA ? TG_ST_REFLECT_DOC
                                                           : TG_ST_REFLECT_MINUS_Z);
        }
    }
    switch (tci) {
    case TG_TCI_PASSTHRU:
        add(p, TG_ST_SRC_TEX);
        break;
    case TG_TCI_CAMERASPACENORMAL:
        add(p, TG_ST_SRC_NORMAL);
        break;
    case TG_TCI_CAMERASPACEPOSITION:
        add(p, TG_ST_SRC_POSITION);
        break;
    case TG_TCI_CAMERASPACEREFLECTIONVECTOR:
        add(p, TG_ST_SRC_REFLECT);
        break;
    default: /* TG_TCI_SPHEREMAP */
        /* components 2, 3: the policy's into a texture matrix, 0 otherwise */
        if (st->spheremap == TG_SPHEREMAP_LH_MIRROR) {
            p->sphere_zw[0] = transform ? 1.0f : 0.0f, p->sphere_zw[1] = 0.0f;
            add(p, fused_sphere ? TG_ST_SPHERE_LH_LOCAL : TG_ST_SPHERE_LH);
        } else {
            p->sphere_zw[0] = 0.0f, p->sphere_zw[1] = transform ? 1.0f : 0.0f;
            add(p, fused_sphere ? TG_ST_SPHERE_GL_LOCAL : TG_ST_SPHERE_GL);
        }
        break;
    }
    if (transform && n == TG_TTFF_COUNT4 && !p->general && tg_mat_is_identity(ss->texture)) {
        omit(p, "texture-matrix", "the identity (COUNT4: no component to clear; -0 and infinite "
                                  "components keep their value)");
    } else if (transform) {
        memcpy(p->tex, ss->texture, sizeof p->tex);
        p->tex_outputs = n;
        add(p, TG_ST_TEXMAT);
    } else {
        omit(p, "texture-matrix",
             count == TG_TTFF_DISABLE ? "TEXTURETRANSFORMFLAGS is DISABLE"
             : count == TG_TTFF_COUNT1
                 ? "COUNT1 under TG_COUNT1_NO_TRANSFORM"
                 : "TEXTURETRANSFORMFLAGS' count is not COUNT1..COUNT4: as DISABLE (Windows)");
    }
    if (projected) {
        /* the divisor: the last component the matrix computes, else the last one the mode
         * supplies (PASSTHRU: the texcoord's size, known at run time: tg_plan.kvar) */
        uint32_t q = transform ? n : tci == TG_TCI_SPHEREMAP ? 2u : 3u;
        if (!transform && tci == TG_TCI_PASSTHRU)
            q = p->project_count; /* set by plan_kvar for each size */
        if (q > 0 && !(st->projected == TG_PROJECTED_KEEP && q == 4)) {
            p->project_count = q;
            p->project_keep = st->projected == TG_PROJECTED_KEEP;
            add(p, TG_ST_PROJECT);
        }
    }
    return TG_OK;
}

static tg_status compile_gl(const tg_state *st, const tg_stage_state *ss, tg_plan *p)
{
    int need_pos = 0, need_nrm = 0, need_refl = 0, need_obj = 0, sphere = 0, need_tex = 0;
    int need_r = 0; /* a coordinate reads R itself (REFLECTION_MAP) */
    /* check_state has validated st */
    for (int c = 0; c < 4; c++) {
        /* GL_TEXTURE_GEN_x disabled: the coordinate comes from the texcoord */
        uint32_t m = (ss->gl_texgen_enable >> c) & 1u ? ss->gl_texgen[c] : TG_GL_NONE;
        p->gl_mode[c] = m;
        switch (m) {
        case TG_GL_NONE:
            need_tex = 1;
            break;
        case TG_GL_OBJECT_LINEAR:
            need_obj = 1;
            memcpy(p->planes[c], ss->object_plane[c], sizeof p->planes[c]);
            break;
        case TG_GL_EYE_LINEAR:
            need_pos = 1;
            memcpy(p->planes[c], ss->eye_plane[c], sizeof p->planes[c]);
            break;
        case TG_GL_SPHERE_MAP:
            sphere = 1;
            need_refl = need_pos = need_nrm = 1;
            break;
        case TG_GL_REFLECTION_MAP:
            need_refl = need_pos = need_nrm = need_r = 1;
            break;
        default: /* TG_GL_NORMAL_MAP */
            need_nrm = 1;
            break;
        }
    }
    if (!need_pos && !p->general)
        omit(p, "transform-position", "no coordinate reads the eye-space position");
    if (!need_nrm && !p->general)
        omit(p, "transform-normal", "no coordinate reads the normal");
    if ((need_nrm || p->general) && !st->gl_normalize && !st->gl_rescale_normal)
        omit(p, "normalize", "GL_NORMALIZE and GL_RESCALE_NORMAL are off");
    if (!need_refl && !p->general)
        omit(p, "eye-vector, reflect", "no coordinate reads the reflection vector");
    if (p->general)
        need_pos = need_nrm = need_refl = 1;

    p->nmat = 1;
    memcpy(p->wv[0], st->modelview, sizeof p->wv[0]);
    p->gl_pad = 1;
    p->needs = (need_pos || need_obj ? TG_NEED_POSITION : 0) | (need_nrm ? TG_NEED_NORMAL : 0) |
               (need_tex ? TG_NEED_TEX : 0);
    if (need_pos)
        add(p, TG_ST_POSITION);
    if (need_nrm) {
        double row2;
        int inverse = normal_matrix(st, p, 0, 0, &row2);
        add(p, TG_ST_NORMAL);
        if (st->gl_normalize) {
            add(p, TG_ST_NORMALIZE);
        } else if (st->gl_rescale_normal) {
            p->rescale = rescale_factor(row2, inverse, &p->drescale);
            add(p, TG_ST_RESCALE);
        }
    }
    /* Sphere map without a REFLECTION_MAP coordinate: R is not needed on its own. */
    int fused_sphere = sphere && !need_r;
    if (fused_sphere && !p->general)
        omit(p, "eye-vector, reflect",
             "not computed on their own: the sphere map needs only R + (0,0,1) up to a factor, "
             "in which the eye vector's length cancels");
    if ((need_refl && !fused_sphere) || p->general) {
        add(p, TG_ST_EYE);
        add(p, TG_ST_REFLECT);
    }
    if (sphere) {
        /* s, t from P and N in every case, so that they do not depend on what R and Q are
         * (with a REFLECTION_MAP coordinate, R is computed on its own as well) */
        p->sphere_zw[0] = 0.0f, p->sphere_zw[1] = 1.0f; /* overwritten by gl-coords for R, Q */
        add(p, TG_ST_SPHERE_GL_LOCAL);
    }
    add(p, TG_ST_GL_COORDS);
    if (p->general || !tg_mat_is_identity(ss->texture)) {
        memcpy(p->tex, ss->texture, sizeof p->tex);
        p->tex_outputs = 4;
        add(p, TG_ST_TEXMAT);
    } else {
        omit(p, "texture-matrix",
             "the identity (-0 and infinite components keep their value)");
    }
    return TG_OK;
}

static void describe(tg_plan *p)
{
    size_t len = 0;
    p->desc[0] = '\0';
    for (uint32_t i = 0; i <= p->nstages; i++) {
        const char *name = i < p->nstages ? tg_stage_names[p->stages[i]] : "store";
        size_t l = strlen(name);
        if (len + l + 2 > sizeof p->desc)
            break;
        if (len)
            p->desc[len++] = ' ';
        memcpy(p->desc + len, name, l + 1);
        len += l;
    }
}

/* The per-vertex stages (what the precise tier's TG_FUSED_PIPE kernel runs, and the camera-space
 * values several stages share), by the order they run in (0: not one of
 * them): per-vertex arithmetic on positions, normals, weights and texcoords. EYE is only ever
 * followed by REFLECT, which the pipeline runs together with it. */
static int pipe_rank(tg_stage s)
{
    switch (s) {
    case TG_ST_POSITION:
    case TG_ST_BLEND_POSITION: return 1;
    case TG_ST_DIVIDE_W: return 2;
    case TG_ST_NORMAL:
    case TG_ST_BLEND_NORMAL: return 3;
    case TG_ST_NORMALIZE:
    case TG_ST_RESCALE: return 4;
    case TG_ST_EYE: return 5;
    case TG_ST_REFLECT:
    case TG_ST_REFLECT_MINUS_Z:
    case TG_ST_REFLECT_DOC: return 6;
    case TG_ST_SRC_TEX:
    case TG_ST_SRC_NORMAL:
    case TG_ST_SRC_POSITION:
    case TG_ST_SRC_REFLECT:
    case TG_ST_SPHERE_GL:
    case TG_ST_SPHERE_LH:
    case TG_ST_SPHERE_GL_LOCAL:
    case TG_ST_SPHERE_LH_LOCAL: return 7;
    case TG_ST_GL_COORDS: return 8;
    case TG_ST_TEXMAT: return 9;
    case TG_ST_PROJECT: return 10;
    default: return 0;
    }
}

static int choose_sphere(tg_plan *p);

/* A fused kernel replaces the whole stage list where one exists for it. */
static void choose_fused(tg_plan *p)
{
    const tg_stage *s = p->stages;
    uint32_t n = p->nstages;
    if (n == 1 && s[0] == TG_ST_SDK) {
        p->fused = TG_FUSED_SDK;
        return;
    }
    if (n == 1 && s[0] == TG_ST_SDK_LEGACY) {
        p->fused = TG_FUSED_SDK_LEGACY;
        return;
    }
    /* every other plan: its program (src/program.c) on SIMD ISAs, the stages on the scalar
     * one */
    choose_sphere(p);
}

/* position, normal, [normalize | rescale], sphere-local, [gl-coords: S, T sphere only] */
static int choose_sphere(tg_plan *p)
{
    const tg_stage *s = p->stages;
    uint32_t n = p->nstages;
    if (n < 3 || s[0] != TG_ST_POSITION || s[1] != TG_ST_NORMAL)
        return 0;
    uint32_t k = 2;
    int norm = 0;
    if (s[k] == TG_ST_NORMALIZE)
        norm = 1, k++;
    else if (s[k] == TG_ST_RESCALE)
        norm = 2, k++;
    if (k >= n || (s[k] != TG_ST_SPHERE_GL_LOCAL && s[k] != TG_ST_SPHERE_LH_LOCAL))
        return 0;
    float sign = s[k] == TG_ST_SPHERE_GL_LOCAL ? 1.0f : -1.0f;
    k++;
    int gl = 0;
    if (k < n && s[k] == TG_ST_GL_COORDS) {
        if (p->gl_mode[0] != TG_GL_SPHERE_MAP || p->gl_mode[1] != TG_GL_SPHERE_MAP ||
            p->gl_mode[2] != TG_GL_NONE || p->gl_mode[3] != TG_GL_NONE)
            return 0;
        gl = 1, k++;
    }
    if (k != n)
        return 0;
    p->fused = TG_FUSED_SPHERE;
    p->sphere_sign = sign;
    p->sphere_norm = norm;
    p->sphere_fused_gl_tex = gl;
    p->sphere_fused_zw[0] = gl ? 0.0f : p->sphere_zw[0]; /* GL: R, Q padded (0, 1) */
    p->sphere_fused_zw[1] = gl ? 1.0f : p->sphere_zw[1];
    return 1;
}

/* The tg_soa_in pointers the plan reads, for tg_run_soa's validation. */
static void list_slots(tg_plan *p)
{
    static const uint16_t pos[3] = {offsetof(tg_soa_in, x), offsetof(tg_soa_in, y),
                                    offsetof(tg_soa_in, z)};
    static const uint16_t nrm[3] = {offsetof(tg_soa_in, nx), offsetof(tg_soa_in, ny),
                                    offsetof(tg_soa_in, nz)};
    p->nslots = 0;
    for (int j = 0; j < 3 && (p->needs & TG_NEED_POSITION); j++)
        p->slot_off[p->nslots++] = pos[j];
    for (int j = 0; j < 3 && (p->needs & TG_NEED_NORMAL); j++)
        p->slot_off[p->nslots++] = nrm[j];
    for (uint32_t j = 0; j < p->nweights && (p->needs & TG_NEED_WEIGHTS); j++)
        p->slot_off[p->nslots++] =
            (uint16_t)(offsetof(tg_soa_in, weight) + j * sizeof(const float *));
}

static const char *const fused_names[TG_FUSED_COUNT_] = {
    "", "SoA and interleaved runs take the fused SDK-mapping kernel",
    "SoA and interleaved runs take the fused legacy SDK-loop kernel",
    "SoA runs take the fused sphere-map kernel (GL: unless R or Q come from a texcoord)",
    "SIMD SoA runs execute the plan's program (below)"};

/* The plan of stage i alone (the whole plan of a one-stage state; a sub-plan otherwise). */
static tg_status stage_plan(const tg_state *st, uint32_t i, const float wv[4][16], int general,
                            int kproj, int as_sub, tg_plan *pal_holder, tg_plan **out)
{
    tg_plan *p = calloc(1, sizeof *p);
    if (!p)
        return TG_ERR_NOMEM;
    p->pal_holder = pal_holder; /* (NULL: the plan makes its own palette, if it needs one) */
    memcpy(p->wv, wv, sizeof p->wv);
    /* the precise tier's camera matrices: the same products, never rounded (check_state has
     * checked that their float roundings are finite) */
    if (st->api == TG_API_D3D)
        for (uint32_t k = 0; k < d3d_matrix_count(st); k++)
            tg_mat_mul_d(world_matrix(st, k), st->view, p->dwv[k]);
    else
        tg_mat_mul_d(st->modelview, NULL, p->dwv[0]);
    p->drescale = 1.0;
    p->api = st->api;
    p->tier = st->tier;
    p->forced_isa = -1;
    p->min_count = 1;
    p->general = general;
    p->nout = 1;
    p->tex_set = (int)i; /* GL: unit i reads set i; D3D: compile_d3d reads texcoord_index */
    p->project_count = kproj < 0 ? 0u : (uint32_t)kproj; /* tg_plan.kvar's size */
    tg_status s = st->api == TG_API_D3D ? compile_d3d(st, &st->stage[i], p)
                                        : compile_gl(st, &st->stage[i], p);
    if (s != TG_OK) {
        tg_plan_destroy(p);
        return s;
    }
    if (as_sub) {
        /* a stage of several: its stages run after the shared ones on the block path */
    } else if (p->indexed) {
        omit(p, "fused kernels",
             "indexed vertex blending: the scalar stages over blocks, "
             "each vertex through its own palette matrices");
    } else if (p->tier == TG_TIER_PRECISE) {
        /* the float tiers' fused kernels compute in float: SoA runs take the precise kernel
         * straight over caller memory (TG_FUSED_PIPE in the precise tables), interleaved runs
         * and the legacy loop its block form */
        if (!p->legacy && !general) {
            p->fused = TG_FUSED_PIPE;
            omit(p, "block path", "SoA runs take the precise kernel straight over the streams");
        }
    } else if (!general) {
        choose_fused(p);
        if (p->fused != TG_FUSED_NONE)
            omit(p, p->fused == TG_FUSED_PIPE ? "block path" : "separate stages",
                 fused_names[p->fused]);
    }
    describe(p);
    list_slots(p);
    const tg_stage_state *ss = &st->stage[i];
    if (kproj < 0 && st->api == TG_API_D3D &&
        TG_TCI_SOURCE(ss->texcoord_index) == TG_TCI_PASSTHRU && p->pad_zero &&
        (ss->ttff & TG_TTFF_PROJECTED)) {
        /* PASSTHRU projected by the texcoord's last component: a plan per size */
        for (int k = 0; k <= 4; k++) {
            s = stage_plan(st, i, wv, general, k, as_sub, pal_holder ? pal_holder : p,
                           &p->kvar[k]);
            if (s != TG_OK) {
                tg_plan_destroy(p);
                return s;
            }
        }
    }
    if (!as_sub && (s = tg_prog_compile(p)) != TG_OK) {
        tg_plan_destroy(p);
        return s;
    }
    *out = p;
    return TG_OK;
}

/* Stages computed once for every texture stage: the camera-space vectors (pipe_rank 1..6). */
static int is_front(tg_stage s)
{
    int r = pipe_rank(s);
    return r >= 1 && r <= 6;
}

static void append(char *dst, size_t cap, const char *src)
{
    size_t l = strlen(dst), k = strlen(src);
    if (l + k + 1 > cap)
        k = cap - l - 1;
    memcpy(dst + l, src, k);
    dst[l + k] = '\0';
}

/* A plan of several stages: the sub-plans of each, and this plan's own stages, the union of
 * their shared camera-space stages (each sub-plan's are a subsequence of one canonical order:
 * every choice among them is made by device-wide state), run once per block. */
static tg_status multi_plan(const tg_state *st, const float wv[4][16], int general, tg_plan **out)
{
    tg_plan *p = calloc(1, sizeof *p);
    if (!p)
        return TG_ERR_NOMEM;
    p->nout = st->stage_count;
    for (uint32_t i = 0; i < p->nout; i++) {
        tg_status s = stage_plan(st, i, wv, general, -1, 1, p, &p->sub[i]);
        if (s != TG_OK) {
            tg_plan_destroy(p);
            return s;
        }
    }
    const tg_plan *first = p->sub[0];
    memcpy(p->wv, first->wv, sizeof p->wv);
    memcpy(p->dwv, first->dwv, sizeof p->dwv);
    p->api = first->api;
    p->tier = first->tier;
    p->forced_isa = -1;
    p->general = general;
    p->min_count = 1;
    p->tex_set = -1;
    p->drescale = 1.0;
    tg_stage front[7] = {0};
    int have[7] = {0};
    for (uint32_t i = 0; i < p->nout; i++) {
        tg_plan *q = p->sub[i];
        p->needs |= q->needs & (TG_NEED_POSITION | TG_NEED_NORMAL | TG_NEED_WEIGHTS);
        if (q->nweights > p->nweights)
            p->nweights = q->nweights;
        if (q->nmat > p->nmat)
            p->nmat = q->nmat;
        int camera_normal = 0; /* (the SDK mappings read the object-space normal only) */
        for (uint32_t k = 0; k < q->nstages; k++)
            camera_normal |= q->stages[k] == TG_ST_NORMAL || q->stages[k] == TG_ST_BLEND_NORMAL;
        if (camera_normal) {
            memcpy(p->nm, q->nm, sizeof p->nm);
            memcpy(p->dnm, q->dnm, sizeof p->dnm);
            p->rescale = q->rescale;
            p->drescale = q->drescale;
        }
        uint32_t k = 0;
        for (; k < q->nstages && is_front(q->stages[k]); k++) {
            front[pipe_rank(q->stages[k])] = q->stages[k];
            have[pipe_rank(q->stages[k])] = 1;
        }
        p->back[i] = (uint8_t)k;
    }
    for (int r = 1; r <= 6; r++)
        if (have[r])
            p->stages[p->nstages++] = front[r];
    /* (the sub-plans made the palette here, in this plan, and borrowed it) */
    for (uint32_t i = 0; i < p->nout; i++)
        if (p->sub[i]->indexed) {
            p->needs |= TG_NEED_INDICES;
            p->indexed = 1;
            p->palette_size = p->sub[i]->palette_size;
        }
    /* describe: "shared: ... | stage 0: ... | stage 1: ..." */
    append(p->desc, sizeof p->desc, "shared:");
    for (uint32_t k = 0; k < p->nstages; k++) {
        append(p->desc, sizeof p->desc, " ");
        append(p->desc, sizeof p->desc, tg_stage_names[p->stages[k]]);
    }
    if (!p->nstages)
        append(p->desc, sizeof p->desc, " none");
    for (uint32_t i = 0; i < p->nout; i++) {
        char head[32];
        snprintf(head, sizeof head, " | stage %u:", (unsigned)i);
        append(p->desc, sizeof p->desc, head);
        const tg_plan *q = p->sub[i];
        for (uint32_t j = p->back[i]; j < q->nstages; j++) {
            append(p->desc, sizeof p->desc, " ");
            append(p->desc, sizeof p->desc, tg_stage_names[q->stages[j]]);
        }
        append(p->desc, sizeof p->desc, " store");
        if (!general && q->why[0]) {
            char line[32];
            snprintf(line, sizeof line, "stage %u:\n", (unsigned)i);
            append(p->why, sizeof p->why, line);
            append(p->why, sizeof p->why, q->why);
        }
    }
    if (!general)
        append(p->why, sizeof p->why,
               "fused kernels: several stages run on the block path, the camera-space vectors "
               "computed once per block for all of them\n");
    list_slots(p);
    tg_status cs = tg_prog_compile(p);
    if (cs != TG_OK) {
        tg_plan_destroy(p);
        return cs;
    }
    *out = p;
    return TG_OK;
}

static tg_status plan_create(const tg_state *st, tg_plan **plan, int general)
{
    if (!plan)
        return TG_ERR_NULL;
    *plan = NULL;
    float wv[4][16] = {{0.0f}};
    tg_status s = check_state(st, wv, NULL, 0);
    if (s != TG_OK)
        return s;
    return st->stage_count == 1 ? stage_plan(st, 0, wv, general, -1, 0, NULL, plan)
                                : multi_plan(st, wv, general, plan);
}

tg_status tg_plan_create(const tg_state *st, tg_plan **plan)
{
    return plan_create(st, plan, 0);
}

tg_status tg_plan_create_general(const tg_state *st, tg_plan **plan)
{
    return plan_create(st, plan, 1);
}

const char *tg_plan_explain(const tg_plan *plan)
{
    return plan ? plan->why : "";
}

void tg_plan_destroy(tg_plan *plan)
{
    if (!plan)
        return;
    for (uint32_t i = 0; i < TG_MAX_STAGES; i++)
        tg_plan_destroy(plan->sub[i]);
    for (int k = 0; k <= 4; k++)
        tg_plan_destroy(plan->kvar[k]);
    if (plan->pal_owned)
        free(plan->pal_dwv); /* the palette's one allocation */
    tg_prog_free(plan);
    free(plan);
}

uint32_t tg_plan_output_count(const tg_plan *plan)
{
    return plan ? plan->nout : 0u;
}

const char *tg_plan_describe(const tg_plan *plan)
{
    return plan ? plan->desc : "";
}
