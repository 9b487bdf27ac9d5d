/* evalparse.h - the input reader of `texgen eval` (src/tool/eval.c): lines of text, one vertex
 * per line, blank-separated numbers. Kept apart from eval.c so that the fuzz target
 * (fuzz/fuzz_eval.c) runs exactly the code the tool runs. */
#ifndef TG_TOOL_EVALPARSE_H
#define TG_TOOL_EVALPARSE_H

#include <stddef.h>
#include <stdio.h>

enum {
    EVAL_LINE_MAX_LEN = 4096, /* longest accepted data line (comment lines may be longer) */
    EVAL_MAX_VALUES = 6 + 3 + 8 * 4 /* x y z nx ny nz, 3 blend weights, 8 texcoord sets of 4 */
};

typedef struct eval_reader {
    FILE *f;
    const char *name; /* for messages: the file name or "<stdin>" */
    unsigned long line;
    char buf[EVAL_LINE_MAX_LEN + 1];
} eval_reader;

/* Reads the next line into r->buf (without its newline). Returns 1 for a line, 0 at the end of
 * the input, -1 after reporting an error (tool_error: read error, NUL byte, a data line longer
 * than EVAL_LINE_MAX_LEN). */
int eval_next_line(eval_reader *r);

/* Parses exactly `want` blank-separated finite numbers of s into vals (at least want entries).
 * Returns 0, or -1 with a reason in err (`layout` names the expected fields in the message). */
int eval_parse_vertex(const char *s, float *vals, size_t want, const char *layout, char *err,
                      size_t errlen);

/* The next vertex: skips blank lines and lines whose first non-blank character is '#', parses
 * the next line with eval_parse_vertex. Returns 1 with vals set, 0 at the end of the input, -1
 * after reporting an error ("NAME:LINE: reason" through tool_error). */
int eval_read_vertex(eval_reader *r, float *vals, size_t want, const char *layout);

#endif
