# Tests of slipstep::regulation (issue 6).
add_executable(test_regulation
  test_regulation.cpp
)
target_link_libraries(test_regulation PRIVATE slipstep::regulation GTest::gtest_main Boost::headers)
slipstep_test_warnings(test_regulation)
gtest_discover_tests(test_regulation DISCOVERY_TIMEOUT 60)
