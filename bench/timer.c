/* timer.c - pass timing for the manually timed cases, and the core clock.
 *
 * bench_ticks() reads the TSC (lfence; rdtsc) where the CPU has an invariant TSC, else
 * CLOCK_MONOTONIC in ns. The tick rate is calibrated against CLOCK_MONOTONIC over 20 ms.
 * bench_measure_ghz() times a chain of dependent adds (one cycle each on every x86 core since
 * the P6), which gives the clock the core actually runs at while busy: the number used to turn
 * ns into cycles. */
#include <stdint.h>
#include <time.h>

#include "bench.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <x86intrin.h>
#define BENCH_X86 1
#endif

static uint64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int use_tsc = -1;
static double tick_hz;
static double overhead = -1.0;

static int have_invariant_tsc(void)
{
#ifdef BENCH_X86
    unsigned a, b, c, d;
    if (!__get_cpuid(0x80000000u, &a, &b, &c, &d) || a < 0x80000007u)
        return 0;
    __get_cpuid(0x80000007u, &a, &b, &c, &d);
    return (d >> 8) & 1u;
#else
    return 0;
#endif
}

static void init_timer(void)
{
    if (use_tsc >= 0)
        return;
    use_tsc = have_invariant_tsc();
    if (!use_tsc) {
        tick_hz = 1e9;
        return;
    }
#ifdef BENCH_X86
    uint64_t t0 = mono_ns(), c0 = __rdtsc(), t1;
    do
        t1 = mono_ns();
    while (t1 - t0 < 20000000u);
    uint64_t c1 = __rdtsc();
    tick_hz = (double)(c1 - c0) * 1e9 / (double)(t1 - t0);
#endif
}

uint64_t bench_ticks(void)
{
    if (use_tsc < 0)
        init_timer();
#ifdef BENCH_X86
    if (use_tsc) {
        _mm_lfence();
        uint64_t t = __rdtsc();
        _mm_lfence();
        return t;
    }
#endif
    return mono_ns();
}

double bench_ticks_per_sec(void)
{
    init_timer();
    return tick_hz;
}

double bench_timer_overhead_ticks(void)
{
    if (overhead >= 0.0)
        return overhead;
    init_timer();
    uint64_t best = UINT64_MAX;
    for (int i = 0; i < 2000; i++) {
        uint64_t a = bench_ticks();
        uint64_t b = bench_ticks();
        if (b - a < best)
            best = b - a;
    }
    overhead = (double)best;
    return overhead;
}

void bench_dep_adds(uint64_t n)
{
    uint64_t x = 0;
    for (uint64_t i = 0; i < n; i += 8) {
#ifdef BENCH_X86
        __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
                         "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
                         : "+r"(x));
#else
        __asm__ volatile("" : "+r"(x));
        x += 8;
#endif
    }
    __asm__ volatile("" ::"r"(x));
}

double bench_measure_ghz(void)
{
    static double ghz;
    if (ghz > 0.0)
        return ghz;
    double best = 0.0;
    for (int rep = 0; rep < 5; rep++) {
        const uint64_t n = 8u << 20;
        uint64_t t0 = mono_ns();
        bench_dep_adds(n);
        uint64_t t1 = mono_ns();
        double g = (double)n / (double)(t1 - t0);
        if (g > best)
            best = g;
    }
    ghz = best;
    return ghz;
}
