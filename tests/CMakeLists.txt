# GoogleTest suites, one executable per module, plus CLI and install checks run by ctest.
include(GoogleTest)

# House warnings, minus -Wdangling-else: `if (c) EXPECT_...(x);` is idiomatic GoogleTest
# and the macro's internal if/else trips it.
# SLIPSTEP_SLOWDOWN scales the few wall-clock and memory allowances in tests: the
# sanitizers make code several times slower and keep freed memory in quarantine.
# Explicit CTest timeouts are multiplied by SLIPSTEP_TIMEOUT_SCALE for the same reason
# (a 4-link gait optimisation takes seconds in Release, minutes under ASan; the tests rebuild
# the stored gaits of data/gaits instead, but for GuoGaitLibrary's one cold solve).
if(SLIPSTEP_SANITIZE)
  set(SLIPSTEP_TIMEOUT_SCALE 6)
else()
  set(SLIPSTEP_TIMEOUT_SCALE 1)
endif()
function(slipstep_timeout seconds out)
  math(EXPR scaled "${seconds} * ${SLIPSTEP_TIMEOUT_SCALE}")
  set(${out} ${scaled} PARENT_SCOPE)
endfunction()

function(slipstep_test_warnings target)
  slipstep_set_warnings(${target})
  target_compile_options(${target} PRIVATE -Wno-dangling-else)
  target_compile_definitions(${target} PRIVATE SLIPSTEP_SLOWDOWN=$<IF:$<BOOL:${SLIPSTEP_SANITIZE}>,8,1>)
endfunction()

add_executable(test_dynamics
  dynamics/test_params.cpp
  dynamics/test_active_stance.cpp
  dynamics/test_apex_map.cpp
  dynamics/test_oracle.cpp
)
target_link_libraries(test_dynamics PRIVATE slipstep::dynamics GTest::gtest_main Boost::headers)
slipstep_test_warnings(test_dynamics)
gtest_discover_tests(test_dynamics DISCOVERY_TIMEOUT 60)

add_executable(test_terrain
  terrain/test_terrain.cpp
  terrain/test_segmentation.cpp
  terrain/test_clearance.cpp
  terrain/test_generators.cpp
  terrain/test_segmentation_work.cpp
  terrain/test_heightmap.cpp
)
target_link_libraries(test_terrain PRIVATE slipstep::terrain slipstep::io GTest::gtest_main)
target_compile_definitions(test_terrain PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_terrain)
gtest_discover_tests(test_terrain DISCOVERY_TIMEOUT 60)

add_executable(test_planner
  planner/test_planner.cpp
  planner/test_graph_search.cpp
  planner/test_algorithm1.cpp
  planner/test_ompl.cpp
  planner/test_world.cpp
)
target_link_libraries(test_planner PRIVATE slipstep::planner slipstep::io GTest::gtest_main)
target_include_directories(test_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_planner PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_planner)
gtest_discover_tests(test_planner DISCOVERY_TIMEOUT 120)

# The SVG canvas and the drawings (plot, render).
add_executable(test_render render/test_svg.cpp render/test_plan_svg.cpp)
target_link_libraries(test_render PRIVATE slipstep::render GTest::gtest_main)
target_include_directories(test_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_render PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_render)
gtest_discover_tests(test_render DISCOVERY_TIMEOUT 60)
# The drawings from real runs of the bundled requests (plans executed, walks, experiments).
add_executable(test_render_drawings render/test_drawings.cpp)
target_link_libraries(test_render_drawings PRIVATE slipstep_app GTest::gtest_main)
target_include_directories(test_render_drawings PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_render_drawings PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_render_drawings)
gtest_discover_tests(test_render_drawings DISCOVERY_TIMEOUT 60)

# The browser viewer's data and the robot figure it draws (render/view_html, multibody).
add_executable(test_view render/test_view_html.cpp)
target_link_libraries(test_view PRIVATE slipstep::render GTest::gtest_main)
target_compile_definitions(test_view PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_view)
gtest_discover_tests(test_view DISCOVERY_TIMEOUT 60)

add_subdirectory(bipedal_slip)
add_subdirectory(multibody)
add_subdirectory(regulation)
add_subdirectory(execution)

# The service as a child process, talked to through pipes.
add_executable(test_service app/service/test_protocol.cpp app/service/test_service_bounds.cpp)
target_link_libraries(test_service PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
target_compile_definitions(test_service PRIVATE SLIPSTEP_BINARY="$<TARGET_FILE:slipstep>"
                                                SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(test_service slipstep)
slipstep_test_warnings(test_service)
slipstep_timeout(120 t)
gtest_discover_tests(test_service DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${t})

if(SLIPSTEP_FUZZ)
  add_subdirectory(fuzz)
endif()

add_executable(test_codec io/test_codec.cpp io/test_strict_readers.cpp io/test_gait_codec.cpp io/test_model_json.cpp
                          io/test_terrain_data.cpp io/test_file_access.cpp io/test_heightmap_json.cpp
                          io/test_plan_trajectory.cpp)
target_link_libraries(test_codec PRIVATE slipstep_app PNG::PNG GTest::gtest_main)
target_compile_definitions(test_codec PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_codec)
gtest_discover_tests(test_codec DISCOVERY_TIMEOUT 60)

# The service's fast jump path against the general path, line by line, in process.
add_executable(test_plain_jump app/service/test_plain_jump.cpp)
target_link_libraries(test_plain_jump PRIVATE slipstep_app GTest::gtest_main)
target_compile_definitions(test_plain_jump PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_plain_jump)
gtest_discover_tests(test_plain_jump DISCOVERY_TIMEOUT 60)

add_executable(test_experiment_codec io/test_experiment_codec.cpp)
target_link_libraries(test_experiment_codec PRIVATE slipstep_app GTest::gtest_main)
target_compile_definitions(test_experiment_codec PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_experiment_codec)
gtest_discover_tests(test_experiment_codec DISCOVERY_TIMEOUT 60 TEST_PREFIX "experiment_codec.")

# Execution campaigns (app/jobs/campaign.cpp, io/campaign_codec.hpp): reader, runs, judgement,
# summary, and the runner's determinism and resuming on a small 3-link campaign in MuJoCo.
# Planning envelopes: the sweep reader, the box search against a brute force, the cells' plans,
# the stored envelopes against their sweeps and the plant.
add_executable(test_envelope app/test_envelope.cpp)
target_link_libraries(test_envelope PRIVATE slipstep_app GTest::gtest_main)
target_compile_definitions(test_envelope PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_envelope)
gtest_discover_tests(test_envelope DISCOVERY_TIMEOUT 60)

add_executable(test_campaign app/test_campaign.cpp)
target_link_libraries(test_campaign PRIVATE slipstep_app GTest::gtest_main)
target_compile_definitions(test_campaign PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_campaign)
slipstep_timeout(300 t)
gtest_discover_tests(test_campaign DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${t})

# Cooperative cancellation and progress (common/stop_token.hpp): plan executions through the
# execute use case on both plants (the stored regression plans and reports), the 4-link's gait
# optimisation, walks of the 5-DOF biped and their work bounds, the bipedal SLIP and its basin,
# regulation experiments.
# The executed trajectory of a report (ExecutorOptions::trajectory_dt): its sampling, phases,
# momentum balance of its recorded forces, and its CSV and JSON forms.
add_executable(test_trajectory execution/test_trajectory.cpp)
target_link_libraries(test_trajectory PRIVATE slipstep_app GTest::gtest_main)
target_compile_definitions(test_trajectory PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_trajectory)
gtest_discover_tests(test_trajectory DISCOVERY_TIMEOUT 60)

add_executable(test_stop execution/test_stop.cpp)
target_link_libraries(test_stop PRIVATE slipstep_app slipstep::regulation GTest::gtest_main)
target_compile_definitions(test_stop PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_stop)
gtest_discover_tests(test_stop DISCOVERY_TIMEOUT 60)

# The README's main job (scripts/run-default.sh) writes out/piovan_fig6.plan.json; the fixture
# runs that same command, and the test reads the file through the independent validator.
add_test(NAME default_job.plan
         COMMAND bash -c "mkdir -p out && \"$1\" plan data/requests/piovan_fig6.json -o out/piovan_fig6.plan.json --svg out/piovan_fig6.plan.svg"
                 default_job $<TARGET_FILE:slipstep>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(default_job.plan PROPERTIES FIXTURES_SETUP default_job)
add_executable(test_default_job app/test_default_job.cpp)
target_link_libraries(test_default_job PRIVATE slipstep_app GTest::gtest_main)
target_include_directories(test_default_job PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_default_job PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                           SLIPSTEP_DEFAULT_PLAN="${PROJECT_SOURCE_DIR}/out/piovan_fig6.plan.json")
slipstep_test_warnings(test_default_job)
gtest_discover_tests(test_default_job DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED default_job)

# The executable as a user meets it: exit codes, JSON on stdout, messages on stderr.
add_test(NAME cli.jump COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_jump_test.sh
                               $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

add_test(NAME cli.terrain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_terrain_test.sh
                                  $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
add_test(NAME cli.heightmap COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_heightmap_test.sh
                                    $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

add_test(NAME cli.plan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_plan_test.sh
                               $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
slipstep_timeout(300 t)
set_tests_properties(cli.plan PROPERTIES TIMEOUT ${t})

add_test(NAME cli.execute COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_execute_test.sh
                                  $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
slipstep_timeout(120 t)
set_tests_properties(cli.execute PROPERTIES TIMEOUT ${t})

add_test(NAME cli.model COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_model_test.sh
                                $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

add_test(NAME cli.experiment COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_experiment_test.sh
                                     $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
slipstep_timeout(120 t)
set_tests_properties(cli.experiment PROPERTIES TIMEOUT ${t})

add_test(NAME cli.walk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_walk_test.sh
                               $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
slipstep_timeout(300 t)
set_tests_properties(cli.walk PROPERTIES TIMEOUT ${t})

add_test(NAME cli.envelope COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_envelope_test.sh
                                   $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

add_test(NAME cli.view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_view_test.sh
                               $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

# The viewer's page in a real browser: Debian's headless Chromium through chromedriver and Selenium (from
# scripts/setup-debian.sh). Without them the test fails and says so, rather than being skipped.
# Its screenshots are the test's artefacts, in the build tree.
# Debian's python3, which has Debian's Selenium (python3-selenium), whatever python3 comes first
# on the PATH.
if(DEFINED SLIPSTEP_PYTHON_EXECUTABLE)
  set(_view_python ${SLIPSTEP_PYTHON_EXECUTABLE})
elseif(EXISTS /usr/bin/python3)
  set(_view_python /usr/bin/python3)
else()
  set(_view_python python3)
endif()
add_test(NAME view.browser
         COMMAND ${_view_python} ${CMAKE_CURRENT_SOURCE_DIR}/app/view/view_browser_test.py $<TARGET_FILE:slipstep>
                 ${PROJECT_SOURCE_DIR}/data ${PROJECT_BINARY_DIR}/test-artifacts/view)
slipstep_timeout(180 t)
set_tests_properties(view.browser PROPERTIES TIMEOUT ${t})

add_test(NAME cli.campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/cli_campaign_test.sh
                                   $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)
slipstep_timeout(120 t)
set_tests_properties(cli.campaign PROPERTIES TIMEOUT ${t})

# The README's figures about execution and walking, held to the precision they are printed at:
# the tables and accuracies of the stored regression reports (which test_execution re-executes),
# and the walking table, recomputed by `slipstep walk`.
add_test(NAME docs.readme_tables COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_readme_tables.py
                                         ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/data)
add_test(NAME docs.readme_walking COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_readme_walking.py
                                          $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/README.md
                                          ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/readme_walking)
slipstep_timeout(600 t)
set_tests_properties(docs.readme_walking PROPERTIES TIMEOUT ${t})
# The README's walkthrough, run as written, and the outcome it states.
add_test(NAME docs.readme_workflow COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_readme_workflow.py
         $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/data
         ${CMAKE_CURRENT_BINARY_DIR}/readme_workflow)
add_test(NAME docs.readme_walkthrough COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_readme_walkthrough.py
                                              $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/README.md
                                              ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/readme_walkthrough)

# Install the project into a scratch prefix and build a tiny consumer against it with
# find_package(slipstep), as another CMake project would. Not under the sanitizers: the
# installed static libraries would need the consumer to link the sanitizer runtimes too.
if(NOT SLIPSTEP_SANITIZE)
add_test(NAME install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.sh
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_consumer_work
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer ${CMAKE_COMMAND})
slipstep_timeout(600 t)
set_tests_properties(install.consumer PROPERTIES TIMEOUT ${t})
endif()

# The layers of the README's architecture: each module includes only those below it, and CGAL,
# OMPL / Boost.Graph, nlohmann-json and NLopt stay in their modules.
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.sh ${PROJECT_SOURCE_DIR})

# MuJoCo as the independent plant (issue 16): the MJCF checked by MuJoCo's own dynamics.
add_executable(test_mujoco mujoco/test_mjcf.cpp mujoco/test_plant.cpp)
target_link_libraries(test_mujoco PRIVATE slipstep::mujoco slipstep::io mujoco::mujoco GTest::gtest_main)
target_compile_definitions(test_mujoco PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_mujoco)
gtest_discover_tests(test_mujoco DISCOVERY_TIMEOUT 60)

# The Python package (python/): pytest over the build tree's package, against the CLI.
if(TARGET _slipstep)
  add_test(NAME python.pytest
           COMMAND ${SLIPSTEP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SLIPSTEP_BINARY=$<TARGET_FILE:slipstep>;SLIPSTEP_DATA_DIR=${PROJECT_SOURCE_DIR}/data"
    TIMEOUT 600)
  add_test(NAME python.install
           COMMAND bash ${PROJECT_SOURCE_DIR}/python/tests/install_test.sh ${CMAKE_BINARY_DIR}
                   ${SLIPSTEP_PYTHON_EXECUTABLE} ${SLIPSTEP_PYTHON_INSTALL_DIR})
  set_tests_properties(python.install PROPERTIES TIMEOUT 120)
endif()
