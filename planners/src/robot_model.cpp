#include "capbench/planners/robot_model.hpp"

#include <cmath>

#include "capbench/worlds/error.hpp"

namespace capbench {

RobotModel RobotModel::from_robot(const RobotSpec& robot) {
  RobotModel m;
  m.w = robot.track;
  m.l = robot.wheelbase;
  m.h = robot.com_height;
  return m;
}

RobotModel RobotModel::preset(const std::string& name, const RobotSpec& robot) {
  if (name == "contact") return from_robot(robot);
  if (name == "paper") {
    RobotModel m;
    m.w = 0.7;
    m.l = 0.93;
    m.h = 0.35;
    return m;
  }
  throw InputError("<cli>", "preset", "'" + name + "': expected contact or paper");
}

void RobotModel::validate() const {
  const auto check = [](const char* field, double v) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError("<robot model>", field, std::to_string(v) + ": must be a finite number > 0");
  };
  check("w", w);
  check("l", l);
  check("h", h);
}

}  // namespace capbench
