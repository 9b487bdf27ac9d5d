/* texgen.c - the texgen command-line tool: subcommand dispatch and `texgen info`. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "json.h"
#include "outfile.h"
#include "tool.h"

/* The JSON documents' schema version (docs/json.md; the same as scene_cmd.c's). */
#define TOOL_JSON_SCHEMA_VERSION 1

static const char main_help[] =
    "Usage: texgen COMMAND [OPTIONS]\n"
    "\n"
    "Fixed-function Direct3D 7-9 / OpenGL texture-coordinate generation on the CPU.\n"
    "\n"
    "Commands:\n"
    "  info     version, CPU features, the ISAs (in use, best, cap, per ISA supported or\n"
    "           not), modes, policies and their defaults, and the stages of each mode's plan\n"
    "  eval     texture coordinates for vertices read as text (texgen eval --help)\n"
    "  demo     a torus through every mode: timings, ranges, the SDK loop's artifact, and a\n"
    "           per-ISA timing table with a quick speed check (texgen demo --help)\n"
    "  plan     a scene file's objects: the stages of each one's plan and why the others are\n"
    "           omitted (texgen plan --help; format: docs/scene-format.md)\n"
    "  run      a scene's frames through texgen: per-frame and per-object cost, a per-ISA\n"
    "           table and the scene's pictures (default: the teapot scene; texgen run --help)\n"
    "  help     this text (texgen help COMMAND: that command's help)\n"
    "\n"
    "  eval, demo and run take --isa scalar|sse2|avx2|avx512 to run exactly that ISA;\n"
    "  info, plan and run take --json for one JSON document on stdout (docs/json.md).\n"
    "  texgen --version   print the version\n";

/* The CPU feature bits `info` names, in texgen.h order. */
static const struct {
    uint32_t bit;
    const char *name;
} cpu_flags[] = {
    {TG_CPU_SSE2, "sse2"},         {TG_CPU_SSE41, "sse4.1"},      {TG_CPU_AVX, "avx"},
    {TG_CPU_FMA, "fma"},           {TG_CPU_AVX2, "avx2"},         {TG_CPU_AVX512F, "avx512f"},
    {TG_CPU_AVX512VL, "avx512vl"}, {TG_CPU_AVX512DQ, "avx512dq"}, {TG_CPU_AVX512BW, "avx512bw"},
    {TG_CPU_OS_YMM, "os-ymm"},     {TG_CPU_OS_ZMM, "os-zmm"},
};
enum { NCPU_FLAGS = sizeof cpu_flags / sizeof cpu_flags[0] };

/* What the flags allow, by the header's rules (an ISA needs its OS bit). */
static int flags_allow(uint32_t f, tg_isa isa)
{
    switch (isa) {
    case TG_ISA_SCALAR: return 1;
    case TG_ISA_SSE2: return (f & TG_CPU_SSE2) != 0;
    case TG_ISA_AVX2: return (f & TG_CPU_AVX2) && (f & TG_CPU_FMA) && (f & TG_CPU_OS_YMM);
    default:
        return (f & TG_CPU_AVX512F) && (f & TG_CPU_AVX512VL) && (f & TG_CPU_AVX512DQ) &&
               (f & TG_CPU_OS_ZMM);
    }
}

/* What `info` says of ISA i: not supported, in use, above the cap, below the one in use. */
static const char *isa_status(tg_isa i)
{
    if (!tg_isa_supported(i))
        return "not supported by this CPU";
    if (i == tg_isa_active())
        return "supported, in use";
    if (i > tg_isa_cap())
        return "supported, above cap";
    return "supported, below the ISA in use";
}

static void print_names(const char *title, const tool_name *t, int hex)
{
    printf("%s\n", title);
    for (; t->name; t++) {
        if (hex)
            printf("  %-22s 0x%08x  %s\n", t->name, (unsigned)t->value, t->desc);
        else
            printf("  %-22s %10u  %s\n", t->name, (unsigned)t->value, t->desc);
    }
}

/* One line per mode of the demo's catalogue: the stages of its plan (tier exact, identity
 * camera), plus the other tiers' stages where they differ. */
static int print_kernels(void)
{
    tool_camera cam;
    int failures = 0;
    tool_camera_identity(&cam);
    printf("Kernels (the plan's stages per mode, from tg_plan_describe):\n");
    for (size_t k = 0; k < tool_mode_count; k++) {
        const tool_mode *m = &tool_modes[k];
        char first[256] = "";
        for (int tier = TG_TIER_EXACT; tier <= TG_TIER_PRECISE; tier++) {
            tg_state st;
            tg_plan *plan;
            tool_mode_state(m, &cam, (tg_tier)tier, &st);
            tg_status s = tg_plan_create(&st, &plan);
            if (s != TG_OK) {
                printf("  %-26s %-6s plan rejected: %s\n", m->name,
                       tool_name_of(tool_tier_names, (uint32_t)tier), tg_status_str(s));
                failures++;
                continue;
            }
            const char *d = tg_plan_describe(plan);
            if (tier == TG_TIER_EXACT) {
                snprintf(first, sizeof first, "%s", d ? d : "(null)");
                printf("  %-26s %s\n", m->name, first);
            } else if (!d || strcmp(d, first) != 0) {
                printf("  %-26s %-6s %s\n", "", tool_name_of(tool_tier_names, (uint32_t)tier),
                       d ? d : "(null)");
            }
            tg_plan_destroy(plan);
        }
    }
    return failures;
}

static int env_isa_known(const char *v);

/* The ISA in use, the best the CPU has, the cap, and per ISA whether it is supported, allowed
 * by the cap and in use (for plans without --isa). */
static void print_isas(void)
{
    tg_isa active = tg_isa_active(), best = tg_isa_best(), cap = tg_isa_cap();
    printf("ISA in use: %s (tg_isa_active = %d: the best ISA within the cap)\n",
           tg_isa_name(active), (int)active);
    printf("Best ISA:   %s (tg_isa_best = %d)\n", tg_isa_name(best), (int)best);
    printf("ISA cap:    %s (tg_isa_cap = %d%s)\n", tg_isa_name(cap), (int)cap,
           cap == TG_ISA_AVX512 ? ", the highest: no cap" : "");
    /* The library reads the cap from TEXGEN_ISA; a value that is not an ISA name is ignored
     * there, so say so here. */
    const char *env = getenv("TEXGEN_ISA");
    if (env) {
        printf("  TEXGEN_ISA=%s%s\n", env,
               env_isa_known(env) ? "" : " (not an ISA name: no cap applied)");
    } else {
        printf("  TEXGEN_ISA is not set\n");
    }
    printf("Per ISA (eval/demo --isa X runs exactly X where the CPU supports it, whatever the "
           "cap):\n");
    for (const tool_name *n = tool_isa_names; n->name; n++) {
        printf("  %-7s %-32s %s\n", n->name, isa_status((tg_isa)n->value), n->desc);
    }
}

static void json_names(tj *w, const char *key, const tool_name *t)
{
    tj_array(w, key);
    for (; t->name; t++) {
        tj_object(w, NULL);
        tj_str(w, "name", t->name);
        tj_uint(w, "value", t->value);
        tj_str(w, "description", t->desc);
        tj_end(w);
    }
    tj_end(w);
}

/* `texgen info --json`: what the text shows, as one document (docs/json.md). Written to memory
 * and printed once complete. */
static int info_json(void)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) {
        tool_error("out of memory");
        return TOOL_EXIT_FAIL;
    }
    tj w;
    tj_init(&w, f);
    tj_object(&w, NULL);
    tj_int(&w, "schema_version", TOOL_JSON_SCHEMA_VERSION);
    tj_str(&w, "command", "info");
    tj_str(&w, "texgen_version", tg_version());
    char hdr[32];
    snprintf(hdr, sizeof hdr, "%d.%d.%d", TG_VERSION_MAJOR, TG_VERSION_MINOR, TG_VERSION_PATCH);
    tj_str(&w, "header_version", hdr);

    uint32_t fl = tg_cpu_flags(), known = 0;
    tj_object(&w, "cpu");
    tj_uint(&w, "flags", fl);
    tj_array(&w, "present");
    for (size_t k = 0; k < NCPU_FLAGS; k++)
        if (fl & cpu_flags[k].bit)
            tj_str(&w, NULL, cpu_flags[k].name);
    tj_end(&w);
    tj_array(&w, "absent");
    for (size_t k = 0; k < NCPU_FLAGS; k++) {
        known |= cpu_flags[k].bit;
        if (!(fl & cpu_flags[k].bit))
            tj_str(&w, NULL, cpu_flags[k].name);
    }
    tj_end(&w);
    tj_uint(&w, "unknown_bits", fl & ~known);
    tj_array(&w, "isas_allowed");
    for (const tool_name *n = tool_isa_names; n->name; n++)
        if (flags_allow(fl, (tg_isa)n->value))
            tj_str(&w, NULL, n->name);
    tj_end(&w);
    tj_end(&w);

    tg_isa active = tg_isa_active(), cap = tg_isa_cap();
    tj_object(&w, "isa");
    tj_str(&w, "active", tg_isa_name(active));
    tj_str(&w, "best", tg_isa_name(tg_isa_best()));
    tj_str(&w, "cap", tg_isa_name(cap));
    const char *env = getenv("TEXGEN_ISA");
    tj_str(&w, "texgen_isa_env", env);
    if (env)
        tj_bool(&w, "texgen_isa_env_valid", env_isa_known(env));
    else
        tj_null(&w, "texgen_isa_env_valid");
    tj_array(&w, "list");
    for (const tool_name *n = tool_isa_names; n->name; n++) {
        tg_isa i = (tg_isa)n->value;
        tj_object(&w, NULL);
        tj_str(&w, "name", n->name);
        tj_uint(&w, "value", n->value);
        tj_bool(&w, "supported", tg_isa_supported(i));
        tj_bool(&w, "in_use", tg_isa_supported(i) && i == active);
        tj_bool(&w, "above_cap", tg_isa_supported(i) && i > cap);
        tj_str(&w, "status", isa_status(i));
        tj_str(&w, "description", n->desc);
        tj_end(&w);
    }
    tj_end(&w);
    tj_end(&w);

    json_names(&w, "d3d_tci", tool_tci_names);
    json_names(&w, "d3d_ttff", tool_ttff_names);
    json_names(&w, "gl_texgen", tool_gl_names);
    json_names(&w, "tiers", tool_tier_names);

    tg_state d3d, gl;
    tg_state_init_d3d(&d3d);
    tg_state_init_gl(&gl);
    tj_array(&w, "policies");
    for (int i = 0; i < TOOL_POLICY_COUNT; i++) {
        const tool_policy *p = &tool_policies[i];
        tj_object(&w, NULL);
        tj_str(&w, "option", p->option);
        tj_str(&w, "description", p->what);
        tj_bool(&w, "d3d_only", p->d3d_only);
        tj_str(&w, "default_d3d", tool_name_of(p->values, tool_policy_get(&d3d, i)));
        if (p->d3d_only)
            tj_null(&w, "default_gl");
        else
            tj_str(&w, "default_gl", tool_name_of(p->values, tool_policy_get(&gl, i)));
        json_names(&w, "values", p->values);
        tj_end(&w);
    }
    tj_end(&w);
    tj_object(&w, "tier_default");
    tj_str(&w, "d3d", tool_name_of(tool_tier_names, d3d.tier));
    tj_str(&w, "gl", tool_name_of(tool_tier_names, gl.tier));
    tj_end(&w);

    /* the kernels: per mode and tier the plan's stages (identity camera), or why it was refused */
    int failures = 0;
    tool_camera cam;
    tool_camera_identity(&cam);
    tj_array(&w, "kernels");
    for (size_t k = 0; k < tool_mode_count; k++) {
        const tool_mode *m = &tool_modes[k];
        tj_object(&w, NULL);
        tj_str(&w, "mode", m->name);
        tj_str(&w, "api", m->api == TG_API_D3D ? "d3d" : "gl");
        tj_array(&w, "plans");
        for (int tier = TG_TIER_EXACT; tier <= TG_TIER_PRECISE; tier++) {
            tg_state st;
            tg_plan *plan;
            tool_mode_state(m, &cam, (tg_tier)tier, &st);
            tg_status ts = tg_plan_create(&st, &plan);
            tj_object(&w, NULL);
            tj_str(&w, "tier", tool_name_of(tool_tier_names, (uint32_t)tier));
            if (ts != TG_OK) {
                tj_null(&w, "stages");
                tj_str(&w, "error", tg_status_str(ts));
                failures++;
            } else {
                tj_split(&w, "stages", tg_plan_describe(plan), ' ');
                tj_null(&w, "error");
                tg_plan_destroy(plan);
            }
            tj_end(&w);
        }
        tj_end(&w);
        tj_end(&w);
    }
    tj_end(&w);

    tool_datadir dd;
    int have = tool_data_dir(&dd) == 0;
    tj_object(&w, "data_dir");
    tj_str(&w, "path", have ? dd.dir : NULL);
    tj_str(&w, "found_as", have ? dd.source : NULL);
    tj_str(&w, "searched", dd.looked);
    tj_end(&w);

    tj_end(&w);
    int bad = tj_finish(&w) != 0 || ferror(f);
    fclose(f);
    if (bad || !buf) {
        tool_error(bad ? "internal error: malformed JSON document" : "out of memory");
        free(buf);
        return TOOL_EXIT_FAIL;
    }
    fwrite(buf, 1, len, stdout);
    free(buf);
    return failures ? TOOL_EXIT_FAIL : TOOL_EXIT_OK;
}

int tool_info(int argc, char **argv)
{
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            printf("Usage: texgen info [--json]\n\n"
                   "Prints the version, the CPU features texgen detected, the ISAs (the one in\n"
                   "use, the best the CPU has, the cap from TEXGEN_ISA, and per ISA whether it\n"
                   "is supported, above the cap or in use), the D3D and GL modes, the policies\n"
                   "with their defaults, each mode's plan stages, and the data directory (where\n"
                   "plan and run find the bundled scenes: texgen run --help).\n"
                   "\n"
                   "  --json   the same as one JSON document (schema: docs/json.md)\n");
            return TOOL_EXIT_OK;
        }
        if (strcmp(argv[i], "--json") == 0) {
            json = 1;
            continue;
        }
        return tool_usage_error("info", "unexpected argument '%s'", argv[i]);
    }
    if (json)
        return info_json();

    printf("texgen %s (header %d.%d.%d)\n\n", tg_version(), TG_VERSION_MAJOR, TG_VERSION_MINOR,
           TG_VERSION_PATCH);

    uint32_t f = tg_cpu_flags(), known = 0;
    printf("CPU features (tg_cpu_flags = 0x%08x):\n  present: ", (unsigned)f);
    int npresent = 0;
    for (size_t k = 0; k < NCPU_FLAGS; k++) {
        known |= cpu_flags[k].bit;
        if (f & cpu_flags[k].bit)
            printf("%s%s", npresent++ ? " " : "", cpu_flags[k].name);
    }
    if (!npresent)
        printf("none");
    printf("\n  absent: ");
    int nabsent = 0;
    for (size_t k = 0; k < NCPU_FLAGS; k++)
        if (!(f & cpu_flags[k].bit))
            printf("%s%s", nabsent++ ? " " : "", cpu_flags[k].name);
    if (!nabsent)
        printf("none");
    if (f & ~known)
        printf("\n  unknown bits: 0x%08x", (unsigned)(f & ~known));
    printf("\n");

    printf("  ISAs the CPU and OS allow:");
    for (const tool_name *n = tool_isa_names; n->name; n++)
        if (flags_allow(f, (tg_isa)n->value))
            printf(" %s", n->name);
    printf("\n");
    print_isas();
    printf("\n");

    print_names("D3D texture-coordinate index modes (eval --tci):", tool_tci_names, 1);
    print_names("D3D texture transform counts (eval --ttff, plus --projected = 0x100):",
                tool_ttff_names, 1);
    print_names("GL texgen modes (eval --texgen / --texgen-s/t/r/q):", tool_gl_names, 1);
    print_names("Precision tiers (--tier):", tool_tier_names, 0);

    tg_state d3d, gl;
    tg_state_init_d3d(&d3d);
    tg_state_init_gl(&gl);
    printf("\nPolicies (eval --<policy> VALUE; defaults from tg_state_init_d3d / _gl):\n");
    for (int i = 0; i < TOOL_POLICY_COUNT; i++) {
        const tool_policy *p = &tool_policies[i];
        if (p->d3d_only)
            printf("  --%-17s %s (D3D only); default: %s\n", p->option, p->what,
                   tool_name_of(p->values, tool_policy_get(&d3d, i)));
        else
            printf("  --%-17s %s; default d3d: %s, gl: %s\n", p->option, p->what,
                   tool_name_of(p->values, tool_policy_get(&d3d, i)),
                   tool_name_of(p->values, tool_policy_get(&gl, i)));
        for (const tool_name *v = p->values; v->name; v++)
            printf("      %-18s %s\n", v->name, v->desc);
    }
    printf("  tier default d3d: %s, gl: %s\n\n", tool_name_of(tool_tier_names, d3d.tier),
           tool_name_of(tool_tier_names, gl.tier));

    int failures = print_kernels();

    tool_datadir dd;
    if (tool_data_dir(&dd) == 0)
        printf("\nData directory: %s (%s)\n", dd.dir, dd.source);
    else
        printf("\nData directory: not found (searched %s)\n", dd.looked);
    return failures ? TOOL_EXIT_FAIL : TOOL_EXIT_OK;
}

static int run_command(int argc, char **argv)
{
    if (argc < 2) {
        fputs(main_help, stderr);
        return TOOL_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "info") == 0)
        return tool_info(argc - 1, argv + 1);
    if (strcmp(cmd, "eval") == 0)
        return tool_eval(argc - 1, argv + 1);
    if (strcmp(cmd, "demo") == 0)
        return tool_demo(argc - 1, argv + 1);
    if (strcmp(cmd, "plan") == 0)
        return tool_plan(argc - 1, argv + 1);
    if (strcmp(cmd, "run") == 0)
        return tool_run(argc - 1, argv + 1);
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("texgen %s\n", tg_version());
        return TOOL_EXIT_OK;
    }
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        if (argc > 2) {
            char help_arg[] = "--help";
            char *sub[3] = {argv[2], help_arg, NULL};
            if (strcmp(argv[2], "info") == 0)
                return tool_info(2, sub);
            if (strcmp(argv[2], "eval") == 0)
                return tool_eval(2, sub);
            if (strcmp(argv[2], "demo") == 0)
                return tool_demo(2, sub);
            if (strcmp(argv[2], "plan") == 0)
                return tool_plan(2, sub);
            if (strcmp(argv[2], "run") == 0)
                return tool_run(2, sub);
            fprintf(stderr, "texgen: unknown command '%s'\n", argv[2]);
            return TOOL_EXIT_USAGE;
        }
        fputs(main_help, stdout);
        return TOOL_EXIT_OK;
    }
    fprintf(stderr, "texgen: unknown command '%s'\n\n", cmd);
    fputs(main_help, stderr);
    return TOOL_EXIT_USAGE;
}

/* TEXGEN_ISA as the library reads it (src/cpu.c): an ISA name in any case; empty is unset. */
static int env_isa_known(const char *v)
{
    if (!*v)
        return 1;
    for (const tool_name *n = tool_isa_names; n->name; n++)
        if (strcasecmp(v, n->name) == 0)
            return 1;
    return 0;
}

/* Every command's standard output is checked here, once, when it ends: a write error (a full
 * disk, a closed descriptor) is an error of the command. */
static int close_stdout(void)
{
    errno = 0;
    int bad = fflush(stdout) != 0;
    int e = errno;
    bad |= ferror(stdout) != 0;
    /* nothing pending and fclose fails with EBADF: stdout was closed and never written */
    if (fclose(stdout) != 0 && !bad && errno != EBADF)
        bad = 1, e = errno;
    if (!bad)
        return 0;
    if (e)
        tool_error("write error on standard output: %s", strerror(e));
    else
        tool_error("write error on standard output");
    return -1;
}

int main(int argc, char **argv)
{
    const char *isa_env = getenv("TEXGEN_ISA");
    if (isa_env && !env_isa_known(isa_env)) {
        char q[TOOL_QUOTE_MAX];
        fprintf(stderr,
                "texgen: warning: TEXGEN_ISA='%s' is not an ISA name (scalar, sse2, avx2, "
                "avx512); ignored\n",
                tool_quote(isa_env, strlen(isa_env), q, sizeof q));
    }
    int rc = run_command(argc, argv);
    if (close_stdout() != 0 && rc == TOOL_EXIT_OK)
        rc = TOOL_EXIT_FAIL;
    /* a failed run removes the (empty) --out folders it created; a successful one keeps them */
    if (rc == TOOL_EXIT_OK)
        sc_out_keep_dirs();
    else
        sc_out_remove_dirs();
    return rc;
}
