# slipstep::plot — a 2-D SVG canvas in world coordinates (axes, 1-2-5 ticks, legend, clipping,
# stacked panels). No dependency beyond the standard library and common.
slipstep_add_module(plot
  src/svg_plot.cpp
)
target_link_libraries(slipstep_plot PUBLIC slipstep::common)
