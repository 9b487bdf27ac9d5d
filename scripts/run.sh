#!/usr/bin/env bash
# The README's main command: install what is missing, build, and run the built-in default job
# (until scenes land: a torus through every texgen mode, with a printed summary).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
dir=${TEXGEN_BUILD_DIR:-build}
exec "$dir/src/texgen" demo "$@"
