#pragma once
/// \file
/// A minimal streaming JSON writer for the service's hot path: a `jump` answer is a dozen
/// small objects of numbers, and building an nlohmann DOM only to dump it costs several
/// times the jump itself (allocation per value, grisu2, tree destruction). Numbers are
/// written with std::to_chars (shortest form that reads back to the same double); a value
/// that is not finite is written as null, as nlohmann does. Keys are trusted ASCII literals
/// of the caller; strings from elsewhere must go through nlohmann's serialiser instead.

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace slipstep::io {

class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(out) {}

  JsonWriter& beginObject() {
    separate();
    out_ += '{';
    push();
    return *this;
  }
  JsonWriter& endObject() {
    out_ += '}';
    --depth_;
    return *this;
  }
  /// A key (an ASCII identifier of the contract; not escaped).
  JsonWriter& key(std::string_view k) {
    separate();
    out_.push_back('"');
    out_.append(k);
    out_.append("\":", 2);
    after_key_ = true;
    return *this;
  }
  JsonWriter& number(double v) {
    separate();
    if (!std::isfinite(v)) {
      out_ += "null";
      return *this;
    }
    std::array<char, 32> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    const std::string_view digits(buf.data(), static_cast<std::size_t>(r.ptr - buf.data()));
    out_ += digits;
    // Keep a double recognisable as one, as nlohmann writes it ("2.0", not "2").
    if (digits.find_first_of(".e") == std::string_view::npos) out_ += ".0";
    return *this;
  }
  /// A string known to need no escaping (an enum name of the contract).
  JsonWriter& plainString(std::string_view s) {
    separate();
    out_ += '"';
    out_ += s;
    out_ += '"';
    return *this;
  }
  /// Already serialised JSON (e.g. an id dumped by nlohmann).
  JsonWriter& raw(std::string_view json) {
    separate();
    out_ += json;
    return *this;
  }
  /// key: number, the common case.
  JsonWriter& field(std::string_view k, double v) { return key(k).number(v); }

 private:
  void push() {
    if (depth_ + 1 >= static_cast<int>(first_.size())) throw std::logic_error("JsonWriter: nested too deep");
    ++depth_;
    first_[static_cast<std::size_t>(depth_)] = true;
  }
  // A comma before every member or element but the first of its container.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (depth_ == 0) return;
    bool& first = first_[static_cast<std::size_t>(depth_)];
    if (!first) out_ += ',';
    first = false;
  }

  std::string& out_;
  int depth_ = 0;
  bool after_key_ = false;
  std::array<bool, 16> first_{};  // the contract's objects nest 3 deep; 16 is ample
};

}  // namespace slipstep::io
