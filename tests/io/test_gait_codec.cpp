// The stored-gait library document (slipstep.gaits/1): every torque reads back to the same
// double, and the library an execution uses is found beside its model file.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <utility>

#include <unistd.h>

#include <gtest/gtest.h>

#include <slipstep/io/model_json.hpp>

#include <slipstep/io/gait_codec.hpp>

namespace slipstep::io {
namespace {

const std::string kDataDir = SLIPSTEP_DATA_DIR;

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(GaitCodec, TorquesReadBackBitForBit) {
  execution::guo4::GaitLibrary lib;
  execution::guo4::GaitDecisions d;
  d.flight.torques.resize(4, 2);
  d.flight.torques << -0.0, 0.1 + 0.2, 1e-300, 5e-324, -123456.789, 3.0, std::numeric_limits<double>::max(),
      -std::numeric_limits<double>::min();
  d.flight.nlopt_result = 5;
  d.flight.evaluations = 200;
  d.stance.torques.resize(2, 3);
  d.stance.torques << 1.0 / 3.0, -2.0 / 3.0, 29.998999999999999, std::nextafter(1.0, 2.0), -1e-17, 0.0;
  d.stance.nlopt_result = -4;
  d.stance.evaluations = 0;
  lib.gaits.emplace("guo-gait/1 model=0 options=0 step_length=0.25 step_height=0 speed=0.5", d);
  lib.gaits.emplace("guo-gait/1 failed boundary", execution::guo4::GaitDecisions{});
  const std::string text = gaitLibraryToText(lib);
  EXPECT_NE(text.find("[-0.0, 0.30000000000000004]"), std::string::npos) << text;
  const execution::guo4::GaitLibrary back = gaitLibraryFromJson(Json::parse(text));
  ASSERT_EQ(back.gaits.size(), 2u);
  for (const auto& [key, want] : lib.gaits) {
    SCOPED_TRACE(key);
    const execution::guo4::GaitDecisions* got = back.find(key);
    ASSERT_NE(got, nullptr);
    for (const auto& [g, w] : {std::pair{&got->flight, &want.flight}, std::pair{&got->stance, &want.stance}}) {
      EXPECT_EQ(g->nlopt_result, w->nlopt_result);
      EXPECT_EQ(g->evaluations, w->evaluations);
      ASSERT_EQ(g->torques.rows(), w->torques.rows());
      ASSERT_EQ(g->torques.cols(), w->torques.cols());
      for (Eigen::Index i = 0; i < w->torques.size(); ++i)
        EXPECT_EQ(bits(g->torques.data()[i]), bits(w->torques.data()[i])) << w->torques.data()[i];
    }
  }
  // Written again: the same text (entries in key order).
  EXPECT_EQ(gaitLibraryToText(back), text);
  EXPECT_EQ(gaitLibraryFromJson(Json::parse(gaitLibraryToText({}))).gaits.size(), 0u);
}

TEST(GaitCodec, TheStoredFileIsWhatTheWriterWrites) {
  const std::string file = kDataDir + "/gaits/guo4.gaits.json";
  const auto lib = loadGaitLibrary(file, "gaits");
  ASSERT_GE(lib->gaits.size(), 2u);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(gaitLibraryToText(*lib), text) << "data/gaits is written by scripts/regenerate-gaits.sh, not by hand";
}

TEST(GaitCodec, TheLibraryIsFoundBesideTheModelFile) {
  EXPECT_EQ(conventionalGaitLibraryFile("data/models/guo4.json"), "data/gaits/guo4.gaits.json");
  EXPECT_EQ(conventionalGaitLibraryFile("data/regression/../models/guo4.json"), "data/gaits/guo4.gaits.json");
  EXPECT_EQ(conventionalGaitLibraryFile("/opt/robots/models/hopper.v2.json"), "/opt/robots/gaits/hopper.v2.gaits.json");

  const std::string guo_file = kDataDir + "/models/guo4.json", t3_file = kDataDir + "/models/tamaddoni3.json";
  const multibody::Robot guo = io::loadModelFile(guo_file), t3 = io::loadModelFile(t3_file);
  using Mode = GaitLibraryChoice::Mode;
  const auto found = gaitLibraryFor(guo, guo_file, {}, "--gaits");
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->gaits.size(), loadGaitLibrary(kDataDir + "/gaits/guo4.gaits.json", "x")->gaits.size());
  EXPECT_EQ(gaitLibraryFor(guo, guo_file, {Mode::none, ""}, "--gaits"), nullptr);
  EXPECT_NE(gaitLibraryFor(guo, guo_file, {Mode::file, kDataDir + "/gaits/guo4.gaits.json"}, "--gaits"), nullptr);
  // The other robots optimise no gaits: nothing is looked for, and a given library is refused.
  EXPECT_EQ(gaitLibraryFor(t3, t3_file, {}, "--gaits"), nullptr);
  try {
    (void)gaitLibraryFor(t3, t3_file, {Mode::file, kDataDir + "/gaits/guo4.gaits.json"}, "--gaits");
    ADD_FAILURE() << "a library for the 3-link";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "--gaits");
    EXPECT_NE(std::string(e.what()).find("'tamaddoni3' optimises no gaits"), std::string::npos) << e.what();
  }

  // A model file elsewhere: no library beside it is no library (its gaits are optimised); a
  // library beside it that does not read is an error naming the file and the field.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("gait_codec_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "models");
  std::filesystem::copy_file(guo_file, dir / "models" / "guo4.json", std::filesystem::copy_options::overwrite_existing);
  const std::string copy = (dir / "models" / "guo4.json").string();
  EXPECT_EQ(gaitLibraryFor(guo, copy, {}, "--gaits"), nullptr);
  std::filesystem::create_directories(dir / "gaits");
  std::ofstream(dir / "gaits" / "guo4.gaits.json") << R"({"format": "slipstep.gaits/1", "gaits": [{"key": 3}]})";
  try {
    (void)gaitLibraryFor(guo, copy, {}, "--gaits");
    ADD_FAILURE() << "a broken library was read";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "--gaits");
    EXPECT_NE(std::string(e.what()).find((dir / "gaits" / "guo4.gaits.json").string() + ": gaits[0].key: must be a string"),
              std::string::npos)
        << e.what();
  }
  try {
    (void)gaitLibraryFor(guo, copy, {Mode::file, (dir / "none.json").string()}, "gaits");
    ADD_FAILURE() << "a missing library was read";
  } catch (const common::FieldError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the file"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace slipstep::io
