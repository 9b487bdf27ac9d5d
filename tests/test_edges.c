/* test_edges.c - memory safety at the edges, filling what test_streams.c, test_api.c and
 * test_isa.c leave out:
 *
 *  - tg_run_aos on EVERY ISA (tg_plan_set_isa) with every stream (position, normal, weights,
 *    texcoords, output) in its own buffer, each placed flush against a PROT_NONE guard page at
 *    its end, then at its start; tight strides (stride = element size: nothing between
 *    elements), float-aligned odd strides and offsets, and byte-odd strides and offsets (AoS
 *    needs no alignment); counts 0-65 and the block boundaries 255-257. Every byte of the
 *    output buffer outside the output elements must keep its value; the exact tier must give
 *    the scalar ISA's bits on every ISA, and the scalar ISA must match the double-precision
 *    oracle. (test_isa.c guards only the end of one interleaved input and keeps a canary slot
 *    in every output vertex; test_streams.c runs only the active ISA.)
 *  - tg_run_soa on every ISA with each array flush against a guard page at either end (its
 *    alignment then varies with n), against the scalar ISA's bits.
 *  - tg_eval_soa and tg_eval_aos (the one-shot entry points) under the same guard pages at both
 *    ends, against a scalar-forced plan's bits.
 *  - n = 0 with every pointer into a PROT_NONE page: accepted, nothing touched, every ISA, SoA
 *    and AoS, run and eval.
 *  - counts at the overflow limit: SoA n = SIZE_MAX/16 + 1 (the first count above the
 *    documented limit) and neighbours, and arrays whose end would pass the top of the address
 *    space; AoS with large strides on each stream in turn: n = 1 with strides up to SIZE_MAX
 *    works (only element 0 is read) and equals the tight-stride result, the first n whose span
 *    wraps is refused, as are n * stride overflowing and offsets ending exactly at the top of
 *    the address space, also with n = 0. Errors write nothing (canaries), on every ISA and
 *    through tg_eval_*.
 */
#ifndef _DEFAULT_SOURCE
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS */
#endif
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "texgen_tools.h"
#include "testutil.h"

#if !defined(MAP_ANONYMOUS) && defined(MAP_ANON)
#define MAP_ANONYMOUS MAP_ANON
#endif

/* ---- byte-granular guarded buffers ----------------------------------------------------------- */

typedef struct gbuf {
    unsigned char *p; /* bytes usable: [p, p + len) */
    size_t len;
    void *map;
    size_t maplen;
} gbuf;

static size_t page(void)
{
    long p = sysconf(_SC_PAGESIZE);
    return p > 0 ? (size_t)p : 4096u;
}

/* len bytes whose end (at_end) or start touches a PROT_NONE page. */
static gbuf galloc(size_t len, int at_end)
{
    size_t pg = page();
    size_t data = (len + pg - 1) / pg * pg;
    gbuf g;
    g.maplen = data + pg;
    g.map = mmap(NULL, g.maplen, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(g.map != MAP_FAILED);
    unsigned char *base = g.map;
    if (at_end) {
        assert_int_equal(mprotect(base + data, pg, PROT_NONE), 0);
        g.p = base + data - len;
    } else {
        assert_int_equal(mprotect(base, pg, PROT_NONE), 0);
        g.p = base + pg;
    }
    g.len = len;
    return g;
}

static void gfree(gbuf *g)
{
    if (g->map)
        munmap(g->map, g->maplen);
    g->map = NULL;
    g->p = NULL;
}

static unsigned char gap_byte(size_t i)
{
    return (unsigned char)(0xC3u ^ (i * 29u));
}

static void put_f(unsigned char *p, float f)
{
    memcpy(p, &f, 4);
}

static float get_f(const unsigned char *p)
{
    float f;
    memcpy(&f, p, 4);
    return f;
}

/* Prefilled output value (finite, so the legacy loop's untouched vertices compare cleanly). */
static float prefill(size_t i, uint32_t k)
{
    return (float)(200.0 + (double)k + 0.001 * (double)(i % 1000));
}

/* ---- modes ----------------------------------------------------------------------------------- */

enum { NEED_P = 1, NEED_N = 2, NEED_T = 4 };

typedef struct mode {
    const char *name;
    void (*setup)(tg_state *st, tu_rng *r);
    uint32_t weights, tex_count;
    int needs;
    uint32_t ncomp; /* specified output components */
} mode;

static void d3d_camera(tg_state *st, tu_rng *r)
{
    for (int i = 0; i < 4; i++)
        tu_random_affine(r, st->world[i], 0.5, 2.0, 1.0, 1);
    tu_random_affine(r, st->view, 1.0, 1.0, 0.0, 0);
    st->view[12] = st->view[13] = 0.0f;
    st->view[14] = 25.0f;
}

static void gl_camera(tg_state *st, tu_rng *r)
{
    tu_random_affine(r, st->modelview, 0.5, 2.0, 0.0, 1);
    st->modelview[12] = st->modelview[13] = 0.0f;
    st->modelview[14] = -25.0f;
}

static void s_sdk(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r);
    st->stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP;
}
static void s_legacy(tg_state *st, tu_rng *r)
{
    s_sdk(st, r);
    st->stage[0].texcoord_index = TG_TCI_LEGACY_SDK_SPHEREMAP;
}
static void s_sphere_local(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st->normalize_normals = 1;
}
static void s_sphere_nonlocal(tg_state *st, tu_rng *r)
{
    s_sphere_local(st, r);
    st->local_viewer = 0;
    st->spheremap = TG_SPHEREMAP_GL_VERBATIM;
}
static void s_blend3(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->normalize_normals = 1;
    st->stage[0].ttff = TG_TTFF_COUNT4;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}
static void s_blend1_proj(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    d3d_camera(st, r);
    st->vertex_blend = TG_VBLEND_1WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st->stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 0);
    /* q = Pz + 30 with camera-space Pz in 25 +- 16: far from 0 */
    st->stage[0].texture[2] = st->stage[0].texture[6] = 0.0f;
    st->stage[0].texture[10] = 1.0f;
    st->stage[0].texture[14] = 30.0f;
}
static void s_passthru3(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    st->stage[0].ttff = TG_TTFF_COUNT4;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}
static void s_gl_sphere(tg_state *st, tu_rng *r)
{
    tg_state_init_gl(st);
    gl_camera(st, r);
    st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st->gl_normalize = 1;
}
static void s_gl_linear(tg_state *st, tu_rng *r)
{
    tg_state_init_gl(st);
    gl_camera(st, r);
    st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
    st->stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
    st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
    for (int c = 0; c < 4; c++)
        for (int e = 0; e < 4; e++) {
            st->stage[0].eye_plane[c][e] = (float)tu_uniform(r, -1.0, 1.0);
            st->stage[0].object_plane[c][e] = (float)tu_uniform(r, -1.0, 1.0);
        }
}

static const mode modes[] = {
    {"SDK sphere map", s_sdk, 0, 0, NEED_N, 2},
    {"legacy SDK loop", s_legacy, 0, 0, NEED_N, 2},
    {"D3D sphere map, local viewer", s_sphere_local, 0, 0, NEED_P | NEED_N, 4},
    {"D3D sphere map GL-verbatim, non-local", s_sphere_nonlocal, 0, 0, NEED_N, 4},
    {"D3D blend 3, reflection, COUNT4", s_blend3, 3, 0, NEED_P | NEED_N, 4},
    {"D3D blend 1, position, COUNT3|PROJECTED", s_blend1_proj, 1, 0, NEED_P, 4},
    {"D3D passthru 3 texcoords, COUNT4", s_passthru3, 0, 3, NEED_T, 4},
    {"GL sphere map, 4th coordinate from 1 texcoord", s_gl_sphere, 0, 1, NEED_P | NEED_N | NEED_T,
     4},
    {"GL eye/object linear, normal map, texcoord q", s_gl_linear, 0, 4, NEED_P | NEED_N | NEED_T,
     4},
};
#define N_MODES (sizeof modes / sizeof modes[0])

static const size_t counts[] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14,
                                15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29,
                                30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44,
                                45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59,
                                60, 61, 62, 63, 64, 65, 127, 128, 129, 255, 256, 257};
#define N_COUNTS (sizeof counts / sizeof counts[0])

/* ---- the vertex values (SoA, for the oracle) ------------------------------------------------- */

/* v[13][n]: x y z nx ny nz w0 w1 w2 t0 t1 t2 t3 */
static float *values_make(tu_rng *r, size_t n)
{
    float *v = malloc((13 * n + 1) * sizeof(float));
    assert_non_null(v);
    for (size_t i = 0; i < n; i++) {
        double d[3];
        tu_unit_vector(r, d);
        double len = tu_uniform(r, 0.5, 2.0);
        for (int k = 0; k < 3; k++) {
            v[k * n + i] = (float)tu_uniform(r, -4.0, 4.0);
            v[(3 + k) * n + i] = (float)(d[k] * len);
            v[(6 + k) * n + i] = (float)tu_uniform(r, 0.0, 0.33);
        }
        for (int k = 0; k < 4; k++)
            v[(9 + k) * n + i] = (float)tu_uniform(r, -2.0, 2.0);
    }
    return v;
}

static void oracle_vertex_of(oracle_vertex *ov, const float *v, size_t n, size_t i,
                             uint32_t tex_count, const float old[2])
{
    memset(ov, 0, sizeof *ov);
    double *dst[13] = {&ov->x,      &ov->y,      &ov->z,      &ov->nx,   &ov->ny,
                       &ov->nz,     &ov->w[0],   &ov->w[1],   &ov->w[2], &ov->tex[0],
                       &ov->tex[1], &ov->tex[2], &ov->tex[3]};
    for (int s = 0; s < 13; s++)
        *dst[s] = (double)v[(size_t)s * n + i];
    ov->tex_count = tex_count;
    ov->old_uv[0] = (double)old[0];
    ov->old_uv[1] = (double)old[1];
}

/* The scalar ISA against the oracle. Well-conditioned inputs (the eye 25 units away, normals of
 * length 0.5..2): a few dozen float rounding units of the magnitudes in play, plus the sphere
 * map's eps/m growth near its singular direction (test_streams.c derives it). */
static double sphere_m(const tg_state *st, const oracle_vertex *ov)
{
    tg_state s2 = *st;
    double r[4];
    if (st->api == TG_API_D3D) {
        if (st->stage[0].texcoord_index != TG_TCI_SPHEREMAP)
            return (double)INFINITY;
        s2.stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
        s2.stage[0].ttff = TG_TTFF_DISABLE;
        if (oracle_eval(&s2, ov, r) != 0)
            return (double)INFINITY;
        if (st->spheremap == TG_SPHEREMAP_LH_MIRROR)
            return sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] - 1.0) * (r[2] - 1.0));
        return 2.0 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) * (r[2] + 1.0));
    }
    if (st->stage[0].gl_texgen[0] != TG_GL_SPHERE_MAP)
        return (double)INFINITY;
    for (int c = 0; c < 3; c++)
        s2.stage[0].gl_texgen[c] = TG_GL_REFLECTION_MAP;
    tu_identity(s2.stage[0].texture);
    if (oracle_eval(&s2, ov, r) != 0)
        return (double)INFINITY;
    return 2.0 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) * (r[2] + 1.0));
}

static void check_oracle(const tg_state *st, const oracle_vertex *ov, const float *got,
                         uint32_t count, const char *what, size_t i)
{
    double want[4];
    assert_int_equal(oracle_eval(st, ov, want), 0);
    double m = sphere_m(st, ov);
    for (uint32_t k = 0; k < count; k++) {
        double u = 0x1p-24, mag = fmax(30.0, fabs(want[k]));
        double tol = 64.0 * u * mag + (isfinite(m) ? 256.0 * u / fmax(m, 1e-30) : 0.0);
        /* PROJECTED divides by q: its relative error carries over */
        if ((st->stage[0].ttff & TG_TTFF_PROJECTED) != 0)
            tol *= 8.0;
        double err = tu_abs_err((double)got[k], want[k]);
        if (!(err <= tol)) {
            print_error("%s: vertex %zu component %u: got %.9g, oracle %.17g (err %.3g, tol %.3g)\n",
                        what, i, k, (double)got[k], want[k], err, tol);
            fail();
        }
    }
}

/* ---- AoS: every stream in its own guarded buffer, every ISA ---------------------------------- */

/* Stream s (0 position, 1 normal, 2 weights, 3 tex) of an AoS input. */
static tg_aos_stream *aos_stream(tg_aos_in *in, int s)
{
    switch (s) {
    case 0:
        return &in->position;
    case 1:
        return &in->normal;
    case 2:
        return &in->weights;
    default:
        return &in->texcoord[0];
    }
}

typedef struct layout {
    size_t stride[5], offset[5]; /* position, normal, weights, tex, output */
} layout;

/* Element sizes of the five streams for a mode and output count. */
static void elem_sizes(const mode *md, uint32_t count, size_t e[5])
{
    e[0] = 12;
    e[1] = 12;
    e[2] = 4 * (size_t)md->weights;
    e[3] = 4 * (size_t)md->tex_count;
    e[4] = 4 * (size_t)count;
}

static int stream_used(const mode *md, int s)
{
    switch (s) {
    case 0:
        return (md->needs & NEED_P) != 0;
    case 1:
        return (md->needs & NEED_N) != 0;
    case 2:
        return md->weights > 0;
    case 3:
        return md->tex_count > 0;
    default:
        return 1;
    }
}

/* kind 0: tight (stride = element, offset 0); 1: float-aligned odd strides and offsets;
 * 2: byte-odd strides and offsets. */
static layout make_layout(const size_t e[5], int kind, size_t salt)
{
    layout l;
    for (int s = 0; s < 5; s++) {
        size_t k = (salt + (size_t)s) % 3;
        switch (kind) {
        case 0:
            l.stride[s] = e[s];
            l.offset[s] = 0;
            break;
        case 1:
            l.stride[s] = e[s] + 4 * (1 + k);
            l.offset[s] = 4 * k;
            break;
        default:
            l.stride[s] = e[s] + 1 + 2 * k; /* 1, 3 or 5 bytes of gap */
            l.offset[s] = 1 + k;
            break;
        }
    }
    return l;
}

static size_t span_bytes(size_t n, size_t off, size_t stride, size_t elem)
{
    return n ? off + (n - 1) * stride + elem : off;
}

/* One AoS case: all five buffers guarded on the same side; runs every ISA, compares. */
static void aos_case(const mode *md, size_t n, int kind, int at_end, uint32_t count, tu_rng *r,
                     int *runs)
{
    tg_state st;
    md->setup(&st, r);
    size_t e[5];
    elem_sizes(md, count, e);
    layout l = make_layout(e, kind, n + (size_t)count);
    float *v = values_make(r, n);
    gbuf in[4] = {{0}};
    for (int s = 0; s < 4; s++) {
        if (!stream_used(md, s))
            continue;
        in[s] = galloc(span_bytes(n, l.offset[s], l.stride[s], e[s]), at_end);
        memset(in[s].p, 0xEE, in[s].len);
    }
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            if (in[0].p)
                put_f(in[0].p + l.offset[0] + i * l.stride[0] + 4 * (size_t)k, v[k * n + i]);
            if (in[1].p)
                put_f(in[1].p + l.offset[1] + i * l.stride[1] + 4 * (size_t)k,
                      v[(3 + k) * n + i]);
        }
        for (uint32_t k = 0; k < md->weights; k++)
            put_f(in[2].p + l.offset[2] + i * l.stride[2] + 4 * k, v[(6 + k) * n + i]);
        for (uint32_t k = 0; k < md->tex_count; k++)
            put_f(in[3].p + l.offset[3] + i * l.stride[3] + 4 * k, v[(9 + k) * n + i]);
    }
    gbuf out = galloc(span_bytes(n, l.offset[4], l.stride[4], e[4]), at_end);
    unsigned char *ref = malloc(out.len + 1);
    assert_non_null(ref);
    tg_aos_in ai = {
        .position = {in[0].p, l.offset[0], l.stride[0]},
        .normal = {in[1].p, l.offset[1], l.stride[1]},
        .weights = {in[2].p, l.offset[2], l.stride[2]},
        .weight_count = 3,
        .texcoord = {{in[3].p, l.offset[3], l.stride[3]}},
        .texcoord_size = {md->tex_count},
    };
    tg_aos_out ao = {out.p, l.offset[4], l.stride[4], count, 0};
    char what[200];
    for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
        if (!tg_isa_supported((tg_isa)isa))
            continue;
        for (size_t b = 0; b < out.len; b++)
            out.p[b] = gap_byte(b);
        for (size_t i = 0; i < n; i++)
            for (uint32_t k = 0; k < count; k++)
                put_f(out.p + l.offset[4] + i * l.stride[4] + 4 * k, prefill(i, k));
        snprintf(what, sizeof what, "AoS %s n=%zu layout %d count %u guard %s isa %s", md->name,
                 n, kind, count, at_end ? "end" : "start", tg_isa_name((tg_isa)isa));
        tg_plan *p = NULL;
        assert_int_equal(tg_plan_create(&st, &p), TG_OK);
        assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
        tg_status s = tg_run_aos(p, &ai, &ao, n);
        tg_plan_destroy(p);
        if (s != TG_OK) {
            print_error("%s: status %d (%s)\n", what, (int)s, tg_status_str(s));
            fail();
        }
        (*runs)++;
        /* bytes outside the output elements untouched */
        for (size_t b = 0; b < out.len; b++) {
            int inside = 0;
            if (n && b >= l.offset[4]) {
                size_t rel = b - l.offset[4];
                inside = rel / l.stride[4] < n && rel % l.stride[4] < e[4];
            }
            if (!inside && out.p[b] != gap_byte(b)) {
                print_error("%s: output byte %zu (outside every element) written\n", what, b);
                fail();
            }
        }
        if (isa == TG_ISA_SCALAR) {
            memcpy(ref, out.p, out.len);
            for (size_t i = 0; i < n; i++) {
                float got[4], old[2] = {prefill(i, 0), prefill(i, 1)};
                for (uint32_t k = 0; k < count; k++)
                    got[k] = get_f(out.p + l.offset[4] + i * l.stride[4] + 4 * k);
                oracle_vertex ov;
                oracle_vertex_of(&ov, v, n, i, md->tex_count, old);
                check_oracle(&st, &ov, got, count < md->ncomp ? count : md->ncomp, what, i);
            }
        } else if (memcmp(ref, out.p, out.len) != 0) {
            size_t b = 0;
            while (ref[b] == out.p[b])
                b++;
            print_error("%s: differs from the scalar ISA at output byte %zu\n", what, b);
            fail();
        }
    }
    free(ref);
    gfree(&out);
    for (int s = 0; s < 4; s++)
        gfree(&in[s]);
    free(v);
}

static void test_aos_flush_every_isa(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E1u);
    int runs = 0;
    for (size_t m = 0; m < N_MODES; m++)
        for (size_t ci = 0; ci < N_COUNTS; ci++)
            for (int kind = 0; kind < 3; kind++)
                for (int at_end = 0; at_end < 2; at_end++) {
                    /* output counts: all of 1..4 (2..4 for the SDK mappings) over the cases */
                    uint32_t lo = modes[m].ncomp == 2 ? 2 : 1;
                    uint32_t count = lo + (uint32_t)((ci + (size_t)kind + 2 * (size_t)at_end) %
                                                     (5 - lo));
                    aos_case(&modes[m], counts[ci], kind, at_end, count, &r, &runs);
                }
    fprintf(stderr, "AoS, every stream flush against a guard page: %d runs\n", runs);
}

/* ---- SoA: every array flush against a guard page, every ISA ---------------------------------- */

static void soa_case(const mode *md, size_t n, int at_end, uint32_t count, tu_rng *r, int eval,
                     int *runs)
{
    tg_state st;
    md->setup(&st, r);
    float *v = values_make(r, n);
    gbuf a[13] = {{0}}, o[4];
    int used[13];
    for (int s = 0; s < 13; s++) {
        used[s] = s < 3   ? (md->needs & NEED_P) != 0
                  : s < 6 ? (md->needs & NEED_N) != 0
                  : s < 9 ? (uint32_t)(s - 6) < md->weights
                          : (uint32_t)(s - 9) < md->tex_count;
        if (used[s]) {
            /* the side alternates per array, so arrays meet guards on both sides in one run */
            a[s] = galloc(4 * n, (at_end + s) & 1);
            memcpy(a[s].p, v + (size_t)s * n, 4 * n);
        }
    }
    for (uint32_t k = 0; k < 4; k++)
        o[k] = galloc(4 * n, (at_end + (int)k) & 1);
    tg_soa_in si;
    memset(&si, 0, sizeof si);
    const float **dst[13] = {&si.x,
                             &si.y,
                             &si.z,
                             &si.nx,
                             &si.ny,
                             &si.nz,
                             &si.weight[0],
                             &si.weight[1],
                             &si.weight[2],
                             &si.texcoord[0][0],
                             &si.texcoord[0][1],
                             &si.texcoord[0][2],
                             &si.texcoord[0][3]};
    for (int s = 0; s < 13; s++)
        *dst[s] = used[s] ? (const float *)(const void *)a[s].p : NULL;
    si.texcoord_size[0] = md->tex_count;
    tg_soa_out so = {{NULL, NULL, NULL, NULL}, count, 0};
    for (uint32_t k = 0; k < count; k++)
        so.c[k] = (float *)(void *)o[k].p;
    float *ref = malloc((4 * n + 1) * sizeof(float));
    assert_non_null(ref);
    char what[200];
    int last = eval ? TG_ISA_SCALAR + 1 : TG_ISA_AVX512;
    for (int isa = TG_ISA_SCALAR; isa <= last; isa++) {
        int is_eval = eval && isa > TG_ISA_SCALAR; /* the reference, then tg_eval_soa */
        if (!is_eval && !tg_isa_supported((tg_isa)isa))
            continue;
        for (uint32_t k = 0; k < 4; k++)
            for (size_t i = 0; i < n; i++)
                put_f(o[k].p + 4 * i, prefill(i, k));
        snprintf(what, sizeof what, "SoA %s n=%zu count %u guard %s %s %s", md->name, n, count,
                 at_end ? "end" : "start", is_eval ? "tg_eval_soa" : "isa",
                 is_eval ? "" : tg_isa_name((tg_isa)isa));
        tg_status s;
        if (is_eval) {
            s = tg_eval_soa(&st, &si, &so, n);
        } else {
            tg_plan *p = NULL;
            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
            assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
            s = tg_run_soa(p, &si, &so, n);
            tg_plan_destroy(p);
        }
        if (s != TG_OK) {
            print_error("%s: status %d (%s)\n", what, (int)s, tg_status_str(s));
            fail();
        }
        (*runs)++;
        for (uint32_t k = count; k < 4; k++)
            for (size_t i = 0; i < n; i++)
                if (!tu_same_bits(get_f(o[k].p + 4 * i), prefill(i, k))) {
                    print_error("%s: component %u beyond the count written\n", what, k);
                    fail();
                }
        if (isa == TG_ISA_SCALAR) {
            for (uint32_t k = 0; k < 4; k++)
                memcpy(ref + k * n, o[k].p, 4 * n);
            for (size_t i = 0; i < n; i++) {
                float got[4], old[2] = {prefill(i, 0), prefill(i, 1)};
                for (uint32_t k = 0; k < 4; k++)
                    got[k] = get_f(o[k].p + 4 * i);
                oracle_vertex ov;
                oracle_vertex_of(&ov, v, n, i, md->tex_count, old);
                check_oracle(&st, &ov, got, count < md->ncomp ? count : md->ncomp, what, i);
            }
        } else {
            for (uint32_t k = 0; k < count; k++)
                if (memcmp(ref + k * n, o[k].p, 4 * n) != 0) {
                    print_error("%s: component %u differs from the scalar ISA\n", what, k);
                    fail();
                }
        }
    }
    free(ref);
    for (int s = 0; s < 13; s++)
        gfree(&a[s]);
    for (int k = 0; k < 4; k++)
        gfree(&o[k]);
    free(v);
}

static void test_soa_flush_every_isa(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E2u);
    int runs = 0;
    for (size_t m = 0; m < N_MODES; m++)
        for (size_t ci = 0; ci < N_COUNTS; ci++)
            for (int at_end = 0; at_end < 2; at_end++) {
                uint32_t lo = modes[m].ncomp == 2 ? 2 : 1;
                uint32_t count = lo + (uint32_t)((ci + (size_t)at_end) % (5 - lo));
                soa_case(&modes[m], counts[ci], at_end, count, &r, 0, &runs);
            }
    fprintf(stderr, "SoA, every array flush against a guard page: %d runs\n", runs);
}

/* ---- tg_eval_soa / tg_eval_aos under guard pages --------------------------------------------- */

static void test_eval_flush(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E3u);
    int runs = 0;
    /* SoA: the scalar reference, then tg_eval_soa on the same guarded arrays */
    for (size_t m = 0; m < N_MODES; m++)
        for (size_t ci = 0; ci < N_COUNTS; ci++)
            for (int at_end = 0; at_end < 2; at_end++)
                soa_case(&modes[m], counts[ci], at_end, modes[m].ncomp, &r, 1, &runs);
    /* AoS: tg_eval_aos over every stream flush against a guard page, tight and byte-odd
     * layouts, against a scalar-forced tg_run_aos */
    for (size_t m = 0; m < N_MODES; m++) {
        const mode *md = &modes[m];
        for (size_t ci = 0; ci < N_COUNTS; ci++)
            for (int kind = 0; kind < 3; kind += 2)
                for (int at_end = 0; at_end < 2; at_end++) {
                    size_t n = counts[ci];
                    uint32_t count = md->ncomp;
                    tg_state st;
                    md->setup(&st, &r);
                    size_t e[5];
                    elem_sizes(md, count, e);
                    layout l = make_layout(e, kind, n);
                    gbuf in[4] = {{0}};
                    tu_rng vr;
                    tu_rng_init(&vr, n * 7 + (size_t)kind);
                    for (int s = 0; s < 4; s++)
                        if (stream_used(md, s)) {
                            in[s] = galloc(span_bytes(n, l.offset[s], l.stride[s], e[s]), at_end);
                            for (size_t b = 0; b < in[s].len; b++)
                                in[s].p[b] = 0;
                            for (size_t i = 0; i < n; i++)
                                for (size_t c = 0; c < e[s] / 4; c++)
                                    put_f(in[s].p + l.offset[s] + i * l.stride[s] + 4 * c,
                                          (float)tu_uniform(&vr, s == 2 ? 0.0 : -2.0,
                                                            s == 2 ? 0.33 : 2.0));
                        }
                    gbuf out = galloc(span_bytes(n, l.offset[4], l.stride[4], e[4]), at_end);
                    unsigned char *ref = malloc(out.len + 1);
                    assert_non_null(ref);
                    tg_aos_in ai = {
                        .position = {in[0].p, l.offset[0], l.stride[0]},
                        .normal = {in[1].p, l.offset[1], l.stride[1]},
                        .weights = {in[2].p, l.offset[2], l.stride[2]},
                        .weight_count = 3,
                        .texcoord = {{in[3].p, l.offset[3], l.stride[3]}},
                        .texcoord_size = {md->tex_count},
                    };
                    tg_aos_out ao = {out.p, l.offset[4], l.stride[4], count, 0};
                    for (int pass = 0; pass < 2; pass++) {
                        for (size_t b = 0; b < out.len; b++)
                            out.p[b] = gap_byte(b);
                        tg_status s;
                        if (pass == 0) {
                            tg_plan *p = NULL;
                            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                            assert_int_equal(tg_plan_set_isa(p, TG_ISA_SCALAR), TG_OK);
                            s = tg_run_aos(p, &ai, &ao, n);
                            tg_plan_destroy(p);
                            memcpy(ref, out.p, out.len);
                        } else {
                            s = tg_eval_aos(&st, &ai, &ao, n);
                        }
                        if (s != TG_OK) {
                            print_error("AoS %s n=%zu: %s status %d\n", md->name, n,
                                        pass ? "tg_eval_aos" : "tg_run_aos", (int)s);
                            fail();
                        }
                        runs++;
                    }
                    if (memcmp(ref, out.p, out.len) != 0) {
                        print_error("tg_eval_aos %s n=%zu layout %d guard %s: differs from the "
                                    "scalar reference (or wrote outside the elements)\n",
                                    md->name, n, kind, at_end ? "end" : "start");
                        fail();
                    }
                    free(ref);
                    gfree(&out);
                    for (int s = 0; s < 4; s++)
                        gfree(&in[s]);
                }
    }
    fprintf(stderr, "tg_eval_soa / tg_eval_aos under guard pages: %d runs\n", runs);
}

/* ---- n = 0 with pointers into PROT_NONE memory ----------------------------------------------- */

static void test_zero_count_unreadable(void **state)
{
    (void)state;
    size_t pg = page();
    unsigned char *none = mmap(NULL, pg, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(none != MAP_FAILED);
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E4u);
    const float *f = (const float *)(const void *)(none + 64);
    float *fo = (float *)(void *)(none + 128);
    int runs = 0;
    for (size_t m = 0; m < N_MODES; m++) {
        tg_state st;
        modes[m].setup(&st, &r);
        tg_soa_in si = {f,
                        f + 1,
                        f + 2,
                        f + 3,
                        f + 4,
                        f + 5,
                        {f + 6, f + 7, f + 8},
                        {{f + 9, f + 10, f + 11, f + 12}},
                        {modes[m].tex_count},
                        NULL,
                        0};
        tg_soa_out so = {{fo, fo + 1, fo + 2, fo + 3}, 4, 0};
        tg_aos_in ai = {{none, 3, 48},
                        {none, 17, 48},
                        {none, 29, 48}, 3,
                        {{none, 1, 16}},
                        {modes[m].tex_count},
                        {NULL, 0, 0},
                        0};
        tg_aos_out ao = {none + 1000, 5, 16, 4, 0};
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
            if (!tg_isa_supported((tg_isa)isa))
                continue;
            tg_plan *p = NULL;
            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
            assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
            for (uint32_t flags = 0; flags < 8; flags++) {
                if ((flags & TG_OUT_CACHED) && (flags & (TG_OUT_STREAM | TG_OUT_WRITE_COMBINED)))
                    continue; /* TG_ERR_STATE (test_api.c) */
                so.flags = ao.flags = flags;
                assert_int_equal(tg_run_soa(p, &si, &so, 0), TG_OK);
                assert_int_equal(tg_run_aos(p, &ai, &ao, 0), TG_OK);
                runs += 2;
            }
            tg_plan_destroy(p);
        }
        so.flags = ao.flags = 0;
        assert_int_equal(tg_eval_soa(&st, &si, &so, 0), TG_OK);
        assert_int_equal(tg_eval_aos(&st, &ai, &ao, 0), TG_OK);
        runs += 2;
    }
    munmap(none, pg);
    fprintf(stderr, "n = 0 on unreadable memory: %d runs touched nothing\n", runs);
}

/* ---- counts, strides and offsets at the overflow limit --------------------------------------- */

static unsigned char canary(size_t i)
{
    return (unsigned char)(0x5Au ^ (i * 13u));
}

static void check_canary(const unsigned char *b, size_t len, const char *what)
{
    for (size_t i = 0; i < len; i++)
        if (b[i] != canary(i)) {
            print_error("%s: byte %zu written on error\n", what, i);
            fail();
        }
}

/* Runs the SoA call on every ISA and through tg_eval_soa; every one must return want, and on
 * error leave the canary-filled outputs alone. */
static void soa_expect(const tg_state *st, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                       tg_status want, unsigned char *obytes, size_t olen, const char *what)
{
    for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512 + 1; isa++) {
        if (isa <= TG_ISA_AVX512 && !tg_isa_supported((tg_isa)isa))
            continue;
        for (size_t i = 0; i < olen; i++)
            obytes[i] = canary(i);
        tg_status s;
        if (isa > TG_ISA_AVX512) {
            s = tg_eval_soa(st, in, out, n);
        } else {
            tg_plan *p = NULL;
            assert_int_equal(tg_plan_create(st, &p), TG_OK);
            assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
            s = tg_run_soa(p, in, out, n);
            tg_plan_destroy(p);
        }
        if (s != want) {
            print_error("%s (%s): status %d (%s), want %d\n", what,
                        isa > TG_ISA_AVX512 ? "tg_eval_soa" : tg_isa_name((tg_isa)isa), (int)s,
                        tg_status_str(s), (int)want);
            fail();
        }
        if (want != TG_OK)
            check_canary(obytes, olen, what);
    }
}

static void aos_expect(const tg_state *st, const tg_aos_in *in, const tg_aos_out *out, size_t n,
                       tg_status want, unsigned char *obytes, size_t olen, const char *what)
{
    for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512 + 1; isa++) {
        if (isa <= TG_ISA_AVX512 && !tg_isa_supported((tg_isa)isa))
            continue;
        for (size_t i = 0; i < olen; i++)
            obytes[i] = canary(i);
        tg_status s;
        if (isa > TG_ISA_AVX512) {
            s = tg_eval_aos(st, in, out, n);
        } else {
            tg_plan *p = NULL;
            assert_int_equal(tg_plan_create(st, &p), TG_OK);
            assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
            s = tg_run_aos(p, in, out, n);
            tg_plan_destroy(p);
        }
        if (s != want) {
            print_error("%s (%s): status %d (%s), want %d\n", what,
                        isa > TG_ISA_AVX512 ? "tg_eval_aos" : tg_isa_name((tg_isa)isa), (int)s,
                        tg_status_str(s), (int)want);
            fail();
        }
        if (want != TG_OK)
            check_canary(obytes, olen, what);
    }
}

static void test_soa_overflow_limit(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E5u);
    enum { NB = 64 };
    static float in[13][NB], out[4][NB];
    for (int s = 0; s < 13; s++)
        for (int i = 0; i < NB; i++)
            in[s][i] = (float)(0.01 * (double)(s * NB + i)) - 3.0f;
    const size_t limit = SIZE_MAX / 16; /* the documented maximum count */
    const size_t bad_n[] = {limit + 1, limit + 2, limit + 17, SIZE_MAX / 8, SIZE_MAX / 4,
                            SIZE_MAX / 4 + 1};
    for (size_t m = 0; m < N_MODES; m++) {
        tg_state st;
        modes[m].setup(&st, &r);
        tg_soa_in si = {in[0],
                        in[1],
                        in[2],
                        in[3],
                        in[4],
                        in[5],
                        {in[6], in[7], in[8]},
                        {{in[9], in[10], in[11], in[12]}},
                        {modes[m].tex_count},
                        NULL,
                        0};
        tg_soa_out so = {{out[0], out[1], out[2], out[3]}, 4, 0};
        char what[160];
        for (size_t b = 0; b < sizeof bad_n / sizeof bad_n[0]; b++) {
            snprintf(what, sizeof what, "%s: SoA n = %zu (limit %zu)", modes[m].name, bad_n[b],
                     limit);
            soa_expect(&st, &si, &so, bad_n[b], TG_ERR_OVERFLOW, (unsigned char *)out,
                       sizeof out, what);
        }
        /* n within the limit, but the highest output array would pass the top of the address
         * space (never dereferenced: validation comes first) */
        for (int k = 0; k < 4; k++) {
            tg_soa_out top = so;
            top.c[k] = (float *)(UINTPTR_MAX - 4 * 37 + 1); /* 37 floats below the top */
            snprintf(what, sizeof what, "%s: SoA output %d 37 floats below the top, n = 38",
                     modes[m].name, k);
            soa_expect(&st, &si, &top, 38, TG_ERR_OVERFLOW, (unsigned char *)out, sizeof out,
                       what);
        }
        /* the same for an input the plan reads */
        tg_soa_in tin = si;
        const float *hi = (const float *)(UINTPTR_MAX - 4 * 37 + 1);
        if (modes[m].needs & NEED_N)
            tin.ny = hi;
        else if (modes[m].needs & NEED_P)
            tin.z = hi;
        else
            tin.texcoord[0][modes[m].tex_count - 1] = hi;
        snprintf(what, sizeof what, "%s: SoA input 37 floats below the top, n = 38", modes[m].name);
        soa_expect(&st, &tin, &so, 38, TG_ERR_OVERFLOW, (unsigned char *)out, sizeof out, what);
        /* and n = 0 there is fine */
        soa_expect(&st, &tin, &so, 0, TG_OK, (unsigned char *)out, sizeof out, what);
    }
}

static void test_aos_overflow_limit(void **state)
{
    (void)state;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xED6E6u);
    /* one vertex: position @0, normal @12, weights @24, tex @36 (4), tight reference layout */
    static _Alignas(64) unsigned char vb[64 + 64];
    for (size_t i = 0; i < 16; i++)
        put_f(vb + 4 * i, (float)(0.125 * (double)(i % 7) - 0.3) + (i == 5 ? 1.0f : 0.0f));
    static unsigned char ob2[64];
    /* The output far (about 2^44 bytes) from the input: for the huge counts, the spans of the
     * streams validated before the one under test (each < 2^40 bytes) must not reach the
     * output, or the call stops at their overlap with it (TG_ERR_OVERLAP) first. */
    size_t pg = page();
    void *hint = (void *)(((uintptr_t)vb + ((uintptr_t)1 << 44)) & ~(uintptr_t)(pg - 1));
    unsigned char *ob = mmap(hint, pg, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(ob != MAP_FAILED);
    uintptr_t dist = (uintptr_t)ob > (uintptr_t)vb ? (uintptr_t)ob - (uintptr_t)vb
                                                   : (uintptr_t)vb - (uintptr_t)ob;
    int far = dist > ((uintptr_t)1 << 42);
    if (!far)
        fprintf(stderr, "aos overflow: output only %#llx bytes from the input (hint not taken): "
                        "huge counts tested on the first validated stream only\n",
                (unsigned long long)dist);
    const size_t olen = 64;
    const size_t big[] = {(size_t)1 << 32 | 12, (size_t)1 << 48, SIZE_MAX / 3, SIZE_MAX - 15,
                          SIZE_MAX};
    for (size_t m = 0; m < N_MODES; m++) {
        const mode *md = &modes[m];
        tg_state st;
        md->setup(&st, &r);
        uint32_t count = md->ncomp;
        size_t e[5];
        elem_sizes(md, count, e);
        tg_aos_in ai = {{vb, 0, 64},
                        {vb, 12, 64},
                        {vb, 24, 64}, 3,
                        {{vb, 36, 64}},
                        {md->tex_count},
                        {NULL, 0, 0},
                        0};
        tg_aos_out ao = {ob, 0, 16, count, 0};
        /* the reference: one vertex, ordinary strides, scalar */
        tg_plan *p = NULL;
        assert_int_equal(tg_plan_create(&st, &p), TG_OK);
        assert_int_equal(tg_plan_set_isa(p, TG_ISA_SCALAR), TG_OK);
        memset(ob2, 0, sizeof ob2);
        tg_aos_out ao2 = {ob2, 0, 16, count, 0};
        assert_int_equal(tg_run_aos(p, &ai, &ao2, 1), TG_OK);
        tg_plan_destroy(p);
        char what[200];
        for (int s = 0; s < 5; s++) {
            if (!stream_used(md, s))
                continue;
            for (size_t b = 0; b < sizeof big / sizeof big[0]; b++) {
                size_t stride = big[b];
                tg_aos_in ti = ai;
                tg_aos_out to = ao;
                tg_aos_stream *ts = s < 4 ? aos_stream(&ti, s) : NULL;
                uintptr_t lo;
                if (ts) {
                    ts->stride = stride;
                    lo = (uintptr_t)ts->base + ts->offset;
                } else {
                    to.stride = stride;
                    lo = (uintptr_t)to.base + to.offset;
                }
                /* n = 1: the stride is never applied; same result as the tight layout */
                snprintf(what, sizeof what, "%s: stream %d stride %zu n = 1", md->name, s, stride);
                for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
                    if (!tg_isa_supported((tg_isa)isa))
                        continue;
                    memset(ob, 0, olen);
                    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
                    assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
                    tg_status rs = tg_run_aos(p, &ti, &to, 1);
                    tg_plan_destroy(p);
                    if (rs != TG_OK || memcmp(ob, ob2, 4 * count) != 0) {
                        print_error("%s, isa %s: status %d or a different result\n", what,
                                    tg_isa_name((tg_isa)isa), (int)rs);
                        fail();
                    }
                }
                /* the first n whose span passes the top of the address space */
                /* span (n-1)*stride + e fits while it is <= UINTPTR_MAX - lo */
                size_t room = (size_t)(UINTPTR_MAX - lo);
                size_t n_wrap = (room - e[s]) / stride + 2;
                snprintf(what, sizeof what, "%s: stream %d stride %zu n = %zu (span wraps)",
                         md->name, s, stride, n_wrap);
                /* streams validated before this one: the output, then the inputs in order */
                int first = s == 4;
                if (s < 4) {
                    first = 1;
                    for (int s2 = 0; s2 < s; s2++)
                        if (stream_used(md, s2))
                            first = 0;
                }
                if (far || first || n_wrap < 1024)
                    aos_expect(&st, &ti, &to, n_wrap, TG_ERR_OVERFLOW, ob, olen, what);
                /* n * stride itself overflows size_t */
                size_t n_mul = SIZE_MAX / stride + 2;
                if (n_mul >= 2 && (far || first || n_mul < 1024)) {
                    snprintf(what, sizeof what, "%s: stream %d stride %zu n = %zu (n*stride)",
                             md->name, s, stride, n_mul);
                    aos_expect(&st, &ti, &to, n_mul, TG_ERR_OVERFLOW, ob, olen, what);
                }
            }
            /* offsets: the element ends exactly at the top of the address space (its end is
             * not representable), or base + offset itself wraps; also with n = 0 */
            for (int c = 0; c < 3; c++) {
                tg_aos_in ti = ai;
                tg_aos_out to = ao;
                const unsigned char *base = s < 4 ? (const unsigned char *)aos_stream(&ti, s)->base
                                                  : (const unsigned char *)to.base;
                size_t off;
                size_t n = c == 2 ? 0 : 1;
                if (c == 0)
                    off = (size_t)(UINTPTR_MAX - (uintptr_t)base) - e[s] + 1;
                else
                    off = (size_t)(UINTPTR_MAX - (uintptr_t)base) + 1 + 64; /* wraps */
                if (s < 4)
                    aos_stream(&ti, s)->offset = off;
                else
                    to.offset = off;
                snprintf(what, sizeof what, "%s: stream %d offset %zu n = %zu", md->name, s, off,
                         n);
                aos_expect(&st, &ti, &to, n, TG_ERR_OVERFLOW, ob, olen, what);
            }
            /* n = 0 with an offset that reaches the top without wrapping: accepted */
            {
                tg_aos_in ti = ai;
                tg_aos_out to = ao;
                if (s < 4) {
                    tg_aos_stream *ts = aos_stream(&ti, s);
                    ts->offset = (size_t)(UINTPTR_MAX - (uintptr_t)ts->base);
                } else {
                    to.offset = (size_t)(UINTPTR_MAX - (uintptr_t)to.base);
                }
                snprintf(what, sizeof what, "%s: stream %d offset to the top, n = 0", md->name,
                         s);
                aos_expect(&st, &ti, &to, 0, TG_OK, ob, olen, what);
            }
        }
    }
    munmap(ob, pg);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_aos_flush_every_isa),   cmocka_unit_test(test_soa_flush_every_isa),
        cmocka_unit_test(test_eval_flush),            cmocka_unit_test(test_zero_count_unreadable),
        cmocka_unit_test(test_soa_overflow_limit),    cmocka_unit_test(test_aos_overflow_limit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
