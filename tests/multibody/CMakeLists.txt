# Tests of slipstep::multibody (issue 7): every formula against an independent computation
# (finite differences of forward kinematics, a hand derivation, Boost.Odeint integration,
# closed forms of rigid drops and a pivoting rod for the hybrid simulator), and the model files.
add_executable(test_multibody
  test_model_spec.cpp
  test_kinematics.cpp
  test_dynamics.cpp
  test_contact.cpp
  test_energy.cpp
  test_hybrid.cpp
)
target_link_libraries(test_multibody PRIVATE slipstep::multibody slipstep::terrain slipstep::io GTest::gtest_main Boost::headers)
target_compile_definitions(test_multibody PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_multibody)
gtest_discover_tests(test_multibody DISCOVERY_TIMEOUT 60)
