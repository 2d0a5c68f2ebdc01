#pragma once
// The simulated Scout 2.0: a Bullet world built from a capbench World, a
// btRaycastVehicle driven skid-steer by (v, omega) commands, ground-truth and
// noisy sensing, and the events that end an episode. Bullet stays behind this
// header: planners see only SimState and Heightfield.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/pose.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

struct SimConfig {
  double physics_hz = 1000.0;     // [Hz] fixed physics step
  double tip_angle_deg = 60.0;    // [deg] tilt from level beyond which the robot has certainly tipped over
  // [s] the centre of mass beyond a tip edge (the static tip angle passed) while the
  // wheels on the other side are off the ground, this long = tipped over
  double tip_hold_s = 0.5;
  double wheels_off_s = 1.0;      // [s] both wheels of one side (or end) off the ground this long, the body on the terrain = high-centred
  double terrain_contact_s = 0.5; // [s] the body on the terrain this long with every side's wheels down = terrain collision
  double stuck_window_s = 5.0;    // [s] window over which progress is measured while commanded
  double stuck_progress_m = 0.05; // [m] less planar progress than this over the window = stuck
  double map_size_m = 8.0;        // [m] side of the square local map
  double map_resolution_m = 0.1;  // [m] local map cell size
  double map_noise_m = 0.0;       // [m] std dev of Gaussian noise added to each mapped height
  double imu_noise_rad = 0.0;     // [rad] std dev of Gaussian noise on sensed roll, pitch, yaw
  std::uint64_t seed = 1;         // sensor noise stream

  // The declaration of every field (settings.hpp): key, unit, range, description.
  void fields(settings::Visitor& v);
  // Throws InputError(file, "sim.<field>", rule) for out-of-range values.
  void validate(const std::string& file = "<sim config>") const;
};

// kCollision: the robot touched a tree; kTerrainCollision: its body pressed on the
// terrain while its wheels stood on the ground (a face steeper than the approach angle,
// a step above the ground clearance; a scrape shorter than terrain_contact_s is not
// one); kHighCentred: the body rests on the terrain with the wheels of one side or end
// off the ground.
enum class SimStatus {
  kRunning,
  kTippedOver,
  kCollision,
  kTerrainCollision,
  kHighCentred,
  kStuck,
  kOutOfMap,
  kNumericalFailure
};
// "running", "tipped_over", "collision", "terrain_collision", "high_centred", "stuck",
// "out_of_map", "numerical_failure"
std::string to_string(SimStatus s);

struct SimEvent {
  SimStatus status = SimStatus::kRunning;
  double time = 0.0;   // [s] simulation time of the step that raised it
  std::string detail;  // human-readable cause, e.g. "tilt 61.2 deg > 60 deg"
};

// Ground truth (state()) or sensed (sensed_state()) robot state.
struct SimState {
  double t = 0.0;              // [s]
  Pose2 pose;                  // [m, m, rad] chassis centre projected to the plane, yaw
  double z = 0.0;              // [m] chassis centre-of-mass height
  double roll = 0.0;           // [rad] as an IMU reads it: deviation from level about body x
  double pitch = 0.0;          // [rad] about body y (positive = nose down, ZYX convention)
  double yaw = 0.0;            // [rad] same as pose.yaw
  double v = 0.0;              // [m/s] forward body speed
  double omega = 0.0;          // [rad/s] yaw rate (about world z)
  double cmd_v = 0.0;          // [m/s] the command currently held
  double cmd_omega = 0.0;      // [rad/s]
  std::array<bool, 4> wheel_contact{};  // front-left, front-right, rear-left, rear-right
};

class Simulation {
 public:
  // Throws InputError when the start is off the map or inside a tree, or the config is invalid.
  Simulation(const World& world, const RobotSpec& robot, const SimConfig& config, const Pose2& start);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Held until changed; clamped to the robot's max_speed and max_yaw_rate.
  void set_command(double v, double omega);
  // Exactly one physics step of 1/physics_hz; a no-op once an event ended the run.
  void step();
  // Steps until time() >= t (at least zero steps), stopping early at an event.
  void run_until(double t);
  double time() const;
  double dt() const;  // [s] physics step
  SimState state() const;   // ground truth
  SimState sensed_state();  // with seeded IMU noise (advances the noise stream)
  // map_size_m square centred on the robot (snapped to the world grid's spacing
  // when the resolutions match), heights ray cast from above through the
  // simulated world, trees included as tall cells, plus map_noise_m noise.
  Heightfield local_map();
  // The first event; it ends the run.
  const std::optional<SimEvent>& event() const;
  SimStatus status() const { return event() ? event()->status : SimStatus::kRunning; }

  // The chassis' inertia tensor about its centre of mass in the world frame [kg m^2], as
  // Bullet integrates it (the inverse of its inverse world tensor): the robot's
  // chassis_inertia() turned by the chassis' attitude.
  Eigen::Matrix3d chassis_inertia_world() const;

  const SimConfig& config() const;
  const RobotSpec& robot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace capbench
