# slipstep::dynamics — the active-SLIP closed form, apex maps and the numerical oracle.
add_library(slipstep_dynamics
  src/active_stance.cpp
  src/apex_map.cpp
  src/slip_integrator.cpp
  src/slip_params.cpp
  src/sparse_quintic.cpp
  src/status.cpp
)
add_library(slipstep::dynamics ALIAS slipstep_dynamics)
set_target_properties(slipstep_dynamics PROPERTIES EXPORT_NAME dynamics OUTPUT_NAME slipstep_dynamics
                                                   POSITION_INDEPENDENT_CODE ON)
target_include_directories(slipstep_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Boost.Odeint and Boost.Math are header-only and used only in src/.
target_link_libraries(slipstep_dynamics PRIVATE $<BUILD_INTERFACE:Boost::headers>)
target_compile_features(slipstep_dynamics PUBLIC cxx_std_20)
slipstep_set_warnings(slipstep_dynamics)
# The maps never read errno; without it sqrt compiles to one instruction and sin/cos pairs
# fuse into sincos. IEEE semantics (NaN, Inf, rounding) are unchanged, unlike -ffast-math.
target_compile_options(slipstep_dynamics PRIVATE -fno-math-errno)
