/* scenefile.h - scene files (libconfig syntax): meshes, camera, objects with their texgen state
 * (device state, and one to eight texture stages with their texture-matrix operations),
 * pictures. The parser produces a description only; it builds no
 * mesh and runs nothing. The format is documented in docs/scene-format.md.
 *
 * Conventions
 *  - Every matrix is 16 floats in texgen's memory order: D3D _11.._44 with row vectors
 *    (p' = p * M, translation in _41.._43). The same 16 floats are the glLoadMatrixf array of
 *    the same map for GL (column vectors), so world matrices serve both APIs.
 *  - Composition: "apply A, then B" is A * B (row vectors).
 *  - Angles in the file are degrees. Rotations follow D3DXMatrixRotationAxis / glRotate: the
 *    right-hand-rule formula of the math books, so 90 degrees about +y takes (1,0,0) to (0,0,-1).
 *  - Limits are compile-time constants (SC_MAX_*); the loader rejects files that exceed them
 *    with "path:line: too many ..." instead of truncating.
 *
 * Errors: sc_scene_load returns 0, or -1 with "path:line: reason" in err (line of the offending
 * setting as libconfig reports it; 0 only when the file cannot be read). On failure *out is
 * all zeros. Nothing here is thread-unsafe: a loaded scene is plain data.
 */
#ifndef SC_SCENEFILE_H
#define SC_SCENEFILE_H

#include <stddef.h>
#include <stdint.h>

#include "texgen.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_MAX_MESHES 64
#define SC_MAX_OBJECTS 256
#define SC_MAX_PICTURES 32
#define SC_MAX_PANELS 16        /* per picture */
#define SC_MAX_PANEL_OBJECTS 16 /* per panel */
#define SC_MAX_TEXOPS 32        /* per texture stage */
#define SC_MAX_STAGES TG_MAX_STAGES /* texture stages per object (8) */
#define SC_MAX_ROTATIONS 8      /* rotation steps per object */
#define SC_MAX_KEYS 256         /* camera keyframes */
#define SC_NAME_MAX 64          /* names, including the terminating NUL */
#define SC_TITLE_MAX 128        /* panel titles */
#define SC_TEXT_MAX 512         /* scene description */
#define SC_PATH_MAX 1024        /* file paths */

/* Bytes of a scene file (its @include files, which libconfig reads itself, apart). */
#define SC_SCENE_FILE_MAX (16u << 20)

/* --- meshes ------------------------------------------------------------------------------- */

typedef enum sc_mesh_kind {
    SC_MESH_TEAPOT = 0,   /* the Utah teapot: level (tessellation per patch side) */
    SC_MESH_TORUS = 1,    /* major, minor radius; segments (around the ring), rings (tube) */
    SC_MESH_SPHERE = 2,   /* radius; segments (longitude), rings (latitude) */
    SC_MESH_CYLINDER = 3, /* skinned: radius, height, segments, rings, bones 2..4 */
    SC_MESH_OBJ = 4,      /* Wavefront OBJ file: path */
} sc_mesh_kind;

/* A mesh as the scene describes it (src/scene/mesh.h builds it). Parameters of other kinds are
 * zero. Ranges follow mesh.h. */
typedef struct sc_mesh_desc {
    char name[SC_NAME_MAX];
    sc_mesh_kind kind;
    uint32_t line;          /* line of the mesh's group in the scene file */
    uint32_t level;         /* teapot: 1..64 (default 8) */
    float major;            /* torus: major radius > 0 (default 1) */
    float minor;            /* torus: tube radius, 0 < minor < major (default 0.4) */
    float radius;           /* sphere (default 1), cylinder (default 0.3): > 0 */
    float height;           /* cylinder: > 0 (default 2) */
    uint32_t segments;      /* torus, sphere, cylinder: 3..4096 (default 48, 48, 32) */
    uint32_t rings;         /* torus: 3..4096; sphere, cylinder: 2..4096 (default 24, 24, 16) */
    uint32_t bones;         /* cylinder: 2..4 (default 3) */
    char path[SC_PATH_MAX]; /* obj: resolved against the scene file's directory */
} sc_mesh_desc;

/* --- camera ------------------------------------------------------------------------------- */

typedef enum sc_camera_path {
    SC_CAMERA_ORBIT = 0,
    SC_CAMERA_KEYS = 1,
} sc_camera_path;

typedef struct sc_camera_key {
    uint32_t frame;
    float eye[3], target[3], up[3];
    uint32_t line;
} sc_camera_key;

typedef struct sc_camera {
    uint32_t frames; /* 1..100000; frames are numbered 0..frames-1 */
    sc_camera_path path;
    /* orbit: at frame f, with t = f / (frames - 1) (0 when frames == 1),
     * az = azimuth_start + (azimuth_end - azimuth_start) t,
     * el = elevation + (elevation_end - elevation) t,
     * eye = target + radius * (cos el sin az, sin el, -cos el cos az); azimuth 0 and
     * elevation 0 put the eye on -z looking along +z. */
    float target[3];
    float radius;
    float elevation, elevation_end; /* degrees, -89..89 */
    float azimuth_start, azimuth_end;
    float up[3];
    /* keys: linearly interpolated eye, target and up, clamped before the first and after the
     * last key; frames strictly increasing. */
    sc_camera_key keys[SC_MAX_KEYS];
    uint32_t nkeys;
    float fov_y;       /* degrees, 1..179 */
    float znear, zfar; /* 0 < znear < zfar */
} sc_camera;

/* --- texture-matrix operations ------------------------------------------------------------ */

typedef enum sc_texop_kind {
    SC_TEXOP_IDENTITY = 0,
    SC_TEXOP_ARTICLE = 1, /* tg_article_texture_matrix(local_to_eye, bias42) */
    SC_TEXOP_TRIM = 2,    /* scale (u,v) about (0.5, 0.5) by factor in (0, 1] */
    SC_TEXOP_TILE = 3,    /* map [0,1]^2 into tile `index` of a cols x rows atlas */
    SC_TEXOP_ELLIPSE = 4, /* scale (u,v) about (0.5, 0.5) by (sx, sy) */
    SC_TEXOP_MATRIX = 5,  /* 16 floats as given */
    SC_TEXOP_SCROLL = 6,  /* translate (u,v) by (du f, dv f) at frame f, each taken mod 1 */
} sc_texop_kind;

typedef struct sc_texop {
    sc_texop_kind kind;
    uint32_t line;
    union {
        struct {
            float factor;
        } trim;
        struct {
            uint32_t cols, rows, index; /* index = row * cols + col, row 0 at v = 0 */
        } tile;
        struct {
            float sx, sy;
        } ellipse;
        struct {
            float m[16];
        } matrix;
        struct {
            float du, dv; /* per frame, -1..1 */
        } scroll;
        struct {
            int world_view;         /* 1: local_to_eye is the object's World*View at the frame,
                                       supplied by the caller (sc_object_texmat's wv) */
            float local_to_eye[16]; /* used when world_view == 0 */
            float bias42;           /* +0.5 reproduces the SDK loop; the article prints -0.5 */
        } article;
    };
} sc_texop;

/* --- objects ------------------------------------------------------------------------------ */

typedef struct sc_rotation {
    int euler;  /* 0: axis-angle (v = axis xyz, degrees); 1: euler (v = x, y, z degrees,
                   applied about x, then y, then z) */
    float v[4]; /* axis-angle: axis as given (non-zero; normalized when used) */
} sc_rotation;

typedef enum sc_placement {
    SC_PLACEMENT_SYSTEM = 0,         /* cached system memory */
    SC_PLACEMENT_WRITE_COMBINED = 1, /* AGP / write-combined: written with streaming stores */
    SC_PLACEMENT_VIDEO = 2,          /* video memory: the legacy loop reads normals back from
                                        uncached memory */
} sc_placement;

typedef enum sc_geometry {
    SC_GEOMETRY_STATIC = 0,
    SC_GEOMETRY_DYNAMIC = 1,
} sc_geometry;

typedef enum sc_passthru_source {
    SC_PASSTHRU_UV = 0,     /* the mesh's 2-component texcoords (sc_mesh u, v): padded
                               (u, v, 1, 0) */
    SC_PASSTHRU_NORMAL = 1, /* the object-space normal copied into a 3-component texcoord,
                               padded (nx, ny, nz, 1): the article's texture-matrix trick */
} sc_passthru_source;

/* The image a texture stage samples in pictures (pictures.c). */
typedef enum sc_image_kind {
    SC_IMAGE_ENVMAP = 0,  /* the procedural sphere map (envmap.h), clamped at its edges */
    SC_IMAGE_CHECKER = 1, /* a checkerboard of 8 x 8 squares over [0,1]^2, repeated (WRAP) */
} sc_image_kind;

/* One texture stage (D3D) / texture unit (GL) of an object: stage k writes output set k. D3D
 * stage k reads input texcoord set k (texcoord_index = tci | k), which the runner fills with
 * the stage's passthru source; GL units read no input texcoords (a coordinate without texgen
 * is (0, 0, 0, 1)). An object written without `stages` has one, stage 0, from its d3d / gl
 * group and its `texture` list. */
typedef struct sc_stage {
    uint32_t line; /* the stage's group in `stages`; the object's line without `stages` */

    /* D3D */
    uint32_t tci;                /* TG_TCI_* (the high word of D3DTSS_TEXCOORDINDEX) */
    uint32_t ttff;               /* TG_TTFF_DISABLE or TG_TTFF_COUNTn, | TG_TTFF_PROJECTED */
    sc_passthru_source passthru; /* tci passthru only */

    /* GL */
    uint32_t gl_texgen[4]; /* TG_GL_* for s, t, r, q */
    float plane[4][4];     /* per coordinate: the eye plane (eye_linear, in eye space) or the
                              object plane (object_linear); GL initial values by default */

    /* both */
    sc_texop texops[SC_MAX_TEXOPS]; /* the texture matrix, composed in order */
    uint32_t ntexops;
    uint32_t texture_line; /* line of the `texture` setting (0 if absent) */
    sc_image_kind image;   /* what the stage samples in pictures */

    /* Where the homogeneous 1 of the vector entering the texture matrix sits, derived from the
     * state: 2 for (u, v, 1, 0) (D3D 2D texcoords: PASSTHRU of mesh UVs, SPHEREMAP with the
     * lh_mirror policy), 3 for (.., .., .., 1) (everything else, GL included). The 2D
     * operations put their translation in that row (_31/_32 or _41/_42). */
    uint32_t texmat_one_row;
} sc_stage;

/* The device state of one object, as TG_* values (copy into a tg_state with sc_object_state;
 * the texture stages are sc_object.stage). */
typedef struct sc_texgen {
    tg_api api;

    /* D3D */
    int local_viewer;      /* default 1 */
    int normalize_normals; /* default 0 */
    uint32_t vertex_blend; /* TG_VBLEND_* (0..3 weights; blend + 1 bone matrices) */
    float bend_amplitude;  /* degrees: the top bone's angle is amplitude * sin(2 pi f / period) */
    uint32_t bend_period;  /* frames, >= 1 (0 when there is no bend) */

    /* GL */
    int gl_normalize;      /* GL_NORMALIZE */
    int gl_rescale_normal; /* GL_RESCALE_NORMAL */

    /* both */
    tg_spheremap_policy spheremap;
    tg_nonlocal_policy nonlocal;
    tg_count1_policy count1;
    tg_blend_normal_policy blend_normal;
    tg_singular_policy singular;
    tg_position_policy position;
    tg_projected_policy projected;
    tg_tier tier;
} sc_texgen;

typedef struct sc_object {
    char name[SC_NAME_MAX];
    uint32_t line; /* line of the object's group */
    uint32_t mesh; /* index into sc_scene.meshes */

    /* world(f) = Scale * R[0] * ... * R[nrot-1] * Spin(f) * Translate (row vectors) */
    float scale[3];
    sc_rotation rot[SC_MAX_ROTATIONS];
    uint32_t nrot;
    float translate[3];
    int spin;           /* 1 if spinning */
    float spin_axis[3]; /* as given (non-zero) */
    float spin_degrees; /* per frame */

    sc_texgen tg;
    sc_stage stage[SC_MAX_STAGES]; /* stages 0 .. nstages-1 */
    uint32_t nstages;              /* 1..SC_MAX_STAGES */
    int has_stages;                /* 1: written with a `stages` list */

    sc_placement placement;
    sc_geometry geometry;
    int hidden; /* 1: not drawn in the main view (pictures may still name it) */
} sc_object;

/* --- pictures ----------------------------------------------------------------------------- */

typedef struct sc_panel {
    char title[SC_TITLE_MAX];
    uint32_t objects[SC_MAX_PANEL_OBJECTS]; /* indices into sc_scene.objects */
    uint32_t nobjects;
    int has_diff;
    uint32_t diff[2]; /* objects A and B (same mesh): triangles whose texcoords differ */
    int has_outline;
    uint32_t outline[2]; /* objects A (one of the panel's objects) and B (same mesh): A's
                            triangles whose texcoords differ from B's are outlined */
    uint32_t line;
} sc_panel;

/* How a picture's frame is chosen. */
typedef enum sc_frame_pick {
    SC_FRAME_FIXED = 0,             /* `frame = N` (or the default 0) */
    SC_FRAME_LARGEST_DIFFERENCE = 1 /* `frame = "largest_difference"`: the frame of the run
                                       whose evaluated pair (sc_picture_pair) shows the most
                                       pixels of differing triangles */
} sc_frame_pick;

/* How a picture's panels are framed (pictures.c). */
typedef enum sc_framing {
    SC_FRAMING_PANEL = 0,   /* each panel zoomed onto its drawn objects' projected bounds */
    SC_FRAMING_PICTURE = 1, /* one zoom for every panel: the bounds of all panels' objects */
    SC_FRAMING_CAMERA = 2   /* the scene camera's projection as it is */
} sc_framing;

#define SC_PANEL_DEFAULT_H 512 /* a panel's side when the picture's size is not given */

typedef struct sc_picture {
    char name[SC_NAME_MAX]; /* [A-Za-z0-9_-]+, the PNG's file name without .png */
    uint32_t frame;         /* 0..frames-1 (SC_FRAME_FIXED); 0 for largest_difference */
    sc_frame_pick pick;
    sc_framing framing;
    uint32_t width, height; /* 16..8192; default 512 per panel wide, and 512 px panels plus
                               the picture's title row, legend strip and caption (sc_picture_
                               layout) high */
    char caption[SC_TEXT_MAX]; /* the user's line(s) under the panels: what to look for */
    sc_panel panels[SC_MAX_PANELS];
    uint32_t npanels; /* 1..SC_MAX_PANELS */
    uint32_t line;
} sc_picture;

/* The pair of objects whose difference a picture measures (frame = "largest_difference") and
 * the panel where it is measured: the first panel with an `outline` (its outline pair), else
 * the first panel with a `diff` (its diff pair). Returns that panel's index, or -1 if the
 * picture has neither; pair (may be NULL) gets the two objects. */
int sc_picture_pair(const sc_picture *p, uint32_t pair[2]);

/* --- scene -------------------------------------------------------------------------------- */

typedef struct sc_scene {
    char path[SC_PATH_MAX]; /* as given to sc_scene_load */
    char dir[SC_PATH_MAX];  /* its directory ("." if none) */
    char name[SC_NAME_MAX]; /* default: the file name without directory and extension */
    char description[SC_TEXT_MAX];
    tg_tier tier;         /* default tier of the objects (default exact) */
    uint32_t envmap_size; /* sphere-map image side in pixels, 8..8192 (default 256) */
    sc_camera camera;
    sc_mesh_desc *meshes; /* heap arrays of exactly n elements (limits SC_MAX_*) */
    uint32_t nmeshes;
    sc_object *objects;
    uint32_t nobjects;
    sc_picture *pictures;
    uint32_t npictures;
} sc_scene;

/* Load and check a scene file. 0 on success; -1 with "path:line: reason" in err (truncated to
 * errlen; err may be NULL) and *out all zeros. *out must not hold a loaded scene. */
int sc_scene_load(const char *path, sc_scene *out, char *err, size_t errlen);
/* Free a loaded scene and zero it. Safe on a zeroed scene and on NULL. */
void sc_scene_free(sc_scene *s);

/* Camera at a frame (clamped to 0..frames-1): eye, target, up. */
void sc_scene_camera(const sc_scene *s, uint32_t frame, float eye[3], float target[3], float up[3]);
/* An object's world matrix at a frame, row-vector convention (p' = p * M), _11.._44. */
void sc_scene_world(const sc_scene *s, const sc_object *o, uint32_t frame, float m[16]);
/* Object-space bone matrices at a frame (blend + 1 of them, the rest identity). The cylinder
 * (mesh.h: along +y from 0 to height, bone b centred at height (b + 0.5) / bones) has joint j
 * (1..bones-1) at y = height j / bones on its axis; at frame f every joint turns by
 * bend(f) / (bones - 1) degrees about the z axis, bend(f) = amplitude sin(2 pi f / period), so
 * the top bone turns by bend(f) in all. Bone k = J_k * J_(k-1) * ... * J_1 (bone 0 the
 * identity), J_j the rotation about joint j. tg_state.world[k] = m[k] * world;
 * sc_scene_blend_worlds gives those products. */
void sc_scene_bones(const sc_scene *s, const sc_object *o, uint32_t frame, float m[4][16]);
void sc_scene_blend_worlds(const sc_scene *s, const sc_object *o, uint32_t frame, float m[4][16]);

/* Compose texture operations in order into one matrix, the 2D operations (trim, tile, ellipse,
 * scroll) taking their translation from row 3 (_41, _42: the vector (u, v, 0, 1) or any with
 * w = 1). Article operations with world_view use the identity here; scroll operations are at
 * frame 0 (the identity). */
void sc_texmat_compose(const sc_texop *ops, uint32_t n, float m[16]);
/* The same with the homogeneous row chosen (one_row: 2 for _31/_32, 3 for _41/_42) and wv
 * (may be NULL: identity) substituted for article operations with world_view (frame 0). */
void sc_texmat_compose_ex(const sc_texop *ops, uint32_t n, uint32_t one_row, const float *wv,
                          float m[16]);
/* ... and at a frame: a scroll operation translates by (fmod(du f, 1), fmod(dv f, 1)),
 * computed in double. */
void sc_texmat_compose_at(const sc_texop *ops, uint32_t n, uint32_t one_row, const float *wv,
                          uint32_t frame, float m[16]);
/* Stage k's texture matrix at a frame: sc_texmat_compose_at with its texmat_one_row; wv = the
 * object's World*View at the frame (D3D memory order), or NULL. */
void sc_stage_texmat(const sc_object *o, uint32_t k, const float *wv, uint32_t frame,
                     float m[16]);
/* Stage 0's texture matrix at frame 0 (sc_stage_texmat(o, 0, wv, 0, m)). */
void sc_object_texmat(const sc_object *o, const float *wv, float m[16]);
/* A tg_state for an object at a frame: tg_state_init_d3d/gl, then every device field, policy
 * and tier of o->tg, stage_count = o->nstages and each stage's fields: D3D texcoord_index =
 * tci | k (stage k reads set k), ttff; GL modes and planes; texture = sc_stage_texmat(o, k,
 * wv, frame). World, view and modelview are left identity (the runner fills them per frame).
 * sc_object_state is the same at frame 0. */
void sc_object_state_at(const sc_object *o, const float *wv, uint32_t frame, tg_state *st);
void sc_object_state(const sc_object *o, const float *wv, tg_state *st);

/* The height in pixels of what a picture of that width draws besides its panels: the title
 * row, the legend strip and the caption lines (pictures.c, sc_picture_layout). A picture
 * without `size` is SC_PANEL_DEFAULT_H plus this high. */
uint32_t sc_picture_chrome_height(const sc_scene *s, const sc_picture *p, uint32_t width);

/* Index of the object or mesh called name, or -1. */
int sc_scene_find_object(const sc_scene *s, const char *name);
int sc_scene_find_mesh(const sc_scene *s, const char *name);

/* Names of enum values as written in scene files ("legacy_sdk_spheremap", "eye_linear", ...);
 * "?" for unknown values. */
const char *sc_tci_name(uint32_t tci);
const char *sc_gl_mode_name(uint32_t mode);
const char *sc_mesh_kind_name(sc_mesh_kind k);
const char *sc_texop_name(sc_texop_kind k);
const char *sc_image_name(sc_image_kind k);

#ifdef __cplusplus
}
#endif

#endif
