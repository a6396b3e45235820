#pragma once
// An independent validator for plans: every jump is re-simulated with the numerical SLIP
// integrator (not the closed form) under the plan's own actuator command, and the contract's
// validity rules are checked on the sampled trajectory with geometry written here (point in
// polygon, segment crossing), not with the planner's World::check.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <slipstep/dynamics/slip_integrator.hpp>
#include <slipstep/planner/problem.hpp>
#include <slipstep/terrain/segmentation.hpp>

namespace slipstep::planner::test {

struct Verdict {
  bool ok = true;
  std::string why;
  void fail(const std::string& s) {
    if (ok) why = s;
    ok = false;
  }
};

inline bool insidePolygon(const terrain::Polygon& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

// Proper crossing of segments p1p2 and q1q2 (orientation tests).
inline bool segmentsCross(terrain::Point p1, terrain::Point p2, terrain::Point q1, terrain::Point q2) {
  auto orient = [](terrain::Point a, terrain::Point b, terrain::Point c) {
    const double v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return (v > 1e-12) - (v < -1e-12);
  };
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2);
  const int o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

inline Verdict validatePlan(const Plan& plan, const terrain::Terrain& t,
                            const dynamics::SlipSpec& spec, double goal_x) {
  Verdict v;
  const dynamics::SlipParams slip(spec);
  const terrain::Segmentation seg = terrain::segment(t);
  const double l0 = slip.l0();
  auto where = [](std::size_t i) { return "step " + std::to_string(i) + ": "; };
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const dynamics::Jump& j = plan.steps[i];
    if (!j.ok()) v.fail(where(i) + "jump not ok");
    if (i > 0) {
      const auto& a = plan.steps[i - 1].next_apex;
      if (a.x != j.apex.x || a.y != j.apex.y || a.vx != j.apex.vx) v.fail(where(i) + "apex discontinuous");
    }
    const double fx = j.touchdown.foothold.x, fy = j.touchdown.foothold.y;
    if (!terrain::isAllowed(seg, fx)) v.fail(where(i) + "foothold not allowed");
    if (std::fabs(fy - t.groundHeight(fx)) > 1e-9) v.fail(where(i) + "foothold not on the ground");
    if (j.actuator_checked && !(slip.actuatorBounds().contains(j.actuator.min) &&
                                slip.actuatorBounds().contains(j.actuator.max)))
      v.fail(where(i) + "actuator out of bounds");
    // Re-simulate, sampling the trajectory.
    struct Sample { dynamics::JumpPhase phase; dynamics::FlightState s; };
    std::vector<Sample> samples;
    dynamics::IntegratorOptions opt;
    opt.abs_tol = opt.rel_tol = 1e-12;
    opt.observer = [&](dynamics::JumpPhase ph, double, const dynamics::FlightState& s) {
      samples.push_back({ph, s});
    };
    const dynamics::ActiveStance st = *j.stance;
    const dynamics::NumericalJump n = dynamics::integrateJump(
        slip, j.apex, j.alpha_td, fy, [st](const dynamics::StanceSample& s) { return st.actuator(s.alpha); },
        {dynamics::StanceEnd::Kind::angle, j.alpha_to}, opt);
    if (n.status != dynamics::IntegrationStatus::ok) {
      v.fail(where(i) + "re-simulation failed: " + n.reason);
      continue;
    }
    auto close = [](double a, double b, double tol) { return std::fabs(a - b) <= tol * std::max(1.0, std::fabs(b)); };
    const double tol = j.t_stance < 1.0 ? 1e-7 : 1e-4;  // long stances: fed-back law drifts
    if (!close(n.foothold.x, fx, tol) || !close(n.next_apex.x, j.next_apex.x, tol) ||
        !close(n.next_apex.y, j.next_apex.y, tol) || !close(n.next_apex.vx, j.next_apex.vx, tol)) {
      std::ostringstream os;
      os << where(i) << "re-simulation disagrees: next apex " << n.next_apex.x << "," << n.next_apex.y
         << " vs " << j.next_apex.x << "," << j.next_apex.y;
      v.fail(os.str());
    }
    // Rules on the sampled trajectory.
    for (const Sample& s : samples) {
      if (!(s.s.vx > 0.0)) v.fail(where(i) + "forward speed not positive");
      if (s.phase != dynamics::JumpPhase::stance && !(s.s.y > t.groundHeight(s.s.x) - 1e-9))
        v.fail(where(i) + "body below ground in flight");
      for (const auto& poly : t.obstacles())
        if (insidePolygon(poly, s.s.x, s.s.y)) v.fail(where(i) + "body inside an obstacle");
      if (s.phase == dynamics::JumpPhase::stance) {
        // The leg from the foot to the body crosses no ground segment or obstacle edge.
        const terrain::Point foot{fx, fy}, body{s.s.x, s.s.y};
        if (!(body.y > t.groundHeight(body.x))) v.fail(where(i) + "body below ground in stance");
        const auto& P = t.profile();
        for (std::size_t k = 0; k + 1 < P.size(); ++k) {
          if (std::max(P[k].x, P[k + 1].x) < std::min(foot.x, body.x) - 1e-9 ||
              std::min(P[k].x, P[k + 1].x) > std::max(foot.x, body.x) + 1e-9)
            continue;
          if (segmentsCross(foot, body, P[k], P[k + 1])) v.fail(where(i) + "stance leg crosses the ground");
        }
        for (const auto& poly : t.obstacles())
          for (std::size_t k = 0; k < poly.size(); ++k)
            if (segmentsCross(foot, body, poly[k], poly[(k + 1) % poly.size()]))
              v.fail(where(i) + "stance leg crosses an obstacle");
      }
    }
    if (!(j.next_apex.y - t.groundHeight(j.next_apex.x) > l0)) v.fail(where(i) + "apex not l0 above ground");
  }
  if (plan.status == PlanStatus::reached &&
      (plan.steps.empty() || plan.steps.back().touchdown.foothold.x < goal_x - 1e-9))
    v.fail("reached, but the last foothold is before the goal");
  if (plan.status == PlanStatus::infeasible && !plan.steps.empty()) v.fail("infeasible with steps");
  if (plan.message.empty()) v.fail("no message");
  return v;
}

}  // namespace slipstep::planner::test
