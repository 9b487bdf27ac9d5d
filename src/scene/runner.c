/* runner.c - the scene's frames through texgen: meshes built once, each object planned and run
 * per frame on the chosen ISA and tier, timed per phase, with only the memory effects its
 * placement calls for. */
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__x86_64__) || defined(__i386__)
#include <emmintrin.h>
#endif

#include "scene.h"

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int build_mesh(const sc_mesh_desc *d, sc_mesh *m, char *err, size_t errlen)
{
    switch (d->kind) {
    case SC_MESH_TEAPOT:
        return sc_mesh_teapot(m, (int)d->level, err, errlen);
    case SC_MESH_TORUS:
        return sc_mesh_torus(m, d->major, d->minor, (int)d->segments, (int)d->rings, err, errlen);
    case SC_MESH_SPHERE:
        return sc_mesh_sphere(m, d->radius, (int)d->segments, (int)d->rings, err, errlen);
    case SC_MESH_CYLINDER:
        return sc_mesh_cylinder_skinned(m, d->radius, d->height, (int)d->segments, (int)d->rings,
                                        (int)d->bones, err, errlen);
    default:
        return sc_mesh_load_obj(m, d->path, err, errlen);
    }
}

void sc_sim_free(sc_sim *sim)
{
    if (!sim)
        return;
    if (sim->meshes && sim->scene)
        for (uint32_t i = 0; i < sim->scene->nmeshes; i++)
            sc_mesh_free(&sim->meshes[i]);
    if (sim->obj && sim->scene)
        for (uint32_t i = 0; i < sim->scene->nobjects; i++)
            for (uint32_t k = 0; k < SC_MAX_STAGES; k++)
                for (int c = 0; c < 4; c++)
                    free(sim->obj[i].out[k][c]);
    free(sim->meshes);
    free(sim->obj);
    memset(sim, 0, sizeof *sim);
}

int sc_sim_init(sc_sim *sim, const sc_scene *s, int isa, int tier, char *err, size_t errlen)
{
    memset(sim, 0, sizeof *sim);
    sim->scene = s;
    sim->isa = isa;
    sim->tier = tier;
    sim->meshes = calloc(s->nmeshes ? s->nmeshes : 1, sizeof *sim->meshes);
    sim->obj = calloc(s->nobjects ? s->nobjects : 1, sizeof *sim->obj);
    if (!sim->meshes || !sim->obj) {
        snprintf(err, errlen, "out of memory");
        sc_sim_free(sim);
        return -1;
    }
    for (uint32_t i = 0; i < s->nmeshes; i++) {
        char merr[512];
        if (build_mesh(&s->meshes[i], &sim->meshes[i], merr, sizeof merr) != 0) {
            snprintf(err, errlen, "%s:%u: mesh %s: %s", s->path, (unsigned)s->meshes[i].line,
                     s->meshes[i].name, merr);
            sc_sim_free(sim);
            return -2; /* the scene's input (an OBJ file, a mesh's parameters) */
        }
    }
    sc_objplan *plans = calloc(s->nobjects ? s->nobjects : 1, sizeof *plans);
    if (!plans || sc_plan_scene(s, 0, plans, err, errlen) != 0) {
        if (!plans)
            snprintf(err, errlen, "out of memory");
        free(plans);
        sc_sim_free(sim);
        return -1;
    }
    for (uint32_t i = 0; i < s->nobjects; i++) {
        sc_simobj *so = &sim->obj[i];
        so->plan = plans[i];
        const sc_mesh *m = &sim->meshes[s->objects[i].mesh];
        size_t bytes = ((size_t)m->nverts * sizeof(float) + 63) & ~(size_t)63;
        for (uint32_t k = 0; k < s->objects[i].nstages && k < SC_MAX_STAGES; k++)
            for (int c = 0; c < 4; c++) {
                so->out[k][c] = aligned_alloc(64, bytes ? bytes : 64);
                if (!so->out[k][c]) {
                    free(plans);
                    snprintf(err, errlen, "out of memory");
                    sc_sim_free(sim);
                    return -1;
                }
                memset(so->out[k][c], 0, bytes ? bytes : 64);
            }
    }
    free(plans);
    return 0;
}

void sc_object_inputs(const sc_object *o, const sc_mesh *m, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = m->x, in->y = m->y, in->z = m->z;
    in->nx = m->nx, in->ny = m->ny, in->nz = m->nz;
    for (uint32_t j = 0; j < m->nweights && j < 3; j++)
        in->weight[j] = m->w[j];
    if (o->tg.api != TG_API_D3D)
        return;
    for (uint32_t k = 0; k < o->nstages && k < SC_MAX_STAGES; k++) {
        if (o->stage[k].tci != TG_TCI_PASSTHRU)
            continue;
        if (o->stage[k].passthru == SC_PASSTHRU_NORMAL) {
            in->texcoord[k][0] = m->nx, in->texcoord[k][1] = m->ny, in->texcoord[k][2] = m->nz;
            in->texcoord_size[k] = 3;
        } else {
            in->texcoord[k][0] = m->u, in->texcoord[k][1] = m->v;
            in->texcoord_size[k] = 2;
        }
    }
}

void sc_simobj_outputs(const sc_simobj *so, tg_soa_out out[SC_MAX_STAGES])
{
    memset(out, 0, SC_MAX_STAGES * sizeof *out);
    for (uint32_t k = 0; k < so->plan.nstages && k < SC_MAX_STAGES; k++) {
        for (int c = 0; c < 4; c++)
            out[k].c[c] = so->out[k][c];
        out[k].count = so->plan.stage[k].out_count;
        out[k].flags = so->plan.out_flags;
    }
}

/* The SDK loop reading normals back from video memory: every line of the normal streams is
 * flushed from the cache hierarchy before the run, so each is fetched from DRAM again. */
static void flush_lines(const float *p, size_t n)
{
#if defined(__x86_64__) || defined(__i386__)
    const char *b = (const char *)p;
    for (size_t off = 0; off < n * sizeof(float); off += 64)
        _mm_clflush(b + off);
    _mm_mfence();
#else
    (void)p, (void)n;
#endif
}

int sc_sim_frame(sc_sim *sim, uint32_t frame, double *frame_ns, char *err, size_t errlen)
{
    const sc_scene *s = sim->scene;
    double t_frame = now_ns();
    for (uint32_t i = 0; i < s->nobjects; i++) {
        const sc_object *o = &s->objects[i];
        sc_simobj *so = &sim->obj[i];
        const sc_mesh *m = &sim->meshes[o->mesh];
        tg_state st;
        sc_frame_state(s, o, frame, &st);
        if (sim->tier >= 0)
            st.tier = (tg_tier)sim->tier;
        if (so->plan.skip_unchanged && so->have_last && memcmp(&st, &so->last, sizeof st) == 0) {
            so->stats.skipped++;
            continue;
        }
        double t0 = now_ns();
        tg_plan *p;
        tg_status ts = tg_plan_create(&st, &p);
        if (ts == TG_OK && sim->isa >= 0)
            ts = tg_plan_set_isa(p, (tg_isa)sim->isa);
        if (ts != TG_OK) {
            snprintf(err, errlen, "%s:%u: object %s, frame %u: %s", s->path, (unsigned)o->line,
                     o->name, (unsigned)frame, tg_status_str(ts));
            if (p)
                tg_plan_destroy(p);
            return -1;
        }
        double t1 = now_ns();
        if (so->plan.readback) {
            flush_lines(m->nx, m->nverts);
            flush_lines(m->ny, m->nverts);
            flush_lines(m->nz, m->nverts);
        }
        double t2 = now_ns();
        tg_soa_in in;
        tg_soa_out out[SC_MAX_STAGES];
        sc_object_inputs(o, m, &in);
        sc_simobj_outputs(so, out);
        ts = tg_run_soa(p, &in, out, m->nverts);
        double t3 = now_ns();
        tg_plan_destroy(p);
        if (ts != TG_OK) {
            snprintf(err, errlen, "%s:%u: object %s, frame %u: %s", s->path, (unsigned)o->line,
                     o->name, (unsigned)frame, tg_status_str(ts));
            return -1;
        }
        so->stats.plan_ns += t1 - t0;
        so->stats.mem_ns += t2 - t1;
        so->stats.run_ns += t3 - t2;
        so->stats.runs++;
        so->stats.vertices += m->nverts;
        so->last = st;
        so->have_last = 1;
    }
    sim->frame = frame;
    if (frame_ns)
        *frame_ns = now_ns() - t_frame;
    return 0;
}
