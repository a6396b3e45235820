#!/usr/bin/env bash
# Re-plans and re-executes every planning-vs-execution regression case of data/regression/ and
# says what changed against the stored files: per case, the plan (its steps: footholds, apexes,
# touch-down angles, beyond 1e-9), the report of the MuJoCo plant and the internal_report of
# the internal one (status, step count, the maximum errors, impact energy, the steps' fields). Nothing is written
# unless --accept is given (after a deliberate change to the planner, the models or the
# executors); then every changed plan and report replaces the stored one. Exit status: 0 when
# nothing changed or --accept wrote the changes, 1 when changes are pending, 2 on a usage error.
# The 4-link (guo4) cases optimise their gaits on the way, from scratch (--no-gaits: the
# stored gaits of data/gaits are not read, so these reports depend on nothing stored and count
# the gaits solved in `gaits_optimised`): about 10 s each. The tests and `slipstep execute`
# rebuild the same gaits from data/gaits (identical reports but gaits_optimised 0); after a
# change that alters the gaits, run scripts/regenerate-gaits.sh too.
# Usage: scripts/regenerate-regression.sh [--accept] [path/to/slipstep]   (default: build/app/slipstep)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
accept=0
if [ "${1:-}" = --accept ]; then accept=1; shift; fi
case "${1:-}" in -*) echo "regenerate-regression: unknown option $1 (usage: [--accept] [path/to/slipstep])" >&2; exit 2;; esac
bin=${1:-$root/build/app/slipstep}
[ -x "$bin" ] || { echo "regenerate-regression: no slipstep binary at $bin (give its path)" >&2; exit 2; }
reg=$root/data/regression
tmp=$(mktemp -d); trap 'rm -rf "$tmp" "$reg"/.regen-*.plan.json' EXIT
python3 - "$reg/cases.json" >"$tmp/cases.txt" <<'PY'
import json, sys
for c in json.load(open(sys.argv[1]))["cases"]:
    print(c["name"], c["request"], c["model"], c["report"], c["internal_report"])
PY
pending=0
while read -r name request model report internal_report; do
  # Planned beside the stored plan: a plan names its model's file relative to its own folder.
  new_plan=$reg/.regen-$name.plan.json
  "$bin" plan "$reg/$request" -o "$new_plan" 2>/dev/null || { echo "$name: planning failed" >&2; exit 1; }
  rc=0; python3 - "$name (plan)" "$reg/$name.plan.json" "$new_plan" <<'PY' || rc=$?
import json, os, sys
name, old_path, new_path = sys.argv[1:]
new = json.load(open(new_path))
if not os.path.exists(old_path):
    print(f"{name}: new plan, {new['status']}, {len(new['steps'])} steps"); sys.exit(1)
old = json.load(open(old_path))
changes = []
if old["status"] != new["status"]: changes.append(f"status {old['status']} -> {new['status']}")
if len(old["steps"]) != len(new["steps"]): changes.append(f"steps {len(old['steps'])} -> {len(new['steps'])}")
for i, (a, b) in enumerate(zip(old["steps"], new["steps"])):
    for key, sub in (("foothold", ("x", "y")), ("apex", ("x", "y", "vx")), ("next_apex", ("x", "y", "vx"))):
        for k in sub:
            if abs(a[key][k] - b[key][k]) > 1e-9: changes.append(f"step {i} {key}.{k} {a[key][k]:.9g} -> {b[key][k]:.9g}")
    if abs(a["alpha_td"] - b["alpha_td"]) > 1e-9: changes.append(f"step {i} alpha_td {a['alpha_td']:.9g} -> {b['alpha_td']:.9g}")
print(f"{name}: " + ("; ".join(changes[:6]) + (f" (+{len(changes) - 6} more)" if len(changes) > 6 else "") if changes else "unchanged"))
sys.exit(1 if changes else 0)
PY
  if [ "$rc" -eq 1 ]; then
    pending=$((pending + 1))
    [ "$accept" -eq 1 ] && cp "$new_plan" "$reg/$name.plan.json"
  elif [ "$rc" -ne 0 ]; then exit 1
  fi
  for engine in mujoco internal; do
  if [ "$engine" = mujoco ]; then stored=$report; else stored=$internal_report; fi
  rc=0; "$bin" execute "$new_plan" --model "$reg/$model" --no-gaits --engine "$engine" -o "$tmp/$name.report.json" 2>/dev/null || rc=$?
  [ "$rc" -le 1 ] || { echo "$name ($engine): execute failed with exit $rc" >&2; exit 1; }
  old=$reg/$stored
  rc=0; python3 - "$name ($engine)" "$old" "$tmp/$name.report.json" <<'PY' || rc=$?
import json, os, sys
name, old_path, new_path = sys.argv[1:]
new = json.load(open(new_path))
if not os.path.exists(old_path):
    print(f"{name}: new report, {new['status']}, {len(new['steps'])} steps"); sys.exit(1)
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
def shape(x):  # the fields present and which of them are null, values aside
    if isinstance(x, dict): return {k: shape(v) for k, v in x.items()}
    if isinstance(x, list): return [shape(v) for v in x]
    return None if x is None else "value"
if shape(old["steps"]) != shape(new["steps"]): changes.append("the steps' fields changed (added, removed or null)")
def first_difference(a, b, path):  # the first value of the steps that moved by more than 1e-9 (relative)
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k in b:
                d = first_difference(a[k], b[k], f"{path}.{k}")
                if d: return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d: return d
        return None
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return None if abs(a - b) <= 1e-9 * max(1.0, abs(a)) else f"{path} {a:.9g} -> {b:.9g}"
    return None if a == b else f"{path} {a} -> {b}"
if not changes:
    d = first_difference(old["steps"], new["steps"], "steps")
    if d: changes.append("first changed value " + d)
print(f"{name}: " + ("; ".join(changes) if changes else "unchanged"))
sys.exit(1 if changes else 0)
PY
  if [ "$rc" -eq 1 ]; then
    pending=$((pending + 1))
    [ "$accept" -eq 1 ] && cp "$tmp/$name.report.json" "$old"
  elif [ "$rc" -ne 0 ]; then exit 1
  fi
  done
done <"$tmp/cases.txt"
if [ "$pending" -eq 0 ]; then
  echo "regenerate-regression: nothing changed"
elif [ "$accept" -eq 1 ]; then
  echo "regenerate-regression: wrote $pending changed plans and reports"
else
  echo "regenerate-regression: $pending plans and reports differ from the stored ones; nothing written (--accept writes them)"
  exit 1
fi
