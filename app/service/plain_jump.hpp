#pragma once
/// \file
/// The service's fast path for its commonest line: a JSON-RPC `jump` request in plain JSON
/// (io/plain_json.hpp), read in one pass without a DOM. The general path (nlohmann's parser,
/// the envelope checks, io::readJumpRequest) stays the authority: a line this reader does not
/// take, for any reason, goes there and is answered as before; a line it takes is answered
/// with the bytes the general path would have written (tests/app/service/test_plain_jump.cpp).

#include <string_view>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::app {

/// The deepest a line this reader takes is nested (envelope, params, slip, a bound object): a
/// service whose depth limit is below it must not offer it lines (the general path refuses them).
inline constexpr int kPlainJumpDepth = 4;

struct PlainJump {
  std::string_view id;  ///< the id as it is written in the line: an integer or a plain string
  io::JumpRequest request;
};

/// True when `line` is one JSON object whose members are exactly "jsonrpc": "2.0",
/// "method": "jump", an "id" that is an integer of at most 15 digits or a plain string, and
/// "params" that io::readPlainJumpRequest takes (in any order, each once); `out` then holds
/// the id's text and the valid request.
/// With a `memo`, a `slip` repeated from the previous line is not read again
/// (io::readPlainJumpRequest).
bool readPlainJump(std::string_view line, PlainJump& out, io::PlainSlipMemo* memo = nullptr);

}  // namespace slipstep::app
