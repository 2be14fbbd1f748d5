#!/usr/bin/env bash
# The learning curve's measurements (issue 44; docs/RESULTS.md, "The learned contacts against
# their ceiling"): for each training size N (grasps per hand and object) of a data set made by
# scripts/curve/synth.sh, `geomatch demo` trains the cpu preset on the first N kept grasps per
# object with three seeds, predicts on the small held-out objects, and tests GeoMatch, random
# contacts + IK, approach and close, and the pose step's ceiling (true contacts) at one try under
# both physics tests. All sizes share one output folder: the baselines and the ceiling's ground
# truth do not depend on N and are made once; each size has its own models (model-n<N>*) and its
# report is copied to <out>/sizes/n<N>/. Then contact-metrics ranks each model's P_F and AR
# choices against the ground truth.
#   scripts/curve/eval.sh -o OUT --dataset DS --sizes 11,27,53 [--seeds 3] [--ceiling 3]
# GEOMATCH names the program (default: geomatch on PATH). Rerun after an interruption.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
out="" dataset="" sizes=11 seeds=3 ceiling=3
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out=$2; shift 2 ;;
    --dataset) dataset=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --ceiling) ceiling=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "curve/eval.sh: error: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done
[ -n "$out" ] && [ -n "$dataset" ] || { echo "curve/eval.sh: error: -o OUT and --dataset DS are required" >&2; exit 1; }
G=${GEOMATCH:-$(command -v geomatch || true)}
[ -x "$G" ] || { echo "curve/eval.sh: error: no geomatch program: put it on PATH or set GEOMATCH" >&2; exit 1; }
for n in ${sizes//,/ }; do
  echo "$(date -u +%FT%TZ) size $n" >&2
  start=$(date +%s)
  "$G" demo --real --dataset "$dataset" --train-per-object "$n" \
    --test-objects "$here/assets/splits/heldout_small.txt" --ranks 0,50 --tries 1 --seeds "$seeds" \
    --protocols gendexgrasp,gravity --ceiling "$ceiling" -o "$out" > "$out.n$n.log" 2>&1
  mkdir -p "$out/sizes/n$n"
  cp "$out"/report.md "$out"/eval-tries-*.json "$out/sizes/n$n/"
  for model in "$out"/model-n"$n" "$out"/model-n"$n"-seed*; do
    for p in gendexgrasp gravity; do
      metrics="$out/sizes/n$n/metrics-$(basename "$model")-$p.txt"
      [ -s "$metrics" ] || "$G" contact-metrics --model "$model/best.pt" --dataset "$out/truth-$p" --split all \
        > "$metrics.tmp" 2>&1 && mv "$metrics.tmp" "$metrics"
    done
  done
  echo "$(date -u +%FT%TZ) size $n: $(( $(date +%s) - start )) s" >&2
done
