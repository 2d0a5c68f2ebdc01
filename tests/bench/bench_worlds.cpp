#include <benchmark/benchmark.h>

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

}  // namespace
