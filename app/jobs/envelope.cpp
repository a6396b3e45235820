#include "jobs/jobs.hpp"

#include <slipstep/dynamics/apex_map.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace slipstep::app::jobs {

namespace {

// The SLIP the cells are planned with: the model's template with the touch-down angles and
// take-off lengths left open (the sweep measures them; the other bounds stay the executor's).
dynamics::SlipParams sweepSlip(const multibody::Robot& robot) {
  dynamics::SlipSpec spec = execution::planningEnvelope(robot).spec;
  spec.alpha_td = dynamics::Bounds{};
  spec.l_to = dynamics::Bounds{};
  return dynamics::SlipParams(spec);
}

}  // namespace

EnvelopePlan envelopePlan(const io::EnvelopeSweep& s, const io::EnvelopeCell& c) {
  EnvelopePlan out;
  const dynamics::SlipParams p = sweepSlip(*s.robot);
  const double l0 = s.robot->slip.l0;
  dynamics::ApexState apex{0.0, c.apex_height, c.speed};
  const auto add = [&](const dynamics::Jump& j) {
    if (!j.ok()) {
      out.infeasible = "step " + std::to_string(out.steps.size()) + ": " + j.reason;
      return false;
    }
    out.steps.push_back(j);
    apex = j.next_apex;
    return true;
  };
  for (int i = 0; i < s.lead_in; ++i)
    if (!add(dynamics::symmetricJump(p, apex, c.alpha_td, 0.0))) return out;
  const double dh = c.step_height;
  const bool test_ok = c.l_to == 1.0 ? add(dynamics::symmetricJump(p, apex, c.alpha_td, dh))
                                     : add(dynamics::jumpWithLegLengthTo(p, apex, c.alpha_td, dh, c.l_to * l0));
  if (!test_ok) return out;
  for (int i = 0; i < s.lead_out; ++i)
    if (!add(dynamics::symmetricJump(p, apex, c.alpha_td, dh))) return out;
  // The ground: flat at 0, the riser midway between the foothold before the test jump (or the
  // start apex) and the test jump's, then flat at dh to well past the last foothold.
  const std::size_t test = static_cast<std::size_t>(s.lead_in);
  const double before = test == 0 ? 0.0 : out.steps[test - 1].touchdown.foothold.x;
  const double at = out.steps[test].touchdown.foothold.x;
  out.step_length = at - before;
  const double x0 = -std::max(1.0, 3.0 * l0);
  const double x1 = out.steps.back().touchdown.foothold.x + std::max(1.0, 6.0 * l0);
  out.terrain.name = "envelope cell " + std::to_string(c.index);
  if (dh == 0.0) {
    out.terrain.profile = {{x0, 0.0}, {x1, 0.0}};
  } else {
    const double riser = 0.5 * (before + at);
    out.terrain.profile = {{x0, 0.0}, {riser, 0.0}, {riser, dh}, {x1, dh}};
  }
  out.slip = p;
  return out;
}

io::EnvelopeCellResult runEnvelopeCell(const io::EnvelopeSweep& s, const io::EnvelopeCell& c) {
  io::EnvelopeCellResult r;
  r.cell = c;
  try {
    const EnvelopePlan plan = envelopePlan(s, c);
    if (!plan.infeasible.empty()) {
      r.outcome = "infeasible";
      return r;
    }
    r.step_length = plan.step_length;
    const terrain::Terrain terrain(plan.terrain);
    execution::ExecutorOptions o;
    o.guo.gait_library = s.gaits;
    setForbidden(terrain, o);
    const execution::ExecutionResult ex =
        execution::executePlan(*s.robot, terrain, *plan.slip, plan.steps, o,
                               plantFactory(*engineFromString(s.engine), o.record_dt));
    for (const execution::ExecutedStep& st : ex.steps) {
      r.foothold_error = std::max(r.foothold_error, st.foothold_error_rel);
      if (st.t_takeoff > 0.0) r.apex_height_error = std::max(r.apex_height_error, st.apex_height_error_rel);
    }
    const CampaignVerdict v = judgeExecution(plan.steps.size(), ex, s.success);
    r.outcome = v.success ? "success" : v.reason;
    r.step = v.step;
  } catch (const std::exception& e) {
    r.outcome = "error";
    r.detail = e.what();
  }
  return r;
}

std::vector<io::EnvelopeCellResult> runEnvelopeSweep(const io::EnvelopeSweep& s, const EnvelopeOptions& o) {
  const std::vector<io::EnvelopeCell> cells = io::envelopeCells(s);
  std::vector<io::EnvelopeCellResult> out(cells.size());
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex mutex;
  std::condition_variable cv;
  auto stopped = [&] { return o.stop && o.stop->load(); };
  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < cells.size() && !stopped(); i = next.fetch_add(1)) {
      out[i] = runEnvelopeCell(s, cells[i]);  // never throws: an exception is the cell's outcome
      ++finished;
      cv.notify_one();
    }
  };
  const unsigned jobs = static_cast<unsigned>(std::clamp<std::size_t>(o.jobs == 0 ? 1 : o.jobs, 1, cells.size()));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs; ++t) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (finished.load() < cells.size() && !stopped()) {
      cv.wait_for(lock, std::chrono::milliseconds(std::max(1, o.progress_interval_ms)));
      if (o.progress) {
        lock.unlock();
        o.progress(finished.load(), cells.size());
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) t.join();
  if (o.progress) o.progress(finished.load(), cells.size());
  if (finished.load() < cells.size()) out.resize(0);  // stopped: no partial envelope
  return out;
}

}  // namespace slipstep::app::jobs
