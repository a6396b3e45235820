#pragma once
/// \file
/// Which files a reader may open: everywhere (the CLI, run by its user on their own files) or
/// only under the data roots a service was started with.
///
/// Why it is shaped like this: a request names files in many places (a plan's terrain_file,
/// an execution's model, the model's envelope and gaits, a campaign file and its models), and
/// they are opened deep inside the readers. Rather than each front end guessing every path a
/// document may lead to, the readers of io check every file at the one place they open or
/// probe it, against the roots in force on the calling thread (ScopedFileRoots). Confined, a
/// reader also never quotes a file's content: a file that is not a slipstep document is
/// answered with its name and a fixed sentence (the line and column of a syntax error at
/// most), never with the text it holds.

#include <filesystem>
#include <string>
#include <vector>

namespace slipstep::io {

class FileRoots {
 public:
  /// The roots, each an existing directory, resolved (symlinks, "..") once here. Throws
  /// common::FieldError("--data-root", rule) for one that is not a directory.
  explicit FileRoots(const std::vector<std::string>& roots);
  /// "" when \p file, made absolute against the working directory and resolved (symlinks of
  /// the part that exists, ".."), lies under a root; else the rule it breaks.
  [[nodiscard]] std::string check(const std::string& file) const;
  [[nodiscard]] const std::vector<std::filesystem::path>& roots() const { return roots_; }

 private:
  std::vector<std::filesystem::path> roots_;
};

/// The roots in force on this thread; nullptr: not confined.
[[nodiscard]] const FileRoots* fileRoots();

/// Confines the readers on this thread to \p roots (nullptr: none) for its lifetime.
class ScopedFileRoots {
 public:
  explicit ScopedFileRoots(const FileRoots* roots);
  ~ScopedFileRoots();
  ScopedFileRoots(const ScopedFileRoots&) = delete;
  ScopedFileRoots& operator=(const ScopedFileRoots&) = delete;

 private:
  const FileRoots* previous_;
};

/// Throws common::FieldError(file, rule) when the thread is confined and \p file lies outside
/// its roots; called before a reader opens, stats or probes a file.
void checkFileAccess(const std::string& file);

/// False when confined: errors about a file then carry no text taken from it.
[[nodiscard]] bool quotingFileContent();

}  // namespace slipstep::io
