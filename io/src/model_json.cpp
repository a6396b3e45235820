#include "slipstep/io/model_json.hpp"
#include "slipstep/io/envelope_codec.hpp"

#include "slipstep/multibody/kinematics.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <optional>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <slipstep/io/strict_json.hpp>
#include <slipstep/io/json_parse.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

// Refuses keys of \p obj not in \p allowed; a `notes` string is allowed in every object.
void onlyKeys(const Json& obj, const std::string& path, std::initializer_list<std::string_view> allowed) {
  std::vector<std::string_view> known(allowed.begin(), allowed.end());
  known.push_back("notes");
  checkFields(obj, path, known);
  if (const Json* notes = optional(obj, "notes")) (void)readString(*notes, sub(path, "notes"));
}

Eigen::Vector2d toEigen(const std::array<double, 2>& v) { return {v[0], v[1]}; }

// [min, max] with min <= max, both scaled by \p unit.
std::pair<double, double> limits(const Json& v, const std::string& path, double unit) {
  const auto [lo, hi] = readPair(v, path, "a [min, max] pair");
  if (!(lo <= hi)) throw FieldError(path, "min must be <= max");
  return {lo * unit, hi * unit};
}

// Name -> index of a list whose names were checked unique.
using Names = std::unordered_map<std::string, int>;

int lookup(const Names& names, const Json& v, const std::string& path, const char* what, const char* hint = "") {
  const std::string s = readString(v, path, true);
  const auto it = names.find(s);
  if (it == names.end()) throw FieldError(path, std::string("unknown ") + what + " '" + s + "'" + hint);
  return it->second;
}

void uniqueName(Names& names, const std::string& name, int i, const std::string& path, const char* what) {
  if (!names.emplace(name, i).second) throw FieldError(path, std::string("duplicate ") + what + " name '" + name + "'");
}

// Parses with duplicate-key detection: nlohmann keeps the last of repeated keys silently,
// which would hide a typo'd second "mass". The callback tracks the JSON path of each key.
Json parseStrict(std::string_view text) {
  struct Frame {
    bool is_array = false;
    std::size_t index = 0;
    std::string key;
    std::string path;
    std::unordered_set<std::string> keys;
  };
  std::vector<Frame> stack;
  auto childPath = [&]() -> std::string {
    if (stack.empty()) return "";
    const Frame& p = stack.back();
    return p.is_array ? element(p.path, p.index) : sub(p.path, p.key);
  };
  auto elementDone = [&]() {
    if (!stack.empty() && stack.back().is_array) ++stack.back().index;
  };
  using Event = nlohmann::detail::parse_event_t;
  Json::parser_callback_t cb = [&](int /*depth*/, Event event, Json& parsed) {
    switch (event) {
      case Event::object_start:
      case Event::array_start: {
        Frame f;
        f.is_array = event == Event::array_start;
        f.path = childPath();
        stack.push_back(std::move(f));
        break;
      }
      case Event::key: {
        Frame& f = stack.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) throw FieldError(sub(f.path, f.key), "duplicate key");
        break;
      }
      case Event::object_end:
      case Event::array_end:
        stack.pop_back();
        elementDone();
        break;
      case Event::value:
        elementDone();
        break;
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), cb);
  } catch (const Json::exception& e) {
    throw FieldError("(document)", "is not valid JSON: " + parseErrorText(e));
  }
}

// The optional `mujoco` section: how MuJoCo simulates this robot (multibody::MujocoSettings;
// the defaults and their reasons are there and in the contract).
multibody::MujocoSettings readMujoco(const Json& j) {
  multibody::MujocoSettings s;
  const Json* mj = optional(j, "mujoco");
  if (mj == nullptr) return s;
  const std::string p = "mujoco";
  (void)readObject(*mj, p);
  checkFields(*mj, p, {"timestep", "integrator", "solref", "solimp", "friction", "cone", "impratio", "foot_radius", "sole_thickness",
                       "min_mass", "notes"});
  if (const Json* notes = optional(*mj, "notes")) (void)readString(*notes, sub(p, "notes"));
  if (const Json* v = optional(*mj, "timestep")) s.timestep = readInRange(*v, sub(p, "timestep"), {1e-6, 0.01, "[1e-06, 0.01] s"});
  if (const Json* v = optional(*mj, "integrator")) {
    const std::string name = readString(*v, sub(p, "integrator"));
    if (name == "Euler") s.integrator = multibody::MujocoSettings::Integrator::euler;
    else if (name == "RK4") s.integrator = multibody::MujocoSettings::Integrator::rk4;
    else throw FieldError(sub(p, "integrator"), "must be \"Euler\" or \"RK4\" (MuJoCo's names)");
  }
  if (const Json* v = optional(*mj, "solref")) {
    const std::array<double, 2> r = readPair(*v, sub(p, "solref"), "[timeconst s, dampratio]");
    s.solref_timeconst = r[0];
    s.solref_dampratio = r[1];
  }
  if (!(s.solref_timeconst >= 2.0 * s.timestep))
    throw FieldError(sub(p, "solref"), "timeconst must be >= 2 timestep (MuJoCo's soft contact needs two steps per time constant)");
  if (!(s.solref_dampratio > 0.0)) throw FieldError(sub(p, "solref"), "dampratio must be > 0");
  if (const Json* v = optional(*mj, "solimp")) {
    const std::string q = sub(p, "solimp");
    if (!v->is_array() || v->size() != 5) throw FieldError(q, "must be an array [dmin, dmax, width m, midpoint, power]");
    for (std::size_t i = 0; i < 5; ++i) s.solimp[i] = readFinite((*v)[i], element(q, i));
    const auto [dmin, dmax, width, mid, power] = s.solimp;
    if (!(dmin > 0.0 && dmin <= dmax && dmax < 1.0)) throw FieldError(q, "must have 0 < dmin <= dmax < 1");
    if (!(width > 0.0) || !(mid > 0.0 && mid < 1.0) || !(power >= 1.0))
      throw FieldError(q, "must have width > 0, 0 < midpoint < 1 and power >= 1");
  }
  if (const Json* v = optional(*mj, "friction")) s.friction = readInRange(*v, sub(p, "friction"), {0.0, 10.0, "(0, 10]", true});
  if (const Json* v = optional(*mj, "cone")) {
    const std::string c = readString(*v, sub(p, "cone"));
    if (c != "elliptic" && c != "pyramidal") throw FieldError(sub(p, "cone"), "must be \"elliptic\" or \"pyramidal\"");
    s.elliptic_cone = c == "elliptic";
  }
  if (const Json* v = optional(*mj, "impratio")) s.impratio = readInRange(*v, sub(p, "impratio"), {1.0, 100.0, "[1, 100]"});
  if (const Json* v = optional(*mj, "foot_radius"))
    s.foot_radius = readInRange(*v, sub(p, "foot_radius"), {0.0, 0.1, "(0, 0.1] m", true});
  if (const Json* v = optional(*mj, "sole_thickness"))
    s.sole_thickness = readInRange(*v, sub(p, "sole_thickness"), {0.0, 0.1, "(0, 0.1] m", true});
  if (const Json* v = optional(*mj, "min_mass")) s.min_mass = readInRange(*v, sub(p, "min_mass"), {0.0, 0.01, "(0, 0.01] kg", true});
  return s;
}

multibody::Robot fromJson(const Json& j, const std::filesystem::path& base_dir) {
  (void)readObject(j, "");
  onlyKeys(j, "", {"format", "name", "source", "conventions", "angle_unit", "base", "gravity", "links", "points",
                   "contacts", "slip", "postures", "mujoco", "planning_envelope"});
  checkFormat(j, "", kModelFormat, FormatField::required);

  multibody::ModelSpec spec;
  spec.name = readString(required(j, "name", ""), "name", true);
  std::string source = readString(required(j, "source", ""), "source", true);
  std::string conventions = readString(required(j, "conventions", ""), "conventions", true);
  std::string notes = j.contains("notes") ? j["notes"].get<std::string>() : "";

  double unit = 1.0;
  if (const Json* u = optional(j, "angle_unit")) {
    const std::string s = readString(*u, "angle_unit");
    if (s == "deg") unit = std::numbers::pi / 180.0;
    else if (s != "rad") throw FieldError("angle_unit", "must be \"rad\" or \"deg\"");
  }
  {
    const std::string b = readString(required(j, "base", ""), "base");
    if (b == "floating") spec.base = multibody::BaseType::floating;
    else if (b == "fixed") spec.base = multibody::BaseType::fixed;
    else throw FieldError("base", "must be \"floating\" or \"fixed\"");
  }
  if (const Json* g = optional(j, "gravity")) spec.gravity = readNonNegative(*g, "gravity");

  // --- links ---
  const Json& links = readArray(required(j, "links", ""), "links");
  if (links.empty()) throw FieldError("links", "at least one link is required");
  Names link_names;
  std::vector<double> lengths;
  std::vector<std::pair<double, double>> theta_limits;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string p = element("links", i);
    const Json& lj = readObject(links[i], p);
    onlyKeys(lj, p, {"name", "parent", "length", "mass", "inertia", "com", "com_ratio", "joint_position",
                     "joint_angle_offset", "actuated", "q_limits", "tau_limits", "theta_limits", "angle_zero",
                     "angle_sign"});
    multibody::LinkSpec l;
    l.name = readString(required(lj, "name", p), p + ".name", true);
    if (const Json* par = optional(lj, "parent")) {
      if (i == 0) throw FieldError(p + ".parent", "the root link (links[0]) has no parent");
      l.parent = lookup(link_names, *par, p + ".parent", "link", " (parents must precede their children)");
    } else if (i != 0) {
      throw FieldError(p + ".parent", "is required (only links[0], the root, has no parent)");
    }
    uniqueName(link_names, l.name, static_cast<int>(i), p + ".name", "link");
    const double length = readPositive(required(lj, "length", p), p + ".length");
    lengths.push_back(length);
    l.mass = readNonNegative(required(lj, "mass", p), p + ".mass");
    l.inertia = readPositive(required(lj, "inertia", p), p + ".inertia");
    const Json* com = optional(lj, "com");
    const Json* ratio = optional(lj, "com_ratio");
    if ((com != nullptr) == (ratio != nullptr))
      throw FieldError(p + ".com", "exactly one of com and com_ratio is required");
    if (com != nullptr) l.com = toEigen(readPair(*com, p + ".com"));
    else l.com = Eigen::Vector2d(readFinite(*ratio, p + ".com_ratio") * length, 0.0);
    if (const Json* v = optional(lj, "joint_position")) l.joint_position = toEigen(readPair(*v, p + ".joint_position"));
    if (const Json* v = optional(lj, "joint_angle_offset"))
      l.joint_angle_offset = readFinite(*v, p + ".joint_angle_offset") * unit;
    if (const Json* v = optional(lj, "actuated")) l.actuated = readBool(*v, p + ".actuated");
    if (const Json* v = optional(lj, "q_limits")) std::tie(l.q_min, l.q_max) = limits(*v, p + ".q_limits", unit);
    if (const Json* v = optional(lj, "tau_limits")) {
      if (!l.actuated) throw FieldError(p + ".tau_limits", "only an actuated joint has torque limits");
      std::tie(l.tau_min, l.tau_max) = limits(*v, p + ".tau_limits", 1.0);
    }
    std::pair<double, double> th{-kInf, kInf};
    if (const Json* v = optional(lj, "theta_limits")) th = limits(*v, p + ".theta_limits", unit);
    theta_limits.push_back(th);
    if (const Json* v = optional(lj, "angle_zero")) l.angle_zero = readFinite(*v, p + ".angle_zero") * unit;
    if (const Json* v = optional(lj, "angle_sign")) {
      l.angle_sign = readFinite(*v, p + ".angle_sign");
      if (l.angle_sign != 1.0 && l.angle_sign != -1.0) throw FieldError(p + ".angle_sign", "must be +1 or -1");
    }
    spec.links.push_back(std::move(l));
  }

  // --- points ---
  Names point_names;
  if (const Json* pts = optional(j, "points")) {
    (void)readArray(*pts, "points");
    for (std::size_t k = 0; k < pts->size(); ++k) {
      const std::string p = element("points", k);
      const Json& pj = readObject((*pts)[k], p);
      onlyKeys(pj, p, {"name", "link", "position"});
      multibody::PointSpec s;
      s.name = readString(required(pj, "name", p), p + ".name", true);
      uniqueName(point_names, s.name, static_cast<int>(k), p + ".name", "point");
      s.link = lookup(link_names, required(pj, "link", p), p + ".link", "link");
      if (const Json* v = optional(pj, "position")) s.position = toEigen(readPair(*v, p + ".position"));
      spec.points.push_back(std::move(s));
    }
  }

  // --- contacts ---
  Names contact_names;
  if (const Json* cts = optional(j, "contacts")) {
    (void)readArray(*cts, "contacts");
    for (std::size_t c = 0; c < cts->size(); ++c) {
      const std::string p = element("contacts", c);
      const Json& cj = readObject((*cts)[c], p);
      onlyKeys(cj, p, {"name", "type", "point", "front", "back", "sole_angle"});
      multibody::ContactSpec s;
      s.name = readString(required(cj, "name", p), p + ".name", true);
      uniqueName(contact_names, s.name, static_cast<int>(c), p + ".name", "contact");
      const std::string type = readString(required(cj, "type", p), p + ".type");
      if (type == "point") s.type = multibody::ContactType::point;
      else if (type == "flat_foot") s.type = multibody::ContactType::flat_foot;
      else throw FieldError(p + ".type", "must be \"point\" or \"flat_foot\"");
      s.point = lookup(point_names, required(cj, "point", p), p + ".point", "point");
      if (s.type == multibody::ContactType::flat_foot) {
        s.front = readNonNegative(required(cj, "front", p), p + ".front");
        s.back = readNonNegative(required(cj, "back", p), p + ".back");
        if (const Json* v = optional(cj, "sole_angle")) s.sole_angle = readFinite(*v, p + ".sole_angle") * unit;
      } else {
        for (const char* k : {"front", "back", "sole_angle"})
          if (cj.contains(k)) throw FieldError(sub(p, k), "only a flat_foot contact has this field");
      }
      spec.contacts.push_back(std::move(s));
    }
  }

  // --- slip template ---
  multibody::SlipTemplate slip;
  {
    const std::string p = "slip";
    const Json& sj = readObject(required(j, "slip", ""), p);
    onlyKeys(sj, p, {"mass", "l0", "k", "angle_of_attack", "energy", "origin"});
    slip.mass = readPositive(required(sj, "mass", p), p + ".mass");
    slip.l0 = readPositive(required(sj, "l0", p), p + ".l0");
    slip.k = readPositive(required(sj, "k", p), p + ".k");
    if (const Json* v = optional(sj, "angle_of_attack"))
      slip.angle_of_attack = readFinite(*v, p + ".angle_of_attack") * unit;
    if (const Json* v = optional(sj, "energy")) slip.energy = readFinite(*v, p + ".energy");
    slip.origin = readString(required(sj, "origin", p), p + ".origin");
    if (slip.origin != "paper" && slip.origin != "derived") throw FieldError(p + ".origin", "must be \"paper\" or \"derived\"");
    if (sj.contains("notes")) slip.notes = sj["notes"].get<std::string>();
  }

  // The Model checks its own rules (inertia > 0 ...) with spec-relative paths, which are the
  // document's paths here because the arrays keep their order.
  std::optional<multibody::Model> model;
  try {
    model.emplace(spec);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");
    if (colon == std::string::npos) throw FieldError("(document)", what);
    throw FieldError(what.substr(0, colon), what.substr(colon + 2));
  }

  // --- postures ---
  std::vector<multibody::NominalPosture> postures;
  const Json& pos = readArray(required(j, "postures", ""), "postures");
  Names posture_names;
  multibody::Data data(*model);
  for (std::size_t n = 0; n < pos.size(); ++n) {
    const std::string p = element("postures", n);
    const Json& pj = readObject(pos[n], p);
    onlyKeys(pj, p, {"name", "theta", "thetadot", "place", "contacts"});
    multibody::NominalPosture post;
    post.name = readString(required(pj, "name", p), p + ".name", true);
    uniqueName(posture_names, post.name, static_cast<int>(n), p + ".name", "posture");
    auto perLink = [&](const Json& v, const std::string& path, bool all_required) {
      (void)readObject(v, path);
      Eigen::VectorXd out = Eigen::VectorXd::Zero(model->numLinks());
      for (const auto& [key, value] : v.items()) {
        const auto it = link_names.find(key);
        if (it == link_names.end()) throw FieldError(sub(path, key), "unknown link '" + key + "'");
        out[it->second] = readFinite(value, sub(path, key)) * unit;
      }
      if (all_required)
        for (const multibody::LinkSpec& l : spec.links)
          if (!v.contains(l.name)) throw FieldError(sub(path, l.name), "is required (every link needs an angle)");
      return out;
    };
    const Eigen::VectorXd theta = perLink(required(pj, "theta", p), p + ".theta", true);
    const Eigen::VectorXd thetadot =
        pj.contains("thetadot") ? perLink(pj["thetadot"], p + ".thetadot", false) : Eigen::VectorXd::Zero(model->numLinks());
    post.q = configurationFromAbsolute(*model, theta);
    post.qd = velocityFromAbsolute(*model, thetadot);
    const Json* place = optional(pj, "place");
    if (model->floatingBase()) {
      if (place == nullptr) throw FieldError(p + ".place", "is required for a floating base");
      const std::string pp = p + ".place";
      (void)readObject(*place, pp);
      onlyKeys(*place, pp, {"point", "at"});
      const int k = lookup(point_names, required(*place, "point", pp), pp + ".point", "point");
      const Eigen::Vector2d at = toEigen(readPair(required(*place, "at", pp), pp + ".at"));
      post.q.head<2>() += at - pointPosition(*model, data, post.q, k);
      post.qd.head<2>() -= pointVelocity(*model, data, post.q, post.qd, k);
    } else if (place != nullptr) {
      throw FieldError(p + ".place", "only a floating base is placed (a fixed base is pinned by links[0].joint_position)");
    }
    if (const Json* cs = optional(pj, "contacts")) {
      (void)readArray(*cs, p + ".contacts");
      for (std::size_t c = 0; c < cs->size(); ++c) {
        const int ci = lookup(contact_names, (*cs)[c], element(p + ".contacts", c), "contact");
        for (const int prev : post.contacts)
          if (prev == ci) throw FieldError(element(p + ".contacts", c), "duplicate contact");
        post.contacts.push_back(ci);
      }
    }
    if (pj.contains("notes")) post.notes = pj["notes"].get<std::string>();
    postures.push_back(std::move(post));
  }

  multibody::Robot robot{std::move(*model), spec.name, std::move(source), std::move(conventions), std::move(notes),
                         std::move(lengths), std::move(theta_limits), std::move(slip), std::move(postures),
                         readMujoco(j), std::nullopt};
  // The envelope measured for this robot (slipstep envelope), relative to the model file.
  if (const Json* e = optional(j, "planning_envelope")) {
    std::filesystem::path f = readString(*e, "planning_envelope", true);
    if (f.is_relative()) f = base_dir / f;
    robot.envelope = readEnvelopeFile(f.lexically_normal().string(), j, robot.name, "planning_envelope");
  }
  return robot;
}

}  // namespace


multibody::Robot modelFromJsonText(std::string_view text, const std::string& base_dir) {
  return fromJson(parseStrict(text), base_dir);
}

multibody::Robot loadModelFile(const std::string& file) {
  checkFileAccess(file);
  // Only regular files: a service must not be made to read /dev/zero or a FIFO forever.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FieldError(file, std::filesystem::exists(file, ec) ? "is not a regular file" : "cannot open the file (no such file)");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw FieldError(file, "cannot read the file size");
  if (size > kMaxModelFileBytes) throw FieldError(file, "is larger than 1 MiB");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FieldError(file, "cannot open the file");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  Json j;
  try {
    j = parseStrict(text);
  } catch (const FieldError& e) {
    if (e.path() == "(document)") throw FieldError(file, e.rule());
    if (!quotingFileContent()) throw FieldError(file, "has a key twice in one object");
    throw;
  }
  requireSlipstepDocument(j, file);
  return fromJson(j, std::filesystem::path(file).parent_path());
}

}  // namespace slipstep::io
