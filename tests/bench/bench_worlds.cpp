#include <benchmark/benchmark.h>

#include <filesystem>

#include "capbench/worlds/importers.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace {

const capbench::World& hilliness() {
  static const capbench::World w = capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml");
  return w;
}

void BM_LoadHilliness(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml"));
}
BENCHMARK(BM_LoadHilliness)->Unit(benchmark::kMillisecond);

void BM_TerrainMapLocal8m(benchmark::State& state) {
  const auto local = hilliness().mapped_heights().crop(12, 20, 8, 8);
  for (auto _ : state) benchmark::DoNotOptimize(capbench::TerrainMap(local));
}
BENCHMARK(BM_TerrainMapLocal8m)->Unit(benchmark::kMicrosecond);

void BM_HeightNormalQuery(benchmark::State& state) {
  const auto& g = hilliness().ground;
  double x = 1.0;
  for (auto _ : state) {
    x += 0.013;
    if (x > 39) x = 1.0;
    benchmark::DoNotOptimize(g.height(x, 0.7 * x));
    benchmark::DoNotOptimize(g.normal(x, 0.7 * x));
  }
}
BENCHMARK(BM_HeightNormalQuery);

// Imports of the real forest scene at 0.1 m (skipped where ../shared/data is absent).
const std::string kForest = CAPBENCH_SOURCE_DIR "/../shared/data/uneven-planner-forest/";

void import_forest(benchmark::State& state, const std::string& file) {
  if (!std::filesystem::exists(kForest + file)) {
    state.SkipWithError(("shared data not found: " + kForest + file).c_str());
    return;
  }
  capbench::ImportOptions o;
  o.resolution = 0.1;
  capbench::ImportReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(capbench::import_terrain(kForest + file, o, &rep));
  state.counters["holes_filled"] = static_cast<double>(rep.holes_filled);
  state.counters["source_points"] = static_cast<double>(rep.source_points);
}

void BM_ImportForestMesh(benchmark::State& state) { import_forest(state, "forest_terrain.dae"); }
BENCHMARK(BM_ImportForestMesh)->Unit(benchmark::kMillisecond);

void BM_ImportForestPcd(benchmark::State& state) { import_forest(state, "forest.pcd"); }
BENCHMARK(BM_ImportForestPcd)->Unit(benchmark::kMillisecond);

void BM_ImportForestSdf(benchmark::State& state) {
  if (!std::filesystem::exists(kForest + "map_forest.world")) {
    state.SkipWithError("shared data not found");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(capbench::import_sdf_obstacles(kForest + "map_forest.world"));
}
BENCHMARK(BM_ImportForestSdf)->Unit(benchmark::kMillisecond);

}  // namespace
