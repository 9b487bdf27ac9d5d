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

# tg_throttle LABEL [PATTERN]: print the lines of stdin that match the glob PATTERN (default:
# ninja's "[n/m] ..." lines) at most every 5 seconds, and the last one; after 15 s without a
# line (off a terminal ninja prints a step when it finishes, and one compile can take that
# long on a busy machine) a line saying it is still at work
tg_throttle() {
    local label=$1 pat=${2:-'[[]*/*[]]*'} line buf='' st last='' shown=-100 t0=$SECONDS
    while :; do
        st=''
        if IFS= read -r -t 15 line; then
            line=$buf$line
            buf=''
        else
            st=$?
            if [ "$st" -gt 128 ]; then
                buf=$buf$line
                printf '%s: still at work, %d s since the last step\n' "$label" $((SECONDS - t0))
                continue
            fi
            line=$buf$line
            [ -n "$line" ] || break
            buf=''
            st=eof
        fi
        t0=$SECONDS
        # shellcheck disable=SC2254 # the pattern is a glob
        case $line in
        $pat)
            last=$line
            if [ $((SECONDS - shown)) -ge 5 ]; then
                printf '%s: %s\n' "$label" "${line:0:100}"
                shown=$SECONDS
                last=''
            fi
            ;;
        esac
        [ "$st" = eof ] && break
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
    local label=$1 line buf='' st last='' t0=$SECONDS
    while :; do
        st=''
        if IFS= read -r -t 15 line; then
            line=$buf$line
            buf=''
        else
            st=$?
            if [ "$st" -gt 128 ]; then
                # nothing for 15 s: say so (a partial line is kept for the next read)
                buf=$buf$line
                printf '%s: still running, %d s since the last result%s\n' "$label" \
                    $((SECONDS - t0)) "${last:+ ($last)}"
                continue
            fi
            line=$buf$line
            [ -n "$line" ] || break
            buf=''
            st=eof
        fi
        case $line in
        *[0-9]/[0-9]*' '*OK* | *[0-9]/[0-9]*' '*FAIL* | *[0-9]/[0-9]*' '*SKIP* | \
            *[0-9]/[0-9]*' '*TIMEOUT* | *[0-9]/[0-9]*' '*ERROR*)
            printf '%s: %s\n' "$label" "$line"
            last=$(printf '%s' "$line" | awk '{print $1 " done"}')
            t0=$SECONDS
            ;;
        esac
        [ "$st" = eof ] && break
    done
    return 0
}
