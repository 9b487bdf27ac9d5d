/* args.c - the tool's messages, option scanner, number parsing and names of texgen's values. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tool.h"

void tool_error(const char *fmt, ...)
{
    va_list ap;
    fputs("texgen: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int tool_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "texgen %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'texgen %s --help'.\n", cmd);
    return TOOL_EXIT_USAGE;
}

const char *tool_quote(const char *s, size_t len, char *buf, size_t n)
{
    size_t o = 0;
    size_t lim = len > 40 ? 40 : len;
    for (size_t k = 0; k < lim && o + 5 < n; k++) {
        unsigned char c = (unsigned char)s[k];
        if (c >= 0x20 && c < 0x7f)
            buf[o++] = (char)c;
        else
            o += (size_t)snprintf(buf + o, n - o, "\\x%02x", c);
    }
    if (lim < len && o + 4 <= n) {
        memcpy(buf + o, "...", 3);
        o += 3;
    }
    buf[o < n ? o : n - 1] = '\0';
    return buf;
}

/* ------------------------------------------------------------------------------------------ */
/* Names. */

const tool_name tool_api_names[] = {
    {"d3d", TG_API_D3D, "Direct3D 7-9 fixed function (row vectors, left-handed camera)"},
    {"gl", TG_API_GL, "OpenGL 1.x fixed function (column vectors, right-handed eye space)"},
    {NULL, 0, NULL},
};

const tool_name tool_tci_names[] = {
    {"passthru", TG_TCI_PASSTHRU, "D3DTSS_TCI_PASSTHRU: the input texcoord, padded"},
    {"normal", TG_TCI_CAMERASPACENORMAL, "D3DTSS_TCI_CAMERASPACENORMAL: (N, 1)"},
    {"position", TG_TCI_CAMERASPACEPOSITION, "D3DTSS_TCI_CAMERASPACEPOSITION: (P.xyz, 1)"},
    {"reflection", TG_TCI_CAMERASPACEREFLECTIONVECTOR,
     "D3DTSS_TCI_CAMERASPACEREFLECTIONVECTOR: (R, 1)"},
    {"spheremap", TG_TCI_SPHEREMAP, "D3DTSS_TCI_SPHEREMAP (D3D9), formula per --spheremap"},
    {"sdk-spheremap", TG_TCI_SDK_SPHEREMAP,
     "texgen extension: the DX7 SDK sample's mapping, without the z-check"},
    {"legacy-sdk-spheremap", TG_TCI_LEGACY_SDK_SPHEREMAP,
     "texgen extension: the SDK loop verbatim, skips nz' > 0 (= --legacy-sdk-loop)"},
    {NULL, 0, NULL},
};

const tool_name tool_ttff_names[] = {
    {"disable", TG_TTFF_DISABLE, "D3DTTFF_DISABLE: no texture transform"},
    {"count1", TG_TTFF_COUNT1, "D3DTTFF_COUNT1 (per --count1)"},
    {"count2", TG_TTFF_COUNT2, "D3DTTFF_COUNT2"},
    {"count3", TG_TTFF_COUNT3, "D3DTTFF_COUNT3"},
    {"count4", TG_TTFF_COUNT4, "D3DTTFF_COUNT4"},
    {NULL, 0, NULL},
};

const tool_name tool_gl_names[] = {
    {"none", TG_GL_NONE, "texgen disabled: the input texcoord component"},
    {"eye-linear", TG_GL_EYE_LINEAR, "GL_EYE_LINEAR: eye_plane . P"},
    {"object-linear", TG_GL_OBJECT_LINEAR, "GL_OBJECT_LINEAR: object_plane . p"},
    {"sphere", TG_GL_SPHERE_MAP, "GL_SPHERE_MAP (S, T only)"},
    {"normal", TG_GL_NORMAL_MAP, "GL_NORMAL_MAP (S, T, R only)"},
    {"reflection", TG_GL_REFLECTION_MAP, "GL_REFLECTION_MAP (S, T, R only)"},
    {NULL, 0, NULL},
};

const tool_name tool_tier_names[] = {
    {"exact", TG_TIER_EXACT, "no FMA, IEEE sqrt/div, Mesa's float order, bit-identical on every ISA"},
    {"fast", TG_TIER_FAST, "FMA, rsqrt estimate + one Newton-Raphson step"},
    {"approx", TG_TIER_APPROX, "raw rsqrt/rcp estimates"},
    {"precise", TG_TIER_PRECISE, "per-vertex arithmetic in double, rounded once; bit-identical"},
    {NULL, 0, NULL},
};

const tool_name tool_isa_names[] = {
    {"scalar", TG_ISA_SCALAR, "portable C, the exact reference"},
    {"sse2", TG_ISA_SSE2, "SSE2, 4 lanes"},
    {"avx2", TG_ISA_AVX2, "AVX2 + FMA, 8 lanes"},
    {"avx512", TG_ISA_AVX512, "AVX-512 F, VL, DQ, 16 lanes"},
    {NULL, 0, NULL},
};

int tool_parse_isa(const char *cmd, const char *arg, tg_isa *out)
{
    uint32_t v;
    if (tool_lookup(tool_isa_names, arg, &v) != 0) {
        char list[64], q[TOOL_QUOTE_MAX];
        tool_name_list(tool_isa_names, list, sizeof list);
        return tool_usage_error(cmd, "--isa: unknown ISA '%s' (expected %s)",
                                tool_quote(arg, strlen(arg), q, sizeof q), list);
    }
    *out = (tg_isa)v;
    return 0;
}

int tool_require_isa(tg_isa isa)
{
    if (tg_isa_supported(isa))
        return 0;
    tool_error("--isa %s: this CPU does not support %s (best: %s)", tg_isa_name(isa),
               tg_isa_name(isa), tg_isa_name(tg_isa_best()));
    return TOOL_EXIT_FAIL;
}

int tool_plan_force_isa(tg_plan *plan, tg_isa isa)
{
    tg_status s = tg_plan_set_isa(plan, isa);
    if (s == TG_OK)
        return 0;
    if (s == TG_ERR_UNSUPPORTED && tool_require_isa(isa) != 0)
        return TOOL_EXIT_FAIL; /* the refusal has been printed */
    tool_error("--isa %s: tg_plan_set_isa: %s", tg_isa_name(isa), tg_status_str(s));
    return TOOL_EXIT_FAIL;
}

static const tool_name spheremap_names[] = {
    {"lh-mirror", TG_SPHEREMAP_LH_MIRROR, "GL mirrored for LH space (SwiftShader), (u,v,1,0)"},
    {"gl-verbatim", TG_SPHEREMAP_GL_VERBATIM, "GL formula verbatim (Wine, DXVK), (u,v,0,1)"},
    {NULL, 0, NULL},
};
static const tool_name nonlocal_names[] = {
    {"minus-z", TG_NONLOCAL_VIEWER_MINUS_Z, "viewer at -z infinity: R = I - 2NzN (SwiftShader)"},
    {"doc", TG_NONLOCAL_DOC_FORMULA, "the documented R = 2NzN - I"},
    {"as-local", TG_NONLOCAL_AS_LOCAL, "LOCALVIEWER ignored, always local (Wine, DXVK)"},
    {NULL, 0, NULL},
};
static const tool_name count1_names[] = {
    {"no-transform", TG_COUNT1_NO_TRANSFORM, "COUNT1 acts like DISABLE (Wine, DXVK, NVIDIA)"},
    {"transform", TG_COUNT1_TRANSFORM, "matrix applied, first result kept (AMD)"},
    {NULL, 0, NULL},
};
static const tool_name blend_normal_names[] = {
    {"inverse-transpose", TG_BLEND_NORMAL_INVERSE_TRANSPOSE,
     "per-matrix (World_i*View)^-T (docs, SwiftShader)"},
    {"plain-3x3", TG_BLEND_NORMAL_PLAIN_3X3, "plain 3x3 of World_i*View (Wine, DXVK)"},
    {NULL, 0, NULL},
};
static const tool_name singular_names[] = {
    {"plain-3x3", TG_SINGULAR_PLAIN_3X3, "plain 3x3 (reported native D3D9)"},
    {"identity", TG_SINGULAR_IDENTITY, "identity (DXVK, Mesa)"},
    {NULL, 0, NULL},
};
static const tool_name position_names[] = {
    {"raw", TG_POSITION_RAW, "P.xyz as transformed (DXVK, Mesa)"},
    {"divide-w", TG_POSITION_DIVIDE_W, "P.xyz / P.w (Wine)"},
    {NULL, 0, NULL},
};
static const tool_name projected_names[] = {
    {"divide", TG_PROJECTED_DIVIDE, "divide by the last component, write it as 1"},
    {"keep", TG_PROJECTED_KEEP, "write the undivided components"},
    {NULL, 0, NULL},
};

const tool_policy tool_policies[TOOL_POLICY_COUNT] = {
    {"spheremap", spheremap_names, "D3D9 SPHEREMAP formula", 1},
    {"nonlocal", nonlocal_names, "reflection vector with LOCALVIEWER FALSE", 1},
    {"count1", count1_names, "D3DTTFF_COUNT1 without PROJECTED", 1},
    {"blend-normal", blend_normal_names, "how blended normals are transformed", 1},
    {"singular", singular_names, "normal matrix when World*View / modelview is singular", 0},
    {"position", position_names, "CAMERASPACEPOSITION when camera-space w != 1", 1},
    {"projected-policy", projected_names, "D3DTTFF_PROJECTED with COUNTn", 1},
};

uint32_t tool_policy_get(const tg_state *st, int i)
{
    switch (i) {
    case 0:
        return (uint32_t)st->spheremap;
    case 1:
        return (uint32_t)st->nonlocal;
    case 2:
        return (uint32_t)st->count1;
    case 3:
        return (uint32_t)st->blend_normal;
    case 4:
        return (uint32_t)st->singular;
    case 5:
        return (uint32_t)st->position;
    default:
        return (uint32_t)st->projected;
    }
}

void tool_policy_set(tg_state *st, int i, uint32_t v)
{
    switch (i) {
    case 0:
        st->spheremap = (tg_spheremap_policy)v;
        break;
    case 1:
        st->nonlocal = (tg_nonlocal_policy)v;
        break;
    case 2:
        st->count1 = (tg_count1_policy)v;
        break;
    case 3:
        st->blend_normal = (tg_blend_normal_policy)v;
        break;
    case 4:
        st->singular = (tg_singular_policy)v;
        break;
    case 5:
        st->position = (tg_position_policy)v;
        break;
    default:
        st->projected = (tg_projected_policy)v;
        break;
    }
}

int tool_lookup(const tool_name *t, const char *s, uint32_t *out)
{
    for (; t->name; t++) {
        if (strcmp(t->name, s) == 0) {
            *out = t->value;
            return 0;
        }
    }
    return -1;
}

const char *tool_name_of(const tool_name *t, uint32_t v)
{
    for (; t->name; t++)
        if (t->value == v)
            return t->name;
    return "?";
}

void tool_name_list(const tool_name *t, char *buf, size_t n)
{
    size_t used = 0;
    if (n == 0)
        return;
    buf[0] = '\0';
    for (const tool_name *e = t; e->name; e++) {
        int w = snprintf(buf + used, n - used, "%s%s", e == t ? "" : "|", e->name);
        if (w < 0 || (size_t)w >= n - used)
            return;
        used += (size_t)w;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Numbers. */

/* The token starting at s (up to a blank or a comma), quoted for a message. */
static const char *token(const char *s, char *buf, size_t n)
{
    size_t k = strcspn(s, " \t\r\n\v\f,");
    if (k == 0 && *s)
        k = 1;
    return tool_quote(s, k, buf, n);
}

/* 1 if the number strtof read from [s, e) has a nonzero digit in its significand (decimal
 * digits before the exponent 'e', or hex digits after "0x" before 'p'), 0 for an exact zero. */
static int significand_nonzero(const char *s, const char *e)
{
    const char *p = s;
    if (p < e && (*p == '+' || *p == '-'))
        p++;
    int hex = e - p > 2 && p[0] == '0' && (p[1] == 'x' || p[1] == 'X');
    if (hex)
        p += 2;
    for (; p < e; p++) {
        char c = *p;
        if (hex ? (c == 'p' || c == 'P') : (c == 'e' || c == 'E'))
            break;
        if (c != '0' && c != '.')
            return 1;
    }
    return 0;
}

int tool_parse_float(const char *s, char **end, float *out, char *err, size_t errlen)
{
    char q[TOOL_QUOTE_MAX];
    while (*s == ' ' || *s == '\t')
        s++;
    errno = 0;
    char *e;
    float v = strtof(s, &e);
    if (e == s) {
        if (*s == '\0')
            snprintf(err, errlen, "missing number");
        else
            snprintf(err, errlen, "'%s' is not a number", token(s, q, sizeof q));
        return -1;
    }
    if (!isfinite(v)) {
        tool_quote(s, (size_t)(e - s), q, sizeof q);
        if (errno == ERANGE)
            snprintf(err, errlen, "'%s' is out of float range (overflows to infinity)", q);
        else
            snprintf(err, errlen, "'%s' is not finite", q);
        return -1;
    }
    /* Underflow is treated like overflow: a number too small for a float is an error, not a
     * silent 0. A value in the subnormal range that rounds to a nonzero float is that float (the
     * correctly rounded value; texgen handles denormal vectors). Zero is decided from the digits
     * of the significand, not from errno: "0", "-0", "0e5" and "0x0p-9999" are exact zeros. */
    if (v == 0.0f && significand_nonzero(s, e)) {
        tool_quote(s, (size_t)(e - s), q, sizeof q);
        snprintf(err, errlen, "'%s' is too small for a float (underflows to 0)", q);
        return -1;
    }
    *end = e;
    *out = v;
    return 0;
}

int tool_parse_list(const char *s, float *out, size_t n, char *err, size_t errlen)
{
    size_t got = 0;
    const char *p = s;
    for (;;) {
        float v;
        char *e;
        if (got == n) {
            /* Count what is left so the message says how many were given. */
            size_t extra = 0;
            for (const char *q = p; *q; q++)
                extra += *q == ',';
            snprintf(err, errlen, "expected %zu comma-separated numbers, got %zu", n,
                     n + extra + 1);
            return -1;
        }
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == ',' || *p == '\0') {
            snprintf(err, errlen, "expected %zu comma-separated numbers, number %zu is empty", n,
                     got + 1);
            return -1;
        }
        if (tool_parse_float(p, &e, &v, err, errlen) != 0)
            return -1;
        out[got++] = v;
        while (*e == ' ' || *e == '\t')
            e++;
        if (*e == '\0')
            break;
        if (*e != ',') {
            char q[TOOL_QUOTE_MAX];
            snprintf(err, errlen, "unexpected '%s' after number %zu", token(e, q, sizeof q), got);
            return -1;
        }
        p = e + 1;
    }
    if (got != n) {
        snprintf(err, errlen, "expected %zu comma-separated numbers, got %zu", n, got);
        return -1;
    }
    return 0;
}

int tool_parse_uint(const char *s, unsigned long lo, unsigned long hi, unsigned long *out,
                    char *err, size_t errlen)
{
    char q[TOOL_QUOTE_MAX];
    char *e;
    tool_quote(s, strlen(s), q, sizeof q);
    /* strtoul accepts a sign and wraps negative values around: require a digit first. */
    if (*s < '0' || *s > '9') {
        snprintf(err, errlen, "'%s' is not a whole number", q);
        return -1;
    }
    errno = 0;
    unsigned long v = strtoul(s, &e, 10);
    if (*e != '\0') {
        snprintf(err, errlen, "'%s' is not a whole number", q);
        return -1;
    }
    if (errno == ERANGE || v < lo || v > hi) {
        snprintf(err, errlen, "'%s' is outside %lu..%lu", q, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Options. */

int tool_getopt(const char *cmd, const tool_opt *opts, int argc, char **argv, int *i,
                const char **arg)
{
    const char *a = argv[*i];
    char q[TOOL_QUOTE_MAX];
    if (a[0] != '-' || a[1] != '-' || a[2] == '\0') {
        tool_usage_error(cmd, "unexpected argument '%s'", tool_quote(a, strlen(a), q, sizeof q));
        return -1;
    }
    const char *name = a + 2;
    const char *eq = strchr(name, '=');
    size_t len = eq ? (size_t)(eq - name) : strlen(name);
    for (int k = 0; opts[k].name; k++) {
        if (strlen(opts[k].name) != len || strncmp(opts[k].name, name, len) != 0)
            continue;
        if (!opts[k].has_arg) {
            if (eq) {
                tool_usage_error(cmd, "option '--%s' takes no value", opts[k].name);
                return -1;
            }
            *arg = NULL;
            *i += 1;
            return k;
        }
        if (eq) {
            *arg = eq + 1;
            *i += 1;
        } else if (*i + 1 < argc) {
            *arg = argv[*i + 1];
            *i += 2;
        } else {
            tool_usage_error(cmd, "option '--%s' needs a value", opts[k].name);
            return -1;
        }
        return k;
    }
    tool_usage_error(cmd, "unknown option '--%s'", tool_quote(name, len, q, sizeof q));
    return -1;
}
