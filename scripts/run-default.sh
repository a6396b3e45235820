#!/usr/bin/env bash
# The README's first command: set up, build, and run the main job on the bundled default.
# For now the main job is one apex-to-apex jump (Piovan and Byl, Fig 3); the planner
# (issue 4) will replace it with planning the bundled terrain.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
./build/server/slipstep jump data/requests/jump_fig3.json
