/* scene_cmd.c - texgen plan SCENE and texgen run [SCENE]: a scene file's plans, its frames
 * through texgen on the chosen ISA and tier, a per-ISA timing table and the pictures. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "envmap.h"
#include "json.h"
#include "outfile.h"
#include "scene.h"
#include "tool.h"

#define TG_PROFILE_MAX 24

/* The JSON documents' schema version (docs/json.md): raised when a key changes meaning or goes;
 * new keys do not change it. */
#define TOOL_JSON_SCHEMA_VERSION 1

#define DEFAULT_SCENE_HELP                                                                         \
    "Default scene: scenes/teapot.scene in the data directory, the first of: $TEXGEN_DATA_DIR\n" \
    "(when set, and then only there); for an uninstalled build, the source tree it was built\n"   \
    "from; the installed data directory beside the executable (BINDIR/../share/texgen); the\n"    \
    "configured one (PREFIX/share/texgen). `texgen info` shows the one in use.\n"

static const char plan_help[] =
    "Usage: texgen plan [SCENE] [--frame N] [--json]\n"
    "\n"
    "Prints, for every object of the scene file (default: the bundled teapot scene, below),\n"
    "the stages of its minimal texgen plan at frame N (default 0) and why each stage of the\n"
    "full fixed-function pipeline that the plan omits is omitted, with the memory effect\n"
    "simulated for its vertex-buffer placement and whether unchanged frames are skipped.\n"
    "An object of several texture stages prints the camera-space stages they share once\n"
    "(\"shared:\"), then each stage's own with its reasons, then the reasons common to all.\n"
    "Scene format: docs/scene-format.md (installed: PREFIX/share/doc/texgen/). Exit status 2\n"
    "for a bad file (file:line: reason).\n"
    "\n"
    "Options:\n"
    "  --frame N    plan at frame N (0 to the scene's frames - 1)\n"
    "  --json       print the same as one JSON document (schema: docs/json.md)\n"
    "\n" DEFAULT_SCENE_HELP;

static const char run_help[] =
    "Usage: texgen run [SCENE] [OPTIONS]\n"
    "\n"
    "Runs the scene's frames through texgen (default: the bundled teapot scene, below):\n"
    "prints the plan, the per-frame and per-object cost (plan creation, texgen, memory\n"
    "simulation: ns per vertex), the time of each stage of each object's plan, a per-ISA\n"
    "table (every ISA this CPU has, the others shown as skipped; per ISA the median frame\n"
    "time and the median over the frames of texgen's ns per vertex), and writes the scene's\n"
    "pictures as PNG files.\n"
    "\n"
    "Options:\n"
    "  --isa scalar|sse2|avx2|avx512   run on exactly that ISA (default: the best available)\n"
    "  --tier T                        override every object's tier (exact, fast, approx,\n"
    "                                  precise; plans and runs)\n"
    "  --frames N                      run only the first N frames\n"
    "  --out DIR                       where pictures go (default out/pictures)\n"
    "  --no-pictures                   do not draw\n"
    "  --no-isa-table                  skip the per-ISA table\n"
    "  --quiet                         no progress line\n"
    "  --json                          print the results as one JSON document on stdout and\n"
    "                                  nothing else there (schema: docs/json.md)\n"
    "\n" DEFAULT_SCENE_HELP;

static const char *const placement_names[] = {"system", "write_combined", "video"};
static const char *const geometry_names[] = {"static", "dynamic"};

static const char *tier_name(tg_tier t)
{
    return tool_name_of(tool_tier_names, (uint32_t)t);
}

static int load(const char *cmd, const char *path, sc_scene *s)
{
    char err[1024];
    if (sc_scene_load(path, s, err, sizeof err) != 0) {
        fprintf(stderr, "texgen %s: %s\n", cmd, err);
        return TOOL_EXIT_USAGE;
    }
    return TOOL_EXIT_OK;
}

static int parse_u32(const char *cmd, const char *opt, const char *arg, uint32_t *out)
{
    char *end;
    errno = 0;
    unsigned long v = arg ? strtoul(arg, &end, 10) : 0;
    if (!arg || !*arg || *end || errno || v > 0xFFFFFFFFul || arg[0] == '-')
        return tool_usage_error(cmd, "%s needs a number, got '%s'", opt, arg ? arg : "");
    *out = (uint32_t)v;
    return TOOL_EXIT_OK;
}

/* "scene": the scene as loaded (docs/json.md). */
static void json_scene(tj *w, const sc_scene *s)
{
    tj_object(w, "scene");
    tj_str(w, "name", s->name);
    tj_str(w, "path", s->path);
    tj_str(w, "description", s->description);
    tj_uint(w, "frames", s->camera.frames);
    tj_uint(w, "objects", s->nobjects);
    tj_uint(w, "meshes", s->nmeshes);
    tj_uint(w, "pictures", s->npictures);
    tj_end(w);
}

/* "mode" and "gl_texgen" of stage k of o. */
static void json_mode(tj *w, const sc_object *o, uint32_t k)
{
    tj_str(w, "mode", o->tg.api == TG_API_D3D ? sc_tci_name(o->stage[k].tci) : "texgen");
    if (o->tg.api == TG_API_GL) {
        tj_array(w, "gl_texgen");
        for (int c = 0; c < 4; c++)
            tj_str(w, NULL, sc_gl_mode_name(o->stage[k].gl_texgen[c]));
        tj_end(w);
    } else {
        tj_null(w, "gl_texgen");
    }
}

/* key: one entry per object, what sc_plan_print prints. */
static void json_plans(tj *w, const char *key, const sc_scene *s, const sc_objplan *plans)
{
    tj_array(w, key);
    for (uint32_t i = 0; i < s->nobjects; i++) {
        const sc_object *o = &s->objects[i];
        const sc_objplan *p = &plans[i];
        tj_object(w, NULL);
        tj_str(w, "name", o->name);
        tj_str(w, "api", o->tg.api == TG_API_D3D ? "d3d" : "gl");
        tj_str(w, "mesh", s->meshes[o->mesh].name);
        json_mode(w, o, 0);
        tj_str(w, "tier", tier_name(o->tg.tier));
        tj_split(w, "stages", p->stages, ' ');
        tj_split(w, "reasons", p->why, '\n');
        tj_uint(w, "out_count", p->out_count);
        /* the texture stages (docs/json.md): what the shared camera-space stages are (null
         * for one stage), then each stage's own */
        if (p->nstages > 1 && p->shared[0]) {
            if (strcmp(p->shared, "none") == 0) {
                tj_array(w, "shared_stages");
                tj_end(w);
            } else {
                tj_split(w, "shared_stages", p->shared, ' ');
            }
        } else {
            tj_null(w, "shared_stages");
        }
        tj_array(w, "texture_stages");
        for (uint32_t k = 0; k < p->nstages; k++) {
            tj_object(w, NULL);
            tj_uint(w, "index", k);
            json_mode(w, o, k);
            tj_str(w, "image", sc_image_name(o->stage[k].image));
            tj_uint(w, "out_count", p->stage[k].out_count);
            if (p->stage[k].stages[0])
                tj_split(w, "stages", p->stage[k].stages, ' ');
            else
                tj_null(w, "stages");
            tj_split(w, "reasons", p->stage[k].why, '\n');
            tj_end(w);
        }
        tj_end(w);
        tj_str(w, "placement", (unsigned)o->placement < 3 ? placement_names[o->placement] : "?");
        tj_str(w, "geometry", (unsigned)o->geometry < 2 ? geometry_names[o->geometry] : "?");
        tj_bool(w, "write_combined", (p->out_flags & TG_OUT_WRITE_COMBINED) != 0);
        tj_bool(w, "readback", p->readback);
        tj_bool(w, "skip_unchanged", p->skip_unchanged);
        tj_end(w);
    }
    tj_end(w);
}

/* A JSON document being written (to memory: it reaches stdout only once complete, so a failing
 * command leaves stdout empty, as in text mode before the first line). */
typedef struct json_doc {
    tj w;
    char *buf;
    size_t len;
} json_doc;

static int json_begin(json_doc *d, const char *command)
{
    d->buf = NULL;
    d->len = 0;
    FILE *f = open_memstream(&d->buf, &d->len);
    if (!f) {
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    tj_init(&d->w, f);
    tj_object(&d->w, NULL);
    tj_int(&d->w, "schema_version", TOOL_JSON_SCHEMA_VERSION);
    tj_str(&d->w, "command", command);
    tj_str(&d->w, "texgen_version", tg_version());
    return TOOL_EXIT_OK;
}

/* Closes the document; with rc == TOOL_EXIT_OK writes it to stdout. Returns rc, or
 * TOOL_EXIT_FAIL if the document could not be made. */
static int json_end(json_doc *d, int rc)
{
    tj_end(&d->w);
    int bad = tj_finish(&d->w);
    int ferr = ferror(d->w.f);
    fclose(d->w.f);
    if (rc == TOOL_EXIT_OK && (bad || ferr || !d->buf)) {
        tool_error(bad ? "internal error: malformed JSON document" : "out of memory");
        rc = TOOL_EXIT_FAIL;
    }
    if (rc == TOOL_EXIT_OK)
        fwrite(d->buf, 1, d->len, stdout);
    free(d->buf);
    d->buf = NULL;
    return rc;
}

/* Loads SCENE, or the default scene when path is NULL. */
static int load_scene(const char *cmd, const char *path, sc_scene *s)
{
    char def[TOOL_PATH_MAX];
    if (!path) {
        int rc = tool_default_scene(cmd, def, sizeof def);
        if (rc)
            return rc;
        path = def;
    }
    return load(cmd, path, s);
}

int tool_plan(int argc, char **argv)
{
    const char *path = NULL;
    uint32_t frame = 0;
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            fputs(plan_help, stdout);
            return TOOL_EXIT_OK;
        } else if (strcmp(argv[i], "--frame") == 0) {
            int rc = parse_u32("plan", "--frame", i + 1 < argc ? argv[i + 1] : NULL, &frame);
            if (rc)
                return rc;
            i++;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (argv[i][0] == '-' || path) {
            return tool_usage_error("plan", "unexpected argument '%s'", argv[i]);
        } else {
            path = argv[i];
        }
    }
    sc_scene s;
    int rc = load_scene("plan", path, &s);
    if (rc)
        return rc;
    if (frame >= s.camera.frames) {
        /* the message reads the count: free the scene after it */
        unsigned nframes = (unsigned)s.camera.frames;
        tool_usage_error("plan", "--frame %u: the scene has %u frames (0 to %u)", (unsigned)frame,
                         nframes, nframes - 1);
        sc_scene_free(&s);
        return TOOL_EXIT_USAGE;
    }
    sc_objplan *plans = calloc(s.nobjects ? s.nobjects : 1, sizeof *plans);
    char err[1024];
    if (!plans || sc_plan_scene(&s, frame, plans, err, sizeof err) != 0) {
        fprintf(stderr, "texgen plan: %s\n", plans ? err : "out of memory");
        free(plans);
        sc_scene_free(&s);
        return TOOL_EXIT_FAIL;
    }
    if (json) {
        json_doc d;
        rc = json_begin(&d, "plan");
        if (rc == TOOL_EXIT_OK) {
            json_scene(&d.w, &s);
            tj_uint(&d.w, "frame", frame);
            json_plans(&d.w, "objects", &s, plans);
            rc = json_end(&d, rc);
        }
    } else {
        printf("scene %s (%s): %u objects, %u frames; plans at frame %u\n", s.name, s.path,
               (unsigned)s.nobjects, (unsigned)s.camera.frames, (unsigned)frame);
        sc_plan_print(stdout, &s, plans);
    }
    free(plans);
    sc_scene_free(&s);
    return rc;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The pictures a run wrote (printed as they are written in text mode) and those it skipped,
 * kept for the JSON. */
typedef struct pic_log {
    int json;
    uint32_t n, nskipped;
    struct {
        char name[SC_NAME_MAX];
        char path[1200];
        uint32_t frame;
        int largest_difference;  /* frame = "largest_difference" */
        unsigned long long pixels; /* its measure at that frame */
    } pic[SC_MAX_PICTURES];
    struct {
        char name[SC_NAME_MAX];
        uint32_t frame;
    } skipped[SC_MAX_PICTURES];
} pic_log;

static void log_picture(pic_log *log, const sc_picture *pic, const char *path, uint32_t frame,
                        unsigned long long pixels)
{
    if (!log->json)
        printf("  picture %s (frame %u)\n", path, (unsigned)frame);
    if (log->n < SC_MAX_PICTURES) {
        snprintf(log->pic[log->n].name, sizeof log->pic[log->n].name, "%s", pic->name);
        snprintf(log->pic[log->n].path, sizeof log->pic[log->n].path, "%s", path);
        log->pic[log->n].frame = frame;
        log->pic[log->n].largest_difference = pic->pick == SC_FRAME_LARGEST_DIFFERENCE;
        log->pic[log->n].pixels = pixels;
    }
    log->n++;
}

/* A picture whose frame was not run: said on stdout (stderr with --json, where the JSON's
 * pictures_skipped has it too). */
static void log_skipped(pic_log *log, const sc_picture *pic, uint32_t nframes, uint32_t frames)
{
    fprintf(log->json ? stderr : stdout,
            "  picture %s skipped: its frame %u was not run (frames 0 to %u of %u "
            "were); run without --frames to draw it\n",
            pic->name, (unsigned)pic->frame, (unsigned)(nframes - 1), (unsigned)frames);
    if (log->nskipped < SC_MAX_PICTURES) {
        snprintf(log->skipped[log->nskipped].name, sizeof log->skipped[log->nskipped].name, "%s",
                 pic->name);
        log->skipped[log->nskipped].frame = pic->frame;
    }
    log->nskipped++;
}

/* Run frames [0, nframes) of s; pictures at their frames when env != NULL. Median frame time
 * into *median_ns; the median over the frames that ran any vertices of texgen's ns per vertex
 * (all objects' texgen time in the frame over their vertices) into *nsv_median (0 if none),
 * and, when nsv_frames is not NULL, those per-frame figures in frame order into nsv_frames[]
 * (room for nframes) and their count into *nsv_count. */
static int run_frames(const sc_scene *s, sc_sim *sim, uint32_t nframes, const sc_image *env,
                      const char *outdir, int progress, double *median_ns, double *nsv_median,
                      double *nsv_frames, uint32_t *nsv_count, pic_log *pics)
{
    char err[1024];
    double *ft = calloc(nframes ? nframes : 1, sizeof *ft);
    double *nsv = calloc(nframes ? nframes : 1, sizeof *nsv);
    uint32_t nnsv = 0;
    if (!ft || !nsv) {
        free(ft);
        free(nsv);
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    sc_shot *shots = env ? calloc(s->npictures ? s->npictures : 1, sizeof *shots) : NULL;
    if (env && !shots) {
        free(ft);
        free(nsv);
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    int rc = TOOL_EXIT_OK;
    struct timespec last;
    clock_gettime(CLOCK_MONOTONIC, &last);
    for (uint32_t f = 0; f < nframes; f++) {
        double run0 = 0.0, verts0 = 0.0, run1 = 0.0, verts1 = 0.0;
        for (uint32_t i = 0; i < s->nobjects; i++)
            run0 += sim->obj[i].stats.run_ns, verts0 += (double)sim->obj[i].stats.vertices;
        if (sc_sim_frame(sim, f, &ft[f], err, sizeof err) != 0) {
            fprintf(stderr, "texgen run: %s\n", err);
            rc = TOOL_EXIT_FAIL;
            break;
        }
        for (uint32_t i = 0; i < s->nobjects; i++)
            run1 += sim->obj[i].stats.run_ns, verts1 += (double)sim->obj[i].stats.vertices;
        if (verts1 > verts0)
            nsv[nnsv++] = (run1 - run0) / (verts1 - verts0);
        /* the pictures of this frame, and the measure of largest_difference pictures */
        if (env && sc_shots_frame(shots, sim, env, nframes, err, sizeof err) != 0) {
            fprintf(stderr, "texgen run: %s\n", err);
            rc = TOOL_EXIT_FAIL;
            break;
        }
        struct timespec t;
        clock_gettime(CLOCK_MONOTONIC, &t);
        if (progress && (double)(t.tv_sec - last.tv_sec) + (double)(t.tv_nsec - last.tv_nsec) * 1e-9 > 0.5) {
            fprintf(stderr, "\r  frame %u/%u", (unsigned)(f + 1), (unsigned)nframes);
            last = t;
        }
    }
    if (progress)
        fprintf(stderr, "\r                          \r");
    /* the pictures, written after the frames (a largest_difference picture's frame is known
     * only then); a picture whose frame was not run (--frames) is named, with why */
    if (env && rc == TOOL_EXIT_OK)
        sc_shots_finish(shots, s);
    for (uint32_t k = 0; env && rc == TOOL_EXIT_OK && k < s->npictures; k++) {
        const sc_picture *pic = &s->pictures[k];
        if (shots[k].state == SC_SHOT_SKIPPED) {
            log_skipped(pics, pic, nframes, s->camera.frames);
            continue;
        }
        char path[1200];
        int wr = -1;
        if ((size_t)snprintf(path, sizeof path, "%s/%s.png", outdir, pic->name) >= sizeof path)
            snprintf(err, sizeof err, "%s/%s.png: path too long", outdir, pic->name);
        else
            wr = sc_image_write_png(&shots[k].img, path, err, sizeof err);
        if (wr != 0) {
            fprintf(stderr, "texgen run: %s\n", err);
            rc = TOOL_EXIT_FAIL;
            break;
        }
        log_picture(pics, pic, path, shots[k].frame, (unsigned long long)shots[k].pixels);
        if (!pics->json && pic->pick == SC_FRAME_LARGEST_DIFFERENCE)
            printf("    frame %u: of frames 0 to %u, the one where panel %d shows the most pixels "
                   "of differing triangles (%llu)\n",
                   (unsigned)shots[k].frame, (unsigned)(nframes - 1),
                   sc_picture_pair(pic, NULL) + 1, (unsigned long long)shots[k].pixels);
    }
    if (shots)
        sc_shots_free(shots, s->npictures);
    free(shots);
    if (rc != TOOL_EXIT_OK) {
        free(ft);
        free(nsv);
        return rc;
    }
    qsort(ft, nframes, sizeof *ft, cmp_double);
    *median_ns = nframes ? ft[nframes / 2] : 0.0;
    if (nsv_frames) {
        memcpy(nsv_frames, nsv, nnsv * sizeof *nsv);
        *nsv_count = nnsv;
    }
    qsort(nsv, nnsv, sizeof *nsv, cmp_double);
    if (nsv_median)
        *nsv_median = nnsv == 0 ? 0.0
                      : nnsv % 2 ? nsv[nnsv / 2]
                                 : 0.5 * (nsv[nnsv / 2 - 1] + nsv[nnsv / 2]);
    free(ft);
    free(nsv);
    return TOOL_EXIT_OK;
}

/* One object's stage-by-stage profile (tg_run_soa_profile) at frame f: ns per vertex per step
 * into ns[] (TG_PROFILE_MAX entries), the plan into *plan (the caller destroys it). 0, or -1
 * when it cannot be profiled (the object is then left out, as before). */
static int profile_object(const sc_scene *s, sc_sim *ps, uint32_t i, uint32_t f, int isa,
                          tg_plan **plan, double *ns, size_t *count)
{
    const sc_object *o = &s->objects[i];
    const sc_mesh *m = &ps->meshes[o->mesh];
    tg_state st;
    sc_frame_state(s, o, f, &st);
    tg_plan *p;
    if (tg_plan_create(&st, &p) != TG_OK)
        return -1;
    if (isa >= 0)
        tg_plan_set_isa(p, (tg_isa)isa);
    tg_soa_in in;
    tg_soa_out out[SC_MAX_STAGES];
    sc_object_inputs(o, m, &in);
    sc_simobj_outputs(&ps->obj[i], out);
    for (uint32_t k = 0; k < SC_MAX_STAGES; k++)
        out[k].flags = 0;
    double warm[TG_PROFILE_MAX] = {0};
    size_t n = tg_plan_stage_count(p);
    for (size_t k = 0; k < TG_PROFILE_MAX; k++)
        ns[k] = 0.0;
    /* one untimed pass first: caches warm, as in the frames */
    if (n > TG_PROFILE_MAX || tg_run_soa_profile(p, &in, out, m->nverts, warm) != TG_OK ||
        tg_run_soa_profile(p, &in, out, m->nverts, ns) != TG_OK) {
        tg_plan_destroy(p);
        return -1;
    }
    for (size_t k = 0; k < n; k++)
        ns[k] = m->nverts ? ns[k] / (double)m->nverts : 0.0;
    *plan = p;
    *count = n;
    return 0;
}

int tool_run(int argc, char **argv)
{
    const char *path = NULL, *outdir = "out/pictures";
    int isa = -1, tier = -1, pictures = 1, table = 1, progress = isatty(2), json = 0;
    uint32_t frames = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--help") == 0) {
            fputs(run_help, stdout);
            return TOOL_EXIT_OK;
        } else if (strcmp(a, "--isa") == 0) {
            tg_isa x;
            if (!v)
                return tool_usage_error("run", "--isa needs a value");
            int rc = tool_parse_isa("run", v, &x);
            if (rc)
                return rc;
            if (tool_require_isa(x))
                return TOOL_EXIT_FAIL;
            isa = (int)x, i++;
        } else if (strcmp(a, "--tier") == 0) {
            uint32_t t;
            if (!v || tool_lookup(tool_tier_names, v, &t) != 0)
                return tool_usage_error("run", "--tier needs exact|fast|approx|precise");
            tier = (int)t, i++;
        } else if (strcmp(a, "--frames") == 0) {
            int rc = parse_u32("run", "--frames", v, &frames);
            if (rc)
                return rc;
            if (frames == 0)
                return tool_usage_error("run", "--frames must be at least 1");
            i++;
        } else if (strcmp(a, "--out") == 0) {
            if (!v || !*v)
                return tool_usage_error("run", "--out needs a directory");
            outdir = v, i++;
        } else if (strcmp(a, "--no-pictures") == 0) {
            pictures = 0;
        } else if (strcmp(a, "--no-isa-table") == 0) {
            table = 0;
        } else if (strcmp(a, "--quiet") == 0) {
            progress = 0;
        } else if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (a[0] == '-' || path) {
            return tool_usage_error("run", "unexpected argument '%s'", a);
        } else {
            path = a;
        }
    }
    sc_scene s;
    int rc = load_scene("run", path, &s);
    if (rc)
        return rc;
    uint32_t nframes = frames && frames < s.camera.frames ? frames : s.camera.frames;
    /* --tier is every object's tier: in the plan printed as in the runs */
    if (tier >= 0)
        for (uint32_t i = 0; i < s.nobjects; i++)
            s.objects[i].tg.tier = (tg_tier)tier;

    /* before anything is printed; main removes the folders it creates if the run fails */
    if (pictures && sc_out_mkdirs(outdir) != 0) {
        tool_error("--out %s: %s", outdir, strerror(errno));
        sc_scene_free(&s);
        return TOOL_EXIT_FAIL;
    }

    json_doc doc;
    tj *w = NULL;
    if (json) {
        if (json_begin(&doc, "run") != TOOL_EXIT_OK) {
            sc_scene_free(&s);
            return TOOL_EXIT_FAIL;
        }
        w = &doc.w;
    }

    /* the plan */
    sc_objplan *plans = calloc(s.nobjects ? s.nobjects : 1, sizeof *plans);
    char err[1024];
    if (!plans || sc_plan_scene(&s, 0, plans, err, sizeof err) != 0) {
        fprintf(stderr, "texgen run: %s\n", plans ? err : "out of memory");
        free(plans);
        sc_scene_free(&s);
        return w ? json_end(&doc, TOOL_EXIT_FAIL) : TOOL_EXIT_FAIL;
    }
    tg_isa used = isa >= 0 ? (tg_isa)isa : tg_isa_active();
    if (w) {
        json_scene(w, &s);
        tj_uint(w, "frames_run", nframes);
        tj_str(w, "isa", tg_isa_name(used));
        tj_bool(w, "isa_forced", isa >= 0);
        if (tier >= 0)
            tj_str(w, "tier", tier_name((tg_tier)tier));
        else
            tj_null(w, "tier");
        tj_uint(w, "plan_frame", 0);
        json_plans(w, "plan", &s, plans);
    } else {
        printf("scene %s: %s\n%u objects, %u of %u frames\n\nplan (frame 0):\n", s.name,
               s.description, (unsigned)s.nobjects, (unsigned)nframes,
               (unsigned)s.camera.frames);
        sc_plan_print(stdout, &s, plans);
    }
    free(plans);

    sc_image env = {0, 0, NULL};
    if (pictures) {
        if (sc_envmap_sphere(&env, (int)s.envmap_size) != 0) {
            tool_error("cannot make the %u-texel sphere map", (unsigned)s.envmap_size);
            sc_scene_free(&s);
            return w ? json_end(&doc, TOOL_EXIT_FAIL) : TOOL_EXIT_FAIL;
        }
    }

    /* the run on the chosen ISA */
    sc_sim sim;
    int si = sc_sim_init(&sim, &s, isa, tier, err, sizeof err);
    if (si != 0) {
        fprintf(stderr, "texgen run: %s\n", err);
        sc_image_free(&env);
        sc_scene_free(&s);
        rc = si == -2 ? TOOL_EXIT_USAGE : TOOL_EXIT_FAIL;
        return w ? json_end(&doc, rc) : rc;
    }
    if (!w) {
        if (tier >= 0)
            printf("\nrun on %s, tier %s:\n", tg_isa_name(used), tier_name((tg_tier)tier));
        else
            printf("\nrun on %s, each object's tier:\n", tg_isa_name(used));
    }
    double med = 0.0;
    pic_log *pics = calloc(1, sizeof *pics);
    if (!pics) {
        tool_error("out of memory");
        sc_sim_free(&sim);
        sc_image_free(&env);
        sc_scene_free(&s);
        return w ? json_end(&doc, TOOL_EXIT_FAIL) : TOOL_EXIT_FAIL;
    }
    pics->json = json;
    rc = run_frames(&s, &sim, nframes, pictures ? &env : NULL, outdir, progress, &med, NULL, NULL, NULL, pics);
    if (rc == TOOL_EXIT_OK && w) {
        tj_num(w, "frame_time_median_ns", med);
        tj_array(w, "objects");
        for (uint32_t i = 0; i < s.nobjects; i++) {
            const sc_objstats *st = &sim.obj[i].stats;
            tj_object(w, NULL);
            tj_str(w, "name", s.objects[i].name);
            tj_uint(w, "vertices", sim.meshes[s.objects[i].mesh].nverts);
            tj_uint(w, "runs", st->runs);
            tj_uint(w, "skips", st->skipped);
            tj_num(w, "plan_ns", st->plan_ns);
            tj_num(w, "texgen_ns", st->run_ns);
            tj_num(w, "memsim_ns", st->mem_ns);
            if (st->vertices)
                tj_num(w, "texgen_ns_per_vertex", st->run_ns / (double)st->vertices);
            else
                tj_null(w, "texgen_ns_per_vertex");
            tj_end(w);
        }
        tj_end(w);
    } else if (rc == TOOL_EXIT_OK) {
        printf("  frame time: median %.1f us over %u frames\n", med * 1e-3, (unsigned)nframes);
        printf("  %-18s %8s %6s %6s %10s %10s %10s %12s\n", "object", "vertices", "runs",
               "skips", "plan us", "texgen us", "memsim us", "texgen ns/v");
        for (uint32_t i = 0; i < s.nobjects; i++) {
            const sc_objstats *st = &sim.obj[i].stats;
            printf("  %-18s %8u %6llu %6llu %10.1f %10.1f %10.1f %12.3f\n", s.objects[i].name,
                   (unsigned)sim.meshes[s.objects[i].mesh].nverts, (unsigned long long)st->runs,
                   (unsigned long long)st->skipped, st->plan_ns * 1e-3, st->run_ns * 1e-3,
                   st->mem_ns * 1e-3, st->vertices ? st->run_ns / (double)st->vertices : 0.0);
        }
    }
    sc_sim_free(&sim);

    /* per-stage profile: each object's plan at the last frame run, once, stage by stage */
    if (rc == TOOL_EXIT_OK) {
        if (w) {
            tj_object(w, "stage_profile");
            tj_uint(w, "frame", nframes - 1);
            tj_array(w, "objects");
        } else {
            printf("\nper stage (one run of each object's plan at frame %u through the "
                   "stage-by-stage path, ns per vertex):\n",
                   (unsigned)(nframes - 1));
        }
        sc_sim ps;
        if (sc_sim_init(&ps, &s, isa, tier, err, sizeof err) == 0) {
            for (uint32_t i = 0; i < s.nobjects; i++) {
                tg_plan *p;
                double ns[TG_PROFILE_MAX];
                size_t n;
                if (profile_object(&s, &ps, i, nframes - 1, isa, &p, ns, &n) != 0) {
                    if (!w && s.objects[i].nstages > 1)
                        printf("  %-18s (%u texture stages: tg_run_soa_profile does not time "
                               "several stages)\n",
                               s.objects[i].name, (unsigned)s.objects[i].nstages);
                    continue;
                }
                if (w) {
                    tj_object(w, NULL);
                    tj_str(w, "name", s.objects[i].name);
                    tj_array(w, "steps");
                    for (size_t k = 0; k < n; k++) {
                        tj_object(w, NULL);
                        tj_str(w, "name", tg_plan_stage_name(p, k));
                        tj_num(w, "ns_per_vertex", ns[k]);
                        tj_end(w);
                    }
                    tj_end(w);
                    tj_end(w);
                } else {
                    printf("  %-18s", s.objects[i].name);
                    for (size_t k = 0; k < n; k++)
                        printf(" %s %.3f", tg_plan_stage_name(p, k), ns[k]);
                    printf("\n");
                }
                tg_plan_destroy(p);
            }
            sc_sim_free(&ps);
        }
        if (w) {
            tj_end(w);
            tj_end(w);
        }
    }

    /* per-ISA table: the same frames on every ISA (no pictures) */
    if (rc == TOOL_EXIT_OK && table && isa < 0) {
        if (w)
            tj_array(w, "per_isa");
        else
            printf("\nper ISA (the same %u frames; medians over the frames of the frame time "
                   "and of texgen ns/vertex):\n",
                   (unsigned)nframes);
        double base = 0.0;
        for (int k = 0; k <= TG_ISA_AVX512 && rc == TOOL_EXIT_OK; k++) {
            if (!tg_isa_supported((tg_isa)k)) {
                if (w) {
                    tj_object(w, NULL);
                    tj_str(w, "isa", tg_isa_name((tg_isa)k));
                    tj_bool(w, "supported", 0);
                    tj_null(w, "frame_time_median_ns");
                    tj_null(w, "texgen_ns_per_vertex_median");
                    tj_null(w, "speedup_vs_scalar");
                    tj_null(w, "texgen_ns_per_vertex_frames");
                    tj_end(w);
                } else {
                    printf("  %-7s skipped: this CPU (or the build) does not have it\n",
                           tg_isa_name((tg_isa)k));
                }
                continue;
            }
            sc_sim ks;
            if (sc_sim_init(&ks, &s, k, tier, err, sizeof err) != 0) {
                fprintf(stderr, "texgen run: %s\n", err);
                rc = TOOL_EXIT_FAIL;
                break;
            }
            double m = 0.0, nsv = 0.0;
            uint32_t nnsv = 0;
            double *frames_nsv = w ? calloc(nframes ? nframes : 1, sizeof *frames_nsv) : NULL;
            if (w && !frames_nsv) {
                sc_sim_free(&ks);
                tool_error("out of memory");
                rc = TOOL_EXIT_FAIL;
                break;
            }
            pic_log none = {.json = 1};
            rc = run_frames(&s, &ks, nframes, NULL, NULL, 0, &m, &nsv, frames_nsv, &nnsv, &none);
            sc_sim_free(&ks);
            if (rc != TOOL_EXIT_OK) {
                free(frames_nsv);
                break;
            }
            if (k == TG_ISA_SCALAR)
                base = nsv;
            double speedup = nsv > 0.0 && base > 0.0 ? base / nsv : 0.0;
            if (w) {
                tj_object(w, NULL);
                tj_str(w, "isa", tg_isa_name((tg_isa)k));
                tj_bool(w, "supported", 1);
                tj_num(w, "frame_time_median_ns", m);
                tj_num(w, "texgen_ns_per_vertex_median", nsv);
                if (speedup > 0.0)
                    tj_num(w, "speedup_vs_scalar", speedup);
                else
                    tj_null(w, "speedup_vs_scalar");
                tj_array(w, "texgen_ns_per_vertex_frames");
                for (uint32_t j = 0; j < nnsv; j++)
                    tj_num(w, NULL, frames_nsv[j]);
                tj_end(w);
                tj_end(w);
            } else {
                printf("  %-7s frame %8.1f us   texgen %7.3f ns/vertex   %5.1fx scalar\n",
                       tg_isa_name((tg_isa)k), m * 1e-3, nsv, speedup);
            }
            free(frames_nsv);
        }
        if (w)
            tj_end(w);
    } else if (rc == TOOL_EXIT_OK && w) {
        tj_null(w, "per_isa");
    }
    if (rc == TOOL_EXIT_OK && w) {
        if (pictures)
            tj_str(w, "pictures_dir", outdir);
        else
            tj_null(w, "pictures_dir");
        tj_array(w, "pictures");
        for (uint32_t k = 0; k < pics->n && k < SC_MAX_PICTURES; k++) {
            tj_object(w, NULL);
            tj_str(w, "name", pics->pic[k].name);
            tj_str(w, "path", pics->pic[k].path);
            tj_uint(w, "frame", pics->pic[k].frame);
            tj_str(w, "frame_pick", pics->pic[k].largest_difference ? "largest_difference" : "fixed");
            if (pics->pic[k].largest_difference)
                tj_uint(w, "differing_pixels", pics->pic[k].pixels);
            else
                tj_null(w, "differing_pixels");
            tj_end(w);
        }
        tj_end(w);
        tj_array(w, "pictures_skipped");
        for (uint32_t k = 0; k < pics->nskipped && k < SC_MAX_PICTURES; k++) {
            tj_object(w, NULL);
            tj_str(w, "name", pics->skipped[k].name);
            tj_uint(w, "frame", pics->skipped[k].frame);
            tj_str(w, "reason", "its frame was not run (--frames)");
            tj_end(w);
        }
        tj_end(w);
    } else if (rc == TOOL_EXIT_OK && pictures) {
        printf("\n%u picture%s in %s\n", (unsigned)pics->n, pics->n == 1 ? "" : "s", outdir);
    }
    free(pics);
    sc_image_free(&env);
    sc_scene_free(&s);
    return w ? json_end(&doc, rc) : rc;
}
