#!/usr/bin/env python3
"""bench_report.py - turn texgen_bench's Google Benchmark JSON into Markdown tables and PNGs.

    scripts/bench_report.py BENCH.json [-o out/bench] [--no-plots] [--quiet] [--size FILE]

Writes OUT/report.md (every table), OUT/summary.md (the speed goals, PASS/MISS, with the case
names) and OUT/*.png, and prints a short plain-text summary (at most 100 columns, in words).
All times are medians over the repetitions of one run (Google Benchmark's `median` aggregate;
the per-pass median for the hand-timed cases), and every ratio compares cases of the same run.
Automatically timed cases use process CPU time. --size FILE: binutils `size` output for the shared
library (scripts/bench.sh writes it), for the code-size row. Exit status 0, or 1 when the JSON or
the size file cannot be read.

Case names are '/'-separated fields (see bench/cases.c). Ratios:
  fraction of the floor = floor ns / kernel ns, the floor being the fastest copy (any width,
      normal or streaming stores) with the kernel's streams at the same size;
  the goals use the `pair/` cases (reference and candidate alternated sample by sample), which
      are robust to a noisy neighbour; the ratio of the separate cases is shown beside them.
Spread and verdicts: a goal's ratio is the median over repetitions of the pair's median
per-sample ratio; its spread runs from the lowest 25th to the highest 75th percentile of the
per-sample ratios over the repetitions (counters ratio_p25, ratio_p75; the z-check rows use the
passes' quartiles, ns_per_vertex_p25/p75, of the two cases). PASS or MISS only when the whole
spread is on one side of the goal, "within noise" otherwise. Without the repetitions in the
JSON (--benchmark_report_aggregates_only) the median aggregate's quartiles are used.
"""
import argparse
import json
import math
import os
import re
import signal
import statistics
import sys

# ------------------------------------------------------------------------------------------
# loading


def clean(name):
    name = re.sub(r"/iterations:\d+", "", name)
    name = re.sub(r"/(manual_time|real_time)", "", name)
    return name


def read_size(path):
    """binutils `size` output (Berkeley format: text data bss dec hex filename) -> dict of the
    first file's text, data, bss (bytes) and file name; ValueError if it has none"""
    with open(path) as f:
        for line in f:
            p = line.split()
            if len(p) >= 6 and p[0].isdigit() and p[1].isdigit() and p[2].isdigit():
                return {"text": int(p[0]), "data": int(p[1]), "bss": int(p[2]),
                        "file": os.path.basename(p[5])}
    raise ValueError("%s: no `size` line (text data bss dec hex filename)" % path)


def load(path):
    with open(path) as f:
        d = json.load(f)
    ctx = d.get("context", {})
    bench = d.get("benchmarks", [])
    runs, reps, errors = {}, {}, {}
    for b in bench:
        name = clean(b.get("run_name", b["name"]))
        if b.get("error_occurred"):
            errors[name] = b.get("error_message", "error")
            continue
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                runs[name] = b
        else:  # a repetition (scripts/bench.sh keeps them in the JSON: the spread)
            reps.setdefault(name, []).append(b)
    for name, lst in reps.items():  # no aggregates: median of each numeric field
        if name in runs:
            continue
        m = dict(lst[0])
        for k, v in lst[0].items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                m[k] = statistics.median(x.get(k, v) for x in lst)
        runs[name] = m
    return ctx, runs, errors, reps


class Data:
    def __init__(self, ctx, runs, errors, rep_runs=None, code_size=None):
        self.ctx, self.runs, self.errors = ctx, runs, errors
        self.code_size = code_size  # read_size's dict, or None
        self.rep_runs = rep_runs or {}  # name -> the repetitions' runs (when the JSON has them)
        self.by = {}
        for name in runs:
            f = name.split("/")
            self.by.setdefault(f[0], {})[tuple(f[1:])] = runs[name]
        clk = self.get("clock", ("dep-add", "na", "na", str(1 << 16)))
        g = None
        if clk and clk.get("ns_per_vertex"):
            g = 1.0 / clk["ns_per_vertex"]
        if not g:
            try:
                g = float(ctx.get("core_ghz_dep_add", "0"))
            except ValueError:
                g = 0.0
        self.ghz = g or float("nan")
        self.reps = max([int(r.get("repetitions", 1)) for r in runs.values()] or [1])
        self.reps = max([self.reps] + [len(v) for v in self.rep_runs.values()])

    def get(self, group, key):
        return self.by.get(group, {}).get(tuple(str(k) for k in key))

    def ns(self, group, key, field=None):
        r = self.get(group, key)
        if not r:
            return None
        if field is None:
            field = "ns_per_vertex_median" if group == "branch" else "ns_per_vertex"
        v = r.get(field)
        return float(v) if v is not None else None

    def keys(self, group):
        return list(self.by.get(group, {}).keys())

    def sizes(self, group):
        return sorted({int(k[-1]) for k in self.keys(group)})


# ------------------------------------------------------------------------------------------
# formatting


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1000:
        return "%.0f" % v
    if a >= 100:
        return "%.1f" % v
    if a >= 0.01:
        return "%.*g" % (digits, v)
    return "%.2e" % v


def ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


def sz(n):
    n = int(n)
    if n >= 1 << 20 and n % (1 << 20) == 0:
        return "%dM" % (n >> 20)
    if n >= 1024 and n % 1024 == 0:
        return "%dk" % (n >> 10)
    return str(n)


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out) + "\n"


ISAS = ["scalar", "sse2", "avx2", "avx512"]
TIERS = ["exact", "fast", "approx", "precise"]


def combos(d):
    isas = [i for i in ISAS if any(k[1] == i for k in d.keys("sweep"))]
    out = []
    for i in isas:
        for t in TIERS:
            if any(k[1] == i and k[2] == t for k in d.keys("sweep")):
                out.append((i, t))
    return out


def best_isa(d):
    return d.ctx.get("texgen_isa_active") or "avx512"


# ------------------------------------------------------------------------------------------
# floors


def floor_soa(d, r, w, n, store=None):
    best = None
    for k in d.keys("floor"):
        if k[0] != "copy%dx%d" % (r, w) or k[3] != str(n):
            continue
        if store and k[2] != store:
            continue
        v = d.ns("floor", k)
        if v is not None and (best is None or v < best):
            best = v
    return best


def floor_aos(d, n):
    vals = [d.ns("floor", k) for k in d.keys("floor") if k[0] == "aos-inplace" and k[3] == str(n)]
    vals = [v for v in vals if v is not None]
    return min(vals) if vals else None


def floor_for(d, key):
    """floor ns/vertex for a sweep key (mode, isa, tier, layout, n)"""
    r = d.get("sweep", key)
    n = key[4]
    if key[3] == "aos":
        return floor_aos(d, n)
    if not r or "streams_in" not in r:
        return None
    return floor_match(d, int(r["streams_in"]), int(r["streams_out"]), n)


def floor_match(d, ri, wo, n):
    """the floor of a kernel reading ri streams and writing wo at size n: the copy with wo writes
    and the fewest reads not below ri (copy3x2 for 3 reads and 2 writes, copy6x2 for 4 to 6
    reads, copy8x5 for the two-stage mix's 8 and 5); None without one"""
    rs = sorted({int(m.group(1)) for m in (re.match(r"copy(\d+)x(\d+)$", k[0]) for k in d.keys("floor"))
                 if m and int(m.group(2)) == wo and int(m.group(1)) >= ri})
    return floor_soa(d, rs[0], wo, n) if rs else None


# ------------------------------------------------------------------------------------------
# sections


def sec_sweep(d, out):
    modes = []
    for k in d.keys("sweep"):
        if k[0] not in modes:
            modes.append(k[0])
    cs = combos(d)
    for layout in ("soa", "aos"):
        for n in d.sizes("sweep"):
            rows = []
            for m in modes:
                row = [m]
                for i, t in cs:
                    key = (m, i, t, layout, str(n))
                    v = d.ns("sweep", key)
                    if v is None:
                        row.append(d.errors.get("sweep/" + "/".join(key), "-"))
                        continue
                    fl = floor_for(d, key)
                    frac = ratio(fl, v)
                    row.append("%s (%s)" % (fmt(v), "%.0f%%" % (100 * frac) if frac else "-"))
                rows.append(row)
            out.append("### Sweep, %s output, %s vertices: ns/vertex (fraction of the memory floor)\n\n"
                       % ("SoA" if layout == "soa" else "interleaved 32-byte", sz(n)))
            out.append(table(["mode"] + ["%s %s" % c for c in cs], rows) + "\n")


def sec_floor(d, out):
    rows = []
    kinds = sorted({k[0] for k in d.keys("floor")}, key=lambda s: (s.startswith("aos"), s))
    sizes = d.sizes("floor")
    for kind in kinds:
        for isa in ISAS:
            for st in ("cached", "stream"):
                vals = [d.ns("floor", (kind, isa, st, n)) for n in sizes]
                if all(v is None for v in vals):
                    continue
                rows.append([kind, isa, st] + [fmt(v) for v in vals])
    out.append("### Memory floor: ns/vertex of the copies (r reads, w writes of 4 bytes per vertex)\n\n")
    out.append(table(["copy", "width", "stores"] + [sz(n) for n in sizes], rows) + "\n")
    out.append("copy3x2 is the SDK mapping's access pattern (3 float streams read, 2 written: "
               "20 B/vertex); aos-inplace reads each 32-byte vertex and writes its tu, tv (8 B) "
               "in place, as the interleaved kernels do.\n\n")


def sec_stores(d, out):
    modes = sorted({k[0] for k in d.keys("stores")})
    isa = best_isa(d)
    for m in modes:
        rows = []
        for layout in ("soa", "aos"):
            for n in d.sizes("stores"):
                vals = {f: d.ns("stores", (m, isa, f, layout, n)) for f in ("default", "cached", "stream", "wc")}
                if all(v is None for v in vals.values()):
                    continue
                rows.append([layout, sz(n)] + [fmt(vals[f]) for f in ("default", "cached", "stream", "wc")] +
                            [fmt(ratio(vals["stream"], vals["cached"])),
                             fmt(ratio(vals["default"], min(v for v in (vals["cached"], vals["stream"]) if v)))
                             if vals["cached"] and vals["stream"] else "-"])
        out.append("### Store kinds (TG_OUT_*), %s on %s, exact: ns/vertex\n\n" % (m, isa))
        out.append(table(["layout", "n", "default", "CACHED", "STREAM", "WRITE_COMBINED",
                          "stream/cached", "default/best"], rows) + "\n")


def sec_wc(d, out):
    rows = []
    isa = best_isa(d)
    for n in d.sizes("wc"):
        fc = d.ns("wc", ("aos-full", "sse2", "cached", n))
        fs = d.ns("wc", ("aos-full", "sse2", "stream", n))
        pc = d.ns("wc", ("aos-partial", "sse2", "cached", n))
        ps = d.ns("wc", ("aos-partial", "sse2", "stream", n))
        tc = d.ns("wc", ("texgen-aos", isa, "cached", n))
        tw = d.ns("wc", ("texgen-aos", isa, "wc", n))
        td = d.ns("wc", ("texgen-aos", isa, "default", n))
        sc = d.ns("stores", ("sdk", isa, "cached", "soa", n))
        sw = d.ns("stores", ("sdk", isa, "wc", "soa", n))
        rows.append([sz(n), fmt(fc), fmt(ratio(fs, fc)), fmt(pc), fmt(ratio(ps, pc)), fmt(ratio(ps, fs)),
                     fmt(tc), fmt(ratio(tw, tc)), fmt(ratio(td, tc)), fmt(sc), fmt(ratio(sw, sc))])
    out.append("### Write-combined destination (simulated with streaming stores): ratio to the cached baseline\n\n")
    out.append(table(["n", "full 32 B vertex, cached ns/v", "full: stream/cached", "partial 8 B of 32, cached ns/v",
                      "partial: stream/cached", "partial stream / full stream", "texgen AoS (sdk) cached ns/v",
                      "texgen AoS: WC/cached", "texgen AoS: default/cached", "texgen SoA (sdk) cached ns/v",
                      "texgen SoA: WC/cached"], rows) + "\n")
    out.append("Full: whole vertices written (every line complete); partial: only tu, tv of each 32-byte "
               "vertex (MOVNTI), so every write-combining buffer leaves the core partly filled. texgen AoS "
               "reads normals from a packed system-memory copy and writes tu, tv into a separate vertex buffer.\n\n")


def sec_readback(d, out):
    names = ["cached", "uncached-line", "uncached-vertex", "fence-only", "fix-sysmem", "fix-sysmem-stream",
             "texgen-inplace", "texgen-fix-wc"]
    rows = []
    for n in d.sizes("readback"):
        base = d.ns("readback", ("cached", n))
        for v in names:
            t = d.ns("readback", (v, n))
            rows.append([sz(n), v, fmt(t), fmt(ratio(t, base)), fmt(t * n / max(1, n // 2) if t else None)])
    out.append("### Uncached read-back (simulated) and the article's fix: ratio to the cached loop\n\n")
    out.append(table(["n", "variant", "ns/vertex", "ratio to cached", "ns per 64-byte line"], rows) + "\n")
    out.append("cached: the SDK mapping reading normals from the vertex buffer it writes; uncached-line: every "
               "line CLFLUSHOPTed and fenced before its first load (one DRAM round trip per line); "
               "uncached-vertex: before every vertex's load (two per line); fence-only: the MFENCE without the "
               "flush; fix-sysmem: normals from a packed system-memory copy (normal / streaming stores into the "
               "vertex buffer); texgen-*: the library in place, and with the fix and TG_OUT_WRITE_COMBINED.\n\n")


def branch_costs(d, n, kernel):
    """per pattern: (ns/vertex, expected, skipped, extra ns per expected mispredict)"""
    front = d.get("branch", (kernel, "front", n))
    back = d.get("branch", (kernel, "back", n))
    res = {}
    for k in d.keys("branch"):
        if k[0] != kernel or k[2] != str(n):
            continue
        r = d.get("branch", k)
        t = d.ns("branch", k)
        exp = r.get("exp_mispredicts", 0.0)
        skipped = r.get("skipped", 0.0)
        cost = None
        if front and back and exp and exp > 0.5 and t is not None:
            s = skipped / float(n)
            base = (1 - s) * front["ns_per_vertex_median"] + s * back["ns_per_vertex_median"]
            cost = (t - base) * float(n) / exp
        res[k[1]] = (t, exp, skipped, cost)
    return res


PATTERNS = ["front", "back", "sorted", "rand50", "rand10", "rand1", "torus-e0", "torus-e45", "torus-e90",
            "lathe-e0", "lathe-e45", "lathe-e90"]


def sec_branch(d, out):
    kernels = []
    for k in d.keys("branch"):
        if k[0] not in kernels:
            kernels.append(k[0])
    for n in d.sizes("branch"):
        rows = []
        for p in PATTERNS:
            r0 = None
            row = [p]
            for kern in kernels:
                r = d.get("branch", (kern, p, n))
                if r0 is None and r:
                    r0 = r
                row.append(fmt(d.ns("branch", (kern, p, n))) if r else
                           d.errors.get("branch/%s/%s/%d" % (kern, p, n), "-"))
            if r0 is None:
                continue
            row.insert(1, fmt(r0.get("exp_mispredicts")))
            row.insert(2, "%.1f%%" % (100.0 * r0.get("skipped", 0) / n))
            rows.append(row)
        out.append("### Branch study, %s vertices: ns/vertex (median pass; fresh pattern every pass)\n\n" % sz(n))
        out.append(table(["pattern", "expected mispredicts/pass", "skipped"] + kernels, rows) + "\n")
        rows = []
        # only the kernels whose branch is the per-vertex z-check, and only patterns with enough
        # expected mispredicts for the difference to be more than noise
        for kern in ("legacy-scalar", "naive-legacy"):
            c = branch_costs(d, n, kern)
            if not c:
                continue
            for p in PATTERNS:
                if p not in c or c[p][3] is None or c[p][1] < max(8.0, n / 64.0):
                    continue
                t, exp, skipped, cost = c[p]
                rows.append([kern, p, fmt(exp), fmt(cost), fmt(cost * d.ghz if cost is not None else None)])
        out.append("Cost per expected mispredict, %s vertices: (pass time - the no-mispredict time of the same "
                   "skipped fraction, interpolated between front and back) / expected mispredicts. Cycles at "
                   "%.2f GHz (measured: dependent adds). For meshes the expected count is the number of sign "
                   "changes, which a history-based predictor can beat: a cost near 0 means it learned the "
                   "mesh. naive-legacy is gcc's if-converted loop (AVX-512 masked stores): no branch left. "
                   "The SIMD legacy kernels have no per-vertex branch but one per vector (all lanes written "
                   "or not), which the random 10%% and 1%% patterns make unpredictable.\n\n" % (sz(n), d.ghz))
        out.append(table(["kernel", "pattern", "expected", "ns / mispredict", "cycles / mispredict"], rows) + "\n")


def pareto(points):
    """indices of the non-dominated points (lower time, lower error)"""
    idx = []
    for i, (t, e) in enumerate(points):
        dom = any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for j, (t2, e2) in enumerate(points) if j != i)
        if not dom:
            idx.append(i)
    return idx


# the naive loops (bench/naive.c): case name -> (the sweep mode it computes, its label: "naive gcc"
# for the loops written from the spec, "naive mesa-order" for Mesa's float order, no FMA). Every
# other loop is named after its mode (one per sweep mode, from the spec).
NAIVE = {"sdk": ("sdk", "naive gcc"), "legacy-sdk": ("legacy-sdk", "naive gcc"),
         "gl-sphere": ("gl-sphere", "naive gcc"),
         "gl-sphere-mesa": ("gl-sphere", "naive mesa-order"),
         "gl-reflection-mesa": ("gl-reflection", "naive mesa-order")}


def naive_loops(d):
    """(case name, mode, label) of every naive loop in the run, the known ones first"""
    names = sorted({k[0] for k in d.keys("naive")})
    out = [(w, m, lab) for w, (m, lab) in NAIVE.items() if w in names]
    out += [(w, w, "naive gcc") for w in names if w not in NAIVE]
    return out


def accuracy_points(d):
    """mode -> list of (label, ns/vertex, err_abs, err_texels)"""
    res = {}
    for k in d.keys("sweep"):
        m, isa, tier, layout, n = k
        if layout != "soa" or n != "1024":
            continue
        r = d.get("sweep", k)
        if "err_abs" not in r:
            continue
        res.setdefault(m, []).append(("%s %s" % (isa, tier), d.ns("sweep", k), r["err_abs"], r.get("err_texels")))
    for w, m, lab in naive_loops(d):
        r = d.get("naive", (w, "native", "1024"))
        if r and "err_abs" in r and m in res:
            res[m].append((lab, d.ns("naive", (w, "native", "1024")), r["err_abs"], r.get("err_texels")))
    return res


def accuracy_cost(d):
    """rows of what accuracy costs in time on the best ISA, L1: per mode the exact and precise
    tiers' ns/vertex and max error, their ratios, and the Mesa-order loop where there is one"""
    isa = best_isa(d)
    pts = accuracy_points(d)
    rows = []
    for m, lst in pts.items():
        by = {p[0]: p for p in lst}
        ex, pr = by.get("%s exact" % isa), by.get("%s precise" % isa)
        if not ex or not pr:
            continue
        mo = by.get("naive mesa-order")
        rows.append((m, ex, pr, mo))
    return rows


def sec_accuracy(d, out):
    pts = accuracy_points(d)
    rows = []
    for m, lst in pts.items():
        front = set(pareto([(p[1], p[2]) for p in lst]))
        for i, p in enumerate(lst):
            rows.append([m, p[0], fmt(p[1]), fmt(p[2]), fmt(p[3]), "**yes**" if i in front else ""])
    out.append("### Accuracy vs time (L1: 1k vertices, SoA): max error against the double oracle\n\n")
    out.append(table(["mode", "isa tier", "ns/vertex", "max abs error", "texels (1024 map)", "Pareto"], rows) + "\n")
    out.append("Max over %s ordinary vertices (sphere-map vertices within 0.1 of the singular direction and "
               "legacy-loop vertices with |z'| < 1e-4 excluded); texels only for unit-range outputs. "
               "naive gcc: the loop written from the spec (gcc -O3 -march=native, contracted into FMA); "
               "naive mesa-order: the same formula in Mesa's float order, no FMA (what a plain float "
               "implementation computes; texgen's exact tier gives its bits).\n\n" % "16384")
    cost = accuracy_cost(d)
    if cost:
        rows = []
        for m, ex, pr, mo in cost:
            rows.append([m, fmt(ex[1]), fmt(ex[2]), fmt(pr[1]), fmt(pr[2]), fmt(ratio(pr[1], ex[1])),
                         fmt(ratio(ex[2], pr[2])), fmt(mo[1]) if mo else "-", fmt(mo[2]) if mo else "-"])
        out.append("### What accuracy costs in time (%s, L1): the precise tier against the exact one\n\n"
                   % best_isa(d))
        out.append(table(["mode", "exact ns/v", "exact error", "precise ns/v", "precise error",
                          "time precise/exact", "error exact/precise", "Mesa-order loop ns/v",
                          "its error"], rows) + "\n")
        out.append("Separate cases of one run (the paired ratios are in the speed goals); errors as "
                   "above.\n\n")


def sec_naive(d, out):
    isa = best_isa(d)
    rows = []
    known = {"sdk": ["exact"], "legacy-sdk": ["exact"],
             "gl-sphere": ["exact", "fast", "approx", "precise"],
             "gl-sphere-mesa": ["exact", "precise"], "gl-reflection-mesa": ["exact", "precise"]}
    loops = [(w, mode, known.get(w, ["exact", "fast"])) for w, mode, _ in naive_loops(d)]
    for n in d.sizes("naive"):
        for w, mode, tiers in loops:
            nv = d.ns("naive", (w, "native", n))
            if nv is None:
                continue
            for t in tiers:
                tv = d.ns("sweep", (mode, isa, t, "soa", n))
                rows.append([sz(n), w, fmt(nv), "%s %s" % (isa, t), fmt(tv), fmt(ratio(nv, tv))])
    out.append("### The naive loops (gcc -O3 -march=native -fno-math-errno -ffp-contract=fast) against texgen\n\n")
    out.append(table(["n", "loop", "naive ns/v", "texgen", "texgen ns/v", "naive / texgen"], rows) + "\n")
    out.append("The *-mesa loops compute Mesa's float order without contraction (GCC's optimize "
               "attribute turns -ffp-contract off for them alone): the exact tier's bits.\n\n")


def call_fit(d, mode):
    pts = []
    for k in d.keys("call"):
        if k[0] != mode:
            continue
        r = d.get("call", k)
        if int(k[2]) >= 1:  # n = 0 (validation and dispatch alone) is reported apart
            pts.append((int(k[2]), float(r["cpu_time"])))
    pts.sort()
    if len(pts) < 2:
        return pts, None, None
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    mx, my = statistics.mean(xs), statistics.mean(ys)
    b = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x in xs)
    a = my - b * mx
    return pts, a, b


def sec_call(d, out):
    rows = []
    for mode in sorted({k[0] for k in d.keys("call")}):
        pts, a, b = call_fit(d, mode)
        rows.append([mode] + [fmt(t) for _, t in pts] + [fmt(a), fmt(b)])
    ns = sorted({int(k[2]) for k in d.keys("call") if int(k[2]) >= 1})
    out.append("### Per-call cost: ns per tg_run_soa call of n vertices (L1), and the fit a + b n\n\n")
    out.append(table(["mode"] + ["n=%d" % n for n in ns] + ["a: ns/call", "b: ns/vertex"], rows) + "\n")


def pair(d, goal, n):
    r = d.get("pair", (goal, n))
    if not r:
        return None
    return r.get("a_ns_per_vertex"), r.get("b_ns_per_vertex"), r.get("ratio_median")


def sec_pairs(d, out):
    rows = []
    for k in sorted(d.keys("pair"), key=lambda k: (k[0], int(k[1]))):
        a, b, rm = pair(d, k[0], k[1])
        rows.append([k[0], sz(k[1]), fmt(a), fmt(b), fmt(ratio(b, a)), fmt(rm)])
    out.append("### Paired cases (reference A and candidate B alternated sample by sample)\n\n")
    out.append(table(["pair (A-vs-B)", "n", "A ns/v", "B ns/v", "B/A (of medians)", "median of B/A"], rows) + "\n")


# ------------------------------------------------------------------------------------------
# goals: every ratio with its spread, and a verdict only when the spread is clear of the goal


class M:
    """a measured value with its spread: v the median over repetitions, [lo, hi] the spread
    (for pairs: the middle half of the paired samples, lowest 25th and highest 75th percentile
    over all repetitions)"""

    def __init__(self, v, lo=None, hi=None):
        self.v = float(v)
        self.lo = float(v if lo is None else lo)
        self.hi = float(v if hi is None else hi)
        self.lo, self.hi = min(self.lo, self.v, self.hi), max(self.lo, self.v, self.hi)

    def inv(self):
        return M(1.0 / self.v, 1.0 / self.hi, 1.0 / self.lo) if self.lo > 0 else None

    def over(self, other):
        """self / other, the spread from the extremes of both"""
        if not other or other.lo <= 0:
            return None
        return M(self.v / other.v, self.lo / other.hi, self.hi / other.lo)


def worst(ms, high):
    """the worst of several measures (the highest median if high, else the lowest), with its
    own spread (not the extremes of all the spreads: one noisy size would make every worst-of
    goal "within noise" however clear the others are)"""
    ms = [m for m in ms if m is not None]
    if not ms:
        return None
    return (max if high else min)(ms, key=lambda m: m.v)


def measure(d, group, key, med, p25, p75):
    """M of field med of a case: the median aggregate (or the median of the repetitions); its
    spread is the median repetition's quartiles (fields p25, p75: the middle half of its samples
    or passes), widened to every repetition's own median, so that one repetition disturbed by
    the machine widens the spread only as far as its median moved. Without quartile fields: the
    range of the repetitions' values."""
    r = d.get(group, key)
    if not r or r.get(med) is None:
        return None
    lst = d.rep_runs.get(group + "/" + "/".join(str(k) for k in key)) or [r]
    vals = [float(x[med]) for x in lst if x.get(med) is not None] or [float(r[med])]
    lows = [float(x[p25]) for x in lst if x.get(p25) is not None]
    highs = [float(x[p75]) for x in lst if x.get(p75) is not None]
    lo = min([statistics.median(lows)] + vals) if lows else min(vals)
    hi = max([statistics.median(highs)] + vals) if highs else max(vals)
    return M(r[med], lo, hi)


def pair_m(d, goal, n, invert=False):
    """B/A of a pair (median of the per-sample ratios, spread of their quartiles); invert: A/B"""
    m = measure(d, "pair", (goal, n), "ratio_median", "ratio_p25", "ratio_p75")
    return m.inv() if (m and invert) else m


# The smallest relative error the verdicts allow any timed quantity: the back-to-back runs of
# the quick sweep on the development machine moved the paired ratios by up to 5% (and the
# calibration pair, a loop against itself, read 0.94 in one run and 1.00 in the next).
MARGIN_FLOOR = 0.05


def margin(d):
    """the relative error every ratio's spread is widened by: MARGIN_FLOOR, or the calibration
    pair's distance from 1 in this run when that is larger"""
    c = pair_m(d, "null-sdk-vs-sdk", 1024)
    return max(MARGIN_FLOOR, abs(1.0 - c.v) if c else 0.0)


# The per-call rows are differences of two call times (tg_run_soa against the kernel it
# dispatches to), which the machine's state moves more than ratios: between two quick sweeps back
# to back on the development machine tg_run_soa's time at 32 and 64 vertices grew by 16% of
# itself while the kernel's stayed, the GL sphere map's difference going from 8.5 to 15.8 ns.
# Their spread is widened by this fraction of the call's time (or the ratios' margin if larger).
PERCALL_MARGIN_FLOOR = 0.15


def widen(m, rel):
    """a ratio's spread widened by the relative error rel"""
    return None if m is None else M(m.v, m.lo / (1.0 + rel), m.hi * (1.0 + rel))


def decide(m, op, target):
    """PASS / MISS only when the whole spread [lo, hi] is on one side of the target"""
    if m is None:
        return "n/a"
    if op in ("<=", "<"):
        ok = m.hi <= target if op == "<=" else m.hi < target
        bad = m.lo > target if op == "<=" else m.lo >= target
    else:
        ok = m.lo >= target if op == ">=" else m.lo > target
        bad = m.hi < target if op == ">=" else m.hi <= target
    return "PASS" if ok else "MISS" if bad else "within noise"


LIMIT, NOT_MET = "this machine's limit", "a goal not met"


class Goal:
    """one speed goal: words (plain text, no case names), md (the Markdown row's description),
    m (M or None), op and target, unit ("" for ratios, " ns"), why (kind, reason) when it is
    missed (bench/README.md, "The speed goals and their limits"), and an optional condition
    that no spread can change (cond_ok False: MISS whatever the speed, cond_text says what)"""

    def __init__(self, words, md, m, op, target, why, unit="", note="", cond_ok=None,
                 cond_text="", info=False, na="", bounds=False):
        self.words, self.md, self.m, self.op, self.target = words, md, m, op, target
        self.why, self.unit, self.note, self.info, self.na = why, unit, note, info, na
        self.cond_ok, self.cond_text = cond_ok, cond_text
        v = decide(m, op, target)
        if cond_ok is False and v != "n/a":
            v = "MISS"
        if bounds and v == "within noise":
            # m's spread is a lower and an upper bound, not noise: the goal lies between them
            v = "between bounds"
        self.verdict = v

    def goal_text(self):
        return "%s %g%s" % (self.op, self.target, self.unit)

    def value_text(self):
        return "-" if self.m is None else fmt(self.m.v) + self.unit

    def range_text(self):
        if self.m is None:
            return "-"
        return "%s-%s" % (fmt(self.m.lo), fmt(self.m.hi))


def goals(d):
    """the speed goals (list of Goal), from the pair cases (and the branch study for the
    z-check's cost)"""
    res = []
    isa = best_isa(d)
    rel = margin(d)

    def gp(goal, n, invert=False):
        return widen(pair_m(d, goal, n, invert), rel)

    def sep_ratio(a, b):
        return fmt(ratio(b, a)) if a and b else "-"

    # G1a
    sep = sep_ratio(floor_soa(d, 3, 2, 1024, "cached"), d.ns("sweep", ("sdk", isa, "exact", "soa", 1024)))
    res.append(Goal("SDK sphere map, 1k: time / a copy of its bytes",
                    "Normal sphere map (SDK mapping, %s exact), L1: time / copy3x2 (normal stores)" % isa,
                    gp("copy-vs-sdk", 1024), "<=", 1.15,
                    (LIMIT, "the formula needs at least 3 cycles of multiplies per 16 vertices (two "
                     "multiply pipes), the copy about 2.2; 1.15x would be 2.5"),
                    note="separate cases: %s" % sep))
    p = gp("copy-vs-sdk-fast", 1024)
    if p:
        res.append(Goal("  the same, fast tier (fused multiply-adds)",
                        "Normal sphere map, %s fast tier, L1: time / copy3x2" % isa, p, "<=", 1.15,
                        (LIMIT, "as above: 6 fused multiply-adds per 16 vertices are 3 cycles too"),
                        note="the same goal with FMA"))
    # G1b
    sep = sep_ratio(d.ns("sweep", ("sdk", isa, "exact", "soa", 1024)), d.ns("naive", ("sdk", "native", 1024)))
    res.append(Goal("SDK sphere map, 1k: speedup over gcc's loop",
                    "Normal sphere map, L1: naive gcc loop / texgen", gp("naive-vs-sdk", 1024, True),
                    ">=", 1.2,
                    (NOT_MET, "the kernel alone is 1.25x faster than gcc's loop; the call's checks and "
                     "dispatch (about 5 ns, 8% of a 1k call) take it under 1.2"),
                    note="separate cases: %s" % sep))
    per_size = [(n, gp("naive-vs-sdk", n, True)) for n in d.sizes("pair")]
    per_size = [(n, m) for n, m in per_size if m]
    w = worst([m for _, m in per_size], high=False)
    res.append(Goal("  the same, never slower: worst of the sizes",
                    "Normal sphere map, every size: naive / texgen (worst size)", w, ">=", 1.0,
                    (NOT_MET, "at 16k vertices (L2) the exact tier's 12 operations per 16 vertices "
                     "(no FMA) against gcc's 10 still show: 0.97x"),
                    note="per size: " + ", ".join("%s: %s" % (sz(n), fmt(m.v)) for n, m in per_size)))
    for n in (1024, 16384):
        p = gp("naive-vs-sdk-fast", n, True)
        if p:
            res.append(Goal("  the same, fast tier, %s vertices" % sz(n),
                            "Normal sphere map, %s fast tier, %s: naive gcc loop / texgen" % (isa, sz(n)),
                            p, ">=", 1.2 if n == 1024 else 1.0,
                            (NOT_MET, "the fast tier's chain of three dependent multiply-adds runs "
                             "at about gcc's speed (0.98-1.04x)"), note="the same goal with FMA"))
    # G1c
    res.append(Goal("SDK sphere map, 1k: speedup over scalar texgen",
                    "Normal sphere map, L1: texgen scalar / texgen %s" % isa,
                    gp("scalar-vs-sdk", 1024, True), ">=", 15,
                    (NOT_MET, "the SIMD path is slower than it should be against the scalar code"),
                    note="legacy scalar loop (front): %s" %
                    fmt(ratio(d.ns("branch", ("legacy-scalar", "front", 1024)),
                              d.ns("branch", ("sdk-%s" % isa, "front", 1024))))))
    # G1d
    p = gp("copystream-vs-sdk", 16777216)
    note, na = "", ""
    if not p:
        p2 = gp("copystream-vs-sdk", 262144)
        note = "quick sweep has no 16M case (scripts/bench.sh --full); at 256k: %s" % (
            fmt(p2.v) if p2 else "-")
        na = "measured by the full sweep only (scripts/bench.sh --full)"
    res.append(Goal("SDK sphere map, 16M: time / a streaming copy",
                    "Normal sphere map, 16M: time / copy3x2 with streaming stores", p, "<=", 1.05,
                    (NOT_MET, "the kernel is slower than the memory system allows in DRAM"),
                    note=note, na=na))
    # G1e: the store kind texgen picks, against the better of the two forced kinds
    per_size = []
    for n in d.sizes("pair"):
        pc, ps = gp("cached-vs-default", n), gp("stream-vs-default", n)
        if pc and ps:  # default / best forced = the larger of default/cached, default/stream
            per_size.append(worst([pc, ps], high=True))
    res.append(Goal("Store kind picked: time / the better (info only)",
                    "Store kind chosen by texgen: default / best of CACHED, STREAM (worst size)",
                    worst(per_size, high=True), "<=", 1.05,
                    (NOT_MET, "texgen's size threshold picks the slower store kind at some size"),
                    note="informational (texgen chooses by size)", info=True))
    # G2
    acc = {p[0]: p for p in accuracy_points(d).get("gl-sphere", [])}
    naive_err = acc.get("naive gcc", (None, None, None))[2]
    for tier, target, cmp in (("fast", 1.5, "<="), ("exact", 1.0, "<")):
        err = acc.get("%s %s" % (isa, tier), (None, None, None))[2]
        err_ok = None
        if err is not None and naive_err is not None:
            err_ok = err <= naive_err if cmp == "<=" else err < naive_err
        why = ((LIMIT, "1.5x needs about 18 cycles per 16 vertices; the kernel's own multiplies, "
                "square roots and division take 20.4") if tier == "fast" else
               (NOT_MET, "the speed is there, the error is not: without FMA the normal transform's "
                "rounding shows (gcc's loop contracts into FMA)"))
        res.append(Goal("GL sphere map, %s tier: speedup over gcc's loop" % tier,
                        "GL sphere map (local viewer), L1: naive / texgen %s %s" % (isa, tier),
                        gp("naive-vs-gl-%s" % tier, 1024, True), ">=", target, why,
                        cond_ok=err_ok,
                        cond_text="and max error %s gcc's: %s against %s" % (
                            "at most" if cmp == "<=" else "below", fmt(err), fmt(naive_err))))
    # G3
    per_size = [gp("aoscopy-vs-sdk-aos", n) for n in d.sizes("pair")]
    res.append(Goal("Interleaved vertices, SDK: time / a copy (worst)",
                    "Interleaved 32-byte output (SDK mapping): time / in-place copy (worst size)",
                    worst(per_size, high=True), "<=", 1.2,
                    (LIMIT, "the loads, shuffles and stores alone take 1.19-1.27x the copy, "
                     "before any arithmetic")))
    # G4: the branch study's medians of passes, the spread from their quartiles
    for n in (1024, 16384):
        a = measure(d, "branch", ("legacy-scalar", "rand50", n), "ns_per_vertex_median",
                    "ns_per_vertex_p25", "ns_per_vertex_p75")
        b = measure(d, "branch", ("sdk-%s" % isa, "rand50", n), "ns_per_vertex_median",
                    "ns_per_vertex_p25", "ns_per_vertex_p75")
        res.append(Goal("SDK loop, 50%% random z-signs, %s: time / texgen" % sz(n),
                        "Fresh random z-signs (50%%), %s: SDK loop / branchless %s" % (sz(n), isa),
                        widen(a.over(b), rel) if a else None, ">=", 30,
                        (NOT_MET, "the mispredicted branch costs less than expected here"),
                        note="10%%: %s, 1%%: %s" % (
                            fmt(ratio(d.ns("branch", ("legacy-scalar", "rand10", n)),
                                      d.ns("branch", ("sdk-%s" % isa, "rand10", n)))),
                            fmt(ratio(d.ns("branch", ("legacy-scalar", "rand1", n)),
                                      d.ns("branch", ("sdk-%s" % isa, "rand1", n)))))))
    # G5: validation and dispatch = tg_run_soa minus the kernel called directly, paired per n;
    # the fit's intercept (validation, dispatch and one vector's latency) is shown beside it
    names = {"sdk": "SDK sphere map", "gl-sphere": "GL sphere map", "d3d-normal": "D3D normal"}
    for mode in ("sdk", "gl-sphere", "d3d-normal"):
        added = []
        for k in d.keys("pair"):
            if k[0] == "direct-vs-call-" + mode and 1 <= int(k[1]) <= 64:
                m = measure(d, "pair", k, "added_ns_per_call", "added_ns_p25", "added_ns_p75")
                if m:  # the margin on a difference: that fraction of the call's own time
                    e = max(rel, PERCALL_MARGIN_FLOOR) * float(d.get("pair", k).get("b_ns_per_vertex", 0.0)) * int(k[1])
                    added.append((int(k[1]), M(m.v, m.lo - e, m.hi + e)))
        added.sort(key=lambda x: x[0])
        why = (NOT_MET, "the six input pointers the GL sphere map checks (NULL, alignment, "
               "overlap) cost 8-12 ns") if mode == "gl-sphere" else (
               NOT_MET, "the call's checks and dispatch are slower than they were")
        words = ("Per-call cost of checks and dispatch, SDK (ns)" if mode == "sdk"
                 else "  the same, %s (ns)" % names[mode])
        pts, a, b = call_fit(d, mode)
        z = None
        for k in d.keys("call"):
            if k[0] == mode and int(k[2]) == 0:
                z = float(d.get("call", k)["cpu_time"])
        if not added:
            note = ("no pair/direct-vs-call-%s results (the plan runs on the block path at this ISA, "
                    "or the pairs were filtered out)" % mode)
        else:
            note = "per n (median of paired samples): " + ", ".join("%d: %s" % (n, fmt(m.v)) for n, m in added)
        if pts:
            note += ("; fit intercept %s ns/call (validation, dispatch and one vector's latency), "
                     "1 vertex: %s ns/call, slope %s ns/vertex, 0 vertices: %s ns" % (
                         fmt(a), fmt(pts[0][1]), fmt(b), fmt(z)))
        res.append(Goal(words, "Per-call overhead (validation and dispatch), %s: tg_run_soa minus the "
                        "kernel called directly, worst n of 1..64" % mode,
                        worst([m for _, m in added], high=True), "<", 10, why, unit=" ns", note=note,
                        na="" if added else "the plan has no single kernel to call directly here"))
    # G6: what accuracy costs in time
    res += precise_goals(d, gp)
    # issue 14: every mode and stage mix against its naive loop, every ISA against scalar, the
    # mixes' one call, every mode's per-call cost, the library's size
    res += issue14_goals(d, gp, rel)
    return res


# The precise tier's speed goals (pair/exact-vs-precise-<mode>/<n>: A the exact tier, B the precise
# one, on the best ISA): precise / exact <= 2 in L1, <= 1.1 at 256k and in DRAM, where memory was
# expected to bound both. The modes, with the Mesa-order naive loop of the same float formula where
# there is one (bench/naive.c).
PRECISE_MODES = [("gl-sphere", "GL sphere map", "gl-sphere-mesa"),
                 ("d3d-sphere-lh", "D3D sphere map, LH mirror", None),
                 ("d3d-sphere-glv", "D3D sphere map, GL verbatim", None),
                 ("d3d-reflect-local", "D3D reflection vector", None),
                 ("gl-reflection", "GL reflection map", "gl-reflection-mesa")]
PRECISE_SIZES = [(1024, "1k", 2.0), (262144, "256k", 1.1), (16777216, "16M (DRAM)", 1.1)]


def precise_floor(d, mode, mesa):
    """(floor, how) for this mode: the least ns/vertex this machine leaves the precise tier's
    arithmetic (bench/README.md, "The speed goals and their limits"). At 1k the kernels are bound
    by arithmetic and a double vector does half the lanes of a float one, so the float formula's
    operations take twice its time in double (square roots 3.3x, divisions 3x per lane): twice
    the quicker of the exact tier and the Mesa-order loop (the same float formula) in L1. A
    precise kernel already quicker than that in L1 does fewer operations than the float formula:
    then its own L1 time. None without the 1k pair."""
    r = d.get("pair", ("exact-vs-precise-" + mode, 1024))
    if not r or not r.get("a_ns_per_vertex") or not r.get("b_ns_per_vertex"):
        return None, ""
    t, tp = float(r["a_ns_per_vertex"]), float(r["b_ns_per_vertex"])
    mo = d.ns("naive", (mesa, "native", 1024)) if mesa else None
    f2 = 2.0 * (min(t, mo) if mo else t)
    if tp < f2:
        return tp, "its own L1 time, already under twice the float formula's"
    return f2, "twice the float formula's L1 time (%s)" % ("the Mesa-order loop's" if mo and mo < t
                                                            else "the exact tier's")


def precise_goals(d, gp):
    res = []
    if not any(k[0].startswith("exact-vs-precise-") for k in d.keys("pair")):
        return [Goal("Precise / exact tier, sphere maps and reflections",
                     "Precise tier / exact tier: the sphere maps and reflections", None, "<=", 2.0,
                     (NOT_MET, ""), na="no pair of the exact and precise tiers in this run")]
    cp = floor_soa(d, 6, 2, 16777216, "stream")
    dram_gbs = 32.0 / cp if cp else None  # bytes per ns: GB/s
    for n, label, target in PRECISE_SIZES:
        have = [m for m, _, _ in PRECISE_MODES if d.get("pair", ("exact-vs-precise-" + m, n))]
        if not have and n > 262144:
            res.append(Goal("Precise / exact tier, %s" % label,
                            "Precise tier / exact tier (%s), 16M: the sphere maps and reflections"
                            % best_isa(d), None, "<=", target, (NOT_MET, ""),
                            na="measured by the full sweep only (scripts/bench.sh --full)"))
            continue
        for i, (mode, name, mesa) in enumerate(PRECISE_MODES):
            key = "exact-vs-precise-" + mode
            r = d.get("pair", (key, n))
            m = gp(key, n)

            def ns(rr, f):
                return float(rr[f]) if rr and rr.get(f) else None
            a, b = ns(r, "a_ns_per_vertex"), ns(r, "b_ns_per_vertex")
            b1 = ns(d.get("pair", (key, 1024)), "b_ns_per_vertex")
            fl, how = precise_floor(d, mode, mesa)
            # this machine's limit when the precise tier's arithmetic floor alone is over the
            # goal (at 1k a floor of exactly 2x counts: the conversions of the inputs and outputs
            # come on top)
            limit = fl is not None and a and fl >= target * a
            if n == 1024:
                why = (LIMIT, "at 1k both tiers are bound by arithmetic and a double vector does half "
                       "the lanes of a float one: the same operations take 2x (square roots 3.3x, "
                       "divisions 3x per lane), which leaves nothing for converting the inputs and "
                       "outputs; only a double formula with fewer operations than the float one "
                       "gets under 2x") if limit else (
                       NOT_MET, "the exact tier is slower here than its float formula (the "
                       "Mesa-order loop of the same operations is quicker), so twice that "
                       "formula's time is under 2x the exact tier's: the precise kernel's own work "
                       "keeps it over")
            elif n <= 262144:
                why = (LIMIT, "memory bounds neither tier at 256k here (L3 feeds both at about their "
                       "L1 speed), so the ratio is the arithmetic's, and the double arithmetic's "
                       "floor is over 1.1x the exact tier's time") if limit else (
                       NOT_MET, "the double arithmetic's floor (twice the float formula's time in "
                       "L1) is within 1.1x of the exact tier's time here: the precise kernel's own "
                       "work keeps it over")
            else:
                why = (LIMIT, "one core's DRAM bandwidth here (%s GB/s by a streaming copy of the "
                       "bytes) outruns the double arithmetic: the precise tier stays bound by its "
                       "arithmetic in DRAM (it takes little more there than in L1), whose floor is over "
                       "1.1x the exact tier's time there" % fmt(dram_gbs)) if limit else (
                       NOT_MET, "the double arithmetic's floor (twice the float formula's time in "
                       "L1) is within 1.1x of the exact tier's time in DRAM: the precise kernel's "
                       "own work keeps it over")
            note = "exact %s, precise %s ns/vertex" % (fmt(a), fmt(b))
            if n > 1024:
                cp = floor_soa(d, 6, 3 if mode in ("d3d-reflect-local", "gl-reflection") else 2, n)
                note += " (precise in L1 %s; a copy of the same bytes %s)" % (fmt(b1), fmt(cp))
            if fl is not None and a:
                note += "; the precise arithmetic's floor %s ns = %sx exact: %s" % (
                    fmt(fl), fmt(fl / a), how)
            words = ("Precise / exact tier, %s: %s" % (label, name) if i == 0
                     else "  the same, %s" % name)
            res.append(Goal(words, "Precise tier / exact tier (%s), %s, %s" % (best_isa(d), name, sz(n)),
                            m, "<=", target, why, note=note,
                            na="" if r else "no pair of the exact and precise tiers for this mode"))
    return res


# ------------------------------------------------------------------------------------------
# issue 14: one engine, every mode and stage mix at least as fast as the loop a user would write

COMPUTE_BOUND = 1.5  # a naive loop over 1.5x its floor copy is compute-bound (fast tier: 1.2x)
MIXES = [("mix2", "Mix (a), 2 stages"), ("mix4", "Mix (b), 4 stages")]
SIMD_ISAS = ["sse2", "avx2", "avx512"]
CODE_SIZE_KB = 300  # the shared library's text, KB of 1000 bytes


def pair_modes(d, prefix):
    """the modes of the pairs named <prefix><mode>, in the run's order"""
    out = []
    for k in d.keys("pair"):
        if k[0].startswith(prefix) and k[0][len(prefix):] not in out:
            out.append(k[0][len(prefix):])
    return out


def naive_floor(d, mode, n):
    """(naive ns, floor ns, naive / floor) of mode at size n: the naive loop's time in its
    exact-tier pair and the floor copy of the mode's streams (the sweep case's counters)"""
    r = d.get("pair", ("naive-vs-exact-" + mode, n))
    a = float(r["a_ns_per_vertex"]) if r and r.get("a_ns_per_vertex") else None
    fl = None
    for isa in [best_isa(d)] + ISAS:
        sw = d.get("sweep", (mode, isa, "exact", "soa", n))
        if sw and "streams_in" in sw:
            fl = floor_match(d, int(sw["streams_in"]), int(sw["streams_out"]), n)
            break
    return a, fl, ratio(a, fl)


def naive_cells(d, gp, mode):
    """per (tier, size): (M naive / texgen, target, compute-bound or None) for mode"""
    out = []
    for tier in ("exact", "fast"):
        for n in d.sizes("pair"):
            if not d.get("pair", ("naive-vs-%s-%s" % (tier, mode), n)):
                continue
            m = gp("naive-vs-%s-%s" % (tier, mode), n, True)
            nv, fl, nf = naive_floor(d, mode, n)
            bound = None if nf is None else nf > COMPUTE_BOUND
            target = 1.2 if tier == "fast" and bound else 1.0
            out.append((tier, n, m, target, bound))
    return out


def worst_cell(cells):
    """the cell whose median is lowest against its target"""
    cells = [c for c in cells if c[2] is not None]
    return min(cells, key=lambda c: c[2].v / c[3]) if cells else None


def call_bounds(d, mode):
    """(lower, upper) ns of mode's validation and dispatch without a kernel to call directly:
    a call of 0 vertices (the checks but the overlap tests, which need vertices) and a call of
    1 vertex (the checks, the dispatch and one vertex's work)"""
    z = one = None
    for k in d.keys("call"):
        if k[0] == mode and int(k[2]) == 0:
            z = float(d.get("call", k)["cpu_time"])
        if k[0] == mode and int(k[2]) == 1:
            one = float(d.get("call", k)["cpu_time"])
    return z, one


def direct_added(d, mode, rel):
    """[(n, M)] of the paired tg_run_soa - kernel differences of mode, widened as the G5 rows"""
    added = []
    for k in d.keys("pair"):
        if k[0] == "direct-vs-call-" + mode and 1 <= int(k[1]) <= 64:
            m = measure(d, "pair", k, "added_ns_per_call", "added_ns_p25", "added_ns_p75")
            if m:
                e = max(rel, PERCALL_MARGIN_FLOOR) * float(d.get("pair", k).get("b_ns_per_vertex", 0.0)) * int(k[1])
                added.append((int(k[1]), M(m.v, m.lo - e, m.hi + e)))
    return sorted(added, key=lambda x: x[0])


def issue14_goals(d, gp, rel):
    res = []
    isa = best_isa(d)
    modes = [m for m in pair_modes(d, "naive-vs-exact-") if m not in dict(MIXES)]
    # every mode against its naive loop, exact and fast, every size
    for i, mode in enumerate(modes):
        cells = naive_cells(d, gp, mode)
        w = worst_cell(cells)
        note = ", ".join("%s %s: %s%s" % (t, sz(n), fmt(m.v) if m else "-",
                                          " (compute-bound: goal 1.2)" if t == "fast" and b else "")
                         for t, n, m, _, b in cells)
        fl = [naive_floor(d, mode, n)[2] for n in d.sizes("pair")]
        note += "; naive loop / its floor copy: " + ", ".join(fmt(x) for x in fl if x is not None)
        words = "%s: gcc's loop / texgen (worst: %s %s)" % (mode, w[0], sz(w[1])) if w else mode
        res.append(Goal(("Every mode, %s" % words) if i == 0 else "  " + words,
                        "Issue 14, %s: naive loop / texgen %s (exact and fast, every size; the worst "
                        "against its target)" % (mode, isa),
                        w[2] if w else None, ">=", w[3] if w else 1.0,
                        (NOT_MET, "texgen is slower than the loop a user would write for the mode "
                         "(or, where that loop is compute-bound, its fast tier is not 1.2x faster)"),
                        note=note, na="" if w else "no naive-vs-texgen pair for this mode"))
    # every SIMD ISA against texgen's scalar path, every mode, 1k, exact tier
    allm = []
    for i_ in SIMD_ISAS:
        allm += [m for m in pair_modes(d, "scalar-vs-%s-" % i_) if m not in allm]
    for j, i_ in enumerate(SIMD_ISAS):
        ms = [(mode, gp("scalar-vs-%s-%s" % (i_, mode), 1024, True)) for mode in allm]
        ms = [(mode, m) for mode, m in ms if m]
        w = min(ms, key=lambda x: x[1].v) if ms else None
        slow = ["%s %s" % (mode, fmt(m.v)) for mode, m in ms if m.v < 1.0]
        words = "%s: scalar / %s, 1k (worst: %s)" % (i_, i_, w[0] if w else "-")
        res.append(Goal(("Every mode on every ISA vs scalar, " + words) if j == 0 else "  " + words,
                        "Issue 14: every mode on %s at least as fast as texgen's scalar path, 1k, "
                        "exact (worst mode)" % i_, w[1] if w else None, ">=", 1.0,
                        (NOT_MET, "texgen's SIMD path for the mode is slower than its scalar path"),
                        note=("worst %s; below 1: %s" % (w[0], ", ".join(slow) or "none")) if w else "",
                        na="" if w else "no scalar-vs-%s pair (ISA unsupported here?)" % i_))
    # the mixes: one call against a call per stage and against one naive loop doing all stages
    for mix, name in MIXES:
        for kind, pre, target, why in (
                ("one call / a call per stage", "perstage-vs-", 1.3,
                 "one call of several stages is not 1.3x faster than one call per stage (separate "
                 "one-stage plans)"),
                ("gcc's loop doing all stages / one call", "naive-vs-", 1.0,
                 "one call of several stages is slower than one loop a user would write for them")):
            cells = [(t, n, gp("%s%s-%s" % (pre, t, mix), n, True))
                     for t in ("exact", "fast") for n in d.sizes("pair")
                     if d.get("pair", ("%s%s-%s" % (pre, t, mix), n))]
            cells = [c for c in cells if c[2]]
            w = min(cells, key=lambda c: c[2].v) if cells else None
            res.append(Goal("%s: %s (worst: %s)" % (name, kind, "%s %s" % (w[0], sz(w[1])) if w else "-")
                            if pre == "perstage-vs-" else "  the same: %s" % kind,
                            "Issue 14, %s (%s): %s, exact and fast, every size (worst)" % (name, mix, kind),
                            w[2] if w else None, ">=", target, (NOT_MET, why),
                            note=", ".join("%s %s: %s" % (t, sz(n), fmt(m.v)) for t, n, m in cells),
                            na="" if w else "no %s pair for %s" % (pre.rstrip("-"), mix)))
    # per-call validation and dispatch, every mode: paired against the kernel where one is called
    # directly; bounded by the calls of 0 and 1 vertex where none is (the mixes)
    direct, bounded = [], []
    for mode in sorted({k[0] for k in d.keys("call")} | set(pair_modes(d, "direct-vs-call-"))):
        a = direct_added(d, mode, rel)
        if a:
            direct.append((mode,) + max(a, key=lambda x: x[1].v))
        else:
            bounded.append(mode)
    w = max(direct, key=lambda x: x[2].v) if direct else None
    over = ["%s %s (n=%d)" % (mode, fmt(m.v), n) for mode, n, m in direct if m.v >= 10.0]
    res.append(Goal("Per-call checks and dispatch, every mode (worst: %s, n=%s) (ns)" % (
                        w[0] if w else "-", w[1] if w else "-"),
                    "Issue 14: per-call overhead (validation and dispatch), every mode with a single "
                    "kernel: tg_run_soa minus the kernel called directly, worst mode and n of 1..64",
                    w[2] if w else None, "<", 10, (NOT_MET, "the call's checks and dispatch take 10 ns "
                                                   "or more for some mode"), unit=" ns",
                    note="modes at 10 ns or more: %s; %d modes measured" % (", ".join(over) or "none",
                                                                           len(direct)),
                    na="" if w else "no direct-vs-call pair in this run"))
    for mode in bounded:
        lo, hi = call_bounds(d, mode)
        m = M(lo, lo / (1.0 + rel), hi * (1.0 + rel)) if lo is not None and hi is not None else None
        res.append(Goal("  the same, %s: bounds (ns)" % mode,
                        "Issue 14: per-call overhead, %s (no single kernel to call directly): between a "
                        "call of 0 vertices and a call of 1 vertex" % mode, m, "<", 10,
                        (NOT_MET, "a call of no vertices already takes 10 ns or more"), unit=" ns",
                        bounds=True,
                        note="0 vertices: %s ns (the checks without the overlap tests), 1 vertex: %s "
                        "ns (the checks, the dispatch and one vertex's work)" % (fmt(lo), fmt(hi)),
                        na="" if m else "no call/%s cases" % mode))
    # the shared library's code
    cs = d.code_size
    m = M(cs["text"] / 1000.0) if cs else None
    res.append(Goal("Shared library's code (text, KB of 1000 bytes)",
                    "Issue 14: the shared library's code, `size` text of %s, KB (1000 bytes)" % (
                        cs["file"] if cs else "libtexgen.so"), m, "<", CODE_SIZE_KB,
                    (NOT_MET, "the library's code is over 300 KB"), unit=" KB",
                    note="text %s, data %s, bss %s bytes" % (cs["text"], cs["data"], cs["bss"]) if cs else "",
                    na="" if cs else "no size given (scripts/bench.sh passes the library's `size` "
                    "output with --size)"))
    return res


def sec_issue14(d, out):
    """issue 14's tables: every mode against its naive loop, every ISA against scalar, the mixes,
    the per-call differences of every mode (pairs; medians of the per-sample ratios)"""
    isa = best_isa(d)

    def pr(key, n):
        r = d.get("pair", (key, n))
        return (r.get("a_ns_per_vertex"), r.get("b_ns_per_vertex"), r.get("ratio_median")) if r else (None,) * 3
    rows = []
    for mode in pair_modes(d, "naive-vs-exact-"):
        for n in d.sizes("pair"):
            a, be, re_ = pr("naive-vs-exact-" + mode, n)
            _, bf, rf = pr("naive-vs-fast-" + mode, n)
            if a is None:
                continue
            nv, fl, nf = naive_floor(d, mode, n)
            rows.append([mode, sz(n), fmt(a), fmt(fl), fmt(nf),
                         "yes" if nf and nf > COMPUTE_BOUND else "no" if nf else "-",
                         fmt(be), fmt(1.0 / re_ if re_ else None), fmt(bf), fmt(1.0 / rf if rf else None)])
    if rows:
        out.append("### Every mode against its naive loop (%s; pairs: naive / texgen, the median of the "
                   "per-sample ratios)\n\n" % isa)
        out.append(table(["mode", "n", "naive ns/v", "floor copy ns/v", "naive / floor", "compute-bound",
                          "exact ns/v", "naive / exact", "fast ns/v", "naive / fast"], rows) + "\n")
        out.append("The naive loop is compute-bound where it takes more than %gx the floor copy of its "
                   "streams (the fastest copy with the same writes and at least its reads); there the "
                   "fast tier's goal is 1.2, elsewhere 1.0.\n\n" % COMPUTE_BOUND)
    rows = []
    allm = []
    for i_ in SIMD_ISAS:
        allm += [m for m in pair_modes(d, "scalar-vs-%s-" % i_) if m not in allm]
    for mode in allm:
        a = next((x for x in (pr("scalar-vs-%s-%s" % (i_, mode), 1024)[0] for i_ in SIMD_ISAS)
                  if x is not None), None)
        cells = []
        for i_ in SIMD_ISAS:
            _, b, r = pr("scalar-vs-%s-%s" % (i_, mode), 1024)
            cells += [fmt(b), fmt(1.0 / r if r else None)]
        rows.append([mode, fmt(a)] + cells)
    if rows:
        out.append("### Every ISA against texgen's scalar path, 1k, exact tier (pairs: scalar / ISA)\n\n")
        out.append(table(["mode", "scalar ns/v"] + [c for i_ in SIMD_ISAS for c in ("%s ns/v" % i_,
                                                                                   "scalar / %s" % i_)],
                         rows) + "\n")
    rows = []
    for mix, name in MIXES:
        for t in ("exact", "fast"):
            for n in d.sizes("pair"):
                a, b, r = pr("perstage-vs-%s-%s" % (t, mix), n)
                na_, _, rn = pr("naive-vs-%s-%s" % (t, mix), n)
                if a is None and na_ is None:
                    continue
                rows.append([name, t, sz(n), fmt(a), fmt(b), fmt(na_), fmt(1.0 / r if r else None),
                             fmt(1.0 / rn if rn else None)])
    if rows:
        out.append("### Stage mixes (%s): one call against one call per stage and one naive loop\n\n" % isa)
        out.append(table(["mix", "tier", "n", "a call per stage ns/v", "one call ns/v", "naive loop ns/v",
                          "per stage / one call", "naive / one call"], rows) + "\n")
    rows = []
    ns = sorted({int(k[1]) for k in d.keys("pair") if k[0].startswith("direct-vs-call-")})
    for mode in pair_modes(d, "direct-vs-call-"):
        by = dict(direct_added(d, mode, 0.0))
        rows.append([mode] + [fmt(by[n].v) if n in by else "-" for n in ns])
    for mode in sorted({k[0] for k in d.keys("call")}):
        if mode not in pair_modes(d, "direct-vs-call-"):
            lo, hi = call_bounds(d, mode)
            rows.append([mode + " (bounds: 0 and 1 vertex)", "%s-%s" % (fmt(lo), fmt(hi))] +
                        [""] * (len(ns) - 1))
    if rows:
        out.append("### Per-call validation and dispatch: tg_run_soa minus the kernel it dispatches to, "
                   "ns per call (median of the paired samples)\n\n")
        out.append(table(["mode"] + ["n=%d" % n for n in ns], rows) + "\n")


def calibration(d):
    """the same case paired with itself (ideally 1.00): the pair method's bias and noise"""
    return pair_m(d, "null-sdk-vs-sdk", 1024)


def summary(d, gs):
    """the Markdown summary (out/bench/summary.md)"""
    lines = []
    lines.append("## texgen benchmark summary (%s sweep)\n" % d.ctx.get("sweep", "?"))
    lines.append("Machine: %s, %s CPUs; core clock %.2f GHz (dependent adds); texgen %s, best ISA %s; "
                 "%d repetitions, all in one run.\n" % (
                     d.ctx.get("host_name", "?"), d.ctx.get("num_cpus", "?"), d.ghz,
                     d.ctx.get("texgen_version", "?"), best_isa(d), d.reps))
    lines.append("Measured: the median over repetitions of each pair's median per-sample ratio (B/A, or "
                 "A/B for speedups); spread: the 25th to 75th percentile of the per-sample ratios (the "
                 "median of the repetitions' quartiles; for the z-check rows, of the passes' times), "
                 "widened to every repetition's median and by the harness's own relative error, "
                 "%.1f%% in this run (the calibration pair's distance from 1.00, at least %.0f%%; for "
                 "the per-call rows, at least %.0f%% of the call's time). PASS or MISS only when the "
                 "whole spread is on one side of the target, *within noise* otherwise; a MISS is "
                 "either *%s* or *%s* (bench/README.md, \"The speed goals and their limits\").\n" % (
                     100 * margin(d), 100 * MARGIN_FLOOR, 100 * PERCALL_MARGIN_FLOOR, LIMIT, NOT_MET))
    rows = []
    for g in gs:
        v = g.verdict
        if v == "MISS":
            v = "MISS (%s)" % g.why[0]
        note = "; ".join(x for x in (g.cond_text if g.cond_ok is not None else "", g.note) if x)
        rows.append([g.md, g.value_text(), g.range_text(), g.goal_text() +
                     (" (info)" if g.info else ""), v, note])
    lines.append(table(["speed goal", "measured", "spread", "target", "verdict", "notes"], rows))
    c = calibration(d)
    if c:
        lines.append("(calibration) the same case paired with itself, L1: B/A %s, spread %s-%s: the pair "
                     "method's bias and noise.\n" % (fmt(c.v), fmt(c.lo), fmt(c.hi)))
    misses = [g for g in gs if g.verdict == "MISS"]
    if misses:
        lines.append("\nWhy the misses:\n")
        for g in misses:
            lines.append("- %s: %s: %s" % (g.md, g.why[0], g.why[1]))
        lines.append("")
    lines.extend(extras(d, markdown=True))
    if d.errors:
        kinds = {}
        for k, v in d.errors.items():
            kinds.setdefault(v, 0)
            kinds[v] += 1
        lines.append("Skipped cases: " + ", ".join("%d (%s)" % (c, m) for m, c in kinds.items()) + "\n")
    return "\n".join(lines)


def extras(d, markdown):
    """the z-check's cost per mispredict and the uncached read-back, in a sentence each"""
    out = []
    c = branch_costs(d, 1024, "legacy-scalar")
    costs = [c[p][3] for p in ("rand50", "rand10", "rand1") if p in c and c[p][3] is not None]
    if costs:
        m = statistics.median(costs)
        if markdown:
            out.append("Mispredicted z-check (legacy scalar loop, 1k, random 50/10/1%%): %s ns = %s cycles "
                       "per expected mispredict (median of the three patterns).\n" % (fmt(m), fmt(m * d.ghz)))
        else:
            out.append("A mispredicted z-check in the SDK loop costs %s ns (%s cycles) per mispredict." % (
                fmt(m), fmt(m * d.ghz)))
    rb = d.sizes("readback")
    if rb:
        n = rb[0]
        base = d.ns("readback", ("cached", n))
        un = ratio(d.ns("readback", ("uncached-line", n)), base)
        fx = ratio(d.ns("readback", ("fix-sysmem-stream", n)), base)
        if markdown:
            out.append("Uncached read-back (%s vertices): %sx the cached loop; the article's fix (system-memory "
                       "normals, streaming stores): %sx.\n" % (sz(n), fmt(un), fmt(fx)))
        else:
            out.append("Reading normals back from uncached memory (simulated, %s vertices) takes %sx the "
                       "time of cached memory; the article's fix (normals from a system-memory copy) "
                       "%sx." % (sz(n), fmt(un), fmt(fx)))
    return out


def row_list(rows):
    """row numbers as runs: [15, 16, 17, 19] -> "15-17, 19" """
    runs = []
    for i in rows:
        if runs and i == runs[-1][1] + 1:
            runs[-1][1] = i
        else:
            runs.append([i, i])
    return ", ".join(str(a) if a == b else "%d-%d" % (a, b) for a, b in runs)


FORBIDDEN = ("copy3x2", "separate cases", "pair method", "issue 4")
WIDTH = 100


def text_summary(d, gs, outdir):
    """the short plain-text summary printed at the end of scripts/bench.sh: fits WIDTH columns,
    says in words what was measured (none of FORBIDDEN)"""
    import textwrap

    def wrap(text, indent="", first=""):
        return textwrap.wrap(text, WIDTH - 1, initial_indent=first or indent, subsequent_indent=indent)

    out = []
    out.append("texgen benchmark summary (%s sweep, %s: %s CPUs, %.2f GHz, best ISA %s)" % (
        d.ctx.get("sweep", "?"), d.ctx.get("host_name", "?"), d.ctx.get("num_cpus", "?"), d.ghz,
        best_isa(d)))
    out.append("")
    out += wrap("Each row times a texgen kernel against a reference (a plain copy of the same bytes, "
                "gcc's -O3 -march=native loop of the same formula, texgen's scalar code, or for the "
                "precise tier texgen's exact tier on the same ISA), the two "
                "run alternately in one process. \"ratio\" is the median over the paired samples and "
                "%d repetitions; \"spread\" holds the middle half of the samples, widened to every "
                "repetition's median and by the harness's own error (%.0f%%: the calibration row's "
                "distance from 1.00, at least %.0f%%; %.0f%% of the call's time for the per-call rows). "
                "PASS or MISS only when the whole spread is on "
                "one side of the goal; \"within noise\" otherwise. Sizes: 1k vertices fit in the L1 "
                "cache, 16k in L2, 256k in L3; 16M (the full sweep) is DRAM. The SDK sphere map is the DirectX 7 SDK's formula; the GL one is "
                "OpenGL's, with a local viewer." % (d.reps, 100 * margin(d), 100 * MARGIN_FLOOR,
                                                    100 * max(margin(d), PERCALL_MARGIN_FLOOR)))
    out.append("")
    dw, vw, rw, gw = 50, 6, 11, 8
    out.append("%-3s%-*s %*s %-*s %-*s %s" % ("", dw, "what was measured", vw, "ratio", rw, "spread",
                                             gw, "goal", "verdict"))
    notes = []
    for i, g in enumerate(gs, 1):
        v = g.verdict
        if v == "MISS":
            v = "MISS (%s)" % ("limit" if g.why[0] == LIMIT else "not met")
        words = textwrap.wrap(g.words.strip(), dw) or [""]
        ind = "  " if g.words.startswith("  ") else ""
        words = [ind + w for w in words]
        out.append("%2d %-*s %*s %-*s %-*s %s" % (i, dw, words[0], vw, g.value_text().replace(" ns", ""),
                                                  rw, g.range_text(), gw, g.goal_text(), v))
        for w in words[1:]:
            out.append("   " + w)
        if g.cond_ok is not None:
            out.append("   " + ind + "  " + g.cond_text)
        if g.verdict == "MISS":
            notes.append((i, g.why))
        elif g.verdict == "n/a" and g.na:
            notes.append((i, ("n/a", g.na)))
        elif g.verdict == "between bounds":
            notes.append((i, ("between bounds", "the goal lies between the lower and the upper "
                              "bound: " + g.note)))
    c = calibration(d)
    if c:
        out.append("%-3s%-*s %*s %-*s %s" % ("", dw, "calibration: a loop timed against itself", vw,
                                            fmt(c.v), rw, "%s-%s" % (fmt(c.lo), fmt(c.hi)),
                                            "ideally 1.00"))
    if notes:
        out.append("")
        limit = [i for i, w in notes if w[0] == LIMIT]
        notmet = [i for i, w in notes if w[0] == NOT_MET]
        if limit:
            def rows(lst):
                return ("row " if len(lst) == 1 else "rows ") + ", ".join(map(str, lst)) if lst else "none"
            out += wrap("MISS (limit) means this machine's limit: the hardware cannot do the work "
                        "the goal asks for in the time it allows (%s). MISS (not met) means a "
                        "goal not met: the hardware allows it and texgen does not reach it yet "
                        "(%s)." % (rows(limit), rows(notmet)))
        elif notmet:
            out += wrap("MISS (not met) means a goal not met: the hardware allows it and texgen does "
                        "not reach it yet.")
        # rows with the same reason share one note ("15-18: ...")
        groups = []
        for i, w in notes:
            for g in groups:
                if g[0] == w:
                    g[1].append(i)
                    break
            else:
                groups.append((w, [i]))
        for (kind, why), rows_ in groups:
            out += wrap("%s: %s" % (kind, why), "      ", "  %s: " % row_list(rows_).rjust(2))
    ex = extras(d, markdown=False)
    if ex:
        out.append("")
        for s in ex:
            out += wrap(s)
    out.append("")
    out += wrap("Tables: %s; this summary with the case names: %s; plots: %s/*.png; what each goal "
                "means and why some cannot be met: bench/README.md." % (
                    os.path.join(outdir, "report.md"), os.path.join(outdir, "summary.md"), outdir))
    return "\n".join(out)


# ------------------------------------------------------------------------------------------
# plots


def plots(d, outdir):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("bench_report: matplotlib missing, no plots (scripts/bootstrap.sh installs it)", file=sys.stderr)
        return []
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    def tidy(ax):
        # log axes over a narrow range would show no major tick and label their minor ticks
        # into a smear: widen them to a decade around their data and label major ticks only
        for get, put in ((ax.get_xlim, ax.set_xlim), (ax.get_ylim, ax.set_ylim)):
            lo, hi = get()
            if lo > 0 and hi / lo < 10.0:
                g = math.sqrt(lo * hi)
                put(g / 3.2, g * 3.2)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())

    made = []
    colors = {"scalar": "tab:gray", "sse2": "tab:blue", "avx2": "tab:orange", "avx512": "tab:green",
              "naive": "tab:red", "naive gcc": "tab:red", "naive mesa-order": "tab:purple"}

    # sweep: ns/vertex vs size per mode, exact tier per ISA, the floor dashed
    modes = []
    for k in d.keys("sweep"):
        if k[0] not in modes:
            modes.append(k[0])
    for layout in ("soa", "aos"):
        cols = 4
        rows = (len(modes) + cols - 1) // cols
        fig, axs = plt.subplots(rows, cols, figsize=(4 * cols, 3.4 * rows), squeeze=False)
        sizes = d.sizes("sweep")
        handles = {}
        for ax, m in zip(axs.flat, modes):
            for isa in ISAS:
                ys = [d.ns("sweep", (m, isa, "exact", layout, n)) for n in sizes]
                if any(y is not None for y in ys):
                    h, = ax.plot(sizes, [y if y else float("nan") for y in ys], "o-", color=colors[isa],
                                 label=isa)
                    handles.setdefault(isa, h)
            fl = [floor_for(d, (m, "avx512", "exact", layout, str(n))) or floor_for(d, (m, "scalar", "exact", layout, str(n)))
                  for n in sizes]
            h, = ax.plot(sizes, [f if f else float("nan") for f in fl], "k--",
                         label="memory floor (a copy of the same bytes)")
            handles.setdefault("floor", h)
            ax.set_xscale("log", base=2)
            ax.set_yscale("log")
            ax.set_title(m, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            tidy(ax)
            # ticks at 1, 2, 5 of every decade, labelled as plain numbers
            ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
            ax.set_xticks(sizes)
            ax.set_xticklabels([sz(n) for n in sizes], fontsize=8)
            ax.set_xlabel("vertices per call", fontsize=8)
            ax.set_ylabel("ns per vertex", fontsize=8)
            ax.tick_params(labelsize=8)
        spare = list(axs.flat)[len(modes):]
        for ax in spare:
            ax.axis("off")
        order = [k for k in ISAS + ["floor"] if k in handles]
        where = spare[0] if spare else None
        if where is not None:  # the shared legend in the first empty panel
            where.legend([handles[k] for k in order], order[:-1] + [handles["floor"].get_label()]
                         if "floor" in handles else order, loc="center", fontsize=10,
                         title="ISA (exact tier)")
        else:
            fig.legend([handles[k] for k in order], order, loc="lower center", ncol=len(order))
        fig.suptitle("texgen sweep, %s output, exact tier: ns per vertex against vertices per call "
                     "(log scales)" % ("SoA" if layout == "soa" else "interleaved 32-byte"))
        fig.tight_layout()
        p = os.path.join(outdir, "sweep_%s.png" % layout)
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)

    # accuracy vs time with the Pareto front
    pts = accuracy_points(d)
    if pts:
        cols = 4
        rows = (len(pts) + cols - 1) // cols
        fig, axs = plt.subplots(rows, cols, figsize=(4 * cols, 3.4 * rows), squeeze=False)
        markers = {"exact": "o", "fast": "s", "approx": "^", "precise": "D", "gcc": "*",
                   "mesa-order": "X"}
        for ax, (m, lst) in zip(axs.flat, pts.items()):
            xy = [(p[1], max(p[2], 1e-10)) for p in lst]
            for (lab, t, e, _), (x, y) in zip(lst, xy):
                isa, tier = lab.split(" ")
                ax.scatter([x], [y], color=colors.get(lab, colors.get(isa, "k")),
                           marker=markers.get(tier, "o"), s=30)
            front = sorted(pareto(xy), key=lambda i: xy[i][0])
            fx = [xy[i][0] for i in front]
            fy = [xy[i][1] for i in front]
            ax.step(fx, fy, where="post", color="k", lw=1, alpha=0.7)
            ax.scatter(fx, fy, facecolors="none", edgecolors="k", s=90, lw=1)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(m, fontsize=9)
            ax.set_xlabel("ns/vertex (L1)", fontsize=8)
            ax.set_ylabel("max abs error", fontsize=8)
            ax.grid(True, which="both", alpha=0.3)
            ax.tick_params(labelsize=7)
            tidy(ax)
        for ax in list(axs.flat)[len(pts):]:
            ax.axis("off")
        from matplotlib.lines import Line2D
        handles = [Line2D([], [], color=c, marker="o", ls="") for c in ("tab:gray", "tab:blue", "tab:orange", "tab:green")]
        handles += [Line2D([], [], color="tab:red", marker="*", ls=""),
                    Line2D([], [], color="tab:purple", marker="X", ls="")]
        handles += [Line2D([], [], color="k", marker=mk, ls="") for mk in ("o", "s", "^", "D")]
        fig.legend(handles, ["scalar", "sse2", "avx2", "avx512", "naive gcc (spec, FMA)",
                             "naive, Mesa's float order", "exact", "fast", "approx", "precise"],
                   loc="lower right", fontsize=8)
        fig.suptitle("accuracy vs time (circled: Pareto front; errors of 0 drawn at 1e-10)")
        fig.tight_layout()
        p = os.path.join(outdir, "accuracy_pareto.png")
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)

    # branch study
    kernels = []
    for k in d.keys("branch"):
        if k[0] not in kernels:
            kernels.append(k[0])
    for n in d.sizes("branch"):
        fig, ax = plt.subplots(figsize=(14, 4.5))
        w = 0.8 / max(1, len(kernels))
        for j, kern in enumerate(kernels):
            ys = [d.ns("branch", (kern, p, n)) or float("nan") for p in PATTERNS]
            ax.bar([i + j * w for i in range(len(PATTERNS))], ys, w, label=kern)
        ax.set_xticks([i + 0.4 - w / 2 for i in range(len(PATTERNS))])
        ax.set_xticklabels(PATTERNS, fontsize=8)
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("z-sign pattern (random: share of back-facing normals; meshes: camera elevation)")
        ax.set_ylabel("ns per vertex (median pass)")
        ax.set_title("z-check branch study, %s vertices, fresh pattern every pass" % sz(n))
        ax.legend(fontsize=7, ncol=3)
        ax.grid(True, axis="y", which="both", alpha=0.3)
        fig.tight_layout()
        p = os.path.join(outdir, "branch_%s.png" % sz(n))
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)

    # per-call cost
    cm = sorted({k[0] for k in d.keys("call")})
    if cm:
        # every mode: measured points and its fit in one colour, one legend entry per mode
        fig, ax = plt.subplots(figsize=(10, 6) if len(cm) > 4 else (7, 4.5))
        cmap = plt.get_cmap("tab20")
        for i, mode in enumerate(cm):
            pts, a, b = call_fit(d, mode)
            col = cmap(i % 20)
            ax.plot([x for x, _ in pts], [y for _, y in pts], "o", color=col, ms=4,
                    label="%s%s" % (mode, ": fit %s + %s n ns" % (fmt(a), fmt(b)) if a is not None else ""))
            if a is not None:
                ax.plot([1, 64], [a + b, a + 64 * b], "-", color=col, alpha=0.7)
        ax.axhline(10, color="k", ls=":", lw=1, label="10 ns")
        ax.set_xlabel("vertices per call (n)")
        ax.set_ylabel("ns per call")
        ax.set_title("per-call cost of tg_run_soa, data in L1 (fit: a + b n)")
        ax.legend(fontsize=8 if len(cm) <= 4 else 6, ncol=1 if len(cm) <= 4 else 2)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        p = os.path.join(outdir, "percall.png")
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)

    # floor and store kinds
    sizes = d.sizes("floor")
    if sizes:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for isa in ("sse2", "avx2", "avx512"):
            for st, ls in (("cached", "-"), ("stream", "--")):
                ys = [d.ns("floor", ("copy3x2", isa, st, n)) for n in sizes]
                ax.plot(sizes, [y or float("nan") for y in ys], ls, marker="o", color=colors[isa],
                        label="copy3x2 %s %s" % (isa, st))
        isa = best_isa(d)
        for st, mk in (("default", "s"), ("cached", "x"), ("stream", "+")):
            ys = [d.ns("stores", ("sdk", isa, st, "soa", n)) for n in sizes]
            ax.plot(sizes, [y or float("nan") for y in ys], ":", marker=mk, color="k", label="texgen sdk %s" % st)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xticks(sizes)
        ax.set_xticklabels([sz(n) for n in sizes])
        ax.set_xlabel("vertices per call")
        ax.set_ylabel("ns per vertex")
        ax.set_title("memory floor (3 reads, 2 writes) and the SDK mapping's store kinds")
        ax.legend(fontsize=6, ncol=2)
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        p = os.path.join(outdir, "floor.png")
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)

    # uncached read-back
    rb = d.sizes("readback")
    if rb:
        names = ["cached", "uncached-line", "uncached-vertex", "fence-only", "fix-sysmem", "fix-sysmem-stream",
                 "texgen-inplace", "texgen-fix-wc"]
        fig, ax = plt.subplots(figsize=(9, 4))
        w = 0.8 / len(rb)
        for j, n in enumerate(rb):
            base = d.ns("readback", ("cached", n))
            ys = [ratio(d.ns("readback", (v, n)), base) or float("nan") for v in names]
            ax.bar([i + j * w for i in range(len(names))], ys, w, label=sz(n))
        ax.set_xticks([i + 0.4 - w / 2 for i in range(len(names))])
        ax.set_xticklabels(names, fontsize=8, rotation=20)
        ax.set_yscale("log")
        ax.set_ylabel("time / cached loop")
        ax.set_title("uncached read-back (simulated) and the system-memory fix")
        ax.legend(fontsize=8)
        ax.grid(True, axis="y", which="both", alpha=0.3)
        fig.tight_layout()
        p = os.path.join(outdir, "uncached.png")
        fig.savefig(p, dpi=90)
        plt.close(fig)
        made.append(p)
    return made


# ------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json")
    ap.add_argument("-o", "--out", default="out/bench")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--quiet", action="store_true", help="do not print the summary")
    ap.add_argument("--size", metavar="FILE",
                    help="binutils `size` output for the shared library (the code-size row)")
    args = ap.parse_args()
    try:
        d = Data(*load(args.json))
    except (OSError, ValueError, KeyError, TypeError) as e:
        print("bench_report: cannot read %s: %s" % (args.json, e), file=sys.stderr)
        return 1
    if args.size:
        try:
            d.code_size = read_size(args.size)
        except (OSError, ValueError) as e:
            print("bench_report: cannot read %s: %s" % (args.size, e), file=sys.stderr)
            return 1
    os.makedirs(args.out, exist_ok=True)
    gs = goals(d)
    summ = summary(d, gs)
    rep = [summ, "\n## Tables\n\n"]
    for f in (sec_pairs, sec_issue14, sec_floor, sec_sweep, sec_stores, sec_wc, sec_readback, sec_branch,
              sec_accuracy, sec_naive, sec_call):
        f(d, rep)
    made = [] if args.no_plots else plots(d, args.out)
    if made:
        rep.append("\n## Plots\n\n" + "".join("![](%s)\n" % os.path.basename(p) for p in made))
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(summ + "\n")
    with open(os.path.join(args.out, "report.md"), "w") as f:
        f.write("\n".join(rep))
    if not args.quiet:
        print(text_summary(d, gs, args.out))
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `| head` ends the output, not a traceback
    sys.exit(main())
