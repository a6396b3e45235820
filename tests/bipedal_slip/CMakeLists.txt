# Tests of slipstep::bipedal_slip (issue 9): the bipedal SLIP against independent integration.
add_executable(test_bipedal_slip test_bipedal_slip.cpp test_bipedal_walking.cpp)
target_link_libraries(test_bipedal_slip PRIVATE slipstep::bipedal_slip GTest::gtest_main Boost::headers)
slipstep_test_warnings(test_bipedal_slip)
gtest_discover_tests(test_bipedal_slip DISCOVERY_TIMEOUT 60)
