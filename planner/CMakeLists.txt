# slipstep::planner — Algorithm 1, the Boost.Graph optimal search, OMPL control planners,
# receding horizon. OMPL and Boost.Graph stay inside src/.
slipstep_add_module(planner
  src/algorithm1.cpp
  src/graph_search.cpp
  src/ompl_planners.cpp
  src/planner.cpp
  src/world.cpp
)
target_link_libraries(slipstep_planner
  PUBLIC slipstep_dynamics slipstep_terrain
  PRIVATE $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:slipstep_ompl>)
# A static library hands OMPL's link line to its users.
target_link_libraries(slipstep_planner INTERFACE $<INSTALL_INTERFACE:${OMPL_LIBRARIES}>)
