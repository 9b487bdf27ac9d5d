/* mesa_order.h - a second comparator for the tests: a plain float evaluation in Mesa's order of
 * operations (swrast/tnl fixed-function texgen), written from its description in issue 15, not
 * from texgen's code and not from Mesa's source.
 *
 * Per vertex, all in float, no FMA (the project builds with -ffp-contract=off), every operation
 * rounded:
 *   eye = MV * p:  e_c = (((x*m[c]) + (y*m[4+c])) + (z*m[8+c])) + (w*m[12+c]), w = 1;
 *   N = the inverse-transpose's rows dotted with n; every 3-dot summed z, y, x:
 *       a.b = ((az*bz) + (ay*by)) + (ax*bx);
 *   GL_NORMALIZE / NORMALIZENORMALS: N = N * (1/sqrt(N.N)); GL_RESCALE_NORMAL: N = N * f;
 *   u = eye * (1/sqrt(eye.eye)); t = 2 (N.u); r = u - t N;
 *   sphere map (sgn = +1: GL and D3D GL-verbatim, the rim at r = (0,0,-1); sgn = -1: D3D's LH
 *   mirror, the rim at r = (0,0,1)): v = (rx, ry, (sgn - t Nz) + uz),
 *       s = rx * (0.5/sqrt(v.v)) + 0.5, t = ry * (0.5/sqrt(v.v)) + 0.5.
 *
 * The matrices (mo_consts_*) are computed once, in double, and rounded to float once: the
 * D3D world*view product, and the normal matrix as the inverse-transpose of the double 3x3
 * (GL: of the float modelview; D3D: of the double product), which is at least as accurate as
 * Mesa's float inversion of a float modelview. The GL_RESCALE_NORMAL factor likewise, from the
 * double inverse. No prescaling, no special cases: the comparator is for ordinary inputs. */
#ifndef TG_TEST_MESA_ORDER_H
#define TG_TEST_MESA_ORDER_H

#include "texgen.h"

typedef struct mo_consts {
    float mv[16]; /* camera matrix, texgen memory order: out_c = sum_r in_r m[4r + c] */
    float nm[9];  /* normal matrix: N_c = sum_r n_r nm[3r + c] */
    float rescale;
    int norm; /* 0 none, 1 normalize, 2 rescale */
} mo_consts;

/* From a state: GL (modelview, gl_normalize / gl_rescale_normal) or D3D without blending
 * (world[0] * view, normalize_normals). Returns 0, or -1 if the 3x3 is not invertible. */
int mo_consts_of(const tg_state *st, mo_consts *k);

/* The camera-space eye vector P and normal N (normalized or rescaled as k says). */
void mo_eye_normal(const mo_consts *k, const float p[3], const float n[3], float eye[3],
                   float N[3]);
/* The local-viewer reflection vector r = u - 2 (N.u) N. */
void mo_reflect(const mo_consts *k, const float p[3], const float n[3], float r[3]);
/* The local-viewer sphere map (s, t); sgn as above. */
void mo_sphere(const mo_consts *k, const float p[3], const float n[3], float sgn, float st[2]);

#endif
