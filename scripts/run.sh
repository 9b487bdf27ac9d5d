#!/usr/bin/env bash
# The README's main command: install what is missing, build, and run the built-in default job:
#   1. `texgen run`: the default scene (scenes/teapot.scene, the teapot orbit: the DirectX 7
#      SDK sphere-map loop with its z-check next to the same mapping without it): its plan, the
#      per-frame and per-object cost, a per-ISA timing table, and its picture;
#   2. the pictures of the other bundled scenes (scenes/*.scene) into out/pictures/;
#   3. the benchmark harness's quick sweep (scripts/bench.sh) and its summary of the speed
#      goals, with Markdown tables and PNG plots in out/bench/.
# --no-bench skips step 3; --demo also runs `texgen demo` (every mode on a torus).
set -euo pipefail
cd "$(dirname "$0")/.."
bench=1
demo=0
for a in "$@"; do
    case "$a" in
    --no-bench) bench=0 ;;
    --demo) demo=1 ;;
    *) echo "run.sh: unknown argument '$a' (--no-bench, --demo)" >&2; exit 2 ;;
    esac
done
scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}
"$dir/src/texgen" run --out out/pictures
echo
echo "pictures of the other bundled scenes:"
for s in scenes/*.scene; do
    [ "$(basename "$s")" = teapot.scene ] && continue
    "$dir/src/texgen" run "$s" --quiet --no-isa-table --out out/pictures | grep -E '^  picture '
done
if [ "$demo" = 1 ]; then
    echo
    "$dir/src/texgen" demo
fi
if [ "$bench" = 1 ]; then
    echo
    if [ -x "$dir/bench/texgen_bench" ]; then
        scripts/bench.sh
    else
        echo "benchmark harness not built (Google Benchmark missing): skipped"
    fi
fi
