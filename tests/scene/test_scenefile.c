/* test_scenefile.c - scene files: the bundled scenes load (and every object's state makes a
 * texgen plan), a few teapot.scene fields against the file, the camera path, world and bone
 * matrices and the texture-matrix operations against hand-worked values, and every malformed
 * fixture in tests/scene/bad/ fails with exactly "<path>:<line>: ..." as its first line
 * ("# expect: LINE: REASON") says. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "scenefile.h"

#ifndef TG_SOURCE_ROOT
#error "TG_SOURCE_ROOT must be defined by the build"
#endif

#define SCENES TG_SOURCE_ROOT "/scenes/"
#define BAD TG_SOURCE_ROOT "/tests/scene/bad/"
#define PI 3.14159265358979323846

static const char *const bundled[] = {
    "teapot.scene",
    "normal_vs_reflection.scene",
    "local_vs_nonlocal.scene",
    "trim_atlas.scene",
    "skinned.scene",
    "gl_sphere.scene",
    "two_stage.scene",
};

static void load_ok(const char *name, sc_scene *s)
{
    char path[1024], err[1024];
    snprintf(path, sizeof path, "%s%s", SCENES, name);
    int rc = sc_scene_load(path, s, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    assert_string_equal(err, "");
}

static void near_(double got, double want, double tol, int line)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("line %d: got %.9g, want %.9g (tolerance %g)", line, got, want, tol);
}
/* floats are widened explicitly (-Wdouble-promotion) */
#define assert_near(got, want, tol) near_((double)(got), (double)(want), (tol), __LINE__)

/* p' = p * M for the point (x, y, z, 1) */
static void xform(const float m[16], double x, double y, double z, double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = x * (double)m[c] + y * (double)m[4 + c] + z * (double)m[8 + c] + (double)m[12 + c];
}

static void assert_point(const float m[16], double x, double y, double z, double ex, double ey,
                         double ez)
{
    double p[3];
    xform(m, x, y, z, p);
    assert_near(p[0], ex, 1e-5);
    assert_near(p[1], ey, 1e-5);
    assert_near(p[2], ez, 1e-5);
}

/* ------------------------------------------------------------------------------------------ */

static void test_bundled_load(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof bundled / sizeof bundled[0]; i++) {
        sc_scene s;
        load_ok(bundled[i], &s);
        assert_true(s.nmeshes >= 1);
        assert_true(s.nobjects >= 2);
        assert_true(s.npictures >= 1);
        /* every object's state is one texgen accepts */
        for (uint32_t k = 0; k < s.nobjects; k++) {
            tg_state st;
            tg_plan *plan = NULL;
            sc_object_state(&s.objects[k], NULL, &st);
            tg_status rc = tg_plan_create(&st, &plan);
            if (rc != TG_OK)
                fail_msg("%s: object %s: %s", bundled[i], s.objects[k].name, tg_status_str(rc));
            tg_plan_destroy(plan);
        }
        /* every picture frame inside the camera's frames, every diff on one mesh */
        for (uint32_t p = 0; p < s.npictures; p++) {
            assert_true(s.pictures[p].frame < s.camera.frames);
            for (uint32_t q = 0; q < s.pictures[p].npanels; q++) {
                const sc_panel *pn = &s.pictures[p].panels[q];
                if (pn->has_diff)
                    assert_int_equal(s.objects[pn->diff[0]].mesh, s.objects[pn->diff[1]].mesh);
            }
        }
        sc_scene_free(&s);
        assert_null(s.objects);
        assert_int_equal(s.nobjects, 0);
    }
}

/* Values read by hand from scenes/teapot.scene. */
static void test_teapot_fields(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("teapot.scene", &s);
    assert_string_equal(s.name, "teapot");
    assert_int_equal(s.tier, TG_TIER_EXACT);
    assert_int_equal(s.envmap_size, 256);
    assert_int_equal(s.camera.frames, 60);
    assert_int_equal(s.camera.path, SC_CAMERA_ORBIT);
    assert_true(s.camera.fov_y == 70.0f);
    assert_true(s.camera.znear == 0.5f && s.camera.zfar == 50.0f);
    assert_true(s.camera.radius == 8.0f);
    assert_true(s.camera.elevation == -10.0f && s.camera.elevation_end == -10.0f);
    assert_true(s.camera.azimuth_start == 0.0f && s.camera.azimuth_end == 30.0f);
    assert_true(s.camera.target[0] == 0.0f && s.camera.target[1] == 1.5f);

    assert_int_equal(s.nmeshes, 1);
    assert_string_equal(s.meshes[0].name, "teapot");
    assert_int_equal(s.meshes[0].kind, SC_MESH_TEAPOT);
    assert_int_equal(s.meshes[0].level, 8);

    assert_int_equal(s.nobjects, 2);
    int a = sc_scene_find_object(&s, "teapot_sdk"), b = sc_scene_find_object(&s, "teapot_fixed");
    assert_int_equal(a, 0);
    assert_int_equal(b, 1);
    assert_int_equal(sc_scene_find_object(&s, "teapot"), -1);
    const sc_object *o = &s.objects[a], *f = &s.objects[b];
    assert_int_equal(o->tg.api, TG_API_D3D);
    assert_int_equal(o->stage[0].tci, TG_TCI_LEGACY_SDK_SPHEREMAP);
    assert_int_equal(o->placement, SC_PLACEMENT_VIDEO);
    assert_int_equal(o->geometry, SC_GEOMETRY_STATIC);
    assert_int_equal(o->hidden, 0);
    assert_int_equal(o->stage[0].ttff, TG_TTFF_DISABLE);
    assert_int_equal(f->stage[0].tci, TG_TCI_SDK_SPHEREMAP);
    assert_int_equal(f->placement, SC_PLACEMENT_SYSTEM);
    assert_int_equal(f->hidden, 1);
    assert_int_equal(o->mesh, f->mesh);
    assert_int_equal(o->nrot, 1);
    assert_true(o->rot[0].v[1] == 1.0f && o->rot[0].v[3] == 20.0f);
    /* same transform: the same world matrix at every frame */
    for (uint32_t fr = 0; fr < 60; fr += 13) {
        float m1[16], m2[16];
        sc_scene_world(&s, o, fr, m1);
        sc_scene_world(&s, f, fr, m2);
        assert_memory_equal(m1, m2, sizeof m1);
    }

    assert_int_equal(s.npictures, 1);
    const sc_picture *p = &s.pictures[0];
    assert_string_equal(p->name, "sdk_vs_fixed");
    /* the frame of the largest artifact, panels of the default 512 x 512 */
    assert_int_equal(p->pick, SC_FRAME_LARGEST_DIFFERENCE);
    assert_int_equal(p->frame, 0);
    assert_int_equal(p->framing, SC_FRAMING_PANEL);
    assert_int_equal(p->width, 3 * 512);
    assert_int_equal(p->height, 512 + sc_picture_chrome_height(&s, p, p->width));
    assert_true(p->height >= 512 + 28 + 116); /* a title row and a legend strip at scale 2 */
    assert_true(p->caption[0] != 0);
    assert_true(p->panels[0].has_outline);
    assert_int_equal(p->panels[0].outline[0], a);
    assert_int_equal(p->panels[0].outline[1], b);
    assert_false(p->panels[1].has_outline);
    uint32_t pair[2];
    assert_int_equal(sc_picture_pair(p, pair), 0); /* measured in the outline panel */
    assert_int_equal(pair[0], a);
    assert_int_equal(pair[1], b);
    assert_int_equal(p->npanels, 3);
    assert_int_equal(p->panels[0].nobjects, 1);
    assert_int_equal(p->panels[0].objects[0], a);
    assert_int_equal(p->panels[1].objects[0], b);
    assert_int_equal(p->panels[2].nobjects, 0);
    assert_true(p->panels[2].has_diff);
    assert_int_equal(p->panels[2].diff[0], a);
    assert_int_equal(p->panels[2].diff[1], b);
    assert_string_equal(p->panels[0].title, "DirectX 7 SDK loop (z-check)");

    /* the teapot tumbles: 3 degrees a frame about x (174 at the picture's frame) */
    assert_true(s.objects[a].spin && s.objects[a].spin_degrees == 3.0f);
    assert_true(s.objects[a].spin_axis[0] == 1.0f && s.objects[a].spin_axis[1] == 0.0f);
    sc_scene_free(&s);
}

/* Orbit of teapot.scene: target (0, 1.5, 0), radius 8, elevation -10, azimuth 0 -> 30 over
 * frames 0..59; eye = target + r (cos el sin az, sin el, -cos el cos az), cos(-10) =
 * 0.98480775, sin(-10) = -0.17364818.
 * Frame 0: (0, 1.5 - 1.38918542, -7.87846202) = (0, 0.11081458, -7.87846202).
 * Frame 59: sin 30 = 0.5, cos 30 = 0.86602540: (3.93923101, 0.11081458, -6.82294826). */
static void test_camera_orbit(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("teapot.scene", &s);
    float eye[3], target[3], up[3];
    sc_scene_camera(&s, 0, eye, target, up);
    assert_near(eye[0], 0.0, 1e-5);
    assert_near(eye[1], 0.110814579, 1e-5);
    assert_near(eye[2], -7.878462024, 1e-5);
    assert_true(target[0] == 0.0f && target[1] == 1.5f && target[2] == 0.0f);
    assert_true(up[0] == 0.0f && up[1] == 1.0f && up[2] == 0.0f);
    sc_scene_camera(&s, 59, eye, target, up);
    assert_near(eye[0], 3.939231012, 1e-5);
    assert_near(eye[1], 0.110814579, 1e-5);
    assert_near(eye[2], -6.822948256, 1e-5);
    /* beyond the last frame: clamped */
    float e2[3];
    sc_scene_camera(&s, 1000, e2, target, up);
    assert_memory_equal(eye, e2, sizeof eye);
    /* the same from cos/sin in double, midway (frame 29.5 does not exist: use 30, t = 30/59) */
    double t = 30.0 / 59.0, az = 30.0 * t * PI / 180.0, el = -10.0 * PI / 180.0;
    sc_scene_camera(&s, 30, eye, target, up);
    assert_near(eye[0], 8.0 * cos(el) * sin(az), 1e-5);
    assert_near(eye[1], 1.5 + 8.0 * sin(el), 1e-5);
    assert_near(eye[2], -8.0 * cos(el) * cos(az), 1e-5);
    sc_scene_free(&s);
}

/* Keys of local_vs_nonlocal.scene: frame 0 eye (0, 2, -4), frame 30 (3, 1, -3), frame 59
 * (0, 3, -3.5), target the origin. Frame 15, midway: (1.5, 1.5, -3.5). Frame 45: t = 15/29,
 * (3 - 3t, 1 + 2t, -3 - 0.5t) = (1.44827586, 2.03448276, -3.25862069). */
static void test_camera_keys(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("local_vs_nonlocal.scene", &s);
    assert_int_equal(s.camera.path, SC_CAMERA_KEYS);
    assert_int_equal(s.camera.nkeys, 3);
    float eye[3], target[3], up[3];
    sc_scene_camera(&s, 15, eye, target, up);
    assert_near(eye[0], 1.5, 1e-6);
    assert_near(eye[1], 1.5, 1e-6);
    assert_near(eye[2], -3.5, 1e-6);
    assert_true(target[0] == 0.0f && target[1] == 0.0f && target[2] == 0.0f);
    assert_true(up[1] == 1.0f);
    sc_scene_camera(&s, 45, eye, target, up);
    assert_near(eye[0], 1.448275862, 1e-6);
    assert_near(eye[1], 2.034482759, 1e-6);
    assert_near(eye[2], -3.258620690, 1e-6);
    /* at the keys themselves, exactly */
    sc_scene_camera(&s, 30, eye, target, up);
    assert_true(eye[0] == 3.0f && eye[1] == 1.0f && eye[2] == -3.0f);
    sc_scene_camera(&s, 59, eye, target, up);
    assert_true(eye[0] == 0.0f && eye[1] == 3.0f && eye[2] == -3.5f);
    sc_scene_free(&s);
}

/* (u, v) through m as (u, v, 0, 1) (row 3 carries the 1) or (u, v, 1, 0) (row 2). */
static void apply_uv(const float m[16], int one_row, double u, double v, double *ou, double *ov)
{
    double in[4] = {u, v, one_row == 2 ? 1.0 : 0.0, one_row == 3 ? 1.0 : 0.0};
    double o[2] = {0.0, 0.0};
    for (int c = 0; c < 2; c++)
        for (int r = 0; r < 4; r++)
            o[c] += in[r] * (double)m[4 * r + c];
    *ou = o[0];
    *ov = o[1];
}

static void assert_uv(const float m[16], int one_row, double u, double v, double eu, double ev)
{
    double ou, ov;
    apply_uv(m, one_row, u, v, &ou, &ov);
    if (!(fabs(ou - eu) <= 1e-6 && fabs(ov - ev) <= 1e-6))
        fail_msg("(%g, %g) -> (%.9g, %.9g), want (%g, %g)", u, v, ou, ov, eu, ev);
}

static sc_texop trim(float f)
{
    sc_texop op;
    memset(&op, 0, sizeof op);
    op.kind = SC_TEXOP_TRIM;
    op.trim.factor = f;
    return op;
}

static sc_texop tile(uint32_t cols, uint32_t rows, uint32_t index)
{
    sc_texop op;
    memset(&op, 0, sizeof op);
    op.kind = SC_TEXOP_TILE;
    op.tile.cols = cols;
    op.tile.rows = rows;
    op.tile.index = index;
    return op;
}

/* trim 0.8: u' = 0.8 u + 0.1. tile 2x2 index 3 (column 1, row 1): u' = 0.5 u + 0.5. */
static void test_texmat_ops(void **state)
{
    (void)state;
    float m[16];
    sc_texop ops[2];

    ops[0] = trim(0.8f);
    sc_texmat_compose(ops, 1, m);
    assert_uv(m, 3, 0.0, 0.0, 0.1, 0.1);
    assert_uv(m, 3, 1.0, 1.0, 0.9, 0.9);
    assert_uv(m, 3, 0.5, 0.5, 0.5, 0.5);
    assert_near(m[12], 0.1, 1e-7); /* translation in _41/_42, nothing in _31/_32 */
    assert_near(m[13], 0.1, 1e-7);
    assert_true(m[8] == 0.0f && m[9] == 0.0f && m[15] == 1.0f);

    ops[0] = tile(2, 2, 3);
    sc_texmat_compose(ops, 1, m);
    assert_uv(m, 3, 0.0, 0.0, 0.5, 0.5);
    assert_uv(m, 3, 1.0, 1.0, 1.0, 1.0);
    assert_uv(m, 3, 0.5, 0.5, 0.75, 0.75);
    ops[0] = tile(2, 2, 1); /* column 1, row 0 */
    sc_texmat_compose(ops, 1, m);
    assert_uv(m, 3, 0.0, 0.0, 0.5, 0.0);
    assert_uv(m, 3, 1.0, 1.0, 1.0, 0.5);

    /* order: trim, then tile: (0,0) -> (0.1,0.1) -> (0.55,0.55); (1,1) -> (0.9,0.9) ->
     * (0.95,0.95); (0.5,0.5) -> (0.5,0.5) -> (0.75,0.75) */
    ops[0] = trim(0.8f);
    ops[1] = tile(2, 2, 3);
    sc_texmat_compose(ops, 2, m);
    assert_uv(m, 3, 0.0, 0.0, 0.55, 0.55);
    assert_uv(m, 3, 1.0, 1.0, 0.95, 0.95);
    assert_uv(m, 3, 0.5, 0.5, 0.75, 0.75);
    /* tile, then trim: (0,0) -> (0.5,0.5) -> (0.5,0.5); (1,1) -> (1,1) -> (0.9,0.9);
     * (0.5,0.5) -> (0.75,0.75) -> (0.7,0.7) */
    ops[0] = tile(2, 2, 3);
    ops[1] = trim(0.8f);
    sc_texmat_compose(ops, 2, m);
    assert_uv(m, 3, 0.0, 0.0, 0.5, 0.5);
    assert_uv(m, 3, 1.0, 1.0, 0.9, 0.9);
    assert_uv(m, 3, 0.5, 0.5, 0.7, 0.7);

    /* the same with the 1 in row 2 (D3D 2D texcoords): translation in _31/_32 */
    ops[0] = trim(0.8f);
    ops[1] = tile(2, 2, 3);
    sc_texmat_compose_ex(ops, 2, 2, NULL, m);
    assert_uv(m, 2, 0.0, 0.0, 0.55, 0.55);
    assert_uv(m, 2, 1.0, 1.0, 0.95, 0.95);
    assert_true(m[12] == 0.0f && m[13] == 0.0f);
    assert_near(m[8], 0.55, 1e-7);

    /* no operations: identity */
    sc_texmat_compose(ops, 0, m);
    for (int i = 0; i < 16; i++)
        assert_true(m[i] == ((i % 5 == 0) ? 1.0f : 0.0f));

    /* ellipse (2, 0.5) about the centre: u' = 2u - 0.5, v' = 0.5v + 0.25 */
    sc_texop e;
    memset(&e, 0, sizeof e);
    e.kind = SC_TEXOP_ELLIPSE;
    e.ellipse.sx = 2.0f;
    e.ellipse.sy = 0.5f;
    sc_texmat_compose(&e, 1, m);
    assert_uv(m, 3, 0.0, 0.0, -0.5, 0.25);
    assert_uv(m, 3, 0.5, 0.5, 0.5, 0.5);

    /* article: the same matrix as tg_article_texture_matrix */
    sc_texop ar;
    memset(&ar, 0, sizeof ar);
    ar.kind = SC_TEXOP_ARTICLE;
    ar.article.world_view = 1;
    ar.article.bias42 = 0.5f;
    float wv[16] = {0.0f, 1.0f, 0.0f, 0.0f, -1.0f, 0.0f, 0.0f, 0.0f,
                    0.0f, 0.0f, 1.0f, 0.0f, 3.0f,  4.0f, 5.0f, 1.0f};
    float want[16];
    tg_article_texture_matrix(wv, 0.5f, want);
    sc_texmat_compose_ex(&ar, 1, 3, wv, m);
    assert_memory_equal(m, want, sizeof m);
}

/* The texture operations of trim_atlas.scene reach the matrices with the row of the 1 that
 * the object's state implies. */
static void test_texmat_scene(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("trim_atlas.scene", &s);
    float m[16];
    const sc_object *o = &s.objects[sc_scene_find_object(&s, "trimmed")];
    assert_int_equal(o->stage[0].ntexops, 1);
    assert_int_equal(o->stage[0].texops[0].kind, SC_TEXOP_TRIM);
    assert_true(o->stage[0].texops[0].trim.factor == 0.8f);
    assert_int_equal(o->stage[0].ttff, TG_TTFF_COUNT2);
    assert_int_equal(o->stage[0].texmat_one_row, 2); /* D3D SPHEREMAP lh_mirror: (u, v, 1, 0) */
    sc_object_texmat(o, NULL, m);
    assert_uv(m, 2, 0.0, 0.0, 0.1, 0.1);
    assert_uv(m, 2, 1.0, 1.0, 0.9, 0.9);

    o = &s.objects[sc_scene_find_object(&s, "tile3")];
    assert_int_equal(o->tg.api, TG_API_GL);
    assert_int_equal(o->stage[0].texmat_one_row, 3); /* GL: (s, t, 0, 1) */
    assert_int_equal(o->stage[0].ntexops, 2);
    sc_object_texmat(o, NULL, m);
    /* trim 0.9 (u' = 0.9u + 0.05), then tile 3: (0,0) -> 0.525, (1,1) -> 0.975 */
    assert_uv(m, 3, 0.0, 0.0, 0.525, 0.525);
    assert_uv(m, 3, 1.0, 1.0, 0.975, 0.975);
    o = &s.objects[sc_scene_find_object(&s, "tile2")]; /* column 0, row 1 */
    sc_object_texmat(o, NULL, m);
    assert_uv(m, 2, 0.0, 0.0, 0.025, 0.525);
    sc_scene_free(&s);
}

/* World matrix: scale 1, rotate 90 degrees about z, translate (1, 2, 3). The rotation takes
 * (1,0,0) to (0,1,0) and (0,1,0) to (-1,0,0), so (1,0,0) -> (1,3,3), (0,1,0) -> (0,2,3).
 * With a spin of 10 degrees per frame about y, at frame 9 (90 degrees about y, which takes
 * (1,0,0) to (0,0,-1) and (0,0,1) to (1,0,0)): (1,0,0) -> z -> (0,1,0) -> y -> (0,1,0) ->
 * (1,3,3); (0,0,1) -> (0,0,1) -> (1,0,0) -> (2,2,3). */
/* Regression: a single rotate group followed by spin (the spin was dropped when rotate was one
 * group rather than a list). World at frame f: Ry(20) then Rx(3 f); the image of (0, 1, 0) at
 * frame 30 (Rx(90)) is (0, 0, 1) by hand. */
static void test_rotate_group_then_spin(void **state)
{
    (void)state;
    static const char text[] =
        "name = \"spin\";\n"
        "camera = { frames = 40; orbit = { target = [0.0, 0.0, 0.0]; radius = 5.0; }; };\n"
        "meshes = ( { name = \"s\"; kind = \"sphere\"; radius = 1.0; segments = 8; rings = 4; } );\n"
        "objects = ( { name = \"o\"; mesh = \"s\"; api = \"d3d\";\n"
        "  rotate = { axis = [0.0, 1.0, 0.0]; angle = 20.0; };\n"
        "  spin = { axis = [1.0, 0.0, 0.0]; degrees = 3.0; };\n"
        "  d3d = { tci = \"spheremap\"; }; } );\n";
    char path[] = "/tmp/test_spin_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *out = fdopen(fd, "w");
    assert_non_null(out);
    fputs(text, out);
    fclose(out);
    sc_scene s;
    char err[512];
    int rc = sc_scene_load(path, &s, err, sizeof err);
    unlink(path);
    if (rc != 0)
        fail_msg("%s", err);
    assert_int_equal(s.objects[0].nrot, 1);
    assert_true(s.objects[0].spin);
    float m[16];
    sc_scene_world(&s, &s.objects[0], 30, m);
    /* row 1 of the row-vector matrix is the image of (0, 1, 0): Ry leaves it, Rx(90) -> z */
    assert_true(fabs((double)m[4]) < 1e-6 && fabs((double)m[5]) < 1e-6);
    assert_true(fabs((double)m[6] - 1.0) < 1e-6);
    sc_scene_free(&s);
}

static void test_world(void **state)
{
    (void)state;
    sc_object o;
    memset(&o, 0, sizeof o);
    o.scale[0] = o.scale[1] = o.scale[2] = 1.0f;
    o.nrot = 1;
    o.rot[0].v[2] = 1.0f;
    o.rot[0].v[3] = 90.0f;
    o.translate[0] = 1.0f;
    o.translate[1] = 2.0f;
    o.translate[2] = 3.0f;
    float m[16];
    sc_scene_world(NULL, &o, 0, m);
    assert_point(m, 1.0, 0.0, 0.0, 1.0, 3.0, 3.0);
    assert_point(m, 0.0, 1.0, 0.0, 0.0, 2.0, 3.0);
    assert_point(m, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0);
    assert_true(m[15] == 1.0f && m[3] == 0.0f && m[7] == 0.0f && m[11] == 0.0f);

    o.spin = 1;
    o.spin_axis[1] = 1.0f;
    o.spin_degrees = 10.0f;
    sc_scene_world(NULL, &o, 9, m);
    assert_point(m, 1.0, 0.0, 0.0, 1.0, 3.0, 3.0);
    assert_point(m, 0.0, 0.0, 1.0, 2.0, 2.0, 3.0);
    sc_scene_world(NULL, &o, 0, m); /* frame 0: no spin yet */
    assert_point(m, 0.0, 0.0, 1.0, 1.0, 2.0, 4.0);

    /* scale 2 first, then euler x 90: (0,1,0) -> (0,2,0) -> (0,0,2), + translate */
    memset(&o, 0, sizeof o);
    o.scale[0] = o.scale[1] = o.scale[2] = 2.0f;
    o.nrot = 1;
    o.rot[0].euler = 1;
    o.rot[0].v[0] = 90.0f;
    o.translate[2] = 1.0f;
    sc_scene_world(NULL, &o, 0, m);
    assert_point(m, 0.0, 1.0, 0.0, 0.0, 0.0, 3.0);
}

/* Bones of skinned.scene (cylinder height 3, 4 bones, blend 3, amplitude 70, period 60): at
 * frame 15 the bend is 70 degrees, 70/3 per joint; joints at y = 0.75, 1.5, 2.25. */
static void test_bones(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("skinned.scene", &s);
    const sc_object *o = &s.objects[sc_scene_find_object(&s, "normalized")];
    assert_int_equal(o->tg.vertex_blend, 3);
    assert_true(o->tg.bend_amplitude == 70.0f);
    assert_int_equal(o->tg.bend_period, 60);
    assert_int_equal(s.meshes[o->mesh].bones, 4);
    float b[4][16];
    sc_scene_bones(&s, o, 0, b); /* sin 0 = 0: all identity */
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 16; i++)
            assert_near(b[k][i], (i % 5 == 0) ? 1.0 : 0.0, 1e-7);
    sc_scene_bones(&s, o, 15, b);
    for (int i = 0; i < 16; i++)
        assert_true(b[0][i] == ((i % 5 == 0) ? 1.0f : 0.0f));
    double th = 70.0 / 3.0 * PI / 180.0;
    /* bone 1 turns about joint 1 (0, 0.75, 0): that point stays, (0, 1.75, 0) goes to
     * (-sin th, 0.75 + cos th, 0) */
    assert_point(b[1], 0.0, 0.75, 0.0, 0.0, 0.75, 0.0);
    assert_point(b[1], 0.0, 1.75, 0.0, -sin(th), 0.75 + cos(th), 0.0);
    /* bone 3: the whole bend, 70 degrees, in its 3x3 part. The top of the axis (0, 3, 0) is
     * the base-to-joint-1 segment (0, 0.75) unturned plus three 0.75 segments turned by th,
     * 2 th, 3 th ((0, L) turned by a is (-L sin a, L cos a)). */
    assert_near(b[3][0], cos(70.0 * PI / 180.0), 1e-6);
    assert_near(b[3][1], sin(70.0 * PI / 180.0), 1e-6);
    assert_point(b[3], 0.0, 3.0, 0.0, -0.75 * (sin(th) + sin(2 * th) + sin(3 * th)),
                 0.75 + 0.75 * (cos(th) + cos(2 * th) + cos(3 * th)), 0.0);
    /* bone 2 = J2 * J1: (0, 1.5, 0) (joint 2) moves only by J1: (-0.75 sin th, 0.75 + 0.75 cos th)
     */
    assert_point(b[2], 0.0, 1.5, 0.0, -0.75 * sin(th), 0.75 + 0.75 * cos(th), 0.0);
    /* blend worlds = bone * world */
    float w[16], bw[4][16];
    sc_scene_world(&s, o, 15, w);
    sc_scene_blend_worlds(&s, o, 15, bw);
    assert_memory_equal(bw[0], w, sizeof w);
    sc_scene_free(&s);
}

/* ------------------------------------------------------------------------------------------ */

/* "# expect: LINE: REASON" on the first line of a fixture. */
static int read_expect(const char *path, unsigned *line, char *reason, size_t cap)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char buf[512];
    int ok = fgets(buf, sizeof buf, f) != NULL;
    fclose(f);
    if (!ok)
        return -1;
    int n = 0;
    if (sscanf(buf, "# expect: %u: %n", line, &n) != 1 || n == 0)
        return -1;
    snprintf(reason, cap, "%s", buf + n);
    reason[strcspn(reason, "\r\n")] = 0;
    return 0;
}

static int all_zero(const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        if (b[i])
            return 0;
    return 1;
}

static void expect_failure(const char *path, unsigned line, const char *reason)
{
    sc_scene *s = malloc(sizeof *s);
    assert_non_null(s);
    memset(s, 0xAB, sizeof *s);
    char err[1024];
    int rc = sc_scene_load(path, s, err, sizeof err);
    if (rc != -1)
        fail_msg("%s: loaded, expected an error at line %u (%s)", path, line, reason);
    char prefix[1100];
    snprintf(prefix, sizeof prefix, "%s:%u: ", path, line);
    if (strncmp(err, prefix, strlen(prefix)) != 0)
        fail_msg("%s: got \"%s\", want \"%s...\"", path, err, prefix);
    if (!strstr(err + strlen(prefix), reason))
        fail_msg("%s: got \"%s\", want the reason to contain \"%s\"", path, err, reason);
    if (!all_zero(s, sizeof *s))
        fail_msg("%s: *out is not zeroed after a failed load", path);
    sc_scene_free(s); /* safe on a zeroed scene */
    free(s);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void test_bad_fixtures(void **state)
{
    (void)state;
    DIR *d = opendir(BAD);
    assert_non_null(d);
    char *names[256];
    size_t n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t l = strlen(e->d_name);
        if (l > 6 && strcmp(e->d_name + l - 6, ".scene") == 0 && n < 256)
            names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_str);
    assert_true(n >= 15);
    for (size_t i = 0; i < n; i++) {
        char path[1024], reason[512];
        unsigned line;
        snprintf(path, sizeof path, "%s%s", BAD, names[i]);
        if (read_expect(path, &line, reason, sizeof reason))
            fail_msg("%s: first line must be \"# expect: LINE: REASON\"", path);
        expect_failure(path, line, reason);
        free(names[i]);
    }
    print_message("%zu malformed fixtures rejected at the expected line\n", n);
}

static void test_missing_file(void **state)
{
    (void)state;
    expect_failure(BAD "does_not_exist.scene", 0, "cannot read scene file");
    /* err may be NULL; a NULL path fails cleanly */
    sc_scene s;
    assert_int_equal(sc_scene_load(BAD "does_not_exist.scene", &s, NULL, 0), -1);
    assert_true(all_zero(&s, sizeof s));
    char err[64];
    assert_int_equal(sc_scene_load(NULL, &s, err, sizeof err), -1);
    assert_true(all_zero(&s, sizeof s));
    /* a short buffer truncates, still NUL-terminated */
    char tiny[8];
    assert_int_equal(sc_scene_load(BAD "syntax_error.scene", &s, tiny, sizeof tiny), -1);
    assert_int_equal(strlen(tiny), sizeof tiny - 1);
}

/* ------------------------------------------------------------------------------------------ */
/* Integer settings are read as written: libconfig 1.5 narrows literals without an L suffix to
 * 32 bits in its scanner (the fixtures in bad/ have the wrapped values in one file each); here
 * the cases that load, and one in an @include file. */

static char tmpdir[256];

static void make_tmpdir(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/test_scenefile.XXXXXX");
    assert_non_null(mkdtemp(tmpdir));
    assert_int_equal(chmod(tmpdir, 0755), 0); /* searchable by the unprivileged child below */
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(fputs(text, f) >= 0, 1);
    assert_int_equal(fclose(f), 0);
}

/* A small valid scene with camera settings cam spliced in. */
static void scene_with_camera(const char *path, const char *cam)
{
    char text[2048];
    snprintf(text, sizeof text,
             "name = \"n\";\n"
             "camera = {\n%s\n  orbit = { target = [0.0, 0.0, 0.0]; radius = 5.0; };\n};\n"
             "meshes = ( { name = \"m\"; kind = \"sphere\"; segments = 8; rings = 4; } );\n"
             "objects = ( { name = \"a\"; mesh = \"m\"; api = \"d3d\"; d3d = { tci = "
             "\"spheremap\"; }; } );\n",
             cam);
    write_file(path, text);
}

static void test_integers_as_written(void **state)
{
    (void)state;
    make_tmpdir();
    char path[512], inc[512], err[1024];
    snprintf(path, sizeof path, "%s/s.scene", tmpdir);
    /* in range as written, in any spelling libconfig keeps; big numbers in comments and strings
     * are no literals */
    static const char *const ok60[] = {
        "  frames = 60L;",
        "  frames = 60LL;",
        "  frames = 0x3C;",
        "  frames = 60; # 4000000000 in a comment",
        "  /* 4294967356 */ frames = // 4294967356\n 60;",
        "  frames = 60; fov_y = 45; near = 1; far = 1000000;",
    };
    for (size_t i = 0; i < sizeof ok60 / sizeof ok60[0]; i++) {
        scene_with_camera(path, ok60[i]);
        sc_scene s;
        int rc = sc_scene_load(path, &s, err, sizeof err);
        if (rc != 0)
            fail_msg("'%s': %s", ok60[i], err);
        assert_int_equal(s.camera.frames, 60);
        sc_scene_free(&s);
    }
    /* a string holding a big number is no literal either */
    write_file(path, "name = \"n\"; description = \"4000000000\";\n"
                     "camera = { frames = 60; orbit = { radius = 5.0; }; };\n"
                     "meshes = ( { name = \"m\"; kind = \"sphere\"; } );\n"
                     "objects = ( { name = \"a\"; mesh = \"m\"; api = \"gl\"; } );\n");
    sc_scene s;
    assert_int_equal(sc_scene_load(path, &s, err, sizeof err), 0);
    assert_string_equal(s.description, "4000000000");
    sc_scene_free(&s);

    /* each wrapped literal as written, the negative one and one beyond 64 bits included */
    static const struct {
        const char *cam;
        unsigned line;
        const char *reason;
    } bad[] = {
        {"  frames = -4294967236;", 3, "frames = -4294967236 is out of range [1, 100000]"},
        {"  frames = +4294967356;", 3, "frames = +4294967356 is out of range [1, 100000]"},
        {"  frames = 0xFFFFFFFF;", 3, "frames = 0xFFFFFFFF is out of range [1, 100000]"},
        {"  frames = 0x800000000000003CL;", 3,
         "frames = 0x800000000000003CL is out of range [1, 100000]"},
        {"  frames = 123456789012345678901234567890;", 3,
         "frames = 123456789012345678901234567890 is out of range [1, 100000]"},
        {"  frames = 60; near = 4294967297;", 3, "near = 4294967297 is out of range (0, 1e+06]"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        scene_with_camera(path, bad[i].cam);
        expect_failure(path, bad[i].line, bad[i].reason);
    }

    /* in an @include file (named as written in the directive, its own line numbers) */
    snprintf(inc, sizeof inc, "%s/cam.cfg", tmpdir);
    write_file(inc, "# camera\ncamera = { frames = 60; orbit = { radius =\n  4294967301; }; };\n");
    write_file(path, "name = \"n\";\n@include \"cam.cfg\"\n"
                     "meshes = ( { name = \"m\"; kind = \"sphere\"; } );\n"
                     "objects = ( { name = \"a\"; mesh = \"m\"; api = \"gl\"; } );\n");
    assert_int_equal(sc_scene_load(path, &s, err, sizeof err), -1);
    assert_string_equal(err, "cam.cfg:2: radius = 4294967301 is out of range (0, 1e+06]");
    assert_int_equal(unlink(inc), 0);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(rmdir(tmpdir), 0);
}

/* A scene path that cannot be read: "PATH:0: cannot read scene file: " and errno's text. */
static void expect_unreadable(const char *path, int e)
{
    char want[1200];
    snprintf(want, sizeof want, "%s:0: cannot read scene file: %s", path, strerror(e));
    sc_scene s;
    char err[1200];
    assert_int_equal(sc_scene_load(path, &s, err, sizeof err), -1);
    if (strcmp(err, want) != 0)
        fail_msg("got \"%s\", want \"%s\"", err, want);
    assert_true(all_zero(&s, sizeof s));
}

static void test_unreadable_paths(void **state)
{
    (void)state;
    make_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/none.scene", tmpdir);
    expect_unreadable(path, ENOENT);
    expect_unreadable(tmpdir, EISDIR);
    snprintf(path, sizeof path, "%s/", tmpdir);
    expect_unreadable(path, EISDIR);
    char file[512];
    snprintf(file, sizeof file, "%s/f.scene", tmpdir);
    write_file(file, "name = \"x\";\n");
    snprintf(path, sizeof path, "%s/f.scene/x.scene", tmpdir);
    expect_unreadable(path, ENOTDIR);
    /* no read permission: as root (which reads anything) in a child that drops to nobody */
    assert_int_equal(chmod(file, 0), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0))
            _exit(77); /* a root that cannot drop its privileges (a user namespace) */
        char want[1200], err[1200];
        snprintf(want, sizeof want, "%s:0: cannot read scene file: %s", file, strerror(EACCES));
        sc_scene s;
        int rc = sc_scene_load(file, &s, err, sizeof err);
        if (rc != -1 || strcmp(err, want) != 0) {
            fprintf(stderr, "got %d \"%s\", want \"%s\"\n", rc, err, want);
            _exit(1);
        }
        _exit(0);
    }
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    if (WEXITSTATUS(st) == 77)
        print_message("EACCES not checked: root, and setuid(65534) fails here\n");
    else
        assert_int_equal(WEXITSTATUS(st), 0);
    assert_int_equal(unlink(file), 0);
    assert_int_equal(rmdir(tmpdir), 0);
}

static void test_free_zeroed(void **state)
{
    (void)state;
    sc_scene s;
    memset(&s, 0, sizeof s);
    sc_scene_free(&s);
    sc_scene_free(&s);
    sc_scene_free(NULL);
    assert_true(all_zero(&s, sizeof s));
    /* a loaded scene freed twice */
    load_ok("gl_sphere.scene", &s);
    sc_scene_free(&s);
    sc_scene_free(&s);
    assert_true(all_zero(&s, sizeof s));
}

/* ------------------------------------------------------------------------------------------ */
/* Texture stages. */

/* Values read by hand from scenes/two_stage.scene: object "both" has two stages, and its state
 * at frame 20 is each stage's. */
static void test_two_stage_fields(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("two_stage.scene", &s);
    int bi = sc_scene_find_object(&s, "both"), ri = sc_scene_find_object(&s, "reflection");
    assert_true(bi >= 0 && ri >= 0);
    const sc_object *o = &s.objects[bi];
    assert_int_equal(o->nstages, 2);
    assert_true(o->has_stages);
    assert_int_equal(o->tg.api, TG_API_D3D);
    assert_int_equal(o->tg.normalize_normals, 1);
    /* stage 0: passthru uv, ttff 2, checker, matrix (u doubled) then scroll du = 0.005 */
    const sc_stage *a = &o->stage[0], *b = &o->stage[1];
    assert_int_equal(a->tci, TG_TCI_PASSTHRU);
    assert_int_equal(a->passthru, SC_PASSTHRU_UV);
    assert_int_equal(a->ttff, TG_TTFF_COUNT2);
    assert_int_equal(a->image, SC_IMAGE_CHECKER);
    assert_int_equal(a->ntexops, 2);
    assert_int_equal(a->texops[0].kind, SC_TEXOP_MATRIX);
    assert_true(a->texops[0].matrix.m[0] == 2.0f && a->texops[0].matrix.m[5] == 1.0f);
    assert_int_equal(a->texops[1].kind, SC_TEXOP_SCROLL);
    assert_true(a->texops[1].scroll.du == 0.005f && a->texops[1].scroll.dv == 0.0f);
    assert_int_equal(a->texmat_one_row, 2); /* a 2D passthru texcoord: (u, v, 1, 0) */
    /* stage 1: cameraspacenormal, ttff 2, the sphere map, article with an identity matrix */
    assert_int_equal(b->tci, TG_TCI_CAMERASPACENORMAL);
    assert_int_equal(b->ttff, TG_TTFF_COUNT2);
    assert_int_equal(b->image, SC_IMAGE_ENVMAP);
    assert_int_equal(b->ntexops, 1);
    assert_int_equal(b->texops[0].kind, SC_TEXOP_ARTICLE);
    assert_int_equal(b->texops[0].article.world_view, 0);
    for (int k = 0; k < 16; k++)
        assert_true(b->texops[0].article.local_to_eye[k] == ((k % 5 == 0) ? 1.0f : 0.0f));
    assert_true(b->texops[0].article.bias42 == 0.5f);
    assert_int_equal(b->texmat_one_row, 3); /* (N, 1) */

    /* the state at frame 20: stage k reads set k; stage 0's matrix maps (u, v, 1, 0) to
     * (2u + fmod(0.005 * 20, 1), v) = (2u + 0.1, v): (0.25, 0.5) -> (0.6, 0.5), the
     * translation in _31 (m[8]); stage 1's is the article's with L = I: u = 0.5 nx + 0.5,
     * v = -0.5 ny + 0.5 */
    tg_state st;
    sc_object_state_at(o, NULL, 20, &st);
    assert_int_equal(st.stage_count, 2);
    assert_int_equal(st.stage[0].texcoord_index, TG_TCI_PASSTHRU | 0u);
    assert_int_equal(st.stage[1].texcoord_index, TG_TCI_CAMERASPACENORMAL | 1u);
    assert_int_equal(st.stage[0].ttff, TG_TTFF_COUNT2);
    assert_int_equal(st.stage[1].ttff, TG_TTFF_COUNT2);
    assert_uv(st.stage[0].texture, 2, 0.25, 0.5, 0.6, 0.5);
    assert_near(st.stage[0].texture[8], 0.1, 1e-7);
    assert_true(st.stage[0].texture[12] == 0.0f && st.stage[0].texture[13] == 0.0f);
    const float *m1 = st.stage[1].texture;
    assert_true(m1[0] == 0.5f && m1[5] == -0.5f && m1[12] == 0.5f && m1[13] == 0.5f);
    assert_true(m1[4] == 0.0f && m1[1] == 0.0f);
    /* at frame 0 the scroll is the identity */
    sc_object_state_at(o, NULL, 0, &st);
    assert_uv(st.stage[0].texture, 2, 0.25, 0.5, 0.5, 0.5);
    /* the one-stage objects: a state of one stage */
    sc_object_state(&s.objects[ri], NULL, &st);
    assert_int_equal(st.stage_count, 1);
    assert_int_equal(st.stage[0].texcoord_index, TG_TCI_CAMERASPACENORMAL);
    sc_scene_free(&s);
}

/* scroll: the translation (fmod(du f, 1), fmod(dv f, 1)) in the chosen row; -0.25 a frame at
 * frame 3 is -0.75 (fmod keeps the sign), 0.3 at frame 5 is 1.5 -> 0.5. */
static void test_texmat_scroll(void **state)
{
    (void)state;
    sc_texop op;
    memset(&op, 0, sizeof op);
    op.kind = SC_TEXOP_SCROLL;
    op.scroll.du = 0.3f;
    op.scroll.dv = -0.25f;
    float m[16];
    sc_texmat_compose_at(&op, 1, 3, NULL, 5, m);
    /* 0.3f is 0.30000001192..., times 5: 1.50000006 -> 0.50000006 */
    assert_near(m[12], 0.5, 1e-6);
    assert_near(m[13], fmod(-1.25, 1.0), 1e-6); /* -0.25 */
    assert_true(m[0] == 1.0f && m[5] == 1.0f && m[8] == 0.0f && m[9] == 0.0f);
    sc_texmat_compose_at(&op, 1, 2, NULL, 3, m);
    assert_near(m[8], 0.9, 1e-6);   /* 0.3 * 3 */
    assert_near(m[9], -0.75, 1e-6); /* -0.25 * 3 */
    assert_true(m[12] == 0.0f && m[13] == 0.0f);
    /* frame 0, and sc_texmat_compose / _ex: the identity */
    sc_texmat_compose(&op, 1, m);
    for (int k = 0; k < 16; k++)
        assert_true(m[k] == ((k % 5 == 0) ? 1.0f : 0.0f));
}

/* A file of three objects: a D3D object of three stages, a GL object of two units, and the
 * same one-stage object written both ways. */
static const char stages_scene[] =
    "name = \"st\";\n"
    "camera = { frames = 10; orbit = { target = [0.0, 0.0, 0.0]; radius = 5.0; }; };\n"
    "meshes = ( { name = \"m\"; kind = \"sphere\"; segments = 8; rings = 4; } );\n"
    "objects = (\n"
    "  { name = \"d\"; mesh = \"m\"; api = \"d3d\";\n"
    "    d3d = { local_viewer = false; normalize_normals = true; };\n"
    "    policies = { spheremap = \"gl_verbatim\"; };\n"
    "    stages = (\n"
    "      { tci = \"passthru\"; passthru_source = \"normal\"; ttff = 2;\n"
    "        texture = ( \"article\" ); },\n"
    "      { tci = \"spheremap\"; ttff = 3; projected = true; image = \"checker\"; },\n"
    "      { tci = \"legacy_sdk_spheremap\"; }\n"
    "    ); },\n"
    "  { name = \"g\"; mesh = \"m\"; api = \"gl\"; gl = { normalize = true; };\n"
    "    stages = (\n"
    "      { s = \"sphere_map\"; t = \"sphere_map\"; },\n"
    "      { s = \"eye_linear\"; q = \"eye_linear\";\n"
    "        planes = { s = [0.5, 0.0, 0.0, 0.25]; q = [0.0, 0.0, 0.0, 1.0]; };\n"
    "        texture = ( { op = \"trim\"; factor = 0.5; } ); image = \"checker\"; }\n"
    "    ); },\n"
    "  { name = \"old\"; mesh = \"m\"; api = \"d3d\";\n"
    "    d3d = { tci = \"spheremap\"; ttff = 2; normalize_normals = true; };\n"
    "    texture = ( { op = \"trim\"; factor = 0.8; } ); },\n"
    "  { name = \"new\"; mesh = \"m\"; api = \"d3d\"; d3d = { normalize_normals = true; };\n"
    "    stages = ( { tci = \"spheremap\"; ttff = 2;\n"
    "                 texture = ( { op = \"trim\"; factor = 0.8; } ); } ); }\n"
    ");\n";

static void test_stages_list(void **state)
{
    (void)state;
    char path[] = "/tmp/test_scenefile_stages_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    write_file(path, stages_scene);
    sc_scene s;
    char err[1024];
    int rc = sc_scene_load(path, &s, err, sizeof err);
    unlink(path);
    if (rc != 0)
        fail_msg("%s", err);
    assert_int_equal(s.nobjects, 4);

    /* D3D, three stages (lines 9, 11, 12 of the text) */
    const sc_object *d = &s.objects[0];
    assert_int_equal(d->nstages, 3);
    assert_int_equal(d->tg.local_viewer, 0);
    assert_int_equal(d->tg.normalize_normals, 1);
    assert_int_equal(d->stage[0].line, 9);
    assert_int_equal(d->stage[1].line, 11);
    assert_int_equal(d->stage[2].line, 12);
    assert_int_equal(d->stage[0].tci, TG_TCI_PASSTHRU);
    assert_int_equal(d->stage[0].passthru, SC_PASSTHRU_NORMAL);
    assert_int_equal(d->stage[0].texops[0].kind, SC_TEXOP_ARTICLE);
    assert_int_equal(d->stage[0].texops[0].article.world_view, 1);
    assert_int_equal(d->stage[0].texmat_one_row, 3); /* (nx, ny, nz, 1) */
    assert_int_equal(d->stage[0].image, SC_IMAGE_ENVMAP);
    assert_int_equal(d->stage[1].tci, TG_TCI_SPHEREMAP);
    assert_int_equal(d->stage[1].ttff, TG_TTFF_COUNT3 | TG_TTFF_PROJECTED);
    assert_int_equal(d->stage[1].image, SC_IMAGE_CHECKER);
    assert_int_equal(d->stage[1].texmat_one_row, 3); /* gl_verbatim: (u, v, 0, 1) */
    assert_int_equal(d->stage[2].tci, TG_TCI_LEGACY_SDK_SPHEREMAP);
    assert_int_equal(d->stage[2].ttff, TG_TTFF_DISABLE);
    tg_state st;
    sc_object_state(d, NULL, &st);
    assert_int_equal(st.stage_count, 3);
    assert_int_equal(st.stage[0].texcoord_index, TG_TCI_PASSTHRU | 0u);
    assert_int_equal(st.stage[1].texcoord_index, TG_TCI_SPHEREMAP | 1u);
    assert_int_equal(st.stage[2].texcoord_index, TG_TCI_LEGACY_SDK_SPHEREMAP | 2u);
    assert_int_equal(st.stage[1].ttff, TG_TTFF_COUNT3 | TG_TTFF_PROJECTED);
    assert_int_equal(st.spheremap, TG_SPHEREMAP_GL_VERBATIM);
    /* the article's matrix with L = I (no world-view given): _11 = 0.5, _22 = -0.5 */
    assert_true(st.stage[0].texture[0] == 0.5f && st.stage[0].texture[5] == -0.5f);
    tg_plan *plan = NULL;
    assert_int_equal(tg_plan_create(&st, &plan), TG_OK);
    assert_int_equal(tg_plan_output_count(plan), 3);
    tg_plan_destroy(plan);

    /* GL, two units: unit 1's planes go to its eye planes, its matrix is the trim's */
    const sc_object *g = &s.objects[1];
    assert_int_equal(g->nstages, 2);
    assert_int_equal(g->tg.gl_normalize, 1);
    assert_int_equal(g->stage[0].gl_texgen[0], TG_GL_SPHERE_MAP);
    assert_int_equal(g->stage[0].gl_texgen[2], TG_GL_NONE);
    assert_int_equal(g->stage[1].gl_texgen[0], TG_GL_EYE_LINEAR);
    assert_int_equal(g->stage[1].gl_texgen[1], TG_GL_NONE);
    assert_int_equal(g->stage[1].gl_texgen[3], TG_GL_EYE_LINEAR);
    sc_object_state(g, NULL, &st);
    assert_int_equal(st.stage_count, 2);
    assert_true(st.stage[1].eye_plane[0][0] == 0.5f && st.stage[1].eye_plane[0][3] == 0.25f);
    assert_true(st.stage[1].eye_plane[3][3] == 1.0f);
    assert_true(st.stage[0].eye_plane[0][0] == 1.0f); /* unit 0 keeps GL's initial planes */
    /* trim 0.5 with (s, t, 0, 1): s' = 0.5 s + 0.25 */
    assert_uv(st.stage[1].texture, 3, 0.0, 1.0, 0.25, 0.75);
    assert_uv(st.stage[0].texture, 3, 0.3, 0.7, 0.3, 0.7); /* identity */
    assert_int_equal(tg_plan_create(&st, &plan), TG_OK);
    assert_int_equal(tg_plan_output_count(plan), 2);
    tg_plan_destroy(plan);

    /* one stage written either way: the same state, bit for bit */
    const sc_object *o = &s.objects[2], *n = &s.objects[3];
    assert_false(o->has_stages);
    assert_true(n->has_stages);
    assert_int_equal(o->nstages, 1);
    assert_int_equal(n->nstages, 1);
    tg_state a, b;
    memset(&a, 0x5A, sizeof a);
    memset(&b, 0xA5, sizeof b);
    sc_object_state_at(o, NULL, 7, &a);
    sc_object_state_at(n, NULL, 7, &b);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(o->stage[0].texmat_one_row, n->stage[0].texmat_one_row);
    assert_int_equal(o->stage[0].line, o->line); /* no stage group: the object's line */
    sc_scene_free(&s);
}

/* Defaults fill what a file leaves out, and names map both ways. */
static void test_defaults_and_names(void **state)
{
    (void)state;
    sc_scene s;
    load_ok("gl_sphere.scene", &s);
    const sc_object *o = &s.objects[sc_scene_find_object(&s, "gl_eye_linear")];
    assert_int_equal(o->tg.api, TG_API_GL);
    assert_int_equal(o->stage[0].gl_texgen[0], TG_GL_EYE_LINEAR);
    assert_int_equal(o->stage[0].gl_texgen[2], TG_GL_NONE);
    assert_true(o->stage[0].plane[0][0] == 0.15f && o->stage[0].plane[0][3] == 0.5f);
    assert_int_equal(o->tg.singular, TG_SINGULAR_IDENTITY);
    assert_int_equal(o->tg.tier, TG_TIER_EXACT);
    assert_int_equal(o->placement, SC_PLACEMENT_SYSTEM);
    assert_true(o->scale[0] == 1.0f && o->scale[1] == 1.0f && o->scale[2] == 1.0f);
    tg_state st;
    sc_object_state(o, NULL, &st);
    assert_true(st.stage[0].eye_plane[1][1] == 0.15f && st.stage[0].eye_plane[1][3] == 0.5f);
    o = &s.objects[sc_scene_find_object(&s, "gl_reflection_map")];
    assert_int_equal(o->stage[0].gl_texgen[2], TG_GL_REFLECTION_MAP);
    assert_int_equal(o->stage[0].ntexops, 1);
    assert_int_equal(o->stage[0].texops[0].kind, SC_TEXOP_MATRIX);
    assert_true(o->stage[0].texops[0].matrix.m[12] == 0.5f);
    assert_string_equal(s.meshes[0].name, "teapot");
    assert_string_equal(sc_tci_name(TG_TCI_LEGACY_SDK_SPHEREMAP), "legacy_sdk_spheremap");
    assert_string_equal(sc_gl_mode_name(TG_GL_SPHERE_MAP), "sphere_map");
    assert_string_equal(sc_mesh_kind_name(SC_MESH_CYLINDER), "cylinder");
    assert_string_equal(sc_texop_name(SC_TEXOP_TILE), "tile");
    assert_string_equal(sc_texop_name(SC_TEXOP_SCROLL), "scroll");
    assert_string_equal(sc_image_name(SC_IMAGE_CHECKER), "checker");
    assert_string_equal(sc_image_name(SC_IMAGE_ENVMAP), "envmap");
    assert_string_equal(sc_tci_name(12345), "?");
    sc_scene_free(&s);
}

/* The complete example of docs/scene-format.md (the first ``` block after "## A complete
 * example") loads, so the documentation cannot drift from the parser. */
static void test_doc_example(void **state)
{
    (void)state;
    FILE *f = fopen(TG_SOURCE_ROOT "/docs/scene-format.md", "r");
    assert_non_null(f);
    static char doc[1 << 17];
    size_t n = fread(doc, 1, sizeof doc - 1, f);
    fclose(f);
    doc[n] = 0;
    char *sec = strstr(doc, "## A complete example");
    assert_non_null(sec);
    char *start = strstr(sec, "```\n");
    assert_non_null(start);
    start += 4;
    char *end = strstr(start, "```\n");
    assert_non_null(end);
    char path[] = "/tmp/test_scenefile_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *out = fdopen(fd, "w");
    assert_non_null(out);
    fwrite(start, 1, (size_t)(end - start), out);
    fclose(out);
    sc_scene s;
    char err[1024];
    int rc = sc_scene_load(path, &s, err, sizeof err);
    unlink(path);
    if (rc != 0)
        fail_msg("docs/scene-format.md example: %s", err);
    assert_int_equal(s.nobjects, 4);
    assert_int_equal(s.objects[0].stage[0].tci, TG_TCI_LEGACY_SDK_SPHEREMAP);
    assert_int_equal(s.objects[3].nstages, 2);
    assert_int_equal(s.objects[3].stage[1].tci, TG_TCI_CAMERASPACENORMAL);
    assert_int_equal(s.objects[3].stage[0].texops[0].kind, SC_TEXOP_SCROLL);
    assert_int_equal(s.objects[1].tg.vertex_blend, 2);
    assert_int_equal(s.objects[2].stage[0].gl_texgen[3], TG_GL_EYE_LINEAR);
    assert_int_equal(s.objects[2].stage[0].ntexops, 3);
    for (uint32_t k = 0; k < s.nobjects; k++) {
        tg_state st;
        tg_plan *plan = NULL;
        sc_object_state(&s.objects[k], NULL, &st);
        assert_int_equal(tg_plan_create(&st, &plan), TG_OK);
        tg_plan_destroy(plan);
    }
    sc_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bundled_load), cmocka_unit_test(test_teapot_fields),
        cmocka_unit_test(test_camera_orbit), cmocka_unit_test(test_camera_keys),
        cmocka_unit_test(test_texmat_ops),   cmocka_unit_test(test_texmat_scene),
        cmocka_unit_test(test_world),
        cmocka_unit_test(test_rotate_group_then_spin),        cmocka_unit_test(test_bones),
        cmocka_unit_test(test_bad_fixtures), cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_free_zeroed),  cmocka_unit_test(test_defaults_and_names),
        cmocka_unit_test(test_doc_example),  cmocka_unit_test(test_integers_as_written),
        cmocka_unit_test(test_unreadable_paths),
        cmocka_unit_test(test_two_stage_fields), cmocka_unit_test(test_texmat_scroll),
        cmocka_unit_test(test_stages_list),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
