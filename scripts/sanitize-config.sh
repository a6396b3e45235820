#!/usr/bin/env bash
# Configures ./build-sanitize, the one sanitized tree that scripts/test-sanitizers.sh (the whole
# suite) and scripts/fuzz.sh (the service's libFuzzer target) share: clang-14 with ASan + UBSan,
# the input-handling libraries coverage-instrumented for libFuzzer, -O2 with line tables only.
#
# Why clang -O2 -gline-tables-only: measured per translation unit (user CPU, ASan + UBSan),
# multibody/src/hybrid.cpp takes 86 s with gcc -O2 -g (the previous RelWithDebInfo build),
# 44 s with gcc -O1 -g1, 28 s with clang -O1 and 31 s with clang -O2 (both with the fuzzer's
# coverage); the biped executor 67, 19 and 12 s. -O1 was tried for the whole suite (build 705 s)
# and dropped: the Eigen-heavy executions ran several times slower (an 8-step 3-link execute
# 32 s, the biped-running tests minutes each), more than the 10 % of compile time -O2 costs.
# One tree instead of two also drops the fuzzer's own build of every library. Line tables give
# file:line in the sanitizers' reports.
# The Python package is left out: an ASan-instrumented extension module cannot be loaded by an
# uninstrumented python3 (its tests run in the Release tree).
# Sourced: sets $dir and configures it (extra arguments go to CMake).
dir=build-sanitize
cxx="${SLIPSTEP_SANITIZE_CXX:-}"
if [ -z "$cxx" ]; then  # Debian's clang-14 package installs clang++-14; `clang` adds clang++
  cxx=clang++-14
  command -v "$cxx" >/dev/null 2>&1 || cxx=clang++
fi
command -v "$cxx" >/dev/null 2>&1 || { echo "sanitize: $cxx not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; }
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
[ -f "$dir/CMakeCache.txt" ] && generator=()   # keep the generator of an existing dir
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$dir" "${generator[@]}" "${launcher[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O2 -gline-tables-only -DNDEBUG" \
  -DSLIPSTEP_SANITIZE=ON -DSLIPSTEP_FUZZ=ON -DSLIPSTEP_BUILD_TESTS=ON -DSLIPSTEP_BUILD_BENCH=OFF \
  -DSLIPSTEP_PYTHON=OFF "$@"
