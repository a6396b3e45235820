#!/usr/bin/env bash
# Measures every robot's planning envelope in the plant (data/envelopes/NAME.sweep.json ->
# data/envelopes/NAME.envelope.json, which the model files name as `planning_envelope`), then
# nothing else: plans, regression cases and campaigns made with the old envelope are stale
# afterwards (scripts/regenerate-regression.sh, scripts/regenerate-gaits.sh,
# scripts/run-campaigns.sh). About 15 minutes on 2 cores (the 4-link optimises its gaits).
# Usage: scripts/measure-envelopes.sh [path/to/build] [JOBS] [NAME...]   (default: build, 2, all)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
jobs=${2:-2}
shift $(( $# < 2 ? $# : 2 ))
bin=$build/app/slipstep
[ -x "$bin" ] || { echo "measure-envelopes: no slipstep at $bin (build it, or give the build folder)" >&2; exit 2; }
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(tamaddoni3 garofalo5 guo4)
cd "$root"
for name in "${names[@]}"; do
  # Written beside the old one, then moved over it: a model file that names the envelope can be
  # read while the sweep runs (the sweep itself loads the model).
  rm -f "data/envelopes/$name.envelope.json.new" "data/envelopes/$name.envelope.json.new.cells.jsonl"
  rc=0
  "$bin" envelope "data/envelopes/$name.sweep.json" -o "data/envelopes/$name.envelope.json.new" --jobs "$jobs" --quiet || rc=$?
  # 0: an envelope; 1: an empty one (written) or a stop (nothing written); anything else fails.
  [ "$rc" -le 1 ] && [ -s "data/envelopes/$name.envelope.json.new" ] ||
    { echo "measure-envelopes: $name: no envelope written (exit $rc)" >&2; exit 1; }
  mv "data/envelopes/$name.envelope.json.new" "data/envelopes/$name.envelope.json"
done
