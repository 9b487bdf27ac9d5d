/* image.c - RGB8 images, PNG through libpng, and the built-in 5x7 font. */
#include "image.h"
#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <png.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- images ------------------------------------------------------------------------------ */

static int valid_image(const sc_image *im)
{
    return im && im->rgb && im->w >= 1 && im->h >= 1 && im->w <= SC_IMAGE_MAX_DIM &&
           im->h <= SC_IMAGE_MAX_DIM;
}

int sc_image_alloc(sc_image *im, int w, int h)
{
    if (!im)
        return -1;
    im->w = 0;
    im->h = 0;
    im->rgb = NULL;
    if (w < 1 || h < 1 || w > SC_IMAGE_MAX_DIM || h > SC_IMAGE_MAX_DIM)
        return -1;
    uint8_t *p = calloc((size_t)w * (size_t)h, 3);
    if (!p)
        return -1;
    im->w = w;
    im->h = h;
    im->rgb = p;
    return 0;
}

void sc_image_free(sc_image *im)
{
    if (!im)
        return;
    free(im->rgb);
    im->rgb = NULL;
    im->w = 0;
    im->h = 0;
}

void sc_image_fill(sc_image *im, uint8_t r, uint8_t g, uint8_t b)
{
    if (!valid_image(im))
        return;
    size_t n = (size_t)im->w * (size_t)im->h;
    uint8_t *p = im->rgb;
    for (size_t i = 0; i < n; i++) {
        p[3 * i + 0] = r;
        p[3 * i + 1] = g;
        p[3 * i + 2] = b;
    }
}

void sc_image_blit(sc_image *dst, const sc_image *src, int x, int y)
{
    if (!valid_image(dst) || !valid_image(src))
        return;
    /* Clip in 64-bit so that x + src->w cannot overflow. */
    long long x0 = x, y0 = y, x1 = (long long)x + src->w, y1 = (long long)y + src->h;
    if (x0 < 0)
        x0 = 0;
    if (y0 < 0)
        y0 = 0;
    if (x1 > dst->w)
        x1 = dst->w;
    if (y1 > dst->h)
        y1 = dst->h;
    if (x0 >= x1 || y0 >= y1)
        return;
    size_t n = (size_t)(x1 - x0) * 3;
    for (long long yy = y0; yy < y1; yy++) {
        const uint8_t *s = src->rgb + 3 * ((size_t)(yy - y) * (size_t)src->w + (size_t)(x0 - x));
        uint8_t *d = dst->rgb + 3 * ((size_t)yy * (size_t)dst->w + (size_t)x0);
        memmove(d, s, n);
    }
}

/* ---- PNG --------------------------------------------------------------------------------- */

static void set_err(char *err, size_t errlen, const char *path, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    char reason[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    snprintf(err, errlen, "%s: %s", path ? path : "(null)", reason);
}

/* libpng reports errors through this (then longjmps back to our setjmp); the message is kept
 * for the caller. Warnings are dropped. */
typedef struct png_errbox {
    char msg[200];
} png_errbox;

static void png_error_cb(png_structp png, png_const_charp msg)
{
    png_errbox *box = png_get_error_ptr(png);
    if (box)
        snprintf(box->msg, sizeof box->msg, "%s", msg ? msg : "unknown error");
    png_longjmp(png, 1);
}

static void png_warning_cb(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* Encode im to fp. Returns 0, or -1 with the libpng message in box. Kept in its own function
 * so that nothing the error path needs is modified between setjmp and longjmp. */
static int png_encode(FILE *fp, const sc_image *im, png_errbox *box)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, box, png_error_cb,
                                              png_warning_cb);
    if (!png) {
        snprintf(box->msg, sizeof box->msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        snprintf(box->msg, sizeof box->msg, "out of memory");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)im->w, (png_uint_32)im->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < im->h; y++)
        png_write_row(png, im->rgb + 3 * (size_t)y * (size_t)im->w);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int sc_image_write_png(const sc_image *im, const char *path, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!path || !*path) {
        set_err(err, errlen, path ? path : "(null)", "no path");
        return -1;
    }
    if (!valid_image(im)) {
        set_err(err, errlen, path, "invalid image");
        return -1;
    }
    sc_out out;
    if (sc_out_open(&out, path, err, errlen) != 0)
        return -1;
    png_errbox box = {{0}};
    if (png_encode(out.f, im, &box) != 0) {
        set_err(err, errlen, path, "libpng: %s", box.msg);
        sc_out_abort(&out);
        return -1;
    }
    return sc_out_commit(&out, err, errlen);
}

/* Decode fp (signature already consumed) into a freshly allocated RGB8 buffer. Returns 0 with
 * *out, *w, *h set, or -1 with the reason in box. The buffers the error path frees live in
 * volatile locals because they are assigned after setjmp. */
static int png_decode(FILE *fp, uint8_t **out, int *w, int *h, png_errbox *box)
{
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, box, png_error_cb,
                                             png_warning_cb);
    if (!png) {
        snprintf(box->msg, sizeof box->msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        snprintf(box->msg, sizeof box->msg, "out of memory");
        return -1;
    }
    uint8_t *volatile pix = NULL;
    png_bytep *volatile rows = NULL;
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        free(rows);
        free(pix);
        return -1;
    }
    png_init_io(png, fp);
    png_set_sig_bytes(png, 8);
    png_set_user_limits(png, SC_IMAGE_MAX_DIM, SC_IMAGE_MAX_DIM);
    png_read_info(png, info);

    png_uint_32 pw = 0, ph = 0;
    int depth = 0, ctype = 0, interlace = 0;
    png_get_IHDR(png, info, &pw, &ph, &depth, &ctype, &interlace, NULL, NULL);
    if (pw < 1 || ph < 1 || pw > SC_IMAGE_MAX_DIM || ph > SC_IMAGE_MAX_DIM)
        png_error(png, "image size out of range");
    if (ctype == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    if (depth == 16) {
#ifdef PNG_READ_SCALE_16_TO_8_SUPPORTED
        png_set_scale_16(png);
#else
        png_set_strip_16(png);
#endif
    }
    /* Palette expansion also turns a tRNS chunk into an alpha channel: drop it as well. */
    if ((ctype & PNG_COLOR_MASK_ALPHA) ||
        (ctype == PNG_COLOR_TYPE_PALETTE && png_get_valid(png, info, PNG_INFO_tRNS)))
        png_set_strip_alpha(png);
    if (ctype == PNG_COLOR_TYPE_GRAY || ctype == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    (void)png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_bit_depth(png, info) != 8 || png_get_channels(png, info) != 3 ||
        png_get_rowbytes(png, info) != 3 * (size_t)pw)
        png_error(png, "unsupported pixel format");

    pix = malloc((size_t)pw * (size_t)ph * 3);
    rows = malloc((size_t)ph * sizeof *rows);
    if (!pix || !rows)
        png_error(png, "out of memory");
    for (png_uint_32 y = 0; y < ph; y++)
        rows[y] = pix + 3 * (size_t)y * (size_t)pw;
    png_read_image(png, rows);
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    *out = pix;
    *w = (int)pw;
    *h = (int)ph;
    return 0;
}

int sc_image_read_png(sc_image *im, const char *path, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (im) {
        im->w = 0;
        im->h = 0;
        im->rgb = NULL;
    }
    if (!im || !path || !*path) {
        set_err(err, errlen, path ? path : "(null)", "invalid argument");
        return -1;
    }
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        set_err(err, errlen, path, "%s", strerror(errno));
        return -1;
    }
    unsigned char sig[8];
    if (fread(sig, 1, sizeof sig, fp) != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0) {
        set_err(err, errlen, path, "not a PNG file");
        fclose(fp);
        return -1;
    }
    png_errbox box = {{0}};
    uint8_t *pix = NULL;
    int w = 0, h = 0;
    int rc = png_decode(fp, &pix, &w, &h, &box);
    fclose(fp);
    if (rc != 0) {
        set_err(err, errlen, path, "libpng: %s", box.msg);
        return -1;
    }
    im->w = w;
    im->h = h;
    im->rgb = pix;
    return 0;
}

/* ---- text -------------------------------------------------------------------------------- */

/* 5x7 glyphs for ASCII 32..126, drawn for this file: one byte a row, top row first, bit 4 the
 * leftmost column. */
static const uint8_t font5x7[95][7] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}, /* space */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}, /* ! */
    {0x0A, 0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00}, /* " */
    {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}, /* # */
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04}, /* $ */
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}, /* % */
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D}, /* & */
    {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}, /* ' */
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}, /* ( */
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}, /* ) */
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}, /* * */
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}, /* + */
    {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}, /* , */
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}, /* - */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}, /* . */
    {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}, /* / */
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, /* 0 */
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* 1 */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, /* 2 */
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}, /* 3 */
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, /* 4 */
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}, /* 5 */
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, /* 6 */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, /* 7 */
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, /* 8 */
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}, /* 9 */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}, /* : */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}, /* ; */
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}, /* < */
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}, /* = */
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}, /* > */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}, /* ? */
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E}, /* @ */
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* A */
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}, /* B */
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, /* C */
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}, /* D */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, /* E */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}, /* F */
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, /* G */
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* H */
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* I */
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}, /* J */
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, /* K */
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}, /* L */
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, /* M */
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}, /* N */
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* O */
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}, /* P */
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, /* Q */
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}, /* R */
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, /* S */
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* T */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* U */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* V */
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, /* W */
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}, /* X */
    {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}, /* Y */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}, /* Z */
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}, /* [ */
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00}, /* backslash */
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}, /* ] */
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}, /* ^ */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}, /* _ */
    {0x08, 0x04, 0x02, 0x00, 0x00, 0x00, 0x00}, /* ` */
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}, /* a */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}, /* b */
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}, /* c */
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}, /* d */
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}, /* e */
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}, /* f */
    {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E}, /* g */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}, /* h */
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}, /* i */
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}, /* j */
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}, /* k */
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* l */
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}, /* m */
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}, /* n */
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}, /* o */
    {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}, /* p */
    {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01}, /* q */
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}, /* r */
    {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}, /* s */
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}, /* t */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}, /* u */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* v */
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}, /* w */
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}, /* x */
    {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}, /* y */
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}, /* z */
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02}, /* { */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* | */
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08}, /* } */
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00}, /* ~ */
};

static const uint8_t *glyph(unsigned char c)
{
    if (c < 32 || c > 126)
        c = '?';
    return font5x7[c - 32];
}

static int clamp_scale(int scale)
{
    return scale < 1 ? 1 : scale > 64 ? 64 : scale;
}

static void fill_rect(sc_image *im, long long x0, long long y0, long long x1, long long y1,
                      uint8_t r, uint8_t g, uint8_t b)
{
    if (x0 < 0)
        x0 = 0;
    if (y0 < 0)
        y0 = 0;
    if (x1 > im->w)
        x1 = im->w;
    if (y1 > im->h)
        y1 = im->h;
    for (long long y = y0; y < y1; y++) {
        uint8_t *p = im->rgb + 3 * ((size_t)y * (size_t)im->w + (size_t)x0);
        for (long long x = x0; x < x1; x++, p += 3) {
            p[0] = r;
            p[1] = g;
            p[2] = b;
        }
    }
}

void sc_image_text(sc_image *im, int x, int y, int scale, const char *s, uint8_t r, uint8_t g,
                   uint8_t b)
{
    if (!valid_image(im) || !s)
        return;
    scale = clamp_scale(scale);
    /* Positions in 64-bit: a long string far off the image cannot overflow. */
    long long cx = x, cy = y;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '\n') {
            cx = x;
            cy += (long long)SC_FONT_LINE * scale;
            continue;
        }
        if (cx < im->w && cy < im->h && cx + (long long)SC_FONT_W * scale > 0 &&
            cy + (long long)SC_FONT_H * scale > 0) {
            const uint8_t *gl = glyph(*p);
            for (int row = 0; row < SC_FONT_H; row++)
                for (int col = 0; col < SC_FONT_W; col++)
                    if (gl[row] & (0x10u >> col))
                        fill_rect(im, cx + (long long)col * scale, cy + (long long)row * scale,
                                  cx + (long long)(col + 1) * scale,
                                  cy + (long long)(row + 1) * scale, r, g, b);
        }
        cx += (long long)SC_FONT_ADVANCE * scale;
    }
}

void sc_image_text_size(const char *s, int scale, int *w, int *h)
{
    long long cols = 0, maxcols = 0, lines = 0;
    scale = clamp_scale(scale);
    if (s && *s) {
        lines = 1;
        for (const char *p = s; *p; p++) {
            if (*p == '\n') {
                lines++;
                cols = 0;
            } else if (++cols > maxcols) {
                maxcols = cols;
            }
        }
    }
    long long ww = maxcols ? (maxcols - 1) * SC_FONT_ADVANCE + SC_FONT_W : 0;
    long long hh = lines ? (lines - 1) * SC_FONT_LINE + SC_FONT_H : 0;
    ww *= scale;
    hh *= scale;
    if (w)
        *w = ww > INT_MAX ? INT_MAX : (int)ww;
    if (h)
        *h = hh > INT_MAX ? INT_MAX : (int)hh;
}
