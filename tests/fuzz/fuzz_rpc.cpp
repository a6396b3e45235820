// libFuzzer target for the JSON-RPC line handler (`RpcService::handleLine`), run synchronously
// (workers = 0). The input is split on '\n' and each piece is fed as one line; after each line
// the responses it produced are checked against what the protocol makes certain:
//   - nothing escapes handleLine (it promises never to throw);
//   - every response line is one line of JSON: an object {"jsonrpc":"2.0", "id", exactly one
//     of result/error}, or (for a batch) a non-empty array of such objects;
//   - a line that is not a batch gets at most one response; a line nlohmann cannot parse gets
//     no result; a valid notification gets nothing;
//   - a request whose "id" is a number or a string, in a short shallow line without
//     duplicate keys, gets exactly one response carrying that id;
//   - a line the fast jump reader takes (app/service/plain_jump.hpp) is answered with exactly
//     the bytes a service without the fast path writes for it.
// What the service does with duplicate keys, depth and line limits is its own business: the
// expectations are computed here independently with nlohmann::json and stay lenient wherever
// the two could legitimately differ.
//
// The slow methods (plan, segment, experiment, execute, walk, campaign) must stay cheap or the
// fuzzer spends its time computing: ServiceOptions::max_plan_time caps each plan at
// kFuzzTimeLimit and the server's time cap (max_time) stops any other method at kFuzzMaxTime,
// the service's own mechanism; at most kSlowBudget slow calls run per input. Files resolve
// only under the working directory (scripts/fuzz.sh runs from the repository, so the seeds
// name data/...) and a temporary folder a campaign's `out` is pointed at; a `terrain_file` or
// `model` naming a device is rewritten (parsing the line here and re-serialising it), since
// the data root could hold one only by accident, but /dev/zero would hang the fuzzer.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "service/plain_jump.hpp"
#include "service/rpc_service.hpp"

namespace {

using Json = nlohmann::ordered_json;
using slipstep::app::RpcService;
using slipstep::app::ServiceOptions;

// An input's slow calls cost at most kSlowBudget x kFuzzMaxTime (0.2 s). With 16 calls of up to
// 0.25 s a recorded run's corpus drifted to inputs full of valid slow calls and its rate fell
// from 340 to 20 executions per second per worker after 800,000: the fuzzer spent its time
// planning, not exploring the protocol.
constexpr double kFuzzTimeLimit = 0.02;     // s, per plan request
constexpr double kFuzzMaxTime = 0.05;       // s, per request of any other slow method
constexpr int kSlowBudget = 4;              // slow calls per fuzz input
constexpr std::size_t kMaxLine = 1u << 20;  // service line limit in the fuzzer
constexpr std::size_t kMaxBatch = 16;       // service batch limit in the fuzzer
constexpr int kShallow = 30;                // depth below which the id must round-trip
constexpr int kMaxParseDepth = 200;         // deeper lines are not parsed here at all

const std::string* g_line = nullptr;      // for the failure message
const std::string* g_response = nullptr;  // idem

[[noreturn]] void fail(const char* what, int src_line) {
  std::fprintf(stderr, "fuzz_rpc: check failed (fuzz_rpc.cpp:%d): %s\n", src_line, what);
  if (g_line) std::fprintf(stderr, "  input line (%zu bytes): %.2000s\n", g_line->size(), g_line->c_str());
  if (g_response) std::fprintf(stderr, "  response: %.2000s\n", g_response->c_str());
  __builtin_trap();
}
#define FUZZ_CHECK(cond)                 \
  do {                                   \
    if (!(cond)) fail(#cond, __LINE__);  \
  } while (false)

/// Maximum nesting of [ and { outside strings (a byte scan, independent of any parser).
int nestingDepth(std::string_view s) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : s) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

struct Parsed {
  bool ok = false;
  bool duplicate_keys = false;
  Json value;
};

Parsed parseLine(std::string_view line) {
  Parsed p;
  std::vector<std::set<std::string>> keys;
  const Json::parser_callback_t on_event = [&](int, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start: keys.emplace_back(); break;
      case Json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!keys.empty() && parsed.is_string() && !keys.back().insert(parsed.get<std::string>()).second)
          p.duplicate_keys = true;
        break;
      default: break;
    }
    return true;
  };
  try {
    p.value = Json::parse(line, on_event);
    p.ok = true;
  } catch (const Json::exception&) {
    p.ok = false;
  }
  return p;
}

bool isValidId(const Json& id) { return id.is_number() || id.is_string(); }

/// A well-formed notification: nothing about it may make the service answer.
bool isNotification(const Json& j) {
  if (!j.is_object() || j.contains("id")) return false;
  for (const auto& [key, value] : j.items())
    if (key != "jsonrpc" && key != "method" && key != "params") return false;
  if (!j.contains("jsonrpc") || j["jsonrpc"] != "2.0") return false;
  if (!j.contains("method") || !j["method"].is_string()) return false;
  if (j.contains("params") && !j["params"].is_object() && !j["params"].is_array()) return false;
  return true;
}

bool isSlowCall(const Json& j) {
  if (!j.is_object() || !j.contains("method") || !j["method"].is_string()) return false;
  const std::string m = j["method"].get<std::string>();
  return m == "plan" || m == "segment" || m == "experiment" || m == "execute" || m == "walk" || m == "campaign";
}

/// The folder a campaign's `out` is rewritten to (under the fuzzer's second data root).
const std::string& fuzzOutDir() {
  static const std::string dir =
      (std::filesystem::temp_directory_path() / ("slipstep-fuzz-out-" + std::to_string(::getpid()))).string();
  return dir;
}

/// Makes one slow request harmless; true if it changed anything.
bool tameParams(Json& params) {
  if (!params.is_object()) return false;
  bool changed = false;
  for (const char* key : {"terrain_file", "model", "campaign_file", "gaits"}) {
    if (!params.contains(key) || !params[key].is_string()) continue;
    const std::string f = params[key].get<std::string>();
    // Also relative spellings (../../dev/zero); an ordinary file name rarely contains these.
    if (f.find("dev") != std::string::npos || f.find("proc") != std::string::npos ||
        f.find("sys") != std::string::npos) {
      params[key] = "/nonexistent/file.json";
      changed = true;
    }
  }
  if (params.contains("campaign") || params.contains("campaign_file")) {  // its runs go to the fuzz folder
    params["out"] = fuzzOutDir();
    params.erase("jobs");
    changed = true;
  }
  return changed;
}

bool tameCall(Json& call, int& slow) {
  if (!isSlowCall(call)) return false;
  ++slow;
  if (!call.contains("params")) return false;
  Json& params = call["params"];
  bool changed = tameParams(params);
  if (params.is_array())
    for (Json& p : params) changed = tameParams(p) || changed;
  return changed;
}

/// Checks one response object; returns its id.
Json checkResponseObject(const Json& r) {
  FUZZ_CHECK(r.is_object());
  FUZZ_CHECK(r.contains("jsonrpc") && r["jsonrpc"] == "2.0");
  FUZZ_CHECK(r.contains("result") != r.contains("error"));
  FUZZ_CHECK(r.contains("id"));
  const Json& id = r["id"];
  FUZZ_CHECK(id.is_null() || isValidId(id));
  if (r.contains("error")) {
    const Json& e = r["error"];
    FUZZ_CHECK(e.is_object());
    FUZZ_CHECK(e.contains("code") && (e["code"].is_number_integer() || e["code"].is_number_unsigned()));
    FUZZ_CHECK(e.contains("message") && e["message"].is_string());
    if (e["code"] == slipstep::app::rpc_error::kInvalidParams) {
      FUZZ_CHECK(e.contains("data") && e["data"].is_object());
      FUZZ_CHECK(e["data"].contains("field") && e["data"]["field"].is_string());
      FUZZ_CHECK(e["data"].contains("rule") && e["data"]["rule"].is_string());
    }
  }
  return id;
}

/// A `$/progress` notification (a request carried params.progress_token): checked for its
/// shape and not counted as a response.
bool isProgressLine(const std::string& text) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception&) {
    return false;
  }
  if (!j.is_object() || !j.contains("method") || j.contains("id")) return false;
  g_response = &text;
  FUZZ_CHECK(j["method"] == "$/progress");
  FUZZ_CHECK(j.contains("params") && j["params"].is_object() && j["params"].contains("token"));
  const Json& v = j["params"]["value"];
  FUZZ_CHECK(v.is_object() && v["done"].is_number_unsigned() && v["total"].is_number_unsigned() && v["message"].is_string());
  g_response = nullptr;
  return true;
}

struct ResponseLine {
  bool is_batch = false;
  bool has_result = false;
  std::vector<Json> ids;
};

ResponseLine checkResponseLine(const std::string& text) {
  g_response = &text;
  FUZZ_CHECK(text.find('\n') == std::string::npos);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception&) {
    fail("response line is not JSON", __LINE__);
  }
  ResponseLine out;
  if (j.is_array()) {
    out.is_batch = true;
    FUZZ_CHECK(!j.empty());
    for (const Json& r : j) {
      out.ids.push_back(checkResponseObject(r));
      out.has_result = out.has_result || r.contains("result");
    }
  } else {
    out.ids.push_back(checkResponseObject(j));
    out.has_result = j.contains("result");
  }
  g_response = nullptr;
  return out;
}

bool startsWithBracket(std::string_view line) {
  const auto pos = line.find_first_not_of(" \t\r");
  return pos != std::string_view::npos && line[pos] == '[';
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);

  std::vector<std::string> out;
  ServiceOptions options;
  options.workers = 0;
  options.limits.max_line = kMaxLine;
  options.limits.max_batch = kMaxBatch;
  options.max_plan_time = kFuzzTimeLimit;
  options.max_time = kFuzzMaxTime;
  options.data_roots = {".", std::filesystem::temp_directory_path().string()};
  std::filesystem::create_directories(fuzzOutDir());

  try {
    RpcService service(options, [&out](const std::string& line) { out.push_back(line); });
    std::vector<std::string> general_out;
    ServiceOptions general_options = options;
    general_options.limits.plain_jump = 0;
    RpcService general(general_options, [&general_out](const std::string& line) { general_out.push_back(line); });
    int plans = 0;
    std::size_t begin = 0;
    while (begin <= input.size() && !service.shutdownRequested()) {
      std::size_t end = input.find('\n', begin);
      if (end == std::string_view::npos) end = input.size();
      const std::string line(input.substr(begin, end - begin));
      begin = end + 1;
      g_line = &line;

      // Independent expectations for this line.
      const int depth = nestingDepth(line);
      Parsed parsed;
      if (depth <= kMaxParseDepth) parsed = parseLine(line);
      const bool shallow = parsed.ok && depth < kShallow && line.size() < kMaxLine && !parsed.duplicate_keys;

      std::string fed = line;
      if (parsed.ok) {
        Json copy = parsed.value;
        int line_plans = 0;
        bool changed = false;
        if (copy.is_array()) {
          for (Json& call : copy) changed = tameCall(call, line_plans) || changed;
        } else {
          changed = tameCall(copy, line_plans);
        }
        if (plans + line_plans > kSlowBudget) break;  // keep one input well under -timeout
        plans += line_plans;
        if (changed) fed = copy.dump(-1, ' ', false, Json::error_handler_t::replace);
      }

      const std::size_t before = out.size();
      try {
        service.handleLine(fed);
        service.drain();
      } catch (...) {
        fail("exception escaped handleLine/drain", __LINE__);
      }

      slipstep::app::PlainJump plain;
      if (fed.size() <= options.limits.plain_jump && slipstep::app::readPlainJump(fed, plain)) {
        general_out.clear();
        general.handleLine(fed);
        general.drain();
        FUZZ_CHECK(std::vector<std::string>(out.begin() + static_cast<std::ptrdiff_t>(before), out.end()) == general_out);
      }

      std::vector<ResponseLine> responses;
      for (std::size_t i = before; i < out.size(); ++i)
        if (!isProgressLine(out[i])) responses.push_back(checkResponseLine(out[i]));
      const std::size_t n = responses.size();

      if (!startsWithBracket(line)) {
        FUZZ_CHECK(n <= 1);
        for (const ResponseLine& r : responses) FUZZ_CHECK(!r.is_batch);
      }
      if (!parsed.ok && depth <= kMaxParseDepth) {
        // Not JSON to nlohmann: nothing can have run, so at most an error comes back.
        FUZZ_CHECK(n <= 1);
        for (const ResponseLine& r : responses) FUZZ_CHECK(!r.has_result);
      }
      if (!parsed.ok) continue;
      const Json& v = parsed.value;

      if (!v.is_object() && !v.is_array()) {
        FUZZ_CHECK(n <= 1);
        for (const ResponseLine& r : responses) FUZZ_CHECK(!r.has_result);
      }
      if (v.is_object() && shallow) {
        if (isNotification(v)) FUZZ_CHECK(n == 0);
        if (v.contains("id") && isValidId(v["id"])) {
          FUZZ_CHECK(n == 1);
          FUZZ_CHECK(responses[0].ids.size() == 1);
          FUZZ_CHECK(responses[0].ids[0] == v["id"]);
        }
      }
      if (v.is_array() && shallow) {
        std::size_t answers = 0;
        for (const ResponseLine& r : responses) answers += r.ids.size();
        FUZZ_CHECK(answers <= std::max<std::size_t>(v.size(), 1));
        bool all_notifications = !v.empty() && v.size() <= kMaxBatch;
        for (const Json& call : v) all_notifications = all_notifications && isNotification(call);
        if (all_notifications) FUZZ_CHECK(n == 0);
        // Every id answered is null or one of the batch's ids.
        for (const ResponseLine& r : responses) {
          for (const Json& id : r.ids) {
            if (id.is_null()) continue;
            bool known = false;
            for (const Json& call : v)
              known = known || (call.is_object() && call.contains("id") && call["id"] == id);
            FUZZ_CHECK(known);
          }
        }
      }
    }
    g_line = nullptr;
    const std::size_t answered = out.size();
    service.drain();
    service.shutdown();
    // Synchronous: every answer came during its own line; nothing may be left over.
    FUZZ_CHECK(out.size() == answered);
  } catch (...) {
    fail("exception escaped the service (construction, drain or shutdown)", __LINE__);
  }
  return 0;
}
