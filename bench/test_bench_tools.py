#!/usr/bin/env python3
"""test_bench_tools.py - tests of the benchmark tools (meson test suite 'tools').

    test_bench_tools.py compare SRCDIR          scripts/bench_compare.py on bench/testdata
    test_bench_tools.py report SRCDIR           scripts/bench_report.py's verdicts and summary
    test_bench_tools.py help TEXGEN_BENCH       texgen_bench --help: the harness's flags first

The expected numbers were worked out by hand from the JSON files (see the comments).
"""
import importlib.util
import os
import re
import subprocess
import sys
import tempfile

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL: " + what)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    return p.returncode, p.stdout, p.stderr


def test_compare(src):
    script = os.path.join(src, "scripts", "bench_compare.py")
    a = os.path.join(src, "bench", "testdata", "compare_a.json")
    b = os.path.join(src, "bench", "testdata", "compare_b.json")
    rc, out, err = run([sys.executable, script, a, b])
    check(rc == 0, "compare: exit status %d (stderr: %s)" % (rc, err.strip()))
    rows = {}
    for line in out.splitlines():
        f = line.split()
        if f and f[0].startswith("x/"):
            rows[f[0]] = f[1:]
    # (name, A median, B median, B/A, range, verdict)
    expected = {
        # repetitions: A cpu 100, 110, 90 (median 100), B 50, 55, 45 (median 50):
        # 50/100 = 0.5, range 45/110 = 0.409 .. 55/90 = 0.611
        "x/reps/1024": ["100.0", "50.00", "0.500", "0.409-0.611", "B", "faster"],
        # aggregates: A median 200 stddev 10, B median 300 stddev 30 (cpu_time; real_time
        # differs and must not be used): 1.5, range 270/210 = 1.286 .. 330/190 = 1.737
        "x/aggs/16": ["200.0", "300.0", "1.500", "1.286-1.737", "B", "slower"],
        # manually timed: real_time A 9, 10, 11, B 10, 10.5, 12 (cpu_time would give 0.01):
        # 10.5/10 = 1.05, range 10/11 = 0.909 .. 12/9 = 1.333, which holds 1
        "x/manual": ["10.00", "10.50", "1.050", "0.909-1.333", "same"],
        # time units: 1000 ns against 2 us
        "x/units": ["1000", "2000", "2.000", "2.000-2.000", "B", "slower"],
    }
    for name, want in expected.items():
        check(rows.get(name) == want, "compare: %s: got %s, want %s" % (name, rows.get(name), want))
    check(set(rows) == set(expected), "compare: cases printed %s, want %s (x/failed errored in B, "
          "x/only-a and x/only-b are in one file only)" % (sorted(rows), sorted(expected)))
    # geometric mean of 0.5, 1.5, 1.05, 2.0 = 1.575^(1/4) = 1.120
    check("4 cases in common, 2 only in A, 1 only in B; geometric mean of B/A: 1.120" in out,
          "compare: the last line: %r" % out.splitlines()[-1:])
    check(all(len(l) <= 100 for l in out.splitlines()), "compare: a line longer than 100 columns")
    # errors: exit status 1 and a message naming the file
    with tempfile.TemporaryDirectory() as tmp:
        bad = os.path.join(tmp, "bad.json")
        with open(bad, "w") as f:
            f.write("{not json")
        nobench = os.path.join(tmp, "nobench.json")
        with open(nobench, "w") as f:
            f.write('{"context": {}}')
        other = os.path.join(tmp, "other.json")
        with open(other, "w") as f:
            f.write('{"benchmarks": [{"name": "y/1", "run_type": "iteration", "cpu_time": 1, '
                    '"real_time": 1, "time_unit": "ns"}]}')
        missing = os.path.join(tmp, "missing.json")
        for path, words in ((missing, "No such file"), (bad, "not JSON"),
                            (nobench, "not Google Benchmark JSON"), (other, "no case in common")):
            rc, out, err = run([sys.executable, script, a, path])
            check(rc == 1 and words in err and not out,
                  "compare against %s: exit %d, stderr %r (want 1 and '%s')" % (
                      os.path.basename(path), rc, err.strip(), words))
    rc, out, err = run([sys.executable, script, a])
    check(rc == 2, "compare with one file: exit %d, want 2 (usage)" % rc)


FORBIDDEN = ("copy3x2", "separate cases", "pair method", "issue 4")


def test_report(src):
    script = os.path.join(src, "scripts", "bench_report.py")
    data = os.path.join(src, "bench", "testdata", "report.json")
    # the verdict rule itself, at its edges
    spec = importlib.util.spec_from_file_location("bench_report", script)
    br = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(br)
    M, decide = br.M, br.decide
    for m, op, target, want in ((M(1.0, 0.9, 1.1), "<=", 1.15, "PASS"),
                                (M(1.0, 0.9, 1.15), "<=", 1.15, "PASS"),
                                (M(1.2, 1.1, 1.3), "<=", 1.15, "within noise"),
                                (M(1.3, 1.2, 1.4), "<=", 1.15, "MISS"),
                                (M(1.3, 1.2, 1.4), ">=", 1.2, "PASS"),
                                (M(1.2, 1.1, 1.3), ">=", 1.2, "within noise"),
                                (M(1.0, 0.9, 1.1), ">=", 1.2, "MISS"),
                                (M(9.0, 8.0, 10.0), "<", 10, "within noise"),
                                (M(9.0, 8.0, 9.9), "<", 10, "PASS"),
                                (None, "<", 10, "n/a")):
        got = decide(m, op, target)
        check(got == want, "decide(%s %s %s): %s, want %s" % (
            m and (m.v, m.lo, m.hi), op, target, got, want))
    # the summary of a hand-written JSON (with the library's `size` output)
    size = os.path.join(src, "bench", "testdata", "size.txt")
    with tempfile.TemporaryDirectory() as tmp:
        rc, out, err = run([sys.executable, script, data, "-o", tmp, "--no-plots", "--size", size])
        check(rc == 0, "report: exit status %d (stderr: %s)" % (rc, err.strip()))
        for f in ("summary.md", "report.md"):
            check(os.path.isfile(os.path.join(tmp, f)), "report: %s not written" % f)
        lines = out.splitlines()
        long = [l for l in lines if len(l) > 100]
        check(not long, "report: lines longer than 100 columns: %s" % long)
        for w in FORBIDDEN:
            check(w not in out.lower(), "report: the printed summary says '%s'" % w)

        def row(words):
            hit = [l for l in lines if words in l]
            check(len(hit) == 1, "report: %d rows with '%s'" % (len(hit), words))
            return hit[0] if hit else ""
        # The margin is 5% (the calibration pair reads 1.00, so the floor applies).
        # copy: the median repetition's quartiles 0.98-1.02 (the repetitions' medians 0.99-1.01
        # lie inside), /1.05 and x1.05: 0.933-1.07, all under 1.15
        r = row("time / a copy of its bytes")
        check(re.search(r"\s1\s+0\.933-1\.07\s+<= 1\.15\s+PASS$", r), "report: copy row: %r" % r)
        # interleaved: 1.55-1.65 widened to 1.476-1.733, all over 1.2: a MISS, this machine's limit
        r = row("Interleaved vertices")
        check(re.search(r"1\.6\s+1\.48-1\.73\s+<= 1\.2\s+MISS \(limit\)$", r), "report: interleaved row: %r" % r)
        # gcc's loop: B/A 0.833 (0.80-0.87) inverted: 1.2 (1.149-1.25), widened 1.095-1.31,
        # which straddles 1.2
        r = row("1k: speedup over gcc's loop")
        check(re.search(r"1\.2\s+1\.09-1\.31\s+>= 1\.2\s+within noise$", r), "report: gcc row: %r" % r)
        # scalar: B/A 0.1 (0.09-0.11): 10 (9.09-11.1), widened 8.66-11.7, all under 15: a MISS,
        # a goal not met
        r = row("speedup over scalar texgen")
        check(re.search(r"10\s+8\.66-11\.7\s+>= 15\s+MISS \(not met\)$", r), "report: scalar row: %r" % r)
        # per call: 5 ns (4.5-5.5), widened by 15% (the per-call floor) of the call's 10 ns:
        # 3-7, all under 10
        r = row("Per-call cost of checks and dispatch, SDK")
        check(re.search(r"5\s+3-7\s+< 10 ns\s+PASS$", r), "report: per-call row: %r" % r)
        check(any("this machine's limit" in l for l in lines) and
              any("a goal not met" in l for l in lines), "report: the misses are not explained")
        # the precise tier against the exact one (pair/exact-vs-precise-<mode>/<n>), 1k: the D3D
        # sphere map's B/A 3.0 (2.8-3.2) widened to 2.67-3.36, over 2: a MISS, this machine's
        # limit (its floor, twice the exact tier's 0.8 ns, is the goal itself); the GL reflection
        # map's 1.8 (1.75-1.85) widened to 1.67-1.94, under 2: PASS. 256k: the D3D sphere map's
        # floor 1.6 ns is over 1.1 x 0.85: limit; the GL reflection map's (twice the Mesa-order
        # loop's 0.4 ns) 0.8 is under 1.1 x 0.9: not met. Each mode has its row at both sizes.
        hits = [l for l in lines if "the same, D3D sphere map, LH mirror" in l]
        check(len(hits) == 2 and re.search(r"\s3\s+2\.67-3\.36\s+<= 2\s+MISS \(limit\)$", hits[0]) and
              re.search(r"\s3\s+2\.67-3\.36\s+<= 1\.1\s+MISS \(limit\)$", hits[1]),
              "report: precise D3D sphere map rows: %r" % hits)
        hits = [l for l in lines if "the same, GL reflection map" in l]
        check(len(hits) == 2 and re.search(r"1\.8\s+1\.67-1\.94\s+<= 2\s+PASS$", hits[0]) and
              re.search(r"\s2\s+1\.81-2\.21\s+<= 1\.1\s+MISS \(not met\)$", hits[1]),
              "report: precise GL reflection rows: %r" % hits)
        r = row("Precise / exact tier, 1k: GL sphere map")
        check(r.endswith("n/a"), "report: precise GL sphere map row without its pair: %r" % r)
        r = row("Precise / exact tier, 16M (DRAM)")
        check(r.endswith("n/a"), "report: the 16M precise row in a quick sweep: %r" % r)
        # rows with one reason share one note: the full-sweep-only rows, the missing pairs
        check(any(re.match(r"\s*5, 25: n/a: measured by the full sweep only", l) for l in lines),
              "report: rows 5 and 25 do not share their note")
        check(any(re.match(r"\s*15, 17-18, 20, 22-23: n/a: no pair", l) for l in lines),
              "report: the missing precise pairs do not share one note")
        check(any(re.match(r"\s*16: this machine's limit: at 1k both tiers are bound by arithmetic", l)
                  for l in lines) and
              any(re.match(r"\s*24: a goal not met: the double arithmetic's floor", l) for l in lines),
              "report: the precise misses are not explained")
        with open(os.path.join(tmp, "summary.md")) as f:
            md = f.read()
        check("| Precise tier / exact tier (avx512), GL reflection map, 256k | 2 | 1.81-2.21 | <= 1.1 | "
              "MISS (a goal not met) | exact 0.9, precise 1.8 ns/vertex" in md,
              "report: summary.md lacks the precise GL reflection row at 256k")
        # what accuracy costs: the exact tier's 1.1 ns and 5.3e-07 against the precise tier's
        # 1.98 ns and 3e-08 (1.8x the time, 17.7x less error), the Mesa-order loop's 0.4 ns
        with open(os.path.join(tmp, "report.md")) as f:
            rep = f.read()
        check("| gl-reflection | 1.1 | 5.30e-07 | 1.98 | 3.00e-08 | 1.8 | 17.7 | 0.4 | 5.30e-07 |" in rep,
              "report: report.md lacks the cost of accuracy for the GL reflection map")
        check("| gl-reflection | naive mesa-order | 0.4 | 5.30e-07 | - | **yes** |" in rep,
              "report: the accuracy table lacks the Mesa-order loop")
        check("| PASS |" in md and "MISS (this machine's limit)" in md and "within noise" in md,
              "report: summary.md lacks the verdicts")
        # issue 14. Every mode against its naive loop, worst of (tier, size) against its target:
        # d3d-normal's loop takes 0.2 ns, 2x its floor copy (copy3x3, 0.1 ns): compute-bound, so
        # the fast tier's goal is 1.2. Exact: B/A 0.8 -> 1.25 (1.25/1.0); fast: B/A 0.9 (0.88-0.92)
        # -> 1.111 (1.087-1.136; 1.111/1.2 = 0.93, the worst), widened 1.035-1.193, under 1.2: MISS
        r = row("Every mode, d3d-normal: gcc's loop / texgen")  # (worst: fast 1k) on the next line
        check(re.search(r"1\.11\s+1\.04-1\.19\s+>= 1\.2\s+MISS \(not met\)$", r) and
              r in lines and "(worst: fast 1k)" in lines[lines.index(r) + 1],
              "report: naive d3d-normal row: %r" % r)
        # gl-normal's loop: 0.12 ns, 1.2x its copy: not compute-bound, every goal 1.0; exact B/A
        # 0.95 (0.93-0.97) -> 1.053 (1.031-1.075), widened 0.982-1.129: within noise (fast: 2.0)
        r = row("gl-normal: gcc's loop / texgen (worst: exact 1k)")
        check(re.search(r"1\.05\s+0\.982-1\.13\s+>= 1\s+within noise$", r),
              "report: naive gl-normal row: %r" % r)
        # every ISA against scalar, the worst mode: SSE2 gl-normal B/A 2.0 (1.9-2.1) -> 0.5
        # (0.476-0.526), widened 0.454-0.553: MISS; AVX2 gl-normal 1.0 (0.98-1.02), widened
        # 0.934-1.071: within noise; no AVX-512 pair: n/a
        r = row("Every mode on every ISA vs scalar, sse2")  # (worst: gl-normal) on the next line
        check(re.search(r"0\.5\s+0\.454-0\.553\s+>= 1\s+MISS \(not met\)$", r), "report: sse2 row: %r" % r)
        r = row("avx2: scalar / avx2, 1k (worst: gl-normal)")
        check(re.search(r"\s1\s+0\.934-1\.07\s+>= 1\s+within noise$", r), "report: avx2 row: %r" % r)
        r = row("avx512: scalar / avx512, 1k (worst: -)")
        check(r.endswith("n/a"), "report: avx512 row without pairs: %r" % r)
        # the two-stage mix: a call per stage / one call, exact 1k B/A 0.7 -> 1.43, fast 16k B/A
        # 0.8 (0.78-0.82) -> 1.25 (the worst; 1.22-1.28), widened 1.16-1.35: within noise of 1.3;
        # its naive loop B/A 1.5 (1.45-1.55) -> 0.667, widened 0.614-0.724: MISS; the four-stage
        # mix has no pairs: n/a
        r = row("Mix (a), 2 stages: one call / a call per stage")
        check(re.search(r"1\.25\s+1\.16-1\.35\s+>= 1\.3\s+within noise$", r), "report: mix (a) row: %r" % r)
        hits = [l for l in lines if "the same: gcc's loop doing all stages / one call" in l]
        check(len(hits) == 2 and re.search(r"0\.667\s+0\.614-0\.724\s+>= 1\s+MISS \(not met\)$",
                                           hits[0]) and hits[1].endswith("n/a"),
              "report: the mixes' naive rows: %r" % hits)
        r = row("Mix (b), 4 stages: one call / a call per stage")
        check(r.endswith("n/a"), "report: mix (b) row without pairs: %r" % r)
        # per call, every mode with a kernel to call directly: SDK 5 (3-7), gl-normal at n = 8
        # 7 (6.5-7.5) widened by 15% of its call's 16 ns: 4.1-9.9, the worst: PASS
        r = row("Per-call checks and dispatch, every mode (worst:")
        check(re.search(r"\s7\s+4\.1-9\.9\s+< 10 ns\s+PASS$", r), "report: per-call every mode: %r" % r)
        # the mixes, bounded by their calls of 0 and 1 vertex: mix2 12 and 80 ns, 11.4 (12/1.05)
        # to 84, over 10 from its lower bound: MISS; mix4 6 and 50: between its bounds
        r = row("the same, mix2: bounds (ns)")
        check(re.search(r"\s12\s+11\.4-84\s+< 10 ns\s+MISS \(not met\)$", r), "report: mix2 bounds: %r" % r)
        r = row("the same, mix4: bounds (ns)")
        check(re.search(r"\s6\s+5\.71-52\.5\s+< 10 ns\s+between bounds$", r), "report: mix4 bounds: %r" % r)
        check(any(re.match(r"\s*37: between bounds: the goal lies between", l) for l in lines),
              "report: the row between its bounds has no note")
        # the library's code: text 250000 bytes (size.txt) = 250 KB, under 300
        r = row("Shared library's code (text, KB of 1000 bytes)")
        check(re.search(r"250\.0 KB\s+250\.0-250\.0\s+< 300 KB\s+PASS$", r), "report: code size row: %r" % r)
        check("| Issue 14: the shared library's code, `size` text of libtexgen.so, KB (1000 bytes) | "
              "250.0 KB |" in md and "text 250000, data 5000, bss 12 bytes" in md,
              "report: summary.md lacks the code-size row")
        check("| d3d-normal | 1k | 0.2 | 0.1 | 2 | yes | 0.16 | 1.25 | 0.18 | 1.11 |" in rep,
              "report: report.md lacks the naive-loop table's d3d-normal row")
        check("| mix2 (bounds: 0 and 1 vertex) | 12-80 |" in rep,
              "report: report.md lacks the mixes' per-call bounds")
    # without --size the code-size row is n/a; a file that is no `size` output: exit status 1
    with tempfile.TemporaryDirectory() as tmp:
        rc, out, err = run([sys.executable, script, data, "-o", tmp, "--no-plots"])
        hit = [l for l in out.splitlines() if "Shared library's code" in l]
        check(rc == 0 and len(hit) == 1 and hit[0].endswith("n/a"),
              "report without --size: exit %d, row %r" % (rc, hit))
        rc, out, err = run([sys.executable, script, data, "-o", tmp, "--no-plots", "--size", data])
        check(rc == 1 and "no `size` line" in err, "report --size JSON: exit %d, stderr %r" % (rc, err))


def test_help(exe):
    rc, out, err = run([exe, "--help"])
    check(rc == 0, "texgen_bench --help: exit status %d" % rc)
    lines = out.splitlines()
    first = "\n".join(lines[:10])
    for flag in ("--list", "--full", "--progress"):
        check(flag in first, "texgen_bench --help: %s not in the first lines:\n%s" % (flag, first))
    gb = [i for i, l in enumerate(lines) if "--benchmark_filter" in l]
    own = [i for i, l in enumerate(lines) if "--list" in l]
    check(gb and own and own[0] < gb[0], "texgen_bench --help: the harness's flags do not come "
          "before Google Benchmark's")


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("compare", "report", "help"):
        print(__doc__, file=sys.stderr)
        return 2
    {"compare": test_compare, "report": test_report, "help": test_help}[sys.argv[1]](sys.argv[2])
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
