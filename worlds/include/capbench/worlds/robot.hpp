#pragma once
// The robot a world is driven by, from a strict YAML robot file. Geometry and mass
// are the published facts; the simulator's tuning lives in `sim`. A robot file may
// name a URDF (`urdf: FILE`): its geometry and mass then come from there and the rest
// from the YAML (robot.cpp says which keys).
#include <array>
#include <string>
#include <vector>

#include "capbench/worlds/settings.hpp"

namespace capbench {

class YamlReader;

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
  double ground_clearance = 0.135;  // underside of the body above flat ground
  // Mass [kg] and centre of mass height above the ground contact plane [m].
  double mass = 62.0;
  double payload = 0.0;
  double com_height = 0.35;
  // Limits.
  double max_speed = 1.5;     // [m/s]
  double max_yaw_rate = 2.5;  // [rad/s]
  double max_accel = 0.5;     // [m/s^2] of the drive itself (the planners' a_max: no firmware ramp is published)
  double max_yaw_accel = 3.0; // [rad/s^2]

  // Simulator tuning (see sim/ for what each does). Friction is not here: it is the
  // ground's (World::contact).
  // A stiff suspension (4.9 mm static sag): a soft one lets the chassis lean towards
  // the downhill wheels and lowers the tip-over angle below atan((track/2)/h); a far
  // stiffer one (1.2 mm) unloads a diagonal pair at every bump and makes the robot
  // shudder at 5 Hz in tight turns on grippy ground.
  struct Sim {
    double suspension_stiffness = 500.0;   // btRaycastVehicle units: force per wheel = k * compression * total mass [1/s^2]
    double suspension_damping = 15.0;      // relaxation damping, same units times [s] (damping ratio c / sqrt(k) = 0.67)
    double suspension_compression = 15.0;  // compression damping
    double suspension_rest_length = 0.12;  // [m]
    double max_suspension_travel = 0.06;   // [m] compression and droop from rest (not published: an assumption)
    double friction_stick_length = 0.005;  // [m] tyre deflection at which static friction saturates
    double friction_damping_ratio = 0.7;   // of the tyre's stick spring
    double tyre_relaxation_length = 0.165; // [m] rolling distance over which the deflection decays (~ wheel radius)
    double drive_time_constant = 0.05;     // [s] wheel speed loop
    double max_wheel_speed = 1.5;          // [m/s] wheel surface speed limit (the Scout's 1.5 m/s)
    // Wheel speeds are v -/+ track_factor * omega * track / 2, as a differential drive's
    // firmware mixes them; a skid-steer robot under-turns (the tracker closes the gap).
    double track_factor = 1.0;
    // Per-wheel motor limits at the wheel. The Scout 2.0 has 200 W rated brushless
    // motors with a 1:30 gearbox (docs/scout2-facts.md); no torque is published, so:
    // 3000 rpm rated speed and 90 % gearbox efficiency give 17.2 N m rated at the
    // wheel, peak torque 3x rated, peak power 2x rated (the 400 W of Weston's sheet).
    double wheel_peak_torque = 51.5;       // [N m]
    double wheel_peak_power = 400.0;       // [W]
  } sim;

  // The inertia tensor about the centre of mass [kg m^2] of the robot's own `mass`, in
  // the chassis frame (x forward, y left, z up): ixx, iyy, izz, ixy, ixz, iyz. Given by a
  // URDF's inertials (every link, the wheels included: the simulator's wheels are
  // massless rays, so the chassis carries their mass and inertia); empty without them,
  // and the simulator then takes a solid box's (chassis_inertia()). Not a setting: a
  // robot file cannot give it, and a saved config records it beside the settings only
  // when there is one (experiments' to_json(RobotSpec)), so that a replay needs no URDF.
  std::vector<double> inertia;

  // Where the values came from, for `capbench robot info` and the record of an episode.
  // Not settings: a saved config records the values above, whatever their source, and
  // replays from them alone.
  struct Source {
    std::string urdf;                     // the URDF the robot file names, resolved ("": none)
    std::string urdf_given;               // the same as the robot file writes it (relative to it)
    std::string urdf_hash;                // 16 hex digits of FNV-1a over the URDF's bytes as read
    std::vector<std::string> from_urdf;   // keys (dotted) whose value the URDF gave
    std::vector<std::string> from_file;   // keys the robot file gave; any other is a default
    std::string base_link;                // the URDF's chassis link
    std::vector<std::string> wheel_joints;  // front left, front right, rear left, rear right
    // What the URDF says that the simulator does not use (it puts the centre of mass
    // over the middle of the wheels); empty without inertials.
    std::vector<double> com_offset;  // [m] x, y of the centre of mass from the middle of the wheels
  } source;

  // Every parameter of the robot file with its unit and physical range (settings.hpp).
  void fields(settings::Visitor& v);

  double total_mass() const { return mass + payload; }
  // The chassis' inertia about the centre of mass that the simulator uses [kg m^2], for
  // the total mass, in `inertia`'s order and frame: `inertia` with a payload spread like
  // the robot's own mass (scaled by total / own mass), else a solid box of the full robot
  // height, body_length x body_width x body_height, about com_height (no products).
  std::array<double, 6> chassis_inertia() const;
  // Where chassis_inertia() comes from: "urdf" or "box".
  const char* inertia_source() const { return inertia.empty() ? "box" : "urdf"; }
  // Static tip-over angles about the contact edges [rad].
  double roll_tip_angle() const;
  double pitch_tip_angle() const;
};

// Throws InputError naming the file, field and line for bad content (of the robot file
// or of the URDF it names).
RobotSpec load_robot(const std::string& path);
// The same checks on a mapping already parsed (e.g. the robot a summary.json records);
// leaves `file` empty.
RobotSpec read_robot(const YamlReader& r);

// Throws InputError(file, field, rule) unless `inertia` is empty or a physical inertia
// tensor: six finite numbers (ixx, iyy, izz, ixy, ixz, iyz) whose principal moments are
// positive and each at most the sum of the other two.
void check_inertia(const std::vector<double>& inertia, const std::string& file, const std::string& field);

// ---- the built-in robots: <data dir>/robots/<name>.yaml (data_dir.hpp) ----

// The robot of a world or episode that names none.
inline constexpr const char* kDefaultRobot = "scout2";
// True for a bare name such as `scout2` (letters, digits, '_' and '-': no folder, no
// extension), which names a built-in robot where a robot file is expected.
bool is_builtin_robot_name(const std::string& ref);
// The built-in robot file of that name; throws InputError(file, field, ...) listing the
// known names when there is none.
std::string builtin_robot_file(const std::string& name, const std::string& file, const std::string& field);
// A world file's `robot:` value: a built-in name, else a path relative to base_dir.
std::string resolve_robot_ref(const std::string& ref, const std::string& base_dir, const std::string& file,
                              const std::string& field);

}  // namespace capbench
