// The experiment request and sweep readers, the result and summary writers, and the sweep's
// thread pool (issue 6 items 4-5). Expected values come from the request text, from the
// library called directly (runExperiment, the generators), or from the documents' own
// invariants -- never from a stored copy of this code's output.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "jobs/jobs.hpp"
#include <slipstep/terrain/generators.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/render/experiment_svg.hpp>
#include <slipstep/io/generator_params.hpp>

namespace slipstep::io {
namespace {

using slipstep::regulation::RegulationTarget;
const std::string kData = SLIPSTEP_DATA_DIR;
const double kTd = 80.0 * std::numbers::pi / 180.0;

Json readFile(const std::string& f) { return readRequestFile(kData + "/experiments/" + f); }

// A valid minimal request on a flat inline terrain.
Json minimal() {
  return Json::parse(R"({
    "slip": {"k_over_m": 100, "l_k0": 0.5, "l_act0": 0.5, "l_to": {"min": 0.8, "max": 1.2},
             "actuator": null, "alpha_td": null, "t_stance": null},
    "terrain": {"format": "slipstep.terrain/1", "profile": [[-1, 0], [100, 0]]},
    "start": {"apex": {"x": 0, "y": 1.3, "vx": 2.0}},
    "alpha_td": 1.3962634015954636, "target": 2.5, "steps": 4})");
}

// The path a common::FieldError names, or "" if `f` throws nothing / something else.
template <class F>
std::string errorPath(F f, std::string* rule = nullptr) {
  try {
    f();
  } catch (const common::FieldError& e) {
    if (rule) *rule = e.rule();
    return e.path();
  } catch (const std::exception& e) {
    return std::string("other exception: ") + e.what();
  }
  return "";
}

std::string readPath(Json j, RegulationTarget k = RegulationTarget::speed, std::string* rule = nullptr) {
  return errorPath([&] { (void)readExperimentRequest(j, k, ""); }, rule);
}

// ---- the bundled paper requests ---------------------------------------------------------------

TEST(ExperimentRequest, PaperFilesSayWhatTheIssueSays) {
  struct Case { const char* file; RegulationTarget kind; double y, vx, target; };
  for (const Case& c : {Case{"speed_fig7a.json", RegulationTarget::speed, 1.3, 2.0, 2.5},
                        Case{"speed_fig7b.json", RegulationTarget::speed, 2.5, 2.3, 2.0},
                        Case{"height_fig8a.json", RegulationTarget::height, 2.3, 2.3, 1.5},
                        Case{"height_fig8b.json", RegulationTarget::height, 1.3, 2.0, 1.7}}) {
    SCOPED_TRACE(c.file);
    const ExperimentRequest r = readExperimentRequest(readFile(c.file), c.kind, kData + "/experiments");
    EXPECT_EQ(r.kind, c.kind);
    EXPECT_EQ(r.spec.kind, c.kind);
    EXPECT_EQ(r.spec.start.x, 0.0);
    EXPECT_EQ(r.spec.start.y, c.y);
    EXPECT_EQ(r.spec.start.vx, c.vx);
    EXPECT_EQ(r.spec.target, c.target);
    EXPECT_NEAR(r.spec.alpha_td, kTd, 1e-15);
    EXPECT_FALSE(r.spec.check_leg_clearance);  // the paper's point foot
    EXPECT_EQ(r.slip.k_over_m, 100.0);
    EXPECT_EQ(r.slip.l_k0, 0.5);
    EXPECT_EQ(r.slip.l_act0, 0.5);
    EXPECT_EQ(r.slip.l_to.max, 1.2);  // 20% of l0 (eq 11)
    // The terrain is the generator's, built here independently of the codec.
    ASSERT_EQ(r.source.kind, TerrainSource::Kind::generator);
    terrain::GaussianStepsParams gp;
    gp.length = 60;
    gp.step = 0.6;
    gp.sigma = 0.3;
    gp.lead_in = 2.0;
    gp.seed = 14;
    const terrain::TerrainSpec want = terrain::generateGaussianSteps(gp);
    ASSERT_EQ(r.terrain.profile.size(), want.profile.size());
    for (std::size_t i = 0; i < want.profile.size(); ++i) {
      EXPECT_EQ(r.terrain.profile[i].x, want.profile[i].x);
      EXPECT_EQ(r.terrain.profile[i].y, want.profile[i].y);
    }
  }
  // A speed request run as `experiment height` is refused, naming `regulate`.
  EXPECT_EQ(readPath(readFile("speed_fig7a.json"), RegulationTarget::height), "regulate");
}

// ---- strictness -------------------------------------------------------------------------------

TEST(ExperimentRequest, UnknownFieldsAreRefusedWithTheirPath) {
  EXPECT_EQ(readPath(minimal()), "");
  Json j = minimal(); j["speed"] = 2.5;                      EXPECT_EQ(readPath(j), "speed");
  j = minimal(); j["start"]["apex"]["z"] = 1;                EXPECT_EQ(readPath(j), "start.apex.z");
  j = minimal(); j["start"]["d0"] = 1;                       EXPECT_EQ(readPath(j), "start.d0");
  j = minimal(); j["options"] = {{"check_legs", false}};     EXPECT_EQ(readPath(j), "options.check_legs");
  j = minimal(); j["slip"]["k"] = 100;                       EXPECT_EQ(readPath(j), "slip.k");
  j = minimal(); j["slip"]["l_to"]["maximum"] = 1.2;         EXPECT_EQ(readPath(j), "slip.l_to.maximum");
  // Keys starting with '_' are comments, anywhere the reader checks fields.
  j = minimal(); j["_comment"] = "x"; j["start"]["_why"] = 1; EXPECT_EQ(readPath(j), "");
}

TEST(ExperimentRequest, WrongTypesAndValuesNameTheFieldAndTheRule) {
  std::string rule;
  Json j = minimal(); j.erase("target");
  EXPECT_EQ(readPath(j, RegulationTarget::speed, &rule), "target");
  EXPECT_EQ(rule, "is required");
  j = minimal(); j["target"] = "2.5";            EXPECT_EQ(readPath(j, RegulationTarget::speed, &rule), "target");
  EXPECT_EQ(rule, "must be a number");
  j = minimal(); j["target"] = -1;               EXPECT_EQ(readPath(j), "target");
  j = minimal(); j["steps"] = "12";              EXPECT_EQ(readPath(j, RegulationTarget::speed, &rule), "steps");
  EXPECT_EQ(rule, "must be an integer");
  j = minimal(); j["steps"] = 1.5;               EXPECT_EQ(readPath(j), "steps");
  j = minimal(); j["steps"] = 0;                 EXPECT_EQ(readPath(j), "steps");
  j = minimal(); j["alpha_td"] = 80;             EXPECT_EQ(readPath(j), "alpha_td");  // degrees, not radians
  j = minimal(); j.erase("alpha_td");            EXPECT_EQ(readPath(j), "alpha_td");
  j = minimal(); j["start"]["apex"]["vx"] = -1;  EXPECT_EQ(readPath(j), "start.apex.vx");
  j = minimal(); j.erase("start");               EXPECT_EQ(readPath(j), "start");
  j = minimal(); j["options"] = {{"check_leg_clearance", 0}};
  EXPECT_EQ(readPath(j, RegulationTarget::speed, &rule), "options.check_leg_clearance");
  EXPECT_EQ(rule, "must be true or false");
  j = minimal(); j["options"] = {{"stance_samples", 1}};  EXPECT_EQ(readPath(j), "options.stance_samples");
  j = minimal(); j["options"] = {{"tolerance", 0}};       EXPECT_EQ(readPath(j), "options.tolerance");
  j = minimal(); j["slip"]["k_over_m"] = -5;              EXPECT_EQ(readPath(j), "slip.k_over_m");
  j = minimal(); j["slip"]["alpha_td"] = {{"min", 0.9}, {"max", 1.2}};
  EXPECT_EQ(readPath(j), "alpha_td");  // 80 deg lies outside the slip's touch-down bounds
  j = minimal(); j["format"] = "slipstep.plan/1";         EXPECT_EQ(readPath(j), "format");
  j = minimal(); j["regulate"] = "height";                EXPECT_EQ(readPath(j), "regulate");
  j = minimal(); j["regulate"] = "altitude";              EXPECT_EQ(readPath(j), "regulate");
}

TEST(ExperimentRequest, ExactlyOneTerrainSource) {
  Json j = minimal(); j.erase("terrain");
  EXPECT_EQ(readPath(j), "terrain");
  j = minimal(); j["generator"] = {{"kind", "stairs"}};
  EXPECT_EQ(readPath(j), "terrain");
  // An inline terrain's own errors are the terrain loader's, with the terrain's path.
  j = minimal(); j["terrain"]["profile"] = {{0, 0}, {1, 0}, {0.5, 0}};
  try {
    (void)readExperimentRequest(j, RegulationTarget::speed, "");
    ADD_FAILURE() << "accepted a decreasing profile";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path().rfind("terrain.profile", 0), 0u) << e.what();
  }
}

TEST(ExperimentRequest, TerrainFileResolvesAgainstTheRequestFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "slipstep_test_experiment_codec";
  std::filesystem::create_directories(dir);
  terrain::TerrainSpec flat;
  flat.name = "flat for the test";
  flat.profile = {{-1, 0.25}, {50, 0.25}};
  std::ofstream(dir / "flat.json") << slipstep::io::toText(flat);
  Json j = minimal();
  j.erase("terrain");
  j["terrain_file"] = "flat.json";
  const ExperimentRequest r = readExperimentRequest(j, RegulationTarget::speed, dir.string());
  EXPECT_EQ(r.source.kind, TerrainSource::Kind::file);
  EXPECT_EQ(r.terrain.name, "flat for the test");
  EXPECT_EQ(r.terrain.profile.front().y, 0.25);
  j["terrain_file"] = "missing.json";
  std::string rule;
  EXPECT_EQ(errorPath([&] { (void)readExperimentRequest(j, RegulationTarget::speed, dir.string()); }, &rule),
            "terrain_file");
  EXPECT_NE(rule.find("missing.json"), std::string::npos) << rule;
  std::filesystem::remove_all(dir);
}

// ---- generator objects --------------------------------------------------------------------------

TEST(Generator, BadGeneratorsNameTheParameter) {
  auto path = [](Json g, std::string* rule = nullptr) {
    Json j = minimal();
    j.erase("terrain");
    j["generator"] = std::move(g);
    return readPath(j, RegulationTarget::speed, rule);
  };
  std::string rule;
  EXPECT_EQ(path({{"kind", "volcano"}}, &rule), "generator.kind");
  EXPECT_NE(rule.find("gaussian-steps"), std::string::npos) << rule;
  EXPECT_EQ(path({{"seed", 3}}), "generator.kind");
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"step", 0}}, &rule), "generator.step");
  EXPECT_NE(rule.find("> 0"), std::string::npos) << rule;
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"sigma", "big"}}), "generator.sigma");
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"rise", 0.2}}, &rule), "generator.rise");  // a stairs field
  EXPECT_NE(rule.find("stairs"), std::string::npos) << rule;
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"roughness", 0.2}}), "generator.roughness");
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"seed", -1}}), "generator.seed");
  EXPECT_EQ(path({{"kind", "gaussian-steps"}, {"seed", 1.5}}), "generator.seed");
  EXPECT_EQ(path({{"kind", "gaps"}, {"widths", {0.5, "x"}}}), "generator.widths[1]");
  EXPECT_EQ(path({{"kind", "stairs"}, {"direction", "sideways"}}), "generator.direction");
  EXPECT_EQ(path({{"kind", "stairs"}, {"count", 2.5}}), "generator.count");
  EXPECT_EQ(path(Json::array()), "generator");
}

TEST(Generator, JsonFormRoundTripsAndMatchesGenerateForEveryKind) {
  std::set<std::string_view> keys;
  for (const GeneratorField& f : generatorFields()) EXPECT_TRUE(keys.insert(f.key).second) << f.key;
  for (std::string_view kind : terrain::generatorKinds()) {
    SCOPED_TRACE(std::string(kind));
    GeneratorRequest g;
    g.kind = std::string(kind);
    g.params.seed = 7;
    g.params.lead_in = 1.5;
    const Json j = generatorToJson(g);
    const GeneratorRequest back = readGenerator(j, "generator");
    EXPECT_EQ(generatorToJson(back), j);
    const terrain::TerrainSpec a = generateTerrain(back, "generator");
    const terrain::TerrainSpec b = terrain::generate(kind, g.params);
    ASSERT_EQ(a.profile.size(), b.profile.size());
    for (std::size_t i = 0; i < a.profile.size(); ++i) EXPECT_EQ(a.profile[i].y, b.profile[i].y);
  }
}

// ---- result documents ------------------------------------------------------------------------

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells{""};
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') { cells.back() += '"'; ++i; }
        else if (c == '"') quoted = false;
        else cells.back() += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        cells.emplace_back();
      } else {
        cells.back() += c;
      }
    }
    rows.push_back(cells);
  }
  return rows;
}

TEST(ExperimentResult, DocumentAndCsvDescribeTheRun) {
  for (const char* file : {"speed_fig7a.json", "height_fig8b.json"}) {
    SCOPED_TRACE(file);
    const Json jr = readFile(file);
    const RegulationTarget kind = *slipstep::regulation::regulationTargetFromString(jr.at("regulate").get<std::string>());
    const ExperimentRequest req = readExperimentRequest(jr, kind, kData + "/experiments");
    const dynamics::SlipParams p(req.slip);
    const terrain::Terrain t(req.terrain);
    const slipstep::regulation::ExperimentResult res = slipstep::regulation::runExperiment(p, t, req.spec);
    const Json d = Json::parse(experimentToJson(req, res).dump());  // through text: no NaN/Inf
    EXPECT_EQ(d["format"], kExperimentFormat);
    EXPECT_EQ(d["regulate"], std::string(toString(kind)));
    EXPECT_EQ(d["status"], "completed");
    EXPECT_EQ(d["steps_to_target"], res.steps_to_target);
    EXPECT_EQ(d["terrain"]["generator"]["seed"], 14);
    EXPECT_EQ(d["terrain"]["generator"]["sigma"], 0.3);
    EXPECT_TRUE(d["failed_step"].is_null());
    const Json& steps = d["steps"];
    ASSERT_EQ(steps.size(), 12u);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const Json& s = steps[i];
      EXPECT_EQ(s["index"], i);
      if (i + 1 < steps.size()) EXPECT_EQ(s["next_apex"], steps[i + 1]["apex"]);
      // The achieved value, read off the contract step object itself.
      const double achieved = kind == RegulationTarget::speed
                                  ? s["next_apex"]["vx"].get<double>()
                                  : s["next_apex"]["y"].get<double>() - s["foothold"]["y"].get<double>();
      EXPECT_NEAR(s["achieved"].get<double>(), achieved, 1e-12);
      EXPECT_NEAR(s["error"].get<double>(), achieved - req.spec.target, 1e-12);
      EXPECT_EQ(s["real_ground"], s["foothold"]["y"]);
      EXPECT_NEAR(s["ground_error"].get<double>(),
                  s["real_ground"].get<double>() - s["sensed_ground"].get<double>(), 1e-12);
      if (i > 0) EXPECT_EQ(s["sensed_ground"], steps[i - 1]["foothold"]["y"]);  // blind: last landing
      const Json& rr = s["reachable_range"];
      ASSERT_TRUE(rr.is_object());
      EXPECT_LE(rr["min"].get<double>(), achieved + 1e-12);
      EXPECT_GE(rr["max"].get<double>(), achieved - 1e-12);
      EXPECT_EQ(s["reachable"].get<bool>(),
                req.spec.target >= rr["min"].get<double>() && req.spec.target <= rr["max"].get<double>());
      EXPECT_LE(s["l_to"].get<double>(), 1.2 + 1e-12);
    }
    const auto rows = parseCsv(experimentToCsv(req, res));
    ASSERT_EQ(rows.size(), 13u);
    for (const auto& row : rows) EXPECT_EQ(row.size(), rows.front().size());
    EXPECT_EQ(rows[0][0], "index");
    EXPECT_NEAR(std::stod(rows[1][3]), 2.0, 0.0);  // apex_vx of the start, both files
    // The SVG: one root, two panels, every step's foothold drawn.
    const std::string svg = slipstep::render::experimentSvg(t, req, res);
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    std::size_t feet = 0;
    for (auto at = svg.find("class=\"foothold\""); at != std::string::npos; at = svg.find("class=\"foothold\"", at + 1)) ++feet;
    EXPECT_EQ(feet, 12u);
    EXPECT_NE(svg.find("slipstep-plot-area-terrain"), std::string::npos);
    EXPECT_NE(svg.find("slipstep-plot-area-value"), std::string::npos);
  }
}

TEST(ExperimentResult, AFailedRunReportsItsStepAndExitsAsFailed) {
  Json j = minimal();
  j["terrain"]["profile"] = {{-1, 0}, {3, 0}};  // ends under the second descent
  j["steps"] = 10;
  const ExperimentRequest req = readExperimentRequest(j, RegulationTarget::speed, "");
  const slipstep::regulation::ExperimentResult res =
      slipstep::regulation::runExperiment(dynamics::SlipParams(req.slip), terrain::Terrain(req.terrain), req.spec);
  ASSERT_EQ(res.status, slipstep::regulation::ExperimentStatus::failed);
  EXPECT_FALSE(experimentSucceeded(res));
  const Json d = Json::parse(experimentToJson(req, res).dump());
  EXPECT_EQ(d["status"], "failed");
  EXPECT_EQ(d["failure"], "no_contact");
  EXPECT_FALSE(d["message"].get<std::string>().empty());
  ASSERT_TRUE(d["failed_step"].is_object());
  EXPECT_EQ(d["failed_step"]["index"], res.steps.size());
  EXPECT_TRUE(d["failed_step"]["predicted_foothold_x"].is_number() || d["failed_step"]["predicted_foothold_x"].is_null());
  EXPECT_EQ(parseCsv(experimentToCsv(req, res)).size(), res.steps.size() + 1);
  const std::string svg = slipstep::render::experimentSvg(terrain::Terrain(req.terrain), req, res);
  EXPECT_NE(svg.find("failed-apex"), std::string::npos);
}

// ---- sweeps -----------------------------------------------------------------------------------

Json sweepJson() {
  Json j = readFile("sweep.json");
  j["targets"] = {2.5, 3.0};
  j["seeds"] = {1, 2, 3};
  j["sigmas"] = {0.1, 0.3};
  j["steps"] = 6;
  return j;
}

std::string sweepPath(Json j, std::string* rule = nullptr) {
  return errorPath([&] { (void)readSweepRequest(j, ""); }, rule);
}

TEST(Sweep, RequestIsCheckedLikeAnExperiment) {
  EXPECT_EQ(sweepPath(readFile("sweep.json")), "");
  Json j = sweepJson(); j.erase("regulate");             EXPECT_EQ(sweepPath(j), "regulate");
  j = sweepJson(); j["target"] = 2.5;                    EXPECT_EQ(sweepPath(j), "target");  // unknown: it is `targets`
  j = sweepJson(); j.erase("targets");                   EXPECT_EQ(sweepPath(j), "targets");
  j = sweepJson(); j["targets"] = Json::array();         EXPECT_EQ(sweepPath(j), "targets");
  j = sweepJson(); j["targets"] = {2.5, "3"};            EXPECT_EQ(sweepPath(j), "targets[1]");
  j = sweepJson(); j["targets"] = {2.5, 2.5};            EXPECT_EQ(sweepPath(j), "targets[1]");
  j = sweepJson(); j["seeds"] = {1, -2};                 EXPECT_EQ(sweepPath(j), "seeds[1]");
  j = sweepJson(); j["sigmas"] = {0.1, -0.3};            EXPECT_EQ(sweepPath(j), "sigmas[1]");
  j = sweepJson(); j["generator"]["seed"] = 4;           EXPECT_EQ(sweepPath(j), "generator.seed");
  j = sweepJson(); j["generator"] = {{"kind", "stairs"}}; EXPECT_EQ(sweepPath(j), "sigmas");
  j = sweepJson(); j["generator"]["step"] = -1;          EXPECT_EQ(sweepPath(j), "generator.step");
  j = sweepJson(); j.erase("generator");                 EXPECT_EQ(sweepPath(j), "generator");
  j = sweepJson(); j["terrain_file"] = "x.json";         EXPECT_EQ(sweepPath(j), "terrain_file");
  j = sweepJson(); j["options"]["check_leg_clearance"] = "no";
  EXPECT_EQ(sweepPath(j), "options.check_leg_clearance");
  // Without seeds and sigmas, the generator's own seed and sigma make a one-terrain sweep.
  j = sweepJson(); j.erase("seeds"); j.erase("sigmas");
  j["generator"]["seed"] = 14; j["generator"]["sigma"] = 0.3;
  const SweepRequest one = readSweepRequest(j, "");
  EXPECT_EQ(one.seeds, std::vector<std::uint64_t>{14});
  EXPECT_EQ(one.sigmas, std::vector<double>{0.3});
}

TEST(Sweep, ResultDoesNotDependOnThreadsAndEachCellIsOneExperiment) {
  const SweepRequest req = readSweepRequest(sweepJson(), "");
  ASSERT_EQ(req.cells(), 12u);
  std::size_t calls = 0, last_done = 0;
  const auto runs1 = slipstep::app::jobs::sweep(req, 1, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, 12u);
    EXPECT_GE(done, last_done);
    last_done = done;
  });
  EXPECT_GE(calls, 1u);
  EXPECT_EQ(last_done, 12u);
  const auto runs3 = slipstep::app::jobs::sweep(req, 3);
  const auto runs0 = slipstep::app::jobs::sweep(req, 0);
  EXPECT_EQ(sweepToJson(req, runs1).dump(), sweepToJson(req, runs3).dump());
  EXPECT_EQ(sweepToJson(req, runs1).dump(), sweepToJson(req, runs0).dump());
  EXPECT_EQ(sweepToCsv(req, runs1), sweepToCsv(req, runs3));
  // Every cell against runExperiment called here on its own terrain.
  const dynamics::SlipParams p(req.base.slip);
  ASSERT_EQ(runs1.size(), 12u);
  std::size_t i = 0;
  for (double sigma : req.sigmas)
    for (std::uint64_t seed : req.seeds)
      for (double target : req.targets) {
        const SweepRun& r = runs1[i++];
        EXPECT_EQ(r.sigma, sigma);
        EXPECT_EQ(r.seed, seed);
        EXPECT_EQ(r.target, target);
        terrain::GaussianStepsParams gp;
        gp.length = 60; gp.step = 0.6; gp.lead_in = 2.0; gp.sigma = sigma; gp.seed = seed;
        slipstep::regulation::ExperimentSpec spec = req.base.spec;
        spec.target = target;
        const auto e = slipstep::regulation::runExperiment(p, terrain::Terrain(terrain::generateGaussianSteps(gp)), spec);
        EXPECT_EQ(r.status, e.status);
        EXPECT_EQ(r.steps_to_target, e.steps_to_target);
        EXPECT_EQ(r.steps_run, static_cast<int>(e.steps.size()));
        EXPECT_EQ(r.held, e.held);
      }
  // The table: one row per (target, sigma), counts adding up over the seeds.
  const auto rows = summarizeSweep(req, runs1);
  ASSERT_EQ(rows.size(), 4u);
  for (const SweepSummaryRow& row : rows) {
    EXPECT_EQ(row.runs, 3);
    int succeeded = 0;
    for (const SweepRun& r : runs1)
      if (r.target == row.target && r.sigma == row.sigma) succeeded += r.success();
    EXPECT_EQ(row.succeeded, succeeded);
    EXPECT_DOUBLE_EQ(row.success_rate, succeeded / 3.0);
    EXPECT_LE(row.succeeded, row.reached);
  }
  const auto csv = parseCsv(sweepToCsv(req, runs1));
  EXPECT_EQ(csv.size(), 5u);
}

}  // namespace
}  // namespace slipstep::io
