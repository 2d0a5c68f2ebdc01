#include "capbench/sim/simulation.hpp"

#include <BulletCollision/CollisionDispatch/btInternalEdgeUtility.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <BulletCollision/CollisionShapes/btTriangleInfoMap.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <tuple>

#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"
#include "skid_steer_vehicle.hpp"

namespace capbench {

using namespace sim_detail;

namespace {

constexpr double kGravity = 9.81;
constexpr double kDeg = M_PI / 180.0;

// Bullet reports the raw triangle normal where the chassis slides over a shared
// edge of two terrain triangles; this replaces it by the smoothed one. Bullet only
// offers a process-wide hook for it; the function is stateless and every
// Simulation installs the same one.
bool adjust_internal_edges(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int part0, int index0,
                           const btCollisionObjectWrapper* w1, int part1, int index1) {
  btAdjustInternalEdgeContacts(cp, w1, w0, part1, index1);
  btAdjustInternalEdgeContacts(cp, w0, w1, part0, index0);
  return true;
}

// The terrain shape's internal-edge map, shared by every Simulation of this process on
// the same terrain. btGenerateInternalEdgeInfo runs a neighbour query for every
// triangle of the world (about a tenth of a 3.5 s hilliness episode), and its result
// depends on the shape alone: the heights Bullet reads, the grid and the scaling. Bullet
// only reads the map afterwards (btAdjustInternalEdgeContacts looks triangles up), so
// threads may share one. The last few terrains are kept, matched on exact bits.
std::shared_ptr<btTriangleInfoMap> shared_edge_info(btHeightfieldTerrainShape& shape, const std::vector<float>& heights,
                                                    int nx, int ny, float half, float scale) {
  struct Entry {
    int nx, ny;
    float half, scale;
    std::vector<float> heights;
    std::shared_ptr<btTriangleInfoMap> map;
  };
  static std::mutex mutex;
  static std::deque<Entry> cache;
  constexpr std::size_t kKept = 4;
  const auto same_bits = [](float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::lock_guard<std::mutex> lock(mutex);
  for (const Entry& e : cache) {
    if (e.nx == nx && e.ny == ny && same_bits(e.half, half) && same_bits(e.scale, scale) &&
        e.heights.size() == heights.size() &&
        std::memcmp(e.heights.data(), heights.data(), heights.size() * sizeof(float)) == 0) {
      shape.setTriangleInfoMap(e.map.get());
      return e.map;
    }
  }
  auto map = std::make_shared<btTriangleInfoMap>();
  btGenerateInternalEdgeInfo(&shape, map.get());  // also installs it in the shape
  cache.push_back(Entry{nx, ny, half, scale, heights, map});
  if (cache.size() > kKept) cache.pop_front();
  return map;
}

btVector3 bt(double x, double y, double z) {
  return btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(z));
}

bool finite3(const btVector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

std::string fmt(double v, int prec = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

// Bullet takes a diagonal inertia in the rigid body's own frame, so that frame must be
// the tensor's principal frame. `axes` holds the chassis frame's axes (x forward, y left,
// z up) as columns in that frame: v_body = axes * v_chassis.
struct PrincipalInertia {
  btVector3 moments;  // [kg m^2] about the body's x, y, z
  btMatrix3x3 axes;
  bool rotated = false;  // false: the body frame is the chassis frame (axes unused)
};

// A tensor without products of inertia (the box, a symmetric URDF robot) keeps the
// chassis frame itself, bit for bit as before principal frames were taken. Otherwise the
// eigenvectors are ordered and signed so that principal axis k is the one nearest chassis
// axis k: small products give a frame a small rotation away from the chassis's.
PrincipalInertia principal_inertia(const std::array<double, 6>& i) {
  PrincipalInertia out;
  if (i[3] == 0.0 && i[4] == 0.0 && i[5] == 0.0) {
    out.moments = bt(i[0], i[1], i[2]);
    out.axes.setIdentity();
    return out;
  }
  Eigen::Matrix3d t;
  t << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t);
  const Eigen::Matrix3d& v = es.eigenvectors();  // columns: principal axes in the chassis frame
  std::array<int, 3> perm{0, 1, 2}, best = perm;
  double best_score = -1.0;
  do {  // the eigenvector for each chassis axis that keeps the frame nearest the chassis's
    const double score = std::fabs(v(0, perm[0])) + std::fabs(v(1, perm[1])) + std::fabs(v(2, perm[2]));
    if (score > best_score) {
      best_score = score;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  Eigen::Matrix3d r;  // columns: principal axes in the chassis frame, a rotation
  Eigen::Vector3d moments;
  for (int k = 0; k < 3; ++k) {
    const int c = best[static_cast<std::size_t>(k)];
    r.col(k) = v(k, c) < 0 ? Eigen::Vector3d(-v.col(c)) : Eigen::Vector3d(v.col(c));
    moments[k] = es.eigenvalues()[c];
  }
  if (r.determinant() < 0) {  // a reflection: flip the axis least aligned with its own
    int k = 0;
    for (int q = 1; q < 3; ++q)
      if (std::fabs(r(q, q)) < std::fabs(r(k, k))) k = q;
    r.col(k) = -r.col(k);
  }
  out.moments = bt(moments[0], moments[1], moments[2]);
  const Eigen::Matrix3d a = r.transpose();  // v_body = r^T v_chassis
  out.axes.setValue(static_cast<btScalar>(a(0, 0)), static_cast<btScalar>(a(0, 1)), static_cast<btScalar>(a(0, 2)),
                    static_cast<btScalar>(a(1, 0)), static_cast<btScalar>(a(1, 1)), static_cast<btScalar>(a(1, 2)),
                    static_cast<btScalar>(a(2, 0)), static_cast<btScalar>(a(2, 1)), static_cast<btScalar>(a(2, 2)));
  out.rotated = true;
  return out;
}

}  // namespace

std::string to_string(SimStatus s) {
  switch (s) {
    case SimStatus::kRunning: return "running";
    case SimStatus::kTippedOver: return "tipped_over";
    case SimStatus::kCollision: return "collision";
    case SimStatus::kTerrainCollision: return "terrain_collision";
    case SimStatus::kHighCentred: return "high_centred";
    case SimStatus::kStuck: return "stuck";
    case SimStatus::kOutOfMap: return "out_of_map";
    case SimStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

void SimConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  v.number("physics_hz", physics_hz, closed("Hz", 60, 20000, "fixed physics step rate"));
  v.number("tip_angle_deg", tip_angle_deg,
           {"deg", 0, 90, "tilt from level beyond which the robot has tipped over", true, true});
  // Durations within an hour (an episode's own limit), the local map at most 50 m at
  // cells of at least 1 cm: the map and its lattice are allocated from these.
  v.number("tip_hold_s", tip_hold_s,
           above("s", 0, 3600, "centre of mass beyond a tip edge, the other wheels lifted, this long = tipped over"));
  v.number("wheels_off_s", wheels_off_s,
           above("s", 0, 3600, "a side's or end's wheels off the ground this long, the body on the terrain = high-centred"));
  v.number("terrain_contact_s", terrain_contact_s,
           above("s", 0, 3600, "the body on the terrain this long with every side's wheels down = terrain collision"));
  v.number("stuck_window_s", stuck_window_s, above("s", 0, 3600, "window over which progress is measured"));
  v.number("stuck_progress_m", stuck_progress_m,
           closed("m", 0, 1000, "less planar progress than this over the window = stuck"));
  v.number("map_size_m", map_size_m, closed("m", 0.02, 50, "side of the square local map (>= 2 cells)"));
  v.number("map_resolution_m", map_resolution_m, closed("m", 0.01, 1, "local map cell size"));
  v.number("map_noise_m", map_noise_m, closed("m", 0, 10, "std dev of the noise added to each mapped height"));
  v.number("imu_noise_rad", imu_noise_rad, closed("rad", 0, 1, "std dev of the noise on sensed roll, pitch, yaw"));
  v.count64("seed", seed, closed("", 0, 1.8446744073709552e19, "seed of the sensor noise stream"));
}

void SimConfig::validate(const std::string& file) const {
  settings::validate(settings::of(*this), file, "sim.");
  if (!(map_size_m >= 2.0 * map_resolution_m)) {
    std::ostringstream s;
    s << "= " << map_size_m << ": must be >= 2 * map_resolution_m";
    throw InputError(file, "sim.map_size_m", s.str());
  }
}

struct Simulation::Impl {
  SimConfig cfg;
  RobotSpec robot;
  std::string world_file;
  Heightfield ground;
  std::vector<Tree> trees;
  GroundContact contact;
  double dt = 0.0;
  // Bullet works in single precision, so it runs in a frame centred on the terrain's
  // bounding box: world = bullet + offset.
  double off_x = 0.0, off_y = 0.0, off_z = 0.0;
  double ray_top = 0.0, ray_bottom = 0.0;  // [m] bullet frame z range of map rays

  std::vector<float> heights;  // the terrain shape reads this array; it must outlive it
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> dworld;
  std::unique_ptr<btHeightfieldTerrainShape> terrain_shape;
  std::shared_ptr<btTriangleInfoMap> edge_info;  // shared_edge_info(): read-only, shared
  std::unique_ptr<btRigidBody> terrain_body;
  std::vector<std::unique_ptr<btCylinderShapeZ>> tree_shapes;
  std::vector<std::unique_ptr<btRigidBody>> tree_bodies;
  std::unique_ptr<btBoxShape> box_shape;
  std::unique_ptr<btCompoundShape> chassis_shape;
  std::unique_ptr<btRigidBody> chassis;
  // The chassis frame (x forward, y left, z up) in the rigid body's principal frame;
  // identity and unused unless the inertia has products (principal_inertia()).
  btMatrix3x3 chassis_axes = btMatrix3x3::getIdentity();
  bool principal_rotated = false;
  std::unique_ptr<FilteredVehicleRaycaster> raycaster;
  std::unique_ptr<SkidSteerVehicle> vehicle;

  // Drive state.
  double cmd_v = 0.0, cmd_w = 0.0;  // held command
  double ref_v = 0.0, ref_w = 0.0;  // after the acceleration limits
  double wheel_left = 0.0, wheel_right = 0.0;  // [m/s] motor surface speeds

  // Time and events.
  std::int64_t steps = 0;
  std::optional<SimEvent> event;
  std::array<double, 4> pair_off_s{};  // left, right, front, rear pairs off the ground, the body on it [s]
  double tip_s = 0.0;                  // [s] centre of mass beyond a tip edge, that edge's opposite wheels lifted
  double touch_s = 0.0;                // [s] body on the terrain with every pair down
  struct Sample {
    double t, x, y, yaw;
  };
  std::deque<Sample> progress;  // while commanded
  double yaw_unwrapped = 0.0, last_yaw = 0.0;
  std::int64_t progress_stride = 1;

  // Sensing.
  Rng imu_rng, map_rng;
  GridGeometry lattice;           // map lattice over the whole world
  std::vector<float> map_cache;   // ray-cast height per lattice point, NaN until cast
  double max_tree_top = -std::numeric_limits<double>::infinity();
  std::vector<double> tree_tops;  // [m] world z of each trunk's top

  Impl(const World& world, const RobotSpec& spec, const SimConfig& config, const Pose2& start);
  ~Impl();
  void build_terrain();
  void build_trees();
  void build_robot(const Pose2& start);
  void check_start(const Pose2& start) const;
  void drive(double step);
  void detect_events();
  void raise(SimStatus s, const std::string& detail) {
    if (!event) event = SimEvent{s, static_cast<double>(steps) * dt, detail};
  }
  SimState truth() const;
  // The chassis frame in the (Bullet) world: the rigid body's own, rotated back from
  // its principal frame. Everything the robot reports, and the tyres' directions, use it.
  btTransform chassis_frame() const {
    const btTransform& body = chassis->getCenterOfMassTransform();
    return principal_rotated ? btTransform(body.getBasis() * chassis_axes, body.getOrigin()) : body;
  }
  double cast_height(double x, double y) const;  // world frame
  double time() const { return static_cast<double>(steps) * dt; }
};

Simulation::Impl::Impl(const World& world, const RobotSpec& spec, const SimConfig& config, const Pose2& start)
    : cfg(config),
      robot(spec),
      world_file(world.file),
      ground(world.ground),
      trees(world.trees),
      contact(world.contact),
      imu_rng(Rng::mix(config.seed, 0x494d55)),
      map_rng(Rng::mix(config.seed, 0x4d4150)) {
  cfg.validate();
  contact.validate(world.file);
  if (ground.empty() || ground.nx() < 2 || ground.ny() < 2)
    throw InputError(world.file, "terrain", "the world has no ground heightfield");
  if (!std::isfinite(start.yaw)) throw InputError(world.file, "start", "yaw is not finite");
  check_start(start);
  dt = 1.0 / cfg.physics_hz;
  progress_stride = std::max<std::int64_t>(1, std::llround(0.05 / dt));

  collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  dworld = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                     collision_config.get());
  dworld->setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity)));
  build_terrain();
  build_trees();
  build_robot(start);

  const auto& g = ground.geometry();
  const int n = static_cast<int>(std::floor(g.size_x() / cfg.map_resolution_m + 1e-9)) + 1;
  const int m = static_cast<int>(std::floor(g.size_y() / cfg.map_resolution_m + 1e-9)) + 1;
  lattice = GridGeometry{g.origin_x, g.origin_y, cfg.map_resolution_m, n, m};
}

Simulation::Impl::~Impl() {
  if (dworld) {
    if (vehicle) dworld->removeAction(vehicle.get());
    if (chassis) dworld->removeRigidBody(chassis.get());
    for (auto& t : tree_bodies) dworld->removeRigidBody(t.get());
    if (terrain_body) dworld->removeRigidBody(terrain_body.get());
  }
  vehicle.reset();
  raycaster.reset();
  chassis.reset();
  tree_bodies.clear();
  terrain_body.reset();
  dworld.reset();
}

void Simulation::Impl::check_start(const Pose2& start) const {
  World probe;  // check_position needs only the ground, the trees and the file
  probe.file = world_file;
  probe.ground = ground;
  probe.trees = trees;
  probe.check_position(start.x, start.y, 0.0, "start");
  // The body rectangle must not overlap a trunk either.
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  const double hl = robot.body_length / 2, hw = std::max(robot.body_width, robot.track + robot.wheel_width) / 2;
  for (const auto& t : trees) {
    const double dx = t.x - start.x, dy = t.y - start.y;
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    const double ex = std::max(0.0, std::fabs(lx) - hl), ey = std::max(0.0, std::fabs(ly) - hw);
    if (ex * ex + ey * ey < t.radius * t.radius) {
      std::ostringstream m;
      m << "the robot at (" << start.x << ", " << start.y << ", " << start.yaw << ") overlaps the tree at (" << t.x
        << ", " << t.y << ")";
      throw InputError(world_file, "start", m.str());
    }
  }
}

void Simulation::Impl::build_terrain() {
  const auto& g = ground.geometry();
  const double zmin = ground.z_min(), zmax = ground.z_max();
  off_x = g.origin_x + g.size_x() / 2;
  off_y = g.origin_y + g.size_y() / 2;
  off_z = (zmin + zmax) / 2;
  heights.resize(ground.data().size());
  for (std::size_t k = 0; k < heights.size(); ++k) heights[k] = static_cast<float>(ground.data()[k] - off_z);
  // The shape centres itself on its bounding box; a symmetric pad keeps that centre
  // at off_z and gives a flat world a non-degenerate box.
  const double half = (zmax - zmin) / 2 + 0.01;
  terrain_shape = std::make_unique<btHeightfieldTerrainShape>(g.nx, g.ny, heights.data(), static_cast<btScalar>(-half),
                                                              static_cast<btScalar>(half), 2, false);
  terrain_shape->setLocalScaling(bt(g.resolution, g.resolution, 1.0));
  edge_info = shared_edge_info(*terrain_shape, heights, g.nx, g.ny, static_cast<float>(half),
                               static_cast<float>(g.resolution));
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, terrain_shape.get());
  // A body sliding on the ground: Bullet multiplies the two bodies' coefficients, and
  // the chassis has 1, so this is the ground's (across the wheels, the lower one on soil).
  info.m_friction = static_cast<btScalar>(std::min(contact.mu_longitudinal, contact.mu_lateral));
  terrain_body = std::make_unique<btRigidBody>(info);
  terrain_body->setCollisionFlags(terrain_body->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT |
                                  btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  terrain_body->setUserIndex(-1);
  gContactAddedCallback = adjust_internal_edges;
  dworld->addRigidBody(terrain_body.get(), kGroupTerrain, kGroupRobot | kGroupRay);
  ray_top = zmax - off_z + 1.0;
  ray_bottom = zmin - off_z - 1.0;
}

void Simulation::Impl::build_trees() {
  for (std::size_t k = 0; k < trees.size(); ++k) {
    const Tree& t = trees[k];
    // The trunk reaches from below the lowest ground under it to `height` above the
    // ground at its axis (as World::mapped_heights burns it in).
    const double base = ground.height(t.x, t.y);
    double low = base;
    for (int q = 0; q < 8; ++q)
      low = std::min(low, ground.height(t.x + t.radius * std::cos(q * M_PI / 4), t.y + t.radius * std::sin(q * M_PI / 4)));
    const double bottom = low - 0.5, top = base + t.height;
    max_tree_top = std::max(max_tree_top, top);
    tree_tops.push_back(top);
    auto shape = std::make_unique<btCylinderShapeZ>(bt(t.radius, t.radius, (top - bottom) / 2));
    // Bullet rounds a cylinder's rim by its collision margin (4 cm by default);
    // the map's rays would see a trunk top that droops towards its edge.
    shape->setMargin(btScalar(0.001));
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get());
    info.m_startWorldTransform.setOrigin(bt(t.x - off_x, t.y - off_y, (top + bottom) / 2 - off_z));
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(static_cast<int>(k));
    dworld->addRigidBody(body.get(), kGroupTree, kGroupRobot | kGroupRay);
    tree_shapes.push_back(std::move(shape));
    tree_bodies.push_back(std::move(body));
  }
  if (!trees.empty()) ray_top = std::max(ray_top, max_tree_top - off_z + 1.0);
}

void Simulation::Impl::build_robot(const Pose2& start) {
  const double a = robot.wheelbase / 2, b = robot.track / 2;
  const double mass = robot.total_mass();
  const RobotSpec::Sim& p = robot.sim;
  // The body box spans ground_clearance..body_height above flat ground; the centre
  // of mass sits at com_height (a parameter, the paper's h), so the box is offset.
  const double box_h = robot.body_height - robot.ground_clearance;
  const double box_centre = (robot.body_height + robot.ground_clearance) / 2 - robot.com_height;
  // The rigid body's frame is the inertia's principal frame (RobotSpec::chassis_inertia():
  // the URDF's tensor or a box's); what sits on the chassis, the body box and the wheels,
  // is placed in it through chassis_axes, so that a rotated principal frame turns neither.
  const PrincipalInertia principal = principal_inertia(robot.chassis_inertia());
  chassis_axes = principal.axes;
  principal_rotated = principal.rotated;
  const auto in_body = [&](const btVector3& chassis_vec) {
    return principal_rotated ? chassis_axes * chassis_vec : chassis_vec;
  };
  box_shape = std::make_unique<btBoxShape>(bt(robot.body_length / 2, robot.body_width / 2, box_h / 2));
  chassis_shape = std::make_unique<btCompoundShape>();
  btTransform child;
  child.setIdentity();
  child.setOrigin(in_body(bt(0, 0, box_centre)));
  if (principal_rotated) child.setBasis(chassis_axes);
  chassis_shape->addChildShape(child, box_shape.get());

  // Spawn on the ground plane through the four wheel contacts, at the static
  // suspension compression, so the robot starts at rest.
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  const std::array<std::array<double, 2>, 4> corners{{{a, b}, {a, -b}, {-a, b}, {-a, -b}}};
  std::array<btVector3, 4> ground_pt;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> gp;
  for (std::size_t k = 0; k < 4; ++k) {
    const double x = start.x + c * corners[k][0] - s * corners[k][1];
    const double y = start.y + s * corners[k][0] + c * corners[k][1];
    gp[k] = Eigen::Vector3d(x, y, ground.height(x, y));
    centre += gp[k] / 4.0;
  }
  Eigen::Vector3d nrm = (gp[0] - gp[3]).cross(gp[1] - gp[2]);
  if (nrm.z() < 0) nrm = -nrm;
  nrm.normalize();
  Eigen::Vector3d fwd(c, s, 0.0);
  fwd = (fwd - nrm * nrm.dot(fwd)).normalized();
  const Eigen::Vector3d left = nrm.cross(fwd);
  const Eigen::Vector3d com = centre + nrm * robot.com_height;
  btMatrix3x3 basis(static_cast<btScalar>(fwd.x()), static_cast<btScalar>(left.x()), static_cast<btScalar>(nrm.x()),
                    static_cast<btScalar>(fwd.y()), static_cast<btScalar>(left.y()), static_cast<btScalar>(nrm.y()),
                    static_cast<btScalar>(fwd.z()), static_cast<btScalar>(left.z()), static_cast<btScalar>(nrm.z()));
  btTransform pose(basis, bt(com.x() - off_x, com.y() - off_y, com.z() - off_z));
  if (principal_rotated) pose.setBasis(basis * chassis_axes.transpose());  // the body's frame: chassis * axes^T

  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), nullptr, chassis_shape.get(),
                                                principal.moments);
  info.m_startWorldTransform = pose;
  info.m_friction = 1;
  chassis = std::make_unique<btRigidBody>(info);
  chassis->setActivationState(DISABLE_DEACTIVATION);
  chassis->setUserIndex(-2);
  dworld->addRigidBody(chassis.get(), kGroupRobot, kGroupTerrain | kGroupTree);

  raycaster = std::make_unique<FilteredVehicleRaycaster>(dworld.get());
  btRaycastVehicle::btVehicleTuning tuning;
  tuning.m_suspensionStiffness = static_cast<btScalar>(p.suspension_stiffness);
  tuning.m_suspensionCompression = static_cast<btScalar>(p.suspension_compression);
  tuning.m_suspensionDamping = static_cast<btScalar>(p.suspension_damping);
  tuning.m_maxSuspensionTravelCm = static_cast<btScalar>(p.max_suspension_travel * 100.0);
  tuning.m_maxSuspensionForce = static_cast<btScalar>(mass * kGravity * 20.0);
  TyreModel tyre;
  tyre.mu_long = contact.mu_longitudinal;
  tyre.mu_lat = contact.mu_lateral;
  tyre.stick_length = p.friction_stick_length;
  tyre.damping_ratio = p.friction_damping_ratio;
  tyre.relaxation_length = p.tyre_relaxation_length;
  tyre.peak_force = p.wheel_peak_torque / robot.wheel_radius;
  tyre.peak_power = p.wheel_peak_power;
  tyre.gravity = kGravity;
  vehicle = std::make_unique<SkidSteerVehicle>(tuning, chassis.get(), raycaster.get(), tyre);
  if (principal_rotated) vehicle->set_chassis_axes(chassis_axes);
  vehicle->setCoordinateSystem(1, 2, 0);  // right = y, up = z, forward = x
  // Hard points: the wheel bottom lies com_height below the centre of mass when
  // each spring carries a quarter of the weight (compression g / (4 k)).
  const double static_compression = kGravity / (4.0 * p.suspension_stiffness);
  const double hard_z = -robot.com_height + robot.wheel_radius + p.suspension_rest_length - static_compression;
  for (std::size_t k = 0; k < 4; ++k) {
    // Bullet's "chassis space" is the rigid body's frame.
    btWheelInfo& w = vehicle->addWheel(in_body(bt(corners[k][0], corners[k][1], hard_z)), in_body(btVector3(0, 0, -1)),
                                       in_body(btVector3(0, -1, 0)), static_cast<btScalar>(p.suspension_rest_length),
                                       static_cast<btScalar>(robot.wheel_radius), tuning, k < 2);
    w.m_rollInfluence = 1.0;  // < 1 hides the roll moment and the robot would not tip below ~54 deg
  }
  {
    const Eigen::Vector3d g(0.0, 0.0, -kGravity);
    const double gn = -g.dot(nrm);
    vehicle->preload_tyres(g.dot(fwd) / gn, g.dot(left) / gn);
  }
  dworld->addAction(vehicle.get());
  for (int i = 0; i < vehicle->getNumWheels(); ++i) vehicle->updateWheelTransform(i, false);
  last_yaw = std::atan2(basis[1][0], basis[0][0]);
}

void Simulation::Impl::drive(double step) {
  const double dv = robot.max_accel * step, dw = robot.max_yaw_accel * step;
  ref_v += std::clamp(cmd_v - ref_v, -dv, dv);
  ref_w += std::clamp(cmd_w - ref_w, -dw, dw);
  // The firmware's mixing of a differential drive: no yaw feedback in the motor layer
  // (that is the tracker's job), each wheel within the motors' top speed, both scaled
  // together so that the commanded curvature holds.
  const double spread = robot.sim.track_factor * ref_w * robot.track / 2;
  double tl = ref_v - spread, tr_ = ref_v + spread;
  const double peak = std::max(std::fabs(tl), std::fabs(tr_));
  if (peak > robot.sim.max_wheel_speed) {
    tl *= robot.sim.max_wheel_speed / peak;
    tr_ *= robot.sim.max_wheel_speed / peak;
  }
  // First-order speed loop, discretised exactly so its response is the same at any step.
  const double alpha = 1.0 - std::exp(-step / robot.sim.drive_time_constant);
  wheel_left += (tl - wheel_left) * alpha;
  wheel_right += (tr_ - wheel_right) * alpha;
  vehicle->set_wheel_speeds(wheel_left, wheel_right);
}

SimState Simulation::Impl::truth() const {
  SimState st;
  st.t = time();
  const btTransform tr = chassis_frame();
  const btMatrix3x3& R = tr.getBasis();
  const btVector3& o = tr.getOrigin();
  st.pose.x = static_cast<double>(o.x()) + off_x;
  st.pose.y = static_cast<double>(o.y()) + off_y;
  st.z = static_cast<double>(o.z()) + off_z;
  // ZYX (yaw, pitch, roll) Euler angles of the body frame, as an attitude filter reports.
  st.yaw = std::atan2(static_cast<double>(R[1][0]), static_cast<double>(R[0][0]));
  st.pitch = std::asin(std::clamp(-static_cast<double>(R[2][0]), -1.0, 1.0));
  st.roll = std::atan2(static_cast<double>(R[2][1]), static_cast<double>(R[2][2]));
  st.pose.yaw = st.yaw;
  // Bullet adds gravity at the start of a step and the wheel forces cancel it at the
  // end, so the stored velocity of a robot at rest is -g*dt; the velocity the next
  // position update uses is the stored one plus g*dt.
  const btVector3 lin = chassis->getLinearVelocity() + dworld->getGravity() * static_cast<btScalar>(dt);
  st.v = lin.dot(R.getColumn(0));
  st.omega = chassis->getAngularVelocity().z();
  st.cmd_v = cmd_v;
  st.cmd_omega = cmd_w;
  for (int i = 0; i < 4; ++i)
    st.wheel_contact[static_cast<std::size_t>(i)] = vehicle->getWheelInfo(i).m_raycastInfo.m_isInContact;
  return st;
}

void Simulation::Impl::detect_events() {
  const btTransform tr = chassis_frame();
  const btVector3& o = tr.getOrigin();
  if (!finite3(o) || !finite3(chassis->getLinearVelocity()) || !finite3(chassis->getAngularVelocity()) ||
      !std::isfinite(tr.getBasis()[2][2])) {
    raise(SimStatus::kNumericalFailure, "non-finite robot state");
    return;
  }
  const SimState st = truth();
  if (!ground.contains(st.pose.x, st.pose.y) || st.z < ground.z_min() - 2.0) {
    raise(SimStatus::kOutOfMap, "robot at (" + fmt(st.pose.x) + ", " + fmt(st.pose.y) + ") left the map");
    return;
  }
  const double tilt = std::acos(std::clamp(static_cast<double>(tr.getBasis()[2][2]), -1.0, 1.0));
  if (tilt > cfg.tip_angle_deg * kDeg) {
    raise(SimStatus::kTippedOver, "tilt " + fmt(tilt / kDeg, 1) + " deg > " + fmt(cfg.tip_angle_deg, 1) + " deg");
    return;
  }
  // Wheel pairs: left, right, front, rear. A wheel bears on the ground when it carries
  // at least 2 % of its static share of the weight: one hanging in droop, touching
  // with an unloaded spring, holds nothing up.
  static constexpr std::array<std::array<int, 2>, 4> kPairs{{{0, 2}, {1, 3}, {0, 1}, {2, 3}}};
  static constexpr std::array<const char*, 4> kPairName{"left", "right", "front", "rear"};
  std::array<bool, 4> bears{};
  const double share = 0.02 * robot.total_mass() * kGravity / 4.0;
  for (int i = 0; i < 4; ++i) {
    const btWheelInfo& w = vehicle->getWheelInfo(i);
    bears[static_cast<std::size_t>(i)] = w.m_raycastInfo.m_isInContact && w.m_wheelsSuspensionForce > share;
  }
  std::array<bool, 4> pair_off{};
  for (std::size_t p = 0; p < 4; ++p)
    pair_off[p] = !bears[static_cast<std::size_t>(kPairs[p][0])] && !bears[static_cast<std::size_t>(kPairs[p][1])];
  // Capsizing: the vertical through the centre of mass meets the wheels' contact plane
  // outside the support rectangle (the static tip angle about that edge is passed)
  // while the wheels on the far side have lifted. A robot that slides with all four
  // wheels down is not tipping, however steep the slope.
  {
    const btVector3 down = tr.getBasis().transpose() * btVector3(0, 0, -1);  // body frame
    const double a = robot.wheelbase / 2, b = robot.track / 2, h = robot.com_height;
    bool over = false;
    std::string edge;
    double beyond = 0.0;
    if (down.z() < -1e-6) {
      const double px = h * down.x() / -down.z(), py = h * down.y() / -down.z();
      // (edge, the pair that lifts when the robot turns over it, distance beyond it)
      const std::array<std::tuple<const char*, std::size_t, double>, 4> edges{
          {{"front", 3, px - a}, {"rear", 2, -px - a}, {"left", 1, py - b}, {"right", 0, -py - b}}};
      for (const auto& [name, lifted, d] : edges)
        if (d > beyond && pair_off[lifted]) {
          over = true;
          edge = name;
          beyond = d;
        }
    }
    tip_s = over ? tip_s + dt : 0.0;
    if (tip_s > cfg.tip_hold_s) {
      raise(SimStatus::kTippedOver, "turned over the " + edge + " wheels: centre of mass " + fmt(beyond, 3) +
                                        " m beyond them for " + fmt(cfg.tip_hold_s, 2) + " s (tilt " +
                                        fmt(tilt / kDeg, 1) + " deg)");
      return;
    }
  }
  // The body against the terrain or a trunk: one pass over Bullet's contact manifolds.
  std::optional<btVector3> touch;
  const Tree* struck = nullptr;
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* b0 = man->getBody0();
    const btCollisionObject* b1 = man->getBody1();
    const btCollisionObject* other = b0 == chassis.get() ? b1 : (b1 == chassis.get() ? b0 : nullptr);
    if (!other) continue;
    const bool terrain = other == terrain_body.get();
    if (terrain ? touch.has_value() : (other->getUserIndex() < 0 || struck)) continue;
    for (int k = 0; k < man->getNumContacts(); ++k) {
      const btManifoldPoint& cp = man->getContactPoint(k);
      if (cp.getDistance() > btScalar(0.001)) continue;
      if (terrain) touch = b0 == other ? cp.getPositionWorldOnA() : cp.getPositionWorldOnB();
      else struck = &trees[static_cast<std::size_t>(other->getUserIndex())];
      break;
    }
  }
  if (touch) {
    // Formatted only for an event: the body may scrape for many steps.
    const auto at = [&] {
      return "(" + fmt(static_cast<double>(touch->x()) + off_x, 2) + ", " +
             fmt(static_cast<double>(touch->y()) + off_y, 2) + ", " + fmt(static_cast<double>(touch->z()) + off_z, 2) +
             ")";
    };
    bool lifted = false;
    for (std::size_t p = 0; p < 4; ++p) {
      lifted = lifted || pair_off[p];
      pair_off_s[p] = pair_off[p] ? pair_off_s[p] + dt : 0.0;
      if (pair_off_s[p] > cfg.wheels_off_s) {
        raise(SimStatus::kHighCentred, "the body rests on the terrain at " + at() + " with the " +
                                           std::string(kPairName[p]) + " wheels off the ground for " +
                                           fmt(cfg.wheels_off_s, 2) + " s");
        return;
      }
    }
    // With every side and end on the ground, the body presses on the terrain: a face
    // steeper than the approach angle or a step above the ground clearance.
    touch_s = lifted ? 0.0 : touch_s + dt;
    if (touch_s > cfg.terrain_contact_s) {
      raise(SimStatus::kTerrainCollision, "the body touched the terrain at " + at() + " for " +
                                              fmt(cfg.terrain_contact_s, 2) + " s with its wheels down");
      return;
    }
  } else {
    touch_s = 0.0;
    pair_off_s.fill(0.0);
  }
  if (struck) {
    raise(SimStatus::kCollision, "chassis touched the tree at (" + fmt(struck->x, 2) + ", " + fmt(struck->y, 2) + ")");
    return;
  }
  // Wheels against a trunk: the wheels are rays to Bullet, so test each wheel's
  // side-view rectangle (2 r long, wheel_width wide) against the trunk circles.
  const btVector3 fwd = tr.getBasis().getColumn(0), lat = tr.getBasis().getColumn(1);
  const double fx = fwd.x(), fy = fwd.y(), fn = std::hypot(fx, fy);
  for (int i = 0; i < 4; ++i) {
    const btWheelInfo& w = vehicle->getWheelInfo(i);
    if (const btCollisionObject* hit = vehicle->ground_object(i)) {
      if (hit->getUserIndex() >= 0) {
        const Tree& t = trees[static_cast<std::size_t>(hit->getUserIndex())];
        raise(SimStatus::kCollision, "a wheel climbed the tree at (" + fmt(t.x, 2) + ", " + fmt(t.y, 2) + ")");
        return;
      }
    }
    if (fn < 1e-6) continue;
    const btVector3 hp = chassis->getCenterOfMassTransform() * w.m_chassisConnectionPointCS;  // in the body's frame
    const btVector3 centre = hp - tr.getBasis().getColumn(2) * w.m_raycastInfo.m_suspensionLength;
    const double cx = static_cast<double>(centre.x()) + off_x, cy = static_cast<double>(centre.y()) + off_y;
    const double ux = fx / fn, uy = fy / fn;
    const double half_len = robot.wheel_radius, half_w = robot.wheel_width / 2 * std::hypot(lat.x(), lat.y());
    for (const auto& t : trees) {
      const double dx = t.x - cx, dy = t.y - cy;
      if (dx * dx + dy * dy > (t.radius + 0.5) * (t.radius + 0.5)) continue;
      const double lx = ux * dx + uy * dy, ly = -uy * dx + ux * dy;
      const double ex = std::max(0.0, std::fabs(lx) - half_len), ey = std::max(0.0, std::fabs(ly) - half_w);
      if (ex * ex + ey * ey < t.radius * t.radius) {
        raise(SimStatus::kCollision, "a wheel touched the tree at (" + fmt(t.x, 2) + ", " + fmt(t.y, 2) + ")");
        return;
      }
    }
  }
  // Stuck: little progress over the window while a motion is commanded. A pivot
  // turn counts its wheels' arc (yaw change times half the track) as progress.
  yaw_unwrapped += wrap_angle(st.yaw - last_yaw);
  last_yaw = st.yaw;
  if (cmd_v == 0.0 && cmd_w == 0.0) {
    progress.clear();
    return;
  }
  if (steps % progress_stride == 0) progress.push_back({st.t, st.pose.x, st.pose.y, yaw_unwrapped});
  while (progress.size() > 1 && st.t - progress[1].t >= cfg.stuck_window_s - 1e-9) progress.pop_front();
  if (!progress.empty() && st.t - progress.front().t >= cfg.stuck_window_s - 1e-9) {
    const Sample& s0 = progress.front();
    const double moved = std::max(std::hypot(st.pose.x - s0.x, st.pose.y - s0.y),
                                  std::fabs(yaw_unwrapped - s0.yaw) * robot.track / 2);
    if (moved < cfg.stuck_progress_m)
      raise(SimStatus::kStuck, "moved " + fmt(moved) + " m in " + fmt(cfg.stuck_window_s, 1) + " s while commanded");
  }
}

double Simulation::Impl::cast_height(double x, double y) const {
  const btVector3 from = bt(x - off_x, y - off_y, ray_top), to = bt(x - off_x, y - off_y, ray_bottom);
  btCollisionWorld::ClosestRayResultCallback cb(from, to);
  cb.m_collisionFilterGroup = kGroupRay;
  cb.m_collisionFilterMask = kGroupTerrain | kGroupTree;
  dworld->rayTest(from, to, cb);
  // A ray exactly along a triangle edge can slip through in float arithmetic;
  // the terrain model's own height is the same surface there.
  if (!cb.hasHit()) return ground.height(x, y);
  // A vertical ray can only meet a trunk on its flat top; Bullet's convex ray test
  // is good to millimetres there, the stored top is exact.
  const int tree = cb.m_collisionObject ? cb.m_collisionObject->getUserIndex() : -1;
  if (tree >= 0) return tree_tops[static_cast<std::size_t>(tree)];
  return static_cast<double>(cb.m_hitPointWorld.z()) + off_z;
}

Simulation::Simulation(const World& world, const RobotSpec& robot, const SimConfig& config, const Pose2& start)
    : impl_(std::make_unique<Impl>(world, robot, config, start)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::set_command(double v, double omega) {
  if (!std::isfinite(v)) v = 0.0;
  if (!std::isfinite(omega)) omega = 0.0;
  impl_->cmd_v = std::clamp(v, -impl_->robot.max_speed, impl_->robot.max_speed);
  impl_->cmd_w = std::clamp(omega, -impl_->robot.max_yaw_rate, impl_->robot.max_yaw_rate);
}

void Simulation::step() {
  Impl& s = *impl_;
  if (s.event) return;
  s.drive(s.dt);
  // maxSubSteps = 0: Bullet takes exactly one step of dt, with no interpolation.
  s.dworld->stepSimulation(static_cast<btScalar>(s.dt), 0, static_cast<btScalar>(s.dt));
  ++s.steps;
  s.detect_events();
}

void Simulation::run_until(double t) {
  const auto target = static_cast<std::int64_t>(std::ceil(t / impl_->dt - 1e-9));
  while (!impl_->event && impl_->steps < target) step();
}

double Simulation::time() const { return impl_->time(); }
double Simulation::dt() const { return impl_->dt; }
SimState Simulation::state() const { return impl_->truth(); }

SimState Simulation::sensed_state() {
  SimState st = impl_->truth();
  const double sd = impl_->cfg.imu_noise_rad;
  if (sd > 0.0) {
    st.roll += impl_->imu_rng.normal(0.0, sd);
    st.pitch += impl_->imu_rng.normal(0.0, sd);
    st.yaw = wrap_angle(st.yaw + impl_->imu_rng.normal(0.0, sd));
    st.pose.yaw = st.yaw;
  }
  return st;
}

Heightfield Simulation::local_map() {
  Impl& s = *impl_;
  const GridGeometry& L = s.lattice;
  if (s.map_cache.empty())
    s.map_cache.assign(static_cast<std::size_t>(L.nx) * static_cast<std::size_t>(L.ny),
                       std::numeric_limits<float>::quiet_NaN());
  const SimState st = s.truth();
  const int half = static_cast<int>(std::floor(s.cfg.map_size_m / (2.0 * L.resolution) + 1e-9));
  const int ci = std::clamp(L.nearest_i(st.pose.x), 0, L.nx - 1), cj = std::clamp(L.nearest_j(st.pose.y), 0, L.ny - 1);
  const int i0 = std::max(0, ci - half), i1 = std::min(L.nx - 1, ci + half);
  const int j0 = std::max(0, cj - half), j1 = std::min(L.ny - 1, cj + half);
  GridGeometry g{L.x_of(i0), L.y_of(j0), L.resolution, i1 - i0 + 1, j1 - j0 + 1};
  std::vector<double> h(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  // The scene is static, so a lattice point is ray cast once and then served from
  // the cache; a moving map casts only the strip it newly uncovers.
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      float& c = s.map_cache[static_cast<std::size_t>(j) * static_cast<std::size_t>(L.nx) + static_cast<std::size_t>(i)];
      if (std::isnan(c)) c = static_cast<float>(s.cast_height(L.x_of(i), L.y_of(j)) - s.off_z);
      double z = static_cast<double>(c) + s.off_z;
      if (s.cfg.map_noise_m > 0.0) z += s.map_rng.normal(0.0, s.cfg.map_noise_m);
      h[static_cast<std::size_t>(j - j0) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(i - i0)] = z;
    }
  return Heightfield(g, std::move(h), "<local map>");
}

const std::optional<SimEvent>& Simulation::event() const { return impl_->event; }
Eigen::Matrix3d Simulation::chassis_inertia_world() const {
  const btMatrix3x3& inv = impl_->chassis->getInvInertiaTensorWorld();
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = static_cast<double>(inv[r][c]);
  return m.inverse();
}

const SimConfig& Simulation::config() const { return impl_->cfg; }
const RobotSpec& Simulation::robot() const { return impl_->robot; }

}  // namespace capbench
