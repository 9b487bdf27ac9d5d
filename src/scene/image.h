/* image.h - RGB8 images for the scene layer: allocation, fill, blit, PNG write and read through
 * libpng, and a tiny built-in bitmap font for labels on pictures. */
#ifndef SC_IMAGE_H
#define SC_IMAGE_H

#include <stddef.h>
#include <stdint.h>

/* w x h pixels, rows top to bottom, 3 bytes (R, G, B) a pixel, no padding between rows:
 * pixel (x, y) is at rgb + 3 * ((size_t)y * w + x). */
typedef struct sc_image {
    int w, h;
    uint8_t *rgb;
} sc_image;

/* Largest width or height sc_image_alloc (and so sc_image_read_png) accepts. */
#define SC_IMAGE_MAX_DIM 16384

/* Allocate a w x h image, contents zero (black). Returns 0, or -1 if w or h is outside
 * 1..SC_IMAGE_MAX_DIM or memory runs out; on -1 *im is {0, 0, NULL}. */
int sc_image_alloc(sc_image *im, int w, int h);
/* Free the pixels and reset *im to {0, 0, NULL}. NULL and already-freed images are fine. */
void sc_image_free(sc_image *im);
/* Set every pixel to (r, g, b). */
void sc_image_fill(sc_image *im, uint8_t r, uint8_t g, uint8_t b);
/* Copy src into dst with src's top-left pixel at (x, y) of dst, clipped to dst (x, y may be
 * negative or beyond dst). dst and src must not share pixels. */
void sc_image_blit(sc_image *dst, const sc_image *src, int x, int y);

/* Write im as an 8-bit RGB PNG through libpng, by the rules of outfile.h (sc_out_open): a
 * regular file (or a new one, or the target of a symbolic link) is staged in
 * "TARGET.tmp.XXXXXX" beside it, fsync'ed and renamed onto it, keeping an existing file's
 * permission bits (a new file gets 0666 & ~umask); a FIFO or a device is written directly. On
 * any failure the temporary file is removed and a regular target is untouched. Returns 0, or -1
 * with "path: reason" in err (if err != NULL and errlen > 0; always NUL-terminated). */
int sc_image_write_png(const sc_image *im, const char *path, char *err, size_t errlen);
/* Read a PNG into *im (allocated here; free with sc_image_free). Accepted: every PNG colour type
 * and bit depth libpng decodes (gray, gray+alpha, palette, RGB, RGBA; 1..16 bits), converted to
 * RGB8: gray replicated, palette expanded, 16-bit channels reduced to 8 bits, alpha dropped
 * (not composited). Returns 0, or -1 with "path: reason" in err; on -1 *im is {0, 0, NULL}. */
int sc_image_read_png(sc_image *im, const char *path, char *err, size_t errlen);

/* Glyph cell of sc_image_text in unscaled pixels: 5x7 glyphs in a 6x8 cell. */
#define SC_FONT_W 5
#define SC_FONT_H 7
#define SC_FONT_ADVANCE 6
#define SC_FONT_LINE 8
/* Draw s with the top-left of its first glyph at (x, y), each font pixel a scale x scale block
 * (scale < 1 is taken as 1, > 64 as 64), clipped to the image. ASCII 32..126 have glyphs; '\n'
 * starts a new line (x back to the start, y down by SC_FONT_LINE * scale); any other byte is
 * drawn as '?'. Only set glyph pixels are written (transparent background). */
void sc_image_text(sc_image *im, int x, int y, int scale, const char *s, uint8_t r, uint8_t g,
                   uint8_t b);
/* Width and height in pixels of the box sc_image_text covers for s at scale (widest line). */
void sc_image_text_size(const char *s, int scale, int *w, int *h);

#endif
