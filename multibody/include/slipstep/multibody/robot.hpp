#pragma once
/// \file
/// A robot as the layers above the rigid-body dynamics use it: the Model with its link lengths,
/// the paper's absolute-angle limits, nominal postures and the SLIP template it is planned with.
/// Executors and the walking controllers take a Robot, never the document it was read from
/// (the `slipstep.model/1` reader is io/model_json.hpp).

#include "slipstep/multibody/model.hpp"

#include <Eigen/Core>

#include <limits>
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

  /// The posture named \p name, or nullptr.
  [[nodiscard]] const NominalPosture* posture(std::string_view name) const;
};

}  // namespace slipstep::multibody
