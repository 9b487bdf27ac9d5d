/* precise_body.h - the precise tier's kernel (TG_TIER_PRECISE): a whole plan, a vector of
 * doubles at a time, from a block's float inputs to its float outputs.
 *
 * Included once per vector layer: src/x86/stages_isa.c (SSE2, AVX2, AVX-512 doubles) and
 * precise_scalar.c (one lane, portable C). The layer provides TG_DW lanes of tg_d and the d_*
 * operations, each one IEEE double operation or an exact bit operation, no FMA; this body
 * fixes the order of every operation, so the result is bit-identical on every ISA.
 *
 * Each input is converted to double (exactly), every per-vertex operation of the plan's stages
 * runs in double with the plan's double matrices (tg_plan.dwv, dnm, drescale: never rounded to
 * float), and each output component is rounded to float once, at the end. Lengths are taken
 * plainly where nothing can overflow or underflow and with the exponent prescale elsewhere,
 * lane by lane, with the same bits either way (in_range). The policies (NaN poisoning of the sphere
 * maps, (0.5, 0.5) at the singular point, clamping, components a mode does not write) are the exact
 * tier's (ref.c). */

#define TG_PCAT2(a, b) a##_##b
#define TG_PCAT(a, b) TG_PCAT2(a, b)
#define PFN(name) TG_PCAT(TG_PCAT(tg_##name, TG_ISA_SUFFIX), precise)
#define TG_PBIT(s) (1u << (s))

/* (((x m[c]) + (y m[4+c])) + (z m[8+c])) + m[12+c]: a position row, w = 1 */
static inline tg_d PFN(row4)(tg_d x, tg_d y, tg_d z, const double *m, int c)
{
    return d_add(d_add(d_add(d_mul(x, d_set1(m[c])), d_mul(y, d_set1(m[4 + c]))),
                       d_mul(z, d_set1(m[8 + c]))),
                 d_set1(m[12 + c]));
}

/* ((z m[6+c]) + (y m[3+c])) + (x m[c]): a normal row */
static inline tg_d PFN(row3)(tg_d x, tg_d y, tg_d z, const double *m, int c)
{
    return d_add(d_add(d_mul(z, d_set1(m[6 + c])), d_mul(y, d_set1(m[3 + c]))),
                 d_mul(x, d_set1(m[c])));
}

/* ((az bz) + (ay by)) + (ax bx) */
static inline tg_d PFN(dot3)(tg_d ax, tg_d ay, tg_d az, tg_d bx, tg_d by, tg_d bz)
{
    return d_add(d_add(d_mul(az, bz), d_mul(ay, by)), d_mul(ax, bx));
}

/* ((x p0) + (y p1)) + ((z p2) + (w p3)): a GL plane (float, exact in double) */
static inline tg_d PFN(plane)(tg_d x, tg_d y, tg_d z, tg_d w, const double *pl)
{
    return d_add(d_add(d_mul(x, d_set1(pl[0])), d_mul(y, d_set1(pl[1]))),
                 d_add(d_mul(z, d_set1(pl[2])), d_mul(w, d_set1(pl[3]))));
}

/* 2^(1024-E) for the exponent E of max(DBL_MIN, |x|, |y|, |z|): the scaled largest component
 * lies in [2, 4), the squares' sum in [4, 48]; 0 for an infinite or (in the max chain's last
 * place) NaN component, which leaves the vector NaN. */
static inline tg_d PFN(prescale)(tg_d x, tg_d y, tg_d z)
{
    tg_d s = d_max(d_set1(DBL_MIN), d_max(d_max(d_abs(x), d_abs(y)), d_abs(z)));
    return d_exp_scale(s);
}

/* The lanes whose squared length l is in (2^-1000, 2^1000) (false for 0, NaN and infinity).
 * There the lengths need no prescale: scaling by a power of two changes no bit of a
 * normalized vector or a sphere map unless something underflows or overflows, so the plain
 * formulas give exactly the prescaled ones' bits, and the prescaled ones are computed only for
 * a vector with a lane outside (a zero, huge, tiny or non-finite vector; a tail's padding) and
 * blended in for those lanes alone. Float inputs in double reach the edges only in absurd
 * corners (blend weights, positions and matrices all near FLT_MAX). */
#define TG_DALL ((1u << TG_DW) - 1u)
static inline tg_dm PFN(in_range)(tg_d l)
{
    return d_mand(d_gt(l, d_set1(0x1p-1000)), d_lt(l, d_set1(0x1p1000)));
}

/* 1/sqrt(l2), 0 where l2 is not positive */
static inline tg_d PFN(rlen)(tg_d l2)
{
    return d_sel(d_gt(l2, d_set1(0.0)), d_div(d_set1(1.0), d_sqrt(l2)), d_set1(0.0));
}

/* v = v/|v|; 0 stays 0, non-finite components give NaN */
static inline void PFN(normalize3)(tg_d *x, tg_d *y, tg_d *z)
{
    tg_d l2 = PFN(dot3)(*x, *y, *z, *x, *y, *z);
    tg_dm ok = PFN(in_range)(l2);
    tg_d r = d_div(d_set1(1.0), d_sqrt(l2));
    tg_d ox = d_mul(*x, r), oy = d_mul(*y, r), oz = d_mul(*z, r);
    if (d_mask_bits(ok) != TG_DALL) {
        tg_d k = PFN(prescale)(*x, *y, *z);
        tg_d sx = d_mul(*x, k), sy = d_mul(*y, k), sz = d_mul(*z, k);
        tg_d rs = PFN(rlen)(PFN(dot3)(sx, sy, sz, sx, sy, sz));
        ox = d_sel(ok, ox, d_mul(sx, rs));
        oy = d_sel(ok, oy, d_mul(sy, rs));
        oz = d_sel(ok, oz, d_mul(sz, rs));
    }
    *x = ox, *y = oy, *z = oz;
}

/* ((a - a) + (b - b)) + (c - c): 0 for finite lanes, NaN otherwise */
static inline tg_d PFN(poison)(tg_d a, tg_d b, tg_d c)
{
    return d_add(d_add(d_sub(a, a), d_sub(b, b)), d_sub(c, c));
}

static inline tg_d PFN(clamp01)(tg_d v)
{
    return d_min(d_set1(1.0), d_max(d_set1(0.0), v));
}

/* (0.5 a r + 0.5, 0.5 b r + 0.5) clamped, plus the poison */
/* (a m + 0.5, b m + 0.5) clamped, m = 0.5/|v| (the same bits as 0.5 (a (1/|v|)) + 0.5: the
 * factor 0.5 is exact, and a product small enough to be subnormal vanishes in the + 0.5) */
static inline void PFN(sphere_uv0)(tg_d a, tg_d b, tg_d m, tg_d *u, tg_d *v)
{
    tg_d half = d_set1(0.5);
    *u = PFN(clamp01)(d_add(d_mul(a, m), half));
    *v = PFN(clamp01)(d_add(d_mul(b, m), half));
}

/* the same plus the poison (NaN for non-finite lanes) */
static inline void PFN(sphere_uv)(tg_d a, tg_d b, tg_d m, tg_d poison, tg_d *u, tg_d *v)
{
    PFN(sphere_uv0)(a, b, m, u, v);
    *u = d_add(*u, poison), *v = d_add(*v, poison);
}

/* The sphere map of (a, b, c), prescaled: (0.5 a/|v| + 0.5, 0.5 b/|v| + 0.5), clamped,
 * NaN-poisoned, (0.5, 0.5) for the zero vector (ref.c's tg_sphere, in double). */
static inline void PFN(sphere_robust)(tg_d a, tg_d b, tg_d c, tg_d poison, tg_d *u, tg_d *v)
{
    tg_d k = PFN(prescale)(a, b, c);
    tg_d sa = d_mul(a, k), sb = d_mul(b, k), sc = d_mul(c, k);
    tg_d m = d_mul(d_set1(0.5), PFN(rlen)(PFN(dot3)(sa, sb, sc, sa, sb, sc)));
    PFN(sphere_uv)(sa, sb, m, poison, u, v);
}

/* The same, plain where |(a, b, c)|^2 is in range (in_range), the robust lanes blended in. */
static inline void PFN(sphere)(tg_d a, tg_d b, tg_d c, tg_d poison, tg_d *u, tg_d *v)
{
    tg_d q = PFN(dot3)(a, b, c, a, b, c);
    tg_dm ok = PFN(in_range)(q);
    PFN(sphere_uv)(a, b, d_div(d_set1(0.5), d_sqrt(q)), poison, u, v);
    if (d_mask_bits(ok) != TG_DALL) {
        tg_d ru, rv;
        PFN(sphere_robust)(a, b, c, poison, &ru, &rv);
        *u = d_sel(ok, *u, ru), *v = d_sel(ok, *v, rv);
    }
}

/* R' = x - 2 (N.x) N and c = rz' + sgn |x|, for the local sphere map of P = x up to scale */
/* n2: |N|^2 when N is to be taken normalized (R' = x - 2 (N.x)/|N|^2 N: the normalization
 * without its square root), else 1 (N as it is) */
static inline void PFN(local_vec)(tg_d x, tg_d y, tg_d z, tg_d nx, tg_d ny, tg_d nz, tg_d l2,
                                  tg_d n2, int unit, double sgn, tg_d *rx, tg_d *ry, tg_d *c)
{
    tg_d d = PFN(dot3)(nx, ny, nz, x, y, z);
    tg_d d2 = d_add(d, d);
    if (unit)
        d2 = d_div(d2, n2);
    *rx = d_sub(x, d_mul(d2, nx)), *ry = d_sub(y, d_mul(d2, ny));
    tg_d rz = d_sub(z, d_mul(d2, nz));
    *c = d_add(rz, d_mul(d_set1(sgn), d_sqrt(l2)));
}

/* The local-viewer sphere map from P and N: R' = P - 2 (N.P) N = |P| R and a = R' + sgn |P|
 * (0,0,1) = |P| (R + sgn (0,0,1)), so the eye vector's length cancels (ref.c's
 * tg_sphere_local_robust, in double; near the rim rz' + sgn |P| cancels, which costs double
 * bits, not float ones). Plain where |P|^2 and |a|^2 are in range; elsewhere P prescaled (the
 * map is scale-invariant in P) and the robust sphere map, blended in lane by lane. In two
 * halves, so that a loop can overlap one vector's second half (a square root and a division)
 * with the next one's first (PFN(precise)'s sphere loop). */
typedef struct PFN(half) {
    tg_d rx, ry, q, ru, rv; /* a's x and y, |a|^2; the robust results where !all */
    tg_dm ok;
    int all; /* every lane plain */
} PFN(half);

/* unit: N is to be normalized first (NORMALIZENORMALS, GL_NORMALIZE): done through |N|^2
 * (local_vec), where |N|^2 is in range too; the robust lanes normalize N as normalize3 does. */
static inline __attribute__((always_inline)) void PFN(sphere_front)(tg_d px, tg_d py, tg_d pz,
                                                                    tg_d nx, tg_d ny, tg_d nz,
                                                                    int unit, double sgn,
                                                                    PFN(half) * h)
{
    tg_d l2 = PFN(dot3)(px, py, pz, px, py, pz);
    tg_d n2 = unit ? PFN(dot3)(nx, ny, nz, nx, ny, nz) : d_set1(1.0);
    tg_d c;
    PFN(local_vec)(px, py, pz, nx, ny, nz, l2, n2, unit, sgn, &h->rx, &h->ry, &c);
    h->q = PFN(dot3)(h->rx, h->ry, c, h->rx, h->ry, c);
    h->ok = d_mand(PFN(in_range)(l2), PFN(in_range)(h->q));
    if (unit)
        h->ok = d_mand(h->ok, PFN(in_range)(n2));
    h->all = d_mask_bits(h->ok) == TG_DALL;
    h->ru = h->rv = d_set1(0.0);
    if (!h->all) {
        tg_d k = PFN(prescale)(px, py, pz);
        tg_d x = d_mul(px, k), y = d_mul(py, k), z = d_mul(pz, k);
        tg_d sx, sy, sc;
        if (unit)
            PFN(normalize3)(&nx, &ny, &nz);
        PFN(local_vec)
        (x, y, z, nx, ny, nz, PFN(dot3)(x, y, z, x, y, z), d_set1(1.0), 0, sgn, &sx, &sy, &sc);
        PFN(sphere_robust)(sx, sy, sc, PFN(poison)(sx, sy, sc), &h->ru, &h->rv);
    }
}

static inline __attribute__((always_inline)) void PFN(sphere_back)(const PFN(half) * h, tg_d *u,
                                                                   tg_d *v)
{
    /* in range: finite, no poison to add (x + 0 would change no bit: a clamped x + 0.5 is
     * never -0) */
    PFN(sphere_uv0)(h->rx, h->ry, d_div(d_set1(0.5), d_sqrt(h->q)), u, v);
    if (!h->all)
        *u = d_sel(h->ok, *u, h->ru), *v = d_sel(h->ok, *v, h->rv);
}

static inline __attribute__((always_inline)) void PFN(sphere_local)(tg_d px, tg_d py, tg_d pz,
                                                                    tg_d nx, tg_d ny, tg_d nz,
                                                                    int unit, double sgn, tg_d *u,
                                                                    tg_d *v)
{
    PFN(half) h;
    PFN(sphere_front)(px, py, pz, nx, ny, nz, unit, sgn, &h);
    PFN(sphere_back)(&h, u, v);
}

/* sum_j w_j (v M_j) over the plan's k weights and k + 1 matrices (rows 4: positions through
 * dwv, rows 3: normals through dnm), the last weight 1 - w0 - w1 - ... in order. */
static inline void PFN(blend)(const tg_plan *p, uint32_t k, int rows, tg_d x, tg_d y, tg_d z,
                              const tg_d w[3], const unsigned char *mi, tg_d a[4])
{
    tg_d wl = d_set1(1.0);
    for (uint32_t j = 0; j < k; j++)
        wl = d_sub(wl, w[j]);
    for (uint32_t j = 0; j <= k; j++) {
        tg_d wj = j < k ? w[j] : wl;
        /* indexed blending: the vertex's palette matrices (one lane: indexed plans run on
         * the scalar tables only, tg_kernels_for) */
        const double *m4 = mi ? p->pal_dwv[mi[j]] : p->dwv[j];
        const double *m3 = mi ? p->pal_dnm[mi[j]] : p->dnm[j];
        for (int c = 0; c < rows; c++) {
            tg_d q = rows == 4 ? PFN(row4)(x, y, z, m4, c) : PFN(row3)(x, y, z, m3, c);
            a[c] = j == 0 ? d_mul(wj, q) : d_add(a[c], d_mul(wj, q));
        }
    }
}

/* Out-of-line forms of the larger stages for the general loop (PFN(vec) with ool set), whose
 * stage tests are made at run time: inlined there, their spilled vectors would add up to a
 * frame that, below the block path's 15 KiB block, passes the stack bound (README,
 * "Concurrency"). The same operations: the same bits. */
static __attribute__((noinline)) void PFN(sphere_local_ool)(const tg_d *P, const tg_d *N, int unit,
                                                            double sgn, tg_d *u, tg_d *v)
{
    PFN(sphere_local)(P[0], P[1], P[2], N[0], N[1], N[2], unit, sgn, u, v);
}

static __attribute__((noinline)) void PFN(sphere_ool)(const tg_d *R, tg_d off, tg_d *u, tg_d *v)
{
    PFN(sphere)(R[0], R[1], d_add(R[2], off), PFN(poison)(R[0], R[1], R[2]), u, v);
}

static __attribute__((noinline)) void PFN(blend_ool)(const tg_plan *p, uint32_t k, int rows,
                                                     const tg_d *v, const tg_d w[3],
                                                     const unsigned char *mi, tg_d a[4])
{
    PFN(blend)(p, k, rows, v[0], v[1], v[2], w, mi, a);
}

/* What the kernel reads of a plan, in double, copied to its stack per call (the float
 * constants converted once, not per vector). */
typedef struct PFN(consts) {
    double wv[16], nm[9], tex[16], pl[4][4], zw[2], rescale;
    uint32_t needs, nweights, tex_outputs, project_count, mode[4];
    int project_keep;
    double src_w;
} PFN(consts);

/* Where one call reads and writes: src x, y, z, nx, ny, nz, weights 0-2, texcoords 0-3 (the
 * block's arrays, or the caller's SoA streams), the first ntex texcoords loaded and the
 * others the constant tpad; nout outputs to dst; the legacy loop's skip flags (block only). */
typedef struct PFN(io) {
    const float *src[13];
    float *dst[4];
    uint32_t ntex, nout;
    int stream; /* streaming stores (every dst aligned to a vector of TG_DW floats) */
    double tpad[4];
    unsigned char *skip;
    const unsigned char (*mi)[4]; /* indexed blending (block only, one lane): the indices */
} PFN(io);

/* One vector at block offset i: the stages of f (the plan's stage bits) in the stage ids'
 * order, values kept in registers. Always inlined: with f a constant (PFN(precise)'s common
 * shapes) the stage tests fold away. */
static inline __attribute__((always_inline)) void PFN(vec)(const tg_plan *p, const PFN(consts) * k,
                                                           uint32_t f, int need_w, int ool,
                                                           const PFN(io) * io, size_t i)
{
    const tg_d zero = d_set1(0.0), one = d_set1(1.0), half = d_set1(0.5);
    const float *const *src = io->src;
    tg_d x = zero, y = zero, z = zero, nx = zero, ny = zero, nz = zero;
    tg_d w[3] = {zero, zero, zero}, t[4] = {zero, zero, zero, one};
    if (k->needs & TG_NEED_POSITION)
        x = d_loadfu(src[0] + i), y = d_loadfu(src[1] + i), z = d_loadfu(src[2] + i);
    if (k->needs & TG_NEED_NORMAL)
        nx = d_loadfu(src[3] + i), ny = d_loadfu(src[4] + i), nz = d_loadfu(src[5] + i);
    if (k->needs & TG_NEED_WEIGHTS)
        for (uint32_t j = 0; j < k->nweights; j++)
            w[j] = d_loadfu(src[6 + j] + i);
    if (k->needs & TG_NEED_TEX)
        for (uint32_t c = 0; c < 4; c++)
            t[c] = c < io->ntex ? d_loadfu(src[9 + c] + i) : d_set1(io->tpad[c]);
    tg_d P[4] = {zero, zero, zero, one}, N[4] = {zero, zero, zero, zero}; /* N[3] unused */
    tg_d I[3] = {zero, zero, zero}, R[3] = {zero, zero, zero};
    tg_d o[4] = {zero, zero, zero, one};
    if (f & TG_PBIT(TG_ST_POSITION))
        for (int c = 0; c < (need_w ? 4 : 3); c++)
            P[c] = PFN(row4)(x, y, z, k->wv, c);
    if (f & TG_PBIT(TG_ST_NORMAL))
        for (int c = 0; c < 3; c++)
            N[c] = PFN(row3)(nx, ny, nz, k->nm, c);
    const unsigned char *mi = TG_DW == 1 && io->mi ? io->mi[i] : NULL;
    if (f & TG_PBIT(TG_ST_BLEND_POSITION)) {
        if (ool) {
            const tg_d v[3] = {x, y, z};
            PFN(blend_ool)(p, k->nweights, 4, v, w, mi, P);
        } else {
            PFN(blend)(p, k->nweights, 4, x, y, z, w, mi, P);
        }
    }
    if (f & TG_PBIT(TG_ST_BLEND_NORMAL)) {
        if (ool) {
            const tg_d v[3] = {nx, ny, nz};
            PFN(blend_ool)(p, k->nweights, 3, v, w, mi, N);
        } else {
            PFN(blend)(p, k->nweights, 3, nx, ny, nz, w, mi, N);
        }
    }
    if (f & TG_PBIT(TG_ST_DIVIDE_W))
        for (int c = 0; c < 3; c++)
            P[c] = d_div(P[c], P[3]);
    /* the local sphere maps normalize N themselves (sphere_front), from N as transformed */
    tg_d N0[3] = {N[0], N[1], N[2]};
    if (f & TG_PBIT(TG_ST_NORMALIZE))
        PFN(normalize3)(&N[0], &N[1], &N[2]);
    if (f & TG_PBIT(TG_ST_RESCALE))
        for (int c = 0; c < 3; c++)
            N[c] = d_mul(N[c], d_set1(k->rescale));
    if (f & TG_PBIT(TG_ST_EYE)) {
        I[0] = P[0], I[1] = P[1], I[2] = P[2];
        PFN(normalize3)(&I[0], &I[1], &I[2]);
    }
    if (f & TG_PBIT(TG_ST_REFLECT)) {
        tg_d d = PFN(dot3)(N[0], N[1], N[2], I[0], I[1], I[2]);
        tg_d d2 = d_add(d, d);
        for (int c = 0; c < 3; c++)
            R[c] = d_sub(I[c], d_mul(d2, N[c]));
    }
    if (f & TG_PBIT(TG_ST_REFLECT_MINUS_Z)) {
        tg_d d2 = d_add(N[2], N[2]);
        R[0] = d_sub(zero, d_mul(d2, N[0]));
        R[1] = d_sub(zero, d_mul(d2, N[1]));
        R[2] = d_sub(one, d_mul(d2, N[2]));
    }
    if (f & TG_PBIT(TG_ST_REFLECT_DOC)) {
        tg_d d2 = d_add(N[2], N[2]);
        R[0] = d_sub(d_mul(d2, N[0]), zero);
        R[1] = d_sub(d_mul(d2, N[1]), zero);
        R[2] = d_sub(d_mul(d2, N[2]), one);
    }
    if (f & (TG_PBIT(TG_ST_SPHERE_GL) | TG_PBIT(TG_ST_SPHERE_LH))) {
        tg_d off = d_set1((f & TG_PBIT(TG_ST_SPHERE_GL)) ? 1.0 : -1.0);
        if (ool)
            PFN(sphere_ool)(R, off, &o[0], &o[1]);
        else
            PFN(sphere)(R[0], R[1], d_add(R[2], off), PFN(poison)(R[0], R[1], R[2]), &o[0],
                        &o[1]);
        o[2] = d_set1(k->zw[0]), o[3] = d_set1(k->zw[1]);
    }
    if (f & (TG_PBIT(TG_ST_SPHERE_GL_LOCAL) | TG_PBIT(TG_ST_SPHERE_LH_LOCAL))) {
        double sgn = (f & TG_PBIT(TG_ST_SPHERE_GL_LOCAL)) ? 1.0 : -1.0;
        if (f & TG_PBIT(TG_ST_NORMALIZE))
            if (ool)
                PFN(sphere_local_ool)(P, N0, 1, sgn, &o[0], &o[1]);
            else
                PFN(sphere_local)(P[0], P[1], P[2], N0[0], N0[1], N0[2], 1, sgn, &o[0], &o[1]);
        else
            if (ool)
                PFN(sphere_local_ool)(P, N, 0, sgn, &o[0], &o[1]);
            else
                PFN(sphere_local)(P[0], P[1], P[2], N[0], N[1], N[2], 0, sgn, &o[0], &o[1]);
        o[2] = d_set1(k->zw[0]), o[3] = d_set1(k->zw[1]);
    }
    if (f & TG_PBIT(TG_ST_SRC_TEX))
        for (int c = 0; c < 4; c++)
            o[c] = t[c];
    if (f & TG_PBIT(TG_ST_SRC_NORMAL))
        o[0] = N[0], o[1] = N[1], o[2] = N[2], o[3] = d_set1(k->src_w);
    if (f & TG_PBIT(TG_ST_SRC_POSITION))
        o[0] = P[0], o[1] = P[1], o[2] = P[2], o[3] = d_set1(k->src_w);
    if (f & TG_PBIT(TG_ST_SRC_REFLECT))
        o[0] = R[0], o[1] = R[1], o[2] = R[2], o[3] = d_set1(k->src_w);
    if (f & (TG_PBIT(TG_ST_SDK) | TG_PBIT(TG_ST_SDK_LEGACY))) {
        /* the SDK sample's tu = 0.5 (1 + n.m1), tv = 0.5 (1 - n.m2), m = world*view */
        const double *m = k->wv;
        tg_d du =
            d_add(d_add(d_mul(nx, d_set1(m[0])), d_mul(ny, d_set1(m[4]))), d_mul(nz, d_set1(m[8])));
        tg_d dv =
            d_add(d_add(d_mul(nx, d_set1(m[1])), d_mul(ny, d_set1(m[5]))), d_mul(nz, d_set1(m[9])));
        o[0] = d_mul(half, d_add(one, du));
        o[1] = d_mul(half, d_sub(one, dv));
        o[2] = zero, o[3] = one;
        if (f & TG_PBIT(TG_ST_SDK_LEGACY)) {
            /* the published z-check: skipped vertices keep their old output */
            tg_d dz = d_add(d_add(d_mul(nx, d_set1(m[2])), d_mul(ny, d_set1(m[6]))),
                            d_mul(nz, d_set1(m[10])));
            unsigned skip = d_mask_bits(d_gt(dz, zero));
            for (unsigned l = 0; l < TG_DW; l++)
                io->skip[i + l] = (unsigned char)((skip >> l) & 1u);
        }
    }
    if (f & TG_PBIT(TG_ST_GL_COORDS))
        for (int c = 0; c < 4; c++) {
            const double *pl = k->pl[c];
            switch (k->mode[c]) {
            case TG_GL_NONE:
                o[c] = t[c];
                break;
            case TG_GL_OBJECT_LINEAR:
                o[c] = PFN(plane)(x, y, z, one, pl);
                break;
            case TG_GL_EYE_LINEAR:
                o[c] = PFN(plane)(P[0], P[1], P[2], P[3], pl);
                break;
            case TG_GL_NORMAL_MAP:
                o[c] = c < 3 ? N[c] : zero;
                break;
            case TG_GL_REFLECTION_MAP:
                o[c] = c < 3 ? R[c] : zero;
                break;
            default: /* TG_GL_SPHERE_MAP: written by the sphere map */
                break;
            }
        }
    if (f & TG_PBIT(TG_ST_TEXMAT)) {
        const double *m = k->tex;
        tg_d v0 = o[0], v1 = o[1], v2 = o[2], v3 = o[3];
        for (uint32_t c = 0; c < 4; c++)
            o[c] = c < k->tex_outputs
                       ? d_add(d_add(d_mul(v0, d_set1(m[c])), d_mul(v1, d_set1(m[4 + c]))),
                               d_add(d_mul(v2, d_set1(m[8 + c])), d_mul(v3, d_set1(m[12 + c]))))
                       : zero;
    }
    if (f & TG_PBIT(TG_ST_PROJECT)) { /* ref.c's st_project */
        uint32_t q = k->project_count;
        if (k->project_keep) {
            o[3] = o[q - 1];
        } else {
            tg_dm qz = d_lt(d_abs(o[q - 1]), d_set1(0x1p-1074));
            for (uint32_t c = 0; c + 1 < q; c++)
                o[c] = d_sel(qz, zero, d_div(o[c], o[q - 1]));
            o[q - 1] = one;
            o[3] = one;
        }
    }
    for (uint32_t c = 0; c < io->nout; c++) {
        if (io->stream)
            d_streamf(io->dst[c] + i, o[c]);
        else
            d_storefu(io->dst[c] + i, o[c]);
    }
}

/* The local sphere maps' loop (plans of position, normal, [normalize], a local sphere map and,
 * in GL, coordinates that are the sphere map's or the texcoord's): vector i's first half
 * beside vector i - 1's second, so that the double square roots and divisions of one overlap
 * the next one's arithmetic instead of waiting in one dependent chain. The same operations on
 * the same values as PFN(vec): the same bits. */
static inline __attribute__((always_inline)) void
PFN(sph_front)(const PFN(consts) * k, uint32_t f, const PFN(io) * io, size_t i, PFN(half) * h)
{
    const float *const *src = io->src;
    tg_d x = d_loadfu(src[0] + i), y = d_loadfu(src[1] + i), z = d_loadfu(src[2] + i);
    tg_d nx = d_loadfu(src[3] + i), ny = d_loadfu(src[4] + i), nz = d_loadfu(src[5] + i);
    tg_d P[3], N[3];
    for (int c = 0; c < 3; c++) {
        P[c] = PFN(row4)(x, y, z, k->wv, c);
        N[c] = PFN(row3)(nx, ny, nz, k->nm, c);
    }
    double sgn = (f & TG_PBIT(TG_ST_SPHERE_GL_LOCAL)) ? 1.0 : -1.0;
    PFN(sphere_front)
    (P[0], P[1], P[2], N[0], N[1], N[2], (f & TG_PBIT(TG_ST_NORMALIZE)) != 0, sgn, h);
}

static inline __attribute__((always_inline)) void
PFN(sph_back)(const PFN(consts) * k, uint32_t f, const PFN(io) * io, size_t i, const PFN(half) * h)
{
    tg_d o[4];
    PFN(sphere_back)(h, &o[0], &o[1]);
    o[2] = d_set1(k->zw[0]), o[3] = d_set1(k->zw[1]);
    if (f & TG_PBIT(TG_ST_GL_COORDS)) /* only the coordinates stored */
        for (uint32_t c = 0; c < io->nout; c++)
            if (k->mode[c] == TG_GL_NONE)
                o[c] = c < io->ntex ? d_loadfu(io->src[9 + c] + i) : d_set1(io->tpad[c]);
    for (uint32_t c = 0; c < io->nout; c++) {
        if (io->stream)
            d_streamf(io->dst[c] + i, o[c]);
        else
            d_storefu(io->dst[c] + i, o[c]);
    }
}

/* Whole vectors [0, end), end > 0 a multiple of TG_DW. */
static inline __attribute__((always_inline)) void PFN(sph_loop)(const PFN(consts) * k, uint32_t f,
                                                                const PFN(io) * io, size_t end)
{
    PFN(half) h0, h1;
    PFN(sph_front)(k, f, io, 0, &h0);
    for (size_t i = TG_DW; i < end; i += TG_DW) {
        PFN(sph_front)(k, f, io, i, &h1);
        PFN(sph_back)(k, f, io, i - TG_DW, &h0);
        h0 = h1;
    }
    PFN(sph_back)(k, f, io, end - TG_DW, &h0);
}

/* The plan's stage bits; *need_w: whether P.w is read (by DIVIDE_W and GL eye-linear
 * coordinates only). */
static uint32_t PFN(bits)(const tg_plan *p, int *need_w)
{
    uint32_t f = 0;
    for (uint32_t s = 0; s < p->nstages; s++)
        f |= TG_PBIT(p->stages[s]);
    *need_w = (f & TG_PBIT(TG_ST_DIVIDE_W)) != 0;
    for (int c = 0; c < 4; c++)
        *need_w |= (f & TG_PBIT(TG_ST_GL_COORDS)) && p->gl_mode[c] == TG_GL_EYE_LINEAR;
    return f;
}

/* The plan's constants (PFN(consts)), into a local of the loop function that uses them: the
 * vector stores may alias anything, a local whose address stays there does not, so its values
 * stay in registers across them. */
static inline __attribute__((always_inline)) void PFN(setup)(const tg_plan *p, PFN(consts) *k)
{
    memcpy(k->wv, p->dwv[0], sizeof k->wv);
    memcpy(k->nm, p->dnm[0], sizeof k->nm);
    for (int c = 0; c < 16; c++)
        k->tex[c] = (double)p->tex[c];
    for (int c = 0; c < 4; c++) {
        for (int j = 0; j < 4; j++)
            k->pl[c][j] = (double)p->planes[c][j];
        k->mode[c] = p->gl_mode[c];
    }
    k->zw[0] = (double)p->sphere_zw[0], k->zw[1] = (double)p->sphere_zw[1];
    k->rescale = p->drescale;
    k->needs = p->needs, k->nweights = p->nweights;
    k->tex_outputs = p->tex_outputs, k->project_count = p->project_count;
    k->project_keep = p->project_keep, k->src_w = (double)p->src_w;
}

/* The plans most runs are, each with a loop of its own where the stage tests fold away: the
 * camera-space position and normal, normalized or not, then a local sphere map (D3D; GL with
 * coordinates that are the sphere map's or the texcoord's: the sphere loop, SPH = 1), or the
 * reflection vector (D3D, with or without the texture matrix; GL's reflection map). Out of
 * line, one at a time: their frames (vectors spilled across the stages) do not add up on the
 * stack (README, "Concurrency"). */
#define TG_PB(s) TG_PBIT(TG_ST_##s)
#define TG_PN0 (TG_PB(POSITION) | TG_PB(NORMAL))
#define TG_PN1 (TG_PB(POSITION) | TG_PB(NORMAL) | TG_PB(NORMALIZE))
#define TG_PREFL (TG_PB(EYE) | TG_PB(REFLECT))
#define TG_PSHAPES(X)                                                                              \
    X(sph_gl0, TG_PN0 | TG_PB(SPHERE_GL_LOCAL), 1)                                                 \
    X(sph_lh0, TG_PN0 | TG_PB(SPHERE_LH_LOCAL), 1)                                                 \
    X(sph_glc0, TG_PN0 | TG_PB(SPHERE_GL_LOCAL) | TG_PB(GL_COORDS), 1)                             \
    X(sph_gl1, TG_PN1 | TG_PB(SPHERE_GL_LOCAL), 1)                                                 \
    X(sph_lh1, TG_PN1 | TG_PB(SPHERE_LH_LOCAL), 1)                                                 \
    X(sph_glc1, TG_PN1 | TG_PB(SPHERE_GL_LOCAL) | TG_PB(GL_COORDS), 1)                             \
    X(refl0, TG_PN0 | TG_PREFL | TG_PB(SRC_REFLECT), 0)                                            \
    X(refl_tm0, TG_PN0 | TG_PREFL | TG_PB(SRC_REFLECT) | TG_PB(TEXMAT), 0)                         \
    X(refl_gl0, TG_PN0 | TG_PREFL | TG_PB(GL_COORDS), 0)                                           \
    X(refl1, TG_PN1 | TG_PREFL | TG_PB(SRC_REFLECT), 0)                                            \
    X(refl_tm1, TG_PN1 | TG_PREFL | TG_PB(SRC_REFLECT) | TG_PB(TEXMAT), 0)                         \
    X(refl_gl1, TG_PN1 | TG_PREFL | TG_PB(GL_COORDS), 0)

#define TG_PSHAPE_FN(NAME, F, SPH)                                                                 \
    static __attribute__((noinline)) void PFN(NAME)(const tg_plan *p, const PFN(io) *iop,        \
                                                    size_t end)                                    \
    {                                                                                              \
        PFN(consts) k;                                                                             \
        PFN(setup)(p, &k);                                                                         \
        const PFN(io) io = *iop;                                                                   \
        if (SPH)                                                                                   \
            PFN(sph_loop)(&k, (F), &io, end);                                                      \
        else                                                                                       \
            for (size_t i = 0; i < end; i += TG_DW)                                                \
                PFN(vec)(p, &k, (F), 0, 0, &io, i);                                                \
    }
TG_PSHAPES(TG_PSHAPE_FN)
#undef TG_PSHAPE_FN

/* Every other plan: the stage tests at run time. */
static __attribute__((noinline)) void PFN(general)(const tg_plan *p, const PFN(io) *iop,
                                                   size_t end)
{
    PFN(consts) k;
    PFN(setup)(p, &k);
    const PFN(io) io = *iop;
    int need_w;
    uint32_t f = PFN(bits)(p, &need_w);
    for (size_t i = 0; i < end; i += TG_DW)
        PFN(vec)(p, &k, f, need_w, 1, &io, i);
}

/* Whole vectors [0, end) of io, end a multiple of TG_DW: the plan's shape's loop. The sphere
 * loop keeps no GL coordinate but the sphere map's and the texcoord's; the shapes read no
 * P.w. */
static void PFN(run)(const tg_plan *p, const PFN(io) *io, size_t end)
{
    if (end == 0)
        return;
    int need_w;
    uint32_t f = PFN(bits)(p, &need_w);
    int sph = 1;
    for (int c = 0; c < 4; c++)
        sph &= !(f & TG_PBIT(TG_ST_GL_COORDS)) || p->gl_mode[c] == TG_GL_NONE ||
               p->gl_mode[c] == TG_GL_SPHERE_MAP;
#define TG_PCALL(NAME, F, SPH)                                                                     \
    if (f == (F) && ((SPH) ? sph : !need_w)) {                                                     \
        PFN(NAME)(p, io, end);                                                                     \
        return;                                                                                    \
    }
    TG_PSHAPES(TG_PCALL)
#undef TG_PCALL
    PFN(general)(p, io, end);
}

/* The whole plan over a block's n vertices (tg_kernels.whole: interleaved runs, the legacy
 * loop, profiling): whole vectors over the block's cleared lanes (a multiple of TG_LANES).
 * Static unless the includer says otherwise (precise_scalar.c: the scalar table lives in
 * ref.c). */
#ifndef TG_PRECISE_STORAGE
#define TG_PRECISE_STORAGE static
#endif
TG_PRECISE_STORAGE void PFN(precise)(const tg_plan *p, tg_block *b, size_t n)
{
    PFN(io)
    io = {.src = {b->x, b->y, b->z, b->nx, b->ny, b->nz, b->w[0], b->w[1], b->w[2], b->t[0],
                  b->t[1], b->t[2], b->t[3]},
          .dst = {b->o[0], b->o[1], b->o[2], b->o[3]},
          .ntex = 4,
          .nout = 4,
          .skip = b->skip,
          .mi = p->indexed ? (const unsigned char(*)[4])b->mi : NULL};
    PFN(run)(p, &io, TG_DW == 1 ? n : (n + TG_LANES - 1) & ~(size_t)(TG_LANES - 1));
}

/* SoA runs straight from the caller's streams to the caller's outputs (tg_kernels.fused
 * [TG_FUSED_PIPE]; never the legacy loop): whole vectors in place, the last n % TG_DW
 * vertices through a local copy (the same operations, so the same bits). The texcoord's
 * missing components are the block path's padding, as constants. */
TG_PRECISE_STORAGE void PFN(precise_soa)(const tg_plan *p, const tg_soa_in *in,
                                         const tg_soa_out *out, size_t n, int stream)
{
    uint32_t ntex = (p->needs & TG_NEED_TEX) ? tg_in_tex_size(p, in) : 0;
    PFN(io)
    io = {.src = {in->x, in->y, in->z, in->nx, in->ny, in->nz, in->weight[0], in->weight[1],
                  in->weight[2], tg_in_tex(p, in, 0), tg_in_tex(p, in, 1), tg_in_tex(p, in, 2),
                  tg_in_tex(p, in, 3)},
          .dst = {out->c[0], out->c[1], out->c[2], out->c[3]},
          .ntex = ntex,
          .nout = out->count,
          .skip = NULL,
          .mi = NULL};
    for (uint32_t c = ntex; c < 4; c++)
        io.tpad[c] = (double)tg_tex_pad(p, ntex, c);
    /* streaming stores where tg_run_soa asks for them and every output is aligned to a whole
     * vector of floats (else normal stores: the bits are the same either way) */
    io.stream = stream;
    for (uint32_t c = 0; c < io.nout; c++)
        io.stream &= (uintptr_t)io.dst[c] % (TG_DW * sizeof(float)) == 0;
    size_t full = n / TG_DW * TG_DW;
    PFN(run)(p, &io, full);
    if (io.stream)
        d_sfence();
    size_t m = n - full;
    if (m == 0)
        return;
    /* the tail: the streams the plan reads, copied into a local vector's lanes (cleared) */
    float lin[13][TG_DW], lout[4][TG_DW];
    PFN(io) t = io;
    t.stream = 0;
    memset(lin, 0, sizeof lin);
    for (int j = 0; j < 13; j++) {
        int reads = j < 3   ? (p->needs & TG_NEED_POSITION) != 0
                    : j < 6 ? (p->needs & TG_NEED_NORMAL) != 0
                    : j < 9 ? (p->needs & TG_NEED_WEIGHTS) && (uint32_t)(j - 6) < p->nweights
                            : (uint32_t)(j - 9) < ntex;
        if (reads)
            memcpy(lin[j], io.src[j] + full, m * sizeof(float));
        t.src[j] = lin[j];
    }
    for (uint32_t c = 0; c < io.nout; c++)
        t.dst[c] = lout[c];
    PFN(run)(p, &t, TG_DW);
    for (uint32_t c = 0; c < io.nout; c++)
        memcpy(io.dst[c] + full, lout[c], m * sizeof(float));
}

#undef TG_PB
#undef TG_PSHAPES
#undef TG_PN0
#undef TG_PN1
#undef TG_PREFL
#undef PFN
#undef TG_PBIT
#undef TG_DALL
