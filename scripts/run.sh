#!/usr/bin/env bash
# The README's main command: install what is missing, build, and run the built-in default job:
#   1. `texgen demo`: a torus through every texgen mode, the legacy SDK loop's artifact count
#      per camera, and a per-ISA timing table (L1-resident data);
#   2. the benchmark harness's quick sweep (scripts/bench.sh) and its summary of the speed
#      goals, with Markdown tables and PNG plots in out/bench/.
# Pass --no-bench to run the demo only.
set -euo pipefail
cd "$(dirname "$0")/.."
bench=1
demo_args=()
for a in "$@"; do
    case "$a" in
    --no-bench) bench=0 ;;
    *) demo_args+=("$a") ;;
    esac
done
scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}
"$dir/src/texgen" demo ${demo_args[@]+"${demo_args[@]}"}
if [ "$bench" = 1 ]; then
    echo
    if [ -x "$dir/bench/texgen_bench" ]; then
        scripts/bench.sh
    else
        echo "benchmark harness not built (Google Benchmark missing): skipped"
    fi
fi
