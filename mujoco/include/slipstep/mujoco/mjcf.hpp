#pragma once
/// \file
/// The MJCF (MuJoCo's XML model) of a slipstep robot and, optionally, the terrain it runs on.
///
/// MuJoCo has no planar joint, so a floating base is a slide along x, a slide along z and a hinge
/// about -y (as dm_control's hopper; -y so that a positive angle turns +x toward +z, the planar
/// model's counter-clockwise). The planar frame (x forward, y up) is MuJoCo's x-z plane, every
/// hinge turns about -y, and MuJoCo's qpos and qvel are then the Model's q and qd, coordinate for
/// coordinate, in the order of mjcfJointNames. Links carry the Model's masses, centres of mass and
/// inertias (inertia about the hinge axis; the same value on the two axes the plane never turns
/// about), joint limits and motors with the Model's torque limits; a point foot is a sphere, a
/// flat foot a box whose bottom face is the real sole. The ground is the terrain's polyline:
/// a box under each level segment (vertical steps exact) and a convex prism under each sloped one
/// (MuJoCo keeps mesh vertices in single precision: a slope is exact to about 1e-7 of its
/// coordinates). Geom groups: 0 the contact geoms of the robot, 1 its links, 2 the ground.
/// Contact parameters come from the robot's `mujoco` section (multibody::MujocoSettings).

#include <slipstep/multibody/robot.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace slipstep::mujoco {

/// Limits of the ground geometry: the prisms span this far to each side of the plane (m) and
/// this far below the lowest profile point (m); a terrain with more segments is refused.
struct GroundGeometry {
  double half_width = 0.5;
  double depth = 1.0;
  std::size_t max_segments = 20'000;
};

/// The MJCF document of `robot`, with the ground of `terrain` when it is not null. Throws
/// std::invalid_argument("terrain: ...") when the terrain has more than max_segments segments.
[[nodiscard]] std::string mjcf(const multibody::Robot& robot, const terrain::Terrain* terrain = nullptr,
                               const GroundGeometry& ground = {});

/// MuJoCo's names of the Model's coordinates, in the Model's order (qpos index i is q[i]):
/// "base_x", "base_z", "base_pitch" for a floating base, then "joint_<link>" per link's joint.
[[nodiscard]] std::vector<std::string> mjcfJointNames(const multibody::Model& model);
/// The geom name of contact `c` ("contact_<name>"), the site name of point `k` (its name) and
/// the actuator of the i-th actuated joint ("motor_<link>").
[[nodiscard]] std::string contactGeomName(const multibody::Model& model, int c);
[[nodiscard]] std::vector<std::string> motorNames(const multibody::Model& model);

}  // namespace slipstep::mujoco
