/* cpu.c - CPU feature detection, the ISA cap, and the choice of kernel table.
 *
 * Compiled with baseline flags only: nothing here may use an instruction the CPU might lack.
 * Detection checks the maximum CPUID leaf before reading leaf 7, OSXSAVE before XGETBV, and
 * the OS-saved state (YMM: XCR0 bits 1-2; ZMM: bits 1-2 and 5-7) before an ISA is usable. FMA
 * is checked apart from AVX2. Detection and the cap are published with atomics: racing first
 * calls compute the same values, so no lock is needed. */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#if defined(__x86_64__) || defined(__i386__)
#define TG_X86 1
#include <cpuid.h>

static uint64_t xgetbv0(void)
{
    uint32_t lo, hi;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return ((uint64_t)hi << 32) | lo;
}

static uint32_t detect(void)
{
    unsigned a, b, c, d;
    uint32_t f = 0;
    unsigned max = __get_cpuid_max(0, NULL);
    if (max < 1)
        return 0;
    __cpuid(1, a, b, c, d);
    if (d & (1u << 26))
        f |= TG_CPU_SSE2;
    if (c & (1u << 19))
        f |= TG_CPU_SSE41;
    if (c & (1u << 28))
        f |= TG_CPU_AVX;
    if (c & (1u << 12))
        f |= TG_CPU_FMA;
    if (c & (1u << 27)) { /* OSXSAVE: XGETBV is available */
        uint64_t xcr0 = xgetbv0();
        if ((xcr0 & 0x6) == 0x6)
            f |= TG_CPU_OS_YMM;
        if ((xcr0 & 0xE6) == 0xE6)
            f |= TG_CPU_OS_ZMM;
    }
    if (max >= 7) {
        __cpuid_count(7, 0, a, b, c, d);
        if (b & (1u << 5))
            f |= TG_CPU_AVX2;
        if (b & (1u << 16))
            f |= TG_CPU_AVX512F;
        if (b & (1u << 17))
            f |= TG_CPU_AVX512DQ;
        if (b & (1u << 30))
            f |= TG_CPU_AVX512BW;
        if (b & (1u << 31))
            f |= TG_CPU_AVX512VL;
    }
    return f;
}
#else
#define TG_X86 0
static uint32_t detect(void)
{
    return 0;
}
#endif

#define TG_DETECTED 0x80000000u
static _Atomic uint32_t cpu_flags; /* 0: not detected yet */

uint32_t tg_cpu_flags(void)
{
    uint32_t f = atomic_load_explicit(&cpu_flags, memory_order_acquire);
    if (!f) {
        f = detect() | TG_DETECTED;
        atomic_store_explicit(&cpu_flags, f, memory_order_release);
    }
    return f & ~TG_DETECTED;
}

int tg_isa_supported(tg_isa isa)
{
    uint32_t f = tg_cpu_flags();
    const uint32_t avx2 = TG_CPU_AVX | TG_CPU_AVX2 | TG_CPU_FMA | TG_CPU_OS_YMM;
    const uint32_t avx512 =
        avx2 | TG_CPU_AVX512F | TG_CPU_AVX512VL | TG_CPU_AVX512DQ | TG_CPU_OS_ZMM;
    if (!TG_X86 && isa != TG_ISA_SCALAR)
        return 0;
    switch (isa) {
    case TG_ISA_SCALAR:
        return 1;
    case TG_ISA_SSE2:
        return (f & TG_CPU_SSE2) != 0;
    case TG_ISA_AVX2:
        return (f & avx2) == avx2 && (f & TG_CPU_SSE2);
    case TG_ISA_AVX512:
        return (f & avx512) == avx512 && (f & TG_CPU_SSE2);
    }
    return 0;
}

static _Atomic int best_isa = -1; /* -1: not computed yet */

tg_isa tg_isa_best(void)
{
    int b = atomic_load_explicit(&best_isa, memory_order_acquire);
    if (b < 0) {
        b = TG_ISA_SCALAR;
        for (int i = TG_ISA_AVX512; i > TG_ISA_SCALAR; i--)
            if (tg_isa_supported((tg_isa)i)) {
                b = i;
                break;
            }
        atomic_store_explicit(&best_isa, b, memory_order_release);
    }
    return (tg_isa)b;
}

/* 1 if s equals the lower-case ASCII name in any case ("SSE2", "Avx512"); no locale involved. */
static int same_name_any_case(const char *s, const char *name)
{
    for (; *name; s++, name++) {
        char c = *s;
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (c != *name)
            return 0;
    }
    return *s == '\0';
}

/* TEXGEN_ISA: an ISA name (tg_isa_name's spelling) in any case. */
static int parse_isa(const char *s, tg_isa *out)
{
    for (int i = TG_ISA_SCALAR; s && i <= TG_ISA_AVX512; i++)
        if (same_name_any_case(s, tg_isa_name((tg_isa)i))) {
            *out = (tg_isa)i;
            return 1;
        }
    return 0;
}

static _Atomic int isa_cap = -1; /* -1: not read from the environment yet */

tg_isa tg_isa_cap(void)
{
    int c = atomic_load_explicit(&isa_cap, memory_order_acquire);
    if (c < 0) {
        tg_isa e;
        int v = parse_isa(getenv("TEXGEN_ISA"), &e) ? (int)e : (int)TG_ISA_AVX512;
        int expected = -1;
        atomic_compare_exchange_strong(&isa_cap, &expected, v);
        c = atomic_load_explicit(&isa_cap, memory_order_acquire);
    }
    return (tg_isa)c;
}

/* min(best, cap), published whenever the cap changes; -1: not computed yet. Read once per
 * run, so a run finishes on the ISA it started with. */
_Atomic int tg_active_isa_published = -1;

static int compute_active(void)
{
    tg_isa best = tg_isa_best();
    int cap = atomic_load(&isa_cap); /* seq_cst: see tg_isa_set_cap */
    if (cap < 0)
        cap = (int)tg_isa_cap();
    return cap < (int)best ? cap : (int)best;
}

/* Concurrent calls with different caps: each setter publishes min(best, cap) and then checks
 * that the cap it computed from is still the current one, else publishes again. All of these
 * accesses are seq_cst, so the last value published is computed from the last cap stored:
 * once the setters return, tg_isa_active() agrees with tg_isa_cap(). */
tg_status tg_isa_set_cap(tg_isa cap)
{
    if ((unsigned)cap > TG_ISA_AVX512)
        return TG_ERR_ENUM;
    atomic_store(&isa_cap, (int)cap);
    for (;;) {
        int a = compute_active();
        atomic_store(&tg_active_isa_published, a);
        if (compute_active() == a)
            break;
    }
    return TG_OK;
}

tg_isa tg_isa_active(void)
{
    int a = atomic_load_explicit(&tg_active_isa_published, memory_order_acquire);
    if (a < 0) {
        a = compute_active();
        int expected = -1; /* a concurrent tg_isa_set_cap wins */
        if (!atomic_compare_exchange_strong(&tg_active_isa_published, &expected, a))
            a = expected;
    }
    return (tg_isa)a;
}

const char *tg_isa_name(tg_isa isa)
{
    switch (isa) {
    case TG_ISA_SCALAR:
        return "scalar";
    case TG_ISA_SSE2:
        return "sse2";
    case TG_ISA_AVX2:
        return "avx2";
    case TG_ISA_AVX512:
        return "avx512";
    }
    return "unknown";
}

#if TG_X86
const tg_kernels *const tg_kernels_table[4][4] = {
    {&tg_kernels_scalar, &tg_kernels_scalar, &tg_kernels_scalar, &tg_kernels_scalar_precise},
    {&tg_kernels_sse2[0], &tg_kernels_sse2[1], &tg_kernels_sse2[2], &tg_kernels_sse2[3]},
    {&tg_kernels_avx2[0], &tg_kernels_avx2[1], &tg_kernels_avx2[2], &tg_kernels_avx2[3]},
    {&tg_kernels_avx512[0], &tg_kernels_avx512[1], &tg_kernels_avx512[2], &tg_kernels_avx512[3]},
};
#else
#define TG_SCALAR_ROW                                                                              \
    {&tg_kernels_scalar, &tg_kernels_scalar, &tg_kernels_scalar, &tg_kernels_scalar_precise}
const tg_kernels *const tg_kernels_table[4][4] = {TG_SCALAR_ROW, TG_SCALAR_ROW, TG_SCALAR_ROW,
                                                  TG_SCALAR_ROW};
#endif

tg_isa tg_plan_isa(const tg_plan *p)
{
    return p && p->forced_isa >= 0 ? (tg_isa)p->forced_isa : tg_isa_active();
}

tg_tier tg_plan_tier(const tg_plan *p)
{
    return p ? p->tier : TG_TIER_EXACT;
}

tg_status tg_plan_set_isa(tg_plan *p, tg_isa isa)
{
    if (!p)
        return TG_ERR_NULL;
    if ((unsigned)isa > TG_ISA_AVX512)
        return TG_ERR_ENUM;
    if (!tg_isa_supported(isa))
        return TG_ERR_UNSUPPORTED;
    p->forced_isa = (int)isa;
    for (uint32_t i = 0; i < TG_MAX_STAGES; i++)
        if (p->sub[i])
            tg_plan_set_isa(p->sub[i], isa);
    for (int k = 0; k <= 4; k++)
        if (p->kvar[k])
            tg_plan_set_isa(p->kvar[k], isa);
    return TG_OK;
}
