/* pictures.c - a picture's panels rasterized from the simulation's texture coordinates.
 *
 * Each object is drawn in its own API's camera (D3D: left-handed, looking along +z; GL:
 * right-handed, looking along -z; both with x right and y up on the screen, so the same numbers
 * seen through the two conventions are mirror images, as they would be on the two APIs) with a
 * perspective projection from the scene's fov_y, near and far. Texture coordinates are sampled
 * on the procedural sphere map (envmap.c) with OpenGL's t up; D3D's v runs down, so D3D objects
 * sample (u, 1 - v). Objects whose texture matrix places the map in a tile of an atlas sample an
 * atlas of tinted copies of the map, so each tile can be told apart (make_atlas). A diff panel
 * draws the first object's triangles coloured by how far apart the two objects' texture
 * coordinates are, in texels of the texture they sample (sc_heat_color), with a legend in a
 * strip below the panels. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "raster.h"
#include "scene.h"

/* Clip-space positions of object o's mesh at the simulation's frame. */
static int clip_positions(const sc_sim *sim, const sc_object *o, float aspect, float *clip)
{
    const sc_scene *s = sim->scene;
    const sc_mesh *m = &sim->meshes[o->mesh];
    uint32_t frame = sim->frame;
    float eye[3], target[3], up[3], view[16], world[16], bw[4][16];
    sc_scene_camera(s, frame, eye, target, up);
    sc_view_matrix(o->tg.api, eye, target, up, view);
    sc_scene_world(s, o, frame, world);
    uint32_t nb = 0;
    if (o->tg.api == TG_API_D3D && o->tg.vertex_blend) {
        sc_scene_blend_worlds(s, o, frame, bw);
        nb = o->tg.vertex_blend + 1;
    }
    double V[16], W[16], B[4][16];
    for (int k = 0; k < 16; k++) {
        V[k] = (double)view[k], W[k] = (double)world[k];
        for (uint32_t b = 0; b < nb; b++)
            B[b][k] = (double)bw[b][k];
    }
    double f = 1.0 / tan((double)s->camera.fov_y * 3.14159265358979323846 / 360.0);
    double zn = (double)s->camera.znear, zf = (double)s->camera.zfar;
    for (uint32_t i = 0; i < m->nverts; i++) {
        double p[3] = {(double)m->x[i], (double)m->y[i], (double)m->z[i]}, w4[4] = {0, 0, 0, 0};
        if (nb) {
            double left = 1.0;
            for (uint32_t k = 0; k < nb; k++) {
                double wk = k + 1 < nb ? (double)m->w[k][i] : left;
                left -= k + 1 < nb ? (double)m->w[k][i] : 0.0;
                for (int c = 0; c < 4; c++)
                    w4[c] += wk * (p[0] * B[k][c] + p[1] * B[k][4 + c] + p[2] * B[k][8 + c] +
                                   B[k][12 + c]);
            }
        } else {
            for (int c = 0; c < 4; c++)
                w4[c] = p[0] * W[c] + p[1] * W[4 + c] + p[2] * W[8 + c] + W[12 + c];
        }
        double cam[3];
        for (int c = 0; c < 3; c++)
            cam[c] = w4[0] * V[c] + w4[1] * V[4 + c] + w4[2] * V[8 + c] + w4[3] * V[12 + c];
        double depth = o->tg.api == TG_API_D3D ? cam[2] : -cam[2];
        clip[4 * i + 0] = (float)(cam[0] * f / (double)aspect);
        clip[4 * i + 1] = (float)(cam[1] * f);
        clip[4 * i + 2] = (float)((depth * (zf + zn) - 2.0 * zf * zn) / (zf - zn));
        clip[4 * i + 3] = (float)depth;
    }
    return 0;
}

/* The object's (u, v) in the sampling convention (t up), projective divide where GL's q or a
 * projected D3D coordinate asks for it. */
static void object_uv(const sc_sim *sim, uint32_t oi, float *uv)
{
    const sc_object *o = &sim->scene->objects[oi];
    const sc_simobj *so = &sim->obj[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    uint32_t count = so->plan.out_count;
    int gl = o->tg.api == TG_API_GL;
    int proj = !gl && (o->tg.ttff & TG_TTFF_PROJECTED) && o->tg.projected == TG_PROJECTED_KEEP;
    for (uint32_t i = 0; i < m->nverts; i++) {
        float u = so->out[0][i], v = so->out[1][i];
        float q = gl ? so->out[3][i] : proj ? so->out[count - 1][i] : 1.0f;
        if (q != 1.0f && q != 0.0f)
            u /= q, v /= q;
        uv[2 * i] = u;
        uv[2 * i + 1] = gl ? v : 1.0f - v;
    }
}

/* Tile layout of an object's texture matrix, if it has a tile operation. */
static int object_tiles(const sc_object *o, uint32_t *cols, uint32_t *rows)
{
    for (uint32_t k = 0; k < o->ntexops; k++)
        if (o->texops[k].kind == SC_TEXOP_TILE) {
            *cols = o->texops[k].tile.cols, *rows = o->texops[k].tile.rows;
            return 1;
        }
    return 0;
}

/* An atlas of cols x rows copies of env, tile i (the tile operation's index: column i % cols,
 * row i / cols) tinted by tint[i % 6]: white, red (1, 0.6, 0.6), green (0.6, 1, 0.6), blue
 * (0.6, 0.6, 1), yellow (1, 1, 0.5), cyan (0.5, 1, 1). The tile operation puts row 0 at
 * coordinate 0 in both APIs, and the samplers read the image with the coordinate of each API:
 * GL's t runs up (t = 0 is the image's bottom row), D3D's v down (object_uv samples 1 - v, so
 * v = 0 is the top row). So row 0 of the tiles is the bottom row of the image for GL and the
 * top row for D3D (v_down); laid out for the other API, a D3D object would show the tile of
 * another index. */
static int make_atlas(const sc_image *env, uint32_t cols, uint32_t rows, int v_down,
                      sc_image *atlas)
{
    static const float tint[6][3] = {{1.0f, 1.0f, 1.0f}, {1.0f, 0.6f, 0.6f}, {0.6f, 1.0f, 0.6f},
                                     {0.6f, 0.6f, 1.0f}, {1.0f, 1.0f, 0.5f}, {0.5f, 1.0f, 1.0f}};
    if (sc_image_alloc(atlas, env->w * (int)cols, env->h * (int)rows) != 0)
        return -1;
    for (uint32_t r = 0; r < rows; r++)
        for (uint32_t c = 0; c < cols; c++) {
            const float *t = tint[(r * cols + c) % 6];
            int ox = (int)c * env->w, oy = (int)(v_down ? r : rows - 1 - r) * env->h;
            for (int y = 0; y < env->h; y++)
                for (int x = 0; x < env->w; x++)
                    for (int k = 0; k < 3; k++) {
                        float v =
                            (float)
                                env->rgb[3 * ((size_t)y * (size_t)env->w + (size_t)x) + (size_t)k] *
                            t[k];
                        atlas->rgb[3 * ((size_t)(oy + y) * (size_t)atlas->w + (size_t)(ox + x)) +
                                   (size_t)k] = (uint8_t)(v > 255.0f ? 255.0f : v);
                    }
        }
    return 0;
}

static int draw_object(sc_target *t, const sc_sim *sim, uint32_t oi, const sc_image *env,
                       const uint8_t *tri_color, const uint8_t *tri_mask, float aspect)
{
    const sc_object *o = &sim->scene->objects[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    float *clip = malloc((size_t)m->nverts * 4 * sizeof(float) + 16);
    float *uv = malloc((size_t)m->nverts * 2 * sizeof(float) + 16);
    sc_image atlas = {0, 0, NULL};
    int rc = -1;
    if (!clip || !uv)
        goto done;
    clip_positions(sim, o, aspect, clip);
    object_uv(sim, oi, uv);
    uint32_t cols, rows;
    const sc_image *tex = env;
    if (!tri_mask && object_tiles(o, &cols, &rows)) {
        if (make_atlas(env, cols, rows, o->tg.api == TG_API_D3D, &atlas) != 0)
            goto done;
        tex = &atlas;
    }
    sc_draw d;
    memset(&d, 0, sizeof d);
    d.clip = clip;
    d.uv = tri_mask ? NULL : uv;
    d.nverts = m->nverts;
    d.idx = m->idx;
    d.ntris = m->ntris;
    d.tex = tex;
    d.tri_color = tri_color;
    d.tri_mask = tri_mask;
    d.cull = o->tg.api == TG_API_D3D ? SC_CULL_BACK_CW_FRONT : SC_CULL_BACK_CCW_FRONT;
    rc = sc_raster_draw(t, &d) < 0 ? -1 : 0;
done:
    sc_image_free(&atlas);
    free(clip);
    free(uv);
    return rc;
}

void sc_heat_color(double texels, uint8_t rgb[3])
{
    static const double stop[4][3] = {
        {0.0, 0.0, 0.0}, {120.0, 40.0, 200.0}, {240.0, 80.0, 40.0}, {255.0, 240.0, 100.0}};
    int k = 2;
    double f = 1.0; /* NaN and 16 texels or more: the top colour */
    if (!isnan(texels) && texels < 16.0) {
        if (texels <= 0.0)
            k = 0, f = 0.0;
        else if (texels <= 1.0)
            k = 0, f = texels;
        else if (texels <= 4.0)
            k = 1, f = log2(texels) / 2.0;
        else
            k = 2, f = log2(texels / 4.0) / 2.0;
    }
    for (int c = 0; c < 3; c++)
        rgb[c] = (uint8_t)floor(stop[k][c] + (stop[k + 1][c] - stop[k][c]) * f + 0.5);
}

/* The size in texels of the texture object o samples: the sphere map, or its atlas. */
static void texture_size(const sc_object *o, const sc_image *env, double *w, double *h)
{
    uint32_t cols = 1, rows = 1;
    object_tiles(o, &cols, &rows);
    *w = (double)env->w * (double)cols, *h = (double)env->h * (double)rows;
}

/* Triangles of a coloured by the largest distance, over their vertices, between a's and b's
 * sampled (u, v) in texels of the texture a samples (+inf where either is not finite), grey
 * where every vertex has the same bits in both (texgen's first two outputs and the sampled
 * (u, v)). *ndiff: the triangles where any vertex differs; *max_texels: the largest distance
 * over the mesh's vertices. 0, or -1 (memory). */
static int diff_colors(const sc_sim *sim, uint32_t a, uint32_t b, const sc_image *env,
                       uint8_t *color, uint8_t *mask, uint32_t *ndiff, double *max_texels)
{
    const sc_object *oa = &sim->scene->objects[a];
    const sc_mesh *m = &sim->meshes[oa->mesh];
    float *uva = malloc((size_t)m->nverts * 2 * sizeof(float) + 16);
    float *uvb = malloc((size_t)m->nverts * 2 * sizeof(float) + 16);
    double *dist = malloc((size_t)m->nverts * sizeof(double) + 16);
    uint8_t *differs = malloc((size_t)m->nverts + 16);
    if (!uva || !uvb || !dist || !differs) {
        free(uva), free(uvb), free(dist), free(differs);
        return -1;
    }
    object_uv(sim, a, uva);
    object_uv(sim, b, uvb);
    double w, h;
    texture_size(oa, env, &w, &h);
    *max_texels = 0.0;
    for (uint32_t i = 0; i < m->nverts; i++) {
        const float *p = &uva[2 * i], *q = &uvb[2 * i];
        int raw = 0;
        for (int c = 0; c < 2; c++)
            raw |= memcmp(&sim->obj[a].out[c][i], &sim->obj[b].out[c][i], sizeof(float));
        differs[i] = raw || memcmp(p, q, 2 * sizeof(float)) != 0;
        double d = 0.0;
        if (differs[i]) {
            d = hypot(((double)p[0] - (double)q[0]) * w, ((double)p[1] - (double)q[1]) * h);
            if (!isfinite(d)) /* NaN or infinite coordinates */
                d = HUGE_VAL;
        }
        dist[i] = d;
        if (d > *max_texels)
            *max_texels = d;
    }
    *ndiff = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        double d = 0.0;
        int any = 0;
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->idx[3 * t + (uint32_t)k];
            any |= differs[v];
            d = dist[v] > d ? dist[v] : d;
        }
        *ndiff += (uint32_t)(any != 0);
        if (any)
            sc_heat_color(d, &color[3 * t]);
        else
            memset(&color[3 * t], SC_DIFF_SAME_GREY, 3);
        mask[t] = 1;
    }
    free(uva), free(uvb), free(dist), free(differs);
    return 0;
}

static void fill_rect(sc_image *im, int x, int y, int w, int h, const uint8_t c[3])
{
    for (int py = y < 0 ? 0 : y; py < y + h && py < im->h; py++)
        for (int px = x < 0 ? 0 : x; px < x + w && px < im->w; px++)
            memcpy(&im->rgb[3 * ((size_t)py * (size_t)im->w + (size_t)px)], c, 3);
}

/* The heat map's legend in the strip (x, y, w, h) below a diff panel: what the colours measure
 * and the largest distance; a grey swatch "same" (the same bits); a colour bar with its scale
 * (0, 1, 4, 16+ texels). */
static void draw_legend(sc_image *out, int x, int y, int w, int h, double tw, double th,
                        double max_texels)
{
    static const uint8_t text_rgb[3] = {200, 200, 200};
    char line[128];
    char mx[32];
    if (max_texels == 0.0)
        snprintf(mx, sizeof mx, "0");
    else if (isinf(max_texels))
        snprintf(mx, sizeof mx, "not finite");
    else
        snprintf(mx, sizeof mx, "%.3g", max_texels);
    snprintf(line, sizeof line, "distance in texels of the %gx%g map, max %s", tw, th, mx);
    sc_image_text(out, x + 8, y + 4, 1, line, text_rgb[0], text_rgb[1], text_rgb[2]);
    int sx = x + 8, bx = sx + 34, by = y + 14, bw = w - 16 - 34 - 42;
    bw = bw > 200 ? 200 : bw;
    if (bw < 24 || h < 36)
        return;
    static const uint8_t grey[3] = {SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY};
    fill_rect(out, sx + 4, by, 12, 8, grey);
    sc_image_text(out, sx, by + 11, 1, "same", text_rgb[0], text_rgb[1], text_rgb[2]);
    for (int i = 0; i < bw; i++) {
        /* the bar's position p in (0, 1): linear to 1 texel over the first third, then a
         * factor 4 per third */
        double p = ((double)i + 0.5) / (double)bw;
        double d = p <= 1.0 / 3.0 ? 3.0 * p : pow(4.0, 3.0 * p - 1.0);
        uint8_t c[3];
        sc_heat_color(d, c);
        fill_rect(out, bx + i, by, 1, 8, c);
    }
    static const char *const label[4] = {"0", "1", "4", "16+"};
    for (int k = 0; k < 4; k++) {
        int lw, lh, at = bx + bw * k / 3;
        sc_image_text_size(label[k], 1, &lw, &lh);
        if (k == 1 || k == 2)
            fill_rect(out, at, by + 8, 1, 2, text_rgb); /* a tick under the bar */
        int tx = k == 0 ? at : k == 3 ? at - lw : at - lw / 2;
        sc_image_text(out, tx, by + 11, 1, label[k], text_rgb[0], text_rgb[1], text_rgb[2]);
    }
    sc_image_text(out, bx + bw + 6, by, 1, "texels", text_rgb[0], text_rgb[1], text_rgb[2]);
}

int sc_render_picture(const sc_sim *sim, const sc_picture *pic, const sc_image *env, sc_image *out,
                      char *err, size_t errlen)
{
    const int title_h = 20;
    /* a strip for the legends below the panels when a panel shows a diff and there is room */
    int legend_h = 0;
    for (uint32_t k = 0; k < pic->npanels; k++)
        if (pic->panels[k].has_diff && (int)pic->height - title_h - 36 >= 64)
            legend_h = 36;
    int pw = (int)pic->width / (int)(pic->npanels ? pic->npanels : 1),
        ph = (int)pic->height - title_h - legend_h;
    if (pw < 8 || ph < 8 || sc_image_alloc(out, (int)pic->width, (int)pic->height) != 0) {
        snprintf(err, errlen, "picture %s: size %ux%u too small for %u panels", pic->name,
                 (unsigned)pic->width, (unsigned)pic->height, (unsigned)pic->npanels);
        return -1;
    }
    sc_image_fill(out, 24, 24, 28);
    sc_target t;
    if (sc_target_init(&t, pw, ph) != 0) {
        sc_image_free(out);
        snprintf(err, errlen, "picture %s: out of memory", pic->name);
        return -1;
    }
    float aspect = (float)pw / (float)ph;
    int rc = 0;
    for (uint32_t k = 0; k < pic->npanels && rc == 0; k++) {
        const sc_panel *pn = &pic->panels[k];
        sc_target_clear(&t, 40, 40, 48);
        char title[SC_TITLE_MAX + 64];
        snprintf(title, sizeof title, "%s", pn->title);
        for (uint32_t j = 0; j < pn->nobjects && rc == 0; j++)
            rc = draw_object(&t, sim, pn->objects[j], env, NULL, NULL, aspect);
        double max_texels = 0.0;
        if (pn->has_diff && rc == 0) {
            const sc_mesh *m = &sim->meshes[sim->scene->objects[pn->diff[0]].mesh];
            uint8_t *color = malloc((size_t)m->ntris * 3 + 3), *mask = malloc((size_t)m->ntris + 1);
            uint32_t nd = 0;
            int dc = color && mask ? diff_colors(sim, pn->diff[0], pn->diff[1], env, color, mask,
                                                 &nd, &max_texels)
                                   : -1;
            if (dc != 0) {
                rc = -1;
            } else {
                rc = draw_object(&t, sim, pn->diff[0], env, color, mask, aspect);
                snprintf(title, sizeof title, "%s: %u of %u triangles", pn->title, (unsigned)nd,
                         (unsigned)m->ntris);
            }
            free(color);
            free(mask);
        }
        sc_image_blit(out, &t.color, (int)k * pw, title_h);
        sc_image_text(out, (int)k * pw + 6, 6, 1, title, 230, 230, 230);
        if (pn->has_diff && rc == 0 && legend_h) {
            double tw, th;
            texture_size(&sim->scene->objects[pn->diff[0]], env, &tw, &th);
            draw_legend(out, (int)k * pw, title_h + ph, pw, legend_h, tw, th, max_texels);
        }
    }
    sc_target_free(&t);
    if (rc != 0) {
        sc_image_free(out);
        snprintf(err, errlen, "picture %s: drawing failed", pic->name);
    }
    return rc;
}
