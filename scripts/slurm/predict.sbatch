#!/usr/bin/env bash
# One task of a prediction job array: lines i, i+N, ... of PAIRS ("hand object" per line), one
# `geomatch predict` each, into OUT/<hand>__<object>.json. A pair whose file exists is skipped, and
# predict writes atomically, so a requeued or resubmitted task redoes only the missing pairs.
#   sbatch --array=0-7 scripts/slurm/predict.sbatch PAIRS OUT --model run/best.pt [--candidates 8]
# then `geomatch grasps join OUT/*.json -o all.json` for eval.sbatch.
#SBATCH --job-name=geomatch-predict
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=2G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
pairs=${1:?usage: predict.sbatch PAIRS OUT_DIR predict-options...}
out=${2:?usage: predict.sbatch PAIRS OUT_DIR predict-options...}
shift 2
# Shard i of N: i is the array index, N the array's size (--array=0-(N-1)), or GEOMATCH_SHARDS
# when only some tasks are resubmitted (GEOMATCH_SHARDS=8 sbatch --array=3,5 ...).
i=${SLURM_ARRAY_TASK_ID:-0} n=${GEOMATCH_SHARDS:-$((${SLURM_ARRAY_TASK_MAX:-0} + 1))}
[ "$i" -lt "$n" ] || { echo "predict.sbatch: task $i of $n shards: number the array from 0, or set GEOMATCH_SHARDS" >&2; exit 1; }
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}  # LibTorch's threads: the CPUs this task has
mkdir -p "$out"
echo "predict.sbatch: job ${SLURM_JOB_ID:-?} task $i of $n (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname)"
k=0 done=0 skipped=0
while read -r hand object rest; do
  [ -z "${hand:-}" ] || [ "${hand:0:1}" = "#" ] && continue
  [ -z "${object:-}" ] || [ -n "${rest:-}" ] && { echo "predict.sbatch: $pairs: want 'hand object' per line, got '$hand $object $rest'" >&2; exit 1; }
  if [ $((k % n)) -eq "$i" ]; then
    file="$out/$(basename "$hand" .urdf)__$(basename "$object").json"
    if [ -s "$file" ]; then
      skipped=$((skipped + 1))
    else
      "${GEOMATCH:-geomatch}" predict --hand "$hand" --object "$object" -j "${SLURM_CPUS_PER_TASK:-1}" "$@" -o "$file"
      done=$((done + 1))
    fi
  fi
  k=$((k + 1))
done < "$pairs"
echo "predict.sbatch: $done predicted, $skipped already there, of $k pairs"
