/* json.c - the tool's JSON writer (json.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"

void tj_init(tj *w, FILE *f)
{
    memset(w, 0, sizeof *w);
    w->f = f;
}

/* Length of the valid UTF-8 sequence at s (n bytes left), or 0 if the bytes there are not one
 * (a stray continuation byte, an overlong form, a surrogate, a value above U+10FFFF, a
 * sequence cut short). */
static size_t utf8_len(const unsigned char *s, size_t n)
{
    unsigned char c = s[0];
    size_t len;
    unsigned char lo = 0x80, hi = 0xBF; /* the range of the second byte */
    if (c < 0x80)
        return 1;
    if (c >= 0xC2 && c <= 0xDF)
        len = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        len = 3;
        if (c == 0xE0)
            lo = 0xA0; /* no overlong forms */
        else if (c == 0xED)
            hi = 0x9F; /* no surrogates */
    } else if (c >= 0xF0 && c <= 0xF4) {
        len = 4;
        if (c == 0xF0)
            lo = 0x90;
        else if (c == 0xF4)
            hi = 0x8F; /* at most U+10FFFF */
    } else {
        return 0;
    }
    if (n < len || s[1] < lo || s[1] > hi)
        return 0;
    for (size_t k = 2; k < len; k++)
        if (s[k] < 0x80 || s[k] > 0xBF)
            return 0;
    return len;
}

void tj_write_string(FILE *f, const char *str, size_t n)
{
    const unsigned char *s = (const unsigned char *)str;
    fputc('"', f);
    for (size_t i = 0; i < n;) {
        unsigned char c = s[i];
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc(c, f);
            i++;
        } else if (c < 0x20) {
            switch (c) {
            case '\b': fputs("\\b", f); break;
            case '\f': fputs("\\f", f); break;
            case '\n': fputs("\\n", f); break;
            case '\r': fputs("\\r", f); break;
            case '\t': fputs("\\t", f); break;
            default: fprintf(f, "\\u%04x", (unsigned)c); break;
            }
            i++;
        } else {
            size_t len = utf8_len(s + i, n - i);
            if (len == 0) {
                fputs("\xEF\xBF\xBD", f); /* U+FFFD for one byte that is not UTF-8 */
                i++;
            } else {
                fwrite(s + i, 1, len, f);
                i += len;
            }
        }
    }
    fputc('"', f);
}

/* Before a value: the comma, the newline and indentation, the key. */
static void value_start(tj *w, const char *key)
{
    if (w->depth == 0) {
        if (w->top_done || key)
            w->bad = 1;
        return;
    }
    int d = w->depth - 1;
    if ((w->kind[d] == '{') != (key != NULL))
        w->bad = 1;
    fputs(w->count[d] ? ",\n" : "\n", w->f);
    for (int k = 0; k < w->depth; k++)
        fputs("  ", w->f);
    if (key) {
        tj_write_string(w->f, key, strlen(key));
        fputs(": ", w->f);
    }
    w->count[d]++;
}

static void value_end(tj *w)
{
    if (w->depth == 0)
        w->top_done = 1;
}

static void open_container(tj *w, const char *key, char kind)
{
    value_start(w, key);
    if (w->depth >= TJ_DEPTH) {
        w->bad = 1;
        return;
    }
    fputc(kind, w->f);
    w->kind[w->depth] = kind;
    w->count[w->depth] = 0;
    w->depth++;
}

void tj_object(tj *w, const char *key)
{
    open_container(w, key, '{');
}

void tj_array(tj *w, const char *key)
{
    open_container(w, key, '[');
}

void tj_end(tj *w)
{
    if (w->depth == 0) {
        w->bad = 1;
        return;
    }
    w->depth--;
    if (w->count[w->depth]) {
        fputc('\n', w->f);
        for (int k = 0; k < w->depth; k++)
            fputs("  ", w->f);
    }
    fputc(w->kind[w->depth] == '{' ? '}' : ']', w->f);
    value_end(w);
}

void tj_strn(tj *w, const char *key, const char *s, size_t n)
{
    value_start(w, key);
    tj_write_string(w->f, s, n);
    value_end(w);
}

void tj_str(tj *w, const char *key, const char *s)
{
    if (!s)
        tj_null(w, key);
    else
        tj_strn(w, key, s, strlen(s));
}

void tj_int(tj *w, const char *key, long long v)
{
    value_start(w, key);
    fprintf(w->f, "%lld", v);
    value_end(w);
}

void tj_uint(tj *w, const char *key, unsigned long long v)
{
    value_start(w, key);
    fprintf(w->f, "%llu", v);
    value_end(w);
}

void tj_num(tj *w, const char *key, double v)
{
    if (!isfinite(v)) {
        tj_null(w, key);
        return;
    }
    char buf[40];
    snprintf(buf, sizeof buf, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, sizeof buf, "%.17g", v);
    value_start(w, key);
    fputs(buf, w->f);
    value_end(w);
}

void tj_bool(tj *w, const char *key, int v)
{
    value_start(w, key);
    fputs(v ? "true" : "false", w->f);
    value_end(w);
}

void tj_null(tj *w, const char *key)
{
    value_start(w, key);
    fputs("null", w->f);
    value_end(w);
}

int tj_finish(tj *w)
{
    if (w->depth != 0 || !w->top_done)
        w->bad = 1;
    fputc('\n', w->f);
    return w->bad ? -1 : 0;
}

void tj_split(tj *w, const char *key, const char *s, char sep)
{
    const char set[2] = {sep, '\0'};
    tj_array(w, key);
    for (const char *q = s ? s : ""; *q;) {
        size_t len = strcspn(q, set);
        if (len)
            tj_strn(w, NULL, q, len);
        q += len + (q[len] == sep);
    }
    tj_end(w);
}
