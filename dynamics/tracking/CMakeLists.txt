# slipstep::tracking — executors that make an articulated model follow a SLIP plan (issue 8):
# output feedback linearisation of the CoM polar coordinates in stance (Tamaddoni eqs 13-25),
# cubic joint profiles over the reduced flight dynamics (eqs 28-33), step-to-step correction
# with the active-SLIP closed form (Piovan-Byl IV.B).
slipstep_add_module(tracking
  src/output_tracking.cpp
  src/stance_reference.cpp
  src/flight_plan.cpp
  src/correction.cpp
)
target_link_libraries(slipstep_tracking PUBLIC slipstep_multibody slipstep_dynamics slipstep_slip
                                        PRIVATE $<BUILD_INTERFACE:Boost::headers>)
# The 4-link flat-foot hopper (Guo-Macnab: nearly-passive flight, direct shooting with NLopt)
# and the plan executor each keep their sources in their own list file.
include(${CMAKE_CURRENT_SOURCE_DIR}/guo.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/executor.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/biped.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/biped_run.cmake)
