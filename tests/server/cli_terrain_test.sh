#!/usr/bin/env bash
# `slipstep terrain generate` and `slipstep segment` as a user meets them.
# usage: cli_terrain_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"

for kind in gaussian-steps stairs gaps ramp water mixed; do
  expect 0 "generate $kind" -- terrain generate "$kind" --seed 4 -o "$work/$kind.json"
  expect 0 "segment $kind" -- segment "$work/$kind.json" --candidates --svg "$work/$kind.svg"
  contains "$out" '"allowed"' "$kind: allowed listed"
  contains "$out" '"candidates"' "$kind: candidates listed"
  contains "$work/$kind.svg" '<svg' "$kind: svg written"
done
expect 0 "generate to stdout" -- terrain generate stairs --rise 0.2 --count 3
contains "$out" '"format": "slipstep.terrain/1"' "document on stdout"
expect 0 "same seed, same terrain" -- terrain generate gaussian-steps --seed 9 -o "$work/a.json"
expect 0 "again" -- terrain generate gaussian-steps --seed 9 -o "$work/b.json"
check "same seed, same bytes" cmp -s "$work/a.json" "$work/b.json"
expect 0 "bundled piovan_fig6" -- segment "$data/terrains/piovan_fig6.json" --compact
contains "$out" '"reason":"height"' "height rule applied"
expect 2 "unknown kind" -- terrain generate volcano;  contains "$err" "kind: unknown 'volcano'" "names the kind"
expect 2 "bad step" -- terrain generate gaussian-steps --step 0;  contains "$err" "step" "names step"
expect 2 "no terrain subcommand" -- terrain
expect 2 "missing terrain file" -- segment "$work/none.json";  contains "$err" "none.json" "names the file"
echo '{"format": "slipstep.terrain/1", "profile": [[0, 0], [1, 0], [0.5, 0]]}' >"$work/bad.json"
expect 2 "bad terrain" -- segment "$work/bad.json";  contains "$err" "profile\[2\]\[0\]: x must not decrease" "names the point"
echo '{"format": "other/1"}' >"$work/fmt.json"
expect 2 "unknown format" -- segment "$work/fmt.json";  contains "$err" "format: unknown format" "names the format"
expect 2 "bad resolution" -- segment "$data/terrains/water.json" --candidates --resolution -1
expect 2 "unwritable svg" -- segment "$data/terrains/water.json" --svg /nonexistent/dir/x.svg
contains "$err" "/nonexistent/dir/x.svg" "names the svg path"

finish
