// register.cc - registers the C case table (cases.c) with Google Benchmark; the only C++ file.
//
// Every case becomes one benchmark named after its row, timed in process CPU time (or by hand,
// see below). Counters:
//   items_per_second  vertices/s          bytes_per_second  logical bytes read + written
//   ns_per_vertex     ns per vertex       (case counters: errors, expected mispredicts, ...)
// Cases with a prepare function are timed by hand: prepare() runs untimed before every pass,
// and only run() lies between the two TSC reads (less the timer's own cost).
//
// Extra flags (removed before Google Benchmark sees the command line; --help lists them):
//   --full           also register the full-sweep cases (16M vertices, more sizes)
//   --list           print the case names and exit
//   --check-naive    check every naive loop against texgen's exact tier and exit (status 1
//                    when one differs by more than BENCH_NAIVE_TOL)
//   --progress[=FD]  report progress on file descriptor FD (default 2, standard error): on a
//                    terminal one line updated in place (cases done of total, elapsed seconds),
//                    otherwise a line as each group of cases starts and one as it finishes
//
// On the console, counters that hold times (names with an `ns` field: ns_per_vertex,
// pass_ns_median, ...) are printed in seconds with an SI prefix ("1.23ns", "250ps"); the JSON
// keeps them in nanoseconds as their names say.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench.h"

namespace {

// ---------------------------------------------------------------------------------------------
// progress

const char *group_words(const char *g)
{
    static const char *const words[][2] = {
        {"clock", "the core clock"},
        {"floor", "memory-floor copies"},
        {"sweep", "every mode, ISA and tier"},
        {"stores", "store kinds"},
        {"wc", "write-combining"},
        {"naive", "gcc's plain loops"},
        {"readback", "uncached read-back"},
        {"branch", "z-check branch study"},
        {"pair", "alternated pairs for the speed goals"},
        {"call", "per-call cost"},
    };
    for (const auto &w : words)
        if (std::strcmp(w[0], g) == 0)
            return w[1];
    return g;
}

std::string size_words(size_t n)
{
    char buf[32];
    if (n >= (1u << 20) && n % (1u << 20) == 0)
        std::snprintf(buf, sizeof buf, "%zuM", n >> 20);
    else if (n >= 1024 && n % 1024 == 0)
        std::snprintf(buf, sizeof buf, "%zuk", n >> 10);
    else
        std::snprintf(buf, sizeof buf, "%zu", n);
    return buf;
}

// A step is a run of consecutive cases (in registration order, after the filter) of one group.
struct step {
    size_t first, count;
    std::string label; // "sweep at 16k vertices (every mode, ISA and tier)"
};

struct progress {
    FILE *out = nullptr;
    bool tty = false;
    size_t total = 0;
    std::map<const bench_case *, size_t> index; // case -> position among the selected cases
    std::vector<size_t> step_of;                // position -> step
    std::vector<step> steps;
    std::chrono::steady_clock::time_point t0, step_t0;
    long cur = -1;      // position of the case running now
    long cur_step = -1; // its step

    double elapsed(std::chrono::steady_clock::time_point since) const
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
    }

    void line(size_t done, const char *what)
    {
        if (tty)
            std::fprintf(out, "\rbench: %zu/%zu cases, %.0f s: %s\033[K", done, total,
                         elapsed(t0), what);
        else
            std::fprintf(out, "bench: %zu/%zu cases, %.0f s: %s\n", done, total, elapsed(t0),
                         what);
        std::fflush(out);
    }

    void finish_step()
    {
        if (cur_step < 0 || tty)
            return;
        const step &s = steps[static_cast<size_t>(cur_step)];
        char buf[256];
        std::snprintf(buf, sizeof buf, "done   %s in %.0f s", s.label.c_str(), elapsed(step_t0));
        line(s.first + s.count, buf);
    }

    // called whenever Google Benchmark runs a case (several times per case: its repetitions)
    void starting(const bench_case *c)
    {
        if (!out)
            return;
        auto it = index.find(c);
        if (it == index.end() || static_cast<long>(it->second) == cur)
            return;
        cur = static_cast<long>(it->second);
        const size_t si = step_of[it->second];
        const step &s = steps[si];
        if (static_cast<long>(si) != cur_step) {
            finish_step();
            cur_step = static_cast<long>(si);
            step_t0 = std::chrono::steady_clock::now();
            if (!tty) {
                char buf[256];
                std::snprintf(buf, sizeof buf, "start  %s: %zu case%s", s.label.c_str(), s.count,
                              s.count == 1 ? "" : "s");
                line(s.first, buf);
            }
        }
        if (tty)
            line(it->second, s.label.c_str());
    }

    void end()
    {
        if (!out)
            return;
        if (tty) {
            std::fprintf(out, "\rbench: %zu/%zu cases, %.0f s\033[K\n", total, total, elapsed(t0));
            std::fflush(out);
        } else {
            finish_step();
        }
    }
};

progress prog;

// The instance name Google Benchmark matches --benchmark_filter against.
std::string instance_name(const bench_case *c)
{
    std::string s = c->name;
    if (c->iterations > 0)
        s += "/iterations:" + std::to_string(c->iterations);
    if (c->prepare)
        s += "/manual_time";
    return s;
}

// The cases --benchmark_filter selects, as Google Benchmark 1.7 does (POSIX extended regular
// expression searched in the name; a leading '-' negates it; empty, "all" or "." selects all).
// Only for the progress count: a filter this cannot parse counts every case.
std::vector<const bench_case *> selected(const bench_case *cases, size_t n)
{
    std::vector<const bench_case *> out;
    std::string spec = benchmark::GetBenchmarkFilter();
    bool all = spec.empty() || spec == "all" || spec == ".";
    bool neg = !all && spec[0] == '-';
    if (neg)
        spec.erase(0, 1);
    std::regex re;
    if (!all) {
        try {
            re = std::regex(spec, std::regex::extended);
        } catch (const std::regex_error &) {
            all = true;
        }
    }
    for (size_t i = 0; i < n; i++)
        if (all || std::regex_search(instance_name(&cases[i]), re) != neg)
            out.push_back(&cases[i]);
    return out;
}

void progress_init(int fd, const bench_case *cases, size_t n)
{
    prog.out = fd == 2 ? stderr : fd == 1 ? stdout : fdopen(fd, "w");
    if (!prog.out) {
        std::fprintf(stderr, "texgen_bench: --progress=%d: %s\n", fd, std::strerror(errno));
        std::exit(1);
    }
    prog.tty = isatty(fd) != 0;
    std::vector<const bench_case *> sel = selected(cases, n);
    prog.total = sel.size();
    prog.step_of.resize(sel.size());
    for (size_t i = 0; i < sel.size(); i++) {
        prog.index[sel[i]] = i;
        if (i == 0 || std::strcmp(sel[i]->group, sel[i - 1]->group) != 0)
            prog.steps.push_back(step{i, 0, ""});
        step &s = prog.steps.back();
        s.count++;
        prog.step_of[i] = prog.steps.size() - 1;
    }
    for (step &s : prog.steps) {
        const bench_case *c = sel[s.first];
        bool one_size = true;
        for (size_t i = s.first; i < s.first + s.count; i++)
            one_size = one_size && sel[i]->size == c->size;
        s.label = c->group;
        if (one_size && std::strcmp(c->group, "clock") != 0)
            s.label += " at " + size_words(c->size) + " vertices";
        s.label += std::string(" (") + group_words(c->group) + ")";
    }
    prog.t0 = std::chrono::steady_clock::now();
}

// ---------------------------------------------------------------------------------------------
// console: time counters in seconds with an SI prefix

bool is_time_counter(const std::string &name)
{
    // a field "ns" in the name: ns_per_vertex, pass_ns_median, added_ns_per_call, ...
    return name == "ns" || name.rfind("ns_", 0) == 0 || name.find("_ns_") != std::string::npos ||
           (name.size() > 3 && name.compare(name.size() - 3, 3, "_ns") == 0);
}

class console_reporter : public benchmark::ConsoleReporter {
public:
    explicit console_reporter(OutputOptions o) : ConsoleReporter(o) {}

protected:
    void PrintRunData(const Run &run) override
    {
        Run r = run;
        // (cv aggregates are percentages, printed as such)
        if (!(r.run_type == Run::RT_Aggregate &&
              r.aggregate_unit == benchmark::StatisticUnit::kPercentage))
            for (auto &kv : r.counters)
                if (is_time_counter(kv.first)) {
                    // the value is final here; the flags only choose the unit: an inverted
                    // rate prints as seconds
                    kv.second.value *= 1e-9;
                    kv.second.flags = static_cast<benchmark::Counter::Flags>(
                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
                    kv.second.oneK = benchmark::Counter::kIs1000;
                }
        ConsoleReporter::PrintRunData(r);
    }
};

// Google Benchmark's own choice of console options (--benchmark_color,
// --benchmark_counters_tabular), read from the command line it will parse.
benchmark::ConsoleReporter::OutputOptions console_options(const std::vector<char *> &args,
                                                          std::string *format)
{
    std::string color = "auto";
    bool tabular = false;
    *format = "console";
    for (size_t i = 1; i < args.size(); i++) {
        std::string a = args[i];
        auto val = [&a](const char *flag, std::string *v) {
            std::string f = std::string("--") + flag;
            if (a == f) {
                *v = "true";
                return true;
            }
            if (a.rfind(f + "=", 0) == 0) {
                *v = a.substr(f.size() + 1);
                return true;
            }
            return false;
        };
        std::string v;
        if (val("benchmark_color", &v))
            color = v;
        else if (val("benchmark_counters_tabular", &v))
            tabular = v == "true" || v == "yes" || v == "1" || v == "on";
        else if (val("benchmark_format", &v))
            *format = v;
    }
    bool use_color;
    if (color == "auto") {
        const char *term = std::getenv("TERM");
        use_color = isatty(1) && term && *term && std::strcmp(term, "dumb") != 0;
    } else {
        use_color = color == "true" || color == "yes" || color == "1" || color == "on";
    }
    int o = benchmark::ConsoleReporter::OO_None;
    if (use_color)
        o |= benchmark::ConsoleReporter::OO_Color;
    if (tabular)
        o |= benchmark::ConsoleReporter::OO_Tabular;
    return static_cast<benchmark::ConsoleReporter::OutputOptions>(o);
}

void help()
{
    std::printf(
        "texgen_bench: texgen's benchmark harness (bench/README.md); scripts/bench.sh runs it.\n"
        "\n"
        "Harness flags:\n"
        "  --list           print the case names (of the quick sweep; with --full, the full one)\n"
        "                   and exit\n"
        "  --full           register the full sweep: also 16M vertices (DRAM), more sizes\n"
        "  --progress[=FD]  report progress on file descriptor FD (default 2): on a terminal one\n"
        "                   line updated in place, otherwise a line per group of cases\n"
        "  --check-naive    compare every naive loop with texgen's exact tier (relative\n"
        "                   difference at most 1e-4) and exit: status 1 if one differs\n"
        "\n"
        "Google Benchmark flags:\n");
    std::fflush(stdout);
    benchmark::PrintDefaultHelp();
}

void run_case(benchmark::State &state, const bench_case *c)
{
    prog.starting(c);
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
        if (n > 0) {
            // and the quartiles, the middle half of the passes (the report's spread)
            state.counters["ns_per_vertex_median"] = benchmark::Counter(med * 1e9 / n);
            state.counters["ns_per_vertex_p25"] =
                benchmark::Counter(pass_s[pass_s.size() / 4] * 1e9 / n);
            state.counters["ns_per_vertex_p75"] =
                benchmark::Counter(pass_s[(3 * pass_s.size()) / 4] * 1e9 / n);
        }
    }
    if (ctx.label)
        state.SetLabel(ctx.label);
    if (c->teardown)
        c->teardown(&ctx);
}

} // namespace

int main(int argc, char **argv)
{
    int full = 0, list = 0, check_naive = 0, progress_fd = -1;
    std::vector<char *> args;
    for (int i = 0; i < argc; i++) {
        if (i > 0 && std::strcmp(argv[i], "--full") == 0)
            full = 1;
        else if (i > 0 && std::strcmp(argv[i], "--list") == 0)
            list = 1;
        else if (i > 0 && std::strcmp(argv[i], "--check-naive") == 0)
            check_naive = 1;
        else if (i > 0 && std::strcmp(argv[i], "--progress") == 0)
            progress_fd = 2;
        else if (i > 0 && std::strncmp(argv[i], "--progress=", 11) == 0) {
            char *end;
            long fd = std::strtol(argv[i] + 11, &end, 10);
            if (end == argv[i] + 11 || *end || fd < 0 || fd > 1024) {
                std::fprintf(stderr, "texgen_bench: --progress=FD wants a file descriptor, not "
                                     "'%s'\n", argv[i] + 11);
                return 1;
            }
            progress_fd = static_cast<int>(fd);
        } else
            args.push_back(argv[i]);
    }
    std::string format;
    const benchmark::ConsoleReporter::OutputOptions console_opts = console_options(args, &format);
    int nargs = static_cast<int>(args.size());
    args.push_back(nullptr);

    if (check_naive) {
        int bad = bench_check_naive_loops(stdout);
        std::printf("%s\n", bad ? "naive loops: some differ from texgen's exact tier"
                                 : "naive loops: all within 1e-4 of texgen's exact tier");
        return bad ? 1 : 0;
    }

    const bench_case *cases;
    size_t ncases = bench_cases(full, &cases);
    if (list) {
        for (size_t i = 0; i < ncases; i++)
            std::printf("%s\n", cases[i].name);
        return 0;
    }

    benchmark::Initialize(&nargs, args.data(), help);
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
    if (progress_fd >= 0)
        progress_init(progress_fd, cases, ncases);
    if (format == "console") {
        console_reporter display(console_opts);
        benchmark::RunSpecifiedBenchmarks(&display);
    } else {
        benchmark::RunSpecifiedBenchmarks();
    }
    prog.end();
    benchmark::Shutdown();
    return 0;
}
