#pragma once
// The robot a world is driven by, from a strict YAML robot file. Geometry and mass
// are the published facts; the simulator's tuning lives in `sim`.
#include <string>

namespace capbench {

struct RobotSpec {
  std::string name = "scout2";
  std::string file;
  // Body box [m].
  double body_length = 0.930;
  double body_width = 0.699;
  double body_height = 0.348;
  // Wheel contact geometry [m].
  double wheelbase = 0.498;   // front to rear axle
  double track = 0.583;       // left to right wheel centre
  double wheel_radius = 0.165;
  double wheel_width = 0.12;
  // Mass [kg] and centre of mass height above the ground contact plane [m].
  double mass = 62.0;
  double payload = 0.0;
  double com_height = 0.35;
  // Limits.
  double max_speed = 1.5;     // [m/s]
  double max_yaw_rate = 2.5;  // [rad/s]
  double max_accel = 1.5;     // [m/s^2] of the drive itself

  // Simulator tuning (see sim/ for what each does).
  struct Sim {
    double suspension_stiffness = 60.0;  // btRaycastVehicle units [1/s^2 per unit mass]
    double suspension_damping = 8.0;
    double suspension_compression = 6.0;
    double suspension_rest_length = 0.12;  // [m]
    double max_suspension_travel = 0.06;   // [m]
    double friction = 1.0;                 // tyre-ground friction coefficient
    double drive_time_constant = 0.05;     // [s] wheel speed loop
  } sim;

  double total_mass() const { return mass + payload; }
  // Static tip-over angles about the contact edges [rad].
  double roll_tip_angle() const;
  double pitch_tip_angle() const;
};

// Throws InputError naming the file, field and line for bad content.
RobotSpec load_robot(const std::string& path);

}  // namespace capbench
