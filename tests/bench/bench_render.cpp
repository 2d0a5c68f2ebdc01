// Snapshot speed on whatever EGL offers (llvmpipe on CI): a 1280 x 720 view of
// hilliness with the robot, a trajectory with arrows and 20 pies. Target: < 300 ms.
// PNG encoding is measured on its own.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "capbench/render/geometry.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/world.hpp"

namespace {

using namespace capbench::render;

const capbench::World& hilliness() {
  static const capbench::World w = capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml");
  return w;
}

// The default task's straight line, bent into a gentle S: 100 poses, an arrow every
// ninth, 20 pies of 24 sectors with alternating flags (the sector pattern does not
// change the cost).
Scene hilliness_scene() {
  const capbench::World& w = hilliness();
  const capbench::Heightfield& h = w.ground;
  Scene s;
  s.terrain = &h;
  s.trees = w.trees;
  s.hazard_slope_deg = 35.4;
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / (n - 1);
    const double x = 4.0 + 20.0 * u, y = 20.0 + 3.0 * std::sin(2.0 * M_PI * u);
    const double yaw = std::atan2(6.0 * M_PI * std::cos(2.0 * M_PI * u), 20.0);
    s.planned.push_back({{x, y, h.height(x, y)}, yaw, k % 9 == 0});
    if (k <= n / 2) s.executed_path.emplace_back(x, y - 0.3, h.height(x, y - 0.3));
  }
  for (int p = 0; p < 20; ++p) {
    const PathPose& q = s.planned[static_cast<std::size_t>(p * (n - 1) / 19)];
    Pie pie;
    pie.centre = q.position;
    pie.normal = h.normal(q.position.x(), q.position.y());
    pie.radius = 0.6;
    for (int k = 0; k < 24; ++k) pie.sector_traversable.push_back(k % 3 != 0);
    s.pies.push_back(pie);
  }
  RobotBody r;
  r.position = s.planned[10].position;
  r.rotation = Eigen::AngleAxisd(s.planned[10].yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.robot = r;
  const capbench::GridGeometry& g = h.geometry();
  s.camera = orbit_camera({g.origin_x + 0.5 * g.size_x(), g.origin_y + 0.5 * g.size_y(), 0.5 * (h.z_min() + h.z_max())},
                          0.5 * g.size_x());
  return s;
}

void render_bench(benchmark::State& state, int samples, bool cold_terrain) {
  RenderConfig cfg;
  cfg.samples = samples;
  Renderer r(cfg);
  const Scene s = hilliness_scene();
  benchmark::DoNotOptimize(r.render(s));  // warm: terrain mesh built and uploaded
  for (auto _ : state) {
    if (cold_terrain) r.clear_cache();
    benchmark::DoNotOptimize(r.render(s));
  }
  state.counters["triangles"] = static_cast<double>(r.last_triangle_count());
  state.SetLabel(r.info().renderer);
}

// A snapshot during an episode: the terrain mesh is cached from the previous one.
void BM_RenderHilliness1280x720(benchmark::State& state) { render_bench(state, 4, false); }
BENCHMARK(BM_RenderHilliness1280x720)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

// A first snapshot: the terrain is decimated, coloured and uploaded too.
void BM_RenderHilliness1280x720ColdTerrain(benchmark::State& state) { render_bench(state, 4, true); }
BENCHMARK(BM_RenderHilliness1280x720ColdTerrain)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

void BM_RenderHilliness1280x720NoMsaa(benchmark::State& state) { render_bench(state, 1, false); }
BENCHMARK(BM_RenderHilliness1280x720NoMsaa)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

void BM_EncodePng1280x720(benchmark::State& state) {
  Renderer r;
  const Image img = r.render(hilliness_scene());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("capbench-bench-render-" + std::to_string(::getpid()) + ".png"))
                               .string();
  for (auto _ : state) write_png(path, img);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::remove(path.c_str());
}
BENCHMARK(BM_EncodePng1280x720)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

}  // namespace
