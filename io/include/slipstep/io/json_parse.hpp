#pragma once
/// \file
/// Parsing a JSON document from a file so that a key given twice in one object is an error:
/// nlohmann keeps the last one silently, so a request with "k_over_m" twice would be read as
/// whichever came last. Generic over the JSON type (nlohmann::basic_json), so this header
/// needs no JSON library; the service's own parser refuses duplicates the same way.

#include <istream>
#include <string>
#include <unordered_set>
#include <vector>

#include <slipstep/common/field_error.hpp>
#include <slipstep/io/file_access.hpp>

namespace slipstep::io {

/// nlohmann's text of a parse error without the input it quotes (its "; last read: '...'", or
/// the number of "number overflow parsing '...'"): the position (line, column) stays, the
/// file's text never reaches an answer.
inline std::string parseErrorText(const std::exception& e) {
  std::string w = e.what();
  const auto cut = w.find("; last read:");
  if (cut != std::string::npos) w.erase(cut);
  const auto quote = w.find('\'');
  if (quote != std::string::npos) w.erase(quote);
  while (!w.empty() && w.back() == ' ') w.pop_back();
  return w;
}

/// Confined (io/file_access.hpp): a file is read further only when it is a slipstep document
/// (an object whose "format" starts "slipstep."), so an error never describes anything else.
template <class Json>
void requireSlipstepDocument(const Json& j, const std::string& what) {
  if (quotingFileContent()) return;
  // The documents a request may name a file of: any other "format" is no slipstep input.
  static constexpr const char* kReadable[] = {
      "slipstep.terrain/1",  "slipstep.model/1",         "slipstep.gaits/1",           "slipstep.envelope/1",
      "slipstep.campaign/1", "slipstep.envelope_sweep/1", "slipstep.plan/1",            "slipstep.walk_request/1",
      "slipstep.sweep/1",    "slipstep.experiment_request/1"};
  bool ours = false;
  if (j.is_object() && j.contains("format") && j["format"].is_string()) {
    const std::string f = j["format"].template get<std::string>();
    for (const char* k : kReadable) ours = ours || f == k;
  }
  if (!ours)
    throw common::FieldError(what, "is not a slipstep input document (an object whose \"format\" is one of the "
                                   "slipstep.*/1 inputs); its content is not quoted");
}

/// Parses `in` as one JSON document (nlohmann's parse with a callback). Throws
/// common::FieldError(`what`, rule) when the text is not JSON or when an object has a key
/// twice (and, confined, when it is not a slipstep document); `what` names the file.
template <class Json>
Json parseJsonNoDuplicateKeys(std::istream& in, const std::string& what) {
  using Event = typename Json::parse_event_t;
  std::vector<std::unordered_set<std::string>> open;  // the keys of each object being read
  std::string duplicate, path;
  auto callback = [&](int, Event event, Json& parsed) -> bool {
    if (event == Event::object_start) {
      open.emplace_back();
    } else if (event == Event::object_end) {
      if (!open.empty()) open.pop_back();
    } else if (event == Event::key && !open.empty() && duplicate.empty()) {
      const std::string key = parsed.template get<std::string>();
      if (!open.back().insert(key).second) duplicate = key;
    }
    return true;
  };
  Json j;
  try {
    j = Json::parse(in, callback);
  } catch (const typename Json::exception& e) {
    throw common::FieldError(what, "is not valid JSON: " + parseErrorText(e));
  }
  if (!duplicate.empty())
    throw common::FieldError(what, quotingFileContent()
                                       ? "has the key \"" + duplicate + "\" twice in one object (which one was meant?)"
                                       : "has a key twice in one object");
  requireSlipstepDocument(j, what);
  return j;
}

}  // namespace slipstep::io
