#pragma once
// A skid-steer robot read from URDF (liburdfdom), for load_robot (robot.cpp). Internal:
// only robot.cpp includes this.
#include <map>
#include <string>
#include <vector>

#include "capbench/worlds/settings.hpp"

namespace capbench {

// The robot file's keys that name a URDF and what to read from it.
struct UrdfSource {
  std::string file;       // `urdf:` relative to the robot file
  std::string base_link;  // `urdf_base_link:` the chassis link ("": base_link if there is one, else the root)
  // `urdf_wheels:` the four wheel joints ("": every continuous or revolute joint whose
  // name holds "wheel", sorted into corners by position).
  struct Wheels {
    std::string front_left, front_right, rear_left, rear_right;
  } wheels;

  void fields(settings::Visitor& v);
};

// What a URDF gives, in RobotSpec's keys and units.
struct UrdfRobot {
  std::string name;                       // the URDF's robot name
  std::string content_hash;               // of the file's bytes, as RobotSpec::Source::urdf_hash
  std::map<std::string, double> values;   // key -> value, only those the URDF gives
  std::string base_link;
  std::vector<std::string> wheel_joints;  // FL, FR, RL, RR
  std::vector<double> inertia;            // as RobotSpec::inertia (empty without inertials)
  std::vector<double> com_offset;         // as RobotSpec::Source
};

// Reads `path`; wheel_radius and wheel_width are the robot file's, used where the wheel
// links have no cylinder or sphere collision. Throws InputError naming the URDF (and the
// link or joint), or `yaml` and its urdf_* key for a name given there that the URDF lacks.
UrdfRobot read_urdf_robot(const std::string& path, const UrdfSource& src, const std::string& yaml,
                          double wheel_radius, double wheel_width);

}  // namespace capbench
