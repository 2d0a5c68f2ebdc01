#pragma once
// The planner's robot model [w, l, h] of Section II. A robot tips about its wheel
// contacts, so the default model is the contact rectangle from the robot file; the
// paper's body size is kept as the preset "paper".
#include <string>

#include "capbench/worlds/robot.hpp"

namespace capbench {

struct RobotModel {
  double w = 0.583;  // [m] contact width (track), across the heading
  double l = 0.498;  // [m] contact length (wheelbase), along the heading
  double h = 0.35;   // [m] centre-of-mass height above the contact plane

  // w = track, l = wheelbase, h = com_height.
  static RobotModel from_robot(const RobotSpec& robot);
  // "contact" (= from_robot) or "paper" = [0.7, 0.93, 0.35]; InputError("<cli>",
  // "preset", ...) for any other name.
  static RobotModel preset(const std::string& name, const RobotSpec& robot);
  // InputError("<robot model>", "w"/"l"/"h", "must be > 0") for a non-positive or
  // non-finite dimension.
  void validate() const;
};

}  // namespace capbench
