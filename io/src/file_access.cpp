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

namespace {

// `p` (absolute) with every symlink on it followed, component by component and whether or not
// its target exists, ".." applied to what it resolves to; components that do not exist are
// kept as written. Nothing but lstat and readlink is asked of the file system, and a failure of
// either reads as "not a link", so the result (and the answer made from it) never depends on
// whether something outside the roots exists or can be read. Empty after 40 links (a loop).
fs::path resolveLinks(const fs::path& p) {
  std::vector<fs::path> todo(p.begin(), p.end());
  std::reverse(todo.begin(), todo.end());
  fs::path out = p.root_path();
  if (!todo.empty() && todo.back() == p.root_path()) todo.pop_back();
  int hops = 0;
  while (!todo.empty()) {
    const fs::path c = todo.back();
    todo.pop_back();
    if (c.empty() || c == ".") continue;
    if (c == "..") {
      out = out.parent_path();
      continue;
    }
    const fs::path next = out / c;
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(next, ec)) && !ec) {
      const fs::path target = fs::read_symlink(next, ec);
      if (!ec) {
        if (++hops > 40) return {};
        std::vector<fs::path> parts(target.begin(), target.end());
        if (target.is_absolute()) {
          out = target.root_path();
          parts.erase(parts.begin());
        }
        for (auto it = parts.rbegin(); it != parts.rend(); ++it) todo.push_back(*it);
        continue;
      }
    }
    out = next;
  }
  return out;
}

}  // namespace

std::string FileRoots::check(const std::string& file) const {
  std::string list;
  for (const fs::path& r : roots_) list += (list.empty() ? "" : ", ") + r.string();
  const std::string outside =
      "lies outside the service's data roots (" + list + "; serve --data-root); after resolving \"..\" and symlinks";
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  if (ec || file.empty()) return outside;
  // Every symlink on the path followed (a dangling one too, or "no such file" inside and
  // "outside" once its target exists would tell whether a file outside exists), ".." folded.
  const fs::path resolved = resolveLinks(abs.lexically_normal());
  if (resolved.empty()) return outside;
  for (const fs::path& r : roots_)
    if (under(r, resolved)) return "";
  return outside;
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
