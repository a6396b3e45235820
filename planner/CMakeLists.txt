# slipstep::planner — Algorithm 1, the Boost.Graph optimal search, OMPL control planners,
# receding horizon. OMPL and Boost.Graph stay inside src/.
add_library(slipstep_planner
  src/algorithm1.cpp
  src/graph_search.cpp
  src/ompl_planners.cpp
  src/plan_svg.cpp
  src/planner.cpp
  src/world.cpp
)
add_library(slipstep::planner ALIAS slipstep_planner)
set_target_properties(slipstep_planner PROPERTIES EXPORT_NAME planner OUTPUT_NAME slipstep_planner
                                                  POSITION_INDEPENDENT_CODE ON)
target_include_directories(slipstep_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(slipstep_planner
  PUBLIC slipstep_dynamics slipstep_terrain
  PRIVATE $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:slipstep_ompl>)
# A static library hands OMPL's link line to its users (the package config finds OMPL).
target_link_libraries(slipstep_planner INTERFACE $<INSTALL_INTERFACE:${OMPL_LIBRARIES}>)
target_compile_features(slipstep_planner PUBLIC cxx_std_20)
slipstep_set_warnings(slipstep_planner)
target_compile_options(slipstep_planner PRIVATE -fno-math-errno)
