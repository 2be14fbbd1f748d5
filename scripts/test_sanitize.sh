#!/usr/bin/env bash
# Builds the LibTorch-free unit tests with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan/ and runs them, so memory errors in loaders show up in CI rather than for users.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${GEOMATCH_DATA:-}" ]; then GEOMATCH_DATA=$(cd "$GEOMATCH_DATA" && pwd); export GEOMATCH_DATA; fi
BUILD_DIR=build-asan BUILD_TYPE=Debug BUILD_TARGET=unit_tests bash scripts/build.sh -DGEOMATCH_SANITIZE=ON -DGEOMATCH_BUILD_BENCH=OFF
cd build-asan
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --output-on-failure -j "${JOBS:-2}" -L unit "$@"
