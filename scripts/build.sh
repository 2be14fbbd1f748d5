#!/usr/bin/env bash
# Sets up (installs packages if missing) and builds GeoMatch Studio into build/ (or $BUILD_DIR).
# Extra arguments go to CMake, e.g. scripts/build.sh -DGEOMATCH_SANITIZE=ON. BUILD_TARGET="a b" builds
# only those targets (scripts/demo.sh builds just the programs the main job runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-RelWithDebInfo} "$@" > "$BUILD_DIR.cmake.log" 2>&1 \
  || { cat "$BUILD_DIR.cmake.log"; exit 1; }
# shellcheck disable=SC2086  # BUILD_TARGET is a list of target names
cmake --build "$BUILD_DIR" -j "${JOBS:-2}" ${BUILD_TARGET:+--target $BUILD_TARGET}
