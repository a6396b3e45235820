# The Guo-MacNab 4-link flat-foot hopper (issue 8 item 3): nearly-passive flight boundary
# velocities, the collision model and direct single shooting with NLopt SLSQP.
target_sources(slipstep_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/guo_hopper.cpp
                                         ${CMAKE_CURRENT_SOURCE_DIR}/src/guo_gait_library.cpp)
target_link_libraries(slipstep_tracking PRIVATE NLopt::nlopt)
