#!/usr/bin/env bash
# `slipstep plan` as a user meets it: the bundled Fig 6 request, flags, errors.
# usage: cli_plan_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
py=$(command -v python3)

expect 0 "fig6 request" -- plan "$data/requests/piovan_fig6.json" -o "$work/plan.json" --svg "$work/plan.svg"
contains "$work/plan.json" '"format": "slipstep.plan/1"' "plan format"
contains "$work/plan.json" '"status": "reached"' "reached"
contains "$work/plan.json" '"next_apex"' "steps listed"
contains "$work/plan.svg" '<svg' "svg written"
contains "$err" "reached" "summary on stderr"
for a in graph algorithm1 ompl:rrt ompl:kpiece ompl:sst; do
  expect 0 "algorithm $a" -- plan "$data/requests/piovan_fig6.json" --algorithm "$a" --time-limit 2 --compact
  contains "$out" "\"algorithm\":\"$a\"" "$a named in stats"
done
expect 0 "flags only" -- plan --terrain "$data/terrains/water.json" --x 0.8 --y 1.3 --vx 2.5 --goal 19 --compact
expect 1 "unreachable goal is not an error" -- plan --terrain "$data/terrains/water.json" --x 0.8 --y 0.9 --vx 3 --goal 19 --compact
contains "$out" '"status":"infeasible"\|"status":"partial"' "status says why"
expect 2 "bad algorithm" -- plan "$data/requests/piovan_fig6.json" --algorithm astar
contains "$err" "planner.algorithm: unknown 'astar'" "names the field"
expect 2 "bad gait" -- plan "$data/requests/piovan_fig6.json" --gait hopping
usage_error "slipstep plan" "unknown option '--goall'; did you mean '--goal'?" usage "misspelt flag" -- plan "$data/requests/piovan_fig6.json" --goall 3
usage_error "slipstep plan" "REQUEST: no such file: $work/none.json" usage "no such request" -- plan "$work/none.json"
expect 2 "bad resolution" -- plan "$data/requests/piovan_fig6.json" --resolution 0.0001
contains "$err" "planner.resolution" "names resolution"
expect 2 "bad riser clearance" -- plan "$data/requests/piovan_fig6.json" --riser-clearance -1
contains "$err" "planner.riser_clearance: must be in \[0, 100\]" "names the riser clearance and its range"
expect 0 "riser clearance echoed" -- plan "$data/requests/tamaddoni_rough.json" --riser-clearance 3 --compact
contains "$out" '"riser_clearance":3' "the plan echoes its riser clearance"
expect 2 "bad drop clearance" -- plan "$data/requests/guo4_rough.json" --drop-clearance 101
contains "$err" "planner.drop_clearance: must be in \[0, 100\]" "names the drop clearance and its range"
expect 0 "drop clearance echoed" -- plan "$data/requests/guo4_rough.json" --drop-clearance 1.5 --compact
contains "$out" '"drop_clearance":1.5' "the plan echoes its drop clearance"
# A flat-footed model's sole reaches the planner (planner.sole); a request may give its own.
expect 0 "a flat foot's plan" -- plan "$data/requests/guo4_flat.json" --compact
contains "$out" '"sole":{"back":0.05,"front":0.15,"rise":0.0}' "the plan echoes the model's sole"
sole_req() { sed "s#\.\./#$data/#; s#\"time_limit\": 5.0}#\"time_limit\": 5.0, \"sole\": $1}#" "$data/requests/guo4_flat.json" >"$work/sole.json"; }
sole_req '{"back": 0.05, "front": 0.1, "rise": 0.002}'
expect 0 "a sole given" -- plan "$work/sole.json" --compact
contains "$out" '"sole":{"back":0.05,"front":0.1,"rise":0.002}' "the request's sole wins over the model's"
sole_req '{"back": -0.05, "front": 0.15}'
expect 2 "a negative heel" -- plan "$work/sole.json"
contains "$err" "planner.sole.back: must be in \[0, 1\] m" "names the heel and its range"
sole_req '{"back": 0.05, "front": 0.15, "toe": 1}'
expect 2 "an unknown sole field" -- plan "$work/sole.json"
contains "$err" "planner.sole" "names the sole"
contains "$err" "toe" "names the unknown field"
sole_req '{"front": 0.15}'
expect 2 "a sole without its heel" -- plan "$work/sole.json"
contains "$err" "planner.sole: needs back and front" "says what a sole needs"
expect 2 "goal behind" -- plan "$data/requests/piovan_fig6.json" --goal 0
contains "$err" "goal.x" "names goal"
expect 2 "no terrain" -- plan --x 0 --y 1.4 --vx 3 --goal 10
contains "$err" "terrain: is required" "names terrain"
echo '{"terrain_file": "nope.json", "start": {"apex": {"x": 0, "y": 1.4, "vx": 3}}, "goal": {"x": 5}}' >"$work/req.json"
expect 2 "missing terrain file" -- plan "$work/req.json";  contains "$err" "nope.json" "names the file"
echo '{"terrain_file": "'"$data"'/terrains/water.json", "model": "robot.json", "start": {"apex": {"x": 0, "y": 1.4, "vx": 3}}, "goal": {"x": 5}}' >"$work/req2.json"
expect 2 "model not yet" -- plan "$work/req2.json";  contains "$err" "model" "names model"

# The SLIP's motion through every phase, CSV or JSON by extension.
expect 0 "plan trajectory" -- plan "$data/requests/piovan_fig6.json" -o "$work/p6.json" --trajectory "$work/p6.csv" --trajectory-rate 20
contains "$work/p6.csv" "^t,step,phase,com.x,com.y,com.vx,com.vy,leg.length,leg.angle,foot.x,foot.y,actuator$" "the CSV header"
check "every phase, 20 samples a second" python3 -c "
import csv, json
rows = list(csv.DictReader(open('$work/p6.csv')))
plan = json.load(open('$work/p6.json'))
total = sum(s['t_descent'] + s['t_stance'] + s['t_ascent'] for s in plan['steps'])
assert abs(len(rows) - total * 20) <= 2, (len(rows), total)
assert {r['phase'] for r in rows} == {'descent', 'stance', 'ascent'}
assert abs(float(rows[-1]['com.x']) - plan['steps'][-1]['next_apex']['x']) < 1e-9
"
expect 0 "plan trajectory as JSON" -- plan "$data/requests/piovan_fig6.json" --trajectory "$work/p6t.json" --compact
contains "$work/p6t.json" '"format":"slipstep.plan_trajectory/1"' "the JSON form"
expect 2 "plan trajectory of another kind" -- plan "$data/requests/piovan_fig6.json" --trajectory "$work/p6.txt"
contains "$err" "--trajectory: must name a .csv or a .json file" "names the rule"

# The drawing's view (issue 20 part 4): an x range (the axis exactly that range, the flag's
# rules in its own words), true aspect (no "vertical scale" note), a biped's legs in two colours.
expect 0 "plan drawn over a range to scale" -- plan "$data/requests/piovan_fig6.json" -o "$work/p6v.json" --svg "$work/p6v.svg" --svg-x-range 4,12.5 --svg-true-aspect
lacks "$work/p6v.svg" 'vertical scale' "true aspect: no vertical scale note"
check "the x axis is exactly 4..12.5 m" "$py" -c '
import re, sys
s = open(sys.argv[1]).read()
panel = s.split("<svg x=")[1]  # the plan panel
ticks = [float(t) for t in re.findall(r"text-anchor=\"middle\" class=\"tick-label\">([-0-9.]+)<", panel)]
assert ticks and min(ticks) >= 4 and max(ticks) <= 12.5, ticks' "$work/p6v.svg"
expect 0 "a negative XMIN after =" -- plan "$data/requests/piovan_fig6.json" -o "$work/p6n.json" --svg "$work/p6n.svg" --svg-x-range=-0.5,3
expect 0 "a negative XMIN as the next word" -- plan "$data/requests/piovan_fig6.json" -o "$work/p6n.json" --svg "$work/p6n.svg" --svg-x-range -0.5,3
for bad in 5,1 3,3 abc 1, ,2 1,2,3 1,nan 1,inf "1 ,2"; do
  usage_error "slipstep plan" "--svg-x-range: must be XMIN,XMAX, two finite numbers [m] with XMIN < XMAX, got '$bad'" usage \
    "x range '$bad'" -- plan "$data/requests/piovan_fig6.json" --svg "$work/bad.svg" --svg-x-range "$bad"
done
usage_error "slipstep plan" "--svg-x-range: needs --svg" usage "x range without --svg" -- plan "$data/requests/piovan_fig6.json" --svg-x-range 0,1
usage_error "slipstep plan" "--svg-true-aspect: needs --svg" usage "true aspect without --svg" -- plan "$data/requests/piovan_fig6.json" --svg-true-aspect
expect 0 "biped plan drawn" -- plan "$data/requests/garofalo5_rough.json" -o "$work/g5.json" --svg "$work/g5.svg"
contains "$work/g5.svg" 'class="leg leg-left"' "the biped's left legs"
contains "$work/g5.svg" 'class="leg leg-right"' "the biped's right legs"
expect 0 "hopper plan drawn" -- plan "$data/requests/tamaddoni_rough.json" -o "$work/t3.json" --svg "$work/t3.svg"
contains "$work/t3.svg" 'class="leg"' "the hopper's legs"
lacks "$work/t3.svg" 'leg-left' "a hopper has no left leg"

finish
