#pragma once
// Tiny worlds and experiment files for the sweep, table and runner tests: a flat
// analytic world of 12 x 6 m with a 3 m task, so that an episode takes a few
// seconds of simulated time.
#include <string>

#include "../support/temp_dir.hpp"

namespace capbench::testing {

inline std::string write_flat_world(const TempDir& d, const std::string& name = "flat") {
  return d.write(name + ".yaml", "name: " + name +
                                     "\n"
                                     "robot: " +
                                     source_dir() +
                                     "/worlds/robots/scout2.yaml\n"
                                     "terrain: {generator: plane, size: [12, 6], resolution: 0.1}\n"
                                     "tasks:\n"
                                     "  - {name: short, start: [2.0, 3.0, 0.0], goal: [4.5, 3.0]}\n"
                                     "  - {name: other, start: [2.0, 2.0, 0.0], goal: [4.0, 2.5]}\n");
}

// An experiment over the flat world; `extra` is appended verbatim (top-level keys),
// `planners` and `globals` replace the defaults.
inline std::string write_experiment(const TempDir& d, const std::string& file, int repetitions,
                                    const std::string& globals = "[{source: none}]",
                                    const std::string& planners = "[{planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}]",
                                    const std::string& world_file = "flat.yaml", const std::string& extra = "") {
  return d.write(file, "name: tiny\n"
                       "seed: 42\n"
                       "repetitions: " +
                           std::to_string(repetitions) +
                           "\n"
                           "variation: {start_xy_m: 0.05, start_yaw_rad: 0.05, map_noise_m: 0.002, imu_noise_rad: 0.001}\n"
                           "settings: {episode.timeout_s: 20}\n"
                           "worlds:\n  - {file: " +
                           world_file + ", tasks: [short]}\n" + "global_sources: " + globals +
                           "\nplanners: " + planners + "\n" + extra);
}

}  // namespace capbench::testing
