#!/usr/bin/env bash
# Submits the whole GeoMatch pipeline to Slurm, each step depending on the one before (afterok):
#   synth (one array per hand) -> train (one job) -> predict (array over hand x test object)
#   -> grasps join -> eval (array) -> merge.
# Run it again after a failure: synthesis and training resume, predict skips finished pairs and
# eval skips shards whose report is newer than the joined grasps, so only what is missing is redone.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
usage() {
  cat <<USAGE
usage: $0 -o WORK --hands a,b --train-objects LIST --test-objects LIST [options] [-- sbatch options]
  --per-object N      synthesised grasps per hand and object (40)
  --synth-tasks N     array tasks per hand for synthesis (4)
  --predict-tasks N   array tasks for prediction (2)
  --eval-tasks N      array tasks for the shake test (4)
  --cpus N            CPUs per synth / eval task (4)
  --train-cpus N      CPUs of the training job (8); --train-mem M its memory (16G)
  --preset P          network preset, cpu or paper (cpu)
  --epochs N          training epochs (30)
  --topk R            predict's ranks of keypoint 0 (0,10,20,30,50,75,100,150)
  --protocol P        physics test for synth and eval: gendexgrasp or gravity (gendexgrasp)
  --dry-run           print the sbatch commands instead of submitting
LIST is a file with one object name per line (or a,b,c). GEOMATCH (default: geomatch on PATH)
is the program the jobs run; GEOMATCH_DATA is passed on to them.
USAGE
}
work="" hands="" train="" test="" per_object=40 synth_tasks=4 predict_tasks=2 eval_tasks=4 cpus=4
train_cpus=8 train_mem=16G preset=cpu epochs=30 topk=0,10,20,30,50,75,100,150 protocol=gendexgrasp dry=0 extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o) work=$2; shift 2 ;;
    --hands) hands=$2; shift 2 ;;
    --train-objects) train=$2; shift 2 ;;
    --test-objects) test=$2; shift 2 ;;
    --per-object) per_object=$2; shift 2 ;;
    --synth-tasks) synth_tasks=$2; shift 2 ;;
    --predict-tasks) predict_tasks=$2; shift 2 ;;
    --eval-tasks) eval_tasks=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --train-cpus) train_cpus=$2; shift 2 ;;
    --train-mem) train_mem=$2; shift 2 ;;
    --preset) preset=$2; shift 2 ;;
    --epochs) epochs=$2; shift 2 ;;
    --topk) topk=$2; shift 2 ;;
    --protocol) protocol=$2; shift 2 ;;
    --dry-run) dry=1; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "submit.sh: error: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done
[ -n "$work" ] && [ -n "$hands" ] && [ -n "$train" ] && [ -n "$test" ] || { usage >&2; exit 1; }
for n in "$per_object" "$synth_tasks" "$predict_tasks" "$eval_tasks" "$cpus" "$train_cpus" "$epochs"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: error: '$n' is not a positive count" >&2; exit 1; }
done
GEOMATCH=${GEOMATCH:-$(command -v geomatch || true)}
[ -x "$GEOMATCH" ] || { echo "submit.sh: error: no geomatch program: put it on PATH or set GEOMATCH" >&2; exit 1; }
export GEOMATCH=$(realpath "$GEOMATCH")
mkdir -p "$work/logs"
work=$(realpath "$work")

# The object lists, as names one per line (a list file or a,b,c).
names() { if [ -f "$1" ]; then grep -v '^\s*\(#\|$\)' "$1"; else tr ',' '\n' <<<"$1" | grep -v '^$'; fi; }
names "$train" > "$work/train-objects.txt"
for h in ${hands//,/ }; do names "$test" | sed "s|^|$h |"; done > "$work/pairs.txt"

id=""
submit() {  # sbatch --parsable with the common options; sets $id to the job id (a stand-in with --dry-run)
  local log="$work/logs/%x-%j.out"
  [[ " $* " == *" --array="* ]] && log="$work/logs/%x-%A_%a.out"
  if [ "$dry" = 1 ]; then
    printf 'sbatch --output=%q' "$log"; printf ' %q' "${extra[@]}" "$@"; echo
    id="<job $((++fake))>"
  else
    id=$(sbatch --parsable --output="$log" "${extra[@]}" "$@" | cut -d';' -f1)
  fi
}
fake=0
synth_ids=()
for h in ${hands//,/ }; do
  submit --array=0-$((synth_tasks - 1)) --cpus-per-task="$cpus" --export=ALL,GEOMATCH_SHARDS="$synth_tasks" \
    "$here/synth.sbatch" --hand "$h" --objects "$work/train-objects.txt" --per-object "$per_object" \
    --protocol "$protocol" -o "$work/ds"
  synth_ids+=("$id")
done
submit --dependency=afterok:"$(IFS=:; echo "${synth_ids[*]}")" --cpus-per-task="$train_cpus" --mem="$train_mem" \
  "$here/train.sbatch" --dataset "$work/ds" \
  --preset "$preset" --epochs "$epochs" -o "$work/run"
train_id=$id
submit --dependency=afterok:"$train_id" --array=0-$((predict_tasks - 1)) \
  --export=ALL,GEOMATCH_SHARDS="$predict_tasks" "$here/predict.sbatch" "$work/pairs.txt" "$work/pred" \
  --model "$work/run/best.pt" --topk "$topk"
predict_id=$id
submit --dependency=afterok:"$predict_id" --job-name=geomatch-join --cpus-per-task=1 \
  --wrap "\"$GEOMATCH\" grasps join \"$work\"/pred/*.json -o \"$work/grasps.json\""
join_id=$id
submit --dependency=afterok:"$join_id" --array=0-$((eval_tasks - 1)) --cpus-per-task="$cpus" \
  --export=ALL,GEOMATCH_SHARDS="$eval_tasks" "$here/eval.sbatch" "$work/eval" --grasps "$work/grasps.json" \
  --protocol "$protocol"
eval_id=$id
submit --dependency=afterok:"$eval_id" "$here/merge.sbatch" "$work/eval" --protocol "$protocol"
merge_id=$id
echo "submitted: synth ${synth_ids[*]}, train $train_id, predict $predict_id, join $join_id, eval $eval_id, merge $merge_id"
echo "logs in $work/logs; the result is $work/eval/report.json and report.md"
