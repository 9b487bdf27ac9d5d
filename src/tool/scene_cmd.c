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
#include "outfile.h"
#include "scene.h"
#include "tool.h"

#define TG_PROFILE_MAX 24

#ifndef TG_DEFAULT_SCENE
#define TG_DEFAULT_SCENE "scenes/teapot.scene"
#endif

static const char plan_help[] =
    "Usage: texgen plan [SCENE] [--frame N]\n"
    "\n"
    "Prints, for every object of the scene file (default: the built-in teapot scene,\n" TG_DEFAULT_SCENE
    "),\n"
    "the stages of its minimal texgen plan at frame N (default 0) and why each stage of the\n"
    "full fixed-function pipeline that the plan omits is omitted, with the memory effect\n"
    "simulated for its vertex-buffer placement and whether unchanged frames are skipped.\n"
    "Scene format: docs/scene-format.md. Exit status 2 for a bad file (file:line: reason).\n";

static const char run_help[] =
    "Usage: texgen run [SCENE] [OPTIONS]\n"
    "\n"
    "Runs the scene's frames through texgen (default scene: " TG_DEFAULT_SCENE "):\n"
    "prints the plan, the per-frame and per-object cost (plan creation, texgen, memory\n"
    "simulation: ns per vertex), the time of each stage of each object's plan, a per-ISA\n"
    "table (every ISA this CPU has; the others shown as skipped), and writes the scene's\n"
    "pictures as PNG files.\n"
    "\n"
    "Options:\n"
    "  --isa scalar|sse2|avx2|avx512   run on exactly that ISA (default: the best available)\n"
    "  --tier exact|fast|approx        override every object's tier\n"
    "  --frames N                      run only the first N frames\n"
    "  --out DIR                       where pictures go (default out/pictures)\n"
    "  --no-pictures                   do not draw\n"
    "  --no-isa-table                  skip the per-ISA table\n"
    "  --quiet                         no progress line\n";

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

int tool_plan(int argc, char **argv)
{
    const char *path = NULL;
    uint32_t frame = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            fputs(plan_help, stdout);
            return TOOL_EXIT_OK;
        } else if (strcmp(argv[i], "--frame") == 0) {
            int rc = parse_u32("plan", "--frame", i + 1 < argc ? argv[i + 1] : NULL, &frame);
            if (rc)
                return rc;
            i++;
        } else if (argv[i][0] == '-' || path) {
            return tool_usage_error("plan", "unexpected argument '%s'", argv[i]);
        } else {
            path = argv[i];
        }
    }
    sc_scene s;
    int rc = load("plan", path ? path : TG_DEFAULT_SCENE, &s);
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
    printf("scene %s (%s): %u objects, %u frames; plans at frame %u\n", s.name, s.path,
           (unsigned)s.nobjects, (unsigned)s.camera.frames, (unsigned)frame);
    sc_plan_print(stdout, &s, plans);
    free(plans);
    sc_scene_free(&s);
    return TOOL_EXIT_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Run frames [0, nframes) of s; pictures at their frames when env != NULL. Median frame time
 * into *median_ns. */
static int run_frames(const sc_scene *s, sc_sim *sim, uint32_t nframes, const sc_image *env,
                      const char *outdir, int progress, double *median_ns, int *npics)
{
    char err[1024];
    double *ft = calloc(nframes ? nframes : 1, sizeof *ft);
    if (!ft) {
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    struct timespec last;
    clock_gettime(CLOCK_MONOTONIC, &last);
    for (uint32_t f = 0; f < nframes; f++) {
        if (sc_sim_frame(sim, f, &ft[f], err, sizeof err) != 0) {
            fprintf(stderr, "texgen run: %s\n", err);
            free(ft);
            return TOOL_EXIT_FAIL;
        }
        for (uint32_t k = 0; env && k < s->npictures; k++) {
            const sc_picture *pic = &s->pictures[k];
            if (pic->frame != f)
                continue;
            sc_image img;
            if (sc_render_picture(sim, pic, env, &img, err, sizeof err) != 0) {
                fprintf(stderr, "texgen run: %s\n", err);
                free(ft);
                return TOOL_EXIT_FAIL;
            }
            char path[1200];
            int wr = -1;
            if ((size_t)snprintf(path, sizeof path, "%s/%s.png", outdir, pic->name) >= sizeof path)
                snprintf(err, sizeof err, "%s/%s.png: path too long", outdir, pic->name);
            else
                wr = sc_image_write_png(&img, path, err, sizeof err);
            sc_image_free(&img);
            if (wr != 0) {
                fprintf(stderr, "texgen run: %s\n", err);
                free(ft);
                return TOOL_EXIT_FAIL;
            }
            printf("  picture %s (frame %u)\n", path, (unsigned)f);
            (*npics)++;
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
    qsort(ft, nframes, sizeof *ft, cmp_double);
    *median_ns = nframes ? ft[nframes / 2] : 0.0;
    free(ft);
    return TOOL_EXIT_OK;
}

int tool_run(int argc, char **argv)
{
    const char *path = NULL, *outdir = "out/pictures";
    int isa = -1, tier = -1, pictures = 1, table = 1, progress = isatty(2);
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
                return tool_usage_error("run", "--tier needs exact|fast|approx");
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
        } else if (a[0] == '-' || path) {
            return tool_usage_error("run", "unexpected argument '%s'", a);
        } else {
            path = a;
        }
    }
    sc_scene s;
    int rc = load("run", path ? path : TG_DEFAULT_SCENE, &s);
    if (rc)
        return rc;
    uint32_t nframes = frames && frames < s.camera.frames ? frames : s.camera.frames;

    /* before anything is printed; main removes the folders it creates if the run fails */
    if (pictures && sc_out_mkdirs(outdir) != 0) {
        tool_error("--out %s: %s", outdir, strerror(errno));
        sc_scene_free(&s);
        return TOOL_EXIT_FAIL;
    }

    /* the plan */
    sc_objplan *plans = calloc(s.nobjects ? s.nobjects : 1, sizeof *plans);
    char err[1024];
    if (!plans || sc_plan_scene(&s, 0, plans, err, sizeof err) != 0) {
        fprintf(stderr, "texgen run: %s\n", plans ? err : "out of memory");
        free(plans);
        sc_scene_free(&s);
        return TOOL_EXIT_FAIL;
    }
    printf("scene %s: %s\n%u objects, %u of %u frames\n\nplan (frame 0):\n", s.name, s.description,
           (unsigned)s.nobjects, (unsigned)nframes, (unsigned)s.camera.frames);
    sc_plan_print(stdout, &s, plans);
    free(plans);

    sc_image env = {0, 0, NULL};
    if (pictures) {
        if (sc_envmap_sphere(&env, (int)s.envmap_size) != 0) {
            tool_error("cannot make the %u-texel sphere map", (unsigned)s.envmap_size);
            sc_scene_free(&s);
            return TOOL_EXIT_FAIL;
        }
    }

    /* the run on the chosen ISA */
    sc_sim sim;
    int si = sc_sim_init(&sim, &s, isa, tier, err, sizeof err);
    if (si != 0) {
        fprintf(stderr, "texgen run: %s\n", err);
        sc_image_free(&env);
        sc_scene_free(&s);
        return si == -2 ? TOOL_EXIT_USAGE : TOOL_EXIT_FAIL;
    }
    tg_isa used = isa >= 0 ? (tg_isa)isa : tg_isa_active();
    printf("\nrun on %s%s:\n", tg_isa_name(used), tier >= 0 ? "" : ", each object's tier");
    double med = 0.0;
    int npics = 0;
    rc = run_frames(&s, &sim, nframes, pictures ? &env : NULL, outdir, progress, &med, &npics);
    if (rc == TOOL_EXIT_OK) {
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
        printf("\nper stage (one run of each object's plan at frame %u through the stage-by-stage "
               "path, ns per vertex):\n",
               (unsigned)(nframes - 1));
        sc_sim ps;
        if (sc_sim_init(&ps, &s, isa, tier, err, sizeof err) == 0) {
            for (uint32_t i = 0; i < s.nobjects; i++) {
                const sc_object *o = &s.objects[i];
                const sc_mesh *m = &ps.meshes[o->mesh];
                tg_state st;
                sc_frame_state(&s, o, nframes - 1, &st);
                if (tier >= 0)
                    st.tier = (tg_tier)tier;
                tg_plan *p;
                if (tg_plan_create(&st, &p) != TG_OK)
                    continue;
                if (isa >= 0)
                    tg_plan_set_isa(p, (tg_isa)isa);
                tg_soa_in in = {.x = m->x, .y = m->y, .z = m->z, .nx = m->nx, .ny = m->ny,
                                .nz = m->nz};
                for (uint32_t j = 0; j < m->nweights && j < 3; j++)
                    in.weight[j] = m->w[j];
                sc_simobj *so = &ps.obj[i];
                tg_soa_out out = {.c = {so->out[0], so->out[1], so->out[2], so->out[3]},
                                  .count = so->plan.out_count};
                double ns[TG_PROFILE_MAX] = {0}, warm[TG_PROFILE_MAX] = {0};
                size_t ns_count = tg_plan_stage_count(p);
                /* one untimed pass first: caches warm, as in the frames */
                if (ns_count <= TG_PROFILE_MAX &&
                    tg_run_soa_profile(p, &in, &out, m->nverts, warm) == TG_OK &&
                    tg_run_soa_profile(p, &in, &out, m->nverts, ns) == TG_OK) {
                    printf("  %-18s", o->name);
                    for (size_t k = 0; k < ns_count; k++)
                        printf(" %s %.3f", tg_plan_stage_name(p, k),
                               m->nverts ? ns[k] / (double)m->nverts : 0.0);
                    printf("\n");
                }
                tg_plan_destroy(p);
            }
            sc_sim_free(&ps);
        }
    }

    /* per-ISA table: the same frames on every ISA (no pictures) */
    if (rc == TOOL_EXIT_OK && table && isa < 0) {
        printf("\nper ISA (the same %u frames, median frame time; texgen ns/vertex over all "
               "objects):\n",
               (unsigned)nframes);
        double base = 0.0;
        for (int k = 0; k <= TG_ISA_AVX512 && rc == TOOL_EXIT_OK; k++) {
            if (!tg_isa_supported((tg_isa)k)) {
                printf("  %-7s skipped: this CPU (or the build) does not have it\n",
                       tg_isa_name((tg_isa)k));
                continue;
            }
            sc_sim ks;
            if (sc_sim_init(&ks, &s, k, tier, err, sizeof err) != 0) {
                fprintf(stderr, "texgen run: %s\n", err);
                rc = TOOL_EXIT_FAIL;
                break;
            }
            double m = 0.0;
            int dummy = 0;
            rc = run_frames(&s, &ks, nframes, NULL, NULL, 0, &m, &dummy);
            double run = 0.0, verts = 0.0;
            for (uint32_t i = 0; i < s.nobjects; i++)
                run += ks.obj[i].stats.run_ns, verts += (double)ks.obj[i].stats.vertices;
            double nsv = verts > 0.0 ? run / verts : 0.0;
            if (k == TG_ISA_SCALAR)
                base = nsv;
            printf("  %-7s frame %8.1f us   texgen %7.3f ns/vertex   %5.1fx scalar\n",
                   tg_isa_name((tg_isa)k), m * 1e-3, nsv, nsv > 0.0 && base > 0.0 ? base / nsv : 0.0);
            sc_sim_free(&ks);
        }
    }
    if (rc == TOOL_EXIT_OK && pictures)
        printf("\n%d picture%s in %s\n", npics, npics == 1 ? "" : "s", outdir);
    sc_image_free(&env);
    sc_scene_free(&s);
    return rc;
}
