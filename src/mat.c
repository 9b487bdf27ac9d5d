/* mat.c - the per-plan matrix work: products, normal matrices (inverse-transpose), checks.
 * Everything here runs once per tg_plan_create, in double (the normal matrix in double-double),
 * rounded to float once, so every ISA sees the same float matrices. */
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

/* Double-double arithmetic (hi + lo, |lo| <= ulp(hi)/2) from error-free transformations in
 * plain IEEE double (no FMA: Dekker's product with Veltkamp's split), for the normal matrix:
 * the cofactors of a nearly singular 3x3 cancel (a 2x2 minor of size s2 s3 from products of
 * size s1^2), which in double alone costs the precise tier's normals up to 2e-7 at a condition
 * of 1e6, where this keeps them at double precision. Portable and deterministic: the same bits
 * on every machine with IEEE double. Magnitudes here are far from overflow (products of float
 * matrices). */
typedef struct dd {
    double hi, lo;
} dd;

static dd dd_two_sum(double a, double b)
{
    double s = a + b, bb = s - a;
    return (dd){s, (a - (s - bb)) + (b - bb)};
}

static dd dd_fast_sum(double a, double b) /* |a| >= |b| or a == 0 */
{
    double s = a + b;
    return (dd){s, b - (s - a)};
}

static dd dd_two_prod(double a, double b)
{
    const double split = 134217729.0; /* 2^27 + 1 */
    double ca = split * a, cb = split * b;
    double ah = ca - (ca - a), al = a - ah, bh = cb - (cb - b), bl = b - bh;
    double p = a * b;
    return (dd){p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}

static dd dd_add(dd a, dd b)
{
    dd s = dd_two_sum(a.hi, b.hi), t = dd_two_sum(a.lo, b.lo);
    s.lo += t.hi;
    s = dd_fast_sum(s.hi, s.lo);
    s.lo += t.lo;
    return dd_fast_sum(s.hi, s.lo);
}

static dd dd_neg(dd a)
{
    return (dd){-a.hi, -a.lo};
}

static dd dd_mul(dd a, dd b)
{
    dd p = dd_two_prod(a.hi, b.hi);
    p.lo += a.hi * b.lo + a.lo * b.hi;
    return dd_fast_sum(p.hi, p.lo);
}

/* a / b rounded to double (b.hi != 0) */
static double dd_div(dd a, dd b)
{
    double q1 = a.hi / b.hi;
    dd r = dd_add(a, dd_neg(dd_mul((dd){q1, 0.0}, b)));
    return q1 + r.hi / b.hi;
}

int tg_mat_mul(const float a[16], const float b[16], float c[16])
{
    double d[16];
    tg_mat_mul_d(a, b, d);
    for (int i = 0; i < 16; i++)
        if (!fits_float(d[i]))
            return 0;
    for (int i = 0; i < 16; i++)
        c[i] = (float)d[i];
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
    /* the 3x3 of a * b in double-double: each float product is exact in double, their sum
     * nearly so */
    dd m[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            dd s = {0.0, 0.0};
            if (b) /* rows 0..2 of a * b: the last row of b (translation) does not enter */
                for (int k = 0; k < 4; k++)
                    s = dd_add(s, (dd){(double)a[4 * r + k] * (double)b[4 * k + c], 0.0});
            else
                s.hi = (double)a[4 * r + c];
            m[r][c] = s;
        }
    /* cof[r][c] is the cofactor of m[r][c]; (m^-1)^T = cof / det. */
    dd cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = dd_add(dd_mul(m[r1][c1], m[r2][c2]), dd_neg(dd_mul(m[r1][c2], m[r2][c1])));
        }
    dd det = dd_add(dd_add(dd_mul(m[0][0], cof[0][0]), dd_mul(m[0][1], cof[0][1])),
                    dd_mul(m[0][2], cof[0][2]));
    if (det.hi == 0.0 || !isfinite(det.hi))
        return 0;
    float r9[9];
    double it[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double v = dd_div(cof[r][c], det);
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
