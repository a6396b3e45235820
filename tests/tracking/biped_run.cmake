# Tests of running plans on the 5-DOF biped (issue 9 item 9).
add_executable(test_biped_run ${CMAKE_CURRENT_LIST_DIR}/test_biped_run.cpp)
target_include_directories(test_biped_run PRIVATE ${CMAKE_CURRENT_LIST_DIR} ${CMAKE_CURRENT_LIST_DIR}/..)
target_link_libraries(test_biped_run PRIVATE slipstep::tracking slipstep::planner slipstep_codec GTest::gtest_main)
target_compile_definitions(test_biped_run PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_biped_run)
gtest_discover_tests(test_biped_run DISCOVERY_TIMEOUT 60)
