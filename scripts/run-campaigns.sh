#!/usr/bin/env bash
# Runs the bundled execution campaigns (data/campaigns/*.json but the held-out heldout*.json) from scratch
# and stores their summaries as data/campaigns/results/NAME.summary.{json,csv,svg}, the figures
# the README quotes. Each campaign's runs go to out/campaigns/NAME/ (removed first, so nothing
# is resumed from an older build). A few minutes on 2 cores.
# Usage: scripts/run-campaigns.sh [path/to/build] [JOBS]   (default: build, 2); SLIPSTEP_BIN=FILE
# runs another slipstep binary (a copy, so the build can go on while the campaigns run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
jobs=${2:-2}
bin=${SLIPSTEP_BIN:-$build/app/slipstep}
[ -x "$bin" ] || { echo "run-campaigns: no slipstep at $bin (build it, or give the build folder)" >&2; exit 2; }
mkdir -p "$root/data/campaigns/results"
cd "$root"
for name in tamaddoni3 tamaddoni3_replan tamaddoni3_variable tamaddoni3_variable_replan tamaddoni3_short tamaddoni3_short_replan tamaddoni3_short_margin tamaddoni3_short_clearance garofalo5 garofalo5_replan garofalo5_short guo4; do
  out=out/campaigns/$name
  rm -rf "$out"
  "$bin" campaign "data/campaigns/$name.json" --out "$out" --jobs "$jobs" --quiet
  for ext in json csv svg; do cp "$out/summary.$ext" "data/campaigns/results/$name.summary.$ext"; done
done
