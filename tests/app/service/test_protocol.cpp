// `slipstep serve` as a client meets it: newline-delimited JSON-RPC 2.0 over the pipes of a
// real process (docs/INTERFACE.md, service section). Every line the service writes
// is checked to be one JSON-RPC response (or a batch of them); the tests never look inside
// the service, so they hold for any implementation of the protocol.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "service_session.hpp"


namespace {

using namespace slipstep::test::service;

// ================================================================================ methods ==

TEST(ServiceMethods, VersionAnswers) {
  Service s;
  const json r = s.call("version", nullptr, 1);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& v = r["result"];
  if (v.is_string()) {
    EXPECT_NE(v.get<std::string>().find_first_of("0123456789"), std::string::npos) << v;
  } else {
    EXPECT_TRUE(v.is_object() && !v.empty()) << "version result should be a string or an object: " << v;
  }
  // Empty params are equally fine.
  EXPECT_TRUE(s.call("version", json::object(), 2).contains("result"));
}

TEST(ServiceMethods, JumpFig3IsSymmetricOnFlatGround) {
  Service s;
  const json p = jumpParams();
  const json r = s.call("jump", p, 1);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& step = r["result"];
  for (const char* k : {"apex", "alpha_td", "foothold", "touchdown", "alpha_to", "l_to", "takeoff", "t_descent",
                        "t_stance", "t_ascent", "actuator", "next_apex"})
    EXPECT_TRUE(step.contains(k)) << "step object lacks " << k << ": " << step.dump();
  const double a = p["alpha_td"].get<double>();
  const double l0 = p["slip"]["l_k0"].get<double>() + p["slip"]["l_act0"].get<double>();
  // Symmetric gait by default: alpha_to = pi - alpha_td, l_to = l0.
  EXPECT_NEAR(step["alpha_to"].get<double>(), kPi - a, 1e-9);
  EXPECT_NEAR(step["l_to"].get<double>(), l0, 1e-9);
  // Contract convention: body = foot + l0 (-cos alpha, sin alpha) at touch-down.
  const double fx = step["foothold"]["x"].get<double>(), fy = step["foothold"]["y"].get<double>();
  EXPECT_NEAR(fy, 0.0, 1e-9);
  EXPECT_NEAR(step["touchdown"]["x"].get<double>(), fx - l0 * std::cos(a), 1e-6);
  EXPECT_NEAR(step["touchdown"]["y"].get<double>(), fy + l0 * std::sin(a), 1e-6);
  // Energy is conserved by a symmetric passive stance on flat ground: same apex again.
  EXPECT_NEAR(step["next_apex"]["y"].get<double>(), p["apex"]["y"].get<double>(), 1e-6);
  EXPECT_NEAR(step["next_apex"]["vx"].get<double>(), p["apex"]["vx"].get<double>(), 1e-6);
  EXPECT_GT(step["next_apex"]["x"].get<double>(), fx);
}

TEST(ServiceMethods, JumpTakesAnExplicitTakeoffLength) {
  Service s;
  json p = jumpParams();
  p["l_to"] = 1.05;
  const json r = s.call("jump", p, "lto");
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& step = r["result"];
  EXPECT_NEAR(step["l_to"].get<double>(), 1.05, 1e-9);
  // Contract convention at take-off: body = foot + l_to (-cos alpha_to, sin alpha_to).
  const double a = step["alpha_to"].get<double>();
  EXPECT_NEAR(step["takeoff"]["x"].get<double>(), step["foothold"]["x"].get<double>() - 1.05 * std::cos(a), 1e-6);
  EXPECT_NEAR(step["takeoff"]["y"].get<double>(), step["foothold"]["y"].get<double>() + 1.05 * std::sin(a), 1e-6);
  // A longer take-off leg adds energy: the next apex is higher.
  EXPECT_GT(r["result"]["next_apex"]["y"].get<double>(), p["apex"]["y"].get<double>());
}

// Typos in a method's params are refused, not dropped (issue 14): the service's segment took
// "resolutoin" for no resolution at all, and a jump's slip typo for the default.
TEST(ServiceMethods, ParamTyposAreRefusedWithTheNearestName) {
  Service s;
  const json seg = s.call("segment", {{"terrain", loadJson(dataPath("terrains/water.json"))}, {"resolutoin", 0.1}}, 1);
  expectInvalidParams(seg, "resolutoin", "segment");
  EXPECT_NE(errorText(seg).find("did you mean 'resolution'?"), std::string::npos) << seg.dump();
  json p = jumpParams();
  p["slip"]["k_over_mm"] = 300;
  const json jump = s.call("jump", p, 2);
  expectInvalidParams(jump, "slip.k_over_mm", "jump");
  EXPECT_NE(errorText(jump).find("did you mean 'k_over_m'?"), std::string::npos) << jump.dump();
  json q = fig6Params();
  q["planner"]["horizn"] = 5.0;
  expectInvalidParams(s.call("plan", q, 3), "planner.horizn", "plan");
  // A misspelt envelope member, and execute params.
  const json env = s.callRaw(R"({"jsonrpc":"2.0","id":5,"method":"jump","parms":{}})");
  expectCode(env, -32600, 5);
  EXPECT_NE(errorText(env).find("did you mean 'params'?"), std::string::npos) << env.dump();
  json ex = {{"plan", loadJson(dataPath("regression/tamaddoni3_flat.plan.json"))}, {"correction", false}};
  expectInvalidParams(s.call("execute", ex, 6), "correction", "execute");
  // And a jump's result echoes the slip it used, every bound included.
  const json ok = s.call("jump", jumpParams(), 4);
  ASSERT_TRUE(ok.contains("result")) << ok.dump();
  for (const char* b : {"actuator", "l_to", "alpha_td", "t_stance"})
    EXPECT_TRUE(ok["result"]["slip"].contains(b)) << b << ": " << ok.dump();
}

TEST(ServiceMethods, SegmentWaterTerrain) {
  Service s;
  const json r = s.call("segment", {{"terrain", loadJson(dataPath("terrains/water.json"))}}, 3);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& res = r["result"];
  ASSERT_TRUE(res.contains("allowed") && res["allowed"].is_array()) << res.dump();
  ASSERT_TRUE(res.contains("forbidden") && res["forbidden"].is_array()) << res.dump();
  const std::vector<std::pair<double, double>> water{{4.0, 5.0}, {9.0, 10.5}, {14.0, 14.6}};
  auto allowedAt = [&](double x) {
    for (const json& iv : res["allowed"])
      if (iv[0].get<double>() <= x && x <= iv[1].get<double>()) return true;
    return false;
  };
  for (const json& iv : res["allowed"]) {
    ASSERT_TRUE(iv.is_array() && iv.size() == 2) << iv.dump();
    EXPECT_LT(iv[0].get<double>(), iv[1].get<double>()) << iv.dump();
    for (auto [w0, w1] : water)  // margin 0.1 m around each pond
      EXPECT_TRUE(iv[1].get<double>() <= w0 - 0.1 + 1e-9 || iv[0].get<double>() >= w1 + 0.1 - 1e-9)
          << "allowed " << iv.dump() << " touches the water at [" << w0 << ", " << w1 << "]";
  }
  for (double x : {1.0, 7.0, 12.0, 17.0, 19.5}) EXPECT_TRUE(allowedAt(x)) << x;
  for (const json& f : res["forbidden"]) {
    EXPECT_TRUE(f.contains("from") && f.contains("to") && f.contains("reason")) << f.dump();
  }
  for (auto [w0, w1] : water) {
    bool covered = false;
    for (const json& f : res["forbidden"])
      covered |= f["from"].get<double>() <= w0 + 1e-9 && f["to"].get<double>() >= w1 - 1e-9;
    EXPECT_TRUE(covered) << "pond [" << w0 << ", " << w1 << "] not listed as forbidden";
  }
}

TEST(ServiceMethods, PlanFig6Reaches) {
  Service s;
  const json r = s.call("plan", fig6Params(), 4, 20000);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& plan = r["result"];
  EXPECT_EQ(plan.value("format", ""), "slipstep.plan/1");
  EXPECT_EQ(plan.value("status", ""), "reached") << plan.value("message", "");
  ASSERT_TRUE(plan.contains("steps") && plan["steps"].is_array() && !plan["steps"].empty());
  const json& steps = plan["steps"];
  EXPECT_GE(steps.back()["foothold"]["x"].get<double>(), 48.0);
  for (std::size_t i = 0; i + 1 < steps.size(); ++i)
    for (const char* k : {"x", "y", "vx"})
      EXPECT_NEAR(steps[i]["next_apex"][k].get<double>(), steps[i + 1]["apex"][k].get<double>(), 1e-9)
          << "step " << i;
  EXPECT_FALSE(plan["stats"].value("cancelled", false));
}

TEST(ServiceMethods, PlanWaterKeepsFeetDry) {
  Service s;
  const json r = s.call("plan", waterPlanParams(), "water", 20000);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& plan = r["result"];
  EXPECT_EQ(plan.value("status", ""), "reached") << plan.value("message", "");
  ASSERT_FALSE(plan["steps"].empty());
  for (const json& st : plan["steps"]) {
    const double x = st["foothold"]["x"].get<double>();
    for (auto [w0, w1] : std::vector<std::pair<double, double>>{{4.0, 5.0}, {9.0, 10.5}, {14.0, 14.6}})
      EXPECT_TRUE(x <= w0 - 0.1 + 1e-9 || x >= w1 + 0.1 - 1e-9) << "foothold in the water: " << x;
  }
  EXPECT_GE(plan["steps"].back()["foothold"]["x"].get<double>(), 19.0);
}

// The regulation experiments (issue 6) over the wire: the bundled Fig 7(b) request with
// "regulate" added answers the CLI's document; bad params name their field.
TEST(ServiceMethods, ExperimentFig7bReachesItsTargetInOneStep) {
  Service s;
  std::ifstream in(dataPath("experiments/speed_fig7b.json"));
  json p = json::parse(in);
  p["regulate"] = "speed";
  const json r = s.call("experiment", p, 31);
  ASSERT_TRUE(r.contains("result")) << r.dump().substr(0, 400);
  EXPECT_EQ(r["result"]["format"], "slipstep.experiment/1");
  EXPECT_EQ(r["result"]["status"], "completed");
  EXPECT_EQ(r["result"]["steps_to_target"], 1);
  EXPECT_EQ(r["result"]["steps"].size(), r["result"]["steps_requested"].get<std::size_t>());
  p.erase("regulate");
  json e = s.call("experiment", p, 32);
  EXPECT_EQ(errorCode(e), -32602);
  EXPECT_EQ(e["error"]["data"]["field"], "regulate") << e.dump();
  p["regulate"] = "height";
  p["targte"] = 1.0;
  e = s.call("experiment", p, 33);
  EXPECT_EQ(errorCode(e), -32602);
  EXPECT_NE(errorText(e).find("targte"), std::string::npos) << e.dump();
  s.expectAlive();
}

// A small 3-link campaign file (seeds `count` from 1) in a fresh folder; returns its path.
std::string campaignFile(const std::string& name, int seeds) {
  const auto dir = std::filesystem::temp_directory_path() / ("slipstep_service_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const json c = {
      {"format", "slipstep.campaign/1"},  // the service reads slipstep documents only
      {"name", name},
      {"seeds", {{"first", 1}, {"count", seeds}}},
      {"robots",
       {{{"model", dataPath("models/tamaddoni3.json")},
         {"start", {{"apex", {{"x", 0.0}, {"y", 0.18}, {"vx", 0.3}}}}},
         {"goal", {{"x", 0.5}}},
         {"roughness", {0.001}},
         {"families",
          {{{"name", "steps"},
            {"generator",
             {{"kind", "gaussian-steps"}, {"length", 0.9}, {"step", 0.1}, {"lead_in", 0.25}, {"edge_margin", 0.005}}}}}}}}}};
  const std::string f = (dir / "campaign.json").string();
  std::ofstream(f) << c.dump(1);
  return f;
}

TEST(ServiceMethods, CampaignReportsProgressAndAnswersItsSummary) {
  Service s;
  const std::string f = campaignFile("svc_small", 3);
  const std::string out = (std::filesystem::path(f).parent_path() / "out").string();
  s.send(request("campaign", {{"campaign_file", f}, {"out", out}, {"progress_token", 7}}, 41));
  int progress = 0;
  std::optional<json> answer;
  for (int i = 0; i < 20 && !answer; ++i) {
    auto j = s.next(60000);
    ASSERT_TRUE(j) << s.child().stderrText();
    if (j->contains("method")) {
      EXPECT_EQ((*j)["params"]["token"], 7);
      EXPECT_EQ((*j)["params"]["value"]["total"], 3);
      ++progress;
    } else {
      answer = j;
    }
  }
  ASSERT_TRUE(answer);
  ASSERT_TRUE(answer->contains("result")) << answer->dump().substr(0, 400);
  EXPECT_GE(progress, 1);
  const json& r = (*answer)["result"];
  EXPECT_EQ(r["outcome"]["ran"], 3);
  EXPECT_EQ(r["summary"]["format"], "slipstep.campaign_summary/1");
  EXPECT_EQ(r["summary"]["finished"], 3);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "summary.svg"));
  // Bad params answer at once, naming the field.
  expectInvalidParams(s.call("campaign", {{"campaign_file", f}, {"jobz", 2}}, 42), "jobz", "typo");
  expectInvalidParams(s.call("campaign", {{"campaign_file", f}, {"shard", "3/2"}}, 43), "shard", "shard");
  expectInvalidParams(s.call("campaign", json::object(), 44), "campaign", "neither");
  s.expectAlive();
}

TEST(ServiceCancel, CampaignStopsOnCancelRequestAndKeepsItsRuns) {
  Service s;
  const std::string f = campaignFile("svc_cancel", 2000);  // minutes of runs
  const std::string out = (std::filesystem::path(f).parent_path() / "out").string();
  s.send(request("campaign", {{"campaign_file", f}, {"out", out}, {"progress_token", "c"}}, 51));
  // Wait for the first run to finish, then cancel.
  for (;;) {
    auto j = s.next(60000);
    ASSERT_TRUE(j) << s.child().stderrText();
    if (j->contains("method") && (*j)["params"]["value"]["done"].get<int>() >= 1) break;
  }
  const auto t0 = Clock::now();
  s.send(request("$/cancelRequest", {{"id", 51}}, 52));
  const auto r = s.waitFor(51, 10000);
  ASSERT_TRUE(r);
  EXPECT_EQ(errorCode(*r), -32800) << r->dump().substr(0, 300);
  EXPECT_LT(msSince(t0), 50.0 * SLIPSTEP_SLOWDOWN);  // the running run is stopped too (and not recorded)
  const json& summary = (*r)["error"]["data"]["summary"];
  EXPECT_GE(summary["finished"].get<int>(), 1);
  EXPECT_LT(summary["finished"].get<int>(), 2000);
  s.expectAlive();
}

TEST(ServiceMethods, ShutdownAnswersAndExitsZero) {
  Service s;
  s.expectAlive();
  const json r = s.call("shutdown", nullptr, "bye");
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_TRUE(r["result"].is_null() || r["result"] == json::object()) << r.dump();
  const auto t0 = Clock::now();
  EXPECT_EQ(s.child().waitExit(2000), std::optional<int>(0)) << s.child().stderrText();
  EXPECT_LT(msSince(t0), 2000.0);
  EXPECT_FALSE(s.next(0)) << "output after the shutdown response";
}

// ================================================================================= errors ==

TEST(ServiceErrors, ParseErrorHasNullId) {
  Service s;
  for (const std::string& line : std::vector<std::string>
       {"{", "not json", R"({"jsonrpc":"2.0","id":1,"method":"version")", R"({"jsonrpc":"2.0","id":1,})",
        R"({"jsonrpc":"2.0","id":1,"method":"version"}})", R"({'jsonrpc':'2.0'})", "NaN",
        R"({"jsonrpc":"2.0","id":1,"method":"jump","params":{"alpha_td":NaN}})",
        R"({"jsonrpc":"2.0","id":1,"method":"version"} x)", "[", "]", "\x01\x02", R"("unterminated)"}) {
    SCOPED_TRACE(line);
    expectCode(s.callRaw(line), -32700, nullptr);
  }
  s.expectAlive();
}

TEST(ServiceErrors, InvalidRequest) {
  Service s;
  // The request names an id: it is echoed, or null if the service could not trust it.
  for (const std::string& line : std::vector<std::string>{
           R"({"jsonrpc":"1.0","id":11,"method":"version"})",
           R"({"id":11,"method":"version"})",
           R"({"jsonrpc":2.0,"id":11,"method":"version"})",
           R"({"jsonrpc":"2.0","id":11})",
           R"({"jsonrpc":"2.0","id":11,"method":5})",
           R"({"jsonrpc":"2.0","id":11,"method":null})",
           R"({"jsonrpc":"2.0","id":11,"method":["version"]})",
       }) {
    SCOPED_TRACE(line);
    const json r = s.callRaw(line);
    EXPECT_EQ(errorCode(r), -32600) << r.dump();
    EXPECT_TRUE(r["id"] == 11 || r["id"].is_null()) << r.dump();
  }
  // No usable id: answered with id null (JSON-RPC 2.0 section 5: an invalid request is
  // answered even without an id).
  for (const std::string& line : std::vector<std::string>{
           R"({"jsonrpc":"2.0","method":1,"params":"bar"})",
           R"({"jsonrpc":"2.0","id":{"a":1},"method":"version"})",
           R"({"jsonrpc":"2.0","id":[1],"method":"version"})",
           R"({"jsonrpc":"2.0","id":true,"method":"version"})",
           "5",
           R"("version")",
           "null",
           "true",
           "{}",
       }) {
    SCOPED_TRACE(line);
    expectCode(s.callRaw(line), -32600, nullptr);
  }
  // params must be structured (an object or an array).
  for (const std::string& line : std::vector<std::string>{R"({"jsonrpc":"2.0","id":12,"method":"version","params":"x"})",
                                 R"({"jsonrpc":"2.0","id":12,"method":"jump","params":5})"}) {
    SCOPED_TRACE(line);
    const json r = s.callRaw(line);
    EXPECT_TRUE(errorCode(r) == -32600 || errorCode(r) == -32602) << r.dump();
  }
  s.expectAlive();
}

TEST(ServiceErrors, MethodNotFoundEchoesId) {
  Service s;
  for (const std::string& m : std::vector<std::string>{"nope", "Version", "", "plan ", "$/nope", "execute_all"}) {
    SCOPED_TRACE(m);
    expectCode(s.call(m, nullptr, "m-" + m), -32601, "m-" + m);
  }
}

TEST(ServiceErrors, InvalidParamsNameTheFieldAndTheRule) {
  Service s;
  json p = jumpParams();
  p.erase("alpha_td");
  expectInvalidParams(s.call("jump", p, 1), "alpha_td", "missing alpha_td");
  p = jumpParams();
  p["alpha_to"] = 1.8;
  p["l_to"] = 1.0;
  const json both = s.call("jump", p, 2);
  EXPECT_EQ(errorCode(both), -32602) << both.dump();
  EXPECT_TRUE(errorField(both) == "alpha_to" || errorField(both) == "l_to") << both.dump();
  p = jumpParams();
  p["apex"]["vx"] = -1.0;
  expectInvalidParams(s.call("jump", p, 3), "apex.vx", "negative vx");
  p = jumpParams();
  p["slip"]["k_over_m"] = 0;
  expectInvalidParams(s.call("jump", p, 4), "slip.k_over_m", "zero stiffness");
  p = jumpParams();
  p.erase("apex");
  expectInvalidParams(s.call("jump", p, 5), "apex", "missing apex");
  json q = waterPlanParams();
  q["terrain"] = loadJson(dataPath("terrains/water.json"));
  expectInvalidParams(s.call("plan", q, 6), "terrain", "terrain and terrain_file");
  q = waterPlanParams();
  q["goal"]["x"] = 0.1;
  expectInvalidParams(s.call("plan", q, 7), "goal.x", "goal behind the start");
  q = waterPlanParams();
  q["planner"]["algorithm"] = "dijkstra";
  expectInvalidParams(s.call("plan", q, 8), "planner.algorithm", "unknown algorithm");
  expectInvalidParams(s.call("segment", json::object(), 9), "terrain", "segment without terrain");
  // Positional params are not supported by these methods.
  EXPECT_EQ(errorCode(s.call("jump", json::array({1, 2}), 10)), -32602);
  s.expectAlive();
}

TEST(ServiceErrors, ResolutionTooSmall) {
  Service s;
  json q = waterPlanParams();
  q["planner"]["resolution"] = 0.0001;
  expectInvalidParams(s.call("plan", q, "res"), "planner.resolution", "resolution 0.0001");
  q["planner"]["resolution"] = 0.0;
  expectInvalidParams(s.call("plan", q, "res0"), "planner.resolution", "resolution 0");
  q["planner"]["resolution"] = -0.1;
  expectInvalidParams(s.call("plan", q, "resneg"), "planner.resolution", "resolution -0.1");
}

TEST(ServiceErrors, UnreadableTerrainFileIsAnErrorAndTheServiceGoesOn) {
  // A file that does not exist, a folder, and a file that is not JSON: the user's mistake
  // (-32602 naming terrain_file) or an internal error (-32603), never the end of the service.
  Service s;
  int id = 0;
  for (const std::string& f : std::vector<std::string>{std::string("/nonexistent/terrain.json"), std::string(SLIPSTEP_DATA_DIR),
                              dataPath("terrains/README.md")}) {
    SCOPED_TRACE(f);
    json q = waterPlanParams();
    q["terrain_file"] = f;
    const json r = s.call("plan", q, ++id);
    EXPECT_TRUE(errorCode(r) == -32602 || errorCode(r) == -32603) << r.dump();
    if (errorCode(r) == -32602) EXPECT_EQ(errorField(r), "terrain_file") << r.dump();
  }
  s.expectAlive();
}

// ---- wrong types for every field ----------------------------------------------------------

enum class Kind { kNumber, kInteger, kString, kObject, kArray };

std::vector<json> wrongValues(Kind k) {
  switch (k) {
    case Kind::kNumber: return {"1.0", true, json::array({1}), json::object({{"a", 1}})};
    case Kind::kInteger: return {"1", true, 1.5, json::array({1})};
    case Kind::kString: return {5, true, json::array({"a"}), json::object({{"a", "b"}})};
    case Kind::kObject: return {"x", 5, true, json::array({1})};
    case Kind::kArray: return {"x", 5, true, json::object({{"a", 1}})};
  }
  return {};
}

/// "a.b.c" -> "/a/b/c"
json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  for (char& c : p)
    if (c == '.') c = '/';
  return json::json_pointer(p);
}

void checkWrongTypes(Service& s, const std::string& method, const json& base,
                     const std::vector<std::pair<std::string, Kind>>& fields, const std::string& prefix = "") {
  int id = 0;
  for (const auto& [field, kind] : fields) {
    for (const json& v : wrongValues(kind)) {
      json p = base;
      p[pointer(prefix + field)] = v;
      if (method == "plan" && (prefix + field).rfind("terrain", 0) == 0 && prefix + field != "terrain_file")
        p.erase("terrain_file");
      const json r = s.call(method, p, method + "-" + std::to_string(++id));
      expectInvalidParams(r, prefix + field, method + " " + prefix + field + " = " + v.dump());
    }
  }
}

const std::vector<std::pair<std::string, Kind>> kSlipFields = {
    {"slip", Kind::kObject},          {"slip.g", Kind::kNumber},          {"slip.mass", Kind::kNumber},
    {"slip.k_over_m", Kind::kNumber}, {"slip.l_k0", Kind::kNumber},       {"slip.l_act0", Kind::kNumber},
    {"slip.actuator", Kind::kObject}, {"slip.actuator.min", Kind::kNumber}, {"slip.actuator.max", Kind::kNumber},
    {"slip.l_to", Kind::kObject},     {"slip.l_to.min", Kind::kNumber},   {"slip.l_to.max", Kind::kNumber},
    {"slip.alpha_td", Kind::kObject}, {"slip.alpha_td.min", Kind::kNumber}, {"slip.alpha_td.max", Kind::kNumber},
};

const std::vector<std::pair<std::string, Kind>> kTerrainFields = {
    {"terrain", Kind::kObject},           {"terrain.format", Kind::kString},
    {"terrain.name", Kind::kString},      {"terrain.profile", Kind::kArray},
    {"terrain.forbidden", Kind::kArray},  {"terrain.obstacles", Kind::kArray},
    {"terrain.rules", Kind::kObject},     {"terrain.rules.max_abs_height", Kind::kNumber},
    {"terrain.rules.max_slope", Kind::kNumber}, {"terrain.rules.edge_margin", Kind::kNumber},
};

TEST(ServiceErrors, WrongTypesForEveryJumpField) {
  Service s;
  auto fields = kSlipFields;
  for (auto f : std::vector<std::pair<std::string, Kind>>{{"apex", Kind::kObject},
                                                          {"apex.x", Kind::kNumber},
                                                          {"apex.y", Kind::kNumber},
                                                          {"apex.vx", Kind::kNumber},
                                                          {"alpha_td", Kind::kNumber},
                                                          {"foothold_height", Kind::kNumber},
                                                          {"alpha_to", Kind::kNumber},
                                                          {"l_to", Kind::kNumber}})
    fields.push_back(f);
  checkWrongTypes(s, "jump", jumpParams(), fields);
  s.expectAlive();
}

TEST(ServiceErrors, WrongTypesForEveryPlanField) {
  Service s;
  std::vector<std::pair<std::string, Kind>> fields = kSlipFields;
  for (auto f : std::vector<std::pair<std::string, Kind>>{
           {"terrain_file", Kind::kString},      {"start", Kind::kObject},
           {"start.apex", Kind::kObject},        {"start.apex.x", Kind::kNumber},
           {"start.apex.y", Kind::kNumber},      {"start.apex.vx", Kind::kNumber},
           {"goal", Kind::kObject},              {"goal.x", Kind::kNumber},
           {"planner", Kind::kObject},           {"planner.algorithm", Kind::kString},
           {"planner.gait", Kind::kString},      {"planner.cost", Kind::kString},
           {"planner.resolution", Kind::kNumber}, {"planner.horizon", Kind::kNumber},
           {"planner.time_limit", Kind::kNumber}, {"planner.seed", Kind::kInteger},
           {"planner.max_expansions", Kind::kInteger}, {"planner.riser_clearance", Kind::kNumber},
           {"planner.drop_clearance", Kind::kNumber}})
    fields.push_back(f);
  checkWrongTypes(s, "plan", waterPlanParams(), fields);
  // The inline terrain's fields, in place of terrain_file.
  json inline_terrain = waterPlanParams();
  inline_terrain.erase("terrain_file");
  inline_terrain["terrain"] = loadJson(dataPath("terrains/water.json"));
  checkWrongTypes(s, "plan", inline_terrain, kTerrainFields);
  s.expectAlive();
}

TEST(ServiceErrors, WrongTypesForEverySegmentField) {
  Service s;
  checkWrongTypes(s, "segment", {{"terrain", loadJson(dataPath("terrains/water.json"))}}, kTerrainFields);
  // A profile point of the wrong type is named down to the element.
  json p = {{"terrain", loadJson(dataPath("terrains/water.json"))}};
  p["terrain"]["profile"][1] = json::array({20.0, "high"});
  const json r = s.call("segment", p, "elem");
  EXPECT_EQ(errorCode(r), -32602) << r.dump();
  EXPECT_EQ(errorField(r).rfind("terrain.profile", 0), 0u) << r.dump();
  s.expectAlive();
}

// ===================================================================================== ids ==

TEST(ServiceIds, EchoedExactly) {
  Service s;
  for (const json& id : {json(0), json(-7), json(42), json(9007199254740993LL), json(std::uint64_t{18446744073709551615ULL}),
                         json(""), json("abc"), json("1"), json("with \"quotes\", \\ and\nnewline"),
                         json("\xc3\xbcn\xc3\xaf\xe2\x82\xac \xf0\x9f\xa6\x98"), json(nullptr)}) {
    SCOPED_TRACE(id.dump());
    s.send(request("version", nullptr, id));
    auto r = s.next();
    ASSERT_TRUE(r) << "no response";
    EXPECT_TRUE(r->contains("result")) << r->dump();
    // Same JSON value and same type: "1" stays a string, 42 stays an integer.
    EXPECT_EQ((*r)["id"].dump(), id.dump()) << r->dump();
    EXPECT_EQ((*r)["id"].is_string(), id.is_string()) << r->dump();
    EXPECT_EQ((*r)["id"].is_number_integer(), id.is_number_integer()) << r->dump();
    EXPECT_EQ((*r)["id"].is_null(), id.is_null()) << r->dump();
  }
  // Errors echo the id too.
  expectCode(s.call("nope", nullptr, "e1"), -32601, "e1");
  json bad = jumpParams();
  bad["alpha_td"] = "steep";
  expectCode(s.call("jump", bad, -3), -32602, -3);
}

// ========================================================================= notifications ==

TEST(ServiceNotifications, GetNoResponse) {
  Service s;
  s.send(notification("version"));
  s.send(notification("nope"));                                    // unknown method
  s.send(notification("jump", {{"alpha_td", "steep"}}));           // invalid params
  s.send(notification("jump", jumpParams()));                      // valid work, no answer
  s.send(cancel(12345));                                           // nothing to cancel
  s.send(cancel("never-sent"));
  s.send(notification("$/cancelRequest", {{"nothing", 1}}));      // malformed cancel
  s.send(request("version", nullptr, 7));
  auto r = s.next();
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], 7) << "a notification was answered: " << r->dump();
  s.expectSilence(300);
}

TEST(ServiceNotifications, NullIdIsARequest) {
  Service s;
  s.send(request("version", nullptr, nullptr));
  auto r = s.next();
  ASSERT_TRUE(r) << "\"id\": null must be answered";
  EXPECT_TRUE((*r)["id"].is_null());
  EXPECT_TRUE(r->contains("result")) << r->dump();
}

// =============================================================================== batches ==

TEST(ServiceBatches, MixedBatchIsAnsweredOnOneLine) {
  Service s;
  json bad = jumpParams();
  bad["apex"] = "high";
  const json batch = json::array({request("version", nullptr, 1), notification("version"),
                                  request("jump", jumpParams(), "j"), request("nope", nullptr, 3),
                                  request("jump", bad, 4), 1, request("segment", {{"terrain", loadJson(dataPath("terrains/water.json"))}}, 5)});
  s.send(batch);
  auto r = s.next();
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->is_array()) << r->dump();
  ASSERT_EQ(r->size(), 6u) << "one response per request, none for the notification: " << r->dump();
  std::map<std::string, json> by_id;
  int nulls = 0;
  for (const json& e : *r) {
    if (e["id"].is_null()) {
      ++nulls;
      EXPECT_EQ(errorCode(e), -32600) << e.dump();
    } else {
      EXPECT_TRUE(by_id.emplace(e["id"].dump(), e).second) << "duplicate id " << e.dump();
    }
  }
  EXPECT_EQ(nulls, 1);
  ASSERT_EQ(by_id.size(), 5u);
  EXPECT_TRUE(by_id[json(1).dump()].contains("result"));
  EXPECT_TRUE(by_id[json("j").dump()].contains("result"));
  EXPECT_EQ(errorCode(by_id[json(3).dump()]), -32601);
  EXPECT_EQ(errorCode(by_id[json(4).dump()]), -32602);
  EXPECT_EQ(errorField(by_id[json(4).dump()]), "apex");
  EXPECT_TRUE(by_id[json(5).dump()].contains("result"));
  s.expectSilence(200);
}

TEST(ServiceBatches, BatchWithAPlan) {
  Service s;
  s.send(json::array({request("plan", waterPlanParams(), "p"), request("version", nullptr, "v")}));
  auto r = s.next(20000);
  ASSERT_TRUE(r && r->is_array()) << (r ? r->dump() : "no response");
  ASSERT_EQ(r->size(), 2u);
  std::set<std::string> ids;
  for (const json& e : *r) {
    ids.insert(e["id"].get<std::string>());
    EXPECT_TRUE(e.contains("result")) << e.dump().substr(0, 300);
  }
  EXPECT_EQ(ids, (std::set<std::string>{"p", "v"}));
}

TEST(ServiceBatches, OnlyNotificationsGetNoLine) {
  Service s;
  s.send(json::array({notification("version"), notification("jump", jumpParams()), cancel(99)}));
  s.send(request("version", nullptr, "after"));
  auto r = s.next();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->is_object()) << "a batch of notifications was answered: " << r->dump();
  EXPECT_EQ((*r)["id"], "after") << r->dump();
  s.expectSilence(200);
}

TEST(ServiceBatches, EmptyBatchIsInvalidRequest) {
  Service s;
  const json r = s.callRaw("[]");
  ASSERT_TRUE(r.is_object()) << "an empty batch is answered by one error object: " << r.dump();
  expectCode(r, -32600, nullptr);
  s.expectAlive();
}

TEST(ServiceBatches, InvalidElementsAndBrokenBatches) {
  Service s;
  const json r = s.callRaw("[1,2,3]");
  ASSERT_TRUE(r.is_array()) << r.dump();
  ASSERT_EQ(r.size(), 3u);
  for (const json& e : r) expectCode(e, -32600, nullptr);
  const json nested = s.callRaw("[[]]");
  ASSERT_TRUE(nested.is_array()) << nested.dump();
  ASSERT_EQ(nested.size(), 1u);
  expectCode(nested[0], -32600, nullptr);
  // A batch that is not valid JSON is one parse error.
  const json broken = s.callRaw(R"([{"jsonrpc":"2.0","method":"version","id":1},{"jsonrpc":"2.0","method")");
  ASSERT_TRUE(broken.is_object()) << broken.dump();
  expectCode(broken, -32700, nullptr);
  s.expectAlive();
}

// ================================================================================ limits ==

TEST(ServiceLimits, LongLineIsRefusedAndTheServiceGoesOn) {
  Service s({"--max-line", "1000"});
  // Under the limit: fine (an 800-byte string id, echoed).
  const std::string long_id(800, 'a');
  const json ok = s.call("version", nullptr, long_id);
  EXPECT_TRUE(ok.contains("result")) << ok.dump().substr(0, 200);
  for (std::size_t size : {5000u, 200000u}) {
    SCOPED_TRACE(size);
    json req = request("version", nullptr, 1);
    req["params"] = {{"pad", ""}};
    const std::size_t base = req.dump().size();
    req["params"]["pad"] = std::string(size - base, 'x');
    const std::string line = req.dump();
    ASSERT_EQ(line.size(), size);
    expectCode(s.callRaw(line), -32600, nullptr);
    s.expectAlive(json("after-" + std::to_string(size)));
  }
  // Garbage past the limit too (not even JSON): refused by length, one response.
  const json r = s.callRaw(std::string(3000, '#'));
  EXPECT_TRUE(errorCode(r) == -32600 || errorCode(r) == -32700) << r.dump();
  EXPECT_TRUE(r["id"].is_null());
  s.expectAlive();
}

TEST(ServiceLimits, MillionNestedBracketsDoNotCrash) {
  Service s;
  const std::size_t n = 1000000;
  const std::vector<std::string> lines = {std::string(n, '['), std::string(n, '[') + std::string(n, ']'),
                                          [&] {
                                            std::string t;
                                            t.reserve(5 * n + n);
                                            for (std::size_t i = 0; i < n; ++i) t += "{\"a\":";
                                            t += "1";
                                            t.append(n, '}');
                                            return t;
                                          }()};
  for (const std::string& line : lines) {
    const json r = s.callRaw(line, 20000);
    ASSERT_TRUE(r.is_object()) << r.dump().substr(0, 200);
    EXPECT_TRUE(errorCode(r) == -32700 || errorCode(r) == -32600) << r.dump();
    EXPECT_TRUE(r["id"].is_null()) << r.dump();
    s.expectAlive();
  }
}

TEST(ServiceLimits, DepthBeyondTheLimitIsRefused) {
  {
    Service s;  // default depth 64
    const std::string deep =
        R"({"jsonrpc":"2.0","id":1,"method":"version","params":{"a":)" + std::string(100, '[') + std::string(100, ']') + "}}";
    const json r = s.callRaw(deep);
    EXPECT_TRUE(errorCode(r) == -32700 || errorCode(r) == -32600) << r.dump();
    EXPECT_TRUE(r["id"].is_null() || r["id"] == 1) << r.dump();
    s.expectAlive();
  }
  {
    Service s({"--max-depth", "8"});
    const json ok = s.call("jump", jumpParams(), "shallow");  // depth 3
    EXPECT_TRUE(ok.contains("result")) << ok.dump();
    const std::string deep =
        R"({"jsonrpc":"2.0","id":2,"method":"version","params":{"a":)" + std::string(20, '[') + std::string(20, ']') + "}}";
    const json r = s.callRaw(deep);
    EXPECT_TRUE(errorCode(r) == -32700 || errorCode(r) == -32600) << r.dump();
    s.expectAlive();
  }
}

TEST(ServiceLimits, NumbersOverflowingDoubleAreParseErrors) {
  Service s;
  json p = jumpParams();
  p["alpha_td"] = 12345.0;
  const std::string base = request("jump", p, 1).dump();
  for (const std::string& lit : std::vector<std::string>{"1e999", "-1e999", "1e309", "1" + std::string(400, '0')}) {
    SCOPED_TRACE(lit);
    std::string line = base;
    line.replace(line.find("12345.0"), 7, lit);
    expectCode(s.callRaw(line), -32700, nullptr);
  }
  expectCode(s.callRaw(R"({"jsonrpc":"2.0","id":1e999,"method":"version"})"), -32700, nullptr);
  s.expectAlive();
}

// A line refused for invalid UTF-8 is answered with its id when the id itself is readable (a
// pipelining client waits for that id, issue 14); an id holding the bad byte is not.
TEST(ServiceLimits, InvalidUtf8IsAParseError) {
  Service s;
  for (const std::string& bad : std::vector<std::string>{std::string("\xff"), std::string("\xc0\xaf"), std::string("\xed\xa0\x80"),
                                std::string("\xe2\x82"), std::string("a\x80z"), std::string("\xf8\x88\x80\x80\x80")}) {
    SCOPED_TRACE(json(std::vector<int>(bad.begin(), bad.end())).dump());
    expectCode(s.callRaw(R"({"jsonrpc":"2.0","id":"x)" + bad + R"(","method":"version"})"), -32700, nullptr);
    expectCode(s.callRaw(R"({"jsonrpc":"2.0","id":3,"method":"segment","params":{"terrain":{"name":")" + bad +
                         R"("}}})"),
               -32700, 3);
    expectCode(s.callRaw(R"({"jsonrpc":"2.0","method":"segment","params":{"terrain":{"name":")" + bad +
                         R"("}},"id":"after"})"),
               -32700, "after");
  }
  // Valid multi-byte UTF-8 is fine (and echoed).
  expectCode(s.callRaw("{\"jsonrpc\":\"2.0\",\"id\":\"\xc3\xa9\xe2\x82\xac\",\"method\":\"nope\"}"), -32601,
             "\xc3\xa9\xe2\x82\xac");
}

TEST(ServiceLimits, DuplicateKeysAreRefused) {
  Service s;
  struct Case {
    std::string line, key;
  };
  const std::string jump = request("jump", jumpParams(), 5).dump();
  auto inject = [&](const std::string& after, const std::string& dup) {
    std::string line = jump;
    line.insert(line.find(after) + after.size(), dup);
    return line;
  };
  const std::vector<Case> cases = {
      {R"({"jsonrpc":"2.0","id":5,"method":"version","method":"nope"})", "method"},
      {R"({"jsonrpc":"2.0","id":5,"id":6,"method":"version"})", "id"},
      {R"({"jsonrpc":"2.0","jsonrpc":"2.0","id":5,"method":"version"})", "jsonrpc"},
      {inject("\"params\":{", "\"alpha_td\":1.3,"), "alpha_td"},
      {inject("\"slip\":{", "\"k_over_m\":400,"), "k_over_m"},
      {inject("\"apex\":{", "\"vx\":2.5,"), "vx"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    const json r = s.callRaw(c.line);
    EXPECT_TRUE(errorCode(r) == -32600 || errorCode(r) == -32602) << r.dump();
    EXPECT_NE(errorText(r).find(c.key), std::string::npos) << "the error should name '" << c.key << "': " << r.dump();
    // Answered with the request's id (issue 14), unless the id is the duplicate.
    EXPECT_EQ(r["id"], c.key == "id" ? json(nullptr) : json(5)) << r.dump();
  }
  // A duplicate key and then a syntax error: the line is not JSON (-32700), not -32600.
  expectCode(s.callRaw(R"({"jsonrpc":"2.0","id":6,"method":"version","method":"x")"), -32700, nullptr);
  // The id after the duplicate is read too.
  const json late = s.callRaw(R"({"jsonrpc":"2.0","method":"version","method":"nope","id":"late"})");
  EXPECT_EQ(late["id"], "late") << late.dump();
  s.expectAlive();
}

// An object with very many keys: parsing stays linear (nlohmann's ordered DOM builder inserts
// each key by linear search, which made 200,000 keys take 25 s), a duplicate far into a large
// object is still found, and a huge array of small objects is fine. The generous timeout
// only guards against a hang; speed is measured by the load benchmark.
TEST(ServiceLimits, ObjectsWithManyKeysParseInLinearTime) {
  Service s;
  auto wideParams = [](int n, bool duplicate_last) {
    std::string p = "{";
    for (int i = 0; i < n; ++i) p += "\"k" + std::to_string(i) + "\":" + std::to_string(i) + ",";
    p += duplicate_last ? "\"k17\":0}" : "\"last\":0}";
    return p;
  };
  const int n = 400000 / SLIPSTEP_SLOWDOWN;
  {
    const json r = s.callRaw(R"({"jsonrpc":"2.0","id":1,"method":"jump","params":)" + wideParams(n, false) + "}",
                             60000);
    EXPECT_EQ(errorCode(r), -32602) << r.dump().substr(0, 300);  // parsed, then refused: no apex
    EXPECT_EQ(r["id"], 1);
  }
  {
    const json r = s.callRaw(R"({"jsonrpc":"2.0","id":2,"method":"jump","params":)" + wideParams(n, true) + "}",
                             60000);
    EXPECT_EQ(errorCode(r), -32600) << r.dump().substr(0, 300);
    EXPECT_NE(errorText(r).find("k17"), std::string::npos) << r.dump().substr(0, 300);
  }
  s.expectAlive();
}

// ====================================================================== cancel and time ==

/// Starts the slow plan, checks the service is busy with it, then cancels it and checks the
/// answer comes promptly.
void cancelSlowPlan(const json& id) {
  Service s;
  s.send(request("plan", slowPlanParams(30.0), id));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  s.expectAlive();  // responsive, and the plan has not answered yet
  ASSERT_FALSE(s.waitFor(id, 0)) << "the slow plan answered before it was cancelled";
  s.send(cancel(id));
  const auto t0 = Clock::now();
  auto r = s.waitFor(id, 5000);
  const double ms = msSince(t0);
  ASSERT_TRUE(r) << "no answer after $/cancelRequest";
  EXPECT_LT(ms, 500.0) << "cancel took " << ms << " ms";
  EXPECT_TRUE(isCancelledAnswer(*r)) << r->dump().substr(0, 500);
  EXPECT_EQ((*r)["id"].dump(), id.dump());
  s.expectAlive();
}

TEST(ServiceCancel, StringIdCancelsPromptly) { cancelSlowPlan("slow-1"); }
TEST(ServiceCancel, NumericIdCancelsPromptly) { cancelSlowPlan(77); }

TEST(ServiceTimeLimit, PlanAnswersWithinItsTimeLimit) {
  Service s;
  s.expectAlive();  // the process is up: time only the request
  s.send(request("plan", slowPlanParams(0.2), "tl"));
  const auto t0 = Clock::now();
  auto r = s.waitFor("tl", 5000);
  const double ms = msSince(t0);
  ASSERT_TRUE(r);
  EXPECT_LT(ms, 300.0) << "time_limit 0.2 s answered after " << ms << " ms";
  ASSERT_TRUE(r->contains("result")) << "a time limit is not an error: " << r->dump().substr(0, 300);
  EXPECT_TRUE((*r)["result"]["stats"].value("time_limit_hit", false)) << (*r)["result"]["stats"].dump();
}

// Plans that wait for a worker spend their budget waiting: with one worker and three plans
// of 0.3 s sent together, each is answered within 0.3 s of being sent (plus slack), not the
// third after 0.9 s, and the answer still shows the time limit the request asked for.
TEST(ServiceTimeLimit, QueuedPlansCountTheirTimeLimitFromArrival) {
  Service s({"--workers", "1"});
  s.expectAlive();
  const auto t0 = Clock::now();
  for (const char* id : {"q1", "q2", "q3"}) s.send(request("plan", slowPlanParams(0.3), id));
  for (const char* id : {"q1", "q2", "q3"}) {
    auto r = s.waitFor(id, 5000);
    ASSERT_TRUE(r) << id;
    const double ms = msSince(t0);
    EXPECT_LT(ms, 300.0 + 150.0 * SLIPSTEP_SLOWDOWN) << id << " answered " << ms << " ms after it was sent";
    ASSERT_TRUE(r->contains("result")) << r->dump().substr(0, 300);
    EXPECT_TRUE((*r)["result"]["stats"].value("time_limit_hit", false)) << id;
    EXPECT_DOUBLE_EQ((*r)["result"]["planner"]["time_limit"].get<double>(), 0.3) << id;
  }
  s.expectAlive();
}

// =========================================================================== concurrency ==

TEST(ServiceConcurrency, JumpIsAnsweredWhileALongPlanRuns) {
  Service s;
  s.send(request("plan", slowPlanParams(30.0), "long"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  double worst = 0.0;
  for (int i = 0; i < 5; ++i) {
    s.send(request("jump", jumpParams(), i));
    const auto t0 = Clock::now();
    auto r = s.waitFor(i, 5000);
    worst = std::max(worst, msSince(t0));
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->contains("result")) << r->dump();
  }
  // Blocked behind the plan, a jump would wait its 30 s; the allowance only absorbs a busy
  // machine (and the sanitizers' slowdown).
  EXPECT_LT(worst, 100.0 * SLIPSTEP_SLOWDOWN) << "a jump waited " << worst << " ms behind a plan";
  ASSERT_FALSE(s.waitFor("long", 0)) << "the long plan should still be running";
  s.send(cancel("long"));
  auto r = s.waitFor("long", 2000);
  ASSERT_TRUE(r);
  EXPECT_TRUE(isCancelledAnswer(*r)) << r->dump().substr(0, 300);
}

TEST(ServiceConcurrency, QuickPlanOvertakesASlowOne) {
  Service s({"--workers", "2"});
  s.send(request("plan", slowPlanParams(30.0), "slow"));
  s.send(request("plan", waterPlanParams(), "quick"));
  // Responses may come out of order: the quick plan must not wait for the slow one.
  auto q = s.next(5000);
  ASSERT_TRUE(q) << "the quick plan did not answer while the slow one ran";
  EXPECT_EQ((*q)["id"], "quick") << q->dump().substr(0, 300);
  EXPECT_TRUE(q->contains("result"));
  s.send(cancel("slow"));
  auto r = s.waitFor("slow", 2000);
  ASSERT_TRUE(r);
  EXPECT_TRUE(isCancelledAnswer(*r)) << r->dump().substr(0, 300);
}

// ============================================================================= lifecycle ==

TEST(ServiceLifecycle, EndOfInputExitsZero) {
  Service s;
  s.child().closeStdin();
  EXPECT_EQ(s.child().waitExit(2000), std::optional<int>(0)) << s.child().stderrText();
  EXPECT_FALSE(s.next(0)) << "output without input";
}

TEST(ServiceLifecycle, EndOfInputAnswersWhatWasAsked) {
  Service s;
  s.send(request("version", nullptr, 1));
  s.send(request("plan", waterPlanParams(), 2));
  s.send(request("jump", jumpParams(), 3));
  s.child().closeStdin();
  EXPECT_EQ(s.child().waitExit(5000), std::optional<int>(0)) << s.child().stderrText();
  std::set<int> ids;
  while (auto r = s.next(0)) ids.insert((*r)["id"].get<int>());
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3})) << "every request read before EOF is answered";
}

TEST(ServiceLifecycle, EndOfInputWithAPlanInFlight) {
  // EOF finishes or cancels the plan (time_limit 1 s: either way within 2 s); it is answered.
  Service s;
  s.send(request("plan", slowPlanParams(1.0), "inflight"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  s.child().closeStdin();
  const auto t0 = Clock::now();
  EXPECT_EQ(s.child().waitExit(2500), std::optional<int>(0)) << s.child().stderrText();
  EXPECT_LT(msSince(t0), 2000.0);
  auto r = s.waitFor("inflight", 0);
  ASSERT_TRUE(r) << "the plan in flight was not answered before exit";
}

TEST(ServiceLifecycle, ShutdownWithAPlanInFlight) {
  Service s;
  s.send(request("plan", slowPlanParams(1.0), "inflight"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  s.send(request("shutdown", nullptr, "bye"));
  const auto t0 = Clock::now();
  auto bye = s.waitFor("bye", 2000);
  ASSERT_TRUE(bye) << "shutdown not answered";
  EXPECT_TRUE(bye->contains("result")) << bye->dump();
  EXPECT_EQ(s.child().waitExit(2000), std::optional<int>(0)) << s.child().stderrText();
  EXPECT_LT(msSince(t0), 2000.0);
  auto r = s.waitFor("inflight", 0);
  ASSERT_TRUE(r) << "the plan in flight was not answered before exit";
}

TEST(ServiceLifecycle, LastLineWithoutNewlineIsStillARequest) {
  Service s;
  ASSERT_TRUE(s.child().sendRaw(request("version", nullptr, "last").dump()));
  s.child().closeStdin();
  EXPECT_EQ(s.child().waitExit(2000), std::optional<int>(0));
  auto r = s.waitFor("last", 0);
  ASSERT_TRUE(r) << "a final line without its newline was dropped";
}

// ================================================================================== soak ==

TEST(ServiceSoak, FiveThousandMixedLines) {
  Service s;
  std::mt19937 rng(20240611);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };

  // What each id must get: the codes allowed (0: a result) and whether id null may stand
  // in for it (the service could not trust the id of an invalid request).
  struct Expect {
    std::set<int> codes;
    bool may_be_null = false;
    bool seen = false;
  };
  std::map<std::string, Expect> by_id;
  int null_expected = 0, null_seen = 0, responses = 0, expected_responses = 0, next_id = 0;
  int failures = 0;  // keeps a broken service from printing 5,000 failures

  auto expectId = [&](const json& id, std::set<int> codes, bool may_be_null = false) {
    by_id[id.dump()] = Expect{std::move(codes), may_be_null, false};
    ++expected_responses;
  };
  auto account = [&](const json& r) {
    ++responses;
    if (r["id"].is_null()) {
      ++null_seen;
      if (errorCode(r) != -32700 && errorCode(r) != -32600 && failures++ < 10)
        ADD_FAILURE() << "null id with code " << errorCode(r) << ": " << r.dump().substr(0, 300);
      return;
    }
    auto it = by_id.find(r["id"].dump());
    if (it == by_id.end() || it->second.seen) {
      if (failures++ < 10) ADD_FAILURE() << "unexpected or repeated id: " << r.dump().substr(0, 300);
      return;
    }
    it->second.seen = true;
    if (!it->second.codes.count(errorCode(r)) && failures++ < 10)
      ADD_FAILURE() << "unexpected answer: " << r.dump().substr(0, 300);
  };
  auto drain = [&](int timeout_ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (responses < expected_responses) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      auto r = s.next(static_cast<int>(std::max<long long>(0, left)));
      if (!r) break;
      if (r->is_array())
        for (const json& e : *r) account(e);
      else
        account(*r);
    }
  };
  auto randomJump = [&] {
    json p = jumpParams();
    p["alpha_td"] = uniform(1.33, 1.44);
    p["apex"]["y"] = uniform(1.3, 1.5);
    p["apex"]["vx"] = uniform(1.6, 2.4);
    return p;
  };
  const json small_terrain = {{"format", "slipstep.terrain/1"},
                              {"profile", {{0.0, 0.0}, {3.0, 0.0}, {3.0, 0.1}, {6.0, 0.1}}},
                              {"forbidden", {{{"from", 1.0}, {"to", 1.5}, {"label", "hole"}}}}};
  const std::vector<std::string> jump_fields = {"alpha_td", "foothold_height", "apex", "apex.y", "apex.vx",
                                                "slip", "slip.k_over_m", "slip.l_k0", "l_to"};
  const std::vector<json> wrong = {"x", true, json::array({1}), json::object({{"a", 1}})};

  long rss_1000 = -1, rss_5000 = -1;
  const int kLines = 5000;
  for (int line_no = 1; line_no <= kLines; ++line_no) {
    const int kind = pick(100);
    const int id = ++next_id;
    std::string line;
    if (kind < 30) {  // a valid jump
      line = request("jump", randomJump(), id).dump();
      expectId(id, {0});
    } else if (kind < 40) {  // a wrong type in one field
      json p = randomJump();
      const std::string f = jump_fields[static_cast<std::size_t>(pick(static_cast<int>(jump_fields.size())))];
      // An object field gets a number instead of an object ({"a": 1} is a fine `slip`).
      const json& v = wrong[static_cast<std::size_t>(pick(4))];
      p[pointer(f)] = (f == "slip" || f == "apex") && v.is_object() ? json(5) : v;
      line = request("jump", p, "w" + std::to_string(id)).dump();
      expectId("w" + std::to_string(id), {-32602});
    } else if (kind < 52) {  // random bytes (never a newline), never valid JSON
      line = "#";
      const int n = 1 + pick(300);
      for (int i = 0; i < n; ++i) {
        char c = static_cast<char>(pick(256));
        line.push_back(c == '\n' ? ' ' : c);
      }
      ++null_expected;
      ++expected_responses;
    } else if (kind < 64) {  // truncated JSON
      const std::string full = request("jump", randomJump(), id).dump();
      line = full.substr(0, 1 + static_cast<std::size_t>(pick(static_cast<int>(full.size()) - 1)));
      ++null_expected;
      ++expected_responses;
    } else if (kind < 69) {  // unknown method
      line = request("jump_" + std::to_string(pick(10)), nullptr, id).dump();
      expectId(id, {-32601});
    } else if (kind < 74) {  // notifications
      line = pick(2) ? notification("jump", randomJump()).dump() : cancel(pick(1000)).dump();
    } else if (kind < 78) {  // invalid request with an id
      json r = request("version", nullptr, id);
      r["jsonrpc"] = "1.0";
      line = r.dump();
      expectId(id, {-32600}, true);
    } else if (kind < 83) {  // version
      line = request("version", nullptr, "v" + std::to_string(id)).dump();
      expectId("v" + std::to_string(id), {0});
    } else if (kind < 88) {  // segment
      line = request("segment", {{"terrain", small_terrain}}, id).dump();
      expectId(id, {0});
    } else if (kind < 91) {  // a batch: jump, notification, invalid element
      line = json::array({request("jump", randomJump(), id), notification("version"), 5}).dump();
      expectId(id, {0});
      ++null_expected;
      ++expected_responses;
    } else if (kind < 94) {  // duplicate key
      line = request("jump", randomJump(), id).dump();
      line.insert(line.find("\"params\":{") + 10, "\"alpha_td\":1.4,");
      expectId(id, {-32600, -32602});  // answered with its id, never null (issue 14)
    } else if (kind < 97) {  // overflowing number
      json p = randomJump();
      p["foothold_height"] = 0.125;
      line = request("jump", p, id).dump();
      line.replace(line.find("0.125"), 5, "1e999");
      ++null_expected;
      ++expected_responses;
    } else {  // too deep
      line = R"({"id":)" + std::to_string(id) + R"(,"jsonrpc":"2.0","method":"version","params":{"a":)" +
             std::string(200, '[') + std::string(200, ']') + "}}";
      expectId(id, {-32600, -32700}, true);
    }
    ASSERT_TRUE(s.child().send(line)) << "the service stopped reading at line " << line_no << "; stderr: "
                                      << s.child().stderrText().substr(0, 2000);
    drain(0);
    if (line_no == 1000 || line_no == kLines) {
      drain(kTimeoutMs);
      ASSERT_EQ(responses, expected_responses) << "responses missing after line " << line_no;
      (line_no == 1000 ? rss_1000 : rss_5000) = s.child().rssKb();
    }
  }
  // Account for invalid requests answered with id null, then compare.
  int null_standins = 0;
  for (const auto& [id, e] : by_id) {
    if (e.seen) continue;
    if (e.may_be_null)
      ++null_standins;
    else if (failures++ < 10)
      ADD_FAILURE() << "no response for id " << id;
  }
  EXPECT_EQ(null_seen, null_expected + null_standins);
  EXPECT_EQ(responses, expected_responses);
  s.expectAlive();
  RecordProperty("responses", responses);
  RecordProperty("rss_kb_at_1000", static_cast<int>(rss_1000));
  RecordProperty("rss_kb_at_5000", static_cast<int>(rss_5000));
  ASSERT_GT(rss_1000, 0);
  ASSERT_GT(rss_5000, 0);
  // ASan keeps freed memory in quarantine (256 MB by default): allow for it there.
  EXPECT_LT(rss_5000 - rss_1000, (SLIPSTEP_SLOWDOWN > 1 ? 300 : 50) * 1024) << "RSS grew from " << rss_1000 << " kB to " << rss_5000 << " kB";
  EXPECT_TRUE(s.child().running());
}

}  // namespace

// `execute`: the stored 3-link plan over 1 mm risers runs on the worker pool and answers a
// slipstep.execution/1 report with the stored report's status (MuJoCo: every step run, degraded
// on the apex speed); a tampered plan and a missing model name their field.
TEST(ServiceMethods, ExecuteTamaddoniRoughPlanRunsEveryStep) {
  Service s;
  json p = {{"plan", loadJson(dataPath("regression/tamaddoni3_rough.plan.json"))},
            {"model", dataPath("models/tamaddoni3.json")}};
  const json r = s.call("execute", p, 41, 20000 * SLIPSTEP_SLOWDOWN);  // the sanitizers slow the 10 steps ~30x
  ASSERT_TRUE(r.contains("result")) << r.dump().substr(0, 400);
  const json& rep = r["result"];
  EXPECT_EQ(rep.value("format", ""), "slipstep.execution/1");
  EXPECT_EQ(rep.value("status", ""), loadJson(dataPath("regression/tamaddoni3_rough.report.json")).value("status", "?"))
      << rep.value("message", "");
  EXPECT_EQ(rep["steps"].size(), p["plan"]["steps"].size());
  EXPECT_LT(rep["totals"]["max_foothold_error_rel_l0"].get<double>(), 0.02);

  json bad = p;
  bad["plan"]["steps"][1]["l_to"] = bad["plan"]["steps"][1]["l_to"].get<double>() + 1e-3;
  expectInvalidParams(s.call("execute", bad, 42), "plan.steps[1].l_to", "tampered l_to");
  // Without `model` the plan's own model is used; its file is relative to the plan's folder,
  // which the service does not know (it resolves against its working directory), so here it
  // is not found, and the error names the plan's field and says to give `model`.
  json nomodel = p;
  nomodel.erase("model");
  const json r43 = s.call("execute", nomodel, 43);
  expectInvalidParams(r43, "plan.model.file", "execute without model");
  EXPECT_NE(errorText(r43).find("give model"), std::string::npos) << r43.dump();
  json wrong = p;
  wrong["model"] = dataPath("models/nope.json");
  expectInvalidParams(s.call("execute", wrong, 44), "model", "missing model file");
  // Plan, execute, replan: the report lists a replan before every flight but the first.
  json replan = p;
  replan["replan"] = {{"horizon", 0.5}};
  replan["engine"] = "internal";
  const json r45 = s.call("execute", replan, 45, 20000 * SLIPSTEP_SLOWDOWN);
  ASSERT_TRUE(r45.contains("result")) << r45.dump().substr(0, 400);
  EXPECT_EQ(r45["result"]["replans"].size(), p["plan"]["steps"].size() - 1);
  replan["replan"] = {{"horizon", 0.1}};
  expectInvalidParams(s.call("execute", replan, 47), "replan.horizon", "replan horizon");
  replan["replan"] = {{"horizn", 1.0}};
  expectInvalidParams(s.call("execute", replan, 48), "replan.horizn", "replan typo");
  // The 3-link's foot clearance: 0 flies the plain profiles (no flight lifted); out of range
  // or not a number is refused naming the field.
  json plain = p;
  plain["engine"] = "internal";
  plain["foot_clearance"] = 0.0;
  const json r49 = s.call("execute", plain, 49, 20000 * SLIPSTEP_SLOWDOWN);
  ASSERT_TRUE(r49.contains("result")) << r49.dump().substr(0, 400);
  for (const json& st : r49["result"]["steps"]) EXPECT_EQ(st["flight_lift"], 0.0);
  plain["foot_clearance"] = 0.1;
  expectInvalidParams(s.call("execute", plain, 50), "foot_clearance", "foot clearance too large");
  plain["foot_clearance"] = "5 mm";
  expectInvalidParams(s.call("execute", plain, 51), "foot_clearance", "foot clearance not a number");
}

// `execute` on the 4-link (Guo): by SLIP synchronisation unless `guo_controller` is "gaits";
// the gaits are the stored ones found beside the model (data/gaits/guo4.gaits.json), so none is
// optimised; `gaits` names another library or false for none, and is refused for a robot that
// optimises no gaits.
TEST(ServiceMethods, ExecuteGuoPlanRebuildsTheStoredGaits) {
  Service s;
  json p = {{"plan", loadJson(dataPath("regression/guo4_flat.plan.json"))}, {"model", dataPath("models/guo4.json")}};
  // The default, the SLIP executor: the stored regression report's steps.
  const json rs = s.call("execute", p, 52, 60000 * SLIPSTEP_SLOWDOWN);
  ASSERT_TRUE(rs.contains("result")) << rs.dump().substr(0, 400);
  EXPECT_EQ(rs["result"].value("executor", ""), "guo_slip_synchronisation");
  EXPECT_EQ(rs["result"].value("status", ""), "tracked");
  EXPECT_EQ(rs["result"]["steps"], loadJson(dataPath("regression/guo4_flat.report.json"))["steps"])
      << "the stored report's steps";

  // The gaits, on the plan made inside their window (data/gaits/guo4_flat.plan.json).
  p["plan"] = loadJson(dataPath("gaits/guo4_flat.plan.json"));
  p["guo_controller"] = "gaits";
  const json r = s.call("execute", p, 46, 60000 * SLIPSTEP_SLOWDOWN);
  ASSERT_TRUE(r.contains("result")) << r.dump().substr(0, 400);
  const json& rep = r["result"];
  EXPECT_EQ(rep.value("executor", ""), "guo_shooting");
  EXPECT_EQ(rep["totals"]["gaits_optimised"], 0) << "a gait of this plan is not in data/gaits";

  json slip = p;
  slip["guo_controller"] = "pd";
  expectInvalidParams(s.call("execute", slip, 53), "guo_controller", "an unknown 4-link controller");
  slip["guo_controller"] = 1;
  expectInvalidParams(s.call("execute", slip, 54), "guo_controller", "a 4-link controller not a string");

  json bad = p;
  bad["gaits"] = 3;
  expectInvalidParams(s.call("execute", bad, 47), "gaits", "gaits of the wrong type");
  bad["gaits"] = true;
  expectInvalidParams(s.call("execute", bad, 48), "gaits", "gaits true");
  bad["gaits"] = dataPath("gaits/nope.json");
  expectInvalidParams(s.call("execute", bad, 49), "gaits", "a missing library");
  json t3 = {{"plan", loadJson(dataPath("regression/tamaddoni3_flat.plan.json"))},
             {"model", dataPath("models/tamaddoni3.json")},
             {"gaits", dataPath("gaits/guo4.gaits.json")}};
  expectInvalidParams(s.call("execute", t3, 50), "gaits", "a library for the 3-link");
}

// `execute` of a running plan on the 5-DOF biped (issues 9 and 16), answered on the worker
// pool: by default in MuJoCo, with `"engine": "internal"` in the home simulator; each gives
// the stored regression report of its engine (data/regression), and says which engine ran it.
TEST(ServiceMethods, ExecuteBipedRunningPlanGivesEachEnginesStoredReport) {
  Service s;
  json p = {{"plan", loadJson(dataPath("regression/garofalo5_flat.plan.json"))},
            {"model", dataPath("models/garofalo5.json")}};
  int id = 45;
  for (const char* engine : {"", "mujoco", "internal"}) {
    SCOPED_TRACE(engine);
    if (*engine) p["engine"] = engine;
    const json r = s.call("execute", p, id++, 60000 * SLIPSTEP_SLOWDOWN);
    ASSERT_TRUE(r.contains("result")) << r.dump().substr(0, 400);
    const json& rep = r["result"];
    const bool internal = std::string(engine) == "internal";
    const json stored = loadJson(dataPath(internal ? "regression/garofalo5_flat.internal.report.json"
                                                   : "regression/garofalo5_flat.report.json"));
    EXPECT_EQ(rep.value("executor", ""), "biped_running");
    EXPECT_EQ(rep["engine"]["name"], internal ? "internal" : "mujoco");
    if (!internal) {
      EXPECT_EQ(rep["engine"]["version"], "2.2.2");
      EXPECT_EQ(rep["engine"]["time_step"], 5e-4);
      EXPECT_EQ(rep["engine"]["parameters"]["cone"], "elliptic");
    }
    EXPECT_EQ(rep.value("status", ""), stored["status"]) << rep.value("message", "");
    EXPECT_EQ(rep["steps"], stored["steps"]) << "the stored report's steps";
  }
  p["engine"] = "bullet";
  expectInvalidParams(s.call("execute", p, id++), "engine", "an unknown engine");
}

// `walk` (issue 9): the template walk of Table I answers a slipstep.walk/1 result whose VLO
// crossings keep the energy (the SLIP is conservative) and repeat the fixed point it reports;
// bad fields are named.
TEST(ServiceMethods, WalkTemplateAnswersAndNamesBadFields) {
  Service s;
  json p = {{"controller", "slip"}, {"model", dataPath("models/garofalo5.json")}, {"steps", 4}};
  const json r = s.call("walk", p, 51, 20000);
  ASSERT_TRUE(r.contains("result")) << r.dump().substr(0, 400);
  const json& w = r["result"];
  EXPECT_EQ(w.value("format", ""), "slipstep.walk/1");
  EXPECT_EQ(w.value("status", ""), "walked");
  ASSERT_EQ(w["vlo"].size(), 4u);
  const double h = w["slip_fixed_point"]["height"].get<double>();
  for (const json& c : w["vlo"]) {
    EXPECT_NEAR(c["energy"].get<double>(), 824.0, 1e-6);
    EXPECT_NEAR(c["height"].get<double>(), h, 1e-8);
  }
  // The VLO state it starts from has that energy: m/2 v^2 + m g h + k/2 (l0 - h)^2 = E gives a
  // real speed (the fixed point is on the section).
  const double m = 80.0, g = 9.81, k = 15696.0;
  EXPECT_GT(824.0 - m * g * h - 0.5 * k * (1.0 - h) * (1.0 - h), 0.0);

  json bad = p;
  bad["controller"] = "teleport";
  expectInvalidParams(s.call("walk", bad, 52), "controller", "unknown controller");
  json nomodel = {{"controller", "feedback_linearisation"}};
  expectInvalidParams(s.call("walk", nomodel, 53), "model", "robot walk without model");
  json push = p;
  push["controller"] = "multi_priority";
  push["pushes"] = json::array({{{"t_start", 1.0}, {"duration", 0.1}, {"force", {1.0}}}});
  expectInvalidParams(s.call("walk", push, 54), "pushes[0].force", "force of one component");
  json typo = p;
  typo["stepz"] = 3;
  expectInvalidParams(s.call("walk", typo, 55), "stepz", "unknown field");
}
