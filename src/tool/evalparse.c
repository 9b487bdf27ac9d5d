/* evalparse.c - the input reader of `texgen eval` (see evalparse.h). */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "evalparse.h"
#include "tool.h"

/* Reads the next line into r->buf (without its newline). Returns 1 for a line, 0 at the end of
 * the input, -1 after reporting an error. */
int eval_next_line(eval_reader *r)
{
    size_t n = 0;
    int too_long = 0, nul = 0;
    int c = getc_unlocked(r->f);
    if (c == EOF) {
        if (ferror(r->f)) {
            tool_error("%s: read error: %s", r->name, strerror(errno));
            return -1;
        }
        return 0;
    }
    r->line++;
    while (c != EOF && c != '\n') {
        if (c == '\0')
            nul = 1;
        if (n < EVAL_LINE_MAX_LEN)
            r->buf[n++] = (char)c;
        else
            too_long = 1;
        c = getc_unlocked(r->f);
    }
    if (c == EOF && ferror(r->f)) {
        tool_error("%s:%lu: read error: %s", r->name, r->line, strerror(errno));
        return -1;
    }
    r->buf[n] = '\0';
    if (nul) {
        tool_error("%s:%lu: NUL byte in line", r->name, r->line);
        return -1;
    }
    if (too_long) {
        const char *p = r->buf;
        while (isspace((unsigned char)*p))
            p++;
        if (*p != '#') {
            tool_error("%s:%lu: line longer than %d characters", r->name, r->line,
                       EVAL_LINE_MAX_LEN);
            return -1;
        }
    }
    return 1;
}

/* Parses exactly `want` blank-separated numbers. Returns 0, or -1 with a reason in err. */
int eval_parse_vertex(const char *s, float *vals, size_t want, const char *layout, char *err,
                      size_t errlen)
{
    size_t got = 0;
    const char *p = s;
    for (;;) {
        while (isspace((unsigned char)*p))
            p++;
        if (*p == '\0')
            break;
        if (got == want) {
            size_t total = got;
            while (*p) {
                total++;
                while (*p && !isspace((unsigned char)*p))
                    p++;
                while (isspace((unsigned char)*p))
                    p++;
            }
            snprintf(err, errlen, "expected %zu numbers (%s), got %zu", want, layout, total);
            return -1;
        }
        char *e;
        float v;
        if (tool_parse_float(p, &e, &v, err, errlen) != 0) {
            size_t l = strlen(err);
            snprintf(err + l, errlen - l, " (number %zu)", got + 1);
            return -1;
        }
        if (*e != '\0' && !isspace((unsigned char)*e)) {
            char q[TOOL_QUOTE_MAX];
            tool_quote(p, strcspn(p, " \t\r\n\v\f"), q, sizeof q);
            snprintf(err, errlen, "'%s' is not a number (number %zu)", q, got + 1);
            return -1;
        }
        vals[got++] = v;
        p = e;
    }
    if (got != want) {
        snprintf(err, errlen, "expected %zu numbers (%s), got %zu", want, layout, got);
        return -1;
    }
    return 0;
}

int eval_read_vertex(eval_reader *r, float *vals, size_t want, const char *layout)
{
    for (;;) {
        int got = eval_next_line(r);
        if (got <= 0)
            return got;
        const char *p = r->buf;
        while (isspace((unsigned char)*p))
            p++;
        if (*p == '\0' || *p == '#')
            continue;

        char err[320];
        if (eval_parse_vertex(p, vals, want, layout, err, sizeof err) != 0) {
            tool_error("%s:%lu: %s", r->name, r->line, err);
            return -1;
        }
        return 1;
    }
}
