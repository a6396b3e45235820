#!/usr/bin/env bash
# usage: run.sh BUILD_DIR WORK_DIR CONSUMER_SRC CMAKE
# Installs the already-built project into WORK_DIR/prefix, then configures, builds and runs
# the consumer against that prefix only.
set -euo pipefail
build=$1; work=$2; src=$3; cmake=$4
rm -rf "$work"; mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -x "$work/prefix/bin/slipstep"
test -f "$work/prefix/include/slipstep/dynamics/apex_map.hpp"
"$cmake" -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log"
"$cmake" --build "$work/build" >"$work/build.log"
"$work/build/consumer"
"$work/prefix/bin/slipstep" --version
