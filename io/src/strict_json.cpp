#include <slipstep/io/strict_json.hpp>

#include <slipstep/common/strict_fields.hpp>

namespace slipstep::io {

using common::FieldError;

std::string sub(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

void checkFields(const Json& j, const std::string& path, std::initializer_list<std::string_view> known) {
  common::checkKnownFields(j, path, known);
}

const Json& objectAt(const Json& j, std::string_view key, const std::string& path) {
  const std::string p = sub(path, key);
  if (!j.contains(key)) throw FieldError(p, "is required");
  const Json& v = j.at(std::string(key));
  if (!v.is_object()) throw FieldError(p, "must be a JSON object");
  return v;
}

bool readBool(const Json& j, std::string_view key, const std::string& path, bool fallback) {
  if (!j.contains(key)) return fallback;
  const Json& v = j.at(std::string(key));
  if (!v.is_boolean()) throw FieldError(sub(path, key), "must be true or false");
  return v.get<bool>();
}

std::int64_t readInteger(const Json& v, const std::string& p, std::int64_t lo, std::int64_t hi) {
  std::string range = "[";  // appended, not operator+: GCC 12 -Wrestrict false positive
  range.append(std::to_string(lo)).append(", ").append(std::to_string(hi)).append("]");
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      throw FieldError(p, "must be an integer in " + range);
    return static_cast<std::int64_t>(v.get<std::uint64_t>());
  }
  if (!v.is_number_integer()) throw FieldError(p, "must be an integer");
  const std::int64_t n = v.get<std::int64_t>();
  if (n < lo || n > hi) throw FieldError(p, "must be an integer in " + range);
  return n;
}

std::string readString(const Json& j, std::string_view key, const std::string& path) {
  const Json& v = j.at(std::string(key));
  if (!v.is_string()) throw FieldError(sub(path, key), "must be a string");
  return v.get<std::string>();
}

void checkFormat(const Json& j, const char* format) {
  if (!j.contains("format")) return;
  const std::string f = readString(j, "format", "");
  if (f != format) throw FieldError("format", "unknown format '" + f + "'; expected " + format);
}

}  // namespace slipstep::io
