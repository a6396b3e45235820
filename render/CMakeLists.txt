# slipstep::render — the SVG drawings on the plot canvas: terrains and segmentations, plans,
# executions, regulation experiments and walks.
slipstep_add_module(render
  src/terrain_svg.cpp
  src/plan_svg.cpp
  src/execution_svg.cpp
  src/experiment_svg.cpp
  src/walk_svg.cpp
  src/campaign_svg.cpp
)
target_link_libraries(slipstep_render PUBLIC slipstep_plot slipstep_io)
