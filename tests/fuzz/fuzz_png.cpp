// PNG heightmap importer (libpng through read_png, then the Gazebo convention).
#include "capbench/worlds/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("png", {});
  const std::string path = scratch.write("terrain.png", data, size);
  capbench::ImportOptions o;
  o.format = capbench::TerrainFormat::kPng;
  o.size = std::array<double, 2>{20.0, 20.0};
  o.z_range = std::array<double, 2>{0.0, 2.0};
  return capbench::fuzz::expect_input_error(
      [&] { capbench::fuzz::check_heightfield(capbench::import_terrain(path, o)); });
}
