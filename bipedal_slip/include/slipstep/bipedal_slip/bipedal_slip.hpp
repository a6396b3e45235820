#pragma once
/// \file
/// The bipedal SLIP of Garofalo, Ott and Albu-Schaeffer (eq 1): a point mass m at the CoM and
/// two massless linear springs of rest length l0 and stiffness k from the CoM to the feet, with
/// the continuous energy control of eqs (14)-(17) (a virtual gravity term along the velocity).
///
/// These force-law functions are the seam between the template and the robot controllers
/// (execution biped controllers evaluate them at the robot's measured CoM state).
/// Frames: world, x forward, y up, gravity -y. Units SI.

#include <Eigen/Core>

namespace slipstep::bipedal_slip {

/// Table I of the paper (all printed): m, alpha, l0, k, E.
struct BipedalSlipParams {
  double mass = 80.0;             ///< kg
  double l0 = 1.0;                ///< m, spring rest length
  double k = 15696.0;             ///< N/m
  double angle_of_attack = 1.2;   ///< rad, leg angle from the ground (horizontal) at touch-down, foot ahead
  double energy = 824.0;          ///< J, total energy (potential measured from the feet's ground, y = 0)
  double gravity = 9.81;          ///< m/s^2
};

/// The force of one leg spring on the CoM (eq 1's f_i): k (l0 - |x_G - x_F|) (x_G - x_F)/|x_G - x_F|.
/// It pushes only while compressed in the model's use; this function is the bare law (it also
/// returns the pulling force of a stretched spring: the caller decides when a leg is in contact).
[[nodiscard]] Eigen::Vector2d legSpringForce(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                                             const Eigen::Vector2d& x_foot);

/// Elastic energy of one leg: k/2 (l0 - |x_G - x_F|)^2.
[[nodiscard]] double legSpringEnergy(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                                     const Eigen::Vector2d& x_foot);

/// Total energy of the SLIP at a CoM state with the given feet in contact (nullptr: leg not in
/// contact): m/2 |v|^2 + m g y + sum of the contact legs' elastic energies.
[[nodiscard]] double bipedalSlipEnergy(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                                       const Eigen::Vector2d& v_com, const Eigen::Vector2d* foot_left,
                                       const Eigen::Vector2d* foot_right);

/// The virtual gravity term of eq (16): Delta g = (1/m) v/|v|^2 k_E (E_d - E). With it the power
/// of eq (14) equals k_E (E_d - E) (eq 15), so E - E_d decays as exp(-k_E t). Zero when |v| is
/// below 1e-9 m/s (the term is singular at rest).
[[nodiscard]] Eigen::Vector2d virtualGravityTerm(const BipedalSlipParams& p, const Eigen::Vector2d& v_com,
                                                 double k_E, double energy_desired, double energy);

/// The controlled SLIP's CoM acceleration, eq (17): (f_L + f_R)/m + g0 + Delta g, with the
/// energy E evaluated from the same state and contacts (nullptr: leg not in contact).
[[nodiscard]] Eigen::Vector2d bipedalSlipAcceleration(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                                                      const Eigen::Vector2d& v_com,
                                                      const Eigen::Vector2d* foot_left,
                                                      const Eigen::Vector2d* foot_right, double k_E,
                                                      double energy_desired);

}  // namespace slipstep::bipedal_slip
