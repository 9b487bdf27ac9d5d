/* engine_body.h - the program engine (internal.h, "Programs") of one ISA and tier.
 *
 * Included at the end of stages_body.h, once per float tier, after the per-vector bodies
 * (vs_*, normalize3, sphere, sphere_local_vec, sdk_uv_half, ...): every operation is a loop
 * over those bodies, so it computes the bits the block stages and the scalar reference compute.
 * An operation runs over m vertices of its slots' pointers: whole vectors, then one partial
 * vector through load_part / store_part (which touch nothing past m). A NULL destination (an
 * output past the call's count) is not written. Bit j of sm: destination j takes streaming
 * stores (caller outputs, aligned by the engine's head chunk; never a tail).
 */

/* The operation and its pointers, copied to the loop's frame: the vector stores (which may
 * alias anything) cannot reach a frame whose address nothing else has, so the coefficients
 * and pointers stay in registers across the loop. (The copy is declared 64-byte aligned:
 * GCC copies it with aligned vector moves, and AddressSanitizer's relocated frames
 * (detect_stack_use_after_return) keep only the alignment a declaration asks for.) */
#define TG_OPV(name)                                                                               \
    static inline __attribute__((always_inline)) void FN(opv_##name)(                             \
        const tg_op *o, float *const *s, float *const *d, size_t j, unsigned nh, unsigned sm,     \
        const int A, const int S)
#define TG_OP_DRIVER(name)                                                                         \
    static void FN(op_##name)(const tg_op *op, float *const *s, size_t m, unsigned sm)            \
    {                                                                                              \
        _Alignas(64) const tg_op o = *op;                                                          \
        float *ls[9], *ld[4];                                                                      \
        size_t j = 0;                                                                              \
        const unsigned all = FN(split)(&o, s, ls, ld);                                             \
        if (all && sm == 0) /* every destination present, normal stores: no test in the loop */ \
            for (; j + TG_VW <= m; j += TG_VW)                                                     \
                FN(opv_##name)(&o, ls, ld, j, TG_VW, 0, 1, 0);                                     \
        else                                                                                       \
            for (; j + TG_VW <= m; j += TG_VW)                                                     \
                FN(opv_##name)(&o, ls, ld, j, TG_VW, sm, 0, 2);                                    \
        if (j < m)                                                                                 \
            FN(opv_##name)(&o, ls, ld, j, (unsigned)(m - j), 0, 0, 0);                             \
    }
#define LD(c) FN(load_part)(s[c] + j, nh)
#define PUT(c, v) FN(put)(d[c], j, (v), nh, S == 2 ? (sm >> (c)) & 1u : (unsigned)S, A)

/* The operation's sources and destinations into separate arrays, each indexed by constants
 * only, so that the compiler keeps them in registers. */
static inline __attribute__((always_inline)) unsigned FN(split)(const tg_op *o,
                                                                float *const *s, float **ls,
                                                                float **ld)
{
    unsigned all = 1;
    for (uint32_t j = 0; j < 9; j++)
        ls[j] = j < o->nsrc ? s[j] : NULL;
    for (uint32_t j = 0; j < 4; j++) {
        ld[j] = j < o->ndst ? s[o->nsrc + j] : NULL;
        all &= j >= o->ndst || ld[j] != NULL;
    }
    return all;
}

static inline __attribute__((always_inline)) void FN(put)(float *d, size_t j, tg_v a, unsigned nh,
                                                          unsigned stream, const int all)
{
    if (!all && !d)
        return;
    if (nh != TG_VW)
        FN(store_part)(d + j, a, nh);
    else if (stream)
        v_stream(d + j, a);
    else
        v_storeu(d + j, a);
}

/* A 3-vector result: stored, or through the epilogue's columns (affine_k's K = 3 order). */
static inline __attribute__((always_inline)) void FN(out3)(const tg_op *o, float *const *d,
                                                           size_t j, unsigned nh, unsigned sm,
                                                           const int A, const int S, tg_v a,
                                                           tg_v b, tg_v c)
{
    if (!(o->flags & TG_OPF_POST)) {
        PUT(0, a), PUT(1, b), PUT(2, c);
        return;
    }
    for (uint32_t q = 0; q < o->pcols; q++) {
        if (!A && !d[q])
            continue;
        tg_v lo = FN(mad)(a, v_set1(o->pm[q]), v_mul(b, v_set1(o->pm[4 + q])));
        tg_v hi = FN(mad)(c, v_set1(o->pm[8 + q]), v_set1(o->pchi[q]));
        PUT(q, v_add(lo, hi));
    }
}

/* POS: flag k (the operation's k) 4: the 4-vector P, into its 4 destinations or through the
 * epilogue of k = 4 (ref.c's eye-linear order, ((v0 m0 + v1 m1) + (v2 m2 + v3 m3))). */
TG_OPV(pos)
{
    (void)sm;
    tg_v x = LD(0), y = LD(1), z = LD(2), px, py, pz, pw;
    if (o->k == 4 || (o->flags & TG_OPF_DIVW))
        FN(vs_position)(o->m, x, y, z, &px, &py, &pz, &pw);
    else
        FN(vs_position3)(o->m, x, y, z, &px, &py, &pz), pw = px;
    if (o->flags & TG_OPF_DIVW)
        FN(vs_divide_w)(&px, &py, &pz, pw);
    if (o->k != 4) {
        FN(out3)(o, d, j, nh, sm, A, S, px, py, pz);
    } else if (!(o->flags & TG_OPF_POST)) {
        PUT(0, px), PUT(1, py), PUT(2, pz), PUT(3, pw);
    } else {
        for (uint32_t q = 0; q < o->pcols; q++) {
            if (!A && !d[q])
                continue;
            tg_v lo = FN(mad)(px, v_set1(o->pm[q]), v_mul(py, v_set1(o->pm[4 + q])));
            tg_v hi = FN(mad)(pz, v_set1(o->pm[8 + q]), v_mul(pw, v_set1(o->pm[12 + q])));
            PUT(q, v_add(lo, hi));
        }
    }
}
TG_OP_DRIVER(pos)

/* N's normalization or rescale (flags), as the NORMALIZE and RESCALE stages. */
static inline __attribute__((always_inline)) void FN(op_norm)(const tg_op *o, tg_v *x, tg_v *y,
                                                              tg_v *z)
{
    if (o->flags & TG_OPF_NORMALIZE)
        FN(normalize3)(x, y, z);
    else if (o->flags & TG_OPF_RESCALE)
        FN(vs_rescale)(o->f, x, y, z);
}

/* N's normalization or rescale, the reflection of REFLMZ when fused in, and the store. */
static inline __attribute__((always_inline)) void FN(nrm_out)(const tg_op *o, float *const *d,
                                                              size_t j, unsigned nh, unsigned sm,
                                                              const int A, const int S, tg_v cx,
                                                              tg_v cy, tg_v cz)
{
    FN(op_norm)(o, &cx, &cy, &cz);
    if (o->flags & TG_OPF_REFLMZ) {
        tg_v nx = cx, ny = cy, nz = cz;
        if (o->flags & TG_OPF_DOC)
            FN(vs_reflect_doc)(nx, ny, nz, &cx, &cy, &cz);
        else
            FN(vs_reflect_minus_z)(nx, ny, nz, &cx, &cy, &cz);
    }
    FN(out3)(o, d, j, nh, sm, A, S, cx, cy, cz);
}

TG_OPV(nrm)
{
    (void)sm;
    tg_v cx, cy, cz;
    FN(vs_normal)(o->m, LD(0), LD(1), LD(2), &cx, &cy, &cz);
    FN(nrm_out)(o, d, j, nh, sm, A, S, cx, cy, cz);
}
TG_OP_DRIVER(nrm)

/* Blending: the matrices copied to the frame as well (k + 1 of them). */
static void FN(op_blendpos)(const tg_op *op, float *const *s0, size_t m, unsigned sm)
{
    _Alignas(64) const tg_op oc = *op;
    const tg_op *o = &oc;
    float *s[9], *d[4];
    FN(split)(o, s0, s, d);
    float mats[4][16];
    memcpy(mats, op->mats, (size_t)(o->k + 1) * sizeof mats[0]);
    for (size_t j = 0; j < m; j += TG_VW) {
        unsigned nh = m - j < TG_VW ? (unsigned)(m - j) : TG_VW;
        if (nh != TG_VW)
            sm = 0;
        const int A = 0, S = 2;
        tg_v w[3] = {v_set1(0.0f), v_set1(0.0f), v_set1(0.0f)}, a[4];
        for (uint32_t q = 0; q < o->k; q++)
            w[q] = LD(3 + q);
        FN(vs_blend)(mats, 4, o->k, LD(0), LD(1), LD(2), w, a);
        if (o->flags & TG_OPF_DIVW)
            FN(vs_divide_w)(&a[0], &a[1], &a[2], a[3]);
        PUT(0, a[0]), PUT(1, a[1]), PUT(2, a[2]), PUT(3, a[3]);
    }
}

static void FN(op_blendnrm)(const tg_op *op, float *const *s0, size_t m, unsigned sm)
{
    _Alignas(64) const tg_op oc = *op;
    const tg_op *o = &oc;
    float *s[9], *d[4];
    FN(split)(o, s0, s, d);
    float mats[4][9];
    memcpy(mats, op->mats, (size_t)(o->k + 1) * sizeof mats[0]);
    for (size_t j = 0; j < m; j += TG_VW) {
        unsigned nh = m - j < TG_VW ? (unsigned)(m - j) : TG_VW;
        if (nh != TG_VW)
            sm = 0;
        const int A = 0, S = 2;
        tg_v w[3] = {v_set1(0.0f), v_set1(0.0f), v_set1(0.0f)}, a[3];
        for (uint32_t q = 0; q < o->k; q++)
            w[q] = LD(3 + q);
        FN(vs_blend)(mats, 3, o->k, LD(0), LD(1), LD(2), w, a);
        FN(nrm_out)(o, d, j, nh, sm, A, S, a[0], a[1], a[2]);
    }
}

TG_OPV(refl)
{
    (void)sm, (void)o;
    tg_v ix = LD(0), iy = LD(1), iz = LD(2), rx, ry, rz;
    FN(normalize3)(&ix, &iy, &iz);
    FN(vs_reflect)(LD(3), LD(4), LD(5), ix, iy, iz, &rx, &ry, &rz);
    FN(out3)(o, d, j, nh, sm, A, S, rx, ry, rz);
}
TG_OP_DRIVER(refl)

TG_OPV(reflmz)
{
    (void)sm;
    tg_v rx, ry, rz;
    if (o->flags & TG_OPF_DOC)
        FN(vs_reflect_doc)(LD(0), LD(1), LD(2), &rx, &ry, &rz);
    else
        FN(vs_reflect_minus_z)(LD(0), LD(1), LD(2), &rx, &ry, &rz);
    FN(out3)(o, d, j, nh, sm, A, S, rx, ry, rz);
}
TG_OP_DRIVER(reflmz)

TG_OPV(sphere)
{
    (void)sm;
    tg_v rx = LD(0), ry = LD(1), rz = LD(2), u, v;
    FN(sphere)(rx, ry, v_add(rz, v_set1(o->f)), FN(poison)(rx, ry, rz), &u, &v);
    PUT(0, u), PUT(1, v);
}
TG_OP_DRIVER(sphere)

TG_OPV(sphlocal)
{
    (void)sm;
    tg_v u, v;
    FN(sphere_local_vec)(LD(0), LD(1), LD(2), LD(3), LD(4), LD(5), v_set1(o->f), nh, &u, &v);
    PUT(0, u), PUT(1, v);
}
TG_OP_DRIVER(sphlocal)

/* Column by column: one output column over the inputs of up to TG_COLS vertices, then the
 * next (the inputs stay in L1 between columns), each a loop with its coefficients in
 * registers and no test in it. */
#define TG_COLS 1024

/* One column of one vector from its inputs v[0..K): affine_col's expression. mc: the
 * column's coefficients (mc[4r]), lo / hi / c its constants as broadcasts. */
static inline __attribute__((always_inline)) tg_v FN(aff_vec)(const tg_v *v, const tg_v *mc,
                                                             tg_v vlo, tg_v vhi, tg_v vc,
                                                             const uint32_t K)
{
#if TG_TIER == 0
    (void)vc;
    tg_v lo = K >= 2 ? FN(mad)(v[0], mc[0], v_mul(v[1], mc[1])) : FN(mad)(v[0], mc[0], vlo);
    tg_v hi = K == 4   ? FN(mad)(v[2], mc[2], v_mul(v[3], mc[3]))
              : K == 3 ? FN(mad)(v[2], mc[2], vhi)
                       : vhi;
    return v_add(lo, hi);
#else
    (void)vlo, (void)vhi;
    tg_v acc = K == 4 ? v_mul(v[0], mc[0]) : FN(mad)(v[0], mc[0], vc);
    if (K >= 2)
        acc = FN(mad)(v[1], mc[1], acc);
    if (K >= 3)
        acc = FN(mad)(v[2], mc[2], acc);
    if (K == 4)
        acc = FN(mad)(v[3], mc[3], acc);
    return acc;
#endif
}

/* Every column of a vector at once, the inputs loaded once (ND columns, all present, normal
 * stores: the common case of texture matrices and folded transforms). */
static inline __attribute__((always_inline)) void FN(affine_rows)(const tg_op *o,
                                                                  float *const *s, size_t m,
                                                                  const uint32_t K,
                                                                  const uint32_t ND)
{
    tg_v mc[4][4], lo[4], hi[4], cc[4];
    const float *in[4];
    float *d[4];
    for (uint32_t c = 0; c < ND; c++) {
        for (uint32_t r = 0; r < K; r++)
            mc[c][r] = v_set1(o->m[4 * r + c]);
        lo[c] = v_set1(o->clo[c]), hi[c] = v_set1(o->chi[c]);
        cc[c] = v_set1(K == 1 ? o->clo[c] + o->chi[c] : o->chi[c]);
        d[c] = s[o->nsrc + c];
    }
    for (uint32_t r = 0; r < K; r++)
        in[r] = s[r];
    size_t j = 0;
    for (; j + TG_VW <= m; j += TG_VW) {
        tg_v v[4];
        for (uint32_t r = 0; r < K; r++)
            v[r] = v_loadu(in[r] + j);
        for (uint32_t c = 0; c < ND; c++)
            v_storeu(d[c] + j, FN(aff_vec)(v, mc[c], lo[c], hi[c], cc[c], K));
    }
    if (j < m) {
        unsigned nh = (unsigned)(m - j);
        tg_v v[4];
        for (uint32_t r = 0; r < K; r++)
            v[r] = FN(load_part)(in[r] + j, nh);
        for (uint32_t c = 0; c < ND; c++)
            FN(store_part)(d[c] + j, FN(aff_vec)(v, mc[c], lo[c], hi[c], cc[c], K), nh);
    }
}

/* Column c = ((v0 m0c + v1 m1c) + (v2 m2c + v3 m3c)) (vs_texmat's order), the inputs past k
 * constants folded into clo / chi by the program compiler (fast and approx: one chain of
 * fused multiply-adds from the constant). K is a constant in each copy. */
static inline __attribute__((always_inline)) void FN(affine_col)(const float *const *s, float *d,
                                                                 const float *m4, float clo,
                                                                 float chi, size_t m,
                                                                 int stream, const uint32_t K)
{
    tg_v mc[4];
    for (uint32_t r = 0; r < K; r++)
        mc[r] = v_set1(m4[4 * r]);
    const tg_v vlo = v_set1(clo), vhi = v_set1(chi), vc = v_set1(K == 1 ? clo + chi : chi);
    size_t j = 0;
    for (; j + TG_VW <= m; j += TG_VW) {
        tg_v v[4];
        for (uint32_t r = 0; r < K; r++)
            v[r] = v_loadu(s[r] + j);
        tg_v y = FN(aff_vec)(v, mc, vlo, vhi, vc, K);
        if (stream)
            v_stream(d + j, y);
        else
            v_storeu(d + j, y);
    }
    if (j < m) {
        unsigned nh = (unsigned)(m - j);
        tg_v v[4];
        for (uint32_t r = 0; r < K; r++)
            v[r] = FN(load_part)(s[r] + j, nh);
        FN(store_part)(d + j, FN(aff_vec)(v, mc, vlo, vhi, vc, K), nh);
    }
}

static void FN(op_affine)(const tg_op *op, float *const *s, size_t m, unsigned sm)
{
    _Alignas(64) const tg_op o = *op;
    int all = o.ndst >= 2 && !sm;
    for (uint32_t c = 0; c < o.ndst; c++)
        all &= s[o.nsrc + c] != NULL;
    if (all) {
        float *ls[8];
        memcpy(ls, s, sizeof ls);
        switch (o.k * 8u + o.ndst) {
#define TG_ROWS(K, ND)                                                                             \
    case K * 8u + ND:                                                                              \
        FN(affine_rows)(&o, ls, m, K, ND);                                                         \
        return;
            TG_ROWS(1, 2) TG_ROWS(1, 3) TG_ROWS(1, 4)
            TG_ROWS(2, 2) TG_ROWS(2, 3) TG_ROWS(2, 4)
            TG_ROWS(3, 2) TG_ROWS(3, 3) TG_ROWS(3, 4)
            TG_ROWS(4, 2) TG_ROWS(4, 3) TG_ROWS(4, 4)
#undef TG_ROWS
        default: break;
        }
    }
    for (size_t b = 0; b < m; b += TG_COLS) {
        size_t l = m - b < TG_COLS ? m - b : TG_COLS;
        const float *in[4] = {NULL, NULL, NULL, NULL};
        for (uint32_t r = 0; r < o.k && r < 4; r++)
            in[r] = s[r] + b;
        for (uint32_t c = 0; c < o.ndst; c++) {
            float *d = s[o.nsrc + c];
            if (!d)
                continue;
            int st = (sm >> c) & 1u;
            switch (o.k) {
            case 1: FN(affine_col)(in, d + b, o.m + c, o.clo[c], o.chi[c], l, st, 1); break;
            case 2: FN(affine_col)(in, d + b, o.m + c, o.clo[c], o.chi[c], l, st, 2); break;
            case 3: FN(affine_col)(in, d + b, o.m + c, o.clo[c], o.chi[c], l, st, 3); break;
            default: FN(affine_col)(in, d + b, o.m + c, o.clo[c], o.chi[c], l, st, 4); break;
            }
        }
    }
}

/* COPY and FILL: a column at a time. */
static void FN(op_copy)(const tg_op *op, float *const *s, size_t m, unsigned sm)
{
    for (uint32_t c = 0; c < op->ndst; c++) {
        float *d = s[op->nsrc + c];
        const float *a = s[c];
        if (!d)
            continue;
        size_t j = 0;
        if (!((sm >> c) & 1u)) { /* (the C library's copy is as fast as any loop here) */
            memcpy(d, a, m * sizeof(float));
            continue;
        }
        if ((sm >> c) & 1u)
            for (; j + TG_VW <= m; j += TG_VW)
                v_stream(d + j, v_loadu(a + j));
        else
            for (; j + TG_VW <= m; j += TG_VW)
                v_storeu(d + j, v_loadu(a + j));
        if (j < m)
            FN(store_part)(d + j, FN(load_part)(a + j, (unsigned)(m - j)), (unsigned)(m - j));
    }
}

static void FN(op_fill)(const tg_op *op, float *const *s, size_t m, unsigned sm)
{
    for (uint32_t c = 0; c < op->ndst; c++) {
        float *d = s[op->nsrc + c];
        if (!d)
            continue;
        const tg_v v = v_set1(op->chi[c]);
        size_t j = 0;
        if ((sm >> c) & 1u)
            for (; j + TG_VW <= m; j += TG_VW)
                v_stream(d + j, v);
        else
            for (; j + TG_VW <= m; j += TG_VW)
                v_storeu(d + j, v);
        if (j < m)
            FN(store_part)(d + j, v, (unsigned)(m - j));
    }
}

/* The camera-space reflection from the object-space position and normal, every value in
 * registers: the POS, NRM and REFL operations' bodies in turn. */
TG_OPV(camrefl)
{
    tg_v px, py, pz, cx, cy, cz, rx, ry, rz;
    FN(vs_position3)(o->m, LD(0), LD(1), LD(2), &px, &py, &pz);
    FN(vs_normal)(o->m2, LD(3), LD(4), LD(5), &cx, &cy, &cz);
    FN(op_norm)(o, &cx, &cy, &cz);
    FN(normalize3)(&px, &py, &pz);
    FN(vs_reflect)(cx, cy, cz, px, py, pz, &rx, &ry, &rz);
    FN(out3)(o, d, j, nh, sm, A, S, rx, ry, rz);
}
TG_OP_DRIVER(camrefl)

TG_OPV(project)
{
    (void)sm;
    tg_v q = LD(o->k - 1u);
    for (uint32_t c = 0; c + 1u < o->k; c++)
        PUT(c, FN(div_or_zero)(LD(c), q));
}
TG_OP_DRIVER(project)

TG_OPV(sdk)
{
    (void)sm;
    tg_v tu, tv;
    FN(sdk_uv_half)(o->m, LD(0), LD(1), LD(2), &tu, &tv);
    PUT(0, tu), PUT(1, tv);
}
TG_OP_DRIVER(sdk)

/* The legacy loop's z-check: the vertices it skips keep their outputs (loaded and blended
 * back: the block path's store_block does the same per vertex). */
TG_OPV(sdk_legacy)
{
    (void)sm, (void)A, (void)S;
    tg_v nx = LD(0), ny = LD(1), nz = LD(2), res[4];
    tg_m skip = v_gt(FN(sdk_z)(o->m, nx, ny, nz), v_set1(0.0f));
    FN(sdk_uv)(o->m, nx, ny, nz, &res[0], &res[1]);
    res[2] = v_set1(0.0f), res[3] = v_set1(1.0f);
    for (uint32_t c = 0; c < o->ndst; c++)
        if (d[c])
            FN(store_part)(d[c] + j, v_sel(skip, FN(load_part)(d[c] + j, nh), res[c]), nh);
}
TG_OP_DRIVER(sdk_legacy)

/* One operation over vertices [i, i + m) of the bound slots (b[TG_SL_NONE] is NULL: a
 * destination nobody reads). Caller slots are indexed by the vertex, scratch by the chunk. */
static inline __attribute__((always_inline)) void FN(run_op)(const tg_op *op, float *const *b,
                                                             size_t i, size_t m, int stream)
{
    float *s[13];
    unsigned sm = 0, any = 0;
    const uint32_t ns = op->nsrc, nd = op->ndst;
    for (uint32_t j = 0; j < ns; j++) {
        uint32_t sl = op->slot[j];
        s[j] = sl < TG_SL_SCRATCH ? b[sl] + i : b[sl];
    }
    for (uint32_t j = 0; j < nd; j++) {
        uint32_t sl = op->slot[ns + j];
        float *p = b[sl];
        any |= p != NULL;
        s[ns + j] = p && sl < TG_SL_SCRATCH ? p + i : p;
        if (stream && sl >= TG_SL_OUT0 && sl <= TG_SL_OUT3)
            sm |= 1u << j;
    }
    if (!any) /* (every destination an output past the call's count) */
        return;
    switch ((tg_opk)op->kind) {
    case TG_OP_POS: FN(op_pos)(op, s, m, sm); break;
    case TG_OP_BLENDPOS: FN(op_blendpos)(op, s, m, sm); break;
    case TG_OP_NRM: FN(op_nrm)(op, s, m, sm); break;
    case TG_OP_BLENDNRM: FN(op_blendnrm)(op, s, m, sm); break;
    case TG_OP_REFL: FN(op_refl)(op, s, m, sm); break;
    case TG_OP_REFLMZ: FN(op_reflmz)(op, s, m, sm); break;
    case TG_OP_SPHERE: FN(op_sphere)(op, s, m, sm); break;
    case TG_OP_SPHLOCAL: FN(op_sphlocal)(op, s, m, sm); break;
    case TG_OP_AFFINE: FN(op_affine)(op, s, m, sm); break;
    case TG_OP_PROJECT: FN(op_project)(op, s, m, sm); break;
    case TG_OP_COPY: FN(op_copy)(op, s, m, sm); break;
    case TG_OP_FILL: FN(op_fill)(op, s, m, sm); break;
    case TG_OP_SDK: FN(op_sdk)(op, s, m, sm); break;
    case TG_OP_SDK_LEGACY: FN(op_sdk_legacy)(op, s, m, 0); break;
    case TG_OP_CAMREFL: FN(op_camrefl)(op, s, m, sm); break;
    default: break; /* TG_OP_FUSED: the engine calls the kernel itself */
    }
}

/* Binds prog g's texcoord set and outputs (the other slots are the same for every program). */
static inline void FN(bind)(float **b, const tg_prog *pr, int oi, const tg_soa_in *in,
                            const tg_soa_out *out)
{
    static const float *const none[4] = {NULL, NULL, NULL, NULL};
    const float *const *t = pr->set >= 0 ? in->texcoord[pr->set] : none;
    const uint32_t cnt = oi >= 0 ? out[oi].count : 0u;
    float *const *o = oi >= 0 ? out[oi].c : (float *const *)none;
    for (uint32_t c = 0; c < 4; c++) {
        b[TG_SL_T0 + c] = (float *)t[c];
        b[TG_SL_OUT0 + c] = c < cnt ? o[c] : NULL;
    }
}

/* Programs with intermediates in scratch: chunk by chunk, every program over each chunk
 * (kept out of line: its scratch frame is only set up for them). */
static __attribute__((noinline)) void FN(engine_chunks)(const tg_prog *const *progs,
                                                        const int *oi, uint32_t np,
                                                        const tg_soa_in *in,
                                                        const tg_soa_out *out, float **b,
                                                        size_t n, size_t head, int stream)
{
    _Alignas(64) float scr[TG_SCRATCH];
    uint32_t nphys = 1;
    for (uint32_t g = 0; g < np; g++)
        nphys = progs[g]->nphys > nphys ? progs[g]->nphys : nphys;
    size_t chunk = (TG_SCRATCH / nphys) & ~(size_t)(TG_LANES - 1);
    chunk = chunk > TG_CHUNK_MAX ? TG_CHUNK_MAX : chunk;
    for (uint32_t q = 0; q < nphys && q < TG_NSCRATCH; q++)
        b[TG_SL_SCRATCH + q] = scr + q * chunk;
    for (size_t i = 0; i < n;) {
        size_t m = i == 0 && head ? head : n - i < chunk ? n - i : chunk;
        int st = stream && (i > 0 || !head);
        for (uint32_t g = 0; g < np; g++) {
            if (np > 1 || i == 0)
                FN(bind)(b, progs[g], oi[g], in, out);
            for (uint32_t k = 0; k < progs[g]->nops; k++)
                FN(run_op)(&progs[g]->ops[k], b, i, m, st);
        }
        i += m;
    }
}

/* The engine (tg_engine_fn). */
static void FN(engine)(const tg_plan *p, const tg_prog *const *progs, const int *oi, uint32_t np,
                       const tg_soa_in *in, const tg_soa_out *out, size_t n, int stream)
{
    if (!n)
        return;
    if (np == 1 && progs[0]->nops == 1 && progs[0]->ops[0].kind == TG_OP_FUSED) {
        switch ((tg_fused)progs[0]->ops[0].k) {
        case TG_FUSED_SDK: FN(fused_sdk)(p, in, out, n, stream); break;
        case TG_FUSED_SDK_LEGACY: FN(fused_sdk_legacy)(p, in, out, n, stream); break;
        default: FN(fused_sphere)(p, in, out, n, stream); break;
        }
        v_zeroupper();
        return;
    }
    if (np == 1 && !progs[0]->scratch && !stream) {
        /* the common call: one stage, nothing in scratch, normal stores */
        const tg_prog *g = progs[0];
        float *b[TG_SL_COUNT + 1];
        b[TG_SL_X] = (float *)in->x, b[TG_SL_Y] = (float *)in->y, b[TG_SL_Z] = (float *)in->z;
        b[TG_SL_NX] = (float *)in->nx, b[TG_SL_NY] = (float *)in->ny;
        b[TG_SL_NZ] = (float *)in->nz;
        b[TG_SL_W0] = (float *)in->weight[0], b[TG_SL_W1] = (float *)in->weight[1];
        b[TG_SL_W2] = (float *)in->weight[2];
        b[TG_SL_NONE] = NULL;
        FN(bind)(b, g, oi[0], in, out);
        for (uint32_t k = 0; k < g->nops; k++)
            FN(run_op)(&g->ops[k], b, 0, n, 0);
        v_zeroupper();
        return;
    }
    int scratch = 0;
    for (uint32_t g = 0; g < np; g++)
        scratch |= progs[g]->scratch;
    /* streaming stores: every output with the same misalignment, two vectors or more */
    size_t head = 0;
    if (stream) {
        uintptr_t mis = 0;
        int first = 1;
        for (uint32_t g = 0; g < np; g++) {
            if (oi[g] < 0)
                continue;
            const tg_soa_out *ot = &out[oi[g]];
            for (uint32_t c = 0; c < ot->count; c++) {
                uintptr_t mc = (uintptr_t)ot->c[c] % (TG_VW * sizeof(float));
                if (first)
                    mis = mc, first = 0;
                else if (mc != mis)
                    stream = 0;
            }
        }
        if (n < 2 * TG_VW)
            stream = 0;
        head = stream && mis ? (TG_VW * sizeof(float) - mis) / sizeof(float) : 0;
    }
    float *b[TG_SL_COUNT + 1];
    b[TG_SL_X] = (float *)in->x, b[TG_SL_Y] = (float *)in->y, b[TG_SL_Z] = (float *)in->z;
    b[TG_SL_NX] = (float *)in->nx, b[TG_SL_NY] = (float *)in->ny, b[TG_SL_NZ] = (float *)in->nz;
    for (uint32_t q = 0; q < 3; q++)
        b[TG_SL_W0 + q] = (float *)in->weight[q];
    b[TG_SL_NONE] = NULL;
    if (scratch) {
        FN(engine_chunks)(progs, oi, np, in, out, b, n, head, stream);
    } else {
        /* no operation reads a scratch slot (nor writes one): each runs over the whole range
         * in turn */
        for (uint32_t g = 0; g < np; g++) {
            FN(bind)(b, progs[g], oi[g], in, out);
            const tg_op *op = progs[g]->ops;
            for (uint32_t k = 0; k < progs[g]->nops; k++, op++) {
                if (!head) {
                    FN(run_op)(op, b, 0, n, stream);
                    continue;
                }
                FN(run_op)(op, b, 0, head, 0);
                FN(run_op)(op, b, head, n - head, stream);
            }
        }
    }
    if (stream)
        _mm_sfence();
    v_zeroupper();
}

#undef LD
#undef PUT
#undef TG_OPV
#undef TG_OP_DRIVER
