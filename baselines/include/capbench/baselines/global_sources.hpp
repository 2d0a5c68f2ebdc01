#pragma once
// The global path sources of Table I (Hybrid A*, PF-RRT*, or the target alone) behind
// one factory, plus the measures `capbench path` prints for a path.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

using ParamOverrides = std::vector<std::pair<std::string, std::string>>;  // KEY=VALUE, in order

// "hybrid_astar" | "pf_rrt" | "none" (target only: returns nullptr). An unknown name
// throws InputError("<cli>", "--global", ...); overrides go to the source's config
// set(key, value) (HybridAStarConfig / PfRrtConfig, keys without prefix), in order,
// then the config is validated: InputError("<cli>" or "<config>", "<source>.KEY", rule).
std::unique_ptr<GlobalPathSource> make_global_path_source(const std::string& name, const RobotSpec& robot,
                                                          std::uint64_t seed, const ParamOverrides& overrides = {});
std::vector<std::string> global_source_names();

// The resolved config of the source make_global_path_source(name, robot, seed,
// overrides) builds, every declared field (settings::to_json), for the record of a run;
// {} for "none". Throws as make_global_path_source.
nlohmann::ordered_json global_source_config(const std::string& name, const RobotSpec& robot,
                                            const ParamOverrides& overrides = {});

// Poses every `spacing` [m] along the polyline through `points` (first and last kept),
// yaw along the direction of travel. Repeated positions (turns on the spot) are dropped.
GlobalPath resample_path(const std::vector<Pose2>& points, double spacing);

// True when a terrain obstacle sample lies inside the oriented rectangle of
// `length` x `width` [m] centred at `pose` (exact test against sample centres).
bool footprint_hits_obstacle(const TerrainMap& map, const Pose2& pose, double length, double width);

struct GlobalPathStats {
  double length_m = 0.0;
  double max_slope_deg = 0.0;    // terrain slope under the path centre line, sampled every 0.05 m
  double min_clearance_m = 0.0;  // centre line to the nearest obstacle sample (+inf: none)
  std::size_t footprint_collisions = 0;  // path poses whose body footprint covers an obstacle sample
};
GlobalPathStats measure_path(const TerrainMap& map, const GlobalPath& path, const RobotSpec& robot);

// The attitude the robot would have standing on the path: at each pose, the plane fitted
// (SVD) to the ground under its wheel contact rectangle (wheelbase x track, a lattice of
// map heights no coarser than the map, obstacle samples left out), with the heading the
// pose's yaw; pitch and roll are those of a rigid body resting on that plane. Poses
// whose rectangle has fewer than 3 ground points are skipped.
struct PathAttitude {
  double max_pitch_rad = 0.0;   // [rad] largest |pitch| over the poses
  double max_roll_rad = 0.0;    // [rad] largest |roll| over the poses
  std::size_t max_pitch_pose = 0, max_roll_pose = 0;  // indices into path.poses
  std::size_t fitted_poses = 0;  // poses with a plane fit
};
PathAttitude path_attitude(const TerrainMap& map, const GlobalPath& path, const RobotSpec& robot);

}  // namespace capbench
