#pragma once
/// \file
/// Gait generation for Guo and MacNab's 4-link flat-foot hopper ("Hopping with nearly-passive
/// flight phases"): the nearly-passive flight boundary velocities by static optimisation
/// (objective 21), the foot/ground collision (24), and direct single shooting with
/// piecewise-constant torques (cost 32) for the flight and the stance, under the stance's
/// unilateral GRF (27, 28), friction (29), ZMP (30) and Table I's torque and joint limits.
///
/// Why this shape. The paper solves the cycle as two two-point boundary value problems whose
/// boundary joint angles are picked by hand (Table II) and whose boundary velocities come from
/// a small static optimisation; each phase is then optimised separately (single shooting, the
/// true touch-down velocity from the flight's result, the post-impact velocity from the
/// collision model). The functions below follow that split, so that each stage can be checked
/// on its own and a planned step's commands (step length Ls, speed Vx) are its only inputs
/// besides the postures.
///
/// Model and conventions: data/models/guo4.json (read its `conventions`). Coordinates are the
/// Model's (floating foot root: q = [x_ankle, y_ankle, theta_foot, q_ankle, q_knee, q_hip]);
/// the paper's Theta = (theta1 trunk, theta2 thigh, theta3 shank) are absolute link angles CCW
/// from +x (rad). Torques u are in the Model's actuated order (ankle, knee, hip), N m; the
/// paper lists (hip, knee, ankle).
///
/// Flight actuation. The paper's foot is massless and "remains parallel to the ground" in the
/// air. The Model's foot has a regularising inertia of 1e-4 kg m^2, so an arbitrary ankle
/// torque would spin it; in flight the ankle torque is therefore not a decision variable but a
/// computed-torque law that keeps the sole level (foot angular acceleration
/// -kp theta_f - kd thetadot_f). With a (nearly) massless foot that torque is (nearly) zero,
/// which is what a massless foot can transmit. Hip and knee torques are piecewise constant.
///
/// The paper's own models are options (ShootingOptions::flight_model, stance_coriolis_limit):
/// its flight with the foot held level by the model and the ankle torque acting on the shank
/// alone, and its stance with the Coriolis term saturated. They reproduce the paper's numbers
/// as far as they go (README, "The papers, reproduced"); no plant can run them.
///
/// Energies and cost of transport: a phase's `energy` is its cost (32), 1/2 sum_k |u_k|^2 dt
/// (units N^2 m^2 s); the cost of transport is (E_flight + E_stance) / (M_t g Ls) per hop. The
/// motors' positive work, integral of sum max(0, u_i qdot_i) dt, and absolute work, integral of
/// sum |u_i qdot_i| dt (J), are reported beside it: the paper's "energy consumed" (4.2 J, 39.0 J,
/// a cost of transport in J/(N m)) reads as the absolute work, not as (32).

#include <slipstep/common/stop_token.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/model.hpp>

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace slipstep::execution::guo4 {

/// The commanded step and the hand-picked quantities of Table II. (A field added here that
/// changes the gait must join optionsDescription, guo4_gait_library.cpp: stored gaits are
/// keyed by it.)
struct GaitParams {
  double step_length = 0.25;  ///< Ls (m): foot displacement per hop
  double speed = 0.5;         ///< Vx (m/s): average forward speed
  /// Height of the touch-down foothold above the take-off one (m; 0 in the paper, flat ground).
  /// The touch-down posture is placed with its ankle at (Ls, step_height); (15)-(17) follow.
  double step_height = 0.0;
  /// Paper Theta at take-off and touch-down (theta1 trunk, theta2 thigh, theta3 shank), rad.
  Eigen::Vector3d theta_to = Eigen::Vector3d(80.0, 110.0, 75.0) * (3.14159265358979323846 / 180.0);
  Eigen::Vector3d theta_td = Eigen::Vector3d(75.0, 115.0, 95.0) * (3.14159265358979323846 / 180.0);
  double gamma = 0.3;        ///< weight of objective (21)
  double kx = 0.5;           ///< foot-velocity regulation (22), horizontal
  double ky = 0.5;           ///< foot-velocity regulation (22), vertical
  double mu = 0.6;           ///< static friction coefficient (29)
  double fy_max_factor = 2.0;  ///< F_y,max = fy_max_factor * M_t g
  /// Absolute trunk-angle range of Table I (theta1, rad); the Model bounds only relative angles.
  double theta1_min = 45.0 * (3.14159265358979323846 / 180.0);
  double theta1_max = 90.0 * (3.14159265358979323846 / 180.0);
};

/// Result of the static optimisation of the flight boundary velocities (section III.A.4).
struct FlightBoundary {
  bool ok = false;
  std::string message;            ///< NLopt outcome
  Eigen::Vector3d thetadot_to = Eigen::Vector3d::Zero();  ///< paper order, rad/s
  Eigen::Vector3d thetadot_td = Eigen::Vector3d::Zero();  ///< paper order, rad/s (before impact)
  double t_flight = 0.0;          ///< T_fl (15), s
  double t_stance = 0.0;          ///< T_st (26), s
  Eigen::Vector2d com_to = Eigen::Vector2d::Zero();   ///< CoM at take-off (foot at (0, 0)), m
  Eigen::Vector2d com_td = Eigen::Vector2d::Zero();   ///< CoM at touch-down (foot at (Ls, 0)), m
  Eigen::Vector2d vcom_to = Eigen::Vector2d::Zero();  ///< commanded CoM velocity at take-off (16), m/s
  Eigen::Vector2d vcom_td = Eigen::Vector2d::Zero();  ///< commanded CoM velocity at touch-down (17), m/s
  double omega_rot_to = 0.0;      ///< rotational kinetic energy (19) at take-off, J
  double omega_rot_td = 0.0;      ///< at touch-down, J
  double objective = 0.0;         ///< O2 (21), J
  /// Model states: take-off (foot at rest at the origin), touch-down before the impact (foot
  /// at (Ls, 0) moving with velocity diag(kx, ky) vcom_td, eq 22).
  Eigen::VectorXd q_to, qd_to, q_td, qd_td;
};

/// Model configuration from the paper's Theta (trunk, thigh, shank; rad), the foot flat with
/// its ankle at \p ankle_W.
[[nodiscard]] Eigen::VectorXd configurationOf(const multibody::Model& model, const Eigen::Vector3d& theta,
                                              const Eigen::Vector2d& ankle_W);
/// Model velocity from the paper's Thetadot (rad/s) and the ankle velocity in W (foot not rotating).
[[nodiscard]] Eigen::VectorXd velocityOf(const multibody::Model& model, const Eigen::Vector3d& thetadot,
                                         const Eigen::Vector2d& ankle_vel_W);
/// The paper's Theta (trunk, thigh, shank) of a Model configuration (rad).
[[nodiscard]] Eigen::Vector3d thetaOf(const multibody::Model& model, const Eigen::VectorXd& q);
/// The paper's Thetadot of a Model velocity (rad/s).
[[nodiscard]] Eigen::Vector3d thetadotOf(const multibody::Model& model, const Eigen::VectorXd& qd);
/// Rotational kinetic energy (19): kinetic energy about the CoM, T - 1/2 M_t |v_com|^2 (J).
[[nodiscard]] double rotationalEnergy(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

/// Minimises O2 = gamma Omega_rot,to + (1 - gamma) Omega_rot,td (21) over Thetadot_to and
/// Thetadot_td subject to the CoM velocities (16, 17) at both ends (the foot at rest at take-off,
/// moving by (22) at touch-down) and equal angular momenta about the CoM (18). NLopt SLSQP with
/// analytic gradients (the problem is a quadratic with 5 linear equalities).
[[nodiscard]] FlightBoundary flightBoundary(const multibody::Model& model, const GaitParams& params);

/// Collision at touch-down (24): inelastic impact of the flat foot (contact "sole"), by
/// impactMap. \p q, \p qd_minus the state just before the impact.
[[nodiscard]] multibody::ImpactResult collisionMap(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd_minus);

/// The flight dynamics the shooting simulates.
enum class FlightModel {
  /// The robot's: the foot is a link (the Model's regularising inertia), the ankle torque is
  /// the computed-torque levelling law of the file comment, and the angular momentum about the
  /// CoM is conserved. What the executor runs.
  physical,
  /// The paper's (section III.A): the foot "remains parallel to the ground", held there by the
  /// model itself (its coordinates (P_g, Theta) have no foot angle), and the ankle torque is a
  /// decision variable acting on the shank alone (the ankle column of its B matrix), so it
  /// changes the angular momentum about the CoM by its own integral. Simulated as the Model
  /// with the foot's angle held by an external torque on the foot (no force: the CoM stays
  /// ballistic). Not physical: a study that reproduces the paper's flight cost;
  /// gaitController refuses it.
  paper_foot_held_level,
};

/// (A field added here that changes the gait must join optionsDescription,
/// guo4_gait_library.cpp: stored gaits are keyed by it.)
struct ShootingOptions {
  int flight_intervals = 6;    ///< N of the flight
  int stance_intervals = 10;   ///< N of the stance
  int substeps = 8;            ///< fixed RK4 steps per interval (Odeint runge_kutta4)
  int samples_per_interval = 2;  ///< path constraints at k / samples of each interval, k = 0..samples
  double fd_step = 1e-6;       ///< N m, forward-difference step of the constraint Jacobians
  double eq_tol = 1e-6;        ///< equality tolerance (rad, rad/s, m/s, N)
  double ineq_tol = 1e-8;      ///< inequality tolerance
  double xtol_rel = 1e-8;
  double ftol_rel = 0.0;        ///< SLSQP stops on ftol even when infeasible: off by default
  int restoration_iterations = 60;  ///< Levenberg-Marquardt feasibility iterations before SLSQP
  int max_evaluations = 300;   ///< per phase (each evaluation: 1 + #variables simulations)
  double level_kp = 400.0;     ///< 1/s^2, flight foot levelling (see the file comment)
  double level_kd = 40.0;      ///< 1/s
  /// Margins kept inside the limits so that an independent (adaptive) re-simulation stays
  /// inside them: friction coefficient used mu - mu_margin, ZMP range shrunk by zmp_margin (m),
  /// joint ranges shrunk by angle_margin (rad), torque bounds shrunk by torque_margin (N m).
  double mu_margin = 0.03;
  double zmp_margin = 0.003;
  double angle_margin = 1e-3;
  double torque_margin = 1e-3;
  /// The stance's (28) F_y(T_st) = 0 and (30) ZMP constraints; both on for the paper's problem
  /// (the switches exist because, with exact dynamics, that full problem was not solved here:
  /// see test_guo's GuoReproduction and the relaxed problem of its re-simulation test).
  bool liftoff_constraint = true;
  bool zmp_constraint = true;
  FlightModel flight_model = FlightModel::physical;
  /// The paper's saturation of the stance model's Coriolis and centrifugal term H(q, qd) qd of
  /// (25) (section IV.A: "a saturation block limits the output of this term"), N m per
  /// component in the paper's coordinates Theta: see paperStanceDynamics. The paper prints no
  /// limit; +inf (the default) is the exact dynamics.
  double stance_coriolis_limit = std::numeric_limits<double>::infinity();
  /// Polled at every shooting simulation: once set the optimisation throws common::Cancelled.
  common::StopToken stop;
  /// Optional warm starts (rows = intervals, columns = actuated order); empty: the paper's zero
  /// start for the flight and an inverse-dynamics start for the stance.
  Eigen::MatrixXd flight_start, stance_start;
};

/// One path sample of an optimised phase (the shooting integrator's, at the constraint samples).
struct Sample {
  double t = 0.0;                  ///< s from the start of the phase
  Eigen::VectorXd q, qd;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  ///< applied torques, actuated order (N m)
  double fx = 0.0, fy = 0.0;       ///< stance GRF (N); 0 in flight
  double zmp = 0.0;                ///< stance ZMP / centre of pressure, m from the ankle (+ toward the toe)
};

struct OptimisedPhase {
  bool ok = false;                 ///< NLopt finished and every constraint holds to its tolerance
  std::string message;
  Eigen::MatrixXd torques;         ///< intervals x 3 (actuated order); flight: ankle column 0 (levelling law)
  double duration = 0.0;           ///< s
  double dt = 0.0;                 ///< interval length, s
  double cost = 0.0;               ///< (32) of the decision torques
  double energy = 0.0;             ///< 1/2 integral |u|^2 dt of all applied torques (incl. flight levelling)
  double positive_work = 0.0;      ///< integral of sum max(0, u_i qdot_i) dt, J
  /// integral of sum |u_i qdot_i| dt, J: the motors' work counting braking as spent (how the
  /// paper's "energy consumed" reads: see the README's section on the papers)
  double absolute_work = 0.0;
  double max_equality_error = 0.0;
  double max_inequality_violation = 0.0;
  int evaluations = 0;
  int nlopt_result = 0;            ///< NLopt's return code of the SLSQP run (`message` starts with it in words)
  Eigen::VectorXd q_end, qd_end;   ///< shooting result at the end of the phase
  std::vector<Sample> samples;
};

/// The optimised hop.
struct Gait {
  GaitParams params;
  FlightModel flight_model = FlightModel::physical;  ///< the options' (which flight torques are decisions)
  FlightBoundary boundary;
  OptimisedPhase flight;                 ///< from the take-off state, duration T_fl
  multibody::ImpactResult impact;             ///< at the flight's actual touch-down state
  OptimisedPhase stance;                 ///< from the post-impact state, duration T_st
  double flight_energy = 0.0;      ///< (32) over the flight, incl. the levelling torque
  double stance_energy = 0.0;      ///< (32) over the stance
  double cost_of_transport = 0.0;  ///< (E_fl + E_st) / (M_t g Ls)
  [[nodiscard]] bool ok() const { return boundary.ok && flight.ok && stance.ok; }
};

/// Optimises the flight (hip and knee torques; terminal Theta_td and the foot velocity (22))
/// and then the stance (three torques; terminal Theta_to, Thetadot_to and F_y = 0 (28); path
/// constraints 0 <= F_y <= F_y,max (27), |F_x| <= mu F_y (29), ZMP inside the sole (30), joint
/// ranges of Table I) by direct single shooting with NLopt SLSQP; constraint Jacobians by
/// forward differences of the fixed-step simulation, the cost gradient analytic.
[[nodiscard]] Gait optimiseGait(const multibody::Model& model, const GaitParams& params,
                                const ShootingOptions& options = {});

/// What the optimisation of one phase decided: its decision variables, rows = intervals, columns
/// = the phase's variables per interval (flight: knee, hip, N m, the ankle following the levelling
/// law, or ankle, knee, hip for the paper's flight model; stance: ankle, knee, hip), and NLopt's outcome (return code, evaluations). With the
/// model, the params and the options these are everything the OptimisedPhase is computed from.
struct PhaseDecisions {
  Eigen::MatrixXd torques;
  int nlopt_result = 0;
  int evaluations = 0;
};
/// Both phases' decisions (empty torques when the boundary optimisation failed: no phase was solved).
struct GaitDecisions {
  PhaseDecisions flight, stance;
};

/// The decisions of an optimised gait (for storing it: guo4_gait_library.hpp).
[[nodiscard]] GaitDecisions gaitDecisions(const Gait& gait);

/// The gait optimiseGait(model, params, options) returned when its phases ended at
/// \p decisions: the boundary velocities solved again (a small deterministic SLSQP), then each
/// phase re-simulated from its decision variables by the code that builds the optimiser's own
/// result (the same shooting simulation, cost, constraint errors and `ok`), the impact between
/// them. Equal bit for bit to the optimised gait when the decisions are its own (tests/execution
/// check it), at the price of one simulation per phase instead of an optimisation. Throws
/// std::invalid_argument when the decisions do not fit the options (interval counts, columns)
/// or the boundary's outcome (phases present exactly when it succeeds).
[[nodiscard]] Gait rebuildGait(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options,
                               const GaitDecisions& decisions);

/// The stance of the paper's model (25): coordinates Theta (the sole fixed), D(Theta) Theta'' +
/// sat(H(Theta, Theta') Theta') + G(Theta) = B tau with sat clipping each component of the
/// Coriolis and centrifugal torques to [-limit, limit] (section IV.A's saturation block), and the
/// ground force and moment this motion needs (the whole robot's Newton-Euler equations, i.e. the
/// paper's (27), (29) and (30) evaluated on the motion). With limit = +inf it is the exact
/// constrained dynamics (tests/execution check it against constrainedForwardDynamics).
/// \p q, \p qd a Model state with the sole flat and at rest; \p u actuated torques (ankle,
/// knee, hip), N m.
struct StanceDynamics {
  Eigen::VectorXd qdd;                            ///< Model accelerations (root rows 0)
  Eigen::Vector2d force_W = Eigen::Vector2d::Zero();  ///< ground force on the robot (N)
  double moment = 0.0;                            ///< ground moment about the ankle, CCW (N m)
  bool saturated = false;                         ///< some component was clipped
};
[[nodiscard]] StanceDynamics paperStanceDynamics(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                                 const Eigen::VectorXd& qd, const Eigen::Vector3d& u, double limit);

/// The flight's torques (actuated order) for hip and knee torques \p knee, \p hip: the ankle
/// torque from the levelling law of the file comment (foot angular acceleration
/// -kp theta_f - kd thetadot_f), as in the shooting. \p data is scratch.
[[nodiscard]] Eigen::Vector3d flightTorques(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& qd, double knee, double hip, double kp, double kd);

/// Replays the flight (from t = 0, hip and knee piecewise constant, ankle levelling) and then
/// the stance (from t = T_fl of the plan, three torques piecewise constant) in simulateHybrid:
/// time-indexed, a pure function of (t, q, qd, mode); the touch-down itself is left to the
/// simulator's guard. The controller keeps a private scratch Data (not thread-safe: one per run).
/// Throws std::invalid_argument for a gait of the paper's flight model (its foot is held level
/// by the model, which no plant does).
[[nodiscard]] multibody::Controller gaitController(const multibody::Model& model, const Gait& gait,
                                       const ShootingOptions& options = {});

}  // namespace slipstep::execution::guo4
