/* stages_body.h - one body for every SIMD stage and fused kernel, for every ISA and tier.
 *
 * Included by stages_isa.c after vec_<isa>.h, once per tier with TG_TIER defined as 0
 * (exact), 1 (fast) or 2 (approx). In the exact tier every expression below is the scalar
 * reference's (src/ref.c) expression, operation for operation: mad(a, b, c) is (a*b) + c,
 * nmad(a, b, c) is c - (a*b), rlen is 1/sqrt, and IEEE addition and multiplication are
 * commutative, so the results are bit-identical (up to which NaN propagates when two meet:
 * x86 returns the first operand's, and C lets the compiler order operands). The fast tier fuses mad/nmad into FMA (where
 * the ISA has it) and refines the rsqrt estimate with one Newton-Raphson step; approx uses the
 * raw estimate.
 *
 * Stages work on tg_block arrays, which are 64-byte aligned and TG_BLOCK long (a multiple of
 * every vector width), over n rounded up to the vector width: the lanes past n hold zeros
 * written by the loader and are never stored. Fused kernels read and write caller memory and
 * handle their tails themselves.
 */

#define TG_CAT2(a, b) a##_##b
#define TG_CAT(a, b) TG_CAT2(a, b)
#define FN(name) TG_CAT(TG_CAT(name, TG_ISA_SUFFIX), TG_TIER)

/* (a*b) + c */
static inline tg_v FN(mad)(tg_v a, tg_v b, tg_v c)
{
#if TG_TIER == 0
    return v_add(v_mul(a, b), c);
#else
    return v_madd(a, b, c);
#endif
}

/* c - (a*b) */
static inline tg_v FN(nmad)(tg_v a, tg_v b, tg_v c)
{
#if TG_TIER == 0
    return v_sub(c, v_mul(a, b));
#else
    return v_nmadd(a, b, c);
#endif
}

/* ((az*bz) + (ay*by)) + (ax*bx) (ref.c's tg_dot3) */
static inline tg_v FN(dot3)(tg_v ax, tg_v ay, tg_v az, tg_v bx, tg_v by, tg_v bz)
{
    return FN(mad)(ax, bx, FN(mad)(ay, by, v_mul(az, bz)));
}

/* ref.c's tg_prescale: 2^(128-E) for the exponent E of max(FLT_MIN, |x|, |y|, |z|). */
static inline tg_v FN(prescale)(tg_v x, tg_v y, tg_v z)
{
    tg_v s = v_max(v_set1(FLT_MIN), v_max(v_max(v_abs(x), v_abs(y)), v_abs(z)));
    return v_exp_scale(s);
}

/* 1/sqrt(l2) for l2 > 0: IEEE (exact), one Newton-Raphson step on the estimate (fast),
 * the estimate (approx). */
static inline tg_v FN(rsqrt_pos)(tg_v l2)
{
#if TG_TIER == 0
    return v_div(v_set1(1.0f), v_sqrt(l2));
#elif TG_TIER == 1
    /* r = e * (1.5 - 0.5 * l2 * e * e) */
    tg_v e = v_rsqrt_est(l2);
    tg_v h = v_mul(v_mul(v_set1(0.5f), l2), e);
    return v_mul(e, FN(nmad)(h, e, v_set1(1.5f)));
#else
    return v_rsqrt_est(l2);
#endif
}

/* 1/|v| of a prescaled v; 0 for the zero vector. */
static inline tg_v FN(rlen)(tg_v x, tg_v y, tg_v z)
{
    tg_v l2 = FN(dot3)(x, y, z, x, y, z);
    return v_sel(v_gt(l2, v_set1(0.0f)), FN(rsqrt_pos)(l2), v_set1(0.0f));
}

/* l < x < h, lane by lane (false for NaN) */
static inline tg_m FN(within)(tg_v x, float l, float h)
{
    return v_mand(v_gt(x, v_set1(l)), v_lt(x, v_set1(h)));
}

/* ref.c's tg_lean, lane by lane; all lanes: the vector takes the lean formula alone. */
static inline tg_m FN(lean)(tg_v l2)
{
    return FN(within)(l2, 0x1p-100f, 0x1p100f);
}
#define TG_ALL_LANES ((1u << TG_VW) - 1u)

/* ref.c's tg_normalize3: the lean formula where |v|^2 is in the lean range, the prescaled one
 * in the other lanes (computed only when there are any). */
/* The prescaled formula blended into the lanes outside the lean range (out of line: rare, and
 * every loop that normalizes would otherwise carry a copy). v[0..2] in: the vector, l[0..2]
 * in and out: the lean results. */
static __attribute__((noinline)) void FN(normalize3_robust)(const tg_v *v, tg_v *l, tg_m ok)
{
    tg_v k = FN(prescale)(v[0], v[1], v[2]);
    tg_v sx = v_mul(v[0], k), sy = v_mul(v[1], k), sz = v_mul(v[2], k);
    tg_v rr = FN(rlen)(sx, sy, sz);
    l[0] = v_sel(ok, l[0], v_mul(sx, rr));
    l[1] = v_sel(ok, l[1], v_mul(sy, rr));
    l[2] = v_sel(ok, l[2], v_mul(sz, rr));
}

/* ref.c's tg_normalize3: the lean formula where |v|^2 is in the lean range, the prescaled one
 * in the other lanes (normalize3_robust, only when there are any). (IEEE square root and
 * division in the fast tier, as sphere_lean_uv takes them, measured no faster here.) */
static inline void FN(normalize3)(tg_v *x, tg_v *y, tg_v *z)
{
    tg_v l2 = FN(dot3)(*x, *y, *z, *x, *y, *z);
    tg_m ok = FN(lean)(l2);
    tg_v r = FN(rsqrt_pos)(l2);
    tg_v l[3] = {v_mul(*x, r), v_mul(*y, r), v_mul(*z, r)};
    if (__builtin_expect(v_mask_bits(ok) != TG_ALL_LANES, 0)) {
        const tg_v v[3] = {*x, *y, *z};
        FN(normalize3_robust)(v, l, ok);
    }
    *x = l[0], *y = l[1], *z = l[2];
}

/* Lane count of a block stage: n rounded up to the vector width. */
static inline size_t FN(lanes)(size_t n)
{
    return (n + TG_VW - 1) & ~(size_t)(TG_VW - 1);
}

/* ((x*m0) + (y*m1)) + ((z*m2) + m3): a GL object-linear plane (ref.c's st_gl_coords). */
static inline tg_v FN(plane4)(tg_v x, tg_v y, tg_v z, float m0, float m1, float m2, float m3)
{
    return v_add(FN(mad)(x, v_set1(m0), v_mul(y, v_set1(m1))),
                 FN(mad)(z, v_set1(m2), v_set1(m3)));
}

/* A position row (w = 1). Exact tier, ref.c's tg_row4 (Mesa's order):
 * (((x*m0) + (y*m1)) + (z*m2)) + m3; the others one chain of three fused multiply-adds from
 * m3 (three operations instead of four: the loops are throughput-bound). */
static inline tg_v FN(row4)(tg_v x, tg_v y, tg_v z, float m0, float m1, float m2, float m3)
{
#if TG_TIER == 0
    return v_add(v_add(v_add(v_mul(x, v_set1(m0)), v_mul(y, v_set1(m1))), v_mul(z, v_set1(m2))),
                 v_set1(m3));
#else
    return FN(mad)(z, v_set1(m2), FN(mad)(y, v_set1(m1), FN(mad)(x, v_set1(m0), v_set1(m3))));
#endif
}

/* ((x*m0) + (y*m1)) + (z*m2): the SDK sample's order (ref.c's tg_sdk_uv). */
static inline tg_v FN(sdk_row3)(tg_v x, tg_v y, tg_v z, float m0, float m1, float m2)
{
    return FN(mad)(z, v_set1(m2), FN(mad)(x, v_set1(m0), v_mul(y, v_set1(m1))));
}

/* ((z*m2) + (y*m1)) + (x*m0) (ref.c's tg_row3) */
static inline tg_v FN(row3)(tg_v x, tg_v y, tg_v z, float m0, float m1, float m2)
{
    return FN(mad)(x, v_set1(m0), FN(mad)(y, v_set1(m1), v_mul(z, v_set1(m2))));
}

/* Per-vector stage bodies: the block stages below loop over them, the register pipeline
 * (fused_pipe) calls them on values it keeps in registers, so both compute the same bits. */
/* The first three rows of the position transform: what every mode but DIVIDE_W and GL
 * eye-linear reads. */
static inline __attribute__((always_inline)) void FN(vs_position3)(const float *m, tg_v x,
                                                                   tg_v y, tg_v z, tg_v *px,
                                                                   tg_v *py, tg_v *pz)
{
    *px = FN(row4)(x, y, z, m[0], m[4], m[8], m[12]);
    *py = FN(row4)(x, y, z, m[1], m[5], m[9], m[13]);
    *pz = FN(row4)(x, y, z, m[2], m[6], m[10], m[14]);
}

static inline __attribute__((always_inline)) void FN(vs_position)(const float *m, tg_v x, tg_v y,
                                                                  tg_v z, tg_v *px, tg_v *py,
                                                                  tg_v *pz, tg_v *pw)
{
    FN(vs_position3)(m, x, y, z, px, py, pz);
    *pw = FN(row4)(x, y, z, m[3], m[7], m[11], m[15]);
}

static inline __attribute__((always_inline)) void FN(vs_normal)(const float *m, tg_v x, tg_v y, tg_v z, tg_v *cx, tg_v *cy,
                                 tg_v *cz)
{
    *cx = FN(row3)(x, y, z, m[0], m[3], m[6]);
    *cy = FN(row3)(x, y, z, m[1], m[4], m[7]);
    *cz = FN(row3)(x, y, z, m[2], m[5], m[8]);
}

static inline __attribute__((always_inline)) void FN(vs_divide_w)(tg_v *px, tg_v *py, tg_v *pz, tg_v w)
{
    *px = v_div(*px, w), *py = v_div(*py, w), *pz = v_div(*pz, w);
}

static inline __attribute__((always_inline)) void FN(vs_rescale)(float f, tg_v *cx, tg_v *cy, tg_v *cz)
{
    tg_v k = v_set1(f);
    *cx = v_mul(*cx, k), *cy = v_mul(*cy, k), *cz = v_mul(*cz, k);
}

/* d = N.I; R = I - 2d N */
static inline __attribute__((always_inline)) void FN(vs_reflect)(tg_v nx, tg_v ny, tg_v nz, tg_v ix, tg_v iy, tg_v iz,
                                  tg_v *rx, tg_v *ry, tg_v *rz)
{
    tg_v d = FN(dot3)(nx, ny, nz, ix, iy, iz);
    tg_v d2 = v_add(d, d);
    *rx = FN(nmad)(d2, nx, ix), *ry = FN(nmad)(d2, ny, iy), *rz = FN(nmad)(d2, nz, iz);
}

static inline __attribute__((always_inline)) void FN(vs_reflect_minus_z)(tg_v nx, tg_v ny, tg_v nz, tg_v *rx, tg_v *ry,
                                          tg_v *rz)
{
    tg_v zero = v_set1(0.0f), one = v_set1(1.0f);
    tg_v d2 = v_add(nz, nz);
    *rx = FN(nmad)(d2, nx, zero), *ry = FN(nmad)(d2, ny, zero), *rz = FN(nmad)(d2, nz, one);
}

static inline __attribute__((always_inline)) void FN(vs_reflect_doc)(tg_v nx, tg_v ny, tg_v nz, tg_v *rx, tg_v *ry, tg_v *rz)
{
    tg_v zero = v_set1(0.0f), one = v_set1(1.0f);
    tg_v d2 = v_add(nz, nz);
    *rx = v_sub(v_mul(d2, nx), zero), *ry = v_sub(v_mul(d2, ny), zero);
    *rz = v_sub(v_mul(d2, nz), one);
}

/* o = o * T: ((v0*m0c) + (v1*m1c)) + ((v2*m2c) + (v3*m3c)); components >= k set to 0 */
static inline __attribute__((always_inline)) void FN(vs_texmat)(const float *m, uint32_t k, tg_v o[4])
{
    tg_v v0 = o[0], v1 = o[1], v2 = o[2], v3 = o[3];
    for (uint32_t c = 0; c < 4; c++) {
        tg_v r = v_set1(0.0f);
        if (c < k)
            r = v_add(FN(mad)(v0, v_set1(m[c]), v_mul(v1, v_set1(m[4 + c]))),
                      FN(mad)(v2, v_set1(m[8 + c]), v_mul(v3, v_set1(m[12 + c]))));
        o[c] = r;
    }
}

/* c / q, 0 where q is +-0 (a zero divisor samples (0, 0) on Windows; NaN stays NaN) */
static inline tg_v FN(div_or_zero)(tg_v c, tg_v q)
{
    return v_sel(v_lt(v_abs(q), v_set1(0x1p-149f)), v_set1(0.0f), v_div(c, q));
}

/* ref.c's st_project: KEEP copies o[k-1] into o[3]; else o[0..k-2] /= o[k-1] and o[k-1] = o[3]
 * = 1 (constant indices: o stays in registers) */
static inline __attribute__((always_inline)) void FN(vs_project)(uint32_t k, int keep, tg_v o[4])
{
    if (keep) {
        o[3] = o[k - 1];
        return;
    }
    switch (k) {
    case 4:
        o[0] = FN(div_or_zero)(o[0], o[3]), o[1] = FN(div_or_zero)(o[1], o[3]);
        o[2] = FN(div_or_zero)(o[2], o[3]);
        break;
    case 3:
        o[0] = FN(div_or_zero)(o[0], o[2]), o[1] = FN(div_or_zero)(o[1], o[2]);
        o[2] = v_set1(1.0f);
        break;
    case 2:
        o[0] = FN(div_or_zero)(o[0], o[1]);
        o[1] = v_set1(1.0f);
        break;
    default:
        o[0] = v_set1(1.0f);
        break;
    }
    o[3] = v_set1(1.0f);
}

static void FN(st_position)(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->wv[0];
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v px, py, pz, pw;
        FN(vs_position)(m, v_load(b->x + i), v_load(b->y + i), v_load(b->z + i), &px, &py, &pz,
                        &pw);
        v_store(b->px + i, px);
        v_store(b->py + i, py);
        v_store(b->pz + i, pz);
        v_store(b->pw + i, pw);
    }
}

static void FN(st_normal)(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->nm[0];
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v cx, cy, cz;
        FN(vs_normal)(m, v_load(b->nx + i), v_load(b->ny + i), v_load(b->nz + i), &cx, &cy, &cz);
        v_store(b->cx + i, cx);
        v_store(b->cy + i, cy);
        v_store(b->cz + i, cz);
    }
}

/* Vertex blending over k weights and k + 1 matrices: the last weight wl = 1 - w0 - w1 - ...
 * in order, then a = sum_j w_j (v * M_j), accumulated in j order. */
static inline __attribute__((always_inline)) tg_v FN(vs_last_weight)(uint32_t k, const tg_v w[3])
{
    tg_v wl = v_set1(1.0f);
    for (uint32_t j = 0; j < k; j++)
        wl = v_sub(wl, w[j]);
    return wl;
}

/* rows 4: positions (x, y, z, 1) times the 4x4 matrices at mats (tg_plan.wv); rows 3: normals
 * times the 3x3 ones (tg_plan.nm). mats is the array's start, matrix j rows * rows floats on. */
static inline __attribute__((always_inline)) void FN(vs_blend)(const void *mats, int rows,
                                                               uint32_t k, tg_v x, tg_v y,
                                                               tg_v z, const tg_v w[3], tg_v *a)
{
    tg_v wl = FN(vs_last_weight)(k, w);
    for (uint32_t j = 0; j <= k; j++) {
        const float *m =
            (const float *)((const char *)mats + (size_t)j * (size_t)(rows * rows) * sizeof(float));
        tg_v wj = j < k ? w[j] : wl;
        for (int c = 0; c < rows; c++) {
            tg_v q = rows == 4 ? FN(row4)(x, y, z, m[c], m[4 + c], m[8 + c], m[12 + c])
                               : FN(row3)(x, y, z, m[c], m[3 + c], m[6 + c]);
            a[c] = j == 0 ? v_mul(wj, q) : FN(mad)(wj, q, a[c]);
        }
    }
}

static void FN(st_blend_position)(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->nweights;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v w[3], a[4];
        for (uint32_t j = 0; j < k; j++)
            w[j] = v_load(b->w[j] + i);
        FN(vs_blend)(p->wv, 4, k, v_load(b->x + i), v_load(b->y + i), v_load(b->z + i), w, a);
        v_store(b->px + i, a[0]);
        v_store(b->py + i, a[1]);
        v_store(b->pz + i, a[2]);
        v_store(b->pw + i, a[3]);
    }
}

static void FN(st_blend_normal)(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->nweights;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v w[3], a[3];
        for (uint32_t j = 0; j < k; j++)
            w[j] = v_load(b->w[j] + i);
        FN(vs_blend)(p->nm, 3, k, v_load(b->nx + i), v_load(b->ny + i), v_load(b->nz + i), w, a);
        v_store(b->cx + i, a[0]);
        v_store(b->cy + i, a[1]);
        v_store(b->cz + i, a[2]);
    }
}

static void FN(st_divide_w)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v px = v_load(b->px + i), py = v_load(b->py + i), pz = v_load(b->pz + i);
        FN(vs_divide_w)(&px, &py, &pz, v_load(b->pw + i));
        v_store(b->px + i, px);
        v_store(b->py + i, py);
        v_store(b->pz + i, pz);
    }
}

static void FN(st_normalize)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v x = v_load(b->cx + i), y = v_load(b->cy + i), z = v_load(b->cz + i);
        FN(normalize3)(&x, &y, &z);
        v_store(b->cx + i, x);
        v_store(b->cy + i, y);
        v_store(b->cz + i, z);
    }
}

static void FN(st_rescale)(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v cx = v_load(b->cx + i), cy = v_load(b->cy + i), cz = v_load(b->cz + i);
        FN(vs_rescale)(p->rescale, &cx, &cy, &cz);
        v_store(b->cx + i, cx);
        v_store(b->cy + i, cy);
        v_store(b->cz + i, cz);
    }
}

static void FN(st_eye)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v x = v_load(b->px + i), y = v_load(b->py + i), z = v_load(b->pz + i);
        FN(normalize3)(&x, &y, &z);
        v_store(b->ix + i, x);
        v_store(b->iy + i, y);
        v_store(b->iz + i, z);
    }
}

static void FN(st_reflect)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v nx = v_load(b->cx + i), ny = v_load(b->cy + i), nz = v_load(b->cz + i);
        tg_v ix = v_load(b->ix + i), iy = v_load(b->iy + i), iz = v_load(b->iz + i);
        tg_v rx, ry, rz;
        FN(vs_reflect)(nx, ny, nz, ix, iy, iz, &rx, &ry, &rz);
        v_store(b->rx + i, rx);
        v_store(b->ry + i, ry);
        v_store(b->rz + i, rz);
    }
}

static void FN(st_reflect_minus_z)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v rx, ry, rz;
        FN(vs_reflect_minus_z)(v_load(b->cx + i), v_load(b->cy + i), v_load(b->cz + i), &rx, &ry,
                               &rz);
        v_store(b->rx + i, rx);
        v_store(b->ry + i, ry);
        v_store(b->rz + i, rz);
    }
}

static void FN(st_reflect_doc)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v rx, ry, rz;
        FN(vs_reflect_doc)(v_load(b->cx + i), v_load(b->cy + i), v_load(b->cz + i), &rx, &ry, &rz);
        v_store(b->rx + i, rx);
        v_store(b->ry + i, ry);
        v_store(b->rz + i, rz);
    }
}

/* ref.c's tg_sphere: (0.5 a/|v| + 0.5, 0.5 b/|v| + 0.5), clamped, NaN-poisoned. */
static inline void FN(sphere)(tg_v a, tg_v bb, tg_v c, tg_v poison, tg_v *u, tg_v *v)
{
    tg_v half = v_set1(0.5f), zero = v_set1(0.0f), one = v_set1(1.0f);
    /* lean lanes: (a, b) * (1/sqrt(l2)); the others prescaled (ref.c's tg_sphere) */
    tg_v l2 = FN(dot3)(a, bb, c, a, bb, c);
    tg_m ok = FN(lean)(l2);
    tg_v r = FN(rsqrt_pos)(l2);
    tg_v l[3] = {v_mul(a, r), v_mul(bb, r), v_set1(0.0f)};
    if (__builtin_expect(v_mask_bits(ok) != TG_ALL_LANES, 0)) {
        const tg_v vv[3] = {a, bb, c};
        FN(normalize3_robust)(vv, l, ok); /* (its third result is not read) */
    }
    *u = v_add(v_min(one, v_max(zero, FN(mad)(half, l[0], half))), poison);
    *v = v_add(v_min(one, v_max(zero, FN(mad)(half, l[1], half))), poison);
}

/* ((a - a) + (b - b)) + (c - c): 0 for finite lanes, NaN otherwise */
static inline tg_v FN(poison)(tg_v a, tg_v b, tg_v c)
{
    return v_add(v_add(v_sub(a, a), v_sub(b, b)), v_sub(c, c));
}

static inline void FN(sphere_stage)(const tg_plan *p, tg_block *b, size_t n, float cz)
{
    tg_v z2 = v_set1(p->sphere_zw[0]), w2 = v_set1(p->sphere_zw[1]), off = v_set1(cz);
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v rx = v_load(b->rx + i), ry = v_load(b->ry + i), rz = v_load(b->rz + i);
        tg_v u, v;
        FN(sphere)(rx, ry, v_add(rz, off), FN(poison)(rx, ry, rz), &u, &v);
        v_store(b->o[0] + i, u);
        v_store(b->o[1] + i, v);
        v_store(b->o[2] + i, z2);
        v_store(b->o[3] + i, w2);
    }
}

/* rz + 1 (GL) and rz - 1 == rz + (-1) (LH mirror; IEEE a - b is a + (-b) exactly). */
static void FN(st_sphere_gl)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(sphere_stage)(p, b, n, 1.0f);
}

static void FN(st_sphere_lh)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(sphere_stage)(p, b, n, -1.0f);
}

/* ref.c's tg_sphere_local_robust: eye vector, local reflection and sphere map in one. */
static inline void FN(sphere_local_robust)(tg_v px, tg_v py, tg_v pz, tg_v nx, tg_v ny, tg_v nz,
                                        tg_v sg, tg_v *u, tg_v *v)
{
    /* ref.c's tg_prescale_unit: (P * k) * 0.25, largest component into [0.5, 1) */
    tg_v k = FN(prescale)(px, py, pz), q = v_set1(0.25f);
    tg_v x = v_mul(v_mul(px, k), q), y = v_mul(v_mul(py, k), q), z = v_mul(v_mul(pz, k), q);
#if TG_TIER == 0
    tg_v len = v_sqrt(FN(dot3)(x, y, z, x, y, z));
#else
    /* len = l2 * (1/len), the estimate giving 0 for 0 */
    tg_v l2 = FN(dot3)(x, y, z, x, y, z);
    tg_v len = v_mul(l2, FN(rlen)(x, y, z));
#endif
    /* d = N.P; R' = P - 2d N */
    tg_v d = FN(dot3)(nx, ny, nz, x, y, z);
    tg_v d2 = v_add(d, d);
    tg_v rx = FN(nmad)(d2, nx, x), ry = FN(nmad)(d2, ny, y), rz = FN(nmad)(d2, nz, z);
    tg_v c = v_add(rz, v_mul(sg, len)); /* rz + (sgn * len) */
    FN(sphere)(rx, ry, c, FN(poison)(rx, ry, c), u, v);
}

/* ref.c's tg_sphere_lean_uv: the sphere map of (rx, ry, c) with q = |(rx, ry, c)|^2 > 0. The
 * exact tier as ref.c: r = 1/sqrt(q), u = 0.5 (rx r) + 0.5. The fast tier: r = 0.5/sqrt(q)
 * (IEEE sqrt and division run on the divider, beside the multiply pipes every other operation
 * here competes for: as fast as an estimate refined by Newton-Raphson, and more accurate),
 * u = rx r + 0.5 fused; approx: the raw estimate. Clamped. */
static inline void FN(sphere_lean_uv)(tg_v rx, tg_v ry, tg_v q, tg_v *u, tg_v *v)
{
    tg_v half = v_set1(0.5f), zero = v_set1(0.0f), one = v_set1(1.0f);
#if TG_TIER == 0
    tg_v r = v_div(one, v_sqrt(q));
    *u = v_min(one, v_max(zero, v_add(v_mul(half, v_mul(rx, r)), half)));
    *v = v_min(one, v_max(zero, v_add(v_mul(half, v_mul(ry, r)), half)));
#else
#if TG_TIER == 1
    tg_v r = v_div(half, v_sqrt(q));
#else
    tg_v r = v_mul(half, v_rsqrt_est(q));
#endif
    *u = v_min(one, v_max(zero, FN(mad)(rx, r, half)));
    *v = v_min(one, v_max(zero, FN(mad)(ry, r, half)));
#endif
}

/* ref.c's tg_sphere_local: the lean formulas in every lane, and the robust ones
 * (sphere_local_robust) blended in for the lanes outside the lean range, when there are any.
 * Exact tier: Mesa's order, u = P (1/|P|), t = 2 (N.u), v = (ux - t nx, uy - t ny,
 * (sgn - t nz) + uz), lean where |P|^2 and q = |v|^2 are in (2^-100, 2^100). Fast and approx:
 * R' = P - 2(N.P)N and v = R' + sgn |P| (0,0,1) (the eye vector's length cancels), lean where
 * |P|^2 is in (2^-40, 2^40) and q in (2^-100, 2^100). Nothing overflows or underflows there
 * (N needs no test of its own: a huge, infinite or NaN N makes q huge or NaN; NaN fails every
 * comparison). A lane's result depends on that lane alone. */
/* The lean part of sphere_local_vec: v's x, y and q = |v|^2; returns the lanes inside the lean
 * range. */
static inline tg_m FN(sphere_lean_core)(tg_v px, tg_v py, tg_v pz, tg_v nx, tg_v ny, tg_v nz,
                                        tg_v sg, tg_v *rx, tg_v *ry, tg_v *q)
{
#if TG_TIER == 0
    /* ref.c's tg_sphere_local: Mesa's order, u = P/|P| first */
    tg_v l2 = FN(dot3)(px, py, pz, px, py, pz);
    tg_m ok = FN(within)(l2, 0x1p-100f, 0x1p100f);
    tg_v inv = v_div(v_set1(1.0f), v_sqrt(l2));
    tg_v ux = v_mul(px, inv), uy = v_mul(py, inv), uz = v_mul(pz, inv);
    tg_v d = FN(dot3)(nx, ny, nz, ux, uy, uz);
    tg_v t = v_add(d, d);
    *rx = v_sub(ux, v_mul(t, nx)), *ry = v_sub(uy, v_mul(t, ny));
    tg_v c = v_add(v_sub(sg, v_mul(t, nz)), uz);
    *q = FN(dot3)(*rx, *ry, c, *rx, *ry, c);
    return v_mand(ok, FN(within)(*q, 0x1p-100f, 0x1p100f));
#else
    tg_v l2 = FN(dot3)(px, py, pz, px, py, pz);
    tg_m ok = FN(within)(l2, 0x1p-40f, 0x1p40f);
    tg_v len = v_sqrt(l2);
    tg_v d = FN(dot3)(nx, ny, nz, px, py, pz);
    tg_v d2 = v_add(d, d);
    *rx = FN(nmad)(d2, nx, px), *ry = FN(nmad)(d2, ny, py);
    tg_v c = FN(mad)(sg, len, FN(nmad)(d2, nz, pz));
    *q = FN(dot3)(*rx, *ry, c, *rx, *ry, c);
    return v_mand(ok, FN(within)(*q, 0x1p-100f, 0x1p100f));
#endif
}

/* The sphere map from the lean core's results, the robust formulas blended in for the lanes
 * outside the lean range (pad: lanes that are a tail's padding, never a reason to). */
static inline void FN(sphere_local_finish)(tg_v px, tg_v py, tg_v pz, tg_v nx, tg_v ny, tg_v nz,
                                           tg_v sg, tg_m ok, unsigned pad, tg_v rx, tg_v ry,
                                           tg_v q, tg_v *u, tg_v *v)
{
    FN(sphere_lean_uv)(rx, ry, q, u, v);
    if ((v_mask_bits(ok) | pad) != (1u << TG_VW) - 1u) {
        tg_v ru, rv;
        FN(sphere_local_robust)(px, py, pz, nx, ny, nz, sg, &ru, &rv);
        *u = v_sel(ok, *u, ru);
        *v = v_sel(ok, *v, rv);
    }
}

static inline void FN(sphere_local_vec)(tg_v px, tg_v py, tg_v pz, tg_v nx, tg_v ny, tg_v nz,
                                        tg_v sg, unsigned nvalid, tg_v *u, tg_v *v)
{
    const unsigned pad = ((1u << TG_VW) - 1u) & ~((1u << nvalid) - 1u);
    tg_v rx, ry, q;
    tg_m ok = FN(sphere_lean_core)(px, py, pz, nx, ny, nz, sg, &rx, &ry, &q);
    FN(sphere_local_finish)(px, py, pz, nx, ny, nz, sg, ok, pad, rx, ry, q, u, v);
}

static inline void FN(sphere_local_stage)(const tg_plan *p, tg_block *b, size_t n, float sgn)
{
    tg_v z2 = v_set1(p->sphere_zw[0]), w2 = v_set1(p->sphere_zw[1]), sg = v_set1(sgn);
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v u, v;
        unsigned nv = n - i < TG_VW ? (unsigned)(n - i) : TG_VW;
        FN(sphere_local_vec)(v_load(b->px + i), v_load(b->py + i), v_load(b->pz + i),
                             v_load(b->cx + i), v_load(b->cy + i), v_load(b->cz + i), sg, nv,
                             &u, &v);
        v_store(b->o[0] + i, u);
        v_store(b->o[1] + i, v);
        v_store(b->o[2] + i, z2);
        v_store(b->o[3] + i, w2);
    }
}

static void FN(st_sphere_gl_local)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(sphere_local_stage)(p, b, n, 1.0f);
}

static void FN(st_sphere_lh_local)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(sphere_local_stage)(p, b, n, -1.0f);
}

/* Plain copies go through memcpy: the C library's copy is as fast as any loop here. */
static void FN(st_src_tex)(const tg_plan *p, tg_block *b, size_t n)
{
    (void)p;
    for (int c = 0; c < 4; c++)
        memcpy(b->o[c], b->t[c], FN(lanes)(n) * sizeof(float));
}

static inline void FN(src_vec)(const tg_plan *p, tg_block *b, size_t n, const float *x,
                               const float *y, const float *z)
{
    size_t bytes = FN(lanes)(n) * sizeof(float);
    memcpy(b->o[0], x, bytes);
    memcpy(b->o[1], y, bytes);
    memcpy(b->o[2], z, bytes);
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW)
        v_store(b->o[3] + i, v_set1(p->src_w));
}

static void FN(st_src_normal)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(src_vec)(p, b, n, b->cx, b->cy, b->cz);
}

static void FN(st_src_position)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(src_vec)(p, b, n, b->px, b->py, b->pz);
}

static void FN(st_src_reflect)(const tg_plan *p, tg_block *b, size_t n)
{
    FN(src_vec)(p, b, n, b->rx, b->ry, b->rz);
}

/* The SDK sample's tu = 0.5*(1 + (((nx*m11) + (ny*m21)) + (nz*m31))), tv likewise with 1 - .
 * The 0.5*(...) product stays a plain multiply in every tier: it is exact. */
static inline void FN(sdk_uv)(const float *m, tg_v nx, tg_v ny, tg_v nz, tg_v *tu, tg_v *tv)
{
    tg_v half = v_set1(0.5f), one = v_set1(1.0f);
    *tu = v_mul(half, v_add(one, FN(sdk_row3)(nx, ny, nz, m[0], m[4], m[8])));
    *tv = v_mul(half, v_sub(one, FN(sdk_row3)(nx, ny, nz, m[1], m[5], m[9])));
}

/* ref.c's tg_sdk_uv_half: from h = 0.5*m, tu = d_u + 0.5, tv = 0.5 - d_v. */
static inline void FN(sdk_uv_half)(const float *h, tg_v nx, tg_v ny, tg_v nz, tg_v *tu,
                                   tg_v *tv)
{
    tg_v half = v_set1(0.5f);
#if TG_TIER == 0
    *tu = v_add(FN(sdk_row3)(nx, ny, nz, h[0], h[4], h[8]), half);
    *tv = v_sub(half, FN(sdk_row3)(nx, ny, nz, h[1], h[5], h[9]));
#else
    /* fast and approx: the 0.5 folded into a chain of three fused multiply-adds */
    *tu = FN(mad)(nz, v_set1(h[8]), FN(mad)(ny, v_set1(h[4]), FN(mad)(nx, v_set1(h[0]), half)));
    *tv = FN(nmad)(nz, v_set1(h[9]),
                   FN(nmad)(ny, v_set1(h[5]), FN(nmad)(nx, v_set1(h[1]), half)));
#endif
}

static inline tg_v FN(sdk_z)(const float *m, tg_v nx, tg_v ny, tg_v nz)
{
    return FN(sdk_row3)(nx, ny, nz, m[2], m[6], m[10]);
}

static void FN(st_sdk)(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->sdk_half;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v tu, tv;
        FN(sdk_uv_half)(m, v_load(b->nx + i), v_load(b->ny + i), v_load(b->nz + i), &tu, &tv);
        v_store(b->o[0] + i, tu);
        v_store(b->o[1] + i, tv);
        v_store(b->o[2] + i, v_set1(0.0f));
        v_store(b->o[3] + i, v_set1(1.0f));
    }
}

/* The legacy z-check as a lane mask: skip[] records it for the store. */
static void FN(st_sdk_legacy)(const tg_plan *p, tg_block *b, size_t n)
{
    const float *m = p->wv[0];
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v nx = v_load(b->nx + i), ny = v_load(b->ny + i), nz = v_load(b->nz + i);
        unsigned bits = v_mask_bits(v_gt(FN(sdk_z)(m, nx, ny, nz), v_set1(0.0f)));
        for (unsigned j = 0; j < TG_VW; j++)
            b->skip[i + j] = (unsigned char)((bits >> j) & 1u);
        tg_v tu, tv;
        FN(sdk_uv)(m, nx, ny, nz, &tu, &tv);
        v_store(b->o[0] + i, tu);
        v_store(b->o[1] + i, tv);
        v_store(b->o[2] + i, v_set1(0.0f));
        v_store(b->o[3] + i, v_set1(1.0f));
    }
}

/* GL_EYE_LINEAR: ((px*p0) + (py*p1)) + ((pz*p2) + (pw*p3)) */
static inline tg_v FN(vs_eye_linear)(const float *pl, tg_v px, tg_v py, tg_v pz, tg_v pw)
{
    tg_v lo = FN(mad)(px, v_set1(pl[0]), v_mul(py, v_set1(pl[1])));
    tg_v hi = FN(mad)(pz, v_set1(pl[2]), v_mul(pw, v_set1(pl[3])));
    return v_add(lo, hi);
}

static void FN(st_gl_coords)(const tg_plan *p, tg_block *b, size_t n)
{
    for (int c = 0; c < 4; c++) {
        const float *pl = p->planes[c];
        float *o = b->o[c];
        const float *src = NULL;
        switch (p->gl_mode[c]) {
        case TG_GL_NONE:
            src = b->t[c];
            break;
        case TG_GL_OBJECT_LINEAR:
            for (size_t i = 0; i < FN(lanes)(n); i += TG_VW)
                v_store(o + i, FN(plane4)(v_load(b->x + i), v_load(b->y + i), v_load(b->z + i),
                                        pl[0], pl[1], pl[2], pl[3]));
            break;
        case TG_GL_EYE_LINEAR:
            /* ((px*p0) + (py*p1)) + ((pz*p2) + (pw*p3)) */
            for (size_t i = 0; i < FN(lanes)(n); i += TG_VW)
                v_store(o + i, FN(vs_eye_linear)(pl, v_load(b->px + i), v_load(b->py + i),
                                                 v_load(b->pz + i), v_load(b->pw + i)));
            break;
        case TG_GL_NORMAL_MAP:
            src = c == 0 ? b->cx : c == 1 ? b->cy : b->cz;
            break;
        case TG_GL_REFLECTION_MAP:
            src = c == 0 ? b->rx : c == 1 ? b->ry : b->rz;
            break;
        default: /* SPHERE_MAP: written by the sphere stage */
            break;
        }
        if (src)
            memcpy(o, src, FN(lanes)(n) * sizeof(float));
    }
}

static void FN(st_texmat)(const tg_plan *p, tg_block *b, size_t n)
{
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v o[4] = {v_load(b->o[0] + i), v_load(b->o[1] + i), v_load(b->o[2] + i),
                     v_load(b->o[3] + i)};
        FN(vs_texmat)(p->tex, p->tex_outputs, o);
        for (int c = 0; c < 4; c++)
            v_store(b->o[c] + i, o[c]);
    }
}

static void FN(st_project)(const tg_plan *p, tg_block *b, size_t n)
{
    uint32_t k = p->project_count;
    for (size_t i = 0; i < FN(lanes)(n); i += TG_VW) {
        tg_v o[4];
        for (uint32_t c = 0; c < 4; c++)
            o[c] = v_load(b->o[c] + i);
        FN(vs_project)(k, p->project_keep, o);
        for (uint32_t c = 0; c < 4; c++)
            v_store(b->o[c] + i, o[c]);
    }
}

/* ----------------------------------------------------------------------------------------- */
/* Fused kernels over caller SoA memory. */

/* Loads and stores of n_here (1..TG_VW) floats of caller memory: masked (AVX-512 k-masks,
 * which never touch the lanes left out) or through a stack tile (SSE2, AVX2). */
/* Tails: every vector layer has partial loads and stores that touch only [p, p + n). */
static inline tg_v FN(load_part)(const float *p, unsigned n_here)
{
    if (n_here == TG_VW)
        return v_loadu(p);
    return v_loadu_n(p, n_here);
}

static inline void FN(store_part)(float *p, tg_v a, unsigned n_here)
{
    if (n_here == TG_VW) {
        v_storeu(p, a);
        return;
    }
    v_storeu_n(p, a, n_here);
}

/* Block copies (tg_copy_fn): whole vectors, the tail through load_part (cleared lanes) and one
 * whole-vector store; past it, zero vectors up to TG_LANES. */
static void FN(copy_in)(float *dst, const float *src, size_t m)
{
    size_t i = 0;
    for (; i + TG_VW <= m; i += TG_VW)
        v_store(dst + i, v_loadu(src + i));
    if (i < m) {
        v_store(dst + i, FN(load_part)(src + i, (unsigned)(m - i)));
        i += TG_VW;
    }
    for (; i % TG_LANES; i += TG_VW)
        v_store(dst + i, v_set1(0.0f));
}

static void FN(copy_out)(float *dst, const float *src, size_t m)
{
    size_t i = 0;
    for (; i + TG_VW <= m; i += TG_VW)
        v_storeu(dst + i, v_load(src + i));
    if (i < m)
        FN(store_part)(dst + i, v_load(src + i), (unsigned)(m - i));
}

/* One vector of the SDK mapping at i, with n_here (1..TG_VW) valid lanes. With a full vector
 * the loads and stores go straight to caller memory; only a tail uses load_part/store_part. */
static inline void FN(sdk_vec)(const float *m, const tg_soa_in *in, const tg_soa_out *out,
                               size_t i, unsigned n_here, int legacy)
{
    tg_v nx = FN(load_part)(in->nx + i, n_here), ny = FN(load_part)(in->ny + i, n_here);
    tg_v nz = FN(load_part)(in->nz + i, n_here);
    tg_v res[4];
    if (legacy)
        FN(sdk_uv)(m, nx, ny, nz, &res[0], &res[1]);
    else
        FN(sdk_uv_half)(m, nx, ny, nz, &res[0], &res[1]);
    res[2] = v_set1(0.0f), res[3] = v_set1(1.0f);
    if (!legacy) {
        for (uint32_t c = 0; c < out->count; c++)
            FN(store_part)(out->c[c] + i, res[c], n_here);
        return;
    }
    /* LEGACY: keep the old values where nz' > 0 (write where !(nz' > 0), NaN included, as the
     * scalar `if (z > 0) continue;` does), with a masked store. */
    tg_m wm = v_ngt(FN(sdk_z)(m, nx, ny, nz), v_set1(0.0f));
    unsigned write = v_mask_bits(wm) & ((1u << n_here) - 1u);
    if (write == (1u << TG_VW) - 1u) {
        for (uint32_t c = 0; c < out->count; c++)
            v_storeu(out->c[c] + i, res[c]);
        return;
    }
#ifdef TG_HAVE_MASKED
    for (uint32_t c = 0; c < out->count; c++)
        v_storeu_mask(out->c[c] + i, (tg_m)write, res[c]);
#else
    if (n_here == TG_VW) {
        for (uint32_t c = 0; c < out->count; c++)
            v_storeu_mask(out->c[c] + i, wm, res[c]);
        return;
    }
    _Alignas(64) float t[TG_VW];
    for (uint32_t c = 0; c < out->count; c++) {
        v_store(t, res[c]);
        for (unsigned j = 0; j < n_here; j++)
            if (write & (1u << j))
                out->c[c][i + j] = t[j];
    }
#endif
}

/* The SDK mapping's main loop over full vectors [i, end): local copies of the matrix and the
 * pointers, so the compiler knows the output stores alias neither (no reloads, no
 * re-broadcasts per vector). STREAM selects non-temporal stores (aligned addresses). */
#define TG_SDK_LOOP(STORE)                                                                         \
    do {                                                                                           \
        for (; i + TG_VW <= end; i += TG_VW) {                                                     \
            tg_v tu, tv;                                                                           \
            FN(sdk_uv_half)(m, v_loadu(nxp + i), v_loadu(nyp + i), v_loadu(nzp + i), &tu, &tv);   \
            STORE(o0 + i, tu);                                                                     \
            STORE(o1 + i, tv);                                                                     \
            if (cnt > 2)                                                                           \
                STORE(o2 + i, zero);                                                               \
            if (cnt > 3)                                                                           \
                STORE(o3 + i, one);                                                                \
        }                                                                                          \
    } while (0)

static void FN(fused_sdk)(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                          int stream)
{
    if (n < TG_VW) { /* small calls: one partial vector, none of the loop's set-up */
        if (n)
            FN(sdk_vec)(p->sdk_half, in, out, 0, (unsigned)n, 0);
        return;
    }
    float m[12];
    memcpy(m, p->sdk_half, sizeof m);
    const float *nxp = in->nx, *nyp = in->ny, *nzp = in->nz;
    float *o0 = out->c[0], *o1 = out->c[1], *o2 = out->c[2], *o3 = out->c[3];
    const uint32_t cnt = out->count;
    const tg_v zero = v_set1(0.0f), one = v_set1(1.0f);
    size_t i = 0, end = n;
    /* Streaming needs aligned stores: only when every output has the same misalignment,
     * after peeling the head up to the first aligned vertex. */
    uintptr_t mis = (uintptr_t)o0 % (TG_VW * sizeof(float));
    for (uint32_t c = 1; c < cnt; c++)
        if ((uintptr_t)out->c[c] % (TG_VW * sizeof(float)) != mis)
            stream = 0;
    if (stream && n >= 2 * TG_VW) {
        size_t head = mis ? (TG_VW * sizeof(float) - mis) / sizeof(float) : 0;
        if (head)
            FN(sdk_vec)(m, in, out, 0, (unsigned)head, 0);
        i = head;
        TG_SDK_LOOP(v_stream);
        _mm_sfence();
    } else {
        TG_SDK_LOOP(v_storeu);
    }
    if (i < n)
        FN(sdk_vec)(m, in, out, i, (unsigned)(n - i), 0);
}
#undef TG_SDK_LOOP

/* LEGACY: the SDK loop's z-check as a masked store; never streams (it is the comparison). */
static void FN(fused_sdk_legacy)(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                                 size_t n, int stream)
{
    (void)stream;
    float m[12];
    memcpy(m, p->wv[0], sizeof m);
    tg_soa_in li = *in;
    tg_soa_out lo = *out;
    size_t i = 0;
    for (; i + TG_VW <= n; i += TG_VW)
        FN(sdk_vec)(m, &li, &lo, i, TG_VW, 1);
    if (i < n)
        FN(sdk_vec)(m, &li, &lo, i, (unsigned)(n - i), 1);
}

/* The whole sphere-map plan (transform-position, transform-normal, [normalize | rescale],
 * eye-reflect-spheremap) straight from caller SoA memory: the same per-vector arithmetic as
 * the stages, so the result is bit-identical to the block path. Components 2 and 3 are the
 * plan's constants (tg_plan.sphere_fused_zw). */

/* The camera-space position and normal (normalized or rescaled as the plan says) of one
 * vector's object-space inputs. */
static inline __attribute__((always_inline)) void
FN(sphere_camera)(const tg_sphere_consts *p, tg_v x, tg_v y, tg_v z, tg_v nx, tg_v ny, tg_v nz,
                  tg_v *px, tg_v *py, tg_v *pz, tg_v *cx, tg_v *cy, tg_v *cz)
{
    FN(vs_position3)(p->wv, x, y, z, px, py, pz);
    FN(vs_normal)(p->nm, nx, ny, nz, cx, cy, cz);
    if (p->norm == 1)
        FN(normalize3)(cx, cy, cz);
    else if (p->norm == 2)
        FN(vs_rescale)(p->rescale, cx, cy, cz);
}

static inline void FN(sphere_soa_vec)(const tg_sphere_consts *p, const tg_soa_in *in, float *const o[4],
                                      uint32_t cnt, size_t i, unsigned nh, tg_v sg)
{
    tg_v x = FN(load_part)(in->x + i, nh), y = FN(load_part)(in->y + i, nh);
    tg_v z = FN(load_part)(in->z + i, nh);
    tg_v nx = FN(load_part)(in->nx + i, nh), ny = FN(load_part)(in->ny + i, nh);
    tg_v nz = FN(load_part)(in->nz + i, nh);
    tg_v px, py, pz, cx, cy, cz;
    FN(sphere_camera)(p, x, y, z, nx, ny, nz, &px, &py, &pz, &cx, &cy, &cz);
    tg_v r[4];
    FN(sphere_local_vec)(px, py, pz, cx, cy, cz, sg, nh, &r[0], &r[1]);
    r[2] = v_set1(p->zw[0]), r[3] = v_set1(p->zw[1]);
    for (uint32_t c = 0; c < cnt; c++)
        FN(store_part)(o[c] + i, r[c], nh);
}

/* The first half of one full vector's sphere map, straight from caller memory: the transforms,
 * the normalization and the lean core (R', q and the lanes in the lean range). */
static inline tg_m FN(sphere_core_at)(const tg_sphere_consts *p, const tg_soa_in *in, size_t j,
                                      tg_v sg, tg_v *rx, tg_v *ry, tg_v *q)
{
    tg_v x = v_loadu(in->x + j), y = v_loadu(in->y + j), z = v_loadu(in->z + j);
    tg_v nx = v_loadu(in->nx + j), ny = v_loadu(in->ny + j), nz = v_loadu(in->nz + j);
    tg_v px, py, pz, cx, cy, cz;
    FN(sphere_camera)(p, x, y, z, nx, ny, nz, &px, &py, &pz, &cx, &cy, &cz);
    return FN(sphere_lean_core)(px, py, pz, cx, cy, cz, sg, rx, ry, q);
}

/* A vector with lanes outside the lean range: sphere_soa_vec from the start (the same
 * operations, so the same bits as finishing the core's results with the robust blend). */
static __attribute__((noinline)) void FN(sphere_redo)(const tg_sphere_consts *p,
                                                      const tg_soa_in *in, float *const o[4],
                                                      uint32_t cnt, size_t j, tg_v sg)
{
    FN(sphere_soa_vec)(p, in, o, cnt, j, TG_VW, sg);
}

/* The second half: the sphere map of the core's results, stored straight to the outputs. */
static inline void FN(sphere_finish_at)(const tg_sphere_consts *p, const tg_soa_in *in,
                                        float *const o[4], uint32_t cnt, size_t j, tg_v sg,
                                        tg_m ok, tg_v rx, tg_v ry, tg_v q)
{
    if (v_mask_bits(ok) != (1u << TG_VW) - 1u) {
        FN(sphere_redo)(p, in, o, cnt, j, sg);
        return;
    }
    tg_v u, v;
    FN(sphere_lean_uv)(rx, ry, q, &u, &v);
    v_storeu(o[0] + j, u);
    if (cnt > 1)
        v_storeu(o[1] + j, v);
    if (cnt > 2)
        v_storeu(o[2] + j, v_set1(p->zw[0]));
    if (cnt > 3)
        v_storeu(o[3] + j, v_set1(p->zw[1]));
}

/* local copies of what the sphere kernel reads: the output stores cannot alias them */
static inline void FN(sphere_consts_of)(const tg_plan *p, tg_sphere_consts *lp)
{
    memcpy(lp->wv, p->wv[0], sizeof lp->wv);
    memcpy(lp->nm, p->nm[0], sizeof lp->nm);
    lp->rescale = p->rescale;
    lp->zw[0] = p->sphere_fused_zw[0], lp->zw[1] = p->sphere_fused_zw[1];
    lp->norm = p->sphere_norm;
}

/* Calls of fewer than two vectors: the one-vector loop alone, in a function of its own (a small
 * stack frame: the pipelined loop's spills are not set up). */
static __attribute__((noinline)) void FN(sphere_small)(const tg_plan *p, const tg_soa_in *in,
                                                       const tg_soa_out *out, size_t n)
{
    tg_sphere_consts lp;
    FN(sphere_consts_of)(p, &lp);
    float *const o[4] = {out->c[0], out->c[1], out->c[2], out->c[3]};
    const tg_v sg = v_set1(p->sphere_sign);
    size_t i = 0;
    for (; i + TG_VW <= n; i += TG_VW)
        FN(sphere_soa_vec)(&lp, in, o, out->count, i, TG_VW, sg);
    if (i < n)
        FN(sphere_soa_vec)(&lp, in, o, out->count, i, (unsigned)(n - i), sg);
}

static void FN(fused_sphere)(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                             size_t n, int stream)
{
    (void)stream;
    if (n < 2 * TG_VW) {
        if (n) {
            FN(sphere_small)(p, in, out, n);
            v_zeroupper(); /* sphere_small is a direct call: see v_zeroupper */
        }
        return;
    }
    tg_sphere_consts lp;
    FN(sphere_consts_of)(p, &lp);
    tg_soa_in li = *in;
    float *const o[4] = {out->c[0], out->c[1], out->c[2], out->c[3]};
    const uint32_t cnt = out->count;
    const tg_v sg = v_set1(p->sphere_sign);
    /* Software-pipelined: each step starts the next vector's core before it finishes this
     * one, so the out-of-order window holds two vectors' independent work instead of one
     * vector's 80-cycle chain (transforms, square root, square root, division). */
    tg_v rx, ry, q;
    tg_m ok = FN(sphere_core_at)(&lp, &li, 0, sg, &rx, &ry, &q);
    size_t i = 0;
    for (; i + 2 * TG_VW <= n; i += TG_VW) {
        tg_v rx1, ry1, q1;
        tg_m ok1 = FN(sphere_core_at)(&lp, &li, i + TG_VW, sg, &rx1, &ry1, &q1);
        FN(sphere_finish_at)(&lp, &li, o, cnt, i, sg, ok, rx, ry, q);
        rx = rx1, ry = ry1, q = q1, ok = ok1;
    }
    FN(sphere_finish_at)(&lp, &li, o, cnt, i, sg, ok, rx, ry, q);
    i += TG_VW;
    if (i < n)
        FN(sphere_soa_vec)(&lp, &li, o, cnt, i, (unsigned)(n - i), sg);
    v_zeroupper(); /* GCC may split this part into a local function it tail-calls */
}


/* The SDK mapping over interleaved vertices: a vector of normals is gathered into a small
 * aligned tile, mapped, and (tu, tv, 0, 1)'s first `count` components scattered back. LEGACY
 * writes only the lanes whose z-check passes. */
static inline void FN(sdk_aos)(const tg_plan *p, const tg_aos_io *io, size_t n, int legacy)
{
    float m[12];
    memcpy(m, legacy ? p->wv[0] : p->sdk_half, sizeof m);
    const unsigned char *src = io->nrm;
    unsigned char *dst = io->dst;
    const size_t ns = io->nstride, ds = io->dstride;
    const uint32_t cnt = io->count;
    for (size_t i = 0; i < n; i += TG_VW) {
        unsigned lanes = n - i < TG_VW ? (unsigned)(n - i) : TG_VW;
        _Alignas(64) float t[3][TG_VW];
        _Alignas(64) float r[4][TG_VW];
        for (unsigned j = 0; j < TG_VW; j++) {
            float v[3] = {0.0f, 0.0f, 0.0f};
            if (j < lanes)
                memcpy(v, src + (i + j) * ns, sizeof v);
            t[0][j] = v[0], t[1][j] = v[1], t[2][j] = v[2];
        }
        tg_v nx = v_load(t[0]), ny = v_load(t[1]), nz = v_load(t[2]);
        tg_v tu, tv;
        if (legacy)
            FN(sdk_uv)(m, nx, ny, nz, &tu, &tv);
        else
            FN(sdk_uv_half)(m, nx, ny, nz, &tu, &tv);
        v_store(r[0], tu);
        v_store(r[1], tv);
        unsigned write = (1u << lanes) - 1u;
        if (legacy)
            write &= v_mask_bits(v_ngt(FN(sdk_z)(m, nx, ny, nz), v_set1(0.0f)));
        /* fixed-size copies per count, so each is a plain store rather than a memcpy call */
        for (unsigned j = 0; j < lanes; j++) {
            if (!(write & (1u << j)))
                continue;
            float o[4] = {r[0][j], r[1][j], 0.0f, 1.0f};
            unsigned char *d = dst + (i + j) * ds;
            switch (cnt) {
            case 2:
                memcpy(d, o, 2 * sizeof(float));
                break;
            case 3:
                memcpy(d, o, 3 * sizeof(float));
                break;
            case 4:
                memcpy(d, o, 4 * sizeof(float));
                break;
            default:
                memcpy(d, o, sizeof(float));
                break;
            }
        }
    }
}

#ifdef TG_HAVE_MASKED
/* The SDK mapping over D3D-style 32-byte vertices (position, normal at +12, (tu, tv) at +24:
 * stride 32, two components): two vertices per 64-byte vector, read with a masked load of the
 * normals' lanes only and written with a masked store of (tu, tv) only, so no byte outside the
 * declared streams is touched. Records are addressed by integer (with the normal at a buffer's
 * start the record begins before the buffer, a pointer C does not allow; only the masked lanes
 * are touched).
 *
 * Each 128-bit lane of a record vector holds [x y z nx] or [ny nz tu tv]. Four vertices (two
 * vectors a, b) at a time: one two-source permute brings the four nx under the second kind of
 * lane, two in-lane shuffles the four ny and nz, so that lanes 4-7 hold (a0, a0, b0, b0) and
 * lanes 12-15 (a1, a1, b1, b1) of each component; three multiplies against the coefficients
 * (column 0 under tu, column 1 negated under tv) give [tu_a tv_a tu_b tv_b] there: b's record
 * takes them as they are, a's with a masked store 8 bytes further on. Per four vertices: one
 * cross-lane and two in-lane shuffles, where a copy of the same bytes needs two cross-lane
 * ones.
 *
 * The arithmetic is sdk_uv_half's: exact d = ((nx h_c) + (ny h_c')) + (nz h_c''), tu = d + 0.5
 * and tv = (-d) + 0.5 == 0.5 - d (negating a coefficient negates the rounded products and
 * sums exactly); fast the chains of fused multiply-adds, fma(a, -b, c) == c - a*b rounded
 * once. Bit-identical to the SoA kernels in every tier. */
static inline tg_v FN(sdk_rec32_uv)(tg_v x, tg_v y, tg_v z, tg_v cx, tg_v cy, tg_v cz,
                                    tg_v half)
{
#if TG_TIER == 0
    return v_add(v_add(v_add(v_mul(x, cx), v_mul(y, cy)), v_mul(z, cz)), half);
#else
    return FN(mad)(z, cz, FN(mad)(y, cy, FN(mad)(x, cx, half)));
#endif
}

/* Two records at rec (kin: the normals' lanes, kout: (tu, tv)'s; halved for a last single
 * record). */
static inline void FN(sdk_rec32_pair)(uintptr_t rec, __mmask16 kin, __mmask16 kout, tg_v cx,
                                      tg_v cy, tg_v cz, tg_v half)
{
    const __m512i ix = _mm512_setr_epi32(0, 0, 0, 0, 0, 0, 3, 3, 0, 0, 0, 0, 0, 0, 11, 11);
    tg_v a = _mm512_maskz_loadu_ps(kin, (const void *)rec);
    tg_v x = _mm512_permutexvar_ps(ix, a), y = _mm512_permute_ps(a, 0x00);
    tg_v z = _mm512_permute_ps(a, 0x55);
    /* lanes 6, 7 (and 14, 15): [tu tv] */
    tg_v r = FN(sdk_rec32_uv)(x, y, z, cx, cy, cz, half);
    _mm512_mask_storeu_ps((void *)rec, kout, r);
}

/* Four records at rec. */
static inline void FN(sdk_rec32_quad)(uintptr_t rec, __m512i ix, tg_v cx, tg_v cy, tg_v cz,
                                      tg_v half)
{
    tg_v a = _mm512_maskz_loadu_ps(0x3838, (const void *)rec);
    tg_v b = _mm512_maskz_loadu_ps(0x3838, (const void *)(rec + 64));
    tg_v x = _mm512_permutex2var_ps(a, ix, b);
    tg_v y = _mm512_shuffle_ps(a, b, 0x00), z = _mm512_shuffle_ps(a, b, 0x55);
    tg_v r = FN(sdk_rec32_uv)(x, y, z, cx, cy, cz, half); /* [tu_a tv_a tu_b tv_b] */
    _mm512_mask_storeu_ps((void *)(rec + 64), 0xC0C0, r);
    /* a's pairs sit two lanes early (lanes 4, 5 and 12, 13): stored 8 bytes later instead of
     * shuffled (the masked-off lanes 14, 15 would fall on b's first record) */
    _mm512_mask_storeu_ps((void *)(rec + 8), 0x3030, r);
}

static inline void FN(sdk_aos_rec32)(const float *h, const tg_aos_io *io, size_t n)
{
    /* lanes 4, 5 from a's nx (lane 3), 6, 7 from b's (3 + 16); 12-15 likewise from lane 11 */
    const __m512i ix = _mm512_setr_epi32(3, 3, 3, 3, 3, 3, 19, 19, 11, 11, 11, 11, 11, 11, 27, 27);
    /* [column 0, -column 1] twice per 128-bit lane */
#define TG_C2(a, b) _mm512_setr_ps(a, b, a, b, a, b, a, b, a, b, a, b, a, b, a, b)
    const tg_v cx = TG_C2(h[0], -h[1]), cy = TG_C2(h[4], -h[5]), cz = TG_C2(h[8], -h[9]);
#undef TG_C2
    const tg_v half = v_set1(0.5f);
    uintptr_t rec = (uintptr_t)io->dst - 24; /* the vertex record's start (never accessed) */
    size_t i = 0;
    for (; i + 4 <= n; i += 4, rec += 128)
        FN(sdk_rec32_quad)(rec, ix, cx, cy, cz, half);
    if (i + 2 <= n) {
        FN(sdk_rec32_pair)(rec, 0x3838, 0xC0C0, cx, cy, cz, half);
        i += 2, rec += 64;
    }
    if (i < n)
        FN(sdk_rec32_pair)(rec, 0x38, 0xC0, cx, cy, cz, half);
    v_zeroupper(); /* GCC may split its caller into a local function it tail-calls */
}
#endif

static void FN(fused_aos_sdk)(const tg_plan *p, const tg_aos_io *io, size_t n)
{
#ifdef TG_HAVE_MASKED
    if (io->nstride == 32 && io->dstride == 32 && io->count == 2 && io->dst == io->nrm + 12 &&
        (uintptr_t)io->dst % sizeof(float) == 0) {
        float h[12];
        memcpy(h, p->sdk_half, sizeof h);
        FN(sdk_aos_rec32)(h, io, n);
        return;
    }
#endif
    FN(sdk_aos)(p, io, n, 0);
}

static void FN(fused_aos_sdk_legacy)(const tg_plan *p, const tg_aos_io *io, size_t n)
{
    FN(sdk_aos)(p, io, n, 1);
}

/* The block copies and stages of a table (the precise tier's table has this tier's, TG_TIER 0's,
 * and tg_kernels.whole; stages_isa.c) */
#define TG_KERNELS_STAGES                                                                          \
        .copy_in = FN(copy_in), .copy_out = FN(copy_out),                                          \
        .stage =                                                                                   \
            {                                                                                      \
                [TG_ST_POSITION] = FN(st_position),                                                \
                [TG_ST_NORMAL] = FN(st_normal),                                                    \
                [TG_ST_BLEND_POSITION] = FN(st_blend_position),                                    \
                [TG_ST_BLEND_NORMAL] = FN(st_blend_normal),                                        \
                [TG_ST_DIVIDE_W] = FN(st_divide_w),                                                \
                [TG_ST_NORMALIZE] = FN(st_normalize),                                              \
                [TG_ST_RESCALE] = FN(st_rescale),                                                  \
                [TG_ST_EYE] = FN(st_eye),                                                          \
                [TG_ST_REFLECT] = FN(st_reflect),                                                  \
                [TG_ST_REFLECT_MINUS_Z] = FN(st_reflect_minus_z),                                  \
                [TG_ST_REFLECT_DOC] = FN(st_reflect_doc),                                          \
                [TG_ST_SPHERE_GL] = FN(st_sphere_gl),                                              \
                [TG_ST_SPHERE_LH] = FN(st_sphere_lh),                                              \
                [TG_ST_SPHERE_GL_LOCAL] = FN(st_sphere_gl_local),                                  \
                [TG_ST_SPHERE_LH_LOCAL] = FN(st_sphere_lh_local),                                  \
                [TG_ST_SRC_TEX] = FN(st_src_tex),                                                  \
                [TG_ST_SRC_NORMAL] = FN(st_src_normal),                                            \
                [TG_ST_SRC_POSITION] = FN(st_src_position),                                        \
                [TG_ST_SRC_REFLECT] = FN(st_src_reflect),                                          \
                [TG_ST_SDK] = FN(st_sdk),                                                          \
                [TG_ST_SDK_LEGACY] = FN(st_sdk_legacy),                                            \
                [TG_ST_GL_COORDS] = FN(st_gl_coords),                                              \
                [TG_ST_TEXMAT] = FN(st_texmat),                                                    \
                [TG_ST_PROJECT] = FN(st_project),                                                  \
            }

#include "engine_body.h"

#define TG_KERNELS_INIT                                                                            \
    {                                                                                              \
        TG_KERNELS_STAGES,                                                                         \
        .engine = FN(engine),                                                                      \
        .fused = {                                                                                 \
            [TG_FUSED_SDK] = FN(fused_sdk),                                                        \
            [TG_FUSED_SDK_LEGACY] = FN(fused_sdk_legacy),                                          \
            [TG_FUSED_SPHERE] = FN(fused_sphere),                                                  \
        },                                                                                         \
        .fused_aos = {                                                                             \
            [TG_FUSED_SDK] = FN(fused_aos_sdk),                                                    \
            [TG_FUSED_SDK_LEGACY] = FN(fused_aos_sdk_legacy),                                      \
        },                                                                                         \
    }
