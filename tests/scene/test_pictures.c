/* test_pictures.c - pictures of the scene layer (pictures.c) against hand-worked or
 * independently measured expectations:
 *  - trim_atlas.scene's 2x2 atlas panel: every sphere, in its own quadrant of the panel, shows
 *    its own tile. Drawn on a uniform grey sphere map (200, 200, 200), tile i of the atlas is
 *    that grey times tint i (white, red (1, 0.6, 0.6), green (0.6, 1, 0.6), blue (0.6, 0.6, 1):
 *    make_atlas), so every pixel of the sphere of tile i is exactly 200 * tint i, and the
 *    spheres sit as the tiles do (tile0 top left, tile1 top right, tile2 bottom left, tile3,
 *    the GL one, bottom right);
 *  - the diff panels' heat scale: sc_heat_color at its stops and between them (values worked
 *    out from the stops of scene.h), and a diff panel whose two objects' coordinates are 2
 *    texels apart at every vertex draws the 2-texel colour and nothing else;
 *  - every bundled picture: panels at least 512 pixels tall (measured as the run of the panel
 *    background's rows down the panel's edge), and in every panel the drawn objects' pixels
 *    (everything that is not the background) have a bounding box that fills 0.75 to 0.9 of the
 *    panel's width or height (SC_FIT = 0.85 of the projected vertices' bounds) and is centred
 *    to within 4% of the panel; the teapot drawn in the scene camera's own framing fails that
 *    (it sat in the panel's bottom third);
 *  - largest_difference: the frame sc_shots_frame picks is the one where the diff panel, drawn
 *    at each frame in turn, has the most heat-coloured pixels (a brute force over the frames,
 *    counted in the picture), and its measure is that count;
 *  - outlines: the pixels that the outline changes in the SDK loop's panel are exactly the
 *    heat-coloured pixels of the diff panel (the same object and framing) that have a pixel
 *    not heat-coloured within `scale` pixels; with the two objects' coordinates made equal,
 *    no outline is drawn;
 *  - the legend strip and the caption: the sphere map's thumbnail shows the +z marker (green,
 *    envmap.h) at its centre and the zenith marker (white) above it, the legend's swatches
 *    are there, and every caption line holds text; a picture of SC_MAX_PANELS outline panels
 *    with the longest scene caption lays out and draws every line of its caption;
 *  - D3D SPHEREMAP objects read upright: on trim_atlas.scene's full sphere the sky (bluer than
 *    red) is in the upper half and the ground (redder than blue) in the lower half;
 *  - a run that stops before a picture's frame marks it skipped;
 *  - several texture stages modulate: two_stage.scene's third panel (one object, stage 0 the
 *    checkerboard, stage 1 the sphere map) is, pixel by pixel, the product over 255 of the
 *    first two panels (each stage alone on the same sphere, the same framing), to within the
 *    rounding of the two 8-bit panels (1.5 levels); the checkerboard's two colours both show,
 *    and the scroll moves it between frames 0 and 20. */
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

static const char *const bundled[] = {"teapot.scene",  "normal_vs_reflection.scene",
                                      "local_vs_nonlocal.scene", "trim_atlas.scene",
                                      "skinned.scene", "gl_sphere.scene", "two_stage.scene"};

static void load_or_fail(const char *path, sc_scene *s)
{
    char err[1024];
    if (sc_scene_load(path, s, err, sizeof err) != 0)
        fail_msg("%s", err);
}

static void layout_of(const sc_scene *s, const sc_picture *pic, sc_layout *L)
{
    assert_int_equal(sc_picture_layout(s, pic, (int)pic->width, (int)pic->height, L), 0);
}

/* Run the simulation up to frame and draw the picture there on env. */
static void draw_at(sc_sim *sim, const sc_picture *pic, uint32_t frame, const sc_image *env,
                    sc_image *img)
{
    char err[512];
    for (uint32_t f = 0; f <= frame; f++)
        assert_int_equal(sc_sim_frame(sim, f, NULL, err, sizeof err), 0);
    assert_int_equal(sc_render_picture(sim, pic, env, img, err, sizeof err), 0);
}

/* A run's pictures over every frame of the scene, as `texgen run` makes them. */
static void run_shots(const sc_scene *s, const sc_image *env, uint32_t nframes, sc_shot *shots)
{
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, s, -1, -1, err, sizeof err), 0);
    memset(shots, 0, sizeof *shots * (s->npictures ? s->npictures : 1));
    for (uint32_t f = 0; f < nframes; f++) {
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
        if (sc_shots_frame(shots, &sim, env, nframes, err, sizeof err) != 0)
            fail_msg("%s", err);
    }
    sc_shots_finish(shots, s);
    sc_sim_free(&sim);
}

static const uint8_t *pixel(const sc_image *im, int x, int y)
{
    return &im->rgb[3 * ((size_t)y * (size_t)im->w + (size_t)x)];
}

static int is_rgb(const uint8_t *p, int r, int g, int b)
{
    return p[0] == r && p[1] == g && p[2] == b;
}

static int is_bg(const uint8_t *p)
{
    return is_rgb(p, SC_PANEL_BG_R, SC_PANEL_BG_G, SC_PANEL_BG_B);
}

/* A diff panel's pixel that shows a differing triangle: neither background nor "same" grey. */
static int is_heat(const uint8_t *p)
{
    return !is_bg(p) && !is_rgb(p, SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY, SC_DIFF_SAME_GREY);
}

static void test_atlas_tiles(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("trim_atlas.scene"), &s);
    const sc_picture *pic = &s.pictures[0];
    assert_int_equal(pic->npanels, 3);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    sc_image env, img;
    assert_int_equal(sc_image_alloc(&env, (int)s.envmap_size, (int)s.envmap_size), 0);
    sc_image_fill(&env, 200, 200, 200);
    draw_at(&sim, pic, pic->frame, &env, &img);
    sc_layout L;
    layout_of(&s, pic, &L);

    /* quadrants of the third panel: tile (index) and its colour, 200 * tint */
    static const struct {
        const char *object;
        int right, bottom;
        uint8_t rgb[3];
    } quad[4] = {
        {"tile0", 0, 0, {200, 200, 200}},
        {"tile1", 1, 0, {200, 120, 120}},
        {"tile2", 0, 1, {120, 200, 120}},
        {"tile3", 1, 1, {120, 120, 200}},
    };
    int pw = L.pw, ph = L.ph;
    for (int q = 0; q < 4; q++) {
        int x0 = 2 * pw + quad[q].right * pw / 2, y0 = L.title_h + quad[q].bottom * ph / 2;
        long own = 0, other = 0;
        for (int y = y0; y < y0 + ph / 2; y++)
            for (int x = x0; x < x0 + pw / 2; x++) {
                const uint8_t *p = pixel(&img, x, y);
                if (is_bg(p))
                    continue;
                if (is_rgb(p, quad[q].rgb[0], quad[q].rgb[1], quad[q].rgb[2]))
                    own++;
                else
                    other++;
            }
        print_message("%s: %ld pixels of its tile, %ld others in its quadrant\n", quad[q].object,
                      own, other);
        if (own < 400 || other != 0)
            fail_msg("%s's quadrant: %ld pixels of (%d, %d, %d), %ld of other colours",
                     quad[q].object, own, quad[q].rgb[0], quad[q].rgb[1], quad[q].rgb[2], other);
    }
    sc_image_free(&img);
    sc_image_free(&env);
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

static void expect_heat(double texels, int r, int g, int b)
{
    uint8_t c[3];
    sc_heat_color(texels, c);
    if (!is_rgb(c, r, g, b))
        fail_msg("sc_heat_color(%g) = (%d, %d, %d), want (%d, %d, %d)", texels, c[0], c[1], c[2], r,
                 g, b);
}

/* The stops black 0, violet (120, 40, 200) 1, orange-red (240, 80, 40) 4, yellow
 * (255, 240, 100) 16+; linear in the distance below 1 texel, in log2 above. */
static void test_heat_scale(void **state)
{
    (void)state;
    expect_heat(0.0, 0, 0, 0);
    expect_heat(-1.0, 0, 0, 0);
    expect_heat(0.5, 60, 20, 100); /* half way to violet */
    expect_heat(1.0, 120, 40, 200);
    expect_heat(2.0, 180, 60, 120); /* log2: half way from 1 to 4 */
    expect_heat(4.0, 240, 80, 40);
    expect_heat(8.0, 248, 160, 70); /* half way from 4 to 16: 247.5 rounds up */
    expect_heat(16.0, 255, 240, 100);
    expect_heat(1000.0, 255, 240, 100);
    expect_heat((double)INFINITY, 255, 240, 100);
    expect_heat((double)NAN, 255, 240, 100);
}

/* local_vs_nonlocal.scene's diff panel with the second object's u moved by 2 texels of the
 * 256-texel map at every vertex (v as it is): every triangle drawn in the 2-texel colour. */
static void test_diff_two_texels(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("local_vs_nonlocal.scene"), &s);
    const sc_picture *pic = &s.pictures[0];
    int dk = -1;
    for (uint32_t k = 0; k < pic->npanels; k++)
        if (pic->panels[k].has_diff)
            dk = (int)k;
    assert_true(dk >= 0);
    uint32_t a = pic->panels[dk].diff[0], b = pic->panels[dk].diff[1];
    assert_int_equal(s.objects[a].tg.api, TG_API_D3D);
    assert_int_equal(s.objects[b].tg.api, TG_API_D3D);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    for (uint32_t f = 0; f <= pic->frame; f++)
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
    sc_image env, img;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    const sc_mesh *m = &sim.meshes[s.objects[a].mesh];
    for (uint32_t i = 0; i < m->nverts; i++) {
        sim.obj[b].out[0][0][i] = (float)((double)sim.obj[a].out[0][0][i] + 2.0 / (double)env.w);
        sim.obj[b].out[0][1][i] = sim.obj[a].out[0][1][i];
    }
    assert_int_equal(sc_render_picture(&sim, pic, &env, &img, err, sizeof err), 0);
    sc_layout L;
    layout_of(&s, pic, &L);
    long heat = 0, other = 0;
    for (int y = L.title_h; y < L.title_h + L.ph; y++)
        for (int x = dk * L.pw; x < (dk + 1) * L.pw; x++) {
            const uint8_t *p = pixel(&img, x, y);
            if (is_bg(p))
                continue;
            if (is_rgb(p, 180, 60, 120))
                heat++;
            else
                other++;
        }
    print_message("2 texels apart: %ld pixels of the 2-texel colour, %ld others\n", heat, other);
    assert_true(heat > 1000);
    assert_int_equal(other, 0);
    sc_image_free(&img);
    sc_image_free(&env);
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

/* Panel k's bounding box of non-background pixels as fractions of the panel: the larger of
 * its width and height fractions, and its centre's offset from the panel's centre. */
typedef struct box {
    long n;
    double fill, dx, dy;
} box;

static box panel_box(const sc_image *img, const sc_layout *L, int k)
{
    int x0 = L->pw, y0 = L->ph, x1 = -1, y1 = -1;
    long n = 0;
    for (int y = 0; y < L->ph; y++)
        for (int x = 0; x < L->pw; x++)
            if (!is_bg(pixel(img, k * L->pw + x, L->title_h + y))) {
                n++;
                x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1;
                y0 = y < y0 ? y : y0, y1 = y > y1 ? y : y1;
            }
    box b = {n, 0.0, 0.0, 0.0};
    if (n) {
        double fw = (double)(x1 - x0 + 1) / L->pw, fh = (double)(y1 - y0 + 1) / L->ph;
        b.fill = fw > fh ? fw : fh;
        b.dx = (0.5 * (x0 + x1 + 1) - 0.5 * L->pw) / L->pw;
        b.dy = (0.5 * (y0 + y1 + 1) - 0.5 * L->ph) / L->ph;
    }
    return b;
}

static int framed_well(const box *b)
{
    return b->n > 0 && b->fill >= 0.75 && b->fill <= 0.9 && fabs(b->dx) <= 0.04 &&
           fabs(b->dy) <= 0.04;
}

/* Every bundled picture as `texgen run` draws it: panels >= 512 pixels tall (measured) and
 * every panel's objects framed (SC_FIT, centred). */
static void test_bundled_framing(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof bundled / sizeof bundled[0]; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s", SCENE(""));
        strncat(path, bundled[i], sizeof path - strlen(path) - 1);
        sc_scene s;
        load_or_fail(path, &s);
        sc_image env;
        assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
        sc_shot shots[SC_MAX_PICTURES];
        run_shots(&s, &env, s.camera.frames, shots);
        for (uint32_t p = 0; p < s.npictures; p++) {
            const sc_picture *pic = &s.pictures[p];
            assert_int_equal(shots[p].state, SC_SHOT_DRAWN);
            const sc_image *img = &shots[p].img;
            sc_layout L;
            layout_of(&s, pic, &L);
            for (int k = 0; k < (int)pic->npanels; k++) {
                /* the panel's height: the background's rows down its left edge (no object
                 * reaches the edge when framed), from the first to the last */
                int first = -1, last = -1;
                for (int y = 0; y < img->h; y++)
                    if (is_bg(pixel(img, k * L.pw, y)))
                        last = y, first = first < 0 ? y : first;
                int tall = first < 0 ? 0 : last - first + 1;
                box b = panel_box(img, &L, k);
                print_message("%s panel %d: %d pixels tall, objects fill %.3f, centre off by "
                              "(%.3f, %.3f)\n",
                              pic->name, k + 1, tall, b.fill, b.dx, b.dy);
                if (tall < 512)
                    fail_msg("%s: panel %d is %d pixels tall", pic->name, k + 1, tall);
                if (!framed_well(&b))
                    fail_msg("%s: panel %d's objects fill %.3f of it, centre off by (%.3f, "
                             "%.3f)",
                             pic->name, k + 1, b.fill, b.dx, b.dy);
            }
        }
        sc_shots_free(shots, s.npictures);
        sc_image_free(&env);
        sc_scene_free(&s);
    }
}

/* The check above can fail: the teapot at frame 58 in the scene camera's own framing sits low
 * in its panel and small. */
static void test_camera_framing_is_not_framed(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("teapot.scene"), &s);
    sc_picture pic = s.pictures[0];
    pic.framing = SC_FRAMING_CAMERA;
    pic.pick = SC_FRAME_FIXED;
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    sc_image env, img;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    draw_at(&sim, &pic, 58, &env, &img);
    sc_layout L;
    layout_of(&s, &pic, &L);
    box b = panel_box(&img, &L, 0);
    print_message("camera framing: the teapot fills %.3f, centre off by (%.3f, %.3f)\n", b.fill,
                  b.dx, b.dy);
    assert_false(framed_well(&b));
    assert_true(b.dy > 0.1); /* below the centre */
    sc_image_free(&img);
    sc_image_free(&env);
    sc_sim_free(&sim);
    sc_scene_free(&s);
}

/* The heat-coloured pixels of panel k. */
static long heat_pixels(const sc_image *img, const sc_layout *L, int k)
{
    long n = 0;
    for (int y = L->title_h; y < L->title_h + L->ph; y++)
        for (int x = k * L->pw; x < (k + 1) * L->pw; x++)
            n += is_heat(pixel(img, x, y));
    return n;
}

/* largest_difference against a brute force: the picture drawn at every frame in turn, the
 * diff panel's heat-coloured pixels counted; the frame with the most (the first of equals). */
static void test_largest_difference(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("teapot.scene"), &s);
    const sc_picture *auto_pic = &s.pictures[0];
    assert_int_equal(auto_pic->pick, SC_FRAME_LARGEST_DIFFERENCE);
    int dk = -1;
    for (uint32_t k = 0; k < auto_pic->npanels; k++)
        if (auto_pic->panels[k].has_diff)
            dk = (int)k;
    assert_true(dk >= 0);
    sc_image env;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_layout L;
    layout_of(&s, auto_pic, &L);

    sc_picture fixed = *auto_pic;
    fixed.pick = SC_FRAME_FIXED;
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    long best = -1;
    uint32_t best_f = 0;
    for (uint32_t f = 0; f < s.camera.frames; f++) {
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
        sc_image img;
        assert_int_equal(sc_render_picture(&sim, &fixed, &env, &img, err, sizeof err), 0);
        long n = heat_pixels(&img, &L, dk);
        if (n > best)
            best = n, best_f = f;
        sc_image_free(&img);
    }
    sc_sim_free(&sim);
    print_message("brute force: frame %u has the most differing pixels, %ld\n", (unsigned)best_f,
                  best);

    sc_shot shots[SC_MAX_PICTURES];
    run_shots(&s, &env, s.camera.frames, shots);
    print_message("picked: frame %u, %llu pixels\n", (unsigned)shots[0].frame,
                  (unsigned long long)shots[0].pixels);
    assert_int_equal(shots[0].state, SC_SHOT_DRAWN);
    assert_int_equal(shots[0].frame, best_f);
    assert_int_equal((long)shots[0].pixels, best);
    assert_true(best > 500);
    /* the picture drawn is the one at that frame: its diff panel has those pixels */
    assert_int_equal(heat_pixels(&shots[0].img, &L, dk), best);
    sc_shots_free(shots, s.npictures);

    /* over the first 5 frames only, the pick stays among them */
    run_shots(&s, &env, 5, shots);
    assert_int_equal(shots[0].state, SC_SHOT_DRAWN);
    assert_true(shots[0].frame < 5);
    sc_shots_free(shots, s.npictures);
    sc_image_free(&env);
    sc_scene_free(&s);
}

static long count_rgb(const sc_image *img, int x0, int y0, int x1, int y1, int r, int g, int b)
{
    long n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            n += is_rgb(pixel(img, x, y), r, g, b);
    return n;
}

/* The outline panel against the diff panel (same object, same framing): the pixels the
 * outline changes (against the same picture drawn with b's coordinates made a's, where nothing
 * differs and nothing else changes in the outline panel) are the diff panel's heat pixels within
 * `scale` pixels of a non-heat one. */
static void check_outline(const sc_scene *s, sc_sim *sim, const sc_picture *pic,
                          const sc_image *env, long *outlined)
{
    char err[512];
    int ok = -1, dk = -1;
    for (uint32_t k = 0; k < pic->npanels; k++) {
        if (pic->panels[k].has_outline)
            ok = (int)k;
        if (pic->panels[k].has_diff)
            dk = (int)k;
    }
    assert_true(ok >= 0 && dk >= 0);
    uint32_t a = pic->panels[ok].outline[0], b = pic->panels[ok].outline[1];
    assert_int_equal(a, pic->panels[dk].diff[0]);
    sc_image with, without;
    assert_int_equal(sc_render_picture(sim, pic, env, &with, err, sizeof err), 0);
    const sc_mesh *m = &sim->meshes[s->objects[a].mesh];
    float *keep[2];
    for (int c = 0; c < 2; c++) {
        keep[c] = malloc(m->nverts * sizeof(float));
        assert_non_null(keep[c]);
        memcpy(keep[c], sim->obj[b].out[0][c], m->nverts * sizeof(float));
        memcpy(sim->obj[b].out[0][c], sim->obj[a].out[0][c], m->nverts * sizeof(float));
    }
    assert_int_equal(sc_render_picture(sim, pic, env, &without, err, sizeof err), 0);
    for (int c = 0; c < 2; c++) {
        memcpy(sim->obj[b].out[0][c], keep[c], m->nverts * sizeof(float));
        free(keep[c]);
    }
    sc_layout L;
    layout_of(s, pic, &L);
    int r = L.scale;
    long changed = 0, expected = 0, wrong = 0;
    for (int y = 0; y < L.ph; y++)
        for (int x = 0; x < L.pw; x++) {
            int py = L.title_h + y;
            const uint8_t *got = pixel(&with, ok * L.pw + x, py);
            int ch = memcmp(got, pixel(&without, ok * L.pw + x, py), 3) != 0;
            int exp = 0;
            if (is_heat(pixel(&with, dk * L.pw + x, py)))
                for (int dy = -r; dy <= r && !exp; dy++)
                    for (int dx = -r; dx <= r && !exp; dx++) {
                        int nx = x + dx, ny = y + dy;
                        if (nx >= 0 && ny >= 0 && nx < L.pw && ny < L.ph)
                            exp = !is_heat(pixel(&with, dk * L.pw + nx, L.title_h + ny));
                    }
            changed += ch, expected += exp;
            /* a changed pixel not expected, or an expected one not in the outline colour
             * (a stale pixel may already have had that colour: then it is unchanged) */
            if (ch != exp && !(exp && is_rgb(got, SC_OUTLINE_R, SC_OUTLINE_G, SC_OUTLINE_B)))
                wrong++;
            if (ch && !is_rgb(got, SC_OUTLINE_R, SC_OUTLINE_G, SC_OUTLINE_B))
                wrong++;
        }
    print_message("%s: %ld outline pixels, %ld expected from the diff panel, %ld wrong\n",
                  pic->name, changed, expected, wrong);
    assert_int_equal(wrong, 0);
    *outlined = changed;
    sc_image_free(&with);
    sc_image_free(&without);
}

static void test_outline(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("teapot.scene"), &s);
    sc_picture pic = s.pictures[0];
    pic.pick = SC_FRAME_FIXED;
    sc_image env;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    for (uint32_t f = 0; f <= 57; f++)
        assert_int_equal(sc_sim_frame(&sim, f, NULL, err, sizeof err), 0);
    long n;
    check_outline(&s, &sim, &pic, &env, &n);
    assert_true(n > 100);
    /* the fixed object's coordinates made the loop's: nothing differs, nothing is outlined,
     * and no pixel of the panel has the outline's colour */
    uint32_t a = pic.panels[0].outline[0], b = pic.panels[0].outline[1];
    const sc_mesh *m = &sim.meshes[s.objects[a].mesh];
    for (int c = 0; c < 2; c++)
        memcpy(sim.obj[b].out[0][c], sim.obj[a].out[0][c], m->nverts * sizeof(float));
    check_outline(&s, &sim, &pic, &env, &n);
    assert_int_equal(n, 0);
    sc_image img;
    assert_int_equal(sc_render_picture(&sim, &pic, &env, &img, err, sizeof err), 0);
    sc_layout L;
    layout_of(&s, &pic, &L);
    assert_int_equal(count_rgb(&img, 0, L.title_h, L.pw, L.title_h + L.ph, SC_OUTLINE_R,
                               SC_OUTLINE_G, SC_OUTLINE_B),
                     0);
    sc_image_free(&img);
    sc_sim_free(&sim);
    sc_image_free(&env);
    sc_scene_free(&s);
}

/* The strip and the caption of the default scene's picture. */
static void test_legend_and_caption(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("teapot.scene"), &s);
    sc_picture pic = s.pictures[0];
    pic.pick = SC_FRAME_FIXED;
    sc_image env, img;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    draw_at(&sim, &pic, 57, &env, &img);
    sc_layout L;
    layout_of(&s, &pic, &L);
    assert_true(L.strip_h > 0 && L.env_w > 0);
    assert_int_equal(L.strip_y, L.title_h + L.ph);
    /* the thumbnail: the first column of non-strip colour from the left of the strip */
    int tx0 = -1, ty0 = -1, tx1 = -1, ty1 = -1;
    for (int y = L.strip_y; y < L.strip_y + L.strip_h; y++)
        for (int x = L.env_x; x < L.env_x + 60 * L.scale; x++)
            if (!is_rgb(pixel(&img, x, y), 24, 24, 28)) {
                tx0 = tx0 < 0 || x < tx0 ? x : tx0, tx1 = x > tx1 ? x : tx1;
                ty0 = ty0 < 0 ? y : ty0, ty1 = y;
            }
    assert_true(tx0 >= 0);
    int side = tx1 - tx0 + 1;
    print_message("thumbnail %dx%d at (%d, %d)\n", side, ty1 - ty0 + 1, tx0, ty0);
    assert_true(side >= 40 && abs(side - (ty1 - ty0 + 1)) <= 1);
    /* the map's centre shows +z: the green marker (31, 224, 31); above it the sky, at the top
     * the zenith's white marker is a small disc 0.08 rad wide, near the top of the disc */
    const uint8_t *c = pixel(&img, tx0 + side / 2, ty0 + side / 2);
    assert_true(is_rgb(c, 31, 224, 31));
    long blue_above = 0, blue_below = 0;
    for (int y = 0; y < side / 2; y++) {
        const uint8_t *p = pixel(&img, tx0 + side / 2, ty0 + y);
        const uint8_t *q = pixel(&img, tx0 + side / 2, ty1 - y);
        blue_above += p[2] > p[0];
        blue_below += q[2] > q[0];
    }
    assert_true(blue_above > blue_below);
    /* the swatches of the markers, drawn beside the thumbnail */
    int sx0 = tx1 + 1, sx1 = L.env_x + L.env_w;
    assert_true(count_rgb(&img, sx0, L.strip_y, sx1, L.strip_y + L.strip_h, 255, 31, 31) >= 49);
    assert_true(count_rgb(&img, sx0, L.strip_y, sx1, L.strip_y + L.strip_h, 31, 255, 255) >= 49);
    assert_true(count_rgb(&img, sx0, L.strip_y, sx1, L.strip_y + L.strip_h, 31, 224, 31) >= 49);
    assert_true(count_rgb(&img, sx0, L.strip_y, sx1, L.strip_y + L.strip_h, 255, 31, 255) >= 49);
    /* the caption: the scene's line, the outline's, the frame's; text in every line */
    assert_true(L.caption_lines >= 3);
    assert_int_equal(L.caption_y + L.caption_h, img.h);
    for (int l = 0; l < L.caption_lines; l++) {
        int y0 = L.caption_y + 4 * L.scale + l * 10 * L.scale;
        long t = count_rgb(&img, 0, y0, img.w, y0 + 7 * L.scale, 210, 210, 210);
        if (t < 20)
            fail_msg("caption line %d: %ld text pixels", l, t);
    }
    sc_image_free(&img);
    sc_sim_free(&sim);
    sc_image_free(&env);
    sc_scene_free(&s);
}

/* The longest caption a picture can have: SC_MAX_PANELS outline panels (a paragraph each) and
 * a scene caption of SC_TEXT_MAX - 1 characters, frame = "largest_difference". At 8192 pixels
 * (680 columns at scale 2) the caption is one line, each outline paragraph one line and the
 * frame's one line: every one of them is laid out and drawn, none cut off. */
static void test_caption_many_panels(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("teapot.scene"), &s);
    sc_picture pic = s.pictures[0];
    assert_true(pic.panels[0].has_outline);
    for (uint32_t k = 1; k < SC_MAX_PANELS; k++)
        pic.panels[k] = pic.panels[0];
    pic.npanels = SC_MAX_PANELS;
    memset(pic.caption, 'c', SC_TEXT_MAX - 1);
    pic.caption[SC_TEXT_MAX - 1] = '\0';
    pic.pick = SC_FRAME_LARGEST_DIFFERENCE;
    pic.width = 8192;
    pic.height = SC_PANEL_DEFAULT_H + sc_picture_chrome_height(&s, &pic, pic.width);
    sc_layout L;
    layout_of(&s, &pic, &L);
    assert_int_equal(L.scale, 2);
    assert_int_equal(L.caption_lines, 1 + SC_MAX_PANELS + 1);
    sc_image env, img;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    draw_at(&sim, &pic, 0, &env, &img);
    for (int l = 0; l < L.caption_lines; l++) {
        int y0 = L.caption_y + 4 * L.scale + l * 10 * L.scale;
        long t = count_rgb(&img, 0, y0, img.w, y0 + 7 * L.scale, 210, 210, 210);
        if (t < 20)
            fail_msg("caption line %d of %d: %ld text pixels", l, L.caption_lines, t);
    }
    sc_image_free(&img);
    sc_sim_free(&sim);
    sc_image_free(&env);
    sc_scene_free(&s);
}

/* trim_atlas.scene's first panel, a D3D SPHEREMAP sphere: the sky in its upper half, the
 * ground in its lower half (drawn on the real map). */
static void test_d3d_spheremap_upright(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("trim_atlas.scene"), &s);
    const sc_picture *pic = &s.pictures[0];
    assert_int_equal(s.objects[pic->panels[0].objects[0]].stage[0].tci, TG_TCI_SPHEREMAP);
    sc_image env, img;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_sim sim;
    char err[512];
    assert_int_equal(sc_sim_init(&sim, &s, -1, -1, err, sizeof err), 0);
    draw_at(&sim, pic, pic->frame, &env, &img);
    sc_layout L;
    layout_of(&s, pic, &L);
    long sky_up = 0, sky_down = 0, ground_up = 0, ground_down = 0;
    for (int y = 0; y < L.ph; y++)
        for (int x = 0; x < L.pw; x++) {
            const uint8_t *p = pixel(&img, x, L.title_h + y);
            if (is_bg(p))
                continue;
            int up = y < L.ph / 2;
            if (p[2] > p[0] + 40)
                up ? sky_up++ : sky_down++;
            else if (p[0] > p[2] + 20)
                up ? ground_up++ : ground_down++;
        }
    print_message("sky %ld above, %ld below; ground %ld above, %ld below\n", sky_up, sky_down,
                  ground_up, ground_down);
    assert_true(sky_up > 4 * sky_down);
    assert_true(ground_down > 4 * ground_up);
    sc_image_free(&img);
    sc_sim_free(&sim);
    sc_image_free(&env);
    sc_scene_free(&s);
}

/* A run of 5 frames: skinned.scene's picture at frame 15 is skipped, not drawn. */
static void test_skipped_picture(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("skinned.scene"), &s);
    assert_int_equal(s.pictures[0].frame, 15);
    sc_image env;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_shot shots[SC_MAX_PICTURES];
    run_shots(&s, &env, 5, shots);
    assert_int_equal(shots[0].state, SC_SHOT_SKIPPED);
    assert_null(shots[0].img.rgb);
    sc_shots_free(shots, s.npictures);
    run_shots(&s, &env, 16, shots);
    assert_int_equal(shots[0].state, SC_SHOT_DRAWN);
    assert_int_equal(shots[0].frame, 15);
    sc_shots_free(shots, s.npictures);
    sc_image_free(&env);
    sc_scene_free(&s);
}

/* two_stage.scene, picture two_stage (frame 20): panel 3 (both stages) = panel 1 (stage 0
 * alone) x panel 2 (stage 1 alone) / 255 per channel. The unrounded product of two colours
 * each known to within 0.5 is known to within 0.5 (a + b) / 255 + 0.5 <= 1.5 after rounding. */
static void test_two_stages_modulate(void **state)
{
    (void)state;
    sc_scene s;
    load_or_fail(SCENE("two_stage.scene"), &s);
    sc_image env;
    assert_int_equal(sc_envmap_sphere(&env, (int)s.envmap_size), 0);
    sc_shot shots[SC_MAX_PICTURES];
    run_shots(&s, &env, s.camera.frames, shots);
    assert_int_equal(s.npictures, 2);
    const sc_picture *pic = &s.pictures[0];
    assert_string_equal(pic->name, "two_stage");
    assert_int_equal(shots[0].state, SC_SHOT_DRAWN);
    const sc_image *img = &shots[0].img;
    sc_layout L;
    layout_of(&s, pic, &L);
    long drawn = 0, cream = 0, terra = 0;
    double worst = 0.0;
    for (int y = L.title_h; y < L.title_h + L.ph; y++)
        for (int x = 0; x < L.pw; x++) {
            const uint8_t *a = pixel(img, x, y), *b = pixel(img, x + L.pw, y),
                          *c = pixel(img, x + 2 * L.pw, y);
            int bga = is_bg(a), bgb = is_bg(b), bgc = is_bg(c);
            if (bga || bgb || bgc) { /* the same silhouette in the three panels */
                if (!(bga && bgb && bgc))
                    fail_msg("(%d, %d): background in some panels only (%d %d %d)", x, y, bga,
                             bgb, bgc);
                continue;
            }
            drawn++;
            cream += is_rgb(a, 240, 224, 192);
            terra += is_rgb(a, 184, 84, 52);
            for (int k = 0; k < 3; k++) {
                double want = (double)a[k] * (double)b[k] / 255.0;
                double d = fabs((double)c[k] - want);
                worst = d > worst ? d : worst;
                if (d > 1.5)
                    fail_msg("(%d, %d) channel %d: both %u, stage 0 %u x stage 1 %u / 255 = %.2f",
                             x, y, k, c[k], a[k], b[k], want);
            }
        }
    print_message("two stages: %ld pixels, panel 3 = panel 1 x panel 2 / 255 to within %.2f; "
                  "stage 0 cream %ld, terracotta %ld\n", drawn, worst, cream, terra);
    assert_true(drawn > 100000);
    assert_true(cream > drawn / 5 && terra > drawn / 5); /* the checkerboard's two colours */
    /* the scroll: stage 0's panel at frame 0 (picture 2, panel 1) differs from frame 20's */
    assert_string_equal(s.pictures[1].name, "two_stage_frame0");
    assert_int_equal(shots[1].frame, 0);
    const sc_image *img0 = &shots[1].img;
    sc_layout L0;
    layout_of(&s, &s.pictures[1], &L0);
    assert_int_equal(L0.pw, L.pw);
    assert_int_equal(L0.ph, L.ph);
    long moved = 0;
    for (int y = 0; y < L.ph; y++)
        for (int x = 0; x < L.pw; x++)
            moved += memcmp(pixel(img, x, L.title_h + y), pixel(img0, x, L0.title_h + y), 3) != 0;
    print_message("two stages: %ld pixels of stage 0's panel change between frames 0 and 20\n",
                  moved);
    assert_true(moved > drawn / 10);
    sc_shots_free(shots, s.npictures);
    sc_image_free(&env);
    sc_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_atlas_tiles),
        cmocka_unit_test(test_heat_scale),
        cmocka_unit_test(test_diff_two_texels),
        cmocka_unit_test(test_bundled_framing),
        cmocka_unit_test(test_camera_framing_is_not_framed),
        cmocka_unit_test(test_largest_difference),
        cmocka_unit_test(test_outline),
        cmocka_unit_test(test_legend_and_caption),
        cmocka_unit_test(test_caption_many_panels),
        cmocka_unit_test(test_d3d_spheremap_upright),
        cmocka_unit_test(test_skipped_picture),
        cmocka_unit_test(test_two_stages_modulate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
