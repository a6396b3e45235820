# Tests of slipstep::tracking (issue 8): the controllers against their own closed-loop claims,
# checked by independent Boost.Odeint integration of the full multibody dynamics (a pinned
# stance model and a floating flight model), and the Tamaddoni 2010 periodic-hop reproduction.
add_executable(test_tracking
  test_stance.cpp
  test_flight.cpp
  test_correction.cpp
  test_tamaddoni_hop.cpp
)
target_include_directories(test_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_tracking PRIVATE slipstep::tracking GTest::gtest_main Boost::headers)
target_compile_definitions(test_tracking PRIVATE SLIPSTEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
slipstep_test_warnings(test_tracking)
gtest_discover_tests(test_tracking DISCOVERY_TIMEOUT 60)
include(${CMAKE_CURRENT_SOURCE_DIR}/guo.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/executor.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/biped.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/biped_run.cmake)
