/// \file
/// slipstep_soak_service: what `slipstep serve` guarantees under load, as ratios measured in
/// one run on this machine (absolute rates do not carry from one machine to the next).
///
/// Why it is shaped like this: the service is a process behind two pipes, so the driver is
/// too: one thread writes requests at the times a schedule gives (open loop: arrivals do not
/// wait for answers, as independent clients would not), one thread reads and matches answers
/// by id, so every request is answered exactly once or counted lost or duplicated. Each judged
/// figure is a ratio of two measurements made minutes apart on the same machine:
///   1. service overhead per jump: wall time per answered jump (20,000 jumps, 64 different
///      ones in turn, 64-128 in flight, sent a block at a time) minus the in-process cost of
///      the same closed-form jumps (io::evaluate, linked here); target <= 5 us.
///   2. Fig 6 plan p99 beside a stream of jumps as fast as the service answers them (one plan
///      at a time, 1000 plans, three runs, the median p99) over the same plan's idle p50;
///      target <= 3. Also reported: the same beside jumps open loop at half the rate of 1.
///   3. overload: every slow method (plan, segment, experiment, execute, walk, campaign) and
///      jumps, first at half the sustainable rate (the rate the workers keep up with, from
///      each method's measured service time), then at --overload times it (default 4) for
///      --seconds (default 60): admitted requests' p99 over the unloaded p99 (target <= 2),
///      busy answers, lost 0, duplicated 0, and the service's RSS each second (flat).
/// The service runs with --workers W --queue Q (default 2 and 2: a queue as long as the
/// workers keeps an admitted request's wait under one service time; the default queue of 64
/// trades latency for fewer busy answers).
/// Exit status: 0 all targets met, 1 a target missed, 2 the run failed.
///
/// Usage: slipstep_soak_service [SLIPSTEP_BINARY] [--seconds S] [--overload F] [--workers W]
///        [--queue Q]

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <slipstep/io/json_codec.hpp>

extern char** environ;

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace io = slipstep::io;

struct Options {
  std::string binary = SLIPSTEP_BINARY;
  std::string data = SLIPSTEP_DATA_DIR;
  double seconds = 60.0;
  double overload = 4.0;
  int workers = 2;
  int queue = 2;
};

[[noreturn]] void fatal(const std::string& m) {
  std::fprintf(stderr, "slipstep_soak_service: %s\n", m.c_str());
  std::exit(2);
}

Json loadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) fatal("cannot open " + path);
  Json j = Json::parse(in, nullptr, false);
  if (j.is_discarded()) fatal(path + " is not JSON");
  j.erase("_comment");
  return j;
}

// ---------------------------------------------------------------------------------------
// The requests of every method, each a small real case from data/.

enum Kind { kJump, kPlan, kSegment, kExperiment, kExecute, kWalk, kCampaign, kKinds };
const char* const kNames[kKinds] = {"jump", "plan", "segment", "experiment", "execute", "walk", "campaign"};

struct Requests {
  Json params[kKinds];
  std::vector<Json> jumps;  ///< feasible variants of params[kJump]: the jumps sent, in turn
  std::string out_dir;
};

Requests makeRequests(const Options& o) {
  Requests r;
  r.params[kJump] = loadJson(o.data + "/requests/jump_fig3.json");
  // Different jumps in turn (apex height and speed, touch-down angle), so that neither the
  // service nor the in-process loop answers one input over and over; the robot stays the same,
  // as a client's would.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (r.jumps.size() < 64) {
    Json j = r.params[kJump];
    j["apex"]["y"] = 1.4 + 0.1 * u(rng);
    j["apex"]["vx"] = 2.0 + 0.2 * u(rng);
    j["alpha_td"] = j["alpha_td"].get<double>() + 0.02 * u(rng);
    io::JumpRequest jr;
    io::readJumpRequest(j, jr);
    if (io::evaluate(jr).ok()) r.jumps.push_back(j);
  }
  Json plan = loadJson(o.data + "/requests/piovan_fig6.json");
  plan["terrain_file"] = o.data + "/terrains/piovan_fig6.json";
  r.params[kPlan] = plan;
  r.params[kSegment] = {{"terrain", loadJson(o.data + "/terrains/water.json")}, {"resolution", 0.05}};
  r.params[kExperiment] = {{"regulate", "speed"},
                           {"slip", {{"k_over_m", 100}, {"l_k0", 0.5}, {"l_act0", 0.5}, {"l_to", {{"min", 0.8}, {"max", 1.2}}}}},
                           {"generator", {{"kind", "gaussian-steps"}, {"seed", 14}, {"length", 60}, {"step", 0.6}, {"sigma", 0.3}, {"lead_in", 2.0}}},
                           {"start", {{"apex", {{"x", 0}, {"y", 2.5}, {"vx", 2.3}}}}},
                           {"alpha_td", 1.3962634015954636},
                           {"target", 2.0},
                           {"steps", 20},
                           {"options", {{"check_leg_clearance", false}}}};
  r.params[kExecute] = {{"plan", loadJson(o.data + "/regression/tamaddoni3_flat.plan.json")},
                        {"model", o.data + "/models/tamaddoni3.json"}};
  r.params[kWalk] = {{"controller", "slip"}, {"steps", 20}};
  r.out_dir = (std::filesystem::temp_directory_path() / "slipstep-soak").string();
  std::filesystem::remove_all(r.out_dir);
  r.params[kCampaign] = {
      {"campaign",
       {{"format", "slipstep.campaign/1"},
        {"name", "soak"},
        {"seeds", {{"first", 1}, {"count", 1}}},
        {"robots",
         {{{"model", o.data + "/models/tamaddoni3.json"},
           {"start", {{"apex", {{"x", 0.0}, {"y", 0.18}, {"vx", 0.3}}}}},
           {"goal", {{"x", 0.5}}},
           {"roughness", {0.001}},
           {"families",
            {{{"name", "steps"},
              {"generator",
               {{"kind", "gaussian-steps"}, {"length", 0.9}, {"step", 0.1}, {"lead_in", 0.25}, {"edge_margin", 0.005}}}}}}}}}}},
      {"out", r.out_dir}};
  return r;
}

// The params of the n-th request of a kind: each campaign writes its own folder (a campaign
// resumes from its folder, and a finished one would cost nothing).
Json paramsFor(const Requests& r, Kind k, long n) {
  if (k != kCampaign) return r.params[k];
  Json p = r.params[k];
  p["out"] = r.out_dir + "/" + std::to_string(n);
  return p;
}

// ---------------------------------------------------------------------------------------
// A service session: requests out, answers matched by id.

struct Answer {
  Kind kind = kJump;
  double latency_ms = 0.0;
  int code = 0;  ///< 0 result, else the error code
};

class Session {
 public:
  explicit Session(const Options& o) {
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) fatal("pipe2 failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    std::vector<std::string> args = {o.binary,        "serve",   "--workers", std::to_string(o.workers),
                                     "--queue",       std::to_string(o.queue), "--data-root", o.data,
                                     "--data-root",   std::filesystem::temp_directory_path().string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (::posix_spawn(&pid_, o.binary.c_str(), &fa, nullptr, argv.data(), environ) != 0) fatal("cannot start " + o.binary);
    posix_spawn_file_actions_destroy(&fa);
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
    reader_ = std::thread([this] { readLoop(); });
  }
  ~Session() {
    if (to_ >= 0) ::close(to_);
    if (reader_.joinable()) reader_.join();
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }

  /// Sends one request; returns its id. The params are serialised once per kind (the
  /// driver shares the cores with the service: its own JSON work would be measured too).
  long send(Kind k, const Json& params) { return sendMany(k, params, 1); }
  /// Sends `count` requests of one kind in one write(2) (a system call per line would cost
  /// the driver more than the service spends on a jump); returns the first id.
  long sendMany(Kind k, const Json& params, int count) {
    std::string& body = cached_[k];
    if (k == kCampaign || body.empty()) body = params.dump();
    std::string lines;
    lines.reserve(static_cast<std::size_t>(count) * (body.size() + 64));
    const long first = next_id_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const Clock::time_point now = Clock::now();
      for (int n = 0; n < count; ++n) {
        const long id = next_id_++;
        const std::string& b = k == kJump && !jump_bodies_.empty() ? jump_bodies_[next_jump_++ % jump_bodies_.size()] : cached_[k];
        lines.append("{\"jsonrpc\":\"2.0\",\"id\":").append(std::to_string(id)).append(",\"method\":\"");
        lines.append(kNames[k]).append("\",\"params\":").append(b).append("}\n");
        pending_[id] = {k, now};
      }
    }
    writeAll(lines);
    return first;
  }
  /// The jumps to send in turn (their params serialised once).
  void setJumps(const std::vector<Json>& jumps) {
    for (const Json& j : jumps) jump_bodies_.push_back(j.dump());
  }
  void shutdown() { writeAll(Json{{"jsonrpc", "2.0"}, {"id", -1}, {"method", "shutdown"}}.dump() + "\n"); }

  /// Waits until at most `left` requests are unanswered (or `timeout_s` passes).
  bool isPending(long id) {
    std::lock_guard<std::mutex> lock(mutex_);
    return pending_.count(id) > 0;
  }
  bool waitPending(std::size_t left, double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    waiting_for_ = left;
    const bool done =
        cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return pending_.size() <= left; });
    waiting_for_ = kNobodyWaits;
    return done;
  }
  std::size_t pending() {
    std::lock_guard<std::mutex> lock(mutex_);
    return pending_.size();
  }
  std::vector<Answer> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Answer> a;
    a.swap(answers_);
    return a;
  }
  long duplicated() const { return duplicated_.load(); }
  /// The service's resident set (kB), from /proc.
  long rssKb() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
    return -1;
  }

 private:
  struct Pending {
    Kind kind;
    Clock::time_point sent;
  };
  void writeAll(const std::string& s) {
    std::lock_guard<std::mutex> lock(write_mutex_);
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(to_, s.data() + done, s.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fatal("the service stopped reading");
      done += static_cast<std::size_t>(n);
    }
  }
  void readLoop() {
    std::string buf;
    char chunk[1 << 16];
    for (;;) {
      const ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;
      buf.append(chunk, static_cast<std::size_t>(n));
      std::size_t start = 0;
      for (std::size_t nl; (nl = buf.find('\n', start)) != std::string::npos; start = nl + 1) {
        const Clock::time_point now = Clock::now();
        // The service writes {"jsonrpc":"2.0","id":N,"result"|"error":{"code":C,...}: the id and
        // the code are read where they stand, not by a full parse.
        const char* line = buf.data() + start;
        const char* idp = static_cast<const char*>(memmem(line, nl - start, "\"id\":", 5));
        if (!idp) continue;
        char* after = nullptr;
        const long id = std::strtol(idp + 5, &after, 10);
        if (after == idp + 5) continue;
        int code = 0;
        if (std::strncmp(after, ",\"error\":{\"code\":", 17) == 0) code = static_cast<int>(std::strtol(after + 17, nullptr, 10));
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = pending_.find(id);
        if (it == pending_.end()) {
          if (id >= 0) ++duplicated_;
          continue;
        }
        Answer a;
        a.kind = it->second.kind;
        a.latency_ms = std::chrono::duration<double, std::milli>(now - it->second.sent).count();
        a.code = code;
        answers_.push_back(a);
        pending_.erase(it);
        // Woken only when what it waits for has come: a wake-up per answer would make the
        // driver's threads compete with the service for the cores it measures.
        if (pending_.size() <= waiting_for_) cv_.notify_all();
      }
      buf.erase(0, start);
    }
  }

  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::thread reader_;
  std::mutex mutex_, write_mutex_;
  std::condition_variable cv_;
  static constexpr std::size_t kNobodyWaits = static_cast<std::size_t>(-1) / 2;
  std::size_t waiting_for_ = kNobodyWaits;  ///< the count waitPending waits for (under mutex_)
  std::map<long, Pending> pending_;
  std::vector<Answer> answers_;
  std::atomic<long> duplicated_{0};
  long next_id_ = 1;
  std::string cached_[kKinds];
  std::vector<std::string> jump_bodies_;
  std::size_t next_jump_ = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size()))));
  return v[i];
}

const char* verdict(bool ok) { return ok ? "PASS" : "FAIL"; }

// Open loop: `rate_slow` slow requests per second (the kinds in turn) plus `jumps_per_slow`
// jumps for each, for `seconds`; returns the answers and samples RSS once a second.
std::vector<Answer> openLoop(Session& s, const Requests& r, double rate_slow, int jumps_per_slow, double seconds,
                             std::vector<long>* rss) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> gap(rate_slow);
  const Clock::time_point t0 = Clock::now();
  Clock::time_point next = t0, next_rss = t0;
  int k = 0;
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    std::this_thread::sleep_until(next);
    const Kind kind = static_cast<Kind>(1 + (k % (kKinds - 1)));
    s.send(kind, paramsFor(r, kind, k++));
    for (int j = 0; j < jumps_per_slow; ++j) s.send(kJump, r.params[kJump]);
    next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(gap(rng)));
    if (rss && Clock::now() >= next_rss) {
      rss->push_back(s.rssKb());
      next_rss += std::chrono::seconds(1);
    }
  }
  s.waitPending(0, 330.0);  // the server's time cap bounds every request
  return s.take();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  int i = 1;
  if (argc > 1 && argv[1][0] != '-') o.binary = argv[i++];
  for (; i < argc; ++i) {
    const std::string f = argv[i];
    if (i + 1 >= argc) fatal(f + " needs a value");
    const double v = std::atof(argv[++i]);
    if (f == "--seconds" && v >= 1 && v <= 3600) o.seconds = v;
    else if (f == "--overload" && v >= 1 && v <= 100) o.overload = v;
    else if (f == "--workers" && v >= 1 && v <= 64) o.workers = static_cast<int>(v);
    else if (f == "--queue" && v >= 1 && v <= 100000) o.queue = static_cast<int>(v);
    else fatal("bad option " + f + " (usage: [BINARY] [--seconds S] [--overload F] [--workers W] [--queue Q])");
  }
  const Requests r = makeRequests(o);
  std::printf("slipstep_soak_service: %s serve --workers %d --queue %d; overload x%.1f for %.0f s\n", o.binary.c_str(),
              o.workers, o.queue, o.overload, o.seconds);
  bool ok = true;

  // 1. Service overhead per jump.
  std::vector<io::JumpRequest> jrs(r.jumps.size());
  for (std::size_t n = 0; n < jrs.size(); ++n) io::readJumpRequest(r.jumps[n], jrs[n]);
  constexpr int kInProcess = 200000;
  double sink = 0.0;
  const auto c0 = Clock::now();
  for (std::size_t n = 0, c = 0; n < kInProcess; ++n, c = c + 1 == jrs.size() ? 0 : c + 1)
    sink += io::evaluate(jrs[c]).next_apex.y;
  const double in_process_us = std::chrono::duration<double, std::micro>(Clock::now() - c0).count() / kInProcess;
  double per_jump_us = 0.0;
  {
    Session s(o);
    s.setJumps(r.jumps);
    for (int n = 0; n < 1000; ++n) s.send(kJump, r.params[kJump]);  // warm up
    s.waitPending(0, 30);
    (void)s.take();
    // Between 64 and 128 in flight, topped up a block at a time.
    constexpr int kJumps = 20000, kWindow = 128;
    const auto t0 = Clock::now();
    for (int sent = 0; sent < kJumps;) {
      s.waitPending(kWindow / 2, 30);
      const int n = std::min(kJumps - sent, kWindow - static_cast<int>(s.pending()));
      s.sendMany(kJump, r.params[kJump], n);
      sent += n;
    }
    s.waitPending(0, 30);
    per_jump_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kJumps;
    s.shutdown();
  }
  const double overhead = per_jump_us - in_process_us;
  std::printf("1. jump: %.2f us per answered jump through the service (20,000, 64-128 in flight), %.2f us in process "
              "(%.3g): overhead %.2f us  %s (<= 5 us)\n",
              per_jump_us, in_process_us, sink / kInProcess, overhead, verdict(overhead <= 5.0));
  ok = ok && overhead <= 5.0;

  // 2. Fig 6 plan: idle p50 against p99 under a mixed load.
  double idle_p50 = 0.0, mixed_p50 = 0.0, mixed_p99 = 0.0;
  std::string mixed_p99s;
  long jumps_beside_plans = 0, jumps_open_loop = 0;
  double jump_rate = 0.0, open_p50 = 0.0, open_p99 = 0.0;
  {
    Session s(o);
    s.setJumps(r.jumps);
    std::vector<double> idle;
    for (int n = 0; n < 40; ++n) {
      s.send(kPlan, r.params[kPlan]);
      s.waitPending(0, 30);
      for (const Answer& a : s.take()) idle.push_back(a.latency_ms);
    }
    idle_p50 = percentile(idle, 0.5);
    // One plan at a time (the next sent when the last is answered) beside a stream of jumps.
    // Judged: jumps as fast as the service answers them (64-128 in flight, as in 1.), the
    // heaviest jump load there is. Reported: jumps open loop at half the rate measured in 1.,
    // a block every millisecond. 1000 plans each, and the judged run three times (its median
    // p99 is judged), so that p99 is not one unlucky plan: on two cores shared with the
    // driver, a plan that loses its core for one scheduler slice (~3 ms) is the tail.
    auto planBesideJumps = [&](double rate, long& jumps) {
      constexpr int kPlans = 1000, kWindow = 128;
      long plan_id = -1;
      int plans = 0;
      jumps = 0;
      const Clock::time_point t0 = Clock::now();
      Clock::time_point tick = t0;
      while (plans < kPlans || s.isPending(plan_id)) {
        if (plans < kPlans && !s.isPending(plan_id)) {
          plan_id = s.send(kPlan, r.params[kPlan]);
          ++plans;
        }
        int m = 0;
        if (rate > 0.0) {
          tick += std::chrono::milliseconds(1);
          std::this_thread::sleep_until(tick);
          const double due = rate * std::chrono::duration<double>(Clock::now() - t0).count();
          m = static_cast<int>(std::min(due - static_cast<double>(jumps), 100000.0));
        } else {
          s.waitPending(kWindow / 2, 30);
          m = kWindow - static_cast<int>(s.pending());
        }
        if (m > 0) s.sendMany(kJump, r.params[kJump], m);
        jumps += std::max(m, 0);
      }
      s.waitPending(0, 60);
      std::vector<double> latencies;
      for (const Answer& a : s.take()) {
        if (a.kind != kPlan) continue;
        if (a.code != 0) fatal("a plan beside the jumps failed (code " + std::to_string(a.code) + ")");
        latencies.push_back(a.latency_ms);
      }
      return latencies;
    };
    std::vector<double> p50s, p99s;
    for (int rep = 0; rep < 3; ++rep) {
      const std::vector<double> mixed = planBesideJumps(0.0, jumps_beside_plans);
      p50s.push_back(percentile(mixed, 0.5));
      p99s.push_back(percentile(mixed, 0.99));
    }
    for (double v : p99s) mixed_p99s += (mixed_p99s.empty() ? "" : ", ") + std::to_string(v).substr(0, 4);
    jump_rate = 0.5e6 / per_jump_us;
    const std::vector<double> open_loop = planBesideJumps(jump_rate, jumps_open_loop);
    open_p50 = percentile(open_loop, 0.5);
    open_p99 = percentile(open_loop, 0.99);
    mixed_p50 = percentile(p50s, 0.5);
    mixed_p99 = percentile(p99s, 0.5);
    s.shutdown();
  }
  const double plan_ratio = mixed_p99 / idle_p50;
  std::printf("2. Fig 6 plan: idle p50 %.2f ms (40 alone); beside jumps as fast as they are answered (3 runs of 1000 "
              "plans one at a time, %ld jumps in the last) median p50 %.2f ms, median p99 %.2f ms (p99s %s): ratio p99/idle "
              "p50 %.2f  %s (<= 3)\n",
              idle_p50, jumps_beside_plans, mixed_p50, mixed_p99, mixed_p99s.c_str(), plan_ratio,
              verdict(plan_ratio <= 3.0));
  std::printf("   beside %.0f jumps/s open loop (half of 1.; %ld jumps): p50 %.2f ms, p99 %.2f ms, ratio %.2f "
              "(reported)\n",
              jump_rate, jumps_open_loop, open_p50, open_p99, open_p99 / idle_p50);
  ok = ok && plan_ratio <= 3.0;

  // 3. Overload.
  Session s(o);
  s.setJumps(r.jumps);
  double service_ms[kKinds] = {};
  for (int rep = 0; rep < 3; ++rep)
    for (int k = 1; k < kKinds; ++k) {
      s.send(static_cast<Kind>(k), paramsFor(r, static_cast<Kind>(k), 100000 + rep));
      s.waitPending(0, 330);
      for (const Answer& a : s.take()) {
        if (a.code != 0) fatal(std::string(kNames[k]) + " failed in calibration (code " + std::to_string(a.code) + ")");
        service_ms[k] += a.latency_ms / 3.0;
      }
    }
  double mean_ms = 0.0;
  std::printf("3. service time of each method alone (mean of 3):");
  for (int k = 1; k < kKinds; ++k) {
    std::printf(" %s %.1f ms%s", kNames[k], service_ms[k], k + 1 < kKinds ? "," : "\n");
    mean_ms += service_ms[k] / (kKinds - 1);
  }
  const double sustainable = o.workers * 1000.0 / mean_ms;  // slow requests per second
  constexpr int kJumpsPerSlow = 20;
  std::printf("   sustainable: %.1f slow requests/s (%d workers / %.1f ms), each with %d jumps\n", sustainable, o.workers,
              mean_ms, kJumpsPerSlow);

  auto report = [&](const char* what, const std::vector<Answer>& answers, double* p99_out) {
    std::vector<double> admitted, per[kKinds];
    long busy = 0, errors = 0;
    for (const Answer& a : answers) {
      if (a.code <= -32000 && a.code >= -32099) {
        ++busy;
        continue;
      }
      if (a.code != 0) ++errors;
      if (a.kind != kJump) admitted.push_back(a.latency_ms);
      per[a.kind].push_back(a.latency_ms);
    }
    *p99_out = percentile(admitted, 0.99);
    std::printf("   %s: %zu answers, %ld busy, %ld other errors; admitted slow requests p50 %.1f ms, p99 %.1f ms; "
                "jumps p50 %.2f ms, p99 %.2f ms\n",
                what, answers.size(), busy, errors, percentile(admitted, 0.5), *p99_out, percentile(per[kJump], 0.5),
                percentile(per[kJump], 0.99));
    std::printf("     p99 by method:");
    for (int k = 1; k < kKinds; ++k) std::printf(" %s %.1f", kNames[k], percentile(per[k], 0.99));
    std::printf(" ms\n");
    return busy;
  };
  const double unloaded_s = std::min(20.0, o.seconds);
  double p99_unloaded = 0.0, p99_overload = 0.0;
  report("unloaded (0.5x sustainable)", openLoop(s, r, 0.5 * sustainable, kJumpsPerSlow, unloaded_s, nullptr), &p99_unloaded);
  std::vector<long> rss;
  const std::vector<Answer> over = openLoop(s, r, o.overload * sustainable, kJumpsPerSlow, o.seconds, &rss);
  const long busy = report("overload", over, &p99_overload);
  const long lost = static_cast<long>(s.pending());
  const long duplicated = s.duplicated();
  const long rss_first = rss.empty() ? -1 : rss.front(), rss_last = rss.empty() ? -1 : rss.back();
  const long rss_max = rss.empty() ? -1 : *std::max_element(rss.begin(), rss.end());
  const long rss_mid = rss.empty() ? -1 : rss[rss.size() / 2];
  std::printf("   RSS: first %ld kB, middle %ld kB, last %ld kB, max %ld kB (%zu samples)\n", rss_first, rss_mid, rss_last,
              rss_max, rss.size());
  const double ratio = p99_overload / p99_unloaded;
  const bool flat = rss_last <= rss_mid + rss_mid / 5;  // no growth in the second half beyond 20 %
  std::printf("   admitted p99 overload / unloaded: %.2f  %s (<= 2)\n", ratio, verdict(ratio <= 2.0));
  std::printf("   busy answers %ld  %s (> 0: the overload was answered, not queued)\n", busy, verdict(busy > 0));
  std::printf("   lost %ld, duplicated %ld  %s\n", lost, duplicated, verdict(lost == 0 && duplicated == 0));
  std::printf("   RSS flat over the second half  %s\n", verdict(flat));
  ok = ok && ratio <= 2.0 && busy > 0 && lost == 0 && duplicated == 0 && flat;
  s.shutdown();
  std::printf("verdict: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
