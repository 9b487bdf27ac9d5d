#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang-14, ASan + UBSan): builds build-fuzz/ and runs every target in
# fuzz/ for a bounded time on a copy of its seed corpus (fuzz/corpus/<target>/ is never grown).
#
#   scripts/fuzz.sh                 every target FUZZ_SECONDS (default 30) seconds; CI
#   scripts/fuzz.sh --long SECONDS  a longer campaign: the same, then per target executions
#                                   (libFuzzer's final stats), corpus size and line / function
#                                   coverage of src/ (a -fprofile-instr-generate build in
#                                   build-fuzz-cov/ replaying the grown corpus), written to
#                                   out/fuzz/report.md
#   FUZZ_TARGETS="scene obj"        only these targets
#   FUZZ_JOBS=N                     parallel libFuzzer workers per target (default 1)
#   FUZZ_RUNS=N                     stop each target after N executions (libFuzzer -runs), or
#                                   at SECONDS, whichever comes first
#   FUZZ_REPORT=PATH                the --long report (default out/fuzz/report.md)
#
# Exit status: 0 when no target crashed; 1 after any crash, sanitizer report, leak or timeout,
# with the saved input's path printed ("crash: <target>: <path>"). Reproduce with
#   build-fuzz/fuzz/fuzz_<target> <path>
# and make it a regression test by copying the input into fuzz/regress/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

long=0
seconds=${FUZZ_SECONDS:-30}
if [ "${1:-}" = "--long" ]; then
    long=1
    seconds=${2:?usage: scripts/fuzz.sh --long SECONDS}
fi
case "$seconds" in '' | *[!0-9]*) echo "fuzz.sh: bad seconds '$seconds'" >&2; exit 2 ;; esac
targets=${FUZZ_TARGETS:-scene obj eval kernels}
jobs=${FUZZ_JOBS:-1}
runs=${FUZZ_RUNS:-}
case "$runs" in *[!0-9]*) echo "fuzz.sh: bad FUZZ_RUNS '$runs'" >&2; exit 2 ;; esac

"$root/scripts/bootstrap.sh"
. scripts/progress.sh

dir=build-fuzz
CC=clang-14 CXX=clang++-14 tg_meson_setup fuzz "$dir" --buildtype=release -Dwerror=true \
    -Dfuzz=true -Db_sanitize=address,undefined -Db_lundef=false -Dtests=false -Dbench=false
tg_ninja fuzz "$dir" >&2

work=$(mktemp -d "${TMPDIR:-/tmp}/texgen-fuzz.XXXXXX")
mkdir -p out/fuzz
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp}

failed=0
declare -A execs
for t in $targets; do
    exe=$dir/fuzz/fuzz_$t
    corpus=$work/corpus/$t
    arts=$work/artifacts/$t
    mkdir -p "$corpus" "$arts"
    cp -r fuzz/corpus/"$t"/. "$corpus"/
    [ -d fuzz/regress/"$t" ] && cp -r fuzz/regress/"$t"/. "$corpus"/
    extra=()
    # the eval reader reports every bad line on stderr: keep libFuzzer's and the sanitizers'
    # output (close_fd_mask keeps a duplicate of stderr for them), drop the target's
    [ "$t" = eval ] && extra+=(-close_fd_mask=2)
    log=$work/$t.log
    echo "fuzz: $t for ${seconds}s ..." >&2
    rc=0
    if [ "$jobs" -gt 1 ]; then
        extra+=(-jobs="$jobs" -workers="$jobs")
    fi
    [ -n "$runs" ] && extra+=(-runs="$runs")
    (cd "$work" && exec "$root/$exe" -max_total_time="$seconds" -print_final_stats=1 -timeout=25 \
        -rss_limit_mb=2048 -artifact_prefix="$arts/" "${extra[@]}" "$corpus") >"$log" 2>&1 &
    pid=$!
    # a line every 10 s (a minute in a --long campaign) while it runs: elapsed time and
    # executions so far (libFuzzer's latest "#N" line)
    t0=$SECONDS
    beat=10
    [ "$long" -eq 1 ] && beat=60
    while kill -0 "$pid" 2>/dev/null; do
        for ((i = 0; i < beat; i++)); do
            sleep 1
            kill -0 "$pid" 2>/dev/null || break 2
        done
        done_n=$(tail -c 4096 "$log" 2>/dev/null | grep -a -o '^#[0-9]*' | tail -1 | tr -d '#' || true)
        echo "fuzz: $t: $((SECONDS - t0)) of ${seconds} s, ${done_n:-0} executions" >&2
    done
    wait "$pid" || rc=$?
    [ "$jobs" -gt 1 ] && cat "$work"/fuzz-*.log >>"$log" 2>/dev/null && rm -f "$work"/fuzz-*.log
    n=$(grep -h 'stat::number_of_executed_units' "$log" | awk '{s += $2} END {print s + 0}')
    execs[$t]=$n
    # libFuzzer also saves an input that took over 10 s (slow-unit-*) without stopping: on a
    # shared machine a preemption does that (the scene campaign of 2026-12-22 saved two at 16
    # and 33 s under full load; both replay in 0.15 s). A hang is a timeout (-timeout=25), which
    # is a crash; a slow unit is kept and named, not a failure.
    crashes=$(find "$arts" -type f ! -name 'slow-unit-*' | sort)
    for u in $(find "$arts" -type f -name 'slow-unit-*' | sort); do
        keep=out/fuzz/$(basename "$u")-$t
        cp "$u" "$keep"
        echo "fuzz: $t: an input took over 10 s once (not a failure; time it again: $exe $keep)" >&2
    done
    if [ "$rc" -ne 0 ] || [ -n "$crashes" ]; then
        failed=1
        grep -h -E 'fuzz check failed|ERROR: (Address|Undefined|Leak)Sanitizer|runtime error|ERROR: libFuzzer|SUMMARY' \
            "$log" | head -20 >&2 || true
        for c in $crashes; do
            keep=out/fuzz/$(basename "$c")-$t
            cp "$c" "$keep"
            echo "crash: $t: $root/$keep (rerun: $exe $keep)" >&2
        done
        [ -z "$crashes" ] && echo "crash: $t: libFuzzer exited with $rc, log $log" >&2
        cp "$log" out/fuzz/"$t".log
    else
        echo "fuzz: $t ok: $n executions, corpus $(find "$corpus" -type f | wc -l) files" >&2
    fi
done

if [ "$long" -eq 1 ]; then
    # whatever meson's compiler checks run writes its profile here, not into the checkout
    export LLVM_PROFILE_FILE="$work/build-%p.profraw"
    cov=build-fuzz-cov
    if [ ! -f "$cov/build.ninja" ]; then
        CC=clang-14 CXX=clang++-14 meson setup "$cov" --buildtype=debugoptimized -Dfuzz=true \
            -Dtests=false -Dbench=false -Db_lundef=false \
            -Dc_args='-fprofile-instr-generate -fcoverage-mapping' \
            -Dcpp_args='-fprofile-instr-generate -fcoverage-mapping' \
            -Dc_link_args='-fprofile-instr-generate' -Dcpp_link_args='-fprofile-instr-generate' \
            >/dev/null
    fi
    # only the fuzz targets: the other programs of a -Dfuzz=true build without a sanitizer
    # runtime lack the coverage callbacks' symbols that libFuzzer provides
    tg_ninja fuzz-cov "$cov" $(for t in $targets; do echo "fuzz/fuzz_$t"; done) >&2
    report=${FUZZ_REPORT:-out/fuzz/report.md}
    {
        echo "# Fuzzing campaign"
        echo
        echo "$(date -u '+%Y-%m-%d %H:%M UTC'), ${seconds} s per target${runs:+ or $runs executions}, $jobs worker(s), $(nproc) CPUs;"
        echo "ASan + UBSan build (build-fuzz/), coverage from a separate"
        echo "\`-fprofile-instr-generate -fcoverage-mapping\` build (build-fuzz-cov/) replaying each"
        echo "target's final corpus; coverage is of src/ only (not libconfig, tinyobjloader, libpng)."
        echo
        echo "| target | result | executions | corpus files | corpus KiB | src/ lines covered | src/ functions covered | main file: lines |"
        echo "|---|---|---|---|---|---|---|---|"
    } >"$report"
    for t in $targets; do
        corpus=$work/corpus/$t
        prof=$work/cov-$t
        mkdir -p "$prof"
        extra=()
        [ "$t" = eval ] && extra+=(-close_fd_mask=2)
        LLVM_PROFILE_FILE="$prof/%p.profraw" "$cov/fuzz/fuzz_$t" -runs=0 "${extra[@]}" "$corpus" \
            >"$work/cov-$t.log" 2>&1 || true
        llvm-profdata-14 merge -sparse "$prof"/*.profraw -o "$prof/all.profdata"
        llvm-cov-14 report "$cov/fuzz/fuzz_$t" -instr-profile="$prof/all.profdata" \
            -ignore-filename-regex='(^|/)(fuzz|tests|include|usr)/' >"$work/cov-$t.txt" 2>/dev/null || true
        cp "$work/cov-$t.txt" out/fuzz/coverage-"$t".txt
        tot=$(grep '^TOTAL' "$work/cov-$t.txt" || true)
        # TOTAL regions missed cover% functions missed executed% lines missed cover% ...
        lines=$(echo "$tot" | awk '{printf "%s of %d lines", $10, $8}')
        funcs=$(echo "$tot" | awk '{printf "%s of %d functions", $7, $5}')
        case $t in
        scene) key=scenefile.c ;; obj) key=obj.cc ;; eval) key=evalparse.c ;;
        *) key=ref.c ;;
        esac
        keycov=$(awk -v k="$key" '$1 ~ k"$" {printf "%s %s", k, $10}' "$work/cov-$t.txt")
        [ "$t" = kernels ] && keycov="$keycov, $(awk '$1 ~ /api\.c$/ {printf "api.c %s", $10}' "$work/cov-$t.txt"), $(awk '$1 ~ /stages_body\.h$/ {printf "x86/stages_body.h %s", $10}' "$work/cov-$t.txt")"
        res=ok
        [ -d "$work/artifacts/$t" ] && [ -n "$(find "$work/artifacts/$t" -type f ! -name 'slow-unit-*')" ] && res=CRASH
        echo "| $t | $res | ${execs[$t]} | $(find "$corpus" -type f | wc -l) | $(du -sk "$corpus" | cut -f1) | $lines | $funcs | $keycov |" >>"$report"
    done
    {
        echo
        echo "Per-file coverage: out/fuzz/coverage-<target>.txt (llvm-cov-14 report, src/ only)."
    } >>"$report"
    echo "fuzz: report in $report" >&2
    cat "$report"
fi

rm -rf "$work"
exit "$failed"
