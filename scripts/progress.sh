# Progress output shared by the scripts (sourced, not run): a build or a test run never stays
# silent for long, and a failure shows its own output.
#
#   tg_ninja LABEL DIR [TARGETS...]   build DIR with ninja; on a terminal ninja's own status
#                                     line, otherwise one line "LABEL: [n/m] what" at most every
#                                     5 s and the last one; the whole output is kept in
#                                     DIR/build.log and its tail printed when the build fails
#   tg_meson_setup LABEL DIR ARGS...  `meson setup DIR ARGS...` once (when DIR has no build.ninja),
#                                     with one line saying so; its output in DIR/../setup log
#   tg_filter_tests LABEL             stdin: meson test output; prints each test's result line
#                                     ("LABEL:  3/44 unit / api  OK  0.52s") and, after 15 s
#                                     without one, a line saying the tests are still running

# tg_read_line: read the next line of stdin into tg_line, waiting at most 15 s. Status 0: a
# line; 1: the end of the input (tg_line holds an unterminated last line, or is empty); 2: 15 s
# without a whole line (what arrived of one is kept for the next call). For the loops below,
# which run in their own pipeline subshells.
tg_pending=''
tg_read_line() {
    local part='' st=0
    IFS= read -r -t 15 part || st=$?
    if [ "$st" -gt 128 ]; then
        tg_pending=$tg_pending$part
        return 2
    fi
    tg_line=$tg_pending$part
    tg_pending=''
    [ "$st" -eq 0 ] || return 1
}

# tg_throttle LABEL [PATTERN]: print the lines of stdin that match the glob PATTERN (default:
# ninja's "[n/m] ..." lines) at most every 5 seconds, and the last one; after 15 s without a
# line (off a terminal ninja prints a step when it finishes, and one compile can take that
# long on a busy machine) a line saying it is still at work
tg_throttle() {
    local label=$1 pat=${2:-'[[]*/*[]]*'} rs last='' shown=-100 t0=$SECONDS
    while :; do
        rs=0
        tg_read_line || rs=$?
        if [ "$rs" -eq 2 ]; then
            printf '%s: still at work, %d s since the last step\n' "$label" $((SECONDS - t0))
            continue
        fi
        [ "$rs" -eq 1 ] && [ -z "$tg_line" ] && break
        t0=$SECONDS
        # shellcheck disable=SC2254 # the pattern is a glob
        case $tg_line in
        $pat)
            last=$tg_line
            if [ $((SECONDS - shown)) -ge 5 ]; then
                printf '%s: %s\n' "$label" "${tg_line:0:100}"
                shown=$SECONDS
                last=''
            fi
            ;;
        esac
        [ "$rs" -eq 1 ] && break
    done
    [ -n "$last" ] && printf '%s: %s\n' "$label" "${last:0:100}"
    return 0
}

tg_ninja() {
    local label=$1 dir=$2 rc=0
    shift 2
    if [ -t 1 ]; then
        ninja -C "$dir" "$@" || rc=$?
    else
        # (with pipefail, ninja's status; the || keeps a caller's set -e from exiting here)
        ninja -C "$dir" "$@" 2>&1 | tee "$dir/build.log" | tg_throttle "$label" || rc=$?
        if [ "$rc" -ne 0 ]; then
            echo "$label: the build failed; the end of $dir/build.log:" >&2
            grep -v '^\[[0-9]*/[0-9]*\]' "$dir/build.log" | tail -40 >&2
        fi
    fi
    return "$rc"
}

tg_meson_setup() {
    local label=$1 dir=$2 rc=0
    shift 2
    [ -f "$dir/build.ninja" ] && return 0
    echo "$label: configuring $dir (meson setup $*)"
    mkdir -p "$dir"
    # meson's checks, a line at most every 5 s (a sanitizer build's checks take a minute)
    meson setup "$dir" "$@" 2>&1 | tee "$dir.setup.log" | tg_throttle "$label" '?*' || rc=$?
    if [ "$rc" -ne 0 ]; then
        echo "$label: meson setup failed; the end of $dir.setup.log:" >&2
        tail -30 "$dir.setup.log" >&2
        return "$rc"
    fi
    # what was found and what was left out, in meson's own words
    grep -E '^(Message|WARNING):' "$dir.setup.log" | sed "s/^/$label: /" || true
    rm -f "$dir.setup.log"
}

tg_filter_tests() {
    local label=$1 rs last='' t0=$SECONDS
    while :; do
        rs=0
        tg_read_line || rs=$?
        if [ "$rs" -eq 2 ]; then
            printf '%s: still running, %d s since the last result%s\n' "$label" \
                $((SECONDS - t0)) "${last:+ ($last)}"
            continue
        fi
        [ "$rs" -eq 1 ] && [ -z "$tg_line" ] && break
        case $tg_line in
        *[0-9]/[0-9]*' '*OK* | *[0-9]/[0-9]*' '*FAIL* | *[0-9]/[0-9]*' '*SKIP* | \
            *[0-9]/[0-9]*' '*TIMEOUT* | *[0-9]/[0-9]*' '*ERROR*)
            printf '%s: %s\n' "$label" "$tg_line"
            last=$(printf '%s' "$tg_line" | awk '{print $1 " done"}')
            t0=$SECONDS
            ;;
        esac
        [ "$rs" -eq 1 ] && break
    done
    return 0
}
