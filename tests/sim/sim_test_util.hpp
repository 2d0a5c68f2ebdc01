#pragma once
// Analytic worlds built in code, for the simulator's closed-form checks.
#include <cmath>
#include <memory>

#include "capbench/sim/simulation.hpp"
#include "capbench/worlds/generators.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench::testing {

// z = z0 + gx * x + gy * y.
class TiltedPlane final : public Surface {
 public:
  TiltedPlane(double gx, double gy, double z0 = 0.0) : gx_(gx), gy_(gy), z0_(z0) {}
  double height(double x, double y) const override { return z0_ + gx_ * x + gy_ * y; }
  Eigen::Vector2d gradient(double, double) const override { return {gx_, gy_}; }

 private:
  double gx_, gy_, z0_;
};

// z = a * sin(kx x) * cos(ky y) + c: curved everywhere, for the map test.
class Waves final : public Surface {
 public:
  double height(double x, double y) const override { return 0.4 * std::sin(0.7 * x) * std::cos(0.5 * y) + 0.1 * x; }
  Eigen::Vector2d gradient(double x, double y) const override {
    return {0.28 * std::cos(0.7 * x) * std::cos(0.5 * y) + 0.1, -0.2 * std::sin(0.7 * x) * std::sin(0.5 * y)};
  }
};

inline World world_from(const Surface& s, double size = 20.0, double resolution = 0.1) {
  World w;
  w.name = "analytic";
  w.ground = sample_surface(s, size, size, resolution);
  return w;
}

// A plane tilted by `deg` degrees about the y axis (rising along +x).
inline World slope_world(double deg, double size = 20.0) {
  return world_from(TiltedPlane(std::tan(deg * M_PI / 180.0), 0.0), size);
}

// The same world on ground of friction `mu` along and across the wheels.
inline World with_mu(World w, double mu) {
  w.contact.mu_longitudinal = mu;
  w.contact.mu_lateral = mu;
  return w;
}

inline RobotSpec scout() { return load_robot(std::string(CAPBENCH_SOURCE_DIR) + "/worlds/robots/scout2.yaml"); }

inline SimConfig config_hz(double hz) {
  SimConfig c;
  c.physics_hz = hz;
  return c;
}

}  // namespace capbench::testing
