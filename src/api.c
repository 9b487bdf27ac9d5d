/* api.c - the public run entry points: argument validation at the boundary, the block loop,
 * and the loads and stores between the caller's streams and the SoA scratch block. */
#include <string.h>
#include <time.h>

#include "internal.h"

const char *tg_status_str(tg_status s)
{
    switch (s) {
    case TG_OK:
        return "success";
    case TG_ERR_NULL:
        return "a required pointer is NULL";
    case TG_ERR_ENUM:
        return "an enum or flag value is not valid";
    case TG_ERR_STATE:
        return "invalid combination of state values";
    case TG_ERR_MATRIX:
        return "a matrix or plane is not finite (or not invertible where it must be)";
    case TG_ERR_STRIDE:
        return "a stride is smaller than its element, or a pointer is misaligned";
    case TG_ERR_OVERFLOW:
        return "the vertex count overflows the buffer's address range";
    case TG_ERR_OVERLAP:
        return "an output overlaps an input or another output";
    case TG_ERR_MISSING_STREAM:
        return "an input stream the state needs is missing";
    case TG_ERR_COMPONENTS:
        return "a component count is out of range";
    case TG_ERR_NOMEM:
        return "out of memory";
    case TG_ERR_UNSUPPORTED:
        return "not supported by this CPU or build";
    case TG_ERR_INDEX:
        return "a blend index is past the palette";
    }
    return "unknown status";
}

const char *tg_version(void)
{
    return TG_VERSION_STRING;
}

/* ----------------------------------------------------------------------------------------- */
/* Byte ranges for overlap checks: [lo, hi). An empty range never overlaps. */
typedef struct range {
    uintptr_t lo, hi;
} range;

static int ranges_overlap(range a, range b)
{
    return a.lo < a.hi && b.lo < b.hi && a.lo < b.hi && b.lo < a.hi;
}

/* Pad the input texcoord of a block (tg_tex_pad). */
static void pad_tex(const tg_plan *p, tg_block *b, uint32_t k, size_t n)
{
    for (uint32_t c = k; c < 4; c++) {
        float v = tg_tex_pad(p, k, c);
        for (size_t i = 0; i < n; i++)
            b->t[c][i] = v;
    }
}

static void run_stages(const tg_kernels *kern, const tg_plan *p, tg_block *b, size_t n)
{
    if (kern->whole) { /* the precise tier */
        kern->whole(p, b, n);
        return;
    }
    for (uint32_t s = 0; s < p->nstages; s++)
        kern->stage[p->stages[s]](p, b, n);
}

/* Unknown bits: TG_ERR_ENUM. CACHED (normal stores) contradicts STREAM and WRITE_COMBINED (a
 * write-combined destination takes streaming stores only): TG_ERR_STATE. */
static tg_status check_out_flags(uint32_t f)
{
    if (f & ~(uint32_t)(TG_OUT_WRITE_COMBINED | TG_OUT_STREAM | TG_OUT_CACHED))
        return TG_ERR_ENUM;
    if ((f & TG_OUT_CACHED) && (f & (TG_OUT_STREAM | TG_OUT_WRITE_COMBINED)))
        return TG_ERR_STATE;
    return TG_OK;
}

/* Streaming stores: forced, for write-combined memory, or by size unless CACHED is forced. */
static int use_stream(uint32_t f, size_t out_bytes)
{
    if (f & (TG_OUT_WRITE_COMBINED | TG_OUT_STREAM))
        return 1;
    return !(f & TG_OUT_CACHED) && out_bytes >= TG_STREAM_MIN_BYTES;
}

/* The engine's store kind: the flags' choice, else streaming from TG_STREAM_MIN_BYTES of
 * output on (all outputs of the call). */
static inline int stream_for(const tg_soa_out *out, uint32_t nout, size_t n)
{
    uint32_t flags = 0, cnt = 0;
    for (uint32_t i = 0; i < nout; i++)
        flags |= out[i].flags, cnt += out[i].count;
    return flags ? use_stream(flags, 0) : n * cnt >= TG_STREAM_MIN_BYTES / sizeof(float);
}

/* After a gather of m vertices (the interleaved path): clear the lanes past m up to TG_LANES,
 * as copy_in does, and pad the texcoords. */
static void zero_tail(float *a, size_t n)
{
    size_t end = (n + TG_LANES - 1) & ~(size_t)(TG_LANES - 1);
    for (size_t i = n; i < end; i++)
        a[i] = 0.0f;
}

static void finish_gather(const tg_plan *p, tg_block *b, uint32_t k, size_t n)
{
    if (n % TG_LANES) {
        if (p->needs & TG_NEED_POSITION) {
            zero_tail(b->x, n), zero_tail(b->y, n), zero_tail(b->z, n);
        }
        if (p->needs & TG_NEED_NORMAL) {
            zero_tail(b->nx, n), zero_tail(b->ny, n), zero_tail(b->nz, n);
        }
        for (uint32_t j = 0; j < p->nweights; j++)
            zero_tail(b->w[j], n);
        for (uint32_t j = 0; j < k; j++)
            zero_tail(b->t[j], n);
    }
    if (p->needs & TG_NEED_TEX) /* only PASSTHRU and GL coordinates without texgen read t */
        pad_tex(p, b, k, (n + TG_LANES - 1) & ~(size_t)(TG_LANES - 1));
}

/* Indexed blending: byte k of a vertex's 4 holds its index ix[k] (UBYTE4: k; D3DCOLOR, a
 * DWORD 0xAARRGGBB read as (R, G, B, A): 2, 1, 0, 3). NULL for other types. */
static const unsigned char *index_bytes(uint32_t type)
{
    static const unsigned char ubyte4[4] = {0, 1, 2, 3}, d3dcolor[4] = {2, 1, 0, 3};
    return type == TG_VF_INDICES_UBYTE4 ? ubyte4 : type == TG_VF_INDICES_D3DCOLOR ? d3dcolor : NULL;
}

/* The indices of m vertices (4 bytes each, `stride` apart) into the block, in index order. */
static void load_indices(tg_block *b, const unsigned char *src, size_t stride, uint32_t type,
                         size_t m)
{
    const unsigned char *ix = index_bytes(type);
    for (size_t i = 0; i < m; i++, src += stride)
        for (int k = 0; k < 4; k++)
            b->mi[i][k] = src[ix[k]];
}

/* Every index a plan reads of n vertices below its palette: TG_OK, TG_ERR_INDEX (checked
 * before anything is written), TG_ERR_ENUM for an unknown index type. */
static __attribute__((noinline)) tg_status check_indices(const tg_plan *p, const unsigned char *src,
                                                         size_t stride, uint32_t type, size_t n)
{
    const unsigned char *ix = index_bytes(type);
    if (!ix)
        return TG_ERR_ENUM;
    const uint32_t used = p->nweights + 1, size = p->palette_size;
    for (size_t i = 0; i < n; i++, src += stride)
        for (uint32_t k = 0; k < used; k++)
            if (src[ix[k]] >= size)
                return TG_ERR_INDEX;
    return TG_OK;
}

/* Copy vertices [base, base + m) of the streams the plan reads into the block; SIMD stages run
 * over whole vectors, so the lanes past m are cleared (computed on, never stored). TG_BLOCK is
 * a multiple of every width. */
static void load_block(const tg_kernels *kern, const tg_plan *p, const tg_soa_in *in,
                       tg_block *b, uint32_t k, size_t base, size_t m)
{
    const tg_copy_fn cp = kern->copy_in;
    if (p->needs & TG_NEED_POSITION) {
        cp(b->x, in->x + base, m);
        cp(b->y, in->y + base, m);
        cp(b->z, in->z + base, m);
    }
    if (p->needs & TG_NEED_NORMAL) {
        cp(b->nx, in->nx + base, m);
        cp(b->ny, in->ny + base, m);
        cp(b->nz, in->nz + base, m);
    }
    for (uint32_t j = 0; j < p->nweights; j++)
        cp(b->w[j], in->weight[j] + base, m);
    if (p->needs & TG_NEED_INDICES)
        load_indices(b, in->blend_indices + 4 * base, 4, in->blend_indices_type, m);
    for (uint32_t j = 0; j < k; j++)
        cp(b->t[j], tg_in_tex(p, in, j) + base, m);
    if (p->needs & TG_NEED_TEX) /* only PASSTHRU and GL coordinates without texgen read t */
        pad_tex(p, b, k, (m + TG_LANES - 1) & ~(size_t)(TG_LANES - 1));
}

/* Store the block's outputs to vertices [base, base + m); the legacy loop's general plans
 * (the others take its fused kernel) keep the skipped vertices' old values. */
static void store_block(const tg_kernels *kern, const tg_plan *p, const tg_block *b,
                        const tg_soa_out *out, size_t base, size_t m)
{
    for (uint32_t c = 0; c < out->count; c++) {
        if (!p->legacy) {
            kern->copy_out(out->c[c] + base, b->o[c], m);
            continue;
        }
        for (size_t i = 0; i < m; i++)
            if (!b->skip[i])
                out->c[c][base + i] = b->o[c][i];
    }
}

/* The general path: SoA blocks through the plan's stages (kept out of line, so that the
 * validation and fused fast path of tg_run_soa do not set up the block's stack frame). */
static __attribute__((noinline)) void run_soa_blocks(const tg_kernels *kern, const tg_plan *p,
                                                     const tg_soa_in *in, const tg_soa_out *out,
                                                     size_t n)
{
    tg_block b;
    uint32_t k = (p->needs & TG_NEED_TEX) ? tg_in_tex_size(p, in) : 0;
    for (size_t base = 0; base < n; base += TG_BLOCK) {
        size_t m = n - base < TG_BLOCK ? n - base : TG_BLOCK;
        load_block(kern, p, in, &b, k, base, m);
        run_stages(kern, p, &b, m);
        store_block(kern, p, &b, out, base, m);
    }
}

/* Do [a, a+bytes) and [b, b+bytes) intersect (bytes > 0, neither wraps)? With d = a - b, they do
 * exactly when -bytes < d < bytes, i.e. when d + bytes - 1 < 2 bytes - 1 in unsigned arithmetic
 * (bytes <= TG_MAX_VERTICES * 4, so 2 bytes does not wrap). */
static inline int spans_meet(uintptr_t a, uintptr_t b, uintptr_t bytes)
{
    return a - b + (bytes - 1) < 2 * bytes - 1;
}

/* The input pointer a plan reads at slot j < nslots (tg_plan.slot_off). */
static inline uintptr_t slot_input(const tg_plan *p, const tg_soa_in *in, uint32_t j)
{
    return (uintptr_t) * (const float *const *)((const char *)in + p->slot_off[j]);
}

/* ... or, for j >= nslots, texcoord set j - nslots. */
static inline uintptr_t soa_input(const tg_plan *p, const tg_soa_in *in, uint32_t j)
{
    return j < p->nslots ? slot_input(p, in, j) : (uintptr_t)tg_in_tex(p, in, j - p->nslots);
}

/* Inputs against outputs, pair by pair: only called when the hulls of the two meet. */
static __attribute__((noinline)) int inputs_meet(const tg_plan *p, const tg_soa_in *in,
                                                 const uintptr_t o[4], uint32_t cnt,
                                                 uint32_t nin, uintptr_t bytes)
{
    for (uint32_t j = 0; j < nin; j++) {
        uintptr_t q = soa_input(p, in, j);
        for (uint32_t c = 0; c < cnt; c++)
            if (spans_meet(q, o[c], bytes))
                return 1;
    }
    return 0;
}

/* Everything tg_run_soa checks before it writes anything, in this order: NULL pointers, the
 * output count, the output flags, NULL outputs, the texcoord count, missing inputs, the vertex
 * count, alignment, address-space wrap-around, overlaps. Written for few instructions per call
 * (the common case is a handful of valid pointers): the four output slots are read without a
 * loop (those past count stand for the first), the inputs in a loop over the plan's list and
 * one over the texcoord sets. */
static inline tg_status validate_soa(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                                     size_t n)
{
    if (!p || !in || !out)
        return TG_ERR_NULL;
    const uint32_t cnt = out->count;
    if (cnt - p->min_count > 4u - p->min_count) /* cnt < min_count wraps around */
        return TG_ERR_COMPONENTS;
    if (out->flags) {
        tg_status fs = check_out_flags(out->flags);
        if (fs != TG_OK)
            return fs;
    }
    uintptr_t o[4];
    o[0] = (uintptr_t)out->c[0];
    o[1] = cnt > 1 ? (uintptr_t)out->c[1] : o[0];
    o[2] = cnt > 2 ? (uintptr_t)out->c[2] : o[0];
    o[3] = cnt > 3 ? (uintptr_t)out->c[3] : o[0];
    uintptr_t olo = o[0] < o[1] ? o[0] : o[1], ohi = o[0] < o[1] ? o[1] : o[0];
    uintptr_t lo23 = o[2] < o[3] ? o[2] : o[3], hi23 = o[2] < o[3] ? o[3] : o[2];
    olo = olo < lo23 ? olo : lo23, ohi = ohi < hi23 ? hi23 : ohi;
    if (!olo)
        return TG_ERR_NULL;
    uintptr_t any = o[0] | o[1] | o[2] | o[3];
    const uint32_t tsize = tg_in_tex_size(p, in);
    if (tsize > 4)
        return TG_ERR_COMPONENTS;
    const uint32_t ntex = (p->needs & TG_NEED_TEX) ? tsize : 0u;
    const uint32_t nin = p->nslots + ntex;
    uintptr_t ilo = UINTPTR_MAX, ihi = 0;
    for (uint32_t j = 0; j < p->nslots; j++) {
        uintptr_t q = slot_input(p, in, j);
        any |= q;
        ilo = q < ilo ? q : ilo, ihi = q > ihi ? q : ihi;
    }
    for (uint32_t j = 0; j < ntex; j++) {
        uintptr_t q = (uintptr_t)tg_in_tex(p, in, j);
        any |= q;
        ilo = q < ilo ? q : ilo, ihi = q > ihi ? q : ihi;
    }
    if (!ilo) /* the lowest input address is NULL (UINTPTR_MAX when there is none) */
        return TG_ERR_MISSING_STREAM;
    if (n > TG_MAX_VERTICES)
        return TG_ERR_OVERFLOW;
    if (any % _Alignof(float))
        return TG_ERR_STRIDE;
    const uintptr_t bytes = n * sizeof(float);
    uintptr_t hi = ihi > ohi ? ihi : ohi;
    if (hi + bytes < hi) /* the highest array wraps around the address space */
        return TG_ERR_OVERFLOW;
    if (n) {
        /* outputs against each other always; inputs against outputs only where the two hulls
         * meet (separate allocations, the common case, skip it) */
        int meet = 0;
        if (cnt > 1)
            meet |= spans_meet(o[1], o[0], bytes);
        if (cnt > 2)
            meet |= spans_meet(o[2], o[0], bytes) | spans_meet(o[2], o[1], bytes);
        if (cnt > 3)
            meet |= spans_meet(o[3], o[0], bytes) | spans_meet(o[3], o[1], bytes) |
                    spans_meet(o[3], o[2], bytes);
        if (meet)
            return TG_ERR_OVERLAP;
        if (nin && ilo < ohi + bytes && olo < ihi + bytes && inputs_meet(p, in, o, cnt, nin, bytes))
            return TG_ERR_OVERLAP;
    }
    return TG_OK;
}

/* tg_run_soa's checks of the blend indices (indexed blending): present, of a known type, not
 * overlapping any of the nout outputs, every index read within the palette (the n vertices'
 * indices scanned once, however many outputs). */
static __attribute__((noinline)) tg_status validate_indices_soa(const tg_plan *p,
                                                                const tg_soa_in *in,
                                                                const tg_soa_out *out,
                                                                uint32_t nout, size_t n)
{
    if (!in->blend_indices)
        return TG_ERR_MISSING_STREAM;
    if (!index_bytes(in->blend_indices_type))
        return TG_ERR_ENUM;
    uintptr_t lo = (uintptr_t)in->blend_indices;
    if (n > (UINTPTR_MAX - lo) / 4)
        return TG_ERR_OVERFLOW;
    range ri = {lo, lo + 4 * n};
    for (uint32_t i = 0; i < nout; i++)
        for (uint32_t c = 0; c < out[i].count; c++) {
            range ro = {(uintptr_t)out[i].c[c], (uintptr_t)out[i].c[c] + n * sizeof(float)};
            if (ranges_overlap(ri, ro))
                return TG_ERR_OVERLAP;
        }
    return check_indices(p, in->blend_indices, 4, in->blend_indices_type, n);
}

/* Several stages (p->nout > 1): the input pointers stage i reads, into q (at most
 * TG_MAX_SLOTS + 4); returns their number. */
static uint32_t stage_inputs(const tg_plan *sub, const tg_soa_in *in, uintptr_t *q)
{
    uint32_t nin = 0;
    for (uint32_t j = 0; j < sub->nslots; j++)
        q[nin++] = slot_input(sub, in, j);
    if (sub->needs & TG_NEED_TEX)
        for (uint32_t j = 0; j < tg_in_tex_size(sub, in) && j < 4; j++)
            q[nin++] = (uintptr_t)tg_in_tex(sub, in, j);
    return nin;
}

/* tg_run_soa's checks for several stages: each stage's own (validate_soa: its inputs, its
 * output, the output against its inputs), then every output against the other stages'
 * outputs and inputs. */
static tg_status validate_multi(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                                size_t n)
{
    if (!in || !out)
        return TG_ERR_NULL;
    for (uint32_t i = 0; i < p->nout; i++) {
        tg_status s = validate_soa(p->sub[i], in, &out[i], n);
        if (s != TG_OK)
            return s;
    }
    /* the shared stages read the blend indices for every stage: every output against them,
     * whether or not its own stage reads them */
    if (p->needs & TG_NEED_INDICES) {
        tg_status s = validate_indices_soa(p, in, out, p->nout, n);
        if (s != TG_OK)
            return s;
    }
    if (n == 0)
        return TG_OK;
    const uintptr_t bytes = n * sizeof(float);
    for (uint32_t i = 0; i < p->nout; i++)
        for (uint32_t j = 0; j < p->nout; j++) {
            if (j == i)
                continue;
            uintptr_t q[TG_MAX_SLOTS + 4];
            uint32_t nin = stage_inputs(p->sub[j], in, q);
            for (uint32_t c = 0; c < out[i].count; c++) {
                uintptr_t o = (uintptr_t)out[i].c[c];
                for (uint32_t d = 0; j > i && d < out[j].count; d++)
                    if (spans_meet(o, (uintptr_t)out[j].c[d], bytes))
                        return TG_ERR_OVERLAP;
                for (uint32_t k = 0; k < nin; k++)
                    if (spans_meet(o, q[k], bytes))
                        return TG_ERR_OVERLAP;
            }
        }
    return TG_OK;
}

/* Several stages, per block: the shared camera-space stages (p's own), then stage q's from
 * back on (the precise tier: q's whole kernel, which computes its camera-space vectors from
 * the block's inputs itself). */
static inline void run_shared(const tg_kernels *kern, const tg_plan *p, tg_block *b, size_t m)
{
    for (uint32_t s = 0; s < p->nstages && !kern->whole; s++)
        kern->stage[p->stages[s]](p, b, m);
}

static inline void run_stage_tail(const tg_kernels *kern, const tg_plan *q, uint32_t back,
                                  tg_block *b, size_t m)
{
    if (kern->whole) {
        kern->whole(q, b, m);
        return;
    }
    for (uint32_t s = back; s < q->nstages; s++)
        kern->stage[q->stages[s]](q, b, m);
}

/* Several stages over SoA blocks: the shared inputs loaded and the shared camera-space stages
 * run once per block, then per stage its texcoord set, its own stages and its store. The
 * precise tier keeps its camera-space vectors in double registers, not in the block: there
 * each stage's kernel computes them from the block's inputs (the same bits for every stage). */
static __attribute__((noinline)) void run_multi_blocks(const tg_kernels *kern, const tg_plan *p,
                                                       const tg_soa_in *in, const tg_soa_out *out,
                                                       size_t n)
{
    tg_block b;
    for (size_t base = 0; base < n; base += TG_BLOCK) {
        size_t m = n - base < TG_BLOCK ? n - base : TG_BLOCK;
        load_block(kern, p, in, &b, 0, base, m);
        run_shared(kern, p, &b, m);
        for (uint32_t i = 0; i < p->nout; i++) {
            const tg_plan *q = tg_plan_for_size(p->sub[i], tg_in_tex_size(p->sub[i], in));
            if (q->needs & TG_NEED_TEX) {
                uint32_t k = tg_in_tex_size(q, in);
                for (uint32_t j = 0; j < k; j++)
                    kern->copy_in(b.t[j], tg_in_tex(q, in, j) + base, m);
                pad_tex(q, &b, k, (m + TG_LANES - 1) & ~(size_t)(TG_LANES - 1));
            }
            run_stage_tail(kern, q, p->back[i], &b, m);
            store_block(kern, q, &b, &out[i], base, m);
        }
    }
}

static __attribute__((noinline)) tg_status run_soa_multi(const tg_plan *p, const tg_soa_in *in,
                                                         const tg_soa_out *out, size_t n)
{
    tg_status vs = validate_multi(p, in, out, n);
    if (vs != TG_OK)
        return vs;
    const tg_kernels *kern = tg_kernels_for(p);
    if (kern->engine && p->front) {
        /* the shared stages' program, then each stage's tail for its texcoord size */
        const tg_prog *progs[TG_MAX_STAGES + 1];
        int oi[TG_MAX_STAGES + 1];
        progs[0] = p->front, oi[0] = -1;
        for (uint32_t i = 0; i < p->nout; i++) {
            const tg_plan *q = p->sub[i];
            uint32_t k = tg_in_tex_size(q, in);
            q = tg_plan_for_size(q, k);
            progs[i + 1] = q->prog[k <= 4 ? k : 0], oi[i + 1] = (int)i;
        }
        kern->engine(p, progs, oi, p->nout + 1, in, out, n, stream_for(out, p->nout, n));
        return TG_OK;
    }
    run_multi_blocks(kern, p, in, out, n);
    return TG_OK;
}

tg_status tg_run_soa(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out, size_t n)
{
    if (p && p->nout > 1)
        return run_soa_multi(p, in, out, n);
    tg_status vs = validate_soa(p, in, out, n);
    if (vs != TG_OK)
        return vs;
    if ((p->needs & TG_NEED_INDICES) && (vs = validate_indices_soa(p, in, out, 1, n)) != TG_OK)
        return vs;
    if (p->kvar[0])
        p = tg_plan_for_size(p, tg_in_tex_size(p, in));
    const uint32_t cnt = out->count;
    const tg_kernels *kern = tg_kernels_for(p);
    if (kern->engine && p->prog[0]) {
        uint32_t k = tg_in_tex_size(p, in);
        const tg_prog *g = p->prog[k <= 4 ? k : 0];
        static const int oi0 = 0;
        kern->engine(p, &g, &oi0, 1, in, out, n, stream_for(out, 1, n));
        return TG_OK;
    }
    tg_fused fu = p->fused;
    /* GL sphere maps take R and Q from the texcoord: the sphere kernel only while they are
     * padding, the stages otherwise (SIMD ISAs run the program for that texcoord size above) */
    if (p->sphere_fused_gl_tex && cnt > 2 && tg_in_tex_size(p, in) > 2)
        fu = TG_FUSED_NONE;
    if (fu != TG_FUSED_NONE && kern->fused[fu]) {
        int stream = out->flags ? use_stream(out->flags, 0)
                                : n * cnt >= TG_STREAM_MIN_BYTES / sizeof(float);
        kern->fused[fu](p, in, out, n, stream);
        return TG_OK;
    }
    run_soa_blocks(kern, p, in, out, n);
    return TG_OK;
}

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

size_t tg_plan_stage_count(const tg_plan *p)
{
    return p ? p->nstages + 2u : 0u;
}

const char *tg_plan_stage_name(const tg_plan *p, size_t i)
{
    if (!p || i >= p->nstages + 2u)
        return "";
    if (i == 0)
        return "load";
    if (i == p->nstages + 1u)
        return "store";
    return tg_stage_names[p->stages[i - 1]];
}

tg_status tg_run_soa_profile(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out,
                             size_t n, double *stage_ns)
{
    if (p && p->nout > 1) /* several stages: per-stage timing is not kept */
        return TG_ERR_UNSUPPORTED;
    tg_status vs = validate_soa(p, in, out, n);
    if (vs != TG_OK)
        return vs;
    if ((p->needs & TG_NEED_INDICES) && (vs = validate_indices_soa(p, in, out, 1, n)) != TG_OK)
        return vs;
    if (!stage_ns)
        return TG_ERR_NULL;
    p = tg_plan_for_size(p, tg_in_tex_size(p, in));
    const tg_kernels *kern = tg_kernels_for(p);
    tg_block b;
    uint32_t k = (p->needs & TG_NEED_TEX) ? tg_in_tex_size(p, in) : 0;
    for (size_t base = 0; base < n; base += TG_BLOCK) {
        size_t m = n - base < TG_BLOCK ? n - base : TG_BLOCK;
        double t0 = now_ns();
        load_block(kern, p, in, &b, k, base, m);
        double t1 = now_ns();
        stage_ns[0] += t1 - t0;
        if (kern->whole) { /* the precise tier: one kernel, its time on the first stage */
            kern->whole(p, &b, m);
            double t2 = now_ns();
            stage_ns[1] += t2 - t1;
            t1 = t2;
        }
        for (uint32_t s = 0; s < p->nstages && !kern->whole; s++) {
            kern->stage[p->stages[s]](p, &b, m);
            double t2 = now_ns();
            stage_ns[s + 1] += t2 - t1;
            t1 = t2;
        }
        store_block(kern, p, &b, out, base, m);
        stage_ns[p->nstages + 1] += now_ns() - t1;
    }
    return TG_OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Interleaved streams. */

typedef struct aos_field {
    const unsigned char *base; /* base + offset */
    size_t stride, size;
} aos_field;

/* Validates one stream of `size` bytes per element and returns its byte span. */
static tg_status aos_span(const void *base, size_t offset, size_t stride, size_t size, size_t n,
                          aos_field *f, range *r)
{
    if (stride < size)
        return TG_ERR_STRIDE;
    uintptr_t lo = (uintptr_t)base;
    if (lo + offset < lo)
        return TG_ERR_OVERFLOW;
    lo += offset;
    /* base + offset as a pointer only once the span is known to be valid: pointer arithmetic
     * past the caller's object is undefined (UBSan's pointer-overflow check) */
    f->base = (const unsigned char *)base;
    f->stride = stride, f->size = size;
    if (n == 0) {
        r->lo = r->hi = lo;
        return TG_OK;
    }
    if (stride && (n - 1) > (SIZE_MAX - size) / stride)
        return TG_ERR_OVERFLOW;
    size_t bytes = (n - 1) * stride + size;
    if (lo + bytes < lo)
        return TG_ERR_OVERFLOW;
    f->base += offset;
    r->lo = lo, r->hi = lo + bytes;
    return TG_OK;
}

/* (x - y) mod m, m > 0. */
static size_t mod_diff(uintptr_t x, uintptr_t y, size_t m)
{
    return x >= y ? (x - y) % m : (m - (y - x) % m) % m;
}

static size_t gcd_size(size_t a, size_t b)
{
    while (b) {
        size_t t = a % b;
        a = b, b = t;
    }
    return a;
}

/* Do the bytes of two strided streams overlap? Stream a holds [ra.lo + i sa, ... + wa) for its
 * records i (wa <= sa), b likewise. Exact for every layout:
 *  - spans that do not meet: disjoint (separate buffers, the common case);
 *  - over all integers i, j the offsets j sb - i sa between the records of the two streams are
 *    exactly the multiples of g = gcd(sa, sb), so fields that are disjoint modulo g are
 *    disjoint;
 *  - with equal strides (g = s: ProcessVertices into the same buffer), fields that meet modulo
 *    s in spans that meet share a byte: of the stream whose span starts first, the record at or
 *    just before the other's first record, or the one after it, lies within its span and meets
 *    that first record;
 *  - otherwise, inside the intersection of the spans each stream's bytes are exactly its
 *    periodic pattern, so the records of the stream with the larger stride that lie there are
 *    walked, each checked against the other's pattern (its offset in that period updated by
 *    one addition a record). The shared bytes of the two patterns repeat every lcm(sa, sb), so
 *    where the walk finds none the intersection is shorter than that: it takes at most
 *    min(n, min(sa, sb) / g + 2) steps, fewer than the vertices the call processes. */
static int aos_overlap(const aos_field *a, range ra, const aos_field *b, range rb)
{
    if (!ranges_overlap(ra, rb))
        return 0;
    if (a->stride == 0 || b->stride == 0) /* not reached: a stride is at least its element */
        return 1;
    size_t g = a->stride == b->stride ? a->stride : gcd_size(a->stride, b->stride);
    size_t d = mod_diff(rb.lo, ra.lo, g);  /* b's field start relative to a's, mod g */
    if (!(d < a->size || g - d < b->size)) /* (d = 0 takes the first) */
        return 0;
    if (a->stride == b->stride)
        return 1;
    /* the walk: S the stream with the larger stride, T the other */
    const aos_field *S = a, *T = b;
    range rs = ra, rt = rb;
    if (a->stride < b->stride)
        S = b, T = a, rs = rb, rt = ra;
    const size_t ss = S->stride, ws = S->size, st = T->stride, wt = T->size;
    const uintptr_t lo = ra.lo > rb.lo ? ra.lo : rb.lo, hi = ra.hi < rb.hi ? ra.hi : rb.hi;
    /* S's first record that ends past lo (a record of S: lo lies inside S's span) */
    uintptr_t A = rs.lo;
    if (lo - rs.lo >= ws)
        A += ((lo - rs.lo - ws) / ss + 1) * ss;
    if (A >= hi)
        return 0;
    if (A < lo) /* then lo is T's first byte, inside this record of S */
        return 1;
    size_t r = (A - rt.lo) % st; /* A's offset in T's period */
    const size_t step = ss % st;
    for (;;) {
        /* the record meets T where A is in a record of T or T's next record starts before its
         * end (a record that runs past hi holds the last byte of the span that ends there) */
        if (r < wt || ws > st - r)
            return 1;
        if (hi - A <= ss)
            return 0;
        A += ss;
        r += step;
        if (r >= st)
            r -= st;
    }
}

/* (The stride is read once: for the compiler the stores into the block could alias *f.) */
static void gather(float *dst, const aos_field *f, size_t comp, size_t first, size_t m)
{
    const size_t stride = f->stride;
    const unsigned char *p = f->base + first * stride + comp * sizeof(float);
    for (size_t i = 0; i < m; i++, p += stride)
        memcpy(&dst[i], p, sizeof(float));
}

/* One stage's interleaved streams, validated (aos_check). */
typedef struct aos_io {
    aos_field fo, fi[5];
    range ro, ri[5];
    unsigned nin;
    const aos_field *fpos, *fnrm, *fw, *ftex, *fidx; /* NULL: not read */
    uint32_t k;                                      /* texcoord components read from ftex */
    uint32_t itype;                                  /* fidx's TG_VF_INDICES_* */
} aos_io;

/* tg_run_aos's checks of one stage's plan p: its output, the streams it reads, each against
 * the output (the blend indices' values: the caller's check_indices, once per run). */
static tg_status aos_check(const tg_plan *p, const tg_aos_in *in, const tg_aos_out *out, size_t n,
                           aos_io *io)
{
    if (!out->base)
        return TG_ERR_NULL;
    if (out->count < p->min_count || out->count > 4)
        return TG_ERR_COMPONENTS;
    tg_status fs = check_out_flags(out->flags);
    if (fs != TG_OK)
        return fs;
    uint32_t tsize = p->tex_set < 0 ? 0u : in->texcoord_size[p->tex_set];
    if (tsize > 4)
        return TG_ERR_COMPONENTS;
    if ((p->needs & TG_NEED_WEIGHTS) && in->weight_count < p->nweights)
        return TG_ERR_COMPONENTS; /* the vertex holds fewer weights than the blend reads */
    static const tg_aos_stream none = {NULL, 0, 0};
    const tg_aos_stream *tex = p->tex_set < 0 ? &none : &in->texcoord[p->tex_set];
    io->nin = 0;
    io->fpos = io->fnrm = io->fw = io->ftex = io->fidx = NULL;
    io->k = 0;
    io->itype = in->blend_indices_type;
    if ((p->needs & TG_NEED_INDICES) && !index_bytes(in->blend_indices_type))
        return TG_ERR_ENUM;
    tg_status s = aos_span(out->base, out->offset, out->stride, out->count * sizeof(float), n,
                           &io->fo, &io->ro);
    if (s != TG_OK)
        return s;
    struct {
        uint32_t need;
        const tg_aos_stream *st;
        size_t size;
    } want[5] = {
        {TG_NEED_POSITION, &in->position, 3 * sizeof(float)},
        {TG_NEED_NORMAL, &in->normal, 3 * sizeof(float)},
        {TG_NEED_WEIGHTS, &in->weights, p->nweights * sizeof(float)},
        {TG_NEED_TEX, tex, tsize * sizeof(float)},
        {TG_NEED_INDICES, &in->blend_indices, 4},
    };
    for (int j = 0; j < 5; j++) {
        if (!(p->needs & want[j].need) || want[j].size == 0)
            continue;
        if (!want[j].st->base)
            return TG_ERR_MISSING_STREAM;
        aos_field *f = &io->fi[io->nin];
        s = aos_span(want[j].st->base, want[j].st->offset, want[j].st->stride, want[j].size, n, f,
                     &io->ri[io->nin]);
        if (s != TG_OK)
            return s;
        if (aos_overlap(f, io->ri[io->nin], &io->fo, io->ro))
            return TG_ERR_OVERLAP;
        io->nin++;
        if (j == 0)
            io->fpos = f;
        else if (j == 1)
            io->fnrm = f;
        else if (j == 2)
            io->fw = f;
        else if (j == 3)
            io->ftex = f, io->k = tsize;
        else
            io->fidx = f;
    }
    return TG_OK;
}

/* Scatter a block's m outputs to vertices [base, base + m) of out (the legacy loop keeps its
 * skipped vertices' old values). */
static void scatter(const tg_plan *p, const tg_block *b, const tg_aos_out *out, size_t base,
                    size_t m)
{
    /* read once: for the compiler the stores below could alias *p and *out */
    const size_t ostride = out->stride;
    const uint32_t cnt = out->count;
    const int legacy = p->legacy;
    unsigned char *dst = (unsigned char *)out->base + out->offset + base * ostride;
    for (size_t i = 0; i < m; i++, dst += ostride) {
        if (legacy && b->skip[i])
            continue;
        for (uint32_t c = 0; c < cnt; c++)
            memcpy(dst + c * sizeof(float), &b->o[c][i], sizeof(float));
    }
}

static void gather_inputs(const tg_plan *p, tg_block *b, const aos_io *io, size_t base, size_t m)
{
    if (io->fpos) {
        gather(b->x, io->fpos, 0, base, m);
        gather(b->y, io->fpos, 1, base, m);
        gather(b->z, io->fpos, 2, base, m);
    }
    if (io->fnrm) {
        gather(b->nx, io->fnrm, 0, base, m);
        gather(b->ny, io->fnrm, 1, base, m);
        gather(b->nz, io->fnrm, 2, base, m);
    }
    if (io->fw)
        for (uint32_t j = 0; j < p->nweights; j++)
            gather(b->w[j], io->fw, j, base, m);
    if (io->fidx)
        load_indices(b, io->fidx->base + base * io->fidx->stride, io->fidx->stride, io->itype, m);
    for (uint32_t j = 0; j < io->k; j++)
        gather(b->t[j], io->ftex, j, base, m);
}

/* What several stages' interleaved run reads, once checked: the shared streams (position,
 * normal, weights, indices: every stage reads the same ones) and each stage's texcoord set.
 * Compact, so that beside the block it stays within the stack bound (README, "Concurrency"). */
typedef struct aos_multi {
    aos_field pos, nrm, w, idx, tex[TG_MAX_STAGES];
    uint8_t has_pos, has_nrm, has_w, has_idx;
    uint32_t itype, k[TG_MAX_STAGES];
} aos_multi;

/* run_aos_multi's checks (each stage's, then every output against the other stages' outputs
 * and inputs), out of line: the per-stage records live in this frame only. */
static __attribute__((noinline)) tg_status check_aos_multi(const tg_plan *p, const tg_aos_in *in,
                                                           const tg_aos_out *out, size_t n,
                                                           aos_multi *mu)
{
    aos_field fo[TG_MAX_STAGES], fin[TG_MAX_STAGES * 5];
    range ro[TG_MAX_STAGES], rin[TG_MAX_STAGES * 5];
    unsigned nin = 0;
    memset(mu, 0, sizeof *mu);
    for (uint32_t i = 0; i < p->nout; i++) {
        aos_io io;
        tg_status s = aos_check(p->sub[i], in, &out[i], n, &io);
        if (s != TG_OK)
            return s;
        fo[i] = io.fo, ro[i] = io.ro;
        for (unsigned k = 0; k < io.nin; k++)
            fin[nin] = io.fi[k], rin[nin++] = io.ri[k];
        if (io.fpos && !mu->has_pos)
            mu->pos = *io.fpos, mu->has_pos = 1;
        if (io.fnrm && !mu->has_nrm)
            mu->nrm = *io.fnrm, mu->has_nrm = 1;
        if (io.fw && !mu->has_w) /* every stage that blends reads vertex_blend weights */
            mu->w = *io.fw, mu->has_w = 1;
        if (io.fidx && !mu->has_idx)
            mu->idx = *io.fidx, mu->has_idx = 1, mu->itype = io.itype;
        mu->k[i] = io.k;
        if (io.ftex)
            mu->tex[i] = *io.ftex;
    }
    /* every output against the other outputs and every stream any stage reads (its own
     * streams again: aos_check found them apart) */
    for (uint32_t i = 0; i < p->nout; i++) {
        for (uint32_t j = i + 1; j < p->nout; j++)
            if (aos_overlap(&fo[i], ro[i], &fo[j], ro[j]))
                return TG_ERR_OVERLAP;
        for (unsigned k = 0; k < nin; k++)
            if (aos_overlap(&fin[k], rin[k], &fo[i], ro[i]))
                return TG_ERR_OVERLAP;
    }
    /* every index any stage's blend reads (the shared stages read them for all), once */
    return mu->has_idx ? check_indices(p, mu->idx.base, mu->idx.stride, mu->itype, n) : TG_OK;
}

/* Several stages over interleaved streams, as run_multi_blocks. */
static __attribute__((noinline)) void run_aos_multi_blocks(const tg_kernels *kern, const tg_plan *p,
                                                           const aos_multi *mu,
                                                           const tg_aos_out *out, size_t n)
{
    tg_block b;
    aos_io shared;
    shared.fpos = mu->has_pos ? &mu->pos : NULL;
    shared.fnrm = mu->has_nrm ? &mu->nrm : NULL;
    shared.fw = mu->has_w ? &mu->w : NULL;
    shared.fidx = mu->has_idx ? &mu->idx : NULL;
    shared.ftex = NULL;
    shared.k = 0;
    shared.itype = mu->itype;
    for (size_t base = 0; base < n; base += TG_BLOCK) {
        size_t m = n - base < TG_BLOCK ? n - base : TG_BLOCK;
        gather_inputs(p, &b, &shared, base, m);
        finish_gather(p, &b, 0, m);
        run_shared(kern, p, &b, m);
        for (uint32_t i = 0; i < p->nout; i++) {
            const tg_plan *q = tg_plan_for_size(p->sub[i], mu->k[i]);
            if (q->needs & TG_NEED_TEX) {
                for (uint32_t j = 0; j < mu->k[i]; j++)
                    gather(b.t[j], &mu->tex[i], j, base, m);
                for (uint32_t j = 0; j < mu->k[i] && m % TG_LANES; j++)
                    zero_tail(b.t[j], m);
                pad_tex(q, &b, mu->k[i], (m + TG_LANES - 1) & ~(size_t)(TG_LANES - 1));
            }
            run_stage_tail(kern, q, p->back[i], &b, m);
            scatter(q, &b, &out[i], base, m);
        }
    }
}

static __attribute__((noinline)) tg_status run_aos_multi(const tg_plan *p, const tg_aos_in *in,
                                                         const tg_aos_out *out, size_t n)
{
    aos_multi mu;
    tg_status s = check_aos_multi(p, in, out, n, &mu);
    if (s != TG_OK || n == 0)
        return s;
    run_aos_multi_blocks(tg_kernels_for(p), p, &mu, out, n);
    return TG_OK;
}

/* The general interleaved path: blocks gathered from the streams, the plan's stages, the
 * outputs scattered (out of line like run_soa_blocks, so that validation and the fused
 * interleaved kernels do not set up the block's stack frame). */
static __attribute__((noinline)) void run_aos_blocks(const tg_kernels *kern, const tg_plan *p,
                                                     const aos_io *io, const tg_aos_out *out,
                                                     size_t n)
{
    tg_block b;
    for (size_t base = 0; base < n; base += TG_BLOCK) {
        size_t m = n - base < TG_BLOCK ? n - base : TG_BLOCK;
        gather_inputs(p, &b, io, base, m);
        finish_gather(p, &b, io->k, m);
        run_stages(kern, p, &b, m);
        scatter(p, &b, out, base, m);
    }
}

tg_status tg_run_aos(const tg_plan *p, const tg_aos_in *in, const tg_aos_out *out, size_t n)
{
    if (!p || !in || !out)
        return TG_ERR_NULL;
    if (p->nout > 1)
        return run_aos_multi(p, in, out, n);
    aos_io io;
    tg_status s = aos_check(p, in, out, n, &io);
    if (s == TG_OK && io.fidx)
        s = check_indices(p, io.fidx->base, io.fidx->stride, io.itype, n);
    if (s != TG_OK)
        return s;
    if (n == 0) /* nothing to do; and base + offset need not point into any object */
        return TG_OK;
    p = tg_plan_for_size(p, io.k);
    const tg_kernels *kern = tg_kernels_for(p);
    if (p->fused != TG_FUSED_NONE && kern->fused_aos[p->fused]) {
        tg_aos_io fio = {io.fnrm->base, io.fnrm->stride, (unsigned char *)out->base + out->offset,
                         out->stride, out->count};
        kern->fused_aos[p->fused](p, &fio, n);
        return TG_OK;
    }
    run_aos_blocks(kern, p, &io, out, n);
    return TG_OK;
}

tg_status tg_eval_soa(const tg_state *st, const tg_soa_in *in, const tg_soa_out *out, size_t n)
{
    tg_plan *p;
    tg_status s = tg_plan_create(st, &p);
    if (s != TG_OK)
        return s;
    s = tg_run_soa(p, in, out, n);
    tg_plan_destroy(p);
    return s;
}

tg_status tg_eval_aos(const tg_state *st, const tg_aos_in *in, const tg_aos_out *out, size_t n)
{
    tg_plan *p;
    tg_status s = tg_plan_create(st, &p);
    if (s != TG_OK)
        return s;
    s = tg_run_aos(p, in, out, n);
    tg_plan_destroy(p);
    return s;
}
