#pragma once
// A btRaycastVehicle whose tyre forces come from our own friction model instead of
// Bullet's stock one. The stock side friction resolves lateral slip as a one-step
// constraint, so skid-steer turn rates depend on the physics step (0.16 rad/s at
// 2 kHz vs 0.47 at 240 Hz for the same torque, DESIGN.md). Here every tyre is an
// elasto-plastic (bristle) contact: a stick spring of deflection z integrates the
// slip velocity, the force is the spring plus damping, saturating at the Coulomb
// limit mu*N. Forces are functions of state, not of the step, so steady
// speeds and turn rates converge to the same values at any step, and a robot
// with zero wheel speed stays put on slopes below atan(mu).
#include <BulletDynamics/Vehicle/btRaycastVehicle.h>
#include <btBulletDynamicsCommon.h>

#include <array>
#include <cmath>

namespace capbench::sim_detail {

// Collision groups: the robot's own rays and the map's rays never see the chassis.
constexpr int kGroupTerrain = 1 << 6;
constexpr int kGroupTree = 1 << 7;
constexpr int kGroupRobot = 1 << 8;
constexpr int kGroupRay = 1 << 9;

struct TyreModel {
  double mu = 1.0;              // Coulomb coefficient
  double stick_length = 0.005;  // [m] deflection at which the stick spring reaches mu*N
  double damping_ratio = 0.7;
  double gravity = 9.81;        // [m/s^2] to turn a normal load into a tyre mass for damping
};

// Casts the wheel rays against terrain and trees only (the hard points lie inside
// the chassis box, which a plain ray would report first or miss unpredictably).
class FilteredVehicleRaycaster : public btVehicleRaycaster {
 public:
  explicit FilteredVehicleRaycaster(btDynamicsWorld* world) : world_(world) {}
  void* castRay(const btVector3& from, const btVector3& to, btVehicleRaycasterResult& result) override;

 private:
  btDynamicsWorld* world_;
};

class SkidSteerVehicle : public btRaycastVehicle {
 public:
  // Wheel order: 0 front-left, 1 front-right, 2 rear-left, 3 rear-right.
  SkidSteerVehicle(const btVehicleTuning& tuning, btRigidBody* chassis, btVehicleRaycaster* raycaster,
                   const TyreModel& tyre);

  // Surface speeds [m/s] the wheel motors hold; positive rolls forward.
  void set_wheel_speeds(double left, double right) {
    speed_ = {left, right, left, right};
  }
  // Starts every tyre with the stick deflection that holds a robot of equal wheel
  // loads at rest against `tangential_gravity_over_normal` (the ground-plane part of
  // gravity divided by its normal part, in the body's forward/left axes), so a
  // robot spawned on a slope does not lurch while its tyres take up the load.
  void preload_tyres(double forward, double left) {
    double zx = forward * tyre_.stick_length / tyre_.mu, zy = left * tyre_.stick_length / tyre_.mu;
    const double n = std::hypot(zx, zy);
    if (n > tyre_.stick_length) {
      zx *= tyre_.stick_length / n;
      zy *= tyre_.stick_length / n;
    }
    for (auto& d : deflection_) d.setValue(static_cast<btScalar>(zx), static_cast<btScalar>(zy), 0);
  }
  double wheel_speed(int i) const { return speed_[static_cast<std::size_t>(i)]; }

  void updateVehicle(btScalar step) override;
  void updateFriction(btScalar step) override;

 private:
  TyreModel tyre_;
  std::array<double, 4> speed_{};          // [m/s]
  std::array<double, 4> angle_{};          // [rad] wheel rotation, for rendering
  std::array<btVector3, 4> deflection_{};  // [m] (longitudinal, lateral, 0) in the wheel's contact frame
};

}  // namespace capbench::sim_detail
