# slipstep::multibody — planar articulated rigid-body dynamics (issue 7): model, kinematics,
# CRBA / RNEA dynamics, contacts as holonomic constraints and impacts, the event-driven hybrid
# simulator on a ground profile, and the Robot (model, postures, link lengths, SLIP template).
# The `slipstep.model/1` reader is io/model_json.
slipstep_add_module(multibody
  src/model.cpp
  src/data.cpp
  src/kinematics.cpp
  src/dynamics.cpp
  src/contact.cpp
  src/hybrid.cpp
  src/robot.cpp
)
# hybrid.hpp takes a common::Ground (terrain::TerrainGround adapts a Terrain). Boost.Odeint / Boost.Math (header-only) stay
# in src/hybrid.cpp.
target_link_libraries(slipstep_multibody
  PUBLIC Eigen3::Eigen slipstep::common
  PRIVATE $<BUILD_INTERFACE:Boost::headers>)
