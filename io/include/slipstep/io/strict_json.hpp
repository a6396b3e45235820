#pragma once
/// \file
/// The field readers of every document slipstep reads: terrains, robot models, gait libraries,
/// plans, and the jump, plan, execute, experiment, sweep and walk requests. One function per
/// reading rule; each throws common::FieldError(path, rule) with the field's JSON path
/// (`slip.k_over_m`, `profile[3][0]`, "(document)" for the whole document) and the rule it
/// breaks, worded the same in every document:
///
///   rule                      function                     rule text
///   required member           required, objectAt, ...At    is required
///   object                    readObject, objectAt         must be a JSON object [shape]
///   array                     readArray                    must be an array [shape]
///   finite number             readFinite, numberAt         must be a number | must be a finite number
///   positive number           readPositive                 must be > 0 [unit]
///   non-negative number       readNonNegative              must be >= 0 [unit]
///   number in a range         readInRange, checkInRange    must be in <range text>
///   integer in a range        readInteger                  must be an integer | must be an integer in [lo, hi]
///   string                    readString, stringAt         must be a string | must not be empty
///   boolean                   readBool, boolAt             must be true or false
///   2-vector                  readPair                     must be an [x, y] pair (or the given shape)
///   known fields              checkFields                  unknown field; did you mean 'x'? expected one of ...
///   document format           checkFormat                  unknown format "x"; expected "slipstep.y/1"
///
/// Paths are joined as `a.b` (sub) and `a[3]` (element). A key starting with '_' is a comment and
/// is skipped by the known-field check. The `read*` functions take a value and its path; the
/// `*At` functions take an object, a key and the object's path. Each codec keeps only the rules
/// of its own domain (names that must exist, orders between fields) next to its reader.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include <slipstep/common/field_error.hpp>

namespace slipstep::io {

using Json = nlohmann::ordered_json;  // keeps the contract's field order in output

/// A number as JSON, or null when it is not finite (JSON has no inf or NaN; an open bound or a
/// quantity that does not exist is written as null).
[[nodiscard]] inline Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// ---- paths --------------------------------------------------------------------------------------

/// `path.key`, or `key` at the top level (`path` empty).
[[nodiscard]] std::string sub(const std::string& path, std::string_view key);
/// `path[i]`.
[[nodiscard]] std::string element(const std::string& path, std::size_t i);

// ---- members ------------------------------------------------------------------------------------

/// The member `key` of `obj`; nullptr when absent (or when `obj` is not an object).
[[nodiscard]] const Json* optional(const Json& obj, std::string_view key);
/// The member `key` of `obj`, the object at `path`; "is required" (at `path.key`) when absent.
[[nodiscard]] const Json& required(const Json& obj, std::string_view key, const std::string& path);

// ---- values: each reads the value `v` found at `path` -------------------------------------------

/// `v` if it is an object; else "must be a JSON object" followed by `shape` when given
/// ("{from, to, label}"). An empty `path` is reported as "(document)".
[[nodiscard]] const Json& readObject(const Json& v, const std::string& path, std::string_view shape = {});
/// `v` if it is an array; else "must be an array" followed by `shape` when given ("of numbers").
[[nodiscard]] const Json& readArray(const Json& v, const std::string& path, std::string_view shape = {});
/// A finite number: "must be a number", or "must be a finite number" (not reachable from JSON
/// text, whose parser refuses 1e999, but from a built document).
[[nodiscard]] double readFinite(const Json& v, const std::string& path);
/// A finite number > 0: "must be > 0", followed by `unit` when given ("must be > 0 m").
[[nodiscard]] double readPositive(const Json& v, const std::string& path, std::string_view unit = {});
/// A finite number >= 0: "must be >= 0", followed by `unit` when given.
[[nodiscard]] double readNonNegative(const Json& v, const std::string& path, std::string_view unit = {});

/// The values a number may take, lo to hi, each end included unless it is open, and how a
/// message states them: `text` follows "must be in " ("(0, 100] m (a leg length)").
struct NumberRange {
  double lo = 0.0, hi = 0.0;
  std::string_view text;
  bool lo_open = false, hi_open = false;
};
/// Whether `x` lies in `r` (NaN lies in no range).
[[nodiscard]] inline bool inRange(double x, const NumberRange& r) {
  const bool above = r.lo_open ? x > r.lo : x >= r.lo;
  const bool below = r.hi_open ? x < r.hi : x <= r.hi;
  return above && below;
}
/// `x`, read from `path`, if it lies in `r`; else "must be in <r.text>" (NaN lies in no range).
[[nodiscard]] double checkInRange(double x, const std::string& path, const NumberRange& r);
/// A finite number in `r`.
[[nodiscard]] double readInRange(const Json& v, const std::string& path, const NumberRange& r);

/// An integer (a JSON integer: 2.0 is refused) in [lo, hi]: "must be an integer", or "must be
/// an integer in [lo, hi]".
[[nodiscard]] std::int64_t readInteger(const Json& v, const std::string& path, std::int64_t lo, std::int64_t hi);
/// A string: "must be a string"; with `non_empty`, "" is refused too ("must not be empty").
[[nodiscard]] std::string readString(const Json& v, const std::string& path, bool non_empty = false);
/// A boolean: "must be true or false".
[[nodiscard]] bool readBool(const Json& v, const std::string& path);
/// Two finite numbers [a, b] (their paths `path[0]`, `path[1]`); else "must be " + `shape`.
[[nodiscard]] std::array<double, 2> readPair(const Json& v, const std::string& path,
                                             std::string_view shape = "an [x, y] pair");

// ---- members of an object, read by the rules above ----------------------------------------------

/// The object at obj[key]; required.
[[nodiscard]] const Json& objectAt(const Json& obj, std::string_view key, const std::string& path);
/// A finite number at obj[key]; `fallback` when absent (nullptr: the field is required).
[[nodiscard]] double numberAt(const Json& obj, std::string_view key, const std::string& path,
                              const double* fallback = nullptr);
/// A string at obj[key]; required.
[[nodiscard]] std::string stringAt(const Json& obj, std::string_view key, const std::string& path);
/// A boolean at obj[key]; `fallback` when absent.
[[nodiscard]] bool boolAt(const Json& obj, std::string_view key, const std::string& path, bool fallback);

// ---- the document -------------------------------------------------------------------------------

/// Refuses the first key of the object `j` (at `path`) that is not in `known` and does not
/// start with '_': "unknown field", with the nearest known name when it is a plausible typo and
/// the list of known names.
void checkFields(const Json& j, const std::string& path, std::span<const std::string_view> known);
void checkFields(const Json& j, const std::string& path, std::initializer_list<std::string_view> known);

/// Whether a document must carry its `format` (terrains, models, plans, gait libraries) or may
/// omit it (requests).
enum class FormatField { required, optional };
/// The `format` of the document `j` (at `path`, "" at the top level) must be `format`:
/// `unknown format "x"; expected "slipstep.y/1"`; when absent, "is required" or nothing, as
/// `field` says.
void checkFormat(const Json& j, const std::string& path, std::string_view format, FormatField field);

}  // namespace slipstep::io
