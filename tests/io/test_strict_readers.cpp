// Every document slipstep reads refuses a field it does not define (a typo is never silently
// ignored), suggests the nearest defined name for a near miss, and refuses a wrong type, each
// time naming the field's path (issue 14). One table of cases per document type: the bundled
// example of that type, edited at one place.

#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/planner/planner.hpp>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/walk_codec.hpp>

namespace slipstep::io {
namespace {

const std::string kData = SLIPSTEP_DATA_DIR;

Json load(const std::string& rel) { return readRequestFile(kData + "/" + rel); }

// Reads `doc` with the document type's reader; the error's full text, or "" if it was read.
using Reader = std::function<void(const Json&)>;
std::string errorOf(const Reader& read, const Json& doc) {
  try {
    read(doc);
  } catch (const common::FieldError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a FieldError: ") + e.what();
  }
  return "";
}

struct Edit {
  std::string what;                 // for the failure message
  std::function<void(Json&)> edit;  // one change to the valid document
  std::string expect_start;         // the error begins with this (the path and the rule)
  std::string expect_also;          // and contains this ("" for nothing more)
};

void checkDocument(const std::string& name, const Reader& read, const Json& valid, const std::vector<Edit>& edits) {
  SCOPED_TRACE(name);
  ASSERT_EQ(errorOf(read, valid), "") << "the unedited document must be valid";
  for (const Edit& e : edits) {
    Json doc = valid;
    e.edit(doc);
    const std::string err = errorOf(read, doc);
    EXPECT_EQ(err.rfind(e.expect_start, 0), 0u) << e.what << ": got \"" << err << "\"";
    if (!e.expect_also.empty()) EXPECT_NE(err.find(e.expect_also), std::string::npos) << e.what << ": " << err;
  }
}

Json jumpRequest() {
  Json j = load("requests/jump_fig3.json");
  j.erase("_comment");
  return j;
}

TEST(StrictReaders, JumpRequestAndItsSlip) {
  const Reader read = [](const Json& j) {
    JumpRequest r;
    readJumpRequest(j, r);
  };
  checkDocument("jump request", read, jumpRequest(),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["alhpa_to"] = 1.9; }, "alhpa_to: unknown field; did you mean 'alpha_to'?", ""},
                 {"wrong type", [](Json& j) { j["alpha_td"] = "80 deg"; }, "alpha_td: must be a number", ""},
                 {"slip near miss", [](Json& j) { j["slip"]["k_over_mm"] = 300; },
                  "slip.k_over_mm: unknown field; did you mean 'k_over_m'?", ""},
                 {"slip wrong type", [](Json& j) { j["slip"]["mass"] = true; }, "slip.mass: must be a number", ""},
                 {"bound near miss", [](Json& j) { j["slip"]["actuator"] = {{"maxx", 0.2}}; },
                  "slip.actuator.maxx: unknown field; did you mean 'max'?", ""},
                 {"bound wrong type", [](Json& j) { j["slip"]["t_stance"] = 0.3; }, "slip.t_stance: must be a JSON object", ""},
                 {"apex unknown", [](Json& j) { j["apex"]["vy"] = 0; }, "apex.vy: unknown field", ""}});
}

TEST(StrictReaders, PlanRequest) {
  Json valid = load("requests/piovan_fig6.json");
  valid["terrain_file"] = kData + "/terrains/piovan_fig6.json";
  const Reader read = [](const Json& j) { (void)readPlanRequest(j, ""); };
  checkDocument("plan request", read, valid,
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["terrain_fil"] = "x"; }, "terrain_fil: unknown field; did you mean 'terrain_file'?", ""},
                 {"planner near miss", [](Json& j) { j["planner"]["horizn"] = 5; },
                  "planner.horizn: unknown field; did you mean 'horizon'?", ""},
                 {"planner wrong type", [](Json& j) { j["planner"]["horizon"] = "far"; }, "planner.horizon: must be a number", ""},
                 {"start unknown", [](Json& j) { j["start"]["d0"] = 1.3; }, "start.d0: unknown field", "expected one of apex"},
                 {"goal near miss", [](Json& j) { j["goal"]["xx"] = 48; }, "goal.xx: unknown field; did you mean 'x'?", ""},
                 {"slip near miss", [](Json& j) { j["slip"]["l_actt0"] = 0.5; },
                  "slip.l_actt0: unknown field; did you mean 'l_act0'?", ""}});
}

TEST(StrictReaders, PlanDocumentAsExecuteReadsIt) {
  const Reader read = [](const Json& j) { (void)planFromJson(j); };
  checkDocument("plan document", read, load("regression/tamaddoni3_flat.plan.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["stepss"] = Json::array(); }, "stepss: unknown field; did you mean 'steps'?", ""},
                 {"step unknown", [](Json& j) { j["steps"][1]["alpha_tdd"] = 1; },
                  "steps[1].alpha_tdd: unknown field; did you mean 'alpha_td'?", ""},
                 {"step wrong type", [](Json& j) { j["steps"][0]["alpha_to"] = "x"; }, "steps[0].alpha_to: must be a number", ""},
                 {"model unknown", [](Json& j) { j["model"]["path"] = "x"; }, "model.path: unknown field", ""},
                 {"model wrong type", [](Json& j) { j["model"] = 3; },
                  "model: must be a JSON object {name, file}", ""}});
}

TEST(StrictReaders, Terrain) {
  const Reader read = [](const Json& j) { (void)slipstep::io::terrainFromJson(j, ""); };
  Json valid = load("terrains/water.json");
  checkDocument("terrain", read, valid,
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["forbiden"] = Json::array(); }, "forbiden: unknown field; did you mean 'forbidden'?", ""},
                 {"rules near miss", [](Json& j) { j["rules"]["edge_margn"] = 0.2; },
                  "rules.edge_margn: unknown field; did you mean 'edge_margin'?", ""},
                 {"forbidden item unknown", [](Json& j) { j["forbidden"][0]["depth"] = 1; }, "forbidden[0].depth: unknown field", ""},
                 {"wrong type", [](Json& j) { j["profile"] = "flat"; }, "profile: must be an array", ""}});
}

TEST(StrictReaders, RobotModel) {
  const Reader read = [](const Json& j) { (void)slipstep::io::modelFromJsonText(j.dump(), SLIPSTEP_DATA_DIR "/models"); };
  checkDocument("model", read, load("models/tamaddoni3.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["postures_"] = 1; }, "postures_: unknown field; did you mean 'postures'?", ""},
                 {"slip near miss", [](Json& j) { j["slip"]["massa"] = 1; }, "slip.massa: unknown field; did you mean 'mass'?", ""},
                 {"wrong type", [](Json& j) { j["gravity"] = "earth"; }, "gravity: must be a number", ""}});
}

TEST(StrictReaders, ExperimentSweepAndWalkRequests) {
  const Reader experiment = [](const Json& j) {
    (void)readExperimentRequest(j, slipstep::regulation::RegulationTarget::speed, kData + "/experiments");
  };
  checkDocument("experiment request", experiment, load("experiments/speed_fig7a.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["alpha_tdd"] = 1; }, "alpha_tdd: unknown field; did you mean 'alpha_td'?", ""},
                 {"slip near miss", [](Json& j) { j["slip"]["t_stanse"] = nullptr; },
                  "slip.t_stanse: unknown field; did you mean 't_stance'?", ""},
                 {"wrong type", [](Json& j) { j["steps"] = "many"; }, "steps: must be an integer", ""}});
  const Reader sweep = [](const Json& j) { (void)readSweepRequest(j, kData + "/experiments"); };
  checkDocument("sweep request", sweep, load("experiments/sweep.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["seedz"] = 1; }, "seedz: unknown field; did you mean 'seeds'?", ""}});
  const Reader walk = [](const Json& j) { (void)readWalkRequest(j, kData + "/walks"); };
  checkDocument("walk request", walk, load("walks/fl_energy_control.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["controler"] = "x"; }, "controler: unknown field; did you mean 'controller'?", ""},
                 {"wrong type", [](Json& j) { j["k_E"] = "high"; }, "k_E: must be a number", ""}});
}

TEST(StrictReaders, GaitLibrary) {
  const Reader read = [](const Json& j) { (void)gaitLibraryFromJson(j); };
  checkDocument("gait library", read, load("gaits/guo4.gaits.json"),
                {{"unknown top-level", [](Json& j) { j["zzz"] = 1; }, "zzz: unknown field", ""},
                 {"near miss", [](Json& j) { j["gait"] = Json::array(); }, "gait: unknown field; did you mean 'gaits'?", ""},
                 {"format", [](Json& j) { j["format"] = "slipstep.gaits/2"; },
                  R"(format: unknown format "slipstep.gaits/2"; expected "slipstep.gaits/1")", ""},
                 {"entry near miss", [](Json& j) { j["gaits"][0]["stanse"] = 1; },
                  "gaits[0].stanse: unknown field; did you mean 'stance'?", ""},
                 {"phase near miss", [](Json& j) { j["gaits"][1]["flight"]["torque"] = 1; },
                  "gaits[1].flight.torque: unknown field; did you mean 'torques'?", ""},
                 {"key of another format", [](Json& j) { j["gaits"][0]["key"] = "gait 0.25"; },
                  "gaits[0].key: must be a string starting with \"guo-gait/1 \"", ""},
                 {"repeated key", [](Json& j) { j["gaits"][1]["key"] = j["gaits"][0]["key"]; },
                  "gaits[1].key: repeats the key of gaits[0]", ""},
                 {"stance without flight", [](Json& j) { j["gaits"][0].erase("flight"); },
                  "gaits[0].flight: is required with stance", ""},
                 {"flight row of 3", [](Json& j) { j["gaits"][0]["flight"]["torques"][2] = Json::array({1.0, 2.0, 3.0}); },
                  "gaits[0].flight.torques[2]: must be an array of 2 torques (knee, hip; N m)", ""},
                 {"stance torque not a number", [](Json& j) { j["gaits"][0]["stance"]["torques"][1][2] = "x"; },
                  "gaits[0].stance.torques[1][2]: must be a number", ""},
                 {"no torques", [](Json& j) { j["gaits"][0]["stance"]["torques"] = Json::array(); },
                  "gaits[0].stance.torques: must be a non-empty array", ""},
                 {"nlopt code", [](Json& j) { j["gaits"][0]["stance"]["nlopt_result"] = 7; },
                  "gaits[0].stance.nlopt_result: must be an integer in [-5, 6]", ""},
                 {"evaluations not an integer", [](Json& j) { j["gaits"][0]["flight"]["evaluations"] = 2.5; },
                  "gaits[0].flight.evaluations: must be an integer", ""}});
}

}  // namespace
}  // namespace slipstep::io

namespace slipstep::io {
namespace {

// Inputs that were accepted but should not be (issue 14, item 3), refused at the reader with
// the field and its documented range.
TEST(InputRanges, RefusedWithTheFieldAndTheRange) {
  auto jumpError = [](const std::function<void(Json&)>& edit) {
    Json j = jumpRequest();
    edit(j);
    return errorOf([](const Json& d) { JumpRequest r; readJumpRequest(d, r); }, j);
  };
  EXPECT_EQ(jumpError([](Json& j) { j["apex"]["vx"] = 1e300; }), "apex.vx: must be in (0, 100] m/s");
  EXPECT_EQ(jumpError([](Json& j) { j["slip"]["g"] = 1e-300; }), "slip.g: must be in [0.1, 100] m/s^2");
  EXPECT_EQ(jumpError([](Json& j) { j["apex"]["y"] = 1e9; }), "apex.y: must be in [-1e4, 1e4] m");
  EXPECT_EQ(jumpError([](Json& j) { j["foothold_height"] = -1e5; }), "foothold_height: must be in [-1e4, 1e4] m");

  // A candidate grid finer than 1 cm, NaN, or larger than 5e6 candidates: refused before any
  // allocation (segment --resolution 1e-9 used to end in bad_alloc, nan in no candidates).
  const terrain::Terrain flat = slipstep::io::terrainFromJson(load("terrains/water.json"), "");
  for (double r : {1e-9, 0.0, -1.0, std::nan(""), 11.0})
    EXPECT_EQ(errorOf([&](const Json&) { (void)segmentToJson(flat, r, "resolution"); }, Json::object()),
              "resolution: must be in [0.01, 10] m (finer grids make the search explode)")
        << r;
  EXPECT_NE(errorOf([&](const Json&) { checkResolution(0.01, 1e5, "planner.resolution"); }, Json::object())
                .find("planner.resolution: would give ~1e+07 candidate footholds"),
            std::string::npos);
  // Dry land (0, 3.9), (5.1, 8.9), (10.6, 13.9), (14.7, 20) m (ponds plus 0.1 m margins), points
  // strictly inside at multiples of 0.5 m: 7 + 7 + 6 + 10.
  EXPECT_EQ(segmentToJson(flat, 0.5, "resolution")["candidates"].size(), 30u);

  // A goal beyond the terrain's end cannot be reached by any foothold: said, not "partial".
  Json plan = load("requests/piovan_fig6.json");
  plan["terrain_file"] = kData + "/terrains/piovan_fig6.json";
  plan["goal"]["x"] = 1000.0;
  EXPECT_EQ(errorOf([](const Json& j) { (void)readPlanRequest(j, ""); }, plan),
            "goal.x: lies beyond the terrain's end at x = 50 m (goal 1000 m): no foothold can reach it");
}

// Every number a jump result holds is finite, over the corners of every input's range and
// with the bounds open (the worst case for the closed form): no NaN or Inf ever reaches the
// output, as a number or in a message.
TEST(InputRanges, JumpResultsAreFiniteOverTheWholeInputRange) {
  std::function<void(const Json&, const std::string&)> finite = [&](const Json& v, const std::string& path) {
    if (v.is_object()) {
      for (const auto& [k, c] : v.items()) finite(c, path + "." + k);
    } else if (v.is_array()) {
      for (std::size_t i = 0; i < v.size(); ++i) finite(v[i], path + "[" + std::to_string(i) + "]");
    } else if (v.is_number()) {
      EXPECT_TRUE(std::isfinite(v.get<double>())) << path;
    } else if (v.is_null()) {
      EXPECT_EQ(path.rfind(".slip.", 0), 0u) << "null outside the open bounds: " << path;  // open bound ends only
    } else if (v.is_string()) {
      const std::string s = v.get<std::string>();
      for (const char* bad : {"nan", "inf"}) EXPECT_EQ(s.find(bad), std::string::npos) << path << ": " << s;
    }
  };
  int results = 0;
  for (double g : {0.1, 9.81, 100.0})
    for (double km : {0.1, 100.0, 1e6})
      for (double y : {0.2, 1.4, 1e4})
        for (double vx : {1e-6, 3.0, 100.0})
          for (double atd : {1e-6, 0.8, 1.5707963})
            for (bool open : {false, true}) {
              Json j = {{"slip", {{"g", g}, {"k_over_m", km}}}, {"apex", {{"x", 0.0}, {"y", y}, {"vx", vx}}},
                        {"alpha_td", atd}, {"foothold_height", 0.0}};
              if (open)
                for (const char* b : {"actuator", "l_to", "alpha_td", "t_stance"}) j["slip"][b] = nullptr;
              JumpRequest r;
              readJumpRequest(j, r);
              const Json out = Json::parse(jumpResultToJson(dynamics::SlipParams(r.slip), evaluate(r)).dump());
              finite(out, "");
              ++results;
            }
  EXPECT_EQ(results, 3 * 3 * 3 * 3 * 3 * 2);
}

}  // namespace
}  // namespace slipstep::io

namespace slipstep::io {
namespace {

// A key twice in one object of a file is refused, naming the file and the key (nlohmann would
// keep the last one silently): request files and terrain files alike.
TEST(StrictReaders, FilesWithAKeyTwiceAreRefused) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("slipstep_dup_keys_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string req = (dir / "jump.json").string(), ter = (dir / "terrain.json").string();
  std::ofstream(req) << R"({"slip": {"k_over_m": 300, "k_over_m": 100}, "apex": {"x": 0, "y": 1.3, "vx": 2}, "alpha_td": 1.2})";
  std::ofstream(ter) << R"({"format": "slipstep.terrain/1", "profile": [[0, 0], [5, 0]], "rules": {"edge_margin": 0.1, "edge_margin": 0}})";
  EXPECT_EQ(errorOf([&](const Json&) { (void)readRequestFile(req); }, Json::object()),
            req + ": has the key \"k_over_m\" twice in one object (which one was meant?)");
  EXPECT_EQ(errorOf([&](const Json&) { (void)slipstep::io::loadTerrainFile(ter); }, Json::object()),
            ter + ": has the key \"edge_margin\" twice in one object (which one was meant?)");
  // The same key in two different objects is fine.
  std::ofstream(req) << R"({"apex": {"x": 0, "y": 1.3, "vx": 2}, "slip": {"actuator": {"min": -0.1}, "l_to": {"min": 0.9}}, "alpha_td": 1.2})";
  EXPECT_EQ(errorOf([&](const Json&) { (void)readRequestFile(req); }, Json::object()), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace slipstep::io

namespace slipstep::io {
namespace {

// The reported absurd jump: a touch-down angle 1e-13 rad short of vertical exited 0 with a 1e-13 s
// stance and an actuator minimum of 5e11 m. Under the default bounds it is refused with the
// bounds named; asked for with every bound open it is evaluated, and the result says so with
// the actuator travel it needs. A plan with an open bound says so too.
TEST(InputRanges, OpenBoundsAreSaidAndDefaultsRefuseTheAbsurdJump) {
  Json j = {{"apex", {{"x", 0.0}, {"y", 1.3}, {"vx", 2.0}}}, {"alpha_td", 1.5707963267948}};
  JumpRequest r;
  readJumpRequest(j, r);
  const dynamics::Jump bounded = evaluate(r);
  EXPECT_EQ(bounded.status, dynamics::JumpStatus::alpha_td_out_of_range);
  EXPECT_NE(bounded.reason.find("slip.alpha_td [0.785398, 1.48353] rad"), std::string::npos) << bounded.reason;
  EXPECT_FALSE(jumpResultToJson(dynamics::SlipParams(r.slip), bounded).contains("message"));

  j["slip"] = {{"actuator", nullptr}, {"l_to", nullptr}, {"alpha_td", nullptr}, {"t_stance", nullptr}};
  JumpRequest open;
  readJumpRequest(j, open);
  const dynamics::Jump absurd = evaluate(open);
  ASSERT_TRUE(absurd.ok()) << absurd.reason;
  const Json res = jumpResultToJson(dynamics::SlipParams(open.slip), absurd);
  const std::string msg = res.at("message").get<std::string>();
  EXPECT_EQ(msg.rfind("no physical bound on slip.actuator, slip.l_to, slip.alpha_td, slip.t_stance", 0), 0u) << msg;
  EXPECT_NE(msg.find("the actuator travels from"), std::string::npos) << msg;
  EXPECT_GT(absurd.actuator.max, 1e6);  // the reason the defaults exist

  Json plan = load("requests/piovan_fig6.json");
  plan["terrain_file"] = kData + "/terrains/piovan_fig6.json";
  plan["slip"]["actuator"] = nullptr;
  const planner::PlanRequest pr = readPlanRequest(plan, "");
  const planner::Plan p = planner::plan(pr);
  const std::string pm = planToJson(p, pr)["message"].get<std::string>();
  EXPECT_NE(pm.find("no physical bound on slip.actuator (null or open): the actuator travels from"), std::string::npos)
      << pm;
}

}  // namespace
}  // namespace slipstep::io

namespace slipstep::io {
namespace {

// A passive leg (l_act0 = 0) under the default bounds keeps its exactly passive jumps: its
// take-off length is l0 to rounding (0.9999999999999999 for l0 = 1), inside the rounding slack.
TEST(InputRanges, APassiveLegKeepsItsPassiveJumpsUnderTheDefaults) {
  JumpRequest r;
  readJumpRequest({{"slip", {{"l_k0", 1.0}, {"l_act0", 0.0}}}, {"apex", {{"x", 0.0}, {"y", 1.4}, {"vx", 2.0}}},
                   {"alpha_td", 1.3}},
                  r);
  const dynamics::Jump j = evaluate(r);
  EXPECT_NE(j.status, dynamics::JumpStatus::l_to_out_of_bounds) << j.reason;
  // Whatever it is, it is not refused for its take-off length, which is l0 to rounding.
  if (j.ok()) EXPECT_NEAR(j.l_to, 1.0, 1e-12);
}

// Plans written before the defaults (model as a plain path, open bounds left out) still read:
// a bound absent from a plan document is open, as its writer meant.
TEST(StrictReaders, PlanDocumentsFromEarlierWritersStillRead) {
  Json old = load("regression/tamaddoni3_flat.plan.json");
  old["model"] = "../models/tamaddoni3.json";
  old["slip"].erase("actuator");
  old["slip"].erase("t_stance");
  const PlanDocument d = planFromJson(old);
  EXPECT_FALSE(d.slip.actuatorBounds().isBounded());
  EXPECT_FALSE(d.slip.stanceTimeBounds().isBounded());
  ASSERT_TRUE(d.model.has_value());
  EXPECT_EQ(d.model->file, "../models/tamaddoni3.json");
  EXPECT_EQ(d.model->name, "");
}

}  // namespace
}  // namespace slipstep::io
