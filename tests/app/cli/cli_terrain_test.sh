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
expect 0 "segment -o" -- segment "$data/terrains/piovan_fig6.json" --compact -o "$work/seg.json"
check "segment -o: nothing on stdout" test ! -s "$out"
check "segment -o: the same JSON in the file" bash -c '"$1" segment "$2" --compact | cmp -s - "$3"' _ "$bin" "$data/terrains/piovan_fig6.json" "$work/seg.json"
kinds="gaussian-steps, stairs, gaps, ramp, water, mixed"
usage_error "slipstep terrain generate" "unknown terrain kind 'volcano'; kinds: $kinds" list "unknown kind" -- terrain generate volcano
usage_error "slipstep terrain generate" "unknown terrain kind 'stairz'; did you mean 'stairs'? kinds: $kinds" list "misspelt kind" -- terrain generate stairz --rise 0.1
usage_error "slipstep terrain generate" "a terrain kind is required: one of $kinds" list "no kind" -- terrain generate --seed 3
expect 2 "bad step" -- terrain generate gaussian-steps --step 0;  contains "$err" "\-\-step: must be > 0" "names --step"
expect 2 "bad direction" -- terrain generate stairs --direction sideways;  contains "$err" "\-\-direction: must be 'up' or 'down'" "names --direction"
usage_error "slipstep terrain" "a subcommand is required: one of generate, slice, rasterise" list "no terrain subcommand" -- terrain

# ---- each kind its own flags (issue: `terrain generate stairs --sigma 0.3` was accepted and ignored) ----
# The parameters each generator reads (terrain/include/slipstep/terrain/generators.hpp), written
# out here independently of the CLI's table; every kind also takes the three rule overrides and -o.
declare -A reads=(
  [gaussian-steps]="length lead-in seed sigma step"
  [stairs]="count direction lead-in lead-out rise run seed"
  [gaps]="depth lead-in lead-out seed spacing widths"
  [ramp]="grade lead-in lead-out ramp-length seed"
  [water]="count lead-in lead-out length min-gap seed width-max width-min"
  [mixed]="length lead-in seed"
)
for kind in gaussian-steps stairs gaps ramp water mixed; do
  expect 0 "$kind --help" -- terrain generate "$kind" --help
  cp "$out" "$work/help_$kind.txt"
  want=$(printf '%s\n' ${reads[$kind]} edge-margin max-abs-height max-slope help output | sort | tr '\n' ' ')
  got=$(grep -o '^  \(-[a-z],\)\?--[a-z-]*' "$work/help_$kind.txt" | sed 's/.*--//' | sort | tr '\n' ' ')
  check "$kind --help lists exactly its parameters (want: $want; got: $got)" test "$want" = "$got"
  # The defaults it shows are the generator's: the same flags given those values explicitly
  # write the same document as no flags at all.
  defaults=()
  while read -r flag value; do defaults+=("$flag" "$value"); done < <(
    sed -n 's/^  \(--[a-z-]*\) [A-Z]*=\([^ ]*\).*/\1 \2/p' "$work/help_$kind.txt")
  check "$kind --help shows defaults" test "${#defaults[@]}" -ge 6
  expect 0 "$kind, no flags" -- terrain generate "$kind" -o "$work/plain_$kind.json"
  expect 0 "$kind, its defaults given" -- terrain generate "$kind" "${defaults[@]}" -o "$work/dflt_$kind.json"
  check "$kind: the defaults in --help are the generator's" cmp -s "$work/plain_$kind.json" "$work/dflt_$kind.json"
done
contains "$work/help_stairs.txt" "^  --rise FLOAT=0.15 " "stairs: --rise and its default"
contains "$work/help_gaussian-steps.txt" "^  --max-abs-height FLOAT=0.2 " "gaussian-steps: its own default height rule"
contains "$work/help_stairs.txt" "^  --max-abs-height FLOAT .*(default: none)" "stairs: no height rule by default"
contains "$work/help_ramp.txt" "^  --max-slope FLOAT=0.5 " "ramp: its own default slope rule"
contains "$work/help_gaps.txt" "^  --widths FLOAT=0.5,0.8,1 " "gaps: --widths and its default"
stairs_takes="stairs takes -o, --seed, --lead-in, --lead-out, --direction, --rise, --run, --count, --max-abs-height, --max-slope, --edge-margin"
usage_error "slipstep terrain generate stairs" "--sigma does not apply to stairs (only to gaussian-steps); $stairs_takes" usage \
  "a flag of another kind" -- terrain generate stairs --sigma 0.3
usage_error "slipstep terrain generate stairs" "--sigma does not apply to stairs (only to gaussian-steps); $stairs_takes" usage \
  "a flag of another kind, before the kind" -- terrain generate --sigma 0.3 stairs
usage_error "slipstep terrain generate mixed" "--count does not apply to mixed (only to stairs, water); mixed takes -o, --seed, --length, --lead-in, --max-abs-height, --max-slope, --edge-margin" usage \
  "a flag of two other kinds" -- terrain generate mixed --count=3
usage_error "slipstep terrain generate ramp" "unknown option '--grad'; did you mean '--grade'?" usage "misspelt flag" -- terrain generate ramp --grad 0.2
test ! -e "$work/never.json" || rm "$work/never.json"
expect 2 "nothing written for a flag of another kind" -- terrain generate water --rise 0.2 -o "$work/never.json"
check "no file" test ! -e "$work/never.json"
# Every invocation valid before KIND became a subcommand still works, and means the same.
expect 0 "flags before the kind" -- terrain generate --seed 4 -o "$work/before.json" stairs --rise 0.2
expect 0 "flags after the kind" -- terrain generate stairs --rise 0.2 --seed 4 -o "$work/after.json"
check "before or after the kind, the same terrain" cmp -s "$work/before.json" "$work/after.json"
expect 0 "widths, comma separated" -- terrain generate gaps --widths 0.4,0.9 -o "$work/w1.json"
expect 0 "widths, one per word" -- terrain generate gaps --widths 0.4 0.9 -o "$work/w2.json"
check "widths either way, the same terrain" cmp -s "$work/w1.json" "$work/w2.json"
expect 0 "'-o -' is stdout" -- terrain generate ramp -o -;  contains "$out" '"format": "slipstep.terrain/1"' "ramp on stdout"
expect 2 "missing terrain file" -- segment "$work/none.json";  contains "$err" "none.json" "names the file"
echo '{"format": "slipstep.terrain/1", "profile": [[0, 0], [1, 0], [0.5, 0]]}' >"$work/bad.json"
expect 2 "bad terrain" -- segment "$work/bad.json";  contains "$err" "profile\[2\]\[0\]: x must not decrease" "names the point"
echo '{"format": "other/1"}' >"$work/fmt.json"
expect 2 "unknown format" -- segment "$work/fmt.json";  contains "$err" "format: unknown format" "names the format"
expect 2 "bad resolution" -- segment "$data/terrains/water.json" --candidates --resolution -1
expect 2 "unwritable svg" -- segment "$data/terrains/water.json" --svg /nonexistent/dir/x.svg
contains "$err" "/nonexistent/dir/x.svg" "names the svg path"

# A long terrain segments without candidates (the candidate count is checked only for them).
python3 -c 'import json; print(json.dumps({"format": "slipstep.terrain/1", "profile": [[0, 0], [1e6, 0]]}))' >"$work/long.json"
expect 0 "long terrain, no candidates" -- segment "$work/long.json" --compact
expect 2 "long terrain with candidates" -- segment "$work/long.json" --candidates
contains "$err" "would give ~1e+07 candidate footholds" "says the candidate count"

finish
