/* floor_body.h - the memory-floor copy, one body for every vector width.
 *
 * Included by floor_<isa>.c after defining V (vector type), VW (floats per vector),
 * VLOADU, VSTOREU, VSTREAM (aligned non-temporal store), VADD and FLOOR_FN (the exported name).
 * The copy has a kernel's access pattern: r input streams, w output streams, r loads and w
 * stores per vertex, o_k = in_k + in_(k+w) + ... (one add per extra input, so no load can be
 * dropped and the copy is still bound by loads and stores, never by arithmetic); with more
 * outputs than inputs (w > r) o_k = in_(k mod r). */

static inline __attribute__((always_inline)) void
floor_impl(const float *const *in, const int r, float *const *out, const int w, size_t n,
           const int stream)
{
    const float *p[BENCH_FLOOR_MAX_R];
    float *q[BENCH_FLOOR_MAX_W];
    for (int k = 0; k < BENCH_FLOOR_MAX_R; k++)
        p[k] = in[k < r ? k : 0];
    for (int k = 0; k < BENCH_FLOOR_MAX_W; k++)
        q[k] = out[k < w ? k : 0];
    size_t i = 0;
    for (; i + VW <= n; i += VW) {
        V a[BENCH_FLOOR_MAX_R], o[BENCH_FLOOR_MAX_W];
        for (int k = 0; k < r; k++)
            a[k] = VLOADU(p[k] + i);
        for (int k = 0; k < w; k++)
            o[k] = a[k % r];
        for (int k = w; k < r; k++)
            o[k % w] = VADD(o[k % w], a[k]);
        for (int k = 0; k < w; k++) {
            if (stream)
                VSTREAM(q[k] + i, o[k]);
            else
                VSTOREU(q[k] + i, o[k]);
        }
    }
    for (; i < n; i++) {
        float o[BENCH_FLOOR_MAX_W];
        for (int k = 0; k < w; k++)
            o[k] = p[k % r][i];
        for (int k = w; k < r; k++)
            o[k % w] += p[k][i];
        for (int k = 0; k < w; k++)
            q[k][i] = o[k];
    }
    if (stream)
        _mm_sfence();
}

void FLOOR_FN(const float *const *in, int r, float *const *out, int w, size_t n, int stream)
{
    /* streaming stores need aligned destinations: the pool's are 64-byte aligned */
    for (int k = 0; k < w; k++)
        if (((uintptr_t)out[k] % (VW * sizeof(float))) != 0)
            stream = 0;
#define FLOOR_CASE(R, W)                                                                       \
    if (r == (R) && w == (W)) {                                                                \
        if (stream)                                                                            \
            floor_impl(in, R, out, W, n, 1);                                                   \
        else                                                                                   \
            floor_impl(in, R, out, W, n, 0);                                                   \
        return;                                                                                \
    }
    FLOOR_CASE(2, 2)
    FLOOR_CASE(3, 2)
    FLOOR_CASE(3, 3)
    FLOOR_CASE(6, 2)
    FLOOR_CASE(6, 3)
    FLOOR_CASE(3, 4)
    FLOOR_CASE(8, 5)
    FLOOR_CASE(8, 11)
#undef FLOOR_CASE
}
