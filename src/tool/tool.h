/* tool.h - declarations shared by the files of the texgen command-line tool (src/tool). */
#ifndef TG_TOOL_H
#define TG_TOOL_H

#include <stddef.h>
#include <stdint.h>

#include "texgen_tools.h"

#if defined(__GNUC__)
#define TOOL_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define TOOL_PRINTF(f, a)
#endif

/* Exit statuses: 1 = the library or the system failed, 2 = the user's input or options are bad. */
enum { TOOL_EXIT_OK = 0, TOOL_EXIT_FAIL = 1, TOOL_EXIT_USAGE = 2 };

/* ---- messages (args.c) ---- */

/* "texgen: <message>\n" on stderr. */
void tool_error(const char *fmt, ...) TOOL_PRINTF(1, 2);
/* "texgen <cmd>: <message>" plus a pointer to --help on stderr; returns TOOL_EXIT_USAGE. */
int tool_usage_error(const char *cmd, const char *fmt, ...) TOOL_PRINTF(2, 3);

/* Copies at most 40 bytes of s[0..len) into buf for a message, non-printable bytes as \xNN and
 * "..." when cut. Returns buf. */
const char *tool_quote(const char *s, size_t len, char *buf, size_t n);
enum { TOOL_QUOTE_MAX = 4 * 40 + 4 };

/* ---- names of enum values (args.c). Tables end with a NULL name. ---- */

typedef struct tool_name {
    const char *name; /* the option spelling */
    uint32_t value;   /* the texgen.h value */
    const char *desc; /* the D3D / GL name or a short explanation */
} tool_name;

extern const tool_name tool_api_names[];
extern const tool_name tool_tci_names[];
extern const tool_name tool_ttff_names[];
extern const tool_name tool_gl_names[];
extern const tool_name tool_tier_names[];

/* 0 and *out set if `s` names an entry, else -1. */
int tool_lookup(const tool_name *t, const char *s, uint32_t *out);
/* The name of `v`, or "?" if the table has none. */
const char *tool_name_of(const tool_name *t, uint32_t v);
/* Writes "a|b|c" into buf (truncated to n). */
void tool_name_list(const tool_name *t, char *buf, size_t n);

/* ISA names for --isa (scalar|sse2|avx2|avx512, tg_isa values). */
extern const tool_name tool_isa_names[];
/* --isa's value for subcommand `cmd`: 0 and *out set, or a usage error printed and
 * TOOL_EXIT_USAGE returned. */
int tool_parse_isa(const char *cmd, const char *arg, tg_isa *out);
/* 0 if this CPU supports `isa`; else prints "texgen: --isa X: this CPU does not support X
 * (best: Y)" and returns TOOL_EXIT_FAIL. Call it before reading input or running anything. */
int tool_require_isa(tg_isa isa);
/* tg_plan_set_isa(plan, isa): 0, or TOOL_EXIT_FAIL after a message (the refusal above when the
 * library says TG_ERR_UNSUPPORTED). */
int tool_plan_force_isa(tg_plan *plan, tg_isa isa);

/* The seven policies, in texgen.h order; each is an option `--<option> <value>`. */
enum { TOOL_POLICY_COUNT = 7 };
typedef struct tool_policy {
    const char *option; /* "spheremap", "nonlocal", ... (also the --option name) */
    const tool_name *values;
    const char *what; /* one line of explanation */
    int d3d_only;     /* 1: the GL pipeline never consults it */
} tool_policy;
extern const tool_policy tool_policies[TOOL_POLICY_COUNT];
uint32_t tool_policy_get(const tg_state *st, int i);
void tool_policy_set(tg_state *st, int i, uint32_t v);

/* ---- numbers (args.c). All return 0 on success or -1 with a reason in err. ---- */

/* One float at s (strtof: decimal or hex, leading blanks skipped). *end is set past it. Rejects a
 * missing number, a value outside float range and NaN/Inf. The caller checks what follows. */
int tool_parse_float(const char *s, char **end, float *out, char *err, size_t errlen);
/* Exactly n comma-separated floats (blanks allowed around the commas), nothing else. */
int tool_parse_list(const char *s, float *out, size_t n, char *err, size_t errlen);
/* A decimal integer in [lo, hi], nothing else. */
int tool_parse_uint(const char *s, unsigned long lo, unsigned long hi, unsigned long *out,
                    char *err, size_t errlen);

/* ---- option scanning (args.c) ---- */

typedef struct tool_opt {
    const char *name; /* without the leading "--" */
    int has_arg;      /* 1: takes a value (as "--name V" or "--name=V") */
    int id;           /* the caller's code */
} tool_opt;

/* Scans argv[*i]. Returns the matched entry's index and sets *arg (NULL without a value) and
 * advances *i past the option and its value. Returns -1 (message printed, usage error) for an
 * unknown option, a missing or unexpected value, or a non-option argument. Tables end with a
 * NULL name. */
int tool_getopt(const char *cmd, const tool_opt *opts, int argc, char **argv, int *i,
                const char **arg);

/* ---- the data directory (datadir.c) ---- */

enum { TOOL_PATH_MAX = 4096 };

/* The directory holding scenes/ (the bundled scenes): the first of
 *   1. $TEXGEN_DATA_DIR, when set and not empty (then no other);
 *   2. for an uninstalled build, the source tree named by the file texgen-uninstalled beside
 *      the executable (meson writes it into the build directory; it is never installed);
 *   3. the executable's directory + the bindir-to-datadir path (../share/texgen), so that a
 *      moved or DESTDIR-staged installation finds its own data;
 *   4. the data directory as configured (PREFIX/share/texgen)
 * that holds scenes/teapot.scene. */
typedef struct tool_datadir {
    char dir[TOOL_PATH_MAX]; /* the directory, "" if none was found */
    const char *source;      /* how it was found (static text), NULL if not found */
    char looked[4 * TOOL_PATH_MAX + 256]; /* the directories searched, for a message */
} tool_datadir;

extern const char tool_default_scene_name[];  /* "scenes/teapot.scene", relative to the dir */
extern const char tool_datadir_configured[];  /* PREFIX/DATADIR/texgen */
extern const char tool_datadir_relative[];    /* from the bindir, "" when not relative */

/* 0 and *d filled, or -1 (d->looked says where it looked; with TEXGEN_DATA_DIR set, d->dir and
 * d->source are that directory even though it lacks the scene). */
int tool_data_dir(tool_datadir *d);
/* The default scene's path into path: 0; or a message on stderr ("texgen CMD: no default
 * scene: ...") and TOOL_EXIT_FAIL. With TEXGEN_DATA_DIR set, its scene's path whether or not
 * it exists: the scene loader reports a missing one as it reports any scene path. */
int tool_default_scene(const char *cmd, char *path, size_t n);

/* ---- subcommands ---- */

int tool_info(int argc, char **argv); /* texgen.c */
int tool_eval(int argc, char **argv); /* eval.c */
int tool_demo(int argc, char **argv); /* demo.c */
int tool_plan(int argc, char **argv); /* scene_cmd.c */
int tool_run(int argc, char **argv);  /* scene_cmd.c */

/* ---- the catalogue of modes run by `demo` and listed by `info` (demo.c) ---- */

/* The camera the modes are set up for: the same view in both APIs' conventions. */
typedef struct tool_camera {
    float d3d_view[16];     /* left-handed look-at, D3D memory order */
    float gl_modelview[16]; /* right-handed look-at, glLoadMatrixf order */
} tool_camera;

/* Which input texcoords a mode reads. */
enum { TOOL_TEX_UV = 0, TOOL_TEX_NORMAL3 = 1 };

typedef struct tool_mode {
    const char *name;
    tg_api api;
    int tex_input; /* TOOL_TEX_UV: the mesh's (u, v); TOOL_TEX_NORMAL3: the object normal */
    void (*setup)(tg_state *st, const tool_camera *cam);
} tool_mode;

extern const tool_mode tool_modes[];
extern const size_t tool_mode_count;

/* The state of mode `m` for camera `cam` in tier `tier`. */
void tool_mode_state(const tool_mode *m, const tool_camera *cam, tg_tier tier, tg_state *st);
/* A camera whose view and modelview are both the identity. */
void tool_camera_identity(tool_camera *cam);

#endif
