/* fuzz_eval.c - libFuzzer target: the `texgen eval` input reader (src/tool/evalparse.c, the code
 * the tool runs).
 *
 * Input: the first byte chooses the line layout the tool would expect (blend weights = b & 3,
 * texcoords = (b >> 2) % 5, as --vertex-blend / --tex-count), the rest is the text read
 * through a FILE (fmemopen), as from stdin.
 * Properties: no crash or sanitizer report; the reader terminates with 0 (end of input) or -1
 * (an error reported); line numbers only grow; every accepted vertex has exactly the expected
 * count of finite numbers (NaN, Inf and out-of-range values are errors); each line also goes
 * through eval_parse_vertex directly with a short error buffer, whose message must stay
 * NUL-terminated inside it, and whose verdict must match the reader's. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "evalparse.h"
#include "fuzz_common.h"

int fuzz_eval_one(const uint8_t *data, size_t size)
{
    if (size < 2 || size > 1024 * 1024)
        return 0;
    unsigned blend = data[0] & 3u, tex = (data[0] >> 2) % 5u;
    size_t want = 6 + blend + tex;
    const char *layout = "x y z nx ny nz [w] [t]";

    FILE *f = fmemopen((void *)(data + 1), size - 1, "r");
    if (!f)
        return 0;
    static eval_reader r; /* 4 KiB line buffer */
    r.f = f;
    r.name = "<fuzz>";
    r.line = 0;
    unsigned long last_line = 0;
    for (;;) {
        float vals[EVAL_MAX_VALUES + 1];
        vals[want] = 12345.0f; /* must stay: the reader writes exactly `want` values */
        int got = eval_read_vertex(&r, vals, want, layout);
        FUZZ_CHECK(got >= -1 && got <= 1, "eval_read_vertex returned %d", got);
        FUZZ_CHECK(r.line >= last_line, "line number went back");
        last_line = r.line;
        if (got <= 0)
            break;
        FUZZ_CHECK(vals[want] == 12345.0f, "value written past the %zu expected", want);
        for (size_t k = 0; k < want; k++)
            FUZZ_CHECK(isfinite(vals[k]), "line %lu: number %zu accepted but not finite",
                       r.line, k + 1);
        FUZZ_CHECK(strlen(r.buf) <= EVAL_LINE_MAX_LEN, "line buffer overrun");

        /* The same line again, with a short message buffer. */
        float again[EVAL_MAX_VALUES];
        char err[24];
        memset(err, 0x5a, sizeof err);
        size_t elen = 1 + (size_t)(data[0] % (sizeof err - 1));
        FUZZ_CHECK(eval_parse_vertex(r.buf, again, want, layout, err, elen) == 0,
                   "line %lu accepted by the reader but not by eval_parse_vertex", r.line);
        FUZZ_CHECK(memcmp(again, vals, want * sizeof(float)) == 0, "parse not deterministic");
    }
    /* Failing lines: a short buffer must hold a terminated (truncated) message. */
    if (r.line > 0 && strlen(r.buf) <= EVAL_LINE_MAX_LEN) {
        float vals[EVAL_MAX_VALUES];
        char err[24];
        memset(err, 0x5a, sizeof err);
        size_t elen = 1 + (size_t)(data[0] % (sizeof err - 1));
        if (eval_parse_vertex(r.buf, vals, want, layout, err, elen) != 0)
            FUZZ_CHECK(memchr(err, '\0', elen) != NULL, "message not terminated in %zu bytes",
                       elen);
    }
    fclose(f);
    return 0;
}

FUZZ_ENTRY(fuzz_eval_one)
