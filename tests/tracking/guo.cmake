# Tests of the Guo 4-link executor (issue 8 items 3, 4): static boundary optimisation, collision
# model, single-shooting gait re-simulated independently by simulateHybrid, reproduction numbers;
# the plan executor on the 4-link (test_guo_executor.cpp); the stored gaits (test_guo_library.cpp:
# the suite's one gait optimisation; the other tests rebuild data/gaits' gaits, read by the codec).
add_executable(test_guo
  ${CMAKE_CURRENT_SOURCE_DIR}/test_guo.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_guo_executor.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_guo_library.cpp
)
target_include_directories(test_guo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_guo PRIVATE slipstep::tracking slipstep_codec GTest::gtest_main Boost::headers)
target_compile_definitions(test_guo PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_guo)
gtest_discover_tests(test_guo DISCOVERY_TIMEOUT 60)
