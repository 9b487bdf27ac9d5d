/* oracle.h - independent double-precision (and long-double) oracle for the tests.
 *
 * Computes, from the formulas documented in include/texgen.h and docs (D3D and GL
 * fixed-function texgen), the texture coordinate of one vertex in double precision. It shares
 * no code with src/: it reads a tg_state only as plain data. */
#ifndef TG_TEST_ORACLE_H
#define TG_TEST_ORACLE_H

#include "texgen.h"

typedef struct oracle_vertex {
    double x, y, z;       /* object-space position, w = 1 */
    double nx, ny, nz;    /* object-space normal */
    double w[3];          /* blend weights (first st->vertex_blend used) */
    double tex[4];        /* input texcoord */
    unsigned tex_count;   /* 0..4 */
    double old_uv[2];     /* previous output of the legacy SDK loop (kept for skipped vertices) */
    unsigned idx[4];      /* indexed vertex blending: the vertex's palette indices, in order */
} oracle_vertex;

/* The 4-component output vector of one vertex (components the state leaves meaningless are
 * whatever the documented padding gives). Returns 0, or -1 if the state is one the library must
 * reject (so a test can cross-check the error). */
int oracle_eval(const tg_state *st, const oracle_vertex *v, double out[4]);

/* The same for texture stage (GL: unit) `stage` of the state: its texcoord_index (the TCI
 * source in the high word) / ttff / texture (D3D) or gl_texgen / planes / texture (GL), with the
 * device-wide state shared by all stages. v->tex / v->tex_count hold THAT stage's input texcoord
 * set, which the caller picks (D3D: TG_TCI_SET(texcoord_index); GL: set `stage`; tex_count 0
 * for a set the vertex does not have, including a D3D set index >= TG_MAX_SETS). Returns -1 for
 * a state the library must reject because of the device-wide state or this stage's fields, or
 * when stage_count is outside 1..TG_MAX_STAGES or stage >= stage_count; the other stages are
 * not looked at (a state is valid when every stage below stage_count is). oracle_eval is
 * oracle_eval_stage(st, 0, v, out). */
int oracle_eval_stage(const tg_state *st, unsigned stage, const oracle_vertex *v, double out[4]);

/* For condition estimates only: until called again with NULLs, world i's world*view product
 * (D3D) has its entry k multiplied by (1 + wv[16 i + k]), the normal matrix of world i (GL:
 * i = 0) computed as an inverse-transpose its entry (r, c) by (1 + nm[9 i + 3r + c]), and the
 * last blend weight (1 - w0 - ...) by (1 + *wlast): the rounding of what the library computes
 * beyond its inputs, which no perturbation of the state's or the vertex's values models. Any
 * may be NULL. Not thread-safe. */
void oracle_set_jitter(const double wv[64], const double nm[36], const double *wlast);

/* The same oracle computed in long double (tests/oracle_ld.c: oracle.c compiled with
 * ORACLE_LONG_DOUBLE): every internal operation in long double, the inputs as above, each
 * output rounded to double once. Its own jitter (oracle_set_jitter_ld), independent of the
 * double oracle's. */
int oracle_eval_ld(const tg_state *st, const oracle_vertex *v, double out[4]);
int oracle_eval_stage_ld(const tg_state *st, unsigned stage, const oracle_vertex *v,
                         double out[4]);
void oracle_set_jitter_ld(const double wv[64], const double nm[36], const double *wlast);

#endif
