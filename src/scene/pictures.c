/* pictures.c - a picture's panels rasterized from the simulation's texture coordinates.
 *
 * Each object is drawn in its own API's camera (D3D: left-handed, looking along +z; GL:
 * right-handed, looking along -z; both with x right and y up on the screen, so the same numbers
 * seen through the two conventions are mirror images, as they would be on the two APIs) with a
 * perspective projection from the scene's fov_y, near and far, then framed: each panel's image
 * plane is scaled and shifted so that its drawn objects' projected bounds fill SC_FIT of the
 * panel, centred (the camera's position and direction are kept: only the field of view narrows
 * or widens and its centre moves, as an off-axis lens would; sc_picture_layout, framing).
 * Texture coordinates are sampled on the procedural sphere map (envmap.c) with OpenGL's t up;
 * D3D's v runs down, so D3D objects sample (u, 1 - v). D3D SPHEREMAP objects, whose v grows
 * upward (v = 0.5 R'y + 0.5) while D3D's v addresses rows downward, sample the map flipped
 * vertically, as a D3D program would store a sphere map for SPHEREMAP: up reflects up, as in GL
 * (the caption says so). Objects whose texture matrix places the map in a tile of an atlas
 * sample an atlas of tinted copies of the map, so each tile can be told apart (make_atlas). A
 * diff panel draws the first object's triangles coloured by how far apart the two objects'
 * texture coordinates are, in texels of the texture they sample (sc_heat_color); an outline
 * panel outlines the region of its object's triangles whose coordinates differ from another
 * object's. Below the panels: a legend strip (the environment map's directions, the heat
 * scale under each diff panel) and caption lines (the scene's caption, what the outlines
 * mark, how the frame was picked, the D3D SPHEREMAP convention, how several texture stages
 * combine).
 *
 * Texture stages: an object draws every one of its stages, each sampling its own image at its
 * own coordinates (texgen's output set of that stage): the sphere map as above, or, for
 * image = "checker", a repeating checkerboard (WRAP addressing). The fragment's colour is
 * stage 0's texel modulated by each further stage's (D3DTOP_MODULATE / GL_MODULATE: the
 * product per channel, over 255 per extra stage), as a fixed-function pipeline with
 * COLOROP MODULATE on the stages after the first (and SELECTARG1 TEXTURE on the first)
 * combines them. Diff and outline panels compare every stage the two objects both have. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "raster.h"
#include "scene.h"

static const uint8_t panel_bg[3] = {SC_PANEL_BG_R, SC_PANEL_BG_G, SC_PANEL_BG_B};
static const uint8_t outline_rgb[3] = {SC_OUTLINE_R, SC_OUTLINE_G, SC_OUTLINE_B};
static const uint8_t text_rgb[3] = {210, 210, 210};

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

/* Stage k of the object: its (u, v) in the sampling convention (t up), projective divide
 * where GL's q or a projected D3D coordinate asks for it. */
static void object_uv(const sc_sim *sim, uint32_t oi, uint32_t k, float *uv)
{
    const sc_object *o = &sim->scene->objects[oi];
    const sc_simobj *so = &sim->obj[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    const sc_stage *st = &o->stage[k];
    uint32_t count = so->plan.stage[k].out_count;
    int gl = o->tg.api == TG_API_GL;
    int proj = !gl && (st->ttff & TG_TTFF_PROJECTED) && o->tg.projected == TG_PROJECTED_KEEP;
    for (uint32_t i = 0; i < m->nverts; i++) {
        float u = so->out[k][0][i], v = so->out[k][1][i];
        float q = gl ? so->out[k][3][i] : proj ? so->out[k][count - 1][i] : 1.0f;
        if (q != 1.0f && q != 0.0f)
            u /= q, v /= q;
        uv[2 * i] = u;
        uv[2 * i + 1] = gl ? v : 1.0f - v;
    }
}

/* Tile layout of stage k's texture matrix, if it has a tile operation. */
static int object_tiles(const sc_object *o, uint32_t k, uint32_t *cols, uint32_t *rows)
{
    const sc_stage *st = &o->stage[k];
    for (uint32_t j = 0; j < st->ntexops; j++)
        if (st->texops[j].kind == SC_TEXOP_TILE) {
            *cols = st->texops[j].tile.cols, *rows = st->texops[j].tile.rows;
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


/* --- framing ------------------------------------------------------------------------------ */

typedef struct framing {
    double s, cx, cy; /* NDC' = s (NDC - c) */
} framing;

static void apply_framing(float *clip, uint32_t n, const framing *f)
{
    for (uint32_t i = 0; i < n; i++) {
        double w = (double)clip[4 * i + 3];
        clip[4 * i + 0] = (float)(f->s * ((double)clip[4 * i + 0] - f->cx * w));
        clip[4 * i + 1] = (float)(f->s * ((double)clip[4 * i + 1] - f->cy * w));
    }
}

/* The objects a panel draws: its objects, then a diff's first object. */
static uint32_t panel_drawn(const sc_panel *pn, uint32_t list[SC_MAX_PANEL_OBJECTS + 1])
{
    uint32_t n = 0;
    for (uint32_t j = 0; j < pn->nobjects; j++)
        list[n++] = pn->objects[j];
    if (pn->has_diff)
        list[n++] = pn->diff[0];
    return n;
}

/* Extend b (x0, y0, x1, y1 in NDC) by object oi's vertices in front of the near plane. */
static int bounds_add(const sc_sim *sim, uint32_t oi, float aspect, double b[4], int *any)
{
    const sc_object *o = &sim->scene->objects[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    float *clip = malloc((size_t)m->nverts * 4 * sizeof(float) + 16);
    if (!clip)
        return -1;
    clip_positions(sim, o, aspect, clip);
    for (uint32_t i = 0; i < m->nverts; i++) {
        double x = (double)clip[4 * i], y = (double)clip[4 * i + 1], z = (double)clip[4 * i + 2],
               w = (double)clip[4 * i + 3];
        if (!(w > 0.0) || !(z >= -w) || !isfinite(x / w) || !isfinite(y / w))
            continue;
        x /= w, y /= w;
        if (!*any || x < b[0])
            b[0] = x;
        if (!*any || y < b[1])
            b[1] = y;
        if (!*any || x > b[2])
            b[2] = x;
        if (!*any || y > b[3])
            b[3] = y;
        *any = 1;
    }
    free(clip);
    return 0;
}

/* The framing that puts bounds b in SC_FIT of the panel, centred; identity without bounds. */
static framing fit_bounds(const double b[4], int any)
{
    framing f = {1.0, 0.0, 0.0};
    if (!any)
        return f;
    double ext = fmax(b[2] - b[0], b[3] - b[1]);
    f.s = ext > 2.0 * SC_FIT / 1e4 ? 2.0 * SC_FIT / ext : 1e4;
    f.cx = 0.5 * (b[0] + b[2]);
    f.cy = 0.5 * (b[1] + b[3]);
    return f;
}

/* Every panel's framing by pic->framing. 0, or -1 (memory). */
static int panel_framings(const sc_sim *sim, const sc_picture *pic, float aspect, framing *fr)
{
    double all[4] = {0, 0, 0, 0};
    int any_all = 0;
    for (uint32_t k = 0; k < pic->npanels; k++) {
        fr[k] = (framing){1.0, 0.0, 0.0};
        if (pic->framing == SC_FRAMING_CAMERA)
            continue;
        uint32_t list[SC_MAX_PANEL_OBJECTS + 1], n = panel_drawn(&pic->panels[k], list);
        double b[4] = {0, 0, 0, 0};
        int any = 0;
        for (uint32_t j = 0; j < n; j++)
            if (bounds_add(sim, list[j], aspect, b, &any) != 0 ||
                bounds_add(sim, list[j], aspect, all, &any_all) != 0)
                return -1;
        fr[k] = fit_bounds(b, any);
    }
    if (pic->framing == SC_FRAMING_PICTURE)
        for (uint32_t k = 0; k < pic->npanels; k++)
            fr[k] = fit_bounds(all, any_all);
    return 0;
}

/* --- textures ------------------------------------------------------------------------------ */

/* Stage k samples the sphere map as D3D SPHEREMAP does (flipped). */
static int stage_flipped(const sc_object *o, uint32_t k)
{
    return o->tg.api == TG_API_D3D && o->stage[k].tci == TG_TCI_SPHEREMAP &&
           o->stage[k].image == SC_IMAGE_ENVMAP;
}

/* Some stage of the object samples the flipped map. */
static int uses_flipped_map(const sc_object *o)
{
    int any = 0;
    for (uint32_t k = 0; k < o->nstages; k++)
        any |= stage_flipped(o, k);
    return any;
}

/* The checkerboard a stage with image = "checker" samples: 8 x 8 squares over [0,1]^2 of
 * SC_CHECKER_SIZE / 8 texels each, cream (240, 224, 192) where the square's column and row
 * have the same parity (the square at u, v in [0, 1/8) is cream) and terracotta (184, 84, 52)
 * elsewhere, sampled with WRAP so that the pattern repeats. */
#define SC_CHECKER_SIZE 256
static int make_checker(sc_image *im)
{
    if (sc_image_alloc(im, SC_CHECKER_SIZE, SC_CHECKER_SIZE) != 0)
        return -1;
    static const uint8_t cream[3] = {240, 224, 192}, terra[3] = {184, 84, 52};
    int cell = SC_CHECKER_SIZE / 8;
    for (int y = 0; y < im->h; y++)
        for (int x = 0; x < im->w; x++) {
            /* row y counts from the top; v = 0 is the bottom row */
            int col = x / cell, row = (im->h - 1 - y) / cell;
            memcpy(&im->rgb[3 * ((size_t)y * (size_t)im->w + (size_t)x)],
                   (col + row) % 2 == 0 ? cream : terra, 3);
        }
    return 0;
}

typedef struct maps {
    const sc_image *env; /* the sphere map as GL samples it (t up) */
    sc_image flipped;    /* the same, rows in reverse order: as D3D SPHEREMAP objects sample it */
    sc_image checker;    /* image = "checker" */
} maps;

static void maps_free(maps *mp)
{
    sc_image_free(&mp->flipped);
    sc_image_free(&mp->checker);
}

static int maps_init(maps *mp, const sc_image *env)
{
    mp->env = env;
    mp->flipped = (sc_image){0, 0, NULL};
    mp->checker = (sc_image){0, 0, NULL};
    if (sc_image_alloc(&mp->flipped, env->w, env->h) != 0 || make_checker(&mp->checker) != 0) {
        maps_free(mp);
        return -1;
    }
    size_t row = 3 * (size_t)env->w;
    for (int y = 0; y < env->h; y++)
        memcpy(mp->flipped.rgb + (size_t)y * row, env->rgb + (size_t)(env->h - 1 - y) * row, row);
    return 0;
}

/* Draw object oi into t with framing fr: textured (each stage its image: the sphere map, its
 * flipped copy or an atlas of either, or the checker; several stages modulated), or with
 * tri_color where tri_mask marks a triangle. with_uv 0 draws without texture coordinates
 * (every triangle in tri_color: the diff panels, which draw triangles with non-finite
 * coordinates too); otherwise triangles with a non-finite coordinate (of any stage) are
 * skipped, as in a textured draw. */
static int draw_object(sc_target *t, const sc_sim *sim, uint32_t oi, const maps *mp,
                       const uint8_t *tri_color, const uint8_t *tri_mask, int with_uv,
                       float aspect, const framing *fr)
{
    const sc_object *o = &sim->scene->objects[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    uint32_t ns = o->nstages;
    float *clip = malloc((size_t)m->nverts * 4 * sizeof(float) + 16);
    float *uv[SC_MAX_STAGES] = {NULL};
    sc_image atlas[SC_MAX_STAGES];
    const sc_image *tex[SC_MAX_STAGES];
    uint32_t wrap = 0;
    long rc = -1;
    int ok = clip != NULL;
    for (uint32_t k = 0; k < SC_MAX_STAGES; k++)
        atlas[k] = (sc_image){0, 0, NULL};
    for (uint32_t k = 0; k < ns && with_uv; k++)
        ok = ok && (uv[k] = malloc((size_t)m->nverts * 2 * sizeof(float) + 16)) != NULL;
    if (!ok)
        goto done;
    clip_positions(sim, o, aspect, clip);
    apply_framing(clip, m->nverts, fr);
    int all_flat = !with_uv; /* no triangle samples the texture: no atlas needed */
    if (with_uv && tri_mask) {
        all_flat = 1;
        for (uint32_t i = 0; all_flat && i < m->ntris; i++)
            all_flat = tri_mask[i] != 0;
    }
    for (uint32_t k = 0; k < ns && with_uv; k++) {
        object_uv(sim, oi, k, uv[k]);
        uint32_t cols, rows;
        if (o->stage[k].image == SC_IMAGE_CHECKER) {
            tex[k] = &mp->checker;
            wrap |= 1u << k;
            continue;
        }
        tex[k] = stage_flipped(o, k) ? &mp->flipped : mp->env;
        if (!all_flat && object_tiles(o, k, &cols, &rows)) {
            if (make_atlas(tex[k], cols, rows, o->tg.api == TG_API_D3D, &atlas[k]) != 0)
                goto done;
            tex[k] = &atlas[k];
        }
    }
    sc_draw d;
    memset(&d, 0, sizeof d);
    d.clip = clip;
    d.uv = with_uv ? uv[0] : NULL;
    d.nverts = m->nverts;
    d.idx = m->idx;
    d.ntris = m->ntris;
    d.tex = with_uv ? tex[0] : mp->env;
    d.tri_color = tri_color;
    d.tri_mask = tri_mask;
    d.cull = o->tg.api == TG_API_D3D ? SC_CULL_BACK_CW_FRONT : SC_CULL_BACK_CCW_FRONT;
    if (with_uv) {
        d.nmore = ns - 1;
        for (uint32_t k = 1; k < ns; k++)
            d.uv_more[k - 1] = uv[k], d.tex_more[k - 1] = tex[k];
        d.wrap = wrap;
    }
    rc = sc_raster_draw(t, &d);
done:
    for (uint32_t k = 0; k < SC_MAX_STAGES; k++) {
        sc_image_free(&atlas[k]);
        free(uv[k]);
    }
    free(clip);
    return rc < 0 ? -1 : 0;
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

/* The size in texels of the texture stage k of object o samples: the sphere map, its atlas,
 * or the checker. */
static void texture_size(const sc_object *o, uint32_t k, const sc_image *env, double *w,
                         double *h)
{
    if (o->stage[k].image == SC_IMAGE_CHECKER) {
        *w = *h = (double)SC_CHECKER_SIZE;
        return;
    }
    uint32_t cols = 1, rows = 1;
    object_tiles(o, k, &cols, &rows);
    *w = (double)env->w * (double)cols, *h = (double)env->h * (double)rows;
}


/* For every triangle of a's mesh: whether any vertex's coordinates differ between a and b in
 * a stage both have (different bits in texgen's first two outputs or in the sampled (u, v)),
 * and, if dist is not NULL, the largest distance over its vertices and those stages between
 * a's and b's sampled (u, v) in texels of the texture a's stage samples (+inf where either is
 * not finite). *ndiff: the triangles that differ; *max_texels: the largest distance over the
 * mesh's vertices. 0, or -1 (memory). */
static int tri_differs(const sc_sim *sim, uint32_t a, uint32_t b, const sc_image *env,
                       uint8_t *tdiff, double *tdist, uint32_t *ndiff, double *max_texels)
{
    const sc_object *oa = &sim->scene->objects[a], *ob = &sim->scene->objects[b];
    const sc_mesh *m = &sim->meshes[oa->mesh];
    uint32_t ns = oa->nstages < ob->nstages ? oa->nstages : ob->nstages;
    float *uva = malloc((size_t)m->nverts * 2 * sizeof(float) + 16);
    float *uvb = malloc((size_t)m->nverts * 2 * sizeof(float) + 16);
    double *dist = malloc((size_t)m->nverts * sizeof(double) + 16);
    uint8_t *differs = malloc((size_t)m->nverts + 16);
    if (!uva || !uvb || !dist || !differs) {
        free(uva), free(uvb), free(dist), free(differs);
        return -1;
    }
    memset(differs, 0, (size_t)m->nverts);
    for (uint32_t i = 0; i < m->nverts; i++)
        dist[i] = 0.0;
    for (uint32_t k = 0; k < ns; k++) {
        object_uv(sim, a, k, uva);
        object_uv(sim, b, k, uvb);
        double w, h;
        texture_size(oa, k, env, &w, &h);
        for (uint32_t i = 0; i < m->nverts; i++) {
            const float *p = &uva[2 * i], *q = &uvb[2 * i];
            int raw = 0;
            for (int c = 0; c < 2; c++)
                raw |= memcmp(&sim->obj[a].out[k][c][i], &sim->obj[b].out[k][c][i],
                              sizeof(float));
            if (!raw && memcmp(p, q, 2 * sizeof(float)) == 0)
                continue;
            differs[i] = 1;
            double d = hypot(((double)p[0] - (double)q[0]) * w, ((double)p[1] - (double)q[1]) * h);
            if (!isfinite(d)) /* NaN or infinite coordinates */
                d = HUGE_VAL;
            if (d > dist[i])
                dist[i] = d;
        }
    }
    double mx = 0.0;
    for (uint32_t i = 0; i < m->nverts; i++)
        mx = dist[i] > mx ? dist[i] : mx;
    uint32_t nd = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        double d = 0.0;
        int any = 0;
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->idx[3 * t + (uint32_t)k];
            any |= differs[v];
            d = dist[v] > d ? dist[v] : d;
        }
        tdiff[t] = (uint8_t)(any != 0);
        if (tdist)
            tdist[t] = d;
        nd += (uint32_t)(any != 0);
    }
    if (ndiff)
        *ndiff = nd;
    if (max_texels)
        *max_texels = mx;
    free(uva), free(uvb), free(dist), free(differs);
    return 0;
}

/* A diff panel's colours: a's triangles in sc_heat_color of their largest distance where they
 * differ, grey where they do not; every triangle flat (mask 1). */
static int diff_colors(const sc_sim *sim, uint32_t a, uint32_t b, const sc_image *env,
                       uint8_t *color, uint8_t *mask, uint32_t *ndiff, double *max_texels)
{
    const sc_mesh *m = &sim->meshes[sim->scene->objects[a].mesh];
    double *dist = malloc((size_t)m->ntris * sizeof(double) + 16);
    if (!dist)
        return -1;
    if (tri_differs(sim, a, b, env, mask, dist, ndiff, max_texels) != 0) {
        free(dist);
        return -1;
    }
    for (uint32_t t = 0; t < m->ntris; t++) {
        if (mask[t])
            sc_heat_color(dist[t], &color[3 * t]);
        else
            memset(&color[3 * t], SC_DIFF_SAME_GREY, 3);
        mask[t] = 1;
    }
    free(dist);
    return 0;
}

/* The stale pass: panel pn's drawn objects in flat colours into ids (cleared to black): object
 * a's triangles red (255, 0, 0) where tdiff marks them, green (0, 255, 0) elsewhere, every
 * other object blue (0, 0, 255); with the panel's framing and depth test, so each pixel tells
 * what the panel shows there. Returns the number of red pixels (a's differing triangles as
 * seen), or -1. */
static long stale_pass(sc_target *ids, const sc_sim *sim, const sc_panel *pn, uint32_t a,
                       const uint8_t *tdiff, const maps *mp, float aspect, const framing *fr)
{
    sc_target_clear(ids, 0, 0, 0);
    uint32_t list[SC_MAX_PANEL_OBJECTS + 1], n = panel_drawn(pn, list);
    for (uint32_t j = 0; j < n; j++) {
        const sc_mesh *m = &sim->meshes[sim->scene->objects[list[j]].mesh];
        uint8_t *color = malloc((size_t)m->ntris * 3 + 3), *mask = malloc((size_t)m->ntris + 1);
        if (!color || !mask) {
            free(color), free(mask);
            return -1;
        }
        for (uint32_t t = 0; t < m->ntris; t++) {
            uint8_t *c = &color[3 * t];
            c[0] = c[1] = c[2] = 0;
            if (list[j] != a)
                c[2] = 255;
            else if (tdiff[t])
                c[0] = 255;
            else
                c[1] = 255;
            mask[t] = 1;
        }
        /* as the panel draws it: textured objects skip triangles with non-finite coordinates,
         * a diff's object (not among the panel's objects) draws them */
        int textured = 0;
        for (uint32_t q = 0; q < pn->nobjects; q++)
            textured |= pn->objects[q] == list[j];
        int rc = draw_object(ids, sim, list[j], mp, color, textured ? mask : NULL, textured,
                             aspect, fr);
        free(color), free(mask);
        if (rc != 0)
            return -1;
    }
    long red = 0;
    for (size_t i = 0; i < (size_t)ids->w * (size_t)ids->h; i++) {
        const uint8_t *p = &ids->color.rgb[3 * i];
        red += p[0] == 255 && p[1] == 0 && p[2] == 0;
    }
    return red;
}

static int is_stale(const sc_target *ids, int x, int y)
{
    const uint8_t *p = &ids->color.rgb[3 * ((size_t)y * (size_t)ids->w + (size_t)x)];
    return p[0] == 255 && p[1] == 0 && p[2] == 0;
}

/* Outline in t the region that ids marks stale: every stale pixel with a pixel that is not
 * stale within r pixels (Chebyshev distance, inside the panel) takes the outline colour. The
 * outline therefore lies on the differing triangles only, along their region's boundary. */
static void draw_outline(sc_target *t, const sc_target *ids, int r)
{
    for (int y = 0; y < ids->h; y++)
        for (int x = 0; x < ids->w; x++) {
            if (!is_stale(ids, x, y))
                continue;
            int edge = 0;
            for (int dy = -r; dy <= r && !edge; dy++)
                for (int dx = -r; dx <= r && !edge; dx++) {
                    int nx = x + dx, ny = y + dy;
                    if (nx >= 0 && ny >= 0 && nx < ids->w && ny < ids->h)
                        edge = !is_stale(ids, nx, ny);
                }
            if (edge)
                memcpy(&t->color.rgb[3 * ((size_t)y * (size_t)t->w + (size_t)x)], outline_rgb,
                       3);
        }
}


/* --- layout and text ------------------------------------------------------------------------ */

static void fill_rect(sc_image *im, int x, int y, int w, int h, const uint8_t c[3])
{
    for (int py = y < 0 ? 0 : y; py < y + h && py < im->h; py++)
        for (int px = x < 0 ? 0 : x; px < x + w && px < im->w; px++)
            memcpy(&im->rgb[3 * ((size_t)py * (size_t)im->w + (size_t)px)], c, 3);
}

static void text(sc_image *im, int x, int y, int scale, const char *s, const uint8_t c[3])
{
    sc_image_text(im, x, y, scale, s, c[0], c[1], c[2]);
}

static int text_w(const char *s, int scale)
{
    int w, h;
    sc_image_text_size(s, scale, &w, &h);
    return w;
}

/* Whether a picture draws textured objects (then it gets the environment's legend), a diff
 * panel, and a D3D SPHEREMAP object. */
static void picture_kinds(const sc_scene *s, const sc_picture *pic, int *textured, int *diff,
                          int *flipped)
{
    *textured = *diff = *flipped = 0;
    for (uint32_t k = 0; k < pic->npanels; k++) {
        const sc_panel *pn = &pic->panels[k];
        *textured |= pn->nobjects > 0;
        *diff |= pn->has_diff;
        for (uint32_t j = 0; j < pn->nobjects; j++)
            *flipped |= uses_flipped_map(&s->objects[pn->objects[j]]);
    }
}

/* The caption's text: paragraphs separated by '\n' (the scene's caption, what the outlines
 * mark, how the frame was picked, the D3D SPHEREMAP convention). pick NULL: the numbers of a
 * largest_difference picture are placeholders as wide as the widest real ones (for the
 * layout: a paragraph with narrower numbers wraps to as many lines or fewer). */
static void caption_text(const sc_scene *s, const sc_picture *pic, uint32_t frame,
                         const sc_pick_info *pick, int placeholders, char *buf, size_t cap)
{
    size_t len = 0;
    buf[0] = 0;
#define ADD(...)                                                                                  \
    do {                                                                                          \
        if (len < cap) {                                                                          \
            int k_ = snprintf(buf + len, cap - len, __VA_ARGS__);                                 \
            len = k_ < 0 ? cap : len + (size_t)k_ >= cap ? cap - 1 : len + (size_t)k_;            \
        }                                                                                         \
    } while (0)
    if (pic->caption[0])
        ADD("%s", pic->caption);
    for (uint32_t k = 0; k < pic->npanels; k++) {
        const sc_panel *pn = &pic->panels[k];
        if (pn->has_outline)
            ADD("%sOutlined in yellow in panel %u: where %s's triangles have texture coordinates "
                "that differ from %s's.",
                len ? "\n" : "", (unsigned)(k + 1), s->objects[pn->outline[0]].name,
                s->objects[pn->outline[1]].name);
    }
    if (pic->pick == SC_FRAME_LARGEST_DIFFERENCE) {
        uint32_t pair[2];
        int pk = sc_picture_pair(pic, pair);
        if (placeholders)
            ADD("%sFrame 99999 of 99999-99999: the frame with the most pixels of differing "
                "triangles in panel 99 (999999999 pixels).",
                len ? "\n" : "");
        else if (pick)
            ADD("%sFrame %u of %u-%u: the frame with the most pixels of differing triangles in "
                "panel %d (%llu pixels).",
                len ? "\n" : "", (unsigned)frame, (unsigned)pick->first, (unsigned)pick->last,
                pk + 1, (unsigned long long)pick->pixels);
        else
            ADD("%sFrame %u.", len ? "\n" : "", (unsigned)frame);
    }
    char which[80] = "";
    size_t wl = 0;
    uint32_t nflip = 0;
    for (uint32_t k = 0; k < pic->npanels && wl + 8 < sizeof which; k++) {
        int any = 0;
        for (uint32_t j = 0; j < pic->panels[k].nobjects; j++)
            any |= uses_flipped_map(&s->objects[pic->panels[k].objects[j]]);
        if (any)
            wl += (size_t)snprintf(which + wl, sizeof which - wl, "%s%u", nflip++ ? ", " : "",
                                   (unsigned)(k + 1));
    }
    if (nflip)
        ADD("%sD3D SPHEREMAP objects (panel%s %s) sample the map flipped vertically, as a D3D "
            "program stores it: SPHEREMAP's v grows upward while D3D's v addresses rows "
            "downward, so up reflects up, as in GL.",
            len ? "\n" : "", nflip > 1 ? "s" : "", which);
    /* how several texture stages combine */
    char multi[80] = "";
    size_t ml = 0;
    uint32_t nmulti = 0;
    for (uint32_t k = 0; k < pic->npanels && ml + 8 < sizeof multi; k++) {
        int any = 0;
        for (uint32_t j = 0; j < pic->panels[k].nobjects; j++)
            any |= s->objects[pic->panels[k].objects[j]].nstages > 1;
        if (any)
            ml += (size_t)snprintf(multi + ml, sizeof multi - ml, "%s%u", nmulti++ ? ", " : "",
                                   (unsigned)(k + 1));
    }
    if (nmulti)
        ADD("%sObjects with several texture stages (panel%s %s) show stage 0's texture "
            "modulated by each further stage's (D3DTOP_MODULATE, GL_MODULATE: the texels' "
            "product, channel by channel).",
            len ? "\n" : "", nmulti > 1 ? "s" : "", multi);
#undef ADD
}

/* Room for the longest caption_text: the scene's caption (SC_TEXT_MAX), one outline paragraph
 * per panel (about 100 characters and two object names of up to SC_NAME_MAX), the frame's line
 * and the D3D SPHEREMAP note (a few hundred characters with the panels' numbers). */
#define CAPTION_MAX (SC_TEXT_MAX + SC_MAX_PANELS * (128 + 2 * SC_NAME_MAX) + 1024)

/* Word-wrap buf in place to at most cols characters a line (words longer than a line are cut);
 * returns the number of lines. */
static int wrap(char *buf, size_t cap, int cols)
{
    char tmp[CAPTION_MAX];
    size_t n = 0;
    int lines = buf[0] ? 1 : 0, col = 0;
    if (cols < 1)
        cols = 1;
    for (const char *p = buf; *p && n + 2 < sizeof tmp;) {
        if (*p == '\n') {
            tmp[n++] = '\n', lines++, col = 0, p++;
            continue;
        }
        if (*p == ' ') {
            p++;
            if (col == 0)
                continue;
            size_t wl = strcspn(p, " \n");
            if (col + 1 + (int)wl > cols) {
                tmp[n++] = '\n', lines++, col = 0;
            } else {
                tmp[n++] = ' ', col++;
            }
            continue;
        }
        if (col >= cols)
            tmp[n++] = '\n', lines++, col = 0;
        tmp[n++] = *p++, col++;
    }
    tmp[n] = 0;
    snprintf(buf, cap, "%s", tmp);
    return lines;
}

int sc_picture_layout(const sc_scene *s, const sc_picture *pic, int width, int height,
                      sc_layout *L)
{
    memset(L, 0, sizeof *L);
    int n = (int)(pic->npanels ? pic->npanels : 1);
    L->pw = width / n;
    L->scale = L->pw >= 384 ? 2 : 1;
    int sc = L->scale;
    L->title_h = 10 * sc + 8;
    int textured, diff, flipped;
    picture_kinds(s, pic, &textured, &diff, &flipped);
    int strip_h = textured || diff ? 58 * sc : 0;
    char cap[CAPTION_MAX];
    caption_text(s, pic, 0, NULL, 1, cap, sizeof cap);
    int lines = wrap(cap, sizeof cap, (width - 12 * sc) / (SC_FONT_ADVANCE * sc));
    int caption_h = lines ? lines * 10 * sc + 8 * sc : 0;
    /* what does not fit goes: the caption first, then the strip, so the panels keep 64 rows */
    if (height - L->title_h - strip_h - caption_h < 64)
        caption_h = 0, lines = 0;
    if (height - L->title_h - strip_h - caption_h < 64)
        strip_h = 0;
    L->ph = height - L->title_h - strip_h - caption_h;
    L->strip_y = L->title_h + L->ph;
    L->strip_h = strip_h;
    L->caption_y = L->strip_y + strip_h;
    L->caption_h = caption_h;
    L->caption_lines = lines;
    if (strip_h && textured) {
        /* the environment's legend under the longest run of panels without a diff */
        int best = 0, run = 0;
        for (int k = 0; k < n; k++) {
            run = pic->panels[k].has_diff ? 0 : run + 1;
            if (run > best)
                best = run, L->env_x = (k + 1 - run) * L->pw;
        }
        L->env_w = best * L->pw;
    }
    return L->pw >= 8 && L->ph >= 8 ? 0 : -1;
}

uint32_t sc_picture_chrome_height(const sc_scene *s, const sc_picture *p, uint32_t width)
{
    sc_layout L;
    sc_picture_layout(s, p, (int)width, 1 << 20, &L);
    return (uint32_t)(L.title_h + L.strip_h + L.caption_h);
}

/* The heat map's legend in the strip (x, y, w, h) below a diff panel: how many triangles
 * differ; a grey swatch "same" (the same bits); a colour bar with its scale (0, 1, 4, 16+
 * texels); what the distances are measured in and the largest. sc: text scale. */
static void draw_heat_legend(sc_image *out, int x, int y, int w, int h, int sc, uint32_t ndiff,
                             uint32_t ntris, double tw, double th, double max_texels)
{
    char line[128], unit[128];
    char mx[32];
    if (max_texels == 0.0)
        snprintf(mx, sizeof mx, "0");
    else if (isinf(max_texels))
        snprintf(mx, sizeof mx, "not finite");
    else
        snprintf(mx, sizeof mx, "%.3g", max_texels);
    snprintf(line, sizeof line, "%u of %u triangles differ", (unsigned)ndiff, (unsigned)ntris);
    snprintf(unit, sizeof unit, "texels of the %gx%g map; max %s", tw, th, mx);
    if ((text_w(line, sc) > w - 12 * sc || text_w(unit, sc) > w - 12 * sc || h < 47 * sc) &&
        sc > 1)
        sc = 1;
    text(out, x + 6 * sc, y + 4 * sc, sc, line, text_rgb);
    int sx = x + 6 * sc, bx = sx + 34 * sc, by = y + 16 * sc,
        bw = w - 12 * sc - 34 * sc - 12 * sc;
    bw = bw > 200 * sc ? 200 * sc : bw;
    if (bw < 24 || h < 47 * sc)
        return;
    static const uint8_t grey[3] = {SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY};
    fill_rect(out, sx + 4 * sc, by, 12 * sc, 8 * sc, grey);
    text(out, sx, by + 11 * sc, sc, "same", text_rgb);
    for (int i = 0; i < bw; i++) {
        /* the bar's position p in (0, 1): linear to 1 texel over the first third, then a
         * factor 4 per third */
        double p = ((double)i + 0.5) / (double)bw;
        double d = p <= 1.0 / 3.0 ? 3.0 * p : pow(4.0, 3.0 * p - 1.0);
        uint8_t c[3];
        sc_heat_color(d, c);
        fill_rect(out, bx + i, by, 1, 8 * sc, c);
    }
    static const char *const label[4] = {"0", "1", "4", "16+"};
    for (int k = 0; k < 4; k++) {
        int lw = text_w(label[k], sc), at = bx + bw * k / 3;
        if (k == 1 || k == 2)
            fill_rect(out, at, by + 8 * sc, sc, 2 * sc, text_rgb); /* a tick under the bar */
        int tx = k == 0 ? at : k == 3 ? at - lw : at - lw / 2;
        text(out, tx, by + 11 * sc, sc, label[k], text_rgb);
    }
    text(out, sx, by + 24 * sc, sc, unit, text_rgb);
}

/* The environment's legend in (x, y, w, h): a thumbnail of the sphere map as GL samples it and
 * what its colours are, as reflected directions in camera space (envmap.h). */
static void draw_env_legend(sc_image *out, int x, int y, int w, int h, int sc, const sc_image *env)
{
    /* colours as envmap.c makes them (8 bits) */
    static const uint8_t red[3] = {255, 31, 31}, cyan[3] = {31, 255, 255},
                         white[3] = {255, 255, 255}, green[3] = {31, 224, 31},
                         magenta[3] = {255, 31, 255}, sky[3] = {160, 190, 240},
                         light[3] = {204, 191, 166}, dark[3] = {89, 71, 51},
                         sun[3] = {255, 242, 153};
    typedef struct seg {
        const uint8_t *swatch; /* NULL: none; light: a checker of light and dark */
        const char *s;
    } seg;
    static const seg lines[5][3] = {
        {{NULL, "the sphere map: its colours by reflected direction (camera space)"}},
        {{red, "right   "}, {cyan, "left   "}, {white, "up"}},
        {{green, "back toward the camera (map centre)   "}, {magenta, "away from it (rim)"}},
        {{sky, "sky above the horizon   "}, {light, "checkered ground below"}},
        {{sun, "the sun: up, left, behind the camera"}},
    };
    int T = h - 8 * sc;
    T = T > 50 * sc ? 50 * sc : T;
    int ts = sc, tx = x + 6 * sc + T + 8 * sc;
    for (int pass = 0; pass < 2; pass++) {
        int widest = 0;
        for (int l = 0; l < 5; l++) {
            int lw = 0;
            for (int k = 0; k < 3 && lines[l][k].s; k++)
                lw += (lines[l][k].swatch ? 10 * ts : 0) + text_w(lines[l][k].s, ts) + ts;
            widest = lw > widest ? lw : widest;
        }
        if (tx + widest <= x + w || ts == 1)
            break;
        ts = 1, T = T > 50 ? 50 : T, tx = x + 6 * sc + T + 8;
    }
    if (T >= 8) {
        for (int py = 0; py < T; py++)
            for (int px = 0; px < T; px++) {
                float rgb[3];
                sc_sample_bilinear(env, ((float)px + 0.5f) / (float)T,
                                   1.0f - ((float)py + 0.5f) / (float)T, rgb);
                uint8_t c[3] = {(uint8_t)(rgb[0] + 0.5f), (uint8_t)(rgb[1] + 0.5f),
                                (uint8_t)(rgb[2] + 0.5f)};
                fill_rect(out, x + 6 * sc + px, y + 4 * sc + py, 1, 1, c);
            }
    } else {
        tx = x + 6 * sc;
    }
    int lh = (h - 8 * sc) / 5 > 10 * ts ? (h - 8 * sc) / 5 : 10 * ts;
    for (int l = 0; l < 5; l++) {
        int cx = tx, cy = y + 4 * sc + l * lh;
        for (int k = 0; k < 3 && lines[l][k].s; k++) {
            const uint8_t *sw = lines[l][k].swatch;
            if (sw) {
                fill_rect(out, cx, cy, 7 * ts, 7 * ts, sw);
                if (sw == light) { /* the ground's checker */
                    int half = 7 * ts / 2;
                    fill_rect(out, cx + half, cy, 7 * ts - half, half, dark);
                    fill_rect(out, cx, cy + half, half, 7 * ts - half, dark);
                }
                cx += 10 * ts;
            }
            text(out, cx, cy, ts, lines[l][k].s, text_rgb);
            cx += text_w(lines[l][k].s, ts) + ts;
        }
    }
}


/* --- drawing --------------------------------------------------------------------------------- */

int sc_render_picture(const sc_sim *sim, const sc_picture *pic, const sc_image *env, sc_image *out,
                      char *err, size_t errlen)
{
    return sc_render_picture_ex(sim, pic, env, NULL, out, err, errlen);
}

int sc_render_picture_ex(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                         const sc_pick_info *pick, sc_image *out, char *err, size_t errlen)
{
    const sc_scene *s = sim->scene;
    sc_layout L;
    if (sc_picture_layout(s, pic, (int)pic->width, (int)pic->height, &L) != 0 ||
        sc_image_alloc(out, (int)pic->width, (int)pic->height) != 0) {
        snprintf(err, errlen, "picture %s: size %ux%u too small for %u panels", pic->name,
                 (unsigned)pic->width, (unsigned)pic->height, (unsigned)pic->npanels);
        return -1;
    }
    const int sc = L.scale, pw = L.pw, ph = L.ph;
    sc_image_fill(out, 24, 24, 28);
    sc_target t, ids;
    maps mp;
    framing fr[SC_MAX_PANELS];
    float aspect = (float)pw / (float)ph;
    int have_ids = 0;
    for (uint32_t k = 0; k < pic->npanels; k++)
        have_ids |= pic->panels[k].has_outline;
    memset(&t, 0, sizeof t), memset(&ids, 0, sizeof ids);
    int rc = 0;
    if (maps_init(&mp, env) != 0 || sc_target_init(&t, pw, ph) != 0 ||
        (have_ids && sc_target_init(&ids, pw, ph) != 0) ||
        panel_framings(sim, pic, aspect, fr) != 0)
        rc = -1;
    for (uint32_t k = 0; k < pic->npanels && rc == 0; k++) {
        const sc_panel *pn = &pic->panels[k];
        sc_target_clear(&t, panel_bg[0], panel_bg[1], panel_bg[2]);
        const char *title = pn->title;
        for (uint32_t j = 0; j < pn->nobjects && rc == 0; j++)
            rc = draw_object(&t, sim, pn->objects[j], &mp, NULL, NULL, 1, aspect, &fr[k]);
        double max_texels = 0.0;
        uint32_t diff_n = 0, diff_of = 0;
        if (pn->has_diff && rc == 0) {
            const sc_mesh *m = &sim->meshes[s->objects[pn->diff[0]].mesh];
            uint8_t *color = malloc((size_t)m->ntris * 3 + 3), *mask = malloc((size_t)m->ntris + 1);
            uint32_t nd = 0;
            int dc = color && mask ? diff_colors(sim, pn->diff[0], pn->diff[1], env, color, mask,
                                                 &nd, &max_texels)
                                   : -1;
            if (dc != 0) {
                rc = -1;
            } else {
                rc = draw_object(&t, sim, pn->diff[0], &mp, color, mask, 0, aspect, &fr[k]);
                diff_n = nd, diff_of = m->ntris;
            }
            free(color);
            free(mask);
        }
        if (pn->has_outline && rc == 0) {
            const sc_mesh *m = &sim->meshes[s->objects[pn->outline[0]].mesh];
            uint8_t *td = malloc((size_t)m->ntris + 1);
            if (!td || tri_differs(sim, pn->outline[0], pn->outline[1], env, td, NULL, NULL,
                                   NULL) != 0 ||
                stale_pass(&ids, sim, pn, pn->outline[0], td, &mp, aspect, &fr[k]) < 0)
                rc = -1;
            else
                draw_outline(&t, &ids, sc);
            free(td);
        }
        sc_image_blit(out, &t.color, (int)k * pw, L.title_h);
        int ts = text_w(title, sc) <= pw - 12 * sc ? sc : 1;
        text(out, (int)k * pw + 6 * sc, (L.title_h - 7 * ts) / 2, ts, title, text_rgb);
        if (pn->has_diff && rc == 0 && L.strip_h) {
            double tw, th;
            texture_size(&s->objects[pn->diff[0]], 0, env, &tw, &th);
            draw_heat_legend(out, (int)k * pw, L.strip_y, pw, L.strip_h, sc, diff_n, diff_of, tw,
                             th, max_texels);
        }
    }
    if (rc == 0 && L.env_w)
        draw_env_legend(out, L.env_x, L.strip_y, L.env_w, L.strip_h, sc, env);
    if (rc == 0 && L.caption_lines) {
        char cap[CAPTION_MAX];
        caption_text(s, pic, sim->frame, pick, 0, cap, sizeof cap);
        int lines = wrap(cap, sizeof cap, ((int)pic->width - 12 * sc) / (SC_FONT_ADVANCE * sc));
        /* at most the lines the layout reserved (the placeholders' count) */
        char *p = cap;
        for (int l = 0; l < lines && l < L.caption_lines; l++) {
            char *nl = strchr(p, '\n');
            if (nl)
                *nl = 0;
            text(out, 6 * sc, L.caption_y + 4 * sc + l * 10 * sc, sc, p, text_rgb);
            if (!nl)
                break;
            p = nl + 1;
        }
    }
    sc_target_free(&t);
    sc_target_free(&ids);
    maps_free(&mp);
    if (rc != 0) {
        sc_image_free(out);
        snprintf(err, errlen, "picture %s: drawing failed (out of memory)", pic->name);
    }
    return rc;
}

int sc_picture_score(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                     uint64_t *pixels, char *err, size_t errlen)
{
    const sc_scene *s = sim->scene;
    uint32_t pair[2];
    int k = sc_picture_pair(pic, pair);
    sc_layout L;
    if (k < 0 || sc_picture_layout(s, pic, (int)pic->width, (int)pic->height, &L) != 0) {
        snprintf(err, errlen, "picture %s: %s", pic->name,
                 k < 0 ? "no panel with an outline or a diff to measure" : "too small");
        return -1;
    }
    float aspect = (float)L.pw / (float)L.ph;
    framing fr[SC_MAX_PANELS];
    sc_target ids;
    maps mp;
    memset(&ids, 0, sizeof ids);
    const sc_mesh *m = &sim->meshes[s->objects[pair[0]].mesh];
    uint8_t *td = malloc((size_t)m->ntris + 1);
    long red = -1;
    if (td && maps_init(&mp, env) == 0) {
        if (sc_target_init(&ids, L.pw, L.ph) == 0 && panel_framings(sim, pic, aspect, fr) == 0 &&
            tri_differs(sim, pair[0], pair[1], env, td, NULL, NULL, NULL) == 0)
            red = stale_pass(&ids, sim, &pic->panels[k], pair[0], td, &mp, aspect, &fr[k]);
        maps_free(&mp);
    }
    sc_target_free(&ids);
    free(td);
    if (red < 0) {
        snprintf(err, errlen, "picture %s: out of memory", pic->name);
        return -1;
    }
    *pixels = (uint64_t)red;
    return 0;
}

/* --- a run's pictures -------------------------------------------------------------------------- */

int sc_shots_frame(sc_shot *shots, const sc_sim *sim, const sc_image *env, uint32_t nframes,
                   char *err, size_t errlen)
{
    const sc_scene *s = sim->scene;
    uint32_t f = sim->frame;
    for (uint32_t k = 0; k < s->npictures; k++) {
        const sc_picture *pic = &s->pictures[k];
        sc_shot *sh = &shots[k];
        if (pic->pick == SC_FRAME_FIXED) {
            if (pic->frame != f || sh->state == SC_SHOT_DRAWN)
                continue;
            if (sc_render_picture(sim, pic, env, &sh->img, err, errlen) != 0)
                return -1;
            sh->state = SC_SHOT_DRAWN, sh->frame = f;
            continue;
        }
        uint64_t px;
        if (sc_picture_score(sim, pic, env, &px, err, errlen) != 0)
            return -1;
        if (sh->state == SC_SHOT_DRAWN && px <= sh->pixels)
            continue; /* ties keep the earlier frame */
        sc_pick_info info = {0, nframes ? nframes - 1 : 0, px};
        sc_image img;
        if (sc_render_picture_ex(sim, pic, env, &info, &img, err, errlen) != 0)
            return -1;
        sc_image_free(&sh->img);
        sh->img = img;
        sh->state = SC_SHOT_DRAWN, sh->frame = f, sh->pixels = px;
    }
    return 0;
}

void sc_shots_finish(sc_shot *shots, const sc_scene *s)
{
    for (uint32_t k = 0; k < s->npictures; k++)
        if (shots[k].state == SC_SHOT_PENDING)
            shots[k].state = SC_SHOT_SKIPPED;
}

void sc_shots_free(sc_shot *shots, uint32_t n)
{
    for (uint32_t k = 0; shots && k < n; k++)
        sc_image_free(&shots[k].img);
}
