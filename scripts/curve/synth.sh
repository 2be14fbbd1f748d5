#!/usr/bin/env bash
# The learning curve's training sets (issue 44; docs/RESULTS.md, "Learning curve"): one data set
# per physics test, grown level by level. Each level runs `geomatch synth` again with a larger
# --per-object over the same objects and seed, which resumes: the attempts are seeded by
# (seed, hand, object, attempt) and committed in attempt order, so a smaller size is exactly the
# first N kept grasps per object of a larger one (`train --per-object N` takes them).
#   scripts/curve/synth.sh -o WORK [--levels 11,27,53,105] [--protocols gendexgrasp,gravity] [-j N]
# GEOMATCH names the program (default: geomatch on PATH). Rerun after an interruption.
# On Slurm, each (level, protocol, hand) is one `sbatch --array scripts/slurm/synth.sbatch` with
# the same arguments; shards of one data set resume independently.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
work="" levels=11,27,53,105 protocols=gendexgrasp,gravity jobs=2
hands=ezgripper,barrett,robotiq_3finger,allegro,shadowhand
objects="$here/assets/splits/train_curve.txt"
while [ $# -gt 0 ]; do
  case "$1" in
    -o) work=$2; shift 2 ;;
    --levels) levels=$2; shift 2 ;;
    --protocols) protocols=$2; shift 2 ;;
    --hands) hands=$2; shift 2 ;;
    --objects) objects=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "curve/synth.sh: error: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done
[ -n "$work" ] || { echo "curve/synth.sh: error: -o WORK is required" >&2; exit 1; }
G=${GEOMATCH:-$(command -v geomatch || true)}
[ -x "$G" ] || { echo "curve/synth.sh: error: no geomatch program: put it on PATH or set GEOMATCH" >&2; exit 1; }
mkdir -p "$work/logs"
for level in ${levels//,/ }; do
  for protocol in ${protocols//,/ }; do
    for hand in ${hands//,/ }; do
      log="$work/logs/synth-$protocol-$hand-$level.log"
      echo "$(date -u +%FT%TZ) level $level $protocol $hand" >&2
      start=$(date +%s)
      "$G" synth --hand "$hand" --objects "$objects" --per-object "$level" --protocol "$protocol" \
        --seed 0 -j "$jobs" -o "$work/ds-$protocol" > "$log" 2> "$log.err"
      echo "$(date -u +%FT%TZ) level $level $protocol $hand: $(( $(date +%s) - start )) s, $(tail -1 "$log")" >&2
    done
  done
done
