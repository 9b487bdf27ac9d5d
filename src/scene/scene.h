/* scene.h - planning, simulating and drawing a loaded scene (scenefile.h): what `texgen plan`
 * and `texgen run` do.
 *
 * Planning (planner.c): for each object, the tg_state of the fixed-function pipeline at a
 * frame (world, view or modelview, bones, texture matrix), the minimal texgen plan for it
 * (tg_plan_create, with tg_plan_explain's reasons for every stage it omits), and the scene-level
 * decisions: the memory effect simulated for the object's vertex-buffer placement, and whether
 * frames whose state did not change are skipped (static geometry).
 *
 * Simulation (runner.c): the frames, each object through its plan on the chosen ISA, timed per
 * object and per phase (plan creation, texgen, memory simulation), with only the memory
 * effects the placements call for.
 *
 * Pictures (pictures.c): a picture's panels rasterized with the texture coordinates of its
 * frame, sampling the procedural sphere map (envmap.c) or a checkerboard per texture stage,
 * several stages modulated, PNG through libpng.
 */
#ifndef SC_SCENE_H
#define SC_SCENE_H

#include <stdint.h>
#include <stdio.h>

#include "image.h"
#include "mesh.h"
#include "scenefile.h"
#include "texgen_tools.h"

/* The view matrix of a camera in an API's convention: D3D a left-handed look-at (row vectors,
 * _11.._44, as D3DXMatrixLookAtLH), GL gluLookAt in glLoadMatrixf order. Computed in double. */
void sc_view_matrix(tg_api api, const float eye[3], const float target[3], const float up[3],
                    float view[16]);

/* c = a * b in texgen's convention (row vectors, apply a first), in double, rounded once. */
void sc_mat_mul(const float a[16], const float b[16], float c[16]);

/* The complete tg_state of object o at a frame: sc_object_state_at's texgen fields (every
 * texture stage, each texture matrix at the frame, with the frame's World*View where an
 * `article` operation asks for it), world (or the blended bone worlds) and view for D3D, the
 * modelview for GL. */
void sc_frame_state(const sc_scene *s, const sc_object *o, uint32_t frame, tg_state *st);

/* Output components stage k of an object writes (2 for sphere maps and the SDK mappings, the
 * TTFF count for D3D texture transforms, 4 for GL). sc_out_count: stage 0's. */
uint32_t sc_stage_out_count(const sc_object *o, uint32_t k);
uint32_t sc_out_count(const sc_object *o);

/* The input streams of object o on mesh m (what the runner passes to tg_run_soa): position,
 * normal, the blend weights the mesh has, and for each D3D stage k with tci passthru the
 * texcoord set k of its passthru source (the mesh's (u, v), 2 floats; or the object-space
 * normal, 3 floats); the other sets absent. GL objects get no texcoord set. */
void sc_object_inputs(const sc_object *o, const sc_mesh *m, tg_soa_in *in);

/* One object's plan and the reasons for it. */
typedef struct sc_objplan {
    char stages[1024];  /* tg_plan_describe of the whole plan */
    char why[4096];     /* every reason line, as sc_plan_print prints them, in order:
                           tg_plan_explain's, then the scene-level decisions */
    uint32_t out_count; /* sc_out_count (stage 0) */
    uint32_t out_flags; /* TG_OUT_WRITE_COMBINED for write-combined and video placements */
    int readback;       /* video placement read by the legacy loop: simulate the read-back */
    int skip_unchanged; /* static geometry: a frame with an unchanged state is not rerun */
    /* per texture stage (nstages = the object's) */
    uint32_t nstages;
    char shared[256]; /* several stages: the camera-space stages run once for all of them
                         (tg_plan_describe's "shared:" part, "none" if none); "" for one */
    struct {
        char stages[512];    /* the stage's own stages, ending with store (the whole plan's
                                for an object of one stage) */
        char why[2048];      /* the stage's reasons (tg_plan_explain of the stage alone) */
        uint32_t out_count;  /* sc_stage_out_count */
    } stage[SC_MAX_STAGES];
    char common[2048]; /* several stages: the reasons of no single stage (the rest of
                          tg_plan_explain), then the scene-level decisions; one stage: the
                          scene-level decisions */
} sc_objplan;

/* Plan every object of s at frame (plans: s->nobjects entries). 0, or -1 with a message. */
int sc_plan_scene(const sc_scene *s, uint32_t frame, sc_objplan *plans, char *err, size_t errlen);
/* Print the plans: each object's stages and, indented, why each omitted stage is omitted. An
 * object of several texture stages prints the shared camera-space stages once ("shared: "),
 * then each stage's own with its reasons, then the reasons common to all ("every stage:"). */
void sc_plan_print(FILE *f, const sc_scene *s, const sc_objplan *plans);

/* --- simulation (runner.c) ------------------------------------------------------------------ */

typedef struct sc_objstats {
    double plan_ns, run_ns, mem_ns; /* totals over the frames */
    uint64_t runs, skipped;         /* frames run, frames skipped (state unchanged) */
    uint64_t vertices;              /* vertices run */
} sc_objstats;

typedef struct sc_simobj {
    sc_objplan plan;
    float *out[SC_MAX_STAGES][4]; /* texgen outputs: stage k's set, one array per component
                                     (mesh vertices each); NULL past the object's stages */
    tg_state last;     /* the state of the last frame run */
    int have_last;
    sc_objstats stats;
} sc_simobj;

typedef struct sc_sim {
    const sc_scene *scene;
    sc_mesh *meshes;   /* built, one per scene mesh */
    sc_simobj *obj;    /* one per scene object */
    int isa;           /* tg_isa to force, or -1 for the active ISA */
    int tier;          /* tg_tier to force, or -1 for each object's own */
    uint32_t frame;    /* the last frame run */
} sc_sim;

/* Build the meshes and the output buffers (zeroed: what a fresh vertex buffer holds). 0; -2 when
 * a mesh cannot be built (a bad OBJ file: the user's input); -1 for other failures. */
int sc_sim_init(sc_sim *sim, const sc_scene *s, int isa, int tier, char *err, size_t errlen);
/* The outputs of a simulated object for tg_run_soa: one per stage, stage k's arrays with its
 * out_count and the placement's flags. */
void sc_simobj_outputs(const sc_simobj *so, tg_soa_out out[SC_MAX_STAGES]);
/* Run every object for one frame. frame_ns (may be NULL) gets the frame's time. 0 or -1. */
int sc_sim_frame(sc_sim *sim, uint32_t frame, double *frame_ns, char *err, size_t errlen);
void sc_sim_free(sc_sim *sim);

/* The layout of a picture width x height (sc_picture_layout): panels side by side below a
 * title row, then a legend strip, then caption lines.
 *  - panel width pw = width / npanels (panel k spans x in [k pw, (k + 1) pw)); text scale 2
 *    (10x14-pixel glyphs) when pw >= 384, else 1 (5x7); the title row is 10 scale + 8 high;
 *  - the strip, 58 scale high, when a panel draws objects (the environment's legend, under the
 *    longest run of panels without a diff: a thumbnail of the sphere map and what its colours
 *    are) or a diff (the heat scale under each diff panel);
 *  - the caption (caption_text): the scene's caption, "Outlined in yellow in panel N: ..." per
 *    outline panel, how a largest_difference frame was picked, the D3D SPHEREMAP note when
 *    a panel draws such an object, and how several texture stages combine when a panel draws
 *    an object of several, word-wrapped to the picture's width at the text scale,
 *    10 scale a line plus 8 scale;
 *  - ph = height - title row - strip - caption; when that leaves the panels fewer than 64 rows
 *    the caption is left out, then the strip. */
typedef struct sc_layout {
    int scale;                  /* text scale, 1 or 2 */
    int title_h;                /* panels start at y = title_h */
    int pw, ph;                 /* one panel */
    int strip_y, strip_h;       /* strip_h 0: no strip */
    int env_x, env_w;           /* the environment legend's part of the strip (env_w 0: none) */
    int caption_y, caption_h;   /* caption_h 0: no caption */
    int caption_lines;
} sc_layout;
/* 0, or -1 when the panels would be under 8 pixels (the layout is still filled in). */
int sc_picture_layout(const sc_scene *s, const sc_picture *pic, int width, int height,
                      sc_layout *L);

/* Panels are framed (scenefile.h, sc_framing): the drawn objects' projected bounds (every
 * vertex in front of the near plane, in the scene camera's normalized device coordinates)
 * are scaled about their centre, which moves to the panel's centre, until the larger of their
 * width and height (relative to the panel's) is SC_FIT of the panel's. The camera's position
 * and direction stay; the image plane is zoomed and shifted (an off-axis frustum). */
#define SC_FIT 0.85
/* The panels' background and the outline colour. */
#define SC_PANEL_BG_R 40
#define SC_PANEL_BG_G 40
#define SC_PANEL_BG_B 48
#define SC_OUTLINE_R 255
#define SC_OUTLINE_G 255
#define SC_OUTLINE_B 0

/* How a largest_difference picture's frame was picked: over frames first..last, pixels at the
 * frame drawn (sc_picture_score). */
typedef struct sc_pick_info {
    uint32_t first, last;
    uint64_t pixels;
} sc_pick_info;

/* Draw a picture from the simulation's current outputs (the caller has run its frame), laid out
 * by sc_picture_layout, each panel framed (SC_FIT).
 * A diff panel draws the first object's triangles grey (SC_DIFF_SAME_GREY) where the two
 * objects' texture coordinates as sampled (t up, after any projective divide) have the same
 * bits at all three vertices, and elsewhere in sc_heat_color of the largest distance at the
 * vertices between the two, times the size in texels of the texture the first object samples
 * (the sphere map, or its atlas); its title adds "N of M triangles".
 * An outline panel (`outline = [a, b]`) draws its objects, then, in SC_OUTLINE_*, every pixel
 * where a's triangles that differ from b's (as in a diff) are visible and that has, within
 * `scale` pixels, a pixel where they are not: the boundary of the visible differing region, on
 * the differing triangles only.
 * D3D SPHEREMAP objects sample the sphere map flipped vertically (the caption says why).
 * Each texture stage of an object samples its image (sc_stage.image: the sphere map, or the
 * checkerboard, repeated) at its own output set, and the stages combine as D3DTOP_MODULATE:
 * stage 0's texel times each further stage's / 255, per channel (raster.h); diff and outline
 * panels compare every stage both objects have.
 * sc_render_picture_ex: pick (may be NULL) goes into a largest_difference picture's caption. */
int sc_render_picture(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                      sc_image *out, char *err, size_t errlen);
int sc_render_picture_ex(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                         const sc_pick_info *pick, sc_image *out, char *err, size_t errlen);

/* The measure of frame = "largest_difference": in the panel of sc_picture_pair, drawn as the
 * picture draws it (its framing, every object of the panel, depth test, back faces culled),
 * the number of pixels where the pair's first object shows a triangle whose texture
 * coordinates differ from the second object's (different bits at any of its vertices, as the
 * diff panels count them). 0, or -1 with a message. */
int sc_picture_score(const sc_sim *sim, const sc_picture *pic, const sc_image *env,
                     uint64_t *pixels, char *err, size_t errlen);

/* A run's pictures, one sc_shot per scene picture (zeroed to start). After each frame of a run
 * over frames 0..nframes-1, in order, sc_shots_frame draws the pictures of that frame
 * (sim->frame) and, for largest_difference pictures, measures the frame (sc_picture_score) and
 * draws it when it beats the best so far (ties keep the earlier frame). After the run,
 * sc_shots_finish marks the pictures whose frame was not run SC_SHOT_SKIPPED (their frame is
 * sc_picture.frame). */
typedef enum sc_shot_state { SC_SHOT_PENDING = 0, SC_SHOT_DRAWN, SC_SHOT_SKIPPED } sc_shot_state;
typedef struct sc_shot {
    sc_shot_state state;
    uint32_t frame;  /* drawn: the frame shown */
    uint64_t pixels; /* largest_difference: sc_picture_score at that frame */
    sc_image img;    /* drawn: the picture */
} sc_shot;
int sc_shots_frame(sc_shot *shots, const sc_sim *sim, const sc_image *env, uint32_t nframes,
                   char *err, size_t errlen);
void sc_shots_finish(sc_shot *shots, const sc_scene *s);
void sc_shots_free(sc_shot *shots, uint32_t n);

/* The diff panels' colour scale: black for 0 (the same bits; negative distances too), then
 * linear in the distance to violet (120, 40, 200) at 1 texel, linear in log2 to orange-red
 * (240, 80, 40) at 4 texels and to yellow (255, 240, 100) at 16 texels and beyond (and for
 * NaN); each channel rounded to the nearest integer. */
void sc_heat_color(double texels, uint8_t rgb[3]);
/* The grey (all three channels) of a diff panel's triangles whose coordinates are the same. */
#define SC_DIFF_SAME_GREY 90

#endif
