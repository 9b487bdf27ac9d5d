#!/usr/bin/env bash
# The README's test command: install what is missing, build with warnings as errors, and run
# every test:
#   1. the whole suite natively (every ISA the CPU has, checked against the scalar reference);
#   2. the unit suites again under each TEXGEN_ISA cap (scalar, sse2, avx2, avx512);
#   3. the unit suites under qemu-user CPU models without AVX (Nehalem) and without AVX-512
#      (Haswell), so the fallback paths are proven to be chosen and no instruction the CPU
#      lacks is ever executed.
# Exit status 0 only if everything passed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}

passed=0
failed=0
# Run meson test with the given arguments, echo its output, and add up its Ok/Fail counts.
run() {
    local log rc=0
    log=$(mktemp)
    meson test -C "$dir" --print-errorlogs "$@" 2>&1 | tee "$log" || rc=$?
    passed=$((passed + $(awk '/^Ok:/ {s += $2} END {print s + 0}' "$log")))
    failed=$((failed + $(awk '/^(Fail|Timeout|Unexpected Pass):/ {s += $NF} END {print s + 0}' "$log")))
    rm -f "$log"
    if [ "$rc" -ne 0 ]; then
        echo "$passed passed, $failed failed"
        exit "$rc"
    fi
}

echo "== native ($(uname -m))"
run

for cap in scalar sse2 avx2 avx512; do
    echo "== TEXGEN_ISA=$cap"
    TEXGEN_ISA=$cap run --suite unit --no-rebuild
done

if [ "$(uname -m)" = x86_64 ]; then
    for cpu in Nehalem Haswell; do
        echo "== qemu-x86_64 -cpu $cpu"
        run --suite unit --no-rebuild --wrap="qemu-x86_64 -cpu $cpu" --timeout-multiplier=10
    done
else
    echo "== qemu runs: skipped (not an x86_64 host)"
fi
echo "all test runs passed"
echo "$passed passed, $failed failed"
