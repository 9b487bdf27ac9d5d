// register.cc - registers the C case table (cases.c) with Google Benchmark; the only C++ file.
//
// Every case becomes one benchmark named after its row, timed in process CPU time (or by hand,
// see below). Counters:
//   items_per_second  vertices/s          bytes_per_second  logical bytes read + written
//   ns_per_vertex     ns per vertex       (case counters: errors, expected mispredicts, ...)
// Cases with a prepare function are timed by hand: prepare() runs untimed before every pass,
// and only run() lies between the two TSC reads (less the timer's own cost).
//
// Extra flags (removed before Google Benchmark sees the command line):
//   --full     also register the full-sweep cases (16M vertices, more sizes)
//   --list     print the case names and exit
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench.h"

namespace {

void run_case(benchmark::State &state, const bench_case *c)
{
    bench_ctx ctx;
    std::memset(&ctx, 0, sizeof ctx);
    ctx.c = c;
    if (c->setup(&ctx) != 0) {
        state.SkipWithError(ctx.error ? ctx.error : "setup failed");
        if (c->teardown)
            c->teardown(&ctx);
        return;
    }
    std::vector<double> pass_s;
    if (c->prepare) {
        const double tps = bench_ticks_per_sec();
        const double ovh = bench_timer_overhead_ticks();
        pass_s.reserve(static_cast<size_t>(state.max_iterations));
        for (auto _ : state) {
            c->prepare(&ctx);
            uint64_t t0 = bench_ticks();
            c->run(&ctx);
            uint64_t t1 = bench_ticks();
            double ticks = static_cast<double>(t1 - t0) - ovh;
            double s = (ticks > 0.0 ? ticks : 0.0) / tps;
            state.SetIterationTime(s);
            pass_s.push_back(s);
        }
    } else {
        for (auto _ : state) {
            c->run(&ctx);
            benchmark::ClobberMemory();
        }
    }
    if (c->finish)
        c->finish(&ctx);
    const double n = static_cast<double>(ctx.n);
    const auto iters = static_cast<int64_t>(state.iterations());
    state.SetItemsProcessed(iters * static_cast<int64_t>(ctx.n));
    state.SetBytesProcessed(static_cast<int64_t>(static_cast<double>(iters) * n *
                                                 ctx.bytes_per_vertex));
    if (n > 0) // calls of 0 vertices (validation and dispatch alone) have no per-vertex time
        state.counters["ns_per_vertex"] = benchmark::Counter(
            n * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    for (int i = 0; i < ctx.ncounters; i++) {
        const bench_counter &k = ctx.counters[i];
        state.counters[k.name] =
            k.kind == BC_PER_PASS ? benchmark::Counter(k.value, benchmark::Counter::kAvgIterations)
                                  : benchmark::Counter(k.value);
    }
    if (!pass_s.empty() && !c->finish) {
        // The median pass: robust to a pass that was preempted on a shared machine (the
        // mean, which Google Benchmark reports as the time, is not).
        std::sort(pass_s.begin(), pass_s.end());
        double med = pass_s[pass_s.size() / 2];
        state.counters["pass_ns_median"] = benchmark::Counter(med * 1e9);
        if (n > 0)
            state.counters["ns_per_vertex_median"] = benchmark::Counter(med * 1e9 / n);
    }
    if (ctx.label)
        state.SetLabel(ctx.label);
    if (c->teardown)
        c->teardown(&ctx);
}

} // namespace

int main(int argc, char **argv)
{
    int full = 0, list = 0;
    std::vector<char *> args;
    for (int i = 0; i < argc; i++) {
        if (i > 0 && std::strcmp(argv[i], "--full") == 0)
            full = 1;
        else if (i > 0 && std::strcmp(argv[i], "--list") == 0)
            list = 1;
        else
            args.push_back(argv[i]);
    }
    int nargs = static_cast<int>(args.size());
    args.push_back(nullptr);

    const bench_case *cases;
    size_t ncases = bench_cases(full, &cases);
    if (list) {
        for (size_t i = 0; i < ncases; i++)
            std::printf("%s\n", cases[i].name);
        return 0;
    }

    benchmark::Initialize(&nargs, args.data());
    if (benchmark::ReportUnrecognizedArguments(nargs, args.data()))
        return 1;

    char buf[64];
    benchmark::AddCustomContext("texgen_version", tg_version());
    benchmark::AddCustomContext("texgen_isa_best", tg_isa_name(tg_isa_best()));
    benchmark::AddCustomContext("texgen_isa_active", tg_isa_name(tg_isa_active()));
    std::snprintf(buf, sizeof buf, "%.4f", bench_measure_ghz());
    benchmark::AddCustomContext("core_ghz_dep_add", buf);
    std::snprintf(buf, sizeof buf, "%.4f", bench_ticks_per_sec() * 1e-9);
    benchmark::AddCustomContext("timer_ghz", buf);
    std::snprintf(buf, sizeof buf, "%.1f", bench_timer_overhead_ticks());
    benchmark::AddCustomContext("timer_overhead_ticks", buf);
    benchmark::AddCustomContext("clflushopt", bench_have_clflushopt() ? "yes" : "no (clflush)");
    benchmark::AddCustomContext("sweep", full ? "full" : "quick");

    for (size_t i = 0; i < ncases; i++) {
        const bench_case *c = &cases[i];
        auto *b = benchmark::RegisterBenchmark(
            c->name, [c](benchmark::State &st) { run_case(st, c); });
        b->Unit(benchmark::kNanosecond);
        // CPU time, not wall time, for the automatically timed cases: the machines this runs on
        // are shared, and a descheduled process should not be charged for the time it waited.
        if (c->prepare)
            b->UseManualTime();
        if (c->iterations > 0)
            b->Iterations(c->iterations);
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
