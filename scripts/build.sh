#!/usr/bin/env bash
# Configure (once) and build texgen in build/ (or $TEXGEN_BUILD_DIR), warnings as errors.
set -euo pipefail
cd "$(dirname "$0")/.."
"$PWD/scripts/bootstrap.sh"
dir=${TEXGEN_BUILD_DIR:-build}
if [ ! -f "$dir/build.ninja" ]; then
    meson setup "$dir" --buildtype=release -Dwerror=true >/dev/null
fi
ninja -C "$dir" >/dev/null
