/* mesh.h - triangle meshes of the scene layer: built-in meshes (the Utah teapot, a torus, a UV
 * sphere, a skinned cylinder for vertex blending) and Wavefront OBJ files (tinyobjloader).
 *
 * Conventions (every mesh)
 *  - Object space is right-handed with y up.
 *  - Triangles are wound counter-clockwise when seen from outside (front faces): for a
 *    triangle (a, b, c) the geometric normal (b - a) x (c - a) points to the same side as the
 *    vertex normals. Zero-area triangles may occur only where noted (OBJ files may have them).
 *  - Normals are unit length and finite; they are analytic where the surface has them.
 *  - Every array is allocated with 64-byte alignment (posix_memalign, size rounded up to a
 *    multiple of 64) and freed by sc_mesh_free. Meshes are capped at SC_MESH_MAX_VERTS vertices
 *    (counts are checked for overflow before anything is allocated).
 *  - Functions return 0 on success, or -1 with a message in err (always NUL-terminated and
 *    truncated to errlen; err may be NULL or errlen 0) and *m all zeros. *m is overwritten, not
 *    freed: free a previous mesh first.
 *  - Parameter validation: sizes must be finite and > 0; segments 3..4096; rings 2..4096
 *    (torus: 3..4096, a tube needs three sides); teapot level 1..64; cylinder bones 2..4.
 *
 * Teapot (sc_mesh_teapot, teapot.c): Newell's 32 bicubic Bezier patches over 306 control points
 *  (rim, body, lid, knob, handle, spout and the 4 bottom patches), each patch cut into
 *  level x level quads. The data's z-up frame is rotated to y up: (x, y, z) -> (x, z, -y), so
 *  the teapot stands on y = 0 with its opening up, the spout towards +x, the handle towards -x.
 *  Bounding box: x in [-3, 3.43408], y in [0, 3.15], z in [-2, 2]. All bounds are attained
 *  at patch corners, exactly, except x's maximum: the spout's lip reaches 3.43408 between
 *  samples, so at level L the largest x is a little smaller (3.300 at L = 1, 3.42813 at
 *  L = 2 and 4, 3.43315 at L = 8, 3.43406 at L = 32).
 *  Normals are analytic: dP/du x dP/dv, normalized and oriented outward. At the two poles
 *  (the knob's top and the bottom centre) one parameter derivative vanishes along a whole patch
 *  edge; there the normal is the limit of the cross product, computed with the mixed second
 *  derivative (dP/dv ~ u d2P/dudv near u = 0), which gives exactly (0, +1, 0) on top and
 *  (0, -1, 0) at the bottom. Vertices shared by adjacent patches are welded when their
 *  positions are equal (the evaluation is arranged to be bit-identical along shared edges)
 *  and their normals agree to within 1e-6 (1 - dot; the first patch's normal is kept); every
 *  seam of the data is tangent continuous, so the only unwelded coincident vertex is where the
 *  handle's lower end touches the body. Welding collapses each pole to one vertex and drops
 *  the triangles that become degenerate there, so the teapot has no zero-area triangles.
 *  Counts: 32 L^2 + 4 L + 2 vertices and 64 L^2 - 8 L triangles (body + rim + bottom
 *  16 L^2 + 1 vertices, lid + knob 8 L^2 + 1, handle and spout 4 L^2 + 2 L each).
 *  The teapot is not closed (as in the original data): the lid's edge and the rim's inner edge
 *  leave a gap, the handle and the spout end inside the body.
 *  Coarse levels: at level 1 the handle and the spout degenerate into flat sheets in z = 0 and
 *  each rim patch into one flat quad, so 20 of the 56 triangles face against their vertex
 *  normals (the rim's 4, the handle's 8, the spout's 8); at level 2, 2 triangles at the
 *  spout's lip do. From level 4 on, every triangle's winding agrees with its normals.
 *
 * Torus (sc_mesh_torus): around the y axis, centre circle of radius major in the plane y = 0,
 *  tube of radius minor, 0 < minor < major (a larger tube would self-intersect: rejected).
 *  segments around y, rings around the tube. segments * rings vertices,
 *  2 * segments * rings triangles.
 *
 * Sphere (sc_mesh_sphere): UV sphere centred on the origin, poles at (0, +-radius, 0), one vertex
 *  per pole; segments around y, rings latitude bands. segments * (rings - 1) + 2 vertices,
 *  2 * segments * (rings - 1) triangles.
 *
 * Cylinder (sc_mesh_cylinder_skinned): along +y from y = 0 to y = height, segments around y,
 *  rings bands along the axis, with both caps (flat discs, their own vertices with normals
 *  (0, -+1, 0) and a centre vertex). (rings + 3) * segments + 2 vertices,
 *  2 * segments * (rings + 1) triangles. Bones b = 0..bones-1 are centred at
 *  y_b = height * (b + 0.5) / bones (sc_mesh_cylinder_bone_y). A vertex at height y is owned
 *  entirely by bone 0 below y_0 and by the last bone above y_last; between y_b and y_b+1 the
 *  weights are w_b = 1 - s, w_b+1 = s with s = smoothstep((y - y_b) / (y_b+1 - y_b)), so at
 *  most two weights are nonzero. The first bones - 1 weights are stored (nweights =
 *  bones - 1); they are rounded so that 1 - (sum of the stored weights in float) is exactly
 *  the last bone's weight (0 when it has none), never negative.
 *
 * OBJ (sc_mesh_load_obj, obj.cc): see the function.
 *
 * Texture coordinates (u, v) of every vertex, for D3D PASSTHRU (scene files' passthru_source
 * "uv"): the sphere and the torus their parametrization, u = theta / 2 pi around y (theta = 0
 * at +x, growing towards -z: the segment index / segments), v on the sphere 1 at the north pole
 * to 0 at the south pole (1 - ring / rings), on the torus the tube angle (ring / rings); the
 * cylinder's side u as the sphere's and v = y / height, its caps the disc mapped onto
 * [0,1]^2 (u = 0.5 + x / 2 radius, v = 0.5 - z / 2 radius); the teapot and OBJ meshes (whose
 * file texture coordinates are ignored) the cylindrical projection about the y axis, u as the
 * sphere's from atan2(-z, x), v = (y - ymin) / (ymax - ymin) over the mesh (0 when flat). No
 * vertex is duplicated for them: where u wraps from near 1 back to 0 (the column of
 * triangles next to theta = 0, at +x) a triangle interpolates back across the whole texture
 * (a seam; the bundled scenes turn it away from the camera).
 */
#ifndef SC_MESH_H
#define SC_MESH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SC_MESH_MAX_VERTS (16u * 1024u * 1024u)       /* 16M vertices per mesh */
#define SC_MESH_MAX_OBJ_BYTES (256u * 1024u * 1024u)  /* OBJ files larger than this are refused */
#define SC_MESH_MAX_SEGMENTS 4096
#define SC_MESH_MAX_RINGS 4096
#define SC_MESH_MAX_LEVEL 64

typedef struct sc_mesh {
    uint32_t nverts, ntris;
    float *x, *y, *z;     /* object-space positions, structure of arrays */
    float *nx, *ny, *nz;  /* unit normals (analytic where the surface has them) */
    float *u, *v;         /* texture coordinates (above), each in [0, 1] */
    uint32_t nweights;    /* 0, or the number of stored blend weights (bones - 1), 1..3 */
    float *w[3];          /* D3D vertex blending: w[i][v] = weight of bone i for vertex v; the last
                             bone gets 1 - sum (D3D's implied last weight). NULL when unused. */
    uint32_t *idx;        /* 3 * ntris vertex indices */
    char name[64];
} sc_mesh;

/* level 1..64: each patch cut into level x level quads. */
int sc_mesh_teapot(sc_mesh *m, int level, char *err, size_t errlen);
int sc_mesh_torus(sc_mesh *m, float major, float minor, int segments, int rings, char *err,
                  size_t errlen);
int sc_mesh_sphere(sc_mesh *m, float radius, int segments, int rings, char *err, size_t errlen);
/* bones 2..4 */
int sc_mesh_cylinder_skinned(sc_mesh *m, float radius, float height, int segments, int rings,
                             int bones, char *err, size_t errlen);

/* Wavefront OBJ through tinyobjloader. Faces are triangulated (quads along the shorter
 * diagonal, larger polygons by tinyobjloader's ear clipping), all groups and objects are
 * merged into one mesh, (position, normal) index pairs are de-duplicated. The file's normals
 * are used (normalized) when every face vertex has one; otherwise every vertex gets the
 * area-weighted average of its faces' normals (position index only, the file's normals are
 * ignored). A zero-length normal (file or computed) becomes (0, 0, 1). Texture coordinates,
 * materials, lines and points are ignored. The name is the file's base name (truncated).
 * Rejected, with a message starting with the path ("path: ..." or "path:line: ..."), including
 * tinyobjloader's own error or warning text when it gave one: a file that cannot be opened or
 * is not a regular file, larger than SC_MESH_MAX_OBJ_BYTES (checked before parsing), with a
 * malformed or non-finite number in a v/vn/vt line, a v line with fewer than 3 coordinates,
 * a face with fewer than 3 vertices, a zero, malformed or out-of-range index (v, vt or vn), no
 * faces, or more than SC_MESH_MAX_VERTS vertices. No C++ exception escapes. */
int sc_mesh_load_obj(sc_mesh *m, const char *path, char *err, size_t errlen);

/* Frees every array; safe on a zeroed mesh and twice; leaves *m zeroed. */
void sc_mesh_free(sc_mesh *m);

/* Bone b's rest-pose centre along the cylinder's axis (for animating bones): y of bone b,
 * height * (b + 0.5) / bones. NaN for bones outside 2..4 or b outside 0..bones-1. */
float sc_mesh_cylinder_bone_y(float height, int bones, int b);

/* --- helpers shared by the mesh sources ---------------------------------------------------- */

/* Zeroes *m, checks nverts <= SC_MESH_MAX_VERTS, 3 * ntris fits in uint32_t and nweights <= 3,
 * then allocates x..nz, u, v, w[0..nweights-1] and idx (u and v zeroed, the other contents
 * uninitialized). 0, or -1 with a message (prefixed by what) and *m zeroed. */
int sc_mesh_alloc(sc_mesh *m, uint64_t nverts, uint64_t ntris, uint32_t nweights,
                  const char *what, char *err, size_t errlen);

/* Area-weighted vertex normals from the triangles (sum of the unnormalized face normals
 * (b - a) x (c - a) in double, normalized); a zero sum gives (0, 0, 1). The indices must be
 * valid. 0, or -1 when the scratch memory cannot be allocated (normals untouched). */
int sc_mesh_compute_normals(sc_mesh *m);

/* The cylindrical texture coordinates of the teapot and OBJ meshes (above) from the positions. */
void sc_mesh_cylindrical_uv(sc_mesh *m);

/* snprintf into err when err != NULL and errlen > 0. */
void sc_mesh_errorf(char *err, size_t errlen, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
