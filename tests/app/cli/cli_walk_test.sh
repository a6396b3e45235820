#!/usr/bin/env bash
# `slipstep walk` as a user meets it (issue 9): the bundled walk requests run; the CSV obeys
# the model's own physics by independent arithmetic (energy from the CoM state and the spring
# forces, |f| = k |l0 - l|; the feedback-linearised CoM accelerates as the SLIP of eq 17, checked
# by finite differences of the sampled velocity; the energy error decays as exp(-k_E t), eq 15);
# the SVG has its four panels; bad requests name the field.
# usage: cli_walk_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$(cd "$2" && pwd)
source "$(dirname "$0")/cli_lib.sh"
py=$(command -v python3)
walks=$data/walks

# The template alone: conservative, so its energy from the CSV stays at E = 824 J.
expect 0 "SLIP template walks" -- walk "$walks/slip_table1.json" -o "$work/slip.json" --csv "$work/slip.csv" --svg "$work/slip.svg"
check "template energy from the CSV is conserved" "$py" - "$work/slip.json" "$work/slip.csv" <<'PY'
import csv, json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "slipstep.walk/1" and d["status"] == "walked" and d["controller"] == "slip"
m, g, k = d["slip"]["mass"], d["slip"]["gravity"], d["slip"]["k"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) > 1000
for r in rows:
    v2 = float(r["com_vx"]) ** 2 + float(r["com_vy"]) ** 2
    fl = float(r["force_left_x"]) ** 2 + float(r["force_left_y"]) ** 2
    fr = float(r["force_right_x"]) ** 2 + float(r["force_right_y"]) ** 2
    e = 0.5 * m * v2 + m * g * float(r["com_y"]) + (fl + fr) / (2 * k)
    assert abs(e - 824.0) < 1e-6, (r["t"], e)
    assert abs(e - float(r["energy"])) < 1e-6
# Every VLO crossing repeats the fixed point it reports (it is one).
fp = d["slip_fixed_point"]
assert fp["converged"] and all(abs(e["abs"]) < 1 for e in fp["eigenvalues"])
for c in d["vlo"]:
    assert abs(c["height"] - fp["height"]) < 1e-8 and abs(c["velocity_angle"] - fp["velocity_angle"]) < 1e-8
PY
contains "$work/slip.svg" 'slipstep-plot-area-section' "the SVG has the section panel"
contains "$work/slip.svg" 'slip-fixed-point' "the SVG marks the SLIP fixed point"

# The basin (a coarse grid): a cell it calls converged, walked from there as a start, ends at
# the fixed point; a cell it calls flight, walked, leaves the ground (exit 1, status failed).
cat >"$work/basin.json" <<EOF
{"model": "$data/models/garofalo5.json", "controller": "slip", "steps": 2,
 "basin": {"height_min": 0.93, "height_max": 0.99, "n_height": 7, "angle_min": -0.3, "angle_max": 0.3, "n_angle": 7,
           "max_steps": 60, "tolerance": 1e-3}}
EOF
expect 0 "basin of the template" -- walk "$work/basin.json" -o "$work/basin.out.json" --svg "$work/basin.svg"
contains "$work/basin.svg" 'basin-cell' "the SVG draws the basin"
"$py" - "$work/basin.out.json" "$data/models/garofalo5.json" "$work" <<'PY' || { echo "FAIL: basin cells to re-walk"; fails=$((fails + 1)); }
import json, sys
d = json.load(open(sys.argv[1])); b = d["basin"]
assert 0 < b["converged"] < b["cells"], b["converged"]
pick = {}
for i, row in enumerate(b["outcomes"]):
    for k, o in enumerate(row):
        h = b["height_min"] + i * (b["height_max"] - b["height_min"]) / (b["n_height"] - 1)
        a = b["angle_min"] + k * (b["angle_max"] - b["angle_min"]) / (b["n_angle"] - 1)
        if abs(h - d["slip_fixed_point"]["height"]) < 0.005 and abs(a - d["slip_fixed_point"]["velocity_angle"]) < 0.05: continue
        pick.setdefault(o, (h, a))
assert "converged" in pick and "flight" in pick, pick.keys()
for o in ("converged", "flight"):
    h, a = pick[o]
    json.dump({"model": sys.argv[2], "controller": "slip", "steps": b["max_steps"], "t_max": 600,
               "start": {"height": h, "velocity_angle": a}}, open("%s/cell_%s.json" % (sys.argv[3], o), "w"))
PY
expect 0 "re-walk a converged cell" -- walk "$work/cell_converged.json" -o "$work/cell_c.out.json"
check "it comes within the tolerance of the fixed point and keeps closing in" "$py" -c '
import json, sys
d = json.load(open(sys.argv[1])); fp = d["slip_fixed_point"]
dist = [max(abs(c["height"] - fp["height"]), abs(c["velocity_angle"] - fp["velocity_angle"])) for c in d["vlo"]]
assert min(dist) < 1e-3, min(dist)
assert max(dist[-10:]) < 0.5 * max(dist[:10]), (dist[:10], dist[-10:])' "$work/cell_c.out.json"
expect 1 "re-walk a flight cell" -- walk "$work/cell_flight.json" -o "$work/cell_f.out.json"
contains "$work/cell_f.out.json" '"fault": "flight' "it leaves the ground"

# A touch-down loss put back by the energy control: between touch-downs E_d - E decays as
# exp(-k_E t) (eq 15), fitted here from the CSV.
expect 0 "template with loss and energy control" -- walk "$walks/slip_loss_energy_control.json" -o "$work/loss.json" --csv "$work/loss.csv"
check "energy error decays with time constant 1/k_E" "$py" - "$work/loss.json" "$work/loss.csv" <<'PY'
import csv, json, math, sys
d = json.load(open(sys.argv[1]))
kE, Ed = d["k_E"], d["energy_desired"]
rows = [(float(r["t"]), float(r["energy"])) for r in csv.DictReader(open(sys.argv[2]))]
tds = [i["t"] for i in d["impacts"]]
assert len(tds) >= 5 and all(i["energy_lost"] > 0 for i in d["impacts"])
slopes = []
for a, b in zip(tds, tds[1:]):
    seg = [(t, e) for t, e in rows if a + 0.01 < t < b - 0.01]
    if len(seg) < 20: continue
    (t0, e0), (t1, e1) = seg[0], seg[-1]
    slopes.append(math.log((Ed - e1) / (Ed - e0)) / (t1 - t0))
assert len(slopes) >= 4
for s in slopes:
    assert abs(s + kE) < 1e-3 * kE, slopes
PY

# The robot under feedback linearisation (3 steps): its CoM accelerates as the SLIP of eq 17
# with k_E = 0, (f_L + f_R)/m + g0, by central differences of the sampled CoM velocity.
expect 0 "FL robot walks 3 steps" -- walk "$walks/fl_no_energy_control.json" --steps 3 -o "$work/fl.json" --csv "$work/fl.csv" --svg "$work/fl.svg"
check "FL closed loop reproduces the SLIP acceleration" "$py" - "$work/fl.json" "$work/fl.csv" <<'PY'
import csv, json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "walked" and d["steps_completed"] == 3 and d["model"] == "garofalo5"
m, g, k = d["slip"]["mass"], d["slip"]["gravity"], d["slip"]["k"]
rows = list(csv.DictReader(open(sys.argv[2])))
f = lambda r, c: float(r[c])
impacts = [i["t"] for i in d["impacts"]]
errs = []
for a, b, c in zip(rows, rows[1:], rows[2:]):
    if not (a["support"] == b["support"] == c["support"]): continue
    if any(f(a, "t") - 0.003 < t < f(c, "t") + 0.003 for t in impacts): continue
    h = f(c, "t") - f(a, "t")
    for ax in ("x", "y"):
        acc = (f(c, "com_v" + ax) - f(a, "com_v" + ax)) / h
        want = (f(b, "spring_left_" + ax) + f(b, "spring_right_" + ax)) / m - (g if ax == "y" else 0.0)
        errs.append(abs(acc - want))
    # The SLIP energy it reports, recomputed from the state and the spring forces.
    v2 = f(b, "com_vx") ** 2 + f(b, "com_vy") ** 2
    sp = sum(f(b, "spring_%s_%s" % (l, ax)) ** 2 for l in ("left", "right") for ax in ("x", "y"))
    e = 0.5 * m * v2 + m * g * f(b, "com_y") + sp / (2 * k)
    assert abs(e - f(b, "slip_energy")) < 1e-6 * e, (b["t"], e, b["slip_energy"])
errs.sort()
assert len(errs) > 2000
assert errs[len(errs) // 2] < 1e-3 and errs[int(0.98 * len(errs))] < 2e-2, (errs[len(errs) // 2], errs[int(0.98 * len(errs))])
# Without energy control each impact's loss stays lost: the SLIP energy only falls.
loss = sum(i["energy_lost"] for i in d["impacts"])
assert loss > 0 and d["energy"]["final"] < 824.0 - 0.5 * loss
PY
contains "$work/fl.svg" 'robot-com' "the robot's CoM is drawn"

# Flags override the request; exit 1 is a run that falls, not bad input.
expect 0 "--controller and --steps" -- walk "$walks/mp_energy_control.json" --controller feedback_linearisation --steps 2 --compact
contains "$out" '"controller":"feedback_linearisation"' "the flag chose the controller"

# Bad input names the field and exits 2.
echo '{"controller": "slip", "stepz": 3}' >"$work/typo.json"
expect 2 "unknown field" -- walk "$work/typo.json"
contains "$err" 'stepz: unknown field' "names the unknown field"
echo '{"controller": "hop"}' >"$work/ctl.json"
expect 2 "unknown controller" -- walk "$work/ctl.json"
contains "$err" 'controller: unknown' "names the controller"
echo '{"controller": "feedback_linearisation"}' >"$work/nomodel.json"
expect 2 "robot walk without a model" -- walk "$work/nomodel.json"
contains "$err" 'model: is required' "names the model"
printf '{"model": "%s", "k_E": -1}\n' "$data/models/garofalo5.json" >"$work/ke.json"
expect 2 "negative k_E" -- walk "$work/ke.json"
contains "$err" 'k_E: must be in' "names k_E"
printf '{"model": "%s", "start": {"height": 0.5, "velocity_angle": 0}}\n' "$data/models/garofalo5.json" >"$work/low.json"
expect 2 "a start the energy cannot reach" -- walk "$work/low.json"
contains "$err" 'start' "names the start"
printf '{"model": "%s", "pushes": [{"t_start": 1, "duration": 0.1, "force": [1]}]}\n' "$data/models/garofalo5.json" >"$work/push.json"
expect 2 "push force of one component" -- walk "$work/push.json"
contains "$err" 'pushes\[0\].force' "names the push force"
printf '{"model": "%s"}\n' "$data/models/tamaddoni3.json" >"$work/hopper.json"
expect 2 "a model that is not the biped" -- walk "$work/hopper.json"
contains "$err" 'model' "names the model"
printf '{"model": "%s", "basin": {}}\n' "$data/models/garofalo5.json" >"$work/rbasin.json"
expect 2 "basin for a robot walk" -- walk "$work/rbasin.json"
contains "$err" 'basin: applies to controller' "names the basin"
echo 'not json' >"$work/bad.json"
expect 2 "not JSON" -- walk "$work/bad.json"
usage_error "slipstep walk" "unknown option '--stepz'; did you mean '--steps'?" usage "misspelt flag" -- walk "$walks/slip_table1.json" --stepz 3
# The 30-step robot walk's SVG: 1.1 MB when every 1 ms sample was drawn to 0.01 px; drawn
# within a third of a pixel it stays under 64 kB (issue 20 part 4).
expect 0 "FL robot walks 30 steps" -- walk "$walks/fl_energy_control.json" -o "$work/fl30.json" --svg "$work/fl30.svg"
check "30-step walk SVG under 64 kB (is $(stat -c %s "$work/fl30.svg" 2>/dev/null) bytes)" test "$(stat -c %s "$work/fl30.svg")" -lt 65536
contains "$work/fl30.svg" 'slipstep-plot-area-section' "the 30-step SVG has the section panel"

finish
