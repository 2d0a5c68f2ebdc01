#pragma once
// The one digest behind every recorded hash (robot files, URDFs, plugins, experiments,
// terrains): 64-bit FNV-1a, the same on every platform, written as 16 hex digits.
#include <cstdint>
#include <string>
#include <string_view>

namespace capbench {

std::uint64_t fnv1a64(std::string_view bytes);

// 16 lower-case hex digits, zero-padded.
std::string hex16(std::uint64_t v);

// hex16(fnv1a64(bytes)): the form summaries record (file_hash, urdf_hash, plugin hash).
inline std::string content_digest(std::string_view bytes) { return hex16(fnv1a64(bytes)); }

}  // namespace capbench
