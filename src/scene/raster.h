/* raster.h - a small software triangle rasterizer: clip-space input (OpenGL conventions),
 * near-plane clipping, top-left fill rule on a fixed-point grid, depth test, perspective-correct
 * texture coordinates, bilinear sampling.
 *
 * Conventions
 *  - Clip space is OpenGL's: a point is visible iff -w <= x, y, z <= w. Triangles are clipped
 *    (Sutherland-Hodgman, in clip space) against the near plane z >= -w and against w >= 1e-6
 *    (so no division by a tiny or negative w). The screen is not clipped geometrically but by
 *    scissoring the bounding box; to keep the fixed-point arithmetic in range, polygons are
 *    also clipped against a guard band |x|, |y| <= 64 w, far outside the screen, which removes
 *    nothing visible. The far plane is applied per fragment: fragments with z/w > 1 are
 *    discarded (as OpenGL's clipping would).
 *  - Viewport: x_s = (x/w * 0.5 + 0.5) * W, y_s = (0.5 - y/w * 0.5) * H; y is up in NDC, pixel
 *    row 0 is the top row, pixel (px, py) has its centre at (px + 0.5, py + 0.5).
 *  - Screen positions are snapped to 1/256 pixel (round to nearest) and the edge functions are
 *    evaluated exactly in 64-bit integers.
 *  - Fill rule: a pixel is covered iff its centre is strictly inside the triangle, or lies
 *    exactly on a top edge or a left edge (and inside the other two). A top edge is horizontal
 *    with the rest of the triangle below it (larger y_s); a left edge is a non-horizontal edge
 *    with the rest of the triangle to its right. Two triangles sharing an edge therefore cover
 *    each pixel centre on it exactly once; a pixel centre on a shared vertex is covered by
 *    exactly one of the triangles around it when they tile the neighbourhood.
 *  - Winding is defined in the NDC frame (x right, y up), i.e. exactly as OpenGL's
 *    glFrontFace in window coordinates with y up: a triangle (v0, v1, v2) is counter-clockwise
 *    (CCW) iff (x1-x0)(y2-y0) - (x2-x0)(y1-y0) > 0 with x, y = NDC x/w, y/w. In the pixel grid
 *    (row 0 at the top) a CCW triangle appears counter-clockwise too when the image is viewed
 *    normally (the y flip of the viewport is accounted for). Zero-area triangles draw nothing.
 *    For clipped triangles the winding is that of the part left after clipping.
 *  - Depth: NDC z/w in [-1, 1], interpolated linearly in screen space; the test is "less"
 *    (a fragment is written iff z < depth[pixel]); sc_target_clear sets depth to +inf. Depth is
 *    written with the colour.
 *  - Texture coordinates are interpolated perspective-correctly (u/w, v/w and 1/w linearly in
 *    screen space) and sampled with sc_sample_bilinear (v = 0 is the bottom row, v up), or
 *    sc_sample_bilinear_wrap for a stage whose `wrap` bit is set.
 *  - Multitexture: a draw may have up to SC_RASTER_MAX_STAGES texture stages, each with its own
 *    coordinates and texture; a fragment's colour is stage 0's texel modulated by every further
 *    stage's (D3DTOP_MODULATE, GL_MODULATE): c = c0 * c1 / 255 * ... per channel in float,
 *    rounded to 8 bits once at the end.
 */
#ifndef SC_RASTER_H
#define SC_RASTER_H

#include <stdint.h>

#include "image.h"

/* Texture stages of one draw: uv / tex and the uv_more / tex_more of sc_draw. */
#define SC_RASTER_MAX_STAGES 8

/* A colour buffer and a depth buffer of the same size (depth row-major like color). */
typedef struct sc_target {
    int w, h;
    sc_image color;
    float *depth;
} sc_target;

/* Allocate a w x h target (w, h in 1..SC_IMAGE_MAX_DIM), cleared to black and depth +inf.
 * Returns 0, or -1 (then *t is all zero). */
int sc_target_init(sc_target *t, int w, int h);
void sc_target_free(sc_target *t);
/* Colour to (r, g, b), depth to +inf (far). */
void sc_target_clear(sc_target *t, uint8_t r, uint8_t g, uint8_t b);

/* Which screen winding (see the conventions above) is the front face; back faces are culled. */
typedef enum {
    SC_CULL_NONE,           /* draw both */
    SC_CULL_BACK_CCW_FRONT, /* CCW is front: clockwise triangles are culled (OpenGL default) */
    SC_CULL_BACK_CW_FRONT   /* CW is front: counter-clockwise triangles are culled */
} sc_cull;

typedef struct sc_draw {
    const float *clip;        /* 4 floats per vertex: clip-space x, y, z, w (required) */
    const float *uv;          /* 2 floats per vertex, or NULL (then tri_color / flat) */
    uint32_t nverts;
    const uint32_t *idx;      /* 3 indices per triangle (required if ntris > 0) */
    uint32_t ntris;
    const sc_image *tex;      /* required if uv != NULL; sampled bilinearly, v up, clamp */
    const uint8_t *tri_color; /* optional: 3 bytes per triangle */
    const uint8_t *tri_mask;  /* optional: 1 byte per triangle; requires tri_color */
    uint8_t flat[3];          /* colour of the untextured triangles */
    sc_cull cull;
    /* more texture stages (needs uv): stage k = 1..nmore samples tex_more[k-1] at
     * uv_more[k-1] (2 floats per vertex, perspective-correct as uv) and modulates */
    uint32_t nmore;           /* 0..SC_RASTER_MAX_STAGES-1 */
    const float *uv_more[SC_RASTER_MAX_STAGES - 1];
    const sc_image *tex_more[SC_RASTER_MAX_STAGES - 1];
    uint32_t wrap;            /* bit k: stage k (0: tex) repeats its texture (WRAP) instead of
                                 clamping at the edges */
} sc_draw;
/* The colour of triangle t:
 *   - tri_color[3t..3t+2] if tri_color != NULL and (tri_mask != NULL ? tri_mask[t] != 0
 *     : uv == NULL), i.e. without a mask tri_color colours every triangle of an untextured draw;
 *   - else the texture at the interpolated (u, v) if uv != NULL;
 *   - else flat.
 * Triangles with a non-finite clip coordinate or texture coordinate (of any stage) are
 * skipped. */

/* Draw d into t. Returns the number of pixels written (fragments that passed the depth test),
 * or -1 on bad input, in which case nothing is drawn: t or d NULL, t not allocated or
 * inconsistent, clip NULL, idx NULL with ntris > 0, an index >= nverts, uv != NULL without a
 * valid tex, tri_mask without tri_color, an invalid cull value, nmore above
 * SC_RASTER_MAX_STAGES - 1 or without uv, a stage k <= nmore without its uv_more or a valid
 * tex_more. */
long sc_raster_draw(sc_target *t, const sc_draw *d);

/* Per-fragment hook for tests and debugging: called for every fragment written, after the
 * colour and depth were stored, with the pixel, its depth z/w and the perspective-correct
 * (u, v) (0, 0 when the draw has no uv). */
typedef void (*sc_frag_fn)(void *user, int x, int y, float z, float u, float v);
long sc_raster_draw_cb(sc_target *t, const sc_draw *d, sc_frag_fn fn, void *user);

/* Bilinear sample of tex at (u, v) in [0, 1]^2: texel (i, row) has its centre at
 * u = (i + 0.5) / w, v = 1 - (row + 0.5) / h (row 0 is the top row of the image, v = 0 the
 * bottom edge, v up); coordinates outside are clamped to the edge texels. Channels in [0, 255]
 * as floats. NaN coordinates are taken as 0. rgb = 0 if tex is not a valid image. */
void sc_sample_bilinear(const sc_image *tex, float u, float v, float rgb[3]);
/* The same with the texture repeated (D3DTADDRESS_WRAP, GL_REPEAT): (u, v) and (u + i, v + j)
 * sample alike for integers i, j, and the bilinear neighbours of an edge texel are on the
 * opposite edge. Non-finite coordinates are taken as 0. */
void sc_sample_bilinear_wrap(const sc_image *tex, float u, float v, float rgb[3]);

#endif
