// PCD v0.7 point cloud importer (ascii and binary) with its ground filter.
#include "capbench/worlds/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("pcd", {});
  const std::string path = scratch.write("cloud.pcd", data, size);
  capbench::ImportOptions o;
  o.format = capbench::TerrainFormat::kPcd;
  // Coarse cells keep one execution short on the large forest cloud.
  o.resolution = 0.5;
  return capbench::fuzz::expect_input_error(
      [&] { capbench::fuzz::check_heightfield(capbench::import_terrain(path, o)); });
}
