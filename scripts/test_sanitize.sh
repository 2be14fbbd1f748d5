#!/usr/bin/env bash
# Builds the LibTorch-free unit tests with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan/ (scripts/build_sanitized.sh, shared with the fuzzers) and runs them, so memory
# errors in loaders show up in CI rather than for users. Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${GEOMATCH_DATA:-}" ]; then GEOMATCH_DATA=$(cd "$GEOMATCH_DATA" && pwd); export GEOMATCH_DATA; fi
bash scripts/build_sanitized.sh unit_tests
cd build-asan
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
symbolizer=$(command -v llvm-symbolizer-16 || command -v llvm-symbolizer || true)
[ -z "$symbolizer" ] || export ASAN_SYMBOLIZER_PATH=$symbolizer
ctest --output-on-failure -j "${JOBS:-2}" -L unit "$@"
