// Links slipstep::planner from the install tree: one symmetric jump (dynamics) and the
// segmentation of a small terrain (terrain, with CGAL inside).
#include <cmath>
#include <cstdio>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/segmentation.hpp>

int main() {
  using namespace slipstep;
  const dynamics::Jump j =
      dynamics::symmetricJump(dynamics::SlipParams{}, dynamics::ApexState{0.0, 1.3, 2.0}, 1.3, 0.0);
  if (!j.ok() || std::fabs(j.next_apex.y - 1.3) > 1e-12) {
    std::printf("consumer: unexpected jump: %s\n", j.reason.c_str());
    return 1;
  }
  terrain::TerrainSpec spec;
  spec.profile = {{0, 0}, {1, 0}, {1, 0.1}, {2, 0.1}};
  spec.rules.edge_margin = 0.1;
  spec.obstacles = {{{1.5, 0.05}, {1.7, 0.05}, {1.6, 0.3}}};
  const terrain::Segmentation seg = terrain::segment(terrain::Terrain(spec));
  if (seg.allowed.size() != 3) {
    std::printf("consumer: unexpected segmentation (%zu allowed)\n", seg.allowed.size());
    return 1;
  }
  planner::PlanRequest req;
  req.terrain.profile = {{0, 0}, {12, 0}};
  req.start = {0.5, 1.4, 3.0};
  req.goal_x = 10.0;
  const planner::Plan p = planner::plan(req);
  if (p.status != planner::PlanStatus::reached) {
    std::printf("consumer: plan not reached: %s\n", p.message.c_str());
    return 1;
  }
  std::printf("consumer: next apex x = %.6f m, %zu allowed stretches, plan of %zu steps\n",
              j.next_apex.x, seg.allowed.size(), p.steps.size());
  return 0;
}
