# slipstep_bench: one Google Benchmark program timing the closed-form apex maps against
# the numerical oracle at matching accuracy, and printing the speed-up (see bench_jump.cpp).
add_executable(slipstep_bench bench_jump.cpp)
target_link_libraries(slipstep_bench PRIVATE slipstep::dynamics benchmark::benchmark)
slipstep_set_warnings(slipstep_bench)

# slipstep_bench_terrain: segmentation, candidates and clearance queries on a 1 km terrain
# (see bench_terrain.cpp).
add_executable(slipstep_bench_terrain bench_terrain.cpp)
target_link_libraries(slipstep_bench_terrain PRIVATE slipstep::terrain slipstep::io slipstep::render benchmark::benchmark)
slipstep_set_warnings(slipstep_bench_terrain)

# slipstep_bench_planner: each planner on Piovan Fig 6 and graph on 1 km (see the file).
add_executable(slipstep_bench_planner bench_planner.cpp)
target_link_libraries(slipstep_bench_planner PRIVATE slipstep::planner slipstep::io)
target_compile_definitions(slipstep_bench_planner PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_set_warnings(slipstep_bench_planner)

# slipstep_load_service: load driver for `slipstep serve` (100k jumps, 1k Fig 6 plans, 1%
# malformed lines over the JSON-RPC pipes; see load_service.cpp for targets and options).
find_package(Threads REQUIRED)
add_executable(slipstep_load_service load_service.cpp)
target_link_libraries(slipstep_load_service PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(slipstep_load_service PRIVATE SLIPSTEP_BINARY="$<TARGET_FILE:slipstep>"
                                                         SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(slipstep_load_service slipstep)
slipstep_set_warnings(slipstep_load_service)

# slipstep_bench_multibody: M, h, constrained dynamics, impacts and hybrid simulation of the
# planar robot models (see bench_multibody.cpp).
add_executable(slipstep_bench_multibody bench_multibody.cpp)
target_link_libraries(slipstep_bench_multibody PRIVATE slipstep::multibody slipstep::terrain slipstep::io benchmark::benchmark)
slipstep_set_warnings(slipstep_bench_multibody)

# slipstep_bench_execution: the MuJoCo and the internal plant side by side: stepping speed of
# each model and wall time of a 20-step plan per robot (see bench_execution.cpp for targets).
add_executable(slipstep_bench_execution bench_execution.cpp)
target_link_libraries(slipstep_bench_execution PRIVATE slipstep::mujoco slipstep::planner slipstep::io benchmark::benchmark)
target_compile_definitions(slipstep_bench_execution PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_set_warnings(slipstep_bench_execution)

# slipstep_soak_service: the service's guarantees as ratios measured in one run (jump overhead
# against the in-process closed form, Fig 6 plan p99 under load against its idle p50, an
# overload of every method at 4x the sustainable rate; see soak_service.cpp).
add_executable(slipstep_soak_service soak_service.cpp)
target_link_libraries(slipstep_soak_service PRIVATE slipstep::io nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(slipstep_soak_service PRIVATE SLIPSTEP_BINARY="$<TARGET_FILE:slipstep>"
                                                         SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(slipstep_soak_service slipstep)
slipstep_set_warnings(slipstep_soak_service)

# slipstep_bench_service: where a `jump` request's time goes inside the service (parse, read,
# evaluate, serialise, the whole line), the profile behind the service's fast jump path.
add_executable(slipstep_bench_service bench_service.cpp)
target_link_libraries(slipstep_bench_service PRIVATE slipstep_app benchmark::benchmark)
target_compile_definitions(slipstep_bench_service PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_set_warnings(slipstep_bench_service)
