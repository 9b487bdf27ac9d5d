#!/usr/bin/env bash
# Sanitizer and memcheck runs (README "Errors" and "Concurrency"; CI runs this beside
# scripts/test.sh):
#   1. asan:     the whole project built with AddressSanitizer + UndefinedBehaviorSanitizer
#                (-fno-sanitize-recover=all: any report fails) in build-asan/, and the whole
#                test suite run there (unit, scene, fuzz-corpus replays, symbols, CLI checks),
#                leak detection on; then again under TEXGEN_ISA=scalar;
#   2. tsan:     the project built with clang's ThreadSanitizer in build-tsan/, and the
#                concurrency test (tests/test_threads.c) run there;
#   3. valgrind: memcheck over the unit suites of the normal build (build/) under
#                TEXGEN_ISA=scalar (valgrind cannot run AVX-512 and hides it, so the tests that
#                force an ISA run scalar, sse2 and avx2), and over `texgen run --frames 3` of the
#                default scene and `texgen eval` on a small input.
# Prints a line as each part starts, its build's progress, each test's result as it finishes,
# one summary line per part, and the counts in $TEXGEN_SANITIZE_LOGS/summary.txt (one line per
# part: PART ok|FAIL TESTS_OK TESTS_FAILED) for scripts/test.sh; exits 1 if any part reported
# anything. About 4 minutes on two cores after the first builds (10 with them).
#   scripts/sanitize.sh [asan|tsan|valgrind]...   (default: all three)
set -uo pipefail
cd "$(dirname "$0")/.."
"$PWD/scripts/bootstrap.sh" || exit 1
. scripts/progress.sh

parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(asan tsan valgrind)
for p in "${parts[@]}"; do
    case $p in
    asan | tsan | valgrind) ;;
    *)
        echo "usage: $0 [asan|tsan|valgrind]..." >&2
        exit 2
        ;;
    esac
done

logdir=${TEXGEN_SANITIZE_LOGS:-out/sanitize}
mkdir -p "$logdir"
summary=()
failed=0
: >"$logdir/summary.txt"
ncpu=$(nproc 2>/dev/null || echo 2)

# report PART STATUS SECONDS TEXT: one summary line, remembered for the end
report() {
    local line
    if [ "$2" -eq 0 ]; then
        line=$(printf '%-9s ok    %4ss  %s' "$1" "$3" "$4")
    else
        line=$(printf '%-9s FAIL  %4ss  %s (log: %s)' "$1" "$3" "$4" "$logdir/$1.log")
        failed=1
    fi
    summary+=("$line")
    echo "== $line"
    printf '%s %s %s\n' "$1" "$([ "$2" -eq 0 ] && echo ok || echo FAIL)" \
        "$(awk '/^Ok:/ {ok += $2} /^(Fail|Timeout|Unexpected Pass):/ {bad += $NF}
                END {printf "%d %d", ok, bad}' "$logdir/$1.log")" >>"$logdir/summary.txt"
}

# mtest PART ARGS...: meson test ARGS, its whole output into the part's log, each test's
# result line on stdout as it finishes; returns meson's status
mtest() {
    local part=$1
    shift
    meson test "$@" 2>&1 | tee -a "$logdir/$part.log" | tg_filter_tests "  $part"
    return "${PIPESTATUS[0]}"
}

# counts LOG: "N tests ok, M failed" from meson test logs
counts() {
    awk '/^Ok:/ {ok += $2} /^(Fail|Timeout|Unexpected Pass):/ {bad += $NF}
         END {printf "%d tests ok, %d failed", ok, bad}' "$1"
}

# Sanitizer reports abort (abort_on_error, halt_on_error), so a report fails its test.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
# tests/test_cli.sh: no qemu-user runs (a sanitizer's shadow memory does not work there) and
# no address-space limits (the shadow reservation exceeds any ulimit -v)
export TEXGEN_CLI_SANITIZER=1

# setup PART DIR ARGS...: configure DIR once (reconfigure if the options differ is left to meson)
setup() {
    local part=$1 dir=$2
    shift 2
    tg_meson_setup "  $part" "$dir" --buildtype=debugoptimized -Dwerror=true -Dbench=false "$@"
}

for part in "${parts[@]}"; do
    log=$logdir/$part.log
    : >"$log"
    t0=$(date +%s)
    echo "== $part: starting"
    case $part in
    asan)
        rc=0
        {
            setup asan build-asan -Db_sanitize=address,undefined -Db_lundef=false \
                -Dc_args=-fno-sanitize-recover=all -Dcpp_args=-fno-sanitize-recover=all &&
                tg_ninja "  asan" build-asan
        } 2>&1 | tee -a "$log" || rc=$?
        if [ "$rc" -ne 0 ]; then
            report asan "$rc" $(($(date +%s) - t0)) "build failed"
            continue
        fi
        # native, then capped to scalar
        mtest asan -C build-asan --no-rebuild --print-errorlogs --timeout-multiplier=4 \
            --num-processes "$ncpu" || rc=1
        echo "  asan: again under TEXGEN_ISA=scalar"
        TEXGEN_ISA=scalar mtest asan -C build-asan --no-rebuild --print-errorlogs \
            --timeout-multiplier=4 --num-processes "$ncpu" || rc=1
        report asan "$rc" $(($(date +%s) - t0)) \
            "ASan+UBSan, whole suite native and TEXGEN_ISA=scalar: $(counts "$log")"
        ;;
    tsan)
        rc=0
        {
            CC=clang-14 CXX=clang++-14 setup tsan build-tsan -Db_sanitize=thread -Db_lundef=false &&
                tg_ninja "  tsan" build-tsan
        } 2>&1 | tee -a "$log" || rc=$?
        if [ "$rc" -ne 0 ]; then
            report tsan "$rc" $(($(date +%s) - t0)) "build failed"
            continue
        fi
        mtest tsan -C build-tsan --no-rebuild --print-errorlogs --timeout-multiplier=4 \
            threads || rc=1
        # a report that did not abort (it always should) still fails the part
        if grep -q "WARNING: ThreadSanitizer" "$log" build-tsan/meson-logs/testlog.txt; then
            rc=1
        fi
        report tsan "$rc" $(($(date +%s) - t0)) \
            "ThreadSanitizer (clang 14), tests/test_threads.c: $(counts "$log")"
        ;;
    valgrind)
        rc=0
        scripts/build.sh >>"$log" 2>&1 || rc=$?
        if [ "$rc" -ne 0 ]; then
            report valgrind "$rc" $(($(date +%s) - t0)) "build failed"
            continue
        fi
        vg="valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect --track-fds=no"
        TEXGEN_ISA=scalar mtest valgrind -C build --no-rebuild --suite unit --print-errorlogs \
            --wrap="$vg" --timeout-multiplier=20 --num-processes "$ncpu" || rc=1
        tool_ok=0
        tmp=$(mktemp -d)
        printf '0 0 -1 0 0 1\n1 2 3 0.6 0 0.8\n# comment\n-1 0.5 4 0 1 0\n' >"$tmp/in.txt"
        # shellcheck disable=SC2086 # $vg is a command line
        for args in "run --frames 3 --out $tmp/pics --quiet" \
            "eval --tci spheremap --input $tmp/in.txt" \
            "eval --api gl --texgen sphere --input $tmp/in.txt --output $tmp/out.txt" \
            "eval --tci reflection --ttff count3 --projected --input $tmp/in.txt"; do
            st=0
            echo "== valgrind texgen $args" >>"$log"
            echo "  valgrind: texgen $args"
            TEXGEN_ISA=scalar $vg build/src/texgen $args >>"$log" 2>&1 || st=$?
            if [ "$st" -ne 0 ]; then
                echo "FAIL: valgrind texgen $args: exit status $st" >>"$log"
                rc=1
            else
                tool_ok=$((tool_ok + 1))
            fi
        done
        # and an input error: exit status 2 from the tool, no valgrind error (99)
        st=0
        printf '0 0 0 0 0 1\nnot a vertex\n' |
            TEXGEN_ISA=scalar $vg build/src/texgen eval >>"$log" 2>&1 || st=$?
        if [ "$st" -ne 2 ]; then
            echo "FAIL: valgrind texgen eval (bad input): exit status $st, want 2" >>"$log"
            rc=1
        else
            tool_ok=$((tool_ok + 1))
        fi
        rm -rf "$tmp"
        report valgrind "$rc" $(($(date +%s) - t0)) \
            "memcheck, unit suites (TEXGEN_ISA=scalar): $(counts "$log"); texgen: $tool_ok of 5 runs clean"
        ;;
    esac
done

echo
echo "sanitize.sh summary:"
printf '  %s\n' "${summary[@]}"
exit "$failed"
