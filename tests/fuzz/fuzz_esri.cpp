// ESRI ASCII grid importer.
#include "capbench/worlds/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const capbench::fuzz::Scratch scratch("esri", {});
  const std::string path = scratch.write("grid.asc", data, size);
  capbench::ImportOptions o;
  o.format = capbench::TerrainFormat::kEsriAscii;
  return capbench::fuzz::expect_input_error(
      [&] { capbench::fuzz::check_heightfield(capbench::import_terrain(path, o)); });
}
