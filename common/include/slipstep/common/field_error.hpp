#pragma once
/// \file
/// The one bad-input error: the path of the offending field in its document (`slip.k_over_m`,
/// `profile[3][1]`, or a file name) and the rule it breaks. Every reader and validator (terrain,
/// model, requests, plans, gait libraries) throws a FieldError and nothing more specific: a
/// caller that embeds one document in another re-anchors the path where it calls the reader.

#include <stdexcept>
#include <string>

namespace slipstep::common {

class FieldError : public std::runtime_error {
 public:
  FieldError(const std::string& path, const std::string& rule)
      : std::runtime_error(path + ": " + rule), path_(path), rule_(rule) {}
  /// The field's path ("(document)" for the whole document).
  [[nodiscard]] const std::string& path() const { return path_; }
  /// The rule broken, as a sentence fragment ("must be > 0").
  [[nodiscard]] const std::string& rule() const { return rule_; }

 private:
  std::string path_, rule_;
};

}  // namespace slipstep::common
