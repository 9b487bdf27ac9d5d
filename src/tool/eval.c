/* eval.c - `texgen eval`: texture coordinates for vertices read as text.
 *
 * Reads one vertex per line, evaluates the vertices in chunks through one plan (tg_plan_create
 * once, tg_run_soa per chunk), and writes one line per vertex: "s t r q" for each texture stage,
 * the stages separated by " | ". Output goes to a staging
 * file first and reaches stdout (or --output: renamed onto a regular file, copied into a FIFO or
 * device) only after the whole input has been read and evaluated, so bad input never leaves half
 * an answer behind, while memory stays bounded. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "evalparse.h"
#include "outfile.h"
#include "tool.h"

enum {
    CHUNK = 4096 /* vertices per tg_run_soa call */
};

static const char eval_help[] =
    "Usage: texgen eval [OPTIONS] [< vertices]\n"
    "\n"
    "Computes fixed-function texture coordinates for vertices read as text.\n"
    "\n"
    "Input (stdin or --input FILE), one vertex per line, numbers separated by blanks:\n"
    "    x y z nx ny nz [w0 .. w(B-1)] [set 0: t0 .. t(K0-1)] [set 1: ...] ...\n"
    "  B = --vertex-blend (0..3) blend weights, then the input texcoord sets in set order, set\n"
    "  s with Ks numbers (--tex-sets K0:K1:..., or --tex-count K for one set of K).\n"
    "  Blank lines and lines whose first non-blank character is '#' are skipped. Numbers are\n"
    "  read with strtof (decimal or hex float) and rounded to float; NaN, Inf, numbers too\n"
    "  large for a float (1e39) and nonzero numbers too small for one (1e-46, which would\n"
    "  round to 0) are errors, as are trailing garbage and a wrong count of numbers. Values\n"
    "  in the subnormal range that round to a nonzero float (1e-40) are that float; 0, -0 and\n"
    "  0e5 are zeros.\n"
    "\n"
    "Output, one line per vertex: the 4-component result \"s t r q\" (printf %.9g) of each\n"
    "texture stage in stage order, the stages separated by \" | \": \"s t r q\" with one stage,\n"
    "\"s0 t0 r0 q0 | s1 t1 r1 q1\" with two. Components a mode leaves meaningless hold texgen's\n"
    "padding: the SDK mappings (sdk-spheremap, and the legacy SDK loop for the vertices it does\n"
    "not skip) write (tu, tv, 0, 1). Before each run every stage's output is prefilled with the\n"
    "input texcoord set the stage reads (D3D: its --tex-set, by default its own number; GL:\n"
    "unit N reads set N), 0 where the set has fewer than 4 numbers or is not given, so a vertex\n"
    "the legacy SDK loop skips (nz' > 0) prints those input texcoords.\n"
    "\n"
    "Texture stages (D3D texture stages, GL texture units):\n"
    "  --stage N                the stage, 0..7, that the per-stage options after it set, until\n"
    "                           the next --stage; options before any --stage set stage 0. The\n"
    "                           state has 1 + the highest N given stages (stage_count); a stage\n"
    "                           given no options keeps the defaults (D3D: PASSTHRU of set N,\n"
    "                           TTFF DISABLE, identity matrix; GL: no texgen, reading set N).\n"
    "                           Per-stage options: --tci, --legacy-sdk-loop, --ttff,\n"
    "                           --projected, --tex-set, --texture-matrix; GL --texgen,\n"
    "                           --texgen-s..q, --eye-plane-s..q, --object-plane-s..q. Every\n"
    "                           other option is the device's, whichever stage is current.\n"
    "                           Example: --tci passthru --stage 1 --tci reflection --ttff count3\n"
    "                           --texture-matrix M\n"
    "  --tex-sets K0:K1:...     input texcoord sets per vertex: set s has Ks numbers (0..4); at\n"
    "                           most 8 sets (default: none)\n"
    "\n"
    "Common options:\n"
    "  --api d3d|gl             conventions (default d3d)\n"
    "  --input FILE             read FILE instead of stdin\n"
    "  --output FILE            write FILE instead of stdout, only once all the input has\n"
    "                           been read and evaluated: a regular file (or the file a\n"
    "                           symbolic link leads to) is replaced atomically, by rename, and\n"
    "                           keeps its permissions; a FIFO, a device or /dev/stdout is\n"
    "                           written directly\n"
    "  --tex-count K            one input texcoord set of K numbers, 0..4 (= --tex-sets K)\n"
    "  --texture-matrix M       the stage's texture matrix (D3DTS_TEXTUREn / GL_TEXTURE)\n"
    "  --tier T                 precision tier: exact (default), fast, approx, precise\n"
    "  --isa scalar|sse2|avx2|avx512\n"
    "                           run exactly this ISA (tg_plan_set_isa), whatever TEXGEN_ISA\n"
    "                           says. Default: the best the CPU has, capped by TEXGEN_ISA\n"
    "                           ('texgen info' shows both). If the CPU lacks it, texgen says so\n"
    "                           and exits with status 1 before reading any input. In the exact\n"
    "                           and precise tiers every ISA prints the same bytes\n"
    "  --help                   this text\n"
    "\n"
    "Policies (see texgen.h; 'texgen info' prints the defaults):\n"
    "  --spheremap lh-mirror|gl-verbatim\n"
    "  --nonlocal minus-z|doc|as-local\n"
    "  --count1 no-transform|transform\n"
    "  --blend-normal inverse-transpose|plain-3x3\n"
    "  --singular plain-3x3|identity\n"
    "  --position raw|divide-w\n"
    "  --projected-policy divide|keep\n"
    "\n"
    "Direct3D options (--api d3d):\n"
    "  --tci MODE               passthru|normal|position|reflection|spheremap|sdk-spheremap\n"
    "                           (default passthru; legacy-sdk-spheremap = --legacy-sdk-loop)\n"
    "  --legacy-sdk-loop        the DX7 SDK loop verbatim: vertices with camera-space nz' > 0\n"
    "                           are skipped and print their input texcoords (0 if none)\n"
    "  --world M                D3DTS_WORLD (WORLDMATRIX(0))\n"
    "  --world1 M, --world2 M, --world3 M   WORLDMATRIX(1..3) for vertex blending\n"
    "  --vertex-blend B         D3DRS_VERTEXBLEND: 0..3 weights per vertex (B+1 matrices)\n"
    "  --view M                 D3DTS_VIEW\n"
    "  --localviewer 0|1        D3DRS_LOCALVIEWER (default 1)\n"
    "  --normalizenormals 0|1   D3DRS_NORMALIZENORMALS (default 0)\n"
    "  --ttff disable|count1|count2|count3|count4   D3DTSS_TEXTURETRANSFORMFLAGS count\n"
    "  --projected              add D3DTTFF_PROJECTED\n"
    "  --tex-set S              the input texcoord set (0..7) the stage's PASSTHRU reads: the\n"
    "                           low word of D3DTSS_TEXCOORDINDEX (default: the stage's number)\n"
    "\n"
    "OpenGL options (--api gl):\n"
    "  --texgen MODE            enable texgen as a typical application does:\n"
    "                             sphere:        S,T = GL_SPHERE_MAP      (R,Q from texcoords)\n"
    "                             reflection:    S,T,R = GL_REFLECTION_MAP (Q from texcoords)\n"
    "                             normal:        S,T,R = GL_NORMAL_MAP     (Q from texcoords)\n"
    "                             eye-linear:    S,T,R,Q = GL_EYE_LINEAR\n"
    "                             object-linear: S,T,R,Q = GL_OBJECT_LINEAR\n"
    "                             none:          S,T,R,Q from texcoords (the default)\n"
    "  --texgen-s MODE, --texgen-t MODE, --texgen-r MODE, --texgen-q MODE\n"
    "                           one coordinate (MODE as above, applied in command-line order)\n"
    "  --modelview M            GL_MODELVIEW matrix\n"
    "  --normalize              GL_NORMALIZE\n"
    "  --rescale-normal         GL_RESCALE_NORMAL\n"
    "  --eye-plane-s P, --eye-plane-t P, --eye-plane-r P, --eye-plane-q P\n"
    "                           GL_EYE_PLANE as stored (eye space). Defaults: S (1,0,0,0),\n"
    "                           T (0,1,0,0), R and Q (0,0,0,0), as in GL\n"
    "  --eye-plane-modelview M  treat the given eye planes (of every stage) as passed to\n"
    "                           glTexGen while M was the modelview: stored = P * M^-1\n"
    "                           (tg_gl_eye_plane)\n"
    "  --object-plane-s P, --object-plane-t P, --object-plane-r P, --object-plane-q P\n"
    "                           GL_OBJECT_PLANE (defaults as for the eye planes)\n"
    "\n"
    "M is 16 comma-separated numbers in memory order: _11,_12,...,_44 for D3D (row vectors),\n"
    "glLoadMatrixf order for GL (column-major). P is 4 comma-separated numbers. Matrices\n"
    "default to the identity. A value can be attached: --world=1,0,...\n"
    "\n"
    "The per-stage options above (--tci .. --tex-set, --texgen .. --object-plane-q) apply to\n"
    "the current --stage.\n"
    "\n"
    "Exit status: 0 success; 1 library or I/O failure, or an --isa this CPU lacks; 2 bad options\n"
    "(an unknown --isa name too), bad input or a state the library rejects (message\n"
    "'texgen: FILE:LINE: reason' for bad input).\n";

/* Option ids. */
enum {
    O_HELP,
    O_API,
    O_INPUT,
    O_OUTPUT,
    O_TEX_COUNT,
    O_TEX_SETS,
    O_STAGE,
    O_TEXTURE,
    O_TIER,
    O_ISA,
    O_POLICY, /* O_POLICY + i for tool_policies[i] */
    O_TCI = O_POLICY + TOOL_POLICY_COUNT,
    O_LEGACY,
    O_WORLD, /* O_WORLD + i for world[i] */
    O_VIEW = O_WORLD + 4,
    O_BLEND,
    O_LOCALVIEWER,
    O_NORMALIZENORMALS,
    O_TTFF,
    O_PROJECTED,
    O_TEX_SET,
    O_TEXGEN,
    O_TEXGEN_C, /* O_TEXGEN_C + c for S, T, R, Q */
    O_MODELVIEW = O_TEXGEN_C + 4,
    O_NORMALIZE,
    O_RESCALE,
    O_EYE_PLANE,                      /* + c */
    O_OBJECT_PLANE = O_EYE_PLANE + 4, /* + c */
    O_EYE_PLANE_MV = O_OBJECT_PLANE + 4,
    O_COUNT
};

static const tool_opt eval_opts[] = {
    {"help", 0, O_HELP},
    {"api", 1, O_API},
    {"input", 1, O_INPUT},
    {"output", 1, O_OUTPUT},
    {"tex-count", 1, O_TEX_COUNT},
    {"tex-sets", 1, O_TEX_SETS},
    {"stage", 1, O_STAGE},
    {"texture-matrix", 1, O_TEXTURE},
    {"tier", 1, O_TIER},
    {"isa", 1, O_ISA},
    {"spheremap", 1, O_POLICY + 0},
    {"nonlocal", 1, O_POLICY + 1},
    {"count1", 1, O_POLICY + 2},
    {"blend-normal", 1, O_POLICY + 3},
    {"singular", 1, O_POLICY + 4},
    {"position", 1, O_POLICY + 5},
    {"projected-policy", 1, O_POLICY + 6},
    {"tci", 1, O_TCI},
    {"legacy-sdk-loop", 0, O_LEGACY},
    {"world", 1, O_WORLD + 0},
    {"world1", 1, O_WORLD + 1},
    {"world2", 1, O_WORLD + 2},
    {"world3", 1, O_WORLD + 3},
    {"view", 1, O_VIEW},
    {"vertex-blend", 1, O_BLEND},
    {"localviewer", 1, O_LOCALVIEWER},
    {"normalizenormals", 1, O_NORMALIZENORMALS},
    {"ttff", 1, O_TTFF},
    {"projected", 0, O_PROJECTED},
    {"tex-set", 1, O_TEX_SET},
    {"texgen", 1, O_TEXGEN},
    {"texgen-s", 1, O_TEXGEN_C + 0},
    {"texgen-t", 1, O_TEXGEN_C + 1},
    {"texgen-r", 1, O_TEXGEN_C + 2},
    {"texgen-q", 1, O_TEXGEN_C + 3},
    {"modelview", 1, O_MODELVIEW},
    {"normalize", 0, O_NORMALIZE},
    {"rescale-normal", 0, O_RESCALE},
    {"eye-plane-s", 1, O_EYE_PLANE + 0},
    {"eye-plane-t", 1, O_EYE_PLANE + 1},
    {"eye-plane-r", 1, O_EYE_PLANE + 2},
    {"eye-plane-q", 1, O_EYE_PLANE + 3},
    {"object-plane-s", 1, O_OBJECT_PLANE + 0},
    {"object-plane-t", 1, O_OBJECT_PLANE + 1},
    {"object-plane-r", 1, O_OBJECT_PLANE + 2},
    {"object-plane-q", 1, O_OBJECT_PLANE + 3},
    {"eye-plane-modelview", 1, O_EYE_PLANE_MV},
    {NULL, 0, 0},
};

/* Which API an option belongs to: -1 both. */
static int opt_api(int id)
{
    if (id >= O_TCI && id <= O_TEX_SET)
        return TG_API_D3D;
    if (id >= O_TEXGEN && id < O_COUNT)
        return TG_API_GL;
    return -1;
}

/* What the command line says of one texture stage beyond the tg_stage_state fields it sets
 * directly (texture matrix, GL modes and planes): the parts of the D3D words, combined once
 * every option is read. */
typedef struct eval_stage {
    uint32_t tci; /* TG_TCI_* (the high word of texcoord_index) */
    int tci_given;
    uint32_t set; /* the low word: the input set PASSTHRU reads */
    int legacy;
    uint32_t ttff_count;
    int projected;
    int eye_given[4];
} eval_stage;

typedef struct eval_cfg {
    tg_state st;
    unsigned blend;                  /* weights per line */
    unsigned nsets;                  /* input texcoord sets per line (0..TG_MAX_SETS) */
    unsigned set_size[TG_MAX_SETS];  /* numbers of each set (0..4) */
    unsigned stage;                  /* the current --stage */
    unsigned nstages;                /* 1 + the highest stage given */
    const char *input;  /* NULL: stdin */
    const char *output; /* NULL: stdout */
    int isa_given;      /* --isa: run exactly `isa` */
    tg_isa isa;
    eval_stage stg[TG_MAX_STAGES];
    int eye_mv_given;
    float eye_mv[16];
} eval_cfg;

/* --tex-sets K0:K1:...: 1..TG_MAX_SETS sizes, each 0..4. 0, or -1 with a reason in err. */
static int parse_sets(const char *arg, unsigned *nsets, unsigned size[TG_MAX_SETS], char *err,
                      size_t errlen)
{
    char q[TOOL_QUOTE_MAX];
    unsigned n = 0, v[TG_MAX_SETS];
    const char *p = arg;
    tool_quote(arg, strlen(arg), q, sizeof q);
    for (;;) {
        size_t len = strcspn(p, ":");
        if (len == 0 || len > 8) {
            snprintf(err, errlen,
                     "'%s' is not a list of set sizes (expected K or K0:K1:..., each K 0..4)", q);
            return -1;
        }
        if (n == TG_MAX_SETS) {
            snprintf(err, errlen, "'%s' gives more than %d sets", q, TG_MAX_SETS);
            return -1;
        }
        char one[9];
        memcpy(one, p, len);
        one[len] = '\0';
        unsigned long k;
        char why[200];
        if (tool_parse_uint(one, 0, 4, &k, why, sizeof why) != 0) {
            snprintf(err, errlen, "set %u: %s (a set has 0..4 numbers)", n, why);
            return -1;
        }
        v[n++] = (unsigned)k;
        if (p[len] == '\0')
            break;
        p += len + 1;
    }
    *nsets = n;
    memset(size, 0, TG_MAX_SETS * sizeof *size);
    memcpy(size, v, n * sizeof *v);
    return 0;
}

/* Applies one option (the API is already known). Returns 0 or TOOL_EXIT_USAGE. */
static int apply_option(eval_cfg *cfg, const char *name, int id, const char *arg)
{
    tg_state *st = &cfg->st;
    tg_stage_state *ss = &st->stage[cfg->stage];
    eval_stage *es = &cfg->stg[cfg->stage];
    char err[320];
    char list[160];
    uint32_t v;
    unsigned long u;

    if (opt_api(id) >= 0 && (tg_api)opt_api(id) != st->api)
        return tool_usage_error("eval", "--%s is %s option (use --api %s)", name,
                                opt_api(id) == TG_API_D3D ? "a Direct3D" : "an OpenGL",
                                opt_api(id) == TG_API_D3D ? "d3d" : "gl");

    if (id >= O_POLICY && id < O_POLICY + TOOL_POLICY_COUNT) {
        const tool_policy *p = &tool_policies[id - O_POLICY];
        if (tool_lookup(p->values, arg, &v) != 0) {
            tool_name_list(p->values, list, sizeof list);
            return tool_usage_error("eval", "--%s: unknown value '%s' (expected %s)", name, arg,
                                    list);
        }
        tool_policy_set(st, id - O_POLICY, v);
        return 0;
    }
    if (id >= O_WORLD && id < O_WORLD + 4) {
        if (tool_parse_list(arg, st->world[id - O_WORLD], 16, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    }
    if (id >= O_TEXGEN_C && id < O_TEXGEN_C + 4) {
        if (tool_lookup(tool_gl_names, arg, &v) != 0) {
            tool_name_list(tool_gl_names, list, sizeof list);
            return tool_usage_error("eval", "--%s: unknown mode '%s' (expected %s)", name, arg,
                                    list);
        }
        ss->gl_texgen[id - O_TEXGEN_C] = v;
        return 0;
    }
    if (id >= O_EYE_PLANE && id < O_EYE_PLANE + 4) {
        if (tool_parse_list(arg, ss->eye_plane[id - O_EYE_PLANE], 4, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        es->eye_given[id - O_EYE_PLANE] = 1;
        return 0;
    }
    if (id >= O_OBJECT_PLANE && id < O_OBJECT_PLANE + 4) {
        if (tool_parse_list(arg, ss->object_plane[id - O_OBJECT_PLANE], 4, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    }

    switch (id) {
    case O_API: /* handled by the first pass */
        return 0;
    case O_INPUT:
        cfg->input = arg;
        return 0;
    case O_OUTPUT:
        cfg->output = arg;
        return 0;
    case O_TEX_COUNT:
        if (tool_parse_uint(arg, 0, 4, &u, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        memset(cfg->set_size, 0, sizeof cfg->set_size);
        cfg->nsets = 1;
        cfg->set_size[0] = (unsigned)u;
        return 0;
    case O_TEX_SETS:
        if (parse_sets(arg, &cfg->nsets, cfg->set_size, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    case O_STAGE:
        if (tool_parse_uint(arg, 0, TG_MAX_STAGES - 1, &u, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s (the texture stages are 0..%d)", name, err,
                                    TG_MAX_STAGES - 1);
        cfg->stage = (unsigned)u;
        if (cfg->stage + 1 > cfg->nstages)
            cfg->nstages = cfg->stage + 1;
        return 0;
    case O_TEX_SET:
        if (tool_parse_uint(arg, 0, TG_MAX_SETS - 1, &u, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s (the input sets are 0..%d)", name, err,
                                    TG_MAX_SETS - 1);
        es->set = (uint32_t)u;
        return 0;
    case O_BLEND:
        if (tool_parse_uint(arg, 0, 3, &u, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        cfg->blend = (unsigned)u;
        st->vertex_blend = (uint32_t)u;
        return 0;
    case O_TEXTURE:
        if (tool_parse_list(arg, ss->texture, 16, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    case O_VIEW:
        if (tool_parse_list(arg, st->view, 16, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    case O_MODELVIEW:
        if (tool_parse_list(arg, st->modelview, 16, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        return 0;
    case O_EYE_PLANE_MV:
        if (tool_parse_list(arg, cfg->eye_mv, 16, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        cfg->eye_mv_given = 1;
        return 0;
    case O_TIER:
        if (tool_lookup(tool_tier_names, arg, &v) != 0)
            return tool_usage_error("eval",
                                    "--tier: unknown tier '%s' (expected exact, fast, approx or "
                                    "precise)", arg);
        st->tier = (tg_tier)v;
        return 0;
    case O_ISA:
        if (tool_parse_isa("eval", arg, &cfg->isa) != 0)
            return TOOL_EXIT_USAGE;
        cfg->isa_given = 1;
        return 0;
    case O_TCI:
        if (tool_lookup(tool_tci_names, arg, &v) != 0) {
            tool_name_list(tool_tci_names, list, sizeof list);
            return tool_usage_error("eval", "--tci: unknown mode '%s' (expected %s)", arg, list);
        }
        es->tci = v;
        es->tci_given = 1;
        return 0;
    case O_LEGACY:
        es->legacy = 1;
        return 0;
    case O_LOCALVIEWER:
    case O_NORMALIZENORMALS:
        if (tool_parse_uint(arg, 0, 1, &u, err, sizeof err) != 0)
            return tool_usage_error("eval", "--%s: %s", name, err);
        if (id == O_LOCALVIEWER)
            st->local_viewer = (int)u;
        else
            st->normalize_normals = (int)u;
        return 0;
    case O_TTFF:
        if (tool_lookup(tool_ttff_names, arg, &v) != 0) {
            tool_name_list(tool_ttff_names, list, sizeof list);
            return tool_usage_error("eval", "--ttff: unknown value '%s' (expected %s)", arg, list);
        }
        es->ttff_count = v;
        return 0;
    case O_PROJECTED:
        es->projected = 1;
        return 0;
    case O_TEXGEN:
        if (tool_lookup(tool_gl_names, arg, &v) != 0) {
            tool_name_list(tool_gl_names, list, sizeof list);
            return tool_usage_error("eval", "--texgen: unknown mode '%s' (expected %s)", arg, list);
        }
        /* What a typical application enables for each mode (documented in --help). */
        switch (v) {
        case TG_GL_SPHERE_MAP:
            ss->gl_texgen[0] = ss->gl_texgen[1] = v;
            ss->gl_texgen[2] = ss->gl_texgen[3] = TG_GL_NONE;
            break;
        case TG_GL_NORMAL_MAP:
        case TG_GL_REFLECTION_MAP:
            ss->gl_texgen[0] = ss->gl_texgen[1] = ss->gl_texgen[2] = v;
            ss->gl_texgen[3] = TG_GL_NONE;
            break;
        default: /* none, eye-linear, object-linear: all four */
            for (int c = 0; c < 4; c++)
                ss->gl_texgen[c] = v;
            break;
        }
        return 0;
    case O_NORMALIZE:
        st->gl_normalize = 1;
        return 0;
    case O_RESCALE:
        st->gl_rescale_normal = 1;
        return 0;
    default:
        return 0;
    }
}

/* Parses the command line into cfg. Returns -1 to continue, or an exit status (help: 0). */
static int parse_args(eval_cfg *cfg, int argc, char **argv)
{
    const char *arg;
    tg_api api = TG_API_D3D;

    /* Pass 1: syntax, --help and the API, which decides the defaults the other options modify. */
    for (int i = 1; i < argc;) {
        int k = tool_getopt("eval", eval_opts, argc, argv, &i, &arg);
        if (k < 0)
            return TOOL_EXIT_USAGE;
        if (eval_opts[k].id == O_HELP) {
            fputs(eval_help, stdout);
            return TOOL_EXIT_OK;
        }
        if (eval_opts[k].id == O_API) {
            uint32_t v;
            if (tool_lookup(tool_api_names, arg, &v) != 0)
                return tool_usage_error("eval", "--api: unknown API '%s' (expected d3d|gl)", arg);
            api = (tg_api)v;
        }
    }

    memset(cfg, 0, sizeof *cfg);
    if (api == TG_API_GL)
        tg_state_init_gl(&cfg->st);
    else
        tg_state_init_d3d(&cfg->st);
    cfg->nstages = 1;
    for (unsigned i = 0; i < TG_MAX_STAGES; i++) {
        const tg_stage_state *ss = &cfg->st.stage[i];
        cfg->stg[i].tci = TG_TCI_SOURCE(ss->texcoord_index);
        cfg->stg[i].set = TG_TCI_SET(ss->texcoord_index);
        cfg->stg[i].ttff_count = ss->ttff;
    }

    /* Pass 2: apply in command-line order, so a later option overrides an earlier one. */
    for (int i = 1; i < argc;) {
        int k = tool_getopt("eval", eval_opts, argc, argv, &i, &arg);
        int rc = apply_option(cfg, eval_opts[k].name, eval_opts[k].id, arg);
        if (rc != 0)
            return rc;
    }

    tg_state *st = &cfg->st;
    st->stage_count = cfg->nstages;
    for (unsigned i = 0; i < cfg->nstages; i++) {
        eval_stage *es = &cfg->stg[i];
        tg_stage_state *ss = &st->stage[i];
        if (es->legacy) {
            if (es->tci_given && es->tci != TG_TCI_SDK_SPHEREMAP &&
                es->tci != TG_TCI_LEGACY_SDK_SPHEREMAP) {
                if (cfg->nstages > 1)
                    return tool_usage_error("eval", "stage %u: --legacy-sdk-loop conflicts with "
                                            "--tci %s", i, tool_name_of(tool_tci_names, es->tci));
                return tool_usage_error("eval", "--legacy-sdk-loop conflicts with --tci %s",
                                        tool_name_of(tool_tci_names, es->tci));
            }
            es->tci = TG_TCI_LEGACY_SDK_SPHEREMAP;
        }
        if (api == TG_API_D3D) {
            ss->texcoord_index = es->tci | es->set;
            ss->ttff = es->ttff_count | (es->projected ? (uint32_t)TG_TTFF_PROJECTED : 0u);
        }
    }

    if (cfg->eye_mv_given) {
        for (unsigned i = 0; i < cfg->nstages; i++)
            for (int c = 0; c < 4; c++) {
                if (!cfg->stg[i].eye_given[c])
                    continue;
                float plane[4];
                memcpy(plane, st->stage[i].eye_plane[c], sizeof plane);
                tg_status s = tg_gl_eye_plane(plane, cfg->eye_mv, st->stage[i].eye_plane[c]);
                if (s != TG_OK) {
                    tool_error("--eye-plane-modelview: %s", tg_status_str(s));
                    return TOOL_EXIT_USAGE;
                }
            }
    }
    /* An ISA this CPU lacks is refused here, before any input is opened or read. */
    if (cfg->isa_given && tool_require_isa(cfg->isa) != 0)
        return TOOL_EXIT_FAIL;
    return -1;
}

/* ------------------------------------------------------------------------------------------ */
/* Evaluation and output. */

typedef struct chunk {
    float *store;
    float *pos[3], *nrm[3], *w[3];
    float *tex[TG_MAX_SETS][4];     /* set s, component k (k < its size) */
    float *out[TG_MAX_STAGES][4];   /* stage i, component k */
    size_t n;
} chunk;

/* Arrays for what cfg reads and writes only: position, normal, its weights, its sets'
 * components and 4 components per stage. */
static int chunk_alloc(chunk *c, const eval_cfg *cfg)
{
    memset(c, 0, sizeof *c);
    size_t na = 6 + cfg->blend + 4 * (size_t)cfg->nstages;
    for (unsigned s = 0; s < cfg->nsets; s++)
        na += cfg->set_size[s];
    c->store = malloc(na * CHUNK * sizeof(float));
    if (!c->store)
        return -1;
    float *p = c->store;
    for (int k = 0; k < 3; k++) {
        c->pos[k] = p, p += CHUNK;
        c->nrm[k] = p, p += CHUNK;
    }
    for (unsigned k = 0; k < cfg->blend; k++)
        c->w[k] = p, p += CHUNK;
    for (unsigned s = 0; s < cfg->nsets; s++)
        for (unsigned k = 0; k < cfg->set_size[s]; k++)
            c->tex[s][k] = p, p += CHUNK;
    for (unsigned i = 0; i < cfg->nstages; i++)
        for (int k = 0; k < 4; k++)
            c->out[i][k] = p, p += CHUNK;
    return 0;
}

/* The input set stage i reads: D3D its texcoord index's set, GL unit i set i. */
static unsigned stage_set(const eval_cfg *cfg, unsigned i)
{
    return cfg->st.api == TG_API_D3D ? TG_TCI_SET(cfg->st.stage[i].texcoord_index) : i;
}

/* Runs the plan over the chunk and appends its lines to `stage`. Returns 0 or an exit status. */
static int run_chunk(const tg_plan *plan, chunk *c, const eval_cfg *cfg, FILE *stage)
{
    tg_soa_in in;
    tg_soa_out out[TG_MAX_STAGES];
    memset(&in, 0, sizeof in);
    memset(out, 0, sizeof out);
    in.x = c->pos[0];
    in.y = c->pos[1];
    in.z = c->pos[2];
    in.nx = c->nrm[0];
    in.ny = c->nrm[1];
    in.nz = c->nrm[2];
    for (unsigned k = 0; k < cfg->blend; k++)
        in.weight[k] = c->w[k];
    for (unsigned s = 0; s < cfg->nsets; s++) {
        for (unsigned k = 0; k < cfg->set_size[s]; k++)
            in.texcoord[s][k] = c->tex[s][k];
        in.texcoord_size[s] = cfg->set_size[s];
    }

    /* Prefill: what a component holds if the mode does not write it (see --help): the input
     * set the stage reads. */
    for (unsigned i = 0; i < cfg->nstages; i++) {
        unsigned set = stage_set(cfg, i);
        unsigned size = set < cfg->nsets ? cfg->set_size[set] : 0;
        out[i].count = 4;
        for (unsigned k = 0; k < 4; k++) {
            out[i].c[k] = c->out[i][k];
            if (k < size)
                memcpy(c->out[i][k], c->tex[set][k], c->n * sizeof(float));
            else
                memset(c->out[i][k], 0, c->n * sizeof(float));
        }
    }

    tg_status s = tg_run_soa(plan, &in, out, c->n);
    if (s != TG_OK) {
        tool_error("evaluation failed: %s", tg_status_str(s));
        return TOOL_EXIT_FAIL;
    }
    for (size_t v = 0; v < c->n; v++) {
        int bad = 0;
        for (unsigned i = 0; i < cfg->nstages && !bad; i++)
            bad = fprintf(stage, "%s%.9g %.9g %.9g %.9g", i ? " | " : "",
                          (double)c->out[i][0][v], (double)c->out[i][1][v],
                          (double)c->out[i][2][v], (double)c->out[i][3][v]) < 0;
        if (bad || putc('\n', stage) == EOF) {
            tool_error("cannot write the staged output: %s", strerror(errno));
            return TOOL_EXIT_FAIL;
        }
    }
    c->n = 0;
    return 0;
}

/* Where the output is staged until everything has been evaluated: a --output that is a regular
 * file (or a new one) is written to its own temporary file beside it (sc_out), renamed onto it
 * at the end; the output for stdout, or for a --output that is written directly (a FIFO, a
 * device, /dev/stdout), goes to an anonymous temporary file first and is copied there at the
 * end. */
typedef struct stage {
    FILE *f;     /* the lines go here */
    FILE *spool; /* the anonymous temporary file, or NULL */
    sc_out out;  /* --output (has_out) */
    int has_out;
} stage;

static int stage_open(stage *sg, const char *output)
{
    if (output) {
        char err[1200];
        if (sc_out_open(&sg->out, output, err, sizeof err) != 0) {
            tool_error("%s", err);
            return -1;
        }
        sg->has_out = 1;
        if (!sc_out_direct(&sg->out)) {
            sg->f = sg->out.f;
            return 0;
        }
    }
    sg->spool = tmpfile();
    if (!sg->spool) {
        tool_error("cannot create a temporary file for the output: %s", strerror(errno));
        return -1;
    }
    sg->f = sg->spool;
    return 0;
}

/* Discards the staged output (a --output written directly keeps what reached it). */
static void stage_abort(stage *sg)
{
    if (sg->spool)
        fclose(sg->spool);
    if (sg->has_out)
        sc_out_abort(&sg->out);
    sg->f = sg->spool = NULL;
    sg->has_out = 0;
}

/* Publishes the staged output. Returns 0 or an exit status. A write error on stdout is left
 * to main, which checks stdout when every command ends. */
static int stage_commit(stage *sg)
{
    if (sg->spool) {
        FILE *dst = sg->has_out ? sg->out.f : stdout;
        char buf[1 << 16];
        size_t n;
        if (fflush(sg->spool) != 0 || fseek(sg->spool, 0, SEEK_SET) != 0) {
            tool_error("cannot read back the staged output: %s", strerror(errno));
            stage_abort(sg);
            return TOOL_EXIT_FAIL;
        }
        while ((n = fread(buf, 1, sizeof buf, sg->spool)) > 0)
            if (fwrite(buf, 1, n, dst) != n)
                break;
        if (ferror(sg->spool)) {
            tool_error("cannot read back the staged output: %s", strerror(errno));
            stage_abort(sg);
            return TOOL_EXIT_FAIL;
        }
    }
    if (sg->has_out) {
        char err[1200];
        sg->has_out = 0;
        if (sc_out_commit(&sg->out, err, sizeof err) != 0) {
            tool_error("%s", err);
            stage_abort(sg);
            return TOOL_EXIT_FAIL;
        }
    }
    stage_abort(sg);
    return 0;
}

static int is_state_error(tg_status s)
{
    return s == TG_ERR_ENUM || s == TG_ERR_STATE || s == TG_ERR_MATRIX || s == TG_ERR_COMPONENTS;
}

int tool_eval(int argc, char **argv)
{
    eval_cfg cfg;
    int rc = parse_args(&cfg, argc, argv);
    if (rc >= 0)
        return rc;

    tg_plan *plan = NULL;
    tg_status s = tg_plan_create(&cfg.st, &plan);
    if (s != TG_OK) {
        /* the library's checks name the field at fault */
        char why[256];
        if (is_state_error(s) && tg_state_check(&cfg.st, why, sizeof why) == s && why[0])
            tool_error("invalid state: %s", why);
        else
            tool_error("invalid state: %s", tg_status_str(s));
        return is_state_error(s) ? TOOL_EXIT_USAGE : TOOL_EXIT_FAIL;
    }
    if (cfg.isa_given && (rc = tool_plan_force_isa(plan, cfg.isa)) != 0) {
        tg_plan_destroy(plan);
        return rc;
    }

    eval_reader *r = malloc(sizeof *r);
    chunk c;
    stage sg = {NULL, NULL, {NULL, -1, NULL, NULL}, 0};
    c.store = NULL;
    if (!r || chunk_alloc(&c, &cfg) != 0) {
        tool_error("out of memory");
        free(r);
        free(c.store);
        tg_plan_destroy(plan);
        return TOOL_EXIT_FAIL;
    }
    r->line = 0;
    if (cfg.input && strcmp(cfg.input, "-") != 0) {
        r->name = cfg.input;
        r->f = fopen(cfg.input, "r");
        if (!r->f) {
            tool_error("%s: %s", cfg.input, strerror(errno));
            rc = TOOL_EXIT_USAGE;
            goto done;
        }
    } else {
        r->name = "<stdin>";
        r->f = stdin;
    }
    if (stage_open(&sg, cfg.output) != 0) {
        rc = TOOL_EXIT_FAIL;
        goto done;
    }

    /* what a line holds, for messages: "x y z nx ny nz, 2 blend weights, 2 texcoords" with
     * one set, "..., texcoord sets 2:3" with several */
    char layout[160];
    unsigned ntex = 0;
    for (unsigned t = 0; t < cfg.nsets; t++)
        ntex += cfg.set_size[t];
    int lw = snprintf(layout, sizeof layout, "x y z nx ny nz");
    if (cfg.blend)
        lw += snprintf(layout + lw, sizeof layout - (size_t)lw, ", %u blend weight%s", cfg.blend,
                       cfg.blend > 1 ? "s" : "");
    if (cfg.nsets == 1 && ntex) {
        snprintf(layout + lw, sizeof layout - (size_t)lw, ", %u texcoord%s", ntex,
                 ntex > 1 ? "s" : "");
    } else if (cfg.nsets > 1) {
        lw += snprintf(layout + lw, sizeof layout - (size_t)lw, ", texcoord sets ");
        for (unsigned t = 0; t < cfg.nsets; t++)
            lw += snprintf(layout + lw, sizeof layout - (size_t)lw, "%s%u", t ? ":" : "",
                           cfg.set_size[t]);
    }
    size_t want = 6 + cfg.blend + ntex;

    rc = 0;
    for (;;) {
        float vals[EVAL_MAX_VALUES];
        int got = eval_read_vertex(r, vals, want, layout);
        if (got < 0) {
            rc = TOOL_EXIT_USAGE;
            break;
        }
        if (got == 0)
            break;
        size_t i = c.n++;
        for (int k = 0; k < 3; k++) {
            c.pos[k][i] = vals[k];
            c.nrm[k][i] = vals[3 + k];
        }
        for (unsigned k = 0; k < cfg.blend; k++)
            c.w[k][i] = vals[6 + k];
        size_t at = 6 + cfg.blend;
        for (unsigned t = 0; t < cfg.nsets; t++)
            for (unsigned k = 0; k < cfg.set_size[t]; k++)
                c.tex[t][k][i] = vals[at++];
        if (c.n == CHUNK && (rc = run_chunk(plan, &c, &cfg, sg.f)) != 0)
            break;
    }
    if (rc == 0 && c.n > 0)
        rc = run_chunk(plan, &c, &cfg, sg.f);
    if (rc == 0)
        rc = stage_commit(&sg);

done:
    stage_abort(&sg);
    if (r->f && r->f != stdin)
        fclose(r->f);
    free(r);
    free(c.store);
    tg_plan_destroy(plan);
    return rc;
}
