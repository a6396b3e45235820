# slipstep::terrain — terrain documents, generators, CGAL segmentation, clearance, SVG.
slipstep_add_module(terrain
  src/clearance.cpp
  src/generators.cpp
  src/segmentation.cpp
  src/svg.cpp
  src/terrain.cpp
  src/terrain_json.cpp
)
# terrain_json.hpp (the loader) exposes nlohmann::ordered_json. CGAL stays private to the
# sources, but a static library passes its link needs (GMP behind Epick's exact fallback)
# on: the package config finds CGAL for consumers.
target_link_libraries(slipstep_terrain
  PUBLIC slipstep::common nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL)
# GCC 12 reports a false -Wmaybe-uninitialized inside CGAL's Polygon_2 code.
target_compile_options(slipstep_terrain PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
