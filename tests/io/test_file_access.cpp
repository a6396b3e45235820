// File confinement (io/file_access.hpp) and the readers that obey it: FileRoots resolves a path
// against the working directory, folds "..", follows the symlinks of the part that exists and
// allows it only under a root (by whole path components); ScopedFileRoots confines one thread and
// restores what was in force; the readers (loadTerrainFile, readRequestFile, loadModelFile,
// TerrainFileCache, and a model's planning envelope) check every file before opening or probing
// it. Confined, a reader answers a file that is not a slipstep document, or not JSON, with its
// name and a fixed sentence: no byte of a secret the file holds reaches the error. Unconfined
// (the CLI) everything is allowed and the errors still say where a syntax error is.
// Why: the service opens files that requests name; a request must neither read nor learn about
// files outside --data-root, nor read out a file inside it that is not one of ours.
#include <stdlib.h>  // mkdtemp
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/io/file_access.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::io::file_access_test {
namespace {

namespace fs = std::filesystem;
using common::FieldError;

const std::string kDataDir = SLIPSTEP_DATA_DIR;

// A secret whose every 4-byte window holds a character that no error text, file name or
// temporary directory name of these tests contains (~ # ! ^ * @ in every third place): a window
// found in an error came from the file.
const std::string kSecret = "Kq~7Z#wX!9v^Pj*3m@";

// True if any `width`-byte window of `secret` occurs in `text`.
bool leaks(const std::string& text, const std::string& secret, std::size_t width) {
  for (std::size_t i = 0; i + width <= secret.size(); ++i)
    if (text.find(secret.substr(i, width)) != std::string::npos) return true;
  return false;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The error `read` throws, or nullopt if it read the file.
std::optional<FieldError> errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const FieldError& e) {
    return e;
  }
  return std::nullopt;
}

// Restores the working directory.
struct CwdGuard {
  fs::path saved = fs::current_path();
  ~CwdGuard() { fs::current_path(saved); }
};

// A fresh directory per test: root/ (the data root), root2/ (a sibling whose name starts like
// the root's), outside/, with a terrain in each, and symlinks from the root to inside and outside.
class FileAccess : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "slipstep_file_access_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    base_ = fs::canonical(tmpl);
    root_ = base_ / "root";
    root2_ = base_ / "root2";
    outside_ = base_ / "outside";
    for (const fs::path& d : {root_, root2_, outside_}) {
      fs::create_directories(d);
      fs::copy_file(kDataDir + "/terrains/water.json", d / "water.json");
    }
    fs::create_symlink(outside_ / "water.json", root_ / "link_out.json");
    fs::create_symlink(root_ / "water.json", root_ / "link_in.json");
    fs::create_directory_symlink(outside_, root_ / "dir_out");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(base_, ec);
  }
  [[nodiscard]] std::string in(const std::string& name) const { return (root_ / name).string(); }
  [[nodiscard]] std::string out(const std::string& name) const { return (outside_ / name).string(); }
  [[nodiscard]] FileRoots roots() const { return FileRoots({root_.string()}); }

  fs::path base_, root_, root2_, outside_;
};

// ---- FileRoots::check -------------------------------------------------------------------------

TEST_F(FileAccess, InsideTheRootIsAllowed) {
  const FileRoots r = roots();
  ASSERT_EQ(r.roots().size(), 1u);
  EXPECT_EQ(r.roots()[0], root_);
  EXPECT_EQ(r.check(in("water.json")), "");
  EXPECT_EQ(r.check(in("no_such_file.json")), "");  // inside: the reader says it is missing
  EXPECT_EQ(r.check(root_.string()), "");
  EXPECT_EQ(r.check(in("./sub/../water.json")), "");
}

TEST_F(FileAccess, OutsideTheRootIsRefused) {
  const FileRoots r = roots();
  for (const std::string& f : {out("water.json"), (root_ / ".." / "outside" / "water.json").string(),
                               (root_ / ".." / "root2" / "water.json").string(), (root2_ / "water.json").string(),
                               base_.string(), std::string("/etc/passwd"), std::string("/")}) {
    SCOPED_TRACE(f);
    const std::string why = r.check(f);
    EXPECT_NE(why.find("outside the service's data roots"), std::string::npos) << why;
    EXPECT_NE(why.find(root_.string()), std::string::npos) << why;  // it names the roots
  }
}

TEST_F(FileAccess, SymlinksAreFollowed) {
  const FileRoots r = roots();
  EXPECT_NE(r.check(in("link_out.json")), "") << "a symlink in the root to a file outside";
  EXPECT_EQ(r.check(in("link_in.json")), "") << "a symlink in the root to a file inside";
  EXPECT_NE(r.check(in("dir_out/water.json")), "") << "through a symlinked directory";
  EXPECT_NE(r.check(in("dir_out/no_such_file.json")), "") << "a missing file through a symlinked directory";
  // A root reached through a symlink is the directory it points to.
  fs::create_directory_symlink(root_, base_ / "root_link");
  const FileRoots via({(base_ / "root_link").string()});
  EXPECT_EQ(via.roots()[0], root_);
  EXPECT_EQ(via.check(in("water.json")), "");
  EXPECT_EQ(via.check((base_ / "root_link" / "water.json").string()), "");
  EXPECT_NE(via.check(out("water.json")), "");
}

TEST_F(FileAccess, AMissingFileOutsideIsRefusedLikeAnExistingOne) {
  // Nothing is probed outside: the answer does not tell whether the file exists.
  const FileRoots r = roots();
  const ScopedFileRoots scope(&r);
  const auto missing = errorOf([&] { (void)loadTerrainFile(out("no_such_file.json")); });
  const auto existing = errorOf([&] { (void)loadTerrainFile(out("water.json")); });
  ASSERT_TRUE(missing && existing);
  EXPECT_EQ(missing->path(), out("no_such_file.json"));
  EXPECT_EQ(missing->rule(), existing->rule());
  EXPECT_EQ(missing->rule().find("no such file"), std::string::npos) << missing->rule();
}

TEST_F(FileAccess, RelativePathsResolveAgainstTheWorkingDirectory) {
  const CwdGuard guard;
  const FileRoots r = roots();
  fs::current_path(root_);
  EXPECT_EQ(r.check("water.json"), "");
  EXPECT_EQ(r.check("./water.json"), "");
  EXPECT_NE(r.check("../outside/water.json"), "");
  EXPECT_NE(r.check("link_out.json"), "");
  fs::current_path(outside_);
  EXPECT_NE(r.check("water.json"), "");
  EXPECT_EQ(r.check("../root/water.json"), "");
  // A relative root is resolved once, against the directory in force when it is made.
  fs::current_path(base_);
  const FileRoots rel({"root"});
  fs::current_path(outside_);
  EXPECT_EQ(rel.roots()[0], root_);
  EXPECT_EQ(rel.check(in("water.json")), "");
  EXPECT_NE(rel.check("water.json"), "");  // outside/water.json now
}

TEST_F(FileAccess, SeveralRootsEachAllow) {
  const FileRoots r({root_.string(), root2_.string()});
  EXPECT_EQ(r.check(in("water.json")), "");
  EXPECT_EQ(r.check((root2_ / "water.json").string()), "");
  EXPECT_NE(r.check(out("water.json")), "");
}

TEST_F(FileAccess, ARootThatIsNotADirectoryIsAnErrorAtDataRoot) {
  for (const std::string& bad : {in("water.json"), (base_ / "missing_dir").string()}) {
    SCOPED_TRACE(bad);
    const auto e = errorOf([&] { (void)FileRoots({root_.string(), bad}); });
    ASSERT_TRUE(e) << "accepted as a root";
    EXPECT_EQ(e->path(), "--data-root");
    EXPECT_NE(e->rule().find(bad), std::string::npos) << e->rule();
  }
}

// ---- ScopedFileRoots ------------------------------------------------------------------------

TEST_F(FileAccess, ScopedRootsNestAndRestore) {
  const FileRoots a = roots();
  const FileRoots b({root2_.string()});
  ASSERT_EQ(fileRoots(), nullptr);
  EXPECT_TRUE(quotingFileContent());
  EXPECT_NO_THROW(checkFileAccess(out("water.json")));
  {
    const ScopedFileRoots sa(&a);
    EXPECT_EQ(fileRoots(), &a);
    EXPECT_FALSE(quotingFileContent());
    EXPECT_NO_THROW(checkFileAccess(in("water.json")));
    EXPECT_THROW(checkFileAccess((root2_ / "water.json").string()), FieldError);
    {
      const ScopedFileRoots sb(&b);
      EXPECT_EQ(fileRoots(), &b);
      EXPECT_NO_THROW(checkFileAccess((root2_ / "water.json").string()));
      EXPECT_THROW(checkFileAccess(in("water.json")), FieldError);
      {
        const ScopedFileRoots none(nullptr);
        EXPECT_EQ(fileRoots(), nullptr);
        EXPECT_TRUE(quotingFileContent());
        EXPECT_NO_THROW(checkFileAccess(out("water.json")));
      }
      EXPECT_EQ(fileRoots(), &b);
    }
    EXPECT_EQ(fileRoots(), &a);
    // Another thread is not confined by this one's roots.
    const FileRoots* seen = &a;
    std::thread([&] { seen = fileRoots(); }).join();
    EXPECT_EQ(seen, nullptr);
  }
  EXPECT_EQ(fileRoots(), nullptr);
  EXPECT_TRUE(quotingFileContent());
}

TEST_F(FileAccess, CheckFileAccessNamesTheFile) {
  const FileRoots r = roots();
  const ScopedFileRoots confined(&r);
  const auto e = errorOf([&] { checkFileAccess(out("water.json")); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->path(), out("water.json"));
  EXPECT_EQ(e->rule(), r.check(out("water.json")));
}

// ---- the readers ------------------------------------------------------------------------------

TEST_F(FileAccess, UnconfinedEverythingIsAllowed) {
  ASSERT_EQ(fileRoots(), nullptr);
  EXPECT_EQ(loadTerrainFile(out("water.json")).profile().size(), loadTerrainFile(in("water.json")).profile().size());
  EXPECT_EQ(readRequestFile(out("water.json"))["format"], "slipstep.terrain/1");
  EXPECT_EQ(loadModelFile(kDataDir + "/models/tamaddoni3.json").name, "tamaddoni3");
  TerrainFileCache cache;
  EXPECT_FALSE(cache.load(in("link_out.json")).profile.empty());
}

// Every reader that opens a file named by a request, by name.
using Reader = std::pair<std::string, std::function<void(const std::string&)>>;
std::vector<Reader> everyReader(TerrainFileCache& cache) {
  return {
      {"loadTerrainFile", [](const std::string& f) { (void)loadTerrainFile(f); }},
      {"readRequestFile", [](const std::string& f) { (void)readRequestFile(f); }},
      {"loadModelFile", [](const std::string& f) { (void)loadModelFile(f); }},
      {"TerrainFileCache", [&cache](const std::string& f) { (void)cache.load(f); }},
  };
}

TEST_F(FileAccess, ConfinedReadersReadInsideAndRefuseOutside) {
  // The model and its planning envelope, copied into the root (the model names its envelope
  // as ../envelopes/tamaddoni3.envelope.json).
  fs::create_directories(root_ / "models");
  fs::create_directories(root_ / "envelopes");
  fs::copy_file(kDataDir + "/models/tamaddoni3.json", root_ / "models" / "tamaddoni3.json");
  fs::copy_file(kDataDir + "/envelopes/tamaddoni3.envelope.json", root_ / "envelopes" / "tamaddoni3.envelope.json");
  const FileRoots r = roots();
  TerrainFileCache cache;
  // Cached before confinement: the cache must not answer for a file the roots refuse.
  ASSERT_FALSE(cache.load(out("water.json")).profile.empty());
  const ScopedFileRoots confined(&r);

  EXPECT_FALSE(loadTerrainFile(in("water.json")).profile().empty());
  EXPECT_FALSE(loadTerrainFile(in("link_in.json")).profile().empty());
  EXPECT_EQ(readRequestFile(in("water.json"))["format"], "slipstep.terrain/1");
  EXPECT_FALSE(cache.load(in("water.json")).profile.empty());
  EXPECT_EQ(loadModelFile(in("models/tamaddoni3.json")).name, "tamaddoni3");

  const std::vector<Reader> readers = everyReader(cache);
  for (const auto& reader : readers)
    for (const std::string& f : {out("water.json"), in("link_out.json"), in("../outside/water.json"),
                                 in("dir_out/water.json"), out("missing.json"), std::string("/etc/passwd")}) {
      SCOPED_TRACE(reader.first + " " + f);
      const auto& read = reader.second;
      const auto e = errorOf([&] { read(f); });
      ASSERT_TRUE(e) << "read a file outside the root";
      EXPECT_EQ(e->path(), f);
      EXPECT_NE(e->rule().find("outside the service's data roots"), std::string::npos) << e->rule();
    }

  // A model inside whose envelope lies outside: refused at the field that leads there.
  fs::create_directories(outside_ / "envelopes");
  fs::copy_file(kDataDir + "/envelopes/tamaddoni3.envelope.json", outside_ / "envelopes" / "tamaddoni3.envelope.json");
  std::string model = readAll(root_ / "models" / "tamaddoni3.json");
  const std::string rel = "\"../envelopes/tamaddoni3.envelope.json\"";
  ASSERT_NE(model.find(rel), std::string::npos);
  model.replace(model.find(rel), rel.size(), "\"" + (outside_ / "envelopes" / "tamaddoni3.envelope.json").string() + "\"");
  write(root_ / "models" / "escape.json", model);
  const auto e = errorOf([&] { (void)loadModelFile(in("models/escape.json")); });
  ASSERT_TRUE(e) << "a model read its envelope from outside the root";
  EXPECT_EQ(e->path(), "planning_envelope");
  EXPECT_NE(e->rule().find("outside the service's data roots"), std::string::npos) << e->rule();
}

// ---- what an error may say --------------------------------------------------------------------

// Files inside the root holding the secret, each a different way a reader could quote it.
struct SecretFile {
  std::string name, text;
};
std::vector<SecretFile> secretFiles() {
  return {
      {"plain.txt", "api_key = " + kSecret + "\n"},                            // not JSON
      {"unterminated.json", "\"" + kSecret + " and the rest of the line\n"},    // a string never closed
      {"bad_value.json", "{\"format\": \"slipstep.terrain/1\", \"a\": " + kSecret + "}\n"},  // an invalid literal
      {"no_format.json", "{\"token\": \"" + kSecret + "\", \"" + kSecret + "\": 1}\n"},  // JSON, not ours
      {"array.json", "[\"" + kSecret + "\"]\n"},
      {"format_secret.json", "{\"format\": \"" + kSecret + "\"}\n"},
      {"format_prefixed_secret.json", "{\"format\": \"slipstep." + kSecret + "\"}\n"},  // looks like ours
      {"duplicate_key.json", "{\"format\": \"slipstep.terrain/1\", \"" + kSecret + "\": 1, \"" + kSecret + "\": 2}\n"},
      {"duplicate_key_no_format.json", "{\"" + kSecret + "\": 1, \"" + kSecret + "\": 2}\n"},
      {"nested_duplicate.json",
       "{\"format\": \"slipstep.model/1\", \"links\": [{\"" + kSecret + "\": 1, \"" + kSecret + "\": 2}]}\n"},
  };
}

TEST_F(FileAccess, ConfinedErrorsNeverQuoteTheFile) {
  for (const SecretFile& s : secretFiles()) write(root_ / s.name, s.text);
  ASSERT_FALSE(leaks(root_.string(), kSecret, 4)) << "the test's own file names must not hold the secret";
  const FileRoots r = roots();
  const ScopedFileRoots confined(&r);
  TerrainFileCache cache;
  const std::vector<Reader> readers = everyReader(cache);
  for (const auto& reader : readers)
    for (const SecretFile& s : secretFiles()) {
      SCOPED_TRACE(reader.first + " " + s.name);
      const auto& read = reader.second;
      const std::string f = in(s.name);
      const auto e = errorOf([&] { read(f); });
      ASSERT_TRUE(e) << "read as a document";
      EXPECT_EQ(e->path(), f);
      EXPECT_FALSE(leaks(e->what(), kSecret, 4)) << e->what();
      EXPECT_EQ(std::string(e->what()).find("last read"), std::string::npos) << e->what();
    }
  // A syntax error still says where it is.
  const auto syntax = errorOf([&] { (void)loadTerrainFile(in("plain.txt")); });
  ASSERT_TRUE(syntax);
  EXPECT_NE(syntax->rule().find("line 1, column"), std::string::npos) << syntax->rule();
  const auto model = errorOf([&] { (void)loadModelFile(in("unterminated.json")); });
  ASSERT_TRUE(model);
  EXPECT_NE(model->rule().find("line "), std::string::npos) << model->rule();
}

// A number too large for a double: nlohmann's out_of_range.406 quotes the token ("number
// overflow parsing '...'") without the "; last read:" that parseErrorText cuts.
TEST_F(FileAccess, ConfinedErrorsNeverQuoteAnOverflowingNumber) {
  const std::string digits = "31415926535897932384626433";
  write(root_ / "overflow.json", "[" + digits + "e99999]\n");
  const FileRoots r = roots();
  const ScopedFileRoots confined(&r);
  for (const auto& e : {errorOf([&] { (void)loadTerrainFile(in("overflow.json")); }),
                        errorOf([&] { (void)readRequestFile(in("overflow.json")); }),
                        errorOf([&] { (void)loadModelFile(in("overflow.json")); })}) {
    ASSERT_TRUE(e);
    EXPECT_FALSE(leaks(e->rule(), digits, 6)) << e->rule();
  }
}

// A dangling symlink in the root to a missing file outside: resolved lexically it lies inside,
// and the reader then says "no such file", where a link to an existing file outside is refused
// as outside the roots; the difference tells whether the outside file exists.
TEST_F(FileAccess, ADanglingSymlinkDoesNotTellWhetherItsTargetExists) {
  fs::create_symlink(outside_ / "no_such_file.json", root_ / "dangling.json");
  const FileRoots r = roots();
  const ScopedFileRoots confined(&r);
  const auto dangling = errorOf([&] { (void)loadTerrainFile(in("dangling.json")); });
  const auto existing = errorOf([&] { (void)loadTerrainFile(in("link_out.json")); });
  ASSERT_TRUE(dangling && existing);
  EXPECT_EQ(dangling->rule(), existing->rule());
  // The same for a link in the middle of the path: to a folder outside that is missing, and to
  // one that exists.
  fs::create_symlink(outside_ / "no_such_dir", root_ / "dangling_dir");
  fs::create_directories(outside_ / "some_dir");
  fs::create_symlink(outside_ / "some_dir", root_ / "existing_dir");
  const auto mid_dangling = errorOf([&] { (void)loadTerrainFile(in("dangling_dir/x.json")); });
  const auto mid_existing = errorOf([&] { (void)loadTerrainFile(in("existing_dir/x.json")); });
  ASSERT_TRUE(mid_dangling && mid_existing);
  EXPECT_NE(mid_dangling->rule().find("outside"), std::string::npos) << mid_dangling->rule();
  EXPECT_EQ(mid_dangling->rule(), mid_existing->rule());
}

TEST_F(FileAccess, UnconfinedErrorsStillSayWhereAndMayQuote) {
  for (const SecretFile& s : secretFiles()) write(root_ / s.name, s.text);
  ASSERT_TRUE(quotingFileContent());
  for (const std::string name : {"plain.txt", "unterminated.json", "bad_value.json"}) {
    SCOPED_TRACE(name);
    for (const auto& e : {errorOf([&] { (void)loadTerrainFile(in(name)); }),
                          errorOf([&] { (void)readRequestFile(in(name)); }),
                          errorOf([&] { (void)loadModelFile(in(name)); })}) {
      ASSERT_TRUE(e);
      EXPECT_EQ(e->path(), in(name));
      EXPECT_NE(e->rule().find("is not valid JSON"), std::string::npos) << e->rule();
      EXPECT_NE(e->rule().find("line "), std::string::npos) << e->rule();
      EXPECT_NE(e->rule().find("column "), std::string::npos) << e->rule();
      // nlohmann's echo of the input is cut in every mode.
      EXPECT_EQ(e->rule().find("last read"), std::string::npos) << e->rule();
    }
  }
  // The CLI's user reads their own file: a duplicate key is named, so it can be found.
  const auto dup = errorOf([&] { (void)readRequestFile(in("duplicate_key.json")); });
  ASSERT_TRUE(dup);
  EXPECT_NE(dup->rule().find(kSecret), std::string::npos) << dup->rule();
  const auto dup_model = errorOf([&] { (void)loadModelFile(in("nested_duplicate.json")); });
  ASSERT_TRUE(dup_model);
  EXPECT_NE(dup_model->path().find(kSecret), std::string::npos) << dup_model->what();
  // And a JSON file that is not a slipstep document is read (no "format" gate).
  EXPECT_EQ(readRequestFile(in("no_format.json"))["token"], kSecret);
}

}  // namespace
}  // namespace slipstep::io::file_access_test
