#!/usr/bin/env bash
# Rewrites the stored planning-vs-execution reports of data/regression/ on purpose (after a
# deliberate change to the planner, the models or the executors) and says what changed: per
# case, the report of the MuJoCo plant and the internal_report of the internal one. The
# 4-link (guo4) cases optimise their gaits on the way, from scratch (--no-gaits: the stored
# gaits of data/gaits are not read, so these reports depend on nothing stored and count the
# gaits solved in `gaits_optimised`): about 10 s each. The tests and `slipstep execute` rebuild
# the same gaits from data/gaits (identical reports but gaits_optimised 0); after a change that
# alters the gaits, run scripts/regenerate-gaits.sh too.
# Usage: scripts/regenerate-regression.sh [path/to/slipstep]   (default: build/app/slipstep)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/app/slipstep}
[ -x "$bin" ] || { echo "regenerate-regression: no slipstep binary at $bin (give its path)" >&2; exit 2; }
reg=$root/data/regression
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
python3 - "$reg/cases.json" >"$tmp/cases.txt" <<'PY'
import json, sys
for c in json.load(open(sys.argv[1]))["cases"]:
    print(c["name"], c["request"], c["model"], c["report"], c["internal_report"])
PY
while read -r name request model report internal_report; do
  # Written in place: the plan names its model's file relative to the plan's own folder.
  "$bin" plan "$reg/$request" -o "$reg/$name.plan.json" 2>/dev/null || { echo "$name: planning failed" >&2; exit 1; }
  for engine in mujoco internal; do
  if [ "$engine" = mujoco ]; then stored=$report; else stored=$internal_report; fi
  rc=0; "$bin" execute "$reg/$name.plan.json" --model "$reg/$model" --no-gaits --engine "$engine" -o "$tmp/$name.report.json" 2>/dev/null || rc=$?
  [ "$rc" -le 1 ] || { echo "$name ($engine): execute failed with exit $rc" >&2; exit 1; }
  old=$reg/$stored
  python3 - "$name ($engine)" "$old" "$tmp/$name.report.json" <<'PY'
import json, os, sys
name, old_path, new_path = sys.argv[1:]
new = json.load(open(new_path))
if not os.path.exists(old_path):
    print(f"{name}: new report, {new['status']}, {len(new['steps'])} steps"); sys.exit(0)
old = json.load(open(old_path))
changes = []
if old["status"] != new["status"]: changes.append(f"status {old['status']} -> {new['status']}")
if len(old["steps"]) != len(new["steps"]): changes.append(f"steps {len(old['steps'])} -> {len(new['steps'])}")
for k in ("max_foothold_error_rel_l0", "max_apex_height_error_rel", "max_apex_speed_error_rel", "energy_lost",
          "min_zmp_margin"):
    a, b = old["totals"].get(k), new["totals"].get(k)
    if a is None or b is None:  # the point foot has no ZMP (null)
        if (a is None) != (b is None): changes.append(f"{k} {a} -> {b}")
        continue
    if abs(a - b) > 1e-9 * max(1.0, abs(a)): changes.append(f"{k} {a:.3g} -> {b:.3g}")
print(f"{name}: " + ("; ".join(changes) if changes else "unchanged"))
PY
  cp "$tmp/$name.report.json" "$old"
  done
done <"$tmp/cases.txt"
