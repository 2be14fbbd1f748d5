#!/usr/bin/env bash
# One task of a shake-test job array: grasps i, i+N, ... of one batch, into REPORTS/shard-i-of-N.json.
#   sbatch --array=0-7 scripts/slurm/eval.sbatch REPORTS --grasps all.json [--protocol gravity]
#   sbatch --array=0-7 scripts/slurm/eval.sbatch REPORTS --dataset ds/ --hand H
# then merge.sbatch REPORTS (afterok) joins the shards. A task writes its report atomically; a
# requeued or resubmitted task skips a shard whose report is newer
# than its --grasps file (merge checks that every shard is of the same batch).
#SBATCH --job-name=geomatch-eval
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
reports=${1:?usage: eval.sbatch REPORTS_DIR eval-options...}
shift
# Shard i of N: i is the array index, N the array's size (--array=0-(N-1)), or GEOMATCH_SHARDS
# when only some tasks are resubmitted (GEOMATCH_SHARDS=8 sbatch --array=3,5 ...).
i=${SLURM_ARRAY_TASK_ID:-0} n=${GEOMATCH_SHARDS:-$((${SLURM_ARRAY_TASK_MAX:-0} + 1))}
[ "$i" -lt "$n" ] || { echo "eval.sbatch: task $i of $n shards: number the array from 0, or set GEOMATCH_SHARDS" >&2; exit 1; }
mkdir -p "$reports"
report="$reports/shard-$i-of-$n.json"
grasps=""
for ((k = 1; k < $#; ++k)); do [ "${!k}" = --grasps ] && { k1=$((k + 1)); grasps=${!k1}; }; done
if [ -n "$grasps" ] && [ "$report" -nt "$grasps" ]; then
  echo "eval.sbatch: $report is newer than $grasps: shard $i/$n already done"
  exit 0
fi
echo "eval.sbatch: job $SLURM_JOB_ID (shard $i/$n, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname)"
exec "${GEOMATCH:-geomatch}" eval "$@" --shard "$i/$n" -j "${SLURM_CPUS_PER_TASK:-1}" -o "$report"
