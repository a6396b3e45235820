#include "commands.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <slipstep/multibody/multibody.hpp>
#include <slipstep/io/model_json.hpp>

#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/mujoco/mjcf.hpp>

namespace slipstep::app {

using io::Json;
namespace {

using multibody::Robot;
using multibody::Model;

Json vec(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
Json mat(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(vec(m.row(r).transpose()));
  return rows;
}
Json xy(const Eigen::Vector2d& p) { return {{"x", p.x()}, {"y", p.y()}}; }
Json limits(double lo, double hi) {
  return std::isfinite(lo) || std::isfinite(hi) ? Json::array({std::isfinite(lo) ? Json(lo) : Json(nullptr),
                                                               std::isfinite(hi) ? Json(hi) : Json(nullptr)})
                                                : Json(nullptr);
}

/// The model as the file described it, in Model terms (relative joint coordinates).
Json summary(const multibody::Robot& lm) {
  const multibody::Model& m = lm.model;
  Json links = Json::array();
  for (int i = 0; i < m.numLinks(); ++i) {
    const auto& l = m.link(i);
    links.push_back({{"name", l.name},
                     {"parent", l.parent < 0 ? Json(nullptr) : Json(m.link(l.parent).name)},
                     {"length", lm.link_lengths.at(static_cast<std::size_t>(i))},
                     {"mass", l.mass},
                     {"inertia", l.inertia},
                     {"com", {l.com.x(), l.com.y()}},
                     {"actuated", l.actuated},
                     {"q_limits", limits(l.q_min, l.q_max)},
                     {"tau_limits", l.actuated ? limits(l.tau_min, l.tau_max) : Json(nullptr)}});
  }
  Json points = Json::array();
  for (int k = 0; k < m.numPoints(); ++k)
    points.push_back({{"name", m.point(k).name}, {"link", m.link(m.point(k).link).name}});
  Json contacts = Json::array();
  for (int c = 0; c < m.numContacts(); ++c)
    contacts.push_back({{"name", m.contact(c).name},
                        {"type", m.contact(c).type == multibody::ContactType::point ? "point" : "flat_foot"},
                        {"constraints", m.contactDim(c)}});
  Json postures = Json::array();
  for (const auto& p : lm.postures) postures.push_back(p.name);
  Json slip = {{"mass", lm.slip.mass}, {"l0", lm.slip.l0}, {"k", lm.slip.k}, {"origin", lm.slip.origin}};
  if (std::isfinite(lm.slip.angle_of_attack)) slip["angle_of_attack"] = lm.slip.angle_of_attack;
  if (std::isfinite(lm.slip.energy)) slip["energy"] = lm.slip.energy;
  return {{"name", lm.name},
          {"source", lm.source},
          {"conventions", lm.conventions},
          {"base", m.floatingBase() ? "floating" : "fixed"},
          {"nq", m.nq()},
          {"nv", m.nv()},
          {"nu", m.nu()},
          {"total_mass", m.totalMass()},
          {"gravity", m.gravity()},
          {"links", std::move(links)},
          {"points", std::move(points)},
          {"contacts", std::move(contacts)},
          {"slip_template", std::move(slip)},
          {"postures", std::move(postures)}};
}

/// Everything the dynamics say about one state (q, qd).
Json stateReport(const multibody::Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  multibody::Data d(m);
  const Eigen::MatrixXd M = multibody::crba(m, d, q);
  const Eigen::VectorXd h = multibody::nonLinearEffects(m, d, q, qd);
  const Eigen::VectorXd g = multibody::gravityForces(m, d, q);
  Eigen::MatrixXd Jc(2, m.nv());
  multibody::centerOfMassJacobian(m, d, q, Jc);
  Json points = Json::array();
  for (int k = 0; k < m.numPoints(); ++k) {
    Eigen::MatrixXd J(2, m.nv());
    multibody::pointJacobian(m, d, q, k, J);
    points.push_back({{"name", m.point(k).name},
                      {"position", xy(multibody::pointPosition(m, d, q, k))},
                      {"velocity", xy(multibody::pointVelocity(m, d, q, qd, k))},
                      {"jacobian", mat(J)},
                      {"jdot_qd", vec(multibody::pointJdotQd(m, d, q, qd, k))}});
  }
  const double T = multibody::kineticEnergy(m, d, q, qd), V = multibody::potentialEnergy(m, d, q);
  return {{"q", vec(q)},
          {"qd", vec(qd)},
          {"absolute_angles", vec(multibody::absoluteAngles(m, q))},
          {"M", mat(M)},
          {"h", vec(h)},
          {"gravity_forces", vec(g)},
          {"com", xy(multibody::centerOfMass(m, d, q))},
          {"com_velocity", xy(multibody::centerOfMassVelocity(m, d, q, qd))},
          {"com_jacobian", mat(Jc)},
          {"angular_momentum_about_com", multibody::angularMomentumAboutCom(m, d, q, qd)},
          {"kinetic_energy", T},
          {"potential_energy", V},
          {"total_energy", T + V},
          {"points", std::move(points)}};
}

Eigen::VectorXd toVector(const std::vector<double>& v, int n, const char* flag) {
  if (static_cast<int>(v.size()) != n)
    throw common::FieldError(flag, "needs " + std::to_string(n) + " values (the model's coordinates), got " +
                                   std::to_string(v.size()));
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[static_cast<std::size_t>(i)]))
      throw common::FieldError(flag, "value " + std::to_string(i) + " must be a finite number");
    out[i] = v[static_cast<std::size_t>(i)];
  }
  return out;
}

class ModelCommand final : public Command {
 public:
  explicit ModelCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "model",
        "Load a robot model (slipstep.model/1), print its summary and, for one state, M, h, the CoM and "
        "its velocity and Jacobian, energies, and every named point's position, velocity and Jacobian. "
        "The state is --q/--qd, or a nominal posture of the file (default: its first).");
    app_->add_option("MODEL", model_file_, "model document (slipstep.model/1, data/models/*.json)")->required();
    app_->add_option("--q", q_, "generalised coordinates, comma separated (nq values)")->delimiter(',');
    app_->add_option("--qd", qd_, "generalised velocities, comma separated (nv values; default 0)")
        ->delimiter(',');
    app_->add_option("--posture", posture_, "state from the named nominal posture");
    app_->add_option("-o,--output", output_, "write the JSON here (default: stdout)");
    app_->add_flag("--compact", compact_, "print JSON on one line");
    app_->add_option("--mjcf", mjcf_file_,
                     "also write the model as MuJoCo XML (MJCF) to this file, to open in MuJoCo's own viewer "
                     "(contact parameters from the model's `mujoco` section)");
    app_->add_option("--terrain", terrain_file_, "with --mjcf: the ground of this terrain (slipstep.terrain/1)");
    app_->footer(exitCodesFooter("the report is written", ""));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const multibody::Robot lm = io::loadModelFile(model_file_);
    const Model& m = lm.model;
    if (posture_ && !q_.empty()) throw common::FieldError("--posture", "give --posture or --q, not both");
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.nq()), qd = Eigen::VectorXd::Zero(m.nv());
    Json state_source = "zero";
    if (posture_) {
      const auto* p = lm.posture(*posture_);
      if (!p) throw common::FieldError("--posture", "no posture named \"" + *posture_ + "\" in " + model_file_);
      q = p->q;
      qd = p->qd;
      state_source = "posture " + p->name;
    } else if (!q_.empty()) {
      q = toVector(q_, m.nq(), "--q");
      state_source = "--q";
    } else if (!lm.postures.empty()) {
      q = lm.postures.front().q;
      qd = lm.postures.front().qd;
      state_source = "posture " + lm.postures.front().name;
    }
    if (!qd_.empty()) qd = toVector(qd_, m.nv(), "--qd");
    if (!terrain_file_.empty() && mjcf_file_.empty()) throw common::FieldError("--terrain", "needs --mjcf");
    if (!mjcf_file_.empty()) {
      std::optional<terrain::Terrain> ground;
      if (!terrain_file_.empty()) ground = io::loadTerrainFile(terrain_file_);
      const std::string xml = mujoco::mjcf(lm, ground ? &*ground : nullptr);
      std::ofstream f(mjcf_file_);
      if (!f || !(f << xml)) throw std::runtime_error(mjcf_file_ + ": cannot write the file");
    }
    Json out = {{"format", "slipstep.model_report/1"},
                {"model", summary(lm)},
                {"state_from", state_source},
                {"state", stateReport(m, q, qd)}};
    const std::string text = out.dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) {
      std::cout << text;
    } else {
      std::ofstream f(output_);
      if (!f || !(f << text)) throw std::runtime_error(output_ + ": cannot write the file");
    }
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string model_file_, output_, mjcf_file_, terrain_file_;
  std::vector<double> q_, qd_;
  std::optional<std::string> posture_;
  bool compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makeModelCommand(CLI::App& parent) {
  return std::make_unique<ModelCommand>(parent);
}

}  // namespace slipstep::app
