#pragma once
/// \file
/// A robot as the layers above the rigid-body dynamics use it: the Model with its link lengths,
/// the paper's absolute-angle limits, nominal postures and the SLIP template it is planned with.
/// Executors and the walking controllers take a Robot, never the document it was read from
/// (the `slipstep.model/1` reader is io/model_json.hpp).

#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/model.hpp"

#include <Eigen/Core>

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slipstep::multibody {

/// The model's SLIP template (Piovan-Byl / Tamaddoni / Garofalo point mass on a spring leg).
struct SlipTemplate {
  double mass = 0.0;  ///< kg
  double l0 = 0.0;    ///< rest leg length, foot to CoM (m)
  double k = 0.0;     ///< leg stiffness (N/m)
  double angle_of_attack = std::numeric_limits<double>::quiet_NaN();  ///< rad, NaN if not given
  double energy = std::numeric_limits<double>::quiet_NaN();           ///< J, NaN if not given
  std::string origin;  ///< "paper" (printed) or "derived" (see notes)
  std::string notes;
};

/// A nominal posture: generalised position and velocity (Model coordinates).
struct NominalPosture {
  std::string name;
  Eigen::VectorXd q;              ///< nv
  Eigen::VectorXd qd;             ///< nv
  std::vector<int> contacts;      ///< indices of the Model contacts touching the ground
  std::string notes;
};

/// How an outside physics engine (MuJoCo, mujoco/) simulates the robot: the model file's
/// `mujoco` section. Plain numbers, so that the model document stays one document; the engine
/// itself is linked only by the mujoco module. The defaults and the reason for each are in the
/// contract (docs/INTERFACE.md, "mujoco") and README "MuJoCo plant".
struct MujocoSettings {
  /// s. Small enough that the stiffest contact (time constant below) spans 10 steps and a
  /// 0.1 s stance is 200 steps; MuJoCo asks for timeconst >= 2 timestep.
  double timestep = 0.0005;
  /// MuJoCo's integrator. Semi-implicit Euler (MuJoCo's default) moves the CoM off its
  /// parabola in flight by O(dt) while the joints swing (each step keeps the momentum of the
  /// state it starts from); RK4 evaluates the contacts and forces four times a step and is
  /// fourth order in flight (see the contract's `mujoco.integrator`).
  enum class Integrator { euler, rk4 };
  Integrator integrator = Integrator::euler;
  /// solref (timeconst s, dampratio): a 5 ms critically damped contact. MuJoCo's default
  /// (0.02, 1) lets a standing robot sink millimetres, more than the planner's foothold tolerance.
  double solref_timeconst = 0.005, solref_dampratio = 1.0;
  /// solimp (dmin, dmax, width m, midpoint, power): MuJoCo's defaults.
  std::array<double, 5> solimp{0.9, 0.95, 0.001, 0.5, 2.0};
  double friction = 1.0;      ///< sliding friction coefficient (the home simulator's mu is per run)
  bool elliptic_cone = true;  ///< cone="elliptic": no pyramid approximation of the friction cone
  double impratio = 10.0;     ///< frictional to normal impedance ratio: with elliptic cones, less creep
  double foot_radius = 0.005;     ///< m, radius of the sphere of a point foot
  double sole_thickness = 0.01;   ///< m, height of the box of a flat foot (its bottom face is the sole)
  /// kg and kg m^2: bodies lighter than this (the 4-link's massless foot) get this mass and
  /// inertia, since MuJoCo needs positive mass on a body that moves.
  double min_mass = 1e-6;
};

/// A planning envelope measured in a plant (`slipstep envelope`; the model file names it as
/// `planning_envelope`, io reads it): the touch-down angles and take-off lengths plans for this
/// robot keep, and where and how they were measured. `empty`: no grid value met the sweep's
/// rule, and the executor's own bounds stay (the envelope's `how` says so).
struct MeasuredEnvelope {
  bool empty = true;
  double alpha_td_min = 0.0, alpha_td_max = 0.0;  ///< rad
  double l_to_min = 0.0, l_to_max = 0.0;          ///< m
  std::string file;  ///< the envelope file read
  std::string how;   ///< a sentence for a person: engine, cells, rule
};

/// A robot: the validated Model plus what its document says around it (built by
/// io::loadModelFile from a `slipstep.model/1` file, or in code).
struct Robot {
  Model model;
  std::string name;
  std::string source;       ///< citation
  std::string conventions;  ///< the angle conventions and assumptions, as written in the file
  std::string notes;
  std::vector<double> link_lengths;  ///< m, per link
  /// Per link, the paper's absolute-angle limits (rad; +-inf when absent). Not enforced by the
  /// Model, whose limits are on relative joint angles.
  std::vector<std::pair<double, double>> theta_limits;
  SlipTemplate slip;
  std::vector<NominalPosture> postures;
  MujocoSettings mujoco;  ///< the `mujoco` section (defaults when absent)
  std::optional<MeasuredEnvelope> envelope;  ///< `planning_envelope`, when the file names one

  /// The posture named \p name, or nullptr.
  [[nodiscard]] const NominalPosture* posture(std::string_view name) const;
};

/// A segment in W (m), from .first to .second.
using Segment = std::pair<Eigen::Vector2d, Eigen::Vector2d>;

/// The robot drawn at \p q (forward kinematics of \p model, left in \p data): one segment per
/// link from its joint along its x axis for its length in robot.link_lengths (0 past the list),
/// one per flat-foot contact of \p model from heel to toe along the sole. The drawings (SVG and
/// the browser viewer) and the executors' stick figures share it.
struct FigureSegments {
  std::vector<Segment> links;  ///< per link of the model
  std::vector<Segment> soles;  ///< per flat-foot contact, in contact order
};
[[nodiscard]] FigureSegments figureSegments(const Robot& robot, const Model& model, Data& data, const Eigen::VectorXd& q);

}  // namespace slipstep::multibody
