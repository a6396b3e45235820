#include "slipstep/execution/control/sample_hold.hpp"

#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/data.hpp>

#include <memory>
#include <utility>

namespace slipstep::execution {

TorqueLaw midpointHeld(TorqueLaw law, const multibody::Model& model, std::vector<int> contacts, double h) {
  if (!(h > 0.0)) return law;
  struct Workspace {
    multibody::Data data;
    Eigen::MatrixXd B;
    Eigen::VectorXd q, qd, tau;
  };
  auto w = std::make_shared<Workspace>(Workspace{multibody::Data(model), model.actuationMatrix(), {}, {}, {}});
  return [law = std::move(law), &model, contacts = std::move(contacts), h, w](const SensorView& x,
                                                                               Eigen::Ref<Eigen::VectorXd> u) {
    const double tm = x.t + 0.5 * h;
    w->q = x.q + 0.5 * h * x.qd;
    law(SensorView{tm, w->q, x.qd, x.contacts}, u);
    w->tau = w->B * u;
    const multibody::DynamicsStatus st =
        multibody::constrainedForwardDynamics(model, w->data, w->q, x.qd, w->tau, multibody::ContactSet(contacts));
    // No model acceleration (a singular posture): the first-order prediction's torque stands.
    if (st != multibody::DynamicsStatus::ok || !w->data.qdd.allFinite()) return;
    const Eigen::VectorXd& qdd = w->data.qdd;
    w->q += (0.125 * h * h) * qdd;
    w->qd = x.qd + (0.5 * h) * qdd;
    u.setZero();
    law(SensorView{tm, w->q, w->qd, x.contacts}, u);
  };
}

}  // namespace slipstep::execution
