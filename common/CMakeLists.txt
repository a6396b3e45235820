# slipstep::common — header-only basics every layer shares: the field error that names a
# document path and the rule broken, and the strict field check with its "did you mean".
add_library(slipstep_common INTERFACE)
add_library(slipstep::common ALIAS slipstep_common)
set_target_properties(slipstep_common PROPERTIES EXPORT_NAME common)
target_include_directories(slipstep_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(slipstep_common INTERFACE cxx_std_20)
