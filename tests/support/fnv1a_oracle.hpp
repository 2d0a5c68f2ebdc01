#pragma once
// The tests' own FNV-1a 64 (16 hex digits), written out independently of
// capbench/worlds/content_hash.hpp so that a recorded hash is checked against the
// algorithm, not against the code that recorded it.
#include <cstdint>
#include <cstdio>
#include <string>

namespace capbench::testing {

inline std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace capbench::testing
