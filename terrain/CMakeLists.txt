# slipstep::terrain — terrains, generators, CGAL segmentation, clearance. The document reader is
# io/terrain_json, the drawing render/terrain_svg.
slipstep_add_module(terrain
  src/clearance.cpp
  src/ground.cpp
  src/generators.cpp
  src/segmentation.cpp
  src/terrain.cpp
  src/heightmap.cpp
)
# CGAL stays private to the sources, but a static library passes its link needs (GMP behind
# Epick's exact fallback) on: the package config finds CGAL for consumers.
target_link_libraries(slipstep_terrain
  PUBLIC slipstep::common
  PRIVATE CGAL::CGAL)
# GCC 12 reports a false -Wmaybe-uninitialized inside CGAL's Polygon_2 code.
target_compile_options(slipstep_terrain PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
slipstep_fuzz_coverage(slipstep_terrain)  # the fuzzer's subject (cmake/SlipstepWarnings.cmake)
