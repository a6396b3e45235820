# Tests of slipstep::multibody (issue 7): every formula against an independent computation
# (finite differences of forward kinematics, a hand derivation, Boost.Odeint integration).
add_executable(test_multibody
  test_model_spec.cpp
  test_kinematics.cpp
  test_dynamics.cpp
  test_contact.cpp
  test_energy.cpp
)
target_link_libraries(test_multibody PRIVATE slipstep::multibody GTest::gtest_main Boost::headers)
slipstep_test_warnings(test_multibody)
gtest_discover_tests(test_multibody DISCOVERY_TIMEOUT 60)
