#include "rpc_service.hpp"
#include "jobs/jobs.hpp"
#include "jobs/method_params.hpp"
#include "service/plain_jump.hpp"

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

#include <poll.h>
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

#include <slipstep/common/format.hpp>
#include <slipstep/common/stop_token.hpp>
#include <slipstep/common/strict_fields.hpp>
#include <slipstep/io/file_access.hpp>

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
  } catch (const common::Cancelled&) {  // stopped before it had anything to report
    return errorResponse(id, rpc_error::kRequestCancelled, "request stopped before it had a result");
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
    {"plan", true},     {"jump", false}, {"segment", true}, {"experiment", true},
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
  std::optional<io::FileRoots> roots;  // where requests may name files
  io::TerrainFileCache terrain_files;

  // ---------------------------------------------------------------- requests in flight
  // Every request that runs on a worker is a Flight from the moment it is read until it is
  // answered: its stop flag is what $/cancelRequest (by id), shutdown (all) and the time cap
  // (its deadline, by the watchdog) set, and the work polls it through a common::StopToken.
  // Requests without a usable id (notifications, "id": null) get a key no id can have, so
  // shutdown and the cap reach them too.
  enum class Why : int { running = 0, cancelled = 1, time_cap = 2, shutdown = 3 };
  struct Flight {
    std::atomic<bool> stop{false};
    std::atomic<int> why{0};
    Clock::time_point deadline;
    std::string key;
    void halt(Why w) {
      int expected = 0;
      why.compare_exchange_strong(expected, static_cast<int>(w));
      stop.store(true);
    }
  };
  std::mutex flights_mutex;
  std::map<std::string, std::shared_ptr<Flight>, std::less<>> flights;
  std::mutex slip_memo_mutex;
  io::PlainSlipMemo slip_memo;  // see answerPlainJump
  std::atomic<std::size_t> flight_count{0};  // lets a jump skip the lookup while nothing runs
  std::uint64_t anonymous = 0;
  int halted = 0;  // a Why once every flight is stopped (shutdown): later flights are born stopped

  // ---------------------------------------------------------------- worker pool
  struct Task {
    std::function<void()> run;
    std::function<void()> drop;  // answers a task never started (shutdown); may be empty
  };
  std::mutex queue_mutex;
  std::condition_variable queue_cv, idle_cv;
  std::deque<Task> queue;
  std::vector<std::thread> threads;
  std::size_t running = 0;
  bool stopping = false;
  double mean_task_ms = 50.0;  // moving average of the tasks' wall time, for retry_after_ms
  std::atomic<bool> shutdown_requested{false};

  // ---------------------------------------------------------------- the watchdog
  std::thread watchdog;
  std::mutex watchdog_mutex;
  std::condition_variable watchdog_cv;
  bool watchdog_stop = false;

  void write(const Json& response) { writeLine(serialise(response)); }
  void writeLine(const std::string& line) {
    std::lock_guard<std::mutex> lock(write_mutex);
    writer(line);
  }

  void start() {
    roots.emplace(options.data_roots.empty() ? std::vector<std::string>{"."} : options.data_roots);
    for (int i = 0; i < options.workers; ++i) threads.emplace_back([this] { workerLoop(); });
    watchdog = std::thread([this] { watchdogLoop(); });
  }

  // Every few ms: a flight past its deadline is stopped (the server's --max-time).
  void watchdogLoop() {
    std::unique_lock<std::mutex> lock(watchdog_mutex);
    while (!watchdog_stop) {
      watchdog_cv.wait_for(lock, std::chrono::milliseconds(5));
      const Clock::time_point now = Clock::now();
      std::lock_guard<std::mutex> fl(flights_mutex);
      for (auto& [key, f] : flights)
        if (now >= f->deadline && !f->stop.load()) f->halt(Why::time_cap);
    }
  }

  /// A new flight, or nullptr when a request with the same id is already in flight.
  std::shared_ptr<Flight> beginFlight(const Json& id, bool has_id, Clock::time_point received) {
    auto f = std::make_shared<Flight>();
    f->deadline = received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.max_time));
    std::lock_guard<std::mutex> lock(flights_mutex);
    f->key = has_id && !id.is_null() ? serialise(id) : "\x01" + std::to_string(++anonymous);
    if (!flights.emplace(f->key, f).second) return nullptr;
    flight_count.store(flights.size());
    if (halted != 0) f->halt(static_cast<Why>(halted));  // a batch member or a long line after shutdown
    return f;
  }
  void endFlight(const std::shared_ptr<Flight>& f) {
    std::lock_guard<std::mutex> lock(flights_mutex);
    const auto it = flights.find(f->key);
    if (it != flights.end() && it->second == f) flights.erase(it);
    flight_count.store(flights.size());
  }
  bool inFlight(const Json& id) {
    if (id.is_null() || flight_count.load() == 0) return false;
    std::lock_guard<std::mutex> lock(flights_mutex);
    return flights.count(serialise(id)) > 0;
  }
  void haltAll(Why why) {
    std::lock_guard<std::mutex> lock(flights_mutex);
    halted = static_cast<int>(why);
    for (auto& [key, f] : flights) f->halt(why);
  }

  /// Queues a task; false when the queue is full (the caller answers busy). Without workers
  /// (the fuzzer) the task runs here.
  bool submit(Task task) {
    if (options.workers <= 0) {
      task.run();
      return true;
    }
    std::lock_guard<std::mutex> lock(queue_mutex);
    if (stopping || queue.size() >= options.queue) return false;
    queue.push_back(std::move(task));
    queue_cv.notify_one();
    return true;
  }

  int retryAfterMs() {
    std::lock_guard<std::mutex> lock(queue_mutex);
    const double waiting = static_cast<double>(queue.size() + 1);
    return static_cast<int>(std::clamp(mean_task_ms * waiting / std::max(1, options.workers), 10.0, 60000.0));
  }

  Json busyResponse(const Json& id) {
    return errorResponse(id, rpc_error::kServerBusy,
                         "server busy: " + std::to_string(options.queue) + " requests already wait for a worker (serve --queue)",
                         Json{{"retry_after_ms", retryAfterMs()}});
  }

  void workerLoop() {
    while (true) {
      Task task;
      {
        std::unique_lock<std::mutex> lock(queue_mutex);
        queue_cv.wait(lock, [&] { return stopping || !queue.empty(); });
        if (stopping) return;  // the queue is answered by shutdown, not run
        task = std::move(queue.front());
        queue.pop_front();
        ++running;
      }
      const Clock::time_point t0 = Clock::now();
      try {  // a task answers its own errors; this only keeps the worker alive (bad_alloc)
        task.run();
      } catch (const std::exception& e) {
        try {
          write(errorResponse(nullptr, rpc_error::kInternalError, std::string("internal error: ") + e.what()));
        } catch (...) {
        }
      }
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(queue_mutex);
      mean_task_ms = 0.9 * mean_task_ms + 0.1 * ms;
      --running;
      if (running == 0 && queue.empty()) idle_cv.notify_all();
    }
  }

  // -------------------------------------------------------------------- progress
  // `$/progress` notifications of a request that carried params.progress_token, as LSP's:
  // {token, value: {done, total, message}}, at most one per 100 ms (the last of a burst is
  // dropped, not delayed: progress is advisory).
  struct Progress {
    Impl* impl = nullptr;
    Json token;
    Clock::time_point last{};
    bool sent = false;
    void operator()(std::size_t done, std::size_t total, std::string_view message) {
      const Clock::time_point now = Clock::now();
      if (sent && now - last < std::chrono::milliseconds(100)) return;
      last = now;
      sent = true;
      Json params = {{"token", token},
                     {"value", {{"done", done}, {"total", total}, {"message", std::string(message)}}}};
      impl->write({{"jsonrpc", "2.0"}, {"method", "$/progress"}, {"params", std::move(params)}});
    }
  };

  // The progress token, taken out of the params (every method accepts it).
  static std::optional<Json> takeProgressToken(Json& params) {
    if (!params.is_object()) return std::nullopt;
    const auto it = params.find("progress_token");
    if (it == params.end()) return std::nullopt;
    Json token = std::move(*it);
    params.erase("progress_token");
    if (!token.is_string() && !token.is_number_integer())
      throw invalidParams("progress_token", "must be a string or an integer");
    return token;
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
    writeJumpAnswer(serialise(id), e->slip, e->jump);
    return Json();
  }

  // A feasible jump's answer line, streamed (no DOM); `id` is the id as JSON text, `slip_text`
  // the slip object already written (or empty).
  void writeJumpAnswer(std::string_view id, const dynamics::SlipParams& slip, const dynamics::Jump& jump,
                       std::string_view slip_text = {}) {
    std::string line;
    line.reserve(1536);  // a step is about 1 KB: one allocation
    line += "{\"jsonrpc\":\"2.0\",\"id\":";
    line += id;
    line += ",\"result\":";
    io::JsonWriter w(line);
    io::writeJumpResult(w, slip, jump, slip_text);
    line += '}';
    writeLine(line);
  }

  // The hot path: a plain, valid, feasible jump is answered here without a DOM (plain_jump.hpp).
  // Anything else (another method, an error to name, an infeasible jump, an id in flight) is
  // left to the general path, which answers it as if this had not been tried.
  // The memo of the last slip (io::PlainSlipMemo) belongs to whoever holds its lock: the reading
  // thread, unless a caller of handleLine on another thread has it at that moment.
  bool answerPlainJump(std::string_view line) {
    std::unique_lock<std::mutex> memo_lock(slip_memo_mutex, std::try_to_lock);
    io::PlainSlipMemo* const memo = memo_lock.owns_lock() ? &slip_memo : nullptr;
    PlainJump pj;
    if (!readPlainJump(line, pj, memo)) return false;
    if (flight_count.load() > 0) {  // an id's JSON text is its key among the flights
      std::lock_guard<std::mutex> lock(flights_mutex);
      if (flights.count(std::string(pj.id)) > 0) return false;
    }
    try {
      const dynamics::SlipParams slip(pj.request.slip);
      const dynamics::Jump jump = io::evaluate(pj.request, slip);
      if (!jump.ok()) return false;
      // The memo's spec is this request's when its slip was read or remembered.
      const bool remembered = memo && memo->used;
      if (remembered && memo->answer.empty()) memo->answer = io::slipToJsonText(slip);
      writeJumpAnswer(pj.id, slip, jump, remembered ? std::string_view(memo->answer) : std::string_view());
      return true;
    } catch (const std::exception&) {
      return false;  // not expected of a valid request; the general path says what it is
    }
  }

  // The limits of the shared method readers (jobs/method_params.hpp), from the service's.
  jobs::MethodLimits methodLimits() const {
    jobs::MethodLimits l;
    l.max_candidates = options.limits.max_candidates;
    l.max_execute_steps = options.limits.max_execute_steps;
    l.max_experiment_steps = kMaxServiceExperimentSteps;
    l.max_plan_time = options.max_plan_time;
    return l;
  }

  // The answer of a stopped request: -32800, the reason, and what it had.
  RpcError stopped(const Flight& f, Json data) const {
    const auto why = static_cast<Why>(f.why.load());
    const std::string m = why == Why::time_cap ? "stopped by the server's time cap (serve --max-time " +
                                                     common::formatNumber(options.max_time) + " s)"
                          : why == Why::shutdown ? "stopped by shutdown"
                                                 : "request cancelled";
    return RpcError(rpc_error::kRequestCancelled, m + (data.is_null() ? "" : "; data holds what it had done"),
                    std::move(data));
  }

  // Runs one worker method from its params to its answer, on the calling (worker) thread,
  // confined to the data roots.
  Json runMethod(const std::string& method, const Json& id, Json& params, const std::shared_ptr<Flight>& flight,
                 const std::optional<Json>& token, Clock::time_point received) {
    const io::ScopedFileRoots confined(&*roots);
    Progress progress{this, token ? *token : Json()};
    jobs::JobControl control;
    control.stop = common::StopToken(&flight->stop);
    control.threads = 1;  // one worker, one thread: --workers is the service's parallelism
    if (token) control.progress = [&progress](std::size_t d, std::size_t t, std::string_view m) { progress(d, t, m); };
    return guarded(id, [&]() -> Json {
      if (flight->stop.load()) throw stopped(*flight, nullptr);  // cancelled while it waited
      if (!params.is_object()) throw invalidParams("params", "must be a JSON object for this method");
      if (method == "plan") {
        jobs::PlanJob job = jobs::readPlanParams(params, methodLimits(), &terrain_files);
        planner::PlanRequest& r = job.request;
        const double asked = r.options.time_limit;
        // The time limit bounds the request's wall time from its arrival (the wait for a
        // worker is taken from it), and the server's cap bounds the limit.
        const double waited = std::chrono::duration<double>(Clock::now() - received).count();
        r.options.time_limit = std::max(std::min(r.options.time_limit, options.max_time) - waited, 1e-6);
        const planner::Plan p = planner::plan(r, control.stop);
        r.options.time_limit = asked;  // the request's own limit in the answer's `planner`
        Json doc = job.model ? io::planToJson(p, r, *job.model) : io::planToJson(p, r);
        // Stopped by the time cap, a plan has hit its (capped) time limit: its best plan is its
        // answer, as for any time limit; cancelled or shut down, it is -32800.
        if (p.stats.cancelled && static_cast<Why>(flight->why.load()) != Why::time_cap)
          throw stopped(*flight, Json{{"plan", std::move(doc)}});
        return doc;
      }
      if (method == "segment") {
        try {
          return jobs::segmentParams(params, methodLimits(), control.stop);
        } catch (const common::Cancelled&) {
          throw stopped(*flight, nullptr);
        }
      }
      if (method == "experiment") {
        io::ExperimentRequest er = jobs::readExperimentParams(params, methodLimits());
        er.spec.stop = control.stop;
        const dynamics::SlipParams slip(er.slip);
        const terrain::Terrain terrain(er.terrain);
        Json doc = io::experimentToJson(er, regulation::runExperiment(slip, terrain, er.spec));
        if (flight->stop.load()) throw stopped(*flight, Json{{"experiment", std::move(doc)}});
        return doc;
      }
      if (method == "execute") {
        const jobs::ExecuteInput job = jobs::readExecuteParams(params, methodLimits());
        Json doc = jobs::executionReport(job, jobs::execute(job, control));
        if (flight->stop.load()) throw stopped(*flight, Json{{"execution", std::move(doc)}});
        return doc;
      }
      if (method == "walk") {
        const io::WalkRequest wr = io::readWalkRequest(params, "");
        Json doc = io::walkToJson(jobs::walk(wr, control));
        if (flight->stop.load()) throw stopped(*flight, Json{{"walk", std::move(doc)}});
        return doc;
      }
      if (method == "campaign") {
        jobs::CampaignJob job = jobs::readCampaignParams(params);
        jobs::CampaignOptions& o = job.options;
        o.stop = &flight->stop;
        o.progress_interval_ms = 100;
        if (token)
          o.progress = [&progress](const jobs::CampaignProgress& p) {
            progress(p.done, p.total, std::to_string(p.successes) + " successes");
          };
        const jobs::CampaignOutcome out = jobs::runCampaign(job.campaign, o);
        Json summary = jobs::writeCampaignSummary(job.campaign, o.out_dir);
        Json result = {{"outcome", jobs::toJson(out)}, {"summary", std::move(summary)}};
        if (out.stopped) throw stopped(*flight, std::move(result));
        return result;
      }
      throw RpcError(rpc_error::kInternalError, "internal error: " + method + " is not a worker method");
    });
  }

  // -------------------------------------------------------------------- dispatch

  static bool isWorkerMethod(std::string_view m) {
    return std::any_of(std::begin(kMethods), std::end(kMethods), [&](const Method& k) { return k.worker && k.name == m; });
  }

  // Handles one request object. Returns its response when it is answered now (null Json for
  // notifications and for work answered later). With `sync_out` (inside a batch or a long
  // line, already on a worker) a worker method runs here and its response is returned.
  Json dispatch(Json& req, std::vector<Json>* sync_out, Clock::time_point received) {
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
    // Two requests in flight with one id could not be told apart (nor cancelled one by one); a
    // cancel may carry the id it cancels.
    if (has_id && method != "$/cancelRequest" && inFlight(id))
      return errorResponse(id, rpc_error::kInvalidRequest,
                           "invalid request: a request with id " + serialise(id) + " is still in flight");

    if (method == "$/cancelRequest") {
      Json r = guarded(id, [&]() -> Json {
        const Json& p = paramsObject(req);
        if (!p.contains("id")) throw invalidParams("id", "is required");
        std::lock_guard<std::mutex> lock(flights_mutex);
        const auto it = flights.find(serialise(p["id"]));
        if (it != flights.end()) it->second->halt(Why::cancelled);
        return nullptr;
      });
      return has_id ? r : Json();
    }
    if (isWorkerMethod(method)) {
      // A campaign sent as a notification is not run: nobody could read what it wrote.
      if (method == "campaign" && !has_id) return Json();
      Json params = req.contains("params") ? std::move(req["params"]) : Json::object();
      std::optional<Json> token;
      Json bad = guarded(id, [&]() -> Json {
        token = takeProgressToken(params);
        return nullptr;
      });
      if (bad.contains("error")) return has_id ? bad : Json();
      const std::shared_ptr<Flight> flight = beginFlight(id, has_id, received);
      if (!flight)  // the same id arrived twice in this batch
        return errorResponse(id, rpc_error::kInvalidRequest,
                             "invalid request: a request with id " + serialise(id) + " is still in flight");
      auto shared = std::make_shared<Json>(std::move(params));
      auto run = [this, method, id, has_id, shared, flight, token, received]() -> Json {
        struct End {  // the flight ends however runMethod leaves
          Impl* impl;
          const std::shared_ptr<Flight>& f;
          ~End() { impl->endFlight(f); }
        } end{this, flight};
        Json response = runMethod(method, id, *shared, flight, token, received);
        return has_id ? response : Json();
      };
      if (sync_out) return run();
      Task task;
      task.run = [this, run]() {
        Json r = run();
        if (!r.is_null()) write(r);
      };
      task.drop = [this, id, has_id, flight]() {
        endFlight(flight);
        if (has_id) write(errorResponse(id, rpc_error::kRequestCancelled, "stopped by shutdown before it started"));
      };
      if (!submit(std::move(task))) {
        endFlight(flight);
        return has_id ? busyResponse(id) : Json();
      }
      return Json();
    }
    Json response;
    if (method == "jump") {  // answered at once: a progress token has nothing to report
      if (req.contains("params") && req["params"].is_object()) req["params"].erase("progress_token");
      return jump(id, has_id, req, sync_out);
    }
    if (method == "version")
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

  // A batch: answered here when it holds only the quick methods, else as one task on a worker
  // (its slow members then run one after the other inside it, each stoppable).
  void handleBatch(Json batch, Clock::time_point received) {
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
    bool slow = false;
    for (const Json& r : batch)
      slow = slow || (r.is_object() && r.contains("method") && r["method"].is_string() &&
                      isWorkerMethod(r["method"].get<std::string>()));
    auto shared = std::make_shared<Json>(std::move(batch));
    auto run = [this, shared, received]() {
      std::vector<Json> responses;
      for (Json& r : *shared) {
        Json one = dispatch(r, &responses, received);
        if (!one.is_null()) responses.push_back(std::move(one));
      }
      if (!responses.empty()) write(Json(responses));
    };
    if (!slow) {
      run();
      return;
    }
    // Each member with an id is answered if the batch never runs: busy now, or stopped at shutdown.
    auto answerAll = [this, shared](auto&& response) {
      Json answers = Json::array();
      for (const Json& r : *shared)
        if (r.is_object() && r.contains("id")) answers.push_back(response(readableId(r)));
      if (!answers.empty()) write(answers);
    };
    Task task{run, [answerAll]() {
                answerAll([](const Json& id) {
                  return errorResponse(id, rpc_error::kRequestCancelled, "stopped by shutdown before it started");
                });
              }};
    if (!submit(std::move(task))) answerAll([this](const Json& id) { return busyResponse(id); });
  }

  void rejectOverlong(std::size_t bytes) {
    write(errorResponse(nullptr, rpc_error::kInvalidRequest,
                        "invalid request: line of " + std::to_string(bytes) + " bytes; at most " +
                            std::to_string(options.limits.max_line)));
  }

  // Parses and answers one line that arrived at `received` (every deadline counts from there);
  // `sync` when already on a worker (a long line).
  void handleText(std::string_view line, bool sync, Clock::time_point received) {
    Parsed p = parseLimited(line, options.limits.max_depth);
    if (!p.ok) {
      write(errorResponse(p.id, p.code, p.code == rpc_error::kParseError ? "parse error: " + p.error
                                                                        : "invalid request: " + p.error));
      return;
    }
    if (p.value.is_array()) {
      handleBatch(std::move(p.value), received);
      return;
    }
    std::vector<Json> out;
    Json response = dispatch(p.value, sync ? &out : nullptr, received);
    if (!response.is_null()) write(response);
    for (const Json& r : out) write(r);
  }

  // A line in the pieces it was read in: a long one is joined and parsed on a worker, so the
  // reader copies no byte twice (a growing string would copy it at every doubling).
  void handleLine(std::vector<std::string>&& pieces) {
    std::size_t size = 0;
    for (const std::string& p : pieces) size += p.size();
    auto join = [](const std::vector<std::string>& v, std::size_t n) {
      std::string s;
      s.reserve(n);
      for (const std::string& p : v) s += p;
      return s;
    };
    if (size <= options.limits.inline_parse || size > options.limits.max_line || options.workers <= 0) {
      handleLine(std::string_view(join(pieces, size)));
      return;
    }
    auto shared = std::make_shared<std::vector<std::string>>(std::move(pieces));
    const Clock::time_point received = Clock::now();
    Task task;
    task.run = [this, shared, size, join, received]() {
      try {
        const std::string text = join(*shared, size);
        shared->clear();
        handleText(text, true, received);
      } catch (const std::exception& e) {
        write(errorResponse(nullptr, rpc_error::kInternalError, std::string("internal error: ") + e.what()));
      }
    };
    task.drop = [this]() { write(unparsedDropped()); };
    if (!submit(std::move(task))) write(busyResponse(nullptr));
  }

  // A long line still waiting at shutdown: it was never parsed, so its id is unknown.
  static Json unparsedDropped() {
    return errorResponse(nullptr, rpc_error::kRequestCancelled, "stopped by shutdown before its long line was parsed");
  }

  void handleLine(std::string_view line) {
    try {
      if (line.size() > options.limits.max_line) {
        rejectOverlong(line.size());
        return;
      }
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string_view::npos) return;  // blank lines are ignored
      // A long line is parsed on a worker: the reading thread stays free for the jumps
      // behind it (parsing runs at about 100 MB/s).
      if (line.size() > options.limits.inline_parse && options.workers > 0) {
        auto text = std::make_shared<std::string>(line);
        const Clock::time_point received = Clock::now();
        Task task;
        task.run = [this, text, received]() {
          try {
            handleText(*text, true, received);
          } catch (const std::exception& e) {
            write(errorResponse(nullptr, rpc_error::kInternalError, std::string("internal error: ") + e.what()));
          }
        };
        task.drop = [this]() { write(unparsedDropped()); };
        if (!submit(std::move(task))) write(busyResponse(nullptr));
        return;
      }
      if (line.size() <= options.limits.plain_jump && options.limits.max_depth >= kPlainJumpDepth &&
          answerPlainJump(line))
        return;
      handleText(line, false, Clock::now());
    } catch (const std::exception& e) {  // a last barrier: the service keeps running
      write(errorResponse(nullptr, rpc_error::kInternalError, std::string("internal error: ") + e.what()));
    }
  }

  void stop() {
    haltAll(Why::shutdown);
    std::deque<Task> left;
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      stopping = true;
      left.swap(queue);
    }
    queue_cv.notify_all();
    for (std::thread& t : threads) t.join();
    threads.clear();
    for (Task& t : left)
      if (t.drop) t.drop();
    {
      std::lock_guard<std::mutex> lock(watchdog_mutex);
      watchdog_stop = true;
    }
    watchdog_cv.notify_all();
    if (watchdog.joinable()) watchdog.join();
  }
};

RpcService::RpcService(ServiceOptions options, Writer writer) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->writer = std::move(writer);
  impl_->start();
}

RpcService::~RpcService() { shutdown(); }

void RpcService::handleLine(std::string_view line) { impl_->handleLine(line); }

void RpcService::handleLine(std::vector<std::string>&& pieces) { impl_->handleLine(std::move(pieces)); }

void RpcService::rejectOverlongLine(std::size_t bytes) { impl_->rejectOverlong(bytes); }

bool RpcService::shutdownRequested() const { return impl_->shutdown_requested.load(); }

void RpcService::drain() {
  std::unique_lock<std::mutex> lock(impl_->queue_mutex);
  impl_->idle_cv.wait(lock, [&] { return impl_->running == 0 && impl_->queue.empty(); });
}

void RpcService::shutdown() { impl_->stop(); }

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
  log << "slipstep serve " << serviceVersion() << ": ready (" << options.workers << " workers, queue "
      << options.queue << ", max time " << options.max_time << " s, max line " << options.limits.max_line << " bytes)"
      << std::endl;
  // Read in blocks and split lines here: a line longer than the limit is skipped without
  // ever being held in memory whole; a line within one block is handled where it lies, one
  // that spans blocks is kept in the pieces it came in.
  std::vector<std::string> line;
  std::size_t line_size = 0;
  bool overlong = false;
  std::size_t overlong_size = 0;
  std::vector<char> buf(1 << 16);
  while (!service.shutdownRequested()) {
    flush();  // everything answered so far goes out before the service waits for more
    // Wait in short slices: a `shutdown` answered on a worker (inside a batch or a long line)
    // is seen within 20 ms even while no input comes.
    pollfd ready{in_fd, POLLIN, 0};
    const int polled = ::poll(&ready, 1, 20);
    if (polled == 0 || (polled < 0 && errno == EINTR)) continue;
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
      } else if (line.empty()) {
        service.handleLine(std::string_view(buf.data() + start, i - start));
      } else {
        line.emplace_back(buf.data() + start, i - start);
        service.handleLine(std::move(line));
      }
      line.clear();
      line_size = 0;
      start = i + 1;
      if (service.shutdownRequested()) break;
    }
    if (service.shutdownRequested()) break;
    // The unfinished tail of the block.
    const std::size_t tail = n - start;
    if (overlong) {
      overlong_size += tail;
    } else if (line_size + tail > options.limits.max_line) {
      overlong = true;
      overlong_size = line_size + tail;
      line.clear();
      line_size = 0;
    } else if (tail > 0) {
      line.emplace_back(buf.data() + start, tail);
      line_size += tail;
    }
  }
  if (!service.shutdownRequested()) {
    if (overlong) service.rejectOverlongLine(overlong_size);
    else if (!line.empty()) service.handleLine(std::move(line));  // a last line without its newline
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
