# slipstep::regulation — speed and apex-height regulation on unknown terrain (issue 6).
# A step-to-step controller over the apex map and the terrain: beside the planner, without
# OMPL. Boost.Math (root finding) stays inside src/.
slipstep_add_module(regulation
  src/regulation.cpp
)
target_link_libraries(slipstep_regulation
  PUBLIC slipstep_dynamics slipstep_terrain
  PRIVATE $<BUILD_INTERFACE:Boost::headers>)
