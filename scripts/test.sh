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

echo "== native ($(uname -m))"
meson test -C "$dir" --print-errorlogs

for cap in scalar sse2 avx2 avx512; do
    echo "== TEXGEN_ISA=$cap"
    TEXGEN_ISA=$cap meson test -C "$dir" --suite unit --print-errorlogs --no-rebuild
done

if [ "$(uname -m)" = x86_64 ]; then
    for cpu in Nehalem Haswell; do
        echo "== qemu-x86_64 -cpu $cpu"
        meson test -C "$dir" --suite unit --print-errorlogs --no-rebuild \
            --wrap="qemu-x86_64 -cpu $cpu" --timeout-multiplier=10
    done
else
    echo "== qemu runs: skipped (not an x86_64 host)"
fi
echo "all test runs passed"
