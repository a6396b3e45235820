#include <slipstep/io/heightmap_json.hpp>

#include <csetjmp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <png.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/format.hpp>
#include <slipstep/io/file_access.hpp>
#include <slipstep/io/strict_json.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::io {

using common::FieldError;
using terrain::HeightMap;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A file a layer names: checked against the roots in force, a regular file of at most 1 GiB.
std::string layerFile(const std::string& name, const std::string& base_dir, const std::string& field) {
  std::filesystem::path f(name);
  if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
  const std::string file = f.string();
  try {
    checkFileAccess(file);
  } catch (const FieldError& e) {
    throw FieldError(field, e.path() + ": " + e.rule());
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FieldError(field, file + (std::filesystem::exists(file, ec) ? ": is not a regular file" : ": no such file"));
  if (std::filesystem::file_size(file, ec) > (std::uintmax_t{1} << 30)) throw FieldError(field, file + ": is larger than 1 GiB");
  return file;
}

// libpng reports errors through a callback that must not return: it longjmps back to the
// setjmp in readHeightPng with the message kept here.
struct PngError {
  char message[200] = "";
};
[[noreturn]] void pngError(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::FILE* file = nullptr;
  ~PngReader() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (file) std::fclose(file);
  }
};

// The heights of one layer given inline: rows of numbers or null.
HeightMap inlineLayer(const Json& v, const std::string& path) {
  const Json& rows = readArray(v, path, "of rows of heights (numbers, null where unknown)");
  HeightMap m;
  m.rows = rows.size();
  if (m.rows == 0) throw FieldError(path, "must have at least 2 x 2 cells");
  m.cols = readArray(rows[0], element(path, 0), "of heights").size();
  if (m.cols != 0 && m.rows > HeightMap::kMaxCells / m.cols)
    throw FieldError(path, "has more than " + std::to_string(HeightMap::kMaxCells) + " cells");
  m.elevation.reserve(m.rows * m.cols);
  for (std::size_t i = 0; i < m.rows; ++i) {
    const std::string p = element(path, i);
    const Json& row = readArray(rows[i], p, "of heights");
    if (row.size() != m.cols)
      throw FieldError(p, "has " + std::to_string(row.size()) + " cells; row 0 has " + std::to_string(m.cols));
    for (std::size_t j = 0; j < m.cols; ++j)
      m.elevation.push_back(row[j].is_null() ? kNaN : readFinite(row[j], element(p, j)));
  }
  return m;
}

// One layer: inline rows, or {file, min, max} for a PNG, or {file} for a CSV.
HeightMap readLayer(const Json& v, const std::string& path, const std::string& base_dir) {
  if (v.is_array()) return inlineLayer(v, path);
  if (!v.is_object())
    throw FieldError(path, "must be rows of heights, or {file, min, max} (a grey PNG) or {file} (a CSV grid)");
  checkFields(v, path, {"file", "min", "max"});
  const std::string name = readString(required(v, "file", path), sub(path, "file"), true);
  const std::string ext = std::filesystem::path(name).extension().string();
  const std::string file = layerFile(name, base_dir, sub(path, "file"));
  if (ext == ".png" || ext == ".PNG") {
    const double lo = readFinite(required(v, "min", path), sub(path, "min"));
    const double hi = readFinite(required(v, "max", path), sub(path, "max"));
    if (!(hi > lo)) throw FieldError(sub(path, "max"), "must be > min (the height of the brightest grey)");
    return readHeightPng(file, lo, hi, sub(path, "file"));
  }
  if (ext == ".csv" || ext == ".CSV") {
    if (v.contains("min") || v.contains("max"))
      throw FieldError(sub(path, v.contains("min") ? "min" : "max"), "applies to a PNG only: a CSV holds heights in metres");
    return readHeightCsv(file, sub(path, "file"));
  }
  throw FieldError(sub(path, "file"), "must be a .png (grey) or .csv file");
}

}  // namespace

HeightMap readHeightPng(const std::string& file, double min, double max, const std::string& field) {
  PngReader r;  // declared before setjmp: its destructor frees whatever was made
  PngError err;
  std::vector<unsigned char> pixels;
  std::vector<png_bytep> row_pointers;
  png_uint_32 width = 0, height = 0;
  int depth = 0, colour = 0, channels = 0;
  r.file = std::fopen(file.c_str(), "rb");
  if (!r.file) throw FieldError(field, file + ": cannot open the file");
  unsigned char signature[8];
  if (std::fread(signature, 1, 8, r.file) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    throw FieldError(field, file + ": is not a PNG file");
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!r.png) throw FieldError(field, file + ": cannot start the PNG reader");
  r.info = png_create_info_struct(r.png);
  if (!r.info) throw FieldError(field, file + ": cannot start the PNG reader");
  if (setjmp(png_jmpbuf(r.png))) throw FieldError(field, file + ": is not a readable PNG (" + err.message + ")");
  png_init_io(r.png, r.file);
  png_set_sig_bytes(r.png, 8);
  png_set_user_limits(r.png, 100'000, 100'000);
  png_read_info(r.png, r.info);
  width = png_get_image_width(r.png, r.info);
  height = png_get_image_height(r.png, r.info);
  depth = png_get_bit_depth(r.png, r.info);
  colour = png_get_color_type(r.png, r.info);
  if (colour != PNG_COLOR_TYPE_GRAY && colour != PNG_COLOR_TYPE_GRAY_ALPHA)
    throw FieldError(field, file + ": must be a grey PNG (grey or grey + alpha), not colour or palette");
  if (static_cast<std::size_t>(width) * height > HeightMap::kMaxCells)
    throw FieldError(field, file + ": has " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels; at most " + std::to_string(HeightMap::kMaxCells));
  if (depth < 8) png_set_expand_gray_1_2_4_to_8(r.png);
  if (png_get_valid(r.png, r.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(r.png);
  png_read_update_info(r.png, r.info);
  channels = png_get_channels(r.png, r.info);
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  pixels.resize(row_bytes * height);
  row_pointers.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) row_pointers[y] = pixels.data() + y * row_bytes;
  png_read_image(r.png, row_pointers.data());
  png_read_end(r.png, nullptr);

  // After the expansion, samples are 8-bit (scaled from 1, 2 or 4 bits by repetition: the
  // value g of d bits becomes g * 255 / (2^d - 1)) or 16-bit big-endian.
  const bool wide = depth == 16;
  const double full = wide ? 65535.0 : 255.0;
  HeightMap m;
  m.rows = height;
  m.cols = width;
  m.elevation.resize(static_cast<std::size_t>(width) * height);
  for (png_uint_32 y = 0; y < height; ++y)
    for (png_uint_32 x = 0; x < width; ++x) {
      const unsigned char* p = row_pointers[y] + static_cast<std::size_t>(x) * channels * (wide ? 2 : 1);
      auto sample = [&](int c) { return wide ? (p[2 * c] << 8) | p[2 * c + 1] : p[c]; };
      const bool unknown = channels == 2 && sample(1) == 0;
      m.elevation[static_cast<std::size_t>(y) * width + x] = unknown ? kNaN : min + (max - min) * sample(0) / full;
    }
  return m;
}

HeightMap readHeightCsv(const std::string& file, const std::string& field) {
  std::ifstream in(file);
  if (!in) throw FieldError(field, file + ": cannot open the file");
  HeightMap m;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::size_t cols = 0, pos = 0;
    for (;;) {
      const std::size_t comma = line.find(',', pos);
      std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      const auto first = cell.find_first_not_of(" \t"), last = cell.find_last_not_of(" \t");
      cell = first == std::string::npos ? "" : cell.substr(first, last - first + 1);
      double v = kNaN;
      if (!cell.empty() && cell != "nan" && cell != "NaN" && cell != "NAN") {
        std::size_t used = 0;
        try {
          v = std::stod(cell, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != cell.size() || !std::isfinite(v))
          throw FieldError(field, file + " line " + std::to_string(line_no) + " cell " + std::to_string(cols + 1) +
                                      ": must be a finite number, empty or nan (unknown)" +
                                      (quotingFileContent() ? ", not '" + cell.substr(0, 32) + "'" : ""));
      }
      m.elevation.push_back(v);
      ++cols;
      if (m.elevation.size() > HeightMap::kMaxCells)
        throw FieldError(field, file + ": has more than " + std::to_string(HeightMap::kMaxCells) + " cells");
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (m.rows == 0) m.cols = cols;
    else if (cols != m.cols)
      throw FieldError(field, file + " line " + std::to_string(line_no) + ": has " + std::to_string(cols) +
                                  " cells; the first row has " + std::to_string(m.cols));
    ++m.rows;
  }
  return m;
}

HeightMap readHeightMap(const Json& j, const std::string& base_dir) {
  (void)readObject(j, "");
  checkFields(j, "", {"format", "name", "resolution", "position", "length", "layers"});
  checkFormat(j, "", kHeightMapFormat, FormatField::required);
  const double resolution = readPositive(required(j, "resolution", ""), "resolution", "m");
  double px = 0.0, py = 0.0;
  if (const Json* p = optional(j, "position")) {
    checkFields(readObject(*p, "position"), "position", {"x", "y"});
    px = numberAt(*p, "x", "position");
    py = numberAt(*p, "y", "position");
  }
  const Json& layers = readObject(required(j, "layers", ""), "layers");
  if (!layers.contains("elevation")) throw FieldError("layers.elevation", "is required");
  HeightMap m = readLayer(layers["elevation"], "layers.elevation", base_dir);
  // Extra layers (variance, traversability, ...) are read and checked for their shape, and not
  // used: the slice reads the elevation.
  for (const auto& item : layers.items()) {
    if (item.key() == "elevation" || (!item.key().empty() && item.key().front() == '_')) continue;
    const HeightMap other = readLayer(item.value(), "layers." + item.key(), base_dir);
    if (other.rows != m.rows || other.cols != m.cols)
      throw FieldError("layers." + item.key(), "has " + std::to_string(other.rows) + " x " + std::to_string(other.cols) +
                                                   " cells; the elevation has " + std::to_string(m.rows) + " x " +
                                                   std::to_string(m.cols));
  }
  m.resolution = resolution;
  m.position_x = px;
  m.position_y = py;
  if (const Json* name = optional(j, "name")) m.name = readString(*name, "name");
  if (const Json* len = optional(j, "length")) {
    checkFields(readObject(*len, "length"), "length", {"x", "y"});
    const double lx = numberAt(*len, "x", "length"), ly = numberAt(*len, "y", "length");
    auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    if (!same(lx, m.lengthX()) || !same(ly, m.lengthY()))
      throw FieldError("length", "must be the grid's size, rows x resolution by columns x resolution: " +
                                     common::formatNumber(m.lengthX()) + " x " + common::formatNumber(m.lengthY()) + " m");
  }
  terrain::validate(m, "");
  return m;
}

HeightMap loadHeightMapFile(const std::string& file) {
  return readHeightMap(readRequestFile(file), std::filesystem::path(file).parent_path().string());
}

Json heightMapToJson(const HeightMap& m) {
  Json rows = Json::array();
  for (std::size_t i = 0; i < m.rows; ++i) {
    Json row = Json::array();
    for (std::size_t j = 0; j < m.cols; ++j) row.push_back(finiteOrNull(m.at(i, j)));
    rows.push_back(std::move(row));
  }
  return {{"format", kHeightMapFormat},
          {"name", m.name},
          {"resolution", m.resolution},
          {"position", {{"x", m.position_x}, {"y", m.position_y}}},
          {"length", {{"x", m.lengthX()}, {"y", m.lengthY()}}},
          {"layers", {{"elevation", std::move(rows)}}}};
}

HeightMapSlice readHeightMapSlice(const Json& j, const std::string& path, const std::string& base_dir) {
  (void)readObject(j, path);
  checkFields(j, path,
              {"file", "map", "from", "heading", "length", "step_threshold", "max_cross_slope", "max_roughness",
               "foot_size", "rules"});
  HeightMapSlice s;
  if (j.contains("file") == j.contains("map"))
    throw FieldError(sub(path, "file"), j.contains("file") ? "give file or map, not both" : "is required (or map)");
  if (j.contains("map")) {
    try {
      s.map = readHeightMap(j["map"], base_dir);
    } catch (const FieldError& e) {
      throw FieldError(sub(sub(path, "map"), e.path()), e.rule());
    }
  } else {
    std::filesystem::path f = readString(j["file"], sub(path, "file"), true);
    if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
    try {
      s.map = loadHeightMapFile(f.string());
    } catch (const FieldError& e) {
      const std::string where = e.path() == f.string() ? "" : e.path() + ": ";
      throw FieldError(sub(path, "file"), f.string() + ": " + where + e.rule());
    }
  }
  const std::string from = sub(path, "from");
  checkFields(readObject(required(j, "from", path), from), from, {"x", "y"});
  s.options.from_x = numberAt(j["from"], "x", from);
  s.options.from_y = numberAt(j["from"], "y", from);
  s.options.heading = readFinite(required(j, "heading", path), sub(path, "heading"));
  if (const Json* v = optional(j, "length")) s.options.length = readPositive(*v, sub(path, "length"), "m");
  if (const Json* v = optional(j, "step_threshold")) s.options.step_threshold = readNonNegative(*v, sub(path, "step_threshold"), "m");
  if (const Json* v = optional(j, "max_cross_slope")) s.options.max_cross_slope = readNonNegative(*v, sub(path, "max_cross_slope"));
  if (const Json* v = optional(j, "max_roughness")) s.options.max_roughness = readNonNegative(*v, sub(path, "max_roughness"), "m");
  if (const Json* v = optional(j, "foot_size")) s.options.foot_size = readPositive(*v, sub(path, "foot_size"), "m");
  if (const Json* v = optional(j, "rules")) s.options.rules = readTerrainRules(*v, sub(path, "rules"));
  return s;
}

Json slicedTerrainToJson(const terrain::TerrainSpec& t, const HeightMap& map, const terrain::SliceOptions& o) {
  Json j = toJson(t);
  j["_slice"] = {{"map", map.name},
                 {"from", {{"x", o.from_x}, {"y", o.from_y}}},
                 {"heading", o.heading},
                 {"length", t.profile.empty() ? 0.0 : t.profile.back().x},
                 {"resolution", map.resolution}};
  return j;
}

}  // namespace slipstep::io
