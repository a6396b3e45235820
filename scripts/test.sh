#!/usr/bin/env bash
# The whole test suite from a fresh Debian 12 machine: install dependencies, build, ctest.
# Exits non-zero on any failure. This is the README's second command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"${SLIPSTEP_JOBS:-2}" --timeout 900
