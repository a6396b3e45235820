#include <slipstep/io/json_codec.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include <slipstep/io/json_parse.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using dynamics::Bounds;

// The fields and ranges of a jump request, shared by its two readers (DOM and plain).
constexpr std::string_view kJumpRequestFields[] = {"slip", "apex", "alpha_td", "foothold_height", "alpha_to", "l_to"};
constexpr NumberRange kApexX{.lo = -1e6, .hi = 1e6, .text = "[-1e6, 1e6] m"};
constexpr NumberRange kApexY{.lo = -1e4, .hi = 1e4, .text = "[-1e4, 1e4] m"};
constexpr NumberRange kApexVx{.lo = 0.0, .hi = 100.0, .text = "(0, 100] m/s", .lo_open = true};
constexpr NumberRange kFootholdHeight{.lo = -1e4, .hi = 1e4, .text = "[-1e4, 1e4] m"};
constexpr NumberRange kAlphaTo{.lo = 0.0, .hi = std::numbers::pi, .text = "[0, pi] rad"};
constexpr NumberRange kLegLengthTo{.lo = 0.0, .hi = 100.0, .text = "(0, 100] m (a leg length)", .lo_open = true};

// One bound of the `slip` object. Absent: the physical default `def`; null: open; an object
// {min, max} in which an absent end keeps the default's and a null end is open.
Bounds readBounds(const Json& obj, const std::string& key, const std::string& path, const Bounds& def) {
  if (!obj.contains(key)) return def;
  const Json& v = obj.at(key);
  const std::string p = sub(path, key);
  if (v.is_null()) return Bounds{};
  checkFields(readObject(v, p), p, {"min", "max"});
  Bounds b = def;
  auto end = [&](const char* k, double& out, double open) {
    if (!v.contains(k)) return;
    out = v.at(k).is_null() ? open : numberAt(v, k, p);
  };
  end("min", b.min, -std::numeric_limits<double>::infinity());
  end("max", b.max, std::numeric_limits<double>::infinity());
  if (!(b.min <= b.max)) throw FieldError(p, "min must be <= max");
  return b;
}

std::string_view branchName(dynamics::C4Branch b) {
  switch (b) {
    case dynamics::C4Branch::real: return "real";
    case dynamics::C4Branch::imaginary: return "imaginary";
    case dynamics::C4Branch::near_zero: return "near_zero";
  }
  return "unknown";
}

}  // namespace

Json readRequestFile(const std::string& file) {
  checkFileAccess(file);
  // Only regular files: a service must not be made to read a FIFO or /dev/zero forever.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FieldError(file, std::filesystem::exists(file, ec) ? "is not a regular file" : "cannot open the file (no such file)");
  if (std::filesystem::file_size(file, ec) > (std::uintmax_t{1} << 30)) throw FieldError(file, "is larger than 1 GiB");
  std::ifstream in(file);
  if (!in) throw FieldError(file, "cannot open the file");
  Json j = parseJsonNoDuplicateKeys<Json>(in, file);
  (void)readObject(j, "");
  return j;
}

dynamics::SlipParams readSlip(const Json& j, const std::string& path, AbsentBound absent_bounds) {
  checkFields(readObject(j, path), path, kSlipFields);
  dynamics::SlipSpec s;
  s.g = numberAt(j, "g", path, &s.g);
  s.mass = numberAt(j, "mass", path, &s.mass);
  s.k_over_m = numberAt(j, "k_over_m", path, &s.k_over_m);
  s.l_k0 = numberAt(j, "l_k0", path, &s.l_k0);
  s.l_act0 = numberAt(j, "l_act0", path, &s.l_act0);
  // The defaults depend on the scalars: validate those first, so that a default is never
  // computed from a bad k/m or l_act0.
  validateSlip(s, path);
  for (dynamics::SlipBound b : dynamics::kSlipBounds)
    dynamics::boundOf(s, b) = readBounds(j, std::string(toString(b)), path,
                                         absent_bounds == AbsentBound::open ? Bounds{} : dynamics::physicalDefault(b, s));
  return validateSlip(s, path);
}

dynamics::SlipParams validateSlip(const dynamics::SlipSpec& s, const std::string& path) {
  try {
    return dynamics::SlipParams(s);
  } catch (const std::invalid_argument& e) {
    // SlipParams says "slip.<field>: rule"; re-anchor it at this document's path.
    const std::string msg = e.what();
    const auto colon = msg.find(": ");
    const std::string field = msg.substr(0, colon).substr(msg.rfind("slip.", 0) == 0 ? 5 : 0);
    throw FieldError(sub(path, field), msg.substr(colon + 2));
  }
}

dynamics::ApexState readApex(const Json& j, const std::string& path) {
  checkFields(readObject(j, path), path, {"x", "y", "vx"});
  dynamics::ApexState a;
  a.x = checkInRange(numberAt(j, "x", path), sub(path, "x"), kApexX);
  a.y = checkInRange(numberAt(j, "y", path), sub(path, "y"), kApexY);
  a.vx = numberAt(j, "vx", path);
  if (!(a.vx > 0.0)) throw FieldError(sub(path, "vx"), "must be > 0 (forward motion)");
  if (!inRange(a.vx, kApexVx)) throw FieldError(sub(path, "vx"), "must be in (0, 100] m/s");
  return a;
}

void readJumpRequest(const Json& j, JumpRequest& req) {
  checkFields(readObject(j, ""), "", kJumpRequestFields);
  if (j.contains("slip")) req.slip = readSlip(j.at("slip"), "slip").spec();
  if (j.contains("apex")) req.apex = readApex(j.at("apex"), "apex");
  req.alpha_td = numberAt(j, "alpha_td", "", &req.alpha_td);
  req.foothold_height =
      checkInRange(numberAt(j, "foothold_height", "", &req.foothold_height), "foothold_height", kFootholdHeight);
  if (const Json* v = optional(j, "alpha_to")) {
    req.alpha_to = readInRange(*v, "alpha_to", kAlphaTo);
    req.has_alpha_to = true;
  }
  if (const Json* v = optional(j, "l_to")) {
    req.l_to = readInRange(*v, "l_to", kLegLengthTo);
    req.has_l_to = true;
  }
}

// readJumpRequest again, over the plain scanner: the same fields, defaults and rules in the
// same order, each rule as a test instead of a throw (a failure hands the request back).
bool readPlainJumpRequest(PlainJsonScanner& in, JumpRequest& req, PlainSlipMemo* memo) {
  if (memo) memo->used = false;
  // What the request gave for each bound of `slip`, resolved against its default below.
  struct GivenBound {
    bool present = false, open = false, has_min = false, has_max = false;
    double min = 0.0, max = 0.0;
  };
  GivenBound given[std::size(dynamics::kSlipBounds)];
  dynamics::SlipSpec slip;
  std::string_view slip_text;  // the slip object as written, for the memo
  bool slip_remembered = false;

  auto readBound = [&](GivenBound& g) {
    g.present = true;
    if (in.null()) return g.open = true;
    static constexpr std::string_view kEnds[] = {"min", "max"};
    unsigned ends = 0;
    return in.members(kEnds, ends, [&](int e) {
      (e == 0 ? g.has_min : g.has_max) = true;
      double& value = e == 0 ? g.min : g.max;
      if (!in.null()) return in.number(value);
      value = (e == 0 ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
      return true;
    });
  };
  auto readSlipObject = [&]() {
    if (memo && in.skipIfNext(memo->text)) return slip_remembered = true;
    if (!in.peek('{')) return in.fail();
    const std::size_t begin = in.position();  // at the brace, after any whitespace
    double* const scalars[] = {&slip.g, &slip.mass, &slip.k_over_m, &slip.l_k0, &slip.l_act0};
    unsigned fields = 0;
    const bool ok = in.members(kSlipFields, fields, [&](int f) {
      if (f < static_cast<int>(std::size(scalars))) return in.number(*scalars[f]);
      const auto b = dynamics::slipBoundFromString(kSlipFields[static_cast<std::size_t>(f)]);
      return b ? readBound(given[static_cast<std::size_t>(*b)]) : in.fail();
    });
    slip_text = in.since(begin);
    return ok;
  };
  auto readApexObject = [&]() {
    static constexpr std::string_view kApexFields[] = {"x", "y", "vx"};
    unsigned fields = 0;
    double* const values[] = {&req.apex.x, &req.apex.y, &req.apex.vx};
    if (!in.members(kApexFields, fields, [&](int a) { return in.number(*values[a]); })) return false;
    return (fields == 0b111u && inRange(req.apex.x, kApexX) && inRange(req.apex.y, kApexY) &&
            inRange(req.apex.vx, kApexVx)) || in.fail();
  };

  enum Field { field_slip, field_apex, field_alpha_td, field_foothold_height, field_alpha_to, field_l_to };
  static_assert(std::size(kJumpRequestFields) == 6);
  unsigned seen = 0;
  const bool ok = in.members(kJumpRequestFields, seen, [&](int f) {
    switch (f) {
      case field_slip: return readSlipObject();
      case field_apex: return readApexObject();
      case field_alpha_td: return in.number(req.alpha_td);
      case field_foothold_height: return in.number(req.foothold_height);
      case field_alpha_to: return req.has_alpha_to = in.number(req.alpha_to);
      default: return req.has_l_to = in.number(req.l_to);
    }
  });
  if (!ok) return false;
  const auto has = [&](Field f) { return (seen & (1u << f)) != 0; };
  // The service's own rule (a jump needs its apex and its angle), then readJumpRequest's
  // ranges and evaluate's rules.
  if (!has(field_apex) || !has(field_alpha_td)) return in.fail();
  if (!inRange(req.foothold_height, kFootholdHeight)) return in.fail();
  if (req.has_alpha_to && !inRange(req.alpha_to, kAlphaTo)) return in.fail();
  if (req.has_l_to && !inRange(req.l_to, kLegLengthTo)) return in.fail();
  if (req.has_alpha_to && req.has_l_to) return in.fail();
  if (!(req.alpha_td > 0.0 && req.alpha_td < std::numbers::pi / 2)) return in.fail();
  if (!has(field_slip)) return true;
  if (slip_remembered) {
    req.slip = memo->spec;
    memo->used = true;
    return true;
  }
  // readSlip: the scalars validated first, then each bound against its default (in the
  // contract's order, each default computed from the spec as filled so far), then all.
  try {
    (void)validateSlip(slip, "slip");
    for (dynamics::SlipBound b : dynamics::kSlipBounds) {
      const GivenBound& g = given[static_cast<std::size_t>(b)];
      Bounds bound = dynamics::physicalDefault(b, slip);
      if (g.open) {
        bound = Bounds{};
      } else if (g.present) {
        if (g.has_min) bound.min = g.min;
        if (g.has_max) bound.max = g.max;
        if (!(bound.min <= bound.max)) return in.fail();
      }
      dynamics::boundOf(slip, b) = bound;
    }
    req.slip = validateSlip(slip, "slip").spec();
  } catch (const std::exception&) {
    return in.fail();
  }
  if (memo) {
    memo->text.assign(slip_text);
    memo->spec = req.slip;
    memo->answer.clear();
    memo->used = true;
  }
  return true;
}

dynamics::Jump evaluate(const JumpRequest& req) {
  if (req.has_alpha_to && req.has_l_to)
    throw FieldError("alpha_to", "give alpha_to or l_to, not both");
  if (!(req.alpha_td > 0.0 && req.alpha_td < std::numbers::pi / 2))
    throw FieldError("alpha_td", "must be in (0, pi/2) rad");
  return evaluate(req, dynamics::SlipParams(req.slip));
}

dynamics::Jump evaluate(const JumpRequest& req, const dynamics::SlipParams& p) {
  if (req.has_alpha_to)
    return dynamics::jumpWithAlphaTo(p, req.apex, req.alpha_td, req.foothold_height, req.alpha_to);
  if (req.has_l_to)
    return dynamics::jumpWithLegLengthTo(p, req.apex, req.alpha_td, req.foothold_height, req.l_to);
  return dynamics::symmetricJump(p, req.apex, req.alpha_td, req.foothold_height);
}

Json toJson(const dynamics::ApexState& a) { return {{"x", a.x}, {"y", a.y}, {"vx", a.vx}}; }

Json toJson(const dynamics::SlipParams& p) {
  Json j = {{"g", p.g()}, {"mass", p.mass()}, {"k_over_m", p.kOverM()},
            {"l_k0", p.lK0()}, {"l_act0", p.lAct0()}};
  // Every bound is written, open ends as null, so that reading the document back (where an
  // absent bound takes its physical default) gives the same SLIP.
  for (dynamics::SlipBound b : dynamics::kSlipBounds) {
    const Bounds& v = dynamics::boundOf(p.spec(), b);
    j[std::string(toString(b))] = v.isBounded() ? Json{{"min", finiteOrNull(v.min)}, {"max", finiteOrNull(v.max)}} : Json(nullptr);
  }
  return j;
}

void writeStep(JsonWriter& w, const dynamics::Jump& j) {
  auto state = [&](const char* name, const dynamics::FlightState& st) {
    w.key(name).beginObject().field("x", st.x).field("y", st.y).field("vx", st.vx).field("vy", st.vy).endObject();
  };
  auto apex = [&](const char* name, const dynamics::ApexState& a) {
    w.key(name).beginObject().field("x", a.x).field("y", a.y).field("vx", a.vx).endObject();
  };
  w.beginObject();
  apex("apex", j.apex);
  w.field("alpha_td", j.alpha_td);
  w.key("foothold").beginObject().field("x", j.touchdown.foothold.x).field("y", j.touchdown.foothold.y).endObject();
  state("touchdown", j.touchdown.state);
  w.field("alpha_to", j.alpha_to).field("l_to", j.l_to);
  state("takeoff", j.takeoff);
  w.field("t_descent", j.t_descent).field("t_stance", j.t_stance).field("t_ascent", j.t_ascent);
  apex("next_apex", j.next_apex);
  if (j.actuator_checked)
    w.key("actuator").beginObject().field("min", j.actuator.min).field("max", j.actuator.max).endObject();
  if (j.stance) {
    const auto& st = *j.stance;
    w.key("stance").beginObject().field("A", st.A()).field("c1", st.c1()).field("c2", st.c2());
    w.field("c4_squared", st.c4Squared()).key("c4_branch").plainString(branchName(st.branch())).endObject();
  }
  // The object stays open: callers may append members (the service adds "status").
}

Json stepToJson(const dynamics::Jump& j) {
  // Built by emplacing into the ordered map: nested initializer lists of Json would copy
  // every value. The same object as writeStep's (tests/io/test_codec.cpp holds them
  // equal over thousands of jumps); a DOM is kept here because plans embed their steps.
  auto numbers = [](std::initializer_list<std::pair<const char*, double>> kv) {
    Json o = Json::object();
    auto& m = o.get_ref<Json::object_t&>();
    m.reserve(kv.size());
    for (const auto& [k, v] : kv) m.emplace(k, v);
    return o;
  };
  auto state = [&](const dynamics::FlightState& st) {
    return numbers({{"x", st.x}, {"y", st.y}, {"vx", st.vx}, {"vy", st.vy}});
  };
  auto apex = [&](const dynamics::ApexState& a) {
    return numbers({{"x", a.x}, {"y", a.y}, {"vx", a.vx}});
  };
  Json out = Json::object();
  auto& m = out.get_ref<Json::object_t&>();
  m.reserve(14);
  m.emplace("apex", apex(j.apex));
  m.emplace("alpha_td", j.alpha_td);
  m.emplace("foothold", numbers({{"x", j.touchdown.foothold.x}, {"y", j.touchdown.foothold.y}}));
  m.emplace("touchdown", state(j.touchdown.state));
  m.emplace("alpha_to", j.alpha_to);
  m.emplace("l_to", j.l_to);
  m.emplace("takeoff", state(j.takeoff));
  m.emplace("t_descent", j.t_descent);
  m.emplace("t_stance", j.t_stance);
  m.emplace("t_ascent", j.t_ascent);
  m.emplace("next_apex", apex(j.next_apex));
  if (j.actuator_checked) m.emplace("actuator", numbers({{"min", j.actuator.min}, {"max", j.actuator.max}}));
  if (j.stance) {
    const auto& st = *j.stance;
    Json s = numbers({{"A", st.A()}, {"c1", st.c1()}, {"c2", st.c2()}, {"c4_squared", st.c4Squared()}});
    s.get_ref<Json::object_t&>().emplace("c4_branch", branchName(st.branch()));
    m.emplace("stance", std::move(s));
  }
  return out;
}

Json jumpResultToJson(const dynamics::SlipParams& p, const dynamics::Jump& j) {
  Json out = j.ok() ? stepToJson(j) : Json{{"status", toString(j.status)}, {"reason", j.reason}};
  if (j.ok()) out["status"] = "ok";
  out["slip"] = toJson(p);
  const std::string note = openBoundsNote(p, j.ok() ? std::span<const dynamics::Jump>(&j, 1)
                                                    : std::span<const dynamics::Jump>());
  if (!note.empty()) out["message"] = note;
  return out;
}

std::string slipToJsonText(const dynamics::SlipParams& p) {
  std::string out;
  out.reserve(512);
  JsonWriter w(out);
  w.beginObject().field("g", p.g()).field("mass", p.mass()).field("k_over_m", p.kOverM());
  w.field("l_k0", p.lK0()).field("l_act0", p.lAct0());
  for (dynamics::SlipBound b : dynamics::kSlipBounds) {
    const Bounds& v = dynamics::boundOf(p.spec(), b);
    w.key(toString(b));
    if (v.isBounded()) w.beginObject().field("min", v.min).field("max", v.max).endObject();  // open end: null
    else w.raw("null");
  }
  w.endObject();
  return out;
}

void writeJumpResult(JsonWriter& w, const dynamics::SlipParams& p, const dynamics::Jump& j, std::string_view slip_text) {
  if (j.ok()) {
    writeStep(w, j);
    w.key("status").plainString("ok");
  } else {
    // The reason is a sentence of the library's (no quotes or control characters), but it is
    // escaped like any string to be safe: through nlohmann, off the hot path.
    w.beginObject().key("status").plainString(toString(j.status)).key("reason").raw(Json(j.reason).dump());
  }
  w.key("slip");
  if (slip_text.empty()) w.raw(slipToJsonText(p));
  else w.raw(slip_text);
  const std::string note =
      openBoundsNote(p, j.ok() ? std::span<const dynamics::Jump>(&j, 1) : std::span<const dynamics::Jump>());
  if (!note.empty()) w.key("message").raw(Json(note).dump());
  w.endObject();
}

std::string openBoundsNote(const dynamics::SlipParams& p, std::span<const dynamics::Jump> steps) {
  std::string open;
  for (dynamics::SlipBound b : dynamics::kSlipBounds) {
    const Bounds& v = dynamics::boundOf(p.spec(), b);
    if (std::isfinite(v.min) && std::isfinite(v.max)) continue;
    open += (open.empty() ? "slip." : ", slip.") + std::string(toString(b));
    if (std::isfinite(v.min) || std::isfinite(v.max)) open += std::isfinite(v.min) ? " (max)" : " (min)";
  }
  if (open.empty()) return "";
  std::string note = "no physical bound on " + open + " (null or open)";
  if (steps.empty()) return note + ".";
  std::size_t lo = 0, hi = 0;
  double t_min = steps[0].t_stance, t_max = t_min, a_min = steps[0].alpha_td, a_max = a_min;
  double l_min = steps[0].l_to, l_max = l_min;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const dynamics::Jump& j = steps[i];
    if (j.actuator.min < steps[lo].actuator.min) lo = i;
    if (j.actuator.max > steps[hi].actuator.max) hi = i;
    t_min = std::min(t_min, j.t_stance), t_max = std::max(t_max, j.t_stance);
    a_min = std::min(a_min, j.alpha_td), a_max = std::max(a_max, j.alpha_td);
    l_min = std::min(l_min, j.l_to), l_max = std::max(l_max, j.l_to);
  }
  char buf[400];
  std::snprintf(buf, sizeof buf,
                ": the actuator travels from %+.4g m (step %zu) to %+.4g m (step %zu) on an actuator of "
                "l_act0 = %.4g m; touch-down angles %.4g..%.4g deg, stance times %.4g..%.4g s, take-off "
                "lengths %.4g..%.4g m.",
                steps[lo].actuator.min, lo + 1, steps[hi].actuator.max, hi + 1, p.lAct0(), a_min * 180.0 / std::numbers::pi,
                a_max * 180.0 / std::numbers::pi, t_min, t_max, l_min, l_max);
  return note + buf;
}

}  // namespace slipstep::io
