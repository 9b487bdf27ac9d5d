/* test_raster.c - the scene layer's images (PNG through libpng, blit, text), the rasterizer
 * and the sphere-map environment, each against an oracle worked out by hand or computed here
 * in double: exact pixel sets from the documented fill rule, ray-plane intersections for
 * perspective-correct texture coordinates, eye-space clipping for the near plane, the
 * GL_SPHERE_MAP formula for the environment image. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/envmap.h"
#include "scene/image.h"
#include "scene/raster.h"
#include "testutil.h"

/* ---- helpers ------------------------------------------------------------------------------ */

#define PI 3.14159265358979323846

static char tmpdir[256];

static int setup_tmpdir(void **state)
{
    (void)state;
    return tu_make_tmpdir(tmpdir, sizeof tmpdir, "raster");
}

static int teardown_tmpdir(void **state)
{
    (void)state;
    tu_remove_tree(tmpdir);
    return 0;
}

/* Names in dir other than . and .., sorted into one string "a|b|c". */
static void list_dir(const char *dir, char *out, size_t outlen)
{
    char names[32][256];
    int n = 0;
    DIR *d = opendir(dir);
    out[0] = '\0';
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < 32) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    }
    closedir(d);
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char t[256];
            memcpy(t, names[j], sizeof t);
            memcpy(names[j], names[j - 1], sizeof t);
            memcpy(names[j - 1], t, sizeof t);
        }
    for (int i = 0; i < n; i++) {
        if (i)
            strncat(out, "|", outlen - strlen(out) - 1);
        strncat(out, names[i], outlen - strlen(out) - 1);
    }
}

static const uint8_t *px(const sc_image *im, int x, int y)
{
    return im->rgb + 3 * ((size_t)y * (size_t)im->w + (size_t)x);
}

/* Clip coordinates of a screen position (pixel units, y down) on a W x H target, at NDC depth z,
 * scaled by w. Exact when the screen position is dyadic and W, H are powers of two. */
static void clip_from_screen(double xs, double ys, int W, int H, double z, double w, float c[4])
{
    double nx = xs / W * 2.0 - 1.0, ny = 1.0 - ys / H * 2.0;
    c[0] = (float)(nx * w);
    c[1] = (float)(ny * w);
    c[2] = (float)(z * w);
    c[3] = (float)w;
}

/* Coverage counting through the fragment hook. */
typedef struct cover {
    int w, h;
    int *count;
    int bad; /* fragments outside the target or with a non-finite value */
    double umin, umax, vmin, vmax, zmin, zmax;
} cover;

static void cover_init(cover *c, int w, int h)
{
    c->w = w;
    c->h = h;
    c->count = calloc((size_t)w * (size_t)h, sizeof *c->count);
    assert_non_null(c->count);
    c->bad = 0;
    c->umin = c->vmin = c->zmin = (double)INFINITY;
    c->umax = c->vmax = c->zmax = -(double)INFINITY;
}

static void cover_fn(void *user, int x, int y, float z, float u, float v)
{
    cover *c = user;
    if (x < 0 || y < 0 || x >= c->w || y >= c->h || !isfinite(z) || !isfinite(u) || !isfinite(v)) {
        c->bad++;
        return;
    }
    c->count[(size_t)y * (size_t)c->w + (size_t)x]++;
    c->umin = fmin(c->umin, (double)u);
    c->umax = fmax(c->umax, (double)u);
    c->vmin = fmin(c->vmin, (double)v);
    c->vmax = fmax(c->vmax, (double)v);
    c->zmin = fmin(c->zmin, (double)z);
    c->zmax = fmax(c->zmax, (double)z);
}

/* ---- images and PNG ----------------------------------------------------------------------- */

static void test_image_alloc(void **state)
{
    (void)state;
    sc_image im;
    assert_int_equal(sc_image_alloc(&im, 0, 5), -1);
    assert_null(im.rgb);
    assert_int_equal(sc_image_alloc(&im, 5, 0), -1);
    assert_int_equal(sc_image_alloc(&im, -3, 5), -1);
    assert_int_equal(sc_image_alloc(&im, 16385, 1), -1);
    assert_int_equal(sc_image_alloc(&im, 1, 16385), -1);
    assert_int_equal(sc_image_alloc(&im, 1 << 30, 1 << 30), -1);
    assert_int_equal(sc_image_alloc(&im, INT32_MAX, 2), -1);
    assert_int_equal(sc_image_alloc(NULL, 4, 4), -1);
    assert_int_equal(sc_image_alloc(&im, 1, 1), 0);
    assert_int_equal(im.w, 1);
    assert_int_equal(im.h, 1);
    assert_int_equal(im.rgb[0] | im.rgb[1] | im.rgb[2], 0);
    sc_image_free(&im);
    assert_null(im.rgb);
    sc_image_free(&im); /* twice is fine */

    sc_target t;
    assert_int_equal(sc_target_init(&t, 0, 4), -1);
    assert_int_equal(sc_target_init(&t, 4, 20000), -1);
    assert_null(t.depth);
    assert_int_equal(sc_target_init(&t, 3, 2), 0);
    for (int i = 0; i < 6; i++)
        assert_true(isinf(t.depth[i]) && t.depth[i] > 0.0f);
    sc_target_free(&t);
}

static void test_fill_blit_text(void **state)
{
    (void)state;
    sc_image dst, src;
    assert_int_equal(sc_image_alloc(&dst, 5, 4), 0);
    assert_int_equal(sc_image_alloc(&src, 3, 3), 0);
    sc_image_fill(&dst, 1, 2, 3);
    for (int y = 0; y < 3; y++)
        for (int x = 0; x < 3; x++) {
            uint8_t *p = src.rgb + 3 * (y * 3 + x);
            p[0] = (uint8_t)(10 * y + x);
            p[1] = 100;
            p[2] = 200;
        }
    /* src's (1, 1) lands on dst's (0, 0); only src columns/rows 1..2 are visible. */
    sc_image_blit(&dst, &src, -1, -1);
    /* and src's (0, 0) on dst's (4, 3): only that pixel. */
    sc_image_blit(&dst, &src, 4, 3);
    for (int y = 0; y < 4; y++)
        for (int x = 0; x < 5; x++) {
            const uint8_t *p = px(&dst, x, y);
            if (x < 2 && y < 2) {
                assert_int_equal(p[0], 10 * (y + 1) + (x + 1));
                assert_int_equal(p[1], 100);
            } else if (x == 4 && y == 3) {
                assert_int_equal(p[0], 0);
                assert_int_equal(p[2], 200);
            } else {
                assert_int_equal(p[0], 1);
                assert_int_equal(p[1], 2);
                assert_int_equal(p[2], 3);
            }
        }
    /* Far away and huge offsets: nothing, no overflow. */
    sc_image_blit(&dst, &src, INT32_MAX, 0);
    sc_image_blit(&dst, &src, INT32_MIN, INT32_MIN);
    assert_int_equal(px(&dst, 2, 2)[0], 1);
    sc_image_free(&src);
    sc_image_free(&dst);

    /* Text: '|' is the middle column (x = 2) of all seven rows; at scale 2 a 2x14 bar. */
    sc_image im;
    assert_int_equal(sc_image_alloc(&im, 20, 20), 0);
    sc_image_text(&im, 3, 1, 2, "|", 255, 255, 255);
    int n = 0;
    for (int y = 0; y < 20; y++)
        for (int x = 0; x < 20; x++)
            if (px(&im, x, y)[0]) {
                n++;
                assert_true(x >= 3 + 4 && x < 3 + 6 && y >= 1 && y < 1 + 14);
            }
    assert_int_equal(n, 28);
    /* '-' is the middle row (row 3), five pixels wide: the second glyph starts 6 px on. */
    sc_image_fill(&im, 0, 0, 0);
    sc_image_text(&im, 0, 0, 1, " -", 9, 9, 9);
    n = 0;
    for (int y = 0; y < 20; y++)
        for (int x = 0; x < 20; x++)
            if (px(&im, x, y)[0]) {
                n++;
                assert_int_equal(y, 3);
                assert_true(x >= 6 && x < 11);
            }
    assert_int_equal(n, 5);
    /* Every printable glyph other than space sets something; clipped drawing is harmless. */
    char s[2] = {0, 0};
    for (int c = 33; c < 127; c++) {
        sc_image_fill(&im, 0, 0, 0);
        s[0] = (char)c;
        sc_image_text(&im, 0, 0, 1, s, 255, 0, 0);
        int any = 0;
        for (int i = 0; i < 20 * 20; i++)
            any |= im.rgb[3 * i];
        assert_true(any);
    }
    sc_image_text(&im, -7, -3, 3, "Hello\nworld \x01\xff", 1, 2, 3);
    sc_image_text(&im, INT32_MAX - 2, INT32_MAX - 2, 64, "overflow?", 1, 2, 3);
    sc_image_text(&im, INT32_MIN, 5, 64, "overflow?", 1, 2, 3);
    int tw, th;
    sc_image_text_size("ab\nabc", 2, &tw, &th);
    assert_int_equal(tw, 2 * (2 * 6 + 5));
    assert_int_equal(th, 2 * (8 + 7));
    sc_image_free(&im);
}

static void test_png_roundtrip(void **state)
{
    (void)state;
    tu_rng rng;
    tu_rng_init(&rng, tu_seed() ^ 0x504e47u);
    char path[512], err[512], listing[1024];
    const int sizes[][2] = {{1, 1}, {37, 23}, {256, 3}};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        sc_image im, back;
        assert_int_equal(sc_image_alloc(&im, sizes[k][0], sizes[k][1]), 0);
        for (size_t i = 0; i < 3 * (size_t)im.w * (size_t)im.h; i++)
            im.rgb[i] = (uint8_t)tu_next(&rng);
        snprintf(path, sizeof path, "%s/out.png", tmpdir);
        err[0] = 'x';
        assert_int_equal(sc_image_write_png(&im, path, err, sizeof err), 0);
        assert_string_equal(err, "");
        list_dir(tmpdir, listing, sizeof listing);
        assert_string_equal(listing, "out.png"); /* no temporary file left */
        struct stat st;
        assert_int_equal(stat(path, &st), 0);
        mode_t mask = umask(022);
        umask(mask);
        assert_int_equal(st.st_mode & 0777, 0666 & ~mask); /* a new file: as open(2) makes it */
        assert_int_equal(sc_image_read_png(&back, path, err, sizeof err), 0);
        assert_int_equal(back.w, im.w);
        assert_int_equal(back.h, im.h);
        assert_memory_equal(back.rgb, im.rgb, 3 * (size_t)im.w * (size_t)im.h);
        sc_image_free(&back);
        sc_image_free(&im);
    }
    /* Overwriting replaces the file. */
    sc_image a;
    assert_int_equal(sc_image_alloc(&a, 2, 2), 0);
    sc_image_fill(&a, 7, 8, 9);
    assert_int_equal(sc_image_write_png(&a, path, err, sizeof err), 0);
    sc_image b;
    assert_int_equal(sc_image_read_png(&b, path, err, sizeof err), 0);
    assert_int_equal(b.w, 2);
    assert_memory_equal(b.rgb, a.rgb, 12);
    sc_image_free(&b);
    sc_image_free(&a);
    remove(path);
}

/* Write a PNG of the given libpng colour type straight through libpng (not through the code
 * under test), rows of `channels` bytes a pixel. */
static void write_raw_png(const char *path, int w, int h, int ctype, int channels,
                          const uint8_t *data)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    assert_non_null(png);
    png_infop info = png_create_info_struct(png);
    assert_non_null(info);
    if (setjmp(png_jmpbuf(png)))
        fail_msg("libpng failed writing %s", path);
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, ctype, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h; y++)
        png_write_row(png, (png_const_bytep)(data + (size_t)y * (size_t)w * (size_t)channels));
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    fclose(fp);
}

static void test_png_formats(void **state)
{
    (void)state;
    char path[512], err[512];
    sc_image im;
    /* 8-bit gray: replicated. */
    const uint8_t gray[6] = {0, 50, 100, 150, 200, 255};
    snprintf(path, sizeof path, "%s/gray.png", tmpdir);
    write_raw_png(path, 3, 2, PNG_COLOR_TYPE_GRAY, 1, gray);
    assert_int_equal(sc_image_read_png(&im, path, err, sizeof err), 0);
    assert_int_equal(im.w, 3);
    assert_int_equal(im.h, 2);
    for (int i = 0; i < 6; i++)
        for (int c = 0; c < 3; c++)
            assert_int_equal(im.rgb[3 * i + c], gray[i]);
    sc_image_free(&im);
    remove(path);
    /* RGBA: alpha dropped. */
    const uint8_t rgba[8] = {1, 2, 3, 0, 250, 251, 252, 128};
    snprintf(path, sizeof path, "%s/rgba.png", tmpdir);
    write_raw_png(path, 2, 1, PNG_COLOR_TYPE_RGB_ALPHA, 4, rgba);
    assert_int_equal(sc_image_read_png(&im, path, err, sizeof err), 0);
    assert_int_equal(im.w, 2);
    const uint8_t want[6] = {1, 2, 3, 250, 251, 252};
    assert_memory_equal(im.rgb, want, 6);
    sc_image_free(&im);
    remove(path);

    /* Palette with transparency, 16-bit RGB and 1-bit gray, straight through libpng. */
    snprintf(path, sizeof path, "%s/other.png", tmpdir);
    for (int kind = 0; kind < 3; kind++) {
        FILE *fp = fopen(path, "wb");
        assert_non_null(fp);
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
        png_infop info = png_create_info_struct(png);
        assert_non_null(info);
        if (setjmp(png_jmpbuf(png)))
            fail_msg("libpng failed writing %s", path);
        png_init_io(png, fp);
        if (kind == 0) {
            png_set_IHDR(png, info, 3, 1, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                         PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
            png_color pal[2] = {{10, 20, 30}, {200, 150, 100}};
            png_set_PLTE(png, info, pal, 2);
            png_byte trans[1] = {0};
            png_set_tRNS(png, info, trans, 1, NULL);
            png_write_info(png, info);
            const png_byte row[3] = {0, 1, 0};
            png_write_row(png, row);
        } else if (kind == 1) {
            png_set_IHDR(png, info, 2, 1, 16, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                         PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
            png_write_info(png, info);
            /* big-endian 16-bit samples: 0xFFFF, 0x0000, 0x8080 | 0x0101, 0xFEFE, 0x1212 */
            const png_byte row[12] = {0xFF, 0xFF, 0, 0, 0x80, 0x80, 1, 1, 0xFE, 0xFE, 0x12, 0x12};
            png_write_row(png, row);
        } else {
            png_set_IHDR(png, info, 8, 1, 1, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
                         PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
            png_write_info(png, info);
            const png_byte row[1] = {0xA5}; /* 1 0 1 0 0 1 0 1 */
            png_write_row(png, row);
        }
        png_write_end(png, NULL);
        png_destroy_write_struct(&png, &info);
        fclose(fp);
        assert_int_equal(sc_image_read_png(&im, path, err, sizeof err), 0);
        if (kind == 0) {
            const uint8_t w0[9] = {10, 20, 30, 200, 150, 100, 10, 20, 30};
            assert_int_equal(im.w, 3);
            assert_memory_equal(im.rgb, w0, 9);
        } else if (kind == 1) {
            const uint8_t w1[6] = {255, 0, 128, 1, 254, 18};
            assert_int_equal(im.w, 2);
            assert_memory_equal(im.rgb, w1, 6);
        } else {
            assert_int_equal(im.w, 8);
            for (int i = 0; i < 8; i++)
                for (int c = 0; c < 3; c++)
                    assert_int_equal(im.rgb[3 * i + c], ((0xA5 >> (7 - i)) & 1) ? 255 : 0);
        }
        sc_image_free(&im);
        remove(path);
    }
}

static void test_png_errors(void **state)
{
    (void)state;
    char path[512], err[512], listing[1024];
    sc_image im;
    assert_int_equal(sc_image_alloc(&im, 4, 4), 0);

    /* Directory that does not exist: an error naming the path, nothing created. */
    snprintf(path, sizeof path, "%s/no/such/dir/out.png", tmpdir);
    err[0] = '\0';
    assert_int_equal(sc_image_write_png(&im, path, err, sizeof err), -1);
    assert_true(strncmp(err, path, strlen(path)) == 0);
    assert_true(strlen(err) > strlen(path) + 2);
    list_dir(tmpdir, listing, sizeof listing);
    assert_string_equal(listing, "");

    /* The target is a directory: the temporary file is written, the rename fails, and the
     * temporary file is removed again. */
    snprintf(path, sizeof path, "%s/adir", tmpdir);
    assert_int_equal(mkdir(path, 0755), 0);
    err[0] = '\0';
    assert_int_equal(sc_image_write_png(&im, path, err, sizeof err), -1);
    assert_true(strncmp(err, path, strlen(path)) == 0);
    list_dir(tmpdir, listing, sizeof listing);
    assert_string_equal(listing, "adir");
    rmdir(path);

    /* Bad images and paths. */
    sc_image empty = {0, 0, NULL};
    snprintf(path, sizeof path, "%s/x.png", tmpdir);
    assert_int_equal(sc_image_write_png(&empty, path, err, sizeof err), -1);
    assert_int_equal(sc_image_write_png(NULL, path, err, sizeof err), -1);
    assert_int_equal(sc_image_write_png(&im, NULL, err, sizeof err), -1);
    assert_int_equal(sc_image_write_png(&im, path, NULL, 0), 0); /* no error buffer is fine */
    remove(path);
    list_dir(tmpdir, listing, sizeof listing);
    assert_string_equal(listing, "");

    /* Reading: missing file, not a PNG, a truncated PNG. */
    sc_image back;
    snprintf(path, sizeof path, "%s/missing.png", tmpdir);
    assert_int_equal(sc_image_read_png(&back, path, err, sizeof err), -1);
    assert_null(back.rgb);
    assert_true(strncmp(err, path, strlen(path)) == 0);
    snprintf(path, sizeof path, "%s/text.png", tmpdir);
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    fputs("this is not a PNG file at all\n", fp);
    fclose(fp);
    assert_int_equal(sc_image_read_png(&back, path, err, sizeof err), -1);
    assert_null(back.rgb);
    remove(path);

    sc_image big;
    assert_int_equal(sc_image_alloc(&big, 64, 64), 0);
    tu_rng rng;
    tu_rng_init(&rng, tu_seed() ^ 0x7472756eu);
    for (size_t i = 0; i < 3 * 64 * 64; i++)
        big.rgb[i] = (uint8_t)tu_next(&rng); /* incompressible, so the file is long */
    snprintf(path, sizeof path, "%s/trunc.png", tmpdir);
    assert_int_equal(sc_image_write_png(&big, path, err, sizeof err), 0);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_true(st.st_size > 1000);
    assert_int_equal(truncate(path, st.st_size / 2), 0);
    err[0] = '\0';
    assert_int_equal(sc_image_read_png(&back, path, err, sizeof err), -1);
    assert_null(back.rgb);
    assert_true(strlen(err) > 0);
    remove(path);
    sc_image_free(&big);
    sc_image_free(&im);
}

/* ---- bilinear sampling -------------------------------------------------------------------- */

static void test_bilinear(void **state)
{
    (void)state;
    /* Row 0 (top, v = 3/4 at texel centres): TL = 0, TR = 64; row 1 (bottom, v = 1/4):
     * BL = 128, BR = 255. Channel 1 and 2 carry other values to catch channel mix-ups. */
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 2, 2), 0);
    const uint8_t texels[12] = {0, 10, 20, 64, 30, 40, 128, 50, 60, 255, 70, 80};
    memcpy(tex.rgb, texels, 12);
    struct {
        float u, v, want0, want1;
    } cases[] = {
        {0.25f, 0.75f, 0.0f, 10.0f},                 /* TL centre */
        {0.75f, 0.75f, 64.0f, 30.0f},                /* TR centre */
        {0.25f, 0.25f, 128.0f, 50.0f},               /* BL centre */
        {0.75f, 0.25f, 255.0f, 70.0f},               /* BR centre */
        {0.0f, 1.0f, 0.0f, 10.0f},                   /* top-left corner, clamped */
        {1.0f, 0.0f, 255.0f, 70.0f},                 /* bottom-right corner, clamped */
        {-5.0f, 9.0f, 0.0f, 10.0f},                  /* far outside */
        {0.5f, 0.5f, (0 + 64 + 128 + 255) / 4.0f, 40.0f}, /* centre: mean of four */
        {0.5f, 1.0f, 32.0f, 20.0f},                  /* top edge: TL/TR mean */
        {0.5f, 0.0f, (128 + 255) / 2.0f, 60.0f},     /* bottom edge */
        {0.0f, 0.5f, 64.0f, 30.0f},                  /* left edge: TL/BL mean */
        {1.0f, 0.5f, (64 + 255) / 2.0f, 50.0f},      /* right edge */
        {0.375f, 0.75f, 16.0f, 15.0f},               /* 1/4 of the way TL -> TR */
        {0.25f, 0.625f, 32.0f, 20.0f},               /* 1/4 of the way TL -> BL */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        float rgb[3];
        sc_sample_bilinear(&tex, cases[i].u, cases[i].v, rgb);
        if (fabsf(rgb[0] - cases[i].want0) > 1e-4f || fabsf(rgb[1] - cases[i].want1) > 1e-4f)
            fail_msg("case %zu (u %g, v %g): got %g %g, want %g %g", i, (double)cases[i].u,
                     (double)cases[i].v, (double)rgb[0], (double)rgb[1], (double)cases[i].want0,
                     (double)cases[i].want1);
    }
    float rgb[3];
    sc_sample_bilinear(&tex, NAN, INFINITY, rgb); /* NaN -> 0, inf clamped: (0, 1) = TL */
    assert_true(rgb[0] == 0.0f && rgb[1] == 10.0f);
    sc_sample_bilinear(&tex, 1e30f, -1e30f, rgb);
    assert_true(rgb[0] == 255.0f);
    sc_image_free(&tex);
}

/* ---- coverage ----------------------------------------------------------------------------- */

/* Draw each triangle of the mesh alone (fresh depth) and add its pixels to c. */
static long draw_each(sc_target *t, const float *clip, uint32_t nverts, const uint32_t *idx,
                      uint32_t ntris, cover *c)
{
    long total = 0;
    for (uint32_t k = 0; k < ntris; k++) {
        sc_target_clear(t, 0, 0, 0);
        sc_draw d = {.clip = clip, .nverts = nverts, .idx = idx + 3 * k, .ntris = 1,
                     .flat = {255, 255, 255}, .cull = SC_CULL_NONE};
        long n = sc_raster_draw_cb(t, &d, cover_fn, c);
        assert_true(n >= 0);
        total += n;
    }
    return total;
}

static void test_coverage_quad(void **state)
{
    (void)state;
    const int W = 64, H = 48;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    /* Full-screen quad, split along a diagonal. */
    const float clip[] = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
    cover c;
    cover_init(&c, W, H);
    long n = draw_each(&t, clip, 4, idx, 2, &c);
    assert_int_equal(n, W * H);
    assert_int_equal(c.bad, 0);
    for (int i = 0; i < W * H; i++)
        if (c.count[i] != 1)
            fail_msg("pixel (%d, %d) covered %d times", i % W, i / W, c.count[i]);
    /* The two triangles in one draw (same depth: the depth test passes each pixel once). */
    sc_target_clear(&t, 0, 0, 0);
    sc_draw d = {.clip = clip, .nverts = 4, .idx = idx, .ntris = 2, .flat = {9, 9, 9}};
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    for (int i = 0; i < W * H; i++)
        assert_int_equal(t.color.rgb[3 * i], 9);
    free(c.count);

    /* A jittered grid mesh over (and beyond) the screen, vertices on a quarter-pixel grid so
     * that many pixel centres fall exactly on edges and vertices: every pixel exactly once. */
    tu_rng rng;
    tu_rng_init(&rng, tu_seed() ^ 0x67726964u);
    enum { GX = 9, GY = 7 };
    float gclip[GX * GY * 4];
    uint32_t gidx[(GX - 1) * (GY - 1) * 6];
    for (int round = 0; round < 20; round++) {
        for (int j = 0; j < GY; j++)
            for (int i = 0; i < GX; i++) {
                double xs = (double)i * W / (GX - 1), ys = (double)j * H / (GY - 1);
                if (i > 0 && i < GX - 1)
                    xs += (double)(int)(tu_next(&rng) % 9) * 0.25 - 1.0;
                else
                    xs += (i == 0 ? -2.0 : 2.0);
                if (j > 0 && j < GY - 1)
                    ys += (double)(int)(tu_next(&rng) % 9) * 0.25 - 1.0;
                else
                    ys += (j == 0 ? -2.0 : 2.0);
                if (round % 4 == 0) { /* snap interior vertices to pixel centres */
                    xs = floor(xs) + 0.5;
                    ys = floor(ys) + 0.5;
                }
                double w = (round & 1) ? 2.0 : 1.0;
                clip_from_screen(xs, ys, W, H, 0.25, w, gclip + 4 * (j * GX + i));
            }
        int k = 0;
        for (int j = 0; j + 1 < GY; j++)
            for (int i = 0; i + 1 < GX; i++) {
                uint32_t a = (uint32_t)(j * GX + i), b = a + 1, cc = a + GX, dd = a + GX + 1;
                /* alternate the diagonal and the winding */
                if ((i + j + round) & 1) {
                    uint32_t q[6] = {a, b, dd, a, dd, cc};
                    memcpy(gidx + k, q, sizeof q);
                } else {
                    uint32_t q[6] = {a, cc, b, b, cc, dd};
                    memcpy(gidx + k, q, sizeof q);
                }
                k += 6;
            }
        cover_init(&c, W, H);
        n = draw_each(&t, gclip, GX * GY, gidx, (uint32_t)k / 3, &c);
        assert_int_equal(c.bad, 0);
        for (int i = 0; i < W * H; i++)
            if (c.count[i] != 1)
                fail_msg("round %d: pixel (%d, %d) covered %d times", round, i % W, i / W,
                         c.count[i]);
        assert_int_equal(n, W * H);
        free(c.count);
    }
    sc_target_free(&t);
}

/* The documented rule, worked out from its geometric description in double (exact here):
 * covered iff the centre is strictly inside, or on an edge that is a top edge (horizontal, the
 * third vertex below it) or a left edge (not horizontal, the third vertex right of the line). */
static int oracle_covered(const double v[3][2], double x, double y)
{
    for (int e = 0; e < 3; e++) {
        const double *a = v[e], *b = v[(e + 1) % 3], *c = v[(e + 2) % 3];
        /* side of p and of c relative to the line ab */
        double sp = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
        double sc = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if (sc == 0.0)
            return 0; /* degenerate */
        if (sp * sc > 0.0)
            continue; /* strictly on c's side */
        if (sp * sc < 0.0)
            return 0;
        /* on the line */
        int top_or_left;
        if (a[1] == b[1]) {
            top_or_left = c[1] > a[1];
        } else {
            double xl = a[0] + (c[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            top_or_left = c[0] > xl;
        }
        if (!top_or_left)
            return 0;
    }
    return 1;
}

static void test_coverage_random(void **state)
{
    (void)state;
    const int W = 64, H = 32;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    tu_rng rng;
    tu_rng_init(&rng, tu_seed() ^ 0x74726973u);
    int ties = 0, drawn = 0;
    for (int k = 0; k < 400; k++) {
        double v[3][2];
        float clip[12];
        double w = (k % 3 == 0) ? 4.0 : 1.0;
        int grid = (k % 2) ? 2 : 8; /* half- or eighth-pixel positions */
        int centres = k % 4 == 2;   /* or exactly on pixel centres */
        for (int i = 0; i < 3; i++) {
            v[i][0] = (double)(int)(tu_next(&rng) % (uint64_t)((W + 16) * grid)) / grid - 8.0;
            v[i][1] = (double)(int)(tu_next(&rng) % (uint64_t)((H + 16) * grid)) / grid - 8.0;
            if (k % 5 == 0) { /* small triangles */
                v[i][0] = v[0][0] + (double)(int)(tu_next(&rng) % 17) / 4.0;
                v[i][1] = v[0][1] + (double)(int)(tu_next(&rng) % 17) / 4.0;
            }
            if (centres) {
                v[i][0] = floor(v[i][0]) + 0.5;
                v[i][1] = floor(v[i][1]) + 0.5;
            }
            clip_from_screen(v[i][0], v[i][1], W, H, -0.5, w, clip + 4 * i);
        }
        const uint32_t idx[3] = {0, 1, 2};
        sc_target_clear(&t, 0, 0, 0);
        cover c;
        cover_init(&c, W, H);
        sc_draw d = {.clip = clip, .nverts = 3, .idx = idx, .ntris = 1, .flat = {1, 1, 1}};
        long n = sc_raster_draw_cb(&t, &d, cover_fn, &c);
        long want = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int in = oracle_covered(v, x + 0.5, y + 0.5);
                want += in;
                int got = c.count[y * W + x];
                if (got != in)
                    fail_msg("triangle %d (%g,%g) (%g,%g) (%g,%g): pixel (%d,%d) got %d want %d",
                             k, v[0][0], v[0][1], v[1][0], v[1][1], v[2][0], v[2][1], x, y, got,
                             in);
                /* count centres on an edge, to be sure the tie rule was exercised */
                for (int e = 0; e < 3; e++) {
                    const double *a = v[e], *b = v[(e + 1) % 3];
                    if ((b[0] - a[0]) * (y + 0.5 - a[1]) - (b[1] - a[1]) * (x + 0.5 - a[0]) == 0.0)
                        ties++;
                }
                assert_int_equal(t.color.rgb[3 * (y * W + x)], in);
            }
        assert_int_equal(n, want);
        drawn += want > 0;
        free(c.count);
    }
    if (ties < 200 || drawn < 200)
        fail_msg("only %d centres on edges, %d triangles drawn", ties, drawn);
    sc_target_free(&t);
}

/* ---- perspective-correct texture coordinates -------------------------------------------- */

typedef struct persp {
    double f, aspect, n, far_;
} persp;

/* OpenGL gluPerspective applied to an eye-space point. */
static void project(const persp *p, const double e[3], float clip[4])
{
    double a = (p->far_ + p->n) / (p->n - p->far_), b = 2.0 * p->far_ * p->n / (p->n - p->far_);
    clip[0] = (float)(p->f / p->aspect * e[0]);
    clip[1] = (float)(p->f * e[1]);
    clip[2] = (float)(a * e[2] + b);
    clip[3] = (float)(-e[2]);
}

/* Solve o + u e1 + v e2 = s d for (u, v, s) by Cramer's rule. */
static void ray_plane(const double o[3], const double e1[3], const double e2[3],
                      const double d[3], double *u, double *v, double *s)
{
    /* u e1 + v e2 - s d = -o */
    double m[3][3] = {{e1[0], e2[0], -d[0]}, {e1[1], e2[1], -d[1]}, {e1[2], e2[2], -d[2]}};
    double r[3] = {-o[0], -o[1], -o[2]};
    double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                 m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                 m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    double x[3];
    for (int c = 0; c < 3; c++) {
        double mm[3][3];
        memcpy(mm, m, sizeof mm);
        for (int i = 0; i < 3; i++)
            mm[i][c] = r[i];
        x[c] = (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1]) -
                mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0]) +
                mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0])) /
               det;
    }
    *u = x[0];
    *v = x[1];
    *s = x[2];
}

typedef struct uvcheck {
    const persp *p;
    int W, H;
    const double *o, *e1, *e2;
    double max_uv_err, max_z_err;
    long n;
} uvcheck;

static void true_uvz(const uvcheck *c, int x, int y, double *u, double *v, double *z)
{
    double nx = (x + 0.5) / c->W * 2.0 - 1.0, ny = 1.0 - (y + 0.5) / c->H * 2.0;
    double d[3] = {nx * c->p->aspect / c->p->f, ny / c->p->f, -1.0};
    double s;
    ray_plane(c->o, c->e1, c->e2, d, u, v, &s);
    double ze = -s; /* eye z of the hit point */
    double a = (c->p->far_ + c->p->n) / (c->p->n - c->p->far_);
    double b = 2.0 * c->p->far_ * c->p->n / (c->p->n - c->p->far_);
    *z = (a * ze + b) / -ze;
}

static void uv_fn(void *user, int x, int y, float z, float u, float v)
{
    uvcheck *c = user;
    double tu, tv, tz;
    true_uvz(c, x, y, &tu, &tv, &tz);
    c->max_uv_err = fmax(c->max_uv_err, fmax(fabs((double)u - tu), fabs((double)v - tv)));
    c->max_z_err = fmax(c->max_z_err, fabs((double)z - tz));
    c->n++;
}

static void test_perspective_uv(void **state)
{
    (void)state;
    const int W = 96, H = 64;
    persp p = {1.0 / tan(0.5 * 60.0 * PI / 180.0), (double)W / H, 0.5, 50.0};
    /* A quad on a plane tilted in depth: u runs from z = -2 to z = -7. */
    const double o[3] = {-1.6, -1.1, -2.0}, e1[3] = {3.0, 0.3, -5.0}, e2[3] = {0.0, 2.0, 0.4};
    double corner[4][3];
    const double cuv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    float clip[16], uv[8];
    for (int i = 0; i < 4; i++) {
        for (int k = 0; k < 3; k++)
            corner[i][k] = o[k] + cuv[i][0] * e1[k] + cuv[i][1] * e2[k];
        project(&p, corner[i], clip + 4 * i);
        uv[2 * i] = (float)cuv[i][0];
        uv[2 * i + 1] = (float)cuv[i][1];
    }
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};

    /* A 256x256 texture encoding (u, v): red = column, green = 255 - row, so that bilinear
     * sampling returns red = u * 256 - 1/2 and green = v * 256 - 1/2 (clamped to [0, 255]). */
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 256, 256), 0);
    for (int y = 0; y < 256; y++)
        for (int x = 0; x < 256; x++) {
            uint8_t *q = tex.rgb + 3 * (y * 256 + x);
            q[0] = (uint8_t)x;
            q[1] = (uint8_t)(255 - y);
            q[2] = 77;
        }

    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    uvcheck c = {.p = &p, .W = W, .H = H, .o = o, .e1 = e1, .e2 = e2};
    sc_draw d = {.clip = clip, .uv = uv, .nverts = 4, .idx = idx, .ntris = 2, .tex = &tex,
                 .cull = SC_CULL_BACK_CCW_FRONT};
    long n = sc_raster_draw_cb(&t, &d, uv_fn, &c);
    assert_true(n > W * H / 4);
    assert_int_equal(c.n, n);
    if (c.max_uv_err > 1e-3 || c.max_z_err > 5e-5)
        fail_msg("uv error %g, z error %g", c.max_uv_err, c.max_z_err);

    /* The same through the texture, at every covered pixel: the colour against the true uv. */
    double max_col_err = 0.0;
    long covered = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            if (isinf(t.depth[y * W + x]))
                continue;
            covered++;
            double tu, tv, tz;
            true_uvz(&c, x, y, &tu, &tv, &tz);
            const uint8_t *q = px(&t.color, x, y);
            double wr = fmin(fmax(tu * 256.0 - 0.5, 0.0), 255.0);
            double wg = fmin(fmax(tv * 256.0 - 0.5, 0.0), 255.0);
            max_col_err = fmax(max_col_err, fmax(fabs(q[0] - wr), fabs(q[1] - wg)));
            assert_int_equal(q[2], 77);
        }
    assert_int_equal(covered, n);
    if (max_col_err > 1.0)
        fail_msg("texture colour off by %g (1/256 units)", max_col_err);

    /* The test has teeth: the quad's centre (u = v = 1/2) projects far from the mean of the
     * projected corners, where screen-linear (affine) interpolation would put it. */
    double mid[3];
    for (int k = 0; k < 3; k++)
        mid[k] = o[k] + 0.5 * e1[k] + 0.5 * e2[k];
    float mc[4];
    project(&p, mid, mc);
    double mx = ((double)mc[0] / (double)mc[3] * 0.5 + 0.5) * W, avg = 0.0;
    for (int i = 0; i < 4; i++)
        avg += ((double)clip[4 * i] / (double)clip[4 * i + 3] * 0.5 + 0.5) * W / 4.0;
    assert_true(fabs(mx - avg) > 5.0);

    /* Clamp to edge: texture coordinates (-1 + 3u, -1 + 3v) run outside [0, 1]; the colour is
     * that of the nearest edge texel there. */
    const float uv2[8] = {-1, -1, 2, -1, 2, 2, -1, 2};
    sc_target_clear(&t, 0, 0, 0);
    d.uv = uv2;
    n = sc_raster_draw(&t, &d);
    assert_int_equal(n, covered);
    max_col_err = 0.0;
    int clamped = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            if (isinf(t.depth[y * W + x]))
                continue;
            double tu, tv, tz;
            true_uvz(&c, x, y, &tu, &tv, &tz);
            tu = -1.0 + 3.0 * tu;
            tv = -1.0 + 3.0 * tv;
            clamped += tu < 0.0 || tu > 1.0 || tv < 0.0 || tv > 1.0;
            const uint8_t *q = px(&t.color, x, y);
            double wr = fmin(fmax(tu * 256.0 - 0.5, 0.0), 255.0);
            double wg = fmin(fmax(tv * 256.0 - 0.5, 0.0), 255.0);
            max_col_err = fmax(max_col_err, fmax(fabs(q[0] - wr), fabs(q[1] - wg)));
        }
    assert_true(clamped > n / 2);
    if (max_col_err > 1.0)
        fail_msg("clamped texture colour off by %g", max_col_err);
    sc_target_free(&t);
    sc_image_free(&tex);
}

/* ---- depth ------------------------------------------------------------------------------- */

static void test_depth(void **state)
{
    (void)state;
    const int W = 32, H = 32;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    /* Red at z = 0.5 over the left 3/4 of the screen, blue at z = -0.25 (nearer) over the
     * right 3/4: the overlap (NDC x in [-0.5, 0.5]) must be blue in both orders. */
    float clip[16];
    const double red[4][2] = {{-1, -1}, {0.5, -1}, {0.5, 1}, {-1, 1}};
    const double blue[4][2] = {{-0.5, -1}, {1, -1}, {1, 1}, {-0.5, 1}};
    for (int i = 0; i < 4; i++) {
        float *r = clip + 4 * i;
        r[0] = (float)red[i][0];
        r[1] = (float)red[i][1];
        r[2] = 0.5f;
        r[3] = 1.0f;
    }
    float bclip[16];
    for (int i = 0; i < 4; i++) {
        bclip[4 * i] = (float)blue[i][0];
        bclip[4 * i + 1] = (float)blue[i][1];
        bclip[4 * i + 2] = -0.25f;
        bclip[4 * i + 3] = 1.0f;
    }
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    sc_draw dr = {.clip = clip, .nverts = 4, .idx = idx, .ntris = 2, .flat = {255, 0, 0}};
    sc_draw db = {.clip = bclip, .nverts = 4, .idx = idx, .ntris = 2, .flat = {0, 0, 255}};
    for (int order = 0; order < 2; order++) {
        sc_target_clear(&t, 0, 0, 0);
        long n1 = sc_raster_draw(&t, order ? &db : &dr);
        long n2 = sc_raster_draw(&t, order ? &dr : &db);
        assert_int_equal(n1, 24 * 32);
        /* second draw: all of it if it is the blue one, only the red-only part otherwise */
        assert_int_equal(n2, order ? 8 * 32 : 24 * 32);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                const uint8_t *q = px(&t.color, x, y);
                float z = t.depth[y * W + x];
                if (x < 8) {
                    assert_true(q[0] == 255 && q[2] == 0);
                    assert_true(z == 0.5f);
                } else {
                    assert_true(q[0] == 0 && q[2] == 255);
                    assert_true(z == -0.25f);
                }
            }
    }
    /* Depth varying across a quad: linear in screen space for w = 1; at the centre of column x
     * it is (x + 1/2) / 16 - 1 (z = -1 at the left edge, +1 at the right). */
    const float ramp[16] = {-1, -1, -1, 1, 1, -1, 1, 1, 1, 1, 1, 1, -1, 1, -1, 1};
    sc_target_clear(&t, 0, 0, 0);
    sc_draw dz = {.clip = ramp, .nverts = 4, .idx = idx, .ntris = 2, .flat = {1, 2, 3}};
    assert_int_equal(sc_raster_draw(&t, &dz), W * H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double want = ((x + 0.5) / W) * 2.0 - 1.0;
            assert_true(fabs((double)t.depth[y * W + x] - want) < 1e-6);
        }
    /* Beyond the far plane: nothing. */
    const float far_[12] = {-1, -1, 1.5f, 1, 1, -1, 1.5f, 1, 0, 1, 1.5f, 1};
    sc_target_clear(&t, 0, 0, 0);
    dz.clip = far_;
    dz.ntris = 1;
    assert_int_equal(sc_raster_draw(&t, &dz), 0);
    sc_target_free(&t);
}

/* ---- near-plane clipping ------------------------------------------------------------------ */

typedef struct evert {
    double p[3];
    double uv[2];
} evert;

/* Eye-space clip of a convex polygon against z <= -near (the test's own, independent of the
 * rasterizer's clip-space clipping). */
static int eye_clip(const evert *in, int n, double near_, evert *out)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const evert *a = &in[i], *b = &in[(i + 1) % n];
        double da = -near_ - a->p[2], db = -near_ - b->p[2];
        if (da >= 0)
            out[m++] = *a;
        if ((da >= 0) != (db >= 0)) {
            double s = da / (da - db);
            evert r;
            for (int k = 0; k < 3; k++)
                r.p[k] = a->p[k] + s * (b->p[k] - a->p[k]);
            for (int k = 0; k < 2; k++)
                r.uv[k] = a->uv[k] + s * (b->uv[k] - a->uv[k]);
            out[m++] = r;
        }
    }
    return m;
}

static void test_near_clip(void **state)
{
    (void)state;
    const int W = 80, H = 60;
    persp p = {1.0 / tan(0.5 * 70.0 * PI / 180.0), (double)W / H, 0.5, 40.0};
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 4, 4), 0);
    sc_image_fill(&tex, 200, 100, 50);

    /* Two vertices in front, one behind the eye (w < 0): crosses w = 0 and z = -w. */
    const evert tris[][3] = {
        {{{-1.0, -0.5, -3.0}, {0, 0}}, {{1.2, -0.6, -2.5}, {1, 0}}, {{0.2, 0.8, 1.0}, {0, 1}}},
        {{{-0.3, 0.9, 2.0}, {0, 0}}, {{1.5, -0.4, -4.0}, {1, 0}}, {{-2.0, -1.0, 0.5}, {0, 1}}},
        {{{-3.0, -0.3, -1.0}, {0, 0}}, {{3.0, -0.3, -1.0}, {1, 0}}, {{0.0, -0.3, 3.0}, {0, 1}}},
    };
    for (size_t k = 0; k < sizeof tris / sizeof tris[0]; k++) {
        float clip[12], uv[6];
        for (int i = 0; i < 3; i++) {
            project(&p, tris[k][i].p, clip + 4 * i);
            uv[2 * i] = (float)tris[k][i].uv[0];
            uv[2 * i + 1] = (float)tris[k][i].uv[1];
        }
        const uint32_t idx[3] = {0, 1, 2};
        sc_target_clear(&t, 0, 0, 0);
        cover c;
        cover_init(&c, W, H);
        sc_draw d = {.clip = clip, .uv = uv, .nverts = 3, .idx = idx, .ntris = 1, .tex = &tex};
        long n = sc_raster_draw_cb(&t, &d, cover_fn, &c);
        assert_int_equal(c.bad, 0);
        assert_true(n > 0);
        assert_true(c.umin >= -1e-3 && c.umax <= 1.001 && c.vmin >= -1e-3 && c.vmax <= 1.001);
        assert_true(c.zmin >= -1.0 - 1e-5 && c.zmax <= 1.0);

        /* Oracle: the eye-space clipped polygon, projected in double. */
        evert poly[8];
        int m = eye_clip(tris[k], 3, p.n, poly);
        assert_true(m >= 3);
        double sx[8], sy[8];
        for (int i = 0; i < m; i++) {
            double ze = -poly[i].p[2];
            sx[i] = (p.f / p.aspect * poly[i].p[0] / ze * 0.5 + 0.5) * W;
            sy[i] = (0.5 - p.f * poly[i].p[1] / ze * 0.5) * H;
        }
        double area = 0.0;
        for (int i = 0; i < m; i++)
            area += sx[i] * sy[(i + 1) % m] - sx[(i + 1) % m] * sy[i];
        int sure = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double cx = x + 0.5, cy = y + 0.5, dmin = (double)INFINITY;
                for (int i = 0; i < m; i++) {
                    int j = (i + 1) % m;
                    double ex = sx[j] - sx[i], ey = sy[j] - sy[i];
                    double dist = (ex * (cy - sy[i]) - ey * (cx - sx[i])) / sqrt(ex * ex + ey * ey);
                    if (area < 0)
                        dist = -dist;
                    dmin = fmin(dmin, dist);
                }
                if (fabs(dmin) < 0.02)
                    continue; /* within snapping distance of the outline */
                sure++;
                int want = dmin > 0, got = c.count[y * W + x];
                if (got != want)
                    fail_msg("triangle %zu: pixel (%d,%d) got %d want %d (distance %g)", k, x, y,
                             got, want, dmin);
                float z = t.depth[y * W + x];
                assert_false(isnan(z));
                if (want) {
                    const uint8_t *q = px(&t.color, x, y);
                    assert_int_equal(q[0], 200);
                    assert_int_equal(q[1], 100);
                }
            }
        assert_true(sure > W * H * 9 / 10);
        free(c.count);
    }

    /* Entirely behind the eye, entirely between the eye and the near plane: nothing. */
    const double behind[2][3][3] = {
        {{-1, -1, 1}, {1, -1, 2}, {0, 1, 0.5}},
        {{-0.1, -0.1, -0.2}, {0.1, -0.1, -0.3}, {0, 0.1, -0.1}},
    };
    for (int k = 0; k < 2; k++) {
        float clip[12];
        for (int i = 0; i < 3; i++)
            project(&p, behind[k][i], clip + 4 * i);
        const uint32_t idx[3] = {0, 1, 2};
        sc_target_clear(&t, 0, 0, 0);
        sc_draw d = {.clip = clip, .nverts = 3, .idx = idx, .ntris = 1, .flat = {1, 1, 1}};
        assert_int_equal(sc_raster_draw(&t, &d), 0);
        for (int i = 0; i < W * H; i++)
            assert_true(isinf(t.depth[i]));
    }

    /* w = 0 exactly, negative w with z >= -w, huge and tiny values: no crash, no NaN, and a
     * triangle much larger than the screen in front of it covers it exactly. */
    const float wild[][12] = {
        {-1e30f, -1e30f, 0, 1, 3e30f, -1e30f, 0, 1, -1e30f, 3e30f, 0, 1},
        {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0},
        {1, 1, 5, -1, -1, 1, 5, -1, 0, -1, 5, -1},
        {FLT_MAX, 0, 0, 1e-30f, -FLT_MAX, FLT_MAX, 0, 1e-30f, 0, -FLT_MAX, 0, 1},
        {1e-30f, 1e-30f, 0, 1e-30f, -1e-30f, 1e-30f, 0, 1e-30f, 0, -1e-30f, 0, 1e-30f},
        {0.5f, 0.5f, 0, 1, NAN, 0, 0, 1, 0, 1, 0, 1},
        {0.5f, 0.5f, 0, 1, INFINITY, 0, 0, 1, 0, 1, 0, 1},
    };
    for (size_t k = 0; k < sizeof wild / sizeof wild[0]; k++) {
        const uint32_t idx[3] = {0, 1, 2};
        sc_target_clear(&t, 0, 0, 0);
        cover c;
        cover_init(&c, W, H);
        sc_draw d = {.clip = wild[k], .nverts = 3, .idx = idx, .ntris = 1, .flat = {1, 1, 1}};
        long n = sc_raster_draw_cb(&t, &d, cover_fn, &c);
        assert_true(n >= 0 && n <= W * H);
        assert_int_equal(c.bad, 0);
        for (int i = 0; i < W * H; i++) {
            assert_false(isnan(t.depth[i]));
            assert_true(c.count[i] <= 1);
        }
        if (k == 0)
            assert_int_equal(n, W * H);
        if (k == 1 || k == 2 || k >= 5)
            assert_int_equal(n, 0);
        free(c.count);
    }
    sc_image_free(&tex);
    sc_target_free(&t);
}

/* A floor mesh (y = -1) reaching from behind the eye to far away and far sideways: its edges
 * cross the near plane, w = 0 and the guard band, and triangles sharing a clipped edge must
 * still cover every pixel exactly once. Oracle: the pixel's ray meets the floor in front of
 * the near plane and well inside the mesh (exactly once), or points above the horizon (never). */
static void test_clipped_mesh_coverage(void **state)
{
    (void)state;
    const int W = 64, H = 48;
    persp p = {1.0 / tan(0.5 * 80.0 * PI / 180.0), (double)W / H, 0.5, 5000.0};
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    tu_rng rng;
    tu_rng_init(&rng, tu_seed() ^ 0x666c6f6fu);
    enum { G = 7 };
    float clip[G * G * 4];
    uint32_t idx[(G - 1) * (G - 1) * 6];
    for (int round = 0; round < 12; round++) {
        /* x from -1000 to 1000 and z from +20 (behind) to -1000, interior lines at random */
        double xs[G], zs[G];
        xs[0] = -1000.0;
        xs[G - 1] = 1000.0;
        zs[0] = 20.0;
        zs[G - 1] = -1000.0;
        for (int i = 1; i < G - 1; i++) {
            xs[i] = -30.0 + 60.0 * (double)i / (G - 1) + tu_uniform(&rng, -4.0, 4.0);
            zs[i] = 3.0 - 12.0 * (double)i / (G - 1) + tu_uniform(&rng, -0.9, 0.9);
        }
        for (int j = 0; j < G; j++)
            for (int i = 0; i < G; i++) {
                double e[3] = {xs[i] + 0.3 * zs[j], -1.0, zs[j]};
                project(&p, e, clip + 4 * (j * G + i));
            }
        int k = 0;
        for (int j = 0; j + 1 < G; j++)
            for (int i = 0; i + 1 < G; i++) {
                uint32_t a = (uint32_t)(j * G + i), b = a + 1, c = a + G, dd = a + G + 1;
                if ((i + j + round) & 1) {
                    uint32_t q[6] = {a, b, dd, a, dd, c};
                    memcpy(idx + k, q, sizeof q);
                } else {
                    uint32_t q[6] = {a, c, b, b, c, dd};
                    memcpy(idx + k, q, sizeof q);
                }
                k += 6;
            }
        cover c;
        cover_init(&c, W, H);
        draw_each(&t, clip, G * G, idx, (uint32_t)k / 3, &c);
        assert_int_equal(c.bad, 0);
        int sure = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double nx = (x + 0.5) / W * 2.0 - 1.0, ny = 1.0 - (y + 0.5) / H * 2.0;
                double d[3] = {nx * p.aspect / p.f, ny / p.f, -1.0};
                int got = c.count[y * W + x];
                if (got > 1)
                    fail_msg("round %d: pixel (%d,%d) covered %d times", round, x, y, got);
                int want = -1;
                if (d[1] > 0.0) {
                    want = 0;
                } else if (d[1] < 0.0) {
                    double s = -1.0 / d[1]; /* hit at s * d */
                    double hz = -s, hx = s * d[0];
                    if (hz > -900.0 && fabs(hx - 0.3 * hz) < 900.0)
                        want = 1;
                }
                if (want < 0)
                    continue;
                sure++;
                if (got != want)
                    fail_msg("round %d: pixel (%d,%d) covered %d times, want %d", round, x, y, got,
                             want);
            }
        assert_true(sure > W * H * 9 / 10);
        free(c.count);
    }
    sc_target_free(&t);
}

/* ---- culling ------------------------------------------------------------------------------ */

static void test_culling(void **state)
{
    (void)state;
    const int W = 32, H = 32;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    /* In NDC (y up): (-0.5,-0.5) -> (0.5,-0.5) -> (0,0.5) turns left: counter-clockwise. */
    const float clip[12] = {-0.5f, -0.5f, 0, 1, 0.5f, -0.5f, 0, 1, 0, 0.5f, 0, 1};
    const uint32_t ccw[3] = {0, 1, 2}, cw[3] = {0, 2, 1};
    const struct {
        sc_cull cull;
        int ccw_drawn, cw_drawn;
    } cases[] = {
        {SC_CULL_NONE, 1, 1},
        {SC_CULL_BACK_CCW_FRONT, 1, 0},
        {SC_CULL_BACK_CW_FRONT, 0, 1},
    };
    for (size_t i = 0; i < 3; i++)
        for (int which = 0; which < 2; which++) {
            sc_target_clear(&t, 0, 0, 0);
            sc_draw d = {.clip = clip, .nverts = 3, .idx = which ? cw : ccw, .ntris = 1,
                         .flat = {5, 5, 5}, .cull = cases[i].cull};
            long n = sc_raster_draw(&t, &d);
            int want = which ? cases[i].cw_drawn : cases[i].ccw_drawn;
            if (want) {
                /* Exactly the pixels of the fill rule, for either vertex order. */
                const double sv[3][2] = {{8, 24}, {24, 24}, {16, 8}};
                long cnt = 0;
                for (int y = 0; y < H; y++)
                    for (int x = 0; x < W; x++) {
                        int in = oracle_covered(sv, x + 0.5, y + 0.5);
                        cnt += in;
                        assert_int_equal(px(&t.color, x, y)[0] != 0, in);
                    }
                assert_int_equal(n, cnt);
                assert_true(cnt > 100);
                /* The apex (NDC y = 0.5) is near row 8, the base (y = -0.5) near row 24. */
                int top = 0, bottom = 0;
                for (int x = 0; x < W; x++) {
                    top += px(&t.color, x, 9)[0] != 0;
                    bottom += px(&t.color, x, 23)[0] != 0;
                }
                assert_true(top < 4 && bottom > 12);
            } else {
                assert_int_equal(n, 0);
            }
        }
    sc_target_free(&t);
}

/* ---- per-triangle colours ----------------------------------------------------------------- */

static void test_tri_colors(void **state)
{
    (void)state;
    const int W = 16, H = 16;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 1, 1), 0);
    sc_image_fill(&tex, 10, 20, 30);
    const float clip[] = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    const float uv[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t idx[] = {0, 1, 2, 0, 2, 3}; /* lower-right, upper-left halves */
    const uint8_t colors[6] = {1, 2, 3, 4, 5, 6}, mask[2] = {0, 1};
    sc_draw d = {.clip = clip, .uv = uv, .nverts = 4, .idx = idx, .ntris = 2, .tex = &tex,
                 .tri_color = colors, .tri_mask = mask, .flat = {99, 99, 99}};
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    /* (15, 15) is in the lower-right triangle (textured), (0, 0) in the upper-left (masked). */
    assert_int_equal(px(&t.color, 15, 15)[0], 10);
    assert_int_equal(px(&t.color, 0, 0)[0], 4);
    assert_int_equal(px(&t.color, 0, 0)[2], 6);
    /* No uv, no mask: tri_color everywhere. No uv, no colours: flat. */
    d.uv = NULL;
    d.tex = NULL;
    d.tri_mask = NULL;
    sc_target_clear(&t, 0, 0, 0);
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    assert_int_equal(px(&t.color, 15, 15)[0], 1);
    assert_int_equal(px(&t.color, 0, 0)[0], 4);
    d.tri_color = NULL;
    sc_target_clear(&t, 0, 0, 0);
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    assert_int_equal(px(&t.color, 15, 15)[0], 99);
    sc_image_free(&tex);
    sc_target_free(&t);
}

/* WRAP: the same 2x2 texture as test_bilinear, repeated. Texel centres as there; (u, v) and
 * (u + i, v + j) alike; the neighbour of an edge texel is on the opposite edge, so the corner
 * (0, 1) mixes all four texels and the left edge mixes TL with TR (their mean, 32). */
static void test_bilinear_wrap(void **state)
{
    (void)state;
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 2, 2), 0);
    const uint8_t texels[12] = {0, 10, 20, 64, 30, 40, 128, 50, 60, 255, 70, 80};
    memcpy(tex.rgb, texels, 12);
    struct {
        float u, v, want0;
    } cases[] = {
        {0.25f, 0.75f, 0.0f},    /* TL centre */
        {1.25f, 0.75f, 0.0f},    /* one period right */
        {-0.75f, -0.25f, 0.0f},  /* one period left and down */
        {0.75f, 0.25f, 255.0f},  /* BR centre */
        {0.75f, 3.25f, 255.0f},  /* three periods up */
        {0.0f, 0.75f, 32.0f},    /* the left edge of the top row: TL and (wrapped) TR */
        {1.0f, 0.75f, 32.0f},    /* the right edge: the same place */
        {0.25f, 0.0f, 64.0f},    /* the bottom edge of the left column: BL and (wrapped) TL */
        {0.0f, 0.0f, (0 + 64 + 128 + 255) / 4.0f}, /* a corner: all four */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        float rgb[3];
        sc_sample_bilinear_wrap(&tex, cases[i].u, cases[i].v, rgb);
        if (fabsf(rgb[0] - cases[i].want0) > 1e-4f)
            fail_msg("case %zu (u %g, v %g): got %g, want %g", i, (double)cases[i].u,
                     (double)cases[i].v, (double)rgb[0], (double)cases[i].want0);
    }
    float rgb[3];
    sc_sample_bilinear_wrap(&tex, NAN, INFINITY, rgb); /* both taken as 0: the corner */
    assert_true(fabsf(rgb[0] - (0 + 64 + 128 + 255) / 4.0f) <= 1e-4f);
    sc_sample_bilinear(&tex, 0.0f, 0.75f, rgb); /* clamped, for contrast: TL alone */
    assert_true(rgb[0] == 0.0f);
    sc_image_free(&tex);
}

/* Multitexture: stage 0's texel modulated by stage 1's (and stage 2's), per channel, rounded
 * once: (200, 100, 50) x (128, 255, 0) / 255 = (100.39, 100, 0) -> (100, 100, 0); times
 * (255, 51, 255) / 255 more: (100.39, 20, 0) -> (100, 20, 0). Stage 1 WRAPs: its coordinates
 * far outside [0, 1] sample the same 1x1 texel. */
static void test_multitexture(void **state)
{
    (void)state;
    const int W = 8, H = 8;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    sc_image t0, t1, t2;
    assert_int_equal(sc_image_alloc(&t0, 1, 1), 0);
    assert_int_equal(sc_image_alloc(&t1, 1, 1), 0);
    assert_int_equal(sc_image_alloc(&t2, 1, 1), 0);
    sc_image_fill(&t0, 200, 100, 50);
    sc_image_fill(&t1, 128, 255, 0);
    sc_image_fill(&t2, 255, 51, 255);
    const float clip[] = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    const float uv[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const float far_uv[] = {-7, 3, 9, 3, 9, 12, -7, 12};
    const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
    sc_draw d = {.clip = clip, .uv = uv, .nverts = 4, .idx = idx, .ntris = 2, .tex = &t0};
    d.nmore = 1;
    d.uv_more[0] = far_uv;
    d.tex_more[0] = &t1;
    d.wrap = 1u << 1;
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *p = px(&t.color, x, y);
            if (p[0] != 100 || p[1] != 100 || p[2] != 0)
                fail_msg("(%d, %d): %u %u %u, want 100 100 0", x, y, p[0], p[1], p[2]);
        }
    d.nmore = 2;
    d.uv_more[1] = uv;
    d.tex_more[1] = &t2;
    sc_target_clear(&t, 0, 0, 0);
    assert_int_equal(sc_raster_draw(&t, &d), W * H);
    assert_int_equal(px(&t.color, 3, 4)[0], 100);
    assert_int_equal(px(&t.color, 3, 4)[1], 20);
    assert_int_equal(px(&t.color, 3, 4)[2], 0);
    /* a non-finite coordinate in stage 2 skips its triangle (vertex 1: the lower right) */
    float bad_uv[8];
    memcpy(bad_uv, uv, sizeof bad_uv);
    bad_uv[2] = NAN;
    d.uv_more[1] = bad_uv;
    sc_target_clear(&t, 0, 0, 0);
    assert_int_equal(sc_raster_draw(&t, &d), W * H / 2 - W / 2);
    assert_int_equal(px(&t.color, 7, 7)[0], 0); /* lower right: not drawn */
    assert_int_equal(px(&t.color, 0, 0)[0], 100);
    /* refused: more stages without uv, a stage without its coordinates or texture, too many */
    d.uv_more[1] = uv;
    sc_draw e = d;
    e.uv = NULL;
    assert_int_equal(sc_raster_draw(&t, &e), -1);
    e = d;
    e.uv_more[1] = NULL;
    assert_int_equal(sc_raster_draw(&t, &e), -1);
    e = d;
    e.tex_more[0] = NULL;
    assert_int_equal(sc_raster_draw(&t, &e), -1);
    e = d;
    e.nmore = SC_RASTER_MAX_STAGES;
    assert_int_equal(sc_raster_draw(&t, &e), -1);
    sc_image_free(&t0);
    sc_image_free(&t1);
    sc_image_free(&t2);
    sc_target_free(&t);
}

/* ---- bad input ---------------------------------------------------------------------------- */

static void test_bad_input(void **state)
{
    (void)state;
    const int W = 8, H = 8;
    sc_target t;
    assert_int_equal(sc_target_init(&t, W, H), 0);
    sc_target_clear(&t, 3, 4, 5);
    uint8_t before[8 * 8 * 3];
    memcpy(before, t.color.rgb, sizeof before);
    sc_image tex;
    assert_int_equal(sc_image_alloc(&tex, 2, 2), 0);
    const float clip[] = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    const float uv[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t good[] = {0, 1, 2, 0, 2, 3};
    const uint32_t bad[] = {0, 1, 2, 0, 2, 4}; /* 4 is out of range: nothing, not even tri 0 */
    const uint8_t mask[2] = {1, 1};
    sc_draw base = {.clip = clip, .nverts = 4, .idx = good, .ntris = 2, .flat = {1, 1, 1}};

    sc_draw d = base;
    d.idx = bad;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.nverts = 3;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.clip = NULL;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.idx = NULL;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.uv = uv; /* uv without a texture */
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.tri_mask = mask; /* mask without colours */
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    d = base;
    d.cull = (sc_cull)7;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    assert_int_equal(sc_raster_draw(NULL, &base), -1);
    assert_int_equal(sc_raster_draw(&t, NULL), -1);
    sc_target empty = {0};
    assert_int_equal(sc_raster_draw(&empty, &base), -1);
    assert_memory_equal(t.color.rgb, before, sizeof before);
    for (int i = 0; i < W * H; i++)
        assert_true(isinf(t.depth[i]));

    /* Nothing to draw is not an error; a non-finite triangle is skipped, the rest drawn. */
    d = base;
    d.ntris = 0;
    d.idx = NULL;
    assert_int_equal(sc_raster_draw(&t, &d), 0);
    float clip2[16];
    memcpy(clip2, clip, sizeof clip2);
    clip2[4 * 3 + 3] = NAN; /* vertex 3 is only in the second triangle */
    d = base;
    d.clip = clip2;
    long n = sc_raster_draw(&t, &d);
    assert_true(n > 0 && n < W * H);
    /* non-finite uv: also skipped */
    float uv2[8];
    memcpy(uv2, uv, sizeof uv2);
    uv2[2 * 1] = INFINITY; /* vertex 1: only the first triangle */
    sc_target_clear(&t, 0, 0, 0);
    d = base;
    d.uv = uv2;
    d.tex = &tex;
    n = sc_raster_draw(&t, &d);
    assert_true(n > 0 && n < W * H);
    sc_image bad_tex = {0, 0, NULL};
    d.tex = &bad_tex;
    assert_int_equal(sc_raster_draw(&t, &d), -1);
    sc_image_free(&tex);
    sc_target_free(&t);
}

/* ---- environment map ---------------------------------------------------------------------- */

static uint8_t byte_of(float c)
{
    double q = floor((double)c * 255.0 + 0.5);
    return (uint8_t)(q < 0 ? 0 : q > 255 ? 255 : q);
}

static void test_envmap(void **state)
{
    (void)state;
    const int N = 65; /* odd: one texel centre is exactly (1/2, 1/2) */
    sc_image im;
    assert_int_equal(sc_envmap_sphere(&im, 0), -1);
    assert_int_equal(sc_envmap_sphere(&im, 20000), -1);
    assert_int_equal(sc_envmap_sphere(&im, N), 0);
    assert_int_equal(im.w, N);
    assert_int_equal(im.h, N);

    /* Centre: r = (0, 0, 1), the +z marker, green (0.12, 0.88, 0.12) -> (31, 224, 31). */
    double r[3];
    assert_int_equal(sc_envmap_sphere_dir(0.5, 0.5, r), 1);
    assert_true(r[0] == 0.0 && r[1] == 0.0 && r[2] == 1.0);
    const float zdir[3] = {0, 0, 1};
    float rgb[3];
    sc_env_color(zdir, rgb);
    const uint8_t *q = px(&im, N / 2, N / 2);
    assert_int_equal(q[0], byte_of(rgb[0]));
    assert_int_equal(q[1], byte_of(rgb[1]));
    assert_int_equal(q[2], byte_of(rgb[2]));
    assert_int_equal(q[0], 31);
    assert_int_equal(q[1], 224);
    assert_int_equal(q[2], 31);

    /* Near the rim: r close to (0, 0, -1). */
    assert_int_equal(sc_envmap_sphere_dir(0.5 / N, 0.5, r), 1);
    assert_true(r[2] < -0.9);
    assert_int_equal(sc_envmap_sphere_dir(0.5, 0.999, r), 1);
    assert_true(r[2] < -0.99);

    /* Every texel: black outside the disc, else the environment in the direction the test
     * computes itself; and that direction maps back to the texel centre through GL_SPHERE_MAP. */
    int inside = 0;
    for (int row = 0; row < N; row++)
        for (int i = 0; i < N; i++) {
            double s = (i + 0.5) / N, tt = 1.0 - (row + 0.5) / N;
            double nx = 2 * s - 1, ny = 2 * tt - 1;
            q = px(&im, i, row);
            if (nx * nx + ny * ny > 1.0) {
                assert_int_equal(q[0] | q[1] | q[2], 0);
                continue;
            }
            inside++;
            double nz = sqrt(1 - nx * nx - ny * ny);
            double want[3] = {2 * nz * nx, 2 * nz * ny, 2 * nz * nz - 1};
            double got[3];
            assert_int_equal(sc_envmap_sphere_dir(s, tt, got), 1);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(got[k] - want[k]) < 1e-12);
            double m = 2.0 * sqrt(want[0] * want[0] + want[1] * want[1] +
                                  (want[2] + 1) * (want[2] + 1));
            if (m > 1e-6) {
                assert_true(fabs(want[0] / m + 0.5 - s) < 1e-9);
                assert_true(fabs(want[1] / m + 0.5 - tt) < 1e-9);
            }
            float dir[3] = {(float)want[0], (float)want[1], (float)want[2]};
            sc_env_color(dir, rgb);
            for (int k = 0; k < 3; k++)
                if (abs((int)q[k] - (int)byte_of(rgb[k])) > 1)
                    fail_msg("texel (%d,%d) channel %d: %d vs %d", i, row, k, q[k],
                             byte_of(rgb[k]));
        }
    assert_true(inside > (int)(0.75 * N * N) && inside < (int)(0.8 * N * N));
    assert_int_equal(px(&im, 0, 0)[0] | px(&im, N - 1, N - 1)[1], 0);

    /* Orientation by hand: +x maps to s = 1/2 + 1/(2 sqrt 2) (right of centre), t = 1/2, and is
     * red; -x left of centre, cyan; the zenith +y above the centre (row < N/2), white. */
    const double h = 0.5 / sqrt(2.0);
    const struct {
        double s, t;
        uint8_t rgb[3];
    } marks[] = {
        {0.5 + h, 0.5, {255, 31, 31}},
        {0.5 - h, 0.5, {31, 255, 255}},
        {0.5, 0.5 + h, {255, 255, 255}},
    };
    for (int k = 0; k < 3; k++) {
        int i = (int)(marks[k].s * N), row = (int)((1.0 - marks[k].t) * N);
        q = px(&im, i, row);
        assert_memory_equal(q, marks[k].rgb, 3);
    }

    /* The environment itself: non-unit directions, the ground straight down (checker square
     * (0, 0): the light colour), black for a zero direction. */
    const float down[3] = {0, -3, 0}, zero[3] = {0, 0, 0}, big[3] = {1e20f, 2e20f, -1e20f},
                unit[3] = {0.40824829f, 0.81649658f, -0.40824829f};
    sc_env_color(down, rgb);
    assert_true(fabsf(rgb[0] - 0.80f) < 1e-6f && fabsf(rgb[1] - 0.75f) < 1e-6f &&
                fabsf(rgb[2] - 0.65f) < 1e-6f);
    sc_env_color(zero, rgb);
    assert_true(rgb[0] == 0.0f && rgb[1] == 0.0f && rgb[2] == 0.0f);
    float rgb2[3];
    sc_env_color(big, rgb);
    sc_env_color(unit, rgb2);
    for (int k = 0; k < 3; k++)
        assert_true(fabsf(rgb[k] - rgb2[k]) < 1e-5f && rgb[k] >= 0.0f && rgb[k] <= 1.0f);
    /* Sky above is bluer than the ground below. */
    const float up45[3] = {0.3f, 1.0f, -0.5f}, dn45[3] = {0.3f, -1.0f, -0.5f};
    sc_env_color(up45, rgb);
    sc_env_color(dn45, rgb2);
    assert_true(rgb[2] > rgb[0] && rgb2[2] < rgb2[0]);
    sc_image_free(&im);

    /* A picture, for looking at: the environment map with a label, written next to the
     * build's test logs if TG_RASTER_PICTURE is set. */
    const char *pic = getenv("TG_RASTER_PICTURE");
    if (pic && *pic) {
        assert_int_equal(sc_envmap_sphere(&im, 256), 0);
        sc_image_text(&im, 4, 4, 2, "sphere map", 255, 255, 255);
        char err[512];
        assert_int_equal(sc_image_write_png(&im, pic, err, sizeof err), 0);
        sc_image_free(&im);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_image_alloc),
        cmocka_unit_test(test_fill_blit_text),
        cmocka_unit_test(test_png_roundtrip),
        cmocka_unit_test(test_png_formats),
        cmocka_unit_test(test_png_errors),
        cmocka_unit_test(test_bilinear),
        cmocka_unit_test(test_coverage_quad),
        cmocka_unit_test(test_coverage_random),
        cmocka_unit_test(test_perspective_uv),
        cmocka_unit_test(test_depth),
        cmocka_unit_test(test_near_clip),
        cmocka_unit_test(test_clipped_mesh_coverage),
        cmocka_unit_test(test_culling),
        cmocka_unit_test(test_tri_colors),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_bilinear_wrap),
        cmocka_unit_test(test_multitexture),
        cmocka_unit_test(test_envmap),
    };
    return cmocka_run_group_tests(tests, setup_tmpdir, teardown_tmpdir);
}
