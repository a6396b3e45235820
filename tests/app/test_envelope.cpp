// Planning envelopes measured in the plant (io/envelope_codec.hpp, app/jobs/envelope.cpp): the
// sweep reader's errors, the box search against a brute-force one, the cells' plans against
// the closed form, the stored envelopes against their sweeps and the plant, and plans for a
// model kept inside its envelope.
#include "jobs/jobs.hpp"

#include <unistd.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/io/envelope_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

namespace {

using namespace slipstep;
using io::Json;

const std::string kData = SLIPSTEP_DATA_DIR;
constexpr double kDeg = std::numbers::pi / 180.0;

Json readJsonFile(const std::string& f) { return io::readRequestFile(f); }

Json baseSweep() {
  return {{"format", "slipstep.envelope_sweep/1"},
          {"name", "t"},
          {"model", kData + "/models/tamaddoni3.json"},
          {"engine", "internal"},
          {"grid",
           {{"alpha_td", Json::array({82 * kDeg, 84 * kDeg})},
            {"apex_height", Json::array({0.18})},
            {"speed", Json::array({0.3})},
            {"step_height", Json::array({0.0, 0.003})},
            {"l_to", Json::array({1.0})}}}};
}

// The error the reader gives for a sweep edited by `edit`: "path: rule".
template <class Edit>
std::string errorOf(Edit edit) {
  Json j = baseSweep();
  edit(j);
  try {
    (void)io::readEnvelopeSweep(j, "");
  } catch (const common::FieldError& e) {
    return e.path() + ": " + e.rule();
  }
  return "(no error)";
}

TEST(EnvelopeSweepReader, RefusesBadFieldsNamingTheFieldAndTheRule) {
  EXPECT_EQ(errorOf([](Json&) {}), "(no error)");
  EXPECT_NE(errorOf([](Json& j) { j["nmae"] = "x"; }).find("nmae: unknown field"), std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["alpha_td"] = Json::array({84 * kDeg, 82 * kDeg}); })
                .find("grid.alpha_td[1]: must be above the value before it"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["alpha_td"] = Json::array({1.6}); }).find("grid.alpha_td[0]: must be in (0, pi/2)"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["apex_height"] = Json::array({0.1}); })
                .find("grid.apex_height[0]: must be above the model's leg length"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["speed"] = {{"from", 0.2}, {"to", 0.4}, {"count", 0}}; }).find("grid.speed.count"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["speed"] = {{"from", 0.4}, {"to", 0.2}, {"count", 3}}; })
                .find("grid.speed.to: must be above `from`"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"]["l_to"] = Json::array({1.6}); }).find("grid.l_to[0]: must be in [0.5, 1.5]"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["engine"] = "bullet"; }).find("engine: must be mujoco or internal"), std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["accept"] = 0.0; }).find("accept: must be in (0, 1]"), std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["lead_in"] = 21; }).find("lead_in: must be an integer in [0, 20]"), std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["model"] = "/nonexistent.json"; }).find("model: /nonexistent.json"), std::string::npos);
  EXPECT_NE(errorOf([](Json& j) { j["grid"].erase("speed"); }).find("grid.speed: is required"), std::string::npos);
  // Work is bounded before any cell runs: cells, and boxes for the search.
  EXPECT_NE(errorOf([](Json& j) {
              j["grid"]["alpha_td"] = {{"from", 1.0}, {"to", 1.5}, {"count", 100}};
              j["grid"]["speed"] = {{"from", 0.2}, {"to", 0.4}, {"count", 100}};
              j["grid"]["apex_height"] = {{"from", 0.17}, {"to", 0.2}, {"count", 3}};
            }).find("grid: holds 60000 cells, more than 20000"),
            std::string::npos);
  EXPECT_NE(errorOf([](Json& j) {
              j["grid"]["alpha_td"] = {{"from", 1.0}, {"to", 1.5}, {"count", 100}};
              j["grid"]["speed"] = {{"from", 0.2}, {"to", 0.4}, {"count", 100}};
            }).find("boxes"),
            std::string::npos);
}

// A sweep over the 3-link's model with the given axes (no file; engine internal).
io::EnvelopeSweep sweepWith(std::vector<double> alpha, std::vector<double> apex, std::vector<double> speed,
                            std::vector<double> step, std::vector<double> l_to, double accept) {
  Json j = baseSweep();
  j["grid"] = {{"alpha_td", alpha}, {"apex_height", apex}, {"speed", speed}, {"step_height", step}, {"l_to", l_to}};
  j["accept"] = accept;
  return io::readEnvelopeSweep(j, "");
}

std::vector<io::EnvelopeCellResult> withOutcomes(const io::EnvelopeSweep& s, const std::function<std::string(const io::EnvelopeCell&)>& f) {
  std::vector<io::EnvelopeCellResult> out;
  for (const io::EnvelopeCell& c : io::envelopeCells(s)) {
    io::EnvelopeCellResult r;
    r.cell = c;
    r.outcome = f(c);
    r.step_length = c.alpha_td;  // any number, to see which cells the range is taken over
    out.push_back(r);
  }
  return out;
}

TEST(EnvelopeBounds, LargestBoxInWhichEveryGridValueTracks) {
  const std::vector<double> a{80 * kDeg, 82 * kDeg, 84 * kDeg, 86 * kDeg, 88 * kDeg};
  const io::EnvelopeSweep s = sweepWith(a, {0.18, 0.19}, {0.3}, {0.0}, {1.0}, 0.9);
  // The 80 deg column fails, and 88 deg at the higher apex.
  const auto pattern = [&](const io::EnvelopeCell& c) {
    if (c.alpha_td == a[0]) return std::string("controller");
    if (c.alpha_td == a[4] && c.apex_height == 0.19) return std::string("foothold_error");
    return std::string("success");
  };
  const io::EnvelopeBounds b = io::envelopeBounds(s, withOutcomes(s, pattern));
  ASSERT_TRUE(b.alpha_td);
  // 82-86 deg at both apexes (6 cells) beats 82-88 deg at the lower one (4 cells).
  EXPECT_EQ(*b.alpha_td, std::make_pair(a[1], a[3]));
  EXPECT_EQ(*b.apex_height, std::make_pair(0.18, 0.19));
  const double l0 = s.robot->slip.l0;
  EXPECT_EQ(*b.l_to, std::make_pair(l0, l0));
  EXPECT_EQ(*b.step_length, std::make_pair(a[1], a[3]));  // over the successes inside the box
  // At half, 88 deg's column (1 of 2) and the higher apex's row (3 of 4) are inside: 8 cells.
  const io::EnvelopeSweep half = sweepWith(a, {0.18, 0.19}, {0.3}, {0.0}, {1.0}, 0.5);
  const io::EnvelopeBounds h = io::envelopeBounds(half, withOutcomes(half, pattern));
  EXPECT_EQ(*h.alpha_td, std::make_pair(a[1], a[4]));
  // An infeasible cell is not counted, but a value with no feasible cell is never inside.
  const auto infeasible = [&](const io::EnvelopeCell& c) {
    if (c.alpha_td == a[0]) return std::string("infeasible");
    if (c.alpha_td == a[4] && c.apex_height == 0.19) return std::string("infeasible");
    return std::string("success");
  };
  const io::EnvelopeBounds i = io::envelopeBounds(s, withOutcomes(s, infeasible));
  EXPECT_EQ(*i.alpha_td, std::make_pair(a[1], a[4]));  // 88 deg: 1 of 1 feasible
  EXPECT_EQ(*i.apex_height, std::make_pair(0.18, 0.19));
  // Nothing tracks: empty, and the document's planning is null, which reads as empty.
  const auto none = [](const io::EnvelopeCell&) { return std::string("controller"); };
  const std::vector<io::EnvelopeCellResult> failed = withOutcomes(s, none);
  EXPECT_FALSE(io::envelopeBounds(s, failed).alpha_td);
  const Json doc = io::envelopeToJson(s, "internal", failed);
  EXPECT_TRUE(doc["planning"].is_null());
  const auto f = std::filesystem::temp_directory_path() / ("slipstep_empty_" + std::to_string(::getpid()) + ".envelope.json");
  std::ofstream(f) << doc.dump();
  const multibody::MeasuredEnvelope m =
      io::readEnvelopeFile(f.string(), readJsonFile(kData + "/models/tamaddoni3.json"), s.robot->name, "planning_envelope");
  EXPECT_TRUE(m.empty);
  std::filesystem::remove(f);
}

// The box search against a brute force written independently: every box of the grid by nested
// loops, each checked by counting its cells, on random outcomes over a 4 x 3 x 2 x 3 x 2 grid.
TEST(EnvelopeBounds, AgreesWithABruteForceSearchOnRandomOutcomes) {
  const io::EnvelopeSweep s = sweepWith({80 * kDeg, 82 * kDeg, 84 * kDeg, 86 * kDeg}, {0.17, 0.18, 0.19}, {0.25, 0.3},
                                        {-0.002, 0.0, 0.002}, {0.98, 1.0}, 0.75);
  std::mt19937 rng(7);
  std::vector<std::size_t> volumes;
  for (int trial = 0; trial < 40; ++trial) {
    const double p = 0.2 + 0.02 * trial;  // success probability
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<io::EnvelopeCellResult> cells = withOutcomes(s, [&](const io::EnvelopeCell&) {
      const double x = u(rng);
      return std::string(x < 0.05 ? "infeasible" : x < p ? "success" : "controller");
    });
    const io::EnvelopeBounds b = io::envelopeBounds(s, cells);
    const std::vector<std::size_t> n{4, 3, 2, 3, 2};
    // Grid indices of a cell (the cells are in grid order, the last axis fastest).
    const auto index = [&](std::size_t c) {
      std::vector<std::size_t> idx(5);
      for (std::size_t k = 5; k-- > 0;) {
        idx[k] = c % n[k];
        c /= n[k];
      }
      return idx;
    };
    std::size_t best = 0, best_width = 0;
    std::vector<std::size_t> lo(5), hi(5), best_lo(5), best_hi(5);
    std::function<void(std::size_t)> search = [&](std::size_t k) {
      if (k == 5) {
        bool ok = true;
        std::size_t volume = 1;
        for (std::size_t a = 0; a < 5; ++a) volume *= hi[a] - lo[a] + 1;
        for (std::size_t a = 0; a < 5 && ok; ++a)
          for (std::size_t v = lo[a]; v <= hi[a] && ok; ++v) {
            int feasible = 0, good = 0;
            for (std::size_t c = 0; c < cells.size(); ++c) {
              const auto idx = index(c);
              bool in = idx[a] == v;
              for (std::size_t e = 0; e < 5 && in; ++e) in = idx[e] >= lo[e] && idx[e] <= hi[e];
              if (!in) continue;
              feasible += cells[c].outcome != "infeasible";
              good += cells[c].outcome == "success";
            }
            ok = feasible > 0 && good >= 0.75 * feasible;
          }
        // The nested loops meet boxes in the tie-break's grid order, so the first of the best
        // size and angle range is the one to keep.
        const std::size_t width = hi[0] - lo[0];
        if (ok && (volume > best || (volume == best && width > best_width))) {
          best = volume;
          best_width = width;
          best_lo = lo;
          best_hi = hi;
        }
        return;
      }
      for (lo[k] = 0; lo[k] < n[k]; ++lo[k])
        for (hi[k] = lo[k]; hi[k] < n[k]; ++hi[k]) search(k + 1);
    };
    search(0);
    volumes.push_back(best);
    if (best == 0) {
      EXPECT_FALSE(b.alpha_td) << "trial " << trial;
      continue;
    }
    ASSERT_TRUE(b.alpha_td) << "trial " << trial;
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(b.box_lo[k], best_lo[k]) << "trial " << trial << " axis " << k;
      EXPECT_EQ(b.box_hi[k], best_hi[k]) << "trial " << trial << " axis " << k;
    }
    const std::vector<double> alpha{80 * kDeg, 82 * kDeg, 84 * kDeg, 86 * kDeg};
    EXPECT_EQ(*b.alpha_td, std::make_pair(alpha[best_lo[0]], alpha[best_hi[0]])) << "trial " << trial;
  }
  // The trials span empty, small and large boxes (of the grid's 144 cells).
  std::sort(volumes.begin(), volumes.end());
  std::printf("  largest boxes over the trials: %zu to %zu cells (median %zu)\n", volumes.front(), volumes.back(),
              volumes[volumes.size() / 2]);
  EXPECT_LT(volumes.front(), 4u);
  EXPECT_GT(volumes.back(), 24u);
}

// Of two boxes of the same size, the one with more touch-down angles: 6 angles at one speed
// against 2 angles at three speeds (both 6 cells).
TEST(EnvelopeBounds, TiesGoToTheWidestRangeOfTouchdownAngles) {
  std::vector<double> a;
  for (int i = 0; i < 6; ++i) a.push_back((80 + i) * kDeg);
  const io::EnvelopeSweep s = sweepWith(a, {0.18}, {0.25, 0.3, 0.35}, {0.0}, {1.0}, 0.9);
  const auto pattern = [&](const io::EnvelopeCell& c) {
    const bool narrow = c.alpha_td <= a[1];  // 80, 81 deg track at every speed
    const bool wide = c.speed == 0.35;       // every angle tracks at 0.35 m/s
    return std::string(narrow || wide ? "success" : "controller");
  };
  const io::EnvelopeBounds b = io::envelopeBounds(s, withOutcomes(s, pattern));
  ASSERT_TRUE(b.alpha_td);
  EXPECT_EQ(*b.alpha_td, std::make_pair(a[0], a[5]));
  EXPECT_EQ(*b.speed, std::make_pair(0.35, 0.35));
  // Cells out of the grid's order, or not all of it, are refused.
  std::vector<io::EnvelopeCellResult> cells = withOutcomes(s, pattern);
  std::swap(cells[0], cells[1]);
  EXPECT_THROW((void)io::envelopeBounds(s, cells), std::invalid_argument);
  cells.pop_back();
  EXPECT_THROW((void)io::envelopeBounds(s, cells), std::invalid_argument);
}

// The cells do not depend on the number of threads (internal plant, four cells).
TEST(EnvelopeSweepRun, CellsDoNotDependOnTheThreads) {
  const io::EnvelopeSweep s = sweepWith({82 * kDeg, 84 * kDeg}, {0.18}, {0.3}, {0.0, 0.002}, {1.0}, 0.9);
  app::jobs::EnvelopeOptions one, two;
  two.jobs = 2;
  const auto a = app::jobs::runEnvelopeSweep(s, one), b = app::jobs::runEnvelopeSweep(s, two);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].cell.index, i);
    EXPECT_EQ(a[i].outcome, b[i].outcome);
    EXPECT_EQ(a[i].foothold_error, b[i].foothold_error);
    EXPECT_EQ(a[i].apex_height_error, b[i].apex_height_error);
  }
  // A stop before the first cell: nothing (an envelope is made of all its cells).
  std::atomic<bool> stop{true};
  app::jobs::EnvelopeOptions stopped;
  stopped.stop = &stop;
  EXPECT_TRUE(app::jobs::runEnvelopeSweep(s, stopped).empty());
}

// A sweep with a cells file goes on where a stopped or killed one left off: the cells there are
// not run again, a torn last line is cut and its cell redone, and the result is the same.
TEST(EnvelopeSweepRun, ResumesFromItsCellsFile) {
  const io::EnvelopeSweep s = sweepWith({82 * kDeg, 84 * kDeg}, {0.18}, {0.3}, {0.0, 0.002}, {1.0}, 0.9);
  const auto file = std::filesystem::temp_directory_path() / ("slipstep_resume_" + std::to_string(::getpid()) + ".cells.jsonl");
  std::filesystem::remove(file);
  app::jobs::EnvelopeOptions o;
  o.cells_file = file.string();
  const auto full = app::jobs::runEnvelopeSweep(s, o);
  ASSERT_EQ(full.size(), 4u);
  const auto lines = [&] {
    std::ifstream in(file);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  std::vector<std::string> l = lines();
  ASSERT_EQ(l.size(), 4u);
  // Keep two whole lines and half of a third, as a kill mid-write would.
  {
    std::ofstream out(file, std::ios::trunc);
    out << l[0] << "\n" << l[1] << "\n" << l[2].substr(0, l[2].size() / 2);
  }
  std::size_t first_done = 0;
  o.progress = [&](std::size_t done, std::size_t) {
    if (first_done == 0) first_done = done;
  };
  o.progress_interval_ms = 1;
  const auto again = app::jobs::runEnvelopeSweep(s, o);
  ASSERT_EQ(again.size(), 4u);
  EXPECT_GE(first_done, 2u);  // the two kept cells count as done from the start
  EXPECT_EQ(lines().size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(again[i].outcome, full[i].outcome);
    EXPECT_EQ(again[i].foothold_error, full[i].foothold_error);
    EXPECT_EQ(again[i].step_length, full[i].step_length);
  }
  // A cells file of another version of the sweep is refused, naming both.
  const io::EnvelopeSweep other = sweepWith({82 * kDeg, 84 * kDeg}, {0.18}, {0.3}, {0.0, 0.002}, {1.0}, 0.8);
  try {
    (void)app::jobs::runEnvelopeSweep(other, o);
    ADD_FAILURE() << "no error";
  } catch (const common::FieldError& e) {
    EXPECT_NE(std::string(e.what()).find("not by this version of"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(EnvelopePlan, ChainsClosedFormJumpsOntoTheRiser) {
  const io::EnvelopeSweep s = sweepWith({84 * kDeg}, {0.18}, {0.3}, {0.004}, {1.02}, 0.9);
  const io::EnvelopeCell cell = io::envelopeCells(s).at(0);
  const app::jobs::EnvelopePlan plan = app::jobs::envelopePlan(s, cell);
  ASSERT_TRUE(plan.infeasible.empty()) << plan.infeasible;
  ASSERT_EQ(plan.steps.size(), 5u);
  const double l0 = s.robot->slip.l0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const dynamics::Jump& j = plan.steps[i];
    EXPECT_NEAR(j.alpha_td, 84 * kDeg, 1e-15);
    EXPECT_NEAR(j.touchdown.foothold.y, i < 2 ? 0.0 : 0.004, 1e-15) << i;
    if (i + 1 < plan.steps.size()) {
      EXPECT_EQ(j.next_apex.x, plan.steps[i + 1].apex.x);
      EXPECT_EQ(j.next_apex.y, plan.steps[i + 1].apex.y);
      EXPECT_EQ(j.next_apex.vx, plan.steps[i + 1].apex.vx);
    }
    // The symmetric jumps keep their apex (on their own ground); the test jump leaves at 1.02 l0.
    if (i != 2) {
      EXPECT_NEAR(j.l_to, l0, 1e-12) << i;
      EXPECT_NEAR(j.next_apex.y, j.apex.y, 1e-9) << i;
    } else {
      EXPECT_NEAR(j.l_to, 1.02 * l0, 1e-12);
    }
  }
  // The same jumps from the closed form directly.
  const dynamics::Jump first = dynamics::symmetricJump(*plan.slip, {0.0, 0.18, 0.3}, 84 * kDeg, 0.0);
  EXPECT_EQ(first.touchdown.foothold.x, plan.steps[0].touchdown.foothold.x);
  // The riser lies midway between the footholds before and on it.
  const auto& p = plan.terrain.profile;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[1].x, p[2].x);
  EXPECT_NEAR(p[1].x, 0.5 * (plan.steps[1].touchdown.foothold.x + plan.steps[2].touchdown.foothold.x), 1e-15);
  EXPECT_EQ(p[2].y, 0.004);
  EXPECT_NEAR(plan.step_length, plan.steps[2].touchdown.foothold.x - plan.steps[1].touchdown.foothold.x, 1e-15);
  // A cell the closed form cannot plan is infeasible, not run.
  const io::EnvelopeSweep low = sweepWith({60 * kDeg}, {0.18}, {0.3}, {0.0}, {1.0}, 0.9);
  EXPECT_FALSE(app::jobs::envelopePlan(low, io::envelopeCells(low).at(0)).infeasible.empty());
  EXPECT_EQ(app::jobs::runEnvelopeCell(low, io::envelopeCells(low).at(0)).outcome, "infeasible");
}

// Each bundled robot's stored envelope: measured by its sweep as it is now (digest), its bounds
// the box its own cells give, and plans for the model keep them.
TEST(EnvelopeFile, StoredEnvelopesAreTheirSweepsAndBoundThePlans) {
  for (const char* name : {"tamaddoni3", "garofalo5", "guo4"}) {
    SCOPED_TRACE(name);
    const std::string dir = kData + "/envelopes/";
    const io::EnvelopeSweep s = io::readEnvelopeSweep(readJsonFile(dir + name + ".sweep.json"), dir);
    const Json env = readJsonFile(dir + name + ".envelope.json");
    ASSERT_EQ(env["digest"], s.digest) << "data/envelopes/" << name
                                       << ".envelope.json is stale: rerun scripts/measure-envelopes.sh";
    EXPECT_EQ(env["engine"]["name"], "mujoco");
    std::vector<io::EnvelopeCellResult> cells;
    const std::vector<io::EnvelopeCell> grid = io::envelopeCells(s);
    ASSERT_EQ(env["cells"].size(), grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const Json& c = env["cells"][i];
      ASSERT_EQ(c["alpha_td"].get<double>(), grid[i].alpha_td);
      ASSERT_EQ(c["step_height"].get<double>(), grid[i].step_height);
      io::EnvelopeCellResult r;
      r.cell = grid[i];
      r.outcome = c["outcome"];
      r.step_length = c["step_length"];
      cells.push_back(r);
    }
    const Json again = io::envelopeToJson(s, env["engine"]["version"], cells);
    EXPECT_EQ(again["planning"], env["planning"]);
    EXPECT_EQ(again["measured"], env["measured"]);
    // The model names this envelope, and planning for it keeps its bounds.
    const multibody::Robot robot = io::loadModelFile(kData + "/models/" + name + ".json");
    ASSERT_TRUE(robot.envelope);
    const execution::PlanningEnvelope pe = execution::planningEnvelope(robot);
    if (env["planning"].is_null()) {
      EXPECT_TRUE(robot.envelope->empty);
      continue;
    }
    EXPECT_FALSE(robot.envelope->empty);
    EXPECT_EQ(pe.spec.alpha_td.min, env["planning"]["alpha_td"][0].get<double>());
    EXPECT_EQ(pe.spec.alpha_td.max, env["planning"]["alpha_td"][1].get<double>());
    EXPECT_EQ(pe.spec.l_to.min, env["planning"]["l_to"][0].get<double>());
    EXPECT_EQ(pe.spec.l_to.max, env["planning"]["l_to"][1].get<double>());
    bool cited = false;
    for (const execution::EnvelopeReason& r : pe.reasons) cited = cited || (r.field == "alpha_td" && r.why.find("measured in MuJoCo") != std::string::npos);
    EXPECT_TRUE(cited);
  }
}

// The stored 3-link envelope reproduces in the plant: cells that tracked with errors under half
// the rule track again, cells that failed by a fault or the controller fail again (MuJoCo, as
// measured; the clear cases only, so that a rounding difference between compilers cannot flip
// them).
TEST(EnvelopeFile, StoredThreeLinkCellsReproduceInThePlant) {
  const std::string dir = kData + "/envelopes/";
  const io::EnvelopeSweep s = io::readEnvelopeSweep(readJsonFile(dir + "tamaddoni3.sweep.json"), dir);
  const Json env = readJsonFile(dir + "tamaddoni3.envelope.json");
  const std::vector<io::EnvelopeCell> grid = io::envelopeCells(s);
  int successes = 0, failures = 0;
  for (std::size_t i = 0; i < grid.size() && (successes < 6 || failures < 4); i += 7) {
    const Json& c = env["cells"][i];
    const std::string outcome = c["outcome"];
    const bool clear_success = outcome == "success" && c["foothold_error"].get<double>() < 0.5 * s.success.foothold &&
                               c["apex_height_error"].get<double>() < 0.5 * s.success.apex_height;
    const bool clear_failure = outcome == "controller" || outcome.rfind("fault:", 0) == 0;
    if (!(clear_success && successes < 6) && !(clear_failure && failures < 4)) continue;
    const io::EnvelopeCellResult r = app::jobs::runEnvelopeCell(s, grid[i]);
    EXPECT_EQ(r.outcome, outcome) << "cell " << i << " (alpha_td " << grid[i].alpha_td / kDeg << " deg, apex "
                                  << grid[i].apex_height << " m, speed " << grid[i].speed << ", step "
                                  << grid[i].step_height << ", l_to " << grid[i].l_to << ")";
    (clear_success ? successes : failures) += 1;
  }
  EXPECT_EQ(successes, 6);
  EXPECT_EQ(failures, 4);
}

TEST(EnvelopeFile, ReaderRefusesAnotherModelsAStaleOrAMalformedEnvelope) {
  const auto f = std::filesystem::temp_directory_path() / ("slipstep_bad_" + std::to_string(::getpid()) + ".envelope.json");
  const Json model = readJsonFile(kData + "/models/tamaddoni3.json");
  const auto errorFor = [&](const Json& doc, const Json& for_model) {
    std::ofstream(f) << doc.dump();
    try {
      (void)io::readEnvelopeFile(f.string(), for_model, "tamaddoni3", "planning_envelope");
    } catch (const common::FieldError& e) {
      EXPECT_EQ(e.path(), "planning_envelope");
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const Json sweep = baseSweep();
  const Json good = {{"format", "slipstep.envelope/1"}, {"model", "tamaddoni3"}, {"how", "by hand"},
                     {"sweep", sweep}, {"digest", io::envelopeDigest(sweep, model)},
                     {"planning", {{"alpha_td", {1.4, 1.5}}, {"l_to", {0.16, 0.17}}}}};
  const auto errorOfDoc = [&](const Json& doc) { return errorFor(doc, model); };
  EXPECT_EQ(errorOfDoc(good), "(no error)");
  // The model edited since the envelope was measured (its MuJoCo contact, say): refused.
  Json edited = model;
  edited["mujoco"] = {{"friction", 0.5}};
  EXPECT_NE(errorFor(good, edited).find("digest: is "), std::string::npos);
  EXPECT_NE(errorFor(good, edited).find("measure again"), std::string::npos);
  // Naming another envelope file is not a change of the robot.
  edited = model;
  edited["planning_envelope"] = "elsewhere.json";
  EXPECT_EQ(errorFor(good, edited), "(no error)");
  Json j = good;
  j["format"] = 3;
  EXPECT_NE(errorOfDoc(j).find("format: unknown format 3; expected \"slipstep.envelope/1\""), std::string::npos);
  j = good;
  j["planing"] = nullptr;
  EXPECT_NE(errorOfDoc(j).find("planing: unknown field; did you mean 'planning'?"), std::string::npos);
  j = good;
  j["planning"]["alpha_td"] = "wide";
  EXPECT_NE(errorOfDoc(j).find(": planning.alpha_td: must be a [min, max] pair"), std::string::npos);
  j = good;
  j["model"] = "guo4";
  EXPECT_NE(errorOfDoc(j).find("model: was measured for 'guo4', not 'tamaddoni3'"), std::string::npos);
  j = good;
  j["format"] = "slipstep.envelope/2";
  EXPECT_NE(errorOfDoc(j).find("format: unknown format"), std::string::npos);
  j = good;
  j["planning"]["alpha_td"] = {1.5, 1.4};
  EXPECT_NE(errorOfDoc(j).find("planning.alpha_td: must be an ordered pair"), std::string::npos);
  j = good;
  j["planning"].erase("l_to");
  EXPECT_NE(errorOfDoc(j).find("planning.l_to: is required"), std::string::npos);
  std::filesystem::remove(f);
  try {
    (void)io::readEnvelopeFile("/nonexistent.envelope.json", model, "tamaddoni3", "planning_envelope");
    ADD_FAILURE() << "no error";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "planning_envelope");
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

}  // namespace
