/* demo.c - `texgen demo`: a torus through every mode, with timings, ranges and the artifact of
 * the DX7 SDK sphere-map loop (Wyatt 2000): vertices it skips keep stale texcoords although their
 * triangles face the camera. Also holds the catalogue of modes that `info` lists. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "scene.h"
#include "tool.h"

/* ------------------------------------------------------------------------------------------ */
/* Matrices (texgen memory order). */

static void mat_identity(float m[16])
{
    memset(m, 0, 16 * sizeof(float));
    m[0] = m[5] = m[10] = m[15] = 1.0f;
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}


void tool_camera_identity(tool_camera *cam)
{
    mat_identity(cam->d3d_view);
    mat_identity(cam->gl_modelview);
}

/* ------------------------------------------------------------------------------------------ */
/* The catalogue of modes. */

static void set_d3d(tg_state *st, const tool_camera *cam, uint32_t tci)
{
    memcpy(st->view, cam->d3d_view, sizeof st->view);
    st->stage[0].texcoord_index = tci;
}

static void m_passthru(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_PASSTHRU);
}
static void m_normal(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACENORMAL);
}
static void m_position(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACEPOSITION);
}
static void m_refl_local(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACEREFLECTIONVECTOR);
    st->local_viewer = 1;
}
static void m_refl_nonlocal(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACEREFLECTIONVECTOR);
    st->local_viewer = 0;
}
static void m_sphere_lh(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_SPHEREMAP);
    st->spheremap = TG_SPHEREMAP_LH_MIRROR;
}
static void m_sphere_glv(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_SPHEREMAP);
    st->spheremap = TG_SPHEREMAP_GL_VERBATIM;
}
static void m_sdk(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_SDK_SPHEREMAP);
}
static void m_legacy(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_LEGACY_SDK_SPHEREMAP);
}
/* CAMERASPACENORMAL + COUNT2 with Microsoft's constant matrix (S3 in the semantics notes):
 * _11 = 0.5, _22 = -0.5, _41 = _42 = 0.5. */
static void m_normal_count2(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACENORMAL);
    st->stage[0].ttff = TG_TTFF_COUNT2;
    memset(st->stage[0].texture, 0, sizeof st->stage[0].texture);
    st->stage[0].texture[0] = 0.5f;
    st->stage[0].texture[5] = -0.5f;
    st->stage[0].texture[12] = 0.5f;
    st->stage[0].texture[13] = 0.5f;
}
/* The article's method (b): the object normal copied into a 3-component texcoord, COUNT2, the
 * texture matrix built from Local*World*View (World is the identity here) with _42 = +0.5. */
static void m_article(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_PASSTHRU);
    st->stage[0].ttff = TG_TTFF_COUNT2;
    tg_article_texture_matrix(cam->d3d_view, 0.5f, st->stage[0].texture);
}
/* Projective texturing from the camera: CAMERASPACEPOSITION through a 60-degree projection with
 * the scale/bias to [0,1], COUNT3|PROJECTED: (u, v, w) / w. */
static void m_projective(tg_state *st, const tool_camera *cam)
{
    const float c = 1.7320508f; /* cot(30 degrees) */
    set_d3d(st, cam, TG_TCI_CAMERASPACEPOSITION);
    st->stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    memset(st->stage[0].texture, 0, sizeof st->stage[0].texture);
    st->stage[0].texture[0] = 0.5f * c;  /* _11: u = 0.5 c x + 0.5 z */
    st->stage[0].texture[8] = 0.5f;      /* _31 */
    st->stage[0].texture[5] = -0.5f * c; /* _22: v = -0.5 c y + 0.5 z */
    st->stage[0].texture[9] = 0.5f;      /* _32 */
    st->stage[0].texture[10] = 1.0f;     /* _33: w = z */
}
/* Vertex blending with 2 weights (3 world matrices): identity, a 25-degree roll, and a
 * non-uniform stretch, so the two blend-normal policies differ. */
static void blend_worlds(tg_state *st)
{
    const float c = 0.906307787f, s = 0.422618262f; /* cos, sin 25 degrees */
    mat_identity(st->world[0]);
    mat_identity(st->world[1]);
    st->world[1][0] = c;
    st->world[1][1] = s;
    st->world[1][4] = -s;
    st->world[1][5] = c;
    mat_identity(st->world[2]);
    st->world[2][5] = 1.5f;
    st->world[2][13] = 0.2f;
    st->vertex_blend = TG_VBLEND_2WEIGHTS;
    st->normalize_normals = 1;
}
static void m_blend(tg_state *st, const tool_camera *cam)
{
    set_d3d(st, cam, TG_TCI_CAMERASPACEREFLECTIONVECTOR);
    blend_worlds(st);
}
static void m_blend_plain(tg_state *st, const tool_camera *cam)
{
    m_blend(st, cam);
    st->blend_normal = TG_BLEND_NORMAL_PLAIN_3X3;
}

static void set_gl(tg_state *st, const tool_camera *cam, uint32_t s, uint32_t t, uint32_t r,
                   uint32_t q)
{
    memcpy(st->modelview, cam->gl_modelview, sizeof st->modelview);
    st->stage[0].gl_texgen[0] = s;
    st->stage[0].gl_texgen[1] = t;
    st->stage[0].gl_texgen[2] = r;
    st->stage[0].gl_texgen[3] = q;
}
static void g_sphere(tg_state *st, const tool_camera *cam)
{
    set_gl(st, cam, TG_GL_SPHERE_MAP, TG_GL_SPHERE_MAP, TG_GL_NONE, TG_GL_NONE);
}
static void g_reflection(tg_state *st, const tool_camera *cam)
{
    uint32_t m = TG_GL_REFLECTION_MAP;
    set_gl(st, cam, m, m, m, TG_GL_NONE);
}
static void g_normal(tg_state *st, const tool_camera *cam)
{
    uint32_t m = TG_GL_NORMAL_MAP;
    set_gl(st, cam, m, m, m, TG_GL_NONE);
}
/* Linear modes: the GL default S and T planes, R = z and Q = w. */
static void g_eye(tg_state *st, const tool_camera *cam)
{
    uint32_t m = TG_GL_EYE_LINEAR;
    set_gl(st, cam, m, m, m, m);
    st->stage[0].eye_plane[2][2] = 1.0f;
    st->stage[0].eye_plane[3][3] = 1.0f;
}
static void g_object(tg_state *st, const tool_camera *cam)
{
    uint32_t m = TG_GL_OBJECT_LINEAR;
    set_gl(st, cam, m, m, m, m);
    st->stage[0].object_plane[2][2] = 1.0f;
    st->stage[0].object_plane[3][3] = 1.0f;
}

const tool_mode tool_modes[] = {
    {"d3d passthru", TG_API_D3D, TOOL_TEX_UV, m_passthru},
    {"d3d normal", TG_API_D3D, TOOL_TEX_UV, m_normal},
    {"d3d position", TG_API_D3D, TOOL_TEX_UV, m_position},
    {"d3d reflection local", TG_API_D3D, TOOL_TEX_UV, m_refl_local},
    {"d3d reflection non-local", TG_API_D3D, TOOL_TEX_UV, m_refl_nonlocal},
    {"d3d spheremap lh-mirror", TG_API_D3D, TOOL_TEX_UV, m_sphere_lh},
    {"d3d spheremap gl-verbatim", TG_API_D3D, TOOL_TEX_UV, m_sphere_glv},
    {"d3d sdk-spheremap", TG_API_D3D, TOOL_TEX_UV, m_sdk},
    {"d3d legacy sdk loop", TG_API_D3D, TOOL_TEX_UV, m_legacy},
    {"d3d normal count2 (S3)", TG_API_D3D, TOOL_TEX_UV, m_normal_count2},
    {"d3d article tex3 count2", TG_API_D3D, TOOL_TEX_NORMAL3, m_article},
    {"d3d position count3|proj", TG_API_D3D, TOOL_TEX_UV, m_projective},
    {"d3d blend2 reflection", TG_API_D3D, TOOL_TEX_UV, m_blend},
    {"d3d blend2 refl plain-3x3", TG_API_D3D, TOOL_TEX_UV, m_blend_plain},
    {"gl sphere", TG_API_GL, TOOL_TEX_UV, g_sphere},
    {"gl reflection", TG_API_GL, TOOL_TEX_UV, g_reflection},
    {"gl normal", TG_API_GL, TOOL_TEX_UV, g_normal},
    {"gl eye-linear", TG_API_GL, TOOL_TEX_UV, g_eye},
    {"gl object-linear", TG_API_GL, TOOL_TEX_UV, g_object},
};
const size_t tool_mode_count = sizeof tool_modes / sizeof tool_modes[0];

void tool_mode_state(const tool_mode *m, const tool_camera *cam, tg_tier tier, tg_state *st)
{
    if (m->api == TG_API_GL)
        tg_state_init_gl(st);
    else
        tg_state_init_d3d(st);
    m->setup(st, cam);
    st->tier = tier;
}

/* ------------------------------------------------------------------------------------------ */
/* The torus: ring radius 1 around the y axis, tube radius 0.4, analytic outward normals. */

typedef struct mesh {
    size_t nv, nt;
    float *x, *y, *z, *nx, *ny, *nz, *u, *v, *w0, *w1;
    uint32_t *tri; /* 3 per triangle, counter-clockwise seen from outside (outward cross) */
} mesh;

static int torus(unsigned nu, unsigned nv, mesh *m)
{
    const double R = 1.0, r = 0.4, two_pi = 6.283185307179586;
    m->nv = (size_t)nu * nv;
    m->nt = 2 * m->nv;
    float **arrays[] = {&m->x, &m->y, &m->z, &m->nx, &m->ny, &m->nz, &m->u, &m->v, &m->w0, &m->w1};
    size_t na = sizeof arrays / sizeof arrays[0];
    float *store = malloc(na * m->nv * sizeof(float));
    m->tri = malloc(3 * m->nt * sizeof(uint32_t));
    if (!store || !m->tri) {
        free(store);
        free(m->tri);
        return -1;
    }
    for (size_t k = 0; k < na; k++)
        *arrays[k] = store + k * m->nv;

    for (unsigned i = 0; i < nu; i++) {
        double a = two_pi * i / nu, ca = cos(a), sa = sin(a);
        for (unsigned j = 0; j < nv; j++) {
            double b = two_pi * j / nv, cb = cos(b), sb = sin(b);
            size_t k = (size_t)i * nv + j;
            double ring = R + r * cb;
            m->x[k] = (float)(ring * ca);
            m->y[k] = (float)(r * sb);
            m->z[k] = (float)(ring * sa);
            m->nx[k] = (float)(cb * ca);
            m->ny[k] = (float)sb;
            m->nz[k] = (float)(cb * sa);
            m->u[k] = (float)i / (float)nu;
            m->v[k] = (float)j / (float)nv;
            /* Blend weights in [0,1] with w0 + w1 <= 1 (w2 = 1 - w0 - w1). */
            double w0 = (ring * ca + R + r) / (2 * (R + r));
            m->w0[k] = (float)w0;
            m->w1[k] = (float)((1.0 - w0) * (0.5 + 0.5 * sb));
        }
    }
    /* Quad (i,j)-(i,j+1)-(i+1,j+1)-(i+1,j): d/dv x d/du points outward, so (p00, p01, p11) and
     * (p00, p11, p10) have outward cross products. */
    size_t t = 0;
    for (unsigned i = 0; i < nu; i++) {
        for (unsigned j = 0; j < nv; j++) {
            uint32_t p00 = i * nv + j, p01 = i * nv + (j + 1) % nv;
            uint32_t p10 = ((i + 1) % nu) * nv + j, p11 = ((i + 1) % nu) * nv + (j + 1) % nv;
            uint32_t q[6] = {p00, p01, p11, p00, p11, p10};
            memcpy(m->tri + t, q, sizeof q);
            t += 6;
        }
    }
    return 0;
}

static void mesh_free(mesh *m)
{
    free(m->x);
    free(m->tri);
}

/* ------------------------------------------------------------------------------------------ */
/* Cameras. */

typedef struct angle {
    const char *name;
    double elev, azim; /* degrees */
} angle;

static const angle angles[] = {
    {"edge-on   (elev   0)", 0.0, 20.0},   {"low       (elev +30)", 30.0, 20.0},
    {"high      (elev +60)", 60.0, 20.0},  {"top-down  (elev +90)", 90.0, 0.0},
    {"below     (elev -45)", -45.0, 20.0},
};
enum { NANGLES = sizeof angles / sizeof angles[0] };

static void camera_for(const angle *a, tool_camera *cam)
{
    const double d = 4.0, rad = 3.14159265358979323846 / 180.0;
    double el = a->elev * rad, az = a->azim * rad;
    /* In front of the torus at -z (D3D's camera looks along +z), raised by elev. */
    double eye[3] = {d * cos(el) * sin(az), d * sin(el), -d * cos(el) * cos(az)};
    double up[3] = {0.0, 1.0, 0.0};
    if (fabs(cos(el)) < 1e-9) {
        up[1] = 0.0;
        up[2] = 1.0;
    }
    /* looking at the origin, the view matrices of the scene layer (D3DXMatrixLookAtLH and
     * gluLookAt conventions) */
    const float e[3] = {(float)eye[0], (float)eye[1], (float)eye[2]}, o[3] = {0.0f, 0.0f, 0.0f};
    const float u[3] = {(float)up[0], (float)up[1], (float)up[2]};
    sc_view_matrix(TG_API_D3D, e, o, u, cam->d3d_view);
    sc_view_matrix(TG_API_GL, e, o, u, cam->gl_modelview);
}

/* ------------------------------------------------------------------------------------------ */
/* Running. */

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct bufs {
    float *out[4];
    float *cam[4]; /* camera-space positions for the face test */
} bufs;

static void fill_in(const mesh *m, const tool_mode *mode, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = m->x;
    in->y = m->y;
    in->z = m->z;
    in->nx = m->nx;
    in->ny = m->ny;
    in->nz = m->nz;
    in->weight[0] = m->w0;
    in->weight[1] = m->w1;
    if (mode->tex_input == TOOL_TEX_NORMAL3) {
        in->texcoord[0][0] = m->nx;
        in->texcoord[0][1] = m->ny;
        in->texcoord[0][2] = m->nz;
        in->texcoord_size[0] = 3;
    } else {
        in->texcoord[0][0] = m->u;
        in->texcoord[0][1] = m->v;
        in->texcoord_size[0] = 2;
    }
}

/* The output prefilled the way `eval` does it: the input texcoords, zeros after. */
static void prefill(const mesh *m, const tg_soa_in *in, float *const out[4])
{
    for (unsigned k = 0; k < 4; k++) {
        if (k < in->texcoord_size[0])
            memcpy(out[k], in->texcoord[0][k], m->nv * sizeof(float));
        else
            memset(out[k], 0, m->nv * sizeof(float));
    }
}

typedef struct row_stats {
    double ns_per_vertex;
    float smin, smax, tmin, tmax;
    size_t nonfinite;
    const char *stages;
} row_stats;

/* Times and evaluates one mode over every camera. Returns 0 or -1 after a message. */
static int run_mode(const mesh *m, const tool_mode *mode, unsigned reps, const bufs *b,
                    row_stats *rs, tg_plan *plans[NANGLES])
{
    tg_soa_in in;
    tg_soa_out out;
    fill_in(m, mode, &in);
    memset(&out, 0, sizeof out);
    for (unsigned k = 0; k < 4; k++)
        out.c[k] = b->out[k];
    out.count = 4;

    rs->smin = rs->tmin = INFINITY;
    rs->smax = rs->tmax = -INFINITY;
    rs->nonfinite = 0;
    for (int a = 0; a < NANGLES; a++) {
        prefill(m, &in, out.c);
        tg_status s = tg_run_soa(plans[a], &in, &out, m->nv);
        if (s != TG_OK) {
            tool_error("demo: %s: tg_run_soa: %s", mode->name, tg_status_str(s));
            return -1;
        }
        for (size_t i = 0; i < m->nv; i++) {
            float sv = out.c[0][i], tv = out.c[1][i];
            if (!isfinite(sv) || !isfinite(tv) || !isfinite(out.c[2][i]) ||
                !isfinite(out.c[3][i])) {
                rs->nonfinite++;
                continue;
            }
            rs->smin = fminf(rs->smin, sv);
            rs->smax = fmaxf(rs->smax, sv);
            rs->tmin = fminf(rs->tmin, tv);
            rs->tmax = fmaxf(rs->tmax, tv);
        }
    }

    /* Enough passes per repetition that one lasts well above the clock's resolution. */
    size_t per_pass = m->nv * NANGLES;
    size_t inner = (200000 + per_pass - 1) / per_pass;
    double *t = malloc(reps * sizeof(double));
    if (!t) {
        tool_error("out of memory");
        return -1;
    }
    for (unsigned r = 0; r < reps; r++) {
        double t0 = now_ns();
        for (size_t k = 0; k < inner; k++)
            for (int a = 0; a < NANGLES; a++)
                (void)tg_run_soa(plans[a], &in, &out, m->nv);
        t[r] = now_ns() - t0;
    }
    qsort(t, reps, sizeof(double), cmp_double);
    double med = reps % 2 ? t[reps / 2] : 0.5 * (t[reps / 2 - 1] + t[reps / 2]);
    rs->ns_per_vertex = med / (double)(inner * per_pass);
    free(t);
    rs->stages = tg_plan_describe(plans[0]);
    return 0;
}

static const uint32_t CANARY = 0x7fc0deadu; /* a quiet NaN no arithmetic produces */

static int is_canary(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u == CANARY;
}

/* The article's artifact for one camera. */
typedef struct artifact {
    size_t skipped, predicted, front, front_stale, mismatch;
} artifact;

static int run_artifact(const mesh *m, const tool_camera *cam, tg_tier tier, int force_isa,
                        const bufs *b, artifact *res)
{
    static const tool_mode legacy = {"legacy", TG_API_D3D, TOOL_TEX_UV, m_legacy};
    static const tool_mode sdk = {"sdk", TG_API_D3D, TOOL_TEX_UV, m_sdk};
    static const tool_mode pos = {"position", TG_API_D3D, TOOL_TEX_UV, m_position};
    const tool_mode *modes[3] = {&legacy, &sdk, &pos};
    tg_plan *plan[3] = {NULL, NULL, NULL};
    tg_soa_in in;
    tg_soa_out out;
    int rc = -1;
    float canary;
    memcpy(&canary, &CANARY, sizeof canary);

    fill_in(m, &legacy, &in);
    memset(res, 0, sizeof *res);
    for (int k = 0; k < 3; k++) {
        tg_state st;
        tool_mode_state(modes[k], cam, tier, &st);
        tg_status s = tg_plan_create(&st, &plan[k]);
        if (s != TG_OK) {
            tool_error("demo: artifact: %s: %s", modes[k]->name, tg_status_str(s));
            goto done;
        }
        if (force_isa >= 0 && tool_plan_force_isa(plan[k], (tg_isa)force_isa) != 0)
            goto done;
    }

    /* Camera-space positions: CAMERASPACEPOSITION, 4 components (x, y, z, 1). */
    memset(&out, 0, sizeof out);
    for (int k = 0; k < 4; k++)
        out.c[k] = b->cam[k];
    out.count = 4;
    if (tg_run_soa(plan[2], &in, &out, m->nv) != TG_OK)
        goto run_failed;

    /* The legacy loop over canaries: what it leaves untouched it skipped. */
    for (size_t i = 0; i < m->nv; i++)
        b->out[0][i] = b->out[1][i] = canary;
    out.c[0] = b->out[0];
    out.c[1] = b->out[1];
    out.count = 2;
    if (tg_run_soa(plan[0], &in, &out, m->nv) != TG_OK)
        goto run_failed;
    /* The branchless mapping, to check the vertices the loop did compute. */
    out.c[0] = b->out[2];
    out.c[1] = b->out[3];
    if (tg_run_soa(plan[1], &in, &out, m->nv) != TG_OK)
        goto run_failed;

    /* Listing 1's own test, in its order of operations: nz' = nx*m13 + ny*m23 + nz*m33 with
     * WV = World*View = View here. */
    const float *wv = cam->d3d_view;
    unsigned char *stale = calloc(m->nv, 1);
    if (!stale) {
        tool_error("out of memory");
        goto done;
    }
    for (size_t i = 0; i < m->nv; i++) {
        float nzp = m->nx[i] * wv[2] + m->ny[i] * wv[6] + m->nz[i] * wv[10];
        res->predicted += nzp > 0.0f;
        if (is_canary(b->out[0][i]) && is_canary(b->out[1][i])) {
            stale[i] = 1;
            res->skipped++;
        } else if (memcmp(&b->out[0][i], &b->out[2][i], sizeof(float)) != 0 ||
                   memcmp(&b->out[1][i], &b->out[3][i], sizeof(float)) != 0) {
            res->mismatch++;
        }
    }
    /* Front-facing by the camera-space face normal: the eye is at the origin, so a triangle
     * faces it when its outward normal points back along the view ray, (e1 x e2) . P0 < 0. */
    for (size_t t = 0; t < m->nt; t++) {
        const uint32_t *v = m->tri + 3 * t;
        double p[3][3];
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++)
                p[k][c] = (double)b->cam[c][v[k]];
        double e1[3], e2[3], n[3];
        for (int c = 0; c < 3; c++) {
            e1[c] = p[1][c] - p[0][c];
            e2[c] = p[2][c] - p[0][c];
        }
        cross3(e1, e2, n);
        if (dot3(n, p[0]) < 0.0) {
            res->front++;
            res->front_stale += stale[v[0]] || stale[v[1]] || stale[v[2]];
        }
    }
    free(stale);
    rc = 0;
    goto done;
run_failed:
    tool_error("demo: artifact: tg_run_soa failed");
done:
    for (int k = 0; k < 3; k++)
        tg_plan_destroy(plan[k]);
    return rc;
}

/* ------------------------------------------------------------------------------------------ */
/* Per-ISA timing on L1-resident data. */

enum {
    ISA_COUNT = TG_ISA_AVX512 + 1,
    /* 32 x 16 = 512 vertices: the largest mode (blending: 8 input streams) reads 16 KiB and
     * writes 8 KiB, so everything stays in a 32 KiB L1 data cache. */
    ISA_MESH_U = 32,
    ISA_MESH_V = 16,
    ISA_CAMERA = 1,          /* angles[1], elevation +30 */
    ISA_SAMPLE_NS = 25000,   /* each timed sample lasts about this long */
    ISA_MAX_INNER = 1 << 16, /* calls per sample, at most */
};

/* Why an ISA has no column of numbers. */
enum { CELL_RUN = 0, CELL_SKIPPED = 1 /* the CPU lacks it */, CELL_EXCLUDED = 2 /* --isa */ };

static int bits_equal(float a, float b)
{
    /* The exact tier is bit-identical on every ISA; a NaN's sign and payload are left open. */
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

/* Times one mode on every ISA of `cell` that is CELL_RUN, round-robin over the ISAs so that a
 * change of machine load or clock hits them alike. ns[i] gets the median ns/vertex. Returns the
 * number of failures (messages printed). */
static int isa_time_mode(const mesh *m, const tool_mode *mode, const tool_camera *cam,
                         const int cell[ISA_COUNT], unsigned reps, float *const ref[4],
                         float *const work[4], double *samples, double ns[ISA_COUNT])
{
    tg_plan *plans[ISA_COUNT] = {NULL};
    size_t inner[ISA_COUNT] = {0};
    tg_soa_in in;
    tg_soa_out out;
    int failures = 0, have_ref = 0, first = 1;

    for (int i = 0; i < ISA_COUNT; i++)
        ns[i] = 0.0; /* 0: not timed */
    fill_in(m, mode, &in);
    memset(&out, 0, sizeof out);
    out.count = 4;
    for (int i = 0; i < ISA_COUNT; i++) {
        if (cell[i] != CELL_RUN)
            continue;
        tg_state st;
        tool_mode_state(mode, cam, TG_TIER_EXACT, &st);
        tg_status s = tg_plan_create(&st, &plans[i]);
        if (s != TG_OK) {
            printf("  %s: plan rejected: %s\n", mode->name, tg_status_str(s));
            failures++;
            goto done;
        }
        if (tool_plan_force_isa(plans[i], (tg_isa)i) != 0) {
            failures++;
            goto done;
        }
        if (tg_plan_isa(plans[i]) != (tg_isa)i || tg_plan_tier(plans[i]) != TG_TIER_EXACT) {
            printf("  %s: the plan runs %s, tier %s; wanted %s, exact\n", mode->name,
                   tg_isa_name(tg_plan_isa(plans[i])),
                   tool_name_of(tool_tier_names, (uint32_t)tg_plan_tier(plans[i])),
                   tg_isa_name((tg_isa)i));
            failures++;
            goto done;
        }

        /* One checked run: in the exact tier every ISA must give the lowest one's bytes. */
        float *const *dst = first ? ref : work;
        for (int k = 0; k < 4; k++)
            out.c[k] = dst[k];
        prefill(m, &in, out.c);
        s = tg_run_soa(plans[i], &in, &out, m->nv);
        if (s != TG_OK) {
            tool_error("demo: %s on %s: tg_run_soa: %s", mode->name, tg_isa_name((tg_isa)i),
                       tg_status_str(s));
            failures++;
            goto done;
        }
        if (first) {
            have_ref = i == TG_ISA_SCALAR;
            first = 0;
        } else if (have_ref) {
            size_t diff = 0;
            for (int k = 0; k < 4; k++)
                for (size_t v = 0; v < m->nv; v++)
                    diff += !bits_equal(ref[k][v], work[k][v]);
            if (diff) {
                printf("  MISMATCH: %s on %s: %zu outputs differ from scalar (exact tier)\n",
                       mode->name, tg_isa_name((tg_isa)i), diff);
                failures++;
            }
        }
    }

    /* Timing writes the same values again into one set of buffers. */
    for (int k = 0; k < 4; k++)
        out.c[k] = work[k];
    /* Warm up and calibrate: enough calls per sample that one lasts about ISA_SAMPLE_NS. */
    for (int i = 0; i < ISA_COUNT; i++) {
        if (!plans[i])
            continue;
        double best = HUGE_VAL;
        for (int w = 0; w < 4; w++) {
            double t0 = now_ns();
            (void)tg_run_soa(plans[i], &in, &out, m->nv);
            double t = now_ns() - t0;
            best = t < best ? t : best;
        }
        double calls = ceil((double)ISA_SAMPLE_NS / (best > 1.0 ? best : 1.0));
        inner[i] = calls > (double)ISA_MAX_INNER ? (size_t)ISA_MAX_INNER : (size_t)calls;
    }
    for (unsigned r = 0; r < reps; r++) {
        for (int i = 0; i < ISA_COUNT; i++) {
            if (!plans[i])
                continue;
            double t0 = now_ns();
            for (size_t k = 0; k < inner[i]; k++)
                (void)tg_run_soa(plans[i], &in, &out, m->nv);
            samples[(size_t)i * reps + r] = (now_ns() - t0) / (double)(inner[i] * m->nv);
        }
    }
    for (int i = 0; i < ISA_COUNT; i++) {
        if (!plans[i])
            continue;
        double *t = samples + (size_t)i * reps;
        qsort(t, reps, sizeof(double), cmp_double);
        ns[i] = reps % 2 ? t[reps / 2] : 0.5 * (t[reps / 2 - 1] + t[reps / 2]);
    }
done:
    for (int i = 0; i < ISA_COUNT; i++)
        tg_plan_destroy(plans[i]);
    return failures;
}

/* The per-ISA table and the quick speed check. force_isa >= 0: only that ISA runs (--isa).
 * Returns the number of failures. */
static int isa_table(unsigned reps, int force_isa)
{
    int cell[ISA_COUNT], nrun = 0, failures = 0;
    for (int i = 0; i < ISA_COUNT; i++) {
        if (!tg_isa_supported((tg_isa)i))
            cell[i] = CELL_SKIPPED;
        else if (force_isa >= 0 && i != force_isa)
            cell[i] = CELL_EXCLUDED;
        else
            cell[i] = CELL_RUN;
        nrun += cell[i] == CELL_RUN;
    }

    mesh m;
    if (torus(ISA_MESH_U, ISA_MESH_V, &m) != 0) {
        tool_error("out of memory");
        return 1;
    }
    float *store = malloc(8 * m.nv * sizeof(float));
    double *samples = malloc((size_t)ISA_COUNT * reps * sizeof(double));
    double(*ns)[ISA_COUNT] = malloc(tool_mode_count * sizeof *ns);
    if (!store || !samples || !ns) {
        tool_error("out of memory");
        failures = 1;
        goto done;
    }
    float *ref[4], *work[4];
    for (int k = 0; k < 4; k++) {
        ref[k] = store + (size_t)k * m.nv;
        work[k] = store + (size_t)(4 + k) * m.nv;
    }
    tool_camera cam;
    camera_for(&angles[ISA_CAMERA], &cam);

    printf("\nPer-ISA timing, L1-resident: torus %ux%u (%zu vertices), camera at elevation %+.0f,\n"
           "tier exact (tg_plan_tier) on every ISA, each forced with tg_plan_set_isa; ns/vertex,\n"
           "median of %u samples of about %d us taken round-robin over the ISAs; (Nx) = speedup\n"
           "vs scalar.%s\n\n",
           ISA_MESH_U, ISA_MESH_V, m.nv, angles[ISA_CAMERA].elev, reps, ISA_SAMPLE_NS / 1000,
           nrun > 1 ? " Every ISA's output is checked bit-identical to scalar's." : "");
    printf("%-26s", "mode");
    for (int i = 0; i < ISA_COUNT; i++)
        printf("  %14s", tg_isa_name((tg_isa)i));
    printf("\n");
    for (size_t k = 0; k < tool_mode_count; k++) {
        const tool_mode *mode = &tool_modes[k];
        failures += isa_time_mode(&m, mode, &cam, cell, reps, ref, work, samples, ns[k]);
        printf("%-26s", mode->name);
        for (int i = 0; i < ISA_COUNT; i++) {
            char c[32];
            if (cell[i] == CELL_SKIPPED)
                snprintf(c, sizeof c, "skipped");
            else if (cell[i] == CELL_EXCLUDED)
                snprintf(c, sizeof c, "-");
            else if (ns[k][i] <= 0.0)
                snprintf(c, sizeof c, "failed");
            else if (i == TG_ISA_SCALAR || cell[TG_ISA_SCALAR] != CELL_RUN ||
                     ns[k][TG_ISA_SCALAR] <= 0.0)
                snprintf(c, sizeof c, "%.3f", ns[k][i]);
            else
                snprintf(c, sizeof c, "%.3f (%.1fx)", ns[k][i], ns[k][TG_ISA_SCALAR] / ns[k][i]);
            printf("  %14s", c);
        }
        printf("\n");
    }
    int skipped = 0, excluded = 0;
    for (int i = 0; i < ISA_COUNT; i++) {
        skipped += cell[i] == CELL_SKIPPED;
        excluded += cell[i] == CELL_EXCLUDED;
    }
    if (skipped)
        printf("skipped: this CPU does not support the ISA (best: %s)\n",
               tg_isa_name(tg_isa_best()));
    if (excluded)
        printf("-: not run, --isa %s runs that ISA only\n", tg_isa_name((tg_isa)force_isa));

    /* Quick speed check: informational only, since a shared or frequency-scaling machine can
     * flip close calls. */
    printf("\nQuick speed check (is each ISA faster than the one below it? informational, never "
           "a failure):\n");
    if (nrun < 2) {
        printf("  not applicable: only %s runs%s\n",
               nrun ? tg_isa_name((tg_isa)(force_isa >= 0 ? force_isa : TG_ISA_SCALAR)) : "no ISA",
               force_isa >= 0 ? " (--isa)" : "");
        goto done;
    }
    int faster = 0, compared = 0;
    for (size_t k = 0; k < tool_mode_count; k++) {
        printf("  %-26s", tool_modes[k].name);
        for (int i = 1; i < ISA_COUNT; i++) {
            if (cell[i] != CELL_RUN)
                continue;
            int lo = i - 1;
            while (lo >= 0 && cell[lo] != CELL_RUN)
                lo--;
            if (lo < 0)
                continue;
            if (ns[k][i] <= 0.0 || ns[k][lo] <= 0.0) {
                printf("  %s>%s: failed", tg_isa_name((tg_isa)i), tg_isa_name((tg_isa)lo));
                continue;
            }
            int yes = ns[k][i] < ns[k][lo];
            faster += yes;
            compared++;
            printf("  %s>%s: %-3s %4.2fx", tg_isa_name((tg_isa)i), tg_isa_name((tg_isa)lo),
                   yes ? "yes" : "no", ns[k][lo] / ns[k][i]);
        }
        printf("\n");
    }
    printf("  %d of %d comparisons faster\n", faster, compared);
done:
    free(ns);
    free(samples);
    free(store);
    mesh_free(&m);
    return failures;
}

/* ------------------------------------------------------------------------------------------ */

static const char demo_help[] =
    "Usage: texgen demo [--segments U,V] [--reps N] [--tier exact|fast|approx|precise]\n"
    "                   [--isa scalar|sse2|avx2|avx512]\n"
    "\n"
    "Runs a built-in torus (U x V segments, default 64,32; analytic normals; ring radius 1, tube\n"
    "radius 0.4) seen by a camera at distance 4 from five angles through every mode: each D3D\n"
    "TCI mode (SPHEREMAP with both policies, reflection with local and non-local viewer), the\n"
    "SDK sphere mapping and the legacy SDK loop, texture matrices (COUNT2 with the constant\n"
    "matrix and with the article's matrix, COUNT3|PROJECTED), vertex blending with 2 weights\n"
    "under both blend-normal policies, and each GL texgen mode.\n"
    "\n"
    "The first table gives per mode: the vertices evaluated (mesh x cameras), ns per vertex\n"
    "(median of N timed repetitions, CLOCK_MONOTONIC), the ranges of s and t, the number of\n"
    "vertices with a non-finite output and the plan's stages. The output is prefilled with the\n"
    "mesh's (u, v), so the legacy loop's ranges include the stale values it leaves.\n"
    "\n"
    "The second table shows the artifact Wyatt's article describes: per camera, how many\n"
    "vertices the legacy loop skips (camera-space nz' > 0, so their texcoords stay stale), how\n"
    "many Listing 1's own test selects, and how many triangles facing the camera (by the\n"
    "camera-space face normal; occlusion is not considered) have at least one stale vertex. In\n"
    "the exact tier the demo also checks that the library skips exactly the vertices Listing\n"
    "1's test selects and computes the others exactly like sdk-spheremap.\n"
    "\n"
    "The third table times every mode on every ISA the CPU supports (the others are shown as\n"
    "'skipped') over a 512-vertex torus small enough to stay in the L1 data cache, in the exact\n"
    "tier whatever --tier says, each ISA forced with tg_plan_set_isa: the median ns/vertex of\n"
    "4N+1 samples (N = --reps) taken round-robin over the ISAs, and the speedup over scalar.\n"
    "Each ISA's output is checked bit-identical to scalar's. The quick speed check below it\n"
    "says, per mode, whether each ISA beat the one below it; it is informational only (a busy\n"
    "or frequency-scaling machine can flip close calls) and never fails the demo.\n"
    "\n"
    "  --segments U,V   torus segments around the ring and the tube (3..4096 each, at most\n"
    "                   1048576 vertices)\n"
    "  --reps N         timed repetitions per mode (1..1000, default 15)\n"
    "  --tier T         precision tier of the first two tables (default exact)\n"
    "  --isa X          run every plan on exactly ISA X (tg_plan_set_isa), whatever TEXGEN_ISA\n"
    "                   says; the third table then has X's column only. Default: the best ISA\n"
    "                   the CPU has, capped by TEXGEN_ISA ('texgen info' shows both). If the CPU\n"
    "                   lacks X, texgen says so and exits with status 1 before running anything\n"
    "\n"
    "Exit status: 0 when every mode ran and the checks agree, 1 otherwise (also for an --isa the\n"
    "CPU lacks), 2 for bad options (also for an unknown --isa name).\n";

enum { D_HELP, D_SEGMENTS, D_REPS, D_TIER, D_ISA };
static const tool_opt demo_opts[] = {
    {"help", 0, D_HELP}, {"segments", 1, D_SEGMENTS}, {"reps", 1, D_REPS},
    {"tier", 1, D_TIER}, {"isa", 1, D_ISA},           {NULL, 0, 0},
};

static int parse_segments(const char *arg, unsigned *nu, unsigned *nv)
{
    char a[32], err[320];
    const char *comma = strchr(arg, ',');
    unsigned long u, v;
    if (!comma || (size_t)(comma - arg) >= sizeof a)
        return tool_usage_error("demo", "--segments: expected U,V (two whole numbers)");
    memcpy(a, arg, (size_t)(comma - arg));
    a[comma - arg] = '\0';
    if (tool_parse_uint(a, 3, 4096, &u, err, sizeof err) != 0 ||
        tool_parse_uint(comma + 1, 3, 4096, &v, err, sizeof err) != 0)
        return tool_usage_error("demo", "--segments: %s", err);
    if (u * v > (1ul << 20))
        return tool_usage_error("demo", "--segments: %lu x %lu is more than 1048576 vertices", u,
                                v);
    *nu = (unsigned)u;
    *nv = (unsigned)v;
    return 0;
}

int tool_demo(int argc, char **argv)
{
    unsigned nu = 64, nvs = 32, reps = 15;
    tg_tier tier = TG_TIER_EXACT;
    int force_isa = -1; /* --isa, or -1 */
    const char *arg;
    char err[320];

    for (int i = 1; i < argc;) {
        int k = tool_getopt("demo", demo_opts, argc, argv, &i, &arg);
        if (k < 0)
            return TOOL_EXIT_USAGE;
        unsigned long v;
        uint32_t e;
        switch (demo_opts[k].id) {
        case D_HELP:
            fputs(demo_help, stdout);
            return TOOL_EXIT_OK;
        case D_SEGMENTS:
            if (parse_segments(arg, &nu, &nvs) != 0)
                return TOOL_EXIT_USAGE;
            break;
        case D_REPS:
            if (tool_parse_uint(arg, 1, 1000, &v, err, sizeof err) != 0)
                return tool_usage_error("demo", "--reps: %s", err);
            reps = (unsigned)v;
            break;
        case D_ISA: {
            tg_isa isa;
            if (tool_parse_isa("demo", arg, &isa) != 0)
                return TOOL_EXIT_USAGE;
            force_isa = (int)isa;
            break;
        }
        default:
            if (tool_lookup(tool_tier_names, arg, &e) != 0)
                return tool_usage_error("demo", "--tier: unknown tier '%s'", arg);
            tier = (tg_tier)e;
            break;
        }
    }

    /* Refuse an ISA this CPU lacks before building or running anything. */
    if (force_isa >= 0 && tool_require_isa((tg_isa)force_isa) != 0)
        return TOOL_EXIT_FAIL;

    /* What runs, as the library reports it for a plan of the first mode. */
    tg_isa run_isa;
    tg_tier run_tier;
    {
        tool_camera cam;
        tg_state st;
        tg_plan *probe;
        tool_camera_identity(&cam);
        tool_mode_state(&tool_modes[0], &cam, tier, &st);
        tg_status s = tg_plan_create(&st, &probe);
        if (s != TG_OK) {
            tool_error("demo: %s: %s", tool_modes[0].name, tg_status_str(s));
            return TOOL_EXIT_FAIL;
        }
        if (force_isa >= 0 && tool_plan_force_isa(probe, (tg_isa)force_isa) != 0) {
            tg_plan_destroy(probe);
            return TOOL_EXIT_FAIL;
        }
        run_isa = tg_plan_isa(probe);
        run_tier = tg_plan_tier(probe);
        tg_plan_destroy(probe);
    }

    mesh m;
    bufs b;
    if (torus(nu, nvs, &m) != 0) {
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    float *store = malloc(8 * m.nv * sizeof(float));
    if (!store) {
        mesh_free(&m);
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    for (int k = 0; k < 4; k++) {
        b.out[k] = store + (size_t)k * m.nv;
        b.cam[k] = store + (size_t)(4 + k) * m.nv;
    }
    tool_camera cams[NANGLES];
    for (int a = 0; a < NANGLES; a++)
        camera_for(&angles[a], &cams[a]);

    int failures = 0;
    printf("texgen %s demo: torus %ux%u (%zu vertices, %zu triangles), %d cameras, isa %s, "
           "tier %s, median of %u reps\n",
           tg_version(), nu, nvs, m.nv, m.nt, NANGLES, tg_isa_name(run_isa),
           tool_name_of(tool_tier_names, (uint32_t)run_tier), reps);
    printf("ISA in use: %s (%s; best %s)\n", tg_isa_name(run_isa),
           force_isa >= 0 ? "forced by --isa with tg_plan_set_isa"
                          : "tg_isa_active: the best within the TEXGEN_ISA cap",
           tg_isa_name(tg_isa_best()));
    printf("tier in use: %s (tg_plan_tier; the per-ISA table below always uses exact)\n\n",
           tool_name_of(tool_tier_names, (uint32_t)run_tier));
    printf("%-26s %8s %9s %10s %10s %10s %10s %9s  %s\n", "mode", "vertices", "ns/vertex", "s min",
           "s max", "t min", "t max", "nonfinite", "stages");
    for (size_t k = 0; k < tool_mode_count; k++) {
        const tool_mode *mode = &tool_modes[k];
        tg_plan *plans[NANGLES] = {NULL};
        row_stats rs;
        tg_status s = TG_OK;
        for (int a = 0; a < NANGLES && s == TG_OK; a++) {
            tg_state st;
            tool_mode_state(mode, &cams[a], tier, &st);
            s = tg_plan_create(&st, &plans[a]);
            if (s == TG_OK && force_isa >= 0)
                s = tg_plan_set_isa(plans[a], (tg_isa)force_isa);
        }
        if (s != TG_OK) {
            printf("%-26s plan rejected: %s\n", mode->name, tg_status_str(s));
            failures++;
        } else if (tg_plan_isa(plans[0]) != run_isa || tg_plan_tier(plans[0]) != tier) {
            printf("%-26s the plan runs %s, tier %s, not what the header says\n", mode->name,
                   tg_isa_name(tg_plan_isa(plans[0])),
                   tool_name_of(tool_tier_names, (uint32_t)tg_plan_tier(plans[0])));
            failures++;
        } else if (run_mode(&m, mode, reps, &b, &rs, plans) != 0) {
            failures++;
        } else {
            printf("%-26s %8zu %9.2f %10.4g %10.4g %10.4g %10.4g %9zu  %s\n", mode->name,
                   m.nv * NANGLES, rs.ns_per_vertex, (double)rs.smin, (double)rs.smax,
                   (double)rs.tmin, (double)rs.tmax, rs.nonfinite, rs.stages);
        }
        for (int a = 0; a < NANGLES; a++)
            tg_plan_destroy(plans[a]);
    }

    printf("\nThe legacy SDK loop (DX7 SphereMap sample, article Listing 1) skips vertices whose\n"
           "camera-space normal has nz' > 0; they keep stale texcoords. Triangles facing the\n"
           "camera with such a vertex are textured wrongly (the article's point: vertices do not\n"
           "face backwards, polygons do). sdk-spheremap has no skip and no stale vertex.\n\n");
    printf("%-22s %9s %9s %12s %18s\n", "camera", "skipped", "nz'>0", "front tris",
           "front w/ stale");
    for (int a = 0; a < NANGLES; a++) {
        artifact res;
        if (run_artifact(&m, &cams[a], tier, force_isa, &b, &res) != 0) {
            failures++;
            continue;
        }
        printf("%-22s %9zu %9zu %12zu %11zu (%4.1f%%)\n", angles[a].name, res.skipped,
               res.predicted, res.front, res.front_stale,
               res.front ? 100.0 * (double)res.front_stale / (double)res.front : 0.0);
        /* In the exact tier the loop's test and formula are fixed, so the library must skip
         * exactly the vertices Listing 1 skips and compute the others like sdk-spheremap. */
        if (tier == TG_TIER_EXACT && res.skipped != res.predicted) {
            printf("  MISMATCH: the library skipped %zu vertices, Listing 1's test gives %zu\n",
                   res.skipped, res.predicted);
            failures++;
        }
        if (tier == TG_TIER_EXACT && res.mismatch) {
            printf("  MISMATCH: %zu computed vertices differ from sdk-spheremap\n", res.mismatch);
            failures++;
        }
    }
    free(store);
    mesh_free(&m);

    failures += isa_table(4 * reps + 1, force_isa);

    if (failures) {
        printf("\n%d failure%s\n", failures, failures > 1 ? "s" : "");
        return TOOL_EXIT_FAIL;
    }
    return fflush(stdout) == 0 ? TOOL_EXIT_OK : TOOL_EXIT_FAIL;
}
