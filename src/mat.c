/* mat.c - the per-plan matrix work: products, normal matrices (inverse-transpose), checks.
 * Everything here runs once per tg_plan_create, in double, rounded to float once, so every
 * ISA sees the same float matrices. */
#include <math.h>
#include <float.h>

#include "internal.h"

int tg_mat_finite(const float *m, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(m[i]))
            return 0;
    return 1;
}

static int fits_float(double v)
{
    return isfinite(v) && fabs(v) <= (double)FLT_MAX;
}

int tg_mat_mul(const float a[16], const float b[16], float c[16])
{
    float r[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += (double)a[4 * i + k] * (double)b[4 * k + j];
            if (!fits_float(s))
                return 0;
            r[4 * i + j] = (float)s;
        }
    for (int i = 0; i < 16; i++)
        c[i] = r[i];
    return 1;
}

void tg_mat_mul_d(const float a[16], const float *b, double c[16])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            if (b)
                for (int k = 0; k < 4; k++)
                    s += (double)a[4 * i + k] * (double)b[4 * k + j];
            else
                s = (double)a[4 * i + j];
            c[4 * i + j] = s;
        }
}

void tg_mat3(const float a[16], float out[9])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            out[3 * r + c] = a[4 * r + c];
}

int tg_normal_matrix(const float a[16], const float *b, float out[9], double *row2,
                     double dout[9])
{
    double m[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0.0;
            if (b) /* rows 0..2 of a * b: the last row of b (translation) does not enter */
                for (int k = 0; k < 4; k++)
                    s += (double)a[4 * r + k] * (double)b[4 * k + c];
            else
                s = (double)a[4 * r + c];
            m[r][c] = s;
        }
    /* cof[r][c] is the cofactor of m[r][c]; (m^-1)^T = cof / det. */
    double cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1];
        }
    double det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    if (det == 0.0 || !isfinite(det))
        return 0;
    float r9[9];
    double it[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double v = cof[r][c] / det;
            if (!fits_float(v))
                return 0;
            it[r][c] = v;
            r9[3 * r + c] = (float)v;
        }
    for (int i = 0; i < 9; i++)
        out[i] = r9[i];
    if (dout)
        for (int i = 0; i < 9; i++)
            dout[i] = it[i / 3][i % 3];
    if (row2)
        *row2 = sqrt(it[2][0] * it[2][0] + it[2][1] * it[2][1] + it[2][2] * it[2][2]);
    return 1;
}

int tg_mat_is_identity(const float m[16])
{
    for (int i = 0; i < 16; i++)
        if (m[i] != ((i % 5 == 0) ? 1.0f : 0.0f))
            return 0;
    return 1;
}
