#include "jobs/jobs.hpp"

#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/clearance.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace slipstep::app::jobs {

std::vector<io::SweepRun> sweep(const io::SweepRequest& req, unsigned jobs,
                           const std::function<void(std::size_t, std::size_t)>& progress,
                           int progress_interval_ms) {
  struct Cell {
    double sigma;
    std::uint64_t seed;
    double target;
  };
  std::vector<Cell> cells;
  cells.reserve(req.cells());
  for (double sigma : req.sigmas)
    for (std::uint64_t seed : req.seeds)
      for (double target : req.targets) cells.push_back({sigma, seed, target});
  const std::size_t n = cells.size();
  std::vector<io::SweepRun> out(n);
  if (jobs == 0) jobs = std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(n, 1)));
  const dynamics::SlipParams params(req.base.slip);

  // Work units: whole terrains (all targets of one (seed, sigma): the terrain and its index
  // are built once) when there are enough of them to keep every thread busy, else cells.
  const std::size_t per_terrain = req.targets.size();
  const bool by_terrain = n / per_terrain >= 2 * static_cast<std::size_t>(jobs);
  const std::size_t unit = by_terrain ? per_terrain : 1;
  const std::size_t units = n / unit;
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> abort{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::exception_ptr error;

  auto worker = [&]() {
    // This thread's terrain and its index, rebuilt when the cell's (seed, sigma) changes.
    std::optional<std::pair<std::uint64_t, double>> key;
    std::unique_ptr<terrain::Terrain> terrain;
    std::unique_ptr<terrain::Clearance> ground;
    auto runCell = [&](std::size_t i) {
      const Cell& c = cells[i];
      if (!key || key->first != c.seed || key->second != c.sigma) {
        ground.reset();  // it refers to the terrain
        io::GeneratorRequest g = req.generator;
        g.params.seed = c.seed;
        g.params.sigma = c.sigma;
        terrain = std::make_unique<terrain::Terrain>(io::generatedTerrain(g));
        ground = std::make_unique<terrain::Clearance>(*terrain);
        key.emplace(c.seed, c.sigma);
      }
      regulation::ExperimentSpec spec = req.base.spec;
      spec.target = c.target;
      const regulation::ExperimentResult r = regulation::runExperiment(params, *ground, spec);
      io::SweepRun& o = out[i];
      o.target = c.target;
      o.sigma = c.sigma;
      o.seed = c.seed;
      o.status = r.status;
      o.failure = r.failure;
      o.message = r.message;
      o.steps_run = static_cast<int>(r.steps.size());
      o.steps_to_target = r.steps_to_target;
      o.held = r.held;
      o.worst_error_after_reach = r.worst_error_after_reach;
    };
    for (std::size_t u = next.fetch_add(1); u < units && !abort.load(); u = next.fetch_add(1)) {
      for (std::size_t i = u * unit; i < (u + 1) * unit && !abort.load(); ++i) {
        try {
          runCell(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = std::current_exception();
          abort.store(true);
        }
        // Only the last cell wakes the caller early; otherwise it polls at its interval.
        if (done.fetch_add(1) + 1 == n) {
          { std::lock_guard<std::mutex> lock(mutex); }  // no lost wake-up between check and wait
          cv.notify_one();
        }
      }
    }
    if (abort.load()) {
      { std::lock_guard<std::mutex> lock(mutex); }
      cv.notify_one();
    }
  };

  std::vector<std::thread> pool;
  pool.reserve(jobs);
  for (unsigned k = 0; k < jobs; ++k) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    const auto interval = std::chrono::milliseconds(std::max(1, progress_interval_ms));
    while (done.load() < n && !abort.load()) {
      cv.wait_for(lock, interval, [&] { return done.load() >= n || abort.load(); });
      if (progress && done.load() < n && !abort.load()) {
        lock.unlock();
        progress(done.load(), n);
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(n, n);
  return out;
}

}  // namespace slipstep::app::jobs
