#!/usr/bin/env bash
# Builds the given targets into build-asan/ with clang-16, AddressSanitizer + UndefinedBehaviorSanitizer
# at -O1, and libFuzzer's coverage instrumentation. One build serves both the sanitizer unit tests
# (scripts/test_sanitize.sh: target unit_tests) and the loaders' fuzzers (scripts/fuzz.sh: target
# fuzzers), so CI compiles the libraries once for both. -O1 rather than -O0: the IK and physics tests
# run several times faster, and the sanitizers see the same code.
#   scripts/build_sanitized.sh TARGET ...
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || { echo "build_sanitized: name the targets to build (unit_tests, fuzzers)" >&2; exit 1; }
bash scripts/setup.sh >/dev/null
command -v clang++-16 >/dev/null || { echo "build_sanitized: needs clang-16 and libfuzzer-16-dev (scripts/setup.sh installs them)" >&2; exit 1; }
flags="-O1 -gline-tables-only"
cmake -S . -B build-asan -DCMAKE_C_COMPILER=clang-16 -DCMAKE_CXX_COMPILER=clang++-16 -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="$flags" -DCMAKE_C_FLAGS_SANITIZE="$flags" \
  -DGEOMATCH_SANITIZE=ON -DGEOMATCH_FUZZ=ON -DGEOMATCH_BUILD_BENCH=OFF -DGEOMATCH_BUILD_PYTHON=OFF \
  >build-asan.cmake.log 2>&1 || { tail -20 build-asan.cmake.log >&2; exit 1; }
cmake --build build-asan -j "${JOBS:-2}" --target "$@"
