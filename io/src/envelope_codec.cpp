#include "slipstep/io/envelope_codec.hpp"

#include "file_digest.hpp"

#include <slipstep/common/field_error.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/file_access.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/strict_json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>

namespace slipstep::io {

using common::FieldError;

namespace {

constexpr std::uintmax_t kMaxEnvelopeFileBytes = std::uintmax_t{64} << 20;  // 64 MiB

using detail::fnv1a;

// An axis: an ascending list of 1 to 100 distinct values, or {from, to, count} (evenly spaced,
// both ends included; count 1 gives `from`).
std::vector<double> readAxis(const Json& j, const std::string& path, const NumberRange& range) {
  std::vector<double> out;
  if (j.is_object()) {
    checkFields(j, path, {"from", "to", "count"});
    const double from = readInRange(required(j, "from", path), sub(path, "from"), range);
    const double to = readInRange(required(j, "to", path), sub(path, "to"), range);
    const auto count = static_cast<int>(readInteger(required(j, "count", path), sub(path, "count"), 1, 100));
    if (count > 1 && !(to > from)) throw FieldError(sub(path, "to"), "must be above `from` when count > 1");
    for (int i = 0; i < count; ++i) out.push_back(count == 1 ? from : from + (to - from) * i / (count - 1));
    return out;
  }
  const Json& a = readArray(j, path, "of numbers, or {from, to, count}");
  if (a.empty() || a.size() > 100) throw FieldError(path, "must hold 1 to 100 values");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double v = readInRange(a[i], element(path, i), range);
    if (!out.empty() && !(v > out.back())) throw FieldError(element(path, i), "must be above the value before it (ascending, distinct)");
    out.push_back(v);
  }
  return out;
}

Json pairOrNull(const std::optional<std::pair<double, double>>& p) {
  if (!p) return nullptr;
  return Json::array({p->first, p->second});
}

struct Share {
  std::size_t cells = 0, feasible = 0, successes = 0;
  [[nodiscard]] bool inside(double accept) const {
    return feasible > 0 && static_cast<double>(successes) >= accept * static_cast<double>(feasible) - 1e-12;
  }
};

enum class Axis { alpha_td, apex_height, speed, step_height, l_to };
constexpr Axis kAxes[] = {Axis::alpha_td, Axis::apex_height, Axis::speed, Axis::step_height, Axis::l_to};

const char* axisName(Axis a) {
  switch (a) {
    case Axis::alpha_td: return "alpha_td";
    case Axis::apex_height: return "apex_height";
    case Axis::speed: return "speed";
    case Axis::step_height: return "step_height";
    case Axis::l_to: return "l_to";
  }
  return "";
}

const std::vector<double>& axisValues(const EnvelopeSweep& s, Axis a) {
  switch (a) {
    case Axis::alpha_td: return s.alpha_td;
    case Axis::apex_height: return s.apex_height;
    case Axis::speed: return s.speed;
    case Axis::step_height: return s.step_height;
    case Axis::l_to: return s.l_to;
  }
  return s.alpha_td;
}

double cellValue(const EnvelopeCell& c, Axis a) {
  switch (a) {
    case Axis::alpha_td: return c.alpha_td;
    case Axis::apex_height: return c.apex_height;
    case Axis::speed: return c.speed;
    case Axis::step_height: return c.step_height;
    case Axis::l_to: return c.l_to;
  }
  return 0.0;
}

// Shares per value of `axis` over the cells `use` admits.
template <class Use>
std::vector<Share> shares(const EnvelopeSweep& s, const std::vector<EnvelopeCellResult>& cells, Axis axis, Use use) {
  const std::vector<double>& values = axisValues(s, axis);
  std::vector<Share> out(values.size());
  for (const EnvelopeCellResult& r : cells) {
    if (!use(r)) continue;
    const auto it = std::find(values.begin(), values.end(), cellValue(r.cell, axis));
    if (it == values.end()) continue;
    Share& sh = out[static_cast<std::size_t>(it - values.begin())];
    ++sh.cells;
    if (r.outcome != "infeasible") ++sh.feasible;
    if (r.outcome == "success") ++sh.successes;
  }
  return out;
}

}  // namespace

EnvelopeSweep readEnvelopeSweep(const Json& j, const std::string& base_dir) {
  (void)readObject(j, "");
  checkFormat(j, "", kEnvelopeSweepFormat, FormatField::optional);
  checkFields(j, "", {"format", "name", "model", "engine", "grid", "lead_in", "lead_out", "success", "accept"});
  EnvelopeSweep s;
  s.name = readString(required(j, "name", ""), "name", true);
  if (s.name.size() > 64) throw FieldError("name", "must be at most 64 characters");
  std::filesystem::path f = stringAt(j, "model", "");
  if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
  s.model_file = std::filesystem::absolute(f).lexically_normal().string();
  try {
    // The model without the envelope it names: a sweep measures the robot (and is how a stale
    // envelope, which the model's loader refuses, is replaced).
    Json model = readRequestFile(s.model_file);
    model.erase("planning_envelope");
    s.robot = std::make_shared<const multibody::Robot>(modelFromJsonText(model.dump(), ""));
  } catch (const FieldError& e) {
    const std::string where = e.path() == s.model_file ? "" : e.path() + ": ";
    throw FieldError("model", s.model_file + ": " + where + e.rule());
  }
  if (const std::string why = execution::executorSupports(*s.robot); !why.empty())
    throw FieldError("model", s.model_file + ": no executor drives it: " + why);
  s.gaits = gaitLibraryFor(*s.robot, s.model_file, {}, "model");
  if (const Json* e = optional(j, "engine")) {
    s.engine = readString(*e, "engine");
    if (s.engine != "mujoco" && s.engine != "internal")
      throw FieldError("engine", "must be mujoco or internal, not '" + s.engine + "'");
  }
  const Json& g = objectAt(j, "grid", "");
  checkFields(g, "grid", {"alpha_td", "apex_height", "speed", "step_height", "l_to"});
  const double l0 = s.robot->slip.l0;
  s.alpha_td = readAxis(required(g, "alpha_td", "grid"), "grid.alpha_td",
                        {0.0, std::numbers::pi / 2, "(0, pi/2) rad", true, true});
  s.apex_height = readAxis(required(g, "apex_height", "grid"), "grid.apex_height", {0.0, 100.0, "(0, 100] m", true});
  s.speed = readAxis(required(g, "speed", "grid"), "grid.speed", {0.0, 100.0, "(0, 100] m/s", true});
  s.step_height = g.contains("step_height") ? readAxis(g["step_height"], "grid.step_height", {-10.0, 10.0, "[-10, 10] m"})
                                            : std::vector<double>{0.0};
  s.l_to = g.contains("l_to") ? readAxis(g["l_to"], "grid.l_to", {0.5, 1.5, "[0.5, 1.5] (factors of l0)"})
                              : std::vector<double>{1.0};
  for (std::size_t i = 0; i < s.apex_height.size(); ++i)
    if (!(s.apex_height[i] > l0))
      throw FieldError(element("grid.apex_height", i), "must be above the model's leg length l0 = " + std::to_string(l0) + " m");
  if (const Json* v = optional(j, "lead_in")) s.lead_in = static_cast<int>(readInteger(*v, "lead_in", 0, 20));
  if (const Json* v = optional(j, "lead_out")) s.lead_out = static_cast<int>(readInteger(*v, "lead_out", 0, 20));
  if (const Json* v = optional(j, "success")) {
    (void)readObject(*v, "success", "{foothold, apex_height}");
    checkFields(*v, "success", {"foothold", "apex_height"});
    if (const Json* x = optional(*v, "foothold")) s.success.foothold = readInRange(*x, "success.foothold", {0.0, 1.0, "(0, 1] (of l0)", true});
    if (const Json* x = optional(*v, "apex_height"))
      s.success.apex_height = readInRange(*x, "success.apex_height", {0.0, 1.0, "(0, 1] (of the planned apex height)", true});
  }
  if (const Json* v = optional(j, "accept")) s.accept = readInRange(*v, "accept", {0.0, 1.0, "(0, 1]", true});
  const std::size_t n = s.alpha_td.size() * s.apex_height.size() * s.speed.size() * s.step_height.size() * s.l_to.size();
  if (n > kMaxEnvelopeCells)
    throw FieldError("grid", "holds " + std::to_string(n) + " cells, more than " + std::to_string(kMaxEnvelopeCells));
  if (const std::size_t boxes = envelopeBoxCount(s); boxes > kMaxEnvelopeBoxes)
    throw FieldError("grid", "has " + std::to_string(boxes) + " boxes (ranges of consecutive values on every axis) to search, "
                             "more than " + std::to_string(kMaxEnvelopeBoxes) + ": give fewer values on the longest axes");
  s.digest = envelopeDigest(j, readRequestFile(s.model_file));
  s.document = j;
  return s;
}

std::vector<EnvelopeCell> envelopeCells(const EnvelopeSweep& s) {
  std::vector<EnvelopeCell> out;
  for (const double a : s.alpha_td)
    for (const double y : s.apex_height)
      for (const double v : s.speed)
        for (const double dh : s.step_height)
          for (const double l : s.l_to) out.push_back(EnvelopeCell{out.size(), a, y, v, dh, l});
  return out;
}

namespace {

// Grid indices of every cell, per axis (kAxes order).
std::vector<std::array<std::size_t, 5>> cellIndices(const EnvelopeSweep& s, const std::vector<EnvelopeCellResult>& cells) {
  std::vector<std::array<std::size_t, 5>> out;
  out.reserve(cells.size());
  for (const EnvelopeCellResult& r : cells) {
    std::array<std::size_t, 5> idx{};
    for (std::size_t k = 0; k < 5; ++k) {
      const std::vector<double>& v = axisValues(s, kAxes[k]);
      const auto it = std::find(v.begin(), v.end(), cellValue(r.cell, kAxes[k]));
      if (it == v.end())
        throw std::invalid_argument(std::string("envelope: a cell's ") + axisName(kAxes[k]) + " is not a value of the grid");
      idx[k] = static_cast<std::size_t>(it - v.begin());
    }
    if (r.cell.index != out.size()) throw std::invalid_argument("envelope: the cells are not in the grid's order");
    out.push_back(idx);
  }
  return out;
}

struct Box {
  std::array<std::uint8_t, 5> lo{}, hi{};  // grid indices (axes of at most 100 values)
  std::uint32_t volume = 1;
};

bool inBox(const Box& b, const std::array<std::size_t, 5>& idx, int except = -1) {
  for (std::size_t k = 0; k < 5; ++k)
    if (static_cast<int>(k) != except && (idx[k] < b.lo[k] || idx[k] > b.hi[k])) return false;
  return true;
}

// Feasible and successful cells summed over boxes of the grid in O(32): inclusive 5-D prefix
// sums (one cell per grid point).
class BoxCounts {
 public:
  BoxCounts(const std::array<std::size_t, 5>& n, const std::vector<std::array<std::size_t, 5>>& idx,
            const std::vector<EnvelopeCellResult>& cells) {
    std::size_t total = 1;
    for (std::size_t k = 5; k-- > 0;) {
      stride_[k] = total;
      total *= n[k] + 1;
    }
    feasible_.assign(total, 0);
    success_.assign(total, 0);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::size_t at = 0;
      for (std::size_t k = 0; k < 5; ++k) at += (idx[c][k] + 1) * stride_[k];
      feasible_[at] += cells[c].outcome != "infeasible" ? 1 : 0;
      success_[at] += cells[c].outcome == "success" ? 1 : 0;
    }
    for (std::size_t k = 0; k < 5; ++k)
      for (std::size_t at = 0; at < total; ++at)
        if ((at / stride_[k]) % (n[k] + 1) > 0) {
          feasible_[at] += feasible_[at - stride_[k]];
          success_[at] += success_[at - stride_[k]];
        }
  }
  // {feasible, successes} over the box lo..hi (inclusive indices).
  [[nodiscard]] std::pair<long, long> sum(const std::array<std::size_t, 5>& lo, const std::array<std::size_t, 5>& hi) const {
    long f = 0, s = 0;
    for (unsigned corner = 0; corner < 32; ++corner) {
      std::size_t at = 0;
      int sign = 1;
      for (std::size_t k = 0; k < 5; ++k) {
        if (corner & (1u << k)) {
          at += lo[k] * stride_[k];  // lo - 1 + 1 in the shifted grid
          sign = -sign;
        } else {
          at += (hi[k] + 1) * stride_[k];
        }
      }
      f += sign * feasible_[at];
      s += sign * success_[at];
    }
    return {f, s};
  }

 private:
  std::array<std::size_t, 5> stride_{};
  std::vector<long> feasible_, success_;
};

std::array<std::size_t, 5> axisSizes(const EnvelopeSweep& s) {
  std::array<std::size_t, 5> n{};
  for (std::size_t k = 0; k < 5; ++k) n[k] = axisValues(s, kAxes[k]).size();
  return n;
}

}  // namespace

std::size_t envelopeBoxCount(const EnvelopeSweep& s) {
  std::size_t boxes = 1;
  for (const std::size_t n : axisSizes(s)) boxes *= n * (n + 1) / 2;
  return boxes;
}

EnvelopeBounds envelopeBounds(const EnvelopeSweep& s, const std::vector<EnvelopeCellResult>& cells) {
  EnvelopeBounds b;
  const std::array<std::size_t, 5> n = axisSizes(s);
  if (cells.size() != n[0] * n[1] * n[2] * n[3] * n[4]) throw std::invalid_argument("envelopeBounds: not every cell of the grid");
  for (const std::size_t m : n)
    if (m == 0 || m > 100) throw std::invalid_argument("envelopeBounds: an axis must hold 1 to 100 values");
  if (envelopeBoxCount(s) > kMaxEnvelopeBoxes) throw std::invalid_argument("envelopeBounds: too many boxes to search");
  const std::vector<std::array<std::size_t, 5>> idx = cellIndices(s, cells);
  const BoxCounts counts(n, idx, cells);
  // Every box of the grid (a range of consecutive values on each axis), largest first.
  std::vector<Box> boxes(1);
  boxes.reserve(envelopeBoxCount(s));
  for (std::size_t k = 0; k < 5; ++k) {
    const std::size_t m = boxes.size();
    for (std::size_t j = 0; j < m; ++j)
      for (std::size_t lo = 0; lo < n[k]; ++lo)
        for (std::size_t hi = lo; hi < n[k]; ++hi) {
          if (lo == 0 && hi == 0) continue;  // the box itself, below
          Box x = boxes[j];
          x.lo[k] = static_cast<std::uint8_t>(lo);
          x.hi[k] = static_cast<std::uint8_t>(hi);
          x.volume *= static_cast<std::uint32_t>(hi - lo + 1);
          boxes.push_back(x);
        }
  }
  // Largest first; among boxes of equal size, the widest range of touch-down angles (what the
  // planner uses), then the lowest grid indices, axis by axis.
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& c) {
    if (a.volume != c.volume) return a.volume > c.volume;
    const int wa = a.hi[0] - a.lo[0], wc = c.hi[0] - c.lo[0];
    if (wa != wc) return wa > wc;
    for (std::size_t k = 0; k < 5; ++k) {
      if (a.lo[k] != c.lo[k]) return a.lo[k] < c.lo[k];
      if (a.hi[k] != c.hi[k]) return a.hi[k] < c.hi[k];
    }
    return false;
  });
  // The first (largest) box in which every grid value of every axis has feasible cells and at
  // least `accept` of them succeed.
  const Box* found = nullptr;
  for (const Box& box : boxes) {
    std::array<std::size_t, 5> lo{}, hi{};
    for (std::size_t k = 0; k < 5; ++k) {
      lo[k] = box.lo[k];
      hi[k] = box.hi[k];
    }
    bool ok = true;
    for (std::size_t k = 0; k < 5 && ok; ++k)
      for (std::size_t i = lo[k]; i <= hi[k] && ok; ++i) {
        std::array<std::size_t, 5> a = lo, c = hi;
        a[k] = c[k] = i;
        const auto [f, sc] = counts.sum(a, c);
        ok = f > 0 && static_cast<double>(sc) >= s.accept * static_cast<double>(f) - 1e-12;
      }
    if (ok) {
      found = &box;
      break;
    }
  }
  if (!found) return b;
  for (std::size_t k = 0; k < 5; ++k) {
    b.box_lo[k] = found->lo[k];
    b.box_hi[k] = found->hi[k];
  }
  const auto range = [&](Axis a, std::size_t k) {
    const std::vector<double>& v = axisValues(s, a);
    return std::make_pair(v[b.box_lo[k]], v[b.box_hi[k]]);
  };
  b.alpha_td = range(Axis::alpha_td, 0);
  b.apex_height = range(Axis::apex_height, 1);
  b.speed = range(Axis::speed, 2);
  b.step_height = range(Axis::step_height, 3);
  const auto l = range(Axis::l_to, 4);
  b.l_to = std::make_pair(l.first * s.robot->slip.l0, l.second * s.robot->slip.l0);
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (cells[c].outcome == "success" && inBox(*found, idx[c])) {
      if (!b.step_length) b.step_length = std::make_pair(cells[c].step_length, cells[c].step_length);
      b.step_length->first = std::min(b.step_length->first, cells[c].step_length);
      b.step_length->second = std::max(b.step_length->second, cells[c].step_length);
    }
  return b;
}

namespace {

Json cellJson(const EnvelopeCellResult& r) {
  Json j = {{"alpha_td", r.cell.alpha_td},
            {"apex_height", r.cell.apex_height},
            {"speed", r.cell.speed},
            {"step_height", r.cell.step_height},
            {"l_to", r.cell.l_to},
            {"outcome", r.outcome},
            {"step", r.step >= 0 ? Json(r.step) : Json(nullptr)},
            {"foothold_error", r.foothold_error},
            {"apex_height_error", r.apex_height_error},
            {"step_length", r.step_length}};
  if (r.outcome == "error") j["detail"] = r.detail;
  return j;
}

}  // namespace

Json envelopeCellLine(const EnvelopeSweep& s, const EnvelopeCellResult& r) {
  Json j = cellJson(r);
  j["format"] = kEnvelopeCellFormat;
  j["sweep"] = s.name;
  j["digest"] = s.digest;
  j["index"] = r.cell.index;
  return j;
}

EnvelopeCellResult envelopeCellFromLine(const EnvelopeSweep& s, const Json& j, const std::string& where) {
  if (!j.is_object() || j.value("format", Json()).dump() != Json(kEnvelopeCellFormat).dump())
    throw FieldError(where, std::string("is not a cell line (") + kEnvelopeCellFormat + ")");
  if (j.value("sweep", Json()) != s.name || j.value("digest", Json()) != s.digest)
    throw FieldError(where, "was written by sweep " + j.value("sweep", Json()).dump() + " (digest " +
                                j.value("digest", Json()).dump() + "), not by this version of '" + s.name + "' (digest " +
                                s.digest + "): remove the cells file, or write the envelope elsewhere");
  try {
    const std::vector<EnvelopeCell> grid = envelopeCells(s);
    const auto i = static_cast<std::size_t>(readInteger(required(j, "index", ""), "index", 0,
                                                        static_cast<std::int64_t>(grid.size()) - 1));
    EnvelopeCellResult r;
    r.cell = grid[i];
    for (const char* k : {"alpha_td", "apex_height", "speed", "step_height", "l_to"})
      if (readFinite(required(j, k, ""), k) != cellValue(r.cell, [&] {
            for (const Axis a : kAxes)
              if (std::string(axisName(a)) == k) return a;
            return Axis::alpha_td;
          }()))
        throw FieldError(k, "is not the grid's value for cell " + std::to_string(i));
    r.outcome = readString(required(j, "outcome", ""), "outcome", true);
    const Json& step = required(j, "step", "");
    r.step = step.is_null() ? -1 : static_cast<int>(readInteger(step, "step", 0, 1000));
    r.foothold_error = readFinite(required(j, "foothold_error", ""), "foothold_error");
    r.apex_height_error = readFinite(required(j, "apex_height_error", ""), "apex_height_error");
    r.step_length = readFinite(required(j, "step_length", ""), "step_length");
    if (const Json* d = optional(j, "detail")) r.detail = readString(*d, "detail");
    return r;
  } catch (const FieldError& e) {
    throw FieldError(where, e.path() + ": " + e.rule());
  }
}

Json envelopeToJson(const EnvelopeSweep& s, const std::string& engine_version, const std::vector<EnvelopeCellResult>& cells) {
  const EnvelopeBounds b = envelopeBounds(s, cells);
  std::size_t feasible = 0, successes = 0;
  for (const EnvelopeCellResult& r : cells) {
    feasible += r.outcome != "infeasible" ? 1 : 0;
    successes += r.outcome == "success" ? 1 : 0;
  }
  char how[640];
  std::snprintf(how, sizeof how,
                "measured in %s %s by slipstep envelope (sweep '%s'): %zu cells of %d-jump plans (alpha_td x apex height "
                "x speed x step height x take-off length; %zu feasible, %zu tracked); the envelope is the largest box of the grid in which, "
                "at every grid value of every axis, at least %.3g %% of the feasible cells track (no fault, every step "
                "run, footholds within %.3g %% of l0, apex heights within %.3g %%)",
                s.engine == "mujoco" ? "MuJoCo" : "the internal simulator", engine_version.c_str(), s.name.c_str(),
                cells.size(), s.lead_in + 1 + s.lead_out, feasible, successes, 100 * s.accept, 100 * s.success.foothold,
                100 * s.success.apex_height);
  Json jcells = Json::array();
  for (const EnvelopeCellResult& r : cells) jcells.push_back(cellJson(r));
  Json jshares = Json::object();
  const std::vector<std::array<std::size_t, 5>> idx = cellIndices(s, cells);
  Box box;
  for (std::size_t k = 0; k < 5; ++k) {
    box.lo[k] = static_cast<std::uint8_t>(b.box_lo[k]);
    box.hi[k] = static_cast<std::uint8_t>(b.box_hi[k]);
  }
  for (std::size_t k = 0; k < 5; ++k) {
    const Axis axis = kAxes[k];
    // Over the cells inside the box on the other axes (every cell when the envelope is empty).
    const std::vector<Share> sh = shares(s, cells, axis, [&](const EnvelopeCellResult& r) {
      const std::size_t at = static_cast<std::size_t>(&r - cells.data());  // cellIndices checked the order
      return !b.alpha_td || inBox(box, idx[at], static_cast<int>(k));
    });
    Json a = Json::array();
    const std::vector<double>& values = axisValues(s, axis);
    for (std::size_t i = 0; i < values.size(); ++i)
      a.push_back({{"value", values[i]},
                   {"cells", sh[i].cells},
                   {"feasible", sh[i].feasible},
                   {"successes", sh[i].successes},
                   {"inside", b.alpha_td.has_value() && i >= b.box_lo[k] && i <= b.box_hi[k]}});
    jshares[axisName(axis)] = a;
  }
  Json planning = nullptr;
  if (b.alpha_td && b.l_to)
    planning = {{"alpha_td", pairOrNull(b.alpha_td)}, {"l_to", pairOrNull(b.l_to)}};
  return {{"format", kEnvelopeFormat},
          {"name", s.name},
          {"model", s.robot->name},
          {"digest", s.digest},
          {"engine", {{"name", s.engine}, {"version", engine_version}}},
          {"how", how},
          {"sweep", s.document},
          {"measured",
           {{"alpha_td", pairOrNull(b.alpha_td)},
            {"l_to", pairOrNull(b.l_to)},
            {"apex_height", pairOrNull(b.apex_height)},
            {"speed", pairOrNull(b.speed)},
            {"step_height", pairOrNull(b.step_height)},
            {"step_length", pairOrNull(b.step_length)}}},
          {"planning", planning},
          {"shares", jshares},
          {"cells", jcells}};
}

std::string envelopeDigest(const Json& sweep, Json model) {
  // The model as parsed, without the envelope it names: what was measured depends on the robot,
  // not on which envelope its file points to (so naming the new envelope does not make it stale).
  model.erase("planning_envelope");
  std::uint64_t h = detail::kFnvOffset;
  fnv1a(h, sweep.dump());
  fnv1a(h, model.dump());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

multibody::MeasuredEnvelope readEnvelopeFile(const std::string& file, const Json& model_document,
                                             const std::string& model_name, const std::string& field) {
  try {
    checkFileAccess(file);
  } catch (const FieldError& e) {
    throw FieldError(field, file + ": " + e.rule());
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FieldError(field, file + ": " + (std::filesystem::exists(file, ec) ? "is not a regular file" : "no such file"));
  if (std::filesystem::file_size(file, ec) > kMaxEnvelopeFileBytes) throw FieldError(field, file + ": is larger than 64 MiB");
  Json j;
  try {
    j = readRequestFile(file);
  } catch (const FieldError& e) {
    throw FieldError(field, file + ": " + (e.path() == file || e.path() == "(document)" ? "" : e.path() + ": ") + e.rule());
  }
  // Every error names the model's field, then the file and the envelope's own path.
  try {
    checkFormat(j, "", kEnvelopeFormat, FormatField::required);
    checkFields(j, "", {"format", "name", "model", "digest", "engine", "how", "sweep", "measured", "planning", "shares", "cells"});
    const std::string model = readString(required(j, "model", ""), "model");
    if (model != model_name) throw FieldError("model", "was measured for '" + model + "', not '" + model_name + "'");
    const std::string digest = readString(required(j, "digest", ""), "digest");
    const Json& sweep = objectAt(j, "sweep", "");
    if (const std::string now = envelopeDigest(sweep, model_document); now != digest)
      throw FieldError("digest", "is " + digest + " but the model and the envelope's sweep now give " + now +
                                     ": the model changed since it was measured; measure again "
                                     "(scripts/measure-envelopes.sh) or leave planning_envelope out");
    multibody::MeasuredEnvelope m;
    m.file = file;
    m.how = readString(required(j, "how", ""), "how", true);
    const Json& p = required(j, "planning", "");
    if (p.is_null()) return m;
    (void)readObject(p, "planning", "{alpha_td, l_to} or null");
    checkFields(p, "planning", {"alpha_td", "l_to"});
    const auto pair = [&](const char* key, double hi) {
      const std::string path = std::string("planning.") + key;
      const std::array<double, 2> v = readPair(required(p, key, "planning"), path, "a [min, max] pair");
      if (!(v[0] > 0.0 && v[1] < hi && v[0] <= v[1])) throw FieldError(path, "must be an ordered pair within its physical range");
      return v;
    };
    const auto a = pair("alpha_td", std::numbers::pi / 2);
    const auto l = pair("l_to", 1e3);
    m.empty = false;
    m.alpha_td_min = a[0];
    m.alpha_td_max = a[1];
    m.l_to_min = l[0];
    m.l_to_max = l[1];
    return m;
  } catch (const FieldError& e) {
    throw FieldError(field, file + ": " + e.path() + ": " + e.rule());
  }
}

}  // namespace slipstep::io
