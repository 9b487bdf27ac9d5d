#!/bin/sh
# test_install.sh - the installed texgen stands alone: `meson install` into a temporary DESTDIR,
# the installed tree moved to another temporary directory (a relocated prefix), the source and
# build trees made unreachable (a private mount namespace with an empty tmpfs over them, where
# this machine allows one), and from a directory outside them the installed tool must find its
# default scene and run it, run every installed scene, render its man page, and hold no path of
# the source or build tree; and the drop-in examples (examples/*.c) must build against the
# installed header and library alone (-I PREFIX/INCLUDEDIR -L PREFIX/LIBDIR -ltexgen, and the
# static library where one is installed) and pass their self-checks.
#
# usage: test_install.sh MESON BUILD_DIR SOURCE_DIR
# Every check runs; each failure is listed and the exit status is 1 if there was any.
set -eu

if [ "${1:-}" = --inside ]; then
    inside=1
    shift
else
    inside=0
fi
if [ "$#" -ne 3 ]; then
    echo "usage: $0 MESON BUILD_DIR SOURCE_DIR" >&2
    exit 2
fi
MESON=$1
BUILD=$(cd "$2" && pwd -P)
SRC=$(cd "$3" && pwd -P)

fails=0
checks=0
fail() {
    echo "FAIL: $*" >&2
    fails=$((fails + 1))
}

# ---------------------------------------------------------------------------------------------
# Outside the namespace: install, relocate, then run the checks (this same script, copied out of
# the source tree, with --inside) where the source and build trees cannot be reached.
if [ "$inside" = 0 ]; then
    tmp=$(mktemp -d)
    tmp=$(cd "$tmp" && pwd -P)
    trap 'rm -rf "$tmp"' EXIT INT TERM
    case $tmp/ in
    "$SRC"/* | "$BUILD"/*)
        echo "test_install: the temporary directory $tmp is inside the source or build tree" >&2
        exit 1
        ;;
    esac
    # The build's options: where the files must land under DESTDIR.
    "$MESON" introspect --buildoptions "$BUILD" >"$tmp/options.json"
    eval "$(python3 -c '
import json, sys, shlex
d = {o["name"]: o["value"] for o in json.load(open(sys.argv[1]))}
for k in ("prefix", "bindir", "datadir", "mandir", "libdir", "includedir", "b_sanitize"):
    print("opt_%s=%s" % (k, shlex.quote(str(d[k]))))
' "$tmp/options.json")"
    # shellcheck disable=SC2154 # set by the eval above
    case $opt_bindir$opt_datadir$opt_mandir$opt_libdir$opt_includedir in
    /*) echo "SKIP test_install: bindir, datadir, mandir, libdir or includedir is absolute; this test needs them relative to the prefix"
        exit 77 ;;
    esac
    # The C compiler the library was built with (its command in compile_commands.json, up to its
    # first option), for the examples; the build's sanitizers too, which an instrumented library
    # needs in the program that loads it.
    ti_cc=$(python3 -c '
import json, shlex, sys
try:
    cmds = json.load(open(sys.argv[1]))
except OSError:
    cmds = []
for e in cmds:
    if e["file"].endswith(".c"):
        argv = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        cc = []
        for a in argv:
            if a.startswith("-"):
                break
            cc.append(a)
        print(" ".join(cc))
        break
' "$BUILD/compile_commands.json")
    [ -n "$ti_cc" ] || ti_cc=${CC:-cc}
    ti_cflags=""
    # shellcheck disable=SC2154 # set by the eval above
    [ "$opt_b_sanitize" = none ] || ti_cflags="-fsanitize=$opt_b_sanitize"
    # The examples, copied out of the source tree before it is hidden.
    mkdir "$tmp/examples"
    for f in "$SRC"/examples/*.c; do
        if [ -f "$f" ]; then cp "$f" "$tmp/examples/"; fi
    done
    st=0
    DESTDIR= "$MESON" install -C "$BUILD" --no-rebuild --quiet --destdir "$tmp/stage" \
        >"$tmp/install.log" 2>&1 || st=$?
    if [ "$st" -ne 0 ]; then
        echo "FAIL: meson install --destdir: status $st" >&2
        cat "$tmp/install.log" >&2
        exit 1
    fi
    staged=$tmp/stage$opt_prefix
    [ -x "$staged/$opt_bindir/texgen" ] || { echo "FAIL: no $opt_prefix/$opt_bindir/texgen staged" >&2; exit 1; }
    # A relocated prefix: the staged tree copied to a fresh directory of another name.
    mkdir "$tmp/elsewhere"
    cp -a "$staged" "$tmp/elsewhere/prefix"
    cp "$0" "$tmp/test_install.sh"
    prefix=$tmp/elsewhere/prefix
    export TI_PREFIX="$prefix" TI_BINDIR="$opt_bindir" TI_DATADIR="$opt_datadir" \
        TI_MANDIR="$opt_mandir" TI_CONFIGURED="$opt_prefix/$opt_datadir/texgen" TI_TMP="$tmp" \
        TI_LIBDIR="$opt_libdir" TI_INCLUDEDIR="$opt_includedir" TI_CC="$ti_cc" TI_CFLAGS="$ti_cflags"
    # The checks, in a mount namespace with the source and build trees hidden where possible.
    hide=""
    if unshare -m true 2>/dev/null; then
        hide="unshare -m"
    elif unshare -r -m true 2>/dev/null; then
        hide="unshare -r -m"
    fi
    st=0
    if [ -n "$hide" ]; then
        (cd "$tmp/elsewhere" && $hide sh "$tmp/test_install.sh" --inside "$MESON" "$BUILD" "$SRC") || st=$?
    else
        echo "SKIP hiding the source tree: no mount namespace here (unshare -m and unshare -r -m" \
            "refused); the checks run from $tmp/elsewhere with the source tree still reachable"
        (cd "$tmp/elsewhere" && TI_NOHIDE=1 sh "$tmp/test_install.sh" --inside "$MESON" "$BUILD" "$SRC") || st=$?
    fi
    exit "$st"
fi

# ---------------------------------------------------------------------------------------------
# Inside: hide the trees, then check the installed tool.
prefix=$TI_PREFIX
tmp=$TI_TMP
T=$prefix/$TI_BINDIR/texgen
data=$prefix/$TI_DATADIR/texgen
docdir=$prefix/$TI_DATADIR/doc/texgen
unset TEXGEN_DATA_DIR TEXGEN_ISA

if [ -z "${TI_NOHIDE:-}" ]; then
    # hide: mount an empty tmpfs over DIR (this namespace only)
    hide() {
        mount -t tmpfs -o size=1m,mode=0755 texgen-hidden "$1" || {
            echo "FAIL: cannot mount a tmpfs over $1" >&2
            exit 1
        }
    }
    hide "$SRC"
    case $BUILD/ in
    "$SRC"/*) ;; # hidden with the source tree
    *) hide "$BUILD" ;;
    esac
    checks=$((checks + 1))
    [ -z "$(ls -A "$SRC")" ] || fail "the source tree $SRC is still visible"
    [ ! -e "$BUILD/src/texgen" ] || fail "the build tree's $BUILD/src/texgen is still reachable"
    echo "test_install: source tree $SRC and build tree $BUILD hidden (private tmpfs)"
fi
cd "$tmp/elsewhere"

# The installed layout.
checks=$((checks + 1))
for f in "$data/scenes/teapot.scene" "$docdir/README.md" "$docdir/scene-format.md" \
    "$docdir/json.md" "$prefix/$TI_MANDIR/man1/texgen.1"; do
    [ -f "$f" ] || fail "not installed: $f"
done
checks=$((checks + 1))
! find "$prefix" -name 'texgen-uninstalled*' | grep -q . ||
    fail "the build tree's texgen-uninstalled was installed: $(find "$prefix" -name 'texgen-uninstalled*')"
# No path of the source or build tree in the installed binary (nor in the installed tree's
# other binaries). The debug information of a -g build (the sanitizer builds) names the build
# directory for debuggers (DW_AT_comp_dir), which the program never reads: the check is of a
# copy without it.
checks=$((checks + 1))
for b in "$T" $(find "$prefix" -type f -name 'lib*.so*'); do
    objcopy --strip-debug "$b" "$tmp/nodebug" || fail "objcopy --strip-debug $b failed"
    if grep -a -q -F -e "$SRC" -e "$BUILD" "$tmp/nodebug"; then
        fail "$b holds a source or build path: $(grep -a -o -F -e "$SRC" -e "$BUILD" "$tmp/nodebug" | sort -u | tr '\n' ' ')"
    fi
done

# texgen plan without a scene: the installed (relocated) default scene.
checks=$((checks + 1))
st=0
"$T" plan >"$tmp/plan.out" 2>"$tmp/plan.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "installed texgen plan: status $st: $(cat "$tmp/plan.err")"
elif ! head -n 1 "$tmp/plan.out" | grep -q -F "scene teapot ($data/scenes/teapot.scene): 2 objects, 60 frames"; then
    fail "installed texgen plan: first line '$(head -n 1 "$tmp/plan.out")', want the installed teapot scene"
elif ! grep -q "stages: LEGACY-sdk-spheremap-zcheck store" "$tmp/plan.out"; then
    fail "installed texgen plan: no legacy loop plan"
fi

# texgen run without a scene: quick, into a folder here; the JSON says which scene it ran.
checks=$((checks + 1))
st=0
"$T" run --frames 2 --no-isa-table --quiet --out "$tmp/elsewhere/pics" >"$tmp/run.out" 2>"$tmp/run.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "installed texgen run: status $st: $(cat "$tmp/run.err")"
elif ! grep -q "^2 objects, 2 of 60 frames$" "$tmp/run.out" || ! grep -q "^  teapot_sdk  *2082 " "$tmp/run.out"; then
    fail "installed texgen run: unexpected output: $(head -n 3 "$tmp/run.out" | tr '\n' '|')"
fi
checks=$((checks + 1))
st=0
"$T" run --json --frames 2 --no-isa-table --no-pictures >"$tmp/run.json" 2>"$tmp/run.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "installed texgen run --json: status $st: $(cat "$tmp/run.err")"
else
    python3 - "$tmp/run.json" "$data/scenes/teapot.scene" <<'PY' || fail "installed texgen run --json: wrong document"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["scene"]["path"] == sys.argv[2], d["scene"]["path"]
assert d["frames_run"] == 2 and [o["runs"] for o in d["objects"]] == [2, 2], d["objects"]
PY
fi
# info names the data directory and how it was found.
checks=$((checks + 1))
"$T" info --json >"$tmp/info.json" 2>"$tmp/info.err" || fail "installed texgen info --json: $(cat "$tmp/info.err")"
python3 - "$tmp/info.json" "$data" <<'PY' || fail "installed texgen info --json: wrong data_dir"
import json, os, sys
d = json.load(open(sys.argv[1]))["data_dir"]
assert os.path.realpath(d["path"]) == os.path.realpath(sys.argv[2]), d
assert d["found_as"] == "installed, found relative to the executable", d
PY

# Every installed scene runs from the installed tree (the files it includes or reads are there).
for s in "$data"/scenes/*.scene; do
    checks=$((checks + 1))
    st=0
    "$T" run "$s" --frames 1 --no-pictures --no-isa-table --quiet >/dev/null 2>"$tmp/s.err" || st=$?
    [ "$st" -eq 0 ] || fail "installed scene $(basename "$s"): status $st: $(cat "$tmp/s.err")"
done

# TEXGEN_DATA_DIR: that directory and no other; a missing scene there is the loader's message.
mkdir -p "$tmp/mydata/scenes"
sed 's/^name = "teapot";/name = "mine";/' "$data/scenes/teapot.scene" >"$tmp/mydata/scenes/teapot.scene"
checks=$((checks + 1))
TEXGEN_DATA_DIR=$tmp/mydata "$T" plan 2>&1 | head -n 1 | grep -q -F "scene mine ($tmp/mydata/scenes/teapot.scene)" ||
    fail "TEXGEN_DATA_DIR=$tmp/mydata: plan did not take its scene"
checks=$((checks + 1))
st=0
TEXGEN_DATA_DIR=$tmp/nothing "$T" plan >"$tmp/x.out" 2>"$tmp/x.err" || st=$?
[ "$st" -eq 2 ] && [ ! -s "$tmp/x.out" ] &&
    grep -q -F -x "texgen plan: $tmp/nothing/scenes/teapot.scene:0: cannot read scene file: No such file or directory" "$tmp/x.err" ||
    fail "TEXGEN_DATA_DIR without the scene: status $st, stderr '$(cat "$tmp/x.err")'"

# The executable alone (no data beside it, and none where it was configured): status 1, one
# line naming where it looked.
mkdir "$tmp/alone"
cp "$T" "$tmp/alone/texgen"
if [ ! -e "$TI_CONFIGURED/scenes/teapot.scene" ]; then
    checks=$((checks + 1))
    st=0
    "$tmp/alone/texgen" run --frames 1 --no-pictures >"$tmp/x.out" 2>"$tmp/x.err" || st=$?
    if [ "$st" -ne 1 ] || [ -s "$tmp/x.out" ] || [ "$(wc -l <"$tmp/x.err")" -ne 1 ] ||
        ! grep -q -F "texgen run: no default scene: scenes/teapot.scene is in none of the data directories searched (" "$tmp/x.err" ||
        ! grep -q -F "$TI_CONFIGURED (as configured)" "$tmp/x.err"; then
        fail "texgen without its data: status $st, stderr '$(cat "$tmp/x.err")'"
    fi
else
    echo "SKIP texgen without its data: $TI_CONFIGURED holds a texgen installation"
fi

# The man page: renders without warnings, names every option of every command's --help, and
# has the tool's version.
man_text() {
    if command -v man >/dev/null 2>&1; then
        LC_ALL=C MANWIDTH=100 man --warnings -l "$1"
    else
        LC_ALL=C groff -man -Tascii -ww "$1" | col -b
    fi
}
page=$prefix/$TI_MANDIR/man1/texgen.1
if command -v man >/dev/null 2>&1 || command -v groff >/dev/null 2>&1; then
    checks=$((checks + 1))
    st=0
    man_text "$page" >"$tmp/man.txt" 2>"$tmp/man.err" || st=$?
    if [ "$st" -ne 0 ] || [ -s "$tmp/man.err" ]; then
        fail "man -l texgen.1: status $st: $(cat "$tmp/man.err")"
    fi
    grep -q "^NAME" "$tmp/man.txt" && grep -q "texgen - fixed-function" "$tmp/man.txt" ||
        fail "man -l texgen.1: no NAME section"
    for cmd in "" info eval plan run demo; do
        checks=$((checks + 1))
        # shellcheck disable=SC2086 # $cmd is empty or one word
        "$T" $cmd --help | grep -o -E -e '--[a-z0-9][a-z0-9-]*' | sort -u >"$tmp/opts" || true
        [ -s "$tmp/opts" ] || fail "texgen $cmd --help names no option"
        while read -r o; do
            grep -q -F -e "$o" "$tmp/man.txt" || fail "texgen.1 does not document $cmd $o"
        done <"$tmp/opts"
    done
    checks=$((checks + 1))
    v=$("$T" --version | sed 's/^texgen //')
    grep -q "^\.TH TEXGEN 1 .*\"texgen $v\"" "$page" || fail "texgen.1's .TH does not say texgen $v"
else
    echo "SKIP the man page rendering: neither man nor groff is installed"
fi

# The drop-in examples (examples/*.c, README "Drop-in use") as a wrapper author builds them: the
# installed header and library only, with the source and build trees out of reach; each must
# pass its self-check (exit status 0, last line "NAME: all checks passed"), linked with the
# shared library and, where one is installed, the static one.
incdir=$prefix/$TI_INCLUDEDIR
libdir=$prefix/$TI_LIBDIR
warn="-std=c11 -pedantic -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wdouble-promotion -Werror"
# run_example NAME EXE HOW: run it and check its verdict
run_example() {
    st=0
    LD_LIBRARY_PATH=$libdir "$2" >"$tmp/ex.out" 2>"$tmp/ex.err" || st=$?
    if [ "$st" -ne 0 ] || [ "$(tail -n 1 "$tmp/ex.out")" != "$1: all checks passed" ]; then
        fail "example $1 ($3): status $st: $(tail -n 5 "$tmp/ex.out" | tr '\n' '|') $(head -c 500 "$tmp/ex.err")"
    fi
}
nex=0
for ex in "$tmp"/examples/*.c; do
    [ -f "$ex" ] || continue
    nex=$((nex + 1))
    name=$(basename "$ex" .c)
    checks=$((checks + 1))
    # shellcheck disable=SC2086 # $TI_CC, $TI_CFLAGS and $warn are word lists
    if $TI_CC $warn $TI_CFLAGS -I"$incdir" "$ex" -o "$tmp/ex_$name" -L"$libdir" -ltexgen -lm \
        >"$tmp/ex_cc.log" 2>&1; then
        run_example "$name" "$tmp/ex_$name" "-ltexgen"
        # the program ran with the installed shared library, not another
        if command -v ldd >/dev/null 2>&1; then
            got=$(LD_LIBRARY_PATH=$libdir ldd "$tmp/ex_$name" | awk '$1 ~ /^libtexgen\.so/ {print $3}')
            case $got in
            "$libdir"/*) ;;
            *) fail "example $name: libtexgen resolved to '$got', not under $libdir" ;;
            esac
        fi
    else
        fail "example $name: does not build against the installed header and -ltexgen: $(head -c 2000 "$tmp/ex_cc.log")"
    fi
    if [ -f "$libdir/libtexgen.a" ]; then
        checks=$((checks + 1))
        # shellcheck disable=SC2086
        if $TI_CC $warn $TI_CFLAGS -I"$incdir" "$ex" -o "$tmp/ex_${name}_static" "$libdir/libtexgen.a" \
            -lm >"$tmp/ex_cc.log" 2>&1; then
            run_example "$name" "$tmp/ex_${name}_static" "libtexgen.a"
        else
            fail "example $name: does not build against the installed libtexgen.a: $(head -c 2000 "$tmp/ex_cc.log")"
        fi
    fi
done
# The second installed header (texgen_tools.h: tools, tests) and the generated version header:
# a program that uses both and checks the version string against the library's.
checks=$((checks + 1))
cat >"$tmp/tools_hdr.c" <<'EOC'
#include <stdio.h>
#include <string.h>
#include <texgen_tools.h>

int main(void)
{
    tg_state st;
    tg_state_init_d3d(&st);
    tg_plan *p = NULL;
    if (tg_plan_create(&st, &p) != TG_OK || tg_plan_set_isa(p, TG_ISA_SCALAR) != TG_OK)
        return 1;
    int ok = strcmp(tg_version(), TG_VERSION_STRING) == 0 && TG_VERSION_MAJOR >= 0 &&
             tg_plan_describe(p)[0] != '\0' && tg_plan_isa(p) == TG_ISA_SCALAR;
    tg_plan_destroy(p);
    printf("%s %s\n", ok ? "tools header: ok" : "tools header: WRONG", TG_VERSION_STRING);
    return ok ? 0 : 1;
}
EOC
# shellcheck disable=SC2086 # $TI_CC, $TI_CFLAGS and $warn are word lists
if $TI_CC $warn $TI_CFLAGS -I"$incdir" "$tmp/tools_hdr.c" -o "$tmp/tools_hdr" -L"$libdir" -ltexgen \
    >"$tmp/ex_cc.log" 2>&1; then
    LD_LIBRARY_PATH=$libdir "$tmp/tools_hdr" >"$tmp/tools_hdr.out" 2>&1 ||
        fail "texgen_tools.h program: $(cat "$tmp/tools_hdr.out")"
else
    fail "texgen_tools.h and texgen_version.h do not build from the install: $(head -c 2000 "$tmp/ex_cc.log")"
fi
checks=$((checks + 1))
[ "$nex" -gt 0 ] || fail "no examples/*.c to build against the installed library"
[ "$nex" -eq 0 ] || echo "test_install: $nex examples compiled against $incdir and $libdir alone, and run"

echo "test_install: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
