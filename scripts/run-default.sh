#!/usr/bin/env bash
# The README's first command: set up, build, and run the main job on the bundled default:
# plan the paper's Fig 6 scenario (50 m rough terrain, perception range 10 m) and write the
# plan as JSON and SVG to ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
mkdir -p out
./build/app/slipstep plan data/requests/piovan_fig6.json -o out/piovan_fig6.plan.json \
  --svg out/piovan_fig6.plan.svg
echo "wrote out/piovan_fig6.plan.json and out/piovan_fig6.plan.svg"
