# The `slipstep` executable: CLI subcommands (and, from issue 5, the JSON-RPC service).
# The JSON codec is a separate library so that tests can exercise it without a process.
add_library(slipstep_codec STATIC src/json_codec.cpp src/plan_codec.cpp)
target_include_directories(slipstep_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slipstep_codec PUBLIC slipstep::planner nlohmann_json::nlohmann_json)
slipstep_set_warnings(slipstep_codec)

add_executable(slipstep src/main.cpp src/cmd_jump.cpp src/cmd_plan.cpp src/cmd_terrain.cpp)
target_compile_definitions(slipstep PRIVATE SLIPSTEP_VERSION="${PROJECT_VERSION}")
target_link_libraries(slipstep PRIVATE slipstep_codec CLI11::CLI11)
slipstep_set_warnings(slipstep)
