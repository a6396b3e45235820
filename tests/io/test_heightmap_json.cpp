// The elevation map document slipstep.heightmap/1 (io/heightmap_json.hpp): inline layers in
// grid_map's order with null for unknown, grey PNGs of 8 and 16 bits with and without alpha
// (written here with libpng's writer, the heights known), CSV grids, the strict rules, and a
// plan request that names a map and a line in place of a terrain.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <png.h>

#include <slipstep/io/heightmap_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/planner/planner.hpp>

namespace slipstep::io {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "slipstep_test_heightmap";
  fs::create_directories(dir);
  return dir / name;
}

std::string errorOf(const Json& doc, const std::string& base = "") {
  try {
    (void)readHeightMap(doc, base);
  } catch (const common::FieldError& e) {
    return e.what();
  }
  return "";
}

Json smallMap() {
  return Json::parse(R"({"format": "slipstep.heightmap/1", "name": "small", "resolution": 0.5,
    "position": {"x": 1.0, "y": 0.0}, "length": {"x": 1.5, "y": 1.0},
    "layers": {"elevation": [[0.3, 0.2], [0.1, null], [0.0, -0.1]]}})");
}

// Writes a grey PNG of `depth` bits (8 or 16), with alpha when `alpha` is not empty.
void writePng(const fs::path& file, int width, int height, int depth, const std::vector<unsigned>& grey,
              const std::vector<unsigned>& alpha = {}) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, width, height, depth, alpha.empty() ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_GRAY_ALPHA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const int channels = alpha.empty() ? 1 : 2, bytes = depth / 8;
  std::vector<unsigned char> row(static_cast<std::size_t>(width * channels * bytes));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) {
        const unsigned v = c == 0 ? grey[static_cast<std::size_t>(y * width + x)] : alpha[static_cast<std::size_t>(y * width + x)];
        unsigned char* p = row.data() + (x * channels + c) * bytes;
        if (bytes == 2) {
          p[0] = static_cast<unsigned char>(v >> 8);
          p[1] = static_cast<unsigned char>(v & 0xff);
        } else {
          p[0] = static_cast<unsigned char>(v);
        }
      }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

TEST(HeightMapJson, InlineLayersAreGridMapsOrderWithNullUnknown) {
  const terrain::HeightMap m = readHeightMap(smallMap(), "");
  EXPECT_EQ(m.name, "small");
  EXPECT_EQ(m.rows, 3u);
  EXPECT_EQ(m.cols, 2u);
  EXPECT_DOUBLE_EQ(m.at(0, 0), 0.3);
  EXPECT_TRUE(std::isnan(m.at(1, 1)));
  // Row 0 is the largest x: its centre is 1.0 + 0.75 - 0.25.
  EXPECT_DOUBLE_EQ(m.centreX(0), 1.5);
  EXPECT_DOUBLE_EQ(m.centreY(1), -0.25);
  // Written and read back: the same map.
  const terrain::HeightMap back = readHeightMap(heightMapToJson(m), "");
  EXPECT_EQ(back.rows, m.rows);
  EXPECT_EQ(back.cols, m.cols);
  for (std::size_t k = 0; k < m.elevation.size(); ++k)
    if (std::isnan(m.elevation[k])) EXPECT_TRUE(std::isnan(back.elevation[k]));
    else EXPECT_EQ(back.elevation[k], m.elevation[k]);
}

TEST(HeightMapJson, BadDocumentsAreRefusedNamingTheField) {
  Json j = smallMap();
  j["resolution"] = 0;
  EXPECT_EQ(errorOf(j).rfind("resolution: must be > 0", 0), 0u) << errorOf(j);
  j = smallMap();
  j["colour"] = 1;
  EXPECT_EQ(errorOf(j).rfind("colour: unknown field", 0), 0u) << errorOf(j);
  j = smallMap();
  j["length"]["x"] = 2.0;
  EXPECT_EQ(errorOf(j).rfind("length: must be the grid's size", 0), 0u) << errorOf(j);
  j = smallMap();
  j["layers"]["elevation"][1] = {0.1};
  EXPECT_EQ(errorOf(j), "layers.elevation[1]: has 1 cells; row 0 has 2");
  j = smallMap();
  j["layers"]["elevation"][2][0] = "high";
  EXPECT_EQ(errorOf(j).rfind("layers.elevation[2][0]:", 0), 0u) << errorOf(j);
  j = smallMap();
  j["layers"].erase("elevation");
  EXPECT_EQ(errorOf(j), "layers.elevation: is required");
  j = smallMap();
  j["layers"]["variance"] = {{0.0, 0.0}};
  EXPECT_EQ(errorOf(j), "layers.variance: has 1 x 2 cells; the elevation has 3 x 2");
  j["layers"]["variance"] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
  EXPECT_EQ(errorOf(j), "");  // an extra layer of the elevation's shape is kept out of the way
  j = smallMap();
  j["format"] = "slipstep.terrain/1";
  EXPECT_NE(errorOf(j).find("expected \"slipstep.heightmap/1\""), std::string::npos) << errorOf(j);
  j = smallMap();
  j["layers"]["elevation"] = {{"file", "map.tiff"}};
  EXPECT_NE(errorOf(j).find("layers.elevation.file:"), std::string::npos) << errorOf(j);
}

TEST(HeightMapJson, GreyPngsAreHeightsByTheirScale) {
  const fs::path p8 = scratch("grey8.png"), p16 = scratch("grey16a.png");
  writePng(p8, 3, 2, 8, {0, 51, 255, 102, 153, 204});
  writePng(p16, 2, 2, 16, {0, 65535, 32768, 1000}, {65535, 65535, 0, 65535});
  Json j = smallMap();
  j.erase("length");
  j["layers"]["elevation"] = {{"file", "grey8.png"}, {"min", -0.5}, {"max", 0.5}};
  const terrain::HeightMap m8 = readHeightMap(j, scratch("").string());
  ASSERT_EQ(m8.rows, 2u);  // image rows are map rows (x), columns map columns (y)
  ASSERT_EQ(m8.cols, 3u);
  EXPECT_DOUBLE_EQ(m8.at(0, 0), -0.5);
  EXPECT_DOUBLE_EQ(m8.at(0, 1), -0.5 + 51.0 / 255.0);
  EXPECT_DOUBLE_EQ(m8.at(0, 2), 0.5);
  EXPECT_DOUBLE_EQ(m8.at(1, 2), -0.5 + 204.0 / 255.0);
  j["layers"]["elevation"] = {{"file", p16.string()}, {"min", 0.0}, {"max", 2.0}};
  const terrain::HeightMap m16 = readHeightMap(j, "");
  EXPECT_DOUBLE_EQ(m16.at(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(m16.at(0, 1), 2.0);
  EXPECT_TRUE(std::isnan(m16.at(1, 0)));  // alpha 0: unknown
  EXPECT_DOUBLE_EQ(m16.at(1, 1), 2.0 * 1000.0 / 65535.0);
  // The scale is required and ordered; a colour image and a file that is no PNG are refused.
  j["layers"]["elevation"] = {{"file", p16.string()}, {"min", 1.0}, {"max", 1.0}};
  EXPECT_EQ(errorOf(j).rfind("layers.elevation.max: must be > min", 0), 0u) << errorOf(j);
  j["layers"]["elevation"] = {{"file", p16.string()}};
  EXPECT_EQ(errorOf(j), "layers.elevation.min: is required");
  const fs::path fake = scratch("fake.png");
  std::ofstream(fake) << "not an image";
  j["layers"]["elevation"] = {{"file", fake.string()}, {"min", 0.0}, {"max", 1.0}};
  EXPECT_NE(errorOf(j).find("is not a PNG file"), std::string::npos) << errorOf(j);
  const fs::path colour = scratch("colour.png");
  {
    std::FILE* f = std::fopen(colour.c_str(), "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, 2, 2, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    const unsigned char row[6] = {1, 2, 3, 4, 5, 6};
    png_write_row(png, row);
    png_write_row(png, row);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
  }
  j["layers"]["elevation"] = {{"file", colour.string()}, {"min", 0.0}, {"max", 1.0}};
  EXPECT_NE(errorOf(j).find("must be a grey PNG"), std::string::npos) << errorOf(j);
  // A truncated PNG: libpng's error comes back as a field error, not a crash.
  {
    std::ifstream in(p8, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(scratch("cut.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  j["layers"]["elevation"] = {{"file", scratch("cut.png").string()}, {"min", 0.0}, {"max", 1.0}};
  EXPECT_NE(errorOf(j).find("is not a readable PNG"), std::string::npos) << errorOf(j);
}

TEST(HeightMapJson, CsvGridsAreHeightsInMetres) {
  std::ofstream(scratch("grid.csv")) << "0.1, 0.2,0.3\r\n0.4,,nan\n\n-1e-2,5,6\n";
  Json j = smallMap();
  j.erase("length");
  j["layers"]["elevation"] = {{"file", "grid.csv"}};
  const terrain::HeightMap m = readHeightMap(j, scratch("").string());
  ASSERT_EQ(m.rows, 3u);
  ASSERT_EQ(m.cols, 3u);
  EXPECT_DOUBLE_EQ(m.at(0, 1), 0.2);
  EXPECT_TRUE(std::isnan(m.at(1, 1)));
  EXPECT_TRUE(std::isnan(m.at(1, 2)));
  EXPECT_DOUBLE_EQ(m.at(2, 0), -0.01);
  std::ofstream(scratch("ragged.csv")) << "1,2\n3\n";
  j["layers"]["elevation"] = {{"file", "ragged.csv"}};
  EXPECT_NE(errorOf(j, scratch("").string()).find("ragged.csv line 2: has 1 cells; the first row has 2"), std::string::npos);
  std::ofstream(scratch("word.csv")) << "1,2\n3,x\n";
  j["layers"]["elevation"] = {{"file", "word.csv"}};
  EXPECT_NE(errorOf(j, scratch("").string()).find("word.csv line 2 cell 2: must be a finite number"), std::string::npos);
  j["layers"]["elevation"] = {{"file", "grid.csv"}, {"min", 0.0}};
  EXPECT_EQ(errorOf(j, scratch("").string()).rfind("layers.elevation.min: applies to a PNG only", 0), 0u);
  j["layers"]["elevation"] = {{"file", "missing.csv"}};
  EXPECT_NE(errorOf(j, scratch("").string()).find("missing.csv: no such file"), std::string::npos);
}

TEST(HeightMapJson, APlanRequestMayNameAMapAndALineInPlaceOfATerrain) {
  // A 3-link over a 3 m x 1 m map, flat but for a 1 cm step at x = 1.5 m; planned along y = 0.5.
  terrain::HeightMap m;
  m.name = "yard";
  m.resolution = 0.02;
  m.rows = 150;
  m.cols = 50;
  m.position_x = 1.5;
  m.position_y = 0.5;
  m.elevation.resize(m.rows * m.cols);
  for (std::size_t i = 0; i < m.rows; ++i)
    for (std::size_t j = 0; j < m.cols; ++j) m.elevation[i * m.cols + j] = m.centreX(i) > 1.5 ? 0.01 : 0.0;
  const fs::path map_file = scratch("yard.json");
  std::ofstream(map_file) << heightMapToJson(m).dump();
  Json request = Json::parse(R"({"model": ")" + std::string(SLIPSTEP_DATA_DIR) + R"(/models/tamaddoni3.json",
    "heightmap": {"file": "yard.json", "from": {"x": 0.02, "y": 0.5}, "heading": 0.0, "length": 2.8,
                  "step_threshold": 0.005, "rules": {"edge_margin": 0.01}},
    "start": {"apex": {"x": 0.0, "y": 0.18, "vx": 0.3}}, "goal": {"x": 2.0},
    "planner": {"algorithm": "graph", "gait": "symmetric", "cost": "steps", "resolution": 0.01, "time_limit": 10}})");
  const planner::PlanRequest r = readPlanRequest(request, scratch("").string());
  // The request's terrain is the slice: a vertical step of 1 cm where the line crosses x = 1.5.
  bool step = false;
  for (std::size_t k = 1; k < r.terrain.profile.size(); ++k)
    if (r.terrain.profile[k].x == r.terrain.profile[k - 1].x) {
      step = true;
      EXPECT_NEAR(r.terrain.profile[k].x, 1.48, 1e-12);
      EXPECT_NEAR(r.terrain.profile[k].y - r.terrain.profile[k - 1].y, 0.01, 1e-12);
    }
  EXPECT_TRUE(step);
  EXPECT_EQ(r.terrain.name, "yard-slice");
  EXPECT_DOUBLE_EQ(r.terrain.rules.edge_margin, 0.01);
  const planner::Plan plan = planner::plan(r);
  EXPECT_EQ(plan.status, planner::PlanStatus::reached);
  // Naming two terrains, or a map off its line, is refused with the field.
  request["terrain_file"] = "x.json";
  try {
    (void)readPlanRequest(request, scratch("").string());
    ADD_FAILURE();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(std::string(e.what()), "terrain: give one of terrain, terrain_file and heightmap");
  }
  request.erase("terrain_file");
  request["heightmap"]["from"]["x"] = -1.0;
  try {
    (void)readPlanRequest(request, scratch("").string());
    ADD_FAILURE();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "heightmap.from");
  }
  request["heightmap"]["from"]["x"] = 0.02;
  request["heightmap"]["file"] = "nowhere.json";
  try {
    (void)readPlanRequest(request, scratch("").string());
    ADD_FAILURE();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "heightmap.file");
  }
}

}  // namespace
}  // namespace slipstep::io
