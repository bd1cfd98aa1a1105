#pragma once
/// @file hash.hpp
/// The one integer mixer of the hash tables keyed by packed cell keys (voxel grid, OctoMap insertion).
#include <cstdint>

namespace radiomap {

/// MurmurHash3's 64-bit finaliser: every input bit affects every output bit (a bijection; mix64(x) & mask is a
/// well-spread slot for keys that differ only in a few low bits).
inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

}  // namespace radiomap
