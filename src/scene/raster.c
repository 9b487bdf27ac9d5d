/* raster.c - the triangle rasterizer of raster.h. Per triangle: reject non-finite input, clip in
 * clip space (double precision, Sutherland-Hodgman) against the near plane, a minimum w and a
 * guard band, project, snap to 1/256 pixel, cull by winding, split the convex polygon into a
 * fan and scan each fan triangle's scissored bounding box with exact 64-bit edge functions and
 * the top-left rule. */
#include "raster.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SUBPIXEL_BITS 8
#define SUBPIXEL (1 << SUBPIXEL_BITS)
/* Smallest w kept by clipping. */
#define W_MIN 1e-6
/* Guard band in NDC units: |x|, |y| <= GUARD * w. With W, H <= 16384 the snapped screen
 * coordinates stay below 2^28 in magnitude, edge-function products below 2^57. */
#define GUARD 64.0
/* Vertices of a clipped polygon: 3 + one per clip plane. */
#define MAX_POLY 12

/* ---- targets ----------------------------------------------------------------------------- */

int sc_target_init(sc_target *t, int w, int h)
{
    if (!t)
        return -1;
    memset(t, 0, sizeof *t);
    if (sc_image_alloc(&t->color, w, h) != 0)
        return -1;
    t->depth = malloc((size_t)w * (size_t)h * sizeof *t->depth);
    if (!t->depth) {
        sc_image_free(&t->color);
        return -1;
    }
    t->w = w;
    t->h = h;
    sc_target_clear(t, 0, 0, 0);
    return 0;
}

void sc_target_free(sc_target *t)
{
    if (!t)
        return;
    sc_image_free(&t->color);
    free(t->depth);
    memset(t, 0, sizeof *t);
}

static int target_ok(const sc_target *t)
{
    return t && t->depth && t->color.rgb && t->w >= 1 && t->h >= 1 && t->w == t->color.w &&
           t->h == t->color.h && t->w <= SC_IMAGE_MAX_DIM && t->h <= SC_IMAGE_MAX_DIM;
}

void sc_target_clear(sc_target *t, uint8_t r, uint8_t g, uint8_t b)
{
    if (!target_ok(t))
        return;
    sc_image_fill(&t->color, r, g, b);
    size_t n = (size_t)t->w * (size_t)t->h;
    for (size_t i = 0; i < n; i++)
        t->depth[i] = INFINITY;
}

/* ---- sampling ---------------------------------------------------------------------------- */

static int image_ok(const sc_image *im)
{
    return im && im->rgb && im->w >= 1 && im->h >= 1 && im->w <= SC_IMAGE_MAX_DIM &&
           im->h <= SC_IMAGE_MAX_DIM;
}

/* The bilinear mix of texels (x0, y0), (x1, y0), (x0, y1), (x1, y1) at fractions fx, fy. */
static void bilinear4(const sc_image *tex, int x0, int x1, int y0, int y1, float fx, float fy,
                      float rgb[3])
{
    const uint8_t *p00 = tex->rgb + 3 * ((size_t)y0 * (size_t)tex->w + (size_t)x0);
    const uint8_t *p10 = tex->rgb + 3 * ((size_t)y0 * (size_t)tex->w + (size_t)x1);
    const uint8_t *p01 = tex->rgb + 3 * ((size_t)y1 * (size_t)tex->w + (size_t)x0);
    const uint8_t *p11 = tex->rgb + 3 * ((size_t)y1 * (size_t)tex->w + (size_t)x1);
    for (int c = 0; c < 3; c++) {
        float top = (float)p00[c] + fx * ((float)p10[c] - (float)p00[c]);
        float bot = (float)p01[c] + fx * ((float)p11[c] - (float)p01[c]);
        rgb[c] = top + fy * (bot - top);
    }
}

/* Texel coordinate -> lower index and fraction, clamped to [0, n-1]. */
static void texel_split(float c, int n, int *i0, int *i1, float *f)
{
    if (!(c == c))
        c = 0.0f;
    /* Clamp first so that floorf and the conversion stay in range. */
    if (c < -1.0f)
        c = -1.0f;
    if (c > (float)n)
        c = (float)n;
    float fl = floorf(c);
    int i = (int)fl;
    *f = c - fl;
    *i0 = i < 0 ? 0 : i > n - 1 ? n - 1 : i;
    *i1 = i + 1 < 0 ? 0 : i + 1 > n - 1 ? n - 1 : i + 1;
}

void sc_sample_bilinear(const sc_image *tex, float u, float v, float rgb[3])
{
    if (!image_ok(tex)) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    if (!(u == u))
        u = 0.0f;
    if (!(v == v))
        v = 0.0f;
    /* Clamp to [0, 1] (so huge values do not overflow) and go to texel units: column
     * x = u w - 1/2, row from the top y = (1 - v) h - 1/2. */
    u = u < 0.0f ? 0.0f : u > 1.0f ? 1.0f : u;
    v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
    float x = u * (float)tex->w - 0.5f;
    float y = (1.0f - v) * (float)tex->h - 0.5f;
    int x0, x1, y0, y1;
    float fx, fy;
    texel_split(x, tex->w, &x0, &x1, &fx);
    texel_split(y, tex->h, &y0, &y1, &fy);
    bilinear4(tex, x0, x1, y0, y1, fx, fy, rgb);
}

/* One coordinate for WRAP: its fractional part, in double (exact for a float). */
static double wrap01(float c)
{
    if (!isfinite(c))
        return 0.0;
    double d = (double)c;
    d -= floor(d);
    return d < 1.0 ? d : 0.0;
}

void sc_sample_bilinear_wrap(const sc_image *tex, float u, float v, float rgb[3])
{
    if (!image_ok(tex)) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    /* column x = u w - 1/2, row from the top y = (1 - v) h - 1/2, neighbours modulo the size */
    double x = wrap01(u) * (double)tex->w - 0.5, y = (1.0 - wrap01(v)) * (double)tex->h - 0.5;
    double fx0 = floor(x), fy0 = floor(y);
    float fx = (float)(x - fx0), fy = (float)(y - fy0);
    int x0 = ((int)fx0 % tex->w + tex->w) % tex->w, x1 = (x0 + 1) % tex->w;
    int y0 = ((int)fy0 % tex->h + tex->h) % tex->h, y1 = (y0 + 1) % tex->h;
    bilinear4(tex, x0, x1, y0, y1, fx, fy, rgb);
}

/* ---- clipping ---------------------------------------------------------------------------- */

#define NT (2 * SC_RASTER_MAX_STAGES) /* texture coordinates per vertex: u, v of each stage */

typedef struct cvert {
    double c[4];  /* clip x, y, z, w */
    double t[NT]; /* u, v of stage 0, of stage 1, ... */
} cvert;

/* Signed distance (up to a positive factor) of v to clip plane k; >= 0 is inside. */
static double plane_dist(const cvert *v, int k)
{
    const double *c = v->c;
    switch (k) {
    case 0: return c[2] + c[3];        /* near: z >= -w */
    case 1: return c[3] - W_MIN;       /* w >= W_MIN */
    case 2: return GUARD * c[3] - c[0];
    case 3: return GUARD * c[3] + c[0];
    case 4: return GUARD * c[3] - c[1];
    default: return GUARD * c[3] + c[1];
    }
}
#define NPLANES 6

/* Lexicographic order of vertices, so that the intersection of an edge with a plane is
 * computed from the same endpoint whichever triangle (and direction) the edge belongs to: two
 * triangles sharing a clipped edge then get bit-identical new vertices and no cracks. */
static int vert_less(const cvert *a, const cvert *b)
{
    for (int i = 0; i < 4; i++)
        if (a->c[i] != b->c[i])
            return a->c[i] < b->c[i];
    for (int i = 0; i < NT; i++)
        if (a->t[i] != b->t[i])
            return a->t[i] < b->t[i];
    return 0;
}

static cvert intersect(const cvert *a, const cvert *b, int k)
{
    if (vert_less(b, a)) {
        const cvert *s = a;
        a = b;
        b = s;
    }
    double da = plane_dist(a, k), db = plane_dist(b, k);
    double s = da / (da - db);
    cvert r;
    for (int i = 0; i < 4; i++)
        r.c[i] = a->c[i] + s * (b->c[i] - a->c[i]);
    for (int i = 0; i < NT; i++)
        r.t[i] = a->t[i] + s * (b->t[i] - a->t[i]);
    /* Put the new vertex exactly on the plane. Interpolating from a far endpoint (say
     * x = -1e30) loses everything below that endpoint's magnitude times the rounding error,
     * which would leave the vertex anywhere near the plane; the coordinate the plane fixes is
     * therefore set, so that the clipped polygon stays inside the clip region and the guard
     * band keeps the later fixed-point arithmetic in range. */
    switch (k) {
    case 0: r.c[2] = -r.c[3]; break;
    case 1: r.c[3] = W_MIN; break;
    case 2: r.c[0] = GUARD * r.c[3]; break;
    case 3: r.c[0] = -GUARD * r.c[3]; break;
    case 4: r.c[1] = GUARD * r.c[3]; break;
    default: r.c[1] = -GUARD * r.c[3]; break;
    }
    return r;
}

/* Clip the polygon in[0..n-1] against every plane; returns the vertex count (0 if nothing is
 * left). Uses in and tmp as ping-pong buffers; the result is in *out. */
static int clip_polygon(cvert *in, cvert *tmp, int n, cvert **out)
{
    cvert *src = in, *dst = tmp;
    for (int k = 0; k < NPLANES && n > 0; k++) {
        int all_in = 1;
        for (int i = 0; i < n; i++)
            if (!(plane_dist(&src[i], k) >= 0.0)) {
                all_in = 0;
                break;
            }
        if (all_in)
            continue;
        int m = 0;
        for (int i = 0; i < n; i++) {
            const cvert *a = &src[i], *b = &src[(i + 1) % n];
            double da = plane_dist(a, k), db = plane_dist(b, k);
            int ina = da >= 0.0, inb = db >= 0.0;
            if (ina)
                dst[m++] = *a;
            if (ina != inb && m < MAX_POLY)
                dst[m++] = intersect(a, b, k);
            if (m >= MAX_POLY)
                break;
        }
        n = m < 3 ? 0 : m;
        cvert *s = src;
        src = dst;
        dst = s;
    }
    *out = src;
    return n;
}

/* ---- rasterization ----------------------------------------------------------------------- */

typedef struct svert {
    long long x, y; /* snapped screen position, 1/SUBPIXEL pixel units */
    double z;       /* NDC depth */
    double iw;      /* 1/w */
    double tw[NT];  /* u/w, v/w of each stage */
} svert;

typedef struct rctx {
    sc_target *t;
    int textured;
    int nstages;                               /* texture stages when textured: 1 + nmore */
    const sc_image *texs[SC_RASTER_MAX_STAGES]; /* texs[0] = tex */
    uint32_t wrap;
    const sc_image *tex;
    uint8_t color[3];
    sc_frag_fn fn;
    void *user;
    long written;
} rctx;

static long long orient(const svert *a, const svert *b, long long px, long long py)
{
    return (b->x - a->x) * (py - a->y) - (b->y - a->y) * (px - a->x);
}

/* Top-left rule for the edge a -> b of a triangle with orient(v0, v1, v2) > 0 in the y-down
 * pixel frame: a top edge runs in +x (dy == 0, dx > 0), a left edge upwards (dy < 0). */
static int top_left(const svert *a, const svert *b)
{
    long long dx = b->x - a->x, dy = b->y - a->y;
    return dy < 0 || (dy == 0 && dx > 0);
}

/* floor(a / SUBPIXEL) for any sign. */
static long long floor_div_sub(long long a)
{
    return a >= 0 ? a / SUBPIXEL : -((-a + SUBPIXEL - 1) / SUBPIXEL);
}

/* Rasterize a triangle whose orientation is positive (area2 > 0). */
static void raster_tri(rctx *r, const svert *a, const svert *b, const svert *c, long long area2)
{
    sc_target *t = r->t;
    long long minx = a->x, maxx = a->x, miny = a->y, maxy = a->y;
    const svert *vs[2] = {b, c};
    for (int i = 0; i < 2; i++) {
        if (vs[i]->x < minx) minx = vs[i]->x;
        if (vs[i]->x > maxx) maxx = vs[i]->x;
        if (vs[i]->y < miny) miny = vs[i]->y;
        if (vs[i]->y > maxy) maxy = vs[i]->y;
    }
    /* Pixel px has its centre at px * SUBPIXEL + SUBPIXEL / 2: the candidates are
     * ceil((min - S/2) / S) .. floor((max - S/2) / S), scissored to the target. */
    long long px0 = -floor_div_sub(-(minx - SUBPIXEL / 2));
    long long px1 = floor_div_sub(maxx - SUBPIXEL / 2);
    long long py0 = -floor_div_sub(-(miny - SUBPIXEL / 2));
    long long py1 = floor_div_sub(maxy - SUBPIXEL / 2);
    if (px0 < 0) px0 = 0;
    if (py0 < 0) py0 = 0;
    if (px1 > t->w - 1) px1 = t->w - 1;
    if (py1 > t->h - 1) py1 = t->h - 1;
    if (px0 > px1 || py0 > py1)
        return;

    /* Edge functions: e0 is the weight of a (edge b -> c), e1 of b (c -> a), e2 of c (a -> b).
     * A pixel is inside iff every e >= its bias (0 on a top-left edge, else 1). */
    long long bias0 = top_left(b, c) ? 0 : 1;
    long long bias1 = top_left(c, a) ? 0 : 1;
    long long bias2 = top_left(a, b) ? 0 : 1;
    long long cx = px0 * SUBPIXEL + SUBPIXEL / 2, cy = py0 * SUBPIXEL + SUBPIXEL / 2;
    long long row0 = orient(b, c, cx, cy), row1 = orient(c, a, cx, cy), row2 = orient(a, b, cx, cy);
    /* Steps per pixel: d/dx of orient(p, q, .) is -(q.y - p.y), d/dy is (q.x - p.x). */
    long long sx0 = -(c->y - b->y) * SUBPIXEL, sy0 = (c->x - b->x) * SUBPIXEL;
    long long sx1 = -(a->y - c->y) * SUBPIXEL, sy1 = (a->x - c->x) * SUBPIXEL;
    long long sx2 = -(b->y - a->y) * SUBPIXEL, sy2 = (b->x - a->x) * SUBPIXEL;
    double inv_area = 1.0 / (double)area2;

    for (long long py = py0; py <= py1; py++) {
        long long e0 = row0, e1 = row1, e2 = row2;
        size_t rowbase = (size_t)py * (size_t)t->w;
        for (long long px = px0; px <= px1; px++) {
            if (e0 >= bias0 && e1 >= bias1 && e2 >= bias2) {
                double l0 = (double)e0 * inv_area, l1 = (double)e1 * inv_area;
                double l2 = (double)e2 * inv_area;
                double z = l0 * a->z + l1 * b->z + l2 * c->z;
                size_t i = rowbase + (size_t)px;
                float zf = (float)z;
                if (z <= 1.0 && zf < t->depth[i]) {
                    float u = 0.0f, v = 0.0f;
                    uint8_t *dst = t->color.rgb + 3 * i;
                    if (r->textured) {
                        double iw = l0 * a->iw + l1 * b->iw + l2 * c->iw;
                        float rgb[3];
                        for (int k = 0; k < r->nstages; k++) {
                            double uw = l0 * a->tw[2 * k] + l1 * b->tw[2 * k] + l2 * c->tw[2 * k];
                            double vw = l0 * a->tw[2 * k + 1] + l1 * b->tw[2 * k + 1] +
                                        l2 * c->tw[2 * k + 1];
                            float su = (float)(uw / iw), sv = (float)(vw / iw), s3[3];
                            if (k == 0)
                                u = su, v = sv;
                            if (r->wrap >> k & 1u)
                                sc_sample_bilinear_wrap(r->texs[k], su, sv, k ? s3 : rgb);
                            else
                                sc_sample_bilinear(r->texs[k], su, sv, k ? s3 : rgb);
                            if (k) /* MODULATE */
                                for (int q = 0; q < 3; q++)
                                    rgb[q] = rgb[q] * s3[q] / 255.0f;
                        }
                        for (int k = 0; k < 3; k++) {
                            float q = rgb[k] + 0.5f;
                            dst[k] = (uint8_t)(q >= 255.0f ? 255.0f : q <= 0.0f ? 0.0f : q);
                        }
                    } else {
                        dst[0] = r->color[0];
                        dst[1] = r->color[1];
                        dst[2] = r->color[2];
                    }
                    t->depth[i] = zf;
                    r->written++;
                    if (r->fn)
                        r->fn(r->user, (int)px, (int)py, zf, u, v);
                }
            }
            e0 += sx0;
            e1 += sx1;
            e2 += sx2;
        }
        row0 += sy0;
        row1 += sy1;
        row2 += sy2;
    }
}

static int finite4(const float *p, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(p[i]))
            return 0;
    return 1;
}

long sc_raster_draw_cb(sc_target *t, const sc_draw *d, sc_frag_fn fn, void *user)
{
    if (!target_ok(t) || !d || !d->clip)
        return -1;
    if (d->ntris > 0 && !d->idx)
        return -1;
    if (d->uv && !image_ok(d->tex))
        return -1;
    if (d->tri_mask && !d->tri_color)
        return -1;
    if (d->cull != SC_CULL_NONE && d->cull != SC_CULL_BACK_CCW_FRONT &&
        d->cull != SC_CULL_BACK_CW_FRONT)
        return -1;
    if (d->nmore > SC_RASTER_MAX_STAGES - 1 || (d->nmore && !d->uv))
        return -1;
    for (uint32_t k = 0; k < d->nmore; k++)
        if (!d->uv_more[k] || !image_ok(d->tex_more[k]))
            return -1;
    for (size_t i = 0; i < 3 * (size_t)d->ntris; i++)
        if (d->idx[i] >= d->nverts)
            return -1;

    rctx r = {.t = t, .tex = d->tex, .fn = fn, .user = user};
    r.nstages = 1 + (int)d->nmore;
    r.texs[0] = d->tex;
    for (uint32_t k = 0; k < d->nmore; k++)
        r.texs[k + 1] = d->tex_more[k];
    r.wrap = d->wrap;
    const double W = (double)t->w, H = (double)t->h;

    for (uint32_t tri = 0; tri < d->ntris; tri++) {
        const uint32_t *ix = d->idx + 3 * (size_t)tri;
        cvert buf0[MAX_POLY], buf1[MAX_POLY];
        int ok = 1;
        for (int k = 0; k < 3 && ok; k++) {
            const float *c = d->clip + 4 * (size_t)ix[k];
            if (!finite4(c, 4)) {
                ok = 0;
                break;
            }
            for (int j = 0; j < 4; j++)
                buf0[k].c[j] = (double)c[j];
            for (int j = 0; j < NT; j++)
                buf0[k].t[j] = 0.0;
            if (d->uv) {
                for (uint32_t st = 0; st <= d->nmore && ok; st++) {
                    const float *uvs = st ? d->uv_more[st - 1] : d->uv;
                    const float *uv = uvs + 2 * (size_t)ix[k];
                    if (!finite4(uv, 2)) {
                        ok = 0;
                        break;
                    }
                    buf0[k].t[2 * st] = (double)uv[0];
                    buf0[k].t[2 * st + 1] = (double)uv[1];
                }
            }
        }
        if (!ok)
            continue;

        if (d->tri_color && (d->tri_mask ? d->tri_mask[tri] != 0 : d->uv == NULL)) {
            r.textured = 0;
            memcpy(r.color, d->tri_color + 3 * (size_t)tri, 3);
        } else if (d->uv) {
            r.textured = 1;
        } else {
            r.textured = 0;
            memcpy(r.color, d->flat, 3);
        }

        cvert *poly;
        int n = clip_polygon(buf0, buf1, 3, &poly);
        if (n < 3)
            continue;

        svert sv[MAX_POLY];
        for (int k = 0; k < n; k++) {
            const cvert *v = &poly[k];
            double iw = 1.0 / v->c[3];
            double nx = v->c[0] * iw, ny = v->c[1] * iw;
            double xs = (nx * 0.5 + 0.5) * W, ys = (0.5 - ny * 0.5) * H;
            sv[k].x = llround(xs * SUBPIXEL);
            sv[k].y = llround(ys * SUBPIXEL);
            sv[k].z = v->c[2] * iw;
            sv[k].iw = iw;
            for (int j = 0; j < NT; j++)
                sv[k].tw[j] = v->t[j] * iw;
        }

        /* Winding of the whole (convex) polygon in the y-down pixel frame; the NDC frame has y
         * flipped, so CCW in NDC is a negative area here. */
        long long area = 0;
        for (int k = 1; k + 1 < n; k++)
            area += orient(&sv[0], &sv[k], sv[k + 1].x, sv[k + 1].y);
        if (area == 0)
            continue;
        int ccw = area < 0;
        if ((d->cull == SC_CULL_BACK_CCW_FRONT && !ccw) || (d->cull == SC_CULL_BACK_CW_FRONT && ccw))
            continue;

        for (int k = 1; k + 1 < n; k++) {
            long long a2 = orient(&sv[0], &sv[k], sv[k + 1].x, sv[k + 1].y);
            /* Slivers that snapping turned over (or flattened) are dropped. */
            if (a2 == 0 || (a2 < 0) != (area < 0))
                continue;
            if (a2 > 0)
                raster_tri(&r, &sv[0], &sv[k], &sv[k + 1], a2);
            else
                raster_tri(&r, &sv[0], &sv[k + 1], &sv[k], -a2);
        }
    }
    return r.written;
}

long sc_raster_draw(sc_target *t, const sc_draw *d)
{
    return sc_raster_draw_cb(t, d, NULL, NULL);
}
