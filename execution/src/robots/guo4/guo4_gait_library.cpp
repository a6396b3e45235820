#include "slipstep/execution/robots/guo4_gait_library.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <system_error>

namespace slipstep::execution::guo4 {
namespace {

// The shortest text that reads back to the same double ("0.24", "1e-05", "inf").
std::string exact(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

class Text {
 public:
  Text& key(const char* name) {
    s_ += ' ';
    s_ += name;
    s_ += '=';
    return *this;
  }
  Text& num(const char* name, double v) {
    key(name);
    s_ += exact(v);
    return *this;
  }
  Text& integer(const char* name, long long v) {
    key(name);
    s_ += std::to_string(v);
    return *this;
  }
  Text& str(const char* name, const std::string& v) {
    key(name);
    s_ += v;
    return *this;
  }
  Text& vec(const char* name, const Eigen::Vector2d& v) {
    key(name);
    s_ += exact(v.x()) + ',' + exact(v.y());
    return *this;
  }
  Text& vec3(const char* name, const Eigen::Vector3d& v) {
    key(name);
    s_ += exact(v[0]) + ',' + exact(v[1]) + ',' + exact(v[2]);
    return *this;
  }
  Text& line(const char* head) {
    if (!s_.empty()) s_ += '\n';
    s_ += head;
    return *this;
  }
  [[nodiscard]] const std::string& text() const { return s_; }

 private:
  std::string s_;
};

}  // namespace

std::string modelDescription(const multibody::Model& model) {
  const multibody::ModelSpec& m = model.spec();
  Text t;
  t.line("model").str("base", m.base == multibody::BaseType::floating ? "floating" : "fixed").num("gravity", m.gravity);
  for (const multibody::LinkSpec& l : m.links)
    t.line("link")
        .str("name", l.name)
        .integer("parent", l.parent)
        .vec("joint_position", l.joint_position)
        .num("joint_angle_offset", l.joint_angle_offset)
        .num("mass", l.mass)
        .num("inertia", l.inertia)
        .vec("com", l.com)
        .integer("actuated", l.actuated ? 1 : 0)
        .num("q_min", l.q_min)
        .num("q_max", l.q_max)
        .num("tau_min", l.tau_min)
        .num("tau_max", l.tau_max)
        .num("angle_zero", l.angle_zero)
        .num("angle_sign", l.angle_sign);
  for (const multibody::PointSpec& p : m.points) t.line("point").str("name", p.name).integer("link", p.link).vec("position", p.position);
  for (const multibody::ContactSpec& c : m.contacts)
    t.line("contact")
        .str("name", c.name)
        .str("type", c.type == multibody::ContactType::flat_foot ? "flat_foot" : "point")
        .integer("point", c.point)
        .num("sole_angle", c.sole_angle)
        .num("front", c.front)
        .num("back", c.back);
  return t.text();
}

std::string optionsDescription(const GaitParams& p, const ShootingOptions& o) {
  Text t;
  t.line("params")
      .vec3("theta_to", p.theta_to)
      .vec3("theta_td", p.theta_td)
      .num("gamma", p.gamma)
      .num("kx", p.kx)
      .num("ky", p.ky)
      .num("mu", p.mu)
      .num("fy_max_factor", p.fy_max_factor)
      .num("theta1_min", p.theta1_min)
      .num("theta1_max", p.theta1_max);
  t.line("shooting")
      .integer("flight_intervals", o.flight_intervals)
      .integer("stance_intervals", o.stance_intervals)
      .integer("substeps", o.substeps)
      .integer("samples_per_interval", o.samples_per_interval)
      .num("fd_step", o.fd_step)
      .num("eq_tol", o.eq_tol)
      .num("ineq_tol", o.ineq_tol)
      .num("xtol_rel", o.xtol_rel)
      .num("ftol_rel", o.ftol_rel)
      .integer("restoration_iterations", o.restoration_iterations)
      .integer("max_evaluations", o.max_evaluations)
      .num("level_kp", o.level_kp)
      .num("level_kd", o.level_kd)
      .num("mu_margin", o.mu_margin)
      .num("zmp_margin", o.zmp_margin)
      .num("angle_margin", o.angle_margin)
      .num("torque_margin", o.torque_margin)
      .integer("liftoff_constraint", o.liftoff_constraint ? 1 : 0)
      .integer("zmp_constraint", o.zmp_constraint ? 1 : 0);
  // The paper's model's switches join the key only when set, so that the keys of the gaits
  // stored before they existed stay what they were.
  if (o.flight_model != FlightModel::physical) t.line("paper_model").integer("flight_foot_held_level", 1);
  if (std::isfinite(o.stance_coriolis_limit)) t.line("paper_model").num("stance_coriolis_limit", o.stance_coriolis_limit);
  return t.text();
}

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string gaitKey(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options) {
  char m[17], o[17];
  std::snprintf(m, sizeof m, "%016llx", static_cast<unsigned long long>(fnv1a64(modelDescription(model))));
  std::snprintf(o, sizeof o, "%016llx", static_cast<unsigned long long>(fnv1a64(optionsDescription(params, options))));
  return std::string("guo-gait/1 model=") + m + " options=" + o + " step_length=" + exact(params.step_length) +
         " step_height=" + exact(params.step_height) + " speed=" + exact(params.speed);
}

}  // namespace slipstep::execution::guo4
