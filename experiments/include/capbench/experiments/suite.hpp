#pragma once
// A benchmark suite: many generated worlds, each with tasks that a conservative route
// check (worlds/route_check.hpp) proves drivable, split into train and test worlds by
// seed, and an experiment over them. Read from strict YAML (suites/rough.yaml):
//
//   name: rough                # or `base: rough.yaml` and only the keys that differ,
//                              # with `worlds_per_family: N` overriding every count
//   seed: 2026                 # every world's seed derives from it and the world's index
//   tasks_per_world: 5
//   candidates_per_task: 4     # each task: the hardest of this many admitted candidates
//   task_length_m: [12, 25]    # straight-line start-goal distance, uniform
//   test_fraction: 0.5         # share of worlds that are `test` (by their seed)
//   size: [40, 40]             # [m] every world's map
//   resolution: 0.1            # [m]
//   robot: ../worlds/robots/scout2.yaml   # relative to the suite file
//   ground: {mu_longitudinal: 0.6, mu_lateral: 0.6}   # optional, copied into each world
//   route_check: {max_slope_deg: 20, footprint_radius_m: 0.6, clearance_m: 0.3, cell_m: 0.2}
//   families:
//     - name: craters
//       worlds: 17             # how many worlds of this family
//       terrain: {generator: craters, rim_height: 0.2}       # fixed keys
//       ranges: {crater_depth: [0.4, 1.2]}                   # uniform real, 1e-3 steps
//       int_ranges: {craters: [4, 10]}                       # uniform integer, inclusive
//       # (a mixture's component key: "components[1].trees")
//   experiment:                # the experiment written beside the worlds
//     split: all               # all | train | test: which worlds it runs
//     seed: 1
//     repetitions: 1
//     settings: {...}  variation: {...}  global_sources: [...]  planners: [...]
//
// `capbench suite generate FILE --out DIR` writes DIR/worlds/<name>-<index>.yaml (each
// an ordinary world file, regenerated from its terrain keys and seed when loaded),
// DIR/experiment.yaml (the experiment's split), DIR/train.yaml (the train worlds only,
// for tuning), DIR/suite.json (every world's family, seed, split, drawn parameters
// and every task's difficulty) and DIR/difficulty.md (the distribution in bins). The
// same suite file gives the same bytes.
#include <cstdint>
#include <string>
#include <vector>

#include "capbench/worlds/route_check.hpp"

namespace capbench {

// The difficulty bins of a task, from the route check's measures:
//   hard:   the straight line meets a slope of 35 deg or more (beyond the Scout's static
//           pitch tip angle, or an obstacle), or the proved route is 1.5 x the line;
//   medium: a slope of 20 deg or more on the line, or a detour of 1.15 x;
//   easy:   otherwise.
std::string difficulty_bin(double straight_max_slope_deg, double detour_ratio);
const std::vector<std::string>& difficulty_bins();  // easy, medium, hard

struct SuiteTaskRecord {
  std::string name;
  double start_x = 0, start_y = 0, start_yaw = 0, goal_x = 0, goal_y = 0;
  RouteCheck route;  // route.route is dropped after measuring
  std::string bin;
};

struct SuiteWorldRecord {
  std::string name, family, split;
  int index = 0;
  std::uint64_t seed = 0;
  int draws = 1;         // worlds drawn until one admitted tasks_per_world tasks
  int candidates = 0;    // candidate tasks tried on the admitted world
  std::string file;      // relative to the suite output folder
  std::vector<std::pair<std::string, std::string>> parameters;  // drawn ranges: key -> value text
  std::vector<SuiteTaskRecord> tasks;
};

struct SuiteResult {
  std::string name;
  std::vector<SuiteWorldRecord> worlds;
};

// Generates the suite into DIR (which must not exist or be empty; it is written under
// a temporary sibling and renamed at the end, so a failure leaves nothing). Throws
// InputError naming the suite file and field for bad input, RunError-like
// std::runtime_error when writing fails. `progress` (may be null) gets one line per world.
SuiteResult generate_suite(const std::string& suite_file, const std::string& out_dir,
                           void (*progress)(const std::string&) = nullptr);

// The split of a world seed: test when a uniform number derived from the seed alone
// is below test_fraction.
std::string split_of_seed(std::uint64_t seed, double test_fraction);

}  // namespace capbench
