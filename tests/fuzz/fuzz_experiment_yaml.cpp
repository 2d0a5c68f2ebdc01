// Experiment file loader (load_experiment): worlds, tasks, sources, planners, overrides.
#include "capbench/experiments/experiment.hpp"
#include "fuzz_common.hpp"

extern "C" int CAPBENCH_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  // experiments/*.yaml name worlds/... (experiments/worlds) and ../worlds/... (worlds/).
  static const capbench::fuzz::Scratch scratch(
      "experiment", {{"exp/worlds", "experiments/worlds"}, {"worlds", "worlds"}});
  const std::string path = scratch.write("exp/experiment.yaml", data, size);
  return capbench::fuzz::expect_input_error([&] {
    const capbench::Experiment e = capbench::load_experiment(path);
    if (e.worlds.empty() || e.planners.empty() || e.globals.empty() || e.repetitions < 1)
      capbench::fuzz::invariant_failed("a loaded experiment has nothing to run");
    (void)e.hash();
  });
}
