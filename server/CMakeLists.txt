# The `slipstep` executable: CLI subcommands and the JSON-RPC service. The JSON codec and the
# service are a library so that tests and the fuzzer exercise them without a process.
add_library(slipstep_codec STATIC
  src/json_codec.cpp
  src/strict_json.cpp
  src/plan_codec.cpp
  src/service/rpc_service.cpp
  src/generator_params.cpp
  src/experiment_codec.cpp
  src/experiment_svg.cpp
  src/execution_codec.cpp
  src/gait_codec.cpp
  src/walk_codec.cpp
  src/walk_svg.cpp
)
target_include_directories(slipstep_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slipstep_codec PUBLIC slipstep::planner slipstep::regulation slipstep::tracking nlohmann_json::nlohmann_json
                                     PRIVATE Threads::Threads)
target_compile_definitions(slipstep_codec PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
slipstep_set_warnings(slipstep_codec)

add_executable(slipstep src/main.cpp src/cmd_jump.cpp src/cmd_plan.cpp src/cmd_serve.cpp
                        src/cmd_terrain.cpp src/cmd_experiment.cpp src/cmd_model.cpp src/cmd_execute.cpp
                        src/cmd_walk.cpp)
target_compile_definitions(slipstep PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
target_link_libraries(slipstep PRIVATE slipstep_codec slipstep::multibody CLI11::CLI11)
slipstep_set_warnings(slipstep)

# The maintenance tool of scripts/regenerate-gaits.sh: optimises the 4-link's gaits from scratch
# and writes them as a stored gait library (data/gaits/). Built beside slipstep, not installed.
add_executable(slipstep_gaits src/gaits_tool.cpp)
target_link_libraries(slipstep_gaits PRIVATE slipstep_codec CLI11::CLI11)
slipstep_set_warnings(slipstep_gaits)
