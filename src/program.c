/* program.c - compiles a plan's stage list into the program the engine runs (internal.h,
 * "Programs").
 *
 * The stage list says what a plan computes (the scalar reference runs it as it is); the
 * program says how: which operations, over which slots, which value ends in which output. The
 * compiler follows the values: each of P, N, R and the four output components o is a
 * reference to a slot, a constant, or, in the fast and approx tiers, a linear form over one
 * input basis (x, y, z, 1), (nx, ny, nz) or the texcoord's components. Linear stages (the
 * position and normal transforms, PASSTHRU, GL object- and eye-linear planes, the texture
 * matrix) compose into one matrix, computed in double and rounded once, and are only
 * evaluated where something needs a value: a non-linear operation or the output. In the exact
 * tier every value is computed by the operation of its stage, in the reference's order, and
 * only constants fold: a texture-matrix column's products with the constant padding
 * components are computed here, in float, as the reference computes them per vertex, so the
 * bits are the reference's. A result nothing else reads is written straight into the output
 * instead of a scratch slot and a copy.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define MAX_OPS 32

enum { RF_NONE, RF_SLOT, RF_CONST, RF_LIN };
enum { B_POS, B_NRM, B_TEX };

typedef struct ref {
    int kind;
    int slot;      /* RF_SLOT */
    float c;       /* RF_CONST */
    int basis;     /* RF_LIN: sum_r lin[r] * basis_r + lin[4] over the components in dep */
    double lin[5];
    unsigned dep;  /* RF_LIN: bit r: the stages compute with basis component r (a product with
                      a zero coefficient still turns a NaN or infinite input into NaN) */
} ref;

typedef struct cc {
    const tg_plan *p;
    int exact;   /* only constants fold (the exact tier) */
    uint32_t k;  /* the texcoord size the program is for */
    tg_op ops[MAX_OPS];
    uint32_t nops;
    int tmp;     /* next free temporary slot */
    int err;
    int done;    /* the outputs are written (the legacy loop) */
    unsigned skip; /* V_*: camera-space values not computed here (the shared stages' or,
                      for the shared stages, the ones only one stage reads) */
    ref P[4], N[3], R[3], o[4];
} cc;

static ref slot_ref(int s)
{
    ref r = {RF_SLOT, s, 0.0f, 0, {0}, 0};
    return r;
}

static ref const_ref(float c)
{
    ref r = {RF_CONST, 0, c, 0, {0}, 0};
    return r;
}

static ref lin_ref(int basis, double a, double b, double c, double d, double e)
{
    ref r = {RF_LIN, 0, 0.0f, basis, {a, b, c, d, e}, 7u};
    return r;
}

/* Texcoord component c as a linear form (D3D PASSTHRU, GL without texgen). */
static ref tex_ref(int c)
{
    ref r = lin_ref(B_TEX, c == 0, c == 1, c == 2, c == 3, 0);
    r.dep = 1u << c;
    return r;
}

static tg_op *emit(cc *x, tg_opk kind)
{
    if (x->nops >= MAX_OPS) {
        x->err = 1;
        return &x->ops[0];
    }
    tg_op *o = &x->ops[x->nops++];
    memset(o, 0, sizeof *o);
    o->kind = (uint8_t)kind;
    return o;
}

static int new_tmp(cc *x)
{
    if (x->tmp >= TG_SL_COUNT) {
        x->err = 1;
        return TG_SL_TMP;
    }
    return x->tmp++;
}

static void src(tg_op *o, int s)
{
    o->slot[o->nsrc++] = (uint8_t)s;
}

static void dst(tg_op *o, int s)
{
    o->slot[o->nsrc + o->ndst++] = (uint8_t)s;
}

/* The input slots of a basis and their number. */
static uint32_t basis_slots(const cc *x, int b, int *s)
{
    if (b == B_TEX) {
        for (uint32_t c = 0; c < x->k; c++)
            s[c] = TG_SL_T0 + (int)c;
        return x->k;
    }
    int first = b == B_POS ? TG_SL_X : TG_SL_NX;
    for (int c = 0; c < 3; c++)
        s[c] = first + c;
    return 3;
}

/* Evaluates the linear references r[0..cnt) (all of basis b) into the slots d[] (one AFFINE
 * operation, columns in order; d[j] may be TG_SL_NONE). */
static void emit_lin(cc *x, const ref *r, const int *d, uint32_t cnt, int b)
{
    int all[4];
    uint32_t kb = basis_slots(x, b, all);
    unsigned seen = 0; /* columns written */
    for (uint32_t j0 = 0; j0 < cnt; j0++) {
        if (d[j0] == TG_SL_NONE || ((seen >> j0) & 1u))
            continue;
        /* one operation per set of components read: the columns that read the same ones */
        unsigned dep = r[j0].dep;
        int in[4];
        uint32_t k = 0;
        for (uint32_t q = 0; q < kb; q++)
            if ((dep >> q) & 1u)
                in[k++] = all[q];
        if (k == 0 || (k == 4 && r[j0].lin[4] != 0.0)) {
            /* no input (a constant) or four of them and a constant: not expected from the
             * stages; the plan keeps the block path */
            x->err = 1;
            return;
        }
        tg_op *o = emit(x, TG_OP_AFFINE);
        o->k = (uint8_t)k;
        for (uint32_t q = 0; q < k; q++)
            src(o, in[q]);
        for (uint32_t j = 0; j < cnt; j++) {
            if (d[j] == TG_SL_NONE || r[j].dep != dep || ((seen >> j) & 1u)) {
                if (j < cnt)
                    dst(o, TG_SL_NONE);
                continue;
            }
            seen |= 1u << j;
            uint32_t q2 = 0;
            for (uint32_t q = 0; q < kb; q++)
                if ((dep >> q) & 1u)
                    o->m[4 * q2++ + j] = (float)r[j].lin[q];
            o->clo[j] = 0.0f;
            o->chi[j] = (float)r[j].lin[4];
            dst(o, d[j]);
        }
        while (o->ndst > 0 && o->slot[o->nsrc + o->ndst - 1] == TG_SL_NONE)
            o->ndst--;
    }
}

/* A linear form that is one input component as it is (coefficient 1, nothing added): that
 * input's slot, copied bit for bit (-0 stays -0). */
static void plain_inputs(cc *x, ref *r, uint32_t cnt)
{
    for (uint32_t j = 0; j < cnt; j++) {
        if (r[j].kind != RF_LIN || r[j].lin[4] != 0.0)
            continue;
        int in[4];
        uint32_t kb = basis_slots(x, r[j].basis, in);
        for (uint32_t q = 0; q < kb; q++)
            if (r[j].dep == 1u << q && r[j].lin[q] == 1.0) {
                int others = 0;
                for (uint32_t e = 0; e < 4; e++)
                    others |= e != q && r[j].lin[e] != 0.0;
                if (!others)
                    r[j] = slot_ref(in[q]);
            }
    }
}

/* Makes a slot of each of r[0..cnt): linear forms are evaluated (one operation per basis),
 * constants filled into temporaries. */
static void materialize(cc *x, ref *r, uint32_t cnt)
{
    plain_inputs(x, r, cnt);
    for (int b = B_POS; b <= B_TEX; b++) {
        ref lr[4];
        int d[4];
        uint32_t nl = 0;
        int at[4];
        for (uint32_t j = 0; j < cnt; j++)
            if (r[j].kind == RF_LIN && r[j].basis == b) {
                lr[nl] = r[j], at[nl] = (int)j, d[nl] = new_tmp(x), nl++;
            }
        if (!nl)
            continue;
        emit_lin(x, lr, d, nl, b);
        for (uint32_t q = 0; q < nl; q++)
            r[at[q]] = slot_ref(d[q]);
    }
    tg_op *f = NULL;
    for (uint32_t j = 0; j < cnt; j++)
        if (r[j].kind == RF_CONST) {
            if (!f || f->ndst == 4)
                f = emit(x, TG_OP_FILL);
            int t = new_tmp(x);
            f->chi[f->ndst] = r[j].c;
            dst(f, t);
            r[j] = slot_ref(t);
        } else if (r[j].kind == RF_NONE) {
            x->err = 1;
        }
}

/* P or N as the transform stage left it (fast and approx: its linear form) into its fixed
 * slots, by the transform's own operation. */
static void materialize_pn(cc *x, int pn)
{
    ref *r = pn ? x->N : x->P;
    if (r[0].kind != RF_LIN)
        return;
    tg_op *o = emit(x, pn ? TG_OP_NRM : TG_OP_POS);
    if (pn)
        memcpy(o->m, x->p->nm[0], 9 * sizeof(float));
    else
        memcpy(o->m, x->p->wv[0], sizeof o->m);
    int first = pn ? TG_SL_NX : TG_SL_X, fixed = pn ? TG_SL_CX : TG_SL_PX;
    for (int c = 0; c < 3; c++)
        src(o, first + c);
    for (int c = 0; c < (pn ? 3 : 4); c++)
        dst(o, fixed + c), r[c] = slot_ref(fixed + c);
    if (!pn)
        o->k = 4;
}

/* The stage after s in the list, or TG_ST_COUNT_. */
static tg_stage next_stage(const tg_plan *p, uint32_t s)
{
    return s + 1 < p->nstages ? p->stages[s + 1] : TG_ST_COUNT_;
}

static int plan_has(const tg_plan *p, tg_stage st)
{
    for (uint32_t s = 0; s < p->nstages; s++)
        if (p->stages[s] == st)
            return 1;
    return 0;
}

static int reads_pw(const tg_plan *p)
{
    for (uint32_t i = 0; p->nout > 1 && i < p->nout; i++)
        if (reads_pw(p->sub[i]))
            return 1;
    if (plan_has(p, TG_ST_GL_COORDS))
        for (int c = 0; c < 4; c++)
            if (p->gl_mode[c] == TG_GL_EYE_LINEAR)
                return 1;
    return 0;
}

/* The texture matrix (or any 4x4 column transform, columns c < cols) of o[0..4). */
static void texmat(cc *x, const float *m, uint32_t cols, ref *o)
{
    ref out[4];
    /* fast and approx: a chain of linear forms of one basis (and constants) stays one */
    int basis = -1, linear = !x->exact;
    for (int r = 0; r < 4 && linear; r++) {
        if (o[r].kind == RF_CONST)
            continue;
        if (o[r].kind != RF_LIN || (basis >= 0 && o[r].basis != basis))
            linear = 0;
        basis = o[r].kind == RF_LIN ? o[r].basis : basis;
    }
    if (linear && basis >= 0) {
        for (uint32_t c = 0; c < 4; c++) {
            if (c >= cols) {
                out[c] = const_ref(0.0f);
                continue;
            }
            out[c] = lin_ref(basis, 0, 0, 0, 0, 0);
            out[c].dep = 0;
            for (int r = 0; r < 4; r++) {
                double t = (double)m[4 * r + c];
                if (o[r].kind == RF_CONST) {
                    out[c].lin[4] += (double)o[r].c * t;
                } else {
                    for (int q = 0; q < 5; q++)
                        out[c].lin[q] += o[r].lin[q] * t;
                    out[c].dep |= o[r].dep;
                }
            }
        }
        memcpy(o, out, sizeof out);
        return;
    }
    /* leading slots, trailing constants: a constant before a slot becomes a slot */
    uint32_t k = 4;
    while (k > 0 && o[k - 1].kind == RF_CONST)
        k--;
    ref in[4];
    memcpy(in, o, sizeof in);
    materialize(x, in, k);
    if (k == 0) { /* every input constant: the reference's expression, in float */
        for (uint32_t c = 0; c < 4; c++) {
            if (c >= cols) {
                out[c] = const_ref(0.0f);
                continue;
            }
            float lo = (in[0].c * m[c]) + (in[1].c * m[4 + c]);
            float hi = (in[2].c * m[8 + c]) + (in[3].c * m[12 + c]);
            out[c] = const_ref(lo + hi);
        }
        memcpy(o, out, sizeof out);
        return;
    }
    tg_op *op = emit(x, TG_OP_AFFINE);
    op->k = (uint8_t)k;
    for (uint32_t r = 0; r < k; r++)
        src(op, in[r].slot);
    memcpy(op->m, m, sizeof op->m);
    for (uint32_t c = 0; c < 4; c++) {
        if (c >= cols) {
            out[c] = const_ref(0.0f);
            continue;
        }
        /* the constant leaves: (v2 m2 + c3 m3), (c2 m2 + c3 m3), (v0 m0 + c1 m1) */
        if (k == 3)
            op->chi[c] = in[3].c * m[12 + c];
        else if (k <= 2)
            op->chi[c] = (in[2].c * m[8 + c]) + (in[3].c * m[12 + c]);
        if (k == 1)
            op->clo[c] = in[1].c * m[4 + c];
        int t = new_tmp(x);
        while (op->ndst < c)
            dst(op, TG_SL_NONE);
        dst(op, t);
        out[c] = slot_ref(t);
    }
    memcpy(o, out, sizeof out);
}

/* GL per-coordinate texgen into o. */
static void gl_coords(cc *x)
{
    const tg_plan *p = x->p;
    int nobj = 0, neye = 0;
    for (int c = 0; c < 4; c++) {
        switch (p->gl_mode[c]) {
        case TG_GL_NONE:
            x->o[c] = c < (int)x->k ? (x->exact ? slot_ref(TG_SL_T0 + c)
                                                : tex_ref(c))
                                    : const_ref(tg_tex_pad(p, x->k, (uint32_t)c));
            break;
        case TG_GL_OBJECT_LINEAR:
            nobj++;
            break;
        case TG_GL_EYE_LINEAR:
            neye++;
            break;
        case TG_GL_NORMAL_MAP:
            x->o[c] = x->N[c < 3 ? c : 2]; /* (as the stage: Q reads z) */
            break;
        case TG_GL_REFLECTION_MAP:
            x->o[c] = x->R[c < 3 ? c : 2];
            break;
        default: /* SPHERE_MAP: the sphere stage's */
            break;
        }
    }
    if (!x->exact) {
        /* planes over (x, y, z, 1); eye-linear through P's linear form when it has one */
        int plin = x->P[0].kind == RF_LIN;
        for (int c = 0; c < 4; c++) {
            const float *pl = p->planes[c];
            if (p->gl_mode[c] == TG_GL_OBJECT_LINEAR) {
                x->o[c] = lin_ref(B_POS, (double)pl[0], (double)pl[1], (double)pl[2], 0,
                                  (double)pl[3]);
            } else if (p->gl_mode[c] == TG_GL_EYE_LINEAR && plin) {
                ref r = lin_ref(B_POS, 0, 0, 0, 0, 0);
                for (int q = 0; q < 4; q++)
                    for (int e = 0; e < 5; e++)
                        r.lin[e] += x->P[q].lin[e] * (double)pl[q];
                x->o[c] = r;
            }
        }
        if (plin)
            neye = 0;
        nobj = 0;
    }
    if (nobj) { /* ((x p0 + y p1) + (z p2 + 1 p3)): plane4's order */
        tg_op *op = emit(x, TG_OP_AFFINE);
        op->k = 3;
        src(op, TG_SL_X), src(op, TG_SL_Y), src(op, TG_SL_Z);
        for (int c = 0; c < 4; c++) {
            const float *pl = p->planes[c];
            if (p->gl_mode[c] != TG_GL_OBJECT_LINEAR) {
                dst(op, TG_SL_NONE);
                continue;
            }
            for (int r = 0; r < 3; r++)
                op->m[4 * r + c] = pl[r];
            op->chi[c] = 1.0f * pl[3];
            int t = new_tmp(x);
            dst(op, t);
            x->o[c] = slot_ref(t);
        }
    }
    if (neye) { /* ((px p0 + py p1) + (pz p2 + pw p3)) */
        materialize_pn(x, 0);
        tg_op *op = emit(x, TG_OP_AFFINE);
        op->k = 4;
        for (int r = 0; r < 4; r++)
            src(op, x->P[r].slot);
        for (int c = 0; c < 4; c++) {
            const float *pl = p->planes[c];
            if (p->gl_mode[c] != TG_GL_EYE_LINEAR) {
                dst(op, TG_SL_NONE);
                continue;
            }
            for (int r = 0; r < 4; r++)
                op->m[4 * r + c] = pl[r];
            int t = new_tmp(x);
            dst(op, t);
            x->o[c] = slot_ref(t);
        }
    }
}

/* The camera-space values: P, N and R, and the stages that compute each. */
enum { V_P = 1, V_N = 2, V_R = 4 };
static unsigned value_of(tg_stage st)
{
    switch (st) {
    case TG_ST_POSITION:
    case TG_ST_BLEND_POSITION:
    case TG_ST_DIVIDE_W: return V_P;
    case TG_ST_NORMAL:
    case TG_ST_BLEND_NORMAL:
    case TG_ST_NORMALIZE:
    case TG_ST_RESCALE: return V_N;
    case TG_ST_EYE:
    case TG_ST_REFLECT:
    case TG_ST_REFLECT_MINUS_Z:
    case TG_ST_REFLECT_DOC: return V_R;
    default: return 0;
    }
}

/* The stages of p into x; those of a value in x->skip are not compiled (another program
 * leaves that value in its fixed slots). */
static void compile_stages(cc *x)
{
    const tg_plan *p = x->p;
    for (uint32_t s = 0; s < p->nstages && !x->err; s++) {
        tg_stage st = p->stages[s];
        if (value_of(st) & x->skip)
            continue;
        tg_stage nx = next_stage(p, s);
        tg_op *o;
        switch (st) {
        case TG_ST_POSITION:
            if (!x->exact && nx != TG_ST_DIVIDE_W) {
                const float *m = p->wv[0];
                for (int c = 0; c < 4; c++)
                    x->P[c] = lin_ref(B_POS, (double)m[c], (double)m[4 + c], (double)m[8 + c],
                                      0, (double)m[12 + c]);
                break;
            }
            o = emit(x, TG_OP_POS);
            memcpy(o->m, p->wv[0], sizeof o->m);
            src(o, TG_SL_X), src(o, TG_SL_Y), src(o, TG_SL_Z);
            for (int c = 0; c < 4; c++)
                dst(o, TG_SL_PX + c), x->P[c] = slot_ref(TG_SL_PX + c);
            o->k = 4;
            if (nx == TG_ST_DIVIDE_W)
                o->flags |= TG_OPF_DIVW, s++;
            else if (!reads_pw(p))
                o->ndst = 3, o->k = 3, x->P[3] = slot_ref(TG_SL_PW); /* (w is read by nothing) */
            break;
        case TG_ST_BLEND_POSITION:
            o = emit(x, TG_OP_BLENDPOS);
            o->k = (uint8_t)p->nweights;
            o->mats = &p->wv[0][0];
            src(o, TG_SL_X), src(o, TG_SL_Y), src(o, TG_SL_Z);
            for (uint32_t q = 0; q < p->nweights; q++)
                src(o, TG_SL_W0 + (int)q);
            for (int c = 0; c < 4; c++)
                dst(o, TG_SL_PX + c), x->P[c] = slot_ref(TG_SL_PX + c);
            if (nx == TG_ST_DIVIDE_W)
                o->flags |= TG_OPF_DIVW, s++;
            break;
        case TG_ST_NORMAL:
        case TG_ST_BLEND_NORMAL:
            if (st == TG_ST_NORMAL && !x->exact && nx != TG_ST_NORMALIZE && nx != TG_ST_RESCALE) {
                const float *m = p->nm[0];
                for (int c = 0; c < 3; c++)
                    x->N[c] = lin_ref(B_NRM, (double)m[c], (double)m[3 + c], (double)m[6 + c],
                                      0, 0);
                break;
            }
            o = emit(x, st == TG_ST_NORMAL ? TG_OP_NRM : TG_OP_BLENDNRM);
            if (st == TG_ST_NORMAL)
                memcpy(o->m, p->nm[0], 9 * sizeof(float));
            o->k = (uint8_t)p->nweights;
            o->mats = &p->nm[0][0];
            src(o, TG_SL_NX), src(o, TG_SL_NY), src(o, TG_SL_NZ);
            if (st == TG_ST_BLEND_NORMAL)
                for (uint32_t q = 0; q < p->nweights; q++)
                    src(o, TG_SL_W0 + (int)q);
            for (int c = 0; c < 3; c++)
                dst(o, TG_SL_CX + c), x->N[c] = slot_ref(TG_SL_CX + c);
            if (nx == TG_ST_NORMALIZE)
                o->flags |= TG_OPF_NORMALIZE, s++;
            else if (nx == TG_ST_RESCALE)
                o->flags |= TG_OPF_RESCALE, o->f = p->rescale, s++;
            break;
        case TG_ST_EYE: /* with REFLECT */
            if (nx != TG_ST_REFLECT)
                x->err = 1;
            break;
        case TG_ST_REFLECT:
            materialize_pn(x, 0), materialize_pn(x, 1);
            o = emit(x, TG_OP_REFL);
            for (int c = 0; c < 3; c++)
                src(o, x->P[c].slot);
            for (int c = 0; c < 3; c++)
                src(o, x->N[c].slot);
            for (int c = 0; c < 3; c++)
                dst(o, TG_SL_RX + c), x->R[c] = slot_ref(TG_SL_RX + c);
            break;
        case TG_ST_REFLECT_MINUS_Z:
        case TG_ST_REFLECT_DOC:
            materialize_pn(x, 1);
            o = emit(x, TG_OP_REFLMZ);
            o->flags = st == TG_ST_REFLECT_DOC ? TG_OPF_DOC : 0;
            for (int c = 0; c < 3; c++)
                src(o, x->N[c].slot);
            for (int c = 0; c < 3; c++)
                dst(o, TG_SL_RX + c), x->R[c] = slot_ref(TG_SL_RX + c);
            break;
        case TG_ST_SPHERE_GL:
        case TG_ST_SPHERE_LH:
        case TG_ST_SPHERE_GL_LOCAL:
        case TG_ST_SPHERE_LH_LOCAL: {
            int local = st == TG_ST_SPHERE_GL_LOCAL || st == TG_ST_SPHERE_LH_LOCAL;
            if (local) {
                materialize_pn(x, 0), materialize_pn(x, 1);
            } else {
                materialize(x, x->R, 3);
            }
            o = emit(x, local ? TG_OP_SPHLOCAL : TG_OP_SPHERE);
            o->f = st == TG_ST_SPHERE_GL || st == TG_ST_SPHERE_GL_LOCAL ? 1.0f : -1.0f;
            for (int c = 0; c < 3; c++)
                src(o, local ? x->P[c].slot : x->R[c].slot);
            for (int c = 0; c < 3 && local; c++)
                src(o, x->N[c].slot);
            int u = new_tmp(x), v = new_tmp(x);
            dst(o, u), dst(o, v);
            x->o[0] = slot_ref(u), x->o[1] = slot_ref(v);
            x->o[2] = const_ref(p->sphere_zw[0]), x->o[3] = const_ref(p->sphere_zw[1]);
            break;
        }
        case TG_ST_SRC_TEX:
            for (uint32_t c = 0; c < 4; c++)
                x->o[c] = c < x->k ? (x->exact ? slot_ref(TG_SL_T0 + (int)c)
                                              : tex_ref((int)c))
                                   : const_ref(tg_tex_pad(p, x->k, c));
            break;
        case TG_ST_SRC_NORMAL:
        case TG_ST_SRC_POSITION:
        case TG_ST_SRC_REFLECT: {
            const ref *v = st == TG_ST_SRC_NORMAL ? x->N : st == TG_ST_SRC_POSITION ? x->P : x->R;
            for (int c = 0; c < 3; c++)
                x->o[c] = v[c];
            x->o[3] = const_ref(p->src_w);
            break;
        }
        case TG_ST_SDK:
            o = emit(x, TG_OP_SDK);
            memcpy(o->m, p->sdk_half, sizeof p->sdk_half);
            src(o, TG_SL_NX), src(o, TG_SL_NY), src(o, TG_SL_NZ);
            {
                int u = new_tmp(x), v = new_tmp(x);
                dst(o, u), dst(o, v);
                x->o[0] = slot_ref(u), x->o[1] = slot_ref(v);
            }
            x->o[2] = const_ref(0.0f), x->o[3] = const_ref(1.0f);
            break;
        case TG_ST_SDK_LEGACY:
            o = emit(x, TG_OP_SDK_LEGACY);
            memcpy(o->m, p->wv[0], 12 * sizeof(float));
            src(o, TG_SL_NX), src(o, TG_SL_NY), src(o, TG_SL_NZ);
            for (int c = 0; c < 4; c++)
                dst(o, TG_SL_OUT0 + c);
            x->done = 1;
            break;
        case TG_ST_GL_COORDS:
            gl_coords(x);
            break;
        case TG_ST_TEXMAT:
            texmat(x, p->tex, p->tex_outputs, x->o);
            break;
        case TG_ST_PROJECT: {
            uint32_t q = p->project_count;
            if (p->project_keep) {
                x->o[3] = x->o[q - 1];
                break;
            }
            materialize(x, x->o, q);
            o = emit(x, TG_OP_PROJECT);
            o->k = (uint8_t)q;
            for (uint32_t c = 0; c < q; c++)
                src(o, x->o[c].slot);
            for (uint32_t c = 0; c + 1 < q; c++) {
                int t = new_tmp(x);
                dst(o, t);
                x->o[c] = slot_ref(t);
            }
            x->o[q - 1] = const_ref(1.0f);
            x->o[3] = const_ref(1.0f);
            break;
        }
        default:
            x->err = 1; /* (DIVIDE_W, NORMALIZE, RESCALE are taken with their transform) */
            break;
        }
    }
}

/* Does any operation from op `from` on, or any output reference but o[c], read slot s? */
static int slot_read(const cc *x, int s, uint32_t c)
{
    for (uint32_t i = 0; i < x->nops; i++)
        for (uint32_t j = 0; j < x->ops[i].nsrc; j++)
            if (x->ops[i].slot[j] == s)
                return 1;
    for (uint32_t q = 0; q < 4; q++)
        if (q != c && x->o[q].kind == RF_SLOT && x->o[q].slot == s)
            return 1;
    return 0;
}

/* The output phase: o[c] into OUT_c. */
static void store_outputs(cc *x, int retarget)
{
    if (x->done)
        return;
    plain_inputs(x, x->o, 4);
    /* linear forms: one operation per basis, straight into the outputs */
    for (int b = B_POS; b <= B_TEX; b++) {
        ref lr[4];
        int d[4];
        uint32_t nl = 0;
        for (uint32_t c = 0; c < 4; c++) {
            if (x->o[c].kind == RF_LIN && x->o[c].basis == b) {
                while (nl < c) /* (columns in output order; gaps write nothing) */
                    lr[nl] = lin_ref(b, 0, 0, 0, 0, 0), d[nl++] = TG_SL_NONE;
                lr[nl] = x->o[c], d[nl++] = TG_SL_OUT0 + (int)c;
            }
        }
        if (nl)
            emit_lin(x, lr, d, nl, b);
    }
    tg_op *copy = NULL, *fill = NULL;
    for (uint32_t c = 0; c < 4; c++) {
        ref *r = &x->o[c];
        if (r->kind == RF_CONST) {
            if (!fill)
                fill = emit(x, TG_OP_FILL);
            fill->chi[fill->ndst] = r->c;
            dst(fill, TG_SL_OUT0 + (int)c);
        } else if (r->kind == RF_SLOT) {
            int s = r->slot;
            int moved = 0;
            if (retarget && s >= TG_SL_SCRATCH && !slot_read(x, s, c))
                for (uint32_t i = x->nops; i-- > 0 && !moved;) {
                    tg_op *o = &x->ops[i];
                    for (uint32_t j = 0; j < o->ndst; j++)
                        if (o->slot[o->nsrc + j] == s) {
                            o->slot[o->nsrc + j] = (uint8_t)(TG_SL_OUT0 + c);
                            moved = 1;
                            break;
                        }
                }
            if (!moved) {
                if (!copy || copy->nsrc == 4)
                    copy = emit(x, TG_OP_COPY);
                /* COPY: src j -> dst j: sources first, so shift the destinations */
                uint8_t d[4];
                for (uint32_t j = 0; j < copy->ndst; j++)
                    d[j] = copy->slot[copy->nsrc + j];
                copy->slot[copy->nsrc++] = (uint8_t)s;
                for (uint32_t j = 0; j < copy->ndst; j++)
                    copy->slot[copy->nsrc + j] = d[j];
                dst(copy, TG_SL_OUT0 + (int)c);
            }
        } else if (r->kind == RF_LIN) {
            /* written above */
        } else {
            x->err = 1;
        }
    }
}

/* Operations that read slot s. */
static int reads(const cc *x, int s)
{
    int n = 0;
    for (uint32_t i = 0; i < x->nops; i++)
        for (uint32_t j = 0; j < x->ops[i].nsrc; j++)
            n += x->ops[i].slot[j] == s;
    return n;
}

static void drop_op(cc *x, uint32_t i)
{
    memmove(&x->ops[i], &x->ops[i + 1], (x->nops - i - 1) * sizeof(tg_op));
    x->nops--;
}

static int dst_of(const tg_op *o, uint32_t j)
{
    return o->slot[o->nsrc + j];
}

/* Does op a write slots s[0..n) as its first n destinations, read by no one else than one
 * operation? */
static int private_dsts(const cc *x, const tg_op *a, const uint8_t *s, uint32_t n)
{
    if (a->ndst < n)
        return 0;
    for (uint32_t j = 0; j < n; j++)
        if (dst_of(a, j) != s[j] || s[j] < TG_SL_SCRATCH || s[j] >= TG_SL_COUNT ||
            reads(x, s[j]) != 1)
            return 0;
    return 1;
}

/* Chains that keep their values in registers: POS + NRM + REFL into CAMREFL, NRM + REFLMZ
 * into NRM, and a 3-vector result read only by an AFFINE of k = 3 into that result's
 * epilogue. The same per-vector bodies in the same order: the same bits. */
static void fuse(cc *x, int front)
{
    for (uint32_t i = 0; !front && i + 2 < x->nops; i++) {
        if (x->ops[i].kind == TG_OP_NRM && x->ops[i + 1].kind == TG_OP_POS) {
            /* (the fast tier evaluates P where REFL reads it: after N) */
            tg_op t = x->ops[i];
            x->ops[i] = x->ops[i + 1], x->ops[i + 1] = t;
        }
        tg_op *a = &x->ops[i], *b = &x->ops[i + 1], *c = &x->ops[i + 2];
        if (a->kind != TG_OP_POS || a->flags || b->kind != TG_OP_NRM ||
            (b->flags & ~(TG_OPF_NORMALIZE | TG_OPF_RESCALE)) || c->kind != TG_OP_REFL ||
            !private_dsts(x, a, c->slot, 3) || !private_dsts(x, b, c->slot + 3, 3) ||
            (a->ndst == 4 && reads(x, dst_of(a, 3))))
            continue;
        tg_op m = *c;
        m.kind = TG_OP_CAMREFL;
        memcpy(m.m, a->m, sizeof m.m);
        memcpy(m.m2, b->m, sizeof m.m2);
        m.flags = b->flags, m.f = b->f;
        memcpy(m.slot, a->slot, 3), memcpy(m.slot + 3, b->slot, 3);
        m.nsrc = 6;
        for (uint32_t j = 0; j < c->ndst; j++)
            m.slot[6 + j] = c->slot[c->nsrc + j];
        *a = m;
        drop_op(x, i + 1), drop_op(x, i + 1);
    }
    for (uint32_t i = 0; !front && i + 1 < x->nops; i++) {
        tg_op *a = &x->ops[i], *b = &x->ops[i + 1];
        if ((a->kind != TG_OP_NRM && a->kind != TG_OP_BLENDNRM) || b->kind != TG_OP_REFLMZ ||
            (a->flags & ~(TG_OPF_NORMALIZE | TG_OPF_RESCALE)) || !private_dsts(x, a, b->slot, 3))
            continue;
        a->flags |= TG_OPF_REFLMZ | (b->flags & TG_OPF_DOC);
        a->ndst = b->ndst;
        for (uint32_t j = 0; j < b->ndst; j++)
            a->slot[a->nsrc + j] = b->slot[b->nsrc + j];
        drop_op(x, i + 1);
    }
    for (uint32_t i = 0; !front && i < x->nops; i++) {
        tg_op *a = &x->ops[i];
        if (a->kind == TG_OP_POS && a->k == 4 && !a->flags && !(a->flags & TG_OPF_POST))
            for (uint32_t k = i + 1; k < x->nops; k++) {
                tg_op *b = &x->ops[k];
                if (b->kind != TG_OP_AFFINE || b->k != 4 || !private_dsts(x, a, b->slot, 4))
                    continue;
                a->flags |= TG_OPF_POST;
                a->pcols = b->ndst;
                memcpy(a->pm, b->m, sizeof a->pm);
                a->ndst = b->ndst;
                for (uint32_t j = 0; j < b->ndst; j++)
                    a->slot[a->nsrc + j] = b->slot[b->nsrc + j];
                drop_op(x, k);
                break;
            }
        int three = (a->kind == TG_OP_POS && a->k == 3 && !a->flags) ||
                    a->kind == TG_OP_NRM || a->kind == TG_OP_BLENDNRM ||
                    a->kind == TG_OP_REFL || a->kind == TG_OP_REFLMZ ||
                    a->kind == TG_OP_CAMREFL;
        if (!three || (a->flags & TG_OPF_POST))
            continue;
        for (uint32_t k = i + 1; k < x->nops; k++) {
            tg_op *b = &x->ops[k];
            if (b->kind != TG_OP_AFFINE || b->k != 3 || !private_dsts(x, a, b->slot, 3))
                continue;
            a->flags |= TG_OPF_POST;
            a->pcols = b->ndst;
            memcpy(a->pm, b->m, sizeof a->pm);
            memcpy(a->pchi, b->chi, sizeof a->pchi);
            a->ndst = b->ndst;
            for (uint32_t j = 0; j < b->ndst; j++)
                a->slot[a->nsrc + j] = b->slot[b->nsrc + j];
            drop_op(x, k);
            break;
        }
    }
}

static tg_prog *finish(cc *x, int set, int front)
{
    if (x->err)
        return NULL;
    fuse(x, front);
    tg_prog *g = malloc(sizeof *g + x->nops * sizeof(tg_op));
    if (!g)
        return NULL;
    g->set = set;
    g->nops = x->nops;
    g->scratch = 0;
    for (uint32_t i = 0; i < x->nops; i++) {
        const tg_op *o = &x->ops[i];
        for (uint32_t j = 0; j < o->nsrc; j++)
            g->scratch |= o->slot[j] >= TG_SL_SCRATCH && o->slot[j] < TG_SL_COUNT;
    }
    memcpy(g->ops, x->ops, x->nops * sizeof(tg_op));
    /* run over the whole range (nothing read back): a scratch result nobody reads (the
     * w of a position that is divided) is not written either */
    for (uint32_t i = 0; i < g->nops && !g->scratch && !front; i++) {
        tg_op *o = &g->ops[i];
        for (uint32_t j = o->nsrc; j < (uint32_t)o->nsrc + o->ndst; j++)
            if (o->slot[j] >= TG_SL_SCRATCH && o->slot[j] < TG_SL_COUNT)
                o->slot[j] = TG_SL_NONE;
    }
    return g;
}

static void cc_init(cc *x, const tg_plan *p, uint32_t k)
{
    memset(x, 0, sizeof *x);
    x->p = p;
    x->exact = p->tier == TG_TIER_EXACT;
    x->k = k;
    x->tmp = TG_SL_TMP;
    for (int c = 0; c < 4; c++)
        x->P[c] = slot_ref(TG_SL_PX + c), x->o[c].kind = RF_NONE;
    for (int c = 0; c < 3; c++)
        x->N[c] = slot_ref(TG_SL_CX + c), x->R[c] = slot_ref(TG_SL_RX + c);
}

static tg_prog *compile_into(cc *xp, const tg_plan *p, unsigned skip, uint32_t k, int front,
                             int *nomem);

/* The program of p's stages but those of the values in skip, for texcoord size k; front:
 * the shared stages of several (values left in their fixed slots, no output). */
static tg_prog *compile_one(const tg_plan *p, unsigned skip, uint32_t k, int front, int *nomem)
{
    cc *xp = malloc(sizeof *xp); /* (8 KiB: off the stack of tg_plan_create) */
    if (!xp) {
        *nomem = 1;
        return NULL;
    }
    tg_prog *g = compile_into(xp, p, skip, k, front, nomem);
    free(xp);
    return g;
}

static tg_prog *compile_into(cc *xp, const tg_plan *p, unsigned skip, uint32_t k, int front,
                             int *nomem)
{
#define x (*xp)
    cc_init(&x, p, k);
    x.skip = skip;
    if (front)
        x.exact = 1; /* P, N, R in their slots for every stage's tail */
    if (!front && !skip && p->fused != TG_FUSED_NONE && p->fused != TG_FUSED_PIPE &&
        !(p->sphere_fused_gl_tex && k > 2)) {
        tg_op *o = emit(&x, TG_OP_FUSED);
        o->k = (uint8_t)p->fused;
        return finish(&x, p->tex_set, 0);
    }
    compile_stages(&x);
    if (front) {
        /* (exact: the values are in their slots already) */
    } else {
        store_outputs(&x, 1);
    }
    if (x.err)
        return NULL;
    tg_prog *g = finish(&x, p->tex_set, front);
    if (!g)
        *nomem = 1;
    return g;
#undef x
}

void tg_prog_free(tg_plan *p)
{
    for (int k = 0; k < 5; k++) {
        int dup = 0;
        for (int j = 0; j < k; j++)
            dup |= p->prog[j] == p->prog[k];
        if (!dup)
            free(p->prog[k]);
    }
    memset(p->prog, 0, sizeof p->prog);
    free(p->front);
    p->front = NULL;
}

/* prog[0..4] of a plan, the stages of the values in skip left out. */
static tg_status compile_sizes(tg_plan *p, unsigned skip)
{
    int nomem = 0;
    if (!(p->needs & TG_NEED_TEX)) {
        tg_prog *g = compile_one(p, skip, 0, 0, &nomem);
        for (int k = 0; k < 5; k++)
            p->prog[k] = g;
    } else {
        for (uint32_t k = 0; k < 5; k++)
            p->prog[k] = compile_one(p, skip, k, 0, &nomem);
    }
    for (int k = 0; k < 5; k++)
        if (!p->prog[k]) { /* every size or none */
            tg_prog_free(p);
            break;
        }
    return nomem ? TG_ERR_NOMEM : TG_OK;
}

static int engine_runs(const tg_plan *p)
{
    return !p->general && !p->indexed && p->tier != TG_TIER_PRECISE;
}

/* Maps the scratch slots of g onto physical arrays TG_SL_SCRATCH + [0, nphys), by liveness:
 * a slot takes the lowest array free from its first write on and keeps it up to the
 * operation after its last read (an operation never writes an array it reads: no operation
 * works in place). The arrays in `reserved` (the shared program's results, which every
 * stage's program reads) stay taken; in[] maps those slots to their arrays. Returns the
 * arrays used, reserved ones included. */
static uint32_t alloc_scratch(tg_prog *g, uint32_t reserved, uint8_t *map, int liveout)
{
    int last[TG_SL_COUNT];
    for (int v = 0; v < TG_SL_COUNT; v++)
        last[v] = -1;
    for (uint32_t i = 0; i < g->nops; i++) {
        const tg_op *o = &g->ops[i];
        for (uint32_t j = 0; j < o->nsrc; j++)
            last[o->slot[j]] = (int)i;
        for (uint32_t j = o->nsrc; liveout && j < (uint32_t)o->nsrc + o->ndst; j++)
            if (o->slot[j] < TG_SL_COUNT)
                last[o->slot[j]] = (int)g->nops; /* (the shared results: read after it) */
    }
    uint32_t busy = reserved, used = reserved;
    uint8_t holder[32];
    memset(holder, 0xff, sizeof holder);
    for (uint32_t i = 0; i < g->nops; i++) {
        tg_op *o = &g->ops[i];
        /* arrays whose last read was before this operation are free again */
        for (uint32_t a = 0; a < 32; a++)
            if (holder[a] != 0xff && last[holder[a]] < (int)i && !((reserved >> a) & 1u))
                busy &= ~(1u << a), holder[a] = 0xff;
        for (uint32_t j = 0; j < o->nsrc; j++)
            if (o->slot[j] >= TG_SL_SCRATCH && o->slot[j] < TG_SL_COUNT) {
                if (map[o->slot[j]] == 0xff) /* (read before any write: not made by the
                                                   compiler; the plan keeps the block path) */
                    return UINT32_MAX;
                o->slot[j] = (uint8_t)(TG_SL_SCRATCH + map[o->slot[j]]);
            }
        for (uint32_t j = o->nsrc; j < (uint32_t)o->nsrc + o->ndst; j++) {
            uint32_t v = o->slot[j];
            if (v < TG_SL_SCRATCH || v >= TG_SL_COUNT)
                continue;
            if (map[v] == 0xff) {
                uint32_t a = 0;
                while ((busy >> a) & 1u)
                    a++;
                map[v] = (uint8_t)a, busy |= 1u << a, used |= 1u << a;
                holder[a] = (uint8_t)v;
            }
            o->slot[j] = (uint8_t)(TG_SL_SCRATCH + map[v]);
        }
    }
    uint32_t n = 0;
    while (used >> n)
        n++;
    return n;
}

/* The scratch of a plan's programs: one-stage plans each program on its own; several stages
 * the shared program's results first, reserved, then each stage's temporaries above them. */
static void alloc_plan(tg_plan *p)
{
    if (p->nout <= 1) {
        for (int k = 0; k < 5; k++) {
            int dup = 0;
            for (int j = 0; j < k; j++)
                dup |= p->prog[j] == p->prog[k];
            if (p->prog[k] && !dup) {
                uint8_t map[TG_SL_COUNT];
                memset(map, 0xff, sizeof map);
                p->prog[k]->nphys = alloc_scratch(p->prog[k], 0, map, 0);
                if (p->prog[k]->nphys == UINT32_MAX) {
                    tg_prog_free(p);
                    return;
                }
            }
        }
        return;
    }
    uint8_t fmap[TG_SL_COUNT];
    memset(fmap, 0xff, sizeof fmap);
    uint32_t nf = alloc_scratch(p->front, 0, fmap, 1);
    if (nf == UINT32_MAX) {
        free(p->front);
        p->front = NULL;
        return;
    }
    uint32_t reserved = nf ? (1u << nf) - 1u : 0u;
    p->front->nphys = nf;
    for (uint32_t i = 0; i < p->nout; i++) {
        tg_plan *qs[6] = {p->sub[i]};
        uint32_t nq = 1;
        for (int v = 0; v < 5 && p->sub[i]->kvar[0]; v++)
            qs[nq++] = p->sub[i]->kvar[v];
        for (uint32_t t = 0; t < nq; t++)
            for (int k = 0; k < 5; k++) {
                tg_prog *g = qs[t]->prog[k];
                int dup = 0;
                for (int j = 0; j < k; j++)
                    dup |= qs[t]->prog[j] == g;
                if (!g || dup)
                    continue;
                uint8_t map[TG_SL_COUNT];
                memcpy(map, fmap, sizeof map); /* the shared results where the front put them */
                g->nphys = alloc_scratch(g, reserved, map, 0);
                if (g->nphys == UINT32_MAX) {
                    free(p->front); /* (several stages: the block path) */
                    p->front = NULL;
                    return;
                }
            }
    }
}

static void explain_prog(tg_plan *p, const char *head, const tg_prog *g)
{
    char text[1024];
    tg_prog_text(g, text, sizeof text);
    size_t l = strlen(p->why);
    snprintf(p->why + l, sizeof p->why - l, "%s%s\n", head, g->nops ? text : "nothing");
}

static tg_status compile_multi(tg_plan *p);

tg_status tg_prog_compile(tg_plan *p)
{
    if (!engine_runs(p))
        return TG_OK;
    tg_status s = p->nout <= 1 ? compile_sizes(p, 0) : compile_multi(p);
    if (s != TG_OK)
        return s;
    if ((p->nout <= 1 && p->prog[0]) || p->front)
        alloc_plan(p);
    /* the programs of SIMD runs, in the explanation (SoA runs; texcoord size 2 where it
     * matters) */
    if (p->nout <= 1 && p->prog[0]) {
        explain_prog(p, "program (SIMD SoA runs): ", p->prog[p->needs & TG_NEED_TEX ? 2 : 0]);
    } else if (p->front) {
        explain_prog(p, "program (SIMD SoA runs), shared: ", p->front);
        for (uint32_t i = 0; i < p->nout; i++) {
            char head[64];
            const tg_plan *q = p->sub[i]->kvar[0] ? p->sub[i]->kvar[2] : p->sub[i];
            snprintf(head, sizeof head, "program, stage %u: ", (unsigned)i);
            explain_prog(p, head, q->prog[q->needs & TG_NEED_TEX ? 2 : 0]);
        }
    }
    return TG_OK;
}

static tg_status compile_multi(tg_plan *p)
{
    /* Several stages: the values two stages or more read are computed once, by the shared
     * program, into their fixed slots (R with the P and N it is made of); every stage's own
     * program computes the rest itself (the chains then stay in registers). */
    unsigned count[8] = {0};
    for (uint32_t i = 0; i < p->nout; i++) {
        unsigned v = 0;
        for (uint32_t s = 0; s < p->sub[i]->nstages; s++)
            v |= value_of(p->sub[i]->stages[s]);
        for (unsigned b = 1; b <= V_R; b <<= 1)
            count[b] += (v & b) != 0;
    }
    unsigned shared = (count[V_P] > 1 ? V_P : 0u) | (count[V_N] > 1 ? V_N : 0u) |
                      (count[V_R] > 1 ? V_R | V_N : 0u);
    if ((shared & V_R) && plan_has(p, TG_ST_REFLECT))
        shared |= V_P; /* (the local viewer's reflection reads P) */
    int nomem = 0;
    p->front = compile_one(p, ~shared & (V_P | V_N | V_R), 0, 1, &nomem);
    for (uint32_t i = 0; i < p->nout && p->front; i++) {
        tg_plan *q = p->sub[i];
        tg_status s = compile_sizes(q, shared);
        for (int v = 0; v < 5 && s == TG_OK && q->kvar[0]; v++)
            s = compile_sizes(q->kvar[v], shared);
        if (s != TG_OK)
            return s;
        int ok = q->prog[0] != NULL;
        for (int v = 0; v < 5 && q->kvar[0]; v++)
            ok &= q->kvar[v]->prog[0] != NULL;
        if (!ok) {
            free(p->front);
            p->front = NULL;
        }
    }
    return nomem ? TG_ERR_NOMEM : TG_OK;
}

static const char *const op_names[TG_OP_COUNT_] = {
    "pos", "blend-pos", "nrm", "blend-nrm", "reflect", "reflect-z", "sphere", "sphere-local",
    "affine", "project", "copy", "fill", "sdk", "sdk-legacy", "camera-reflect", "fused"};

static const char *slot_name(int sl, char *buf, size_t cap)
{
    static const char *const names[TG_SL_SCRATCH] = {
        "x", "y", "z", "nx", "ny", "nz", "w0", "w1", "w2", "t0", "t1", "t2", "t3",
        "out0", "out1", "out2", "out3"};
    if (sl < TG_SL_SCRATCH)
        return names[sl];
    if (sl >= TG_SL_NONE)
        return "-";
    snprintf(buf, cap, "s%d", sl - TG_SL_SCRATCH); /* (the scratch array after allocation) */
    return buf;
}

/* "name(src,... -> dst,...)" per operation, space-separated. */
void tg_prog_text(const tg_prog *g, char *buf, size_t cap)
{
    size_t len = 0;
    if (!cap)
        return;
    buf[0] = '\0';
    for (uint32_t i = 0; g && i < g->nops; i++) {
        const tg_op *o = &g->ops[i];
        char part[160], nb[16];
        size_t l = 0;
        l += (size_t)snprintf(part + l, sizeof part - l, "%s%s", i ? " " : "", op_names[o->kind]);
        if (o->kind == TG_OP_AFFINE)
            l += (size_t)snprintf(part + l, sizeof part - l, "/%u", (unsigned)o->k);
        if (o->flags & TG_OPF_POST)
            l += (size_t)snprintf(part + l, sizeof part - l, "+affine");
        if (o->flags & TG_OPF_REFLMZ)
            l += (size_t)snprintf(part + l, sizeof part - l, "+reflect-z");
        l += (size_t)snprintf(part + l, sizeof part - l, "(");
        for (uint32_t j = 0; j < (uint32_t)o->nsrc + o->ndst && l < sizeof part - 1; j++)
            l += (size_t)snprintf(part + l, sizeof part - l, "%s%s",
                                  j == o->nsrc ? (j ? " -> " : "-> ") : j ? "," : "",
                                  slot_name(o->slot[j], nb, sizeof nb));
        snprintf(part + (l < sizeof part - 1 ? l : sizeof part - 2), 2, ")");
        size_t k = strlen(part);
        if (len + k + 1 > cap)
            break;
        memcpy(buf + len, part, k + 1);
        len += k;
    }
}
