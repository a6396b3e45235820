#pragma once
/// \file
/// Cooperative cancellation shared by every long computation (plans, executions, walks,
/// experiments, segmentations, campaigns): a read-only view of a flag someone else sets.
///
/// Why it is shaped like this: the owner of the work (the service's request table, a
/// campaign, a test) holds the `std::atomic<bool>`; the work only polls it, cheaply (one relaxed
/// load), often enough that a stop lands within milliseconds. Work that polls deep inside a
/// loop it cannot unwind cleanly (a torque law called by an integrator) throws `Cancelled`
/// instead, and the layer that owns the partial result catches it and reports what it has.
#include <atomic>
#include <stdexcept>

namespace slipstep::common {

class StopToken {
 public:
  StopToken() = default;  ///< never stops
  explicit StopToken(const std::atomic<bool>* flag) : flag_(flag) {}
  [[nodiscard]] bool cancelled() const { return flag_ && flag_->load(std::memory_order_relaxed); }
  /// Throws Cancelled once the flag is set.
  void throwIfCancelled() const;
  [[nodiscard]] bool active() const { return flag_ != nullptr; }

 private:
  const std::atomic<bool>* flag_ = nullptr;
};

/// Thrown by work that was stopped where it could not return a partial result itself.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

inline void StopToken::throwIfCancelled() const {
  if (cancelled()) throw Cancelled();
}

}  // namespace slipstep::common
