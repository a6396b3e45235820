# slipstep_add_module(NAME sources...): the library target slipstep_NAME, alias
# slipstep::NAME, public headers in NAME/include, house warnings. Every module has this shape.
function(slipstep_add_module name)
  set(target slipstep_${name})
  add_library(${target} ${ARGN})
  add_library(slipstep::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target}
                                             POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  slipstep_set_warnings(${target})
  # The numerics never read errno: sqrt becomes one instruction and sin/cos pairs fuse.
  # IEEE semantics (NaN, Inf, rounding) are unchanged, unlike -ffast-math.
  target_compile_options(${target} PRIVATE -fno-math-errno)
endfunction()
