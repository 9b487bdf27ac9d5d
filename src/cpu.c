/* cpu.c - CPU feature detection and the active stage table.
 *
 * Compiled with baseline flags only: nothing here may use an instruction the CPU might lack.
 * Detection checks the maximum CPUID leaf before reading leaf 7, OSXSAVE before XGETBV, and
 * the OS-saved state (YMM: XCR0 bits 1-2; ZMM: bits 1-2 and 5-7) before reporting AVX or
 * AVX-512 as usable. FMA is reported apart from AVX2. */
#include <stdatomic.h>

#include "internal.h"

#if defined(__x86_64__) || defined(__i386__)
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
    int osxsave = (c & (1u << 27)) != 0;
    int avx = (c & (1u << 28)) != 0;
    int fma = (c & (1u << 12)) != 0;
    uint64_t xcr0 = osxsave ? xgetbv0() : 0;
    if ((xcr0 & 0x6) == 0x6)
        f |= TG_CPU_OS_YMM;
    if ((xcr0 & 0xE6) == 0xE6)
        f |= TG_CPU_OS_ZMM;
    if (avx)
        f |= TG_CPU_AVX;
    if (fma)
        f |= TG_CPU_FMA;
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
static uint32_t detect(void)
{
    return 0;
}
#endif

/* 0 means "not detected yet"; bit 31 marks a completed detection. */
static _Atomic uint32_t cpu_flags;

uint32_t tg_cpu_flags(void)
{
    uint32_t f = atomic_load_explicit(&cpu_flags, memory_order_acquire);
    if (!f) {
        f = detect() | 0x80000000u; /* racing threads compute the same value */
        atomic_store_explicit(&cpu_flags, f, memory_order_release);
    }
    return f & 0x7FFFFFFFu;
}

tg_isa tg_isa_active(void)
{
    return TG_ISA_SCALAR;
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

const tg_stage_fn *tg_active_stages(void)
{
    return tg_stages_scalar;
}
