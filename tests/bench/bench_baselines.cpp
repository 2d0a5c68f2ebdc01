// Global path sources on hilliness's default task (targets: Hybrid A* < 200 ms,
// PF-RRT* first solution < 100 ms, one core). Report medians:
//   capbench_bench --benchmark_filter=Global --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace {

struct Scene {
  capbench::World world = capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml");
  capbench::RobotSpec robot = capbench::load_robot(world.robot_file);
  capbench::TerrainMap map{world.mapped_heights()};
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void BM_GlobalHybridAStarHilliness(benchmark::State& state) {
  const Scene& s = scene();
  const auto& t = s.world.tasks.front();
  capbench::HybridAStar h(s.robot);
  capbench::GlobalPlanResult r;
  for (auto _ : state) {
    r = h.plan(s.map, t.start, t.goal_x, t.goal_y);
    if (r.status != capbench::PlanStatus::kOk) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.path.poses.data());
  }
  state.counters["expansions"] = h.last_stats().expansions;
  state.counters["length_m"] = r.path.length();
  state.counters["max_slope_deg"] = capbench::measure_path(s.map, r.path, s.robot).max_slope_deg;
}
BENCHMARK(BM_GlobalHybridAStarHilliness)->Unit(benchmark::kMillisecond);

void run_pf_rrt(benchmark::State& state, bool first_only) {
  const Scene& s = scene();
  const auto& t = s.world.tasks.front();
  capbench::PfRrtConfig cfg;
  cfg.stop_at_first_solution = first_only;
  capbench::PfRrtStar p(s.robot, cfg, 1);
  capbench::GlobalPlanResult r;
  for (auto _ : state) {
    r = p.plan(s.map, t.start, t.goal_x, t.goal_y);
    if (r.status != capbench::PlanStatus::kOk) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.path.poses.data());
  }
  state.counters["iterations"] = p.last_stats().iterations;
  state.counters["cost"] = p.last_stats().cost;
  state.counters["max_slope_deg"] = capbench::measure_path(s.map, r.path, s.robot).max_slope_deg;
}

void BM_GlobalPfRrtFirstSolutionHilliness(benchmark::State& state) { run_pf_rrt(state, true); }
BENCHMARK(BM_GlobalPfRrtFirstSolutionHilliness)->Unit(benchmark::kMillisecond);

void BM_GlobalPfRrtFullBudgetHilliness(benchmark::State& state) { run_pf_rrt(state, false); }
BENCHMARK(BM_GlobalPfRrtFullBudgetHilliness)->Unit(benchmark::kMillisecond);

}  // namespace

// ---- Local planners: one planning cycle each on CAP's benchmark map (an 8 x 8 m,
// 0.1 m crop of hilliness's mapped heights around the default start, goal 8 m ahead,
// clamped to the map edge by every planner), cold (reset before every cycle). CAP
// runs here too so that the ratios come from one invocation:
//   capbench_bench --benchmark_filter=Local --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>

#include "capbench/baselines/putn_planner.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/baselines/uneven_planner.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/robot_model.hpp"

namespace {

struct LocalScene {
  capbench::World world = capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml");
  capbench::RobotSpec robot = capbench::load_robot(world.robot_file);
  capbench::Pose2 start = world.tasks.front().start;
  capbench::TerrainMap map{world.mapped_heights().crop(start.x, start.y, 8.0, 8.0)};
  capbench::PlanningProblem problem() const {
    capbench::PlanningProblem pb;
    pb.map = &map;
    pb.state.pose = start;
    pb.goal_x = start.x + 8.0 * std::cos(start.yaw);
    pb.goal_y = start.y + 8.0 * std::sin(start.yaw);
    return pb;
  }
};

const LocalScene& local_scene() {
  static const LocalScene s;
  return s;
}

void run_local(benchmark::State& state, capbench::LocalPlanner& p) {
  const capbench::PlanningProblem pb = local_scene().problem();
  std::size_t poses = 0;
  for (auto _ : state) {
    p.reset();
    const capbench::PlanResult r = p.plan(pb);
    if (r.status != capbench::PlanStatus::kOk) state.SkipWithError(r.message.c_str());
    poses = r.trajectory.poses.size();
    benchmark::DoNotOptimize(r.trajectory.poses.data());
  }
  state.counters["poses"] = static_cast<double>(poses);
}

void BM_LocalCapHilliness8m(benchmark::State& state) {
  const auto& s = local_scene();
  capbench::CapPlanner p(capbench::RobotModel::preset("contact", s.robot), capbench::CapConfig{});
  run_local(state, p);
}
BENCHMARK(BM_LocalCapHilliness8m)->Unit(benchmark::kMillisecond);

void BM_LocalTebHilliness8m(benchmark::State& state) {
  capbench::TebPlanner p;
  run_local(state, p);
}
BENCHMARK(BM_LocalTebHilliness8m)->Unit(benchmark::kMillisecond);

// TEB on CAP's core settings (cap_teb_defaults: CAP's weights, limits and solver): what
// of CAP's cycle is the core at CAP's weights, and what its terrain terms add.
void BM_LocalTebCapCoreHilliness8m(benchmark::State& state) {
  capbench::TebPlannerConfig c;
  c.teb = capbench::cap_teb_defaults();
  capbench::TebPlanner p(c);
  run_local(state, p);
}
BENCHMARK(BM_LocalTebCapCoreHilliness8m)->Unit(benchmark::kMillisecond);

void BM_LocalPutnHilliness8m(benchmark::State& state) {
  capbench::PutnPlanner p(local_scene().robot);
  run_local(state, p);
}
BENCHMARK(BM_LocalPutnHilliness8m)->Unit(benchmark::kMillisecond);

void BM_LocalUnevenHilliness8m(benchmark::State& state) {
  capbench::UnevenPlanner p(local_scene().robot);
  run_local(state, p);
}
BENCHMARK(BM_LocalUnevenHilliness8m)->Unit(benchmark::kMillisecond);

}  // namespace
