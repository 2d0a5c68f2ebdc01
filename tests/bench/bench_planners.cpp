// The planners' benchmarks: one full CAP replanning cycle on an 8 x 8 m, 0.1 m local
// map of hilliness (the normal field, then the optimisation warm-started from the
// previous band), and one solve of the tracker's MPC (BM_MpcSolve, below).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/mpc_tracker.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace {

struct Scene {
  capbench::TerrainMap map;
  capbench::PlanningProblem pb;
};

// Local map centred at (20, 20); start and goal at opposite corners, 9.2 m apart, so
// the band holds about 40 poses.
const Scene& scene() {
  static const Scene s = [] {
    const capbench::World w = capbench::load_world(CAPBENCH_SOURCE_DIR "/worlds/hilliness.yaml");
    Scene out{capbench::TerrainMap(w.mapped_heights().crop(20, 20, 8, 8)), {}};
    return out;
  }();
  return s;
}

// CPU time of this thread [ms]: on a shared machine the wall clock also counts the
// time other processes hold the core, so the cycle's percentiles are given in both.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Value at fraction p of a sorted sample (nearest rank).
double percentile(const std::vector<double>& sorted, double p) {
  return sorted[std::min(sorted.size() - 1,
                         static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1) + 0.5))];
}

capbench::PlanningProblem problem(const capbench::TerrainMap& map) {
  capbench::PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {16.5, 17.0, 0.7};
  pb.goal_x = 23.5;
  pb.goal_y = 23.0;
  return pb;
}

// The whole field: construction and every cell's plane fit (which a plan makes only
// for the cells its queries touch).
void BM_NormalField8m(benchmark::State& state) {
  const auto& map = scene().map;
  const auto& g = map.geometry();
  for (auto _ : state) {
    const capbench::GroundNormalField field(map);
    double s = 0.0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) s += field.cell_normal(i, j).z();
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_NormalField8m)->Unit(benchmark::kMillisecond);

// The cycle: the planner already holds the previous band (a plan from the same state),
// the robot has moved 0.1 s along it; plan() builds the field and optimises.
void replan_cycle(benchmark::State& state, const capbench::CapConfig& cfg) {
  const auto& map = scene().map;
  capbench::CapPlanner warm(capbench::RobotModel{}, cfg);
  auto pb = problem(map);
  const auto first = warm.plan(pb);
  if (first.status != capbench::PlanStatus::kOk) {
    state.SkipWithError("first plan failed");
    return;
  }
  capbench::PlanningProblem next = pb;
  next.state.pose = first.trajectory.at_time(0.1);
  double field = 0, solve = 0;
  std::size_t poses = 0;
  std::vector<double> cycle_ms, cycle_cpu_ms;
  for (auto _ : state) {
    state.PauseTiming();
    auto planner = std::make_unique<capbench::CapPlanner>(warm);
    state.ResumeTiming();
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = planner->plan(next);
    benchmark::DoNotOptimize(r);
    cycle_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cycle_cpu_ms.push_back(thread_cpu_ms() - c0);
    state.PauseTiming();
    field += planner->field_ms();
    solve += planner->solve_ms();
    poses = r.trajectory.poses.size();
    planner.reset();
    state.ResumeTiming();
  }
  state.counters["field_ms"] = field / static_cast<double>(state.iterations());
  state.counters["solve_ms"] = solve / static_cast<double>(state.iterations());
  state.counters["poses"] = static_cast<double>(poses);
  // Per-cycle distribution (Google Benchmark itself reports means).
  std::sort(cycle_ms.begin(), cycle_ms.end());
  std::sort(cycle_cpu_ms.begin(), cycle_cpu_ms.end());
  state.counters["median_ms"] = percentile(cycle_ms, 0.5);
  state.counters["p99_ms"] = percentile(cycle_ms, 0.99);
  state.counters["cpu_median_ms"] = percentile(cycle_cpu_ms, 0.5);
  state.counters["cpu_p99_ms"] = percentile(cycle_cpu_ms, 0.99);
}
void BM_CapReplanCycle(benchmark::State& state) { replan_cycle(state, capbench::CapConfig{}); }
BENCHMARK(BM_CapReplanCycle)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same cycle with ceres::Solve instead of the default BandLm (cap.solver = ceres).
void BM_CapReplanCycleCeres(benchmark::State& state) {
  capbench::CapConfig cfg;
  cfg.teb.solver = capbench::TebSolver::kCeres;
  replan_cycle(state, cfg);
}
BENCHMARK(BM_CapReplanCycleCeres)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same cycle with the line search's quadratic interpolation (cap.lm_line_search):
// trial points evaluated without Jacobians.
void BM_CapReplanCycleQuadraticSearch(benchmark::State& state) {
  capbench::CapConfig cfg;
  cfg.teb.lm_line_search = capbench::LmLineSearch::kQuadratic;
  replan_cycle(state, cfg);
}
BENCHMARK(BM_CapReplanCycleQuadraticSearch)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The cycle with the tilt-excess term's analytic Jacobian (cap.tilt_gradient = analytic).
void BM_CapReplanCycleAnalyticTilt(benchmark::State& state) {
  capbench::CapConfig cfg;
  cfg.tilt_gradient = capbench::TiltGradient::kAnalytic;
  replan_cycle(state, cfg);
}
BENCHMARK(BM_CapReplanCycleAnalyticTilt)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same cycle with fewer outer x inner iterations than TEB's 4 x 5 (cap.outer_iterations,
// cap.inner_iterations): what each round of the solve costs.
void BM_CapReplanCycleIterations(benchmark::State& state) {
  capbench::CapConfig cfg;
  cfg.teb.outer_iterations = static_cast<int>(state.range(0));
  cfg.teb.inner_iterations = static_cast<int>(state.range(1));
  replan_cycle(state, cfg);
}
BENCHMARK(BM_CapReplanCycleIterations)
    ->ArgNames({"outer", "inner"})
    ->Args({4, 5})
    ->Args({3, 5})
    ->Args({2, 5})
    ->Args({4, 3})
    ->Args({3, 3})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// One tracker solve (N = 10, 20 inputs) on the states of a closed loop along a
// reference too fast and too twisty for the bounds, so that speed and rate bounds bind
// (the tests' MpcTrackerQp.EveryRateBoundHoldsOverTheHorizon): the exact QP
// (mpc.solver = qp) and the Ceres form, on the same 160 states in turn, warm-started
// from the previous step as in an episode.
struct MpcStep {
  capbench::Pose2 pose;
  double t = 0, v = 0, w = 0;
};
const capbench::TimedTrajectory& mpc_reference() {
  static const capbench::TimedTrajectory traj = [] {
    capbench::TimedTrajectory t;
    for (int k = 0; k <= 200; ++k) {
      const double s = 0.1 * k;
      t.poses.push_back({3.0 * s, 2.0 * std::sin(2.0 * s), std::atan2(4.0 * std::cos(2.0 * s), 3.0)});
    }
    t.dt.assign(200, 0.1);
    return t;
  }();
  return traj;
}
const std::vector<MpcStep>& mpc_steps() {
  static const std::vector<MpcStep> steps = [] {
    capbench::MpcConfig cfg;
    cfg.solver = "qp";
    capbench::MpcTracker mpc(cfg);
    std::vector<MpcStep> out;
    MpcStep st;
    for (int i = 0; i < 160; ++i, st.t += 0.05) {
      out.push_back(st);
      const capbench::MpcCommand c = mpc.compute(st.pose, mpc_reference(), st.t, st.v, st.w, 0.05);
      st.v = c.v, st.w = c.omega;
      const double mid = st.pose.yaw + 0.025 * st.w;
      st.pose.x += 0.05 * st.v * std::cos(mid);
      st.pose.y += 0.05 * st.v * std::sin(mid);
      st.pose.yaw = capbench::wrap_angle(st.pose.yaw + 0.05 * st.w);
    }
    return out;
  }();
  return steps;
}
void mpc_solve(benchmark::State& state, const std::string& solver) {
  capbench::MpcConfig cfg;
  cfg.solver = solver;
  capbench::MpcTracker mpc(cfg);
  const auto& steps = mpc_steps();
  std::vector<double> us;
  std::size_t i = 0;
  double iterations = 0;
  for (auto _ : state) {
    const MpcStep& st = steps[i];
    const auto t0 = std::chrono::steady_clock::now();
    const capbench::MpcCommand c = mpc.compute(st.pose, mpc_reference(), st.t, st.v, st.w, 0.05);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(c.v);
    iterations += c.iterations;
    if (++i == steps.size()) i = 0, mpc.reset();
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = percentile(us, 0.5);
  state.counters["p99_us"] = percentile(us, 0.99);
  state.counters["iterations"] = iterations / static_cast<double>(state.iterations());
}
void BM_MpcSolve(benchmark::State& state) { mpc_solve(state, "qp"); }
BENCHMARK(BM_MpcSolve)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
void BM_MpcSolveCeres(benchmark::State& state) { mpc_solve(state, "ceres"); }
BENCHMARK(BM_MpcSolveCeres)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace
