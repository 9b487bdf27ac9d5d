#!/usr/bin/env bash
# The README's test command: install what is missing, build with warnings as errors, and run
# every test. Exit status 0 only if everything passed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}
meson test -C "$dir" --print-errorlogs
