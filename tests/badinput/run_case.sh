#!/usr/bin/env bash
# Runs one case of the command-line bad-input corpus (tests/badinput/cases.txt) and checks the
# promise of docs/TESTING.md, "Bad input and fuzzing": exit status 1, exactly one line of output
# that says "error", names what the case's `want` lines give (the file, the field, the problem)
# and is not an "internal error", and none of the case's `none` paths written. A case marked `ok` is an input that looks bad but is
# not (a 20000-link URDF): the command must succeed.
#   run_case.sh GEOMATCH SOURCE_DIR CASE_NAME
# The case's `setup` lines run first (bash, in a fresh scratch folder); `run` is geomatch's
# arguments. Placeholders: {tmp} the scratch folder, {src} the repository, {in}
# tests/badinput/inputs, {fz} tests/fuzz/corpus. A case with `needs data` skips (status 77) when
# GEOMATCH_DATA is unset.
set -uo pipefail
geomatch=$1 src=$2 name=$3
cases=$src/tests/badinput/cases.txt
tmp=$(mktemp -d "${TMPDIR:-/tmp}/badinput-$name.XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  chmod -R u+w "$tmp" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

fill() {  # the placeholders of a line
  local s=$1
  s=${s//\{tmp\}/$tmp}
  s=${s//\{src\}/$src}
  s=${s//\{in\}/$src/tests/badinput/inputs}
  s=${s//\{fz\}/$src/tests/fuzz/corpus}
  printf '%s' "$s"
}

setups=() run="" wants=() nones=() needs_data=0 expect_ok=0 found=0
while IFS= read -r line || [ -n "$line" ]; do
  if [ "${line#case }" != "$line" ]; then
    [ $found = 1 ] && break
    [ "${line#case }" = "$name" ] && found=1
    continue
  fi
  [ $found = 1 ] || continue
  case "$line" in
    "setup "*) setups+=("$(fill "${line#setup }")") ;;
    "run "*) run=$(fill "${line#run }") ;;
    "want "*) wants+=("$(fill "${line#want }")") ;;
    "none "*) nones+=("$(fill "${line#none }")") ;;
    "needs data") needs_data=1 ;;
    "ok") expect_ok=1 ;;
    ""|"#"*) ;;
    *) echo "badinput: $cases: case '$name': cannot read line: $line" >&2; exit 2 ;;
  esac
done <"$cases"
[ $found = 1 ] || { echo "badinput: $cases has no case '$name'" >&2; exit 2; }
[ -n "$run" ] || { echo "badinput: $cases: case '$name' has no run line" >&2; exit 2; }
if [ $needs_data = 1 ] && [ -z "${GEOMATCH_DATA:-}" ]; then
  echo "badinput: skipped: case '$name' needs GEOMATCH_DATA"
  exit 77
fi

cd "$tmp" || exit 2
export GEOMATCH_BIN=$geomatch
for s in "${setups[@]}"; do
  # A setup line ending in & is a helper left running during the command (a lock holder, say).
  if [ "${s%&}" != "$s" ]; then
    bash -c "${s%&}" >/dev/null 2>&1 &
    pids+=($!)
    sleep 0.5
  elif ! out=$(bash -c "$s" 2>&1); then
    echo "badinput: case '$name': setup failed: $s"
    echo "$out"
    exit 2
  fi
done

# shellcheck disable=SC2086  # the run line is a list of arguments
out=$(eval timeout 300 "$geomatch" $run 2>&1)
code=$?
fail=0
problem() { echo "FAIL $name: $1"; fail=1; }
if [ $expect_ok = 1 ]; then
  [ $code = 0 ] || problem "exit status $code, not 0"
  echo "geomatch $run"
  printf '%s\n' "$out" | tail -3
  exit $fail
fi
[ $code = 1 ] || problem "exit status $code, not 1"
lines=$(printf '%s\n' "$out" | grep -c '')
[ -n "$out" ] && [ "$lines" = 1 ] || problem "$lines lines of output, not one"
printf '%s' "$out" | grep -q "error" || problem "the output does not say \"error\""
printf '%s' "$out" | grep -q "internal error" && problem "an internal error"
for w in "${wants[@]}"; do
  printf '%s' "$out" | grep -qF -- "$w" || problem "the output does not contain: $w"
done
for p in "${nones[@]}"; do
  [ ! -e "$p" ] || problem "it wrote $p"
done
echo "geomatch $run"
echo "-> status $code: $out"
exit $fail
