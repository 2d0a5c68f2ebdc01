#include "skid_steer_vehicle.hpp"

#include <algorithm>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <cmath>

namespace capbench::sim_detail {

void* FilteredVehicleRaycaster::castRay(const btVector3& from, const btVector3& to,
                                        btVehicleRaycasterResult& result) {
  btCollisionWorld::ClosestRayResultCallback cb(from, to);
  cb.m_collisionFilterGroup = kGroupRay;
  cb.m_collisionFilterMask = kGroupTerrain | kGroupTree;
  world_->rayTest(from, to, cb);
  if (!cb.hasHit()) return nullptr;
  const btRigidBody* body = btRigidBody::upcast(cb.m_collisionObject);
  if (!body || !body->hasContactResponse()) return nullptr;
  result.m_hitPointInWorld = cb.m_hitPointWorld;
  result.m_hitNormalInWorld = cb.m_hitNormalWorld;
  result.m_hitNormalInWorld.normalize();
  result.m_distFraction = cb.m_closestHitFraction;
  return static_cast<btCollisionObject*>(const_cast<btRigidBody*>(body));
}

SkidSteerVehicle::SkidSteerVehicle(const btVehicleTuning& tuning, btRigidBody* chassis,
                                   btVehicleRaycaster* raycaster, const TyreModel& tyre)
    : btRaycastVehicle(tuning, chassis, raycaster), raycaster_(raycaster), tyre_(tyre) {
  for (auto& d : deflection_) d.setZero();
}

void SkidSteerVehicle::updateVehicle(btScalar step) {
  // The base class applies the suspension impulses first and then evaluates the
  // tyres on the velocity they left behind. Those impulses act at the contact
  // points and spin the chassis for the rest of the step, so the tyres would see
  // a slip that is not there and hold the robot against it: a standing robot
  // crept uphill at about 7 mm/s at 1 kHz (more at coarser steps). Here every
  // wheel force comes from the same state, the one Bullet just integrated.
  for (int i = 0; i < getNumWheels(); ++i) updateWheelTransform(i, false);
  for (int i = 0; i < getNumWheels(); ++i) cast_wheel(i);
  update_springs();
  updateFriction(step);  // computes and applies tyre and suspension impulses together
  // The wheels turn at the motor speed (they may slip), which is what a renderer should show.
  for (int i = 0; i < getNumWheels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    angle_[k] = std::fmod(angle_[k] + speed_[k] / m_wheelInfo[i].m_wheelsRadius * step, 2.0 * M_PI);
    m_wheelInfo[i].m_rotation = static_cast<btScalar>(angle_[k]);
    m_wheelInfo[i].m_deltaRotation = 0;
  }
}

void SkidSteerVehicle::cast_wheel(int i) {
  btWheelInfo& w = m_wheelInfo[i];
  btWheelInfo::RaycastInfo& ray = w.m_raycastInfo;
  updateWheelTransformsWS(w, false);
  const btScalar travel = w.m_maxSuspensionTravelCm * btScalar(0.01);
  const btScalar reach = w.getSuspensionRestLength() + travel + w.m_wheelsRadius;
  const btVector3 from = ray.m_hardPointWS, to = from + ray.m_wheelDirectionWS * reach;
  btVehicleRaycaster::btVehicleRaycasterResult hit;
  const auto* body = static_cast<const btCollisionObject*>(raycaster_->castRay(from, to, hit));
  // A ray that meets a face more than 60 deg off the suspension axis (the face of a
  // ledge or a step below a hanging wheel) is not a tyre standing on ground: a tyre
  // meets such a face with its tread ahead of the axle, which the body's collision
  // shape and the events stand for. Bullet would push along it with up to 10 times the spring.
  if (body && hit.m_hitNormalInWorld.dot(ray.m_wheelDirectionWS) > btScalar(-0.5)) body = nullptr;
  hit_[static_cast<std::size_t>(i)] = body;
  ray.m_groundObject = const_cast<btCollisionObject*>(body);
  if (!body) {  // the wheel hangs at full droop
    ray.m_isInContact = false;
    ray.m_contactPointWS = to;
    ray.m_suspensionLength = w.getSuspensionRestLength() + travel;
    w.m_suspensionRelativeVelocity = 0;
    ray.m_contactNormalWS = -ray.m_wheelDirectionWS;
    w.m_clippedInvContactDotSuspension = 1;
    return;
  }
  ray.m_isInContact = true;
  ray.m_contactPointWS = hit.m_hitPointInWorld;
  ray.m_contactNormalWS = hit.m_hitNormalInWorld;
  ray.m_suspensionLength = std::clamp(reach * hit.m_distFraction - w.m_wheelsRadius,
                                      w.getSuspensionRestLength() - travel, w.getSuspensionRestLength() + travel);
  // The spring acts along the suspension axis: its compression rate and the normal
  // force's share along it follow from the angle to the contact normal (at most 2).
  const btScalar inv = btScalar(-1) / ray.m_contactNormalWS.dot(ray.m_wheelDirectionWS);
  const btVector3 vel = getRigidBody()->getVelocityInLocalPoint(ray.m_contactPointWS -
                                                                getRigidBody()->getCenterOfMassPosition());
  w.m_suspensionRelativeVelocity = ray.m_contactNormalWS.dot(vel) * inv;
  w.m_clippedInvContactDotSuspension = inv;
}

void SkidSteerVehicle::update_springs() {
  const btScalar mass = btScalar(1) / getRigidBody()->getInvMass();
  for (int i = 0; i < getNumWheels(); ++i) {
    btWheelInfo& w = m_wheelInfo[i];
    if (!w.m_raycastInfo.m_isInContact) {
      w.m_wheelsSuspensionForce = 0;
      continue;
    }
    // A compression spring pushes only while compressed: past its free length (in
    // droop) it carries nothing, and must not cancel the damper as a tension would.
    const btScalar spring = std::max(btScalar(0), w.m_suspensionStiffness *
                                                      (w.getSuspensionRestLength() - w.m_raycastInfo.m_suspensionLength) *
                                                      w.m_clippedInvContactDotSuspension);
    const btScalar rate = w.m_suspensionRelativeVelocity;  // < 0 while compressing
    const btScalar damper = (rate < 0 ? w.m_wheelsDampingCompression : w.m_wheelsDampingRelaxation) * rate;
    w.m_wheelsSuspensionForce = std::max(btScalar(0), (spring - damper) * mass);
  }
}

void SkidSteerVehicle::updateFriction(btScalar step) {
  btRigidBody* body = getRigidBody();
  const btTransform& tr = body->getCenterOfMassTransform();
  // The chassis frame's axes in the world (the body's own unless it is a rotated principal frame).
  const btMatrix3x3 basis = rotated_ ? tr.getBasis() * chassis_axes_ : tr.getBasis();
  const btVector3 forward_body = basis.getColumn(0);
  const double dt = step;
  // Compute every tyre force from the same velocity state, then apply them, so
  // the result does not depend on the wheel order.
  std::array<btVector3, 4> impulse{}, rel{};
  for (int i = 0; i < getNumWheels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    impulse[k].setZero();
    rel[k].setZero();
    btWheelInfo& w = m_wheelInfo[i];
    const double load = std::min<double>(w.m_wheelsSuspensionForce, w.m_maxSuspensionForce);
    if (!w.m_raycastInfo.m_isInContact || load <= 0.0) {
      deflection_[k].setZero();  // an unloaded tyre relaxes at once
      continue;
    }
    const btVector3 n = w.m_raycastInfo.m_contactNormalWS;
    btVector3 f = forward_body - n * n.dot(forward_body);
    if (f.length2() < btScalar(1e-10)) continue;  // wheel standing on a wall
    f.normalize();
    const btVector3 l = n.cross(f);
    const btVector3 r = w.m_raycastInfo.m_contactPointWS - body->getCenterOfMassPosition();
    const btVector3 vel = body->getVelocityInLocalPoint(r);
    const double slip_long = static_cast<double>(vel.dot(f)) - speed_[k];
    const double slip_lat = vel.dot(l);

    // Stiffness per direction so that both springs reach their friction limit at the
    // same deflection: the force saturates on the ellipse (fx/mu_long N)^2 + (fy/mu_lat N)^2 = 1.
    const double fx_max = tyre_.mu_long * load, fy_max = tyre_.mu_lat * load;
    const double kx = fx_max / tyre_.stick_length, ky = fy_max / tyre_.stick_length;  // [N/m]
    const double tyre_mass = load / tyre_.gravity;  // share of the robot this tyre holds [kg]
    const double cx = 2.0 * tyre_.damping_ratio * std::sqrt(kx * tyre_mass);
    const double cy = 2.0 * tyre_.damping_ratio * std::sqrt(ky * tyre_mass);
    // Relaxation over the rolling distance, integrated exactly over the step:
    // z' = slip - lambda z with lambda = |v_wheel| / sigma.
    const double lambda = std::fabs(speed_[k]) / tyre_.relaxation_length;
    const double decay = std::exp(-lambda * dt);
    const double gain = lambda > 0.0 ? -std::expm1(-lambda * dt) / lambda : dt;
    double zx = deflection_[k].x() * decay + slip_long * gain;
    double zy = deflection_[k].y() * decay + slip_lat * gain;
    const double zn = std::hypot(zx, zy);
    const bool sliding = zn >= tyre_.stick_length;
    if (sliding) {  // the contact patch slides: the spring stays at its limit, pointing along the slip history
      zx *= tyre_.stick_length / zn;
      zy *= tyre_.stick_length / zn;
    }
    // Damping on the bristles' rate z' (LuGre's sigma_1 term), so that it vanishes in
    // steady rolling and the slip stiffness stays k sigma.
    double fx = -kx * zx, fy = -ky * zy;
    if (!sliding) {
      fx -= cx * (slip_long - lambda * zx);
      fy -= cy * (slip_lat - lambda * zy);
    }
    const double e = std::hypot(fx / fx_max, fy / fy_max);
    if (e > 1.0) {
      fx /= e;
      fy /= e;
    }
    // The motor supplies the longitudinal force, driving or braking (a current-limited
    // four-quadrant drive): at most its peak torque, and its peak power at the wheel's
    // speed (the commanded one: the wheels have no inertia of their own, so a wheel the
    // motor cannot hold is modelled as its tyre deflection held at the motor's force).
    const double motor = std::min(tyre_.peak_force, tyre_.peak_power / std::max(std::fabs(speed_[k]), 1e-3));
    if (std::fabs(fx) > motor) {
      fx = std::copysign(motor, fx);
      zx = std::clamp(zx, -motor / kx, motor / kx);
    }
    deflection_[k].setValue(static_cast<btScalar>(zx), static_cast<btScalar>(zy), 0);
    // rollInfluence < 1 would move the force's point of action towards the centre
    // of mass height (the stock trick against rolling over); 1.0 keeps it physical.
    btVector3 r_local = basis.transpose() * r;
    r_local[getUpAxis()] *= w.m_rollInfluence;
    rel[k] = basis * r_local;
    impulse[k] = (f * static_cast<btScalar>(fx) + l * static_cast<btScalar>(fy)) * step;
  }
  // Suspension impulses along the contact normals, as the base class applies them.
  for (int i = 0; i < getNumWheels(); ++i) {
    const btWheelInfo& w = m_wheelInfo[i];
    if (!w.m_raycastInfo.m_isInContact) continue;
    const btScalar force = std::min(w.m_wheelsSuspensionForce, w.m_maxSuspensionForce);
    if (force <= 0) continue;
    body->applyImpulse(w.m_raycastInfo.m_contactNormalWS * force * step,
                       w.m_raycastInfo.m_contactPointWS - body->getCenterOfMassPosition());
  }
  for (int i = 0; i < getNumWheels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!impulse[k].isZero()) body->applyImpulse(impulse[k], rel[k]);
  }
}

}  // namespace capbench::sim_detail
