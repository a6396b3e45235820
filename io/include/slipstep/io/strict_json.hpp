#pragma once
/// \file
/// Strict reading of request documents (experiments, sweeps, walks): unknown fields and wrong
/// types are common::FieldErrors naming the field's JSON path and the rule. A key starting with '_' is
/// a comment and is skipped.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

/// `path.key` (or `key` at the top level).
[[nodiscard]] std::string sub(const std::string& path, std::string_view key);

/// Refuses a key of `j` that is not in `known` and does not start with '_'.
void checkFields(const Json& j, const std::string& path, std::initializer_list<std::string_view> known);

/// The object at j[key]; required.
[[nodiscard]] const Json& objectAt(const Json& j, std::string_view key, const std::string& path);

/// A boolean at j[key]; `fallback` when absent.
[[nodiscard]] bool readBool(const Json& j, std::string_view key, const std::string& path, bool fallback);

/// An integer value in [lo, hi]; `p` is its path.
[[nodiscard]] std::int64_t readInteger(const Json& v, const std::string& p, std::int64_t lo, std::int64_t hi);

/// A string at j[key] (the key must exist).
[[nodiscard]] std::string readString(const Json& j, std::string_view key, const std::string& path);

/// If the document has a `format`, it must be `format`.
void checkFormat(const Json& j, const char* format);

}  // namespace slipstep::io
