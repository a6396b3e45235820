# Tests of the 5-DOF biped walking controllers (issue 9 items 4-8): pinned and reduced dynamics
# against the floating model's constrained dynamics, the controllers' closed-loop claims, walks.
add_executable(test_biped
  ${CMAKE_CURRENT_SOURCE_DIR}/test_biped.cpp
)
target_include_directories(test_biped PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_biped PRIVATE slipstep::tracking GTest::gtest_main Boost::headers)
target_compile_definitions(test_biped PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_biped)
gtest_discover_tests(test_biped DISCOVERY_TIMEOUT 60)
