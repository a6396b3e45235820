#pragma once
/// \file
/// Strict reading of documents: a key that the format does not define is an error (a typo
/// must never be silently ignored), and the error suggests the nearest defined key. Keys
/// starting with '_' are comments. Generic over the JSON type (anything with `items()`
/// yielding `key()`), so that this header needs no JSON library.

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <slipstep/common/field_error.hpp>

namespace slipstep::common {

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions): the number
/// of single-character insertions, deletions, substitutions and swaps from a to b.
[[nodiscard]] inline std::size_t editDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    prev2.swap(prev);
    prev.swap(cur);
  }
  return prev[m];
}

/// The candidate nearest to `word` when it is a plausible typo of it (distance at most 1 for
/// words of up to 4 characters, 2 up to 8, else 3); empty when none is.
[[nodiscard]] inline std::string nearestName(std::string_view word,
                                             std::span<const std::string_view> candidates) {
  const std::size_t limit = word.size() <= 4 ? 1 : (word.size() <= 8 ? 2 : 3);
  std::string best;
  std::size_t best_d = limit + 1;
  for (std::string_view c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = std::string(c);
    }
  }
  return best;
}

/// The rule text for an unknown key: "unknown field; did you mean 'x'? expected one of a, b".
[[nodiscard]] inline std::string unknownFieldRule(std::string_view key, std::span<const std::string_view> known) {
  std::string rule = "unknown field";
  const std::string near = nearestName(key, known);
  if (!near.empty()) rule += "; did you mean '" + near + "'?";
  std::string list;
  for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  const char* sep = near.empty() ? "; " : " ";
  rule += known.empty() ? std::string(sep) + "this object takes no fields" : std::string(sep) + "expected one of " + list;
  return rule;
}

/// `path.key`, or `key` at the top level.
[[nodiscard]] inline std::string joinPath(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

/// Throws FieldError(path.key, unknownFieldRule) for the first key of the object `j` that is not
/// in `known` and does not start with '_'. `j` must be an object.
template <class Json>
void checkKnownFields(const Json& j, const std::string& path, std::span<const std::string_view> known) {
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    if (!key.empty() && key[0] == '_') continue;
    if (std::find(known.begin(), known.end(), std::string_view(key)) != known.end()) continue;
    throw FieldError(joinPath(path, key), unknownFieldRule(key, known));
  }
}
template <class Json>
void checkKnownFields(const Json& j, const std::string& path, std::initializer_list<std::string_view> known) {
  checkKnownFields(j, path, std::span<const std::string_view>(known.begin(), known.size()));
}

}  // namespace slipstep::common
