#!/usr/bin/env bash
# `slipstep experiment speed|height|sweep` as a user meets it: the bundled Piovan-Byl Fig 7-8
# requests (data/experiments), their JSON, CSV and SVG outputs, the sweep (same summary on 1
# and 2 threads), and bad input (exit 2, the field named on stderr).
# usage: cli_experiment_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
ex=$data/experiments

# The interpreter itself, found once: a version-manager shim (pyenv) costs ~0.5 s a call.
py=$(python3 -c 'import sys; print(sys.executable)')
# json FILE PYTHON-EXPR: the expression, with d = the parsed document, must be true.
json() {
  "$py" - "$1" "$2" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if eval(sys.argv[2]) else 1)
EOF
}
# jsonall FILE DESCRIPTION EXPR [DESCRIPTION EXPR ...]: several `json` checks in one process.
jsonall() {
  local file=$1 line; shift
  while IFS= read -r line; do
    case $line in
      PASS) passes=$((passes + 1)) ;;
      *) echo "FAIL: ${line#FAIL }"; fails=$((fails + 1)) ;;
    esac
  done < <("$py" - "$file" "$@" <<'EOF'
import json, sys
try:
    d = json.load(open(sys.argv[1]))
except Exception as e:
    d = None; print("FAIL %s: %s" % (sys.argv[1], e))
a = sys.argv[2:]
for what, expr in zip(a[0::2], a[1::2]):
    try:
        ok = d is not None and bool(eval(expr))
    except Exception as e:
        ok = False; what += " (%s)" % e
    print("PASS" if ok else "FAIL " + what)
EOF
)
}
# rows FILE N: the CSV has a header and N rows, each with the header's number of cells.
rows() {
  "$py" - "$1" "$2" <<'EOF'
import csv, sys
r = list(csv.reader(open(sys.argv[1])))
sys.exit(0 if len(r) == int(sys.argv[2]) + 1 and all(len(x) == len(r[0]) for x in r) else 1)
EOF
}
wellformed() {  # wellformed FILE: an XML document with an <svg> root
  if command -v xmllint >/dev/null 2>&1; then
    xmllint --noout "$1" 2>/dev/null && grep -q '<svg' "$1"
  else
    "$py" -c 'import sys, xml.etree.ElementTree as E; sys.exit(0 if E.parse(sys.argv[1]).getroot().tag.endswith("svg") else 1)' "$1"
  fi
}

# ---- the paper scenarios: file, subcommand, steps to target (issue 6 / paper; see README) ----
# Fig 7(a) needs 2 steps in the paper; with the 20%-of-l0 limit (l_to <= 1.2 m) the first
# stance reaches up to 2.5134 m/s, so 1 step; with l_to <= 1.1 m (20% of l_act0) it is 2.
run_case() {  # run_case NAME KIND STEPS_TO_TARGET [extra args]
  local name=$1 kind=$2 steps=$3; shift 3
  local tag=$name${1:+_$(echo "$*" | tr -c 'a-z0-9.' '_')}
  expect 0 "$tag" -- experiment "$kind" "$ex/$name.json" -o "$work/$tag.json" --csv "$work/$tag.csv" --svg "$work/$tag.svg" "$@" || return
  jsonall "$work/$tag.json" \
    "$tag: result format" 'd["format"] == "slipstep.experiment/1" and d["regulate"] == "'"$kind"'"' \
    "$tag: completed, held" 'd["status"] == "completed" and d["held"] and d["failed_step"] is None' \
    "$tag: steps_to_target $steps" "d['steps_to_target'] == $steps" \
    "$tag: 12 contract steps" 'len(d["steps"]) == 12 and all(k in s for s in d["steps"] for k in ("apex", "foothold", "touchdown", "alpha_to", "l_to", "takeoff", "next_apex", "achieved", "reachable", "reachable_range", "sensed_ground", "real_ground"))' \
    "$tag: unreachable until the target step" "all(not s['reachable'] for s in d['steps'][:$steps - 1]) and d['steps'][$steps - 1]['on_target']" \
    "$tag: l_to within slip.l_to" 'all(d["slip"]["l_to"]["min"] - 1e-12 <= s["l_to"] <= d["slip"]["l_to"]["max"] + 1e-12 for s in d["steps"])' \
    "$tag: terrain seed recorded" 'd["terrain"]["generator"]["seed"] == 14'
  check "$tag: csv rows" rows "$work/$tag.csv" 12
  check "$tag: svg well-formed" wellformed "$work/$tag.svg"
  contains "$work/$tag.svg" 'class="sensed-ground"' "$tag: sensed ground drawn"
  contains "$work/$tag.svg" 'class="reachable-range"' "$tag: value panel drawn"
  contains "$err" "met after $steps step" "$tag: summary on stderr"
}
run_case speed_fig7a speed 1
run_case speed_fig7a speed 2 --l-to-max 1.1
run_case speed_fig7b speed 1
run_case height_fig8a height 1
run_case height_fig8b height 1
run_case height_fig8b height 3 --l-to-max 1.1
# The terrain is as rough as the paper's: landings more than half a leg off the sensed ground.
check "rough: some |ground_error| > 0.5 m" json "$work/speed_fig7a.json" 'sum(abs(s["ground_error"]) > 0.5 for s in d["steps"]) >= 2'

expect 0 "result on stdout, compact" -- experiment speed "$ex/speed_fig7b.json" --compact --steps 3
contains "$out" '"format":"slipstep.experiment/1"' "stdout document"
expect 1 "target not reached is exit 1" -- experiment speed "$ex/speed_fig7a.json" --target 4.5 --steps 2 -o "$work/far.json"
check "far: not reached, written anyway" json "$work/far.json" 'd["steps_to_target"] is None and not d["reached"]'
echo '{"terrain": {"format": "slipstep.terrain/1", "profile": [[-1, 0], [3, 0]]}, "start": {"apex": {"x": 0, "y": 1.3, "vx": 2}}, "alpha_td": 1.3962634015954636, "target": 2.5, "steps": 5}' >"$work/short.json"
expect 1 "stopped run is exit 1" -- experiment speed "$work/short.json" -o "$work/short_out.json" --csv "$work/short.csv" --svg "$work/short.svg"
check "short: failed step named" json "$work/short_out.json" 'd["status"] == "failed" and d["failure"] == "no_contact" and d["failed_step"]["index"] == len(d["steps"])'
check "short: csv has the completed steps" rows "$work/short.csv" "$("$py" -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["steps"]))' "$work/short_out.json")"
check "short: svg well-formed" wellformed "$work/short.svg"

# ---- sweep ----
expect 0 "sweep --jobs 1" -- experiment sweep "$ex/sweep.json" --jobs 1 -o "$work/sweep1.json" --csv "$work/sweep1.csv"
expect 0 "sweep --jobs 2" -- experiment sweep "$ex/sweep.json" --jobs 2 -o "$work/sweep2.json" --csv "$work/sweep2.csv"
check "sweep: same JSON on 1 and 2 threads" cmp -s "$work/sweep1.json" "$work/sweep2.json"
check "sweep: same CSV on 1 and 2 threads" cmp -s "$work/sweep1.csv" "$work/sweep2.csv"
check "sweep: summary format" json "$work/sweep1.json" 'd["format"] == "slipstep.sweep_summary/1" and d["cells"] == 36 and len(d["runs"]) == 36'
check "sweep: 9 rows, counts add up" json "$work/sweep1.json" \
  'len(d["summary"]) == 9 and all(r["runs"] == 4 and r["succeeded"] == sum(x["success"] for x in d["runs"] if x["target"] == r["target"] and x["sigma"] == r["sigma"]) for r in d["summary"])'
check "sweep: the paper cell (2.5 m/s, sigma 0.3) always succeeds in 1 step" json "$work/sweep1.json" \
  '[r for r in d["summary"] if r["target"] == 2.5 and r["sigma"] == 0.3][0]["success_rate"] == 1 and [r for r in d["summary"] if r["target"] == 2.5 and r["sigma"] == 0.3][0]["max_steps_to_target"] == 1'
check "sweep: csv rows" rows "$work/sweep1.csv" 9
contains "$err" "36 cells on 2 threads" "sweep: summary on stderr"
expect 0 "sweep to stdout, quiet" -- experiment sweep "$ex/sweep.json" --quiet --compact
contains "$out" '"format":"slipstep.sweep_summary/1"' "sweep stdout document"
check "sweep: quiet means no progress lines" bash -c "! grep -q 'cells$' '$err'"
usage_error "slipstep experiment sweep" "--jobs: must be an integer in [1, 1024], got '0'" usage "sweep --jobs 0" -- experiment sweep "$ex/sweep.json" --jobs 0
usage_error "slipstep experiment sweep" "--jobs: must be an integer in [1, 1024], got '-3'" usage "sweep --jobs -3" -- experiment sweep "$ex/sweep.json" --jobs -3

# ---- bad input: exit 2, the field and the rule on stderr ----
bad() {  # bad DESCRIPTION PYTHON-EDIT PATTERN [KIND [BASE]]: edit a copy of a request, expect exit 2
  local what=$1 edit=$2 pattern=$3 kind=${4:-speed} base=${5:-$ex/speed_fig7a.json}
  "$py" - "$base" "$work/bad.json" "$edit" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
exec(sys.argv[3])
json.dump(d, open(sys.argv[2], "w"))
EOF
  expect 2 "$what" -- experiment "$kind" "$work/bad.json" -o "$work/never.json" || return
  contains "$err" "$pattern" "$what: names the field"
}
bad "unknown field" 'd["speed"] = 2.5' "speed: unknown field"
bad "unknown option" 'd["options"]["check_legs"] = False' "options.check_legs: unknown field"
bad "unknown apex field" 'd["start"]["apex"]["z"] = 0' "start.apex.z: unknown field"
bad "wrong type: steps" 'd["steps"] = "12"' "steps: must be an integer"
bad "wrong type: target" 'd["target"] = "fast"' "target: must be a number"
bad "wrong type: option" 'd["options"]["check_leg_clearance"] = "no"' "options.check_leg_clearance: must be true or false"
bad "missing target" 'del d["target"]' "target: is required"
bad "alpha_td in degrees" 'd["alpha_td"] = 80' "alpha_td: must be in (0, pi/2)"
bad "bad slip" 'd["slip"]["k_over_m"] = -1' "slip.k_over_m"
bad "bad generator kind" 'd["generator"]["kind"] = "volcano"' "generator.kind: unknown 'volcano'"
bad "bad generator value" 'd["generator"]["step"] = 0' "generator.step: must be > 0"
bad "generator field of another kind" 'd["generator"]["rise"] = 0.2' "generator.rise: is not read by the gaussian-steps generator"
bad "two terrains" 'd["terrain_file"] = "x.json"' "terrain: give one of"
bad "regulate mismatch" 'pass' "regulate: this request regulates speed" height
bad "missing terrain file" 'del d["generator"]; d["terrain_file"] = "nope.json"' "terrain_file: .*nope.json"
check "no result written on bad input" test ! -e "$work/never.json"
echo 'not json' >"$work/garbage.json"
expect 2 "not JSON" -- experiment speed "$work/garbage.json";  contains "$err" "is not valid JSON" "names the file"
expect 2 "no such request" -- experiment speed "$work/none.json"
usage_error "slipstep experiment" "a subcommand is required: one of speed, height, sweep" list "no experiment kind" -- experiment
usage_error "slipstep experiment speed" "--steps: expected an integer, got '2.5'" usage "--steps not an integer" -- experiment speed "$ex/speed_fig7b.json" --steps 2.5
expect 2 "unwritable output" -- experiment speed "$ex/speed_fig7b.json" --svg /nonexistent/dir/x.svg
contains "$err" "/nonexistent/dir/x.svg" "names the svg path"
# Sweep requests
bad_sweep() {  # bad_sweep DESCRIPTION PYTHON-EDIT PATTERN
  "$py" - "$ex/sweep.json" "$work/bad_sweep.json" "$2" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
exec(sys.argv[3])
json.dump(d, open(sys.argv[2], "w"))
EOF
  expect 2 "sweep: $1" -- experiment sweep "$work/bad_sweep.json" || return
  contains "$err" "$3" "sweep: $1: names the field"
}
bad_sweep "unknown field" 'd["target"] = 2' "target: unknown field"
bad_sweep "bad target" 'd["targets"][1] = -2' "targets\[1\]: must be > 0"
bad_sweep "repeated seed" 'd["seeds"] = [1, 2, 1]' "seeds\[2\]: repeats seeds\[0\]"
bad_sweep "seed twice" 'd["generator"]["seed"] = 3' "generator.seed"
bad_sweep "sigma of stairs" 'd["generator"] = {"kind": "stairs"}' "sigmas: only the gaussian-steps"
bad_sweep "bad generator" 'd["generator"]["length"] = -5' "generator.length"
bad_sweep "no regulate" 'del d["regulate"]' "regulate: is required"

# `terrain generate` reads its flags from the same parameter table.
expect 0 "terrain generate still takes its flags" -- terrain generate gaussian-steps --seed 14 --length 60 --sigma 0.3 --lead-in 2 -o "$work/t.json"
check "generated terrain = the experiments' terrain" json "$work/t.json" 'len(d["profile"]) == '"$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["terrain"]["points"])' "$work/speed_fig7a.json")"

finish
