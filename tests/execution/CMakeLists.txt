# Tests of slipstep::execution: the controllers against their own closed-loop claims, checked
# by independent Boost.Odeint integration of the full multibody dynamics (a pinned stance model
# and a floating flight model), the Tamaddoni 2010 periodic-hop reproduction, the executors and
# the planning-vs-execution regression.
function(slipstep_execution_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${name} PRIVATE slipstep::execution slipstep::io GTest::gtest_main Boost::headers)
  target_compile_definitions(${name} PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  slipstep_test_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

slipstep_execution_test(test_tracking test_stance.cpp test_flight.cpp test_correction.cpp test_shaped_stance.cpp test_tamaddoni_hop.cpp test_tamaddoni_paper_hop.cpp)
# Guo 4-link: static boundary optimisation, collision model, single-shooting gait re-simulated
# independently by simulateHybrid, reproduction numbers; the plan executor on the 4-link; the
# stored gaits (test_guo_library.cpp: the suite's one gait optimisation; the other tests rebuild
# data/gaits' gaits, read by the codec).
slipstep_execution_test(test_guo test_guo.cpp test_guo_executor.cpp test_guo_library.cpp test_guo_paper.cpp)
# The 5-DOF biped: pinned and reduced dynamics against the floating model's constrained
# dynamics, the walking controllers' closed-loop claims, walks; running plans.
slipstep_execution_test(test_biped test_biped.cpp test_biped_fixed_points.cpp)
slipstep_execution_test(test_biped_run test_biped_run.cpp)
# The plan executor and the planning-vs-execution regression (re-plans each stored case and
# executes it on both plants: MuJoCo and the internal one).
slipstep_execution_test(test_execution test_executor.cpp test_regression.cpp test_guo_slip.cpp)
target_link_libraries(test_execution PRIVATE slipstep::mujoco)
# Golden dump of the executors (a tool, not a test): every field of every report at %.17g, for
# the regression cases and variants of the options; a refactor of the executors compares it
# byte for byte before and after (floating-point output is a property of one build, so the dump
# is not stored). Usage: dump_execution OUT_DIR [CASE_SUBSTRING...].
add_executable(dump_execution dump_execution.cpp)
target_link_libraries(dump_execution PRIVATE slipstep::execution slipstep::io)
target_compile_definitions(dump_execution PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(dump_execution)
# The home hybrid simulator as a Plant against direct simulateHybrid runs (white box: the plant
# is private to the module); the sample-and-hold compensation against the continuous loop.
slipstep_execution_test(test_home_plant test_home_plant.cpp test_sample_hold.cpp)
target_include_directories(test_home_plant PRIVATE ${PROJECT_SOURCE_DIR}/execution/src)
# The contract of every registered executor, over the regression cases.
slipstep_execution_test(test_executor_contract test_executor_contract.cpp)
