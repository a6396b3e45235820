# libFuzzer targets (SLIPSTEP_FUZZ=ON, Clang only), in the sanitized tree of
# scripts/sanitize-config.sh, where the input-handling libraries (io, app, terrain) are
# coverage-instrumented (slipstep_fuzz_coverage); this file only adds the fuzzer entry points,
# linked with the libFuzzer driver.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "slipstep: fuzz targets need Clang (compiler is ${CMAKE_CXX_COMPILER_ID}); skipped")
  return()
endif()

set(SLIPSTEP_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

# The line handler of `slipstep serve`: every input is one or more request lines.
add_executable(fuzz_rpc fuzz_rpc.cpp)
target_compile_options(fuzz_rpc PRIVATE ${SLIPSTEP_FUZZ_FLAGS})
target_link_options(fuzz_rpc PRIVATE ${SLIPSTEP_FUZZ_FLAGS})
target_link_libraries(fuzz_rpc PRIVATE slipstep_app nlohmann_json::nlohmann_json)
slipstep_set_warnings(fuzz_rpc)
