#pragma once
// What a snapshot shows, as plain data. The renderer knows nothing of planners or
// the simulator: callers fill a Scene from whatever they have (a world file, an
// episode log, a planner's output) and hand it over.
//
// Frames: world coordinates are Z-up, metres; yaw is counter-clockwise from +x.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench::render {

struct Camera {
  Eigen::Vector3d eye{0.0, -10.0, 10.0};  // [m]
  Eigen::Vector3d target{0.0, 0.0, 0.0};  // [m]
  Eigen::Vector3d up{0.0, 0.0, 1.0};      // need not be orthogonal to the view direction
  double fov_y_deg = 45.0;                // [deg] vertical field of view (perspective only)
  bool orthographic = false;
  double ortho_height = 20.0;             // [m] visible height of the view (orthographic only)
  double near_m = 0.1;                    // [m] near clip distance
  double far_m = 500.0;                   // [m] far clip distance

  // Column-vector convention: clip = projection(aspect) * view() * [p; 1].
  Eigen::Matrix4d view() const;
  Eigen::Matrix4d projection(double aspect) const;  // aspect = width / height
  // Pixel coordinates of a world point in a width x height image: x to the right from
  // the left edge, y downwards from the top row (pixel centres at +0.5), and the
  // window depth in [0, 1]. nullopt when the point is behind the eye or clipped.
  struct Projected {
    double x, y, depth;
  };
  std::optional<Projected> project(const Eigen::Vector3d& p, int width, int height) const;
};

// The robot as a body box and four wheels. `position` is the origin of the base
// frame: the centre of the wheel contact rectangle, on the ground; `rotation`'s
// columns are the body axes in world coordinates (x forward, y left, z up).
struct RobotBody {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double body_length = 0.930;  // [m]
  double body_width = 0.699;   // [m] over the wheels
  double body_height = 0.348;  // [m] overall, ground to top
  double wheel_radius = 0.165; // [m]
  double wheel_width = 0.12;   // [m]
  double track = 0.583;        // [m] left to right wheel centre
  double wheelbase = 0.498;    // [m] front to rear axle
};

// A pose of a planned trajectory: drawn as a point of the red line and, when
// `arrow`, as a red arrow along `yaw`.
struct PathPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m] on the ground
  double yaw = 0.0;                                    // [rad]
  bool arrow = false;
};

// A traversable-orientation pie: a disc in the plane through `centre` with `normal`,
// cut into sector_traversable.size() equal sectors counter-clockwise from world +x
// (sector k spans headings [k, k+1) * 2 pi / n, as seen from above). Green where
// traversable, red where not.
struct Pie {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, z > 0
  double radius = 0.5;                                 // [m]
  std::vector<bool> sector_traversable;
};

struct Scene {
  const Heightfield* terrain = nullptr;  // not owned; nullptr draws no ground
  std::vector<Tree> trees;               // Tree::mesh (if any) is loaded through assimp
  double hazard_slope_deg = 35.0;        // [deg] terrain steeper than this is red
  std::optional<RobotBody> robot;
  std::vector<Eigen::Vector3d> executed_path;  // [m] blue polyline on the ground
  std::vector<PathPose> planned;               // red polyline with pose arrows
  std::vector<Pie> pies;
  Camera camera;
};

// Camera presets. All aim at a point and keep +z up.
// Behind and above a robot at `position` heading `yaw`.
Camera chase_camera(const Eigen::Vector3d& position, double yaw, double distance = 6.0, double height = 3.5);
// Straight down, orthographic, framing the whole grid at the given aspect (w / h);
// z_min, z_max [m] bound the terrain heights (for the clip planes). +y is up in the image.
Camera top_camera(const GridGeometry& grid, double z_min, double z_max, double aspect);
// From azimuth `azimuth_deg` (counter-clockwise from +x, looking back at the centre)
// and elevation `elevation_deg` above the horizon, far enough to frame `radius` [m]
// around `centre`.
Camera orbit_camera(const Eigen::Vector3d& centre, double radius, double azimuth_deg = -60.0,
                    double elevation_deg = 35.0, double fov_y_deg = 40.0);

}  // namespace capbench::render
