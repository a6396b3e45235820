# slipstep::terrain — terrain documents, generators, CGAL segmentation, clearance, SVG.
add_library(slipstep_terrain
  src/clearance.cpp
  src/generators.cpp
  src/segmentation.cpp
  src/svg.cpp
  src/terrain.cpp
  src/terrain_json.cpp
)
add_library(slipstep::terrain ALIAS slipstep_terrain)
set_target_properties(slipstep_terrain PROPERTIES EXPORT_NAME terrain OUTPUT_NAME slipstep_terrain
                                                  POSITION_INDEPENDENT_CODE ON)
target_include_directories(slipstep_terrain PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(slipstep_terrain PUBLIC cxx_std_20)
# terrain_json.hpp (the loader) exposes nlohmann::ordered_json. CGAL stays private to the
# sources, but a static library passes its link needs (GMP behind Epick's exact fallback)
# on: the package config finds CGAL for consumers.
target_link_libraries(slipstep_terrain
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL)
slipstep_set_warnings(slipstep_terrain)
# GCC 12 reports a false -Wmaybe-uninitialized inside CGAL's Polygon_2 code.
target_compile_options(slipstep_terrain PRIVATE -fno-math-errno -Wno-maybe-uninitialized)
