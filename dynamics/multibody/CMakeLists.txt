# slipstep::multibody — planar articulated rigid-body dynamics (issue 7): model, kinematics,
# CRBA / RNEA dynamics, contacts as holonomic constraints and impacts, the event-driven hybrid
# simulator on a terrain polyline, and the `slipstep.model/1` loader.
slipstep_add_module(multibody
  src/model.cpp
  src/data.cpp
  src/kinematics.cpp
  src/dynamics.cpp
  src/contact.cpp
  src/hybrid.cpp
  src/model_json.cpp
)
# hybrid.hpp takes a slipstep::terrain::Terrain. Boost.Odeint / Boost.Math (header-only) stay
# in src/hybrid.cpp; nlohmann-json stays in src/model_json.cpp (loaders only, DESIGN.md).
target_link_libraries(slipstep_multibody
  PUBLIC Eigen3::Eigen slipstep_terrain
  PRIVATE $<BUILD_INTERFACE:Boost::headers> nlohmann_json::nlohmann_json)
