/// \file
/// slipstep_load_service: a load driver for `slipstep serve` (JSON-RPC 2.0, one request per
/// line; docs/INTERFACE.md, service section).
///
/// Why it is shaped like this: the service is a separate process behind two pipes, so the
/// driver is too. One writer thread pushes requests as fast as the pipe takes them while one
/// reader thread drains and checks the answers; neither waits on the other, so a full pipe
/// never deadlocks the run. Every request carries a unique integer id and its send time;
/// the reader matches answers by id (plans come back out of order from the worker pool),
/// so lost and duplicated answers are counted exactly. Malformed lines without a usable id
/// must each get exactly one error with id null; those are counted in aggregate.
///
/// The run has two measured parts after a `version` handshake:
///   1. jump-only: the first --jump-only jumps, nothing else, answered in full before part 2;
///   2. mixed: the remaining jumps with the Fig 6 plans and the malformed lines spread evenly.
/// Then `shutdown`, and the process must exit with status 0.
///
/// Targets: >= 50,000 jump requests/s, Fig 6 plan p99 < 20 ms, zero lost or duplicated.
/// By default at most 128 requests are in flight (--window; 0 floods without a bound, which
/// the README also reports). Every answer is matched to its id; one jump answer in 16 and
/// every other answer are validated as JSON by the full parser, the rest by their envelope
/// (a full parse of each would cost this driver as much CPU as the service spends).
/// Exit status: 0 all targets met, 1 a target missed, 2 the run itself failed.
///
/// Usage: slipstep_load_service [SLIPSTEP_BINARY] [--jumps N] [--plans N]
///        [--malformed-percent P] [--jump-only N] [--window N] [--max-plans-in-flight N]
///        [--timeout S] [--seed N] [--service-stderr FILE] [--serve-arg ARG]...

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------
// Options

struct Options {
  std::string binary = SLIPSTEP_BINARY;
  std::string data_dir = SLIPSTEP_DATA_DIR;
  long jumps = 100000;
  long plans = 1000;
  double malformed_percent = 1.0;
  long jump_only = -1;            ///< -1: jumps / 5
  /// Max requests in flight; 0 = unbounded. A client of a long-running service keeps a
  /// bounded number of requests outstanding; an unbounded flood measures how much the two
  /// 64 KiB pipes hold (latency = their contents), not the service. 128 in flight keeps the
  /// service busy (a round trip is far shorter than 128 requests' work) without that.
  long window = 128;
  long max_plans_in_flight = 0;   ///< 0 = unbounded
  double timeout_s = 30.0;        ///< abort when no answer arrives for this long
  std::uint64_t seed = 1;
  std::string service_stderr;     ///< empty: inherit
  std::vector<std::string> serve_args;
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "slipstep_load_service: %s\n"
               "usage: slipstep_load_service [SLIPSTEP_BINARY] [--jumps N] [--plans N]\n"
               "       [--malformed-percent P] [--jump-only N] [--window N]\n"
               "       [--max-plans-in-flight N] [--timeout SECONDS] [--seed N]\n"
               "       [--service-stderr FILE] [--serve-arg ARG]...\n",
               msg);
  std::exit(2);
}

long parseLong(const std::string& flag, const std::string& v, long min) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (errno != 0 || end == v.c_str() || *end != '\0' || x < min)
    usage((flag + ": expected an integer >= " + std::to_string(min) + ", got '" + v + "'").c_str());
  return x;
}

double parseDouble(const std::string& flag, const std::string& v, double min, double max) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (errno != 0 || end == v.c_str() || *end != '\0' || !(x >= min && x <= max))
    usage((flag + ": expected a number in [" + std::to_string(min) + ", " + std::to_string(max) +
           "], got '" + v + "'")
              .c_str());
  return x;
}

Options parseArgs(int argc, char** argv) {
  Options o;
  int i = 1;
  if (argc > 1 && argv[1][0] != '-') {
    o.binary = argv[1];
    i = 2;
  }
  for (; i < argc; ++i) {
    std::string flag = argv[i];
    std::string value;
    bool has_value = false;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_value = true;
    }
    if (flag == "-h" || flag == "--help") usage("load driver for `slipstep serve`");
    auto next = [&]() -> std::string {
      if (has_value) return value;
      if (i + 1 >= argc) usage((flag + " needs a value").c_str());
      return argv[++i];
    };
    if (flag == "--jumps") o.jumps = parseLong(flag, next(), 0);
    else if (flag == "--plans") o.plans = parseLong(flag, next(), 0);
    else if (flag == "--malformed-percent") o.malformed_percent = parseDouble(flag, next(), 0.0, 100.0);
    else if (flag == "--jump-only") o.jump_only = parseLong(flag, next(), 0);
    else if (flag == "--window") o.window = parseLong(flag, next(), 0);
    else if (flag == "--max-plans-in-flight") o.max_plans_in_flight = parseLong(flag, next(), 0);
    else if (flag == "--timeout") o.timeout_s = parseDouble(flag, next(), 0.1, 3600.0);
    else if (flag == "--seed") o.seed = static_cast<std::uint64_t>(parseLong(flag, next(), 0));
    else if (flag == "--service-stderr") o.service_stderr = next();
    else if (flag == "--serve-arg") o.serve_args.push_back(next());
    else usage(("unknown option '" + flag + "'").c_str());
  }
  if (o.jump_only < 0) o.jump_only = o.jumps / 5;
  if (o.jump_only > o.jumps) usage("--jump-only must not exceed --jumps");
  return o;
}

// ---------------------------------------------------------------------------------------
// The request stream

enum class Kind : std::uint8_t { version, jump, plan, malformed_id, malformed_null, shutdown };

const char* kindName(Kind k) {
  switch (k) {
    case Kind::version: return "version";
    case Kind::jump: return "jump";
    case Kind::plan: return "plan";
    case Kind::malformed_id: return "malformed (with id)";
    case Kind::malformed_null: return "malformed (id null)";
    case Kind::shutdown: return "shutdown";
  }
  return "?";
}

struct Line {
  std::string text;    ///< without the newline
  std::int64_t id;     ///< -1: the answer must carry id null
  Kind kind;
  int phase;           ///< 0 handshake, 1 jump-only, 2 mixed, 3 shutdown
  int expect_code;     ///< expected JSON-RPC error code, 0 = a result
};

Json slipJson() { return {{"k_over_m", 100.0}, {"l_k0", 0.5}, {"l_act0", 0.5}}; }

std::string request(std::int64_t id, const char* method, const Json& params) {
  Json j = {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!params.is_null()) j["params"] = params;
  return j.dump();
}

class StreamBuilder {
 public:
  StreamBuilder(const Options& o, Json plan_params)
      : opt_(o), plan_params_(std::move(plan_params)), rng_(o.seed) {}

  std::vector<Line> build() {
    std::vector<Line> out;
    out.push_back({request(nextId(), "version", Json()), 1, Kind::version, 0, 0});
    const long j1 = opt_.jump_only;
    for (long i = 0; i < j1; ++i) out.push_back(jump(1));

    // Mixed part: each stream's k-th item sits at (k + 0.5) / n; a stable sort merges them.
    const long j2 = opt_.jumps - j1;
    const long np = opt_.plans;
    const long nm = std::lround(opt_.malformed_percent / 100.0 * static_cast<double>(opt_.jumps + opt_.plans));
    struct Slot { double pos; int stream; };
    std::vector<Slot> slots;
    slots.reserve(static_cast<std::size_t>(j2 + np + nm));
    auto add = [&](long n, int stream) {
      for (long k = 0; k < n; ++k)
        slots.push_back({(static_cast<double>(k) + 0.5) / static_cast<double>(n), stream});
    };
    add(j2, 0);
    add(np, 1);
    add(nm, 2);
    std::stable_sort(slots.begin(), slots.end(), [](const Slot& a, const Slot& b) { return a.pos < b.pos; });
    for (const Slot& s : slots) {
      if (s.stream == 0) out.push_back(jump(2));
      else if (s.stream == 1) out.push_back(plan());
      else out.push_back(malformed());
    }
    return out;
  }

  std::int64_t nextId() { return next_id_++; }

 private:
  Json jumpParams() {
    std::uniform_real_distribution<double> y(1.2, 1.6), vx(1.5, 4.0), atd(1.1, 1.4), x(0.0, 50.0);
    return {{"slip", slipJson()},
            {"apex", {{"x", x(rng_)}, {"y", y(rng_)}, {"vx", vx(rng_)}}},
            {"alpha_td", atd(rng_)},
            {"foothold_height", 0.0}};
  }

  Line jump(int phase) {
    const std::int64_t id = nextId();
    return {request(id, "jump", jumpParams()), id, Kind::jump, phase, 0};
  }

  Line plan() {
    const std::int64_t id = nextId();
    return {request(id, "plan", plan_params_), id, Kind::plan, 2, 0};
  }

  /// Cycles through the kinds of bad line a client can send. Lines whose id cannot be read
  /// (not JSON, not an object) must be answered with id null; lines that are valid
  /// requests with bad params or an unknown method must be answered with their own id.
  Line malformed() {
    const int kind = malformed_count_++ % 6;
    switch (kind) {
      case 0:
        return {"garbage #" + std::to_string(malformed_count_) + " }{ this is not JSON", -1,
                Kind::malformed_null, 2, -32700};
      case 1: {
        // A real request cut in half: unclosed braces, never valid JSON.
        const std::string full = request(999999999, "jump", jumpParams());
        return {full.substr(0, full.size() / 2), -1, Kind::malformed_null, 2, -32700};
      }
      case 2: {
        const std::int64_t id = nextId();
        Json p = jumpParams();
        p["apex"]["y"] = "high";  // string where a number belongs
        return {request(id, "jump", p), id, Kind::malformed_id, 2, -32602};
      }
      case 3: {
        const std::int64_t id = nextId();
        Json p = jumpParams();
        p["alpha_td"] = true;
        p["slip"] = Json::array({1, 2, 3});
        return {request(id, "jump", p), id, Kind::malformed_id, 2, -32602};
      }
      case 4: {
        const std::int64_t id = nextId();
        return {request(id, "leap", jumpParams()), id, Kind::malformed_id, 2, -32601};
      }
      default:
        // Valid JSON but not a request object.
        return {(malformed_count_ / 6) % 2 == 0 ? "42" : "\"just a string\"", -1, Kind::malformed_null, 2,
                -32600};
    }
  }

  const Options& opt_;
  Json plan_params_;
  std::mt19937_64 rng_;
  std::int64_t next_id_ = 1;
  int malformed_count_ = 0;
};

Json loadPlanParams(const Options& o) {
  const std::string path = o.data_dir + "/requests/piovan_fig6.json";
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "slipstep_load_service: cannot open %s\n", path.c_str());
    std::exit(2);
  }
  Json j = Json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    std::fprintf(stderr, "slipstep_load_service: %s is not a JSON object\n", path.c_str());
    std::exit(2);
  }
  j.erase("_comment");
  j["terrain_file"] = o.data_dir + "/terrains/piovan_fig6.json";
  return j;
}

// ---------------------------------------------------------------------------------------
// Shared run state

std::atomic<pid_t> g_child{0};

[[noreturn]] void fatal(const std::string& msg) {
  std::fprintf(stderr, "slipstep_load_service: ABORT: %s\n", msg.c_str());
  std::fflush(stderr);
  if (const pid_t p = g_child.load(); p > 0) ::kill(p, SIGKILL);
  std::_Exit(2);
}

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// Per-id bookkeeping. The writer stores `sent_ns`; the reader owns the rest.
struct Slot {
  std::atomic<std::int64_t> sent_ns{0};
  std::int64_t recv_ns = 0;
  Kind kind = Kind::jump;
  int phase = 0;
  int expect_code = 0;
  std::uint32_t answers = 0;
  int error_code = 0;      ///< 0: a result
  bool result_ok = false;  ///< jump: a step object; plan: status reached
  double plan_time_ms = -1.0;
};

struct Run {
  explicit Run(std::size_t ids) : slots(new Slot[ids]), n_ids(ids) {}
  std::unique_ptr<Slot[]> slots;
  std::size_t n_ids;

  std::atomic<long> sent{0};          ///< lines written that expect an answer
  std::atomic<long> answered{0};      ///< answers received (matched or null)
  std::atomic<long> plans_sent{0}, plans_answered{0};
  std::atomic<long> phase1_answered{0};
  std::atomic<bool> eof{false};
  std::atomic<std::int64_t> last_recv_ns{0};
  std::atomic<std::int64_t> last_jump_recv_ns[3] = {0, 0, 0};  ///< per phase

  // Reader-only counters, read by main after the reader has joined (or under the mutex).
  long null_id_answers = 0;
  std::map<int, long> null_id_codes;
  long unknown_id_answers = 0;     ///< an integer id we never sent
  long bad_id_answers = 0;         ///< id neither integer nor null
  long unparseable_lines = 0;      ///< answer lines that are not JSON objects
  long not_jsonrpc = 0;            ///< missing "jsonrpc": "2.0" or neither result nor error
  long duplicates = 0;
  std::string first_problem;
  double reader_cpu_s = 0.0;

  std::mutex m;
  std::condition_variable cv;

  void notify() {
    { std::lock_guard<std::mutex> lk(m); }
    cv.notify_all();
  }

  /// Waits until `done()` holds or input ended. If no answer arrives for `timeout_s`
  /// meanwhile: aborts the run when `must` is set, else returns false (the caller counts
  /// what is missing as lost).
  template <class Pred>
  bool waitFor(Pred done, double timeout_s, const char* what, bool must = true) {
    std::unique_lock<std::mutex> lk(m);
    const auto limit = static_cast<std::int64_t>(timeout_s * 1e9);
    std::int64_t since = nowNs();
    long seen = answered.load();
    while (!done() && !eof.load()) {
      cv.wait_for(lk, std::chrono::milliseconds(200));
      const long a = answered.load();
      if (a != seen) {
        seen = a;
        since = nowNs();
      } else if (nowNs() - since > limit) {
        lk.unlock();
        const std::string msg = std::string("no response for ") + std::to_string(timeout_s) +
                                " s while waiting for " + what + " (" +
                                std::to_string(sent.load() - answered.load()) + " requests outstanding)";
        if (must) fatal(msg);
        std::fprintf(stderr, "slipstep_load_service: %s; counting them as lost\n", msg.c_str());
        return false;
      }
    }
    return true;
  }
};

double threadCpuSeconds() {
  rusage ru{};
  ::getrusage(RUSAGE_THREAD, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

// ---------------------------------------------------------------------------------------
// Writer

class Writer {
 public:
  Writer(int fd, const Options& o, Run& run) : fd_(fd), opt_(o), run_(run) {}

  /// Writes `line` + '\n' completely, polling so that a service which stops reading is
  /// reported instead of hanging the driver.
  /// Returns false when the service has closed its input (it crashed or exited).
  bool send(const Line& line) {
    if (closed_) return false;
    buf_.assign(line.text);
    buf_.push_back('\n');
    if (line.id >= 0) run_.slots[static_cast<std::size_t>(line.id)].sent_ns.store(nowNs(), std::memory_order_release);
    run_.sent.fetch_add(1, std::memory_order_relaxed);
    if (line.kind == Kind::plan) run_.plans_sent.fetch_add(1, std::memory_order_relaxed);
    std::size_t off = 0;
    while (off < buf_.size()) {
      const ssize_t n = ::write(fd_, buf_.data() + off, buf_.size() - off);
      if (n > 0) {
        off += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        pollfd p{fd_, POLLOUT, 0};
        const int r = ::poll(&p, 1, static_cast<int>(opt_.timeout_s * 1000.0));
        if (r == 0) fatal("the service has not read its input for " + std::to_string(opt_.timeout_s) + " s");
        continue;  // writable, or an error the next write reports
      }
      if (n < 0 && errno == EPIPE) {
        std::fprintf(stderr, "slipstep_load_service: the service closed its input (did it crash? see its "
                             "stderr); reporting what was answered\n");
        closed_ = true;
        return false;
      }
      fatal(std::string("write to the service failed: ") + std::strerror(errno));
    }
    return true;
  }

  void run(const std::vector<Line>& lines, long phase1_count) {
    std::size_t i = 0;
    // Handshake: the version answer proves the service is up before the clock matters.
    for (; i < lines.size() && lines[i].phase == 0; ++i)
      if (!send(lines[i])) return;
    run_.waitFor([&] { return run_.answered.load() >= run_.sent.load(); }, opt_.timeout_s, "the version handshake");
    if (run_.eof.load()) return;
    for (; i < lines.size() && lines[i].phase == 1; ++i) {
      throttle(lines[i]);
      if (!send(lines[i])) return;
    }
    run_.waitFor([&] { return run_.phase1_answered.load() >= phase1_count; }, opt_.timeout_s,
                 "the jump-only part");
    if (run_.eof.load()) return;
    phase2_start_ns = nowNs();
    for (; i < lines.size() && lines[i].phase == 2; ++i) {
      throttle(lines[i]);
      if (!send(lines[i]) || run_.eof.load()) return;
    }
    writer_cpu_s = threadCpuSeconds();
  }

  std::int64_t phase2_start_ns = 0;
  double writer_cpu_s = 0.0;

 private:
  void throttle(const Line& line) {
    if (opt_.window > 0 && run_.sent.load() - run_.answered.load() >= opt_.window)
      run_.waitFor([&] { return run_.sent.load() - run_.answered.load() < opt_.window; }, opt_.timeout_s,
                   "room in the request window");
    if (line.kind == Kind::plan && opt_.max_plans_in_flight > 0 &&
        run_.plans_sent.load() - run_.plans_answered.load() >= opt_.max_plans_in_flight)
      run_.waitFor(
          [&] { return run_.plans_sent.load() - run_.plans_answered.load() < opt_.max_plans_in_flight; },
          opt_.timeout_s, "a plan slot");
  }

  int fd_;
  const Options& opt_;
  Run& run_;
  std::string buf_;
  bool closed_ = false;
};

// ---------------------------------------------------------------------------------------
// Answer checking without a DOM: a SAX pass validates the whole line as JSON (the same
// parser, so nothing is skipped) and keeps only what the bookkeeping needs. A DOM per answer
// cost the reader about 15 us a line, which on a 2-core machine is CPU taken from the service
// being measured.

struct Answer {
  enum class Id { absent, null, integer, other };
  bool object = false;  // the line is a JSON object
  bool jsonrpc_2 = false, has_result = false, has_error = false;
  Id id = Id::absent;
  std::int64_t id_value = 0;
  int error_code = -1;  // error.code if it is an integer
  bool result_object = false, result_has_next_apex = false;
  std::string result_status;
  bool has_plan_time = false;
  double plan_time_ms = 0.0;
};

class AnswerSax : public nlohmann::json_sax<Json> {
 public:
  explicit AnswerSax(Answer& a) : a_(a) {}
  bool null() override { return scalar(Kind::null, 0, 0.0, nullptr); }
  bool boolean(bool) override { return scalar(Kind::other, 0, 0.0, nullptr); }
  bool number_integer(number_integer_t v) override { return scalar(Kind::integer, v, static_cast<double>(v), nullptr); }
  bool number_unsigned(number_unsigned_t v) override {
    return v <= static_cast<number_unsigned_t>(INT64_MAX)
               ? scalar(Kind::integer, static_cast<std::int64_t>(v), static_cast<double>(v), nullptr)
               : scalar(Kind::number, 0, static_cast<double>(v), nullptr);
  }
  bool number_float(number_float_t v, const string_t&) override { return scalar(Kind::number, 0, v, nullptr); }
  bool string(string_t& v) override { return scalar(Kind::string, 0, 0.0, &v); }
  bool binary(binary_t&) override { return scalar(Kind::other, 0, 0.0, nullptr); }
  bool start_object(std::size_t) override {
    if (path_.empty() && depth_ == 0) a_.object = true;
    if (depth_ == 1 && key_ == "result") a_.result_object = true;
    open();
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override {
    open();
    return true;
  }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    key_ = k;
    if (depth_ == 2 && path_[1] == "result" && k == "next_apex") a_.result_has_next_apex = true;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  enum class Kind { null, integer, number, string, other };
  // path_[d] is the key under which the container at depth d + 1 was opened ("" at the top).
  void open() {
    if (depth_ == 1) {  // a container as a top-level member's value
      if (key_ == "result") a_.has_result = true;
      if (key_ == "error") a_.has_error = true;
    }
    path_.push_back(depth_ == 0 ? std::string() : key_);
    ++depth_;
  }
  bool close() {
    path_.pop_back();
    --depth_;
    return true;
  }
  bool scalar(Kind kind, std::int64_t i, double d, const std::string* s) {
    if (depth_ == 0) return true;  // a bare scalar: not an object (a_.object stays false)
    if (depth_ == 1) {
      if (key_ == "jsonrpc") a_.jsonrpc_2 = kind == Kind::string && *s == "2.0";
      else if (key_ == "id") {
        a_.id = kind == Kind::null ? Answer::Id::null : kind == Kind::integer ? Answer::Id::integer : Answer::Id::other;
        a_.id_value = i;
      } else if (key_ == "result") a_.has_result = true;
      else if (key_ == "error") a_.has_error = true;
    } else if (depth_ == 2 && path_[1] == "error" && key_ == "code" && kind == Kind::integer) {
      a_.error_code = static_cast<int>(i);
    } else if (depth_ == 2 && path_[1] == "result" && key_ == "status" && kind == Kind::string) {
      a_.result_status = *s;
    } else if (depth_ == 3 && path_[1] == "result" && path_[2] == "stats" && key_ == "time_ms" &&
               (kind == Kind::number || kind == Kind::integer)) {
      a_.has_plan_time = true;
      a_.plan_time_ms = d;
    }
    return true;
  }

  Answer& a_;
  int depth_ = 0;
  std::string key_;
  std::vector<std::string> path_;
};

// ---------------------------------------------------------------------------------------
// Reader

class Reader {
 public:
  Reader(int fd, Run& run) : fd_(fd), run_(run) {}

  void run() {
    std::string buf;
    std::vector<char> chunk(1 << 16);
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, 200);
      if (r < 0 && errno == EINTR) continue;
      if (r == 0) continue;  // the threads waiting on answers own the timeouts
      const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) break;  // EOF (or error): the service closed its output
      const std::int64_t t = nowNs();  // one receive time per chunk: parsing does not count
      buf.append(chunk.data(), static_cast<std::size_t>(n));
      std::size_t start = 0;
      for (std::size_t nl; (nl = buf.find('\n', start)) != std::string::npos; start = nl + 1)
        handle(std::string_view(buf).substr(start, nl - start), t);
      buf.erase(0, start);
      run_.last_recv_ns.store(t);
      run_.notify();
    }
    if (!buf.empty()) problem(run_.unparseable_lines, "the last output line has no newline");
    run_.reader_cpu_s = threadCpuSeconds();
    run_.eof.store(true);
    run_.notify();
  }

 private:
  void problem(long& counter, const std::string& what) {
    ++counter;
    if (run_.first_problem.empty()) run_.first_problem = what;
  }

  // The envelope the service writes for a jump result, {"jsonrpc":"2.0","id":N,"result":{...}}:
  // read without a parser. Only answers to jumps not picked for the full check go this way.
  static bool fastJumpEnvelope(std::string_view line, std::int64_t& id) {
    constexpr std::string_view kHead = R"({"jsonrpc":"2.0","id":)";
    constexpr std::string_view kResult = R"(,"result":{)";
    if (line.size() < kHead.size() + 2 || line.substr(0, kHead.size()) != kHead || line.back() != '}') return false;
    std::size_t i = kHead.size();
    std::int64_t v = 0;
    const std::size_t digits_from = i;
    while (i < line.size() && line[i] >= '0' && line[i] <= '9' && i - digits_from < 18) v = v * 10 + (line[i++] - '0');
    if (i == digits_from || line.substr(i, kResult.size()) != kResult) return false;
    id = v;
    return true;
  }

  void handle(std::string_view line, std::int64_t t) {
    if (line.empty()) return;
    // Every answer is matched by id; the JSON of one jump answer in kFullCheckEvery, and of
    // every other answer, is validated by the full parser (a parse per line would cost this
    // driver as much CPU as the service spends answering, on the same two cores).
    std::int64_t fast_id = 0;
    if (++lines_ % kFullCheckEvery != 0 && fastJumpEnvelope(line, fast_id) && fast_id >= 1 &&
        static_cast<std::size_t>(fast_id) < run_.n_ids &&
        run_.slots[static_cast<std::size_t>(fast_id)].sent_ns.load(std::memory_order_acquire) != 0 &&
        run_.slots[static_cast<std::size_t>(fast_id)].kind == Kind::jump) {
      Slot& s = run_.slots[static_cast<std::size_t>(fast_id)];
      if (++s.answers > 1) {
        problem(run_.duplicates, "a second answer for id " + std::to_string(fast_id));
        return;
      }
      s.recv_ns = t;
      s.error_code = 0;
      s.result_ok = line.find(R"("next_apex":{)") != std::string_view::npos;
      ++fast_checked_;
      run_.last_jump_recv_ns[s.phase].store(t);
      if (s.phase == 1) run_.phase1_answered.fetch_add(1, std::memory_order_relaxed);
      run_.answered.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ++full_checked_;
    Answer a;
    AnswerSax sax(a);
    if (!Json::sax_parse(line.begin(), line.end(), &sax) || !a.object) {
      problem(run_.unparseable_lines, "an output line is not a JSON object: " + std::string(line.substr(0, 200)));
      return;
    }
    if (!a.jsonrpc_2 || a.has_result == a.has_error)
      problem(run_.not_jsonrpc, "not a JSON-RPC 2.0 response: " + std::string(line.substr(0, 200)));
    const int code = a.has_error ? a.error_code : 0;
    if (a.id == Answer::Id::absent || a.id == Answer::Id::null) {
      ++run_.null_id_answers;
      ++run_.null_id_codes[code];
      run_.answered.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (a.id != Answer::Id::integer) {
      problem(run_.bad_id_answers, "an answer with a non-integer id: " + std::string(line.substr(0, 200)));
      return;
    }
    const std::int64_t id = a.id_value;
    if (id < 1 || static_cast<std::size_t>(id) >= run_.n_ids ||
        run_.slots[static_cast<std::size_t>(id)].sent_ns.load(std::memory_order_acquire) == 0) {
      problem(run_.unknown_id_answers, "an answer for id " + std::to_string(id) + " which was never sent");
      return;
    }
    Slot& s = run_.slots[static_cast<std::size_t>(id)];
    if (++s.answers > 1) {
      problem(run_.duplicates, "a second answer for id " + std::to_string(id));
      return;
    }
    s.recv_ns = t;
    s.error_code = code;
    if (!a.has_error) {
      if (s.kind == Kind::jump) {
        s.result_ok = a.result_object && a.result_has_next_apex;
      } else if (s.kind == Kind::plan && a.result_object) {
        s.result_ok = a.result_status == "reached";
        if (a.has_plan_time) s.plan_time_ms = a.plan_time_ms;
      } else if (s.kind == Kind::version) {
        // Rare: the one answer worth a DOM.
        const Json j = Json::parse(line, nullptr, false);
        const Json& res = j["result"];
        version_ = res.is_string() ? res.get<std::string>() : res.dump();
      }
    }
    if (s.kind == Kind::jump) run_.last_jump_recv_ns[s.phase].store(t);
    if (s.kind == Kind::plan) run_.plans_answered.fetch_add(1, std::memory_order_relaxed);
    if (s.phase == 1) run_.phase1_answered.fetch_add(1, std::memory_order_relaxed);
    run_.answered.fetch_add(1, std::memory_order_relaxed);
  }

 public:
  std::string version_;
  long full_checked_ = 0, fast_checked_ = 0;

 private:
  static constexpr long kFullCheckEvery = 16;
  long lines_ = 0;
  int fd_;
  Run& run_;
};

// ---------------------------------------------------------------------------------------
// Process

struct Child {
  pid_t pid = -1;
  int to_child = -1;    ///< its stdin
  int from_child = -1;  ///< its stdout
};

Child spawnService(const Options& o) {
  int in_pipe[2], out_pipe[2];
  if (::pipe2(in_pipe, O_CLOEXEC) != 0 || ::pipe2(out_pipe, O_CLOEXEC) != 0)
    fatal(std::string("pipe2: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_pipe[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], 1);
  if (!o.service_stderr.empty())
    posix_spawn_file_actions_addopen(&fa, 2, o.service_stderr.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args = {o.binary, "serve"};
  args.insert(args.end(), o.serve_args.begin(), o.serve_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Child c;
  const int rc = ::posix_spawn(&c.pid, o.binary.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) fatal("cannot start " + o.binary + ": " + std::strerror(rc));
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  c.to_child = in_pipe[1];
  c.from_child = out_pipe[0];
  ::fcntl(c.to_child, F_SETFL, ::fcntl(c.to_child, F_GETFL) | O_NONBLOCK);
  g_child.store(c.pid);
  return c;
}

/// Waits up to `timeout_s` for the child; returns its wait status, or -1 after killing it.
int waitChild(pid_t pid, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      g_child.store(0);
      return status;
    }
    if (r < 0 && errno != EINTR) return -1;
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      g_child.store(0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// ---------------------------------------------------------------------------------------
// Report

struct Stats {
  std::size_t n = 0;
  double p50 = 0, p99 = 0, max = 0, mean = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {  // nearest rank
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

void printStats(const char* name, const Stats& s) {
  if (s.n == 0) {
    std::printf("  %-26s %8s\n", name, "none");
    return;
  }
  std::printf("  %-26s %8zu  p50 %9.3f  p99 %9.3f  max %9.3f  mean %9.3f ms\n", name, s.n, s.p50, s.p99, s.max,
              s.mean);
}

const char* verdict(bool ok) { return ok ? "PASS" : "FAIL"; }

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseArgs(argc, argv);
  ::signal(SIGPIPE, SIG_IGN);

  StreamBuilder builder(opt, loadPlanParams(opt));
  std::vector<Line> lines = builder.build();
  const std::int64_t shutdown_id = builder.nextId();
  const Line shutdown{request(shutdown_id, "shutdown", Json()), shutdown_id, Kind::shutdown, 3, 0};

  Run run(static_cast<std::size_t>(shutdown_id) + 1);
  long phase1_count = 0, expected_null = 0;
  std::map<Kind, long> sent_by_kind;
  for (const Line& l : lines) {
    if (l.id >= 0) {
      Slot& s = run.slots[static_cast<std::size_t>(l.id)];
      s.kind = l.kind;
      s.phase = l.phase;
      s.expect_code = l.expect_code;
    } else {
      ++expected_null;
    }
    if (l.phase == 1) ++phase1_count;
    ++sent_by_kind[l.kind];
  }
  run.slots[static_cast<std::size_t>(shutdown_id)].kind = Kind::shutdown;
  run.slots[static_cast<std::size_t>(shutdown_id)].phase = 3;

  std::printf("slipstep_load_service: %s serve; %ld jumps (%ld jump-only), %ld plans, %ld malformed "
              "(%ld expecting id null), window %ld, plans in flight %ld\n",
              opt.binary.c_str(), opt.jumps, opt.jump_only, opt.plans,
              sent_by_kind[Kind::malformed_id] + sent_by_kind[Kind::malformed_null], expected_null, opt.window,
              opt.max_plans_in_flight);
  std::fflush(stdout);

  const Child child = spawnService(opt);
  Run& r = run;
  Reader reader(child.from_child, r);
  Writer writer(child.to_child, opt, r);
  const std::int64_t t_start = nowNs();
  std::thread reader_thread([&] { reader.run(); });
  std::thread writer_thread([&] { writer.run(lines, phase1_count); });
  writer_thread.join();

  // Everything sent must be answered before shutdown, or shutdown would cancel plans.
  run.waitFor([&] { return run.answered.load() >= run.sent.load(); }, opt.timeout_s, "the last answers",
              /*must=*/false);
  const std::int64_t t_all_answered = run.last_recv_ns.load();
  bool shutdown_sent = false;
  if (!run.eof.load() && writer.send(shutdown)) {
    shutdown_sent = true;
    const long target = run.answered.load() + 1;  // lost answers stay lost; wait for one more
    run.waitFor([&] { return run.answered.load() >= target; }, opt.timeout_s, "the shutdown answer",
                /*must=*/false);
  }
  ::close(child.to_child);
  // After shutdown the service must close its output; give it the timeout, then kill.
  {
    std::unique_lock<std::mutex> lk(run.m);
    if (!run.cv.wait_for(lk, std::chrono::duration<double>(opt.timeout_s), [&] { return run.eof.load(); })) {
      lk.unlock();
      fatal("the service did not close its output within " + std::to_string(opt.timeout_s) + " s of shutdown");
    }
  }
  reader_thread.join();
  const int status = waitChild(child.pid, opt.timeout_s);
  ::close(child.from_child);

  // ---- Tally
  std::vector<double> lat_jump1, lat_jump2, lat_plan, lat_plan_service, lat_malformed, lat_version;
  long lost = 0, lost_malformed = 0, errors_valid = 0, jump_not_ok = 0, plan_not_reached = 0;
  long wrong_code = 0, malformed_answered_ok = 0;
  std::map<std::string, long> error_breakdown;
  std::int64_t first_jump1_sent = 0, first_jump2_sent = 0;
  for (std::size_t id = 1; id < run.n_ids; ++id) {
    const Slot& s = run.slots[id];
    const std::int64_t sent = s.sent_ns.load();
    if (sent == 0) continue;  // not sent (a run cut short)
    if (s.kind == Kind::jump && s.phase == 1 && first_jump1_sent == 0) first_jump1_sent = sent;
    if (s.phase == 2 && first_jump2_sent == 0) first_jump2_sent = sent;
    if (s.answers == 0) {
      ++lost;
      if (s.kind == Kind::malformed_id) ++lost_malformed;
      continue;
    }
    const double ms = static_cast<double>(s.recv_ns - sent) * 1e-6;
    const bool malformed = s.kind == Kind::malformed_id;
    if (s.error_code != 0) {
      ++error_breakdown[std::string(kindName(s.kind)) + " " + std::to_string(s.error_code)];
      if (!malformed) ++errors_valid;
      else if (s.error_code != s.expect_code) ++wrong_code;
    } else if (malformed) {
      ++malformed_answered_ok;
    }
    switch (s.kind) {
      case Kind::jump:
        (s.phase == 1 ? lat_jump1 : lat_jump2).push_back(ms);
        if (s.error_code == 0 && !s.result_ok) ++jump_not_ok;
        break;
      case Kind::plan:
        lat_plan.push_back(ms);
        if (s.plan_time_ms >= 0) lat_plan_service.push_back(s.plan_time_ms);
        if (s.error_code == 0 && !s.result_ok) ++plan_not_reached;
        break;
      case Kind::malformed_id: lat_malformed.push_back(ms); break;
      case Kind::version: lat_version.push_back(ms); break;
      default: break;
    }
  }
  for (const auto& [code, n] : run.null_id_codes) {
    error_breakdown["id null " + std::to_string(code)] += n;
  }
  long null_expected_code_mismatch = 0;  // null answers whose codes are not parse / invalid request
  for (const auto& [code, n] : run.null_id_codes)
    if (code != -32700 && code != -32600) null_expected_code_mismatch += n;

  const long jumps_done = static_cast<long>(lat_jump1.size() + lat_jump2.size());
  const double whole_s = static_cast<double>(t_all_answered - first_jump1_sent) * 1e-9;
  const double part1_s = static_cast<double>(run.last_jump_recv_ns[1].load() - first_jump1_sent) * 1e-9;
  const double part2_s = static_cast<double>(run.last_jump_recv_ns[2].load() - first_jump2_sent) * 1e-9;
  const double tp_whole = (first_jump1_sent > 0 && whole_s > 0) ? static_cast<double>(jumps_done) / whole_s : 0.0;
  const double tp_part1 = (!lat_jump1.empty() && part1_s > 0) ? static_cast<double>(lat_jump1.size()) / part1_s : 0.0;
  const double tp_part2 = (!lat_jump2.empty() && part2_s > 0) ? static_cast<double>(lat_jump2.size()) / part2_s : 0.0;
  const long null_excess = run.null_id_answers - expected_null;

  std::printf("service: %s\n", reader.version_.empty() ? "(no version answer)" : reader.version_.c_str());
  std::printf("run: %.3f s from the first jump to the last answer (%.3f s with start-up); driver CPU: writer %.2f s, "
              "reader %.2f s\n",
              whole_s, static_cast<double>(t_all_answered - t_start) * 1e-9, writer.writer_cpu_s, run.reader_cpu_s);
  std::printf("throughput (jump requests/s):\n");
  std::printf("  whole run (all jumps / first jump sent .. last answer)  %10.0f\n", tp_whole);
  std::printf("  %-55s %10.0f\n", ("jump-only part (" + std::to_string(lat_jump1.size()) + " jumps)").c_str(),
              tp_part1);
  std::printf("  mixed part, jumps only (first send .. last jump answer)  %10.0f\n", tp_part2);
  std::printf("latency (send .. receive, steady_clock):\n");
  printStats("jump (jump-only part)", stats(lat_jump1));
  printStats("jump (mixed part)", stats(lat_jump2));
  {
    std::vector<double> all = lat_jump1;
    all.insert(all.end(), lat_jump2.begin(), lat_jump2.end());
    printStats("jump (all)", stats(all));
  }
  printStats("plan Fig 6", stats(lat_plan));
  printStats("plan Fig 6, stats.time_ms", stats(lat_plan_service));
  printStats("malformed (with id)", stats(lat_malformed));
  printStats("version", stats(lat_version));
  std::printf("answers:\n");
  std::printf("  errors on valid requests   %ld\n", errors_valid);
  std::printf("  jump results infeasible (a status, not a step)  %ld\n", jump_not_ok);
  std::printf("  plans not reached          %ld\n", plan_not_reached);
  std::printf("  malformed lines            %ld sent: %zu answered by id (%ld wrong code, %ld with a result), "
              "%ld id-null errors for %ld expected\n",
              sent_by_kind[Kind::malformed_id] + sent_by_kind[Kind::malformed_null], lat_malformed.size(), wrong_code,
              malformed_answered_ok, run.null_id_answers, expected_null);
  for (const auto& [what, n] : error_breakdown) std::printf("    error %-34s %ld\n", what.c_str(), n);
  if (null_expected_code_mismatch > 0)
    std::printf("  id-null errors with codes other than -32700/-32600: %ld\n", null_expected_code_mismatch);
  std::printf("  lost                       %ld", lost);
  if (lost_malformed > 0) std::printf(" (%ld of them malformed lines with an id)", lost_malformed);
  std::printf("\n  duplicated                 %ld\n", run.duplicates);
  std::printf("  id-null answers beyond expected  %ld\n", null_excess);
  std::printf("  unknown-id / bad-id / unparseable / not JSON-RPC answers  %ld / %ld / %ld / %ld\n",
              run.unknown_id_answers, run.bad_id_answers, run.unparseable_lines, run.not_jsonrpc);
  std::printf("  answers parsed in full: %ld; jump answers checked by envelope and id only: %ld\n",
              reader.full_checked_, reader.fast_checked_);
  if (!run.first_problem.empty()) std::printf("  first problem: %s\n", run.first_problem.c_str());
  const bool exited_ok = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (status < 0) std::printf("  service exit: killed after %.0f s\n", opt.timeout_s);
  else if (WIFEXITED(status)) std::printf("  service exit: status %d%s\n", WEXITSTATUS(status), shutdown_sent ? " after shutdown" : " (before shutdown was sent)");
  else std::printf("  service exit: signal %d\n", WTERMSIG(status));

  const Stats plan_stats = stats(lat_plan);
  const bool ok_tp_part1 = tp_part1 >= 50000.0;
  const bool ok_tp_whole = tp_whole >= 50000.0;
  const bool ok_plan = opt.plans == 0 || (plan_stats.n > 0 && plan_stats.p99 < 20.0);
  const bool ok_integrity = lost == 0 && run.duplicates == 0 && null_excess == 0 && run.unknown_id_answers == 0 &&
                            run.bad_id_answers == 0 && run.unparseable_lines == 0;
  const bool ok_protocol = run.not_jsonrpc == 0 && errors_valid == 0 && wrong_code == 0 && malformed_answered_ok == 0;
  std::printf("verdicts:\n");
  std::printf("  jump throughput >= 50,000/s, jump-only part   %s (%.0f/s)\n", verdict(ok_tp_part1), tp_part1);
  std::printf("  jump throughput >= 50,000/s, whole run        %s (%.0f/s)\n", verdict(ok_tp_whole), tp_whole);
  std::printf("  Fig 6 plan p99 < 20 ms                        %s (%.3f ms)\n", verdict(ok_plan), plan_stats.p99);
  std::printf("  zero lost or duplicated                       %s (lost %ld, duplicated %ld, id-null excess %ld)\n",
              verdict(ok_integrity), lost, run.duplicates, null_excess);
  std::printf("  (info) protocol: valid requests answered, malformed refused with the expected code  %s\n",
              verdict(ok_protocol));
  std::printf("  (info) service exited 0 after shutdown        %s\n", verdict(exited_ok && shutdown_sent));
  if (!exited_ok || !shutdown_sent) return 2;
  return (ok_tp_part1 && ok_tp_whole && ok_plan && ok_integrity) ? 0 : 1;
}
