// Simulation speed: the Scout driving on the hilliness world at 1 kHz physics with
// sensing on (state at 50 Hz, local 8 x 8 m map at 10 Hz), as an episode runs it.
#include <benchmark/benchmark.h>

#include <cmath>

#include "capbench/sim/simulation.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace {

const capbench::World& hilliness() {
  static const capbench::World w = capbench::load_world(std::string(CAPBENCH_SOURCE_DIR) + "/worlds/hilliness.yaml");
  return w;
}

// One iteration drives 10 s of simulated time along a gentle S curve from the
// default start; the counter real_time_factor is simulated seconds per wall second.
void BM_SimRealTimeFactor(benchmark::State& state) {
  const capbench::World& world = hilliness();
  const capbench::RobotSpec robot = capbench::load_robot(world.robot_file);
  capbench::SimConfig cfg;  // 1 kHz
  const double sim_seconds = 10.0;
  double simulated = 0.0, map_cells = 0.0;
  for (auto _ : state) {
    state.PauseTiming();  // construction is timed by BM_SimBuildWorld
    capbench::Simulation sim(world, robot, cfg, world.tasks.front().start);
    state.ResumeTiming();
    const auto steps = static_cast<long>(std::llround(sim_seconds * cfg.physics_hz));
    const long state_every = static_cast<long>(cfg.physics_hz / 50.0), map_every = static_cast<long>(cfg.physics_hz / 10.0);
    for (long k = 0; k < steps && !sim.event(); ++k) {
      if (k % state_every == 0) {
        const capbench::SimState s = sim.sensed_state();
        sim.set_command(0.8, 0.3 * std::sin(0.5 * s.t));
      }
      if (k % map_every == 0) {
        const capbench::Heightfield m = sim.local_map();
        map_cells += static_cast<double>(m.data().size());
        benchmark::DoNotOptimize(m.data().data());
      }
      sim.step();
    }
    simulated += sim.time();
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["sim_s_per_iter"] = simulated / static_cast<double>(state.iterations());
  state.counters["map_cells_per_iter"] = map_cells / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SimRealTimeFactor)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same drive without sensing: what the physics alone costs.
void BM_SimPhysicsOnly(benchmark::State& state) {
  const capbench::World& world = hilliness();
  const capbench::RobotSpec robot = capbench::load_robot(world.robot_file);
  capbench::SimConfig cfg;
  double simulated = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    capbench::Simulation sim(world, robot, cfg, world.tasks.front().start);
    state.ResumeTiming();
    sim.set_command(0.8, 0.0);
    sim.run_until(10.0);
    simulated += sim.time();
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Building the Bullet world (terrain shape, internal-edge info, trees, robot): once per episode.
void BM_SimBuildWorld(benchmark::State& state) {
  const capbench::World& world = hilliness();
  const capbench::RobotSpec robot = capbench::load_robot(world.robot_file);
  for (auto _ : state) {
    capbench::Simulation sim(world, robot, capbench::SimConfig{}, world.tasks.front().start);
    benchmark::DoNotOptimize(sim.time());
  }
}
BENCHMARK(BM_SimBuildWorld)->Unit(benchmark::kMillisecond);

}  // namespace
