#!/usr/bin/env bash
# `slipstep campaign` as a user meets it: a small 3-link campaign run, resumed, summarised on
# its own and sharded; its files; bad flags and a bad campaign.
# usage: cli_campaign_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"

cat > "$work/c.json" <<JSON
{"format": "slipstep.campaign/1", "name": "cli_small", "seeds": {"first": 7, "count": 2},
 "robots": [{"model": "$data/models/tamaddoni3.json",
   "start": {"apex": {"x": 0.0, "y": 0.18, "vx": 0.3}}, "goal": {"x": 0.5},
   "roughness": [0.001], "targets": [{"roughness_at_most": 0.001, "rate_at_least": 0.5}],
   "families": [{"name": "steps", "generator": {"kind": "gaussian-steps", "length": 0.9, "step": 0.1, "lead_in": 0.25, "edge_margin": 0.005}}]}]}
JSON

expect 0 "help" -- campaign --help
contains "$out" "--shard" "help names --shard"
contains "$out" "Exit codes" "help ends with the exit codes"

expect 0 "a run" -- campaign "$work/c.json" --out "$work/o" --jobs 2
check "runs file" test "$(wc -l < "$work/o/runs.jsonl")" -eq 2
contains "$work/o/runs.jsonl" '"format":"slipstep.campaign_run/1"' "run lines"
contains "$work/o/summary.json" '"format": "slipstep.campaign_summary/1"' "summary"
contains "$work/o/summary.csv" '^robot,family,roughness_m,runs,successes,rate' "summary CSV header"
contains "$work/o/summary.svg" '<svg' "summary SVG"
contains "$err" "target at least 50% of runs succeed at roughness <= 0.001 m" "the target on stderr"

expect 0 "a rerun runs nothing" -- campaign "$work/c.json" --out "$work/o"
contains "$err" "2 already done, 0 run now" "rerun skips"
check "no line added" test "$(wc -l < "$work/o/runs.jsonl")" -eq 2
expect 0 "summary only" -- campaign "$work/c.json" --out "$work/o" --summary-only
contains "$err" "2 of 2 runs finished" "summary only reads the runs"

expect 0 "shard 1 of 2" -- campaign "$work/c.json" --out "$work/s" --shard 1/2 --quiet
check "shard file" test "$(wc -l < "$work/s/runs.shard-1-of-2.jsonl")" -eq 1
contains "$work/s/summary.json" '"finished": 1' "the summary of one shard"

usage_error "slipstep campaign" "--shard: must be i/N with integers 0 <= i < N <= 10000, not '2/2'" usage "shard out of range" -- campaign "$work/c.json" --out "$work/x" --shard 2/2
check "plain message" plain "$err" "shard message"
expect 2 "jobs 0" -- campaign "$work/c.json" --jobs 0
contains "$err" "must be an integer in \[1, 256\]" "jobs range"
python3 - "$work/c.json" "$work/bad.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["robots"][0]["roughnes"] = [0.1]
json.dump(c, open(sys.argv[2], "w"))
PY
expect 2 "unknown field" -- campaign "$work/bad.json" --out "$work/b"
contains "$err" "robots\[0\].roughnes: unknown field; did you mean 'roughness'" "names the field"
# Runs of another version of the campaign in the same folder are refused.
python3 - "$work/c.json" "$work/c2.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["robots"][0]["goal"]["x"] = 0.55
json.dump(c, open(sys.argv[2], "w"))
PY
expect 2 "another version" -- campaign "$work/c2.json" --out "$work/o"
contains "$err" "another version of it" "says why"
finish
