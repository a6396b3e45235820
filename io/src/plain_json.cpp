#include <slipstep/io/plain_json.hpp>

#include <charconv>
#include <cmath>
#include <system_error>

namespace slipstep::io {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

// JSON's whitespace: space, tab, line feed, carriage return.
void PlainJsonScanner::skipSpace() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return;
    ++pos_;
  }
}

bool PlainJsonScanner::peek(char c) {
  skipSpace();
  return ok_ && pos_ < text_.size() && text_[pos_] == c;
}

bool PlainJsonScanner::beginObject() {
  if (!peek('{')) return fail();
  ++pos_;
  return true;
}

bool PlainJsonScanner::nextMember(bool& first, std::string_view& key) {
  if (!ok_) return false;
  if (peek('}')) {
    ++pos_;
    return false;
  }
  if (!first) {
    if (!peek(',')) return fail();
    ++pos_;
  }
  first = false;
  if (!plainString(key)) return false;
  if (!peek(':')) return fail();
  ++pos_;
  return true;
}

bool PlainJsonScanner::number(double& v) {
  skipSpace();
  if (!ok_) return false;
  // The grammar first: from_chars alone would also take "inf", "nan", "1." or "01".
  const std::size_t begin = pos_;
  std::size_t i = pos_;
  const std::size_t n = text_.size();
  if (i < n && text_[i] == '-') ++i;
  if (i < n && text_[i] == '0') {
    ++i;
  } else if (i < n && isDigit(text_[i])) {
    while (i < n && isDigit(text_[i])) ++i;
  } else {
    return fail();
  }
  if (i < n && text_[i] == '.') {
    ++i;
    if (!(i < n && isDigit(text_[i]))) return fail();
    while (i < n && isDigit(text_[i])) ++i;
  }
  if (i < n && (text_[i] == 'e' || text_[i] == 'E')) {
    ++i;
    if (i < n && (text_[i] == '+' || text_[i] == '-')) ++i;
    if (!(i < n && isDigit(text_[i]))) return fail();
    while (i < n && isDigit(text_[i])) ++i;
  }
  const char* first = text_.data() + begin;
  const char* last = text_.data() + i;
  // The general parser reads an integer as an integer and converts it: "-0" is +0.0 there.
  if (last - first == 2 && first[0] == '-' && first[1] == '0') {
    v = 0.0;
    pos_ = i;
    return true;
  }
  const auto r = std::from_chars(first, last, v);
  // Out of range (1e400, or 1e-400 which strtod would flush to a denormal or zero): left to
  // the general parser, which says what it makes of it.
  if (r.ec != std::errc{} || r.ptr != last || !std::isfinite(v)) return fail();
  pos_ = i;
  return true;
}

bool PlainJsonScanner::integerText(std::string_view& text, int max_digits) {
  skipSpace();
  if (!ok_) return false;
  std::size_t i = pos_;
  const std::size_t n = text_.size();
  const bool negative = i < n && text_[i] == '-';
  if (negative) ++i;
  const std::size_t digits_begin = i;
  while (i < n && isDigit(text_[i])) ++i;
  const std::size_t digits = i - digits_begin;
  if (digits == 0 || static_cast<int>(digits) > max_digits) return fail();
  if (text_[digits_begin] == '0' && (digits > 1 || negative)) return fail();
  // An integer is followed by a separator, not by a fraction or an exponent.
  if (i < n && (text_[i] == '.' || text_[i] == 'e' || text_[i] == 'E')) return fail();
  text = text_.substr(pos_, i - pos_);
  pos_ = i;
  return true;
}

bool PlainJsonScanner::plainStringText(std::string_view& quoted) {
  if (!peek('"')) return fail();
  std::size_t i = pos_ + 1;
  for (; i < text_.size(); ++i) {
    const auto c = static_cast<unsigned char>(text_[i]);
    if (c == '"') break;
    if (c == '\\' || c < 0x20 || c > 0x7E) return fail();
  }
  if (i == text_.size()) return fail();
  quoted = text_.substr(pos_, i + 1 - pos_);
  pos_ = i + 1;
  return true;
}

bool PlainJsonScanner::plainString(std::string_view& s) {
  std::string_view quoted;
  if (!plainStringText(quoted)) return false;
  s = quoted.substr(1, quoted.size() - 2);
  return true;
}

bool PlainJsonScanner::null() {
  if (!peek('n')) return false;
  if (text_.substr(pos_, 4) != "null") return fail();
  pos_ += 4;
  return true;
}

bool PlainJsonScanner::skipIfNext(std::string_view text) {
  skipSpace();
  if (!ok_ || text.empty() || text_.substr(pos_, text.size()) != text) return false;
  pos_ += text.size();
  return true;
}

bool PlainJsonScanner::atEnd() {
  skipSpace();
  return ok_ && pos_ == text_.size();
}

}  // namespace slipstep::io
