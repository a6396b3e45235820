#pragma once
/// \file
/// `slipstep serve`: newline-delimited JSON-RPC 2.0 (docs/INTERFACE.md, service
/// section). One request per input line, one response per output line.
///
/// Why it is shaped like this: `RpcService::handleLine` is the whole protocol for one line
/// (parse with limits, validate, dispatch, answer), so the same code runs under the stdin
/// loop, the protocol tests and the fuzzer. Slow methods (`plan`) run on a small worker pool
/// with a cancellation flag per request; everything else is answered on the reading thread,
/// so a long plan never delays `jump` or `$/cancelRequest`.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>

namespace slipstep::app {

struct ServiceLimits {
  std::size_t max_line = 64u << 20;  ///< bytes per input line (longer: -32600, line skipped)
  int max_depth = 64;                ///< JSON nesting depth, checked by a SAX pass before a DOM
  std::size_t max_batch = 1000;      ///< requests in one batch
};

struct ServiceOptions {
  ServiceLimits limits;
  /// Threads for `plan` requests; 0 runs everything synchronously on the calling thread
  /// (deterministic; used by the fuzzer).
  int workers = 2;
  /// If > 0, caps every plan's planner.time_limit [s] (the fuzzer keeps plans short).
  double max_plan_time = 0.0;
};

/// JSON-RPC error codes used by the service.
namespace rpc_error {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternalError = -32603;
inline constexpr int kRequestCancelled = -32800;
}  // namespace rpc_error

class RpcService {
 public:
  /// Receives each response as one line of JSON without the trailing newline; it may be
  /// called from worker threads, never concurrently (the service serialises calls).
  using Writer = std::function<void(const std::string& line)>;

  RpcService(ServiceOptions options, Writer writer);
  ~RpcService();  ///< cancels and joins outstanding work (see shutdown)
  RpcService(const RpcService&) = delete;
  RpcService& operator=(const RpcService&) = delete;

  /// Handles one input line (without its newline). Never throws; answers every request
  /// (notifications get no answer), possibly later from a worker thread.
  void handleLine(std::string_view line);

  /// Answers a line that was longer than limits.max_line (the reader skipped it without
  /// holding it in memory): -32600 with id null.
  void rejectOverlongLine(std::size_t bytes);

  /// True once a `shutdown` request has been answered: the caller should stop reading.
  [[nodiscard]] bool shutdownRequested() const;

  /// Waits until every accepted request has been answered.
  void drain();

  /// Stops: cancels plans in flight (they answer with their partial result or -32800),
  /// waits for them, and joins the workers. Idempotent.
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
