#pragma once
/// \file
/// MuJoCo as a Plant (execution/plant.hpp): the independent engine an execution is judged by.
///
/// What the executor sees is what MuJoCo's state and contacts say: joint and base state, the
/// feet whose geoms touch the ground and the contact forces MuJoCo solved for. Torques are held
/// for one MuJoCo step (controlPeriod() is the time step) and saturate at the motors' ctrlrange.
/// A touch-down is the first step whose collision detection finds a foot on the ground; a foot
/// that has not reached the ground by the planned time is not put there, and clearGround()
/// changes nothing (MuJoCo's contacts end when
/// the foot leaves the ground). MuJoCo's soft contact has no impact map and no instant of
/// impact, so a touch-down event's energy_lost is 0: the loss is spread over the steps of the
/// landing and shows in the recorded states.

#include <slipstep/execution/plant.hpp>
#include <slipstep/mujoco/engine.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <memory>
#include <string>
#include <vector>

namespace slipstep::mujoco {

struct PlantOptions {
  double record_dt = 0.002;    ///< s between recorded samples (0: only each phase's end)
  double max_phase_time = 10;  ///< s: a phase longer than this is a fault (a run cannot hang)
};

class MujocoPlant final : public execution::Plant {
 public:
  /// Builds the MJCF of `robot` on `terrain` and compiles it. Throws std::runtime_error when
  /// MuJoCo refuses it, std::invalid_argument for a terrain the MJCF cannot hold.
  MujocoPlant(const multibody::Robot& robot, const terrain::Terrain& terrain, PlantOptions options = {});
  ~MujocoPlant() override;

  [[nodiscard]] const multibody::Model& model() const override { return model_; }
  [[nodiscard]] double controlPeriod() const override;
  void reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  [[nodiscard]] execution::SensorState read() const override;
  execution::PhaseReport run(const execution::TorqueLaw& law, const execution::PhaseRequest& request) override;
  [[nodiscard]] execution::PlantInfo info() const override;
  void clearGround(const execution::Clearance& c) override;

  /// "MuJoCo 2.2.2, dt 0.0005 s, solref [0.005, 1], ...": what a report states of its engine.
  [[nodiscard]] std::string description() const;
  [[nodiscard]] const Engine& engine() const { return *engine_; }

 private:
  struct Maps;
  [[nodiscard]] std::vector<int> touching() const;
  [[nodiscard]] std::vector<multibody::ContactForce> contactForces(const Eigen::VectorXd& q,
                                                                  const std::vector<int>& contacts) const;
  void state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const;

  multibody::Model model_;
  multibody::MujocoSettings settings_;
  const terrain::Terrain& terrain_;
  PlantOptions options_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<Maps> maps_;
};

}  // namespace slipstep::mujoco
