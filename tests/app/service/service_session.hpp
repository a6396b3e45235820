#pragma once
/// \file
/// The client side of `slipstep serve` for the protocol tests: request documents, response
/// checks and a session (one service process through its pipes). Shared by the test files of
/// the service so each tests the protocol the same way.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"

#ifndef SLIPSTEP_BINARY
#error "SLIPSTEP_BINARY must name the slipstep executable"
#endif
#ifndef SLIPSTEP_DATA_DIR
#error "SLIPSTEP_DATA_DIR must name the data folder"
#endif

namespace slipstep::test::service {

using json = nlohmann::json;
using slipstep::test::ChildProcess;
using Clock = std::chrono::steady_clock;

inline constexpr int kTimeoutMs = 10000;  // generous: only a failing test ever waits this long
inline constexpr double kPi = 3.14159265358979323846;

inline double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline std::string dataPath(const std::string& rel) {
  return (std::filesystem::path(SLIPSTEP_DATA_DIR) / rel).lexically_normal().string();
}

inline json loadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return json::parse(in);
}

// ---- request documents --------------------------------------------------------------------

/// Piovan-Byl Fig 3 jump: flat ground, symmetric gait, l0 = 1 m.
inline json jumpParams() {
  json j = loadJson(dataPath("requests/jump_fig3.json"));
  j.erase("_comment");
  return j;
}

/// Piovan-Byl Fig 6 plan request with its terrain_file made absolute.
inline json fig6Params() {
  json j = loadJson(dataPath("requests/piovan_fig6.json"));
  j.erase("_comment");
  const std::filesystem::path rel = j.at("terrain_file").get<std::string>();
  j["terrain_file"] = (std::filesystem::path(SLIPSTEP_DATA_DIR) / "requests" / rel).lexically_normal().string();
  return j;
}

/// A plan that cannot finish in a test's lifetime: Algorithm 1 over the whole Fig 6 terrain with
/// the bounds open (every jump the closed form allows; the default bounds prune it to seconds).
inline json slowPlanParams(double time_limit) {
  json j = fig6Params();
  for (const char* b : {"actuator", "l_to", "alpha_td", "t_stance"}) j["slip"][b] = nullptr;
  j["planner"]["algorithm"] = "algorithm1";
  j["planner"].erase("horizon");
  j["planner"]["max_expansions"] = 1000000000;
  j["planner"]["time_limit"] = time_limit;
  return j;
}

/// A quick plan over the three ponds of water.json. From 1.4 m at 3 m/s the default bounds leave
/// the symmetric gait one step length on flat ground (it lands in the second pond): 1.3 m at
/// 2.5 m/s leaves several.
inline json waterPlanParams() {
  return {{"terrain_file", dataPath("terrains/water.json")},
          {"slip", {{"k_over_m", 100}, {"l_k0", 0.5}, {"l_act0", 0.5}}},
          {"start", {{"apex", {{"x", 0.8}, {"y", 1.3}, {"vx", 2.5}}}}},
          {"goal", {{"x", 19.0}}},
          {"planner", {{"algorithm", "graph"}, {"time_limit", 5.0}}}};
}

inline json request(const std::string& method, const json& params, const json& id) {
  json j = {{"jsonrpc", "2.0"}, {"method", method}, {"id", id}};
  if (!params.is_null()) j["params"] = params;
  return j;
}

inline json notification(const std::string& method, const json& params = nullptr) {
  json j = {{"jsonrpc", "2.0"}, {"method", method}};
  if (!params.is_null()) j["params"] = params;
  return j;
}

inline json cancel(const json& id) { return notification("$/cancelRequest", {{"id", id}}); }

// ---- response checks ----------------------------------------------------------------------

/// One JSON-RPC 2.0 response object: "jsonrpc": "2.0", an id (number, string or null), and
/// exactly one of result / error; an error has an integer code and a message a person can
/// read; -32602 carries data {"field", "rule"}.
inline ::testing::AssertionResult wellFormed(const json& r) {
  if (!r.is_object()) return ::testing::AssertionFailure() << "not an object: " << r.dump();
  if (!r.contains("jsonrpc") || r["jsonrpc"] != "2.0")
    return ::testing::AssertionFailure() << "no \"jsonrpc\": \"2.0\": " << r.dump();
  // The service's own notifications ($/progress of a campaign): a method and params, no id.
  if (r.contains("method") && !r.contains("id")) {
    // {token, value: {done, total, message}}, as LSP's $/progress.
    if (r["method"] == "$/progress" && r.contains("params") && r["params"].is_object() &&
        r["params"].contains("token") && r["params"].contains("value") && r["params"]["value"].is_object())
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "a notification other than $/progress: " << r.dump();
  }
  if (!r.contains("id")) return ::testing::AssertionFailure() << "no id: " << r.dump();
  const json& id = r["id"];
  if (!id.is_null() && !id.is_string() && !id.is_number())
    return ::testing::AssertionFailure() << "id of a bad type: " << r.dump();
  if (r.contains("result") == r.contains("error"))
    return ::testing::AssertionFailure() << "not exactly one of result / error: " << r.dump();
  if (r.contains("error")) {
    const json& e = r["error"];
    if (!e.is_object() || !e.contains("code") || !e["code"].is_number_integer())
      return ::testing::AssertionFailure() << "error without an integer code: " << r.dump();
    if (!e.contains("message") || !e["message"].is_string() || e["message"].get<std::string>().empty())
      return ::testing::AssertionFailure() << "error without a message: " << r.dump();
    if (e["code"] == -32602) {
      if (!e.contains("data") || !e["data"].is_object() || !e["data"].contains("field") ||
          !e["data"]["field"].is_string() || !e["data"].contains("rule") || !e["data"]["rule"].is_string() ||
          e["data"]["rule"].get<std::string>().empty())
        return ::testing::AssertionFailure() << "-32602 without data {field, rule}: " << r.dump();
    }
  }
  return ::testing::AssertionSuccess();
}

inline int errorCode(const json& r) { return r.contains("error") ? r["error"]["code"].get<int>() : 0; }

inline std::string errorField(const json& r) {
  if (!r.contains("error") || !r["error"].contains("data") || !r["error"]["data"].is_object() ||
      !r["error"]["data"].contains("field") || !r["error"]["data"]["field"].is_string())
    return "";
  return r["error"]["data"]["field"].get<std::string>();
}

/// The error text a person (or a test) can search: message plus data.
inline std::string errorText(const json& r) {
  if (!r.contains("error")) return "";
  std::string s = r["error"].value("message", "");
  if (r["error"].contains("data")) s += " " + r["error"]["data"].dump();
  return s;
}

inline bool isCancelledAnswer(const json& r) {
  if (errorCode(r) == -32800) return true;
  return r.contains("result") && r["result"].is_object() && r["result"].contains("stats") &&
         r["result"]["stats"].value("cancelled", false) == true;
}

// ---- a service session --------------------------------------------------------------------

/// One `slipstep serve` process and the client side of the protocol. Responses that arrive
/// while the test waits for another id are kept, in order, for later.
class Service {
 public:
  explicit Service(const std::vector<std::string>& extra = {}) : child_(SLIPSTEP_BINARY, args(extra)) {}

  ChildProcess& child() { return child_; }

  void sendLine(std::string_view line) { EXPECT_TRUE(child_.send(line)) << "the service stopped reading"; }
  void send(const json& j) { sendLine(j.dump()); }

  /// The next output line parsed (a response object or a batch array), checked to be
  /// well formed; nullopt if nothing arrives within `timeout_ms`.
  std::optional<json> next(int timeout_ms = kTimeoutMs) {
    if (!held_.empty()) {
      json j = std::move(held_.front());
      held_.erase(held_.begin());
      return j;
    }
    return readParsed(timeout_ms);
  }

  /// The response whose id equals `id` (a single response, not inside a batch).
  std::optional<json> waitFor(const json& id, int timeout_ms = kTimeoutMs) {
    for (auto it = held_.begin(); it != held_.end(); ++it)
      if (it->is_object() && it->contains("id") && (*it)["id"] == id) {
        json j = std::move(*it);
        held_.erase(it);
        return j;
      }
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      auto j = readParsed(static_cast<int>(std::max<long long>(0, left)));
      if (!j) return std::nullopt;
      if (j->is_object() && j->contains("id") && (*j)["id"] == id) return j;
      held_.push_back(std::move(*j));
    }
  }

  /// Sends a request and returns its response (a failure and null on timeout).
  json call(const std::string& method, const json& params, const json& id = 1, int timeout_ms = kTimeoutMs) {
    send(request(method, params, id));
    auto r = waitFor(id, timeout_ms);
    if (!r) {
      ADD_FAILURE() << "no response to " << method << " id " << id.dump() << " within " << timeout_ms
                    << " ms; stderr: " << child_.stderrText();
      return nullptr;
    }
    return *r;
  }

  /// Sends a raw line and returns the next output line (for requests without a usable id).
  json callRaw(std::string_view line, int timeout_ms = kTimeoutMs) {
    sendLine(line);
    auto r = next(timeout_ms);
    if (!r) {
      ADD_FAILURE() << "no response to a " << line.size() << "-byte line: " << line.substr(0, 200);
      return nullptr;
    }
    return *r;
  }

  /// Checks that the service still answers `version` (and nothing else is pending).
  void expectAlive(const json& id = "alive") {
    const json r = call("version", nullptr, id);
    EXPECT_TRUE(r.contains("result")) << r.dump();
  }

  /// Checks that no output line arrives within `ms`.
  void expectSilence(int ms) {
    if (auto j = next(ms)) ADD_FAILURE() << "unexpected output: " << j->dump();
  }

 private:
  // The tests name files in the data folder and the temporary directory: both are data
  // roots unless a test gives its own.
  static std::vector<std::string> args(const std::vector<std::string>& extra) {
    std::vector<std::string> a{"serve"};
    a.insert(a.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--data-root") == extra.end())
      for (const std::string& root : {std::string(SLIPSTEP_DATA_DIR), std::filesystem::temp_directory_path().string()}) {
        a.push_back("--data-root");
        a.push_back(root);
      }
    return a;
  }

  std::optional<json> readParsed(int timeout_ms) {
    for (;;) {
      auto line = child_.readLine(timeout_ms);
      if (!line) return std::nullopt;
      json j;
      try {
        j = json::parse(*line);
      } catch (const json::exception& e) {
        ADD_FAILURE() << "output line is not JSON (" << e.what() << "): " << line->substr(0, 300);
        continue;
      }
      if (j.is_array()) {
        EXPECT_FALSE(j.empty()) << "an empty batch response line";
        for (const json& r : j) EXPECT_TRUE(wellFormed(r));
      } else {
        EXPECT_TRUE(wellFormed(j));
      }
      return j;
    }
  }

  ChildProcess child_;
  std::vector<json> held_;
};

inline void expectCode(const json& r, int code, const json& id) {
  ASSERT_TRUE(r.is_object()) << r.dump();
  EXPECT_EQ(errorCode(r), code) << r.dump();
  EXPECT_EQ(r["id"].dump(), id.dump()) << r.dump();
}

/// An error `code`, naming `field` in error.data.field.
inline void expectInvalidParams(const json& r, const std::string& field, const std::string& context) {
  ASSERT_TRUE(r.is_object()) << context << ": " << r.dump();
  EXPECT_EQ(errorCode(r), -32602) << context << ": " << r.dump();
  EXPECT_EQ(errorField(r), field) << context << ": " << r.dump();
}

}  // namespace slipstep::test::service
