#!/usr/bin/env python3
"""bench_compare.py - compare two Google Benchmark JSON files case by case (two builds, two
machines, two runs), as Google Benchmark's tools/compare.py does (which Debian does not ship).

    scripts/bench_compare.py A.json B.json [--filter REGEX] [--time auto|cpu|real]

For every case present in both files (the same name, without Google Benchmark's
/iterations:N, /manual_time or /real_time suffixes) it prints A's and B's median time and the
ratio B / A with its range:

  time     --time auto (default): real_time for manually timed cases (names ending in
           /manual_time, texgen_bench's hand-timed cases; also /real_time), cpu_time for the
           others (texgen_bench times those in CPU time); --time cpu or --time real forces one.
           In ns whatever the file's time_unit.
  median   with repetitions in the file (texgen_bench via scripts/bench.sh keeps them): the
           median of the repetitions; otherwise the `median` aggregate, else the single run.
  range    the repetitions' min and max; without repetitions the median aggregate -/+ the
           `stddev` aggregate; a single run has no range (both ends the median).
  ratio    B / A of the medians; its range is B's low end over A's high end to B's high end
           over A's low end, so it holds every ratio the two ranges allow. Below 1 B is faster:
           its speedup is 1 / ratio (A / B).
  verdict  "B faster" when the whole range is below 1, "B slower" when it is above 1, "same"
           when it includes 1 (no difference the repetitions can tell from noise).

The last line gives the number of common cases, the cases only in A or only in B, and the
geometric mean of the ratios.

Exit status: 0 when the comparison was printed (whatever the ratios); 1 when a file is missing,
is not Google Benchmark JSON, or the two have no case in common; 2 for a usage error.
"""
import argparse
import json
import math
import re
import signal
import statistics
import sys
import textwrap

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


class Failure(Exception):
    pass


def base_name(name):
    name = re.sub(r"/iterations:\d+(?=/|$)", "", name)
    return re.sub(r"/(manual_time|real_time)(?=/|$)", "", name)


def timed_field(name, mode):
    if mode != "auto":
        return mode + "_time"
    return "real_time" if re.search(r"/(manual_time|real_time)(/|$)", name) else "cpu_time"


def ns_of(b, field):
    v = b.get(field)
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        raise Failure("case %s has no numeric %s" % (b.get("name", "?"), field))
    unit = b.get("time_unit", "ns")
    if unit not in UNIT_NS:
        raise Failure("case %s: unknown time_unit %r" % (b.get("name", "?"), unit))
    return float(v) * UNIT_NS[unit]


def load(path, mode):
    """{base name: (median ns, low ns, high ns, how)} and the file's context"""
    try:
        with open(path) as f:
            d = json.load(f)
    except OSError as e:
        raise Failure("%s: %s" % (path, e.strerror or e))
    except ValueError as e:
        raise Failure("%s: not JSON (%s)" % (path, e))
    if not isinstance(d, dict) or not isinstance(d.get("benchmarks"), list):
        raise Failure("%s: not Google Benchmark JSON (no \"benchmarks\" list)" % path)
    reps, med, sd = {}, {}, {}
    order, seen = [], set()
    for b in d["benchmarks"]:
        if not isinstance(b, dict) or "name" not in b:
            raise Failure("%s: not Google Benchmark JSON (a benchmark without a name)" % path)
        if b.get("error_occurred"):
            continue
        raw = b.get("run_name", b["name"])
        name = base_name(raw)
        if name not in seen:
            seen.add(name)
            order.append(name)
        field = timed_field(raw, mode)
        if b.get("run_type") == "aggregate":
            agg = b.get("aggregate_name")
            if agg == "median":
                med[name] = ns_of(b, field)
            elif agg == "stddev":
                sd[name] = ns_of(b, field)
        else:
            reps.setdefault(name, []).append(ns_of(b, field))
    out = {}
    for name in order:  # the file's order
        ts = reps.get(name, [])
        if len(ts) > 1 or (ts and name not in med):
            out[name] = (statistics.median(ts), min(ts), max(ts), "repetitions")
        elif name in med:
            m, s = med[name], sd.get(name, 0.0)
            out[name] = (m, m - s, m + s, "stddev")
    return out, d.get("context", {})


def fmt(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    a = abs(v)
    if a >= 1000:
        return "%.0f" % v
    if a >= 100:
        return "%.1f" % v
    if a >= 10:
        return "%.2f" % v
    return "%.3f" % v


def describe(path, ctx):
    bits = []
    if ctx.get("texgen_version"):
        bits.append("texgen " + str(ctx["texgen_version"]))
    bits += [str(ctx[k]) for k in ("host_name", "date") if ctx.get(k)]
    return path + (" (" + ", ".join(bits) + ")" if bits else "")


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Compare two Google Benchmark JSON files: B/A ratio of every common case's "
                    "median time, with its range over the repetitions.")
    ap.add_argument("a", metavar="A.json", help="the reference")
    ap.add_argument("b", metavar="B.json", help="the candidate")
    ap.add_argument("--filter", metavar="REGEX", help="only cases whose name matches (re.search)")
    ap.add_argument("--time", choices=("auto", "cpu", "real"), default="auto",
                    help="which time to compare (default auto: real_time for manually timed "
                         "cases, cpu_time otherwise)")
    args = ap.parse_args(argv)
    try:
        flt = re.compile(args.filter) if args.filter else None
    except re.error as e:
        ap.error("--filter: %s" % e)
    try:
        a, actx = load(args.a, args.time)
        b, bctx = load(args.b, args.time)
    except Failure as e:
        print("bench_compare: %s" % e, file=sys.stderr)
        return 1
    names = [n for n in a if n in b and (not flt or flt.search(n))]
    only_a = [n for n in a if n not in b and (not flt or flt.search(n))]
    only_b = [n for n in b if n not in a and (not flt or flt.search(n))]
    if not names:
        print("bench_compare: %s and %s have no case in common%s (%d cases in A, %d in B)" % (
            args.a, args.b, " matching --filter" if flt else "", len(a), len(b)), file=sys.stderr)
        return 1
    print("A = %s" % describe(args.a, actx))
    print("B = %s" % describe(args.b, bctx))
    print(textwrap.fill(
        "Times: %s, in ns, the median over the repetitions. Ratio = B / A: below 1 B is faster, "
        "by a speedup of 1 / ratio. Range: from the repetitions' min and max (or the median "
        "-/+ the stddev aggregate)." % (
            "real_time for manually timed cases, cpu_time otherwise" if args.time == "auto"
            else args.time + "_time"), 99))
    w = max(len("case"), max(len(n) for n in names))
    print("%-*s %10s %10s %8s %17s  %s" % (w, "case", "A ns", "B ns", "B/A", "range of B/A", "verdict"))
    logs = []
    for n in names:
        am, alo, ahi, _ = a[n]
        bm, blo, bhi, _ = b[n]
        if am <= 0 or bm <= 0:
            print("%-*s %10s %10s %8s %17s  %s" % (w, n, fmt(am), fmt(bm), "-", "-", "no ratio (a zero time)"))
            continue
        r = bm / am
        lo = blo / ahi if ahi > 0 else float("nan")
        hi = bhi / alo if alo > 0 else float("inf")
        logs.append(math.log(r))
        verdict = "B faster" if hi < 1.0 else "B slower" if lo > 1.0 else "same"
        print("%-*s %10s %10s %8s %17s  %s" % (w, n, fmt(am), fmt(bm), fmt(r),
                                               "%s-%s" % (fmt(lo), fmt(hi)), verdict))
    geo = math.exp(sum(logs) / len(logs)) if logs else float("nan")
    print("%d cases in common, %d only in A, %d only in B; geometric mean of B/A: %s" % (
        len(names), len(only_a), len(only_b), fmt(geo)))
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `| head` ends the output, not a traceback
    sys.exit(main())
