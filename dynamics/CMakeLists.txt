# slipstep::dynamics — the active-SLIP closed form, apex maps and the numerical oracle.
slipstep_add_module(dynamics
  src/active_stance.cpp
  src/apex_map.cpp
  src/slip_integrator.cpp
  src/slip_params.cpp
  src/sparse_quintic.cpp
  src/status.cpp
)
# Boost.Odeint and Boost.Math are header-only and used only in src/.
target_link_libraries(slipstep_dynamics PUBLIC slipstep::common PRIVATE $<BUILD_INTERFACE:Boost::headers>)
