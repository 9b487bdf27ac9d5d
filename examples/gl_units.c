/*
 * gl_units.c - texgen as the texture-coordinate stage of an OpenGL 1.x wrapper with two texture
 * units, over structure-of-arrays vertex data.
 *
 * Written the way a wrapper author would write it: against the installed <texgen.h> and
 * -ltexgen only. The wrapper keeps a plain mirror of the GL state (GLContext below), updated by
 * its glTexGen / glEnable / glLoadMatrix entry points, and hands it to texgen with the GL values
 * unchanged (texgen's TG_GL_* are gl.h's numbers).
 *
 *   cc -std=c11 gl_units.c -ltexgen -lm && ./a.out
 *
 * main() sets up
 *   unit 0: no texgen (GL_TEXTURE_GEN_* disabled): texcoord set 0 through the unit's texture
 *           matrix (a rotation about the texture's centre and a scroll);
 *   unit 1: GL_SPHERE_MAP on S and T, GL_EYE_LINEAR on R with a plane given while the view
 *           matrix was current (world-space height), Q without texgen from the unit's texcoord
 *           set, which the vertices do not have (so the current texcoord's q, 1),
 * runs gl_texcoords on a small mesh, checks every value against the formulas written out below
 * in double precision and exits 1 on any mismatch.
 */
#include <texgen.h>

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * The wrapper's GL vocabulary: gl.h's values (a real wrapper includes gl.h).
 */
typedef float GLfloat;
typedef unsigned int GLenum;
typedef unsigned char GLboolean;

#define GL_S 0x2000u
#define GL_T 0x2001u
#define GL_R 0x2002u
#define GL_Q 0x2003u
#define GL_TEXTURE_GEN_MODE 0x2500u
#define GL_OBJECT_PLANE 0x2501u
#define GL_EYE_PLANE 0x2502u
#define GL_EYE_LINEAR 0x2400u
#define GL_OBJECT_LINEAR 0x2401u
#define GL_SPHERE_MAP 0x2402u
#define GL_INVALID_ENUM 0x0500u
#define GL_INVALID_OPERATION 0x0502u

_Static_assert(GL_SPHERE_MAP == TG_GL_SPHERE_MAP && GL_EYE_LINEAR == TG_GL_EYE_LINEAR &&
                   GL_OBJECT_LINEAR == TG_GL_OBJECT_LINEAR,
               "texgen's modes are gl.h's values");

#define MAX_UNITS 2

/* One texture unit's state. */
typedef struct TexUnit {
    GLfloat texture[16];       /* the unit's GL_TEXTURE matrix, glLoadMatrixf order */
    GLboolean gen_enabled[4];  /* glEnable(GL_TEXTURE_GEN_S .. Q) */
    GLenum gen_mode[4];        /* GL_TEXTURE_GEN_MODE of S, T, R, Q */
    GLfloat eye_plane[4][4];   /* GL_EYE_PLANE as GL stores it: in eye space */
    GLfloat object_plane[4][4];
} TexUnit;

typedef struct GLContext {
    GLfloat modelview[16]; /* the current GL_MODELVIEW matrix */
    GLboolean normalize;   /* glEnable(GL_NORMALIZE) */
    GLboolean rescale_normal;
    TexUnit unit[MAX_UNITS];
    GLenum error; /* glGetError */
} GLContext;

static void set_identity(GLfloat m[16])
{
    memset(m, 0, 16 * sizeof m[0]);
    m[0] = m[5] = m[10] = m[15] = 1.0f;
}

/* The GL initial state. */
static void ctx_init(GLContext *ctx)
{
    memset(ctx, 0, sizeof *ctx);
    set_identity(ctx->modelview);
    for (int u = 0; u < MAX_UNITS; u++) {
        TexUnit *tu = &ctx->unit[u];
        set_identity(tu->texture);
        for (int c = 0; c < 4; c++)
            tu->gen_mode[c] = GL_EYE_LINEAR;
        tu->eye_plane[0][0] = tu->object_plane[0][0] = 1.0f; /* S = (1, 0, 0, 0) */
        tu->eye_plane[1][1] = tu->object_plane[1][1] = 1.0f; /* T = (0, 1, 0, 0) */
    }
}

/* glMultMatrixf on the modelview (column vectors: M = M * m). */
static void wrap_MultMatrixf(GLContext *ctx, const GLfloat m[16])
{
    GLfloat r[16];
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++) {
            float acc = 0.0f;
            for (int k = 0; k < 4; k++)
                acc += ctx->modelview[4 * k + row] * m[4 * col + k];
            r[4 * col + row] = acc;
        }
    memcpy(ctx->modelview, r, sizeof r);
}

/* glTexGeni(coord, GL_TEXTURE_GEN_MODE, mode) on unit u. */
static void wrap_TexGeni(GLContext *ctx, int u, GLenum coord, GLenum pname, GLenum mode)
{
    if (coord < GL_S || coord > GL_Q || pname != GL_TEXTURE_GEN_MODE) {
        ctx->error = GL_INVALID_ENUM;
        return;
    }
    /* The mode is checked against the coordinate when the state is used (tg_state_check says
     * why, e.g. SPHERE_MAP on R). */
    ctx->unit[u].gen_mode[coord - GL_S] = mode;
}

/* glTexGenfv(coord, GL_EYE_PLANE / GL_OBJECT_PLANE, plane) on unit u: an eye plane is stored
 * multiplied by the inverse of the modelview current now. */
static void wrap_TexGenfv(GLContext *ctx, int u, GLenum coord, GLenum pname, const GLfloat p[4])
{
    if (coord < GL_S || coord > GL_Q) {
        ctx->error = GL_INVALID_ENUM;
        return;
    }
    TexUnit *tu = &ctx->unit[u];
    if (pname == GL_OBJECT_PLANE) {
        memcpy(tu->object_plane[coord - GL_S], p, 4 * sizeof p[0]);
    } else if (pname == GL_EYE_PLANE) {
        tg_status s = tg_gl_eye_plane(p, ctx->modelview, tu->eye_plane[coord - GL_S]);
        if (s != TG_OK) {
            fprintf(stderr, "glTexGenfv(GL_EYE_PLANE): %s\n", tg_status_str(s));
            ctx->error = GL_INVALID_OPERATION;
        }
    } else {
        ctx->error = GL_INVALID_ENUM;
    }
}

/* The client arrays: positions and normals (object space), and each unit's texcoord set as one
 * array per component (size 0: the vertices have no such set). */
typedef struct VertexArrays {
    const GLfloat *x, *y, *z;
    const GLfloat *nx, *ny, *nz;
    const GLfloat *texcoord[MAX_UNITS][4];
    uint32_t texcoord_size[MAX_UNITS];
} VertexArrays;

/* Where unit u's generated coordinates go: count (1..4) arrays s, t, r, q. */
typedef struct TexcoordOut {
    GLfloat *c[4];
    uint32_t count;
} TexcoordOut;

/* Generates the texture coordinates of units 0 .. units-1 for n vertices. Returns TG_OK or the
 * error, with its reason on stderr; on error nothing is written. (A wrapper would keep the plan
 * until the state changes; it is made per call here to stay short.) */
static int gl_texcoords(const GLContext *ctx, int units, const VertexArrays *va,
                        const TexcoordOut out[], size_t n)
{
    if (units < 1 || units > MAX_UNITS)
        return TG_ERR_COMPONENTS;
    tg_state st;
    tg_state_init_gl(&st);
    memcpy(st.modelview, ctx->modelview, sizeof st.modelview);
    st.gl_normalize = ctx->normalize;
    st.gl_rescale_normal = ctx->rescale_normal;
    st.stage_count = (uint32_t)units;
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = va->x, in.y = va->y, in.z = va->z;
    in.nx = va->nx, in.ny = va->ny, in.nz = va->nz;
    tg_soa_out so[MAX_UNITS];
    for (int u = 0; u < units; u++) {
        const TexUnit *tu = &ctx->unit[u];
        tg_stage_state *ss = &st.stage[u];
        for (int c = 0; c < 4; c++)
            ss->gl_texgen[c] = tu->gen_enabled[c] ? tu->gen_mode[c] : TG_GL_NONE;
        memcpy(ss->eye_plane, tu->eye_plane, sizeof ss->eye_plane);
        memcpy(ss->object_plane, tu->object_plane, sizeof ss->object_plane);
        memcpy(ss->texture, tu->texture, sizeof ss->texture);
        /* unit u reads texcoord set u */
        for (int c = 0; c < 4; c++)
            in.texcoord[u][c] = va->texcoord[u][c];
        in.texcoord_size[u] = va->texcoord_size[u];
        memcpy(so[u].c, out[u].c, sizeof so[u].c);
        so[u].count = out[u].count;
        so[u].flags = 0;
    }

    tg_plan *plan;
    tg_status s = tg_plan_create(&st, &plan);
    if (s != TG_OK) {
        char why[200];
        tg_state_check(&st, why, sizeof why);
        fprintf(stderr, "gl_texcoords: GL state: %s (%s)\n", why, tg_status_str(s));
        return s;
    }
    s = tg_run_soa(plan, &in, so, n);
    if (s != TG_OK)
        fprintf(stderr, "gl_texcoords: %zu vertices: %s\n", n, tg_status_str(s));
    tg_plan_destroy(plan);
    return s;
}

/* =============================================================================================
 * The application side and the self-check.
 */

#define NV 8
static const GLfloat px[NV] = {0.0f, 0.8f, -0.7f, 0.3f, -0.2f, 0.6f, -0.9f, 0.1f};
static const GLfloat py[NV] = {1.0f, 0.3f, 0.4f, -0.9f, -0.3f, 0.6f, -0.1f, 0.2f};
static const GLfloat pz[NV] = {0.0f, -0.5f, 0.6f, 0.2f, -0.9f, 0.5f, -0.4f, 1.0f};
/* normals of no particular length (GL_NORMALIZE is on) */
static const GLfloat nx[NV] = {0.1f, 1.6f, -0.7f, 0.2f, -0.3f, 0.9f, -2.5f, 0.0f};
static const GLfloat ny[NV] = {2.0f, 0.5f, 0.5f, -1.8f, -0.2f, 0.8f, 0.1f, 0.3f};
static const GLfloat nz[NV] = {-0.2f, -1.1f, 0.5f, 0.3f, -1.9f, 0.9f, -0.9f, 1.2f};
static const GLfloat s0[NV] = {0.5f, 0.9f, 0.15f, 0.6f, 0.45f, 0.8f, 0.05f, 0.5f};
static const GLfloat t0[NV] = {0.0f, 0.35f, 0.3f, 1.0f, 0.8f, 0.25f, 0.6f, 0.5f};

/* ---- matrices (column-major, glLoadMatrixf order: m[4 * col + row]) ---- */

/* (Matrix parameters are not const: C11 does not convert double (*)[4] to
 * const double (*)[4].) */
static void to_gl(double a[4][4], GLfloat m[16]) /* a[row][col] */
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            m[4 * c + r] = (GLfloat)a[r][c];
}

static void dmul(double a[4][4], double b[4][4], double out[4][4])
{
    double t[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double acc = 0.0;
            for (int k = 0; k < 4; k++)
                acc += a[i][k] * b[k][j];
            t[i][j] = acc;
        }
    memcpy(out, t, sizeof t);
}

/* gluLookAt */
static void look_at(const double eye[3], const double at[3], const double up[3], GLfloat m[16])
{
    double f[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
    double lf = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; i++)
        f[i] /= lf;
    double s[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2],
                   f[0] * up[1] - f[1] * up[0]};
    double ls = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int i = 0; i < 3; i++)
        s[i] /= ls;
    double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2],
                   s[0] * f[1] - s[1] * f[0]};
    double a[4][4] = {
        {s[0], s[1], s[2], -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2])},
        {u[0], u[1], u[2], -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2])},
        {-f[0], -f[1], -f[2], f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]},
        {0, 0, 0, 1},
    };
    to_gl(a, m);
}

/* ---- the reference: the formulas in double ---- */

static double mv_row(const GLfloat m[16], int row, const double v[4])
{
    return (double)m[row] * v[0] + (double)m[4 + row] * v[1] + (double)m[8 + row] * v[2] +
           (double)m[12 + row] * v[3];
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= l;
}

/* Unit 0: (s, t, 0, 1) through the texture matrix: s', t'. */
static void ref_unit0(const GLContext *ctx, int i, double st[2])
{
    const double v[4] = {(double)s0[i], (double)t0[i], 0.0, 1.0};
    st[0] = mv_row(ctx->unit[0].texture, 0, v);
    st[1] = mv_row(ctx->unit[0].texture, 1, v);
}

/* Unit 1 (texture matrix identity): S, T sphere map in eye space; R = plane . (model * p), the
 * eye-linear plane given while `view` was current and drawn with modelview = view * model; Q the
 * current texcoord's 1. */
static void ref_unit1(const GLContext *ctx, const GLfloat model[16], const double plane[4], int i,
                      double strq[4])
{
    const double p[4] = {(double)px[i], (double)py[i], (double)pz[i], 1.0};
    const GLfloat *mv = ctx->modelview;
    double u[3] = {mv_row(mv, 0, p), mv_row(mv, 1, p), mv_row(mv, 2, p)};
    normalize3(u);
    /* N = (MV^-1)^T n: the cofactor matrix of MV's 3x3 over its determinant */
    double a[3][3], cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            a[r][c] = (double)mv[4 * c + r];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
        }
    double det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
    const double n[3] = {(double)nx[i], (double)ny[i], (double)nz[i]};
    double N[3];
    for (int r = 0; r < 3; r++)
        N[r] = (cof[r][0] * n[0] + cof[r][1] * n[1] + cof[r][2] * n[2]) / det;
    normalize3(N); /* GL_NORMALIZE */
    double nu = N[0] * u[0] + N[1] * u[1] + N[2] * u[2];
    double r[3] = {u[0] - 2 * nu * N[0], u[1] - 2 * nu * N[1], u[2] - 2 * nu * N[2]};
    double m = 2 * sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1) * (r[2] + 1));
    strq[0] = r[0] / m + 0.5;
    strq[1] = r[1] / m + 0.5;
    const double w[3] = {mv_row(model, 0, p), mv_row(model, 1, p), mv_row(model, 2, p)};
    strq[2] = plane[0] * w[0] + plane[1] * w[1] + plane[2] * w[2] + plane[3];
    strq[3] = 1.0;
}

static int failures;
static double max_err;

static void expect_close(int unit, int vertex, int comp, float got, double want)
{
    double err = fabs((double)got - want);
    if (err > max_err)
        max_err = err;
    if (!(err <= 1e-5 * fmax(1.0, fabs(want)))) {
        if (failures < 20)
            printf("MISMATCH unit %d vertex %d %c: got %.9g, want %.9g\n", unit, vertex,
                   "strq"[comp], (double)got, want);
        failures++;
    }
}

int main(void)
{
    const double pi = 3.14159265358979323846;
    GLContext ctx;
    ctx_init(&ctx);
    printf("texgen %s on %s: 2 GL texture units (texture matrix; SPHERE_MAP S,T + EYE_LINEAR R)\n",
           tg_version(), tg_isa_name(tg_isa_active()));

    /* The camera: glLoadIdentity(); gluLookAt(...). */
    GLfloat view[16];
    const double eye[3] = {0.5, 1.5, 4.0}, at[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    look_at(eye, at, up, view);
    memcpy(ctx.modelview, view, sizeof view);

    /* Unit 1, R: the world-space plane y = 0.25 given now, with the view matrix current. */
    const GLfloat plane[4] = {0.0f, 1.0f, 0.0f, -0.25f};
    const double plane_d[4] = {0.0, 1.0, 0.0, -0.25};
    wrap_TexGeni(&ctx, 1, GL_S, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
    wrap_TexGeni(&ctx, 1, GL_T, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
    wrap_TexGeni(&ctx, 1, GL_R, GL_TEXTURE_GEN_MODE, GL_EYE_LINEAR);
    wrap_TexGenfv(&ctx, 1, GL_R, GL_EYE_PLANE, plane);
    ctx.unit[1].gen_enabled[0] = ctx.unit[1].gen_enabled[1] = ctx.unit[1].gen_enabled[2] = 1;

    /* The object: glMultMatrixf(model), model = translate(0.2, -0.1, 0.3) * rotate 35 degrees
     * about (1, 1, 0) * scale(1.25, 0.8, 1). */
    double c = cos(35 * pi / 180), s = sin(35 * pi / 180), k = 1 / sqrt(2.0);
    double ax[3] = {k, k, 0};
    double rot[4][4] = {{0}}, scale[4][4] = {{1.25, 0, 0, 0}, {0, 0.8, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++)
            rot[r][q] = ax[r] * ax[q] * (1 - c) + (r == q ? c : 0);
    rot[0][1] -= ax[2] * s, rot[0][2] += ax[1] * s, rot[1][0] += ax[2] * s;
    rot[1][2] -= ax[0] * s, rot[2][0] -= ax[1] * s, rot[2][1] += ax[0] * s;
    rot[0][3] = 0.2, rot[1][3] = -0.1, rot[2][3] = 0.3, rot[3][3] = 1;
    double md[4][4];
    dmul(rot, scale, md);
    GLfloat model[16];
    to_gl(md, model);
    wrap_MultMatrixf(&ctx, model);
    ctx.normalize = 1;

    /* Unit 0: glMatrixMode(GL_TEXTURE): translate(0.5 + 0.1, 0.5 + 0.05) * rotate 20 degrees
     * about z * translate(-0.5, -0.5): a rotation about the centre and a scroll. */
    c = cos(20 * pi / 180), s = sin(20 * pi / 180);
    double tex[4][4] = {{c, -s, 0, 0.6 - 0.5 * (c - s)},
                        {s, c, 0, 0.55 - 0.5 * (s + c)},
                        {0, 0, 1, 0},
                        {0, 0, 0, 1}};
    to_gl(tex, ctx.unit[0].texture);
    if (ctx.error) {
        printf("FAIL: GL error 0x%04x while setting up\n", ctx.error);
        return 1;
    }

    VertexArrays va;
    memset(&va, 0, sizeof va);
    va.x = px, va.y = py, va.z = pz, va.nx = nx, va.ny = ny, va.nz = nz;
    va.texcoord[0][0] = s0, va.texcoord[0][1] = t0, va.texcoord_size[0] = 2;
    va.texcoord_size[1] = 0; /* unit 1's Q: the current texcoord's q */

    GLfloat u0[2][NV], u1[4][NV];
    TexcoordOut out[MAX_UNITS] = {
        {{u0[0], u0[1], NULL, NULL}, 2},
        {{u1[0], u1[1], u1[2], u1[3]}, 4},
    };
    int st = gl_texcoords(&ctx, MAX_UNITS, &va, out, NV);
    if (st != TG_OK) {
        printf("FAIL: gl_texcoords: %s\n", tg_status_str((tg_status)st));
        return 1;
    }
    for (int i = 0; i < NV; i++) {
        double w0[2], w1[4];
        ref_unit0(&ctx, i, w0);
        ref_unit1(&ctx, model, plane_d, i, w1);
        for (int q = 0; q < 2; q++)
            expect_close(0, i, q, u0[q][i], w0[q]);
        for (int q = 0; q < 4; q++)
            expect_close(1, i, q, u1[q][i], w1[q]);
        if (!(u1[3][i] == 1.0f)) {
            printf("MISMATCH unit 1 vertex %d q: %.9g, want exactly 1\n", i, (double)u1[3][i]);
            failures++;
        }
    }
    printf("%d vertices, max |error| %.2g against the double-precision formulas\n", NV, max_err);
    for (int i = 0; i < 2; i++)
        printf("  vertex %d: unit 0 (%.6f, %.6f)  unit 1 (%.6f, %.6f, %.6f, %.6f)\n", i,
               (double)u0[0][i], (double)u0[1][i], (double)u1[0][i], (double)u1[1][i],
               (double)u1[2][i], (double)u1[3][i]);

    /* A state GL refuses: SPHERE_MAP on R. Its reason is printed; nothing is written. */
    GLContext bad = ctx;
    wrap_TexGeni(&bad, 1, GL_R, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
    GLfloat before[4][NV];
    memcpy(before, u1, sizeof u1);
    st = gl_texcoords(&bad, MAX_UNITS, &va, out, NV);
    if (st != TG_ERR_STATE || memcmp(before, u1, sizeof u1) != 0) {
        printf("FAIL: SPHERE_MAP on R: status %d (%s), want TG_ERR_STATE, outputs untouched\n", st,
               tg_status_str((tg_status)st));
        failures++;
    } else {
        printf("refused as expected: SPHERE_MAP on R: %s\n", tg_status_str((tg_status)st));
    }

    if (failures) {
        printf("gl_units: %d check(s) FAILED\n", failures);
        return 1;
    }
    printf("gl_units: all checks passed\n");
    return 0;
}
