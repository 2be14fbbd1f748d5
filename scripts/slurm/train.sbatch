#!/usr/bin/env bash
# Training is one job (not an array). It resumes from RUN/last.pt, so it is safe to requeue, and
# it uses CUDA when LibTorch has it and the node has a GPU (add --gres=gpu:1 or --gpus=1).
#   sbatch scripts/slurm/train.sbatch --dataset ds/ --preset cpu -o run/ [--epochs 30]
#SBATCH --job-name=geomatch-train
#SBATCH --cpus-per-task=8
#SBATCH --mem=16G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1} OPENBLAS_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "train.sbatch: job ${SLURM_JOB_ID:-?} (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname)"
exec "${GEOMATCH:-geomatch}" train "$@"
