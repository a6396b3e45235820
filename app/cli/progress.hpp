#pragma once
// Progress of a long command on stderr: on a terminal a bar redrawn in place, otherwise one plain
// line whenever another tenth is done (a log gets at most ten lines). Shared by `experiment
// sweep` and `campaign`.
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace slipstep::app {

class ProgressReporter {
 public:
  /// `what` names the command in plain lines ("slipstep campaign"), `unit` what is counted
  /// ("runs"); `quiet`: print nothing.
  ProgressReporter(std::string what, std::string unit, bool quiet)
      : what_(std::move(what)), unit_(std::move(unit)), quiet_(quiet), tty_(::isatty(::fileno(stderr)) == 1) {}

  [[nodiscard]] bool tty() const { return tty_; }

  /// `done` of `total`, with `extra` appended ("3 succeeded").
  void update(std::size_t done, std::size_t total, const std::string& extra = {}) {
    if (quiet_ || total == 0) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (tty_) {
      constexpr int kBar = 40;
      const int filled = static_cast<int>(kBar * done / total);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu %s %.1f s%s%s", std::string(filled, '#').c_str(),
                   std::string(kBar - filled, '.').c_str(), done, total, unit_.c_str(), s, extra.empty() ? "" : ", ",
                   extra.c_str());
      std::fflush(stderr);
      drawn_ = true;
      return;
    }
    bool crossed = false;
    while (next_line_ <= 10 && done * 10 >= next_line_ * total) {
      crossed = crossed || next_line_ > 0;
      ++next_line_;
    }
    if (crossed)
      std::fprintf(stderr, "%s: %zu/%zu %s%s%s\n", what_.c_str(), done, total, unit_.c_str(), extra.empty() ? "" : ", ",
                   extra.c_str());
  }

  /// Ends the bar's line (a terminal only).
  void finish() {
    if (tty_ && drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string what_, unit_;
  bool quiet_ = false, tty_ = false, drawn_ = false;
  std::size_t next_line_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace slipstep::app
