#pragma once
// A btRaycastVehicle whose tyre forces come from our own friction model instead of
// Bullet's stock one. The stock side friction resolves lateral slip as a one-step
// constraint, so skid-steer turn rates depend on the physics step (0.16 rad/s at
// 2 kHz vs 0.47 at 240 Hz for the same torque, DESIGN.md). Here every tyre is an
// elasto-plastic (bristle) contact with relaxation: a deflection z integrates the slip
// velocity and decays over the rolling distance (dz/dt = slip - |v_wheel| z / sigma, a
// first-order brush/LuGre-type tyre), the force is the spring plus damping, saturating
// on the friction ellipse of the ground's mu along and across the wheel. While
// rolling, longitudinal slip and slip angle grow with force (slip stiffness k sigma);
// a robot with zero wheel speed does not relax and stays put on slopes within the
// friction ellipse and the motors' peak torque.
// Forces are functions of state, not of the step, so steady speeds and turn rates
// converge to the same values at any step. The motors are speed sources whose
// traction force is capped by the wheel's peak torque and power.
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
  double mu_long = 0.6;             // Coulomb coefficient along the wheel
  double mu_lat = 0.6;              // and across it
  double stick_length = 0.005;      // [m] deflection at which the stick spring reaches mu*N
  double damping_ratio = 0.7;
  double relaxation_length = 0.165; // [m] rolling distance over which the deflection decays
  double peak_force = 1e9;          // [N] motor traction limit per wheel (peak torque / radius)
  double peak_power = 1e9;          // [W] per wheel
  double gravity = 9.81;            // [m/s^2] to turn a normal load into a tyre mass for damping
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
    double zx = forward * tyre_.stick_length / tyre_.mu_long, zy = left * tyre_.stick_length / tyre_.mu_lat;
    const double n = std::hypot(zx, zy);
    if (n > tyre_.stick_length) {
      zx *= tyre_.stick_length / n;
      zy *= tyre_.stick_length / n;
    }
    for (auto& d : deflection_) d.setValue(static_cast<btScalar>(zx), static_cast<btScalar>(zy), 0);
  }
  // The chassis frame's axes (x forward, y left, z up) as columns in the rigid body's
  // frame, where that is the inertia's principal frame and not the chassis frame itself
  // (simulation.cpp, principal_inertia()): the tyres push along the chassis's forward.
  void set_chassis_axes(const btMatrix3x3& axes) {
    chassis_axes_ = axes;
    rotated_ = true;
  }
  double wheel_speed(int i) const { return speed_[static_cast<std::size_t>(i)]; }
  // The body the wheel's ray hit (a tree or the terrain), or null without contact.
  const btCollisionObject* ground_object(int i) const { return hit_[static_cast<std::size_t>(i)]; }

  void updateVehicle(btScalar step) override;
  void updateFriction(btScalar step) override;

 private:
  // Bullet's rayCast reaches only rest length plus radius, so a wheel loses contact as
  // soon as its spring extends past rest (a few millimetres below its static position
  // on the Scout's stiff suspension). This one reaches the full droop, rest length plus
  // max_suspension_travel plus radius, and keeps the body it hit.
  void cast_wheel(int i);
  // Bullet's updateSuspension, but with a spring that carries no tension in droop.
  void update_springs();

  btVehicleRaycaster* raycaster_;
  btMatrix3x3 chassis_axes_ = btMatrix3x3::getIdentity();
  bool rotated_ = false;
  std::array<const btCollisionObject*, 4> hit_{};
  TyreModel tyre_;
  std::array<double, 4> speed_{};          // [m/s]
  std::array<double, 4> angle_{};          // [rad] wheel rotation, for rendering
  std::array<btVector3, 4> deflection_{};  // [m] (longitudinal, lateral, 0) in the wheel's contact frame
};

}  // namespace capbench::sim_detail
