# slipstep::terrain — terrain loading, CGAL segmentation and clearance queries (issue 3).
# Header-only until its sources land; the target exists so that the build and the package
# config already have their final shape.
add_library(slipstep_terrain INTERFACE)
add_library(slipstep::terrain ALIAS slipstep_terrain)
set_target_properties(slipstep_terrain PROPERTIES EXPORT_NAME terrain)
target_include_directories(slipstep_terrain INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(slipstep_terrain INTERFACE cxx_std_20)
