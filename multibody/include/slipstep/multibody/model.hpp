#pragma once
/// \file
/// Planar articulated rigid-body model: a kinematic tree of links joined by revolute joints,
/// on a floating base (x, y, theta) or a fixed base (the root pinned to the world).
///
/// Why a plain spec plus a validating constructor: robot models come from data files (issue 7
/// item 5). The loader fills a ModelSpec field by field; Model's constructor checks every rule
/// once and throws std::invalid_argument("field: rule"), after which the Model is immutable and
/// the algorithms only assert.
///
/// Frames and units. World frame W: x forward, y up, angles counter-clockwise, gravity along -y.
/// Every link has a frame whose origin is its joint to the parent (for the root of a floating
/// base, the point the base coordinates x, y locate). Lengths in m, masses in kg, inertias in
/// kg m^2, angles in rad, torques in N m.
///
/// Generalised coordinates (nq == nv; angles are not wrapped):
/// - floating base: q = [x, y, theta, q_1, ..., q_{n-1}], (x, y) the root-frame origin in W,
///   theta the root-frame angle in W (minus the root's joint_angle_offset), q_i the relative
///   angle of link i's joint (link order of the spec, root excluded);
/// - fixed base:    q = [q_0, q_1, ..., q_{n-1}], q_0 the angle of the pin joint of the root.
/// The link-frame angle in W is phi_i = phi_parent + joint_angle_offset_i + q_i (phi_parent = 0
/// for the root).

#include <Eigen/Core>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::multibody {

enum class BaseType {
  floating,  ///< root link free in the plane: 3 unactuated coordinates (x, y, theta)
  fixed,     ///< root link pinned to the world at LinkSpec::joint_position (a stance foot)
};

/// One rigid link and the revolute joint to its parent (the root's joint: the fixed-base pin;
/// for a floating base the joint fields of the root other than joint_angle_offset are ignored).
struct LinkSpec {
  std::string name;                                       ///< unique, non-empty
  int parent = -1;  ///< index of the parent in ModelSpec::links, < own index; -1 only for link 0
  Eigen::Vector2d joint_position = Eigen::Vector2d::Zero();  ///< joint in the parent frame (m); root of a fixed base: pin point in W
  double joint_angle_offset = 0.0;  ///< rad; link angle = parent angle + offset + q
  double mass = 0.0;                ///< kg, >= 0
  double inertia = 0.0;             ///< kg m^2 about the CoM, > 0
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< CoM in the link frame (m)
  bool actuated = false;            ///< a motor drives this joint (never the floating base)
  double q_min = -std::numeric_limits<double>::infinity();  ///< rad, relative joint angle
  double q_max = std::numeric_limits<double>::infinity();   ///< rad
  double tau_min = -std::numeric_limits<double>::infinity();  ///< N m (actuated joints)
  double tau_max = std::numeric_limits<double>::infinity();   ///< N m
  /// The papers' absolute-angle convention for this link: paper angle
  /// theta = angle_sign * (phi - angle_zero), phi the link-frame angle in W (CCW from +x).
  /// E.g. "measured clockwise from the upward vertical" is angle_zero = pi/2, angle_sign = -1.
  double angle_zero = 0.0;
  double angle_sign = 1.0;  ///< +1 or -1
};

/// A named point fixed on a link (foot, toe, heel, hip, knee...).
struct PointSpec {
  std::string name;                                   ///< unique, non-empty
  int link = 0;                                       ///< index in ModelSpec::links
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< in the link frame (m)
};

enum class ContactType {
  point,      ///< 2 constraints: the point does not move (force fx, fy)
  flat_foot,  ///< 3 constraints while the sole is flat: point fixed and link angle fixed (fx, fy, moment)
};

/// A contact the feet can make with the ground; which ones are active is chosen per call.
struct ContactSpec {
  std::string name;              ///< unique, non-empty
  ContactType type = ContactType::point;
  int point = 0;                 ///< index in ModelSpec::points: the contact point, or the sole reference point of a flat foot
  double sole_angle = 0.0;       ///< flat foot: toe-ward sole direction in the point's link frame (rad)
  double front = 0.0;            ///< flat foot: sole length from the reference point to the toe (m, >= 0)
  double back = 0.0;             ///< flat foot: sole length from the reference point to the heel (m, >= 0)
};

/// Everything needed to build a Model; plain data, filled by a loader or by hand.
struct ModelSpec {
  std::string name;
  BaseType base = BaseType::floating;
  double gravity = 9.81;           ///< m/s^2, >= 0, acting along -y of W
  std::vector<LinkSpec> links;     ///< link 0 is the root; parents precede children
  std::vector<PointSpec> points;
  std::vector<ContactSpec> contacts;
};

/// Immutable, validated model. Cheap to copy (a few small vectors).
class Model {
 public:
  /// Validates \p spec; throws std::invalid_argument with "field: rule", the field named like
  /// "links[2].inertia" or "contacts[0].point".
  explicit Model(ModelSpec spec);

  [[nodiscard]] const ModelSpec& spec() const { return spec_; }
  [[nodiscard]] const std::string& name() const { return spec_.name; }
  [[nodiscard]] BaseType baseType() const { return spec_.base; }
  [[nodiscard]] bool floatingBase() const { return spec_.base == BaseType::floating; }
  [[nodiscard]] double gravity() const { return spec_.gravity; }
  [[nodiscard]] double totalMass() const { return total_mass_; }

  [[nodiscard]] int nq() const { return nv_; }        ///< number of coordinates
  [[nodiscard]] int nv() const { return nv_; }        ///< number of velocities (== nq)
  [[nodiscard]] int nu() const { return static_cast<int>(actuated_dofs_.size()); }  ///< actuated joints
  [[nodiscard]] int numLinks() const { return static_cast<int>(spec_.links.size()); }
  [[nodiscard]] int numPoints() const { return static_cast<int>(spec_.points.size()); }
  [[nodiscard]] int numContacts() const { return static_cast<int>(spec_.contacts.size()); }

  [[nodiscard]] const LinkSpec& link(int i) const { return spec_.links[i]; }
  [[nodiscard]] const PointSpec& point(int k) const { return spec_.points[k]; }
  [[nodiscard]] const ContactSpec& contact(int c) const { return spec_.contacts[c]; }
  [[nodiscard]] int parent(int i) const { return spec_.links[i].parent; }

  /// Index of the velocity coordinate of link i's joint (floating root: 2, its theta).
  [[nodiscard]] int jointDof(int i) const { return joint_dof_[i]; }
  /// Velocity indices of the actuated joints, in link order; tau (size nu) maps to them.
  [[nodiscard]] const std::vector<int>& actuatedDofs() const { return actuated_dofs_; }
  /// Number of constraint rows of a contact: 2 (point) or 3 (flat foot).
  [[nodiscard]] int contactDim(int c) const;

  /// Lookup by name; -1 when absent.
  [[nodiscard]] int linkIndex(std::string_view name) const;
  [[nodiscard]] int pointIndex(std::string_view name) const;
  [[nodiscard]] int contactIndex(std::string_view name) const;

  /// The actuation matrix B (nv x nu): generalised force = B tau.
  [[nodiscard]] Eigen::MatrixXd actuationMatrix() const;

  /// Largest number of simultaneously active constraint rows the algorithms accept.
  static constexpr int kMaxConstraintRows = 12;

 private:
  ModelSpec spec_;
  int nv_ = 0;
  double total_mass_ = 0.0;
  std::vector<int> joint_dof_;
  std::vector<int> actuated_dofs_;
};

}  // namespace slipstep::multibody
