/* envmap.h - a procedural environment and its sphere-map image (OpenGL GL_SPHERE_MAP).
 *
 * The environment is a function of an eye-space direction d (x right, y up, z towards the
 * viewer: the OpenGL eye looks along -z), normalized first:
 *   - markers (discs of angular radius 0.15 rad, drawn over everything else) on the four
 *     horizontal axes: +x red (1, 0.12, 0.12), -x cyan (0.12, 1, 1), +z green
 *     (0.12, 0.88, 0.12), -z magenta (1, 0.12, 1); and a small white disc (0.08 rad) at the
 *     zenith +y; in 8 bits (255, 31, 31), (31, 255, 255), (31, 224, 31), (255, 31, 255);
 *   - a sun disc of angular radius 0.1 rad around normalize(-0.4, 0.6, 0.7) (pale yellow
 *     (1, 0.95, 0.6)) with a soft glow around it;
 *   - above the horizon (d.y > 0) a sky gradient from (0.80, 0.88, 1.00) at the horizon to
 *     (0.15, 0.35, 0.80) at the zenith;
 *   - below (d.y <= 0) a checkered ground: the plane y = -1 seen from the origin, squares of
 *     side 0.5 in x and z, (0.80, 0.75, 0.65) and (0.35, 0.28, 0.20), fading into the horizon
 *     colour (0.70, 0.72, 0.75) as d.y -> 0.
 * Channels are in [0, 1]. A zero or non-finite direction gives black.
 *
 * The sphere map: texel (i, row) of a size x size image has its centre at s = (i + 0.5)/size,
 * t = 1 - (row + 0.5)/size (t up: row 0 is t near 1). With (nx, ny) = (2s - 1, 2t - 1), texels
 * with nx^2 + ny^2 > 1 are black; the others show the environment in the direction
 * r = (2 nz nx, 2 nz ny, 2 nz^2 - 1), nz = sqrt(1 - nx^2 - ny^2), the reflection of the view
 * vector off a sphere with normal n (so the centre shows +z, the rim -z). This is the inverse
 * of GL_SPHERE_MAP's s = rx/m + 1/2, t = ry/m + 1/2, m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2).
 * Colours are rounded to the nearest of 0..255 (c * 255, rounded half up). */
#ifndef SC_ENVMAP_H
#define SC_ENVMAP_H

#include "image.h"

/* Allocate *im (size x size, size in 1..SC_IMAGE_MAX_DIM) and fill it with the sphere map of
 * the environment. Returns 0, or -1 (bad size or out of memory; *im then {0, 0, NULL}). Free
 * with sc_image_free. */
int sc_envmap_sphere(sc_image *im, int size);
/* The eye-space reflection direction shown by the texel centre (s, t) of a sphere map
 * (s, t in [0, 1], t up). Returns 1 with r set if (s, t) is inside the unit disc, else 0 and
 * r = (0, 0, 0). */
int sc_envmap_sphere_dir(double s, double t, double r[3]);
/* The environment itself (dir need not be unit length). */
void sc_env_color(const float dir[3], float rgb[3]);

#endif
