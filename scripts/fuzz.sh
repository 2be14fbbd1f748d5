#!/usr/bin/env bash
# Fuzzes every loader of outside input (tests/fuzz/fuzz_loaders.cpp: URDF, OBJ and STL meshes, PLY
# clouds, the JSON inputs, data-set JSONL, zip archives) with libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer, built with clang-16 into build-asan/ with the
# sanitizer unit tests (scripts/build_sanitized.sh).
#   scripts/fuzz.sh [-t SECONDS_PER_TARGET] [-j PARALLEL] [--seed S] [--ci] [target ...]   (default: 60 s, 2, all)
# --seed fixes libFuzzer's mutation order; 0 (the default) picks a new one each run. --ci runs a
# fixed number of inputs per target (about 25 s each here) from seed 1 instead of a time: the
# same work on any machine, and nearly the same inputs (error messages name the scratch folder,
# which has the process id in it, so coverage and then the order can differ a little).
# Each target starts from tests/fuzz/corpus/<target> plus what earlier runs found interesting
# (build-asan/corpus/<target>). A crash, leak, timeout or out-of-memory input is kept under
# build-asan/findings/<target>/ and fails the run; once fixed, copy it into tests/fuzz/corpus/<target>/
# (with a .expect file giving the error it must now produce) and ctest keeps it as a regression.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60 parallel=2 seed=0 ci=0 targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    -t) seconds=$2; shift 2 ;;
    -j) parallel=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --ci) ci=1; seed=1; shift ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz: unknown option $1 (see --help)" >&2; exit 1 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(urdf obj stl ply json jsonl zip)
bash scripts/build_sanitized.sh fuzzers
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp
symbolizer=$(command -v llvm-symbolizer-16 || command -v llvm-symbolizer || true)
[ -z "$symbolizer" ] || export ASAN_SYMBOLIZER_PATH=$symbolizer
run_one() {  # target limit: a number of seconds, or runs=N
  local t=$1 corpus=build-asan/corpus/$1 findings=build-asan/findings/$1 log=build-asan/fuzz-$1.log
  mkdir -p "$corpus" "$findings"
  find "tests/fuzz/corpus/$t" -type f ! -name '*.expect' -exec cp {} "$corpus/" \;
  local rc=0
  local limit=-max_total_time=$2
  [ "${2#runs=}" = "$2" ] || limit=-runs=${2#runs=}
  "build-asan/tests/fuzz/fuzz_$t" "$limit" -seed="$seed" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$corpus" >"$log" 2>&1 || rc=$?
  local runs; runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ $rc -ne 0 ]; then
    echo "fuzz $t: FAILED after ${runs:-?} executions: $(ls "$findings" | head -3 | tr '\n' ' ')(log: $log)"
    return 1
  fi
  echo "fuzz $t: ${runs:-?} executions ($2), no crash; corpus $(ls "$corpus" | wc -l) inputs"
}
export -f run_one
export seed
# The fixed counts of --ci: about 25 s per target on this project's 2-core machine.
declare -A ci_runs=([urdf]=30000 [obj]=2000 [stl]=6000 [ply]=100000 [json]=25000 [jsonl]=60000 [zip]=100000)
for t in "${targets[@]}"; do
  if [ "$ci" = 1 ]; then echo "$t runs=${ci_runs[$t]:-10000}"; else echo "$t $seconds"; fi
done | xargs -P "$parallel" -L1 bash -c 'run_one "$0" "$1"'
