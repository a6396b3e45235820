#!/usr/bin/env python3
"""The README's walking table (Garofalo-Ott), recomputed by `slipstep walk` and held to the
precision it prints.

Each claim is a README fragment with its numbers in braces; the fragment must appear in the
README as written (so the README cannot change without this check), and each number must equal
what the walks give at its printed precision (half a unit of its last digit). The walks are the
bundled requests of data/walks/ or small variations of them written here (more steps, another
k_E, a push); the robot's settled gait is the mean of the VLO crossings 60-99 of a 100-step walk.

usage: check_readme_walking.py SLIPSTEP README.md DATA_DIR WORK_DIR
"""
import json
import math
import os
import re
import subprocess
import sys

slipstep, readme_path, data, work = sys.argv[1:5]
data = os.path.abspath(data)
os.makedirs(work, exist_ok=True)
readme = re.sub(r"\s+", " ", open(readme_path).read())
failures = []


def walk(name, request=None, base=None, **overrides):
    """Runs a walk (a bundled request, optionally with overrides) and returns its result."""
    if base is not None:
        req = json.load(open(os.path.join(data, "walks", base)))
        req["model"] = os.path.join(data, "models", "garofalo5.json")
        req.update(overrides)
        path = os.path.join(work, name + ".request.json")
        json.dump(req, open(path, "w"))
    else:
        path = os.path.join(data, "walks", request)
    out = os.path.join(work, name + ".json")
    run = subprocess.run([slipstep, "walk", path, "-o", out], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if run.returncode not in (0, 1):  # 1: walked and failed, a result all the same
        sys.exit("FAIL: slipstep walk %s exited %d: %s" % (path, run.returncode, run.stderr.strip()))
    return json.load(open(out))


def half_unit(text):
    frac = text.split(".")[1] if "." in text else ""
    return 0.5 * 10.0 ** (-len(frac))


def claim(fragment, *values):
    """fragment: README text with {number} placeholders, one per value (in order)."""
    before = len(failures)
    numbers = re.findall(r"\{([^}]*)\}", fragment)
    text = re.sub(r"\{([^}]*)\}", r"\1", fragment)
    if text not in readme:
        failures.append("README lacks %r" % text)
        return
    if len(numbers) != len(values):
        failures.append("%r: %d numbers in braces, %d values given (the check itself is wrong)" %
                        (text, len(numbers), len(values)))
        return
    for printed, value in zip(numbers, values):
        if isinstance(value, str) or isinstance(printed, str) and not re.fullmatch(r"-?[\d.]+", printed):
            ok = str(value) == printed
        else:
            ok = value is not None and math.isfinite(value) and abs(value - float(printed)) <= half_unit(printed) * (1 + 1e-9)
        if not ok:
            failures.append("%r: README says %s, the walk gives %r" % (text, printed, value))
    print("ok  " if len(failures) == before else "BAD ", text)


def settled(r, lo=60, hi=100):
    v = r["vlo"][lo:hi]
    if len(v) < hi - lo:
        failures.append("%s walk: %d VLO crossings, need %d" % (r.get("controller"), len(r["vlo"]), hi))
        return {"h": math.nan, "a": math.nan, "e": math.nan, "h_lo": math.nan, "h_hi": math.nan,
                "a_lo": math.nan, "a_hi": math.nan}
    h = [x["height"] for x in v]
    a = [x["velocity_angle"] for x in v]
    return {"h": sum(h) / len(h), "a": sum(a) / len(a), "e": sum(x["energy"] for x in v) / len(v),
            "h_lo": min(h), "h_hi": max(h), "a_lo": min(a), "a_hi": max(a)}


# The template: its fixed point, eigenvalues and basin.
slip = walk("slip", "slip_table1.json")
fp = slip["slip_fixed_point"]
ev = fp["eigenvalues"][0]
claim("height {0.97900} m, angle 0 (a symmetric gait); step {0.442} s, {0.533} m ({1.21} m/s), "
      "double support {0.149} s ({34} %)",
      fp["height"], fp["step_time"], fp["step_length"], fp["step_length"] / fp["step_time"],
      fp["double_support_time"], 100 * fp["double_support_time"] / fp["step_time"])
if abs(fp["velocity_angle"]) > 1e-9:
    failures.append("the SLIP fixed point's angle is %g, the README says 0" % fp["velocity_angle"])
claim("{0.585} +- {0.764}i, abs {0.963}", ev["re"], abs(ev["im"]), ev["abs"])
basin = walk("basin", "slip_basin.json")["basin"]
outcomes = [o for row in basin["outcomes"] for o in row]
claim("basin: {85} of {441} cells of heights {0.90}-{1.00} m x angles +-{0.5} rad",
      basin["converged"], len(outcomes), basin["height_min"], basin["height_max"], basin["angle_max"])
claim("{354} of the others leave the ground (running), {2} do not converge in {100} steps",
      outcomes.count("flight"), outcomes.count("not_converged"), basin["max_steps"])
if basin["angle_min"] != -basin["angle_max"]:
    failures.append("the basin grid is not symmetric in angle")

# The robot under both controllers, 30 steps (the bundled requests).
fl = walk("fl30", "fl_energy_control.json")
mp = walk("mp30", "mp_energy_control.json")
claim("SLIP [{0.909}, {0.979}] m; FL [{0.906}, {0.981}]; MP [{0.895}, {0.982}]; largest deviation over the first "
      "step {8.7} mm (FL), {24} mm (MP)",
      fl["com_height"]["slip_min"], fl["com_height"]["slip_max"], fl["com_height"]["min"], fl["com_height"]["max"],
      mp["com_height"]["min"], mp["com_height"]["max"], 1e3 * fl["com_height"]["max_deviation_first_step"],
      1e3 * mp["com_height"]["max_deviation_first_step"])
claim("Peak torques over 30 steps are {0.70} kN m for FL ({hip_l}) and {0.72} kN m for MP ({knee_l}), the friction "
      "ratio {0.44} and {0.45}",
      max(fl["peak_torque"].values()) / 1e3, max(fl["peak_torque"], key=fl["peak_torque"].get),
      max(mp["peak_torque"].values()) / 1e3, max(mp["peak_torque"], key=mp["peak_torque"].get),
      fl["peak_friction_ratio"], mp["peak_friction_ratio"])

# Without energy control the impacts' losses stay lost until the robot falls.
fl0 = walk("fl_ke0", base="fl_no_energy_control.json", steps=30, t_max=60)
mp0 = walk("mp_ke0", base="mp_energy_control.json", k_E=0.0)
claim("lost ({2.2} J per impact on average for FL); FL falls at step {16} (VLO energy {824} -> {766} J), MP at step {3}",
      sum(i["energy_lost"] for i in fl0["impacts"]) / len(fl0["impacts"]), fl0["steps_completed"],
      fl0["vlo"][0]["energy"], fl0["vlo"][-1]["energy"], mp0["steps_completed"])
for r in (fl0, mp0):
    if r["status"] != "failed":
        failures.append("k_E = 0: the %s walk did not fall" % r["controller"])

# The settled gaits, 100 steps at k_E 2, 5, 10.
g = {}
for c, base in (("FL", "fl_energy_control.json"), ("MP", "mp_energy_control.json")):
    for k in (2, 5, 10):
        g[c, k] = settled(walk("%s_ke%d" % (c, k), base=base, k_E=float(k), steps=100, t_max=120))
claim("{821.8} J on the FL's settled gait, {819.8} J for MP", g["FL", 5]["e"], g["MP", 5]["e"])
claim("FL (k_E 5): ({0.9736} m, {0.132} rad), heights {0.9734}-{0.9738}, angles {0.128}-{0.135}; "
      "MP (k_E 5): ({0.9800} m, {0.059} rad), heights {0.9799}-{0.9801}, angles {0.057}-{0.061}",
      g["FL", 5]["h"], g["FL", 5]["a"], g["FL", 5]["h_lo"], g["FL", 5]["h_hi"], g["FL", 5]["a_lo"], g["FL", 5]["a_hi"],
      g["MP", 5]["h"], g["MP", 5]["a"], g["MP", 5]["h_lo"], g["MP", 5]["h_hi"], g["MP", 5]["a_lo"], g["MP", 5]["a_hi"])
claim("k_E 2 / 10 move them to ({0.970}, {0.103}) / ({0.975}, {0.144}) for FL and ({0.975}, {0.049}) / "
      "({0.982}, {0.068}) for MP; FL at k_E 2 wanders most (angles {0.04}-{0.17} rad)",
      g["FL", 2]["h"], g["FL", 2]["a"], g["FL", 10]["h"], g["FL", 10]["a"],
      g["MP", 2]["h"], g["MP", 2]["a"], g["MP", 10]["h"], g["MP", 10]["a"], g["FL", 2]["a_lo"], g["FL", 2]["a_hi"])

# Pushes on the trunk for 0.1 s at t = 2 s, k_E 5.
outcome = {}
for c, base in (("FL", "fl_energy_control.json"), ("MP", "mp_energy_control.json")):
    for f in (100, 200, -100, -200):
        r = walk("%s_push%d" % (c, f), base=base, pushes=[{"t_start": 2.0, "duration": 0.1, "force": [float(f), 0.0]}])
        outcome[c, f] = r["status"] if r["status"] == "walked" else r["fault"]
claim("forward {100} and {200} N: both walk on; backward, -100 N faults FL ({normal_force_negative}) while MP walks "
      "on, and -200 N faults both (FL {normal_force_negative}, MP {body_below_ground})",
      100 if outcome["FL", 100] == outcome["MP", 100] == "walked" else None,
      200 if outcome["FL", 200] == outcome["MP", 200] == "walked" else None,
      outcome["FL", -100], outcome["FL", -200], outcome["MP", -200])
if outcome["MP", -100] != "walked":
    failures.append("MP pushed with -100 N: %s, the README says it walks on" % outcome["MP", -100])

for f in failures:
    print("FAIL:", f)
print("check_readme_walking: %s (%d failures)" % ("PASS" if not failures else "FAIL", len(failures)))
sys.exit(1 if failures else 0)
