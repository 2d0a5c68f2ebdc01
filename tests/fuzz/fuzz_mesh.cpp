// Mesh importer path: assimp (COLLADA, OBJ, STL, PLY), our axis handling and the
// downward ray casting. The extension, which picks assimp's reader, comes from the
// content as a user's file would have it, so that real files seed the corpus as they are.
#include <cstring>
#include <string_view>

#include "capbench/worlds/importers.hpp"
#include "fuzz_common.hpp"

namespace {

const char* extension_for(std::string_view s) {
  const std::string_view head = s.substr(0, 512);
  if (head.find("<COLLADA") != std::string_view::npos || head.find("<?xml") != std::string_view::npos) return ".dae";
  if (head.rfind("ply", 0) == 0) return ".ply";
  if (head.rfind("solid", 0) == 0) return ".stl";
  // Binary STL: 80-byte header, a triangle count, 50 bytes per triangle.
  if (s.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, s.data() + 80, 4);
    if (84 + static_cast<std::uint64_t>(n) * 50 == s.size()) return ".stl";
  }
  return ".obj";
}

}  // namespace

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("mesh", {});
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string path = scratch.write(std::string("terrain") + extension_for(text), data, size);
  capbench::ImportOptions o;
  o.format = capbench::TerrainFormat::kMesh;
  o.resolution = 0.5;  // coarse: the forest terrain stays a few thousand rays
  return capbench::fuzz::expect_input_error(
      [&] { capbench::fuzz::check_heightfield(capbench::import_terrain(path, o)); });
}
