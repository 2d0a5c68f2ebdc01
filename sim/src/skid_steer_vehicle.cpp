#include "skid_steer_vehicle.hpp"

#include <algorithm>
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
  return const_cast<btRigidBody*>(body);
}

SkidSteerVehicle::SkidSteerVehicle(const btVehicleTuning& tuning, btRigidBody* chassis,
                                   btVehicleRaycaster* raycaster, const TyreModel& tyre)
    : btRaycastVehicle(tuning, chassis, raycaster), tyre_(tyre) {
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
  for (int i = 0; i < getNumWheels(); ++i) rayCast(m_wheelInfo[i]);
  updateSuspension(step);
  updateFriction(step);  // computes and applies tyre and suspension impulses together
  // The wheels turn at the motor speed (they may slip), which is what a renderer should show.
  for (int i = 0; i < getNumWheels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    angle_[k] = std::fmod(angle_[k] + speed_[k] / m_wheelInfo[i].m_wheelsRadius * step, 2.0 * M_PI);
    m_wheelInfo[i].m_rotation = static_cast<btScalar>(angle_[k]);
    m_wheelInfo[i].m_deltaRotation = 0;
  }
}

void SkidSteerVehicle::updateFriction(btScalar step) {
  btRigidBody* body = getRigidBody();
  const btTransform& tr = body->getCenterOfMassTransform();
  const btMatrix3x3& basis = tr.getBasis();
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

    const double f_max = tyre_.mu * load;
    const double stiffness = f_max / tyre_.stick_length;  // [N/m]
    const double tyre_mass = load / tyre_.gravity;        // share of the robot this tyre holds [kg]
    const double damping = 2.0 * tyre_.damping_ratio * std::sqrt(stiffness * tyre_mass);
    double zx = deflection_[k].x() + slip_long * dt;
    double zy = deflection_[k].y() + slip_lat * dt;
    const double zn = std::hypot(zx, zy);
    const bool sliding = zn >= tyre_.stick_length;
    if (sliding) {  // the contact patch slides: the spring stays at its limit, pointing along the slip history
      zx *= tyre_.stick_length / zn;
      zy *= tyre_.stick_length / zn;
    }
    deflection_[k].setValue(static_cast<btScalar>(zx), static_cast<btScalar>(zy), 0);
    double fx = -stiffness * zx, fy = -stiffness * zy;
    if (!sliding) {
      fx -= damping * slip_long;
      fy -= damping * slip_lat;
    }
    const double fn = std::hypot(fx, fy);
    if (fn > f_max) {
      fx *= f_max / fn;
      fy *= f_max / fn;
    }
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
