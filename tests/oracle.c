/* oracle.c - independent double-precision oracle for the tests (and, compiled again by
 * tests/oracle_ld.c with ORACLE_LONG_DOUBLE, the long-double oracle oracle_eval_ld).
 *
 * Written from the formulas in include/texgen.h (the "What is computed" section and the
 * policy comments) and shares no code with src/: it reads tg_state as plain data and does all
 * arithmetic in oreal (double; long double in oracle_ld.c) on the float inputs. Matrices use
 * texgen's memory convention for both APIs: out[c] = sum_r in[r] * m[4*r + c], i.e. a row
 * vector times the row-major 4x4 M[r][c].
 *
 * Conventions for things the contract leaves to the tests:
 *  - the normal matrix is the inverse-transpose of the upper 3x3 (equal to the 3x3 of the 4x4
 *    inverse-transpose whenever the last column of the matrix is (0,0,0,s), which is all the
 *    tests use);
 *  - "not invertible" = the 3x3 determinant is exactly 0 in oreal, or an element of the inverse
 *    does not fit in a float;
 *  - the SDK mappings return the documented vector (tu, tv, 0, 1); the run-time rule that their
 *    output needs at least 2 components (TG_ERR_COMPONENTS) is outside the oracle's reach;
 *  - TG_ERR_MATRIX: any non-finite matrix or plane of the active API's state is rejected,
 *    whether the state uses it or not (the literal reading of tg_plan_create's doc), and so is
 *    a World*View product that overflows float;
 *  - a non-finite vertex input poisons sphere maps only if the state reads it (the position is
 *    not read under a D3D non-local viewer);
 *  - texture stages (oracle_eval_stage): a stage is evaluated from the device-wide state and
 *    its own stage[] entry only, with the input texcoord set the caller passes in the vertex
 *    (the set D3D's texcoord_index names, set i for GL unit i; a set the vertex does not have
 *    as tex_count 0). Its verdict covers the device-wide state and that stage (and
 *    stage < stage_count <= TG_MAX_STAGES); a whole state is valid when every stage below
 *    stage_count is.
 */
/* tests/oracle_ld.c renames the exported functions it knows of; this one is renamed here */
#ifdef ORACLE_LONG_DOUBLE
#define oracle_eval_stage oracle_eval_stage_ld
#endif
#include "oracle.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* The working precision of every internal computation: double, or long double when
 * ORACLE_LONG_DOUBLE is defined (tests/oracle_ld.c: the same code, built again with its exported
 * functions renamed). <tgmath.h> makes sqrt, fabs and fmax follow the argument's type. The
 * inputs (tg_state's floats, oracle_vertex's doubles) are converted to oreal on entry and the
 * results rounded to double once, at the end. */
#ifdef ORACLE_LONG_DOUBLE
#include <tgmath.h>
#undef I /* <complex.h>'s imaginary unit (tgmath.h includes it); the code names vectors I */
typedef long double oreal;
#else
typedef double oreal;
#endif

typedef struct {
    oreal m[4][4];
} dmat4;

typedef struct {
    oreal m[3][3];
} dmat3;

static dmat4 load4(const float f[16])
{
    dmat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = (oreal)f[4 * i + j];
    return r;
}

/* a * b (row vectors: a applied first) */
static dmat4 mul4(dmat4 a, dmat4 b)
{
    dmat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            oreal s = 0.0;
            for (int k = 0; k < 4; k++)
                s += a.m[i][k] * b.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

/* row vector v (4) times m */
static void vmul4(const oreal v[4], const dmat4 *m, oreal out[4])
{
    oreal t[4];
    for (int c = 0; c < 4; c++) {
        oreal s = 0.0;
        for (int r = 0; r < 4; r++)
            s += v[r] * m->m[r][c];
        t[c] = s;
    }
    memcpy(out, t, sizeof t);
}

/* row vector v (3) times m */
static void vmul3(const oreal v[3], const dmat3 *m, oreal out[3])
{
    oreal t[3];
    for (int c = 0; c < 3; c++) {
        oreal s = 0.0;
        for (int r = 0; r < 3; r++)
            s += v[r] * m->m[r][c];
        t[c] = s;
    }
    memcpy(out, t, sizeof t);
}

static dmat3 upper3(const dmat4 *a)
{
    dmat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = a->m[i][j];
    return r;
}

static dmat3 ident3(void)
{
    dmat3 r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r.m[i][j] = i == j ? 1.0 : 0.0;
    return r;
}

/* The inverse-transpose of a (cofactor matrix / det). Returns 0 if a is not invertible. */
static int inv_transpose3(const dmat3 *a, dmat3 *out)
{
    const oreal(*m)[3] = a->m;
    oreal c[3][3];
    c[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    c[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    c[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    c[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
    c[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
    c[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
    c[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
    c[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
    c[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    oreal det = m[0][0] * c[0][0] + m[0][1] * c[0][1] + m[0][2] * c[0][2];
    if (det == 0.0 || !isfinite(det))
        return 0;
    /* (A^-1)^T = cofactor(A) / det */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            oreal v = c[i][j] / det;
            if (!isfinite(v) || fabs(v) > (oreal)FLT_MAX)
                return 0;
            out->m[i][j] = v;
        }
    return 1;
}

static int finite_floats(const float *f, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(f[i]))
            return 0;
    return 1;
}

/* Are the vertex inputs the state reads finite? (Sphere maps turn any non-finite input into
 * NaN; an input the state does not read, such as the position under a non-local viewer, cannot
 * poison anything.) */
static int vertex_finite(const oracle_vertex *vx, int reads_position, unsigned nweights)
{
    if (reads_position && (!isfinite(vx->x) || !isfinite(vx->y) || !isfinite(vx->z)))
        return 0;
    if (!isfinite(vx->nx) || !isfinite(vx->ny) || !isfinite(vx->nz))
        return 0;
    for (unsigned i = 0; i < nweights && i < 3u; i++)
        if (!isfinite(vx->w[i]))
            return 0;
    return 1;
}

static oreal dot3(const oreal a[3], const oreal b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* normalize; a zero vector stays zero. Uses scaling so that huge/tiny doubles are fine. */
static void normalize3(oreal v[3])
{
    oreal mx = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    if (mx == 0.0 || !isfinite(mx)) {
        if (!isfinite(mx) || isnan(v[0] + v[1] + v[2])) {
            /* non-finite input: IEEE propagation of the naive formula */
            oreal l = sqrt(dot3(v, v));
            v[0] /= l;
            v[1] /= l;
            v[2] /= l;
        }
        return;
    }
    oreal a = v[0] / mx, b = v[1] / mx, c = v[2] / mx;
    oreal l = sqrt(a * a + b * b + c * c);
    v[0] = a / l;
    v[1] = b / l;
    v[2] = c / l;
}

/* the result, rounded to double once */
static void round_out(const oreal v[4], double out[4])
{
    for (int c = 0; c < 4; c++)
        out[c] = (double)v[c];
}

/* r = i - 2 (n.i) n */
static void reflect3(const oreal i[3], const oreal n[3], oreal r[3])
{
    oreal d = 2.0 * dot3(n, i);
    for (int k = 0; k < 3; k++)
        r[k] = i[k] - d * n[k];
}

/* ---------------------------------------------------------------------------------------------
 * Direct3D
 */

static int valid_tci(uint32_t tci)
{
    switch (tci) {
    case TG_TCI_PASSTHRU:
    case TG_TCI_CAMERASPACENORMAL:
    case TG_TCI_CAMERASPACEPOSITION:
    case TG_TCI_CAMERASPACEREFLECTIONVECTOR:
    case TG_TCI_SPHEREMAP:
    case TG_TCI_SDK_SPHEREMAP:
    case TG_TCI_LEGACY_SDK_SPHEREMAP:
        return 1;
    default:
        return 0;
    }
}

static int valid_policies(const tg_state *st)
{
    return (unsigned)st->spheremap <= 1u && (unsigned)st->nonlocal <= 2u &&
           (unsigned)st->count1 <= 1u && (unsigned)st->blend_normal <= 1u &&
           (unsigned)st->singular <= 1u && (unsigned)st->position <= 1u &&
           (unsigned)st->projected <= 1u && (unsigned)st->tier <= 3u;
}

/* Condition estimates (fuzz/fuzz_kernels.c): relative perturbations of what the library
 * computes and rounds to float beyond the inputs (world*view and the normal matrices once per
 * plan, the last blend weight 1 - w0 - ... per vertex), which no perturbation of the state's
 * or the vertex's own values models. NULL (the default): none. */
static const double *g_jit_wv, *g_jit_nm, *g_jit_wl;

void oracle_set_jitter(const double wv[64], const double nm[36], const double *wlast)
{
    g_jit_wv = wv;
    g_jit_nm = nm;
    g_jit_wl = wlast;
}

/* matrix i: world i (D3D), the modelview (GL, i = 0) */
static void jitter4(dmat4 *m, uint32_t i)
{
    if (g_jit_wv)
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                m->m[r][c] *= 1.0 + g_jit_wv[16 * i + 4 * r + c];
}

static void jitter3(dmat3 *m, uint32_t i)
{
    if (g_jit_nm)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                m->m[r][c] *= 1.0 + g_jit_nm[9 * i + 3 * r + c];
}

/* normal matrix for one world-view */
static dmat3 normal_matrix(const tg_state *st, const dmat4 *wv, int plain, uint32_t i)
{
    dmat3 a = upper3(wv);
    if (plain)
        return a;
    dmat3 it;
    if (inv_transpose3(&a, &it)) {
        jitter3(&it, i);
        return it;
    }
    return st->singular == TG_SINGULAR_IDENTITY ? ident3() : a;
}

/* D3D sphere map from a reflection vector */
static void d3d_spheremap(const tg_state *st, const oreal r[3], oreal v[4])
{
    if (st->spheremap == TG_SPHEREMAP_LH_MIRROR) {
        oreal q[3] = {r[0], r[1], r[2] - 1.0};
        oreal l2 = dot3(q, q);
        if (l2 == 0.0) {
            v[0] = v[1] = 0.5;
        } else {
            normalize3(q);
            v[0] = 0.5 * q[0] + 0.5;
            v[1] = 0.5 * q[1] + 0.5;
        }
        v[2] = 1.0;
        v[3] = 0.0;
    } else {
        oreal q[3] = {r[0], r[1], r[2] + 1.0};
        oreal m = 2.0 * sqrt(dot3(q, q));
        if (m == 0.0) {
            v[0] = v[1] = 0.5;
        } else {
            v[0] = r[0] / m + 0.5;
            v[1] = r[1] / m + 0.5;
        }
        v[2] = 0.0;
        v[3] = 1.0;
    }
}

static int oracle_d3d(const tg_state *st, unsigned stage, const oracle_vertex *vx,
                      double out[4])
{
    const tg_stage_state *ss = &st->stage[stage];
    /* the TCI source; the set in the low word only says which input set the caller passes in
     * vx (any set is valid: one the vertex does not have, or >= TG_MAX_SETS, reads as missing) */
    const uint32_t tci = TG_TCI_SOURCE(ss->texcoord_index);
    const uint32_t ttff = ss->ttff;
    const uint32_t count = ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    const int projected = (ttff & TG_TTFF_PROJECTED) != 0;
    /* weights per vertex (0WEIGHTS: none, one matrix of weight 1); indexed blending with
     * VERTEXBLEND other than DISABLE takes matrix i from the palette by the vertex's index i,
     * with DISABLE the palette's matrix 0 (the device's WORLD) */
    const uint32_t k = st->vertex_blend <= 3u ? st->vertex_blend : 0u;
    const int indexed = st->indexed_vertex_blend != 0;
    const int ind = indexed && st->vertex_blend != TG_VBLEND_DISABLE;
    const int sdk = tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
    /* Windows (Wine's d3d9 visual tests, test_texture_transform_flags): the texture matrix
     * applies for the whole flag value COUNT2..COUNT4 (PROJECTED aside; 0xffffff03 is not
     * COUNT3), COUNT1 as COUNT2 under the AMD policy; ncomp components computed, 0 = none. */
    const uint32_t ncomp = count >= 2u && count <= 4u                              ? count
                        : count == 1u && st->count1 == TG_COUNT1_TRANSFORM ? 2u
                                                                             : 0u;
    /* the matrix input carries a 1 after the supplied components; without a matrix those
     * components are 0 in the output ("does *not* fill the W component with 1") */
    const oreal pad1 = ncomp ? 1.0 : 0.0;
    unsigned supplied = 3u; /* components the mode supplies (PROJECTED's divisor is the last) */

    /* validation: every TTFF value is valid (Windows accepts them all) */
    if (!valid_tci(tci) || !valid_policies(st))
        return -1;
    if (st->vertex_blend > 3u && st->vertex_blend != TG_VBLEND_0WEIGHTS)
        return -1;
    if (sdk && (st->vertex_blend != 0u || indexed || ttff != TG_TTFF_DISABLE))
        return -1;
    /* "a non-finite matrix": every matrix of the API's state, used or not */
    for (uint32_t i = 0; i < 4u; i++)
        if (!finite_floats(st->world[i], 16))
            return -1;
    if (indexed) {
        if (!st->palette || st->palette_size < 1u || st->palette_size > 256u)
            return -1;
        for (uint32_t i = 0; i < st->palette_size; i++) {
            if (!finite_floats(st->palette[i], 16))
                return -1;
            dmat4 pv = mul4(load4(st->palette[i]), load4(st->view));
            for (int r = 0; r < 4; r++)
                for (int c = 0; c < 4; c++)
                    if (!(fabs(pv.m[r][c]) <= (oreal)FLT_MAX))
                        return -1;
        }
        for (uint32_t i = 0; ind && i <= k; i++)
            if (vx->idx[i] >= st->palette_size)
                return -1; /* the library's TG_ERR_INDEX */
    }
    if (!finite_floats(st->view, 16) || !finite_floats(ss->texture, 16))
        return -1;

    const oreal p[4] = {vx->x, vx->y, vx->z, 1.0};
    const oreal n[3] = {vx->nx, vx->ny, vx->nz};
    const dmat4 view = load4(st->view);
    oreal v[4];
    /* a World*View that overflows float cannot be used (finite inputs, infinite product) */
    for (uint32_t i = 0; i <= (sdk || indexed ? 0u : k); i++) {
        dmat4 wv = mul4(load4(indexed ? st->palette[0] : st->world[i]), view);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                if (!(fabs(wv.m[r][c]) <= (oreal)FLT_MAX))
                    return -1;
    }

    if (sdk) {
        dmat4 wv = mul4(load4(st->world[0]), view);
        jitter4(&wv, 0);
        oreal nzc = n[0] * wv.m[0][2] + n[1] * wv.m[1][2] + n[2] * wv.m[2][2];
        if (tci == TG_TCI_LEGACY_SDK_SPHEREMAP && nzc > 0.0) {
            v[0] = vx->old_uv[0];
            v[1] = vx->old_uv[1];
        } else {
            v[0] = 0.5 * (1.0 + (n[0] * wv.m[0][0] + n[1] * wv.m[1][0] + n[2] * wv.m[2][0]));
            v[1] = 0.5 * (1.0 - (n[0] * wv.m[0][1] + n[1] * wv.m[1][1] + n[2] * wv.m[2][1]));
        }
        out[0] = v[0];
        out[1] = v[1];
        out[2] = 0.0;
        out[3] = 1.0;
        return 0;
    }

    /* 1. camera space */
    oreal P[4] = {0, 0, 0, 0}, N[3] = {0, 0, 0};
    oreal w[4];
    if (k == 0) {
        w[0] = 1.0;
    } else {
        oreal last = 1.0;
        for (uint32_t i = 0; i < k; i++) {
            w[i] = vx->w[i];
            last -= vx->w[i];
        }
        w[k] = g_jit_wl ? last * (1.0 + *g_jit_wl) : last;
    }
    for (uint32_t i = 0; i <= k; i++) {
        const float *world = ind ? st->palette[vx->idx[i]] : indexed ? st->palette[0] : st->world[i];
        dmat4 wv = mul4(load4(world), view);
        jitter4(&wv, i);
        int plain = (k > 0 || ind) && st->blend_normal == TG_BLEND_NORMAL_PLAIN_3X3;
        dmat3 nm = normal_matrix(st, &wv, plain, i);
        oreal pi[4], ni[3];
        vmul4(p, &wv, pi);
        vmul3(n, &nm, ni);
        for (int c = 0; c < 4; c++)
            P[c] += w[i] * pi[c];
        for (int c = 0; c < 3; c++)
            N[c] += w[i] * ni[c];
    }
    if (st->position == TG_POSITION_DIVIDE_W) {
        P[0] /= P[3];
        P[1] /= P[3];
        P[2] /= P[3];
    }
    /* 2. */
    if (st->normalize_normals)
        normalize3(N);

    /* 3. source vector */
    switch (tci) {
    case TG_TCI_PASSTHRU: {
        unsigned tc = vx->tex_count > 4u ? 4u : vx->tex_count;
        oreal t[4] = {0, 0, 0, 0};
        for (unsigned c = 0; c < tc; c++)
            t[c] = vx->tex[c];
        /* a missing set reads as zeros (Windows: (0,0,0) through an identity COUNT3) */
        if (tc > 0u && tc < 4u)
            t[tc] = pad1;
        memcpy(v, t, sizeof v);
        supplied = tc;
        break;
    }
    case TG_TCI_CAMERASPACENORMAL:
        v[0] = N[0];
        v[1] = N[1];
        v[2] = N[2];
        v[3] = pad1;
        break;
    case TG_TCI_CAMERASPACEPOSITION:
        v[0] = P[0];
        v[1] = P[1];
        v[2] = P[2];
        v[3] = pad1;
        break;
    default: { /* REFLECTIONVECTOR, SPHEREMAP */
        oreal R[3];
        if (st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL) {
            oreal I[3] = {P[0], P[1], P[2]};
            normalize3(I);
            reflect3(I, N, R);
        } else {
            R[0] = -2.0 * N[2] * N[0];
            R[1] = -2.0 * N[2] * N[1];
            R[2] = 1.0 - 2.0 * N[2] * N[2];
            if (st->nonlocal == TG_NONLOCAL_DOC_FORMULA) {
                R[0] = -R[0];
                R[1] = -R[1];
                R[2] = -R[2];
            }
        }
        if (tci == TG_TCI_SPHEREMAP) {
            const int local = st->local_viewer || st->nonlocal == TG_NONLOCAL_AS_LOCAL;
            if (!vertex_finite(vx, local, k) || !isfinite(R[0]) || !isfinite(R[1]) ||
                !isfinite(R[2])) {
                v[0] = v[1] = (oreal)NAN;
                v[2] = st->spheremap == TG_SPHEREMAP_LH_MIRROR ? 1.0 : 0.0;
                v[3] = 1.0 - v[2];
            } else {
                d3d_spheremap(st, R, v);
            }
            /* (u, v) padded by the policy into a matrix, zeros without one */
            v[2] *= pad1;
            v[3] *= pad1;
            supplied = 2u;
        } else {
            v[0] = R[0];
            v[1] = R[1];
            v[2] = R[2];
            v[3] = pad1;
        }
        break;
    }
    }

    /* 4. texture transform: components from ncomp on are 0 */
    oreal t[4];
    if (ncomp) {
        dmat4 tex = load4(ss->texture);
        vmul4(v, &tex, t);
        for (uint32_t c = ncomp; c < 4u; c++)
            t[c] = 0.0;
    } else {
        memcpy(t, v, sizeof t);
    }
    /* 5. PROJECTED: the divisor is the last component computed (or supplied, without a
     * matrix); KEEP copies it into w (Windows' vertex output: COUNT2/3|PROJECTED write it
     * there), DIVIDE divides by it, a zero divisor giving 0 (Windows samples (0, 0)), and
     * sets it and w to 1 */
    const uint32_t q = ncomp ? ncomp : supplied;
    if (projected && q > 0u) {
        if (st->projected == TG_PROJECTED_KEEP) {
            t[3] = t[q - 1];
        } else {
            oreal d = t[q - 1];
            for (uint32_t c = 0; c + 1 < q; c++)
                t[c] = d == 0.0 ? 0.0 : t[c] / d;
            t[q - 1] = 1.0;
            t[3] = 1.0;
        }
    }
    round_out(t, out);
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * OpenGL
 */

static int valid_gl_mode(uint32_t m, int coord)
{
    switch (m) {
    case TG_GL_NONE:
    case TG_GL_EYE_LINEAR:
    case TG_GL_OBJECT_LINEAR:
        return 1;
    case TG_GL_SPHERE_MAP:
        return coord < 2 ? 1 : 0;
    case TG_GL_NORMAL_MAP:
    case TG_GL_REFLECTION_MAP:
        return coord < 3 ? 1 : 0;
    default:
        return -1; /* unknown value */
    }
}

static int oracle_gl(const tg_state *st, unsigned stage, const oracle_vertex *vx,
                     double out[4])
{
    const tg_stage_state *ss = &st->stage[stage];
    if (!valid_policies(st))
        return -1;
    for (int c = 0; c < 4; c++)
        if (valid_gl_mode(ss->gl_texgen[c], c) != 1)
            return -1;
    if (!finite_floats(st->modelview, 16) || !finite_floats(ss->texture, 16))
        return -1;
    for (int c = 0; c < 4; c++)
        if (!finite_floats(ss->eye_plane[c], 4) ||
            !finite_floats(ss->object_plane[c], 4))
            return -1;

    const oreal p[4] = {vx->x, vx->y, vx->z, 1.0};
    const dmat4 mv = load4(st->modelview);
    oreal P[4];
    vmul4(p, &mv, P);

    /* N = (MV^-1)^T n, in memory convention n * NM with NM the inverse-transpose of the upper
     * 3x3 of the row-major memory matrix (same linear map) */
    dmat3 a = upper3(&mv);
    dmat3 nm;
    int inv_ok = inv_transpose3(&a, &nm);
    if (inv_ok)
        jitter3(&nm, 0);
    if (!inv_ok)
        nm = st->singular == TG_SINGULAR_IDENTITY ? ident3() : a;
    const oreal n[3] = {vx->nx, vx->ny, vx->nz};
    oreal N[3];
    vmul3(n, &nm, N);
    if (st->gl_normalize) {
        normalize3(N);
    } else if (st->gl_rescale_normal) {
        /* f = 1/|third row of the 3x3 of MV^-1| in GL (column-vector) terms = the entries
         * inv[2], inv[6], inv[10] of the inverse in glLoadMatrixf memory order = column 2 of
         * the row-major inverse = row 2 of its transpose, nm. */
        oreal l =
            sqrt(nm.m[2][0] * nm.m[2][0] + nm.m[2][1] * nm.m[2][1] + nm.m[2][2] * nm.m[2][2]);
        /* texgen.h: the factor is 1 when the modelview is not invertible (nm is the singular
         * policy's substitute) or when 1/l is not a finite float */
        oreal f = inv_ok && l > 0.0 ? 1.0 / l : 1.0;
        if (!(f <= (oreal)FLT_MAX))
            f = 1.0;
        N[0] *= f;
        N[1] *= f;
        N[2] *= f;
    }

    oreal u[3] = {P[0], P[1], P[2]};
    normalize3(u);
    oreal r[3];
    reflect3(u, N, r);

    oreal tin[4] = {0.0, 0.0, 0.0, 1.0};
    unsigned tc = vx->tex_count > 4u ? 4u : vx->tex_count;
    for (unsigned c = 0; c < tc; c++)
        tin[c] = vx->tex[c];

    oreal s[4];
    for (int c = 0; c < 4; c++) {
        /* GL_TEXTURE_GEN_x off: as TG_GL_NONE */
        switch ((ss->gl_texgen_enable >> c) & 1u ? ss->gl_texgen[c] : (uint32_t)TG_GL_NONE) {
        case TG_GL_NONE:
            s[c] = tin[c];
            break;
        case TG_GL_OBJECT_LINEAR: {
            oreal acc = 0.0;
            for (int j = 0; j < 4; j++)
                acc += (oreal)ss->object_plane[c][j] * p[j];
            s[c] = acc;
            break;
        }
        case TG_GL_EYE_LINEAR: {
            oreal acc = 0.0;
            for (int j = 0; j < 4; j++)
                acc += (oreal)ss->eye_plane[c][j] * P[j];
            s[c] = acc;
            break;
        }
        case TG_GL_SPHERE_MAP: {
            if (!vertex_finite(vx, 1, 0) || !isfinite(r[0]) || !isfinite(r[1]) || !isfinite(r[2])) {
                s[c] = (oreal)NAN;
                break;
            }
            oreal q[3] = {r[0], r[1], r[2] + 1.0};
            oreal m = 2.0 * sqrt(dot3(q, q));
            s[c] = m == 0.0 ? 0.5 : r[c] / m + 0.5;
            break;
        }
        case TG_GL_REFLECTION_MAP:
            s[c] = r[c];
            break;
        default: /* NORMAL_MAP */
            s[c] = N[c];
            break;
        }
    }
    dmat4 tex = load4(ss->texture);
    oreal t[4];
    vmul4(s, &tex, t);
    round_out(t, out);
    return 0;
}

int oracle_eval_stage(const tg_state *st, unsigned stage, const oracle_vertex *v, double out[4])
{
    if (!st || !v || !out)
        return -1;
    /* stage_count is 1..TG_MAX_STAGES, and only stages 0 .. stage_count-1 run */
    if (st->stage_count < 1u || st->stage_count > (uint32_t)TG_MAX_STAGES ||
        stage >= st->stage_count)
        return -1;
    switch (st->api) {
    case TG_API_D3D:
        return oracle_d3d(st, stage, v, out);
    case TG_API_GL:
        return oracle_gl(st, stage, v, out);
    default:
        return -1;
    }
}

int oracle_eval(const tg_state *st, const oracle_vertex *v, double out[4])
{
    return oracle_eval_stage(st, 0, v, out);
}
