#!/usr/bin/env bash
# The benchmark command: install what is missing, build, run the quick sweep (about a minute on
# two cores), write Google Benchmark JSON, Markdown tables and PNG plots to out/bench/ and print
# the summary: the speed goals of issue 4 with PASS/MISS (medians, ratios from one run).
#
#   scripts/bench.sh            quick sweep: 1k, 16k, 256k vertices (L1, L2, L3)
#   scripts/bench.sh --full     full sweep: also 16M vertices (DRAM), longer runs; ~15-30 min
#   scripts/bench.sh ARGS...    extra arguments go to texgen_bench (e.g. --benchmark_filter=sdk)
#
# Environment: TEXGEN_BUILD_DIR (default build), TEXGEN_BENCH_OUT (default out/bench).
set -euo pipefail
cd "$(dirname "$0")/.."
full=0
extra=()
for a in "$@"; do
    case "$a" in
    --full) full=1 ;;
    *) extra+=("$a") ;;
    esac
done

scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}
exe="$dir/bench/texgen_bench"
if [ ! -x "$exe" ]; then
    echo "bench: $exe was not built (Google Benchmark missing, or -Dbench=false)" >&2
    exit 1
fi
out=${TEXGEN_BENCH_OUT:-out/bench}
mkdir -p "$out"

# The legacy loop's z-check must stay a real branch (bench/README.md): show the instruction.
if command -v objdump >/dev/null; then
    insn=$(objdump -d --no-show-raw-insn "$dir/src/libtexgen.a" 2>/dev/null |
        awk '/<fused_sdk_legacy>:/{f=1} f&&/^$/{exit} f' |
        grep -m1 -A1 -E 'v?u?comiss' | sed -E 's/^ *[0-9a-f]+:\s*//; s/\s+/ /g' | paste -sd';' || true)
    if echo "$insn" | grep -qE ';j[a-z]+ '; then
        echo "legacy z-check (scalar fused_sdk_legacy): $insn (a conditional branch)"
    else
        echo "WARNING: no conditional jump after the z-check compare in fused_sdk_legacy" >&2
    fi
fi

if [ "$full" = 1 ]; then
    json="$out/bench-full.json"
    args=(--full --benchmark_min_time=0.05)
else
    json="$out/bench-quick.json"
    args=(--benchmark_min_time=0.005)
fi
start=$(date +%s)
if ! "$exe" "${args[@]}" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_out="$json" --benchmark_out_format=json ${extra[@]+"${extra[@]}"} \
    >"$out/console.txt" 2>&1; then
    tail -20 "$out/console.txt" >&2
    echo "bench: texgen_bench failed (full output in $out/console.txt)" >&2
    exit 1
fi
echo "benchmarks: $(($(date +%s) - start)) s, JSON in $json, console output in $out/console.txt"
# a python3 with matplotlib (Debian's python3-matplotlib lives in /usr/bin/python3; a pyenv or
# venv python3 first on PATH may lack it), else any python3 (tables only)
py=python3
for cand in python3 /usr/bin/python3; do
    if command -v "$cand" >/dev/null && "$cand" -c 'import matplotlib' 2>/dev/null; then
        py=$cand
        break
    fi
done
"$py" scripts/bench_report.py "$json" -o "$out"
