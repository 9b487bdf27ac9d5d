/* pictures.c - a picture's panels rasterized from the simulation's texture coordinates.
 *
 * Each object is drawn in its own API's camera (D3D: left-handed, looking along +z; GL:
 * right-handed, looking along -z; both with x right and y up on the screen, so the same numbers
 * seen through the two conventions are mirror images, as they would be on the two APIs) with a
 * perspective projection from the scene's fov_y, near and far. Texture coordinates are sampled
 * on the procedural sphere map (envmap.c) with OpenGL's t up; D3D's v runs down, so D3D objects
 * sample (u, 1 - v). Objects whose texture matrix places the map in a tile of an atlas sample an
 * atlas of tinted copies of the map, so each tile can be told apart. A diff panel draws the
 * first object's triangles grey where every vertex's (u, v) equals the second object's bit for
 * bit, and red where any differs. */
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

/* An atlas of cols x rows tinted copies of env (tile 0 at the bottom left, as the tile
 * operation's (u, v) places it with v up). */
static int make_atlas(const sc_image *env, uint32_t cols, uint32_t rows, sc_image *atlas)
{
    static const float tint[6][3] = {{1.0f, 1.0f, 1.0f}, {1.0f, 0.6f, 0.6f}, {0.6f, 1.0f, 0.6f},
                                     {0.6f, 0.6f, 1.0f}, {1.0f, 1.0f, 0.5f}, {0.5f, 1.0f, 1.0f}};
    if (sc_image_alloc(atlas, env->w * (int)cols, env->h * (int)rows) != 0)
        return -1;
    for (uint32_t r = 0; r < rows; r++)
        for (uint32_t c = 0; c < cols; c++) {
            const float *t = tint[(r * cols + c) % 6];
            int ox = (int)c * env->w, oy = (int)(rows - 1 - r) * env->h;
            for (int y = 0; y < env->h; y++)
                for (int x = 0; x < env->w; x++)
                    for (int k = 0; k < 3; k++) {
                        float v = (float)env->rgb[3 * ((size_t)y * (size_t)env->w + (size_t)x) + (size_t)k] * t[k];
                        atlas->rgb[3 * ((size_t)(oy + y) * (size_t)atlas->w + (size_t)(ox + x)) + (size_t)k] =
                            (uint8_t)(v > 255.0f ? 255.0f : v);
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
        if (make_atlas(env, cols, rows, &atlas) != 0)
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

/* Triangles of a whose (u, v) differ from b's at any vertex: grey / red colours. */
static uint32_t diff_colors(const sc_sim *sim, uint32_t a, uint32_t b, uint8_t *color,
                            uint8_t *mask)
{
    const sc_mesh *m = &sim->meshes[sim->scene->objects[a].mesh];
    uint32_t ndiff = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        int differs = 0;
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->idx[3 * t + (uint32_t)k];
            for (int c = 0; c < 2; c++)
                differs |= memcmp(&sim->obj[a].out[c][v], &sim->obj[b].out[c][v], sizeof(float));
        }
        ndiff += differs != 0;
        color[3 * t + 0] = differs ? 230 : 90;
        color[3 * t + 1] = differs ? 30 : 90;
        color[3 * t + 2] = differs ? 30 : 90;
        mask[t] = 1;
    }
    return ndiff;
}

int sc_render_picture(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                      sc_image *out, char *err, size_t errlen)
{
    const int title_h = 20;
    int pw = (int)pic->width / (int)(pic->npanels ? pic->npanels : 1), ph = (int)pic->height - title_h;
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
        if (pn->has_diff && rc == 0) {
            const sc_mesh *m = &sim->meshes[sim->scene->objects[pn->diff[0]].mesh];
            uint8_t *color = malloc((size_t)m->ntris * 3 + 3), *mask = malloc((size_t)m->ntris + 1);
            if (!color || !mask) {
                rc = -1;
            } else {
                uint32_t nd = diff_colors(sim, pn->diff[0], pn->diff[1], color, mask);
                rc = draw_object(&t, sim, pn->diff[0], env, color, mask, aspect);
                snprintf(title, sizeof title, "%s: %u of %u triangles", pn->title, (unsigned)nd,
                         (unsigned)m->ntris);
            }
            free(color);
            free(mask);
        }
        sc_image_blit(out, &t.color, (int)k * pw, title_h);
        sc_image_text(out, (int)k * pw + 6, 6, 1, title, 230, 230, 230);
    }
    sc_target_free(&t);
    if (rc != 0) {
        sc_image_free(out);
        snprintf(err, errlen, "picture %s: drawing failed", pic->name);
    }
    return rc;
}
