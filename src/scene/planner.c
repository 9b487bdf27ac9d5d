/* planner.c - an object's complete fixed-function state at a frame, its minimal plan, and the
 * scene-level decisions (memory simulation, skipped frames), with the reason for each. */
#include <math.h>
#include <stdarg.h>
#include <string.h>

#include "scene.h"

void sc_mat_mul(const float a[16], const float b[16], float c[16])
{
    float t[16];
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            double acc = 0.0;
            for (int j = 0; j < 4; j++)
                acc += (double)a[4 * r + j] * (double)b[4 * j + k];
            t[4 * r + k] = (float)acc;
        }
    memcpy(c, t, sizeof t);
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0.0)
        v[0] /= l, v[1] /= l, v[2] /= l;
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void sc_view_matrix(tg_api api, const float eye[3], const float target[3], const float up[3],
                    float view[16])
{
    double e[3] = {(double)eye[0], (double)eye[1], (double)eye[2]};
    double f[3] = {(double)target[0] - e[0], (double)target[1] - e[1], (double)target[2] - e[2]};
    double u0[3] = {(double)up[0], (double)up[1], (double)up[2]};
    normalize3(f);
    double x[3], y[3], z[3];
    if (api == TG_API_D3D) {
        /* D3DXMatrixLookAtLH: z = f, x = normalize(up x z), y = z x x; rows are the
         * columns x, y, z; last row -(x.e, y.e, z.e). */
        z[0] = f[0], z[1] = f[1], z[2] = f[2];
        cross3(u0, z, x);
        normalize3(x);
        cross3(z, x, y);
    } else {
        /* gluLookAt: s = normalize(f x up), u = s x f, camera axes s, u, -f. */
        cross3(f, u0, x);
        normalize3(x);
        cross3(x, f, y);
        z[0] = -f[0], z[1] = -f[1], z[2] = -f[2];
    }
    /* Both in texgen's memory convention: out[c] = sum_r p[r] * m[4r + c]. */
    for (int r = 0; r < 3; r++) {
        view[4 * r + 0] = (float)x[r];
        view[4 * r + 1] = (float)y[r];
        view[4 * r + 2] = (float)z[r];
        view[4 * r + 3] = 0.0f;
    }
    view[12] = (float)-dot3(x, e);
    view[13] = (float)-dot3(y, e);
    view[14] = (float)-dot3(z, e);
    view[15] = 1.0f;
}

void sc_frame_state(const sc_scene *s, const sc_object *o, uint32_t frame, tg_state *st)
{
    float eye[3], target[3], up[3], world[16], view[16], wv[16];
    sc_scene_camera(s, frame, eye, target, up);
    sc_scene_world(s, o, frame, world);
    sc_view_matrix(o->tg.api, eye, target, up, view);
    sc_mat_mul(world, view, wv);
    sc_object_state(o, wv, st);
    if (o->tg.api == TG_API_D3D) {
        if (o->tg.vertex_blend) {
            float bw[4][16];
            sc_scene_blend_worlds(s, o, frame, bw);
            memcpy(st->world, bw, sizeof bw);
        } else {
            memcpy(st->world[0], world, sizeof world);
        }
        memcpy(st->view, view, sizeof view);
    } else {
        memcpy(st->modelview, wv, sizeof wv);
    }
}

static int is_sdk(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

uint32_t sc_out_count(const sc_object *o)
{
    if (o->tg.api == TG_API_GL)
        return 4;
    uint32_t count = o->tg.ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (is_sdk(o->tg.tci) || count < 2)
        return 2;
    return count;
}

static void appendf(char *buf, size_t len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void appendf(char *buf, size_t len, const char *fmt, ...)
{
    size_t used = strlen(buf);
    if (used + 1 >= len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + used, len - used, fmt, ap);
    va_end(ap);
}

int sc_plan_scene(const sc_scene *s, uint32_t frame, sc_objplan *plans, char *err, size_t errlen)
{
    for (uint32_t i = 0; i < s->nobjects; i++) {
        const sc_object *o = &s->objects[i];
        sc_objplan *op = &plans[i];
        memset(op, 0, sizeof *op);
        tg_state st;
        sc_frame_state(s, o, frame, &st);
        tg_plan *p;
        tg_status ts = tg_plan_create(&st, &p);
        if (ts != TG_OK) {
            if (err && errlen)
                snprintf(err, errlen, "%s:%u: object %s: %s", s->path, (unsigned)o->line, o->name,
                         tg_status_str(ts));
            return -1;
        }
        snprintf(op->stages, sizeof op->stages, "%s", tg_plan_describe(p));
        snprintf(op->why, sizeof op->why, "%s", tg_plan_explain(p));
        tg_plan_destroy(p);
        op->out_count = sc_out_count(o);
        int legacy = o->tg.api == TG_API_D3D && o->tg.tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        switch (o->placement) {
        case SC_PLACEMENT_SYSTEM:
            appendf(op->why, sizeof op->why,
                    "memory simulation: system memory: nothing to simulate, stores as texgen "
                    "chooses\n");
            break;
        case SC_PLACEMENT_WRITE_COMBINED:
            op->out_flags = TG_OUT_WRITE_COMBINED;
            appendf(op->why, sizeof op->why,
                    "memory simulation: write-combined vertex buffer: streaming stores "
                    "(TG_OUT_WRITE_COMBINED), nothing read back\n");
            break;
        default: /* SC_PLACEMENT_VIDEO */
            op->out_flags = TG_OUT_WRITE_COMBINED;
            op->readback = legacy;
            appendf(op->why, sizeof op->why,
                    legacy ? "memory simulation: video memory read back by the SDK loop: the "
                             "normals are flushed from the caches before each run, so every "
                             "line comes from DRAM; the loop's own masked stores (it never streams)\n"
                           : "memory simulation: video memory, written only (the mapping reads "
                             "normals from system memory, the article's fix): streaming "
                             "stores, no read-back simulated\n");
            break;
        }
        op->skip_unchanged = o->geometry == SC_GEOMETRY_STATIC;
        appendf(op->why, sizeof op->why,
                op->skip_unchanged
                    ? "frames: static geometry: a frame whose state (object and camera) is the "
                      "previous frame's is not rerun\n"
                    : "frames: dynamic geometry: every frame is rerun\n");
    }
    return 0;
}

void sc_plan_print(FILE *f, const sc_scene *s, const sc_objplan *plans)
{
    for (uint32_t i = 0; i < s->nobjects; i++) {
        const sc_object *o = &s->objects[i];
        const sc_mesh_desc *m = &s->meshes[o->mesh];
        fprintf(f, "%s (%s, mesh %s, %s, tier %s):\n  stages: %s\n", o->name,
                o->tg.api == TG_API_D3D ? "d3d" : "gl", m->name,
                o->tg.api == TG_API_D3D ? sc_tci_name(o->tg.tci) : "texgen",
                o->tg.tier == TG_TIER_EXACT    ? "exact"
                : o->tg.tier == TG_TIER_FAST   ? "fast"
                : o->tg.tier == TG_TIER_APPROX ? "approx"
                                               : "precise",
                plans[i].stages);
        const char *w = plans[i].why;
        while (*w) {
            const char *nl = strchr(w, '\n');
            size_t len = nl ? (size_t)(nl - w) : strlen(w);
            fprintf(f, "    - %.*s\n", (int)len, w);
            w += len + (nl ? 1 : 0);
        }
    }
}
