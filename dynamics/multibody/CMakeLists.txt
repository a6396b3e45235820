# slipstep::multibody — planar articulated rigid-body dynamics (issue 7): model, kinematics,
# CRBA / RNEA dynamics, contacts as holonomic constraints and impacts.
slipstep_add_module(multibody
  src/model.cpp
  src/data.cpp
  src/kinematics.cpp
  src/dynamics.cpp
  src/contact.cpp
)
target_link_libraries(slipstep_multibody PUBLIC Eigen3::Eigen)
