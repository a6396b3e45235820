#pragma once
/// \file
/// A strict scanner over *plain* JSON, for the service's fast `jump` path.
///
/// Why it exists: a jump request is a line of about 400 bytes and 20 numbers, and the closed
/// form answers it in about 0.5 us; nlohmann's lexer alone takes 2.5 us on that line, building
/// its DOM 1.3 us more and reading the request out of the DOM 2.5 us more
/// (slipstep_bench_service). The service must add no more than 5 us per jump, so the common
/// line is read here, in one pass, with std::from_chars for the numbers.
///
/// Plain JSON is the subset a client writes for a jump: objects, numbers, null, and strings
/// of printable ASCII without escapes. Anything else (an escape, a byte outside 0x20..0x7E in
/// a string, an array, true or false, a lone value where an object is expected) makes the
/// scanner give up: ok() turns false and stays false. A caller then hands the whole text to
/// the general parser, which gives the answer (an error naming the field, or the same result).
/// The scanner never accepts what JSON refuses, so a fast path built on it only answers sooner,
/// never differently; tests/app/service/test_plain_jump.cpp checks this line by line against
/// the general path.

#include <span>
#include <string_view>

namespace slipstep::io {

class PlainJsonScanner {
 public:
  explicit PlainJsonScanner(std::string_view text) : text_(text) {}

  /// False once anything outside plain JSON (or outside what the caller expected) was met.
  [[nodiscard]] bool ok() const { return ok_; }
  /// Gives up: the caller met something it does not handle. Returns false.
  bool fail() {
    ok_ = false;
    return false;
  }

  /// Consumes `{`.
  bool beginObject();
  /// The next member of an open object: its key (the colon consumed), or false at the `}`
  /// that closes it (consumed) or on failure (then ok() is false). `first` is the caller's
  /// flag for this object, true before its first member.
  bool nextMember(bool& first, std::string_view& key);
  /// Reads the object the scanner stands at, member by member: a key of `fields` not seen
  /// before marks its bit in `seen` and calls `value(index)`, which reads the value (returns
  /// false to give up); a key starting with '_' is a comment (common::checkKnownFields skips
  /// those) and is taken when its value is a plain string and the key new in the object; any
  /// other key, or one given twice, gives up. True when the whole object was read.
  template <class Value>
  bool members(std::span<const std::string_view> fields, unsigned& seen, Value value);

  /// A number token of the JSON grammar, finite as a double (correctly rounded, as strtod).
  bool number(double& v);
  /// An integer token (-?(0|[1-9][0-9]*), at most `max_digits` digits, not "-0"): its text.
  bool integerText(std::string_view& text, int max_digits);
  /// A plain string (no escapes, printable ASCII): its content without the quotes.
  bool plainString(std::string_view& s);
  /// The text of a plain string with its quotes (to copy verbatim as JSON).
  bool plainStringText(std::string_view& quoted);
  /// Consumes `null` when it comes next; false (and ok() unchanged) otherwise.
  bool null();
  /// True when the next byte (after whitespace) is `c`; consumes nothing.
  bool peek(char c);
  /// Only whitespace is left.
  bool atEnd();
  /// Where the scanner stands (after any whitespace it has skipped), as an offset.
  [[nodiscard]] std::size_t position() const { return pos_; }
  /// The text scanned so far from `from`.
  [[nodiscard]] std::string_view since(std::size_t from) const { return text_.substr(from, pos_ - from); }
  /// When `text` comes next (after whitespace), consumes it and returns true.
  bool skipIfNext(std::string_view text);

 private:
  void skipSpace();

  std::string_view text_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

template <class Value>
bool PlainJsonScanner::members(std::span<const std::string_view> fields, unsigned& seen, Value value) {
  if (!beginObject()) return false;
  std::string_view comments[8];
  std::size_t n_comments = 0;
  bool first = true;
  std::string_view key;
  while (nextMember(first, key)) {
    if (!key.empty() && key[0] == '_') {
      for (std::size_t i = 0; i < n_comments; ++i)
        if (comments[i] == key) return fail();
      if (n_comments == std::size(comments)) return fail();
      comments[n_comments++] = key;
      std::string_view text;
      if (!plainString(text)) return false;
      continue;
    }
    std::size_t i = 0;
    while (i < fields.size() && fields[i] != key) ++i;
    if (i == fields.size() || (seen & (1u << i)) != 0) return fail();
    seen |= 1u << i;
    if (!value(static_cast<int>(i))) return fail();
  }
  return ok_;
}

}  // namespace slipstep::io
