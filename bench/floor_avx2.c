/* floor_avx2.c - the memory floor with AVX (32-byte) loads and stores, normal or streaming
 * (_mm256_stream_ps). Compiled with -mavx2; called only where tg_isa_supported(AVX2). */
#include <immintrin.h>
#include <stdint.h>

#include "bench.h"

#define V __m256
#define VW 8
#define VLOADU(p) _mm256_loadu_ps(p)
#define VSTOREU(p, v) _mm256_storeu_ps(p, v)
#define VSTREAM(p, v) _mm256_stream_ps(p, v)
#define VADD(a, b) _mm256_add_ps(a, b)
#define FLOOR_FN bench_floor_avx2
#include "floor_body.h"
