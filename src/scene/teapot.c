/* teapot.c - the Utah teapot: Martin Newell's 32 bicubic Bezier patches (1975), tessellated.
 *
 * Data: Newell's original patch set, 306 control points and 32 patches (rim 0-3, upper body
 * 4-7, lower body 8-11, handle 12-15, spout 16-19, knob 20-23, lid 24-27, bottom 28-31), in
 * its native z-up frame with 0-based indices. It is public-domain data; this transcription
 * follows the "teaset" distribution (Steve Baker, http://www.sjbaker.org/teapot/teaset.tgz,
 * also reproduced in Mark Kilgard's opengl4_examples, tessellation/teapot.cpp), and was
 * cross-checked against freeglut's src/fg_teapot_data.h (which keeps 10 of the patches and
 * generates the rest by symmetry). Control points 204, 205, 215 and 222 (the +-0.002 points
 * at the knob's top) are in the data but unused by the patches.
 *
 * Tessellation and the choices made at the poles and seams are described in mesh.h.
 */
#include "mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TP_NPOINTS 306
#define TP_NPATCHES 32

static const float tp_points[TP_NPOINTS][3] = {
    /*   0 */ {1.4f, 0.0f, 2.4f}, {1.4f, -0.784f, 2.4f}, {0.784f, -1.4f, 2.4f}, {0.0f, -1.4f, 2.4f},
    /*   4 */ {1.3375f, 0.0f, 2.53125f}, {1.3375f, -0.749f, 2.53125f},
    /*   6 */ {0.749f, -1.3375f, 2.53125f}, {0.0f, -1.3375f, 2.53125f},
    /*   8 */ {1.4375f, 0.0f, 2.53125f}, {1.4375f, -0.805f, 2.53125f},
    /*  10 */ {0.805f, -1.4375f, 2.53125f}, {0.0f, -1.4375f, 2.53125f},
    /*  12 */ {1.5f, 0.0f, 2.4f}, {1.5f, -0.84f, 2.4f}, {0.84f, -1.5f, 2.4f}, {0.0f, -1.5f, 2.4f},
    /*  16 */ {-0.784f, -1.4f, 2.4f}, {-1.4f, -0.784f, 2.4f}, {-1.4f, 0.0f, 2.4f},
    /*  19 */ {-0.749f, -1.3375f, 2.53125f}, {-1.3375f, -0.749f, 2.53125f},
    /*  21 */ {-1.3375f, 0.0f, 2.53125f}, {-0.805f, -1.4375f, 2.53125f},
    /*  23 */ {-1.4375f, -0.805f, 2.53125f}, {-1.4375f, 0.0f, 2.53125f},
    /*  25 */ {-0.84f, -1.5f, 2.4f}, {-1.5f, -0.84f, 2.4f}, {-1.5f, 0.0f, 2.4f},
    /*  28 */ {-1.4f, 0.784f, 2.4f}, {-0.784f, 1.4f, 2.4f}, {0.0f, 1.4f, 2.4f},
    /*  31 */ {-1.3375f, 0.749f, 2.53125f}, {-0.749f, 1.3375f, 2.53125f},
    /*  33 */ {0.0f, 1.3375f, 2.53125f}, {-1.4375f, 0.805f, 2.53125f},
    /*  35 */ {-0.805f, 1.4375f, 2.53125f}, {0.0f, 1.4375f, 2.53125f},
    /*  37 */ {-1.5f, 0.84f, 2.4f}, {-0.84f, 1.5f, 2.4f}, {0.0f, 1.5f, 2.4f},
    /*  40 */ {0.784f, 1.4f, 2.4f}, {1.4f, 0.784f, 2.4f},
    /*  42 */ {0.749f, 1.3375f, 2.53125f}, {1.3375f, 0.749f, 2.53125f},
    /*  44 */ {0.805f, 1.4375f, 2.53125f}, {1.4375f, 0.805f, 2.53125f},
    /*  46 */ {0.84f, 1.5f, 2.4f}, {1.5f, 0.84f, 2.4f},
    /*  48 */ {1.75f, 0.0f, 1.875f}, {1.75f, -0.98f, 1.875f}, {0.98f, -1.75f, 1.875f},
    /*  51 */ {0.0f, -1.75f, 1.875f},
    /*  52 */ {2.0f, 0.0f, 1.35f}, {2.0f, -1.12f, 1.35f}, {1.12f, -2.0f, 1.35f},
    /*  55 */ {0.0f, -2.0f, 1.35f},
    /*  56 */ {2.0f, 0.0f, 0.9f}, {2.0f, -1.12f, 0.9f}, {1.12f, -2.0f, 0.9f}, {0.0f, -2.0f, 0.9f},
    /*  60 */ {-0.98f, -1.75f, 1.875f}, {-1.75f, -0.98f, 1.875f}, {-1.75f, 0.0f, 1.875f},
    /*  63 */ {-1.12f, -2.0f, 1.35f}, {-2.0f, -1.12f, 1.35f}, {-2.0f, 0.0f, 1.35f},
    /*  66 */ {-1.12f, -2.0f, 0.9f}, {-2.0f, -1.12f, 0.9f}, {-2.0f, 0.0f, 0.9f},
    /*  69 */ {-1.75f, 0.98f, 1.875f}, {-0.98f, 1.75f, 1.875f}, {0.0f, 1.75f, 1.875f},
    /*  72 */ {-2.0f, 1.12f, 1.35f}, {-1.12f, 2.0f, 1.35f}, {0.0f, 2.0f, 1.35f},
    /*  75 */ {-2.0f, 1.12f, 0.9f}, {-1.12f, 2.0f, 0.9f}, {0.0f, 2.0f, 0.9f},
    /*  78 */ {0.98f, 1.75f, 1.875f}, {1.75f, 0.98f, 1.875f},
    /*  80 */ {1.12f, 2.0f, 1.35f}, {2.0f, 1.12f, 1.35f}, {1.12f, 2.0f, 0.9f}, {2.0f, 1.12f, 0.9f},
    /*  84 */ {2.0f, 0.0f, 0.45f}, {2.0f, -1.12f, 0.45f}, {1.12f, -2.0f, 0.45f},
    /*  87 */ {0.0f, -2.0f, 0.45f},
    /*  88 */ {1.5f, 0.0f, 0.225f}, {1.5f, -0.84f, 0.225f}, {0.84f, -1.5f, 0.225f},
    /*  91 */ {0.0f, -1.5f, 0.225f},
    /*  92 */ {1.5f, 0.0f, 0.15f}, {1.5f, -0.84f, 0.15f}, {0.84f, -1.5f, 0.15f},
    /*  95 */ {0.0f, -1.5f, 0.15f},
    /*  96 */ {-1.12f, -2.0f, 0.45f}, {-2.0f, -1.12f, 0.45f}, {-2.0f, 0.0f, 0.45f},
    /*  99 */ {-0.84f, -1.5f, 0.225f}, {-1.5f, -0.84f, 0.225f}, {-1.5f, 0.0f, 0.225f},
    /* 102 */ {-0.84f, -1.5f, 0.15f}, {-1.5f, -0.84f, 0.15f}, {-1.5f, 0.0f, 0.15f},
    /* 105 */ {-2.0f, 1.12f, 0.45f}, {-1.12f, 2.0f, 0.45f}, {0.0f, 2.0f, 0.45f},
    /* 108 */ {-1.5f, 0.84f, 0.225f}, {-0.84f, 1.5f, 0.225f}, {0.0f, 1.5f, 0.225f},
    /* 111 */ {-1.5f, 0.84f, 0.15f}, {-0.84f, 1.5f, 0.15f}, {0.0f, 1.5f, 0.15f},
    /* 114 */ {1.12f, 2.0f, 0.45f}, {2.0f, 1.12f, 0.45f},
    /* 116 */ {0.84f, 1.5f, 0.225f}, {1.5f, 0.84f, 0.225f},
    /* 118 */ {0.84f, 1.5f, 0.15f}, {1.5f, 0.84f, 0.15f},
    /* 120 */ {-1.6f, 0.0f, 2.025f}, {-1.6f, -0.3f, 2.025f}, {-1.5f, -0.3f, 2.25f},
    /* 123 */ {-1.5f, 0.0f, 2.25f},
    /* 124 */ {-2.3f, 0.0f, 2.025f}, {-2.3f, -0.3f, 2.025f}, {-2.5f, -0.3f, 2.25f},
    /* 127 */ {-2.5f, 0.0f, 2.25f},
    /* 128 */ {-2.7f, 0.0f, 2.025f}, {-2.7f, -0.3f, 2.025f}, {-3.0f, -0.3f, 2.25f},
    /* 131 */ {-3.0f, 0.0f, 2.25f},
    /* 132 */ {-2.7f, 0.0f, 1.8f}, {-2.7f, -0.3f, 1.8f}, {-3.0f, -0.3f, 1.8f}, {-3.0f, 0.0f, 1.8f},
    /* 136 */ {-1.5f, 0.3f, 2.25f}, {-1.6f, 0.3f, 2.025f}, {-2.5f, 0.3f, 2.25f},
    /* 139 */ {-2.3f, 0.3f, 2.025f}, {-3.0f, 0.3f, 2.25f}, {-2.7f, 0.3f, 2.025f},
    /* 142 */ {-3.0f, 0.3f, 1.8f}, {-2.7f, 0.3f, 1.8f},
    /* 144 */ {-2.7f, 0.0f, 1.575f}, {-2.7f, -0.3f, 1.575f}, {-3.0f, -0.3f, 1.35f},
    /* 147 */ {-3.0f, 0.0f, 1.35f},
    /* 148 */ {-2.5f, 0.0f, 1.125f}, {-2.5f, -0.3f, 1.125f}, {-2.65f, -0.3f, 0.9375f},
    /* 151 */ {-2.65f, 0.0f, 0.9375f},
    /* 152 */ {-2.0f, -0.3f, 0.9f}, {-1.9f, -0.3f, 0.6f}, {-1.9f, 0.0f, 0.6f},
    /* 155 */ {-3.0f, 0.3f, 1.35f}, {-2.7f, 0.3f, 1.575f}, {-2.65f, 0.3f, 0.9375f},
    /* 158 */ {-2.5f, 0.3f, 1.125f}, {-1.9f, 0.3f, 0.6f}, {-2.0f, 0.3f, 0.9f},
    /* 161 */ {1.7f, 0.0f, 1.425f}, {1.7f, -0.66f, 1.425f}, {1.7f, -0.66f, 0.6f},
    /* 164 */ {1.7f, 0.0f, 0.6f},
    /* 165 */ {2.6f, 0.0f, 1.425f}, {2.6f, -0.66f, 1.425f}, {3.1f, -0.66f, 0.825f},
    /* 168 */ {3.1f, 0.0f, 0.825f},
    /* 169 */ {2.3f, 0.0f, 2.1f}, {2.3f, -0.25f, 2.1f}, {2.4f, -0.25f, 2.025f},
    /* 172 */ {2.4f, 0.0f, 2.025f},
    /* 173 */ {2.7f, 0.0f, 2.4f}, {2.7f, -0.25f, 2.4f}, {3.3f, -0.25f, 2.4f}, {3.3f, 0.0f, 2.4f},
    /* 177 */ {1.7f, 0.66f, 0.6f}, {1.7f, 0.66f, 1.425f}, {3.1f, 0.66f, 0.825f},
    /* 180 */ {2.6f, 0.66f, 1.425f}, {2.4f, 0.25f, 2.025f}, {2.3f, 0.25f, 2.1f},
    /* 183 */ {3.3f, 0.25f, 2.4f}, {2.7f, 0.25f, 2.4f},
    /* 185 */ {2.8f, 0.0f, 2.475f}, {2.8f, -0.25f, 2.475f}, {3.525f, -0.25f, 2.49375f},
    /* 188 */ {3.525f, 0.0f, 2.49375f},
    /* 189 */ {2.9f, 0.0f, 2.475f}, {2.9f, -0.15f, 2.475f}, {3.45f, -0.15f, 2.5125f},
    /* 192 */ {3.45f, 0.0f, 2.5125f},
    /* 193 */ {2.8f, 0.0f, 2.4f}, {2.8f, -0.15f, 2.4f}, {3.2f, -0.15f, 2.4f}, {3.2f, 0.0f, 2.4f},
    /* 197 */ {3.525f, 0.25f, 2.49375f}, {2.8f, 0.25f, 2.475f}, {3.45f, 0.15f, 2.5125f},
    /* 200 */ {2.9f, 0.15f, 2.475f}, {3.2f, 0.15f, 2.4f}, {2.8f, 0.15f, 2.4f},
    /* 203 */ {0.0f, 0.0f, 3.15f}, {0.0f, -0.002f, 3.15f}, {0.002f, 0.0f, 3.15f},
    /* 206 */ {0.8f, 0.0f, 3.15f}, {0.8f, -0.45f, 3.15f}, {0.45f, -0.8f, 3.15f},
    /* 209 */ {0.0f, -0.8f, 3.15f},
    /* 210 */ {0.0f, 0.0f, 2.85f},
    /* 211 */ {0.2f, 0.0f, 2.7f}, {0.2f, -0.112f, 2.7f}, {0.112f, -0.2f, 2.7f}, {0.0f, -0.2f, 2.7f},
    /* 215 */ {-0.002f, 0.0f, 3.15f}, {-0.45f, -0.8f, 3.15f}, {-0.8f, -0.45f, 3.15f},
    /* 218 */ {-0.8f, 0.0f, 3.15f},
    /* 219 */ {-0.112f, -0.2f, 2.7f}, {-0.2f, -0.112f, 2.7f}, {-0.2f, 0.0f, 2.7f},
    /* 222 */ {0.0f, 0.002f, 3.15f}, {-0.8f, 0.45f, 3.15f}, {-0.45f, 0.8f, 3.15f},
    /* 225 */ {0.0f, 0.8f, 3.15f},
    /* 226 */ {-0.2f, 0.112f, 2.7f}, {-0.112f, 0.2f, 2.7f}, {0.0f, 0.2f, 2.7f},
    /* 229 */ {0.45f, 0.8f, 3.15f}, {0.8f, 0.45f, 3.15f},
    /* 231 */ {0.112f, 0.2f, 2.7f}, {0.2f, 0.112f, 2.7f},
    /* 233 */ {0.4f, 0.0f, 2.55f}, {0.4f, -0.224f, 2.55f}, {0.224f, -0.4f, 2.55f},
    /* 236 */ {0.0f, -0.4f, 2.55f},
    /* 237 */ {1.3f, 0.0f, 2.55f}, {1.3f, -0.728f, 2.55f}, {0.728f, -1.3f, 2.55f},
    /* 240 */ {0.0f, -1.3f, 2.55f},
    /* 241 */ {1.3f, 0.0f, 2.4f}, {1.3f, -0.728f, 2.4f}, {0.728f, -1.3f, 2.4f}, {0.0f, -1.3f, 2.4f},
    /* 245 */ {-0.224f, -0.4f, 2.55f}, {-0.4f, -0.224f, 2.55f}, {-0.4f, 0.0f, 2.55f},
    /* 248 */ {-0.728f, -1.3f, 2.55f}, {-1.3f, -0.728f, 2.55f}, {-1.3f, 0.0f, 2.55f},
    /* 251 */ {-0.728f, -1.3f, 2.4f}, {-1.3f, -0.728f, 2.4f}, {-1.3f, 0.0f, 2.4f},
    /* 254 */ {-0.4f, 0.224f, 2.55f}, {-0.224f, 0.4f, 2.55f}, {0.0f, 0.4f, 2.55f},
    /* 257 */ {-1.3f, 0.728f, 2.55f}, {-0.728f, 1.3f, 2.55f}, {0.0f, 1.3f, 2.55f},
    /* 260 */ {-1.3f, 0.728f, 2.4f}, {-0.728f, 1.3f, 2.4f}, {0.0f, 1.3f, 2.4f},
    /* 263 */ {0.224f, 0.4f, 2.55f}, {0.4f, 0.224f, 2.55f},
    /* 265 */ {0.728f, 1.3f, 2.55f}, {1.3f, 0.728f, 2.55f},
    /* 267 */ {0.728f, 1.3f, 2.4f}, {1.3f, 0.728f, 2.4f},
    /* 269 */ {0.0f, 0.0f, 0.0f},
    /* 270 */ {1.5f, 0.0f, 0.15f}, {1.5f, 0.84f, 0.15f}, {0.84f, 1.5f, 0.15f}, {0.0f, 1.5f, 0.15f},
    /* 274 */ {1.5f, 0.0f, 0.075f}, {1.5f, 0.84f, 0.075f}, {0.84f, 1.5f, 0.075f},
    /* 277 */ {0.0f, 1.5f, 0.075f},
    /* 278 */ {1.425f, 0.0f, 0.0f}, {1.425f, 0.798f, 0.0f}, {0.798f, 1.425f, 0.0f},
    /* 281 */ {0.0f, 1.425f, 0.0f},
    /* 282 */ {-0.84f, 1.5f, 0.15f}, {-1.5f, 0.84f, 0.15f}, {-1.5f, 0.0f, 0.15f},
    /* 285 */ {-0.84f, 1.5f, 0.075f}, {-1.5f, 0.84f, 0.075f}, {-1.5f, 0.0f, 0.075f},
    /* 288 */ {-0.798f, 1.425f, 0.0f}, {-1.425f, 0.798f, 0.0f}, {-1.425f, 0.0f, 0.0f},
    /* 291 */ {-1.5f, -0.84f, 0.15f}, {-0.84f, -1.5f, 0.15f}, {0.0f, -1.5f, 0.15f},
    /* 294 */ {-1.5f, -0.84f, 0.075f}, {-0.84f, -1.5f, 0.075f}, {0.0f, -1.5f, 0.075f},
    /* 297 */ {-1.425f, -0.798f, 0.0f}, {-0.798f, -1.425f, 0.0f}, {0.0f, -1.425f, 0.0f},
    /* 300 */ {0.84f, -1.5f, 0.15f}, {1.5f, -0.84f, 0.15f},
    /* 302 */ {0.84f, -1.5f, 0.075f}, {1.5f, -0.84f, 0.075f},
    /* 304 */ {0.798f, -1.425f, 0.0f}, {1.425f, -0.798f, 0.0f},
};

/* Each patch: 4 rows of 4 control point indices, P[i][j] = points[patch[4 i + j]]; u runs
 * along i (rows), v along j. */
static const unsigned short tp_patches[TP_NPATCHES][16] = {
    /* rim */
    {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},
    {3, 16, 17, 18, 7, 19, 20, 21, 11, 22, 23, 24, 15, 25, 26, 27},
    {18, 28, 29, 30, 21, 31, 32, 33, 24, 34, 35, 36, 27, 37, 38, 39},
    {30, 40, 41, 0, 33, 42, 43, 4, 36, 44, 45, 8, 39, 46, 47, 12},
    /* upper body */
    {12, 13, 14, 15, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59},
    {15, 25, 26, 27, 51, 60, 61, 62, 55, 63, 64, 65, 59, 66, 67, 68},
    {27, 37, 38, 39, 62, 69, 70, 71, 65, 72, 73, 74, 68, 75, 76, 77},
    {39, 46, 47, 12, 71, 78, 79, 48, 74, 80, 81, 52, 77, 82, 83, 56},
    /* lower body */
    {56, 57, 58, 59, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95},
    {59, 66, 67, 68, 87, 96, 97, 98, 91, 99, 100, 101, 95, 102, 103, 104},
    {68, 75, 76, 77, 98, 105, 106, 107, 101, 108, 109, 110, 104, 111, 112, 113},
    {77, 82, 83, 56, 107, 114, 115, 84, 110, 116, 117, 88, 113, 118, 119, 92},
    /* handle */
    {120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135},
    {123, 136, 137, 120, 127, 138, 139, 124, 131, 140, 141, 128, 135, 142, 143, 132},
    {132, 133, 134, 135, 144, 145, 146, 147, 148, 149, 150, 151, 68, 152, 153, 154},
    {135, 142, 143, 132, 147, 155, 156, 144, 151, 157, 158, 148, 154, 159, 160, 68},
    /* spout */
    {161, 162, 163, 164, 165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176},
    {164, 177, 178, 161, 168, 179, 180, 165, 172, 181, 182, 169, 176, 183, 184, 173},
    {173, 174, 175, 176, 185, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196},
    {176, 183, 184, 173, 188, 197, 198, 185, 192, 199, 200, 189, 196, 201, 202, 193},
    /* knob (lid top) */
    {203, 203, 203, 203, 206, 207, 208, 209, 210, 210, 210, 210, 211, 212, 213, 214},
    {203, 203, 203, 203, 209, 216, 217, 218, 210, 210, 210, 210, 214, 219, 220, 221},
    {203, 203, 203, 203, 218, 223, 224, 225, 210, 210, 210, 210, 221, 226, 227, 228},
    {203, 203, 203, 203, 225, 229, 230, 206, 210, 210, 210, 210, 228, 231, 232, 211},
    /* lid */
    {211, 212, 213, 214, 233, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244},
    {214, 219, 220, 221, 236, 245, 246, 247, 240, 248, 249, 250, 244, 251, 252, 253},
    {221, 226, 227, 228, 247, 254, 255, 256, 250, 257, 258, 259, 253, 260, 261, 262},
    {228, 231, 232, 211, 256, 263, 264, 233, 259, 265, 266, 237, 262, 267, 268, 241},
    /* bottom */
    {269, 269, 269, 269, 278, 279, 280, 281, 274, 275, 276, 277, 270, 271, 272, 273},
    {269, 269, 269, 269, 281, 288, 289, 290, 277, 285, 286, 287, 273, 282, 283, 284},
    {269, 269, 269, 269, 290, 297, 298, 299, 287, 294, 295, 296, 284, 291, 292, 293},
    {269, 269, 269, 269, 299, 304, 305, 278, 296, 302, 303, 274, 293, 300, 301, 270},
};

/* Orientation: +1 where du x dv points out of the teapot, -1 where it points in (then the
 * normal is negated and the triangles are wound the other way). Determined once from the
 * data by evaluating each patch's centre: in Newell's data du x dv points into the teapot on
 * every patch, consistently (the test checks the result: body normals point away from the
 * axis, the bottom's down, the lid's and rim's up, every triangle's winding agrees with its
 * normals). */
static const signed char tp_flip[TP_NPATCHES] = {
    -1, -1, -1, -1, /* rim */
    -1, -1, -1, -1, /* upper body */
    -1, -1, -1, -1, /* lower body */
    -1, -1, -1, -1, /* handle */
    -1, -1, -1, -1, /* spout */
    -1, -1, -1, -1, /* knob */
    -1, -1, -1, -1, /* lid */
    -1, -1, -1, -1, /* bottom */
};

/* Cubic Bernstein basis and its derivative at t = k / L, with s = (L - k) / L computed
 * separately so that the basis at L - k is exactly the mirror image of the basis at k
 * (b[0] <-> b[3], b[1] <-> b[2], bit for bit): adjacent patches that traverse a shared edge
 * in opposite directions then produce identical positions. */
static void tp_basis(int k, int L, double b[4], double d[4])
{
    double t = (double)k / (double)L, s = (double)(L - k) / (double)L;
    double ss = s * s, tt = t * t;
    b[0] = ss * s;
    b[1] = (3.0 * ss) * t;
    b[2] = (3.0 * tt) * s;
    b[3] = tt * t;
    d[0] = -3.0 * ss;
    d[1] = 3.0 * s * (s - 2.0 * t);
    d[2] = 3.0 * t * (2.0 * s - t);
    d[3] = 3.0 * tt;
}

/* (a0 + a3) + (a1 + a2): invariant (bitwise) under reversing the order. */
static double tp_sum4(double a0, double a1, double a2, double a3)
{
    return (a0 + a3) + (a1 + a2);
}

typedef struct tp_patch {
    double p[4][4][3]; /* y-up control points */
} tp_patch;

static void tp_load_patch(int pi, tp_patch *P)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const float *c = tp_points[tp_patches[pi][4 * i + j]];
            /* z up -> y up: (x, y, z) -> (x, z, -y), a rotation about x (exact in floats) */
            P->p[i][j][0] = (double)c[0];
            P->p[i][j][1] = (double)c[2];
            P->p[i][j][2] = -(double)c[1];
        }
}

/* sum_i bu[i] * sum_j bv[j] * P[i][j], component c, with the symmetric sums. */
static double tp_eval(const tp_patch *P, const double bu[4], const double bv[4], int c)
{
    double q[4];
    for (int i = 0; i < 4; i++)
        q[i] = tp_sum4(bv[0] * P->p[i][0][c], bv[1] * P->p[i][1][c], bv[2] * P->p[i][2][c],
                       bv[3] * P->p[i][3][c]);
    return tp_sum4(bu[0] * q[0], bu[1] * q[1], bu[2] * q[2], bu[3] * q[3]);
}

static void tp_cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double tp_len(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* Unnormalized du x dv at grid point (ku, kv), with the limit at degenerate edges: where
 * dP/dv vanishes along the edge u = 0 (a pole: the whole row of control points is one point),
 * dP/dv(u, v) = u * d2P/dudv(0, v) + O(u^2), so du x dv / u tends to du x d2P/dudv; at u = 1
 * the factor is -(1 - u). Likewise for dP/du vanishing at v = 0 or 1. If that limit vanishes
 * too, the cross product is taken a small step (1e-4) inside the patch. */
static void tp_normal_at(const tp_patch *P, int ku, int kv, int L, double n[3])
{
    double bu[4], du[4], bv[4], dv[4];
    double pu[3], pv[3];
    tp_basis(ku, L, bu, du);
    tp_basis(kv, L, bv, dv);
    for (int c = 0; c < 3; c++) {
        pu[c] = tp_eval(P, du, bv, c);
        pv[c] = tp_eval(P, bu, dv, c);
    }
    tp_cross(pu, pv, n);
    double lu = tp_len(pu), lv = tp_len(pv), ln = tp_len(n);
    double scale = lu > lv ? lu : lv;
    if (ln > 1e-10 * scale * scale)
        return;
    double puv[3];
    for (int c = 0; c < 3; c++)
        puv[c] = tp_eval(P, du, dv, c);
    if (lv < lu) { /* dP/dv vanishes: an edge u = 0 or u = 1 */
        tp_cross(pu, puv, n);
        if (2 * ku > L)
            for (int c = 0; c < 3; c++)
                n[c] = -n[c];
    } else { /* dP/du vanishes: an edge v = 0 or v = 1 */
        tp_cross(puv, pv, n);
        if (2 * kv > L)
            for (int c = 0; c < 3; c++)
                n[c] = -n[c];
    }
    ln = tp_len(n);
    if (ln > 1e-10 * scale * scale)
        return;
    /* Last resort (not reached with Newell's data): a step inside the patch. */
    {
        double u = (double)ku / (double)L, v = (double)kv / (double)L;
        double eps = 1e-4;
        u = u < 0.5 ? u + eps : u - eps;
        v = v < 0.5 ? v + eps : v - eps;
        double s = 1.0 - u, r = 1.0 - v;
        double Bu[4] = {s * s * s, 3.0 * s * s * u, 3.0 * s * u * u, u * u * u};
        double Du[4] = {-3.0 * s * s, 3.0 * s * (s - 2.0 * u), 3.0 * u * (2.0 * s - u),
                        3.0 * u * u};
        double Bv[4] = {r * r * r, 3.0 * r * r * v, 3.0 * r * v * v, v * v * v};
        double Dv[4] = {-3.0 * r * r, 3.0 * r * (r - 2.0 * v), 3.0 * v * (2.0 * r - v),
                        3.0 * v * v};
        for (int c = 0; c < 3; c++) {
            pu[c] = tp_eval(P, Du, Bv, c);
            pv[c] = tp_eval(P, Bu, Dv, c);
        }
        tp_cross(pu, pv, n);
    }
}

/* --- welding: hash on the position bits, then compare normals ------------------------------ */

typedef struct tp_weld {
    uint32_t *slot; /* vertex index + 1, 0 = empty */
    uint32_t mask;
} tp_weld;

static uint32_t tp_fbits(float f)
{
    uint32_t u;
    if (f == 0.0f)
        f = 0.0f; /* -0 -> +0 */
    memcpy(&u, &f, sizeof u);
    return u;
}

static uint32_t tp_hash(float x, float y, float z)
{
    uint64_t h = 0x9E3779B97F4A7C15ull;
    uint32_t k[3] = {tp_fbits(x), tp_fbits(y), tp_fbits(z)};
    for (int i = 0; i < 3; i++) {
        h ^= k[i];
        h *= 0xFF51AFD7ED558CCDull;
        h ^= h >> 29;
    }
    return (uint32_t)(h ^ (h >> 32));
}

#define TP_WELD_DOT (1.0 - 1e-6)

/* Returns the index of an existing vertex with the same position and an agreeing normal, or
 * appends the vertex. */
static uint32_t tp_add_vertex(sc_mesh *m, tp_weld *w, float x, float y, float z, float nx,
                              float ny, float nz)
{
    uint32_t h = tp_hash(x, y, z) & w->mask;
    for (;;) {
        uint32_t s = w->slot[h];
        if (s == 0)
            break;
        uint32_t v = s - 1u;
        if (m->x[v] == x && m->y[v] == y && m->z[v] == z) {
            double dot = (double)m->nx[v] * (double)nx + (double)m->ny[v] * (double)ny +
                         (double)m->nz[v] * (double)nz;
            if (dot >= TP_WELD_DOT)
                return v;
        }
        h = (h + 1u) & w->mask;
    }
    uint32_t v = m->nverts++;
    m->x[v] = x;
    m->y[v] = y;
    m->z[v] = z;
    m->nx[v] = nx;
    m->ny[v] = ny;
    m->nz[v] = nz;
    w->slot[h] = v + 1u;
    return v;
}

int sc_mesh_teapot(sc_mesh *m, int level, char *err, size_t errlen)
{
    if (!m) {
        sc_mesh_errorf(err, errlen, "teapot: mesh pointer is NULL");
        return -1;
    }
    memset(m, 0, sizeof *m);
    if (level < 1 || level > SC_MESH_MAX_LEVEL) {
        sc_mesh_errorf(err, errlen, "teapot: level must be in 1..%d (got %d)", SC_MESH_MAX_LEVEL,
                       level);
        return -1;
    }
    int L = level;
    uint64_t per = (uint64_t)(L + 1) * (uint64_t)(L + 1);
    uint64_t maxv = per * TP_NPATCHES, maxt = 2u * (uint64_t)L * (uint64_t)L * TP_NPATCHES;
    /* Allocate for the unwelded counts; nverts/ntris are then set to what is used. */
    if (sc_mesh_alloc(m, maxv, maxt, 0, "teapot", err, errlen))
        return -1;
    tp_weld w;
    uint32_t cap = 1;
    while (cap < 2u * (uint32_t)maxv)
        cap <<= 1;
    w.slot = calloc(cap, sizeof *w.slot);
    w.mask = cap - 1u;
    uint32_t *grid = malloc((size_t)per * sizeof *grid);
    if (!w.slot || !grid) {
        free(w.slot);
        free(grid);
        sc_mesh_free(m);
        sc_mesh_errorf(err, errlen, "teapot: out of memory");
        return -1;
    }
    m->nverts = 0;
    uint32_t nt = 0;
    for (int pi = 0; pi < TP_NPATCHES; pi++) {
        tp_patch P;
        tp_load_patch(pi, &P);
        double sgn = (double)tp_flip[pi];
        for (int ku = 0; ku <= L; ku++) {
            double bu[4], du[4];
            tp_basis(ku, L, bu, du);
            for (int kv = 0; kv <= L; kv++) {
                double bv[4], dv[4];
                tp_basis(kv, L, bv, dv);
                float p[3];
                for (int c = 0; c < 3; c++)
                    p[c] = (float)tp_eval(&P, bu, bv, c);
                double n[3];
                tp_normal_at(&P, ku, kv, L, n);
                double ln = tp_len(n);
                float nf[3];
                for (int c = 0; c < 3; c++)
                    nf[c] = (float)(sgn * n[c] / ln);
                grid[ku * (L + 1) + kv] =
                    tp_add_vertex(m, &w, p[0], p[1], p[2], nf[0], nf[1], nf[2]);
            }
        }
        /* Quad (ku, kv), (ku+1, kv), (ku+1, kv+1), (ku, kv+1) runs counter-clockwise around
         * du x dv; flipped patches take it the other way. Triangles made degenerate by the
         * welding (at the poles) are dropped. */
        for (int ku = 0; ku < L; ku++) {
            for (int kv = 0; kv < L; kv++) {
                uint32_t a = grid[ku * (L + 1) + kv], b = grid[(ku + 1) * (L + 1) + kv],
                         c = grid[(ku + 1) * (L + 1) + kv + 1], d = grid[ku * (L + 1) + kv + 1];
                uint32_t t[2][3] = {{a, b, c}, {a, c, d}};
                for (int k = 0; k < 2; k++) {
                    uint32_t t0 = t[k][0], t1 = t[k][1], t2 = t[k][2];
                    if (t0 == t1 || t1 == t2 || t0 == t2)
                        continue;
                    if (sgn < 0.0) {
                        uint32_t tmp = t1;
                        t1 = t2;
                        t2 = tmp;
                    }
                    m->idx[3 * nt] = t0;
                    m->idx[3 * nt + 1] = t1;
                    m->idx[3 * nt + 2] = t2;
                    nt++;
                }
            }
        }
    }
    m->ntris = nt;
    free(w.slot);
    free(grid);
    sc_mesh_cylindrical_uv(m);
    snprintf(m->name, sizeof m->name, "teapot");
    return 0;
}
