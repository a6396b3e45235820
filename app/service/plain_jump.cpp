#include "service/plain_jump.hpp"

namespace slipstep::app {

bool readPlainJump(std::string_view line, PlainJump& out, io::PlainSlipMemo* memo) {
  io::PlainJsonScanner in(line);
  if (!in.beginObject()) return false;
  // An integer id of more digits could be read by the general parser as a double or an
  // unsigned and written back differently; such ids take the general path.
  constexpr int kMaxIdDigits = 15;
  bool has_version = false, has_method = false, has_id = false, has_params = false;
  bool first = true;
  std::string_view key;
  while (in.nextMember(first, key)) {
    std::string_view text;
    if (key == "jsonrpc" && !has_version) {
      has_version = true;
      if (!in.plainString(text) || text != "2.0") return false;
    } else if (key == "method" && !has_method) {
      has_method = true;
      if (!in.plainString(text) || text != "jump") return false;
    } else if (key == "id" && !has_id) {
      has_id = true;
      if (in.peek('"') ? !in.plainStringText(out.id) : !in.integerText(out.id, kMaxIdDigits)) return false;
    } else if (key == "params" && !has_params) {
      has_params = true;
      if (!io::readPlainJumpRequest(in, out.request, memo)) return false;
    } else {
      return false;  // another member, or one given twice: the general path's to answer
    }
  }
  return in.ok() && in.atEnd() && has_version && has_method && has_id && has_params;
}

}  // namespace slipstep::app
