#!/usr/bin/env bash
# `slipstep model` as a user meets it: each bundled model loads and its report is consistent
# with itself by independent arithmetic (M symmetric with a positive diagonal, T = 1/2 qd' M qd,
# V = m g y_com, total mass = sum of link masses); states from flags; errors name the field.
# usage: cli_model_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
py=$(command -v python3)

for m in tamaddoni3 guo4 garofalo5; do
  expect 0 "$m loads" -- model "$data/models/$m.json" -o "$work/$m.json"
  check "$m report is consistent" "$py" - "$work/$m.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "slipstep.model_report/1"
m, s = d["model"], d["state"]
n = m["nv"]
M = s["M"]
assert len(M) == n and all(len(r) == n for r in M)
for i in range(n):
    assert M[i][i] > 0
    for j in range(n):
        assert abs(M[i][j] - M[j][i]) <= 1e-12 * (1 + abs(M[i][i]))
assert abs(m["total_mass"] - sum(l["mass"] for l in m["links"])) < 1e-12
g = m["gravity"]
assert abs(s["potential_energy"] - m["total_mass"] * g * s["com"]["y"]) < 1e-9 * (1 + abs(s["potential_energy"]))
qd = s["qd"]
T = 0.5 * sum(qd[i] * M[i][j] * qd[j] for i in range(n) for j in range(n))
assert abs(T - s["kinetic_energy"]) < 1e-9 * (1 + T), (T, s["kinetic_energy"])
assert m["slip_template"]["k"] > 0 and m["slip_template"]["l0"] > 0
assert len(s["points"]) == len(m["points"]) and all(len(p["jacobian"]) == 2 for p in s["points"])
PY
done
contains "$work/tamaddoni3.json" '"k": 1000' "Tamaddoni's printed stiffness"
contains "$work/garofalo5.json" '"k": 15696' "Garofalo's printed stiffness"

# A state from flags: the CoM velocity is the CoM Jacobian times qd, computed here.
expect 0 "state from --q/--qd" -- model "$data/models/tamaddoni3.json" --q 0,0,1.2,-0.3,0.4 --qd 0.1,-0.2,1,2,-1 --compact
check "com velocity = J_com qd" "$py" -c '
import json, sys
s = json.load(open(sys.argv[1]))["state"]
J, qd = s["com_jacobian"], s["qd"]
v = [sum(J[r][i] * qd[i] for i in range(len(qd))) for r in range(2)]
assert abs(v[0] - s["com_velocity"]["x"]) < 1e-12 and abs(v[1] - s["com_velocity"]["y"]) < 1e-12
assert s["q"] == [0, 0, 1.2, -0.3, 0.4]
' "$out"
expect 0 "posture by name" -- model "$data/models/guo4.json" --posture touch_down --compact
contains "$out" '"state_from":"posture touch_down"' "posture used"

expect 2 "wrong --q length" -- model "$data/models/garofalo5.json" --q 1,2
contains "$err" "\-\-q: needs 7 values" "names --q and the count"
expect 2 "unknown posture" -- model "$data/models/guo4.json" --posture nope
contains "$err" 'no posture named "nope"' "names the posture"
expect 2 "posture and q" -- model "$data/models/guo4.json" --posture touch_down --q 0,0,0,0,0,0
expect 2 "missing file" -- model "$work/nope.json"
contains "$err" "nope.json" "names the file"
"$py" - "$data/models/tamaddoni3.json" "$work/bad.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["links"][1]["mass"] = -1
json.dump(d, open(sys.argv[2], "w"))
PY
expect 2 "negative mass" -- model "$work/bad.json"
contains "$err" "links\[1\].mass" "names the field"
# --mjcf writes MuJoCo's XML: well-formed, the model's joints and motors, the terrain's ground.
expect 0 "--mjcf with --terrain" -- model "$data/models/guo4.json" --mjcf "$work/guo4.xml" --terrain "$data/terrains/guo4_rough.json" -o "$work/r.json"
check "MJCF is XML with the model's joints, motors and the ground" "$py" - "$work/guo4.xml" "$data/terrains/guo4_rough.json" <<'PY'
import json, sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "mujoco"
joints = [j.get("name") for j in root.iter("joint")]
assert joints[:3] == ["base_x", "base_z", "base_pitch"] and len(joints) == 6, joints
motors = [m.get("name") for m in root.iter("motor")]
assert len(motors) == 3, motors
prof = json.load(open(sys.argv[2]))["profile"]
segments = sum(1 for a, b in zip(prof, prof[1:]) if b[0] > a[0])
ground = [g for g in root.iter("geom") if (g.get("name") or "").startswith("ground_")]
assert len(ground) == segments, (len(ground), segments)
assert root.find("option").get("cone") == "elliptic"
PY
expect 2 "--terrain without --mjcf" -- model "$data/models/guo4.json" --terrain "$data/terrains/guo4_rough.json"
contains "$err" "\-\-terrain: needs --mjcf" "names the flag"
usage_error "slipstep model" "missing MODEL: model document (slipstep.model/1, data/models/*.json)" usage "no model" -- model
usage_error "slipstep model" "--q: expected a number, got '0,x'" usage "--q not numbers" -- model "$data/models/guo4.json" --q 0,x
finish
