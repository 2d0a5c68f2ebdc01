#pragma once
// A capbench world: terrain, obstacles, named tasks and the robot that drives it.
// Built once from a strict YAML file and never changed afterwards.
#include <optional>
#include <string>
#include <vector>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/pose.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

struct Tree {
  double x = 0.0, y = 0.0;  // [m] trunk axis
  double radius = 0.2;      // [m] trunk radius
  double height = 5.0;      // [m] above the ground at the trunk
  std::string mesh;         // optional mesh file (absolute path once loaded)
};

// A suite task's difficulty, as `capbench suite generate` measured it with the route
// check (route_check.hpp) and wrote it into the world file; recorded with each episode
// so that tables can be binned by it.
struct TaskDifficulty {
  std::string bin;                      // easy | medium | hard (suite.hpp: difficulty_bin)
  double straight_max_slope_deg = 0.0;  // steepest map sample on the straight line
  double detour_ratio = 1.0;            // the proved route's length over the straight line
  double route_length_m = 0.0;          // the proved route's length
  double obstacle_density = 0.0;        // the world's fraction of obstacle samples
};

struct Task {
  std::string name;
  Pose2 start;
  double goal_x = 0.0, goal_y = 0.0;
  std::optional<double> goal_yaw;  // [rad]
  std::optional<TaskDifficulty> difficulty;  // suite tasks only
};

// Where a suite world came from (`suite:` in its file): the suite, the family it was
// drawn from, its index and whether it is a train or a test world.
struct SuiteLabel {
  std::string suite, family, split;
  int index = 0;
};

// How the ground grips the tyres: Coulomb coefficients along the wheel and across it.
// Friction is a property of the terrain, so it lives in the world file (`ground:`), and
// an experiment's `settings` or `--set ground.KEY=VALUE` override it for every world.
// The default 0.6 is rubber on soil: dry dirt road 0.5-0.6 and loose moist dirt
// 0.60-0.65 (Noon, Engineering Analysis of Vehicular Accidents, 1994), and the Scout's
// rated load is specified on ground of 0.5 (docs/scout2-facts.md).
struct GroundContact {
  double mu_longitudinal = 0.6;
  double mu_lateral = 0.6;

  void fields(settings::Visitor& v);
  // Throws InputError(file, "ground.<field>", rule).
  void validate(const std::string& file = "<ground>") const;
};

// Applies one `ground.KEY=VALUE` (an experiment's settings, --set). Returns false for a
// key with another prefix; throws InputError("<cli>", KEY, rule) for an unknown key or a
// bad value, leaving `ground` as it was.
bool apply_ground_setting(GroundContact& ground, const std::string& key, const std::string& value);

struct World {
  std::string name;
  std::string file;         // the YAML it came from ("" if built in code)
  std::string description;
  Heightfield ground;       // bare ground, without trees
  std::vector<Tree> trees;
  GroundContact contact;    // the file's `ground:` (defaults where it has none)
  std::vector<Task> tasks;  // the first is the default task
  std::string robot_file;   // absolute path
  std::optional<SuiteLabel> suite;  // suite worlds only

  const Task& task(const std::string& name) const;  // throws InputError
  // Heights as an elevation mapper sees them: trees burnt in as tall samples.
  Heightfield mapped_heights() const;
  // Throws InputError(file, field, ...) when (x, y) is off the map or within
  // `margin` [m] of a trunk.
  void check_position(double x, double y, double margin, const std::string& field) const;
};

// Loads a world YAML file. Relative paths inside it are relative to its folder.
World load_world(const std::string& path);

}  // namespace capbench
