#!/usr/bin/env bash
# `slipstep terrain slice` and `terrain rasterise` as a user meets them: the bundled yard map
# sliced from its three encodings (the same terrain within the PNG's 16-bit quantisation), its
# pond, ledge and bank where the map has them, a profile swept into a map and sliced back, the
# plan request that names the map, and bad flags and files.
# usage: cli_heightmap_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"
maps=$data/heightmaps

expect 0 "help" -- terrain slice --help
contains "$out" "--max-cross-slope" "help names the 2-D rules"
contains "$out" "Exit codes" "help ends with the exit codes"

expect 0 "slice the yard" -- terrain slice "$maps/yard.json" --from 0.02,0.3 --heading 0 --length 2.3 \
  --step-threshold 0.004 --edge-margin 0.005 -o "$work/yard.json" --svg "$work/yard.svg"
contains "$work/yard.json" '"format": "slipstep.terrain/1"' "a terrain document"
contains "$work/yard.json" '"name": "yard-slice"' "named after the map"
contains "$work/yard.json" '"label": "unknown"' "the pond is forbidden"
contains "$work/yard.svg" '<svg' "the SVG"
contains "$err" "forbidden stretches" "a summary on stderr"
# The pond: x in [0.75, 0.80) on the map is s in [0.73, 0.78) along the line.
check "the pond's stretch" python3 - "$work/yard.json" "$maps/yard.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
(pond,) = [f for f in t["forbidden"] if f["label"] == "unknown"]
assert abs(pond["from"] - 0.73) < 1e-9 and abs(pond["to"] - 0.78) < 1e-9, pond
steps = [(p, q) for p, q in zip(t["profile"], t["profile"][1:]) if p[0] == q[0]]
assert len(steps) == 1 and abs(steps[0][0][0] - 1.18) < 1e-9, steps   # the ledge at x = 1.2
# 8 mm plus the swell between the two cells beside it (x 1.195 and 1.205, y 0.305: the line runs
# on the boundary y = 0.3 and takes the cells above it), read from the map itself.
m = json.load(open(sys.argv[2]))
rows = m["layers"]["elevation"]
i_low, i_high, j = 240 - 1 - 119, 240 - 1 - 120, 60 - 1 - 30
assert abs(steps[0][1][1] - steps[0][0][1] - (rows[i_high][j] - rows[i_low][j])) < 1e-12, steps
assert 0.0075 < rows[i_high][j] - rows[i_low][j] < 0.0085
assert t["_slice"] == {"map": "yard", "from": {"x": 0.02, "y": 0.3}, "heading": 0.0, "length": 2.3, "resolution": 0.01}
PY
for form in png csv; do
  expect 0 "slice the $form encoding" -- terrain slice "$maps/yard_$form.json" --from 0.02,0.3 --heading 0 \
    --length 2.3 --step-threshold 0.004 --edge-margin 0.005 -o "$work/yard_$form.json"
  check "the $form slice is the inline one's" python3 - "$work/yard.json" "$work/yard_$form.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["forbidden"] == b["forbidden"], (a["forbidden"], b["forbidden"])
assert len(a["profile"]) == len(b["profile"])
# The PNG holds heights to 0.1 m / 65535 (1.5 um), the CSV and the document to 1 um.
assert max(abs(p[1] - q[1]) for p, q in zip(a["profile"], b["profile"])) < 2e-6
assert all(p[0] == q[0] for p, q in zip(a["profile"], b["profile"]))
PY
done
# Beside the line the bank slopes 30 % across it: forbidden from x = 1.6 m with a 20 % rule.
expect 0 "slice across the bank" -- terrain slice "$maps/yard.json" --from 0.02,0.15 --heading 0 --max-cross-slope 0.2
check "the bank's stretch" python3 -c "
import json, sys
t = json.loads(open('$out').read())
bank = [f for f in t['forbidden'] if f['label'] == 'cross_slope']
assert len(bank) == 1 and abs(bank[0]['from'] - 1.58) < 1e-9 and abs(bank[0]['to'] - (2.4 - 0.02)) < 1e-9, bank
"
# A profile swept into a map and sliced back: its vertical steps and heights within a cell.
expect 0 "rasterise" -- terrain rasterise "$data/terrains/tamaddoni_rough.json" --resolution 0.005 --width 0.05 -o "$work/map.json"
contains "$work/map.json" '"format":"slipstep.heightmap/1"' "a map document"
x0=$(python3 -c "import json; print(json.load(open('$data/terrains/tamaddoni_rough.json'))['profile'][0][0])")
expect 0 "slice it back" -- terrain slice "$work/map.json" --from "$x0,0" --heading 0 --step-threshold 1e-9 -o "$work/back.json"
check "sliced back within a cell" python3 - "$data/terrains/tamaddoni_rough.json" "$work/back.json" "$x0" <<'PY'
import bisect, json, sys
orig, back, x0 = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), float(sys.argv[3])
def ground(profile, x, shift=0.0):  # the polyline, the higher side at a step
    xs = [p[0] - shift for p in profile]
    i = bisect.bisect_right(xs, x)
    if i == 0: return profile[0][1]
    if i == len(xs): return profile[-1][1]
    (xa, ya), (xb, yb) = (xs[i - 1], profile[i - 1][1]), (xs[i], profile[i][1])
    return ya if xb == xa else ya + (yb - ya) * (x - xa) / (xb - xa)
kinks = [p[0] - x0 for p in orig["profile"]]
worst = 0.0
x = 0.001
while x < back["profile"][-1][0]:
    # Two cells from any vertex of the original: a step moves to the nearest cell boundary (up to
    # half a cell) and the cells beside it are flat treads.
    if min(abs(x - k) for k in kinks) > 0.01:
        worst = max(worst, abs(ground(back["profile"], x) - ground(orig["profile"], x, x0)))
    x += 0.0031
assert worst < 1e-9, worst
PY
# The plan request that names the map plans over its slice.
expect 0 "plan over the map" -- plan "$data/requests/tamaddoni_yard.json" -o "$work/plan.json"
contains "$work/plan.json" '"status": "reached"' "the plan reaches its goal"
contains "$work/plan.json" '"name": "yard-slice"' "the plan carries the slice"
check "28 hops (the README's figure)" python3 -c "import json; assert len(json.load(open('$work/plan.json'))['steps']) == 28"

expect 2 "off the map" -- terrain slice "$maps/yard.json" --from 3,0.3 --heading 0
contains "$err" "^slipstep: invalid input: --from: must lie on the map: x in \[0, 2.4\] m, y in \[0, 0.6\] m$" "off the map: the flag and the map's extent"
expect 2 "too long" -- terrain slice "$maps/yard.json" --from 0.02,0.3 --heading 0 --length 3
contains "$err" "^slipstep: invalid input: --length: the line leaves the map after 2.38 m$" "too long: where it leaves"
expect 2 "a missing map" -- terrain slice "$work/none.json" --from 0,0 --heading 0
contains "$err" "none.json" "the missing file is named"
expect 2 "no heading" -- terrain slice "$maps/yard.json" --from 0.02,0.3
contains "$err" "heading" "the missing flag is named"
printf '{"format": "slipstep.heightmap/1", "resolution": 0.1, "layers": {"elevation": [[0, 1], [2]]}}' > "$work/bad.json"
expect 2 "a ragged map" -- terrain slice "$work/bad.json" --from 0,0 --heading 0
contains "$err" "layers.elevation\[1\]: has 1 cells; row 0 has 2" "the ragged row is named"
expect 2 "too narrow" -- terrain rasterise "$data/terrains/tamaddoni_rough.json" --resolution 0.01 --width 0.01
contains "$err" "^slipstep: invalid input: --width: must be at least two cells (2 x --resolution) and finite$" "too narrow: the rule"
finish
