# Tests of slipstep::slip (issue 9): the bipedal SLIP against independent integration.
add_executable(test_slip test_bipedal_slip.cpp test_bipedal_walking.cpp)
target_link_libraries(test_slip PRIVATE slipstep::slip GTest::gtest_main Boost::headers)
slipstep_test_warnings(test_slip)
gtest_discover_tests(test_slip DISCOVERY_TIMEOUT 60)
