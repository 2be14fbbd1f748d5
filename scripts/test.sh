#!/usr/bin/env bash
# Sets up, builds and runs every test. Tests that need the outside data set run when
# GEOMATCH_DATA names it (e.g. GEOMATCH_DATA=../shared/data/gendexgrasp) and skip otherwise.
# Pass ctest options through, e.g. scripts/test.sh -L unit.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${GEOMATCH_DATA:-}" ]; then
  [ -d "$GEOMATCH_DATA" ] || { echo "test: GEOMATCH_DATA=$GEOMATCH_DATA is not a folder" >&2; exit 1; }
  # ctest runs each test in its own folder: make the path absolute first.
  GEOMATCH_DATA=$(cd "$GEOMATCH_DATA" && pwd)
  export GEOMATCH_DATA
fi
bash scripts/build.sh
cd "${BUILD_DIR:-build}"
ctest --output-on-failure -j "${JOBS:-2}" "$@"
