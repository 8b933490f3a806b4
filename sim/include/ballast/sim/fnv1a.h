// The 64-bit FNV-1a hash: checkpoints' checksums, scene and campaign fingerprints. Not
// cryptographic; it tells a damaged or different input from the expected one.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace ballast::sim {

inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// As 16 hexadecimal digits.
inline std::string fnv1a_hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(bytes)));
  return buf;
}

}  // namespace ballast::sim
