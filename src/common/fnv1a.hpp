#pragma once
// The 64-bit FNV-1a checksum of the files pfwheel writes to come back to
// (checkpoints, the HDF5 journal): cheap, and enough to tell a torn or
// damaged file from a whole one (not a defence against forgery).
#include <cstdint>
#include <string_view>

namespace pfw {

inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace pfw
