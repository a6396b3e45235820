#pragma once
/// \file
/// Private to io/: the FNV-1a digest campaigns and envelopes use to say what they were made
/// from (the document and every file it reads), and a whole-file read for it.

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace slipstep::io::detail {

inline constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;

/// Folds \p bytes into the 64-bit FNV-1a hash \p h.
inline void fnv1a(std::uint64_t& h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
}

/// The bytes of \p file ("" when it cannot be read: the digest then differs from any real one).
inline std::string fileBytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace slipstep::io::detail
