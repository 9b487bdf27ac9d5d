#!/usr/bin/env bash
# The README's test command: install what is missing, build with warnings as errors, and run
# every test:
#   1. the whole suite natively (every ISA the CPU has, checked against the scalar reference);
#   2. the unit suites again under each TEXGEN_ISA cap (scalar, sse2, avx2, avx512);
#   3. the unit suites under qemu-user CPU models without AVX (Nehalem) and without AVX-512
#      (Haswell), so the fallback paths are proven to be chosen and no instruction the CPU
#      lacks is ever executed;
#   4. scripts/sanitize.sh: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer,
#      the threads test under ThreadSanitizer, valgrind memcheck on the scalar path;
#   5. scripts/fuzz.sh: every libFuzzer target for FUZZ_SECONDS (default 30) from its corpus.
# --quick stops after step 3 (a few minutes instead of about a quarter of an hour).
# Exit status 0 only if everything passed.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
for a in "$@"; do
    case "$a" in
    --quick) quick=1 ;;
    *) echo "test.sh: unknown argument '$a' (--quick)" >&2; exit 2 ;;
    esac
done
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
if [ "$quick" = 0 ]; then
    echo "== sanitizers (scripts/sanitize.sh)"
    if ! scripts/sanitize.sh; then
        echo "$passed passed, $failed failed; sanitizers FAILED"
        exit 1
    fi
    echo "== fuzzing (scripts/fuzz.sh, ${FUZZ_SECONDS:-30} s per target)"
    if ! FUZZ_SECONDS=${FUZZ_SECONDS:-30} scripts/fuzz.sh; then
        echo "$passed passed, $failed failed; fuzzing FAILED"
        exit 1
    fi
fi
echo "all test runs passed"
echo "$passed passed, $failed failed"
