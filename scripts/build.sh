#!/usr/bin/env bash
# Configure (once) and build texgen in build/ (or $TEXGEN_BUILD_DIR), warnings as errors.
# Shows progress: the configure step in one line (meson's messages about what it left out),
# then ninja's status (scripts/progress.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
"$PWD/scripts/bootstrap.sh"
. scripts/progress.sh
dir=${TEXGEN_BUILD_DIR:-build}
tg_meson_setup build "$dir" --buildtype=release -Dwerror=true
tg_ninja build "$dir"
