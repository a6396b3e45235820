# Running plans on the 5-DOF biped (issue 9 item 9): alternating legs, floating base in flight.
target_sources(slipstep_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/biped_run.cpp)
