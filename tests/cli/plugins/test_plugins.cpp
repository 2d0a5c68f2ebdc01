// Plugins for the tests, one source built as several shared objects
// (tests/cli/CMakeLists.txt), each a way a plugin goes wrong:
//   CAPBENCH_TEST_PLUGIN_FAULTY      a valid planner plugin "faulty" whose setting faulty.fault
//                                    makes plan() throw or return NaN, or make_planner throw
//   CAPBENCH_TEST_PLUGIN_BAD_ABI     a planner descriptor of another ABI version
//   CAPBENCH_TEST_PLUGIN_NO_SYMBOL   neither entry point (an older entry name)
//   CAPBENCH_TEST_PLUGIN_UNDEFINED   needs a function the capbench binary does not have
//   CAPBENCH_TEST_PLUGIN_FAULTY_GLOBAL  both kinds in one file: a valid global-path plugin
//                                    "faulty_global" (the straight line to the goal) whose
//                                    setting faulty_global.fault makes plan() throw, return
//                                    no poses or NaN, or hang, or make_source throw or make
//                                    nothing; and the planner "faulty_twin" (faulty's code)
//   CAPBENCH_TEST_PLUGIN_BAD_ABI_GLOBAL  a global-path descriptor of another ABI version
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "capbench/experiments/plugin.hpp"

namespace {

struct FaultyConfig {
  std::string fault = "none";
  double v = 0.3;  // [m/s]
  void fields(capbench::settings::Visitor& vis) {
    vis.choice("fault", fault, {"none", "throw", "nan", "throw_make"}, capbench::settings::described("what goes wrong"));
    vis.number("v", v, capbench::settings::above("m/s", 0, 2, "speed straight to the goal"));
  }
};

class Faulty final : public capbench::LocalPlanner {
 public:
  explicit Faulty(const FaultyConfig& c) : c_(c) {}
  std::string name() const override { return "faulty"; }
  void reset() override {}
  capbench::MotionLimits limits() const override { return {c_.v, 0.0, 0.5, 1.0}; }
  capbench::PlanResult plan(const capbench::PlanningProblem& p) override {
    if (c_.fault == "throw") throw std::runtime_error("faulty plugin: plan() threw on purpose");
    capbench::PlanResult r;
    r.status = capbench::PlanStatus::kOk;
    const double yaw = std::atan2(p.goal_y - p.state.pose.y, p.goal_x - p.state.pose.x);
    capbench::Pose2 q = p.state.pose;
    r.trajectory.poses.push_back(q);
    for (int k = 0; k < 20; ++k) {
      q.x += c_.v * 0.1 * std::cos(yaw);
      q.y += c_.v * 0.1 * std::sin(yaw);
      q.yaw = yaw;
      if (c_.fault == "nan") q.x = std::numeric_limits<double>::quiet_NaN();
      r.trajectory.poses.push_back(q);
      r.trajectory.dt.push_back(0.1);
    }
    return r;
  }

 private:
  FaultyConfig c_;
};

[[maybe_unused]] std::unique_ptr<capbench::LocalPlanner> make_faulty(const FaultyConfig& c, const capbench::RobotSpec&) {
  if (c.fault == "throw_make") throw std::runtime_error("faulty plugin: make_planner threw on purpose");
  return std::make_unique<Faulty>(c);
}

struct FaultyGlobalConfig {
  std::string fault = "none";
  double spacing_m = 0.25;
  void fields(capbench::settings::Visitor& vis) {
    vis.choice("fault", fault, {"none", "throw", "empty", "nan", "hang", "throw_make", "null_make"},
               capbench::settings::described("what goes wrong"));
    vis.number("spacing_m", spacing_m, capbench::settings::above("m", 0, 5, "distance between path poses"));
  }
};

class FaultyGlobal final : public capbench::GlobalPathSource {
 public:
  explicit FaultyGlobal(const FaultyGlobalConfig& c) : c_(c) {}
  std::string name() const override { return "faulty_global"; }
  capbench::GlobalPlanResult plan(const capbench::TerrainMap&, const capbench::Pose2& start, double goal_x,
                                  double goal_y) override {
    if (c_.fault == "throw") throw std::runtime_error("faulty_global plugin: plan() threw on purpose");
    // Never returns: the runner's wall-clock limit must end the episode.
    while (c_.fault == "hang") std::this_thread::sleep_for(std::chrono::milliseconds(100));
    capbench::GlobalPlanResult r;
    r.status = capbench::PlanStatus::kOk;
    r.path.spacing = c_.spacing_m;
    if (c_.fault == "empty") return r;
    const double d = std::hypot(goal_x - start.x, goal_y - start.y), yaw = std::atan2(goal_y - start.y, goal_x - start.x);
    const int n = std::max(1, static_cast<int>(std::ceil(d / c_.spacing_m)));
    for (int k = 0; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      r.path.poses.push_back({start.x + f * (goal_x - start.x), start.y + f * (goal_y - start.y), yaw});
    }
    if (c_.fault == "nan") r.path.poses[1].y = std::numeric_limits<double>::quiet_NaN();
    return r;
  }

 private:
  FaultyGlobalConfig c_;
};

[[maybe_unused]] std::unique_ptr<capbench::GlobalPathSource> make_faulty_global(const FaultyGlobalConfig& c,
                                                                                const capbench::RobotSpec&,
                                                                                std::uint64_t) {
  if (c.fault == "throw_make") throw std::runtime_error("faulty_global plugin: make_source threw on purpose");
  if (c.fault == "null_make") return nullptr;
  return std::make_unique<FaultyGlobal>(c);
}

}  // namespace

// The ABI version the bad-ABI plugins claim: fixed, so that the bad-input corpus can name
// it whatever the current version is.
[[maybe_unused]] constexpr int kWrongAbi = 999;
static_assert(kWrongAbi != capbench::kPluginAbiVersion, "the wrong ABI must not be the current one");

#if defined(CAPBENCH_TEST_PLUGIN_FAULTY)
CAPBENCH_PLANNER_PLUGIN("faulty", "goes wrong as faulty.fault says", FaultyConfig, make_faulty)
#elif defined(CAPBENCH_TEST_PLUGIN_BAD_ABI)
extern "C" __attribute__((visibility("default"))) const capbench::PlannerPluginDescriptor* capbench_planner_plugin_v1() {
  static const capbench::PlannerPluginDescriptor d{kWrongAbi, "bad_abi", "", "9.9.9",
                                                   [] () -> std::unique_ptr<capbench::PlannerPluginConfig> {
                                                     return std::make_unique<
                                                         capbench::PlannerPluginConfigOf<FaultyConfig, make_faulty>>();
                                                   }};
  return &d;
}
#elif defined(CAPBENCH_TEST_PLUGIN_NO_SYMBOL)
extern "C" __attribute__((visibility("default"))) int capbench_planner_plugin_v0() { return 0; }
#elif defined(CAPBENCH_TEST_PLUGIN_UNDEFINED)
namespace capbench {
double function_capbench_does_not_have(double);
}
extern "C" __attribute__((visibility("default"))) double capbench_test_uses_it(double x) {
  return capbench::function_capbench_does_not_have(x);
}
CAPBENCH_PLANNER_PLUGIN("undefined", "needs a symbol nobody has", FaultyConfig, make_faulty)
#elif defined(CAPBENCH_TEST_PLUGIN_FAULTY_GLOBAL)
CAPBENCH_GLOBAL_PATH_PLUGIN("faulty_global", "the straight line, or wrong as faulty_global.fault says",
                            FaultyGlobalConfig, make_faulty_global)
CAPBENCH_PLANNER_PLUGIN("faulty_twin", "faulty's planner, beside faulty_global in one file", FaultyConfig, make_faulty)
#elif defined(CAPBENCH_TEST_PLUGIN_BAD_ABI_GLOBAL)
extern "C" __attribute__((visibility("default"))) const capbench::GlobalPathPluginDescriptor*
capbench_global_path_plugin_v1() {
  static const capbench::GlobalPathPluginDescriptor d{
      kWrongAbi, "bad_abi_global", "", "9.9.9",
      []() -> std::unique_ptr<capbench::GlobalPathPluginConfig> {
        return std::make_unique<capbench::GlobalPathPluginConfigOf<FaultyGlobalConfig, make_faulty_global>>();
      }};
  return &d;
}
#endif
