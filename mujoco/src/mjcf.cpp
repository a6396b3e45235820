#include <slipstep/mujoco/mjcf.hpp>

#include <slipstep/common/xml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace slipstep::mujoco {
namespace {

using multibody::ContactType;
using multibody::Model;

// Every number at 17 significant digits: the MJCF is the Model, not an approximation of it.
std::string n(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A planar vector (x forward, y up) as MuJoCo's (x, 0, z).
std::string xz(const Eigen::Vector2d& p) { return n(p.x()) + " 0 " + n(p.y()); }

Eigen::Vector2d rotate(double angle, const Eigen::Vector2d& p) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

// A rotation by `angle` in the plane: about -y (see mjcf.hpp).
std::string planeRotation(double angle) { return "axisangle=\"0 -1 0 " + n(angle) + "\""; }

std::string contactAttributes(const multibody::MujocoSettings& s) {
  std::string a = " contype=\"1\" conaffinity=\"0\" condim=\"3\" friction=\"" + n(s.friction) + " 0.005 0.0001\"";
  a += " solref=\"" + n(s.solref_timeconst) + " " + n(s.solref_dampratio) + "\" solimp=\"";
  for (std::size_t i = 0; i < s.solimp.size(); ++i) a += (i ? " " : "") + n(s.solimp[i]);
  return a + "\"";
}

class Writer {
 public:
  explicit Writer(const multibody::Robot& robot) : robot_(robot), model_(robot.model) {}

  std::string document(const terrain::Terrain* terrain, const GroundGeometry& ground) {
    const multibody::MujocoSettings& s = robot_.mujoco;
    out_ += "<mujoco model=\"" + common::escapeXml(robot_.name.empty() ? model_.name() : robot_.name) + "\">\n";
    out_ += "  <!-- Written by slipstep from a slipstep.model/1 document: the planar x-y plane is MuJoCo's x-z, "
            "every hinge turns about -y. -->\n";
    out_ += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
    out_ += "  <option timestep=\"" + n(s.timestep) + "\" integrator=\"" +
            (s.integrator == multibody::MujocoSettings::Integrator::rk4 ? "RK4" : "Euler") + "\" gravity=\"0 0 " +
            n(-model_.gravity()) + "\" cone=\"" +
            (s.elliptic_cone ? "elliptic" : "pyramidal") + "\" impratio=\"" + n(s.impratio) + "\"/>\n";
    std::string assets, ground_geoms;
    if (terrain) groundGeometry(*terrain, ground, s.friction, assets, ground_geoms);
    if (!assets.empty()) out_ += "  <asset>\n" + assets + "  </asset>\n";
    out_ += "  <worldbody>\n" + ground_geoms;
    body(0, "    ");
    out_ += "  </worldbody>\n";
    actuators();
    out_ += "</mujoco>\n";
    return std::move(out_);
  }

 private:
  // Link i's body, its joint(s), inertial, sites, contact geoms, a visual capsule to each child
  // joint and point, and the child bodies. `parent_turn` is a rotation of the parent's contents
  // that the parent's body frame does not carry: the floating root's body stays unrotated (its
  // slides must move along W's axes), so the root link's angle offset turns its contents instead.
  void body(int i, const std::string& ind, double parent_turn = 0.0) {
    const multibody::LinkSpec& l = model_.link(i);
    const bool floating_root = i == 0 && model_.floatingBase();
    const double turn = floating_root ? l.joint_angle_offset : 0.0;  // applied to the contents
    auto local = [&](const Eigen::Vector2d& p) { return rotate(turn, p); };

    out_ += ind + "<body name=\"" + common::escapeXml(l.name) + "\"";
    if (!floating_root)
      out_ += " pos=\"" + xz(rotate(parent_turn, l.joint_position)) + "\" " +
              planeRotation(parent_turn + l.joint_angle_offset);
    out_ += ">\n";
    const std::string in = ind + "  ";
    if (floating_root) {
      out_ += in + "<joint name=\"base_x\" type=\"slide\" axis=\"1 0 0\" limited=\"false\"/>\n";
      out_ += in + "<joint name=\"base_z\" type=\"slide\" axis=\"0 0 1\" limited=\"false\"/>\n";
      out_ += in + "<joint name=\"base_pitch\" type=\"hinge\" axis=\"0 -1 0\" limited=\"false\"/>\n";
    } else {
      out_ += in + "<joint name=\"joint_" + common::escapeXml(l.name) + "\" type=\"hinge\" axis=\"0 -1 0\"";
      if (std::isfinite(l.q_min) && std::isfinite(l.q_max))
        out_ += " limited=\"true\" range=\"" + n(l.q_min) + " " + n(l.q_max) + "\"";
      else
        out_ += " limited=\"false\"";
      out_ += "/>\n";
    }
    const double mass = std::max(l.mass, robot_.mujoco.min_mass);
    const double inertia = std::max(l.inertia, robot_.mujoco.min_mass);
    out_ += in + "<inertial pos=\"" + xz(local(l.com)) + "\" mass=\"" + n(mass) + "\" diaginertia=\"" + n(inertia) +
            " " + n(inertia) + " " + n(inertia) + "\"/>\n";
    for (int k = 0; k < model_.numPoints(); ++k) {
      const multibody::PointSpec& p = model_.point(k);
      if (p.link != i) continue;
      out_ += in + "<site name=\"" + common::escapeXml(p.name) + "\" pos=\"" + xz(local(p.position)) + "\" size=\"0.01\"/>\n";
      visual(in, local(p.position));
    }
    for (int c = 0; c < model_.numContacts(); ++c)
      if (model_.point(model_.contact(c).point).link == i) contactGeom(c, in, turn);
    for (int j = i + 1; j < model_.numLinks(); ++j) {
      if (model_.parent(j) != i) continue;
      visual(in, local(model_.link(j).joint_position));
      body(j, in, turn);
    }
    out_ += ind + "</body>\n";
  }

  void visual(const std::string& ind, const Eigen::Vector2d& to) {
    if (to.norm() < 1e-9) return;
    out_ += ind + "<geom type=\"capsule\" fromto=\"0 0 0 " + xz(to) +
            "\" size=\"0.01\" contype=\"0\" conaffinity=\"0\" group=\"1\" rgba=\"0.5 0.5 0.6 1\"/>\n";
  }

  void contactGeom(int c, const std::string& ind, double turn) {
    const multibody::MujocoSettings& s = robot_.mujoco;
    const multibody::ContactSpec& cs = model_.contact(c);
    const Eigen::Vector2d p = rotate(turn, model_.point(cs.point).position);
    const std::string name = "contact_" + common::escapeXml(cs.name);
    if (cs.type == ContactType::point) {
      // The sphere sits inside the link, tangent at the contact point on the line toward the
      // link's CoM: the point itself meets the ground when that line is vertical (at 5 deg off
      // vertical the point is r (1 - cos 5 deg) = 0.02 mm higher, r = 5 mm), not r above it.
      const Eigen::Vector2d inward = rotate(turn, model_.link(model_.point(cs.point).link).com) - p;
      const Eigen::Vector2d centre = inward.norm() > 1e-12 ? Eigen::Vector2d(p + s.foot_radius * inward.normalized()) : p;
      out_ += ind + "<geom name=\"" + name + "\" type=\"sphere\" pos=\"" + xz(centre) + "\" size=\"" + n(s.foot_radius) +
              "\"" + contactAttributes(s) + " rgba=\"0.8 0.3 0.2 1\"/>\n";
      return;
    }
    // Flat foot: a box whose bottom face is the sole, from `back` behind the reference point to
    // `front` ahead of it along the sole direction d; the box rises along d turned by +90 deg.
    const double a = turn + cs.sole_angle;
    const Eigen::Vector2d d(std::cos(a), std::sin(a)), up(-std::sin(a), std::cos(a));
    const Eigen::Vector2d centre = p + d * (0.5 * (cs.front - cs.back)) + up * (0.5 * s.sole_thickness);
    out_ += ind + "<geom name=\"" + name + "\" type=\"box\" pos=\"" + xz(centre) + "\" " + planeRotation(a) +
            " size=\"" + n(0.5 * (cs.front + cs.back)) + " 0.05 " + n(0.5 * s.sole_thickness) + "\"" +
            contactAttributes(s) + " rgba=\"0.8 0.3 0.2 1\"/>\n";
  }

  // One geom per non-vertical profile segment: a box when it is level (its top face the
  // segment, its sides vertical, so a step's riser is the higher box's side), a convex prism
  // (mesh) when it slopes. Vertical segments need none: the neighbours' sides are the riser.
  // The ground's friction is the robot's: MuJoCo takes the larger of the two geoms' (its default
  // is 1), so a ground without it would hold a foot of mu 0.6 with mu 1.
  void groundGeometry(const terrain::Terrain& t, const GroundGeometry& g, double friction, std::string& assets,
                      std::string& geoms) {
    const std::vector<terrain::Point>& pr = t.profile();
    double lowest = pr.front().y;
    for (const terrain::Point& p : pr) lowest = std::min(lowest, p.y);
    const double bottom = lowest - g.depth;
    if (pr.size() - 1 > g.max_segments)
      throw std::invalid_argument("terrain: " + std::to_string(pr.size() - 1) + " profile segments, more than the " +
                                  std::to_string(g.max_segments) + " the MJCF ground is built for");
    const std::string ground = " contype=\"0\" conaffinity=\"1\" condim=\"3\" friction=\"" + n(friction) +
                               " 0.005 0.0001\" group=\"2\" rgba=\"0.45 0.6 0.4 1\"";
    const std::string w = n(g.half_width);
    for (std::size_t i = 0; i + 1 < pr.size(); ++i) {
      const terrain::Point a = pr[i], b = pr[i + 1];
      if (!(b.x > a.x)) continue;
      const std::string name = "ground_" + std::to_string(i);
      if (a.y == b.y) {
        geoms += "    <geom name=\"" + name + "\" type=\"box\" pos=\"" + n(0.5 * (a.x + b.x)) + " 0 " +
                 n(0.5 * (a.y + bottom)) + "\" size=\"" + n(0.5 * (b.x - a.x)) + " " + w + " " +
                 n(0.5 * (a.y - bottom)) + "\"" + ground + "/>\n";
        continue;
      }
      std::string v;
      for (const char* side : {"-", ""}) {
        for (const auto& [x, y] : {std::pair{a.x, a.y}, std::pair{b.x, b.y}, std::pair{b.x, bottom}, std::pair{a.x, bottom}})
          v += n(x) + " " + side + w + " " + n(y) + "  ";
      }
      assets += "    <mesh name=\"" + name + "\" vertex=\"" + v + "\"/>\n";
      geoms += "    <geom name=\"" + name + "\" type=\"mesh\" mesh=\"" + name + "\"" + ground + "/>\n";
    }
  }

  void actuators() {
    const std::vector<std::string> names = motorNames(model_);
    if (names.empty()) return;
    out_ += "  <actuator>\n";
    int k = 0;
    for (int i = 0; i < model_.numLinks(); ++i) {
      const multibody::LinkSpec& l = model_.link(i);
      if (!l.actuated) continue;
      out_ += "    <motor name=\"" + common::escapeXml(names[static_cast<std::size_t>(k++)]) + "\" joint=\"joint_" + common::escapeXml(l.name) +
              "\" gear=\"1\"";
      if (std::isfinite(l.tau_min) && std::isfinite(l.tau_max))
        out_ += " ctrllimited=\"true\" ctrlrange=\"" + n(l.tau_min) + " " + n(l.tau_max) + "\"";
      else
        out_ += " ctrllimited=\"false\"";
      out_ += "/>\n";
    }
    out_ += "  </actuator>\n";
  }

  const multibody::Robot& robot_;
  const Model& model_;
  std::string out_;
};

}  // namespace

std::string mjcf(const multibody::Robot& robot, const terrain::Terrain* terrain, const GroundGeometry& ground) {
  return Writer(robot).document(terrain, ground);
}

std::vector<std::string> mjcfJointNames(const Model& model) {
  std::vector<std::string> names(static_cast<std::size_t>(model.nv()));
  if (model.floatingBase()) {
    names[0] = "base_x";
    names[1] = "base_z";
    names[2] = "base_pitch";
  }
  for (int i = model.floatingBase() ? 1 : 0; i < model.numLinks(); ++i)
    names[static_cast<std::size_t>(model.jointDof(i))] = "joint_" + model.link(i).name;
  return names;
}

std::string contactGeomName(const Model& model, int c) { return "contact_" + model.contact(c).name; }

std::vector<std::string> motorNames(const Model& model) {
  // Model::actuatedDofs() lists the actuated joints in link order, which is the order here.
  std::vector<std::string> names;
  for (int i = 0; i < model.numLinks(); ++i)
    if (model.link(i).actuated) names.push_back("motor_" + model.link(i).name);
  return names;
}

}  // namespace slipstep::mujoco
