# slipstep::planner — Algorithm 1, Boost.Graph and OMPL planners (issue 4). It depends on
# dynamics and terrain; until its sources land it forwards them to its users.
add_library(slipstep_planner INTERFACE)
add_library(slipstep::planner ALIAS slipstep_planner)
set_target_properties(slipstep_planner PROPERTIES EXPORT_NAME planner)
target_include_directories(slipstep_planner INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(slipstep_planner INTERFACE slipstep_dynamics slipstep_terrain)
