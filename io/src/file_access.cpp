#include <slipstep/io/file_access.hpp>

#include <slipstep/common/field_error.hpp>

#include <algorithm>
#include <system_error>

namespace slipstep::io {

namespace {
thread_local const FileRoots* t_roots = nullptr;

namespace fs = std::filesystem;

bool under(const fs::path& root, const fs::path& p) {
  const auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  (void)q;
  return r == root.end();
}
}  // namespace

FileRoots::FileRoots(const std::vector<std::string>& roots) {
  for (const std::string& r : roots) {
    std::error_code ec;
    const fs::path c = fs::canonical(fs::absolute(r, ec), ec);
    if (ec || !fs::is_directory(c, ec))
      throw common::FieldError("--data-root", r + ": is not a directory this process can read");
    roots_.push_back(c);
  }
}

std::string FileRoots::check(const std::string& file) const {
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  if (ec) return "cannot be resolved to a path";
  // Symlinks of the existing part resolved, ".." folded: a path that leaves the roots by
  // either way is outside, whether or not its file exists (nothing is probed outside). A
  // dangling symlink is followed to its target too, or its answer ("no such file" inside,
  // "outside" once the target exists) would tell whether a file outside exists.
  fs::path resolved = fs::weakly_canonical(abs, ec);
  if (ec) return "cannot be resolved to a path";
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code lc;
    if (!fs::is_symlink(fs::symlink_status(resolved, lc))) break;
    const fs::path target = fs::read_symlink(resolved, lc);
    if (lc) return "cannot be resolved to a path";
    resolved = fs::weakly_canonical(target.is_absolute() ? target : resolved.parent_path() / target, lc);
    if (lc) return "cannot be resolved to a path";
  }
  for (const fs::path& r : roots_)
    if (under(r, resolved)) return "";
  std::string list;
  for (const fs::path& r : roots_) list += (list.empty() ? "" : ", ") + r.string();
  return "lies outside the service's data roots (" + list + "; serve --data-root); after resolving \"..\" and symlinks";
}

const FileRoots* fileRoots() { return t_roots; }

ScopedFileRoots::ScopedFileRoots(const FileRoots* roots) : previous_(t_roots) { t_roots = roots; }
ScopedFileRoots::~ScopedFileRoots() { t_roots = previous_; }

void checkFileAccess(const std::string& file) {
  if (t_roots == nullptr) return;
  if (const std::string why = t_roots->check(file); !why.empty()) throw common::FieldError(file, why);
}

bool quotingFileContent() { return t_roots == nullptr; }

}  // namespace slipstep::io
