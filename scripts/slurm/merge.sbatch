#!/usr/bin/env bash
# Merges the shard reports of one eval array into REPORTS/report.json and report.md. Submit it
# with --dependency=afterok:<eval array job>, and the eval array's --protocol if it had one;
# eval --merge refuses a missing, doubled or foreign shard, so a partial merge cannot happen.
#   sbatch --dependency=afterok:123 scripts/slurm/merge.sbatch REPORTS [--protocol gravity]
#SBATCH --job-name=geomatch-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:10:00
set -euo pipefail
reports=${1:?usage: merge.sbatch REPORTS_DIR [--protocol P]}
shift
shopt -s nullglob
shards=("$reports"/shard-*-of-*.json)
[ ${#shards[@]} -gt 0 ] || { echo "merge.sbatch: no shard reports in $reports" >&2; exit 1; }
exec "${GEOMATCH:-geomatch}" eval --merge "${shards[@]}" "$@" -o "$reports/report.json"
