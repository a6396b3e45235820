#!/usr/bin/env bash
# Fuzzes the JSON-RPC line handler (tests/fuzz/fuzz_rpc.cpp) for SECONDS (default 120) with
# libFuzzer + ASan + UBSan. It is built in ./build-sanitize (scripts/sanitize-config.sh: the
# whole project with clang, coverage-instrumented, shared with scripts/test-sanitizers.sh, so
# after that script only the fuzzer itself is linked), and it runs on a copy of the seed corpus
# so the repository is never modified. Exits non-zero on any crash, leak, sanitizer report or
# timeout; the reproducer is left in build-sanitize/fuzz-artifacts/. Needs clang-14 and
# libclang-rt-14-dev besides the packages of scripts/setup-debian.sh.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-120}"
jobs="${SLIPSTEP_JOBS:-2}"

start=$(date +%s)
set --                              # no CMake arguments: the sourced script passes "$@" on
source scripts/sanitize-config.sh   # the tree of scripts/test-sanitizers.sh: only fuzz_rpc is new
cmake --build "$dir" -j"$jobs" --target fuzz_rpc
built=$(date +%s)

corpus="$dir/fuzz-corpus"          # the seeds plus what this run finds; rebuilt every run
artifacts="$dir/fuzz-artifacts/"
rm -rf "$corpus" "$artifacts"
mkdir -p "$corpus" "$artifacts"
cp tests/fuzz/corpus/* "$corpus/"
seeds=$(find "$corpus" -type f | wc -l)

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
log="$dir/fuzz.log"
status=0
"$dir/tests/fuzz/fuzz_rpc" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" \
  >"$log" 2>&1 || status=$?
end=$(date +%s)

runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
found=$(find "$corpus" -type f | wc -l)
crashes=$(find "$artifacts" -type f | wc -l)
if [ "$status" -ne 0 ]; then
  tail -n 60 "$log"
  echo "fuzz: FAIL (exit $status): ${crashes} artifact(s) in $artifacts; log $log"
fi
echo "fuzz: $([ "$status" -eq 0 ] && echo PASS || echo FAIL) — fuzz_rpc ${runs:-?} runs in" \
     "$((end - built)) s (build $((built - start)) s), ${cov:-cov: ?}, corpus $seeds -> $found inputs"
exit "$status"
