#!/usr/bin/env bash
# The inspector as a grasp debugger, driven with keys under Xvfb. Set-up: random-contact
# baselines of both bundled hands on the four bundled objects (8 x 38 = 304 grasps), joined and
# evaluated with `eval -j 2`. Then the inspector opens them with the report, F filters the table to
# failures, J opens the next one and L goes to where it went wrong (until a failure whose hand
# still touches the object there), F12 takes a screenshot and Ctrl+Q quits. The checks read the
# inspector's --state-file summary: a failed row is shown, its recording is ready with contacts
# and forces, the force legend and the trails are drawn, and its cause is given in words; the
# screenshot must be a real picture of the window.
# Usage: run_inspector_debug_gui.sh GEOMATCH INSPECTOR CHECK_PNG OUT_DIR   (exit 77: skipped)
set -euo pipefail
geomatch=$1 inspector=$2 check=$3 out=$4
command -v xdotool >/dev/null || { echo "xdotool is not installed (scripts/setup.sh)"; exit 77; }
command -v xvfb-run >/dev/null || { echo "xvfb-run is not installed"; exit 77; }
rm -rf "$out"
mkdir -p "$out"
cd "$out"

for hand in gripper2 gripper3; do
  for object in box cylinder sphere torus; do
    "$geomatch" baseline --method random --hand "$hand" --object "$object" --count 38 --seed 3 \
      -o "b_${hand}_${object}.json" >/dev/null
  done
done
"$geomatch" grasps join b_*.json -o grasps.json >/dev/null
"$geomatch" eval --grasps grasps.json -j 2 -o report.json >eval.log 2>&1

# Inside the virtual display: start, send keys, wait for what they do, quit.
cat >drive.sh <<'EOF'
set -euo pipefail
inspector=$1
"$inspector" --grasps grasps.json --report report.json --size 1280x800 --state-file state.json \
  --screenshot shot.png >inspector.log 2>&1 &
pid=$!
wait_for() {  # wait_for <python expression over the summary s> <what>
  for _ in $(seq 1 300); do
    if [ -f state.json ] && python3 -c "import json,sys; s=json.load(open('state.json')); sys.exit(0 if ($1) else 1)" 2>/dev/null; then
      return 0
    fi
    kill -0 $pid 2>/dev/null || { echo "the inspector exited while waiting for: $2"; cat inspector.log; exit 1; }
    sleep 0.2
  done
  echo "timed out waiting for: $2"; cat state.json || true; exit 1
}
key() {  # key <xdotool key>: sends it and waits until the inspector has drawn frames since
  local before
  before=$(python3 -c "import json; print(json.load(open('state.json'))['frame'])")
  xdotool key --delay 80 "$1"
  wait_for "s['frame'] >= $before + 3" "frames after the key $1"
}
wait_for "s['rows'] == 304" "the table of 304 grasps"
win=$(xdotool search --sync --name "GeoMatch Studio inspector" | head -1)
xdotool windowfocus --sync "$win" || true
xdotool mousemove --window "$win" 900 400
key f
wait_for "s['filter']['failures_only'] and s['visible'] < s['rows']" "the failures-only filter"
# J to the next failure, L to where it went wrong (the push or trial that lost it); until one
# still touches the hand there (some have dropped the object while settling).
for _ in $(seq 1 12); do
  key j
  wait_for "'selected' in s and s['selected']['held'] is False and s['recording'] == 'ready'" "a failure's recording"
  key l
  python3 -c "import json,sys; sys.exit(0 if json.load(open('state.json')).get('forces_now', 0) > 0 else 1)" && break
done
xdotool key --delay 80 F12
wait_for "s['message'].startswith('saved ')" "the screenshot"
cp state.json state_final.json
xdotool key --delay 80 ctrl+q
wait $pid
EOF
xvfb-run -a -s "-screen 0 1400x900x24" bash drive.sh "$inspector"

"$check" shot.png 1280 800
python3 - <<'EOF'
import json, sys
s = json.load(open("state_final.json"))
sel, scene = s["selected"], s["scene"]
texts = " | ".join(scene.get("texts", []))
problems = []
if sel["held"] is not False: problems.append("the row shown did not fail")
if not sel["cause"]: problems.append("no cause")
if s["recording"] != "ready" or s.get("frames", 0) < 100: problems.append("no recording")
if "force arrows: 1 cm =" not in texts: problems.append("no force legend: " + texts)
if "trails:" not in texts: problems.append("no trails legend")
if scene["lines"] < 2: problems.append("no trail lines")
if s.get("contacts_now", 0) == 0 or s.get("forces_now", 0) == 0: problems.append("no contacts or forces shown")
why = " ".join(s.get("why", []))
words = {"penetration": "penetration gate", "push": "Lost during the push", "trial": "Lost under gravity",
         "blow-up": "blew up", "error": "error"}
if words.get(sel["cause"], "?") not in why: problems.append("the reason does not name the cause: " + why)
print("shown: #%d %s on %s (%s), cause %s; %s" % (sel["index"], sel["hand"], sel["object"], sel["method"], sel["cause"], why))
print("of %d grasps, %d failures listed; %d frames; at t = %.2f s %s contacts, %s with a force" %
      (s["rows"], s["visible"], s["frames"], s["time"], s.get("contacts_now"), s.get("forces_now")))
if problems:
    print("FAILED: " + "; ".join(problems)); sys.exit(1)
EOF
