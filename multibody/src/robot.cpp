#include "slipstep/multibody/robot.hpp"

#include "slipstep/multibody/kinematics.hpp"

#include <cmath>

namespace slipstep::multibody {

const NominalPosture* Robot::posture(std::string_view n) const {
  for (const NominalPosture& p : postures)
    if (p.name == n) return &p;
  return nullptr;
}

FigureSegments figureSegments(const Robot& robot, const Model& model, Data& data, const Eigen::VectorXd& q) {
  forwardKinematics(model, data, q);
  FigureSegments f;
  for (int i = 0; i < model.numLinks(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector2d o = data.link_origin_W[k];
    const double len = k < robot.link_lengths.size() ? robot.link_lengths[k] : 0.0;
    f.links.emplace_back(o, o + len * Eigen::Vector2d(std::cos(data.link_angle[k]), std::sin(data.link_angle[k])));
  }
  for (int c = 0; c < model.numContacts(); ++c) {
    const ContactSpec& cs = model.contact(c);
    if (cs.type != ContactType::flat_foot) continue;
    const int link = model.spec().points[static_cast<std::size_t>(cs.point)].link;
    const Eigen::Vector2d p = data.point_W[static_cast<std::size_t>(cs.point)];
    const double a = data.link_angle[static_cast<std::size_t>(link)] + cs.sole_angle;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    f.soles.emplace_back(p - cs.back * dir, p + cs.front * dir);
  }
  return f;
}

}  // namespace slipstep::multibody
