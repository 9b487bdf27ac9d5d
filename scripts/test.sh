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
# Every step prints a line as it starts and one with its result and time as it ends; each test
# prints its result as it finishes. The last line counts every part: the meson runs' tests, the
# sanitizer parts and their tests, the fuzz targets.
# Exit status 0 only if everything passed; 1 otherwise (the failing step's output is above).
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
for a in "$@"; do
    case "$a" in
    --quick) quick=1 ;;
    *) echo "test.sh: unknown argument '$a' (--quick)" >&2; exit 2 ;;
    esac
done
. scripts/progress.sh
start=$SECONDS
nsteps=10
[ "$(uname -m)" = x86_64 ] || nsteps=$((nsteps - 2))
[ "$quick" = 1 ] && nsteps=$((nsteps - 2))
step=0
t_step=0
# begin TEXT / end RESULT: the step's start and end lines, "[k/N]" and the elapsed time
begin() {
    step=$((step + 1))
    t_step=$SECONDS
    echo "== [$step/$nsteps] $1"
}
end() {
    echo "== [$step/$nsteps] $1 ($((SECONDS - t_step)) s; $((SECONDS - start)) s in all)"
}

meson_ok=0
meson_failed=0
meson_runs=0
why=not\ run
[ "$quick" = 1 ] && why="not run (--quick)"
san_line="sanitizers $why"
fuzz_line="fuzzing $why"
totals() {
    echo "meson: $meson_ok tests passed, $meson_failed failed in $meson_runs runs; $san_line; $fuzz_line"
}
# fail STEP: the failing step's verdict and the counts so far, then exit 1
fail() {
    end "$1 FAILED"
    echo "FAILED: $(totals)"
    exit 1
}

dir=${TEXGEN_BUILD_DIR:-build}
begin "build ($dir/, warnings as errors)"
scripts/build.sh || fail "build"
end "build done"

# run LABEL ARGS...: meson test with ARGS, each test's line as it finishes, Ok/Fail counted
run() {
    local label=$1 log rc=0 ok bad
    shift
    log=$(mktemp)
    meson test -C "$dir" --print-errorlogs "$@" 2>&1 | tee "$log" | tg_filter_tests "  $label" ||
        rc=$?
    ok=$(awk '/^Ok:/ {s += $2} END {print s + 0}' "$log")
    bad=$(awk '/^(Fail|Timeout|Unexpected Pass):/ {s += $NF} END {print s + 0}' "$log")
    meson_ok=$((meson_ok + ok))
    meson_failed=$((meson_failed + bad))
    meson_runs=$((meson_runs + 1))
    if [ "$rc" -ne 0 ] || [ "$bad" -ne 0 ]; then
        # meson's own report of the failures (the error logs and its summary), without the
        # result lines already shown
        grep -v -E '^ *[0-9]+/[0-9]+ .* (OK|SKIP) ' "$log" | tail -300
        rm -f "$log"
        fail "$label: $ok ok, $bad failed"
    fi
    rm -f "$log"
    end "$label: $ok ok, $bad failed"
}

begin "native ($(uname -m)): every suite"
run native

for cap in scalar sse2 avx2 avx512; do
    begin "TEXGEN_ISA=$cap: unit suites"
    TEXGEN_ISA=$cap run "TEXGEN_ISA=$cap" --suite unit --no-rebuild
done

if [ "$(uname -m)" = x86_64 ]; then
    for cpu in Nehalem Haswell; do
        begin "qemu-x86_64 -cpu $cpu: unit suites"
        run "qemu $cpu" --suite unit --no-rebuild --wrap="qemu-x86_64 -cpu $cpu" \
            --timeout-multiplier=10
    done
else
    echo "== qemu runs: skipped (not an x86_64 host)"
fi
if [ "$quick" = 0 ]; then
    begin "sanitizers (scripts/sanitize.sh: asan, tsan, valgrind)"
    san_rc=0
    # (a summary left by an earlier run must not be read as this one's)
    sum=${TEXGEN_SANITIZE_LOGS:-out/sanitize}/summary.txt
    rm -f "$sum"
    scripts/sanitize.sh || san_rc=$?
    if [ -f "$sum" ]; then
        san_line=$(awk '{n++; if ($2 == "ok") ok++; t += $3; f += $4}
            END {printf "sanitizers: %d of %d parts clean (%d tests passed, %d failed)", ok, n, t, f}' "$sum")
    else
        san_line="sanitizers: scripts/sanitize.sh stopped (status $san_rc) before any part ran"
    fi
    [ "$san_rc" -eq 0 ] || fail "$san_line"
    end "$san_line"

    secs=${FUZZ_SECONDS:-30}
    begin "fuzzing (scripts/fuzz.sh, $secs s per target)"
    flog=$(mktemp)
    fuzz_rc=0
    # fuzz.sh's standard error shown and kept (a pipeline, so the log is complete when it ends;
    # `wait` does not wait for a process substitution), its standard output as it is
    { FUZZ_SECONDS=$secs scripts/fuzz.sh 2>&1 1>&3 3>&- | tee "$flog" >&2; } 3>&1 || fuzz_rc=$?
    nok=$(grep -c '^fuzz: [a-z]* ok:' "$flog" || true)
    ntg=$(grep -c '^fuzz: [a-z]* for ' "$flog" || true)
    rm -f "$flog"
    fuzz_line="fuzzing: $nok of $ntg targets clean"
    [ "$fuzz_rc" -eq 0 ] || fail "$fuzz_line"
    end "$fuzz_line"
fi
echo "all test runs passed in $((SECONDS - start)) s: $(totals)"
