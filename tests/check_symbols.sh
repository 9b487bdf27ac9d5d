#!/bin/sh
# check_symbols.sh - every exported, defined symbol of libtexgen starts with tg_.
#
# usage: check_symbols.sh SHARED_LIB STATIC_LIB NM
# Exit 0 if both libraries export at least one symbol and all of them start with tg_; exit 1
# (listing the offenders) otherwise, or if nm fails; exit 2 on a usage error.
set -u

if [ "$#" -ne 3 ]; then
    echo "usage: $0 SHARED_LIB STATIC_LIB NM" >&2
    exit 2
fi
shared=$1
static=$2
nm=$3
status=0

# check LABEL NM-ARGS... : reads "nm" output, keeps defined global symbols, checks the prefix.
check() {
    label=$1
    shift
    if ! out=$("$nm" "$@" 2>&1); then
        echo "FAIL: $nm $* failed:" >&2
        echo "$out" >&2
        return 2
    fi
    # nm lines are "ADDRESS TYPE NAME" (defined symbols always have an address); archive
    # member headers ("file.o:") and blank lines have fewer fields and are skipped. Symbol
    # versions ("tg_x@@V1") are cut off; a version definition node (type A) is not a symbol.
    # AddressSanitizer's ODR indicators ("__odr_asan.tg_x", one per global of an instrumented
    # build) are checked as the global they stand for.
    syms=$(printf '%s\n' "$out" |
        awk 'NF >= 3 && $2 != "A" { s = $3; sub(/@.*/, "", s); sub(/^__odr_asan[._]/, "", s); print s }' |
        sort -u)
    if [ -z "$syms" ]; then
        echo "FAIL: $label exports no defined symbols (wrong file, or nm output not understood)"
        return 1
    fi
    bad=$(printf '%s\n' "$syms" | grep -v '^tg_' || true)
    n=$(printf '%s\n' "$syms" | wc -l | tr -d ' ')
    if [ -n "$bad" ]; then
        echo "FAIL: $label exports symbols without the tg_ prefix:"
        printf '%s\n' "$bad" | sed 's/^/    /'
        return 1
    fi
    echo "ok: $label: $n exported symbols, all tg_*"
    return 0
}

check "shared library $shared" -D --defined-only "$shared" || status=1
check "static library $static" -g --defined-only "$static" || status=1
exit $status
