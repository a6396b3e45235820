#!/usr/bin/env bash
# `cmake --install` of the build tree into a fresh prefix, then the package imported from there
# (not from the build tree) by python3 run elsewhere, and the installed CLI.
# usage: install_test.sh BUILD_DIR PYTHON PACKAGE_DIR (PACKAGE_DIR relative to the prefix)
set -eu
build=$1; python=$2; package_dir=$3
prefix=$(mktemp -d); trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > "$prefix/install.log"
cd "$prefix"
export PYTHONPATH="$prefix/$package_dir"
"$python" - "$prefix" <<'PY'
import sys
import slipstep
prefix = sys.argv[1]
assert slipstep.__file__.startswith(prefix), f"imported {slipstep.__file__}, not the installed package"
r = slipstep.jump(apex={"x": 0.0, "y": 1.4, "vx": 3.0}, alpha_td=1.3)
assert r["status"] == "ok", r
import slipstep.campaign
print("installed package:", slipstep.__file__, "version", slipstep.version)
PY
"$python" -m slipstep.campaign --help | grep -q -- "--scheduler"
"$prefix/bin/slipstep" --version | grep -q "slipstep"
echo "install test passed: $prefix/bin/slipstep and $prefix/$package_dir/slipstep"
