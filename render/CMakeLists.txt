# slipstep::render — the SVG drawings on the plot canvas: terrains and segmentations, plans,
# executions, regulation experiments and walks; and the browser viewer's page (view_html).
set(_view_assets ${CMAKE_CURRENT_SOURCE_DIR}/assets/view.css ${CMAKE_CURRENT_SOURCE_DIR}/assets/view.js
                 ${CMAKE_CURRENT_SOURCE_DIR}/assets/view_body.html)
set(_view_header ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.hpp)
add_custom_command(
  OUTPUT ${_view_header}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/assets -DOUT=${_view_header}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedViewAssets.cmake
  DEPENDS ${_view_assets} ${PROJECT_SOURCE_DIR}/cmake/EmbedViewAssets.cmake
  COMMENT "Embedding the viewer's page (render/assets)")
slipstep_add_module(render
  src/terrain_svg.cpp
  src/plan_svg.cpp
  src/execution_svg.cpp
  src/experiment_svg.cpp
  src/walk_svg.cpp
  src/campaign_svg.cpp
  src/view_html.cpp
  ${_view_header}
)
target_include_directories(slipstep_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(slipstep_render PUBLIC slipstep_plot slipstep_io)
