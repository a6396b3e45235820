#!/usr/bin/env bash
# `slipstep view` as a user meets it: the pages of a plan, of an execution (its trajectory from
# a file or inside the report), and the errors of inputs that do not belong together. What the
# page draws is tested in a browser (tests/app/view/view_browser_test.py).
# usage: cli_view_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"

expect 0 "help" -- view --help
contains "$out" "self-contained" "help says what the page is"
contains "$out" "Exit codes" "help ends with the exit codes"

expect 0 "plan" -- plan "$data/requests/tamaddoni_rough.json" -o "$work/plan.json"
expect 0 "execute" -- execute "$work/plan.json" --engine internal -o "$work/report.json" --trajectory "$work/traj.json"
expect 0 "a plan's page" -- view "$work/plan.json" -o "$work/plan.html"
contains "$err" "plan, " "stderr says what was drawn"
contains "$work/plan.html" '<script type="application/json" id="slipstep-data">' "the data inline"
contains "$work/plan.html" '"kind":"plan"' "a plan's view"
expect 0 "an execution's page" -- view "$work/report.json" --plan "$work/plan.json" --trajectory "$work/traj.json" \
  -o "$work/exec.html" --title "rough <ground> & co"
contains "$work/exec.html" '"kind":"execution"' "an execution's view"
contains "$work/exec.html" '<title>rough &lt;ground&gt; &amp; co</title>' "the title escaped"
# The report with its trajectory inside (the service's and Python's reports on request).
check "a report carrying its trajectory" python3 - "$work/report.json" "$work/traj.json" "$work/report_traj.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["trajectory"] = json.load(open(sys.argv[2]))
json.dump(r, open(sys.argv[3], "w"))
PY
expect 0 "trajectory from the report" -- view "$work/report_traj.json" --plan "$work/plan.json" -o "$work/exec2.html"
check "the same page either way" python3 - "$work/exec.html" "$work/exec2.html" <<'PY'
import json, re, sys
def data(f):
    return json.loads(re.search(r'id="slipstep-data">(.*?)</script>', open(f).read(), re.S).group(1))
a, b = data(sys.argv[1]), data(sys.argv[2])
a["title"] = b["title"] = ""
assert a == b
PY
# No text in the data can close its script element.
check "a terrain name with </script>" python3 - "$work/plan.json" "$work/plan_evil.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); p["terrain"]["name"] = "</script><script>alert(1)</script>"
json.dump(p, open(sys.argv[2], "w"))
PY
expect 0 "its page" -- view "$work/plan_evil.json" -o "$work/evil.html"
check "two script elements, the name escaped inside the data" python3 - "$work/evil.html" <<'PY'
import json, re, sys
h = open(sys.argv[1]).read()
assert h.count("</script>") == 2, h.count("</script>")
d = json.loads(re.search(r'id="slipstep-data">(.*?)</script>', h, re.S).group(1))
assert d["terrain"]["name"] == "</script><script>alert(1)</script>"
PY

# Errors: each names the option or the field and the rule.
expect 2 "a report without its plan" -- view "$work/report.json" -o "$work/x.html"
contains "$err" "--plan: an execution report carries no plan or terrain; give the plan it executed" "asks for --plan"
usage_error "slipstep view" "--output: must name a .html file, not '$work/x.svg'" usage "not .html" -- \
  view "$work/plan.json" -o "$work/x.svg"
usage_error "slipstep view" "--rate: must be in [1, 1000] frames per second" usage "rate out of range" -- \
  view "$work/plan.json" -o "$work/x.html" --rate 0
expect 2 "a trajectory with a plan" -- view "$work/plan.json" --trajectory "$work/traj.json" -o "$work/x.html"
contains "$err" "--trajectory: a plan is animated from its own SLIP motion (see --rate)" "refuses --trajectory"
expect 2 "a report without a trajectory" -- view "$work/report.json" --plan "$work/plan.json" -o "$work/x.html"
contains "$err" "trajectory: an execution is animated from its trajectory" "names the missing trajectory"
expect 2 "a terrain is not a view's input" -- view "$data/terrains/piovan_fig6.json" -o "$work/x.html"
contains "$err" "format: INPUT must be a slipstep.plan/1 or a slipstep.execution/1 document" "names the formats"
expect 0 "another plan" -- plan "$data/requests/tamaddoni_flat.json" -o "$work/plan_flat.json"
expect 2 "a report of another plan" -- view "$work/report.json" --plan "$work/plan_flat.json" --trajectory "$work/traj.json" -o "$work/x.html"
contains "$err" "report.steps: has 9 steps; the plan has 8: not a report of this plan" "more steps than the plan"
check "a plan of as many steps, landing elsewhere" python3 - "$work/plan.json" "$work/report.json" "$work/report_moved.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[2])); r["steps"][3]["foothold"]["planned"]["x"] += 1e-6
json.dump(r, open(sys.argv[3], "w"))
PY
expect 2 "a report of another plan" -- view "$work/report_moved.json" --plan "$work/plan.json" --trajectory "$work/traj.json" -o "$work/x.html"
contains "$err" "report.steps\[3\].foothold.planned.x" "names the first disagreeing step"
contains "$err" "not a report of this plan" "says why"
check "an unknown field in the report" python3 - "$work/report.json" "$work/report_bad.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["colour"] = "red"; json.dump(r, open(sys.argv[2], "w"))
PY
expect 2 "unknown field" -- view "$work/report_bad.json" --plan "$work/plan.json" --trajectory "$work/traj.json" -o "$work/x.html"
contains "$err" "report.colour" "names it"
check "a trajectory with a null coordinate" python3 - "$work/traj.json" "$work/traj_bad.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1])); t["rows"][10][4] = None; json.dump(t, open(sys.argv[2], "w"))
PY
expect 2 "null coordinate" -- view "$work/report.json" --plan "$work/plan.json" --trajectory "$work/traj_bad.json" -o "$work/x.html"
contains "$err" "trajectory.rows\[10\]\[4\]" "names the value"
check "a trajectory of another model" python3 - "$work/traj.json" "$work/traj_model.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1])); t["model"] = "guo4"; json.dump(t, open(sys.argv[2], "w"))
PY
expect 2 "another model's trajectory" -- view "$work/report.json" --plan "$work/plan.json" --trajectory "$work/traj_model.json" -o "$work/x.html"
contains "$err" "trajectory.model" "names the model field"
check "times that go back" python3 - "$work/traj.json" "$work/traj_time.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1])); t["rows"][5][0] = t["rows"][4][0]; json.dump(t, open(sys.argv[2], "w"))
PY
expect 2 "times not increasing" -- view "$work/report.json" --plan "$work/plan.json" --trajectory "$work/traj_time.json" -o "$work/x.html"
contains "$err" "trajectory.rows\[5\]\[0\]" "names the time"
finish
