# The `slipstep` executable: the use cases (jobs/, one function each, shared by the two front
# ends), the CLI subcommands (cli/) and the JSON-RPC service (service/).
# Everything but main.cpp is a library so that tests and the fuzzer exercise it without a process.
add_library(slipstep_app STATIC
  jobs/execute.cpp
  jobs/sweep.cpp
  jobs/walk.cpp
  jobs/campaign.cpp
  jobs/envelope.cpp
  jobs/method_params.cpp
  service/rpc_service.cpp
  service/plain_jump.cpp
  cli/cmd_jump.cpp
  cli/cmd_plan.cpp
  cli/cmd_serve.cpp
  cli/cmd_terrain.cpp
  cli/cmd_experiment.cpp
  cli/cmd_model.cpp
  cli/cmd_execute.cpp
  cli/cmd_walk.cpp
  cli/cmd_campaign.cpp
  cli/cmd_envelope.cpp
  cli/cmd_view.cpp
)
target_include_directories(slipstep_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(slipstep_app PUBLIC slipstep::io slipstep::render slipstep::mujoco CLI11::CLI11
                                   PRIVATE Threads::Threads)
target_compile_definitions(slipstep_app PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
slipstep_set_warnings(slipstep_app)

add_executable(slipstep cli/main.cpp)
target_compile_definitions(slipstep PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
target_link_libraries(slipstep PRIVATE slipstep_app)
slipstep_set_warnings(slipstep)

# The maintenance tool of scripts/regenerate-gaits.sh: optimises the 4-link's gaits from scratch
# and writes them as a stored gait library (data/gaits/). Built beside slipstep, not installed.
add_executable(slipstep_gaits gaits_tool.cpp)
target_link_libraries(slipstep_gaits PRIVATE slipstep_app)
slipstep_set_warnings(slipstep_gaits)
slipstep_fuzz_coverage(slipstep_app)  # the fuzzer's subject (cmake/SlipstepWarnings.cmake)
