/* test_planner.c - the scene planner and runner on every bundled scene:
 *  - each object's plan is the expected one (stage lists worked out by hand from the scene
 *    files and the fixed-function pipeline, below);
 *  - the planned (minimal, fused) output on the best ISA equals the general pipeline's output
 *    (tg_plan_create_general: every stage, nothing omitted or fused) on the scalar reference
 *    bit for bit in the exact tier, at the first, a middle and the last frame;
 *  - memory simulation only where the placement calls for it; frames skipped only for static
 *    geometry whose state did not change, and a skipped frame's output equals a rerun's;
 *  - the default scene's picture is drawn and the SDK loop's artifact is in it. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "envmap.h"
#include "scene.h"

#define SCENE(name) TG_SOURCE_ROOT "/scenes/" name

/* Expected stage lists per object (tg_plan_describe). Reasons, by hand:
 *  - SDK mappings read only the normal: one stage (fused kernel).
 *  - D3D SPHEREMAP with a local viewer: position, normal, NORMALIZENORMALS (the bundled
 *    objects set it unless named unnormalized), the fused eye-reflect-sphere stage; non-local:
 *    no position, the constant-eye reflection, then the sphere map.
 *  - GL: sphere_map S,T -> the fused stage and gl-coords; eye_linear needs only the position;
 *    reflection_map needs I and R on their own; the texture matrix only where not identity.
 *  - blended objects: blend stages instead of the plain transforms.
 *  - PASSTHRU reads only its texcoord set; a texture matrix that is not the identity is applied.
 *    With several texture stages the camera-space stages some stage needs (two_stage.scene's
 *    "both": its stage 1's normal transform and normalization) are shared, run once, and
 *    each stage lists its own after them. */
static const struct {
    const char *scene, *object, *stages;
} expected[] = {
    {"teapot.scene", "teapot_sdk", "LEGACY-sdk-spheremap-zcheck store"},
    {"teapot.scene", "teapot_fixed", "sdk-spheremap store"},
    {"normal_vs_reflection.scene", "normal_based", "sdk-spheremap store"},
    {"normal_vs_reflection.scene", "reflection_based",
     "transform-position transform-normal normalize eye-reflect-spheremap-lh store"},
    {"local_vs_nonlocal.scene", "local",
     "transform-position transform-normal normalize eye-reflect-spheremap-lh store"},
    {"local_vs_nonlocal.scene", "nonlocal",
     "transform-normal normalize reflect-nonlocal spheremap-lh store"},
    {"skinned.scene", "normalized",
     "blend-position blend-normal normalize eye-reflect-spheremap-lh store"},
    {"skinned.scene", "unnormalized", "blend-position blend-normal eye-reflect-spheremap-lh store"},
    {"trim_atlas.scene", "trimmed",
     "transform-position transform-normal normalize eye-reflect-spheremap-lh texture-matrix store"},
    {"trim_atlas.scene", "tile3",
     "transform-position transform-normal normalize eye-reflect-spheremap-gl gl-coords "
     "texture-matrix store"},
    {"gl_sphere.scene", "gl_sphere_map",
     "transform-position transform-normal normalize eye-reflect-spheremap-gl gl-coords store"},
    {"gl_sphere.scene", "gl_eye_linear", "transform-position gl-coords store"},
    {"gl_sphere.scene", "gl_reflection_map",
     "transform-position transform-normal normalize eye-vector reflect-local gl-coords "
     "texture-matrix store"},
    {"two_stage.scene", "base", "passthru texture-matrix store"},
    {"two_stage.scene", "reflection", "transform-normal normalize camera-normal texture-matrix store"},
    {"two_stage.scene", "both",
     "shared: transform-normal normalize | stage 0: passthru texture-matrix store | "
     "stage 1: camera-normal texture-matrix store"},
};

static const char *const bundled[] = {"teapot.scene",     "normal_vs_reflection.scene",
                                      "local_vs_nonlocal.scene", "skinned.scene",
                                      "trim_atlas.scene", "gl_sphere.scene",
                                      "two_stage.scene"};

static void load_or_fail(const char *name, sc_scene *s)
{
    char path[1024], err[1024];
    snprintf(path, sizeof path, "%s%s", SCENE(""), name);
    if (sc_scene_load(path, s, err, sizeof err) != 0)
        fail_msg("%s", err);
}

static void test_expected_plans(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof expected / sizeof expected[0]; k++) {
        sc_scene s;
        load_or_fail(expected[k].scene, &s);
        int oi = sc_scene_find_object(&s, expected[k].object);
        if (oi < 0)
            fail_msg("%s: no object %s", expected[k].scene, expected[k].object);
        sc_objplan *plans = calloc(s.nobjects, sizeof *plans);
        char err[512];
        assert_int_equal(sc_plan_scene(&s, 0, plans, err, sizeof err), 0);
        if (strcmp(plans[oi].stages, expected[k].stages) != 0)
            fail_msg("%s %s: plan '%s', expected '%s'", expected[k].scene, expected[k].object,
                     plans[oi].stages, expected[k].stages);
        free(plans);
        sc_scene_free(&s);
    }
}

/* Every omission is explained: each plan's explanation names the stages the full pipeline has
 * and the plan lacks, with the reasons the scene's state gives. Spot checks by hand. */
static void test_explanations(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail("local_vs_nonlocal.scene", &s);
    sc_objplan *plans = calloc(s.nobjects, sizeof *plans);
    char err[512];
    assert_int_equal(sc_plan_scene(&s, 0, plans, err, sizeof err), 0);
    int nl = sc_scene_find_object(&s, "nonlocal"), lo = sc_scene_find_object(&s, "local");
    assert_true(nl >= 0 && lo >= 0);
    assert_non_null(strstr(plans[nl].why, "eye-vector: non-local viewer"));
    assert_non_null(strstr(plans[nl].why, "transform-position: non-local viewer"));
    assert_non_null(strstr(plans[lo].why, "length cancels"));
    assert_non_null(strstr(plans[lo].why, "vertex-blend: VERTEXBLEND is DISABLE"));
    free(plans);
    sc_scene_free(&s);

    load_or_fail("teapot.scene", &s);
    plans = calloc(s.nobjects, sizeof *plans);
    assert_int_equal(sc_plan_scene(&s, 0, plans, err, sizeof err), 0);
    int sdk = sc_scene_find_object(&s, "teapot_sdk"), fx = sc_scene_find_object(&s, "teapot_fixed");
    assert_non_null(strstr(plans[sdk].why, "reads only the object-space normal"));
    assert_non_null(strstr(plans[sdk].why, "video memory read back by the SDK loop"));
    assert_true(plans[sdk].readback);
    assert_false(plans[fx].readback); /* system memory: nothing simulated */
    assert_int_equal(plans[fx].out_flags, 0);
    assert_non_null(strstr(plans[fx].why, "system memory: nothing to simulate"));
    free(plans);
    sc_scene_free(&s);

    load_or_fail("gl_sphere.scene", &s);
    plans = calloc(s.nobjects, sizeof *plans);
    assert_int_equal(sc_plan_scene(&s, 0, plans, err, sizeof err), 0);
    int el = sc_scene_find_object(&s, "gl_eye_linear"), sm = sc_scene_find_object(&s, "gl_sphere_map");
    assert_non_null(strstr(plans[el].why, "transform-normal: no coordinate reads the normal"));
    assert_non_null(strstr(plans[sm].why, "texture-matrix: the identity"));
    free(plans);
    sc_scene_free(&s);
}

/* Run object o of a built simulation at frame f through `general` or the minimal plan into
 * out[k][4] for each stage k (prefilled with the same pattern, so the legacy loop's untouched
 * lanes compare), with the runner's inputs (sc_object_inputs: the texcoord sets of PASSTHRU). */
static void run_one(const sc_sim *sim, uint32_t oi, uint32_t frame, int general, int isa,
                    float *out[SC_MAX_STAGES][4])
{
    const sc_scene *s = sim->scene;
    const sc_object *o = &s->objects[oi];
    const sc_mesh *m = &sim->meshes[o->mesh];
    tg_state st;
    sc_frame_state(s, o, frame, &st);
    st.tier = TG_TIER_EXACT;
    tg_plan *p;
    tg_status ts = general ? tg_plan_create_general(&st, &p) : tg_plan_create(&st, &p);
    if (ts != TG_OK)
        fail_msg("%s: plan: %s", o->name, tg_status_str(ts));
    if (isa >= 0 && tg_plan_set_isa(p, (tg_isa)isa) != TG_OK)
        fail_msg("%s: isa %d", o->name, isa);
    tg_soa_out so[SC_MAX_STAGES];
    memset(so, 0, sizeof so);
    for (uint32_t k = 0; k < o->nstages; k++) {
        for (int c = 0; c < 4; c++) {
            for (uint32_t i = 0; i < m->nverts; i++)
                out[k][c][i] = (float)(i % 7) * 0.125f - (float)c - 8.0f * (float)k;
            so[k].c[c] = out[k][c];
        }
        so[k].count = sc_stage_out_count(o, k);
    }
    tg_soa_in in;
    sc_object_inputs(o, m, &in);
    ts = tg_run_soa(p, &in, so, m->nverts);
    if (ts != TG_OK)
        fail_msg("%s: run: %s", o->name, tg_status_str(ts));
    tg_plan_destroy(p);
}

/* out[k][c] arrays of n floats for the object's stages (the rest NULL). */
static void alloc_out(float *out[SC_MAX_STAGES][4], uint32_t nstages, uint32_t n)
{
    memset(out, 0, SC_MAX_STAGES * sizeof *out);
    for (uint32_t k = 0; k < nstages; k++)
        for (int c = 0; c < 4; c++)
            out[k][c] = malloc(n * sizeof(float) + 4);
}

static void free_out(float *out[SC_MAX_STAGES][4])
{
    for (uint32_t k = 0; k < SC_MAX_STAGES; k++)
        for (int c = 0; c < 4; c++)
            free(out[k][c]);
}

static void test_planned_equals_general(void **state)
{
    (void)state;
    uint64_t compared = 0;
    for (size_t k = 0; k < sizeof bundled / sizeof bundled[0]; k++) {
        sc_scene s;
        load_or_fail(bundled[k], &s);
        sc_sim sim;
        char err[512];
        if (sc_sim_init(&sim, &s, -1, -1, err, sizeof err) != 0)
            fail_msg("%s", err);
        uint32_t frames[3] = {0, s.camera.frames / 2, s.camera.frames - 1};
        for (uint32_t oi = 0; oi < s.nobjects; oi++) {
            const sc_object *o = &s.objects[oi];
            const sc_mesh *m = &sim.meshes[o->mesh];
            float *a[SC_MAX_STAGES][4], *b[SC_MAX_STAGES][4];
            alloc_out(a, o->nstages, m->nverts);
            alloc_out(b, o->nstages, m->nverts);
            for (int fi = 0; fi < 3; fi++) {
                /* the minimal plan on the best ISA (fused kernels) against the general one
                 * on the scalar reference (every stage, another implementation) */
                run_one(&sim, oi, frames[fi], 0, -1, a);
                run_one(&sim, oi, frames[fi], 1, TG_ISA_SCALAR, b);
                for (uint32_t st = 0; st < o->nstages; st++) {
                    uint32_t cnt = sc_stage_out_count(o, st);
                    for (uint32_t c = 0; c < cnt; c++)
                        for (uint32_t i = 0; i < m->nverts; i++) {
                            if (memcmp(&a[st][c][i], &b[st][c][i], sizeof(float)) != 0)
                                fail_msg("%s %s frame %u: stage %u vertex %u component %u: "
                                         "planned %.9g, general %.9g",
                                         bundled[k], o->name, (unsigned)frames[fi], (unsigned)st,
                                         (unsigned)i, (unsigned)c, (double)a[st][c][i],
                                         (double)b[st][c][i]);
                            compared++;
                        }
                }
            }
            free_out(a);
            free_out(b);
        }
        sc_sim_free(&sim);
        sc_scene_free(&s);
    }
    printf("planned == general: %llu values compared bit for bit\n", (unsigned long long)compared);
    assert_true(compared > 100000);
}

/* Skipped frames: the teapot's objects are static and the camera orbits, so no frame is
 * skipped; with the camera held (frames 0 and 0 again) the second run is skipped, and its
 * output equals a fresh run. A dynamic object is never skipped. */
static void test_skip_unchanged(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail("teapot.scene", &s);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    for (uint32_t f = 0; f < 5; f++)
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
    int fx = sc_scene_find_object(&s, "teapot_fixed");
    assert_int_equal(sim.obj[fx].stats.runs, 5);
    assert_int_equal(sim.obj[fx].stats.skipped, 0);
    assert_int_equal(sc_sim_frame(&sim, 4, NULL, err, sizeof err), 0); /* the same state again */
    assert_int_equal(sim.obj[fx].stats.skipped, 1);
    const sc_mesh *m = &sim.meshes[s.objects[fx].mesh];
    float *fresh[SC_MAX_STAGES][4];
    alloc_out(fresh, 1, m->nverts);
    run_one(&sim, (uint32_t)fx, 4, 0, -1, fresh);
    for (int c = 0; c < 2; c++)
        assert_memory_equal(fresh[0][c], sim.obj[fx].out[0][c], m->nverts * sizeof(float));
    free_out(fresh);
    sc_sim_free(&sim);

    /* dynamic geometry: rerun even when nothing changed */
    s.objects[fx].geometry = SC_GEOMETRY_DYNAMIC;
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    assert_int_equal(sc_sim_frame(&sim, 3, NULL, err, sizeof err), 0);
    assert_int_equal(sc_sim_frame(&sim, 3, NULL, err, sizeof err), 0);
    assert_int_equal(sim.obj[fx].stats.runs, 2);
    assert_int_equal(sim.obj[fx].stats.skipped, 0);
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

/* The default scene's picture, as a run over its frames draws it (at the frame of the largest
 * difference): the SDK loop's panel and the fixed panel differ, and the diff panel marks some
 * front-facing triangles (the artifact) in heat colours: neither the panel's background nor
 * the grey of triangles whose coordinates are the same. */
static void test_teapot_picture(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail("teapot.scene", &s);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    const sc_picture *pic = &s.pictures[0];
    sc_image env;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_shot shots[SC_MAX_PICTURES];
    memset(shots, 0, sizeof shots);
    for (uint32_t f = 0; f < s.camera.frames; f++) {
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
        assert_int_equal(sc_shots_frame(shots, &sim, &env, s.camera.frames, err, sizeof err), 0);
    }
    sc_shots_finish(shots, &s);
    assert_int_equal(shots[0].state, SC_SHOT_DRAWN);
    const sc_image *img = &shots[0].img;
    assert_int_equal(img->w, (int)pic->width);
    assert_int_equal(img->h, (int)pic->height);
    sc_layout L;
    assert_int_equal(sc_picture_layout(&s, pic, img->w, img->h, &L), 0);
    /* heat-coloured pixels in the diff panel (the third) */
    int pw = L.pw;
    long heat = 0;
    for (int y = L.title_h; y < L.title_h + L.ph; y++)
        for (int x = 2 * pw; x < 3 * pw; x++) {
            const uint8_t *px = &img->rgb[3 * ((size_t)y * (size_t)img->w + (size_t)x)];
            int background = px[0] == 40 && px[1] == 40 && px[2] == 48;
            int same = px[0] == SC_DIFF_SAME_GREY && px[1] == SC_DIFF_SAME_GREY &&
                       px[2] == SC_DIFF_SAME_GREY;
            heat += !background && !same;
        }
    printf("teapot picture (frame %u): %ld heat-coloured (differing) pixels in the diff panel\n",
           (unsigned)shots[0].frame, heat);
    assert_true(heat > 50);
    /* and the two textured panels differ in pixels (the artifact is visible) */
    long differ = 0;
    for (int y = L.title_h; y < L.title_h + L.ph; y++)
        for (int x = 0; x < pw; x++)
            differ += memcmp(&img->rgb[3 * ((size_t)y * (size_t)img->w + (size_t)x)],
                             &img->rgb[3 * ((size_t)y * (size_t)img->w + (size_t)(x + pw))],
                             3) != 0;
    printf("teapot picture: %ld pixels differ between the SDK loop's and the fixed panel\n", differ);
    assert_true(differ > 50);
    sc_shots_free(shots, s.npictures);
    sc_image_free(&env);
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

/* tg_run_soa_profile: the same bits as tg_run_soa for every bundled object (it takes the
 * stage-by-stage path where tg_run_soa takes a fused kernel), one time per step, the steps
 * named load, the plan's stages in tg_plan_describe's order, store. */
static void test_profile_same_results(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof bundled / sizeof bundled[0]; k++) {
        sc_scene s;
        load_or_fail(bundled[k], &s);
        sc_sim sim;
        char err[512];
        assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
        for (uint32_t oi = 0; oi < s.nobjects; oi++) {
            const sc_object *o = &s.objects[oi];
            const sc_mesh *m = &sim.meshes[o->mesh];
            tg_state st;
            sc_frame_state(&s, o, 1, &st);
            tg_plan *p;
            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
            if (o->nstages > 1) {
                /* the library does not time several stages (texgen run says so) */
                tg_soa_in in;
                tg_soa_out out[SC_MAX_STAGES];
                sc_object_inputs(o, m, &in);
                sc_simobj_outputs(&sim.obj[oi], out);
                double ns[32] = {0};
                assert_int_equal(tg_run_soa_profile(p, &in, out, m->nverts, ns),
                                 TG_ERR_UNSUPPORTED);
                tg_plan_destroy(p);
                continue;
            }
            float *a[4], *b[4];
            for (int c = 0; c < 4; c++) {
                a[c] = calloc(m->nverts + 1, sizeof(float));
                b[c] = calloc(m->nverts + 1, sizeof(float));
            }
            tg_soa_in in;
            sc_object_inputs(o, m, &in);
            uint32_t cnt = sc_out_count(o);
            tg_soa_out oa = {.c = {a[0], a[1], a[2], a[3]}, .count = cnt};
            tg_soa_out ob = {.c = {b[0], b[1], b[2], b[3]}, .count = cnt};
            double ns[32] = {0};
            size_t steps = tg_plan_stage_count(p);
            assert_true(steps >= 3 && steps <= 32);
            assert_int_equal(tg_run_soa(p, &in, &oa, m->nverts), TG_OK);
            assert_int_equal(tg_run_soa_profile(p, &in, &ob, m->nverts, ns), TG_OK);
            for (uint32_t c = 0; c < cnt; c++)
                assert_memory_equal(a[c], b[c], m->nverts * sizeof(float));
            /* names: load, then describe's words, the last "store" */
            char names[512] = "";
            for (size_t i = 1; i < steps; i++) {
                strcat(names, tg_plan_stage_name(p, i));
                if (i + 1 < steps)
                    strcat(names, " ");
            }
            assert_string_equal(tg_plan_stage_name(p, 0), "load");
            assert_string_equal(names, tg_plan_describe(p));
            assert_string_equal(tg_plan_stage_name(p, steps), "");
            double total = 0.0;
            for (size_t i = 0; i < steps; i++)
                total += ns[i];
            assert_true(total > 0.0); /* the clock ran: some step got time */
            assert_int_equal(tg_run_soa_profile(p, &in, &ob, m->nverts, NULL), TG_ERR_NULL);
            for (int c = 0; c < 4; c++)
                free(a[c]), free(b[c]);
            tg_plan_destroy(p);
        }
        sc_sim_free(&sim);
        sc_scene_free(&s);
    }
}

/* two_stage.scene: "both" (two stages) against "base" and "reflection" (one stage each, the
 * same mesh, world and stage states): the plan split as sc_plan_print prints it, the runner's
 * inputs (set 0 the mesh's (u, v), no set 1: stage 1 is not PASSTHRU), and each of its output
 * sets equal to the one-stage object's output bit for bit at every frame run. */
static void test_two_stage_run(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail("two_stage.scene", &s);
    int bo = sc_scene_find_object(&s, "both"), ba = sc_scene_find_object(&s, "base"),
        re = sc_scene_find_object(&s, "reflection");
    assert_true(bo >= 0 && ba >= 0 && re >= 0);
    sc_objplan *plans = calloc(s.nobjects, sizeof *plans);
    char err[512];
    assert_int_equal(sc_plan_scene(&s, 0, plans, err, sizeof err), 0);
    const sc_objplan *p = &plans[bo];
    assert_int_equal(p->nstages, 2);
    assert_string_equal(p->shared, "transform-normal normalize");
    assert_string_equal(p->stage[0].stages, "passthru texture-matrix store");
    assert_string_equal(p->stage[1].stages, "camera-normal texture-matrix store");
    assert_int_equal(p->stage[0].out_count, 2);
    assert_int_equal(p->stage[1].out_count, 2);
    /* each stage's reasons are its own; the scene's decisions are common */
    assert_non_null(strstr(p->stage[0].why, "transform-normal: PASSTHRU reads only"));
    assert_null(strstr(p->stage[1].why, "PASSTHRU"));
    assert_null(strstr(p->stage[0].why, "frames:"));
    assert_non_null(strstr(p->common, "fused kernels: several stages run on the block path"));
    assert_non_null(strstr(p->common, "frames: static geometry"));
    /* a one-stage object: its stage 0 is the whole plan, no shared part */
    assert_int_equal(plans[ba].nstages, 1);
    assert_string_equal(plans[ba].shared, "");
    assert_string_equal(plans[ba].stage[0].stages, plans[ba].stages);
    free(plans);

    sc_sim sim;
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    const sc_mesh *m = &sim.meshes[s.objects[bo].mesh];
    tg_soa_in in;
    sc_object_inputs(&s.objects[bo], m, &in);
    assert_int_equal(in.texcoord_size[0], 2);
    assert_ptr_equal(in.texcoord[0][0], m->u);
    assert_ptr_equal(in.texcoord[0][1], m->v);
    assert_int_equal(in.texcoord_size[1], 0);
    assert_null(in.texcoord[1][0]);
    uint32_t frames[3] = {0, 20, s.camera.frames - 1};
    uint32_t f = 0;
    for (int fi = 0; fi < 3; fi++) {
        for (; f <= frames[fi]; f++)
            assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
        for (int c = 0; c < 2; c++) {
            assert_memory_equal(sim.obj[bo].out[0][c], sim.obj[ba].out[0][c],
                                m->nverts * sizeof(float));
            assert_memory_equal(sim.obj[bo].out[1][c], sim.obj[re].out[0][c],
                                m->nverts * sizeof(float));
        }
    }
    /* the scroll moved stage 0 between frames: at the last frame (39) u is 2 u_mesh +
     * fmod(0.005 * 39, 1) = 2 u_mesh + 0.195, to a float's rounding */
    for (uint32_t i = 0; i < m->nverts; i += 97)
        if (!(fabsf(sim.obj[bo].out[0][0][i] - (2.0f * m->u[i] + 0.195f)) <= 1e-5f))
            fail_msg("vertex %u: u %.9g, want %.9g", (unsigned)i,
                     (double)sim.obj[bo].out[0][0][i], (double)(2.0f * m->u[i] + 0.195f));
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_expected_plans),
        cmocka_unit_test(test_explanations),
        cmocka_unit_test(test_planned_equals_general),
        cmocka_unit_test(test_skip_unchanged),
        cmocka_unit_test(test_teapot_picture),
        cmocka_unit_test(test_profile_same_results),
        cmocka_unit_test(test_two_stage_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
