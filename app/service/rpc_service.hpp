#pragma once
/// \file
/// `slipstep serve`: newline-delimited JSON-RPC 2.0 (docs/INTERFACE.md, service
/// section). One request per input line, one response per output line.
///
/// Why it is shaped like this: `RpcService::handleLine` is the whole protocol for one line
/// (parse with limits, validate, dispatch, answer), so the same code runs under the stdin
/// loop, the protocol tests and the fuzzer. The reading thread only reads, parses and
/// dispatches: it answers the quick methods (jump, version, shutdown, $/cancelRequest) and
/// queues everything else on a small worker pool, params unread, so nothing a request holds
/// (a file to read, a terrain to segment, a long line to parse) delays the jumps behind it.
/// Each queued request is a flight with a stop flag that $/cancelRequest, shutdown and the
/// server's time cap set; its work polls it (common::StopToken). The queue is bounded: past
/// it a request is answered busy at once rather than waiting without end.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::app {

struct ServiceLimits {
  std::size_t max_line = 64u << 20;  ///< bytes per input line (longer: -32600, line skipped)
  int max_depth = 64;                ///< JSON nesting depth, checked by a SAX pass before a DOM
  std::size_t max_batch = 1000;      ///< requests in one batch
  /// Lines longer than this (bytes) are parsed on a worker, not on the reading thread.
  std::size_t inline_parse = 256u << 10;
  double max_candidates = 2e5;          ///< candidate footholds a `segment` answer may list
  std::size_t max_execute_steps = 1000;  ///< steps of a plan `execute` runs
  /// Lines up to this many bytes are first offered to the fast jump reader (plain_jump.hpp);
  /// 0 sends every line the general way (the tests compare the two).
  std::size_t plain_jump = 4096;
};

struct ServiceOptions {
  ServiceLimits limits;
  /// Threads for `plan` requests; 0 runs everything synchronously on the calling thread
  /// (deterministic; used by the fuzzer).
  int workers = 2;
  /// If > 0, caps every plan's planner.time_limit [s] (the fuzzer keeps plans short).
  double max_plan_time = 0.0;
  /// Requests waiting for a worker; one more is answered busy (-32001, data.retry_after_ms).
  std::size_t queue = 64;
  /// s: every request's work is stopped this long after it arrived (-32800; a plan's
  /// time_limit is capped to it and answers its best plan).
  double max_time = 300.0;
  /// Directories a request may name files in (resolved, ".." and symlinks followed); empty:
  /// the working directory.
  std::vector<std::string> data_roots;
};

/// JSON-RPC error codes used by the service.
namespace rpc_error {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternalError = -32603;
inline constexpr int kRequestCancelled = -32800;
inline constexpr int kServerBusy = -32001;  ///< the queue is full; data.retry_after_ms
}  // namespace rpc_error

class RpcService {
 public:
  /// Receives each response as one line of JSON without the trailing newline; it may be
  /// called from worker threads, never concurrently (the service serialises calls).
  using Writer = std::function<void(const std::string& line)>;

  /// Throws common::FieldError("--data-root", rule) for a root that is not a directory.
  RpcService(ServiceOptions options, Writer writer);
  ~RpcService();  ///< cancels and joins outstanding work (see shutdown)
  RpcService(const RpcService&) = delete;
  RpcService& operator=(const RpcService&) = delete;

  /// Handles one input line (without its newline). Never throws; answers every request
  /// (notifications get no answer), possibly later from a worker thread.
  void handleLine(std::string_view line);
  /// The same for a line read in pieces (joined in order); a long one is joined and parsed
  /// on a worker.
  void handleLine(std::vector<std::string>&& pieces);

  /// Answers a line that was longer than limits.max_line (the reader skipped it without
  /// holding it in memory): -32600 with id null.
  void rejectOverlongLine(std::size_t bytes);

  /// True once a `shutdown` request has been answered: the caller should stop reading.
  [[nodiscard]] bool shutdownRequested() const;

  /// Waits until every accepted request has been answered.
  void drain();

  /// Stops: every request in flight is stopped (it answers -32800 with what it had done),
  /// the queued ones are answered -32800 without running, the workers are joined. Idempotent.
  void shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The `slipstep serve` loop: reads lines from the file descriptor `in_fd` (with read(2),
/// which returns what has arrived: a stream's read would wait to fill its buffer) until EOF
/// or `shutdown`, writes responses to `out` (flushed after each), logs to `log`. Returns the
/// process exit code.
int runService(int in_fd, std::ostream& out, std::ostream& log, const ServiceOptions& options);

/// `version` result and log banner.
[[nodiscard]] std::string serviceVersion();

}  // namespace slipstep::app
