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
    sc_object_state_at(o, wv, frame, st);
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

uint32_t sc_stage_out_count(const sc_object *o, uint32_t k)
{
    if (o->tg.api == TG_API_GL)
        return 4;
    const sc_stage *st = &o->stage[k < SC_MAX_STAGES ? k : 0];
    uint32_t count = st->ttff & ~(uint32_t)TG_TTFF_PROJECTED;
    if (is_sdk(st->tci) || count < 2)
        return 2;
    return count;
}

uint32_t sc_out_count(const sc_object *o)
{
    return sc_stage_out_count(o, 0);
}

/* src into dst[cap], cut to fit. */
static void copy_str(char *dst, size_t cap, const char *src)
{
    size_t n = strlen(src);
    if (n >= cap)
        n = cap - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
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

/* Splits a several-stage plan's description "shared: A B | stage 0: C store | stage 1: ..."
 * into op->shared and each stage's own list. 0, or -1 when it does not read so. */
static int split_describe(const char *d, uint32_t n, sc_objplan *op)
{
    const char *p = d;
    if (strncmp(p, "shared: ", 8) != 0)
        return -1;
    p += 8;
    const char *bar = strstr(p, " | ");
    if (!bar || (size_t)(bar - p) >= sizeof op->shared)
        return -1;
    memcpy(op->shared, p, (size_t)(bar - p));
    op->shared[bar - p] = '\0';
    for (uint32_t k = 0; k < n; k++) {
        char head[32];
        int hl = snprintf(head, sizeof head, " | stage %u: ", (unsigned)k);
        if (strncmp(bar, head, (size_t)hl) != 0)
            return -1;
        p = bar + hl;
        bar = strstr(p, " | ");
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if ((bar != NULL) != (k + 1 < n) || len >= sizeof op->stage[k].stages)
            return -1;
        memcpy(op->stage[k].stages, p, len);
        op->stage[k].stages[len] = '\0';
    }
    return 0;
}

/* Whether the line line[0..len) is one of the lines of text. */
static int has_line(const char *text, const char *line, size_t len)
{
    for (const char *p = text; *p;) {
        const char *nl = strchr(p, '\n');
        size_t l = nl ? (size_t)(nl - p) : strlen(p);
        if (l == len && strncmp(p, line, len) == 0)
            return 1;
        p += l + (nl ? 1 : 0);
    }
    return 0;
}

/* The reasons of a several-stage plan: tg_plan_explain gives each stage's under a line
 * "stage K:", then the lines of no single stage. Lines up to the next header are stage K's;
 * after the last header, the stage's own lines are those of the stage planned alone (a state
 * of that one stage: the same reasons, and perhaps its fused kernel's, which a stage of several
 * does not run), and from the first line that is not one of them on, the rest goes to
 * op->common. Lines before the first header go to common too. */
static int split_explain(const tg_state *st, const tg_plan *p, uint32_t n, sc_objplan *op)
{
    const char *why = tg_plan_explain(p);
    int cur = -1, last = -1;
    for (const char *q = why; *q;) {
        const char *nl = strchr(q, '\n');
        size_t len = nl ? (size_t)(nl - q) : strlen(q);
        unsigned k;
        char tail;
        char line[64];
        if (len < sizeof line) {
            memcpy(line, q, len);
            line[len] = '\0';
        } else {
            line[0] = '\0';
        }
        if (sscanf(line, "stage %u%c", &k, &tail) == 2 && tail == ':' &&
            (size_t)snprintf(NULL, 0, "stage %u:", k) == len && (int)k > cur && k < n) {
            cur = last = (int)k;
        } else if (cur >= 0) {
            appendf(op->stage[cur].why, sizeof op->stage[cur].why, "%.*s\n", (int)len, q);
        } else {
            appendf(op->common, sizeof op->common, "%.*s\n", (int)len, q);
        }
        q += len + (nl ? 1 : 0);
    }
    if (last < 0)
        return 0;
    /* the last block: its stage's own lines, then the common ones */
    tg_state one = *st;
    one.stage_count = 1;
    one.stage[0] = st->stage[last];
    tg_plan *alone;
    if (tg_plan_create(&one, &alone) != TG_OK)
        return -1;
    const char *own = tg_plan_explain(alone);
    char *w = op->stage[last].why;
    for (char *q = w; *q;) {
        char *nl = strchr(q, '\n');
        size_t len = nl ? (size_t)(nl - q) : strlen(q);
        if (!has_line(own, q, len)) {
            appendf(op->common, sizeof op->common, "%s", q);
            *q = '\0';
            break;
        }
        q += len + (nl ? 1 : 0);
    }
    tg_plan_destroy(alone);
    return 0;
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
        op->nstages = st.stage_count;
        copy_str(op->stages, sizeof op->stages, tg_plan_describe(p));
        for (uint32_t k = 0; k < op->nstages; k++)
            op->stage[k].out_count = sc_stage_out_count(o, k);
        if (op->nstages == 1) {
            copy_str(op->stage[0].stages, sizeof op->stage[0].stages, op->stages);
            copy_str(op->stage[0].why, sizeof op->stage[0].why, tg_plan_explain(p));
        } else if (split_describe(op->stages, op->nstages, op) != 0 ||
                   split_explain(&st, p, op->nstages, op) != 0) {
            /* not the shape this code knows: the whole description, every line common */
            op->shared[0] = '\0';
            for (uint32_t k = 0; k < op->nstages; k++)
                op->stage[k].stages[0] = op->stage[k].why[0] = '\0';
            copy_str(op->common, sizeof op->common, tg_plan_explain(p));
        }
        tg_plan_destroy(p);
        op->out_count = sc_out_count(o);
        int legacy = 0;
        for (uint32_t k = 0; k < op->nstages; k++)
            legacy |= o->tg.api == TG_API_D3D && o->stage[k].tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
        char *dec = op->common;
        size_t declen = sizeof op->common;
        switch (o->placement) {
        case SC_PLACEMENT_SYSTEM:
            appendf(dec, declen,
                    "memory simulation: system memory: nothing to simulate, stores as texgen "
                    "chooses\n");
            break;
        case SC_PLACEMENT_WRITE_COMBINED:
            op->out_flags = TG_OUT_WRITE_COMBINED;
            appendf(dec, declen,
                    "memory simulation: write-combined vertex buffer: streaming stores "
                    "(TG_OUT_WRITE_COMBINED), nothing read back\n");
            break;
        default: /* SC_PLACEMENT_VIDEO */
            op->out_flags = TG_OUT_WRITE_COMBINED;
            op->readback = legacy;
            appendf(dec, declen,
                    legacy ? "memory simulation: video memory read back by the SDK loop: the "
                             "normals are flushed from the caches before each run, so every "
                             "line comes from DRAM; the loop's own masked stores (it never streams)\n"
                           : "memory simulation: video memory, written only (the mapping reads "
                             "normals from system memory, the article's fix): streaming "
                             "stores, no read-back simulated\n");
            break;
        }
        op->skip_unchanged = o->geometry == SC_GEOMETRY_STATIC;
        appendf(dec, declen,
                op->skip_unchanged
                    ? "frames: static geometry: a frame whose state (object and camera) is the "
                      "previous frame's is not rerun\n"
                    : "frames: dynamic geometry: every frame is rerun\n");
        /* every line, in the order printed */
        for (uint32_t k = 0; k < op->nstages; k++)
            appendf(op->why, sizeof op->why, "%s", op->stage[k].why);
        appendf(op->why, sizeof op->why, "%s", op->common);
    }
    return 0;
}

static const char *tier_name(tg_tier t)
{
    return t == TG_TIER_EXACT ? "exact" : t == TG_TIER_FAST ? "fast" : t == TG_TIER_APPROX ? "approx"
                                                                                          : "precise";
}

/* "    - LINE" for each line of w. */
static void print_lines(FILE *f, const char *w)
{
    while (*w) {
        const char *nl = strchr(w, '\n');
        size_t len = nl ? (size_t)(nl - w) : strlen(w);
        fprintf(f, "    - %.*s\n", (int)len, w);
        w += len + (nl ? 1 : 0);
    }
}

void sc_plan_print(FILE *f, const sc_scene *s, const sc_objplan *plans)
{
    for (uint32_t i = 0; i < s->nobjects; i++) {
        const sc_object *o = &s->objects[i];
        const sc_mesh_desc *m = &s->meshes[o->mesh];
        const sc_objplan *op = &plans[i];
        int d3d = o->tg.api == TG_API_D3D;
        if (op->nstages <= 1) {
            fprintf(f, "%s (%s, mesh %s, %s, tier %s):\n  stages: %s\n", o->name,
                    d3d ? "d3d" : "gl", m->name, d3d ? sc_tci_name(o->stage[0].tci) : "texgen",
                    tier_name(o->tg.tier), op->stages);
            print_lines(f, op->why);
            continue;
        }
        fprintf(f, "%s (%s, mesh %s, %u stages, tier %s):\n", o->name, d3d ? "d3d" : "gl",
                m->name, (unsigned)op->nstages, tier_name(o->tg.tier));
        if (!op->shared[0] && !op->stage[0].stages[0]) { /* not split: as the library says */
            fprintf(f, "  stages: %s\n", op->stages);
            print_lines(f, op->why);
            continue;
        }
        fprintf(f, "  shared: %s\n", op->shared);
        for (uint32_t k = 0; k < op->nstages; k++) {
            const sc_stage *st = &o->stage[k];
            if (d3d)
                fprintf(f, "  stage %u (%s, %s): %s\n", (unsigned)k, sc_tci_name(st->tci),
                        sc_image_name(st->image), op->stage[k].stages);
            else
                fprintf(f, "  stage %u (texgen %s %s %s %s, %s): %s\n", (unsigned)k,
                        sc_gl_mode_name(st->gl_texgen[0]), sc_gl_mode_name(st->gl_texgen[1]),
                        sc_gl_mode_name(st->gl_texgen[2]), sc_gl_mode_name(st->gl_texgen[3]),
                        sc_image_name(st->image), op->stage[k].stages);
            print_lines(f, op->stage[k].why);
        }
        fprintf(f, "  every stage:\n");
        print_lines(f, op->common);
    }
}
