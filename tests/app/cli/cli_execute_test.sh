#!/usr/bin/env bash
# `slipstep execute` as a user meets it: plan for the 3-link with "model", execute it, the
# report and the SVG; the same for the 4-link; the plan "model" field; bad input and a degraded run.
# usage: cli_execute_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
model=$data/models/tamaddoni3.json

expect 0 "plan for the model" -- plan "$data/requests/tamaddoni_rough.json" -o "$work/plan.json"
contains "$work/plan.json" '"model"' "plan names its model"
contains "$work/plan.json" '"terrain"' "plan carries its terrain"
contains "$work/plan.json" '"l_to"' "slip has l_to bounds"
# In MuJoCo (the default engine) the 3-link runs every step of this plan with the status of its
# stored report (data/regression/tamaddoni3_rough.report.json); the internal plant tracks it, and
# the runs below that need exit 0 use it.
stored_mj=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["status"])' "$data/regression/tamaddoni3_rough.report.json")
if [ "$stored_mj" = tracked ]; then want_mj=0; else want_mj=1; fi
expect $want_mj "execute in MuJoCo: $stored_mj, as stored" -- execute "$work/plan.json" --model "$model" -o "$work/report_mj.json"
contains "$work/report_mj.json" "\"status\": \"$stored_mj\"" "$stored_mj in MuJoCo"
contains "$work/report_mj.json" '"name": "mujoco"' "MuJoCo is the default engine"
expect 0 "execute tracked" -- execute "$work/plan.json" --model "$model" --engine internal -o "$work/report.json" --svg "$work/exe.svg"
contains "$work/report.json" '"format": "slipstep.execution/1"' "report format"
contains "$work/report.json" '"status": "tracked"' "tracked"
contains "$work/report.json" '"zmp_margin": null' "point foot: no ZMP"
contains "$work/report.json" '"peak_friction_use"' "friction use"
contains "$work/exe.svg" 'com-path' "svg has the CoM path"
contains "$work/exe.svg" 'stick' "svg has stick figures"
contains "$work/exe.svg" 'class="stick-figure' "stick figures grouped"
contains "$work/exe.svg" 'class="step-number"' "steps numbered"
contains "$work/exe.svg" 'class="error-foothold"' "the error panel"
contains "$work/exe.svg" 'class="tolerance"' "the tolerance lines"
lacks "$work/exe.svg" 'class="bad-foothold"' "tracked: no bad foothold"
lacks "$work/exe.svg" 'stick-leg-' "a hopper's figure is one colour"
expect 0 "execute drawn over a range to scale" -- execute "$work/plan.json" --model "$model" --engine internal -o "$work/report_v.json" --svg "$work/exe_v.svg" --svg-x-range 0.1,0.3 --svg-true-aspect
lacks "$work/exe_v.svg" 'vertical scale' "true aspect: no vertical scale note"
usage_error "slipstep execute" "--svg-x-range: must be XMIN,XMAX, two finite numbers [m] with XMIN < XMAX, got '0.3,0.1'" usage \
  "an inverted x range" -- execute "$work/plan.json" --model "$model" --svg "$work/x.svg" --svg-x-range 0.3,0.1
usage_error "slipstep execute" "--svg-x-range: needs --svg" usage "x range without --svg" -- execute "$work/plan.json" --svg-x-range 0,1
expect 0 "stdout" -- execute "$work/plan.json" --model "$model" --engine internal --compact
contains "$out" '"tracked"' "report on stdout"

# Without the corrections the same plan still tracks on the internal plant (the start is on the
# plan); in MuJoCo, over these 1 mm risers, its apex speed then leaves its 3 % (degraded, exit 1).
expect 0 "no correction" -- execute "$work/plan.json" --model "$model" --no-correction --engine internal --compact
expect 1 "no correction in MuJoCo" -- execute "$work/plan.json" --model "$model" --no-correction --compact
contains "$out" '"degraded"' "degraded without the corrections in MuJoCo"

# A plan whose stored numbers disagree with the apex map.
python3 - "$work/plan.json" "$work/bad.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); p["steps"][2]["foothold"]["x"] += 1e-3
json.dump(p, open(sys.argv[2], "w"))
PY
expect 2 "tampered plan" -- execute "$work/bad.json" --model "$model"
contains "$err" "steps\[2\].foothold.x" "names the step and field"
# The plan names its model: without --model it runs on that one; another robot, or a plan made
# for no robot, is refused naming both (issue 14).
expect 0 "the plan's own model" -- execute "$work/plan.json" --engine internal --compact
contains "$out" '"tracked"' "tracked on the plan's own model"
expect 2 "another robot" -- execute "$work/plan.json" --model "$data/models/garofalo5.json"
contains "$err" "made for 'tamaddoni3'" "names the plan's model"; contains "$err" "'garofalo5'" "names the given model"
expect 0 "Fig 6 plan" -- plan "$data/requests/piovan_fig6.json" -o "$work/fig6.json"
expect 2 "a bare-SLIP plan on a robot" -- execute "$work/fig6.json" --model "$model" --terrain "$data/terrains/piovan_fig6.json"
contains "$err" "made for no robot model" "says the plan has no model"; contains "$err" "k/m 1111.11" "gives the model's template"
contains "$err" "k/m 100" "gives the plan's slip"
# A plan written to stdout names its model by an absolute path: executable from anywhere.
expect 0 "plan to stdout" -- plan "$data/requests/tamaddoni_rough.json"
mkdir -p "$work/elsewhere"; cp "$out" "$work/elsewhere/stdout.plan.json"
expect 0 "stdout plan executed from another folder" -- execute "$work/elsewhere/stdout.plan.json" --engine internal --compact
expect 2 "a bare-SLIP plan, no --model" -- execute "$work/fig6.json" --terrain "$data/terrains/piovan_fig6.json"
contains "$err" "\-\-model: is required" "asks for --model"
expect 2 "not a plan" -- execute "$model" --model "$model"
contains "$err" "format" "names format"
usage_error "slipstep execute" "missing PLAN: plan JSON (slipstep.plan/1)" usage "no plan" -- execute --model "$model"
python3 - "$work/plan.json" "$work/noterrain.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); del p["terrain"]
json.dump(p, open(sys.argv[2], "w"))
PY
expect 2 "no terrain" -- execute "$work/noterrain.json" --model "$model"
expect 0 "terrain flag" -- execute "$work/noterrain.json" --model "$model" --terrain "$data/terrains/tamaddoni_rough.json" --engine internal --compact

# Below the 3-link's measured envelope (apexes 0.18-0.19 m; data/envelopes/): from apex 0.168 m
# the planner finds no touch-down angle in the envelope's 81-88 deg past the fifth step.
expect 1 "rough plan low apex stops inside the envelope" -- plan "$data/requests/tamaddoni_rough.json" --y 0.168 -o "$work/rough.json"
contains "$work/rough.json" '"status": "partial"' "partial"
contains "$err" "no touch-down angle reaches them" "says why"
# A plan its robot cannot execute: the 4-link's gaits over 9 flat hops on the internal plant
# (the seventh stance puts the centre of pressure on the heel: a fault).
expect 0 "plan 9 hops of the 4-link" -- plan "$data/requests/guo4_flat.json" --goal 2.2 -o "$work/guo_long.json"
expect 1 "the 4-link's gaits fail on them" -- execute "$work/guo_long.json" --guo-controller gaits --engine internal -o "$work/guo_long_report.json"
contains "$work/guo_long_report.json" '"status": "failed"' "failed"
contains "$work/guo_long_report.json" '"reason": "zmp_outside_foot"' "fault reason"

# The 4-link flat-foot hopper (Guo) by its gaits (--guo-controller gaits): a Guo gait per step,
# optimised on its real sole, on the plan made inside the gaits' window (data/gaits/README.md):
# degraded on both plants.
guo=$data/models/guo4.json
gaits_plan=$data/gaits/guo4_flat.plan.json
expect 0 "plan for the 4-link" -- plan "$data/requests/guo4_flat.json" -o "$work/guo_plan.json"
contains "$work/guo_plan.json" '"sole": {' "the plan knows the model's sole"
expect 1 "execute 4-link on its real sole is out of tolerance" -- execute "$gaits_plan" --model "$guo" --guo-controller gaits -o "$work/guo_report.json" --svg "$work/guo.svg"
contains "$work/guo_report.json" '"status": "degraded"' "4-link degraded"
contains "$work/guo_report.json" '"executor": "guo_shooting"' "4-link executor"
contains "$work/guo_report.json" '"step_length": 0.26' "4-link gait commands"
contains "$work/guo_report.json" 'no lift-off condition F_y(T_st) = 0 (28)' "4-link says what its gaits leave out of the paper's problem"
expect 1 "execute 4-link on the internal plant" -- execute "$gaits_plan" --guo-controller gaits --engine internal -o "$work/guo_internal.json"
contains "$work/guo_internal.json" '"engine": {' "4-link internal report"
contains "$work/guo.svg" 'stick' "4-link svg stick figures"
# Its gaits are the stored ones, found beside the model (data/gaits/guo4.gaits.json): none optimised.
contains "$work/guo_report.json" '"gaits_optimised": 0' "4-link gaits rebuilt from data/gaits"
expect 1 "4-link with the library given" -- execute "$gaits_plan" --guo-controller gaits --gaits "$data/gaits/guo4.gaits.json" -o "$work/guo_report2.json"
check "the same report either way" cmp -s "$work/guo_report.json" "$work/guo_report2.json"
usage_error "slipstep execute" "--gaits and --no-gaits exclude each other" usage "--gaits with --no-gaits" -- \
  execute "$work/guo_plan.json" --gaits "$data/gaits/guo4.gaits.json" --no-gaits
# The 4-link's SLIP executor (the default, --guo-controller slip): the same plan tracked in MuJoCo.
expect 0 "execute the 4-link by SLIP synchronisation" -- execute "$work/guo_plan.json" -o "$work/guo_slip.json"
contains "$work/guo_slip.json" '"executor": "guo_slip_synchronisation"' "4-link SLIP executor"
contains "$work/guo_slip.json" '"status": "tracked"' "4-link SLIP executor tracks"
expect 0 "the same, named" -- execute "$work/guo_plan.json" --guo-controller slip -o "$work/guo_slip2.json"
check "the SLIP executor is the default" cmp -s "$work/guo_slip.json" "$work/guo_slip2.json"
usage_error "slipstep execute" "--guo-controller: must be slip or gaits, not 'pd'" usage "an unknown 4-link controller" -- \
  execute "$work/guo_plan.json" --guo-controller pd
expect 2 "--gaits for the 3-link" -- execute "$work/plan.json" --gaits "$data/gaits/guo4.gaits.json"
contains "$err" "'tamaddoni3' optimises no gaits" "says the 3-link reads no gaits"
echo '{"format": "slipstep.gaits/1", "gaits": [{"key": "0.25"}]}' >"$work/bad.gaits.json"
expect 2 "a broken gait library" -- execute "$work/guo_plan.json" --gaits "$work/bad.gaits.json"
contains "$err" "bad.gaits.json: gaits\[0\].key: must be a string starting with" "names the file, the field and the rule"

# The 5-DOF biped runs a hopping plan with alternating legs (tracked); its alpha_td bound is
# the measured envelope's (the model file names it).
biped=$data/models/garofalo5.json
expect 0 "plan for the biped" -- plan "$data/requests/garofalo5_flat.json" -o "$work/biped_plan.json"
check "biped plan alpha_td within its measured envelope" python3 - "$work/biped_plan.json" "$data/envelopes/garofalo5.envelope.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
lo, hi = json.load(open(sys.argv[2]))["planning"]["alpha_td"]
assert abs(p["slip"]["alpha_td"]["min"] - lo) < 1e-12 and abs(p["slip"]["alpha_td"]["max"] - hi) < 1e-12, p["slip"]["alpha_td"]
assert all(lo - 1e-12 <= s["alpha_td"] <= hi + 1e-12 for s in p["steps"])
PY
# In MuJoCo (the default) the biped's plan is tracked too (its model file's 1 mm feet).
expect 0 "execute biped in MuJoCo tracked" -- execute "$work/biped_plan.json" --model "$biped" -o "$work/biped_mujoco.json" --svg "$work/biped_mujoco.svg"
# The legs of the biped's stick figures in two colours.
contains "$work/biped_mujoco.svg" 'stick-leg-left' "the left leg's links"
contains "$work/biped_mujoco.svg" 'stick-leg-right' "the right leg's links"
lacks "$work/biped_mujoco.svg" 'class="bad-foothold"' "tracked biped: no bad foothold"
contains "$work/biped_mujoco.json" '"status": "tracked"' "biped tracked in MuJoCo"
# A degraded execution's drawing marks the steps out of tolerance and shows the errors against
# the tolerances: the 3-link's ponds case in MuJoCo (apex speed 3.2 % off at step 7).
expect 1 "execute the 3-link's ponds plan in MuJoCo degraded" -- execute "$data/regression/tamaddoni3_water.plan.json" \
  --model "$data/models/tamaddoni3.json" -o "$work/t3_water.json" --svg "$work/t3_water.svg"
contains "$work/t3_water.svg" 'class="bad-foothold"' "degraded: bad footholds marked"
contains "$work/t3_water.svg" 'class="error-apex-speed out-of-tolerance"' "the speed error outside its tolerance"
contains "$work/t3_water.json" '"status": "degraded"' "degraded in MuJoCo"
contains "$work/biped_mujoco.json" '"name": "mujoco"' "the report names its engine"
contains "$work/biped_mujoco.json" '"version": "2.2.2"' "and its version"
contains "$work/biped_mujoco.json" '"solref": \[' "and its contact parameters"
expect 0 "execute biped internal tracked" -- execute "$work/biped_plan.json" --model "$biped" --engine internal -o "$work/biped_report.json" --svg "$work/biped.svg"
contains "$work/biped_report.json" '"status": "tracked"' "biped tracked"
contains "$work/biped_report.json" '"executor": "biped_running"' "biped executor"
contains "$work/biped_report.json" '"name": "internal"' "the internal engine named"
usage_error "slipstep execute" "--engine: must be mujoco or internal, not 'bullet'" usage "an unknown engine" -- \
  execute "$work/biped_plan.json" --engine bullet
check "biped report: footholds within 2 % of l0, touch-down leg 0.97 m, normal force > 0" python3 - "$work/biped_report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert len(r["steps"]) >= 3
for s in r["steps"]:
    assert s["foothold"]["error_rel_l0"] < 0.02 and not s["foothold"]["forbidden"], s["foothold"]
    assert abs(s["l_td_achieved"] - 0.97) < 1e-6, s["l_td_achieved"]
    assert s["min_normal_force"] > 0
PY
contains "$work/biped.svg" 'stick' "biped svg stick figures"

# The plan "model" field.
echo '{"terrain_file": "'"$data"'/terrains/tamaddoni_flat.json", "model": "'"$model"'", "slip": {"k_over_m": 100}, "start": {"apex": {"x": 0, "y": 0.172, "vx": 0.3}}, "goal": {"x": 0.3}}' >"$work/both.json"
expect 2 "slip and model" -- plan "$work/both.json"; contains "$err" "model: give slip or model, not both" "names model"
echo '{"terrain_file": "'"$data"'/terrains/tamaddoni_flat.json", "model": "nope.json", "start": {"apex": {"x": 0, "y": 0.172, "vx": 0.3}}, "goal": {"x": 0.3}}' >"$work/nomodel.json"
expect 2 "missing model file" -- plan "$work/nomodel.json"; contains "$err" "model" "names model"; contains "$err" "nope.json" "names the file"

# Plan, execute, replan: the report lists the replans; --horizon needs --replan.
expect 0 "replan" -- execute "$work/plan.json" --model "$model" --replan --horizon 0.5 --engine internal -o "$work/replan.json"
contains "$work/replan.json" '"replans"' "closed loop: the report lists the replans"
contains "$work/replan.json" '"foothold_shift"' "each replan says how far the foothold moved"
lacks "$work/report.json" '"replans"' "open loop: no replans"
expect 2 "horizon without replan" -- execute "$work/plan.json" --model "$model" --horizon 0.5
contains "$err" "--horizon: needs --replan" "says why"
expect 2 "horizon too short" -- execute "$work/plan.json" --model "$model" --replan --horizon 0.2
contains "$err" "must be >= 0.5 m" "says the rule"
# The 3-link's foot clearance: 0 flies the plain profiles (every flight_lift 0); the range is checked.
expect 0 "no foot clearance" -- execute "$work/plan.json" --engine internal --foot-clearance 0 -o "$work/plain.json"
check "flight_lift: 0 with --foot-clearance 0, a number by default" python3 - "$work/plain.json" "$work/report.json" <<'PY'
import json, sys
plain, default = (json.load(open(f)) for f in sys.argv[1:3])
assert all(s["flight_lift"] == 0 for s in plain["steps"]), [s["flight_lift"] for s in plain["steps"]]
assert all(isinstance(s["flight_lift"], (int, float)) for s in default["steps"]), [s["flight_lift"] for s in default["steps"]]
PY
expect 2 "foot clearance too large" -- execute "$work/plan.json" --foot-clearance 0.1
contains "$err" "--foot-clearance: must be in .0, 0.05. m" "says the rule"
# The executed motion: CSV or JSON by extension, at the chosen rate.
expect 0 "trajectory as CSV" -- execute "$work/plan.json" --engine internal --trajectory "$work/motion.csv" --trajectory-rate 50 -o "$work/r.json"
contains "$work/motion.csv" "^t,step,phase,q.base_x,q.base_y,q.base_theta," "the CSV header names the coordinates"
contains "$work/motion.csv" ",com.x,com.y,com.vx,com.vy$" "and ends with the CoM"
check "50 samples a second over the run" python3 -c "
import csv, json
rows = list(csv.DictReader(open('$work/motion.csv')))
duration = json.load(open('$work/r.json'))['totals']['duration']
assert abs(len(rows) - duration * 50) <= 2, (len(rows), duration)
assert {r['phase'] for r in rows} <= {'flight', 'stance', 'release'} and 'stance' in {r['phase'] for r in rows}
"
expect 0 "trajectory as JSON" -- execute "$work/plan.json" --engine internal --trajectory "$work/motion.json" --trajectory-rate 20 --compact
contains "$work/motion.json" '"format":"slipstep.trajectory/1"' "the JSON form"
expect 2 "trajectory of another kind" -- execute "$work/plan.json" --trajectory "$work/motion.txt"
contains "$err" "--trajectory: must name a .csv or a .json file" "names the rule"
expect 2 "trajectory rate too high" -- execute "$work/plan.json" --trajectory "$work/m.csv" --trajectory-rate 5000
contains "$err" "--trajectory-rate: must be in (0, 1000]" "names the range"
finish
