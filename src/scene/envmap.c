/* envmap.c - the procedural environment of envmap.h and its sphere-map image. */
#include "envmap.h"

#include <math.h>
#include <stdint.h>

typedef struct marker {
    double dir[3];
    double cos_radius;
    double rgb[3];
} marker;

static void mix3(double out[3], const double a[3], const double b[3], double f)
{
    for (int i = 0; i < 3; i++)
        out[i] = a[i] + (b[i] - a[i]) * f;
}

void sc_env_color(const float dir[3], float rgb[3])
{
    double d[3] = {(double)dir[0], (double)dir[1], (double)dir[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.0) || !isfinite(len)) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    for (int i = 0; i < 3; i++)
        d[i] /= len;

    /* cos(0.15) and cos(0.08), written out so that no libm call is needed per texel. */
    static const marker markers[] = {
        {{1.0, 0.0, 0.0}, 0.98877107793604224, {1.0, 0.12, 0.12}},  /* +x red */
        {{-1.0, 0.0, 0.0}, 0.98877107793604224, {0.12, 1.0, 1.0}}, /* -x cyan */
        {{0.0, 0.0, 1.0}, 0.98877107793604224, {0.12, 0.88, 0.12}}, /* +z green */
        {{0.0, 0.0, -1.0}, 0.98877107793604224, {1.0, 0.12, 1.0}}, /* -z magenta */
        {{0.0, 1.0, 0.0}, 0.99680170630261944, {1.0, 1.0, 1.0}},  /* +y zenith white */
    };
    double c[3];
    for (size_t m = 0; m < sizeof markers / sizeof markers[0]; m++) {
        const marker *mk = &markers[m];
        double cosang = d[0] * mk->dir[0] + d[1] * mk->dir[1] + d[2] * mk->dir[2];
        if (cosang >= mk->cos_radius) {
            for (int i = 0; i < 3; i++)
                rgb[i] = (float)mk->rgb[i];
            return;
        }
    }

    static const double horizon_sky[3] = {0.80, 0.88, 1.00};
    static const double zenith[3] = {0.15, 0.35, 0.80};
    static const double haze[3] = {0.70, 0.72, 0.75};
    static const double light[3] = {0.80, 0.75, 0.65};
    static const double dark[3] = {0.35, 0.28, 0.20};
    if (d[1] > 0.0) {
        mix3(c, horizon_sky, zenith, sqrt(d[1]));
    } else {
        /* The ray from the origin meets y = -1 at d * (1 / -d.y). */
        double y = -d[1];
        if (y < 1e-9) {
            for (int i = 0; i < 3; i++)
                c[i] = haze[i];
        } else {
            double px = d[0] / y, pz = d[2] / y;
            long long ix = (long long)floor(fmax(fmin(px / 0.5, 1e15), -1e15));
            long long iz = (long long)floor(fmax(fmin(pz / 0.5, 1e15), -1e15));
            const double *sq = ((ix + iz) & 1) ? dark : light;
            /* Fade to haze towards the horizon, where the checker would only alias. */
            double f = y < 0.25 ? 1.0 - y / 0.25 : 0.0;
            mix3(c, sq, haze, f * f);
        }
    }

    /* Sun: disc of 0.1 rad around s = normalize(-0.4, 0.6, 0.7), and a glow out to 0.4 rad. */
    static const double sun[3] = {-0.3980148760839957, 0.5970223141259935, 0.6965260331469924};
    static const double sun_rgb[3] = {1.0, 0.95, 0.6};
    double cs = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    if (cs >= 0.99500416527802577) { /* cos(0.1) */
        for (int i = 0; i < 3; i++)
            rgb[i] = (float)sun_rgb[i];
        return;
    }
    if (cs > 0.92106099400288508) { /* cos(0.4) */
        double g = (cs - 0.92106099400288508) / (0.99500416527802577 - 0.92106099400288508);
        mix3(c, c, sun_rgb, 0.6 * g * g);
    }
    for (int i = 0; i < 3; i++)
        rgb[i] = (float)(c[i] < 0.0 ? 0.0 : c[i] > 1.0 ? 1.0 : c[i]);
}

int sc_envmap_sphere_dir(double s, double t, double r[3])
{
    double nx = 2.0 * s - 1.0, ny = 2.0 * t - 1.0;
    double q = nx * nx + ny * ny;
    if (!(q <= 1.0)) {
        r[0] = r[1] = r[2] = 0.0;
        return 0;
    }
    double nz = sqrt(1.0 - q);
    r[0] = 2.0 * nz * nx;
    r[1] = 2.0 * nz * ny;
    r[2] = 2.0 * nz * nz - 1.0;
    return 1;
}

/* Round c * 255 to the nearest integer (in double, so that the result does not depend on
 * float rounding of the product), clamped to 0..255. */
static uint8_t to_byte(float c)
{
    double q = floor((double)c * 255.0 + 0.5);
    return (uint8_t)(q >= 255.0 ? 255.0 : q <= 0.0 ? 0.0 : q);
}

int sc_envmap_sphere(sc_image *im, int size)
{
    if (sc_image_alloc(im, size, size) != 0)
        return -1;
    for (int row = 0; row < size; row++) {
        double t = 1.0 - ((double)row + 0.5) / (double)size;
        for (int i = 0; i < size; i++) {
            double s = ((double)i + 0.5) / (double)size;
            double r[3];
            uint8_t *p = im->rgb + 3 * ((size_t)row * (size_t)size + (size_t)i);
            if (!sc_envmap_sphere_dir(s, t, r)) {
                p[0] = p[1] = p[2] = 0;
                continue;
            }
            float dir[3] = {(float)r[0], (float)r[1], (float)r[2]};
            float rgb[3];
            sc_env_color(dir, rgb);
            p[0] = to_byte(rgb[0]);
            p[1] = to_byte(rgb[1]);
            p[2] = to_byte(rgb[2]);
        }
    }
    return 0;
}
