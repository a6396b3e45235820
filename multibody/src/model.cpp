#include "slipstep/multibody/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace slipstep::multibody {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& rule) {
  throw std::invalid_argument(field + ": " + rule);
}

std::string at(const char* array, std::size_t i, const char* field) {
  return std::string(array) + "[" + std::to_string(i) + "]." + field;
}

void requireFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) fail(field, "must be finite");
}

void requireFinite(const Eigen::Vector2d& v, const std::string& field) {
  if (!v.allFinite()) fail(field, "must be finite");
}

// Limits may be infinite (no limit) but never NaN.
void requireNotNan(double v, const std::string& field) {
  if (std::isnan(v)) fail(field, "must not be NaN");
}

}  // namespace

Model::Model(ModelSpec spec) : spec_(std::move(spec)) {
  if (!std::isfinite(spec_.gravity) || spec_.gravity < 0.0) fail("gravity", "must be finite and >= 0");
  if (spec_.links.empty()) fail("links", "at least one link is required");

  std::unordered_set<std::string> names;
  const bool floating = spec_.base == BaseType::floating;
  if (spec_.base != BaseType::floating && spec_.base != BaseType::fixed) fail("base", "must be floating or fixed");
  for (std::size_t i = 0; i < spec_.links.size(); ++i) {
    const LinkSpec& l = spec_.links[i];
    if (l.name.empty()) fail(at("links", i, "name"), "must not be empty");
    if (!names.insert(l.name).second) fail(at("links", i, "name"), "duplicate link name '" + l.name + "'");
    if (i == 0) {
      if (l.parent != -1) fail(at("links", i, "parent"), "the root link 0 must have parent -1");
    } else if (l.parent < 0 || l.parent >= static_cast<int>(i)) {
      fail(at("links", i, "parent"), "must index an earlier link (0 <= parent < " + std::to_string(i) + ")");
    }
    requireFinite(l.joint_position, at("links", i, "joint_position"));
    requireFinite(l.joint_angle_offset, at("links", i, "joint_angle_offset"));
    requireFinite(l.com, at("links", i, "com"));
    if (!std::isfinite(l.mass) || l.mass < 0.0) fail(at("links", i, "mass"), "must be finite and >= 0");
    if (!std::isfinite(l.inertia) || l.inertia <= 0.0) fail(at("links", i, "inertia"), "must be finite and > 0");
    requireNotNan(l.q_min, at("links", i, "q_min"));
    requireNotNan(l.q_max, at("links", i, "q_max"));
    requireNotNan(l.tau_min, at("links", i, "tau_min"));
    requireNotNan(l.tau_max, at("links", i, "tau_max"));
    if (l.q_min > l.q_max) fail(at("links", i, "q_min"), "must be <= q_max");
    if (l.tau_min > l.tau_max) fail(at("links", i, "tau_min"), "must be <= tau_max");
    requireFinite(l.angle_zero, at("links", i, "angle_zero"));
    if (l.angle_sign != 1.0 && l.angle_sign != -1.0) fail(at("links", i, "angle_sign"), "must be +1 or -1");
    if (i == 0 && floating && l.actuated) fail(at("links", i, "actuated"), "a floating base cannot be actuated");
  }

  names.clear();
  for (std::size_t k = 0; k < spec_.points.size(); ++k) {
    const PointSpec& p = spec_.points[k];
    if (p.name.empty()) fail(at("points", k, "name"), "must not be empty");
    if (!names.insert(p.name).second) fail(at("points", k, "name"), "duplicate point name '" + p.name + "'");
    if (p.link < 0 || p.link >= numLinks()) fail(at("points", k, "link"), "must index a link (0 <= link < " + std::to_string(numLinks()) + ")");
    requireFinite(p.position, at("points", k, "position"));
  }

  names.clear();
  for (std::size_t c = 0; c < spec_.contacts.size(); ++c) {
    const ContactSpec& s = spec_.contacts[c];
    if (s.name.empty()) fail(at("contacts", c, "name"), "must not be empty");
    if (!names.insert(s.name).second) fail(at("contacts", c, "name"), "duplicate contact name '" + s.name + "'");
    if (s.type != ContactType::point && s.type != ContactType::flat_foot) fail(at("contacts", c, "type"), "must be point or flat_foot");
    if (s.point < 0 || s.point >= numPoints()) fail(at("contacts", c, "point"), "must index a point (0 <= point < " + std::to_string(numPoints()) + ")");
    requireFinite(s.sole_angle, at("contacts", c, "sole_angle"));
    if (!std::isfinite(s.front) || s.front < 0.0) fail(at("contacts", c, "front"), "must be finite and >= 0");
    if (!std::isfinite(s.back) || s.back < 0.0) fail(at("contacts", c, "back"), "must be finite and >= 0");
    if (s.type == ContactType::flat_foot && s.front + s.back <= 0.0) fail(at("contacts", c, "front"), "a flat foot needs front + back > 0");
  }

  const int n = numLinks();
  nv_ = floating ? n + 2 : n;
  joint_dof_.resize(n);
  for (int i = 0; i < n; ++i) {
    joint_dof_[i] = floating ? (i == 0 ? 2 : i + 2) : i;
    total_mass_ += spec_.links[i].mass;
    if (spec_.links[i].actuated) actuated_dofs_.push_back(joint_dof_[i]);
  }
  if (total_mass_ <= 0.0) fail("links", "total mass must be > 0");
}

int Model::contactDim(int c) const { return spec_.contacts[c].type == ContactType::point ? 2 : 3; }

int Model::linkIndex(std::string_view name) const {
  for (int i = 0; i < numLinks(); ++i) if (spec_.links[i].name == name) return i;
  return -1;
}
int Model::pointIndex(std::string_view name) const {
  for (int i = 0; i < numPoints(); ++i) if (spec_.points[i].name == name) return i;
  return -1;
}
int Model::contactIndex(std::string_view name) const {
  for (int i = 0; i < numContacts(); ++i) if (spec_.contacts[i].name == name) return i;
  return -1;
}

Eigen::MatrixXd Model::actuationMatrix() const {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nv_, nu());
  for (int j = 0; j < nu(); ++j) B(actuated_dofs_[j], j) = 1.0;
  return B;
}

}  // namespace slipstep::multibody
