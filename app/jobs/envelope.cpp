#include "jobs/jobs.hpp"

#include <slipstep/common/field_error.hpp>
#include <slipstep/dynamics/apex_map.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <exception>
#include <mutex>
#include <stdexcept>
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
  // The ground: flat at 0, the riser between the foothold before the test jump (or the start
  // apex) and the test jump's, then flat at dh to well past the last foothold.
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
    // A flat foot's sole (contact 0) keeps to its own ground at both footholds: the riser
    // midway between the toe before it and the heel on it (as the planner keeps soles,
    // PlannerOptions::sole_back/front), when they leave room; a point foot: midway.
    double lo = before, hi = at;
    const multibody::Model& m = s.robot->model;
    if (m.numContacts() > 0 && m.contact(0).type == multibody::ContactType::flat_foot &&
        before + m.contact(0).front < at - m.contact(0).back) {
      lo = before + m.contact(0).front;
      hi = at - m.contact(0).back;
    }
    const double riser = 0.5 * (lo + hi);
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

namespace {

// The cells a previous run left in `file` (none when it does not exist); a torn last line (a run
// killed while writing) is cut from the file.
std::vector<std::optional<io::EnvelopeCellResult>> readCellsFile(const io::EnvelopeSweep& s, const std::string& file,
                                                                 std::size_t n) {
  std::vector<std::optional<io::EnvelopeCellResult>> done(n);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return done;
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::size_t end = text.rfind('\n');
  const std::size_t keep = end == std::string::npos ? 0 : end + 1;
  if (keep < text.size()) {
    std::filesystem::resize_file(file, keep);
    text.resize(keep);
  }
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::string where = "--output: " + file + " line " + std::to_string(line_no);
    const io::Json j = io::Json::parse(line, nullptr, false);
    if (j.is_discarded()) throw common::FieldError(where, "is not JSON");
    io::EnvelopeCellResult r = io::envelopeCellFromLine(s, j, where);
    const std::size_t i = r.cell.index;
    done[i] = std::move(r);
  }
  return done;
}

}  // namespace

std::vector<io::EnvelopeCellResult> runEnvelopeSweep(const io::EnvelopeSweep& s, const EnvelopeOptions& o) {
  const std::vector<io::EnvelopeCell> cells = io::envelopeCells(s);
  std::vector<std::optional<io::EnvelopeCellResult>> done =
      o.cells_file.empty() ? std::vector<std::optional<io::EnvelopeCellResult>>(cells.size())
                           : readCellsFile(s, o.cells_file, cells.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (!done[i]) todo.push_back(i);
  const std::size_t skipped = cells.size() - todo.size();
  std::FILE* f = nullptr;
  if (!o.cells_file.empty() && !todo.empty()) {
    f = std::fopen(o.cells_file.c_str(), "ab");
    if (!f) throw common::FieldError("--output", o.cells_file + ": cannot open the cells file for appending");
  }
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex mutex;
  std::condition_variable cv;
  std::string write_error;
  auto stopped = [&] { return o.stop && o.stop->load(); };
  auto worker = [&] {
    for (std::size_t k = next.fetch_add(1); k < todo.size() && !stopped(); k = next.fetch_add(1)) {
      const std::size_t i = todo[k];
      io::EnvelopeCellResult r = runEnvelopeCell(s, cells[i]);  // never throws: an exception is the outcome
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (f) {
          // One whole line per write, flushed: a kill loses at most the cells in progress.
          const std::string text = io::envelopeCellLine(s, r).dump() + "\n";
          if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0)
            write_error = o.cells_file + ": cannot append a cell line";
        }
        done[i] = std::move(r);
      }
      ++finished;
      cv.notify_one();
    }
  };
  const unsigned jobs = static_cast<unsigned>(std::clamp<std::size_t>(o.jobs == 0 ? 1 : o.jobs, 1, std::max<std::size_t>(1, todo.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs && !todo.empty(); ++t) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (finished.load() < todo.size() && !stopped()) {
      cv.wait_for(lock, std::chrono::milliseconds(std::max(1, o.progress_interval_ms)));
      if (o.progress) {
        lock.unlock();
        o.progress(skipped + finished.load(), cells.size());
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) t.join();
  if (f) std::fclose(f);
  if (!write_error.empty()) throw std::runtime_error(write_error);
  if (o.progress) o.progress(skipped + finished.load(), cells.size());
  std::vector<io::EnvelopeCellResult> out;
  if (skipped + finished.load() < cells.size()) return out;  // stopped: no partial envelope
  out.reserve(cells.size());
  for (auto& r : done) out.push_back(std::move(*r));
  return out;
}

}  // namespace slipstep::app::jobs
