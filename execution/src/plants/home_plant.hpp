#pragma once
/// \file
/// The home hybrid simulator (multibody/hybrid.hpp) as a Plant. Why it reproduces today's
/// executors bit for bit: every run() is exactly the simulateHybrid call an executor made per
/// phase (the same model, ground, initial state, controller call and options: the robot's fixed
/// options with the request's t_end and stop condition), always to the full horizon (also with
/// EndOn::first_touchdown, whose state is then the first impact's, as the executors took it);
/// clearGround is their edit of the base height; the samples' torques are the law evaluated after the run, in sample
/// order, with the same law object.

#include <slipstep/execution/plant.hpp>
#include <slipstep/terrain/ground.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::execution {

/// What a robot's executor fixes for the whole run of a home plant.
struct HomePlantSetup {
  multibody::Model model;            ///< the simulated model (the 4-link's relaxed sole, guo4.hpp)
  multibody::HybridOptions options;  ///< integrator options; t_end and stop_when are the requests'
};

class HomePlant final : public Plant {
 public:
  /// Keeps a reference to \p terrain (it must outlive the plant).
  HomePlant(HomePlantSetup setup, const terrain::Terrain& terrain);

  [[nodiscard]] const multibody::Model& model() const override { return model_; }
  [[nodiscard]] double controlPeriod() const override { return 0.0; }
  void reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  [[nodiscard]] SensorState read() const override;
  PhaseReport run(const TorqueLaw& law, const PhaseRequest& request) override;
  [[nodiscard]] PlantInfo info() const override;
  void clearGround(const Clearance& c) override;

  /// The options of a phase ending at \p t_end with \p stop: what run() gives simulateHybrid.
  [[nodiscard]] multibody::HybridOptions phaseOptions(double t_end, const StopCondition& stop) const;

 private:
  multibody::Model model_;
  multibody::HybridOptions base_;
  const terrain::Terrain& terrain_;
  terrain::TerrainGround ground_;
  multibody::Data data_;
  double t_ = 0.0;
  Eigen::VectorXd q_, qd_;
  std::vector<int> contacts_;
  std::vector<multibody::ContactForce> forces_;
};

}  // namespace slipstep::execution
