#!/usr/bin/env bash
# The cluster scripts (scripts/slurm/) on a real one-node Slurm started for this test only:
#  1. a 2-task synth array gives the same data set as one machine with the same seeds;
#  2. a 2-task eval array and its dependent merge give the same report as one machine;
#  3. a synth task killed mid-run and requeued loses and doubles nothing;
#  4. scripts/slurm/submit.sh runs the whole pipeline (synth -> train -> predict -> join -> eval -> merge).
# usage: test_slurm.sh <geomatch> <source dir>. Exits 77 (ctest: skipped) where Slurm cannot start.
set -euo pipefail
geomatch=$(realpath "$1") src=$(realpath "$2")
tmp=$(mktemp -d /tmp/geomatch-slurm.XXXXXX)
. "$src/tests/slurm/slurm_local.sh"
cleanup() { slurm_local_stop || true; rm -rf "$tmp"; }
trap cleanup EXIT
command -v slurmctld >/dev/null || { echo "SKIP: Slurm is not installed (scripts/setup.sh installs slurm-wlm and munge)"; exit 77; }
slurm_local_start "$tmp/slurm" || { echo "SKIP: a local Slurm could not start here (see above)"; exit 77; }
export GEOMATCH=$geomatch SLURM_LOCAL_TIMEOUT=${SLURM_LOCAL_TIMEOUT:-300}
unset GEOMATCH_DATA  # the project's own hands and objects only
cd "$tmp"
mkdir logs
step() { echo "== $* ($SECONDS s)"; }
fail() { echo "FAIL: $*" >&2; for f in logs/*; do echo "--- $f"; tail -20 "$f"; done >&2; exit 1; }
# Waits for the jobs and checks every task COMPLETED.
finish() {
  slurm_local_wait_jobs "$@" || fail "jobs $* did not finish"
  local id state
  for id in "$@"; do
    while read -r state; do [ "$state" = COMPLETED ] || fail "job $id ended $state"; done < <(slurm_local_job_state "$id")
  done
}
# Each task's run time as Slurm measured it ("<job>_<task> 00:00:03"), for the closing figures.
runtimes() {
  local id
  for id in "$@"; do
    scontrol show job -o "$id" 2>/dev/null | sed -n 's/^JobId=[0-9]* ArrayJobId=\([0-9]*\) ArrayTaskId=\([0-9]*\) .*RunTime=\([^ ]*\).*/  array \1 task \2: \3/p; s/^JobId=\([0-9]*\) .*JobName=\([^ ]*\) .*RunTime=\([^ ]*\).*/  job \1 (\2): \3/p' | sort -u
  done
}
sb() { sbatch --parsable --output="logs/%x-%A_%a.out" "$@"; }
objects=box,sphere,cylinder,torus

step "1. synth: one machine, then a 2-task array"
"$geomatch" synth --hand gripper2 --objects $objects --per-object 3 -j 2 -o ref >logs/ref-synth.txt 2>&1
synth=$(sb --array=0-1 --cpus-per-task=1 "$src/scripts/slurm/synth.sbatch" --hand gripper2 --objects $objects \
        --per-object 3 -o ds)
finish "$synth"
runtimes "$synth"
python3 "$src/tests/slurm/compare_runs.py" datasets ref ds || fail "the array's data set differs"
[ "$(ls ds/grasps)" = "$(printf 'gripper2.shard-0-of-2.jsonl\ngripper2.shard-1-of-2.jsonl')" ] || fail "shard files: $(ls ds/grasps)"

step "2. eval: a 2-task array and the merge job after it, then one machine"
ev=$(sb --array=0-1 --cpus-per-task=1 "$src/scripts/slurm/eval.sbatch" reports --dataset ds --hand gripper2)
merge=$(sb --dependency=afterok:"$ev" "$src/scripts/slurm/merge.sbatch" reports)
finish "$ev" "$merge"
runtimes "$ev" "$merge"
"$geomatch" eval --dataset ds --hand gripper2 -j 2 -o one.json >logs/one-eval.txt 2>&1
python3 "$src/tests/slurm/compare_runs.py" reports one.json reports/report.json || fail "the merged report differs"
[ -s reports/report.md ] || fail "merge wrote no report.md"

step "3. requeue: kill a synth task mid-run, requeue it, compare with one machine"
"$geomatch" synth --hand gripper2 --objects box,sphere --per-object 12 -j 2 -o ref12 >logs/ref12-synth.txt 2>&1
big=$(sb --array=0-1 --cpus-per-task=1 "$src/scripts/slurm/synth.sbatch" --hand gripper2 --objects box,sphere \
      --per-object 12 -o ds12)
shard1=ds12/grasps/gripper2.shard-1-of-2.jsonl
for ((t = 0; t < 600; ++t)); do  # until task 1 has written some attempts (0.1 s steps)
  [ -f "$shard1" ] && [ "$(wc -l < "$shard1")" -ge 3 ] && break
  sleep 0.1
done
before=$(wc -l < "$shard1")
total=$(grep -c . ref12/grasps/gripper2.jsonl)
[ "$before" -lt $((total / 2)) ] || fail "task 1 finished before it could be killed ($before lines)"
slurm_local_requeue "${big}_1" || fail "scontrol requeue ${big}_1"
finish "$big"
runtimes "$big"
log=logs/geomatch-synth-"$big"_1.out
grep -q "restart 1" "$log" || fail "task 1 did not run again after the requeue"
grep -q "synth: resuming after [1-9]" "$log" || fail "the requeued task 1 did not resume its shard"
python3 "$src/tests/slurm/compare_runs.py" datasets ref12 ds12 || fail "the requeued data set differs"
"$geomatch" dataset info ds12 >/dev/null || fail "the requeued data set does not open"
echo "killed task 1 after $before of its attempts; the requeued task resumed after $(grep -o 'resuming after [0-9]*' "$log" | grep -o '[0-9]*$') committed attempts"

step "4. the whole pipeline through submit.sh"
bad=$("$src/scripts/slurm/submit.sh" -o pipe --hands gripper2 --train-objects box --test-objects torus --cpus 0 2>&1) \
  && fail "submit.sh took --cpus 0"
[ "$bad" = "submit.sh: error: '0' is not a positive count" ] || fail "submit.sh --cpus 0 said: $bad"
out=$("$src/scripts/slurm/submit.sh" -o pipe --hands gripper2 --train-objects box,sphere,cylinder \
      --test-objects torus --per-object 3 --synth-tasks 2 --predict-tasks 1 --eval-tasks 2 --cpus 1 --train-cpus 2 --train-mem 4G --epochs 2 \
      --topk 0,10)
echo "$out"
ids=$(sed -n 's/^submitted: //p' <<<"$out" | tr -c '0-9\n' ' ')
finish $ids
runtimes $ids
[ "$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(len(r["grasps"]))' pipe/eval/report.json)" = 2 ] \
  || fail "the pipeline's report does not hold the 2 predicted grasps"
step "done"
