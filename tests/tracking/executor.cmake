# The plan executor and the planning-vs-execution regression (issue 8): its own executable so
# that it links the planner (the regression re-plans each stored case).
add_executable(test_execution
  ${CMAKE_CURRENT_LIST_DIR}/test_executor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_regression.cpp
)
target_include_directories(test_execution PRIVATE ${CMAKE_CURRENT_LIST_DIR} ${CMAKE_CURRENT_LIST_DIR}/..)
target_link_libraries(test_execution PRIVATE slipstep::tracking slipstep::planner slipstep_codec GTest::gtest_main)
target_compile_definitions(test_execution PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_execution)
gtest_discover_tests(test_execution DISCOVERY_TIMEOUT 60)
