# slipstep::execution — making articulated robots follow SLIP plans (issues 8, 9):
#   control/  output feedback linearisation of the CoM polar coordinates in stance (Tamaddoni eqs
#             13-25), cubic joint profiles over the reduced flight dynamics (eqs 28-33), step-to-
#             step correction with the active-SLIP closed form (Piovan-Byl IV.B);
#   robots/   one folder per robot with its executor (its hooks of the phase loop and its registry
#             entry) and controllers: tamaddoni3 (3-link point foot), guo4 (4-link flat foot,
#             gaits by direct shooting with NLopt), garofalo5 (5-DOF biped: running plans,
#             walking on the bipedal SLIP); a new robot is a folder and its line in
#             src/robots/robots.hpp (the registry, read by executors() in src/registry.cpp);
#   executor  the robot-neutral report, executePlan over the registry (registry.hpp) and the
#             planning envelope;
#   plant     the robot as the executors see it (sensors, torques, contacts): plant.hpp, public;
#             the home hybrid simulator as a Plant in src/plants/ (private);
#   loop/     the one phase loop every executor runs over a Plant, with per-robot hooks, and
#             the report helpers the executors share (private).
slipstep_add_module(execution
  src/control/output_tracking.cpp
  src/control/stance_control.cpp
  src/control/flight_control.cpp
  src/control/correction.cpp
  src/control/sample_hold.cpp
  src/control/shaped_stance.cpp
  src/executor.cpp
  src/registry.cpp
  src/loop/report.cpp
  src/plants/home_plant.cpp
  src/loop/phase_loop.cpp
  src/robots/slip_hopper.cpp
)
# Every robot's sources: a robot is a folder under src/robots/ (and its line in
# src/robots/robots.hpp), so adding one edits no list here.
file(GLOB SLIPSTEP_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/robots/*/*.cpp)
target_sources(slipstep_execution PRIVATE ${SLIPSTEP_ROBOT_SOURCES})
target_link_libraries(slipstep_execution PUBLIC slipstep_multibody slipstep_dynamics slipstep_bipedal_slip slipstep_terrain
                                         PRIVATE $<BUILD_INTERFACE:Boost::headers> NLopt::nlopt)
# Private headers of the module (src/loop, src/plants), for its sources and its white-box tests.
target_include_directories(slipstep_execution PRIVATE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
