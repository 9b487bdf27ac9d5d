/* json.h - a small streaming JSON writer for the tool's --json outputs (docs/json.md).
 *
 * One writer per document. Values are written in order; the writer puts the commas, the
 * indentation (two spaces a level) and the quotes. Inside an object every value takes a key;
 * inside an array and at the top level the key is NULL. Strings are escaped as RFC 8259 asks:
 * '"', '\\' and the control characters U+0000..U+001F (as \n, \t, ... or \u00XX); bytes that do
 * not form valid UTF-8 become U+FFFD, so the output is always valid UTF-8. A double that is not
 * finite is written as null (JSON has no NaN or infinity); finite doubles are written in the
 * shortest of %.15g / %.17g that reads back as the same double, in the C locale's format (the
 * tool never calls setlocale).
 *
 * Misuse (a key inside an array, a missing key inside an object, more than TJ_DEPTH levels, an
 * end that does not match its begin) is a programming error: the writer sets `bad`, which
 * tj_finish reports. */
#ifndef TG_TOOL_JSON_H
#define TG_TOOL_JSON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

enum { TJ_DEPTH = 16 };

typedef struct tj {
    FILE *f;
    int depth;             /* open containers */
    char kind[TJ_DEPTH];   /* '{' or '[' per level */
    int count[TJ_DEPTH];   /* values written so far per level */
    int top_done;          /* the top-level value is complete */
    int bad;               /* misuse seen */
} tj;

void tj_init(tj *w, FILE *f);
void tj_object(tj *w, const char *key); /* begin an object */
void tj_array(tj *w, const char *key);  /* begin an array */
void tj_end(tj *w);                     /* end the innermost object or array */
void tj_str(tj *w, const char *key, const char *s);          /* NULL s: null */
void tj_strn(tj *w, const char *key, const char *s, size_t n); /* n bytes of s */
/* An array under key of the non-empty pieces of s between separator characters sep (e.g. a
 * plan's space-separated stage list); s NULL is an empty array. */
void tj_split(tj *w, const char *key, const char *s, char sep);
void tj_int(tj *w, const char *key, long long v);
void tj_uint(tj *w, const char *key, unsigned long long v);
void tj_num(tj *w, const char *key, double v);
void tj_bool(tj *w, const char *key, int v);
void tj_null(tj *w, const char *key);
/* Ends the document with a newline. 0 if it is complete and well formed, -1 otherwise. */
int tj_finish(tj *w);

/* The JSON string literal of s[0..n), quotes included, to f (what tj_strn writes). */
void tj_write_string(FILE *f, const char *s, size_t n);

#endif
