#pragma once
// Local planners by name, so that the CLI and the experiment sweeps build them the
// same way and the baselines can be added in one place.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"

namespace capbench {

struct LocalPlannerInstance {
  std::unique_ptr<LocalPlanner> planner;
  nlohmann::ordered_json config;  // the fully resolved config, for summary.json
};

// Known names: see local_planner_names(). overrides: (KEY, VALUE) pairs with KEY prefixed by the planner
// name ("cap.w_capsize", "cap.model" = contact | paper). Throws
// InputError("<cli>", "--planner", ...) for an unknown name and
// InputError("<cli>", KEY, ...) for an unknown key or a bad value.
LocalPlannerInstance make_local_planner(const std::string& name, const RobotSpec& robot,
                                        const std::vector<std::pair<std::string, std::string>>& overrides);

std::vector<std::string> local_planner_names();

}  // namespace capbench
