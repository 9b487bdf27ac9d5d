/*
 * processvertices.c - texgen as the texture-coordinate half of a Direct3D 7-9 wrapper's
 * ProcessVertices, over FVF vertex buffers.
 *
 * Written the way a wrapper author would write it: against the installed <texgen.h> and
 * -ltexgen only. The wrapper keeps a plain mirror of the device state (DeviceState below, the
 * values the application passed to SetTransform / SetTextureStageState / SetRenderState) and
 * hands those values to texgen unchanged: texgen's enumerations are the documented D3D values.
 *
 *   cc -std=c11 processvertices.c -ltexgen -lm && ./a.out
 *
 * main() runs process_vertices on a small mesh
 *   (a) in place: the texcoord sets of the buffer the positions and normals are read from,
 *   (b) into a second buffer with another FVF (transformed vertices, XYZRHW), which must get
 *       its texcoord sets and nothing else (the rest of it is filled with a pattern and checked
 *       byte for byte),
 *   (c) as (b), from a vertex-blended (XYZB1) source,
 * checks every value against the two stages' formulas written out below in double precision,
 * checks that bad calls are refused with a reason and leave the destination untouched, and
 * exits 1 on any mismatch.
 */
#include <texgen.h>

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * The wrapper's D3D vocabulary: the values of d3d9types.h (a real wrapper includes that header;
 * they are spelled out here so that this file builds anywhere).
 */
typedef uint32_t DWORD;
typedef struct D3DMATRIX {
    float m[4][4]; /* _11 .. _44, row vectors: p' = p * M */
} D3DMATRIX;

#define D3DFVF_XYZ 0x002u
#define D3DFVF_XYZRHW 0x004u
#define D3DFVF_XYZB1 0x006u
#define D3DFVF_POSITION_MASK 0x400Eu
#define D3DFVF_NORMAL 0x010u
#define D3DFVF_DIFFUSE 0x040u
#define D3DFVF_SPECULAR 0x080u
#define D3DFVF_TEXCOUNT_MASK 0xF00u
#define D3DFVF_TEXCOUNT_SHIFT 8
#define D3DFVF_TEX1 0x100u
#define D3DFVF_TEX2 0x200u
#define D3DFVF_TEX3 0x300u
#define D3DFVF_LASTBETA_UBYTE4 0x1000u
#define D3DFVF_LASTBETA_D3DCOLOR 0x8000u
#define D3DFVF_TEXCOORDSIZE3(i) (1u << ((i)*2 + 16))

#define D3DTSS_TCI_PASSTHRU 0x00000u
#define D3DTSS_TCI_CAMERASPACEREFLECTIONVECTOR 0x30000u
#define D3DTTFF_COUNT2 2u
#define D3DTTFF_COUNT3 3u
#define D3DTTFF_PROJECTED 256u
#define D3DTOP_DISABLE 1u
#define D3DTOP_MODULATE 4u
#define D3DVBF_DISABLE 0u
#define D3DVBF_1WEIGHTS 1u
#define D3DVBF_2WEIGHTS 2u
#define D3DVBF_3WEIGHTS 3u

/* The pass-through below is exact because the numbers are the same ones. */
_Static_assert(D3DTSS_TCI_CAMERASPACEREFLECTIONVECTOR == TG_TCI_CAMERASPACEREFLECTIONVECTOR,
               "D3DTSS_TCI_* values are texgen's");
_Static_assert(D3DTTFF_COUNT3 == TG_TTFF_COUNT3 && D3DTTFF_PROJECTED == TG_TTFF_PROJECTED,
               "D3DTTFF_* values are texgen's");
_Static_assert(D3DVBF_2WEIGHTS == TG_VBLEND_2WEIGHTS, "D3DVBF_* values are texgen's");
_Static_assert(D3DFVF_TEXCOORDSIZE3(1) == TG_FVF_TEXCOORDSIZE3(1), "D3DFVF_* values");
_Static_assert(sizeof(D3DMATRIX) == sizeof(((tg_state *)0)->view), "a D3DMATRIX is 16 floats");

#define MAX_STAGES 8
_Static_assert(MAX_STAGES == TG_MAX_STAGES, "texgen holds as many stages as D3D has");

/* The wrapper's mirror of the device state that fixed-function texture coordinates depend on,
 * as the application set it. */
typedef struct DeviceState {
    D3DMATRIX world[4];                      /* D3DTS_WORLDMATRIX(0..3) */
    D3DMATRIX view;                          /* D3DTS_VIEW */
    D3DMATRIX texture[MAX_STAGES];           /* D3DTS_TEXTURE0..7 */
    DWORD colorop[MAX_STAGES];               /* D3DTSS_COLOROP: stages before the first DISABLE run */
    DWORD texcoordindex[MAX_STAGES];         /* D3DTSS_TEXCOORDINDEX: D3DTSS_TCI_* | set */
    DWORD texturetransformflags[MAX_STAGES]; /* D3DTSS_TEXTURETRANSFORMFLAGS */
    DWORD normalizenormals;                  /* D3DRS_NORMALIZENORMALS */
    DWORD localviewer;                       /* D3DRS_LOCALVIEWER */
    DWORD vertexblend;                       /* D3DRS_VERTEXBLEND */
} DeviceState;

static void wrapper_log(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("process_vertices: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* tg_fvf_decode with the reason logged on failure. */
static tg_status decode_fvf(const char *which, DWORD fvf, tg_vertex_format *vf)
{
    tg_status s = tg_fvf_decode(fvf, vf);
    if (s != TG_OK) {
        char why[160];
        tg_fvf_check(fvf, why, sizeof why);
        wrapper_log("%s %s", which, why);
    }
    return s;
}

/* The destination's layout. A ProcessVertices destination usually holds transformed vertices
 * (XYZRHW), which tg_fvf_decode refuses as an input (there is no object-space position to
 * transform); tg_fvf_decode_dest describes it as the layout the texcoord sets are written
 * into. */
static tg_status decode_dst_fvf(DWORD fvf, tg_vertex_format *vf)
{
    tg_status s = tg_fvf_decode_dest(fvf, vf);
    if (s != TG_OK) {
        char why[160];
        tg_fvf_check_dest(fvf, why, sizeof why);
        wrapper_log("destination %s", why);
    }
    return s;
}

/* Writes the texture coordinates of n vertices of src (laid out as src_fvf) into the texcoord
 * sets of dst (laid out as dst_fvf): set i receives what stage i generates, for every stage that
 * runs (COLOROP not DISABLE) and that dst has a set for. No other byte of dst is written (the
 * wrapper's own transform and lighting code writes the position and colours). dst may be src,
 * as long as no set written is one a stage reads. Returns TG_OK or the error, with its reason
 * logged; on error nothing is written.
 *
 * A wrapper would keep the plan until a state it depends on changes (tg_plan_create validates
 * and precomputes; a plan is immutable and may run on any number of threads at once); this one
 * makes it per call to stay short. */
static int process_vertices(const DeviceState *dev, uint32_t src_fvf, const void *src,
                            uint32_t dst_fvf, void *dst, size_t n)
{
    tg_vertex_format svf, dvf;
    tg_status s;
    if ((s = decode_fvf("source", src_fvf, &svf)) != TG_OK)
        return s;
    if ((s = decode_dst_fvf(dst_fvf, &dvf)) != TG_OK)
        return s;

    /* The vertex's blend weights: XYZBn has n betas, VERTEXBLEND takes the first 1..3. */
    if (dev->vertexblend >= D3DVBF_1WEIGHTS && dev->vertexblend <= D3DVBF_3WEIGHTS &&
        svf.weight_count < dev->vertexblend) {
        wrapper_log("source fvf 0x%08x has %u blend weight(s); D3DRS_VERTEXBLEND %u needs %u",
                    (unsigned)src_fvf, (unsigned)svf.weight_count, (unsigned)dev->vertexblend,
                    (unsigned)dev->vertexblend);
        return TG_ERR_MISSING_STREAM;
    }

    /* The streams of both buffers; out[i] is the destination's set i. */
    tg_aos_in in;
    tg_aos_out out[TG_MAX_STAGES];
    uint32_t nout;
    if ((s = tg_aos_in_from_format(&svf, src, &in)) != TG_OK ||
        (s = tg_aos_out_from_format(&dvf, dst, 0, out, &nout)) != TG_OK) {
        wrapper_log("vertex buffer streams: %s", tg_status_str(s));
        return s;
    }
    uint32_t stages = 0;
    while (stages < MAX_STAGES && dev->colorop[stages] != D3DTOP_DISABLE)
        stages++;
    if (stages > nout)
        stages = nout;
    if (stages == 0 || n == 0)
        return TG_OK; /* no texcoord set to write */

    /* The device state, passed through. */
    tg_state st;
    tg_state_init_d3d(&st);
    for (int i = 0; i < 4; i++)
        memcpy(st.world[i], dev->world[i].m, sizeof st.world[i]);
    memcpy(st.view, dev->view.m, sizeof st.view);
    st.vertex_blend = dev->vertexblend;
    st.normalize_normals = (int)dev->normalizenormals;
    st.local_viewer = (int)dev->localviewer;
    st.stage_count = stages;
    for (uint32_t i = 0; i < stages; i++) {
        st.stage[i].texcoord_index = dev->texcoordindex[i];
        st.stage[i].ttff = dev->texturetransformflags[i];
        memcpy(st.stage[i].texture, dev->texture[i].m, sizeof st.stage[i].texture);
    }

    tg_plan *plan;
    if ((s = tg_plan_create(&st, &plan)) != TG_OK) {
        char why[200];
        tg_state_check(&st, why, sizeof why);
        wrapper_log("device state: %s (%s)", why, tg_status_str(s));
        return s;
    }
    s = tg_run_aos(plan, &in, out, n);
    if (s != TG_OK)
        wrapper_log("%zu vertices, fvf 0x%08x -> 0x%08x%s: %s", n, (unsigned)src_fvf,
                    (unsigned)dst_fvf, src == dst ? " in place" : "", tg_status_str(s));
    tg_plan_destroy(plan);
    return s;
}

/* =============================================================================================
 * The application side and the self-check.
 */

/* (a) in place: XYZ | NORMAL | TEX3 | TEXCOORDSIZE3(1). The authored (tu, tv) live in set 2,
 * which no stage writes; stage 0 writes set 0, stage 1 set 1. */
typedef struct VertexA {
    float x, y, z, nx, ny, nz;
    float tu0, tv0;    /* set 0: stage 0 */
    float rx, ry, rz;  /* set 1: stage 1 */
    float tu2, tv2;    /* set 2: authored */
} VertexA;
#define FVF_A (D3DFVF_XYZ | D3DFVF_NORMAL | D3DFVF_TEX3 | D3DFVF_TEXCOORDSIZE3(1))

/* (b) source: XYZ | NORMAL | DIFFUSE | TEX1. */
typedef struct VertexB {
    float x, y, z, nx, ny, nz;
    DWORD diffuse;
    float tu, tv;
} VertexB;
#define FVF_B (D3DFVF_XYZ | D3DFVF_NORMAL | D3DFVF_DIFFUSE | D3DFVF_TEX1)

/* (c) source: XYZB1 | NORMAL | TEX1, the beta weighting WORLDMATRIX(0). */
typedef struct VertexC {
    float x, y, z, beta, nx, ny, nz;
    float tu, tv;
} VertexC;
#define FVF_C (D3DFVF_XYZB1 | D3DFVF_NORMAL | D3DFVF_TEX1)

/* (b), (c) destination: XYZRHW | DIFFUSE | SPECULAR | TEX2 | TEXCOORDSIZE3(1). */
typedef struct VertexT {
    float sx, sy, sz, rhw;
    DWORD diffuse, specular;
    float tu, tv;     /* set 0 */
    float rx, ry, rz; /* set 1 */
} VertexT;
#define FVF_T (D3DFVF_XYZRHW | D3DFVF_DIFFUSE | D3DFVF_SPECULAR | D3DFVF_TEX2 | \
               D3DFVF_TEXCOORDSIZE3(1))

_Static_assert(sizeof(VertexA) == 52 && sizeof(VertexB) == 36 && sizeof(VertexC) == 36 &&
                   sizeof(VertexT) == 44,
               "the FVF vertex sizes");

#define NV 8
static const float mesh_p[NV][3] = {
    {0.0f, 1.0f, 0.0f},   {0.8f, 0.3f, -0.5f},  {-0.7f, 0.4f, 0.6f},  {0.3f, -0.9f, 0.2f},
    {-0.2f, -0.3f, -0.9f}, {0.6f, 0.6f, 0.5f},  {-0.9f, -0.1f, -0.4f}, {0.1f, 0.2f, 1.0f},
};
/* Normals of no particular length (NORMALIZENORMALS is on). */
static const float mesh_n[NV][3] = {
    {0.1f, 2.0f, -0.2f},  {1.6f, 0.5f, -1.1f},  {-0.7f, 0.5f, 0.5f},  {0.2f, -1.8f, 0.3f},
    {-0.3f, -0.2f, -1.9f}, {0.9f, 0.8f, 0.9f},  {-2.5f, 0.1f, -0.9f}, {0.0f, 0.3f, 1.2f},
};
static const float mesh_uv[NV][2] = {
    {0.5f, 0.0f},  {0.9f, 0.35f}, {0.15f, 0.3f}, {0.6f, 1.0f},
    {0.45f, 0.8f}, {0.8f, 0.25f}, {0.05f, 0.6f}, {0.5f, 0.5f},
};
static const float mesh_beta[NV] = {1.0f, 0.75f, 0.5f, 0.25f, 0.0f, 0.9f, 0.6f, 0.3f};

/* ---- matrices, computed the way an application sets them up ---- */

/* (Matrix parameters are not const: C11 does not convert double (*)[4] to
 * const double (*)[4].) */
static void dmul44(double a[4][4], double b[4][4], double r[4][4])
{
    double t[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double acc = 0.0;
            for (int k = 0; k < 4; k++)
                acc += a[i][k] * b[k][j];
            t[i][j] = acc;
        }
    memcpy(r, t, sizeof t);
}

static void to_d3d(double a[4][4], D3DMATRIX *m)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            m->m[i][j] = (float)a[i][j];
}

static void from_d3d(const D3DMATRIX *m, double a[4][4])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            a[i][j] = (double)m->m[i][j];
}

static void identity(double a[4][4])
{
    memset(a, 0, 16 * sizeof(double));
    for (int i = 0; i < 4; i++)
        a[i][i] = 1.0;
}

/* D3DXMatrixLookAtLH */
static void look_at_lh(const double eye[3], const double at[3], const double up[3],
                       D3DMATRIX *m)
{
    double z[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
    double lz = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
    for (int i = 0; i < 3; i++)
        z[i] /= lz;
    double x[3] = {up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2],
                   up[0] * z[1] - up[1] * z[0]};
    double lx = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int i = 0; i < 3; i++)
        x[i] /= lx;
    double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
                   z[0] * x[1] - z[1] * x[0]};
    double a[4][4] = {
        {x[0], y[0], z[0], 0.0},
        {x[1], y[1], z[1], 0.0},
        {x[2], y[2], z[2], 0.0},
        {-(x[0] * eye[0] + x[1] * eye[1] + x[2] * eye[2]),
         -(y[0] * eye[0] + y[1] * eye[1] + y[2] * eye[2]),
         -(z[0] * eye[0] + z[1] * eye[1] + z[2] * eye[2]), 1.0},
    };
    to_d3d(a, m);
}

static void setup_device(DeviceState *dev)
{
    memset(dev, 0, sizeof *dev);
    const double pi = 3.14159265358979323846;
    double a[4][4], b[4][4];

    /* World 0: scale (1.5, 1, 0.75), rotate 30 degrees about y, translate (0.2, -0.1, 0.5). */
    double c = cos(pi / 6), s = sin(pi / 6);
    double scale[4][4] = {{1.5, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0.75, 0}, {0, 0, 0, 1}};
    double roty[4][4] = {{c, 0, -s, 0}, {0, 1, 0, 0}, {s, 0, c, 0}, {0, 0, 0, 1}};
    double move[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0.2, -0.1, 0.5, 1}};
    dmul44(scale, roty, a);
    dmul44(a, move, a);
    to_d3d(a, &dev->world[0]);
    /* World 1 (blending): rotate 40 degrees about x, lift by 0.3. */
    c = cos(40 * pi / 180), s = sin(40 * pi / 180);
    double rotx[4][4] = {{1, 0, 0, 0}, {0, c, s, 0}, {0, -s, c, 0}, {0, 0.3, 0, 1}};
    to_d3d(rotx, &dev->world[1]);
    identity(a);
    to_d3d(a, &dev->world[2]);
    to_d3d(a, &dev->world[3]);

    const double eye[3] = {0.5, 1.5, -4.0}, at[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    look_at_lh(eye, at, up, &dev->view);

    /* Stage 0: the authored (tu, tv), tiled twice and scrolled by (0.1, 0.25) per second at
     * t = 0.75 s; a 2D texcoord is (tu, tv, 1, 0) to the matrix, so the offset is _31, _32. */
    double scroll[4][4] = {{2, 0, 0, 0}, {0, 2, 0, 0}, {0.075, 0.1875, 1, 0}, {0, 0, 0, 1}};
    to_d3d(scroll, &dev->texture[0]);
    dev->colorop[0] = D3DTOP_MODULATE;
    dev->texcoordindex[0] = D3DTSS_TCI_PASSTHRU | 0;
    dev->texturetransformflags[0] = D3DTTFF_COUNT2;

    /* Stage 1: the camera-space reflection vector taken back to world space for a cube map:
     * the inverse of the view's rotation, its transpose. */
    from_d3d(&dev->view, b);
    identity(a);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            a[i][j] = b[j][i];
    to_d3d(a, &dev->texture[1]);
    dev->colorop[1] = D3DTOP_MODULATE;
    dev->texcoordindex[1] = D3DTSS_TCI_CAMERASPACEREFLECTIONVECTOR | 1;
    dev->texturetransformflags[1] = D3DTTFF_COUNT3;

    for (int i = 2; i < MAX_STAGES; i++) {
        identity(a);
        to_d3d(a, &dev->texture[i]);
        dev->colorop[i] = D3DTOP_DISABLE;
        dev->texcoordindex[i] = (DWORD)i;
    }
    dev->normalizenormals = 1;
    dev->localviewer = 1;
    dev->vertexblend = D3DVBF_DISABLE;
}

/* ---- the reference: the two stages' formulas in double ---- */

/* n * NM with NM the inverse-transpose of the upper 3x3 of wv: the cofactor matrix over the
 * determinant. */
static void normal_to_camera(double wv[4][4], const double n[3], double out[3])
{
    double cof[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            cof[i][j] = wv[i1][j1] * wv[i2][j2] - wv[i1][j2] * wv[i2][j1];
        }
    double det = wv[0][0] * cof[0][0] + wv[0][1] * cof[0][1] + wv[0][2] * cof[0][2];
    for (int c = 0; c < 3; c++)
        out[c] = (n[0] * cof[0][c] + n[1] * cof[1][c] + n[2] * cof[2][c]) / det;
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= l;
}

/* The expected output of vertex (p, n, uv) under the state setup_device makes, with the blend
 * weight beta for world[0] (1 - beta for world[1]) when blend is set: t0 = stage 0's (tu, tv),
 * t1 = stage 1's (rx, ry, rz). */
static void reference(const DeviceState *dev, const float p[3], const float n[3],
                      const float uv[2], int blend, float beta, double t0[2], double t1[3])
{
    double view[4][4], tex0[4][4], tex1[4][4];
    from_d3d(&dev->view, view);
    from_d3d(&dev->texture[0], tex0);
    from_d3d(&dev->texture[1], tex1);

    /* Stage 0: v = (tu, tv, 1, 0), t = v * TEXTURE0, COUNT2: the first two. */
    const double v0[4] = {(double)uv[0], (double)uv[1], 1.0, 0.0};
    for (int c = 0; c < 2; c++)
        t0[c] = v0[0] * tex0[0][c] + v0[1] * tex0[1][c] + v0[2] * tex0[2][c] +
                v0[3] * tex0[3][c];

    /* Camera space: P = sum_i w_i (p * World_i * View), N = sum_i w_i (n * NM_i). */
    double P[3] = {0, 0, 0}, N[3] = {0, 0, 0};
    const double pd[4] = {(double)p[0], (double)p[1], (double)p[2], 1.0};
    const double nd[3] = {(double)n[0], (double)n[1], (double)n[2]};
    int matrices = blend ? 2 : 1;
    for (int i = 0; i < matrices; i++) {
        double w = !blend ? 1.0 : i == 0 ? (double)beta : 1.0 - (double)beta;
        double world[4][4], wv[4][4], ni[3];
        from_d3d(&dev->world[i], world);
        dmul44(world, view, wv);
        for (int c = 0; c < 3; c++)
            P[c] += w * (pd[0] * wv[0][c] + pd[1] * wv[1][c] + pd[2] * wv[2][c] + pd[3] * wv[3][c]);
        normal_to_camera(wv, nd, ni);
        for (int c = 0; c < 3; c++)
            N[c] += w * ni[c];
    }
    normalize3(N); /* NORMALIZENORMALS */

    /* Stage 1: local viewer: I = normalize(P), R = I - 2 (N.I) N; t = (R, 1) * TEXTURE1, COUNT3. */
    double I[3] = {P[0], P[1], P[2]};
    normalize3(I);
    double ni = N[0] * I[0] + N[1] * I[1] + N[2] * I[2];
    const double v1[4] = {I[0] - 2 * ni * N[0], I[1] - 2 * ni * N[1], I[2] - 2 * ni * N[2], 1.0};
    for (int c = 0; c < 3; c++)
        t1[c] = v1[0] * tex1[0][c] + v1[1] * tex1[1][c] + v1[2] * tex1[2][c] +
                v1[3] * tex1[3][c];
}

/* ---- checking ---- */

static int failures;
static double max_err;

static void expect_close(const char *what, int vertex, int comp, float got, double want)
{
    double err = fabs((double)got - want);
    double tol = 1e-5 * fmax(1.0, fabs(want));
    if (err > max_err)
        max_err = err;
    if (!(err <= tol)) {
        if (failures < 20)
            printf("MISMATCH %s vertex %d component %d: got %.9g, want %.9g\n", what, vertex,
                   comp, (double)got, want);
        failures++;
    }
}

static void expect(int ok, const char *fmt, ...)
{
    if (!ok) {
        va_list ap;
        va_start(ap, fmt);
        printf("FAIL: ");
        vprintf(fmt, ap);
        printf("\n");
        va_end(ap);
        failures++;
    }
}

/* Fill with a pattern that tells every byte apart. */
static void fill_pattern(void *p, size_t len)
{
    unsigned char *b = p;
    for (size_t i = 0; i < len; i++)
        b[i] = (unsigned char)(0xA5u ^ (i * 29u));
}

/* (b)/(c): only the texcoord bytes of vertices first..first+n-1 changed, and they hold the
 * reference values. */
static void check_dst(const char *what, const DeviceState *dev, const VertexT *dst,
                      const VertexT *before, size_t total, size_t first, int blend)
{
    size_t changed_elsewhere = 0;
    const unsigned char *a = (const unsigned char *)dst, *b = (const unsigned char *)before;
    for (size_t i = 0; i < total * sizeof(VertexT); i++) {
        size_t v = i / sizeof(VertexT), off = i % sizeof(VertexT);
        int texcoord = v >= first && v < first + NV &&
                       off >= offsetof(VertexT, tu) && off < offsetof(VertexT, rz) + sizeof(float);
        if (!texcoord && a[i] != b[i])
            changed_elsewhere++;
    }
    expect(changed_elsewhere == 0, "%s: %zu bytes outside the texcoord sets were written", what,
           changed_elsewhere);
    for (int i = 0; i < NV; i++) {
        double t0[2], t1[3];
        reference(dev, mesh_p[i], mesh_n[i], mesh_uv[i], blend, mesh_beta[i], t0, t1);
        const VertexT *o = &dst[first + (size_t)i];
        expect_close(what, i, 0, o->tu, t0[0]);
        expect_close(what, i, 1, o->tv, t0[1]);
        expect_close(what, i, 2, o->rx, t1[0]);
        expect_close(what, i, 3, o->ry, t1[1]);
        expect_close(what, i, 4, o->rz, t1[2]);
    }
}

/* A call that must be refused: its status, and the destination untouched. */
static void expect_refused(const char *what, const DeviceState *dev, uint32_t src_fvf,
                           const void *src, uint32_t dst_fvf, void *dst, size_t dst_bytes,
                           int want)
{
    unsigned char before[NV * sizeof(VertexA)];
    memcpy(before, dst, dst_bytes);
    int s = process_vertices(dev, src_fvf, src, dst_fvf, dst, NV);
    expect(s == want, "%s: status %d (%s), want %d (%s)", what, s, tg_status_str((tg_status)s),
           want, tg_status_str((tg_status)want));
    expect(memcmp(before, dst, dst_bytes) == 0, "%s: the destination was written", what);
    if (s == want)
        printf("refused as expected: %s: %s\n", what, tg_status_str((tg_status)s));
}

int main(void)
{
    DeviceState dev;
    setup_device(&dev);
    printf("texgen %s on %s: ProcessVertices, 2 stages (PASSTHRU set 0 COUNT2 scroll; "
           "CAMERASPACEREFLECTIONVECTOR COUNT3)\n",
           tg_version(), tg_isa_name(tg_isa_active()));

    /* (a) In place. Stage 0 reads the authored set 2 and writes set 0; stage 1 reads the
     * position and normal and writes set 1. */
    VertexA a[NV], a_before[NV];
    memset(a, 0, sizeof a);
    for (int i = 0; i < NV; i++) {
        a[i].x = mesh_p[i][0], a[i].y = mesh_p[i][1], a[i].z = mesh_p[i][2];
        a[i].nx = mesh_n[i][0], a[i].ny = mesh_n[i][1], a[i].nz = mesh_n[i][2];
        a[i].tu2 = mesh_uv[i][0], a[i].tv2 = mesh_uv[i][1];
        a[i].tu0 = a[i].tv0 = a[i].rx = a[i].ry = a[i].rz = -7.0f;
    }
    memcpy(a_before, a, sizeof a);
    DeviceState dev_a = dev;
    dev_a.texcoordindex[0] = D3DTSS_TCI_PASSTHRU | 2;
    int s = process_vertices(&dev_a, FVF_A, a, FVF_A, a, NV);
    expect(s == TG_OK, "(a) in place: %s", tg_status_str((tg_status)s));
    max_err = 0;
    for (int i = 0; i < NV; i++) {
        double t0[2], t1[3];
        reference(&dev_a, mesh_p[i], mesh_n[i], mesh_uv[i], 0, 0.0f, t0, t1);
        expect_close("(a)", i, 0, a[i].tu0, t0[0]);
        expect_close("(a)", i, 1, a[i].tv0, t0[1]);
        expect_close("(a)", i, 2, a[i].rx, t1[0]);
        expect_close("(a)", i, 3, a[i].ry, t1[1]);
        expect_close("(a)", i, 4, a[i].rz, t1[2]);
        VertexA unread = a[i];
        unread.tu0 = a_before[i].tu0, unread.tv0 = a_before[i].tv0;
        unread.rx = a_before[i].rx, unread.ry = a_before[i].ry, unread.rz = a_before[i].rz;
        expect(memcmp(&unread, &a_before[i], sizeof unread) == 0,
               "(a) vertex %d: a byte outside sets 0 and 1 was changed", i);
    }
    printf("(a) in place, fvf 0x%08x: %d vertices, max |error| %.2g\n", (unsigned)FVF_A, NV,
           max_err);
    printf("    vertex 0: set 0 (%.6f, %.6f)  set 1 (%.6f, %.6f, %.6f)\n", (double)a[0].tu0,
           (double)a[0].tv0, (double)a[0].rx, (double)a[0].ry, (double)a[0].rz);

    /* (b) Into a second buffer with another FVF, at destination index 1 of NV + 2 vertices
     * filled with a pattern. */
    VertexB b[NV];
    for (int i = 0; i < NV; i++) {
        b[i].x = mesh_p[i][0], b[i].y = mesh_p[i][1], b[i].z = mesh_p[i][2];
        b[i].nx = mesh_n[i][0], b[i].ny = mesh_n[i][1], b[i].nz = mesh_n[i][2];
        b[i].diffuse = 0xFF336699u;
        b[i].tu = mesh_uv[i][0], b[i].tv = mesh_uv[i][1];
    }
    VertexT t[NV + 2], t_before[NV + 2];
    fill_pattern(t, sizeof t);
    memcpy(t_before, t, sizeof t);
    s = process_vertices(&dev, FVF_B, b, FVF_T, &t[1], NV);
    expect(s == TG_OK, "(b): %s", tg_status_str((tg_status)s));
    max_err = 0;
    check_dst("(b)", &dev, t, t_before, NV + 2, 1, 0);
    printf("(b) fvf 0x%08x -> 0x%08x: %d vertices, max |error| %.2g; the %zu bytes of the "
           "destination outside its texcoord sets untouched\n",
           (unsigned)FVF_B, (unsigned)FVF_T, NV, max_err,
           sizeof t - (size_t)NV * 5 * sizeof(float));
    printf("    vertex 0: set 0 (%.6f, %.6f)  set 1 (%.6f, %.6f, %.6f)\n", (double)t[1].tu,
           (double)t[1].tv, (double)t[1].rx, (double)t[1].ry, (double)t[1].rz);

    /* (c) As (b) from a blended source: VERTEXBLEND 1WEIGHTS, beta for WORLDMATRIX(0). */
    VertexC cv[NV];
    for (int i = 0; i < NV; i++) {
        cv[i].x = mesh_p[i][0], cv[i].y = mesh_p[i][1], cv[i].z = mesh_p[i][2];
        cv[i].beta = mesh_beta[i];
        cv[i].nx = mesh_n[i][0], cv[i].ny = mesh_n[i][1], cv[i].nz = mesh_n[i][2];
        cv[i].tu = mesh_uv[i][0], cv[i].tv = mesh_uv[i][1];
    }
    DeviceState dev_c = dev;
    dev_c.vertexblend = D3DVBF_1WEIGHTS;
    fill_pattern(t, sizeof t);
    memcpy(t_before, t, sizeof t);
    s = process_vertices(&dev_c, FVF_C, cv, FVF_T, &t[1], NV);
    expect(s == TG_OK, "(c): %s", tg_status_str((tg_status)s));
    max_err = 0;
    check_dst("(c)", &dev_c, t, t_before, NV + 2, 1, 1);
    printf("(c) fvf 0x%08x -> 0x%08x, VERTEXBLEND 1WEIGHTS: %d vertices, max |error| %.2g\n",
           (unsigned)FVF_C, (unsigned)FVF_T, NV, max_err);

    /* Calls that must fail, each with its reason logged and nothing written. */
    DeviceState bad = dev_a;
    bad.texcoordindex[0] = D3DTSS_TCI_PASSTHRU | 0; /* reads set 0, which stage 0 writes */
    expect_refused("in place, stage 0 reading the set it writes", &bad, FVF_A, a, FVF_A, a,
                   sizeof a, TG_ERR_OVERLAP);
    expect_refused("pre-transformed source (XYZRHW)", &dev, FVF_T, t, FVF_T, &t[1],
                   NV * sizeof(VertexT), TG_ERR_MISSING_STREAM);
    bad = dev;
    bad.vertexblend = D3DVBF_2WEIGHTS;
    expect_refused("VERTEXBLEND 2WEIGHTS over XYZB1", &bad, FVF_C, cv, FVF_T, &t[1],
                   NV * sizeof(VertexT), TG_ERR_MISSING_STREAM);
    bad = dev;
    bad.texcoordindex[1] = 0x50000u | 1; /* no D3DTSS_TCI_* has this value */
    expect_refused("an unknown D3DTSS_TCI_* value", &bad, FVF_B, b, FVF_T, &t[1],
                   NV * sizeof(VertexT), TG_ERR_ENUM);

    if (failures) {
        printf("processvertices: %d check(s) FAILED\n", failures);
        return 1;
    }
    printf("processvertices: all checks passed\n");
    return 0;
}
