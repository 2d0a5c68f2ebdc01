// Gazebo SDF world importer (our XML reader, poses, includes, trunk radii).
#include "capbench/worlds/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("sdf", {});
  const std::string path = scratch.write("scene.world", data, size);
  return capbench::fuzz::expect_input_error([&] {
    for (const capbench::Tree& t : capbench::import_sdf_obstacles(path, 0.2))
      if (!(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.radius) && t.radius > 0))
        capbench::fuzz::invariant_failed("a tree with a position or radius that is not finite");
  });
}
