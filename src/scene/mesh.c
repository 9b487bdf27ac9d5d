/* mesh.c - built-in meshes (torus, sphere, skinned cylinder), allocation, freeing, normals.
 * The teapot is in teapot.c, OBJ loading in obj.cc. Conventions in mesh.h. */
#include "mesh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SC_PI 3.14159265358979323846

void sc_mesh_errorf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

/* 64-byte aligned, size rounded up to a multiple of 64 (callers keep n far below SIZE_MAX). */
static void *sc_alloc64(size_t n)
{
    size_t sz = (n + 63u) & ~(size_t)63u;
    void *p = NULL;
    if (sz == 0)
        sz = 64;
    if (posix_memalign(&p, 64, sz) != 0)
        return NULL;
    return p;
}

void sc_mesh_free(sc_mesh *m)
{
    if (!m)
        return;
    free(m->x);
    free(m->y);
    free(m->z);
    free(m->nx);
    free(m->ny);
    free(m->nz);
    free(m->u);
    free(m->v);
    for (int i = 0; i < 3; i++)
        free(m->w[i]);
    free(m->idx);
    memset(m, 0, sizeof *m);
}

void sc_mesh_cylindrical_uv(sc_mesh *m)
{
    if (!m || !m->u || !m->v || m->nverts == 0)
        return;
    double ylo = (double)m->y[0], yhi = ylo;
    for (uint32_t i = 1; i < m->nverts; i++) {
        double y = (double)m->y[i];
        ylo = y < ylo ? y : ylo;
        yhi = y > yhi ? y : yhi;
    }
    for (uint32_t i = 0; i < m->nverts; i++) {
        double th = atan2(-(double)m->z[i], (double)m->x[i]); /* -pi..pi, 0 at +x */
        double u = th / (2.0 * SC_PI);
        if (u < 0.0)
            u += 1.0;
        float uf = (float)u;
        m->u[i] = uf < 1.0f ? uf : 0.0f; /* u just below 1 may round to 1 */
        m->v[i] = yhi > ylo ? (float)(((double)m->y[i] - ylo) / (yhi - ylo)) : 0.0f;
    }
}

int sc_mesh_alloc(sc_mesh *m, uint64_t nverts, uint64_t ntris, uint32_t nweights,
                  const char *what, char *err, size_t errlen)
{
    if (!what)
        what = "mesh";
    if (!m) {
        sc_mesh_errorf(err, errlen, "%s: mesh pointer is NULL", what);
        return -1;
    }
    memset(m, 0, sizeof *m);
    if (nverts == 0 || ntris == 0) {
        sc_mesh_errorf(err, errlen, "%s: empty mesh (%llu vertices, %llu triangles)", what,
                       (unsigned long long)nverts, (unsigned long long)ntris);
        return -1;
    }
    if (nverts > SC_MESH_MAX_VERTS) {
        sc_mesh_errorf(err, errlen, "%s: %llu vertices exceed the limit of %u", what,
                       (unsigned long long)nverts, (unsigned)SC_MESH_MAX_VERTS);
        return -1;
    }
    if (ntris > UINT32_MAX / 3u || ntris * 3u * sizeof(uint32_t) > (uint64_t)SIZE_MAX / 2u) {
        sc_mesh_errorf(err, errlen, "%s: %llu triangles are too many (3 * triangles must fit in "
                       "32 bits)", what, (unsigned long long)ntris);
        return -1;
    }
    if (nweights > 3) {
        sc_mesh_errorf(err, errlen, "%s: %u blend weights (at most 3)", what, (unsigned)nweights);
        return -1;
    }
    size_t fbytes = (size_t)nverts * sizeof(float);
    m->x = sc_alloc64(fbytes);
    m->y = sc_alloc64(fbytes);
    m->z = sc_alloc64(fbytes);
    m->nx = sc_alloc64(fbytes);
    m->ny = sc_alloc64(fbytes);
    m->nz = sc_alloc64(fbytes);
    m->u = sc_alloc64(fbytes);
    m->v = sc_alloc64(fbytes);
    m->idx = sc_alloc64((size_t)ntris * 3u * sizeof(uint32_t));
    int ok = m->x && m->y && m->z && m->nx && m->ny && m->nz && m->u && m->v && m->idx;
    if (ok) {
        memset(m->u, 0, fbytes);
        memset(m->v, 0, fbytes);
    }
    for (uint32_t i = 0; i < nweights; i++) {
        m->w[i] = sc_alloc64(fbytes);
        ok = ok && m->w[i];
    }
    if (!ok) {
        sc_mesh_free(m);
        sc_mesh_errorf(err, errlen, "%s: out of memory (%llu vertices, %llu triangles)", what,
                       (unsigned long long)nverts, (unsigned long long)ntris);
        return -1;
    }
    m->nverts = (uint32_t)nverts;
    m->ntris = (uint32_t)ntris;
    m->nweights = nweights;
    return 0;
}

int sc_mesh_compute_normals(sc_mesh *m)
{
    size_t n = m->nverts;
    double *acc = calloc(n ? n * 3u : 1u, sizeof *acc);
    if (!acc)
        return -1;
    for (uint32_t t = 0; t < m->ntris; t++) {
        uint32_t ia = m->idx[3 * t], ib = m->idx[3 * t + 1], ic = m->idx[3 * t + 2];
        double ax = (double)m->x[ia], ay = (double)m->y[ia], az = (double)m->z[ia];
        double e1x = (double)m->x[ib] - ax, e1y = (double)m->y[ib] - ay,
               e1z = (double)m->z[ib] - az;
        double e2x = (double)m->x[ic] - ax, e2y = (double)m->y[ic] - ay,
               e2z = (double)m->z[ic] - az;
        /* |cross| = twice the area: summing unnormalized normals weights them by area. */
        double cx = e1y * e2z - e1z * e2y;
        double cy = e1z * e2x - e1x * e2z;
        double cz = e1x * e2y - e1y * e2x;
        uint32_t tri[3] = {ia, ib, ic};
        for (int k = 0; k < 3; k++) {
            acc[3 * (size_t)tri[k]] += cx;
            acc[3 * (size_t)tri[k] + 1] += cy;
            acc[3 * (size_t)tri[k] + 2] += cz;
        }
    }
    for (size_t v = 0; v < n; v++) {
        double cx = acc[3 * v], cy = acc[3 * v + 1], cz = acc[3 * v + 2];
        double len = sqrt(cx * cx + cy * cy + cz * cz);
        if (len > 0.0 && isfinite(len)) {
            m->nx[v] = (float)(cx / len);
            m->ny[v] = (float)(cy / len);
            m->nz[v] = (float)(cz / len);
        } else {
            m->nx[v] = 0.0f;
            m->ny[v] = 0.0f;
            m->nz[v] = 1.0f;
        }
    }
    free(acc);
    return 0;
}

/* --- validation ----------------------------------------------------------------------------- */

static int check_size(const char *what, const char *pname, float v, char *err, size_t errlen)
{
    if (!isfinite(v) || !(v > 0.0f)) {
        sc_mesh_errorf(err, errlen, "%s: %s must be finite and > 0 (got %g)", what, pname,
                       (double)v);
        return -1;
    }
    return 0;
}

static int check_range(const char *what, const char *pname, int v, int lo, int hi, char *err,
                       size_t errlen)
{
    if (v < lo || v > hi) {
        sc_mesh_errorf(err, errlen, "%s: %s must be in %d..%d (got %d)", what, pname, lo, hi, v);
        return -1;
    }
    return 0;
}

/* --- torus ---------------------------------------------------------------------------------- */

int sc_mesh_torus(sc_mesh *m, float major, float minor, int segments, int rings, char *err,
                  size_t errlen)
{
    if (!m) {
        sc_mesh_errorf(err, errlen, "torus: mesh pointer is NULL");
        return -1;
    }
    memset(m, 0, sizeof *m);
    if (check_size("torus", "major radius", major, err, errlen) ||
        check_size("torus", "minor radius", minor, err, errlen) ||
        check_range("torus", "segments", segments, 3, SC_MESH_MAX_SEGMENTS, err, errlen) ||
        check_range("torus", "rings", rings, 3, SC_MESH_MAX_RINGS, err, errlen))
        return -1;
    if (!(minor < major)) {
        sc_mesh_errorf(err, errlen, "torus: minor radius %g must be smaller than major radius %g "
                       "(the tube would intersect itself)", (double)minor, (double)major);
        return -1;
    }
    uint64_t nv = (uint64_t)segments * (uint64_t)rings;
    if (sc_mesh_alloc(m, nv, 2u * nv, 0, "torus", err, errlen))
        return -1;
    double R = (double)major, r = (double)minor;
    uint32_t S = (uint32_t)segments, N = (uint32_t)rings;
    for (uint32_t i = 0; i < S; i++) {
        double th = 2.0 * SC_PI * (double)i / (double)S;
        double ct = cos(th), st = sin(th); /* d = (ct, 0, -st): CCW seen from +y */
        for (uint32_t j = 0; j < N; j++) {
            double ph = 2.0 * SC_PI * (double)j / (double)N;
            double cp = cos(ph), sp = sin(ph);
            uint32_t v = i * N + j;
            m->x[v] = (float)((R + r * cp) * ct);
            m->y[v] = (float)(r * sp);
            m->z[v] = (float)(-(R + r * cp) * st);
            m->nx[v] = (float)(cp * ct);
            m->ny[v] = (float)sp;
            m->nz[v] = (float)(-cp * st);
            m->u[v] = (float)((double)i / (double)S);
            m->v[v] = (float)((double)j / (double)N);
        }
    }
    /* (i, j) -> (i+1, j) follows d/dtheta, (i, j) -> (i, j+1) d/dphi; their cross product
     * points out of the tube, so (a, b, c) = ((i,j), (i+1,j), (i,j+1)) is CCW from outside. */
    uint32_t *ix = m->idx;
    for (uint32_t i = 0; i < S; i++) {
        uint32_t i1 = (i + 1) % S;
        for (uint32_t j = 0; j < N; j++) {
            uint32_t j1 = (j + 1) % N;
            uint32_t a = i * N + j, b = i1 * N + j, c = i * N + j1, d = i1 * N + j1;
            *ix++ = a; *ix++ = b; *ix++ = c;
            *ix++ = c; *ix++ = b; *ix++ = d;
        }
    }
    snprintf(m->name, sizeof m->name, "torus");
    return 0;
}

/* --- sphere --------------------------------------------------------------------------------- */

int sc_mesh_sphere(sc_mesh *m, float radius, int segments, int rings, char *err, size_t errlen)
{
    if (!m) {
        sc_mesh_errorf(err, errlen, "sphere: mesh pointer is NULL");
        return -1;
    }
    memset(m, 0, sizeof *m);
    if (check_size("sphere", "radius", radius, err, errlen) ||
        check_range("sphere", "segments", segments, 3, SC_MESH_MAX_SEGMENTS, err, errlen) ||
        check_range("sphere", "rings", rings, 2, SC_MESH_MAX_RINGS, err, errlen))
        return -1;
    uint64_t S = (uint64_t)segments, N = (uint64_t)rings;
    uint64_t nv = S * (N - 1u) + 2u, nt = 2u * S * (N - 1u);
    if (sc_mesh_alloc(m, nv, nt, 0, "sphere", err, errlen))
        return -1;
    double r = (double)radius;
    uint32_t north = 0, south = (uint32_t)nv - 1u;
    m->x[north] = 0.0f; m->y[north] = radius; m->z[north] = 0.0f;
    m->nx[north] = 0.0f; m->ny[north] = 1.0f; m->nz[north] = 0.0f;
    m->x[south] = 0.0f; m->y[south] = -radius; m->z[south] = 0.0f;
    m->nx[south] = 0.0f; m->ny[south] = -1.0f; m->nz[south] = 0.0f;
    m->u[north] = m->u[south] = 0.5f;
    m->v[north] = 1.0f;
    m->v[south] = 0.0f;
    for (uint32_t k = 1; k < (uint32_t)N; k++) {
        double ph = SC_PI * (double)k / (double)N; /* from the north pole */
        double sp = sin(ph), cp = cos(ph);
        for (uint32_t j = 0; j < (uint32_t)S; j++) {
            double th = 2.0 * SC_PI * (double)j / (double)S;
            double ct = cos(th), st = sin(th);
            uint32_t v = 1u + (k - 1u) * (uint32_t)S + j;
            m->x[v] = (float)(r * sp * ct);
            m->y[v] = (float)(r * cp);
            m->z[v] = (float)(-r * sp * st);
            m->nx[v] = (float)(sp * ct);
            m->ny[v] = (float)cp;
            m->nz[v] = (float)(-sp * st);
            m->u[v] = (float)((double)j / (double)S);
            m->v[v] = (float)(1.0 - (double)k / (double)N);
        }
    }
    /* Ring k (k = 0: north pole, k = N: south pole), column j. Going down (k+1) follows
     * d/dphi, going round (j+1) d/dtheta, and d/dphi x d/dtheta points outward: the triangles
     * ((k,j), (k+1,j), (k,j+1)) and ((k,j+1), (k+1,j), (k+1,j+1)) are CCW from outside. */
    uint32_t *ix = m->idx;
    uint32_t SS = (uint32_t)S;
#define SPH_V(k, j)                                                                              \
    ((k) == 0 ? north : (k) == (uint32_t)N ? south : 1u + ((k) - 1u) * SS + (j) % SS)
    for (uint32_t k = 0; k < (uint32_t)N; k++) {
        for (uint32_t j = 0; j < SS; j++) {
            uint32_t a = SPH_V(k, j), b = SPH_V(k + 1u, j), c = SPH_V(k, j + 1u),
                     d = SPH_V(k + 1u, j + 1u);
            if (k > 0) { /* not the north cap: (a, b, c) */
                *ix++ = a; *ix++ = b; *ix++ = c;
            }
            if (k + 1u < (uint32_t)N) { /* not the south cap: (c, b, d) */
                *ix++ = c; *ix++ = b; *ix++ = d;
            }
        }
    }
#undef SPH_V
    snprintf(m->name, sizeof m->name, "sphere");
    return 0;
}

/* --- skinned cylinder ----------------------------------------------------------------------- */

float sc_mesh_cylinder_bone_y(float height, int bones, int b)
{
    if (bones < 2 || bones > 4 || b < 0 || b >= bones)
        return NAN;
    return (float)((double)height * ((double)b + 0.5) / (double)bones);
}

/* Weights of all bones (w[0..bones-1]) for a vertex at height y; see mesh.h. The pair of
 * nonzero weights is rounded so that their float sum is exactly 1: with f = fl(1 - s) and
 * g = 1.0f - f (exact when f >= 0.5; otherwise off by at most 2^-25, which fl(f + g) rounds
 * back to 1), so D3D's implied last weight 1 - sum is exact and never negative. */
static void cylinder_weights(double y, double h, int bones, float w[4])
{
    double dy = h / (double)bones;
    double y0 = 0.5 * dy, ylast = ((double)bones - 0.5) * dy;
    for (int b = 0; b < 4; b++)
        w[b] = 0.0f;
    if (y <= y0) {
        w[0] = 1.0f;
        return;
    }
    if (y >= ylast) {
        w[bones - 1] = 1.0f;
        return;
    }
    int b = (int)floor((y - y0) / dy);
    if (b < 0)
        b = 0;
    if (b > bones - 2)
        b = bones - 2;
    double t = (y - (y0 + (double)b * dy)) / dy;
    if (t < 0.0)
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    double s = t * t * (3.0 - 2.0 * t);
    if (s < 1e-9) /* no weights of 1e-16 from rounding at a bone's centre */
        s = 0.0;
    if (s > 1.0 - 1e-9)
        s = 1.0;
    float f = (float)(1.0 - s);
    w[b] = f;
    w[b + 1] = 1.0f - f;
}

int sc_mesh_cylinder_skinned(sc_mesh *m, float radius, float height, int segments, int rings,
                             int bones, char *err, size_t errlen)
{
    if (!m) {
        sc_mesh_errorf(err, errlen, "cylinder: mesh pointer is NULL");
        return -1;
    }
    memset(m, 0, sizeof *m);
    if (check_size("cylinder", "radius", radius, err, errlen) ||
        check_size("cylinder", "height", height, err, errlen) ||
        check_range("cylinder", "segments", segments, 3, SC_MESH_MAX_SEGMENTS, err, errlen) ||
        check_range("cylinder", "rings", rings, 2, SC_MESH_MAX_RINGS, err, errlen) ||
        check_range("cylinder", "bones", bones, 2, 4, err, errlen))
        return -1;
    uint64_t S = (uint64_t)segments, N = (uint64_t)rings;
    uint64_t nv = (N + 3u) * S + 2u, nt = 2u * S * (N + 1u);
    if (sc_mesh_alloc(m, nv, nt, (uint32_t)bones - 1u, "cylinder", err, errlen))
        return -1;
    uint32_t SS = (uint32_t)S, NN = (uint32_t)N;
    uint32_t cap0 = (NN + 1u) * SS;      /* bottom cap ring */
    uint32_t cap1 = cap0 + SS;           /* top cap ring */
    uint32_t c0 = cap1 + SS, c1 = c0 + 1u; /* cap centres */
    double r = (double)radius, h = (double)height;
    for (uint32_t j = 0; j < SS; j++) {
        double th = 2.0 * SC_PI * (double)j / (double)SS;
        double ct = cos(th), st = sin(th);
        float px = (float)(r * ct), pz = (float)(-r * st);
        for (uint32_t k = 0; k <= NN; k++) {
            uint32_t v = k * SS + j;
            /* exact ends: k = NN gives h * 1 */
            m->x[v] = px;
            m->y[v] = (float)(h * (double)k / (double)NN);
            m->z[v] = pz;
            m->nx[v] = (float)ct;
            m->ny[v] = 0.0f;
            m->nz[v] = (float)(-st);
            m->u[v] = (float)((double)j / (double)SS);
            m->v[v] = (float)((double)k / (double)NN);
        }
        /* the caps: the disc onto [0,1]^2 */
        m->u[cap0 + j] = m->u[cap1 + j] = (float)(0.5 + 0.5 * ct);
        m->v[cap0 + j] = m->v[cap1 + j] = (float)(0.5 + 0.5 * st);
        m->x[cap0 + j] = px; m->y[cap0 + j] = 0.0f; m->z[cap0 + j] = pz;
        m->nx[cap0 + j] = 0.0f; m->ny[cap0 + j] = -1.0f; m->nz[cap0 + j] = 0.0f;
        m->x[cap1 + j] = px; m->y[cap1 + j] = height; m->z[cap1 + j] = pz;
        m->nx[cap1 + j] = 0.0f; m->ny[cap1 + j] = 1.0f; m->nz[cap1 + j] = 0.0f;
    }
    m->x[c0] = 0.0f; m->y[c0] = 0.0f; m->z[c0] = 0.0f;
    m->nx[c0] = 0.0f; m->ny[c0] = -1.0f; m->nz[c0] = 0.0f;
    m->x[c1] = 0.0f; m->y[c1] = height; m->z[c1] = 0.0f;
    m->nx[c1] = 0.0f; m->ny[c1] = 1.0f; m->nz[c1] = 0.0f;
    m->u[c0] = m->v[c0] = m->u[c1] = m->v[c1] = 0.5f;
    for (uint32_t v = 0; v < (uint32_t)nv; v++) {
        float w[4];
        cylinder_weights((double)m->y[v], h, bones, w);
        for (uint32_t b = 0; b < m->nweights; b++)
            m->w[b][v] = w[b];
    }
    /* Side: (k,j) -> (k,j+1) follows d/dtheta, (k,j) -> (k+1,j) d/dy, d/dtheta x d/dy points
     * outward: ((k,j), (k,j+1), (k+1,j)) and ((k+1,j), (k,j+1), (k+1,j+1)) are CCW. Caps: the
     * ring runs CCW seen from +y, so (centre, j, j+1) faces up and (centre, j+1, j) down. */
    uint32_t *ix = m->idx;
    for (uint32_t k = 0; k < NN; k++) {
        for (uint32_t j = 0; j < SS; j++) {
            uint32_t j1 = (j + 1u) % SS;
            uint32_t a = k * SS + j, b = k * SS + j1, c = (k + 1u) * SS + j,
                     d = (k + 1u) * SS + j1;
            *ix++ = a; *ix++ = b; *ix++ = c;
            *ix++ = c; *ix++ = b; *ix++ = d;
        }
    }
    for (uint32_t j = 0; j < SS; j++) {
        uint32_t j1 = (j + 1u) % SS;
        *ix++ = c0; *ix++ = cap0 + j1; *ix++ = cap0 + j;
        *ix++ = c1; *ix++ = cap1 + j; *ix++ = cap1 + j1;
    }
    snprintf(m->name, sizeof m->name, "cylinder");
    return 0;
}
