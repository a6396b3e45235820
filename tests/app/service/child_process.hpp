#pragma once
/// \file
/// A child process with its stdin, stdout and stderr on pipes, for the protocol tests of
/// `slipstep serve`.
///
/// Why it is shaped like this: the service is tested as a user meets it, through its pipes.
/// Every call that waits (send, readLine, waitExit) also drains the child's stdout and
/// stderr into buffers, so a chatty child can never block on a full pipe while the test is
/// writing to it (the classic two-pipe deadlock), and a test never blocks forever: each
/// wait has a timeout in milliseconds. The child is killed (SIGKILL) on destruction if it
/// is still running.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

extern char** environ;

namespace slipstep::test {

class ChildProcess {
 public:
  using Clock = std::chrono::steady_clock;

  /// Starts `binary` with `args` (argv[1..]). Throws std::runtime_error if it cannot start.
  ChildProcess(const std::string& binary, const std::vector<std::string>& args) {
    // A write to a child that has exited must be an error code, not a signal that kills
    // the test runner.
    ::signal(SIGPIPE, SIG_IGN);
    int in[2], out[2], err[2];
    if (::pipe2(in, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    if (::pipe2(out, O_CLOEXEC) != 0) {
      closeBoth(in);
      throw std::runtime_error("pipe2 failed");
    }
    if (::pipe2(err, O_CLOEXEC) != 0) {
      closeBoth(in);
      closeBoth(out);
      throw std::runtime_error("pipe2 failed");
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    // dup2 clears FD_CLOEXEC on the targets; every other pipe end closes on exec.
    posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);

    std::vector<std::string> storage;
    storage.push_back(binary);
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : storage) argv.push_back(s.data());
    argv.push_back(nullptr);

    const int rc = ::posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[0]);
    ::close(out[1]);
    ::close(err[1]);
    if (rc != 0) {
      ::close(in[1]);
      ::close(out[0]);
      ::close(err[0]);
      pid_ = -1;
      throw std::runtime_error("cannot start " + binary + ": " + std::strerror(rc));
    }
    stdin_ = in[1];
    stdout_ = out[0];
    stderr_ = err[0];
    for (int fd : {stdin_, stdout_, stderr_}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  }

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  ~ChildProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
    for (int* fd : {&stdin_, &stdout_, &stderr_}) closeFd(*fd);
  }

  [[nodiscard]] pid_t pid() const { return pid_; }

  /// Writes `line` and a newline to the child's stdin. Returns false if the child's stdin
  /// is closed (the child exited or closed it) or the write did not finish in time.
  bool send(std::string_view line, int timeout_ms = 10000) {
    std::string bytes(line);
    bytes.push_back('\n');
    return sendRaw(bytes, timeout_ms);
  }

  /// Writes `bytes` as they are (no newline added).
  bool sendRaw(std::string_view bytes, int timeout_ms = 10000) {
    if (stdin_ < 0) return false;
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(stdin_, bytes.data() + done, bytes.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return false;  // EPIPE: child gone
      const int left = remainingMs(deadline);
      if (left <= 0) return false;
      pump(left, /*want_write=*/true);
    }
    return true;
  }

  /// The next line of the child's stdout without its newline, or nullopt if none arrived
  /// within `timeout_ms` (0: only what is already available) or stdout reached its end.
  std::optional<std::string> readLine(int timeout_ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const std::size_t nl = out_buf_.find('\n');
      if (nl != std::string::npos) {
        std::string line = out_buf_.substr(0, nl);
        out_buf_.erase(0, nl + 1);
        return line;
      }
      if (stdout_ < 0) return std::nullopt;  // end of output, no complete line left
      const int left = remainingMs(deadline);
      if (left <= 0) {
        pump(0, false);  // take whatever is there already
        if (out_buf_.find('\n') == std::string::npos) return std::nullopt;
        continue;
      }
      pump(left, false);
    }
  }

  /// Bytes of stdout received after the last complete line (a line without its newline).
  [[nodiscard]] const std::string& pendingOutput() const { return out_buf_; }

  /// True once the child's stdout has reached its end.
  [[nodiscard]] bool stdoutClosed() const { return stdout_ < 0; }

  /// Everything the child wrote to stderr so far (the last few MiB).
  [[nodiscard]] const std::string& stderrText() {
    pump(0, false);
    return err_buf_;
  }

  /// Closes the child's stdin: the child sees end of input.
  void closeStdin() { closeFd(stdin_); }

  /// Waits for the child to exit: its exit code, 128 + signal if a signal ended it, or
  /// nullopt if it is still running after `timeout_ms`. Drains its output meanwhile.
  std::optional<int> waitExit(int timeout_ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      if (exited_) return exit_code_;
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status)
                     : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                           : -1;
        pump(0, false);
        return exit_code_;
      }
      const int left = remainingMs(deadline);
      if (left <= 0) return std::nullopt;
      // Pipes may already be at their end while the child is still exiting: sleep a little.
      if (!pump(std::min(left, 5), false)) ::usleep(1000);
    }
  }

  /// True while the child has not exited.
  bool running() { return !waitExit(0).has_value(); }

  /// Resident set size of the child in kB (VmRSS in /proc/<pid>/status), or -1.
  [[nodiscard]] long rssKb() const {
    if (pid_ <= 0 || exited_) return -1;
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    std::string key;
    while (status >> key) {
      if (key == "VmRSS:") {
        long kb = -1;
        status >> kb;
        return kb;
      }
      status.ignore(1 << 20, '\n');
    }
    return -1;
  }

 private:
  static constexpr std::size_t kMaxStderr = 4u << 20;

  static void closeBoth(int fds[2]) {
    ::close(fds[0]);
    ::close(fds[1]);
  }
  static void closeFd(int& fd) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  static int remainingMs(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    return static_cast<int>(std::max<long long>(0, left.count()));
  }

  /// Reads all that is available on stdout and stderr, waiting up to `timeout_ms` for
  /// something to happen (data, end of a pipe, or stdin writable if `want_write`).
  /// Returns false if there is nothing left to wait on.
  bool pump(int timeout_ms, bool want_write) {
    pollfd fds[3];
    int n = 0;
    int out_i = -1, err_i = -1;
    if (stdout_ >= 0) {
      out_i = n;
      fds[n++] = {stdout_, POLLIN, 0};
    }
    if (stderr_ >= 0) {
      err_i = n;
      fds[n++] = {stderr_, POLLIN, 0};
    }
    if (want_write && stdin_ >= 0) fds[n++] = {stdin_, POLLOUT, 0};
    if (n == 0) return false;
    int r;
    do {
      r = ::poll(fds, static_cast<nfds_t>(n), timeout_ms);
    } while (r < 0 && errno == EINTR);
    if (r <= 0) return true;
    if (out_i >= 0 && fds[out_i].revents) drain(stdout_, out_buf_, 0);
    if (err_i >= 0 && fds[err_i].revents) drain(stderr_, err_buf_, kMaxStderr);
    return true;
  }

  /// Reads `fd` until it would block; closes it at its end. `cap` > 0 keeps only the
  /// last `cap` bytes.
  static void drain(int& fd, std::string& buf, std::size_t cap) {
    char chunk[65536];
    for (;;) {
      const ssize_t n = ::read(fd, chunk, sizeof chunk);
      if (n > 0) {
        buf.append(chunk, static_cast<std::size_t>(n));
        if (cap > 0 && buf.size() > cap) buf.erase(0, buf.size() - cap);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      closeFd(fd);  // 0: end of file; other errors: treat as the end
      return;
    }
  }

  pid_t pid_ = -1;
  int stdin_ = -1, stdout_ = -1, stderr_ = -1;
  std::string out_buf_, err_buf_;
  bool exited_ = false;
  int exit_code_ = -1;
};

}  // namespace slipstep::test
