// Snapshot speed on whatever EGL offers (llvmpipe on CI): a 1280 x 720 view of
// hilliness with the robot, a trajectory with arrows and 20 pies. Target: < 300 ms.
// PNG encoding is measured on its own.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "capbench/experiments/snapshots.hpp"
#include "capbench/render/geometry.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/robot.hpp"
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

// The path of `capbench render --episode` and of episode snapshots: an episode
// folder on hilliness (the S above as the executed path at 50 Hz and as the
// tracked plan), read back, the scene built with 20 pies from CAP's
// traversable-orientation function, rendered at 1280 x 720.
class HillinessEpisodeFolder {
 public:
  HillinessEpisodeFolder()
      : dir_(std::filesystem::temp_directory_path() / ("capbench-bench-episode-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
    const capbench::Heightfield& h = hilliness().ground;
    std::ofstream(dir_ / "summary.json") << R"({"status": "timeout", "world": "hilliness", "planner": "cap",
                                              "metrics": {"episode_time_s": 20.0, "time_to_goal_s": null}})";
    std::ostringstream ts, tr;
    ts << "t,x,y,z,roll,pitch,yaw,v,omega,cmd_v,cmd_omega,stability_margin,H\n";
    tr << "replan,t_plan,status,k,t,x,y,yaw\n";
    for (int k = 0; k <= 1000; ++k) {
      const double u = k / 1000.0, x = 4.0 + 20.0 * u, y = 20.0 + 3.0 * std::sin(2.0 * M_PI * u);
      const double yaw = std::atan2(6.0 * M_PI * std::cos(2.0 * M_PI * u), 20.0);
      ts << 0.02 * k << "," << x << "," << y << "," << h.height(x, y) + 0.35 << ",0.05,-0.1," << yaw
         << ",1,0,1,0,0.3,1\n";
      if (k % 10 == 0) tr << "0,0,ok," << k / 10 << "," << 0.2 * k / 10 << "," << x << "," << y << "," << yaw << "\n";
    }
    std::ofstream(dir_ / "timeseries.csv") << ts.str();
    std::ofstream(dir_ / "trajectories.csv") << tr.str();
  }
  ~HillinessEpisodeFolder() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string path() const { return dir_.string(); }

 private:
  std::filesystem::path dir_;
};

capbench::render::Scene episode_scene(const std::string& dir, const capbench::RobotSpec& spec) {
  const capbench::EpisodeLog log = capbench::read_episode_log(dir);
  const capbench::SceneInputs in = capbench::episode_scene_inputs(log, 6.0, 12);
  capbench::SceneOptions so;
  so.pies = 20;
  return capbench::build_scene(hilliness(), spec, in, so, 1280.0 / 720.0);
}

// Reading the folder and building the scene (20 pies of 24 sectors): CPU only.
void BM_EpisodeSnapshotScene(benchmark::State& state) {
  const HillinessEpisodeFolder folder;
  const capbench::RobotSpec spec = capbench::load_robot(hilliness().robot_file);
  for (auto _ : state) benchmark::DoNotOptimize(episode_scene(folder.path(), spec));
}
BENCHMARK(BM_EpisodeSnapshotScene)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

// Rendering that scene: robot at its logged 3D pose, executed path, plan with arrows, 20 pies.
void BM_EpisodeSnapshotRender1280x720(benchmark::State& state) {
  const HillinessEpisodeFolder folder;
  const capbench::RobotSpec spec = capbench::load_robot(hilliness().robot_file);
  const Scene s = episode_scene(folder.path(), spec);
  Renderer r;
  benchmark::DoNotOptimize(r.render(s));
  for (auto _ : state) benchmark::DoNotOptimize(r.render(s));
  state.counters["triangles"] = static_cast<double>(r.last_triangle_count());
  state.counters["pies"] = static_cast<double>(s.pies.size());
  state.SetLabel(r.info().renderer);
}
BENCHMARK(BM_EpisodeSnapshotRender1280x720)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

}  // namespace
