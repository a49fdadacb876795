#pragma once
// FNV-1a, 64 bit: a fast, non-cryptographic fingerprint of bytes. The model file format stores it
// as a checksum (learn/model.hpp), and sweep configs record it for the weights a run used.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace clearbag {

inline constexpr std::uint64_t kFnv1aOffsetBasis = 1469598103934665603ull;

/// Continues the hash `h` over `bytes` (start from kFnv1aOffsetBasis; chain calls for pieces).
inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = kFnv1aOffsetBasis) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace clearbag
