#pragma once
// Homotopy-class planning for the TEB family (teb_local_planner's HomotopyClassPlanner,
// Roesmann et al., RAS 2017): several timed elastic bands in distinct topologies around
// the local map's obstacles, each optimised by its own TebCore with the same hook, the
// cheapest one kept. Shared by the TEB baseline and CAP, so that the two differ by the
// capsizing hook only.
//
// One plan: the previous bands are warm-started (the previously selected one first) and
// those that fall into a class already held are dropped; bands that detour backwards
// are dropped; with a global path, a band initialised along it is added if its class
// is new; then a roadmap (start, goal and random samples in a rectangle about the
// start-goal line, forward edges clear of obstacles) is searched depth first, and each
// start-goal path of a new class becomes a band initialised along it, up to `classes`
// bands in all (target only, the straight line comes in only when nothing else does:
// it may run through a trunk). All are optimised and the one with the lowest final
// cost wins; the previous winner's cost is scaled by `hysteresis`, the band in the
// global path's class by `prefer_path`.
//
// Obstacles are the 8-connected clusters of the map's obstacle samples, each a point at
// its centroid for the topology (a tree is one point). The class of a path is its
// vector of signed winding angles about every centroid: for paths with common ends,
// these differ by whole turns exactly where the complex-plane H-signature of the
// original differs, so comparing them with a tolerance well under 2 pi is the same
// equivalence for point obstacles.
//
// When no centroid lies in the exploration rectangle (or classes = 1) the plan takes the
// single-band path: only the selected band is kept, and it is warm-started and optimised
// exactly as a lone TebCore is, so the result is bitwise that of classes = 1.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "capbench/planners/teb_core.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct HomotopyConfig {
  // Most bands in distinct classes optimised per plan (max_number_classes); 1: one band.
  int classes = 5;
  // Roadmap samples (roadmap_graph_no_samples) in a rectangle `area_width` [m] wide
  // (roadmap_graph_area_width, cfg's 5) and start-goal distance x `area_length_scale`
  // long, centred on the start-goal line.
  int roadmap_samples = 15;
  double area_width = 5.0;
  double area_length_scale = 1.0;
  // A roadmap edge must head towards the goal: the cosine between it and the
  // start-goal direction above this (obstacle_heading_threshold).
  double heading_threshold = 0.45;
  // Cost factor of the previously selected band (selection_cost_hysteresis) and of the
  // band in the global path's class (selection_prefer_initial_plan).
  double hysteresis = 1.0;
  double prefer_path = 0.95;
  // Drop warm-started bands that leave the robot more than 90 deg off the selected
  // band's start direction or take over 3 times its duration (delete_detours_backwards).
  bool delete_detours = true;

  // Keys homotopy_classes, homotopy_samples, ... under the planner's prefix.
  void fields(settings::Visitor& v);
};

// A connected group of obstacle samples (8-neighbourhood): its centroid, the largest
// distance of a sample from it, and the samples.
struct ObstacleCluster {
  double x = 0.0, y = 0.0;  // [m]
  double radius = 0.0;      // [m]
  std::vector<std::array<double, 2>> cells;
};

// The clusters of the map's obstacle samples, in grid order of their first sample.
std::vector<ObstacleCluster> obstacle_clusters(const TerrainMap& map);

// Signed winding angle [rad] of the polyline about each cluster centroid (the sum of
// the segments' angles seen from the centroid, each in (-pi, pi]; a vertex on the
// centroid contributes nothing).
std::vector<double> winding_signature(const std::vector<std::array<double, 2>>& polyline,
                                      const std::vector<ObstacleCluster>& clusters);
// Same class: every winding angle within 1 rad (for common ends they differ by whole turns).
bool same_class(const std::vector<double>& a, const std::vector<double>& b);

// splitmix64 (Steele et al.): a tiny seeded generator, so the roadmap repeats bitwise.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1), 53 bits
 private:
  std::uint64_t s_;
};

// The exploration rectangle about start -> goal: true where (x, y) lies inside.
bool in_exploration_area(const HomotopyConfig& cfg, const std::array<double, 2>& start,
                         const std::array<double, 2>& goal, double x, double y);

// The roadmap's start-goal paths, depth first, each as its interior vertices (the
// points between start and goal). `visit` returns false to stop the search. Edges keep
// `clearance` [m] from every obstacle sample. The samples come from `seed`.
void explore_roadmap(const HomotopyConfig& cfg, const std::array<double, 2>& start, const std::array<double, 2>& goal,
                     const std::vector<ObstacleCluster>& clusters, double clearance, std::uint64_t seed,
                     const std::function<bool(const std::vector<std::array<double, 2>>&)>& visit);

class HomotopyPlanner {
 public:
  HomotopyPlanner(const TebConfig& teb, const HomotopyConfig& cfg);

  // One plan towards `goal` (way: LocalGoal::way), every band optimised with `hook`
  // (may be null). Returns the selected band's solve info, with lm_iterations summed
  // over all bands; numerical_failure only when every band failed.
  TebSolveInfo plan(const PlanningProblem& pb, const Pose2& goal, bool goal_yaw_fixed, const std::vector<Pose2>& way,
                    TebTermHook* hook);
  // What the planner reports for that plan: a numerical failure; no_solution when the
  // selected band fails TEB's feasibility check (TebCore::feasible), after dropping every
  // band as teb_local_planner does, so the next plan starts afresh; else ok with the
  // selected band. `iterations` is info's.
  PlanResult result(const PlanningProblem& pb, const TebSolveInfo& info);
  void reset();

  const TebCore& selected() const { return cands_[best_].core; }
  std::size_t size() const { return cands_.size(); }
  const TebCore& band(std::size_t i) const { return cands_[i].core; }
  const std::vector<double>& signature(std::size_t i) const { return cands_[i].sig; }
  std::size_t selected_index() const { return best_; }
  double cost(std::size_t i) const { return cands_[i].cost; }
  // The clusters of the last plan (in the order of the signatures' entries).
  const std::vector<ObstacleCluster>& clusters() const { return clusters_; }
  const HomotopyConfig& config() const { return cfg_; }

 private:
  struct Candidate {
    TebCore core;
    std::vector<double> sig;
    double cost = 0.0;
  };
  TebSolveInfo plan_single(const PlanningProblem& pb, const Pose2& goal, bool goal_yaw_fixed,
                           const std::vector<Pose2>& way, TebTermHook* hook);
  void drop_detours();
  bool is_new(const std::vector<double>& sig) const;

  TebConfig teb_;
  HomotopyConfig cfg_;
  std::vector<Candidate> cands_;  // never empty
  std::size_t best_ = 0;
  std::uint64_t plans_ = 0;  // plans since reset(): seeds the roadmap
  bool have_goal_ = false;
  double last_goal_x_ = 0.0, last_goal_y_ = 0.0;
  std::vector<ObstacleCluster> clusters_;
};

}  // namespace capbench
