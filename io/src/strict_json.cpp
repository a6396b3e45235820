#include <slipstep/io/strict_json.hpp>

#include <cmath>

#include <slipstep/common/strict_fields.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

// "rule" or "rule suffix".
std::string withSuffix(std::string rule, std::string_view suffix) {
  if (!suffix.empty()) rule.append(" ").append(suffix);
  return rule;
}

}  // namespace

std::string sub(const std::string& path, std::string_view key) { return common::joinPath(path, key); }

std::string element(const std::string& path, std::size_t i) {
  std::string p = path;  // appended, not operator+: GCC 12 -Wrestrict false positive
  p.append("[").append(std::to_string(i)).append("]");
  return p;
}

const Json* optional(const Json& obj, std::string_view key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const Json& required(const Json& obj, std::string_view key, const std::string& path) {
  const Json* v = optional(obj, key);
  if (v == nullptr) throw FieldError(sub(path, key), "is required");
  return *v;
}

const Json& readObject(const Json& v, const std::string& path, std::string_view shape) {
  if (!v.is_object()) throw FieldError(path.empty() ? "(document)" : path, withSuffix("must be a JSON object", shape));
  return v;
}

const Json& readArray(const Json& v, const std::string& path, std::string_view shape) {
  if (!v.is_array()) throw FieldError(path, withSuffix("must be an array", shape));
  return v;
}

double readFinite(const Json& v, const std::string& path) {
  if (!v.is_number()) throw FieldError(path, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FieldError(path, "must be a finite number");
  return d;
}

double readPositive(const Json& v, const std::string& path, std::string_view unit) {
  const double d = readFinite(v, path);
  if (!(d > 0.0)) throw FieldError(path, withSuffix("must be > 0", unit));
  return d;
}

double readNonNegative(const Json& v, const std::string& path, std::string_view unit) {
  const double d = readFinite(v, path);
  if (!(d >= 0.0)) throw FieldError(path, withSuffix("must be >= 0", unit));
  return d;
}

double checkInRange(double x, const std::string& path, const NumberRange& r) {
  if (!inRange(x, r)) throw FieldError(path, "must be in " + std::string(r.text));
  return x;
}

double readInRange(const Json& v, const std::string& path, const NumberRange& r) {
  return checkInRange(readFinite(v, path), path, r);
}

std::int64_t readInteger(const Json& v, const std::string& path, std::int64_t lo, std::int64_t hi) {
  std::string range = "[";  // appended, not operator+: GCC 12 -Wrestrict false positive
  range.append(std::to_string(lo)).append(", ").append(std::to_string(hi)).append("]");
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      throw FieldError(path, "must be an integer in " + range);
    return static_cast<std::int64_t>(v.get<std::uint64_t>());
  }
  if (!v.is_number_integer()) throw FieldError(path, "must be an integer");
  const std::int64_t n = v.get<std::int64_t>();
  if (n < lo || n > hi) throw FieldError(path, "must be an integer in " + range);
  return n;
}

std::string readString(const Json& v, const std::string& path, bool non_empty) {
  if (!v.is_string()) throw FieldError(path, "must be a string");
  std::string s = v.get<std::string>();
  if (non_empty && s.empty()) throw FieldError(path, "must not be empty");
  return s;
}

bool readBool(const Json& v, const std::string& path) {
  if (!v.is_boolean()) throw FieldError(path, "must be true or false");
  return v.get<bool>();
}

std::array<double, 2> readPair(const Json& v, const std::string& path, std::string_view shape) {
  if (!v.is_array() || v.size() != 2) throw FieldError(path, "must be " + std::string(shape));
  std::array<double, 2> out{};
  for (std::size_t i = 0; i < 2; ++i) {
    // The element's path is built only on failure: a terrain profile has up to a million pairs.
    const Json& x = v[i];
    out[i] = x.is_number() && std::isfinite(x.get<double>()) ? x.get<double>() : readFinite(x, element(path, i));
  }
  return out;
}

const Json& objectAt(const Json& obj, std::string_view key, const std::string& path) {
  return readObject(required(obj, key, path), sub(path, key));
}

double numberAt(const Json& obj, std::string_view key, const std::string& path, const double* fallback) {
  const Json* v = optional(obj, key);
  if (v == nullptr && fallback != nullptr) return *fallback;
  return readFinite(v ? *v : required(obj, key, path), sub(path, key));
}

std::string stringAt(const Json& obj, std::string_view key, const std::string& path) {
  return readString(required(obj, key, path), sub(path, key));
}

bool boolAt(const Json& obj, std::string_view key, const std::string& path, bool fallback) {
  const Json* v = optional(obj, key);
  return v ? readBool(*v, sub(path, key)) : fallback;
}

void checkFields(const Json& j, const std::string& path, std::span<const std::string_view> known) {
  common::checkKnownFields(j, path, known);
}

void checkFields(const Json& j, const std::string& path, std::initializer_list<std::string_view> known) {
  common::checkKnownFields(j, path, known);
}

void checkFormat(const Json& j, const std::string& path, std::string_view format, FormatField field) {
  const Json* f = optional(j, "format");
  if (f == nullptr) {
    if (field == FormatField::required) (void)required(j, "format", path);
    return;
  }
  if (!f->is_string() || f->get<std::string>() != format)
    throw FieldError(sub(path, "format"),
                     "unknown format " + f->dump() + "; expected " + Json(std::string(format)).dump());
}

}  // namespace slipstep::io
