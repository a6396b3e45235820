#pragma once
/// \file
/// Step-to-step regulation of the active SLIP (Piovan and Byl, sections IV.B, V.B, VI.B):
/// after each touch-down the controller picks the take-off angle alpha_to so that the next
/// apex has a desired forward speed (eq 10) or a desired height above the foothold just
/// landed on (eq 13), within the one-step reachable range that the take-off leg length
/// limit slip.l_to allows (eq 11, 12). On an unknown ("blind") terrain the controller
/// assumes flat ground at the last landing height; the real touch-down is where the foot,
/// held at alpha_td from the apex on, first meets the real ground.
///
/// Why its own library: it is a controller over the apex map and the terrain, beside the
/// planner, but needs no OMPL or Boost.Graph. Boost.Math stays inside src/.
///
/// Derivation (scripts/derivations/regulation_polynomials.py, checked with sympy): with
/// r = z = sqrt(alphadot_to) = sqrt(A sin(alpha_to) + c1) and c4^2 = A^2 - c1^2,
///   vx_to      = (g c1 + g c4^2 / z^2 + (A c2 / 2)(c4^2 / z + z^3)) / A^2
///   vy_to      = cos(alpha_to) (A c2 z^3 + A c1 c2 z + 2 g c1) / (2 A z^2)
///   dy(alpha)  = l_to sin(alpha_to) + vy_to^2 / (2 g)
/// all functions of sin(alpha_to) only. Eq (10) times 2 A^2 z^2 is the quintic
///   A c2 z^5 + 2 (g c1 - A^2 vx_d) z^2 + A c2 c4^2 z + 2 g c4^2 = 0
/// (the paper's printed version drops the z^2); eq (13) is a polynomial of degree 10 in z.
/// Units: SI (m, s, rad); frames as in docs/INTERFACE.md.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slipstep/common/stop_token.hpp>
#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/dynamics/status.hpp>
#include <slipstep/terrain/clearance.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::regulation {

/// What the controller regulates at the next apex.
enum class RegulationTarget {
  speed,   ///< forward speed vx of the next apex [m/s] (eq 10)
  height,  ///< next apex height above the foothold of the current stance [m] (eq 13)
};

/// "speed" / "height".
[[nodiscard]] std::string_view toString(RegulationTarget t);
/// Inverse of toString; nullopt for any other text.
[[nodiscard]] std::optional<RegulationTarget> regulationTargetFromString(std::string_view s);

// ---------------------------------------------------------------------------------------
// One stance: value functions, reachable range, choice of alpha_to.

/// Forward speed at take-off at alpha_to, the right side of eq (10) [m/s]; equals the next
/// apex speed. Requires alphadot(alpha_to) > 0.
[[nodiscard]] double takeoffSpeed(const dynamics::ActiveStance& st, double alpha_to);
/// Next apex height above the foothold for a take-off at alpha_to, the right side of
/// eq (13) [m] (meaningful when the take-off vertical speed is positive).
[[nodiscard]] double apexHeightAboveFoothold(const dynamics::ActiveStance& st, double g,
                                             double alpha_to);
/// takeoffSpeed or apexHeightAboveFoothold, by kind.
[[nodiscard]] double regulatedValue(const dynamics::ActiveStance& st, double g,
                                    RegulationTarget kind, double alpha_to);

/// Coefficients, ascending powers of z = sqrt(A sin(alpha_to) + c1), of the polynomial
/// whose positive roots z give the take-off angles solving eq (10) for vx_d (degree 5) or
/// eq (13) for dy_d (degree 10). Every feasible solution is a root; not every positive root
/// is a feasible take-off (sin(alpha_to) must lie in [0, 1], the stance must reach it).
[[nodiscard]] std::vector<double> regulationPolynomial(double g, double A, double c1,
                                                       double c2, RegulationTarget kind,
                                                       double target);

/// z -> the take-off angle on the ascending half, pi - asin((z^2 - c1) / A) [rad]; NaN if
/// (z^2 - c1)/A is outside [0, 1].
[[nodiscard]] double alphaToFromZ(const dynamics::ActiveStance& st, double z);

/// The set of regulated values one stance can reach with a feasible take-off: alpha_to in
/// [max(pi/2, alpha_td), pi) such that the stance check passes (eq 8, l > 0, vx > 0,
/// vy_to > 0, and slip.actuator if bounded) and l_to lies in slip.l_to (eq 11).
struct ReachableRange {
  bool empty = true;  ///< no feasible take-off at all
  double min = 0.0, max = 0.0;  ///< hull of the reachable values [m/s or m]
  double alpha_to_at_min = 0.0, alpha_to_at_max = 0.0;  ///< where they are reached [rad]
  double l_to_at_min = 0.0, l_to_at_max = 0.0;          ///< leg length there [m]
  /// Feasible take-off angle intervals, ascending and disjoint [rad]. An open end (e.g.
  /// vy_to -> 0 at pi/2) is represented by its limit point.
  std::vector<dynamics::Range> alpha_to;
  /// True if the value set is not the whole hull [min, max] (disjoint images).
  bool has_gaps = false;
  /// Which limit bounds the range at each end, e.g. "l_to.max", "vy_to > 0 (alpha_to ->
  /// pi/2)", "actuator", "eq 8", "interior extremum".
  std::string min_limited_by, max_limited_by;
};

/// Exact reachable range: breakpoints (l_to bounds: quadratic in z; vy_to = 0: cubic in z;
/// extrema of the value: quintic resp. numeric; eq 8 end) are solved in closed form or by
/// bracketed roots, the actuator limit (if bounded) by bisection to 1e-13 rad.
[[nodiscard]] ReachableRange reachableRange(const dynamics::SlipParams& p,
                                            const dynamics::ActiveStance& st,
                                            RegulationTarget kind);

/// The controller's choice for one stance.
struct TakeoffChoice {
  bool found = false;     ///< false: the stance has no feasible take-off (range empty)
  double target = 0.0;    ///< requested value [m/s or m]
  double alpha_to = 0.0;  ///< chosen take-off angle [rad]
  double l_to = 0.0;      ///< leg length there [m]
  double value = 0.0;     ///< the value the closed form predicts at alpha_to
  bool reachable = false; ///< the target itself is reachable this step (value == target)
  ReachableRange range;
};

/// Solves eq (10) or (13) for alpha_to with a bracketed root finder (TOMS 748) on the
/// monotone pieces of the value over the feasible intervals; when the target is not
/// reachable, takes the nearest reachable value (the range end). Among several solutions,
/// the earliest take-off. Throws std::invalid_argument ("target: must be finite") only for
/// a non-finite target.
[[nodiscard]] TakeoffChoice chooseTakeoff(const dynamics::SlipParams& p,
                                          const dynamics::ActiveStance& st,
                                          RegulationTarget kind, double target);

// ---------------------------------------------------------------------------------------
// Blind touch-down on the real terrain.

enum class ContactStatus {
  ok,
  foot_below_ground,  ///< at the apex the foot (at alpha_td) is already at or below ground
  no_contact,         ///< the foot path stays above the ground up to the search limit
};

/// Where the foot, held at alpha_td from the apex on, meets the real ground. The foot
/// follows the body's parabola offset by l0 (cos alpha_td, -sin alpha_td).
struct BlindContact {
  ContactStatus status = ContactStatus::no_contact;
  dynamics::Foothold foothold;  ///< contact point; y may lie on a riser (vertical step)
  double t_descent = 0.0;       ///< apex to contact [s]
  bool on_riser = false;        ///< the foot met the wall of a vertical step
};

/// Exact first contact (Clearance::firstGroundContact on the foot path) within
/// [foot x at apex, foot x at apex + max_distance].
[[nodiscard]] BlindContact blindContact(const terrain::Clearance& ground,
                                        const dynamics::SlipParams& p,
                                        const dynamics::ApexState& apex, double alpha_td,
                                        double max_distance = 100.0);

// ---------------------------------------------------------------------------------------
// Multi-step experiment (Figs 7 and 8).

/// An experiment request; checked by runExperiment.
struct ExperimentSpec {
  dynamics::ApexState start;  ///< first apex [m, m/s]
  double alpha_td = 80.0 * 3.14159265358979323846 / 180.0;  ///< fixed touch-down angle [rad]
  RegulationTarget kind = RegulationTarget::speed;
  double target = 2.5;  ///< vx_d [m/s] or delta_y_d [m], > 0
  int steps = 10;       ///< jumps to run, in [1, kMaxExperimentSteps]
  /// Ground height the controller assumes before the first landing [m]; unset: the real
  /// ground height below the start apex.
  std::optional<double> initial_sensed_ground;
  /// A step counts as on target when |achieved - target| <= tolerance [m/s or m], > 0.
  double tolerance = 1e-9;
  /// Check that the body stays above the real ground in flight (exact, Clearance).
  bool check_body_clearance = true;
  /// Check that the stance leg and body stay clear of the real ground during stance
  /// (sampled at stance_samples angles). The paper's point-foot model ignores this: on
  /// step terrain the foot often lands next to (or on the face of) a riser and the leg then
  /// sweeps through the step; turn it off to reproduce the paper's runs.
  bool check_leg_clearance = true;
  int stance_samples = 32;  ///< >= 2
  /// Longest horizontal foot travel searched for a contact, per descent [m], > 0.
  double max_contact_distance = 100.0;
  /// Polled before every step: once set the run ends, failed with failure "cancelled", its
  /// steps so far kept.
  common::StopToken stop;
};

inline constexpr int kMaxExperimentSteps = 100000;

/// Why an experiment stopped early.
enum class ExperimentFailure {
  none,
  foot_below_ground,     ///< the apex is too low: the foot starts in the ground
  no_contact,            ///< no ground below the foot (past the terrain's end)
  jump_infeasible,       ///< the apex map refused the jump (see jump_status)
  no_feasible_takeoff,   ///< the stance has no take-off angle inside the limits
  body_hits_ground,      ///< the body meets the real ground in flight or stance
  leg_hits_ground,       ///< the stance leg crosses the real ground
  cancelled,             ///< ExperimentSpec::stop was set
};

[[nodiscard]] std::string_view toString(ExperimentFailure f);

/// One executed (or attempted) step.
struct ExperimentStep {
  int index = 0;  ///< 0-based
  /// The contract step object: apex, alpha_td, foothold (real), touchdown, alpha_to, l_to,
  /// takeoff, times, actuator range, next_apex. Its foothold height is the real contact.
  dynamics::Jump jump;
  double sensed_ground = 0.0;  ///< ground height the controller assumed [m]
  /// Where the controller expected to land on its flat sensed ground (x; NaN if the apex
  /// is too low for it) [m].
  double predicted_foothold_x = 0.0;
  double ground_error = 0.0;   ///< real foothold height - sensed ground [m]
  bool foot_on_riser = false;  ///< the foot met the wall of a vertical step
  double target = 0.0;         ///< requested value [m/s or m]
  /// Achieved value at next_apex: vx, or next_apex.y - foothold.y [m/s or m].
  double achieved = 0.0;
  double error = 0.0;       ///< achieved - target
  bool reachable = false;   ///< the target was inside this step's reachable range
  bool on_target = false;   ///< |error| <= spec.tolerance
  ReachableRange range;     ///< this stance's one-step reachable range
};

enum class ExperimentStatus {
  completed,  ///< all requested steps ran
  failed,     ///< stopped early; see failure, message and failed_step
};

[[nodiscard]] std::string_view toString(ExperimentStatus s);

struct ExperimentResult {
  ExperimentStatus status = ExperimentStatus::completed;
  ExperimentFailure failure = ExperimentFailure::none;
  dynamics::JumpStatus jump_status = dynamics::JumpStatus::ok;  ///< when jump_infeasible
  std::string message;  ///< empty when completed; otherwise a sentence for a person
  std::vector<ExperimentStep> steps;       ///< the steps that completed, in order
  std::optional<ExperimentStep> failed_step;  ///< the partial step that failed, if any
  /// Number of jumps after which the target was first met (1-based; the paper's "reached
  /// in 2 steps"); -1 if never.
  int steps_to_target = -1;
  /// True if every step from steps_to_target on stays on target.
  bool held = false;
  double worst_error_after_reach = 0.0;  ///< max |error| from steps_to_target on
};

/// Runs the blind regulation experiment on the real terrain. Throws std::invalid_argument
/// "field: rule" (fields start, start.x, start.y, start.vx, alpha_td, target, steps,
/// tolerance, stance_samples, max_contact_distance, initial_sensed_ground) for bad input;
/// an infeasible jump ends the run with a status.
[[nodiscard]] ExperimentResult runExperiment(const dynamics::SlipParams& p,
                                             const terrain::Clearance& ground,
                                             const ExperimentSpec& spec);
/// The same, building the clearance index for the terrain once.
[[nodiscard]] ExperimentResult runExperiment(const dynamics::SlipParams& p,
                                             const terrain::Terrain& terrain,
                                             const ExperimentSpec& spec);

/// The paper's parameters for Figs 7 and 8: k/m = 100, l_k0 = l_act0 = 0.5, and the
/// "actuator can extend/contract up to 20% of the leg equilibrium length" limit as
/// slip.l_to = [0.8 l0, 1.2 l0] = [0.8, 1.2] m (eq 11); slip.actuator unbounded.
[[nodiscard]] dynamics::SlipSpec paperRegulationSlip();

}  // namespace slipstep::regulation
