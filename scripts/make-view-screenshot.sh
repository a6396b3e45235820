#!/usr/bin/env bash
# The README's screenshot of the viewer (docs/view.png): the browser test's page of the yard's
# execution at its first step out of tolerance. Needs the build (scripts/build.sh) and Debian's
# chromium, chromium-driver and python3-selenium (scripts/setup-debian.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/python3 tests/app/view/view_browser_test.py build/app/slipstep data build/test-artifacts/view
cp build/test-artifacts/view/view-failed.png docs/view.png
echo "wrote docs/view.png"
