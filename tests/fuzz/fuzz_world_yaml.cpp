// World YAML loader (load_world): terrain generators and files, trees, tasks, robot.
#include "capbench/worlds/world.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  // The seeds name robots/scout2.yaml and terrain files beside them.
  static const capbench::fuzz::Scratch scratch(
      "world", {{"robots", "worlds/robots"}, {"small.asc", "tests/data/small.asc"}});
  const std::string path = scratch.write("world.yaml", data, size);
  return capbench::fuzz::expect_input_error([&] {
    const capbench::World w = capbench::load_world(path);
    capbench::fuzz::check_heightfield(w.ground);
    // Tasks are optional (imported worlds have none), so an empty list is no finding.
    for (const auto& t : w.tasks)
      if (!w.ground.geometry().contains(t.start.x, t.start.y))
        capbench::fuzz::invariant_failed("a task starts outside the map");
  });
}
