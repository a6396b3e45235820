#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UBSan, in its own build dir ./build-sanitize
# (scripts/sanitize-config.sh: clang-14, -O1, coverage-instrumented so that scripts/fuzz.sh
# reuses the tree), so the Release build in ./build is untouched. Exits non-zero on any build
# failure, test failure or sanitizer report (both sanitizers abort on the first error). Extra
# arguments go to CMake's configure. Expects the dependencies of scripts/setup-debian.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${SLIPSTEP_JOBS:-2}"

start=$(date +%s)
source scripts/sanitize-config.sh "$@"

# Set before the build too: gtest_discover_tests runs the test binaries at build time.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cmake --build "$dir" -j"$jobs"
built=$(date +%s)

status=0
ctest --test-dir "$dir" --output-on-failure -j"$jobs" --timeout 1800 || status=$?
end=$(date +%s)
echo "test-sanitizers: $([ "$status" -eq 0 ] && echo PASS || echo FAIL)" \
     "(build $((built - start)) s, tests $((end - built)) s)"
exit "$status"
