#pragma once
// Small terrain files with known heights, written by the tests themselves.
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace capbench::testing {

// A greyscale PNG encoded here without libpng (stored deflate blocks), so the reader is
// checked against an independent writer. bit_depth 8 or 16; rows from the top.
inline void write_grey_png(const std::string& path, int w, int h, int bit_depth, const std::vector<std::uint16_t>& v) {
  auto crc32 = [](const std::string& s) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : s) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  auto be32 = [](std::uint32_t x) {
    std::string s(4, '\0');
    for (int k = 0; k < 4; ++k) s[k] = static_cast<char>((x >> (24 - 8 * k)) & 0xFF);
    return s;
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
  };
  std::string raw;
  for (int r = 0; r < h; ++r) {
    raw += '\0';  // filter: none
    for (int c = 0; c < w; ++c) {
      const std::uint16_t s = v[static_cast<std::size_t>(r) * w + c];
      if (bit_depth == 16) raw += static_cast<char>(s >> 8);
      raw += static_cast<char>(s & 0xFF);
    }
  }
  std::string z = "\x78\x01";
  std::uint32_t a = 1, b = 0;
  for (unsigned char ch : raw) a = (a + ch) % 65521, b = (b + a) % 65521;
  for (std::size_t off = 0; off < raw.size() || off == 0; off += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - off);
    const bool last = off + n >= raw.size();
    z += static_cast<char>(last ? 1 : 0);
    z += static_cast<char>(n & 0xFF);
    z += static_cast<char>(n >> 8);
    z += static_cast<char>(~n & 0xFF);
    z += static_cast<char>((~n >> 8) & 0xFF);
    z += raw.substr(off, n);
    if (last) break;
  }
  z += be32((b << 16) | a);
  std::string ihdr = be32(static_cast<std::uint32_t>(w)) + be32(static_cast<std::uint32_t>(h));
  ihdr += static_cast<char>(bit_depth);
  ihdr += std::string("\0\0\0\0", 4);  // grey, deflate, adaptive filtering, no interlace
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) + chunk("IEND", "");
  std::ofstream(path, std::ios::binary) << png;
}

// A binary PCD with fields "intensity z x y" of mixed types; z at float64 to exercise it.
inline void write_binary_pcd(const std::string& path, const std::vector<std::array<double, 3>>& pts) {
  std::ofstream f(path, std::ios::binary);
  f << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS intensity z x y\nSIZE 2 8 4 4\n"
       "TYPE U F F F\nCOUNT 1 1 1 1\nWIDTH "
    << pts.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << pts.size() << "\nDATA binary\n";
  for (const auto& p : pts) {
    const std::uint16_t in = 7;
    const double z = p[2];
    const float x = static_cast<float>(p[0]), y = static_cast<float>(p[1]);
    f.write(reinterpret_cast<const char*>(&in), 2);
    f.write(reinterpret_cast<const char*>(&z), 8);
    f.write(reinterpret_cast<const char*>(&x), 4);
    f.write(reinterpret_cast<const char*>(&y), 4);
  }
}

}  // namespace capbench::testing
