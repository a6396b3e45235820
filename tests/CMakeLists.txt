# GoogleTest suites, one executable per module, plus CLI and install checks run by ctest.
include(GoogleTest)

add_executable(test_dynamics
  dynamics/test_params.cpp
  dynamics/test_active_stance.cpp
  dynamics/test_apex_map.cpp
  dynamics/test_oracle.cpp
)
target_link_libraries(test_dynamics PRIVATE slipstep::dynamics GTest::gtest_main Boost::headers)
slipstep_set_warnings(test_dynamics)
gtest_discover_tests(test_dynamics DISCOVERY_TIMEOUT 60)

add_executable(test_codec server/test_codec.cpp)
target_link_libraries(test_codec PRIVATE slipstep_codec GTest::gtest_main)
slipstep_set_warnings(test_codec)
gtest_discover_tests(test_codec DISCOVERY_TIMEOUT 60)

# The executable as a user meets it: exit codes, JSON on stdout, messages on stderr.
add_test(NAME cli.jump COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/cli_jump_test.sh
                               $<TARGET_FILE:slipstep> ${PROJECT_SOURCE_DIR}/data)

# Install the project into a scratch prefix and build a tiny consumer against it with
# find_package(slipstep), as another CMake project would.
add_test(NAME install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.sh
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_consumer_work
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer ${CMAKE_COMMAND})
set_tests_properties(install.consumer PROPERTIES TIMEOUT 600)
