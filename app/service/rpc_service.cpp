#include "rpc_service.hpp"
#include "jobs/jobs.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_set>
#include <vector>

#include <unistd.h>
#include <cerrno>

#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/walk_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/json_writer.hpp>
#include <slipstep/io/plan_codec.hpp>

#include <slipstep/common/strict_fields.hpp>

namespace slipstep::app {

using io::Json;
namespace {

using Clock = std::chrono::steady_clock;

// An experiment runs to its end (runExperiment takes no stop flag): its length is bounded.
constexpr int kMaxServiceExperimentSteps = 10000;

// ---------------------------------------------------------------------------------------
// Parsing with limits, in one SAX pass that bounds the nesting depth and refuses duplicate
// keys while it builds the DOM: the DOM's destructor, copy and dump recurse, so a million
// nested brackets must never become one.
//
// The DOM is built here rather than by nlohmann's json_sax_dom_parser because that one
// inserts each key with ordered_map::operator[], a linear search: an object with n keys
// costs O(n^2) (200,000 keys took 25 s). This builder has already checked each key (a duplicate
// is recorded as the line's error, and kept only to read the id), so it appends to the ordered
// map's vector directly; keys are checked by a scan while an
// object is small and by a hash set once it grows, so parsing is linear in the input.

class LimitSax : public nlohmann::json_sax<Json> {
 public:
  LimitSax(int max_depth, Json& result) : max_depth_(max_depth), root_(result) {}
  std::string error;
  int code = rpc_error::kParseError;
  bool id_ambiguous = false;  ///< the top-level object has "id" twice

  bool null() override { return add(nullptr); }
  bool boolean(bool v) override { return add(v); }
  bool number_integer(number_integer_t v) override { return add(v); }
  bool number_unsigned(number_unsigned_t v) override { return add(v); }
  bool number_float(number_float_t v, const string_t&) override { return add(v); }
  bool string(string_t& v) override { return add(std::move(v)); }
  bool binary(binary_t& v) override { return add(Json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool key(string_t& k) override {
    Frame& f = stack_.back();
    const auto& obj = f.value->get_ref<const Json::object_t&>();
    bool duplicate = false;
    if (!f.keys && obj.size() < kScanKeys) {
      for (const auto& kv : obj) duplicate = duplicate || kv.first == k;
    } else {
      if (!f.keys) {
        f.keys = std::make_unique<std::unordered_set<std::string>>();
        for (const auto& kv : obj) f.keys->insert(kv.first);
      }
      duplicate = !f.keys->insert(k).second;
    }
    if (duplicate) {
      // Refused, but the parse goes on so that the request's id can still be read and the
      // error answered with it (a pipelining client waits for that id). The duplicate is
      // appended (find() sees the first); an id that is itself duplicated is not readable.
      if (error.empty()) {
        error = "duplicate key \"" + k + "\" in an object";
        code = rpc_error::kInvalidRequest;
      }
      if (stack_.size() == 1 && k == "id") id_ambiguous = true;
    }
    key_ = std::move(k);
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& ex) override {
    error = "not valid JSON at byte " + std::to_string(position) + ": " + ex.what();
    code = rpc_error::kParseError;  // even after a duplicate key: the line is not JSON
    return false;
  }

 private:
  static constexpr std::size_t kScanKeys = 16;
  struct Frame {
    Json* value;
    std::unique_ptr<std::unordered_set<std::string>> keys;  // once the object is large
  };

  // Places a value in the open container (or as the root) and returns where it went.
  template <class V>
  Json* place(V&& v) {
    if (stack_.empty()) {
      root_ = Json(std::forward<V>(v));
      return &root_;
    }
    Json& top = *stack_.back().value;
    if (top.is_array()) {
      auto& a = top.get_ref<Json::array_t&>();
      a.emplace_back(std::forward<V>(v));
      return &a.back();
    }
    // The key was checked in key(): append without ordered_map's linear search.
    auto& obj = top.get_ref<Json::object_t&>();
    obj.Container::emplace_back(std::move(key_), Json(std::forward<V>(v)));
    return &obj.back().second;
  }
  template <class V>
  bool add(V&& v) {
    place(std::forward<V>(v));
    return true;
  }
  bool open(Json container) {
    if (static_cast<int>(stack_.size()) >= max_depth_) {
      error = "JSON nested deeper than " + std::to_string(max_depth_) + " levels";
      code = rpc_error::kInvalidRequest;
      return false;
    }
    // Safe to keep the pointer: a container's address changes only when its parent grows,
    // and a parent does not grow while one of its children is open.
    stack_.push_back({place(std::move(container)), nullptr});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  int max_depth_;
  Json& root_;
  std::string key_;
  std::vector<Frame> stack_;
};

struct Parsed {
  bool ok = false;
  Json value;
  int code = rpc_error::kParseError;
  std::string error;
  Json id;  ///< when !ok: the request's id if it could still be read (else null)
};

// A JSON-RPC id: a string or a number (null and anything else: not an id to answer with).
Json readableId(const Json& doc) {
  if (!doc.is_object()) return nullptr;
  const auto it = doc.find("id");
  if (it == doc.end() || !(it->is_string() || it->is_number())) return nullptr;
  return *it;
}

// `line` with every byte that is not part of well-formed UTF-8 replaced by '?': only to read
// the id of a line that is refused for its invalid UTF-8.
std::string replaceInvalidUtf8(std::string_view line, char replacement) {
  std::string out;
  out.reserve(line.size());
  for (std::size_t i = 0; i < line.size();) {
    const auto c = static_cast<unsigned char>(line[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = n > 0 && i + n <= line.size() && !(n == 2 && c < 0xC2) && !(n == 4 && c > 0xF4);
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(line[i + k]) & 0xC0) == 0x80;
    if (ok && n == 3) {  // no overlong forms, no surrogates
      const auto c1 = static_cast<unsigned char>(line[i + 1]);
      ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);
    }
    if (ok && n == 4) {
      const auto c1 = static_cast<unsigned char>(line[i + 1]);
      ok = !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90);
    }
    if (ok) out.append(line.substr(i, n)), i += n;
    else out += replacement, ++i;
  }
  return out;
}

Parsed parseOnce(std::string_view line, int max_depth) {
  Parsed out;
  try {
    Json value;
    LimitSax sax(max_depth, value);
    const bool parsed = Json::sax_parse(line.begin(), line.end(), &sax);
    if (!parsed || !sax.error.empty()) {
      out.code = sax.code;
      out.error = sax.error.empty() ? "not valid JSON" : sax.error;
      // A whole document refused for a duplicate key still says its id, unless the id is the
      // duplicate. A partial DOM may be deep only up to max_depth: safe to destroy.
      if (parsed && !sax.id_ambiguous) out.id = readableId(value);
      return out;
    }
    out.value = std::move(value);
    out.ok = true;
  } catch (const std::exception& e) {
    out.error = std::string("not valid JSON: ") + e.what();
  }
  return out;
}

Parsed parseLimited(std::string_view line, int max_depth) {
  Parsed out = parseOnce(line, max_depth);
  if (out.ok || out.code != rpc_error::kParseError) return out;
  // Refused as JSON: if only its UTF-8 is at fault, the id is still readable (the answer is the
  // parse error all the same). Repaired with two different bytes: an id that differs between
  // them held an invalid byte itself and is not the client's id.
  const std::string a = replaceInvalidUtf8(line, '?');
  if (a == line) return out;
  const Parsed pa = parseOnce(a, max_depth), pb = parseOnce(replaceInvalidUtf8(line, '!'), max_depth);
  if (pa.ok && pb.ok) {
    const Json ia = readableId(pa.value), ib = readableId(pb.value);
    if (ia == ib) out.id = ia;
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Responses. Serialisation replaces invalid UTF-8 (a string in an error message can come
// from the input), so no input can make it throw; dump without indent has no raw newline.

std::string serialise(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Envelopes are built by emplacing: an initializer list of Json would deep-copy the result.
Json envelope(const Json& id, const char* member, Json body) {
  Json r = Json::object();
  auto& m = r.get_ref<Json::object_t&>();
  m.reserve(3);
  m.emplace("jsonrpc", "2.0");
  m.emplace("id", Json(id));
  m.emplace(member, std::move(body));
  return r;
}

Json errorResponse(const Json& id, int code, const std::string& message, Json data = nullptr) {
  Json err = {{"code", code}, {"message", message}};
  if (!data.is_null()) err["data"] = std::move(data);
  return envelope(id, "error", std::move(err));
}

Json resultResponse(const Json& id, Json result) { return envelope(id, "result", std::move(result)); }

// A method's failure, mapped to a JSON-RPC error.
struct RpcError : std::runtime_error {
  RpcError(int c, const std::string& m, Json d = nullptr)
      : std::runtime_error(m), code(c), data(std::move(d)) {}
  int code;
  Json data;
};

RpcError invalidParams(const std::string& field, const std::string& rule) {
  return RpcError(rpc_error::kInvalidParams, "invalid params: " + field + ": " + rule,
                  Json{{"field", field}, {"rule", rule}});
}

// Runs a method body, turning every exception into the right error.
template <class F>
Json guarded(const Json& id, F&& body) {
  try {
    return resultResponse(id, body());
  } catch (const RpcError& e) {
    return errorResponse(id, e.code, e.what(), e.data);
  } catch (const common::FieldError& e) {
    const RpcError r = invalidParams(e.path(), e.rule());
    return errorResponse(id, r.code, r.what(), r.data);
  } catch (const std::invalid_argument& e) {  // SlipParams, generators: "field: rule"
    const std::string m = e.what();
    const auto colon = m.find(": ");
    const RpcError r = colon == std::string::npos ? invalidParams("params", m)
                                                  : invalidParams(m.substr(0, colon), m.substr(colon + 2));
    return errorResponse(id, r.code, r.what(), r.data);
  } catch (const std::exception& e) {
    return errorResponse(id, rpc_error::kInternalError, std::string("internal error: ") + e.what());
  }
}

const Json& paramsObject(const Json& req) {
  static const Json kEmpty = Json::object();
  if (!req.contains("params")) return kEmpty;
  const Json& p = req["params"];
  if (!p.is_object()) throw invalidParams("params", "must be a JSON object for this method");
  return p;
}

// The service's methods, one row each. The `version` list and the not-found message are made
// from this table, so a method is named once. `worker`: the request is read and checked on the
// reading thread and run on the worker pool (a response arrives later); otherwise it is
// answered on the reading thread. Plans and jumps have their own paths (cancellation, queue
// time, the fast writer); `$/cancelRequest` is the protocol's, not a method of slipstep.
struct Method {
  std::string_view name;
  bool worker;
};
constexpr Method kMethods[] = {
    {"plan", true},     {"jump", false}, {"segment", false}, {"experiment", true},
    {"execute", true},  {"walk", true},  {"campaign", true}, {"version", false}, {"shutdown", false},
};

Json methodNamesJson() {
  Json names = Json::array();
  for (const Method& m : kMethods) names.push_back(m.name);
  return names;
}

std::string methodNames() {
  std::string s;
  for (const Method& m : kMethods) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

}  // namespace

std::string serviceVersion() {
#ifdef SLIPSTEP_VERSION
  return SLIPSTEP_VERSION;
#else
  return "unknown";
#endif
}

// ---------------------------------------------------------------------------------------

struct RpcService::Impl {
  ServiceOptions options;
  Writer writer;
  std::mutex write_mutex;

  // Plans in flight, by serialised id, with their cancellation flags.
  std::mutex flights_mutex;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> flights;

  // Worker pool.
  std::mutex queue_mutex;
  std::condition_variable queue_cv, idle_cv;
  std::deque<std::function<void()>> queue;
  std::vector<std::thread> threads;
  std::size_t busy = 0;  // queued + running
  bool stopping = false;
  std::atomic<bool> shutdown_requested{false};
  io::TerrainFileCache terrain_files;

  void write(const Json& response) { writeLine(serialise(response)); }
  void writeLine(const std::string& line) {
    std::lock_guard<std::mutex> lock(write_mutex);
    writer(line);
  }

  void submit(std::function<void()> task) {
    if (options.workers <= 0) {
      task();
      return;
    }
    std::lock_guard<std::mutex> lock(queue_mutex);
    ++busy;
    queue.push_back(std::move(task));
    queue_cv.notify_one();
  }

  void workerLoop() {
    while (true) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(queue_mutex);
        queue_cv.wait(lock, [&] { return stopping || !queue.empty(); });
        if (queue.empty()) return;  // stopping and drained
        task = std::move(queue.front());
        queue.pop_front();
      }
      task();
      std::lock_guard<std::mutex> lock(queue_mutex);
      if (--busy == 0) idle_cv.notify_all();
    }
  }

  std::shared_ptr<std::atomic<bool>> registerFlight(const Json& id) {
    auto flag = std::make_shared<std::atomic<bool>>(false);
    if (id.is_null()) return flag;
    std::lock_guard<std::mutex> lock(flights_mutex);
    flights[serialise(id)] = flag;
    return flag;
  }
  void endFlight(const Json& id) {
    if (id.is_null()) return;
    std::lock_guard<std::mutex> lock(flights_mutex);
    flights.erase(serialise(id));
  }
  void cancelAll() {
    std::lock_guard<std::mutex> lock(flights_mutex);
    for (auto& [key, flag] : flights) flag->store(true);
  }

  // -------------------------------------------------------------------- methods

  // Reads and evaluates a jump request (throws on bad params; infeasible is a status).
  struct EvaluatedJump {
    dynamics::SlipParams slip;
    dynamics::Jump jump;
  };
  static EvaluatedJump evaluateJump(const Json& params) {
    io::JumpRequest req;
    if (!params.contains("apex")) throw invalidParams("apex", "is required");
    if (!params.contains("alpha_td")) throw invalidParams("alpha_td", "is required");
    io::readJumpRequest(params, req);
    return {dynamics::SlipParams(req.slip), evaluate(req)};
  }

  // The `jump` method. A feasible jump is the service's hot path: when it is answered on
  // its own (not inside a batch) its line is streamed straight from the Jump, without a DOM.
  Json jump(const Json& id, bool has_id, const Json& req, std::vector<Json>* batch_out) {
    std::optional<EvaluatedJump> e;
    Json bad = guarded(id, [&]() -> Json {
      e = evaluateJump(paramsObject(req));
      return nullptr;
    });
    if (!e) return has_id ? bad : Json();
    if (!has_id) return Json();
    if (batch_out || !e->jump.ok()) return resultResponse(id, io::jumpResultToJson(e->slip, e->jump));
    std::string line;
    line.reserve(1536);  // a step is about 1 KB: one allocation
    line += "{\"jsonrpc\":\"2.0\",\"id\":";
    line += serialise(id);
    line += ",\"result\":";
    io::JsonWriter w(line);
    io::writeJumpResult(w, e->slip, e->jump);
    line += '}';
    writeLine(line);
    return Json();
  }

  Json segment(const Json& params) {
    io::checkFields(params, "", {"terrain", "resolution"});
    if (!params.contains("terrain")) throw invalidParams("terrain", "is required");
    const terrain::Terrain t = io::terrainFromJson(params["terrain"], "terrain");
    std::optional<double> r;
    if (params.contains("resolution")) r = io::numberAt(params, "resolution", "");
    return io::segmentToJson(t, r, "resolution");
  }

  // An experiment request: the CLI's request document plus "regulate": "speed" | "height"
  // (the subcommand's part). Relative terrain files resolve against the working directory.
  static io::ExperimentRequest experimentRequest(const Json& params) {
    if (!params.contains("regulate")) throw invalidParams("regulate", "is required: \"speed\" or \"height\"");
    const Json& r = params["regulate"];
    const auto kind = r.is_string() ? regulation::regulationTargetFromString(r.get<std::string>()) : std::nullopt;
    if (!kind) throw invalidParams("regulate", "must be \"speed\" or \"height\"");
    io::ExperimentRequest er = io::readExperimentRequest(params, *kind, "");
    if (er.spec.steps > kMaxServiceExperimentSteps)
      throw invalidParams("steps", "at most " + std::to_string(kMaxServiceExperimentSteps) +
                                       " in the service (a run cannot be cancelled)");
    return er;
  }

  // An execute request: {plan: <slipstep.plan/1 document>, model: <path>, terrain (optional,
  // default the plan's own), corrections (optional bool, default true), gaits, engine ("mujoco",
  // the default, or "internal")}. Relative model paths
  // resolve against the working directory.
  using ExecuteJob = jobs::ExecuteInput;
  static ExecuteJob executeJob(const Json& params) {
    io::checkFields(params, "", {"plan", "model", "terrain", "corrections", "gaits", "engine", "replan"});
    if (!params.contains("plan") || !params["plan"].is_object())
      throw invalidParams("plan", "is required: a slipstep.plan/1 document");
    if (params.contains("model") && !params["model"].is_string())
      throw invalidParams("model", "must be the path of a slipstep.model/1 file");
    io::PlanDocument plan = [&] {
      try {
        return io::planFromJson(params["plan"]);
      } catch (const common::FieldError& e) {
        throw invalidParams("plan." + e.path(), e.rule());
      }
    }();
    if (plan.steps.empty()) throw invalidParams("plan.steps", "the plan has no steps to execute");
    const std::optional<std::string> file =
        params.contains("model") ? std::optional<std::string>(params["model"].get<std::string>()) : std::nullopt;
    std::string model_file;
    multibody::Robot robot = [&] {
      try {
        return io::modelForPlan(plan, "", file, "model", "plan.", &model_file);
      } catch (const common::FieldError& e) {
        throw invalidParams(e.path(), e.rule());
      }
    }();
    // The CLI's --gaits / --no-gaits: a file, false for none; absent: the model's conventional file.
    io::GaitLibraryChoice choice;
    if (params.contains("gaits")) {
      const Json& g = params["gaits"];
      if (g.is_string()) choice = {io::GaitLibraryChoice::Mode::file, g.get<std::string>()};
      else if (g.is_boolean() && !g.get<bool>()) choice.mode = io::GaitLibraryChoice::Mode::none;
      else throw invalidParams("gaits", "must be the path of a slipstep.gaits/1 file, or false for none");
    }
    std::shared_ptr<const execution::guo4::GaitLibrary> gaits = [&] {
      try {
        return io::gaitLibraryFor(robot, model_file, choice, "gaits");
      } catch (const common::FieldError& e) {
        throw invalidParams(e.path(), e.rule());
      }
    }();
    terrain::TerrainSpec ts;
    if (params.contains("terrain")) ts = io::terrainFromJson(params["terrain"], "terrain").spec();
    else if (plan.terrain) ts = *plan.terrain;
    else throw invalidParams("terrain", "is required when the plan carries no terrain");
    bool corrections = true;
    if (params.contains("corrections")) {
      if (!params["corrections"].is_boolean()) throw invalidParams("corrections", "must be true or false");
      corrections = params["corrections"].get<bool>();
    }
    jobs::Engine engine = jobs::Engine::mujoco;
    if (params.contains("engine")) {
      const std::optional<jobs::Engine> e =
          params["engine"].is_string() ? jobs::engineFromString(params["engine"].get<std::string>()) : std::nullopt;
      if (!e) throw invalidParams("engine", "must be \"mujoco\" or \"internal\"");
      engine = *e;
    }
    std::optional<double> replan;
    if (params.contains("replan")) {  // {"horizon": m or null}: plan, execute, replan
      const Json& r = params["replan"];
      if (!r.is_object()) throw invalidParams("replan", "must be an object {horizon}");
      io::checkFields(r, "replan", {"horizon"});
      if (!r.contains("horizon")) throw invalidParams("replan.horizon", "is required (null: the whole terrain)");
      replan = r["horizon"].is_null() ? std::numeric_limits<double>::infinity()
                                      : io::readInRange(r["horizon"], "replan.horizon", {0.5, 1e6, "[0.5, 1e6] m"});
      if (!plan.goal_x || !plan.planner) throw invalidParams("plan", "replanning needs the plan's goal and planner");
    }
    ExecuteJob job{std::move(plan), std::move(robot), std::move(ts), corrections, nullptr, jobs::Engine::mujoco, std::nullopt};
    job.gait_library = std::move(gaits);
    job.engine = engine;
    job.replan_horizon = replan;
    return job;
  }

  // Reads and checks a plan request (on the reading thread, so bad params answer at once).
  // A plan request and the robot model it names, if any (the plan document records it).
  struct PlanJob {
    planner::PlanRequest request;
    std::optional<io::PlanModel> model;
  };

  PlanJob planRequest(const Json& params) {
    io::PlanModel m;
    planner::PlanRequest r = io::readPlanRequest(params, "", &terrain_files, &m);
    if (options.max_plan_time > 0.0)
      r.options.time_limit = std::min(r.options.time_limit, options.max_plan_time);
    return PlanJob{std::move(r), m.name.empty() ? std::nullopt : std::optional<io::PlanModel>(m)};
  }

  // The time limit bounds the request's wall time from its arrival, so the time it waited
  // for a worker is taken from its budget; a plan whose budget is spent before it starts is
  // answered at once with what a search stopped by its time limit returns.
  static void spendQueueTime(planner::PlanRequest& r, Clock::time_point received) {
    const double waited = std::chrono::duration<double>(Clock::now() - received).count();
    r.options.time_limit = std::max(r.options.time_limit - waited, 1e-6);
  }

  void runPlan(const Json& id, PlanJob job, const std::shared_ptr<std::atomic<bool>>& flag,
               std::vector<Json>* batch_out, Clock::time_point received) {
    planner::PlanRequest& r = job.request;
    const double asked = r.options.time_limit;
    spendQueueTime(r, received);
    Json response = guarded(id, [&]() -> Json {
      const planner::Plan p = planner::plan(r, planner::StopToken(flag.get()));
      r.options.time_limit = asked;  // the request's own limit in the answer's `planner`
      Json doc = job.model ? io::planToJson(p, r, *job.model) : io::planToJson(p, r);
      if (p.stats.cancelled)
        throw RpcError(rpc_error::kRequestCancelled, "request cancelled; data.plan is the best partial plan",
                       Json{{"plan", std::move(doc)}});
      return doc;
    });
    endFlight(id);
    if (batch_out) batch_out->push_back(std::move(response));
    else write(response);
  }

  // A campaign request: {campaign: <slipstep.campaign/1 document> or campaign_file: <path>,
  // out (default out/campaigns/NAME), jobs (1 to 64, default 1), shard ("i/N")}. Relative
  // paths resolve against the working directory (a campaign file's models: against its folder).
  struct CampaignJob {
    io::Campaign campaign;
    jobs::CampaignOptions options;
  };
  static CampaignJob campaignJob(const Json& params) {
    io::checkFields(params, "", {"campaign", "campaign_file", "out", "jobs", "shard"});
    const bool inline_doc = params.contains("campaign"), file = params.contains("campaign_file");
    if (inline_doc == file)
      throw invalidParams("campaign", inline_doc ? "give campaign or campaign_file, not both" : "is required (or campaign_file)");
    CampaignJob job{[&] {
      if (inline_doc) return io::readCampaign(params["campaign"], "");
      const std::string f = io::readString(params["campaign_file"], "campaign_file", true);
      const Json doc = [&] {
        try {
          return io::readRequestFile(f);
        } catch (const common::FieldError& e) {
          throw invalidParams("campaign_file", f + ": " + e.rule());
        }
      }();
      return io::readCampaign(doc, std::filesystem::path(f).parent_path().string());
    }(), {}};
    job.options.out_dir = params.contains("out") ? io::readString(params["out"], "out", true)
                                                 : (std::filesystem::path("out") / "campaigns" / job.campaign.name).string();
    if (params.contains("jobs")) job.options.jobs = static_cast<unsigned>(io::readInteger(params["jobs"], "jobs", 1, 64));
    if (params.contains("shard")) job.options.shard = io::readShard(io::readString(params["shard"], "shard"), "shard");
    return job;
  }

  // `campaign` runs on a worker, cancellable by $/cancelRequest and shutdown (no new run starts;
  // the running ones finish and are kept), with a `$/progress` notification {id, done, total,
  // successes} about once a second. The answer is {outcome, summary}; a cancelled campaign
  // answers -32800 with data.summary over the runs finished. Sent as a notification it is not
  // run: nobody could stop it or read what it found.
  Json campaign(const Json& id, bool has_id, const Json& req, std::vector<Json>* batch_out) {
    std::optional<CampaignJob> job;
    Json bad = guarded(id, [&]() -> Json {
      job.emplace(campaignJob(paramsObject(req)));
      return nullptr;
    });
    if (!job || !has_id) return has_id ? bad : Json();
    auto flag = registerFlight(id);
    auto task = [this, id, flag, shared = std::make_shared<CampaignJob>(std::move(*job))]() {
      Json response = guarded(id, [&]() -> Json {
        jobs::CampaignOptions o = shared->options;
        o.stop = flag.get();
        o.progress_interval_ms = 1000;
        o.progress = [this, id](const jobs::CampaignProgress& p) {
          write({{"jsonrpc", "2.0"},
                 {"method", "$/progress"},
                 {"params", {{"id", id}, {"done", p.done}, {"total", p.total}, {"successes", p.successes}}}});
        };
        const jobs::CampaignOutcome out = jobs::runCampaign(shared->campaign, o);
        Json summary = jobs::writeCampaignSummary(shared->campaign, o.out_dir);
        if (out.stopped)
          throw RpcError(rpc_error::kRequestCancelled, "request cancelled; data.summary covers the runs finished",
                         Json{{"outcome", jobs::toJson(out)}, {"summary", std::move(summary)}});
        return Json{{"outcome", jobs::toJson(out)}, {"summary", std::move(summary)}};
      });
      endFlight(id);
      return response;
    };
    if (batch_out) return task();
    submit([this, task]() { write(task()); });
    return Json();
  }

  // -------------------------------------------------------------------- dispatch

  // A slow method: its params are read on this thread (bad params answer at once) and the
  // work runs on a worker, so that it cannot hold up the jumps behind it (inside a batch,
  // which already runs on a worker, at once). `read()` returns the job, `run(job)` the result.
  // The worker methods other than plan: each reader checks the params on the reading thread
  // and returns the job to run on a worker (the use case, then its document).
  using PreparedJob = std::function<Json()>;
  using JobReader = std::function<PreparedJob(const Json& params)>;
  static const std::map<std::string, JobReader, std::less<>>& jobReaders() {
    static const std::map<std::string, JobReader, std::less<>> readers{
        {"experiment",
         [](const Json& params) -> PreparedJob {
           return [er = experimentRequest(params)] {
             const dynamics::SlipParams slip(er.slip);
             const terrain::Terrain terrain(er.terrain);
             return io::experimentToJson(er, regulation::runExperiment(slip, terrain, er.spec));
           };
         }},
        // the plan is re-evaluated step by step and the model loaded first
        {"execute",
         [](const Json& params) -> PreparedJob {
           return [job = executeJob(params)] { return io::executionToJson(jobs::execute(job), job.robot.name); };
         }},
        // the CLI's walk request; relative model paths resolve against the working directory
        {"walk",
         [](const Json& params) -> PreparedJob {
           return [wr = io::readWalkRequest(params, "")] { return io::walkToJson(jobs::walk(wr)); };
         }},
    };
    [[maybe_unused]] static const bool in_table = [] {  // every reader is a worker method of the table
      for (const auto& entry : readers) {
        (void)entry;
        assert(std::any_of(std::begin(kMethods), std::end(kMethods),
                           [&](const Method& m) { return m.name == entry.first && m.worker; }));
      }
      return true;
    }();
    return readers;
  }

  template <class Read, class Run>
  Json deferred(const Json& id, bool has_id, std::vector<Json>* batch_out, Read&& read, Run run) {
    using Job = decltype(read());
    std::optional<Job> job;
    Json bad = guarded(id, [&]() -> Json {
      job.emplace(read());
      return nullptr;
    });
    if (!job || !has_id) return has_id ? bad : Json();
    auto task = [id, shared = std::make_shared<Job>(std::move(*job)), run]() {
      return guarded(id, [&]() -> Json { return run(*shared); });
    };
    if (batch_out) return task();
    submit([this, task]() { write(task()); });
    return Json();
  }


  // Handles one request object. Returns a response for synchronous methods (null Json for
  // notifications or for plans answered later). `batch_out` collects the responses of a
  // batch run on a worker (plans then run synchronously inside it).
  Json dispatch(const Json& req, std::vector<Json>* batch_out) {
    // JSON-RPC 2.0 envelope.
    const bool has_id = req.is_object() && req.contains("id");
    Json id = nullptr;
    if (has_id && (req["id"].is_string() || req["id"].is_number() || req["id"].is_null())) id = req["id"];
    if (!req.is_object()) return errorResponse(nullptr, rpc_error::kInvalidRequest, "invalid request: must be a JSON object");
    if (has_id && !(req["id"].is_string() || req["id"].is_number() || req["id"].is_null()))
      return errorResponse(nullptr, rpc_error::kInvalidRequest, "invalid request: id must be a string, a number or null");
    if (!req.contains("jsonrpc") || req["jsonrpc"] != "2.0")
      return errorResponse(id, rpc_error::kInvalidRequest, "invalid request: \"jsonrpc\" must be \"2.0\"");
    if (!req.contains("method") || !req["method"].is_string())
      return errorResponse(id, rpc_error::kInvalidRequest, "invalid request: \"method\" must be a string");
    if (req.contains("params") && !req["params"].is_object() && !req["params"].is_array())
      return errorResponse(id, rpc_error::kInvalidRequest, "invalid request: \"params\" must be an object or an array");
    // A misspelt member ("parms") would otherwise run the method without its params.
    static constexpr std::string_view kEnvelope[] = {"jsonrpc", "method", "params", "id"};
    for (const auto& item : req.items())
      if (std::find(std::begin(kEnvelope), std::end(kEnvelope), item.key()) == std::end(kEnvelope))
        return errorResponse(id, rpc_error::kInvalidRequest,
                             "invalid request: " + item.key() + ": " + common::unknownFieldRule(item.key(), kEnvelope));
    const std::string method = req["method"].get<std::string>();

    if (method == "$/cancelRequest") {
      Json r = guarded(id, [&]() -> Json {
        const Json& p = paramsObject(req);
        if (!p.contains("id")) throw invalidParams("id", "is required");
        std::lock_guard<std::mutex> lock(flights_mutex);
        const auto it = flights.find(serialise(p["id"]));
        if (it != flights.end()) it->second->store(true);
        return nullptr;
      });
      return has_id ? r : Json();
    }
    if (method == "plan") {
      const Clock::time_point received = Clock::now();
      PlanJob r;
      Json bad = guarded(id, [&]() -> Json {
        r = planRequest(paramsObject(req));
        return nullptr;
      });
      if (bad.contains("error")) return has_id ? bad : Json();
      const Json rid = has_id ? id : Json();
      auto flag = registerFlight(rid);
      if (!has_id) {  // a plan notification: run it, answer nothing
        auto quiet = [r, flag, received]() mutable {
          spendQueueTime(r.request, received);
          (void)planner::plan(r.request, planner::StopToken(flag.get()));
        };
        if (batch_out) quiet();
        else submit(quiet);
        return Json();
      }
      if (batch_out) {  // inside a batch that already runs on a worker
        runPlan(rid, std::move(r), flag, batch_out, received);
        return Json();
      }
      submit([this, rid, r = std::move(r), flag, received]() mutable {
        runPlan(rid, std::move(r), flag, nullptr, received);
      });
      return Json();
    }
    if (method == "campaign") return campaign(id, has_id, req, batch_out);
    if (const auto it = jobReaders().find(method); it != jobReaders().end())
      return deferred(id, has_id, batch_out, [&] { return it->second(paramsObject(req)); },
                      [](const PreparedJob& run) -> Json { return run(); });
    Json response;
    if (method == "jump") return jump(id, has_id, req, batch_out);
    if (method == "segment") response = guarded(id, [&] { return segment(paramsObject(req)); });
    else if (method == "version")
      response = resultResponse(id, {{"name", "slipstep"}, {"version", serviceVersion()},
                                     {"methods", methodNamesJson()}});
    else if (method == "shutdown") {
      shutdown_requested.store(true);
      response = resultResponse(id, nullptr);
    } else
      response = errorResponse(id, rpc_error::kMethodNotFound,
                               "method \"" + method + "\" not found; methods: " + methodNames());
    return has_id ? response : Json();
  }

  void handleBatch(const Json& batch) {
    if (batch.empty()) {
      write(errorResponse(nullptr, rpc_error::kInvalidRequest, "invalid request: empty batch"));
      return;
    }
    if (batch.size() > options.limits.max_batch) {
      write(errorResponse(nullptr, rpc_error::kInvalidRequest,
                          "invalid request: batch of " + std::to_string(batch.size()) +
                              " requests; at most " + std::to_string(options.limits.max_batch)));
      return;
    }
    bool has_plan = false;
    for (const Json& r : batch)
      has_plan = has_plan || (r.is_object() && r.contains("method") && r["method"] == "plan");
    auto run = [this, batch]() {
      std::vector<Json> responses;
      for (const Json& r : batch) {
        Json one = dispatch(r, &responses);
        if (!one.is_null()) responses.push_back(std::move(one));
      }
      if (!responses.empty()) write(Json(responses));
    };
    if (has_plan) submit(std::move(run));  // plans inside: off the reading thread
    else run();
  }

  void rejectOverlong(std::size_t bytes) {
    write(errorResponse(nullptr, rpc_error::kInvalidRequest,
                        "invalid request: line of " + std::to_string(bytes) + " bytes; at most " +
                            std::to_string(options.limits.max_line)));
  }

  void handleLine(std::string_view line) {
    try {
      if (line.size() > options.limits.max_line) {
        rejectOverlong(line.size());
        return;
      }
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string_view::npos) return;  // blank lines are ignored
      Parsed p = parseLimited(line, options.limits.max_depth);
      if (!p.ok) {
        write(errorResponse(p.id, p.code, p.code == rpc_error::kParseError ? "parse error: " + p.error
                                                                          : "invalid request: " + p.error));
        return;
      }
      if (p.value.is_array()) {
        handleBatch(p.value);
        return;
      }
      Json response = dispatch(p.value, nullptr);
      if (!response.is_null()) write(response);
    } catch (const std::exception& e) {  // a last barrier: the service keeps running
      write(errorResponse(nullptr, rpc_error::kInternalError, std::string("internal error: ") + e.what()));
    }
  }
};

RpcService::RpcService(ServiceOptions options, Writer writer) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->writer = std::move(writer);
  for (int i = 0; i < impl_->options.workers; ++i)
    impl_->threads.emplace_back([this] { impl_->workerLoop(); });
}

RpcService::~RpcService() { shutdown(); }

void RpcService::handleLine(std::string_view line) { impl_->handleLine(line); }

void RpcService::rejectOverlongLine(std::size_t bytes) { impl_->rejectOverlong(bytes); }

bool RpcService::shutdownRequested() const { return impl_->shutdown_requested.load(); }

void RpcService::drain() {
  std::unique_lock<std::mutex> lock(impl_->queue_mutex);
  impl_->idle_cv.wait(lock, [&] { return impl_->busy == 0; });
}

void RpcService::shutdown() {
  impl_->cancelAll();
  {
    std::lock_guard<std::mutex> lock(impl_->queue_mutex);
    if (impl_->threads.empty()) return;
    impl_->stopping = true;
  }
  impl_->queue_cv.notify_all();
  for (std::thread& t : impl_->threads) t.join();
  impl_->threads.clear();
}

int runService(int in_fd, std::ostream& out, std::ostream& log, const ServiceOptions& options) {
  // Answers written by the reading thread (the fast methods) are collected and flushed
  // before it next waits for input, or every 16 KiB: one write(2) per block of requests
  // instead of one per answer. Answers from the workers (plans) are flushed at once.
  std::mutex out_mutex;
  std::string pending;
  constexpr std::size_t kFlushBytes = 16 * 1024;
  const std::thread::id reader = std::this_thread::get_id();
  auto flushLocked = [&] {
    if (pending.empty()) return;
    out.write(pending.data(), static_cast<std::streamsize>(pending.size()));
    out.flush();
    pending.clear();
  };
  auto flush = [&] {
    std::lock_guard<std::mutex> lock(out_mutex);
    flushLocked();
  };
  RpcService service(options, [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(out_mutex);
    pending += line;
    pending += '\n';
    if (std::this_thread::get_id() != reader || pending.size() >= kFlushBytes) flushLocked();
  });
  log << "slipstep serve " << serviceVersion() << ": ready (" << options.workers
      << " plan workers, max line " << options.limits.max_line << " bytes)" << std::endl;
  // Read in blocks and split lines here: a line longer than the limit is skipped without
  // ever being held in memory whole.
  std::string line;
  bool overlong = false;
  std::size_t overlong_size = 0;
  std::vector<char> buf(1 << 16);
  while (!service.shutdownRequested()) {
    flush();  // everything answered so far goes out before the service waits for more
    const ssize_t got = ::read(in_fd, buf.data(), buf.size());
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;  // end of input (or an unreadable input: treated alike)
    const std::size_t n = static_cast<std::size_t>(got);
    std::size_t start = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (buf[i] != '\n') continue;
      if (overlong) {
        overlong_size += i - start;
        service.rejectOverlongLine(overlong_size);
        overlong = false;
        overlong_size = 0;
      } else {
        line.append(buf.data() + start, i - start);
        service.handleLine(line);
      }
      line.clear();
      start = i + 1;
      if (service.shutdownRequested()) break;
    }
    if (service.shutdownRequested()) break;
    // The unfinished tail of the block.
    const std::size_t tail = n - start;
    if (overlong) {
      overlong_size += tail;
    } else if (line.size() + tail > options.limits.max_line) {
      overlong = true;
      overlong_size = line.size() + tail;
      line.clear();
      line.shrink_to_fit();
    } else {
      line.append(buf.data() + start, tail);
    }
  }
  if (!service.shutdownRequested()) {
    if (overlong) service.rejectOverlongLine(overlong_size);
    else if (!line.empty()) service.handleLine(line);  // a last line without its newline
    flush();
    service.drain();  // end of input: let work in flight finish (it is time-limited)
  }
  flush();
  service.shutdown();  // after `shutdown`: cancel work in flight; it answers -32800
  flush();
  log << "slipstep serve: " << (service.shutdownRequested() ? "shutdown requested" : "end of input")
      << ", exiting" << std::endl;
  return 0;
}

}  // namespace slipstep::app
