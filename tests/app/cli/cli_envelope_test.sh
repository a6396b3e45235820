#!/usr/bin/env bash
# `slipstep envelope` as a user meets it: a small sweep of the 3-link on the internal plant, its
# document, and bad sweeps and flags named.
# usage: cli_envelope_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
py=$(command -v python3)

cat > "$work/s.json" <<JSON
{"format": "slipstep.envelope_sweep/1", "name": "cli_small", "model": "$data/models/tamaddoni3.json",
 "engine": "internal",
 "grid": {"alpha_td": [1.4311699866, 1.4660765717, 1.7], "apex_height": [0.18], "speed": [0.3],
          "step_height": [0.0, 0.002]}}
JSON
expect 2 "an angle out of range" -- envelope "$work/s.json" -o "$work/e.json"
contains "$err" "grid.alpha_td\[2\]: must be in (0, pi/2) rad" "the field and the rule"
sed -i 's/, 1.7\]/]/' "$work/s.json"

expect 0 "help" -- envelope --help
contains "$out" "Exit codes" "help ends with the exit codes"

expect 0 "a sweep" -- envelope "$work/s.json" -o "$work/e.json" --jobs 2 --quiet
contains "$err" "cli_small: 4 cells; alpha_td \[82, 84\] deg" "the bounds on stderr"
check "the cells file is gone once the envelope holds every cell" test ! -e "$work/e.json.cells.jsonl"
check "the document" "$py" - "$work/e.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "slipstep.envelope/1" and d["model"] == "tamaddoni3", d["format"]
assert d["engine"]["name"] == "internal"
assert len(d["cells"]) == 4 and all(c["outcome"] == "success" for c in d["cells"]), [c["outcome"] for c in d["cells"]]
assert d["planning"]["alpha_td"] == [1.4311699866, 1.4660765717]
l0 = 0.164249
assert abs(d["planning"]["l_to"][0] - l0) < 1e-12 and abs(d["planning"]["l_to"][1] - l0) < 1e-12
assert d["measured"]["step_height"] == [0.0, 0.002]
assert all(s["inside"] for s in d["shares"]["alpha_td"])
PY

printf '{"name": "x", "model": "%s", "grid": {"alpha_td": [1.4], "apex_height": [0.18], "speed": [0.3]}, "acept": 1}\n' \
  "$data/models/tamaddoni3.json" > "$work/bad.json"
expect 2 "an unknown field" -- envelope "$work/bad.json"
contains "$err" "acept: unknown field" "names the field"
contains "$err" "accept" "and the field it is near"
usage_error "slipstep envelope" "--jobs: must be an integer in [1, 256], got '0'" usage "--jobs 0" -- envelope "$work/s.json" --jobs 0
finish
