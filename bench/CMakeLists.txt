# slipstep_bench: one Google Benchmark program timing the closed-form apex maps against
# the numerical oracle at matching accuracy, and printing the speed-up (see bench_jump.cpp).
add_executable(slipstep_bench bench_jump.cpp)
target_link_libraries(slipstep_bench PRIVATE slipstep::dynamics benchmark::benchmark)
slipstep_set_warnings(slipstep_bench)
