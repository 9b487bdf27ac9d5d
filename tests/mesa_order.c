/* mesa_order.c - Mesa's float order of operations as a comparator (mesa_order.h). Shares no
 * code with src/. */
#include "mesa_order.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ((az*bz) + (ay*by)) + (ax*bx) */
static float dot3_zyx(const float a[3], const float b[3])
{
    return ((a[2] * b[2]) + (a[1] * b[1])) + (a[0] * b[0]);
}

int mo_consts_of(const tg_state *st, mo_consts *k)
{
    double m[4][4];
    memset(k, 0, sizeof *k);
    if (st->api == TG_API_GL) {
        for (int i = 0; i < 16; i++)
            m[i / 4][i % 4] = (double)st->modelview[i];
        k->norm = st->gl_normalize ? 1 : st->gl_rescale_normal ? 2 : 0;
    } else {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0.0;
                for (int q = 0; q < 4; q++)
                    s += (double)st->world[0][4 * i + q] * (double)st->view[4 * q + j];
                m[i][j] = s;
            }
        k->norm = st->normalize_normals ? 1 : 0;
    }
    for (int i = 0; i < 16; i++)
        k->mv[i] = (float)m[i / 4][i % 4];
    /* the inverse-transpose of the upper 3x3: cofactors / det */
    double c[3][3];
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, q1 = (q + 1) % 3, q2 = (q + 2) % 3;
            c[r][q] = m[r1][q1] * m[r2][q2] - m[r1][q2] * m[r2][q1];
        }
    double det = m[0][0] * c[0][0] + m[0][1] * c[0][1] + m[0][2] * c[0][2];
    if (det == 0.0 || !isfinite(det))
        return -1;
    double it[3][3];
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            it[r][q] = c[r][q] / det;
            k->nm[3 * r + q] = (float)it[r][q];
        }
    /* GL_RESCALE_NORMAL: 1/|third row of MV^-1's 3x3| = 1/|row 2 of the inverse-transpose| */
    double l = sqrt(it[2][0] * it[2][0] + it[2][1] * it[2][1] + it[2][2] * it[2][2]);
    k->rescale = (float)(1.0 / l);
    return 0;
}

void mo_eye_normal(const mo_consts *k, const float p[3], const float n[3], float eye[3],
                   float N[3])
{
    const float *m = k->mv, *a = k->nm;
    const float w = 1.0f;
    for (int c = 0; c < 3; c++) {
        eye[c] = (((p[0] * m[c]) + (p[1] * m[4 + c])) + (p[2] * m[8 + c])) + (w * m[12 + c]);
        N[c] = ((n[2] * a[6 + c]) + (n[1] * a[3 + c])) + (n[0] * a[c]);
    }
    if (k->norm == 1) {
        float inv = 1.0f / sqrtf(dot3_zyx(N, N));
        for (int c = 0; c < 3; c++)
            N[c] = N[c] * inv;
    } else if (k->norm == 2) {
        for (int c = 0; c < 3; c++)
            N[c] = N[c] * k->rescale;
    }
}

/* u = eye/|eye|, t = 2 (N.u) */
static void eye_unit(const float eye[3], const float N[3], float u[3], float *t)
{
    float inv = 1.0f / sqrtf(dot3_zyx(eye, eye));
    for (int c = 0; c < 3; c++)
        u[c] = eye[c] * inv;
    *t = 2.0f * dot3_zyx(N, u);
}

void mo_reflect(const mo_consts *k, const float p[3], const float n[3], float r[3])
{
    float eye[3], N[3], u[3], t;
    mo_eye_normal(k, p, n, eye, N);
    eye_unit(eye, N, u, &t);
    for (int c = 0; c < 3; c++)
        r[c] = u[c] - (t * N[c]);
}

void mo_sphere(const mo_consts *k, const float p[3], const float n[3], float sgn, float st[2])
{
    float eye[3], N[3], u[3], t;
    mo_eye_normal(k, p, n, eye, N);
    eye_unit(eye, N, u, &t);
    float v[3];
    v[0] = u[0] - (t * N[0]);
    v[1] = u[1] - (t * N[1]);
    v[2] = (sgn - (t * N[2])) + u[2];
    float m = 0.5f / sqrtf(dot3_zyx(v, v));
    st[0] = (v[0] * m) + 0.5f;
    st[1] = (v[1] * m) + 0.5f;
}
