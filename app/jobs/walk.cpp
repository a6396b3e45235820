#include "jobs/jobs.hpp"

#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>
#include <slipstep/bipedal_slip/vlo_map.hpp>
#include <slipstep/execution/robots/garofalo5_walk.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace slipstep::app::jobs {

namespace {
// The SLIP's walking fixed point is searched from here, in units of l0 (Table I's gait has its
// VLO at 0.979 l0 with a level velocity).
constexpr double kFixedPointGuessHeight = 0.98;
}  // namespace

io::WalkRun walk(const io::WalkRequest& req, const JobControl& control) {
  io::WalkRun run;
  run.request = req;
  auto stage = [&](std::size_t done, std::string_view what) {
    if (control.progress) control.progress(done, 0, what);
  };
  run.slip_fixed_point = bipedal_slip::findVloFixedPoint(req.slip, {kFixedPointGuessHeight * req.slip.l0, 0.0});
  const execution::garofalo5::WalkOptions& o = req.options;
  run.start = std::isfinite(o.initial_height) ? bipedal_slip::VloPoint{o.initial_height, o.initial_velocity_angle}
                                              : run.slip_fixed_point.point;
  double duration = o.t_max;
  if (!req.template_only) {
    const multibody::Robot& lm = *req.robot;
    run.model_name = lm.name;
    execution::garofalo5::WalkOptions ro = o;
    ro.initial_height = run.start.height;
    ro.initial_velocity_angle = run.start.velocity_angle;
    ro.stop = control.stop;
    if (control.progress)
      ro.progress = [&control](int done, int total) {
        control.progress(static_cast<std::size_t>(done), static_cast<std::size_t>(total), "robot steps walked");
      };
    try {
      run.robot = execution::garofalo5::simulateWalk(lm.model, req.slip, ro);
    } catch (const std::invalid_argument& e) {
      throw common::FieldError("model", e.what());
    }
    duration = std::max(run.robot->t_final, o.record_dt);
    if (control.stop.cancelled()) return run;
  }
  stage(0, "the SLIP reference");
  bipedal_slip::SlipSimOptions so;
  so.k_E = o.k_E;
  so.energy_desired = o.energy_desired;
  so.touchdown_loss = req.touchdown_loss;
  so.t_max = duration;
  so.record_dt = o.record_dt;
  if (req.template_only) so.stop_after_vlo = o.steps;
  so.stop = control.stop;
  run.slip = bipedal_slip::simulateBipedalSlip(req.slip, bipedal_slip::vloHybridState(req.slip, run.start, o.energy_desired), so);
  if (req.basin && run.slip_fixed_point.converged && !control.stop.cancelled()) {
    stage(0, "the basin of the fixed point");
    bipedal_slip::VloBasinOptions bo = req.basin_options;
    bo.threads = static_cast<int>(control.threads > 0 ? control.threads : std::max(1u, std::thread::hardware_concurrency()));
    bo.stop = control.stop;
    run.basin = bipedal_slip::vloBasin(req.slip, run.slip_fixed_point.point, *req.basin, bo);
  }
  return run;
}

}  // namespace slipstep::app::jobs
