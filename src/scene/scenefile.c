/* scenefile.c - scene files: libconfig parsing, checking with file:line errors, and the small
 * amount of math a scene description implies (camera path, world and bone matrices, the
 * composed texture matrix). The format is documented in docs/scene-format.md. */
#include "scenefile.h"

#include <errno.h>
#include <fcntl.h>
#include <libconfig.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PI 3.14159265358979323846

/* ---------------------------------------------------------------------------------------------
 * Names of enum values.
 */

typedef struct name_value {
    const char *name;
    uint32_t value;
} name_value;

static const name_value tci_names[] = {
    {"passthru", TG_TCI_PASSTHRU},
    {"cameraspacenormal", TG_TCI_CAMERASPACENORMAL},
    {"cameraspaceposition", TG_TCI_CAMERASPACEPOSITION},
    {"cameraspacereflectionvector", TG_TCI_CAMERASPACEREFLECTIONVECTOR},
    {"spheremap", TG_TCI_SPHEREMAP},
    {"sdk_spheremap", TG_TCI_SDK_SPHEREMAP},
    {"legacy_sdk_spheremap", TG_TCI_LEGACY_SDK_SPHEREMAP},
    {NULL, 0},
};

static const name_value gl_mode_names[] = {
    {"none", TG_GL_NONE},
    {"eye_linear", TG_GL_EYE_LINEAR},
    {"object_linear", TG_GL_OBJECT_LINEAR},
    {"sphere_map", TG_GL_SPHERE_MAP},
    {"normal_map", TG_GL_NORMAL_MAP},
    {"reflection_map", TG_GL_REFLECTION_MAP},
    {NULL, 0},
};

static const name_value api_names[] = {{"d3d", TG_API_D3D}, {"gl", TG_API_GL}, {NULL, 0}};

static const name_value tier_names[] = {
    {"exact", TG_TIER_EXACT},     {"fast", TG_TIER_FAST}, {"approx", TG_TIER_APPROX},
    {"precise", TG_TIER_PRECISE}, {NULL, 0}};

static const name_value mesh_kind_names[] = {
    {"teapot", SC_MESH_TEAPOT},     {"torus", SC_MESH_TORUS}, {"sphere", SC_MESH_SPHERE},
    {"cylinder", SC_MESH_CYLINDER}, {"obj", SC_MESH_OBJ},     {NULL, 0},
};

static const name_value texop_names[] = {
    {"identity", SC_TEXOP_IDENTITY},
    {"article", SC_TEXOP_ARTICLE},
    {"trim", SC_TEXOP_TRIM},
    {"tile", SC_TEXOP_TILE},
    {"ellipse", SC_TEXOP_ELLIPSE},
    {"matrix", SC_TEXOP_MATRIX},
    {"scroll", SC_TEXOP_SCROLL},
    {NULL, 0},
};

static const name_value image_names[] = {
    {"envmap", SC_IMAGE_ENVMAP}, {"checker", SC_IMAGE_CHECKER}, {NULL, 0}};

static const name_value placement_names[] = {
    {"system", SC_PLACEMENT_SYSTEM},
    {"write_combined", SC_PLACEMENT_WRITE_COMBINED},
    {"video", SC_PLACEMENT_VIDEO},
    {NULL, 0},
};

static const name_value geometry_names[] = {
    {"static", SC_GEOMETRY_STATIC}, {"dynamic", SC_GEOMETRY_DYNAMIC}, {NULL, 0}};

static const name_value passthru_names[] = {
    {"uv", SC_PASSTHRU_UV}, {"normal", SC_PASSTHRU_NORMAL}, {NULL, 0}};

/* Policies: the suffixes of the enum names in texgen.h. */
static const name_value spheremap_names[] = {
    {"lh_mirror", TG_SPHEREMAP_LH_MIRROR}, {"gl_verbatim", TG_SPHEREMAP_GL_VERBATIM}, {NULL, 0}};
static const name_value nonlocal_names[] = {{"minus_z", TG_NONLOCAL_VIEWER_MINUS_Z},
                                            {"doc", TG_NONLOCAL_DOC_FORMULA},
                                            {"as_local", TG_NONLOCAL_AS_LOCAL},
                                            {NULL, 0}};
static const name_value count1_names[] = {
    {"no_transform", TG_COUNT1_NO_TRANSFORM}, {"transform", TG_COUNT1_TRANSFORM}, {NULL, 0}};
static const name_value blend_normal_names[] = {
    {"inverse_transpose", TG_BLEND_NORMAL_INVERSE_TRANSPOSE},
    {"plain_3x3", TG_BLEND_NORMAL_PLAIN_3X3},
    {NULL, 0}};
static const name_value singular_names[] = {
    {"plain_3x3", TG_SINGULAR_PLAIN_3X3}, {"identity", TG_SINGULAR_IDENTITY}, {NULL, 0}};
static const name_value position_names[] = {
    {"raw", TG_POSITION_RAW}, {"divide_w", TG_POSITION_DIVIDE_W}, {NULL, 0}};
static const name_value projected_names[] = {
    {"divide", TG_PROJECTED_DIVIDE}, {"keep", TG_PROJECTED_KEEP}, {NULL, 0}};

static const char *name_of(const name_value *t, uint32_t v)
{
    for (; t->name; t++)
        if (t->value == v)
            return t->name;
    return "?";
}

const char *sc_tci_name(uint32_t tci)
{
    return name_of(tci_names, tci);
}

const char *sc_gl_mode_name(uint32_t mode)
{
    return name_of(gl_mode_names, mode);
}

const char *sc_mesh_kind_name(sc_mesh_kind k)
{
    return name_of(mesh_kind_names, (uint32_t)k);
}

const char *sc_texop_name(sc_texop_kind k)
{
    return name_of(texop_names, (uint32_t)k);
}

const char *sc_image_name(sc_image_kind k)
{
    return name_of(image_names, (uint32_t)k);
}

/* ---------------------------------------------------------------------------------------------
 * Error reporting and typed access to settings.
 */

struct lits;

typedef struct ctx {
    const char *path;
    char *err;
    size_t errlen;
    sc_scene *s;
    struct lits *lits; /* the integer literals libconfig does not keep (below) */
} ctx;

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int
fail(ctx *c, const config_setting_t *at, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    const char *file = at ? config_setting_source_file(at) : NULL;
    unsigned line = at ? config_setting_source_line(at) : 1u;
    if (line == 0)
        line = 1; /* the root group: the file as a whole */
    if (c->err && c->errlen)
        snprintf(c->err, c->errlen, "%s:%u: %s", file ? file : c->path, line, msg);
    return -1;
}

typedef struct range {
    double lo, hi;
    int lo_open, hi_open;
} range;

static const range ANY = {-1e6, 1e6, 0, 0};
static const range POSITIVE = {0.0, 1e6, 1, 0};

static int in_range(double v, range r)
{
    if (r.lo_open ? !(v > r.lo) : !(v >= r.lo))
        return 0;
    if (r.hi_open ? !(v < r.hi) : !(v <= r.hi))
        return 0;
    return 1;
}

static int range_fail(ctx *c, const config_setting_t *m, const char *what, double v, range r)
{
    return fail(c, m, "%s = %g is out of range %c%g, %g%c", what, v, r.lo_open ? '(' : '[', r.lo,
                r.hi, r.hi_open ? ')' : ']');
}

static int is_number(const config_setting_t *m)
{
    int t = config_setting_type(m);
    return t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64 || t == CONFIG_TYPE_FLOAT;
}

static int is_integer(const config_setting_t *m)
{
    int t = config_setting_type(m);
    return t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64;
}

/* ---------------------------------------------------------------------------------------------
 * Integer literals as written.
 *
 * libconfig 1.5 narrows integer literals in its scanner, before any setting exists: one
 * without an L suffix is kept in an int, so 4000000000 reads as -294967296 and 4294967616 as
 * 320 (in range: it would pass any check); a hex literal without L likewise (0xFFFFFFFF reads
 * as -1); with L, a decimal beyond 64 bits saturates and a hex one above 0x7FFF...F wraps.
 * So the loader scans the text itself (scan_literals: the scene file and its @include files,
 * tokenized as libconfig's scanner does) for every integer literal whose value libconfig does
 * not keep, and records it under the file and line libconfig gives the setting that holds it
 * (a scalar setting: the line of its name; an element of an array or list: its own line),
 * with the value libconfig reads. int_value, the one reader of integer settings, looks every
 * integer setting up there: range checks see the value as written, and messages show it as
 * written. A recorded literal that no setting read is reported after the parse.
 */

#define LIT_TEXT_MAX 40
#define INCLUDE_DEPTH_MAX 10 /* libconfig 1.5's nesting limit */

typedef struct lit {
    const char *file;        /* NULL: the scene file; else the @include name as written */
    unsigned line;           /* the line libconfig gives the setting */
    unsigned own_line;       /* the literal's own line */
    long long read_as;       /* the value libconfig reads */
    long long v;             /* the value as written, saturated to the long long range */
    double d;                /* the value as written, rounded to double */
    int beyond;              /* the value as written is outside the long long range */
    int used;                /* a setting was read from it */
    char text[LIT_TEXT_MAX]; /* as written (shortened with "..." if longer) */
} lit;

/* Recorded literals at most: a valid scene has none (each one fails its range check). */
#define LITS_MAX 256

typedef struct lits {
    lit *v;
    size_t n, cap;
    lit overflow; /* the first literal past LITS_MAX */
    int has_overflow;
    char **names; /* @include names (the lit.file strings) */
    size_t nnames, capnames;
    int nomem;
    /* the first @include that cannot be read (libconfig 1.5's scanner exits the process on a
     * directory: "input in flex scanner failed"), refused before libconfig sees it */
    int inc_errno, inc_line;
    const char *inc_in; /* the file it stands in: NULL for the scene file */
    char inc_name[SC_PATH_MAX];
} lits;

static void lits_free(lits *L)
{
    free(L->v);
    for (size_t i = 0; i < L->nnames; i++)
        free(L->names[i]);
    free(L->names);
    memset(L, 0, sizeof *L);
}

static int is_digit(int ch)
{
    return ch >= '0' && ch <= '9';
}

static int is_xdigit(int ch)
{
    return is_digit(ch) || ((ch | 0x20) >= 'a' && (ch | 0x20) <= 'f');
}

static int is_name_start(int ch)
{
    return ((ch | 0x20) >= 'a' && (ch | 0x20) <= 'z') || ch == '*';
}

static int is_name_char(int ch)
{
    return is_name_start(ch) || is_digit(ch) || ch == '-' || ch == '_';
}

/* An integer literal text[0..len) of libconfig's kinds [-+]?[0-9]+, [-+]?[0-9]+L(L)?,
 * 0[Xx][0-9A-Fa-f]+, 0[Xx][0-9A-Fa-f]+L(L)?: record it if libconfig does not keep its value. */
static void record_literal(lits *L, const char *file, unsigned line, unsigned own_line,
                           const char *text, size_t len, int hex, int suffix_l)
{
    char buf[512];
    size_t dl = len - (size_t)suffix_l; /* without the L or LL */
    int too_long = dl >= sizeof buf;    /* over 500 digits: beyond every range anyway */
    memcpy(buf, text, too_long ? sizeof buf - 1 : dl);
    buf[too_long ? sizeof buf - 1 : dl] = 0;
    /* the value as written (v saturated), and what libconfig reads: atoi / strtoul kept in an
     * int without L, atoll / strtoull (saturating, the 64 bits as signed) with L */
    long long v, read_as;
    double d = 0.0;
    int over, fits32;
    errno = 0;
    if (hex) {
        unsigned long long u = strtoull(buf, NULL, 16);
        over = too_long || errno == ERANGE || u > (unsigned long long)LLONG_MAX;
        for (const char *q = buf + 2; *q; q++)
            d = d * 16.0 + (double)(is_digit(*q) ? *q - '0' : (*q | 0x20) - 'a' + 10);
        v = over ? LLONG_MAX : (long long)u;
        fits32 = !over && u <= 0x7FFFFFFFull;
        if (suffix_l)
            read_as = u > (unsigned long long)LLONG_MAX ? -(long long)~u - 1 : (long long)u;
        else
            read_as = (long long)(int32_t)(uint32_t)(u & 0xFFFFFFFFull);
    } else {
        v = strtoll(buf, NULL, 10);
        over = too_long || errno == ERANGE;
        d = strtod(buf, NULL);
        fits32 = !over && v >= INT32_MIN && v <= INT32_MAX;
        if (suffix_l)
            read_as = v;
        else
            read_as = (long long)(int32_t)(uint32_t)((unsigned long long)v & 0xFFFFFFFFull);
    }
    if (suffix_l ? !over : fits32)
        return; /* libconfig keeps it */
    lit *e = &L->overflow;
    if (L->n == LITS_MAX) {
        if (L->has_overflow)
            return;
        L->has_overflow = 1; /* the load fails: the first of the rest is reported */
    } else {
        if (L->n == L->cap) {
            size_t cap = L->cap ? 2 * L->cap : 8;
            lit *nv = realloc(L->v, cap * sizeof *nv);
            if (!nv) {
                L->nomem = 1;
                return;
            }
            L->v = nv, L->cap = cap;
        }
        e = &L->v[L->n++];
    }
    memset(e, 0, sizeof *e);
    e->file = file, e->line = line, e->own_line = own_line;
    e->read_as = read_as, e->v = v, e->d = d, e->beyond = over;
    if (len < sizeof e->text) {
        memcpy(e->text, text, len);
    } else {
        memcpy(e->text, text, sizeof e->text - 4);
        memcpy(e->text + sizeof e->text - 4, "...", 4);
    }
}

static int read_whole(const char *path, char **buf, size_t *len);

/* The length of the number token at t[0..n) (t[0] is a digit, a sign or '.'), 0 if there is
 * none (a lone sign), as libconfig's scanner takes the longest match; *kind: 0 float, 1 decimal
 * integer, 2 hex integer; *suffix_l: the length of an L or LL suffix. */
static size_t number_token(const char *t, size_t n, int *kind, int *suffix_l)
{
    size_t q = 0;
    *suffix_l = 0;
    if (t[0] == '+' || t[0] == '-')
        q = 1;
    if (q == 0 && n > 2 && t[0] == '0' && (t[1] | 0x20) == 'x' && is_xdigit((unsigned char)t[2])) {
        size_t r = 2;
        while (r < n && is_xdigit((unsigned char)t[r]))
            r++;
        if (r < n && t[r] == 'L')
            r++, (*suffix_l)++;
        if (*suffix_l && r < n && t[r] == 'L')
            r++, (*suffix_l)++;
        *kind = 2;
        return r;
    }
    size_t r = q;
    while (r < n && is_digit((unsigned char)t[r]))
        r++;
    size_t digits = r - q, flen = 0;
    size_t f = r;
    int dot = f < n && t[f] == '.';
    if (dot) {
        f++;
        while (f < n && is_digit((unsigned char)t[f]))
            f++;
    }
    if ((dot || digits) && f < n && (t[f] | 0x20) == 'e') {
        size_t g = f + 1;
        if (g < n && (t[g] == '+' || t[g] == '-'))
            g++;
        if (g < n && is_digit((unsigned char)t[g])) {
            while (g < n && is_digit((unsigned char)t[g]))
                g++;
            f = g;
            dot = 1; /* an exponent makes a float too */
        }
    }
    if (dot)
        flen = f;
    size_t ilen = 0;
    if (digits) {
        ilen = r;
        if (ilen < n && t[ilen] == 'L')
            ilen++, (*suffix_l)++;
        if (*suffix_l && ilen < n && t[ilen] == 'L')
            ilen++, (*suffix_l)++;
    }
    if (flen > ilen) {
        *kind = 0;
        *suffix_l = 0;
        return flen;
    }
    *kind = 1;
    return ilen;
}

/* Tokenize t[0..n) (file: NULL for the scene file, else its @include name) as libconfig 1.5's
 * scanner does, recording the literals it does not keep; @include files are read from dir. */
static void scan_literals(lits *L, const char *file, const char *t, size_t n, const char *dir,
                          int depth)
{
    unsigned line = 1, name_line = 0;
    enum { NONE, NAME, EQUALS } state = NONE;
    int line_start = 1; /* only blanks since the start of the line */
    size_t p = 0;
    while (p < n) {
        unsigned char ch = (unsigned char)t[p];
        if (ch == '\n') {
            line++, p++, line_start = 1;
            continue;
        }
        if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f') {
            p++;
            continue;
        }
        int at_line_start = line_start;
        line_start = 0;
        if (ch == '#' || (ch == '/' && p + 1 < n && t[p + 1] == '/')) {
            while (p < n && t[p] != '\n')
                p++;
        } else if (ch == '/' && p + 1 < n && t[p + 1] == '*') {
            p += 2;
            while (p < n && !(t[p] == '*' && p + 1 < n && t[p + 1] == '/'))
                line += t[p++] == '\n';
            p = p < n ? p + 2 : n;
        } else if (ch == '"') {
            for (p++; p < n && t[p] != '"'; p++) {
                if (t[p] == '\\' && p + 1 < n)
                    p++;
                line += t[p] == '\n';
            }
            p = p < n ? p + 1 : n;
            state = NONE;
        } else if (ch == '@' && at_line_start && n - p > 9 && memcmp(t + p, "@include", 8) == 0 &&
                   (t[p + 8] == ' ' || t[p + 8] == '\t')) {
            size_t q = p + 8;
            while (q < n && (t[q] == ' ' || t[q] == '\t'))
                q++;
            if (q >= n || t[q] != '"') {
                p++; /* not an include: '@' is garbage to libconfig */
                state = NONE;
                continue;
            }
            char name[SC_PATH_MAX];
            size_t k = 0;
            for (q++; q < n && t[q] != '"'; q++) {
                if (t[q] == '\\' && q + 1 < n && (t[q + 1] == '\\' || t[q + 1] == '"'))
                    q++;
                line += t[q] == '\n';
                if (k + 1 < sizeof name)
                    name[k++] = t[q];
            }
            name[k] = 0;
            p = q < n ? q + 1 : n;
            state = NONE;
            /* libconfig 1.5 opens "<include dir>/<name>" and names the file <name> */
            char full[2 * SC_PATH_MAX + 2];
            char *text = NULL, *key = NULL;
            size_t tl = 0;
            snprintf(full, sizeof full, "%s/%s", dir, name);
            if (depth + 1 >= INCLUDE_DEPTH_MAX)
                continue; /* libconfig reports it */
            /* only regular files: a FIFO or a terminal would block the load (libconfig opens
             * the name as given; an include dir of /proc/self/fd makes "2" standard error) */
            struct stat ist;
            int re = stat(full, &ist) != 0 ? errno
                     : S_ISDIR(ist.st_mode) ? EISDIR
                     : !S_ISREG(ist.st_mode) ? -1
                                             : read_whole(full, &text, &tl);
            if (re != 0) {
                if (!L->inc_errno) {
                    L->inc_errno = re;
                    L->inc_line = line;
                    L->inc_in = file;
                    memcpy(L->inc_name, name, k + 1);
                }
                continue;
            }
            if (L->nnames == L->capnames) {
                size_t cap = L->capnames ? 2 * L->capnames : 4;
                char **nn = realloc(L->names, cap * sizeof *nn);
                if (nn)
                    L->names = nn, L->capnames = cap;
            }
            if (L->nnames < L->capnames && (key = malloc(k + 1)) != NULL) {
                memcpy(key, name, k + 1);
                L->names[L->nnames++] = key;
                scan_literals(L, key, text, tl, dir, depth + 1);
            } else {
                L->nomem = 1;
            }
            free(text);
        } else if (is_name_start(ch)) {
            while (p < n && is_name_char((unsigned char)t[p]))
                p++;
            name_line = line;
            state = NAME;
        } else if (ch == '=' || ch == ':') {
            state = state == NAME ? EQUALS : NONE;
            p++;
        } else if (is_digit(ch) || ch == '+' || ch == '-' || ch == '.') {
            int kind, suffix_l;
            size_t len = number_token(t + p, n - p, &kind, &suffix_l);
            if (len == 0) {
                p++; /* a lone sign */
            } else {
                if (kind)
                    record_literal(L, file, state == EQUALS ? name_line : line, line, t + p, len,
                                   kind == 2, suffix_l);
                p += len;
            }
            state = NONE;
        } else {
            p++;
            state = NONE;
        }
    }
}

/* An integer setting's value as written. */
typedef struct intval {
    long long v;             /* saturated to the long long range */
    double d;                /* rounded to double */
    int beyond;              /* outside the long long range */
    char text[LIT_TEXT_MAX]; /* as written (a recorded literal's text, else v in decimal) */
} intval;

static int same_file(const char *a, const char *b)
{
    return a == b || (a && b && strcmp(a, b) == 0);
}

/* The one reader of integer settings (m is CONFIG_TYPE_INT or CONFIG_TYPE_INT64). */
static void int_value(ctx *c, const config_setting_t *m, intval *out)
{
    long long raw = config_setting_get_int64(m);
    const char *file = config_setting_source_file(m);
    unsigned line = config_setting_source_line(m);
    lit *hit = NULL;
    for (size_t i = 0; c->lits && i < c->lits->n; i++) {
        lit *e = &c->lits->v[i];
        if (e->line == line && e->read_as == raw && same_file(e->file, file) &&
            (!hit || (hit->used && !e->used)))
            hit = e;
    }
    if (hit) {
        hit->used = 1;
        out->v = hit->v, out->d = hit->d, out->beyond = hit->beyond;
        memcpy(out->text, hit->text, sizeof out->text);
        return;
    }
    out->v = raw, out->d = (double)raw, out->beyond = 0;
    snprintf(out->text, sizeof out->text, "%lld", raw);
}

/* After a successful parse: a recorded literal that no setting read (or one past LITS_MAX). */
static int unread_literal(ctx *c)
{
    for (size_t i = 0; c->lits && i <= c->lits->n; i++) {
        const lit *e = i < c->lits->n ? &c->lits->v[i] : &c->lits->overflow;
        if (e->used || (i == c->lits->n && !c->lits->has_overflow))
            continue;
        if (c->err && c->errlen)
            snprintf(c->err, c->errlen,
                     "%s:%u: integer %s is out of range (libconfig keeps it as %lld; integers "
                     "without an L suffix must fit in 32 bits)",
                     e->file ? e->file : c->path, e->own_line, e->text, e->read_as);
        return -1;
    }
    return 0;
}

/* A number (integer or float) inside r. */
static int num_of(ctx *c, const config_setting_t *m, const char *what, range r, double *out)
{
    if (!is_number(m))
        return fail(c, m, "%s: expected a number", what);
    double v;
    if (is_integer(m)) {
        intval iv;
        int_value(c, m, &iv);
        v = iv.d;
        if (iv.beyond || !in_range(v, r))
            return fail(c, m, "%s = %s is out of range %c%g, %g%c", what, iv.text,
                        r.lo_open ? '(' : '[', r.lo, r.hi, r.hi_open ? ')' : ']');
    } else {
        v = config_setting_get_float(m);
        if (!isfinite(v))
            return fail(c, m, "%s is not finite", what);
        if (!in_range(v, r))
            return range_fail(c, m, what, v, r);
    }
    *out = v;
    return 0;
}

/* Optional float member; *out keeps its value when absent. */
static int get_float(ctx *c, const config_setting_t *g, const char *key, range r, float *out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    double v = 0.0;
    if (num_of(c, m, key, r, &v))
        return -1;
    *out = (float)v;
    return 0;
}

static int need(ctx *c, const config_setting_t *g, const char *key, const char *what)
{
    if (config_setting_get_member(g, key))
        return 0;
    return fail(c, g, "%s: missing required setting '%s'", what, key);
}

static int int_of(ctx *c, const config_setting_t *m, const char *what, long long lo, long long hi,
                  uint32_t *out)
{
    if (!is_integer(m)) {
        if (config_setting_type(m) == CONFIG_TYPE_FLOAT)
            return fail(c, m, "%s: expected an integer, not %g", what, config_setting_get_float(m));
        return fail(c, m, "%s: expected an integer", what);
    }
    intval iv;
    int_value(c, m, &iv);
    if (iv.beyond || iv.v < lo || iv.v > hi)
        return fail(c, m, "%s = %s is out of range [%lld, %lld]", what, iv.text, lo, hi);
    *out = (uint32_t)iv.v; /* lo..hi is inside uint32_t's range */
    return 0;
}

static int get_uint(ctx *c, const config_setting_t *g, const char *key, long long lo, long long hi,
                    uint32_t *out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    return int_of(c, m, key, lo, hi, out);
}

static int get_bool(ctx *c, const config_setting_t *g, const char *key, int *out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    if (config_setting_type(m) != CONFIG_TYPE_BOOL)
        return fail(c, m, "%s: expected true or false", key);
    *out = config_setting_get_bool(m) ? 1 : 0;
    return 0;
}

static int str_of(ctx *c, const config_setting_t *m, const char *what, char *buf, size_t cap)
{
    if (config_setting_type(m) != CONFIG_TYPE_STRING)
        return fail(c, m, "%s: expected a string", what);
    const char *v = config_setting_get_string(m);
    if (strlen(v) >= cap)
        return fail(c, m, "%s is too long (at most %zu characters)", what, cap - 1);
    memcpy(buf, v, strlen(v) + 1);
    return 0;
}

static int get_string(ctx *c, const config_setting_t *g, const char *key, char *buf, size_t cap)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    return str_of(c, m, key, buf, cap);
}

/* A name of a mesh, object or picture: non-empty, printable, no surrounding blanks. */
static int name_of_setting(ctx *c, const config_setting_t *g, const char *what, char *buf)
{
    if (need(c, g, "name", what))
        return -1;
    const config_setting_t *m = config_setting_get_member(g, "name");
    if (str_of(c, m, "name", buf, SC_NAME_MAX))
        return -1;
    size_t n = strlen(buf);
    if (n == 0)
        return fail(c, m, "%s: empty name", what);
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)buf[i] < 0x20 || buf[i] == 0x7f)
            return fail(c, m, "%s: control character in name", what);
    if (buf[0] == ' ' || buf[n - 1] == ' ')
        return fail(c, m, "%s: name '%s' begins or ends with a space", what, buf);
    return 0;
}

static int enum_of(ctx *c, const config_setting_t *m, const char *what, const name_value *t,
                   uint32_t *out)
{
    if (config_setting_type(m) != CONFIG_TYPE_STRING)
        return fail(c, m, "%s: expected a string", what);
    const char *v = config_setting_get_string(m);
    for (const name_value *p = t; p->name; p++)
        if (strcmp(p->name, v) == 0) {
            *out = p->value;
            return 0;
        }
    char list[512];
    size_t len = 0;
    list[0] = 0;
    for (const name_value *p = t; p->name && len + 1 < sizeof list; p++) {
        int k = snprintf(list + len, sizeof list - len, "%s%s", p == t ? "" : ", ", p->name);
        if (k < 0)
            break;
        len += (size_t)k;
    }
    return fail(c, m, "unknown %s '%s' (expected one of: %s)", what, v, list);
}

static int get_enum(ctx *c, const config_setting_t *g, const char *key, const char *what,
                    const name_value *t, uint32_t *out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    return enum_of(c, m, what, t, out);
}

/* An array or list of exactly n numbers in r. */
static int vec_of(ctx *c, const config_setting_t *m, const char *what, int n, range r, float *out)
{
    int t = config_setting_type(m);
    if ((t != CONFIG_TYPE_ARRAY && t != CONFIG_TYPE_LIST) || config_setting_length(m) != n)
        return fail(c, m, "%s: expected %d numbers [a, b, ...]", what, n);
    double v[16];
    for (int i = 0; i < n; i++) {
        char ew[96];
        snprintf(ew, sizeof ew, "%s[%d]", what, i);
        if (num_of(c, config_setting_get_elem(m, (unsigned)i), ew, r, &v[i]))
            return -1;
    }
    for (int i = 0; i < n; i++)
        out[i] = (float)v[i];
    return 0;
}

static int get_vec(ctx *c, const config_setting_t *g, const char *key, int n, range r, float *out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m)
        return 0;
    return vec_of(c, m, key, n, r, out);
}

static int nonzero3(const float v[3])
{
    return v[0] != 0.0f || v[1] != 0.0f || v[2] != 0.0f;
}

/* Reject members of g not in keys (NULL-terminated): catches typos. */
static int check_keys(ctx *c, const config_setting_t *g, const char *const *keys, const char *what)
{
    int n = config_setting_length(g);
    for (int i = 0; i < n; i++) {
        const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
        const char *name = config_setting_name(m);
        int ok = 0;
        for (const char *const *k = keys; *k; k++)
            if (name && strcmp(name, *k) == 0)
                ok = 1;
        if (!ok)
            return fail(c, m, "unknown key '%s' in %s", name ? name : "?", what);
    }
    return 0;
}

static const config_setting_t *group_member(ctx *c, const config_setting_t *g, const char *key,
                                            const char *what, int *bad)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    *bad = 0;
    if (m && config_setting_type(m) != CONFIG_TYPE_GROUP) {
        fail(c, m, "%s: '%s' must be a group { ... }", what, key);
        *bad = 1;
        return NULL;
    }
    return m;
}

/* A list ( ... ) of at most max elements (arrays [ ... ] are accepted for scalars). */
static int list_member(ctx *c, const config_setting_t *g, const char *key, int max,
                       const char *what, const config_setting_t **out)
{
    const config_setting_t *m = config_setting_get_member(g, key);
    *out = m;
    if (!m)
        return 0;
    int t = config_setting_type(m);
    if (t != CONFIG_TYPE_LIST && t != CONFIG_TYPE_ARRAY)
        return fail(c, m, "'%s' must be a list ( ... )", key);
    if (config_setting_length(m) > max)
        return fail(c, config_setting_get_elem(m, (unsigned)max), "too many %s (at most %d)", what,
                    max);
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Meshes.
 */

static int resolve_path(ctx *c, const config_setting_t *m, const char *rel, char *out)
{
    int k;
    if (rel[0] == '/' || strcmp(c->s->dir, ".") == 0)
        k = snprintf(out, SC_PATH_MAX, "%s", rel);
    else
        k = snprintf(out, SC_PATH_MAX, "%s/%s", c->s->dir, rel);
    if (k < 0 || k >= SC_PATH_MAX)
        return fail(c, m, "path too long");
    /* what the mesh loader will refuse, said here: `plan` never loads the mesh */
    struct stat st;
    if (access(out, R_OK) != 0 || stat(out, &st) != 0)
        return fail(c, m, "cannot read OBJ file '%s': %s", out, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return fail(c, m, "cannot read OBJ file '%s': %s", out,
                    S_ISDIR(st.st_mode) ? strerror(EISDIR) : "not a regular file");
    return 0;
}

static int parse_mesh(ctx *c, const config_setting_t *g, sc_mesh_desc *me)
{
    static const char *const teapot_keys[] = {"name", "kind", "level", NULL};
    static const char *const torus_keys[] = {"name",     "kind",  "major", "minor",
                                             "segments", "rings", NULL};
    static const char *const sphere_keys[] = {"name", "kind", "radius", "segments", "rings", NULL};
    static const char *const cylinder_keys[] = {"name",  "kind",     "radius", "height",
                                                "bones", "segments", "rings",  NULL};
    static const char *const obj_keys[] = {"name", "kind", "path", NULL};

    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g, "a mesh must be a group { name = ...; kind = ...; }");
    me->line = config_setting_source_line(g);
    if (name_of_setting(c, g, "mesh", me->name))
        return -1;
    char what[SC_NAME_MAX + 16];
    snprintf(what, sizeof what, "mesh '%s'", me->name);
    if (need(c, g, "kind", what))
        return -1;
    uint32_t kind;
    if (get_enum(c, g, "kind", "mesh kind", mesh_kind_names, &kind))
        return -1;
    me->kind = (sc_mesh_kind)kind;
    switch (me->kind) {
    case SC_MESH_TEAPOT:
        me->level = 8;
        if (check_keys(c, g, teapot_keys, what) || get_uint(c, g, "level", 1, 64, &me->level))
            return -1;
        break;
    case SC_MESH_TORUS:
        me->major = 1.0f;
        me->minor = 0.4f;
        me->segments = 48;
        me->rings = 24;
        if (check_keys(c, g, torus_keys, what) || get_float(c, g, "major", POSITIVE, &me->major) ||
            get_float(c, g, "minor", POSITIVE, &me->minor) ||
            get_uint(c, g, "segments", 3, 4096, &me->segments) ||
            get_uint(c, g, "rings", 3, 4096, &me->rings))
            return -1;
        if (!(me->minor < me->major)) {
            const config_setting_t *m = config_setting_get_member(g, "minor");
            return fail(c, m ? m : g, "%s: minor radius %g must be smaller than major %g", what,
                        (double)me->minor, (double)me->major);
        }
        break;
    case SC_MESH_SPHERE:
        me->radius = 1.0f;
        me->segments = 48;
        me->rings = 24;
        if (check_keys(c, g, sphere_keys, what) ||
            get_float(c, g, "radius", POSITIVE, &me->radius) ||
            get_uint(c, g, "segments", 3, 4096, &me->segments) ||
            get_uint(c, g, "rings", 2, 4096, &me->rings))
            return -1;
        break;
    case SC_MESH_CYLINDER:
        me->radius = 0.3f;
        me->height = 2.0f;
        me->segments = 32;
        me->rings = 16;
        me->bones = 3;
        if (check_keys(c, g, cylinder_keys, what) ||
            get_float(c, g, "radius", POSITIVE, &me->radius) ||
            get_float(c, g, "height", POSITIVE, &me->height) ||
            get_uint(c, g, "segments", 3, 4096, &me->segments) ||
            get_uint(c, g, "rings", 2, 4096, &me->rings) ||
            get_uint(c, g, "bones", 2, 4, &me->bones))
            return -1;
        break;
    case SC_MESH_OBJ: {
        if (check_keys(c, g, obj_keys, what) || need(c, g, "path", what))
            return -1;
        char rel[SC_PATH_MAX];
        const config_setting_t *m = config_setting_get_member(g, "path");
        if (str_of(c, m, "path", rel, sizeof rel))
            return -1;
        if (rel[0] == 0)
            return fail(c, m, "%s: empty path", what);
        if (resolve_path(c, m, rel, me->path))
            return -1;
        break;
    }
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Camera.
 */

static void orbit_eye(const sc_camera *cam, uint32_t f, double eye[3])
{
    double t = cam->frames > 1 ? (double)f / (double)(cam->frames - 1) : 0.0;
    double az =
        (double)cam->azimuth_start + ((double)cam->azimuth_end - (double)cam->azimuth_start) * t;
    double el = (double)cam->elevation + ((double)cam->elevation_end - (double)cam->elevation) * t;
    az *= PI / 180.0;
    el *= PI / 180.0;
    double r = (double)cam->radius;
    eye[0] = (double)cam->target[0] + r * cos(el) * sin(az);
    eye[1] = (double)cam->target[1] + r * sin(el);
    eye[2] = (double)cam->target[2] - r * cos(el) * cos(az);
}

/* |unit(d) x unit(up)| small: the view matrix is undefined. */
static int parallel(const double d[3], const float upf[3])
{
    double up[3] = {(double)upf[0], (double)upf[1], (double)upf[2]};
    double x = d[1] * up[2] - d[2] * up[1];
    double y = d[2] * up[0] - d[0] * up[2];
    double z = d[0] * up[1] - d[1] * up[0];
    double dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double ul = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    return sqrt(x * x + y * y + z * z) <= 1e-4 * dl * ul;
}

static int parse_orbit(ctx *c, const config_setting_t *g, sc_camera *cam)
{
    static const char *const keys[] = {"target",        "radius",      "elevation", "elevation_end",
                                       "azimuth_start", "azimuth_end", "up",        NULL};
    const range elev = {-89.0, 89.0, 0, 0};
    const range azim = {-36000.0, 36000.0, 0, 0};
    cam->path = SC_CAMERA_ORBIT;
    cam->up[1] = 1.0f;
    if (check_keys(c, g, keys, "camera orbit") || need(c, g, "radius", "camera orbit") ||
        get_vec(c, g, "target", 3, ANY, cam->target) ||
        get_float(c, g, "radius", POSITIVE, &cam->radius) ||
        get_float(c, g, "elevation", elev, &cam->elevation))
        return -1;
    cam->elevation_end = cam->elevation;
    if (get_float(c, g, "elevation_end", elev, &cam->elevation_end) ||
        get_float(c, g, "azimuth_start", azim, &cam->azimuth_start))
        return -1;
    cam->azimuth_end = cam->azimuth_start;
    if (get_float(c, g, "azimuth_end", azim, &cam->azimuth_end) ||
        get_vec(c, g, "up", 3, ANY, cam->up))
        return -1;
    if (!nonzero3(cam->up))
        return fail(c, config_setting_get_member(g, "up"), "up must be non-zero");
    for (uint32_t f = 0; f < cam->frames; f++) {
        double eye[3], d[3];
        orbit_eye(cam, f, eye);
        for (int i = 0; i < 3; i++)
            d[i] = (double)cam->target[i] - eye[i];
        if (parallel(d, cam->up))
            return fail(c, g, "camera orbit: the view direction is parallel to up at frame %u", f);
    }
    return 0;
}

static int parse_keys(ctx *c, const config_setting_t *l, sc_camera *cam)
{
    static const char *const keys[] = {"frame", "eye", "target", "up", NULL};
    cam->path = SC_CAMERA_KEYS;
    int n = config_setting_length(l);
    if (n == 0)
        return fail(c, l, "camera keys: at least one key is needed");
    for (int i = 0; i < n; i++) {
        const config_setting_t *g = config_setting_get_elem(l, (unsigned)i);
        sc_camera_key *k = &cam->keys[i];
        if (config_setting_type(g) != CONFIG_TYPE_GROUP)
            return fail(c, g, "a camera key must be a group { frame; eye; target; up; }");
        k->line = config_setting_source_line(g);
        k->up[1] = 1.0f;
        if (check_keys(c, g, keys, "camera key") || need(c, g, "frame", "camera key") ||
            need(c, g, "eye", "camera key") || need(c, g, "target", "camera key") ||
            get_uint(c, g, "frame", 0, (long long)cam->frames - 1, &k->frame) ||
            get_vec(c, g, "eye", 3, ANY, k->eye) || get_vec(c, g, "target", 3, ANY, k->target) ||
            get_vec(c, g, "up", 3, ANY, k->up))
            return -1;
        if (i > 0 && k->frame <= cam->keys[i - 1].frame)
            return fail(c, config_setting_get_member(g, "frame"),
                        "camera key frame %u does not follow frame %u (frames must increase)",
                        k->frame, cam->keys[i - 1].frame);
        double d[3];
        for (int j = 0; j < 3; j++)
            d[j] = (double)k->target[j] - (double)k->eye[j];
        if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0)
            return fail(c, g, "camera key: eye equals target");
        if (!nonzero3(k->up))
            return fail(c, g, "camera key: up must be non-zero");
        if (parallel(d, k->up))
            return fail(c, g, "camera key: the view direction is parallel to up");
    }
    cam->nkeys = (uint32_t)n;
    return 0;
}

static int parse_camera(ctx *c, const config_setting_t *g, sc_camera *cam)
{
    static const char *const keys[] = {"frames", "fov_y", "near", "far", "orbit", "keys", NULL};
    if (check_keys(c, g, keys, "camera") || need(c, g, "frames", "camera") ||
        get_uint(c, g, "frames", 1, 100000, &cam->frames))
        return -1;
    const range fov = {1.0, 179.0, 0, 0};
    cam->fov_y = 60.0f;
    cam->znear = 0.1f;
    cam->zfar = 100.0f;
    if (get_float(c, g, "fov_y", fov, &cam->fov_y) ||
        get_float(c, g, "near", POSITIVE, &cam->znear) ||
        get_float(c, g, "far", POSITIVE, &cam->zfar))
        return -1;
    if (!(cam->znear < cam->zfar)) {
        const config_setting_t *m = config_setting_get_member(g, "far");
        return fail(c, m ? m : config_setting_get_member(g, "near"),
                    "camera: near (%g) must be smaller than far (%g)", (double)cam->znear,
                    (double)cam->zfar);
    }
    int bad;
    const config_setting_t *orbit = group_member(c, g, "orbit", "camera", &bad);
    if (bad)
        return -1;
    const config_setting_t *keyl;
    if (list_member(c, g, "keys", SC_MAX_KEYS, "camera keys", &keyl))
        return -1;
    if ((orbit != NULL) == (keyl != NULL))
        return fail(c, orbit && keyl ? keyl : g, "camera needs exactly one of 'orbit' or 'keys'");
    return orbit ? parse_orbit(c, orbit, cam) : parse_keys(c, keyl, cam);
}

/* ---------------------------------------------------------------------------------------------
 * Objects.
 */

static int parse_rotation(ctx *c, const config_setting_t *g, sc_rotation *r)
{
    static const char *const keys[] = {"axis", "angle", "euler", NULL};
    const range deg = {-36000.0, 36000.0, 0, 0};
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g,
                    "a rotation must be a group { axis = [x, y, z]; angle = degrees; } or "
                    "{ euler = [x, y, z]; }");
    if (check_keys(c, g, keys, "rotation"))
        return -1;
    const config_setting_t *e = config_setting_get_member(g, "euler");
    if (e) {
        if (config_setting_get_member(g, "axis") || config_setting_get_member(g, "angle"))
            return fail(c, g, "a rotation is either { axis; angle; } or { euler; }, not both");
        r->euler = 1;
        return vec_of(c, e, "euler", 3, deg, r->v);
    }
    if (need(c, g, "axis", "rotation") || need(c, g, "angle", "rotation") ||
        get_vec(c, g, "axis", 3, ANY, r->v) || get_float(c, g, "angle", deg, &r->v[3]))
        return -1;
    if (!nonzero3(r->v))
        return fail(c, config_setting_get_member(g, "axis"), "rotation axis must be non-zero");
    r->euler = 0;
    return 0;
}

static int parse_transform(ctx *c, const config_setting_t *g, sc_object *o)
{
    o->scale[0] = o->scale[1] = o->scale[2] = 1.0f;
    if (get_vec(c, g, "translate", 3, ANY, o->translate))
        return -1;
    const config_setting_t *m = config_setting_get_member(g, "scale");
    if (m) {
        if (is_number(m)) {
            double v = 0.0;
            if (num_of(c, m, "scale", ANY, &v))
                return -1;
            o->scale[0] = o->scale[1] = o->scale[2] = (float)v;
        } else if (vec_of(c, m, "scale", 3, ANY, o->scale)) {
            return -1;
        }
    }
    m = config_setting_get_member(g, "rotate");
    if (m) {
        if (config_setting_type(m) == CONFIG_TYPE_GROUP) {
            o->nrot = 1;
            if (parse_rotation(c, m, &o->rot[0]))
                return -1;
        } else if (config_setting_type(m) != CONFIG_TYPE_LIST) {
            return fail(c, m, "rotate: expected a rotation group or a list of them");
        } else {
            int n = config_setting_length(m);
            if (n > SC_MAX_ROTATIONS)
                return fail(c, config_setting_get_elem(m, SC_MAX_ROTATIONS),
                            "too many rotations (at most %d)", SC_MAX_ROTATIONS);
            for (int i = 0; i < n; i++)
                if (parse_rotation(c, config_setting_get_elem(m, (unsigned)i), &o->rot[i]))
                    return -1;
            o->nrot = (uint32_t)n;
        }
    }
    int bad;
    const config_setting_t *spin = group_member(c, g, "spin", "object", &bad);
    if (bad)
        return -1;
    if (spin) {
        static const char *const keys[] = {"axis", "degrees", NULL};
        const range deg = {-360.0, 360.0, 0, 0};
        o->spin = 1;
        o->spin_axis[1] = 1.0f;
        if (check_keys(c, spin, keys, "spin") || need(c, spin, "degrees", "spin") ||
            get_vec(c, spin, "axis", 3, ANY, o->spin_axis) ||
            get_float(c, spin, "degrees", deg, &o->spin_degrees))
            return -1;
        if (!nonzero3(o->spin_axis))
            return fail(c, config_setting_get_member(spin, "axis"), "spin axis must be non-zero");
    }
    return 0;
}

static int is_sdk(uint32_t tci)
{
    return tci == TG_TCI_SDK_SPHEREMAP || tci == TG_TCI_LEGACY_SDK_SPHEREMAP;
}

/* The keys of a texture stage, as they are written in a d3d or gl group (the single-stage form)
 * or in an element of `stages`. */
static const char *const d3d_stage_keys[] = {"tci", "ttff", "projected", "passthru_source", NULL};
static const char *const gl_stage_keys[] = {"s", "t", "r", "q", "planes", NULL};

static int is_key(const char *const *keys, const char *name)
{
    for (const char *const *k = keys; *k; k++)
        if (name && strcmp(name, *k) == 0)
            return 1;
    return 0;
}

/* With `stages`, a per-stage key in the object's d3d or gl group (or `texture`) is an error:
 * it would say nothing of the stage it belongs to. */
static int no_stage_keys(ctx *c, const config_setting_t *g, const char *const *keys,
                         const char *what, const char *group)
{
    int n = config_setting_length(g);
    for (int i = 0; i < n; i++) {
        const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
        if (is_key(keys, config_setting_name(m)))
            return fail(c, m,
                        "%s: '%s' is a per-stage setting: with 'stages', give it in each stage "
                        "(not in '%s')",
                        what, config_setting_name(m), group);
    }
    return 0;
}

/* The D3D keys of one stage in g: tci, ttff, projected, passthru_source. */
static int parse_d3d_stage(ctx *c, const config_setting_t *g, sc_stage *st)
{
    if (get_enum(c, g, "tci", "tci", tci_names, &st->tci))
        return -1;
    const config_setting_t *ttff = config_setting_get_member(g, "ttff");
    if (ttff) {
        if (config_setting_type(ttff) == CONFIG_TYPE_STRING) {
            if (strcmp(config_setting_get_string(ttff), "disable") != 0)
                return fail(c, ttff, "unknown ttff '%s' (expected 1..4 or \"disable\")",
                            config_setting_get_string(ttff));
            st->ttff = TG_TTFF_DISABLE;
        } else if (int_of(c, ttff, "ttff", 1, 4, &st->ttff)) {
            return -1;
        }
    }
    int projected = 0;
    if (get_bool(c, g, "projected", &projected))
        return -1;
    if (projected) {
        if (st->ttff < 2)
            return fail(c, config_setting_get_member(g, "projected"),
                        "projected needs ttff 2..4 (ttff is %s)",
                        st->ttff == TG_TTFF_DISABLE ? "\"disable\"" : "1");
        st->ttff |= TG_TTFF_PROJECTED;
    }
    if (is_sdk(st->tci) && st->ttff != TG_TTFF_DISABLE)
        return fail(c, ttff ? ttff : g,
                    "tci %s ignores the texture transform: ttff must be \"disable\"",
                    sc_tci_name(st->tci));
    const config_setting_t *ps = config_setting_get_member(g, "passthru_source");
    if (ps) {
        uint32_t v;
        if (enum_of(c, ps, "passthru_source", passthru_names, &v))
            return -1;
        if (st->tci != TG_TCI_PASSTHRU)
            return fail(c, ps, "passthru_source needs tci passthru (tci is %s)",
                        sc_tci_name(st->tci));
        st->passthru = (sc_passthru_source)v;
    }
    return 0;
}

/* The object's d3d group: the device keys, and with one_stage the keys of stage 0. */
static int parse_d3d(ctx *c, const config_setting_t *g, sc_object *o, const char *what,
                     int one_stage)
{
    static const char *const keys[] = {"tci",  "local_viewer",    "normalize_normals",
                                       "ttff", "projected",       "blend",
                                       "bend", "passthru_source", NULL};
    sc_texgen *t = &o->tg;
    const sc_mesh_desc *mesh = &c->s->meshes[o->mesh];
    char where[SC_NAME_MAX + 48];
    snprintf(where, sizeof where, "the d3d settings of %s", what);
    if (check_keys(c, g, keys, where) ||
        (!one_stage && no_stage_keys(c, g, d3d_stage_keys, what, "d3d")) ||
        (one_stage && get_enum(c, g, "tci", "tci", tci_names, &o->stage[0].tci)) ||
        get_bool(c, g, "local_viewer", &t->local_viewer) ||
        get_bool(c, g, "normalize_normals", &t->normalize_normals) ||
        (one_stage && parse_d3d_stage(c, g, &o->stage[0])))
        return -1;

    const config_setting_t *blend = config_setting_get_member(g, "blend");
    if (blend) {
        if (int_of(c, blend, "blend", 0, 3, &t->vertex_blend))
            return -1;
        if (t->vertex_blend > 0) {
            if (mesh->kind != SC_MESH_CYLINDER)
                return fail(c, blend, "blend = %u needs a skinned cylinder mesh; mesh '%s' is a %s",
                            t->vertex_blend, mesh->name, sc_mesh_kind_name(mesh->kind));
            if (mesh->bones < t->vertex_blend + 1)
                return fail(c, blend, "blend = %u needs %u bones; mesh '%s' has %u",
                            t->vertex_blend, t->vertex_blend + 1, mesh->name, mesh->bones);
            if (one_stage && is_sdk(o->stage[0].tci))
                return fail(c, blend, "tci %s ignores vertex blending: blend must be 0",
                            sc_tci_name(o->stage[0].tci));
        }
    }
    int bad;
    const config_setting_t *bend = group_member(c, g, "bend", what, &bad);
    if (bad)
        return -1;
    if (bend) {
        static const char *const bkeys[] = {"amplitude", "period", NULL};
        const range amp = {-180.0, 180.0, 0, 0};
        if (t->vertex_blend == 0)
            return fail(c, bend, "bend needs blend >= 1");
        t->bend_period = 60;
        if (check_keys(c, bend, bkeys, "bend") || need(c, bend, "amplitude", "bend") ||
            get_float(c, bend, "amplitude", amp, &t->bend_amplitude) ||
            get_uint(c, bend, "period", 1, 1000000, &t->bend_period))
            return -1;
    }
    return 0;
}

/* The GL keys of one stage in g: s, t, r, q, planes. */
static int parse_gl_stage(ctx *c, const config_setting_t *g, sc_stage *st, const char *what)
{
    static const char *const coord[4] = {"s", "t", "r", "q"};
    static const char *const pkeys[] = {"s", "t", "r", "q", NULL};
    for (int i = 0; i < 4; i++) {
        const config_setting_t *m = config_setting_get_member(g, coord[i]);
        if (!m)
            continue;
        if (enum_of(c, m, "gl texgen mode", gl_mode_names, &st->gl_texgen[i]))
            return -1;
        if (st->gl_texgen[i] == TG_GL_SPHERE_MAP && i >= 2)
            return fail(c, m, "sphere_map is only valid for s and t, not %s", coord[i]);
        if ((st->gl_texgen[i] == TG_GL_NORMAL_MAP || st->gl_texgen[i] == TG_GL_REFLECTION_MAP) &&
            i == 3)
            return fail(c, m, "%s is only valid for s, t and r, not q",
                        sc_gl_mode_name(st->gl_texgen[i]));
    }
    int bad;
    const config_setting_t *planes = group_member(c, g, "planes", what, &bad);
    if (bad)
        return -1;
    if (planes) {
        if (check_keys(c, planes, pkeys, "planes"))
            return -1;
        for (int i = 0; i < 4; i++) {
            const config_setting_t *m = config_setting_get_member(planes, coord[i]);
            if (!m)
                continue;
            if (st->gl_texgen[i] != TG_GL_EYE_LINEAR && st->gl_texgen[i] != TG_GL_OBJECT_LINEAR)
                return fail(c, m,
                            "plane for %s has no effect: %s is %s, not eye_linear or "
                            "object_linear",
                            coord[i], coord[i], sc_gl_mode_name(st->gl_texgen[i]));
            if (vec_of(c, m, coord[i], 4, ANY, st->plane[i]))
                return -1;
        }
    }
    return 0;
}

/* The object's gl group: the device keys, and with one_stage the keys of stage 0. */
static int parse_gl(ctx *c, const config_setting_t *g, sc_object *o, const char *what,
                    int one_stage)
{
    static const char *const keys[] = {"s", "t", "r", "q", "planes", "normalize", "rescale_normal",
                                       NULL};
    sc_texgen *t = &o->tg;
    char where[SC_NAME_MAX + 48];
    snprintf(where, sizeof where, "the gl settings of %s", what);
    if (check_keys(c, g, keys, where) ||
        (!one_stage && no_stage_keys(c, g, gl_stage_keys, what, "gl")) ||
        get_bool(c, g, "normalize", &t->gl_normalize) ||
        get_bool(c, g, "rescale_normal", &t->gl_rescale_normal))
        return -1;
    return one_stage ? parse_gl_stage(c, g, &o->stage[0], what) : 0;
}

static int parse_policies(ctx *c, const config_setting_t *g, sc_object *o)
{
    static const char *const keys[] = {"spheremap", "nonlocal", "count1",    "blend_normal",
                                       "singular",  "position", "projected", NULL};
    sc_texgen *t = &o->tg;
    if (check_keys(c, g, keys, "policies"))
        return -1;
    if (t->api == TG_API_GL) {
        int n = config_setting_length(g);
        for (int i = 0; i < n; i++) {
            const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
            if (strcmp(config_setting_name(m), "singular") != 0)
                return fail(c, m, "policy '%s' does not apply to gl objects (only singular does)",
                            config_setting_name(m));
        }
    }
    uint32_t v[7] = {t->spheremap, t->nonlocal, t->count1,   t->blend_normal,
                     t->singular,  t->position, t->projected};
    if (get_enum(c, g, "spheremap", "spheremap policy", spheremap_names, &v[0]) ||
        get_enum(c, g, "nonlocal", "nonlocal policy", nonlocal_names, &v[1]) ||
        get_enum(c, g, "count1", "count1 policy", count1_names, &v[2]) ||
        get_enum(c, g, "blend_normal", "blend_normal policy", blend_normal_names, &v[3]) ||
        get_enum(c, g, "singular", "singular policy", singular_names, &v[4]) ||
        get_enum(c, g, "position", "position policy", position_names, &v[5]) ||
        get_enum(c, g, "projected", "projected policy", projected_names, &v[6]))
        return -1;
    t->spheremap = (tg_spheremap_policy)v[0];
    t->nonlocal = (tg_nonlocal_policy)v[1];
    t->count1 = (tg_count1_policy)v[2];
    t->blend_normal = (tg_blend_normal_policy)v[3];
    t->singular = (tg_singular_policy)v[4];
    t->position = (tg_position_policy)v[5];
    t->projected = (tg_projected_policy)v[6];
    return 0;
}

static int parse_texop(ctx *c, const config_setting_t *e, sc_texop *op)
{
    static const char *const article_keys[] = {"op", "local_to_eye", "bias42", NULL};
    static const char *const trim_keys[] = {"op", "factor", NULL};
    static const char *const tile_keys[] = {"op", "cols", "rows", "index", NULL};
    static const char *const ellipse_keys[] = {"op", "sx", "sy", NULL};
    static const char *const matrix_keys[] = {"op", "m", NULL};
    static const char *const scroll_keys[] = {"op", "du", "dv", NULL};
    static const char *const bare_keys[] = {"op", NULL};
    uint32_t kind;
    op->line = config_setting_source_line(e);
    if (config_setting_type(e) == CONFIG_TYPE_STRING) {
        if (enum_of(c, e, "texture op", texop_names, &kind))
            return -1;
        op->kind = (sc_texop_kind)kind;
        if (op->kind == SC_TEXOP_IDENTITY)
            return 0;
        if (op->kind == SC_TEXOP_ARTICLE) {
            op->article.world_view = 1;
            op->article.bias42 = 0.5f;
            return 0;
        }
        return fail(c, e, "texture op '%s' needs parameters: write { op = \"%s\"; ... }",
                    sc_texop_name(op->kind), sc_texop_name(op->kind));
    }
    if (config_setting_type(e) != CONFIG_TYPE_GROUP)
        return fail(c, e, "a texture op must be a string or a group { op = ...; ... }");
    if (need(c, e, "op", "texture op") || get_enum(c, e, "op", "texture op", texop_names, &kind))
        return -1;
    op->kind = (sc_texop_kind)kind;
    switch (op->kind) {
    case SC_TEXOP_IDENTITY:
        return check_keys(c, e, bare_keys, "identity op");
    case SC_TEXOP_ARTICLE: {
        op->article.world_view = 1;
        op->article.bias42 = 0.5f;
        const range bias = {-1.0, 1.0, 0, 0};
        if (check_keys(c, e, article_keys, "article op") ||
            get_float(c, e, "bias42", bias, &op->article.bias42))
            return -1;
        const config_setting_t *m = config_setting_get_member(e, "local_to_eye");
        if (m && config_setting_type(m) == CONFIG_TYPE_STRING) {
            if (strcmp(config_setting_get_string(m), "identity") == 0) {
                /* a normal already in camera space (tci cameraspacenormal) */
                op->article.world_view = 0;
                for (int k = 0; k < 16; k++)
                    op->article.local_to_eye[k] = (k % 5 == 0) ? 1.0f : 0.0f;
            } else if (strcmp(config_setting_get_string(m), "world_view") != 0) {
                return fail(c, m,
                            "local_to_eye: expected \"world_view\", \"identity\" or 16 numbers");
            }
        } else if (m) {
            if (vec_of(c, m, "local_to_eye", 16, ANY, op->article.local_to_eye))
                return -1;
            op->article.world_view = 0;
        }
        return 0;
    }
    case SC_TEXOP_TRIM: {
        const range f = {0.0, 1.0, 1, 0};
        if (check_keys(c, e, trim_keys, "trim op") || need(c, e, "factor", "trim op"))
            return -1;
        return get_float(c, e, "factor", f, &op->trim.factor);
    }
    case SC_TEXOP_TILE: {
        if (check_keys(c, e, tile_keys, "tile op") || need(c, e, "cols", "tile op") ||
            need(c, e, "rows", "tile op") || need(c, e, "index", "tile op") ||
            get_uint(c, e, "cols", 1, 64, &op->tile.cols) ||
            get_uint(c, e, "rows", 1, 64, &op->tile.rows) ||
            get_uint(c, e, "index", 0, (long long)op->tile.cols * op->tile.rows - 1,
                     &op->tile.index))
            return -1;
        return 0;
    }
    case SC_TEXOP_ELLIPSE: {
        const range f = {0.0, 64.0, 1, 0};
        op->ellipse.sx = op->ellipse.sy = 1.0f;
        if (check_keys(c, e, ellipse_keys, "ellipse op") ||
            get_float(c, e, "sx", f, &op->ellipse.sx) || get_float(c, e, "sy", f, &op->ellipse.sy))
            return -1;
        return 0;
    }
    case SC_TEXOP_MATRIX:
        if (check_keys(c, e, matrix_keys, "matrix op") || need(c, e, "m", "matrix op") ||
            get_vec(c, e, "m", 16, ANY, op->matrix.m))
            return -1;
        return 0;
    case SC_TEXOP_SCROLL: {
        const range per_frame = {-1.0, 1.0, 0, 0};
        if (check_keys(c, e, scroll_keys, "scroll op") ||
            get_float(c, e, "du", per_frame, &op->scroll.du) ||
            get_float(c, e, "dv", per_frame, &op->scroll.dv))
            return -1;
        return 0;
    }
    }
    return 0;
}

static void texgen_defaults(sc_texgen *t, tg_api api, tg_tier tier)
{
    memset(t, 0, sizeof *t);
    t->api = api;
    t->local_viewer = 1;
    t->singular = api == TG_API_GL ? TG_SINGULAR_IDENTITY : TG_SINGULAR_PLAIN_3X3;
    t->tier = tier;
}

static void stage_defaults(sc_stage *st, uint32_t line)
{
    memset(st, 0, sizeof *st);
    st->line = line;
    st->tci = TG_TCI_PASSTHRU;
    st->ttff = TG_TTFF_DISABLE;
    st->plane[0][0] = 1.0f; /* GL initial planes: S = (1,0,0,0), T = (0,1,0,0), R = Q = 0 */
    st->plane[1][1] = 1.0f;
    st->image = SC_IMAGE_ENVMAP;
}

static uint32_t one_row_of(const sc_texgen *t, const sc_stage *st)
{
    if (t->api != TG_API_D3D)
        return 3;
    if (st->tci == TG_TCI_PASSTHRU && st->passthru == SC_PASSTHRU_UV)
        return 2;
    if (st->tci == TG_TCI_SPHEREMAP && t->spheremap == TG_SPHEREMAP_LH_MIRROR)
        return 2;
    return 3;
}

/* A stage's `texture` list (in g: the object, or the stage's group). in_stage: the stage form's
 * wording of the ttff hint. */
static int parse_texture(ctx *c, const config_setting_t *g, const sc_object *o, sc_stage *st,
                         const char *what, int in_stage)
{
    const config_setting_t *tex;
    if (list_member(c, g, "texture", SC_MAX_TEXOPS, "texture ops", &tex))
        return -1;
    if (!tex)
        return 0;
    st->texture_line = config_setting_source_line(tex);
    int n = config_setting_length(tex);
    for (int i = 0; i < n; i++)
        if (parse_texop(c, config_setting_get_elem(tex, (unsigned)i), &st->texops[i]))
            return -1;
    st->ntexops = (uint32_t)n;
    if (n > 0 && o->tg.api == TG_API_D3D && st->ttff == TG_TTFF_DISABLE)
        return fail(c, tex,
                    "%s: the texture matrix is not applied with ttff \"disable\" "
                    "(set %s = 2)%s",
                    what, in_stage ? "the stage's ttff" : "d3d.ttff",
                    is_sdk(st->tci) ? "; sdk spheremaps never apply it" : "");
    return 0;
}

/* Element k of `stages`: a group of the per-stage keys of the object's API, `texture` and
 * `image`. */
static int parse_stage(ctx *c, const config_setting_t *g, sc_object *o, uint32_t k,
                       const char *objwhat)
{
    static const char *const d3d_keys[] = {"tci",     "ttff",  "projected", "passthru_source",
                                           "texture", "image", NULL};
    static const char *const gl_keys[] = {"s",       "t",     "r", "q", "planes",
                                          "texture", "image", NULL};
    /* device keys, said to belong to the object's d3d / gl group */
    static const char *const d3d_device[] = {"local_viewer", "normalize_normals", "blend", "bend",
                                             NULL};
    static const char *const gl_device[] = {"normalize", "rescale_normal", NULL};
    static const char *const object_keys[] = {"policies", "tier", "placement", "geometry",
                                              "d3d",      "gl",   "stages",    NULL};
    sc_stage *st = &o->stage[k];
    int d3d = o->tg.api == TG_API_D3D;
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g, "%s: a stage must be a group { %s; ... }", objwhat,
                    d3d ? "tci = ...; ttff = ..." : "s = ...; t = ...");
    stage_defaults(st, config_setting_source_line(g));
    char what[SC_NAME_MAX + 40];
    snprintf(what, sizeof what, "stage %u of %s", (unsigned)k, objwhat);
    int n = config_setting_length(g);
    for (int i = 0; i < n; i++) {
        const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
        const char *name = config_setting_name(m);
        if (is_key(d3d ? d3d_device : gl_device, name))
            return fail(c, m, "%s: '%s' is not a per-stage setting: give it in the object's %s "
                        "group", what, name, d3d ? "d3d" : "gl");
        if (is_key(object_keys, name))
            return fail(c, m, "%s: '%s' is not a per-stage setting: give it in the object",
                        what, name);
        if (is_key(d3d ? gl_stage_keys : d3d_stage_keys, name))
            return fail(c, m, "%s: '%s' is a %s setting; the object's api is %s", what, name,
                        d3d ? "gl" : "d3d", d3d ? "d3d" : "gl");
    }
    if (check_keys(c, g, d3d ? d3d_keys : gl_keys, what))
        return -1;
    if (d3d) {
        if (parse_d3d_stage(c, g, st))
            return -1;
        if (is_sdk(st->tci) && o->tg.vertex_blend > 0)
            return fail(c, config_setting_get_member(g, "tci"),
                        "%s: tci %s ignores vertex blending: the object's blend must be 0", what,
                        sc_tci_name(st->tci));
    } else if (parse_gl_stage(c, g, st, what)) {
        return -1;
    }
    uint32_t image = SC_IMAGE_ENVMAP;
    if (get_enum(c, g, "image", "image", image_names, &image))
        return -1;
    st->image = (sc_image_kind)image;
    return parse_texture(c, g, o, st, what, 1);
}

static int parse_object(ctx *c, const config_setting_t *g, sc_object *o, uint32_t index)
{
    static const char *const keys[] = {
        "name",    "mesh",      "api",      "translate", "rotate", "scale",
        "spin",    "d3d",       "gl",       "policies",  "tier",   "texture",
        "stages",  "placement", "geometry", "hidden",    NULL};
    sc_scene *s = c->s;
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g, "an object must be a group { name = ...; mesh = ...; api = ...; }");
    o->line = config_setting_source_line(g);
    if (name_of_setting(c, g, "object", o->name))
        return -1;
    char what[SC_NAME_MAX + 16];
    snprintf(what, sizeof what, "object '%s'", o->name);
    if (check_keys(c, g, keys, what))
        return -1;
    for (uint32_t i = 0; i < index; i++)
        if (strcmp(s->objects[i].name, o->name) == 0)
            return fail(c, config_setting_get_member(g, "name"),
                        "duplicate object name '%s' (first defined at line %u)", o->name,
                        s->objects[i].line);

    if (need(c, g, "mesh", what) || need(c, g, "api", what))
        return -1;
    char mesh[SC_NAME_MAX];
    const config_setting_t *m = config_setting_get_member(g, "mesh");
    if (str_of(c, m, "mesh", mesh, sizeof mesh))
        return -1;
    int mi = sc_scene_find_mesh(s, mesh);
    if (mi < 0)
        return fail(c, m, "%s: unknown mesh '%s'", what, mesh);
    o->mesh = (uint32_t)mi;

    uint32_t api, tier = s->tier;
    if (get_enum(c, g, "api", "api", api_names, &api) ||
        get_enum(c, g, "tier", "tier", tier_names, &tier))
        return -1;
    texgen_defaults(&o->tg, (tg_api)api, (tg_tier)tier);
    o->nstages = 1;
    stage_defaults(&o->stage[0], o->line);

    if (parse_transform(c, g, o))
        return -1;

    const config_setting_t *stages;
    if (list_member(c, g, "stages", SC_MAX_STAGES, "texture stages", &stages))
        return -1;
    o->has_stages = stages != NULL;
    if (stages && config_setting_length(stages) == 0)
        return fail(c, stages, "%s: 'stages' needs at least one stage", what);
    if (stages) {
        const config_setting_t *tex = config_setting_get_member(g, "texture");
        if (tex)
            return fail(c, tex,
                        "%s: 'texture' is a per-stage setting: with 'stages', give it in each "
                        "stage",
                        what);
    }

    int bad;
    const config_setting_t *pol = group_member(c, g, "policies", what, &bad);
    if (bad || (pol && parse_policies(c, pol, o)))
        return -1;
    const config_setting_t *d3d = group_member(c, g, "d3d", what, &bad);
    if (bad)
        return -1;
    const config_setting_t *gl = group_member(c, g, "gl", what, &bad);
    if (bad)
        return -1;
    if (api == TG_API_D3D) {
        if (gl)
            return fail(c, gl, "%s: 'gl' settings on a d3d object", what);
        if (d3d && parse_d3d(c, d3d, o, what, !stages))
            return -1;
    } else {
        if (d3d)
            return fail(c, d3d, "%s: 'd3d' settings on a gl object", what);
        if (gl && parse_gl(c, gl, o, what, !stages))
            return -1;
    }

    if (stages) {
        int n = config_setting_length(stages);
        for (int k = 0; k < n; k++)
            if (parse_stage(c, config_setting_get_elem(stages, (unsigned)k), o, (uint32_t)k,
                            what))
                return -1;
        o->nstages = (uint32_t)n;
    } else if (parse_texture(c, g, o, &o->stage[0], what, 0)) {
        return -1;
    }
    for (uint32_t k = 0; k < o->nstages; k++)
        o->stage[k].texmat_one_row = one_row_of(&o->tg, &o->stage[k]);

    uint32_t v = 0;
    if (get_enum(c, g, "placement", "placement", placement_names, &v))
        return -1;
    o->placement = (sc_placement)v;
    v = 0;
    if (get_enum(c, g, "geometry", "geometry", geometry_names, &v))
        return -1;
    o->geometry = (sc_geometry)v;
    return get_bool(c, g, "hidden", &o->hidden);
}

/* ---------------------------------------------------------------------------------------------
 * Pictures.
 */

static int object_ref(ctx *c, const config_setting_t *e, uint32_t *out)
{
    char name[SC_NAME_MAX];
    if (str_of(c, e, "object name", name, sizeof name))
        return -1;
    int i = sc_scene_find_object(c->s, name);
    if (i < 0)
        return fail(c, e, "unknown object '%s'", name);
    *out = (uint32_t)i;
    return 0;
}

/* A pair of object names [a, b] on one mesh (a panel's diff or outline). */
static int object_pair(ctx *c, const config_setting_t *m, const char *key, uint32_t out[2])
{
    int t = config_setting_type(m);
    if ((t != CONFIG_TYPE_ARRAY && t != CONFIG_TYPE_LIST) || config_setting_length(m) != 2)
        return fail(c, m, "%s: expected two object names [\"a\", \"b\"]", key);
    for (int i = 0; i < 2; i++)
        if (object_ref(c, config_setting_get_elem(m, (unsigned)i), &out[i]))
            return -1;
    const sc_object *a = &c->s->objects[out[0]], *b = &c->s->objects[out[1]];
    if (out[0] == out[1])
        return fail(c, m, "%s needs two different objects ('%s' twice)", key, a->name);
    if (a->mesh != b->mesh)
        return fail(c, m,
                    "%s between objects on different meshes ('%s' uses '%s', '%s' uses "
                    "'%s')",
                    key, a->name, c->s->meshes[a->mesh].name, b->name,
                    c->s->meshes[b->mesh].name);
    return 0;
}

static int parse_panel(ctx *c, const config_setting_t *g, sc_panel *p)
{
    static const char *const keys[] = {"title", "objects", "diff", "outline", NULL};
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g, "a panel must be a group { title = ...; objects = [...]; }");
    p->line = config_setting_source_line(g);
    if (check_keys(c, g, keys, "panel") || get_string(c, g, "title", p->title, sizeof p->title))
        return -1;
    const config_setting_t *objs;
    if (list_member(c, g, "objects", SC_MAX_PANEL_OBJECTS, "objects in a panel", &objs))
        return -1;
    if (objs) {
        int n = config_setting_length(objs);
        for (int i = 0; i < n; i++)
            if (object_ref(c, config_setting_get_elem(objs, (unsigned)i), &p->objects[i]))
                return -1;
        p->nobjects = (uint32_t)n;
    }
    const config_setting_t *diff = config_setting_get_member(g, "diff");
    if (diff) {
        if (object_pair(c, diff, "diff", p->diff))
            return -1;
        p->has_diff = 1;
    }
    if (p->nobjects == 0 && !p->has_diff)
        return fail(c, g, "a panel needs 'objects' or 'diff'");
    const config_setting_t *outline = config_setting_get_member(g, "outline");
    if (outline) {
        if (object_pair(c, outline, "outline", p->outline))
            return -1;
        int drawn = 0;
        for (uint32_t i = 0; i < p->nobjects; i++)
            drawn |= p->objects[i] == p->outline[0];
        if (!drawn)
            return fail(c, outline, "outline: '%s' is not one of the panel's objects",
                        c->s->objects[p->outline[0]].name);
        p->has_outline = 1;
    }
    return 0;
}

int sc_picture_pair(const sc_picture *p, uint32_t pair[2])
{
    for (int pass = 0; pass < 2; pass++)
        for (uint32_t k = 0; k < p->npanels; k++) {
            const sc_panel *pn = &p->panels[k];
            const uint32_t *two = pass == 0 ? (pn->has_outline ? pn->outline : NULL)
                                            : (pn->has_diff ? pn->diff : NULL);
            if (!two)
                continue;
            if (pair)
                pair[0] = two[0], pair[1] = two[1];
            return (int)k;
        }
    return -1;
}

static int picture_name_ok(const char *n)
{
    if (!*n)
        return 0;
    for (; *n; n++) {
        char ch = *n;
        if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
              ch == '_' || ch == '-'))
            return 0;
    }
    return 1;
}

static int parse_picture(ctx *c, const config_setting_t *g, sc_picture *p, uint32_t index)
{
    static const char *const keys[] = {"name",    "frame",   "size", "panels",
                                       "framing", "caption", NULL};
    static const name_value framings[] = {{"panel", SC_FRAMING_PANEL},
                                          {"picture", SC_FRAMING_PICTURE},
                                          {"camera", SC_FRAMING_CAMERA},
                                          {NULL, 0}};
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return fail(c, g, "a picture must be a group { name = ...; frame = ...; panels = (...); }");
    p->line = config_setting_source_line(g);
    if (need(c, g, "name", "picture"))
        return -1;
    const config_setting_t *nm = config_setting_get_member(g, "name");
    if (str_of(c, nm, "name", p->name, sizeof p->name))
        return -1;
    if (!picture_name_ok(p->name))
        return fail(c, nm, "bad picture name '%s' (only A-Z a-z 0-9 _ - allowed: it names a file)",
                    p->name);
    char what[SC_NAME_MAX + 16];
    snprintf(what, sizeof what, "picture '%s'", p->name);
    if (check_keys(c, g, keys, what))
        return -1;
    for (uint32_t i = 0; i < index; i++)
        if (strcmp(c->s->pictures[i].name, p->name) == 0)
            return fail(c, nm, "duplicate picture name '%s' (first defined at line %u)", p->name,
                        c->s->pictures[i].line);
    const config_setting_t *fr = config_setting_get_member(g, "frame");
    if (fr && config_setting_type(fr) == CONFIG_TYPE_STRING) {
        if (strcmp(config_setting_get_string(fr), "largest_difference") != 0)
            return fail(c, fr,
                        "frame: expected a frame number or \"largest_difference\", not '%s'",
                        config_setting_get_string(fr));
        p->pick = SC_FRAME_LARGEST_DIFFERENCE;
    } else if (fr && int_of(c, fr, "frame", 0, (long long)c->s->camera.frames - 1, &p->frame)) {
        return -1;
    }
    uint32_t framing = SC_FRAMING_PANEL;
    if (get_enum(c, g, "framing", "framing", framings, &framing) ||
        get_string(c, g, "caption", p->caption, sizeof p->caption))
        return -1;
    p->framing = (sc_framing)framing;
    const config_setting_t *panels;
    if (need(c, g, "panels", what) || list_member(c, g, "panels", SC_MAX_PANELS, "panels", &panels))
        return -1;
    int n = config_setting_length(panels);
    if (n == 0)
        return fail(c, panels, "%s: at least one panel is needed", what);
    for (int i = 0; i < n; i++)
        if (parse_panel(c, config_setting_get_elem(panels, (unsigned)i), &p->panels[i]))
            return -1;
    p->npanels = (uint32_t)n;
    if (p->pick == SC_FRAME_LARGEST_DIFFERENCE && sc_picture_pair(p, NULL) < 0)
        return fail(c, fr, "%s: frame = \"largest_difference\" needs a panel with 'outline' or "
                    "'diff' (the pair whose difference is measured)", what);
    const config_setting_t *size = config_setting_get_member(g, "size");
    if (size) {
        int t = config_setting_type(size);
        if ((t != CONFIG_TYPE_ARRAY && t != CONFIG_TYPE_LIST) || config_setting_length(size) != 2)
            return fail(c, size, "size: expected [width, height]");
        if (int_of(c, config_setting_get_elem(size, 0), "width", 16, 8192, &p->width) ||
            int_of(c, config_setting_get_elem(size, 1), "height", 16, 8192, &p->height))
            return -1;
    } else {
        /* panels of SC_PANEL_DEFAULT_H square, with the title row, strip and caption below */
        uint32_t w = SC_PANEL_DEFAULT_H * p->npanels;
        p->width = w > 8192 ? 8192 : w;
        uint32_t h = SC_PANEL_DEFAULT_H + sc_picture_chrome_height(c->s, p, p->width);
        p->height = h > 8192 ? 8192 : h;
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * The file.
 */

static void free_arrays(sc_scene *s)
{
    free(s->meshes);
    free(s->objects);
    free(s->pictures);
}

static int parse_root(ctx *c, const config_setting_t *root)
{
    static const char *const keys[] = {"name",   "description", "tier",     "envmap_size", "camera",
                                       "meshes", "objects",     "pictures", NULL};
    sc_scene *s = c->s;
    if (check_keys(c, root, keys, "the scene"))
        return -1;
    if (config_setting_get_member(root, "name")) {
        if (name_of_setting(c, root, "scene", s->name))
            return -1;
    }
    uint32_t tier = TG_TIER_EXACT;
    s->envmap_size = 256;
    if (get_string(c, root, "description", s->description, sizeof s->description) ||
        get_enum(c, root, "tier", "tier", tier_names, &tier) ||
        get_uint(c, root, "envmap_size", 8, 8192, &s->envmap_size))
        return -1;
    s->tier = (tg_tier)tier;

    if (need(c, root, "camera", "scene") || need(c, root, "meshes", "scene") ||
        need(c, root, "objects", "scene"))
        return -1;
    int bad;
    const config_setting_t *cam = group_member(c, root, "camera", "scene", &bad);
    if (bad || parse_camera(c, cam, &s->camera))
        return -1;

    const config_setting_t *l;
    if (list_member(c, root, "meshes", SC_MAX_MESHES, "meshes", &l))
        return -1;
    int n = config_setting_length(l);
    if (n == 0)
        return fail(c, l, "at least one mesh is needed");
    s->meshes = calloc((size_t)n, sizeof *s->meshes);
    if (!s->meshes)
        return fail(c, l, "out of memory");
    for (int i = 0; i < n; i++) {
        const config_setting_t *g = config_setting_get_elem(l, (unsigned)i);
        if (parse_mesh(c, g, &s->meshes[i]))
            return -1;
        for (int j = 0; j < i; j++)
            if (strcmp(s->meshes[j].name, s->meshes[i].name) == 0)
                return fail(c, config_setting_get_member(g, "name"),
                            "duplicate mesh name '%s' (first defined at line %u)",
                            s->meshes[i].name, s->meshes[j].line);
        s->nmeshes = (uint32_t)i + 1;
    }

    if (list_member(c, root, "objects", SC_MAX_OBJECTS, "objects", &l))
        return -1;
    n = config_setting_length(l);
    if (n == 0)
        return fail(c, l, "at least one object is needed");
    s->objects = calloc((size_t)n, sizeof *s->objects);
    if (!s->objects)
        return fail(c, l, "out of memory");
    for (int i = 0; i < n; i++) {
        if (parse_object(c, config_setting_get_elem(l, (unsigned)i), &s->objects[i], (uint32_t)i))
            return -1;
        s->nobjects = (uint32_t)i + 1;
    }

    if (list_member(c, root, "pictures", SC_MAX_PICTURES, "pictures", &l))
        return -1;
    n = l ? config_setting_length(l) : 0;
    if (n > 0) {
        s->pictures = calloc((size_t)n, sizeof *s->pictures);
        if (!s->pictures)
            return fail(c, l, "out of memory");
    }
    for (int i = 0; i < n; i++) {
        if (parse_picture(c, config_setting_get_elem(l, (unsigned)i), &s->pictures[i], (uint32_t)i))
            return -1;
        s->npictures = (uint32_t)i + 1;
    }
    return 0;
}

/* The whole file at path (a regular file, a FIFO, a device...) in a malloc'd buffer with a NUL
 * after its *len bytes. 0, or an errno value: open's (ENOENT, EACCES, ENOTDIR, ELOOP...),
 * EISDIR for a directory, read's, EFBIG above SC_SCENE_FILE_MAX bytes, ENOMEM. */
static int read_whole(const char *path, char **buf, size_t *len)
{
    *buf = NULL, *len = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return errno;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return e;
    }
    if (S_ISDIR(st.st_mode)) {
        close(fd);
        return EISDIR;
    }
    if (S_ISREG(st.st_mode) && st.st_size > (off_t)SC_SCENE_FILE_MAX) {
        close(fd);
        return EFBIG;
    }
    size_t cap = S_ISREG(st.st_mode) ? (size_t)st.st_size + 1 : 4096, n = 0;
    char *b = malloc(cap);
    int e = b ? 0 : ENOMEM;
    while (!e) {
        if (n + 1 >= cap) {
            size_t nc = cap * 2;
            char *nb = realloc(b, nc);
            if (!nb) {
                e = ENOMEM;
                break;
            }
            b = nb, cap = nc;
        }
        ssize_t k = read(fd, b + n, cap - 1 - n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            e = errno;
        else if (k == 0)
            break;
        else if ((n += (size_t)k) > SC_SCENE_FILE_MAX)
            e = EFBIG;
    }
    close(fd);
    if (e) {
        free(b);
        return e;
    }
    b[n] = 0;
    *buf = b, *len = n;
    return 0;
}

static void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int sc_scene_load(const char *path, sc_scene *out, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = 0;
    if (out)
        memset(out, 0, sizeof *out);
    if (!path || !out) {
        set_err(err, errlen, "%s:0: no path or no output", path ? path : "(null)");
        return -1;
    }
    if (strlen(path) >= SC_PATH_MAX) {
        set_err(err, errlen, "%s:0: path too long", path);
        return -1;
    }
    sc_scene *s = calloc(1, sizeof *s);
    if (!s) {
        set_err(err, errlen, "%s:0: out of memory", path);
        return -1;
    }
    memcpy(s->path, path, strlen(path) + 1);
    const char *slash = strrchr(path, '/');
    if (slash == path)
        memcpy(s->dir, "/", 2);
    else if (slash) {
        memcpy(s->dir, path, (size_t)(slash - path));
        s->dir[slash - path] = 0;
    } else
        memcpy(s->dir, ".", 2);
    /* default name: the file name without directory and extension */
    const char *base = slash ? slash + 1 : path;
    size_t bl = strcspn(base, ".");
    if (bl >= SC_NAME_MAX)
        bl = SC_NAME_MAX - 1;
    memcpy(s->name, base, bl);
    s->name[bl] = 0;

    /* the text is read here (libconfig 1.5 says neither why a file cannot be read nor, for a
     * directory, that it cannot), scanned for the integer literals libconfig does not keep,
     * and parsed from memory */
    char *text = NULL;
    size_t len = 0;
    int e = read_whole(path, &text, &len);
    if (e) {
        if (e == EFBIG)
            set_err(err, errlen, "%s:0: cannot read scene file: larger than the limit of %u bytes",
                    path, (unsigned)SC_SCENE_FILE_MAX);
        else
            set_err(err, errlen, "%s:0: cannot read scene file: %s", path, strerror(e));
        free(s);
        return -1;
    }
    lits L;
    memset(&L, 0, sizeof L);
    scan_literals(&L, NULL, text, len, s->dir, 0);
    if (L.inc_errno) {
        const char *why = L.inc_errno == EFBIG ? "larger than the scene file limit"
                          : L.inc_errno == -1  ? "not a regular file"
                                               : strerror(L.inc_errno);
        if (L.inc_in) /* in an included file: the scene's path first, line 0, then where */
            set_err(err, errlen, "%s:0: @include \"%s\", line %d: cannot read @include \"%s\": %s",
                    path, L.inc_in, L.inc_line, L.inc_name, why);
        else
            set_err(err, errlen, "%s:%d: cannot read @include \"%s\": %s", path, L.inc_line,
                    L.inc_name, why);
        lits_free(&L);
        free(text);
        free(s);
        return -1;
    }
    FILE *mem = len ? fmemopen(text, len, "r") : NULL;
    if (L.nomem || (len && !mem)) {
        set_err(err, errlen, "%s:0: out of memory", path);
        if (mem)
            fclose(mem);
        lits_free(&L);
        free(text);
        free(s);
        return -1;
    }
    config_t cf;
    config_init(&cf);
    config_set_include_dir(&cf, s->dir);
    errno = 0;
    int read_ok = mem ? config_read(&cf, mem) : config_read_string(&cf, "");
    e = errno;
    if (mem)
        fclose(mem);
    free(text);
    if (!read_ok) {
        if (config_error_type(&cf) == CONFIG_ERR_FILE_IO) {
            set_err(err, errlen, "%s:0: cannot read scene file%s%s", path, e ? ": " : "",
                    e ? strerror(e) : "");
        } else {
            const char *etext = config_error_text(&cf);
            const char *hint = "";
            if (etext && strstr(etext, "mismatched element type"))
                hint = " (numbers in one array must all be integers or all floats: write 1.0, "
                       "not 1)";
            set_err(err, errlen, "%s:%d: %s%s",
                    config_error_file(&cf) ? config_error_file(&cf) : path, config_error_line(&cf),
                    etext ? etext : "parse error", hint);
        }
        config_destroy(&cf);
        lits_free(&L);
        free(s);
        return -1;
    }
    ctx c = {path, err, errlen, s, &L};
    int rc = parse_root(&c, config_root_setting(&cf));
    if (rc == 0)
        rc = unread_literal(&c);
    config_destroy(&cf);
    lits_free(&L);
    if (rc) {
        free_arrays(s);
        free(s);
        return -1;
    }
    *out = *s;
    free(s);
    return 0;
}

void sc_scene_free(sc_scene *s)
{
    if (!s)
        return;
    free_arrays(s);
    memset(s, 0, sizeof *s);
}

int sc_scene_find_object(const sc_scene *s, const char *name)
{
    if (!s || !name)
        return -1;
    for (uint32_t i = 0; i < s->nobjects; i++)
        if (strcmp(s->objects[i].name, name) == 0)
            return (int)i;
    return -1;
}

int sc_scene_find_mesh(const sc_scene *s, const char *name)
{
    if (!s || !name)
        return -1;
    for (uint32_t i = 0; i < s->nmeshes; i++)
        if (strcmp(s->meshes[i].name, name) == 0)
            return (int)i;
    return -1;
}

/* ---------------------------------------------------------------------------------------------
 * Math: 4x4 matrices in double, row-vector convention, rounded to float at the end.
 */

static void d_identity(double m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = (i % 5 == 0) ? 1.0 : 0.0;
}

/* c = a * b (apply a, then b) */
static void d_mul(const double a[16], const double b[16], double c[16])
{
    double t[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double sum = 0.0;
            for (int k = 0; k < 4; k++)
                sum += a[4 * i + k] * b[4 * k + j];
            t[4 * i + j] = sum;
        }
    memcpy(c, t, sizeof t);
}

static void d_to_float(const double a[16], float m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = (float)a[i];
}

/* Rotation about a unit-length-after-normalization axis by deg degrees, as
 * D3DXMatrixRotationAxis: m[4r+c] = R[c][r] with R the column-vector Rodrigues matrix. */
static void d_rotation(const float axis[3], double deg, double m[16])
{
    double x = (double)axis[0], y = (double)axis[1], z = (double)axis[2];
    double l = sqrt(x * x + y * y + z * z);
    d_identity(m);
    if (!(l > 0.0))
        return;
    x /= l;
    y /= l;
    z /= l;
    double a = fmod(deg, 360.0) * (PI / 180.0);
    double co = cos(a), si = sin(a), t = 1.0 - co;
    m[0] = co + t * x * x;
    m[1] = t * x * y + si * z;
    m[2] = t * x * z - si * y;
    m[4] = t * x * y - si * z;
    m[5] = co + t * y * y;
    m[6] = t * y * z + si * x;
    m[8] = t * x * z + si * y;
    m[9] = t * y * z - si * x;
    m[10] = co + t * z * z;
}

void sc_scene_camera(const sc_scene *s, uint32_t frame, float eye[3], float target[3], float up[3])
{
    const sc_camera *cam = &s->camera;
    uint32_t f = cam->frames ? (frame < cam->frames ? frame : cam->frames - 1) : 0;
    if (cam->path == SC_CAMERA_ORBIT) {
        double e[3];
        orbit_eye(cam, f, e);
        for (int i = 0; i < 3; i++) {
            eye[i] = (float)e[i];
            target[i] = cam->target[i];
            up[i] = cam->up[i];
        }
        return;
    }
    if (cam->nkeys == 0) {
        const float dflt_eye[3] = {0.0f, 0.0f, -1.0f}, dflt_up[3] = {0.0f, 1.0f, 0.0f};
        for (int i = 0; i < 3; i++) {
            eye[i] = dflt_eye[i];
            target[i] = 0.0f;
            up[i] = dflt_up[i];
        }
        return;
    }
    const sc_camera_key *a = &cam->keys[0], *b = a;
    double t = 0.0;
    if (f >= cam->keys[cam->nkeys - 1].frame) {
        a = b = &cam->keys[cam->nkeys - 1];
    } else if (f > cam->keys[0].frame) {
        uint32_t k = 0;
        while (k + 1 < cam->nkeys && cam->keys[k + 1].frame <= f)
            k++;
        a = &cam->keys[k];
        b = &cam->keys[k + 1];
        t = (double)(f - a->frame) / (double)(b->frame - a->frame);
    }
    for (int i = 0; i < 3; i++) {
        eye[i] = (float)((double)a->eye[i] + ((double)b->eye[i] - (double)a->eye[i]) * t);
        target[i] =
            (float)((double)a->target[i] + ((double)b->target[i] - (double)a->target[i]) * t);
        up[i] = (float)((double)a->up[i] + ((double)b->up[i] - (double)a->up[i]) * t);
    }
}

static void world_d(const sc_object *o, uint32_t frame, double m[16])
{
    double r[16];
    d_identity(m);
    for (int i = 0; i < 3; i++)
        m[5 * i] = (double)o->scale[i];
    for (uint32_t k = 0; k < o->nrot; k++) {
        const sc_rotation *ro = &o->rot[k];
        if (ro->euler) {
            static const float ax[3][3] = {
                {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
            for (int i = 0; i < 3; i++) {
                d_rotation(ax[i], (double)ro->v[i], r);
                d_mul(m, r, m);
            }
        } else {
            d_rotation(ro->v, (double)ro->v[3], r);
            d_mul(m, r, m);
        }
    }
    if (o->spin) {
        double deg = fmod((double)o->spin_degrees * (double)frame, 360.0);
        d_rotation(o->spin_axis, deg, r);
        d_mul(m, r, m);
    }
    d_identity(r);
    r[12] = (double)o->translate[0];
    r[13] = (double)o->translate[1];
    r[14] = (double)o->translate[2];
    d_mul(m, r, m);
}

void sc_scene_world(const sc_scene *s, const sc_object *o, uint32_t frame, float m[16])
{
    (void)s;
    double d[16];
    world_d(o, frame, d);
    d_to_float(d, m);
}

static void bones_d(const sc_scene *s, const sc_object *o, uint32_t frame, double b[4][16])
{
    for (int k = 0; k < 4; k++)
        d_identity(b[k]);
    uint32_t blend = o->tg.api == TG_API_D3D ? o->tg.vertex_blend : 0;
    if (blend == 0 || o->tg.bend_period == 0 || !s || o->mesh >= s->nmeshes)
        return;
    const sc_mesh_desc *me = &s->meshes[o->mesh];
    if (me->kind != SC_MESH_CYLINDER || me->bones < 2)
        return;
    double phase = 2.0 * PI * (double)(frame % o->tg.bend_period) / (double)o->tg.bend_period;
    double step = (double)o->tg.bend_amplitude * sin(phase) / (double)(me->bones - 1);
    static const float zaxis[3] = {0.0f, 0.0f, 1.0f};
    double r[16], t[16], joint[16];
    d_rotation(zaxis, step, r);
    for (uint32_t j = 1; j <= blend; j++) {
        /* J_j = T(-p_j) * R * T(p_j), p_j = (0, height j / bones, 0) */
        double y = (double)me->height * (double)j / (double)me->bones;
        d_identity(t);
        t[13] = -y;
        d_mul(t, r, joint);
        d_identity(t);
        t[13] = y;
        d_mul(joint, t, joint);
        /* bone k (k >= j) = J_k * ... * J_j * ... * J_1: J_j goes before the joints below it */
        for (uint32_t k = j; k <= blend; k++)
            d_mul(joint, b[k], b[k]);
    }
}

void sc_scene_bones(const sc_scene *s, const sc_object *o, uint32_t frame, float m[4][16])
{
    double b[4][16];
    bones_d(s, o, frame, b);
    for (int k = 0; k < 4; k++)
        d_to_float(b[k], m[k]);
}

void sc_scene_blend_worlds(const sc_scene *s, const sc_object *o, uint32_t frame, float m[4][16])
{
    double b[4][16], w[16];
    bones_d(s, o, frame, b);
    world_d(o, frame, w);
    for (int k = 0; k < 4; k++) {
        d_mul(b[k], w, b[k]);
        d_to_float(b[k], m[k]);
    }
}

/* The 2D affine map (u, v) -> (a u + tu, b v + tv) with the translation in row one_row. */
static void d_affine2(double a, double b, double tu, double tv, uint32_t one_row, double m[16])
{
    d_identity(m);
    m[0] = a;
    m[5] = b;
    m[4 * one_row + 0] = tu;
    m[4 * one_row + 1] = tv;
}

void sc_texmat_compose_at(const sc_texop *ops, uint32_t n, uint32_t one_row, const float *wv,
                          uint32_t frame, float m[16])
{
    double acc[16], x[16];
    d_identity(acc);
    if (one_row != 2)
        one_row = 3;
    for (uint32_t i = 0; i < n; i++) {
        const sc_texop *op = &ops[i];
        switch (op->kind) {
        case SC_TEXOP_IDENTITY:
            d_identity(x);
            break;
        case SC_TEXOP_ARTICLE: {
            float id[16], t[16];
            for (int k = 0; k < 16; k++)
                id[k] = (k % 5 == 0) ? 1.0f : 0.0f;
            const float *l2e = op->article.world_view ? (wv ? wv : id) : op->article.local_to_eye;
            tg_article_texture_matrix(l2e, op->article.bias42, t);
            for (int k = 0; k < 16; k++)
                x[k] = (double)t[k];
            break;
        }
        case SC_TEXOP_TRIM: {
            double f = (double)op->trim.factor;
            d_affine2(f, f, 0.5 * (1.0 - f), 0.5 * (1.0 - f), one_row, x);
            break;
        }
        case SC_TEXOP_TILE: {
            double cols = (double)op->tile.cols, rows = (double)op->tile.rows;
            double col = (double)(op->tile.index % op->tile.cols);
            double row = (double)(op->tile.index / op->tile.cols);
            d_affine2(1.0 / cols, 1.0 / rows, col / cols, row / rows, one_row, x);
            break;
        }
        case SC_TEXOP_ELLIPSE: {
            double sx = (double)op->ellipse.sx, sy = (double)op->ellipse.sy;
            d_affine2(sx, sy, 0.5 * (1.0 - sx), 0.5 * (1.0 - sy), one_row, x);
            break;
        }
        case SC_TEXOP_MATRIX:
            for (int k = 0; k < 16; k++)
                x[k] = (double)op->matrix.m[k];
            break;
        case SC_TEXOP_SCROLL:
            /* a whole period of a repeating texture is taken off: the same image, and the
             * translation stays small whatever the frame */
            d_affine2(1.0, 1.0, fmod((double)op->scroll.du * (double)frame, 1.0),
                      fmod((double)op->scroll.dv * (double)frame, 1.0), one_row, x);
            break;
        default:
            d_identity(x);
            break;
        }
        if (i == 0)
            memcpy(acc, x, sizeof acc); /* a single op is passed on exactly (signed zeros too) */
        else
            d_mul(acc, x, acc);
    }
    d_to_float(acc, m);
}

void sc_texmat_compose_ex(const sc_texop *ops, uint32_t n, uint32_t one_row, const float *wv,
                          float m[16])
{
    sc_texmat_compose_at(ops, n, one_row, wv, 0, m);
}

void sc_texmat_compose(const sc_texop *ops, uint32_t n, float m[16])
{
    sc_texmat_compose_ex(ops, n, 3, NULL, m);
}

void sc_stage_texmat(const sc_object *o, uint32_t k, const float *wv, uint32_t frame,
                     float m[16])
{
    const sc_stage *st = &o->stage[k < SC_MAX_STAGES ? k : 0];
    sc_texmat_compose_at(st->texops, st->ntexops, st->texmat_one_row, wv, frame, m);
}

void sc_object_texmat(const sc_object *o, const float *wv, float m[16])
{
    sc_stage_texmat(o, 0, wv, 0, m);
}

void sc_object_state_at(const sc_object *o, const float *wv, uint32_t frame, tg_state *st)
{
    const sc_texgen *t = &o->tg;
    uint32_t n = o->nstages >= 1 && o->nstages <= SC_MAX_STAGES ? o->nstages : 1;
    if (t->api == TG_API_GL) {
        tg_state_init_gl(st);
        for (uint32_t k = 0; k < n; k++) {
            const sc_stage *sg = &o->stage[k];
            tg_stage_state *ss = &st->stage[k];
            for (int c = 0; c < 4; c++) {
                ss->gl_texgen[c] = sg->gl_texgen[c];
                if (sg->gl_texgen[c] == TG_GL_EYE_LINEAR)
                    memcpy(ss->eye_plane[c], sg->plane[c], sizeof ss->eye_plane[c]);
                else if (sg->gl_texgen[c] == TG_GL_OBJECT_LINEAR)
                    memcpy(ss->object_plane[c], sg->plane[c], sizeof ss->object_plane[c]);
            }
        }
        st->gl_normalize = t->gl_normalize;
        st->gl_rescale_normal = t->gl_rescale_normal;
    } else {
        tg_state_init_d3d(st);
        for (uint32_t k = 0; k < n; k++) {
            /* stage k reads set k: the runner fills it from the stage's passthru source */
            st->stage[k].texcoord_index = o->stage[k].tci | k;
            st->stage[k].ttff = o->stage[k].ttff;
        }
        st->local_viewer = t->local_viewer;
        st->normalize_normals = t->normalize_normals;
        st->vertex_blend = t->vertex_blend;
    }
    st->stage_count = n;
    st->spheremap = t->spheremap;
    st->nonlocal = t->nonlocal;
    st->count1 = t->count1;
    st->blend_normal = t->blend_normal;
    st->singular = t->singular;
    st->position = t->position;
    st->projected = t->projected;
    st->tier = t->tier;
    for (uint32_t k = 0; k < n; k++)
        sc_stage_texmat(o, k, wv, frame, st->stage[k].texture);
}

void sc_object_state(const sc_object *o, const float *wv, tg_state *st)
{
    sc_object_state_at(o, wv, 0, st);
}
