#!/usr/bin/env bash
# `slipstep execute` as a user meets it: plan for the 3-link with "model", execute it, the
# report and the SVG; the plan "model" field; bad input and a degraded run.
# usage: cli_execute_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
model=$data/models/tamaddoni3.json

expect 0 "plan for the model" -- plan "$data/requests/tamaddoni_flat.json" -o "$work/plan.json"
contains "$work/plan.json" '"model"' "plan names its model"
contains "$work/plan.json" '"terrain"' "plan carries its terrain"
contains "$work/plan.json" '"l_to"' "slip has l_to bounds"
expect 0 "execute tracked" -- execute "$work/plan.json" --model "$model" -o "$work/report.json" --svg "$work/exe.svg"
contains "$work/report.json" '"format": "slipstep.execution/1"' "report format"
contains "$work/report.json" '"status": "tracked"' "tracked"
contains "$work/report.json" '"zmp_margin": null' "point foot: no ZMP"
contains "$work/report.json" '"peak_friction_use"' "friction use"
contains "$work/exe.svg" 'com-path' "svg has the CoM path"
contains "$work/exe.svg" 'stick' "svg has stick figures"
expect 0 "stdout" -- execute "$work/plan.json" --model "$model" --compact
contains "$out" '"tracked"' "report on stdout"

# Without the corrections the same plan still tracks (the start is on the plan).
expect 0 "no correction" -- execute "$work/plan.json" --model "$model" --no-correction --compact

# A plan whose stored numbers disagree with the apex map.
python3 - "$work/plan.json" "$work/bad.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); p["steps"][2]["foothold"]["x"] += 1e-3
json.dump(p, open(sys.argv[2], "w"))
PY
expect 2 "tampered plan" -- execute "$work/bad.json" --model "$model"
contains "$err" "steps\[2\].foothold.x" "names the step and field"
expect 2 "missing model" -- execute "$work/plan.json"
expect 2 "not a plan" -- execute "$model" --model "$model"
contains "$err" "format" "names format"
python3 - "$work/plan.json" "$work/noterrain.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); del p["terrain"]
json.dump(p, open(sys.argv[2], "w"))
PY
expect 2 "no terrain" -- execute "$work/noterrain.json" --model "$model"
expect 0 "terrain flag" -- execute "$work/noterrain.json" --model "$model" --terrain "$data/terrains/tamaddoni_flat.json" --compact

# A plan the 3-link cannot execute: apex 0.172 on the rough terrain (the foot hits a 0.7 mm riser).
expect 0 "rough plan low apex" -- plan "$data/requests/tamaddoni_rough.json" --y 0.172 -o "$work/rough.json"
expect 1 "rough low apex fails" -- execute "$work/rough.json" --model "$model" -o "$work/rough_report.json"
contains "$work/rough_report.json" '"status": "failed"' "failed"
contains "$work/rough_report.json" '"reason"' "fault reason"

# The plan "model" field.
echo '{"terrain_file": "'"$data"'/terrains/tamaddoni_flat.json", "model": "'"$model"'", "slip": {"k_over_m": 100}, "start": {"apex": {"x": 0, "y": 0.172, "vx": 0.3}}, "goal": {"x": 0.3}}' >"$work/both.json"
expect 2 "slip and model" -- plan "$work/both.json"; contains "$err" "model: give slip or model, not both" "names model"
echo '{"terrain_file": "'"$data"'/terrains/tamaddoni_flat.json", "model": "nope.json", "start": {"apex": {"x": 0, "y": 0.172, "vx": 0.3}}, "goal": {"x": 0.3}}' >"$work/nomodel.json"
expect 2 "missing model file" -- plan "$work/nomodel.json"; contains "$err" "model" "names model"; contains "$err" "nope.json" "names the file"

finish
