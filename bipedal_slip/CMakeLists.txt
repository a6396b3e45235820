# slipstep::bipedal_slip — the bipedal SLIP of Garofalo-Ott (issue 9): eq (1) with single and double
# support, the VLO return map, its fixed point and monodromy, and the energy control (14-17).
slipstep_add_module(bipedal_slip
  src/bipedal_slip.cpp
  src/bipedal_slip_sim.cpp
  src/vlo_map.cpp
)
target_link_libraries(slipstep_bipedal_slip PUBLIC Eigen3::Eigen slipstep_common PRIVATE $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:Threads::Threads>)
