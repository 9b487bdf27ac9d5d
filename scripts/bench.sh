#!/usr/bin/env bash
# The benchmark command: install what is missing, build, run the quick sweep (about a minute on
# two cores), write Google Benchmark JSON, Markdown tables and PNG plots to out/bench/ and print
# a short plain-text summary of the speed goals (the full Markdown is out/bench/summary.md); the
# shared library's `size` goes to out/bench/size.txt for the code-size row.
#
#   scripts/bench.sh            quick sweep: 1k, 16k, 256k vertices (L1, L2, L3)
#   scripts/bench.sh --full     full sweep: also 16M vertices (DRAM), longer runs; ~15-30 min
#   scripts/bench.sh ARGS...    extra arguments go to texgen_bench (e.g. --benchmark_filter=sdk)
#
# While the sweep runs, its progress goes to standard error: on a terminal one line updated in
# place (cases done of total, elapsed seconds), otherwise a line as each group of cases starts
# and finishes. texgen_bench's own output goes to out/bench/console.txt.
#
# Exit status: 0 when the sweep ran and the report was written, whatever the verdicts (a MISS
# or "within noise" is a measurement, not a failure: read the summary); 1 when the harness was
# not built, texgen_bench failed or the report could not be written; the build's own status
# when the build fails.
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

# The legacy loop's z-check must stay a real branch (bench/README.md): say which instructions
# it compiles to.
if command -v objdump >/dev/null; then
    insn=$(objdump -d --no-show-raw-insn "$dir/src/libtexgen.a" 2>/dev/null |
        awk '/<fused_sdk_legacy>:/{f=1} f&&/^$/{exit} f' |
        grep -m1 -A1 -E 'v?u?comiss' | sed -E 's/^ *[0-9a-f]+:\s*//' | awk '{print $1}' |
        paste -sd' ' || true)
    set -- $insn
    if [ $# = 2 ] && [[ $2 == j* ]]; then
        echo "The SDK loop's z-check (scalar fused_sdk_legacy) compiles to a conditional branch: $1 + $2."
    else
        echo "WARNING: the SDK loop's z-check (fused_sdk_legacy) no longer compiles to a compare" \
            "and a conditional jump (found: ${insn:-nothing}); bench/README.md, Branch study" >&2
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
echo "Running the benchmark sweep (texgen_bench; its output goes to $out/console.txt):"
# progress on descriptor 3, this script's standard error; repetitions in the JSON (the report's
# spread), only their aggregates on the console
if ! "$exe" "${args[@]}" --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
    --benchmark_out="$json" --benchmark_out_format=json --progress=3 ${extra[@]+"${extra[@]}"} \
    3>&2 >"$out/console.txt" 2>&1; then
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
# the shared library's code size (a summary row): binutils' size, Berkeley format (text data bss)
size_args=()
if command -v size >/dev/null && [ -e "$dir/src/libtexgen.so" ] &&
    size "$dir/src/libtexgen.so" >"$out/size.txt"; then
    size_args=(--size "$out/size.txt")
else
    echo "bench: no size(1) or no $dir/src/libtexgen.so: the code-size row is n/a" >&2
fi
"$py" scripts/bench_report.py "$json" -o "$out" ${size_args[@]+"${size_args[@]}"}
