#!/usr/bin/env bash
# Simulated branch mispredictions of the SDK kernels, next to the expected count, per z-sign
# pattern. This machine has no hardware counters, so the counts come from cachegrind's branch
# simulator (valgrind --tool=cachegrind --branch-sim=yes: 16k 2-bit counters indexed by branch
# address and recent global history, a predictor "of around 2004"); on a machine with counters,
# `perf stat -e branch-misses` around bench/branch_driver gives the real ones.
#
#   scripts/branch_sim.sh [--isa avx2|sse2|scalar] [-n N] [-p PASSES] [PATTERN...]
#
# Each (pattern, kernel) is one valgrind run of bench/branch_driver; its mispredicts are those
# cachegrind attributes to the kernel's functions (fused_sdk*, sdk_vec*). Expected = the best
# any predictor can do on a fresh pattern (random: the minority count; meshes: sign changes
# along the draw order, which a history-based predictor can beat on regular meshes).
# Valgrind 3.19 has no AVX-512, so the SIMD kernels run capped (TEXGEN_ISA, default avx2).
set -euo pipefail
cd "$(dirname "$0")/.."
isa=avx2
n=8192
passes=4
pats=()
while [ $# -gt 0 ]; do
    case "$1" in
    --isa) isa=$2; shift 2 ;;
    -n) n=$2; shift 2 ;;
    -p) passes=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) pats+=("$1"); shift ;;
    esac
done
[ ${#pats[@]} -gt 0 ] || pats=(front back sorted rand50 rand10 rand1 torus-e0 torus-e45 torus-e90
                              lathe-e0 lathe-e45 lathe-e90)
dir=${TEXGEN_BUILD_DIR:-build}
drv="$dir/bench/branch_driver"
[ -x "$drv" ] || scripts/build.sh
if ! command -v valgrind >/dev/null || ! command -v cg_annotate >/dev/null; then
    echo "branch_sim: valgrind (with cg_annotate) is missing; scripts/bootstrap.sh installs it" >&2
    exit 1
fi

# The legacy z-check must be a real branch for the comparison to mean anything.
if command -v objdump >/dev/null; then
    insn=$(objdump -d --no-show-raw-insn "$dir/src/libtexgen.a" 2>/dev/null |
        awk '/<fused_sdk_legacy>:/{f=1} f&&/^$/{exit} f' |
        grep -m1 -A1 -E 'v?u?comiss' | sed -E 's/^ *[0-9a-f]+:\s*//; s/\s+/ /g' | paste -sd';' || true)
    if echo "$insn" | grep -qE ';j[a-z]+ '; then
        echo "legacy z-check in fused_sdk_legacy: $insn (a conditional branch)"
    else
        echo "WARNING: legacy z-check in fused_sdk_legacy is not a compare + conditional jump: '$insn'" >&2
    fi
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
kernels=(legacy-scalar sdk-scalar sdk-simd legacy-simd)
printf '%-10s %9s %10s' pattern z-checks expected
for k in "${kernels[@]}"; do printf ' %14s' "$k"; done
printf '   (TEXGEN_ISA=%s, n=%s, %s passes; simulated mispredicts per kernel)\n' "$isa" "$n" "$passes"
for p in "${pats[@]}"; do
    line=""
    exp="" checks=""
    for k in "${kernels[@]}"; do
        out="$tmp/cg.$p.$k"
        res=$(TEXGEN_ISA=$isa valgrind --tool=cachegrind --cache-sim=no --branch-sim=yes \
            --cachegrind-out-file="$out" "$drv" -n "$n" -p "$passes" -k "$k" "$p" 2>/dev/null)
        # pattern kernel isa n passes branches expected skipped
        checks=$(echo "$res" | awk '{print $6}')
        exp=$(echo "$res" | awk '{print $7}')
        bcm=$(cg_annotate --show=Bc,Bcm "$out" 2>/dev/null |
            awk '/:(fused_sdk|sdk_vec)/ { gsub(/\([^)]*\)/, ""); gsub(/,/, ""); s += $2 }
                 END { print s + 0 }')
        line+=$(printf ' %14s' "$bcm")
    done
    printf '%-10s %9s %10s%s\n' "$p" "$checks" "$exp" "$line"
done
