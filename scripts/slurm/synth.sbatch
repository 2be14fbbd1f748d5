#!/usr/bin/env bash
# One task of a synthesis job array: objects i, i+N, ... of the list, on the CPUs Slurm gave it.
#   sbatch --array=0-7 scripts/slurm/synth.sbatch --hand H --objects list.txt --per-object 40 -o ds/
# Every task writes its own shard file (ds/grasps/H.shard-i-of-N.jsonl) into the one data set;
# the data set reads all of them, so there is nothing to merge. A requeued or resubmitted task
# resumes its shard and redoes only the attempts that are missing.
#SBATCH --job-name=geomatch-synth
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
# Shard i of N: i is the array index, N the array's size (--array=0-(N-1)), or GEOMATCH_SHARDS
# when only some tasks are resubmitted (GEOMATCH_SHARDS=8 sbatch --array=3,5 ...).
i=${SLURM_ARRAY_TASK_ID:-0} n=${GEOMATCH_SHARDS:-$((${SLURM_ARRAY_TASK_MAX:-0} + 1))}
[ "$i" -lt "$n" ] || { echo "synth.sbatch: task $i of $n shards: number the array from 0, or set GEOMATCH_SHARDS" >&2; exit 1; }
shard="$i/$n"
echo "synth.sbatch: job $SLURM_JOB_ID (shard $shard, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname)"
exec "${GEOMATCH:-geomatch}" synth "$@" --shard "$shard" -j "${SLURM_CPUS_PER_TASK:-1}"
