# slipstep::io — every JSON document the project reads or writes: terrains, robot models, jump,
# plan, execution, experiment, sweep and walk requests and results, terrain generator fields.
# One set of strict field readers (strict_json.hpp) and one field-error type (common::FieldError);
# nlohmann-json is used here and in the application only.
slipstep_add_module(io
  src/terrain_json.cpp
  src/model_json.cpp
  src/json_codec.cpp
  src/file_access.cpp
  src/strict_json.cpp
  src/plain_json.cpp
  src/generator_params.cpp
  src/plan_codec.cpp
  src/execution_codec.cpp
  src/gait_codec.cpp
  src/experiment_codec.cpp
  src/walk_codec.cpp
  src/campaign_codec.cpp
  src/envelope_codec.cpp
  src/heightmap_json.cpp
)
target_link_libraries(slipstep_io
  PUBLIC slipstep_execution slipstep_planner slipstep_regulation nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads PNG::PNG)
slipstep_fuzz_coverage(slipstep_io)  # the fuzzer's subject (cmake/SlipstepWarnings.cmake)
