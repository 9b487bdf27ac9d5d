/* test_pictures.c - pictures of the scene layer (pictures.c) against hand-worked expectations:
 *  - trim_atlas.scene's 2x2 atlas panel: every sphere, in its own quadrant of the panel, shows
 *    its own tile. Drawn on a uniform grey sphere map (200, 200, 200), tile i of the atlas is
 *    that grey times tint i (white, red (1, 0.6, 0.6), green (0.6, 1, 0.6), blue (0.6, 0.6, 1):
 *    make_atlas), so every pixel of the sphere of tile i is exactly 200 * tint i, and the
 *    spheres sit as the tiles do (tile0 top left, tile1 top right, tile2 bottom left, tile3,
 *    the GL one, bottom right);
 *  - the diff panels' heat scale: sc_heat_color at its stops and between them (values worked
 *    out from the stops of scene.h), and a diff panel whose two objects' coordinates are 2
 *    texels apart at every vertex draws the 2-texel colour and nothing else. */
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
#define TITLE_H 20  /* sc_render_picture's title row */
#define LEGEND_H 36 /* its legend strip, below pictures with a diff panel */

static void load_or_fail(const char *path, sc_scene *s)
{
    char err[1024];
    if (sc_scene_load(path, s, err, sizeof err) != 0)
        fail_msg("%s", err);
}

/* Run the simulation up to the picture's frame and draw it on env. */
static void draw(sc_sim *sim, const sc_scene *s, const sc_picture *pic, const sc_image *env,
                 sc_image *img)
{
    char err[512];
    for (uint32_t f = 0; f <= pic->frame; f++)
        assert_int_equal(sc_sim_frame(sim, f, NULL, err, sizeof err), 0);
    (void)s;
    assert_int_equal(sc_render_picture(sim, pic, env, img, err, sizeof err), 0);
}

static const uint8_t *pixel(const sc_image *im, int x, int y)
{
    return &im->rgb[3 * ((size_t)y * (size_t)im->w + (size_t)x)];
}

static int is_rgb(const uint8_t *p, int r, int g, int b)
{
    return p[0] == r && p[1] == g && p[2] == b;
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
    draw(&sim, &s, pic, &env, &img);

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
    int pw = img.w / 3, ph = img.h - TITLE_H;
    for (int q = 0; q < 4; q++) {
        int x0 = 2 * pw + quad[q].right * pw / 2, y0 = TITLE_H + quad[q].bottom * ph / 2;
        long own = 0, other = 0;
        for (int y = y0; y < y0 + ph / 2; y++)
            for (int x = x0; x < x0 + pw / 2; x++) {
                const uint8_t *p = pixel(&img, x, y);
                if (is_rgb(p, 40, 40, 48)) /* the panel's background */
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
        sim.obj[b].out[0][i] = (float)((double)sim.obj[a].out[0][i] + 2.0 / (double)env.w);
        sim.obj[b].out[1][i] = sim.obj[a].out[1][i];
    }
    assert_int_equal(sc_render_picture(&sim, pic, &env, &img, err, sizeof err), 0);
    int pw = img.w / (int)pic->npanels;
    long heat = 0, other = 0;
    for (int y = TITLE_H; y < img.h - LEGEND_H; y++)
        for (int x = dk * pw; x < (dk + 1) * pw; x++) {
            const uint8_t *p = pixel(&img, x, y);
            if (is_rgb(p, 40, 40, 48))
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_atlas_tiles),
        cmocka_unit_test(test_heat_scale),
        cmocka_unit_test(test_diff_two_texels),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
