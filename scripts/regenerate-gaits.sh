#!/usr/bin/env bash
# Rewrites the stored Guo 4-link gaits, data/gaits/guo4.gaits.json, from scratch: every gait the
# bundled tests, the regression cases and the README's 4-link examples execute is optimised
# again (no stored gait is read) and written with its decision variables (data/gaits/README.md).
# Run it after a deliberate change to the 4-link model, the executor's settings or the gait
# optimisation; the tests fail until then (a gait they need is no longer stored: they assert
# that nothing is re-optimised). About a minute in Release.
# Usage: scripts/regenerate-gaits.sh [path/to/build]   (default: build; needs its slipstep and slipstep_gaits)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
bin=$build/app/slipstep
tool=$build/app/slipstep_gaits
for b in "$bin" "$tool"; do
  [ -x "$b" ] || { echo "regenerate-gaits: no $(basename "$b") at $b (build it, or give the build folder)" >&2; exit 2; }
done
model=$root/data/models/guo4.json
out=$root/data/gaits/guo4.gaits.json
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# The plans the gaits run (data/gaits/guo4_*.plan.json: the regression's 4-link requests as they
# were planned inside the gaits' window, 84.4-85.3 deg, before the SLIP executor's envelope;
# tests/app/cli/cli_execute_test.sh and the service's tests execute guo4_flat with
# --guo-controller gaits), executed on both plants (MuJoCo and the internal one), since a step's
# command depends on the foothold the previous step achieved on the plant.
plans=()
for p in "$root"/data/gaits/guo4_*.plan.json; do plans+=(--plan "$p"); done
[ ${#plans[@]} -gt 0 ] || { echo "regenerate-gaits: no data/gaits/guo4_*.plan.json" >&2; exit 1; }

# Under the executor's default settings (the real-sole gait problem): those plans, and
# the nominal gait Ls 0.25 m, h 0, Vx 0.5 m/s (tests/execution/test_guo.cpp's real-sole hop and
# test_guo_executor.cpp's two-step plan, whose steps both round to it).
"$tool" "$model" "${plans[@]}" --command 0.25,0,0.5 -o "$tmp/real_sole.json"
# Table II's postures on a sole 0.1 m longer at each end (test_guo.cpp's relaxed hop).
"$tool" "$model" --problem relaxed --command 0.25,0,0.5 --merge "$tmp/real_sole.json" -o "$tmp/relaxed.json"
# The paper's problem (Table II, the real sole, F_y(T_st) = 0): test_guo.cpp's paper gait. Its
# stance is infeasible (README, "4-link hopper"): stored as the optimiser leaves it, so the tool's
# exit status 1 is expected here.
rc=0; "$tool" "$model" --problem paper --command 0.25,0,0.5 --merge "$tmp/relaxed.json" -o "$tmp/all.json" || rc=$?
[ "$rc" -le 1 ] || { echo "regenerate-gaits: slipstep_gaits failed with exit $rc" >&2; exit 1; }
mkdir -p "$(dirname "$out")"
if [ -f "$out" ] && cmp -s "$tmp/all.json" "$out"; then
  echo "regenerate-gaits: $out unchanged"
else
  cp "$tmp/all.json" "$out"
  echo "regenerate-gaits: wrote $out ($(grep -c '"key"' "$out") gaits)"
fi
