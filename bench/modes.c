/* modes.c - the states the sweep measures: every D3D TCI mode, the SDK mapping and its legacy
 * loop, the article's texture-matrix path, the GL sphere, reflection and normal maps, the
 * texture matrices games use most (PASSTHRU with a COUNT2 / COUNT3 matrix, the reflection
 * vector with a COUNT3 rotation), GL object- and eye-linear texgen, and two stage mixes; and
 * the naive loop of each (naive.c) with its arguments.
 *
 * Matrices are a camera set-up, not a stress test: D3D World = a rotation (axis (1,2,3),
 * 0.7 rad) plus a small translation, View = the camera 10 units back (+z); GL modelview = the
 * same rotation and the camera 10 units down -z. Vertices (data.c): positions in [-1,1]^3, unit
 * normals, texcoords in [0,1). Texture matrices and planes have no zero entry where the
 * transform they stand for has none (a 2D texture animation's matrix has its zeros). */
#include <math.h>
#include <string.h>

#include "bench.h"

static bench_mode modes[BENCH_MAX_MODES];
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

/* A one-stage mode's defaults: count outputs, no naive loop yet (build() assigns them). */
static bench_mode *new_mode(const char *name, uint32_t count)
{
    bench_mode *m = &modes[nmodes++];
    memset(m, 0, sizeof *m);
    m->name = name;
    m->count = count;
    m->ncheck = count;
    m->stages = 1;
    m->counts[0] = count;
    m->outs = count;
    m->naive = -1;
    return m;
}

static bench_mode *d3d(const char *name, uint32_t tci, uint32_t count)
{
    bench_mode *m = new_mode(name, count);
    tg_state_init_d3d(&m->st);
    rotation(m->st.world[0], 1.0, 2.0, 3.0, 0.7);
    m->st.world[0][12] = 0.1f, m->st.world[0][13] = -0.2f, m->st.world[0][14] = 0.3f;
    m->st.view[14] = 10.0f;
    m->st.stage[0].texcoord_index = tci;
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
    bench_mode *m = new_mode(name, count);
    tg_state_init_gl(&m->st);
    rotation(m->st.modelview, 1.0, 2.0, 3.0, 0.7);
    m->st.modelview[12] = 0.1f, m->st.modelview[13] = -0.2f, m->st.modelview[14] = -10.0f;
    m->st.stage[0].gl_texgen[0] = s, m->st.stage[0].gl_texgen[1] = t,
    m->st.stage[0].gl_texgen[2] = r;
    m->reads_pos = 1;
    m->reads_nrm = 1;
    if (s == TG_GL_NORMAL_MAP)
        m->reads_pos = 0;
    return m;
}

/* Texture animation (COUNT2): scale (1.5, 0.75), rotate 0.3 rad, translate (0.25, -0.1), in
 * D3D's 4x4 convention for a 2D texcoord: (u, v, 1, 0) * M, the translation in _31, _32. */
static void tex_anim2(float m[16])
{
    double c = cos(0.3), s = sin(0.3);
    memset(m, 0, 16 * sizeof(float));
    m[0] = (float)(1.5 * c), m[1] = (float)(1.5 * s);
    m[4] = (float)(-0.75 * s), m[5] = (float)(0.75 * c);
    m[8] = 0.25f, m[9] = -0.1f, m[10] = 1.0f;
    m[15] = 1.0f;
}

/* A 3D texcoord's transform (COUNT3; (u, v, w, 1) * M): a rotation (axis (2,-1,1), 0.9 rad)
 * scaled by 1.25, translated by (0.1, 0.2, -0.3) in _41.._43. */
static void tex_anim3(float m[16])
{
    rotation(m, 2.0, -1.0, 1.0, 0.9);
    for (int i = 0; i < 12; i++)
        if (i % 4 != 3)
            m[i] *= 1.25f;
    m[12] = 0.1f, m[13] = 0.2f, m[14] = -0.3f;
}

/* A cube map's rotation (COUNT3 on the reflection vector; (R, 1) * M): axis (0,1,0.2),
 * 1.1 rad, no translation (a direction is rotated only). */
static void cube_rotation(float m[16])
{
    rotation(m, 0.0, 1.0, 0.2, 1.1);
}

/* A projected light map (COUNT4 | PROJECTED on the camera-space position; (P, 1) * M): the
 * light's view (a rotation, axis (0,1,0.3), 0.4 rad, then 2 units further along z) times a
 * perspective projection (focal length 3, depth into [0,1] over z 1..40) times the bias to
 * texture space (s = 0.5 x + 0.5 w, t = -0.5 y + 0.5 w). The camera's vertices are 8..12
 * units along z, so the divisor w' is 7 or more everywhere. */
static void light_projection(float m[16])
{
    float view[16], proj[16], bias[16], vp[16];
    rotation(view, 0.0, 1.0, 0.3, 0.4);
    view[14] = 2.0f;
    memset(proj, 0, sizeof proj);
    proj[0] = 3.0f, proj[5] = 3.0f;
    proj[10] = 40.0f / 39.0f, proj[11] = 1.0f, proj[14] = -40.0f / 39.0f;
    memset(bias, 0, sizeof bias);
    bias[0] = 0.5f, bias[5] = -0.5f, bias[10] = 1.0f;
    bias[12] = 0.5f, bias[13] = 0.5f, bias[15] = 1.0f;
    mat_mul(view, proj, vp);
    mat_mul(vp, bias, m);
}

/* GL planes with no zero coefficient (object-linear: object space; eye-linear: eye space) */
static const float linear_planes[2][4][4] = {
    {{0.5f, 0.25f, -0.125f, 0.5f}, {-0.2f, 0.6f, 0.3f, 0.4f}, {0.3f, -0.1f, 0.7f, 0.1f},
     {0.05f, 0.1f, 0.15f, 1.0f}},
    {{0.05f, 0.02f, 0.04f, 0.9f}, {-0.03f, 0.06f, -0.02f, 0.7f}, {0.02f, 0.03f, -0.08f, 0.2f},
     {0.01f, -0.02f, 0.03f, 1.5f}},
};

/* Adds stage k of a D3D mix: tci, ttff, its texture matrix, count outputs. */
static void mix_stage(bench_mode *m, uint32_t k, uint32_t tci, uint32_t ttff,
                      void (*matrix)(float[16]), uint32_t count)
{
    m->st.stage[k].texcoord_index = tci;
    m->st.stage[k].ttff = ttff;
    if (matrix)
        matrix(m->st.stage[k].texture);
    m->counts[k] = count;
    if (k == 0) {
        m->count = count;
        m->ncheck = count;
    }
    if (k + 1 > m->stages)
        m->stages = k + 1;
    m->st.stage_count = m->stages;
    m->outs = 0;
    for (uint32_t i = 0; i < m->stages; i++)
        m->outs += m->counts[i];
}

static void article_identity(float t[16])
{
    float id[16];
    memset(id, 0, sizeof id);
    id[0] = id[5] = id[10] = id[15] = 1.0f;
    tg_article_texture_matrix(id, 0.5f, t);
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
    /* texture animation: PASSTHRU (u, v) and a COUNT2 matrix */
    m = d3d("d3d-passthru-tm2", TG_TCI_PASSTHRU, 2);
    m->tex_count = 2;
    m->st.stage[0].ttff = TG_TTFF_COUNT2;
    tex_anim2(m->st.stage[0].texture);
    /* PASSTHRU (u, v, w) and a COUNT3 matrix */
    m = d3d("d3d-passthru-tm3", TG_TCI_PASSTHRU, 3);
    m->tex_count = 3;
    m->st.stage[0].ttff = TG_TTFF_COUNT3;
    tex_anim3(m->st.stage[0].texture);
    /* cube maps: the camera-space reflection vector (local viewer, NORMALIZENORMALS) rotated */
    m = d3d("d3d-reflect-tm3", TG_TCI_CAMERASPACEREFLECTIONVECTOR, 3);
    m->st.normalize_normals = 1;
    m->st.stage[0].ttff = TG_TTFF_COUNT3;
    cube_rotation(m->st.stage[0].texture);
    /* GL linear texgen on S, T, R and Q */
    m = gl("gl-object-linear", TG_GL_OBJECT_LINEAR, TG_GL_OBJECT_LINEAR, TG_GL_OBJECT_LINEAR, 4);
    m->st.stage[0].gl_texgen[3] = TG_GL_OBJECT_LINEAR;
    memcpy(m->st.stage[0].object_plane, linear_planes[0], sizeof linear_planes[0]);
    m->reads_nrm = 0;
    m = gl("gl-eye-linear", TG_GL_EYE_LINEAR, TG_GL_EYE_LINEAR, TG_GL_EYE_LINEAR, 4);
    m->st.stage[0].gl_texgen[3] = TG_GL_EYE_LINEAR;
    memcpy(m->st.stage[0].eye_plane, linear_planes[1], sizeof linear_planes[1]);
    m->reads_nrm = 0;
    /* mix (a), two stages: texture animation (PASSTHRU set 0, COUNT2) and a cube map (the
     * reflection vector, COUNT3) */
    m = d3d("mix2", TG_TCI_PASSTHRU, 2);
    m->tex_count = 2;
    m->st.normalize_normals = 1;
    m->reads_pos = m->reads_nrm = 1;
    mix_stage(m, 0, TG_TCI_PASSTHRU, TG_TTFF_COUNT2, tex_anim2, 2);
    mix_stage(m, 1, TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_TTFF_COUNT3, cube_rotation, 3);
    /* mix (b), four stages: the base texture (PASSTHRU set 0), the article's sphere map from
     * the camera-space normal (its matrix, local_to_eye the identity), the cube map, and a
     * projected light map (the camera-space position, COUNT4 | PROJECTED) */
    m = d3d("mix4", TG_TCI_PASSTHRU, 2);
    m->tex_count = 2;
    m->st.normalize_normals = 1;
    m->reads_pos = m->reads_nrm = 1;
    mix_stage(m, 0, TG_TCI_PASSTHRU, TG_TTFF_DISABLE, NULL, 2);
    mix_stage(m, 1, TG_TCI_CAMERASPACENORMAL, TG_TTFF_COUNT2, article_identity, 2);
    mix_stage(m, 2, TG_TCI_CAMERASPACEREFLECTIONVECTOR, TG_TTFF_COUNT3, cube_rotation, 3);
    mix_stage(m, 3, TG_TCI_CAMERASPACEPOSITION, TG_TTFF_COUNT4 | TG_TTFF_PROJECTED,
              light_projection, 4);
    /* each mode's own naive loop: the one named after it (written from the spec) */
    for (size_t i = 0; i < nmodes; i++)
        for (int w = 0; w < bench_naive_count(); w++)
            if (strcmp(bench_naive_name(w), modes[i].name) == 0) {
                modes[i].naive = w;
                break;
            }
}

size_t bench_modes(const bench_mode **out)
{
    build();
    *out = modes;
    return nmodes;
}

/* The naive loops: case name, the sweep mode computed, the loop. The first of a mode's is its
 * own (from the spec); the *-mesa ones compute Mesa's float order. */
static const struct {
    const char *name, *mode;
    bench_naive_fn fn;
} naive_table[] = {
    {"sdk", "sdk", naive_args_sdk},
    {"legacy-sdk", "legacy-sdk", naive_args_sdk_legacy},
    {"gl-sphere", "gl-sphere", naive_args_gl_sphere},
    {"gl-sphere-mesa", "gl-sphere", naive_args_gl_sphere_mesa},
    {"gl-reflection-mesa", "gl-reflection", naive_args_gl_reflection_mesa},
    {"d3d-passthru", "d3d-passthru", naive_d3d_passthru},
    {"d3d-normal", "d3d-normal", naive_d3d_normal},
    {"d3d-position", "d3d-position", naive_d3d_position},
    {"d3d-reflect-local", "d3d-reflect-local", naive_d3d_reflect_local},
    {"d3d-reflect-nonlocal", "d3d-reflect-nonlocal", naive_d3d_reflect_nonlocal},
    {"d3d-sphere-lh", "d3d-sphere-lh", naive_d3d_sphere_lh},
    {"d3d-sphere-glv", "d3d-sphere-glv", naive_d3d_sphere_glv},
    {"d3d-texmat-sdk", "d3d-texmat-sdk", naive_d3d_texmat_sdk},
    {"gl-reflection", "gl-reflection", naive_gl_reflection},
    {"gl-normal", "gl-normal", naive_gl_normal},
    {"d3d-passthru-tm2", "d3d-passthru-tm2", naive_d3d_passthru_tm2},
    {"d3d-passthru-tm3", "d3d-passthru-tm3", naive_d3d_passthru_tm3},
    {"d3d-reflect-tm3", "d3d-reflect-tm3", naive_d3d_reflect_tm3},
    {"gl-object-linear", "gl-object-linear", naive_gl_object_linear},
    {"gl-eye-linear", "gl-eye-linear", naive_gl_eye_linear},
    {"mix2", "mix2", naive_mix2},
    {"mix4", "mix4", naive_mix4},
};
#define NAIVE_N ((int)(sizeof naive_table / sizeof naive_table[0]))
_Static_assert(sizeof naive_table / sizeof naive_table[0] <= BENCH_NAIVE_MAX, "BENCH_NAIVE_MAX");

int bench_naive_count(void)
{
    return NAIVE_N;
}

const char *bench_naive_name(int which)
{
    return which >= 0 && which < NAIVE_N ? naive_table[which].name : "?";
}

const char *bench_naive_mode(int which)
{
    return which >= 0 && which < NAIVE_N ? naive_table[which].mode : "?";
}

bench_naive_fn bench_naive_loop(int which)
{
    return which >= 0 && which < NAIVE_N ? naive_table[which].fn : NULL;
}

/* World*View in double, rounded once (what a user's matrix library gives within an ulp) */
static void world_view(const tg_state *st, float wv[16])
{
    mat_mul(st->world[0], st->view, wv);
}

void bench_naive_setup(const bench_mode *m, const bench_pool *p, float *const *out,
                       bench_naive_args *a)
{
    memset(a, 0, sizeof *a);
    a->x = p->s[BP_X], a->y = p->s[BP_Y], a->z = p->s[BP_Z];
    a->nx = p->s[BP_NX], a->ny = p->s[BP_NY], a->nz = p->s[BP_NZ];
    if (m->tex_is_normal)
        a->t[0] = p->s[BP_NX], a->t[1] = p->s[BP_NY], a->t[2] = p->s[BP_NZ];
    else
        a->t[0] = p->s[BP_T0], a->t[1] = p->s[BP_T1], a->t[2] = p->s[BP_T2];
    for (uint32_t k = 0; k < m->outs && k < BENCH_MAX_OUT; k++)
        a->out[k] = out[k];
    if (m->st.api == TG_API_D3D)
        world_view(&m->st, a->m);
    else
        memcpy(a->m, m->st.modelview, sizeof a->m);
    bench_normal_matrix(a->m, a->nm);
    for (uint32_t s = 0; s < m->stages; s++)
        memcpy(a->tex[s], m->st.stage[s].texture, sizeof a->tex[s]);
    if (m->st.api == TG_API_GL) {
        int eye = m->st.stage[0].gl_texgen[0] == TG_GL_EYE_LINEAR;
        memcpy(a->plane, eye ? m->st.stage[0].eye_plane : m->st.stage[0].object_plane,
               sizeof a->plane);
    }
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

void bench_mode_soa_out(const bench_mode *m, float *const *out, tg_soa_out *o)
{
    uint32_t k = 0;
    for (uint32_t s = 0; s < m->stages; s++) {
        memset(&o[s], 0, sizeof o[s]);
        o[s].count = m->counts[s];
        for (uint32_t c = 0; c < m->counts[s]; c++)
            o[s].c[c] = out[k++];
    }
}

tg_state bench_mode_stage_state(const bench_mode *m, uint32_t s)
{
    tg_state st = m->st;
    st.stage_count = 1;
    if (s > 0)
        st.stage[0] = m->st.stage[s];
    return st;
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
        if (m->tex_count > 2)
            in->texcoord[0][2] = p->s[BP_T2];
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
