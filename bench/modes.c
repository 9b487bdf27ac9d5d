/* modes.c - the states the sweep measures: every D3D TCI mode, the SDK mapping and its legacy
 * loop, the article's texture-matrix path, and the GL sphere, reflection and normal maps.
 *
 * Matrices are a camera set-up, not a stress test: D3D World = a rotation (axis (1,2,3),
 * 0.7 rad) plus a small translation, View = the camera 10 units back (+z); GL modelview = the
 * same rotation and the camera 10 units down -z. Vertices (data.c): positions in [-1,1]^3, unit
 * normals, texcoords in [0,1). */
#include <math.h>
#include <string.h>

#include "bench.h"

static bench_mode modes[16];
static size_t nmodes;

static void rotation(float m[16], double ax, double ay, double az, double ang)
{
    double l = sqrt(ax * ax + ay * ay + az * az);
    double a[3] = {ax / l, ay / l, az / l};
    double c = cos(ang), s = sin(ang), k = 1.0 - c;
    double r[3][3] = {
        {c + a[0] * a[0] * k, a[0] * a[1] * k + a[2] * s, a[0] * a[2] * k - a[1] * s},
        {a[1] * a[0] * k - a[2] * s, c + a[1] * a[1] * k, a[1] * a[2] * k + a[0] * s},
        {a[2] * a[0] * k + a[1] * s, a[2] * a[1] * k - a[0] * s, c + a[2] * a[2] * k},
    };
    memset(m, 0, 16 * sizeof(float));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[4 * i + j] = (float)r[i][j];
    m[15] = 1.0f;
}

static void mat_mul(const float a[16], const float b[16], float c[16])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += (double)a[4 * i + k] * (double)b[4 * k + j];
            c[4 * i + j] = (float)s;
        }
}

static bench_mode *d3d(const char *name, uint32_t tci, uint32_t count)
{
    bench_mode *m = &modes[nmodes++];
    memset(m, 0, sizeof *m);
    m->name = name;
    tg_state_init_d3d(&m->st);
    rotation(m->st.world[0], 1.0, 2.0, 3.0, 0.7);
    m->st.world[0][12] = 0.1f, m->st.world[0][13] = -0.2f, m->st.world[0][14] = 0.3f;
    m->st.view[14] = 10.0f;
    m->st.stage[0].texcoord_index = tci;
    m->count = count;
    m->ncheck = count;
    int sdk = tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
    int reflect = tci == TG_TCI_CAMERASPACEREFLECTIONVECTOR || tci == TG_TCI_SPHEREMAP;
    m->reads_nrm = sdk || reflect || tci == TG_TCI_CAMERASPACENORMAL;
    m->reads_pos = tci == TG_TCI_CAMERASPACEPOSITION || (reflect && m->st.local_viewer);
    m->unit = sdk || tci == TG_TCI_SPHEREMAP;
    m->legacy = tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
    return m;
}

static bench_mode *gl(const char *name, uint32_t s, uint32_t t, uint32_t r, uint32_t count)
{
    bench_mode *m = &modes[nmodes++];
    memset(m, 0, sizeof *m);
    m->name = name;
    tg_state_init_gl(&m->st);
    rotation(m->st.modelview, 1.0, 2.0, 3.0, 0.7);
    m->st.modelview[12] = 0.1f, m->st.modelview[13] = -0.2f, m->st.modelview[14] = -10.0f;
    m->st.stage[0].gl_texgen[0] = s, m->st.stage[0].gl_texgen[1] = t,
    m->st.stage[0].gl_texgen[2] = r;
    m->count = count;
    m->ncheck = count;
    m->reads_pos = 1;
    m->reads_nrm = 1;
    if (s == TG_GL_NORMAL_MAP)
        m->reads_pos = 0;
    return m;
}

static void build(void)
{
    if (nmodes)
        return;
    bench_mode *m;
    m = d3d("d3d-passthru", TG_TCI_PASSTHRU, 2);
    m->tex_count = 2;
    m = d3d("d3d-normal", TG_TCI_CAMERASPACENORMAL, 3);
    m->st.normalize_normals = 1;
    d3d("d3d-position", TG_TCI_CAMERASPACEPOSITION, 3);
    m = d3d("d3d-reflect-local", TG_TCI_CAMERASPACEREFLECTIONVECTOR, 3);
    m->st.normalize_normals = 1;
    m = d3d("d3d-reflect-nonlocal", TG_TCI_CAMERASPACEREFLECTIONVECTOR, 3);
    m->st.normalize_normals = 1;
    m->st.local_viewer = 0;
    m->reads_pos = 0;
    m = d3d("d3d-sphere-lh", TG_TCI_SPHEREMAP, 2);
    m->st.normalize_normals = 1;
    m->sphere = 1;
    m = d3d("d3d-sphere-glv", TG_TCI_SPHEREMAP, 2);
    m->st.normalize_normals = 1;
    m->st.spheremap = TG_SPHEREMAP_GL_VERBATIM;
    m->sphere = -1;
    /* the article's texture-matrix path: the normal copied into a 3-component texcoord,
     * PASSTHRU, COUNT2 and the article's matrix (with _42 = +0.5, which reproduces the loop) */
    m = d3d("d3d-texmat-sdk", TG_TCI_PASSTHRU, 2);
    m->tex_count = 3;
    m->tex_is_normal = 1;
    m->unit = 1;
    m->st.stage[0].ttff = TG_TTFF_COUNT2;
    {
        float wv[16];
        mat_mul(m->st.world[0], m->st.view, wv);
        tg_article_texture_matrix(wv, 0.5f, m->st.stage[0].texture);
    }
    m = d3d("sdk", TG_TCI_SDK_SPHEREMAP, 2);
    m = d3d("legacy-sdk", TG_TCI_LEGACY_SDK_SPHEREMAP, 2);
    m = gl("gl-sphere", TG_GL_SPHERE_MAP, TG_GL_SPHERE_MAP, TG_GL_NONE, 2);
    m->unit = 1;
    m->sphere = -1;
    gl("gl-reflection", TG_GL_REFLECTION_MAP, TG_GL_REFLECTION_MAP, TG_GL_REFLECTION_MAP, 3);
    gl("gl-normal", TG_GL_NORMAL_MAP, TG_GL_NORMAL_MAP, TG_GL_NORMAL_MAP, 3);
}

size_t bench_modes(const bench_mode **out)
{
    build();
    *out = modes;
    return nmodes;
}

static const char *const naive_names[BENCH_NAIVE_COUNT][2] = {
    {"sdk", "sdk"},
    {"legacy-sdk", "legacy-sdk"},
    {"gl-sphere", "gl-sphere"},
    {"gl-sphere-mesa", "gl-sphere"},
    {"gl-reflection-mesa", "gl-reflection"},
};

const char *bench_naive_name(int which)
{
    return which >= 0 && which < BENCH_NAIVE_COUNT ? naive_names[which][0] : "?";
}

const char *bench_naive_mode(int which)
{
    return which >= 0 && which < BENCH_NAIVE_COUNT ? naive_names[which][1] : "?";
}

int bench_mode_find(const char *name)
{
    build();
    for (size_t i = 0; i < nmodes; i++)
        if (strcmp(modes[i].name, name) == 0)
            return (int)i;
    return -1;
}

uint32_t bench_mode_reads(const bench_mode *m)
{
    uint32_t r = 0;
    if (m->reads_pos)
        r += 3;
    if (m->reads_nrm)
        r += 3;
    if (m->st.api == TG_API_D3D && m->st.stage[0].texcoord_index == TG_TCI_PASSTHRU)
        r += m->tex_count;
    return r;
}

void bench_mode_soa_in(const bench_mode *m, const bench_pool *p, tg_soa_in *in)
{
    memset(in, 0, sizeof *in);
    in->x = p->s[BP_X], in->y = p->s[BP_Y], in->z = p->s[BP_Z];
    in->nx = p->s[BP_NX], in->ny = p->s[BP_NY], in->nz = p->s[BP_NZ];
    if (m->tex_is_normal) {
        in->texcoord[0][0] = p->s[BP_NX], in->texcoord[0][1] = p->s[BP_NY],
        in->texcoord[0][2] = p->s[BP_NZ];
    } else {
        in->texcoord[0][0] = p->s[BP_T0], in->texcoord[0][1] = p->s[BP_T1];
    }
    in->texcoord_size[0] = m->tex_count;
}

/* In place in the 32-byte vertex buffer: position at 0, normal at 12, output tu, tv at 24.
 * PASSTHRU reads its 2 texcoords from the x, y slots (the texture-matrix path its 3 from the
 * normal slot), so every mode reads and writes the vertex's own cache line. */
void bench_mode_aos_in(const bench_mode *m, const bench_pool *p, tg_aos_in *in)
{
    memset(in, 0, sizeof *in);
    in->position.base = p->vb, in->position.offset = 0, in->position.stride = 32;
    in->normal.base = p->vb, in->normal.offset = 12, in->normal.stride = 32;
    in->texcoord[0].base = p->vb, in->texcoord[0].offset = m->tex_is_normal ? 12 : 0,
    in->texcoord[0].stride = 32;
    in->texcoord_size[0] = m->tex_count;
}

void bench_normal_matrix(const float a[16], float nm[9])
{
    double m[3][3], inv[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i][j] = (double)a[4 * i + j];
    double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                 m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                 m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    inv[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
    inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
    inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
    inv[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
    inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
    inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
    inv[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
    inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
    inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
    /* (A^-1)^T in row-vector form: N_c = sum_r n_r (A^-1)^T... = sum_r n_r inv[c][r] */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            nm[3 * r + c] = (float)inv[c][r];
}
