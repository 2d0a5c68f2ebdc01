#include "robot_urdf.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>

#include "capbench/worlds/content_hash.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

void UrdfSource::fields(settings::Visitor& v) {
  using settings::described;
  v.text("urdf", file, described("URDF file of the robot's geometry and mass, relative to the robot file"));
  v.text("urdf_base_link", base_link, described("the URDF's chassis link (default: base_link, else the root link)"));
  v.group("urdf_wheels", [this](settings::Visitor& q) {
    const auto doc = described("wheel joint (default: the joints named *wheel*, by position)");
    q.text("front_left", wheels.front_left, doc);
    q.text("front_right", wheels.front_right, doc);
    q.text("rear_left", wheels.rear_left, doc);
    q.text("rear_right", wheels.rear_right, doc);
  });
}

namespace {

// How far the four wheels may stray from one rectangle, one height and one radius [m]:
// the simulator has exactly that.
constexpr double kTolerance = 2e-3;

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// liburdfdom reports through console_bridge, which prints to stderr: its first error is
// kept for the one-line message instead. The handler is process-wide, hence the lock.
class FirstError : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
  }
  std::string first;
};

urdf::ModelInterfaceSharedPtr parse(const std::string& xml, const std::string& path) {
  static std::mutex m;
  const std::lock_guard<std::mutex> lock(m);
  FirstError errors;
  console_bridge::useOutputHandler(&errors);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (xml.find('<') == std::string::npos) throw InputError(path, "", "not a valid URDF: not XML");
  // The parser skips an element it cannot read (a box of two sizes, say) with an error
  // and goes on: that is a bad file too, or a body would lose a part unsaid.
  if (!model || !errors.first.empty()) {
    std::string why = !errors.first.empty() ? errors.first : thrown.empty() ? "unreadable" : thrown;
    // The parser's message, cut to one short line (it may quote the file).
    why = why.substr(0, why.find('\n'));
    if (why.size() > 120) why = why.substr(0, 117) + "...";
    throw InputError(path, "", "not a valid URDF: " + why);
  }
  return model;
}

Eigen::Isometry3d transform(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
  t.rotate(Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized());
  return t;
}

bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

bool rotating(const urdf::Joint& j) { return j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::REVOLUTE; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Model {
  urdf::ModelInterfaceSharedPtr urdf;
  std::string file;
  std::map<std::string, Eigen::Isometry3d> pose;  // every link in the base link's frame, joints at zero

  [[noreturn]] void fail(const std::string& field, const std::string& rule) const { throw InputError(file, field, rule); }
};

// Link poses from the root down (a joint's child frame is its origin at zero position),
// then re-expressed in the base link's frame.
void place_links(Model& m, const std::string& base) {
  std::vector<urdf::LinkConstSharedPtr> todo{m.urdf->getRoot()};
  m.pose[todo.front()->name] = Eigen::Isometry3d::Identity();
  while (!todo.empty()) {
    const urdf::LinkConstSharedPtr l = todo.back();
    todo.pop_back();
    for (const auto& j : l->child_joints) {
      const Eigen::Isometry3d t = m.pose[l->name] * transform(j->parent_to_joint_origin_transform);
      if (!finite(t)) m.fail("joint " + excerpt(j->name), "origin is not finite");
      m.pose[j->child_link_name] = t;
      if (const auto c = m.urdf->getLink(j->child_link_name)) todo.push_back(c);
    }
  }
  const Eigen::Isometry3d to_base = m.pose.at(base).inverse();
  for (auto& [name, t] : m.pose) t = to_base * t;
}

// The chassis: the base link and every link held to it by fixed joints.
std::set<std::string> chassis_links(const Model& m, const std::string& base) {
  std::set<std::string> out{base};
  std::vector<std::string> todo{base};
  while (!todo.empty()) {
    const urdf::LinkConstSharedPtr l = m.urdf->getLink(todo.back());
    todo.pop_back();
    if (!l) continue;
    std::vector<std::string> next;
    for (const auto& j : l->child_joints)
      if (j->type == urdf::Joint::FIXED) next.push_back(j->child_link_name);
    if (l->parent_joint && l->parent_joint->type == urdf::Joint::FIXED) next.push_back(l->parent_joint->parent_link_name);
    for (const auto& n : next)
      if (out.insert(n).second) todo.push_back(n);
  }
  return out;
}

std::string pick_base(const Model& m, const UrdfSource& src, const std::string& yaml) {
  if (!src.base_link.empty()) {
    if (!m.urdf->getLink(src.base_link))
      throw InputError(yaml, "urdf_base_link", "no link '" + excerpt(src.base_link) + "' in " + m.file);
    return src.base_link;
  }
  return m.urdf->getLink("base_link") ? "base_link" : m.urdf->getRoot()->name;
}

// The four wheel joints as front left, front right, rear left, rear right.
std::array<urdf::JointConstSharedPtr, 4> pick_wheels(const Model& m, const UrdfSource& src, const std::string& yaml) {
  const std::array<std::pair<const char*, const std::string*>, 4> named{{{"front_left", &src.wheels.front_left},
                                                                          {"front_right", &src.wheels.front_right},
                                                                          {"rear_left", &src.wheels.rear_left},
                                                                          {"rear_right", &src.wheels.rear_right}}};
  std::size_t given = 0;
  for (const auto& n : named) given += !n.second->empty();
  std::array<urdf::JointConstSharedPtr, 4> out;
  if (given > 0) {
    for (std::size_t k = 0; k < 4; ++k) {
      const std::string field = std::string("urdf_wheels.") + named[k].first;
      if (named[k].second->empty()) throw InputError(yaml, field, "missing: name all four wheel joints or none");
      const auto j = m.urdf->getJoint(*named[k].second);
      if (!j) throw InputError(yaml, field, "no joint '" + excerpt(*named[k].second) + "' in " + m.file);
      if (!rotating(*j)) m.fail("joint " + excerpt(j->name), "a wheel joint must be continuous or revolute");
      out[k] = j;
    }
    return out;
  }
  std::vector<urdf::JointConstSharedPtr> found;
  std::vector<urdf::LinkSharedPtr> links;
  m.urdf->getLinks(links);
  for (const auto& l : links)
    if (l->parent_joint && rotating(*l->parent_joint) && lower(l->parent_joint->name).find("wheel") != std::string::npos)
      found.push_back(l->parent_joint);
  std::string names;
  for (const auto& j : found) names += (names.empty() ? "" : ", ") + excerpt(j->name);
  const std::string seen = found.empty() ? "no" : std::to_string(found.size()) + " (" + names + ")";
  if (found.size() != 4)
    m.fail("wheel joints", "found " + seen +
                               " continuous or revolute joints named *wheel*: need four, one at each corner"
                               " (or name them in the robot file's urdf_wheels)");
  for (const auto& j : found) {
    const Eigen::Vector3d p = m.pose.at(j->child_link_name).translation();
    const std::size_t k = (p.x() > 0 ? 0 : 2) + (p.y() > 0 ? 0 : 1);
    if (out[k] || p.x() == 0 || p.y() == 0)
      m.fail("wheel joints", "found " + seen + " joints named *wheel*: need one at each corner (front left, front right, "
                             "rear left, rear right)");
    out[k] = j;
  }
  return out;
}

struct WheelShape {
  double radius = 0, width = 0;  // 0: not given
  bool found = false;
};

// The first cylinder or sphere of a wheel link's collisions, its axis along the axle.
WheelShape wheel_shape(const Model& m, const urdf::Link& link, const Eigen::Vector3d& axle) {
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const auto& g = *c->geometry;
    WheelShape s;
    if (g.type == urdf::Geometry::CYLINDER) {
      const auto& cyl = static_cast<const urdf::Cylinder&>(g);
      const Eigen::Vector3d axis = (m.pose.at(link.name) * transform(c->origin)).linear() * Eigen::Vector3d::UnitZ();
      if (!(std::fabs(axis.dot(axle)) > 0.99))
        m.fail("link " + excerpt(link.name), "the wheel's collision cylinder must lie along its axle");
      s = {cyl.radius, cyl.length, true};
    } else if (g.type == urdf::Geometry::SPHERE) {
      s = {static_cast<const urdf::Sphere&>(g).radius, 0.0, true};
    } else {
      continue;
    }
    if (!(s.radius > 0 && std::isfinite(s.radius)) || !(s.width >= 0 && std::isfinite(s.width)))
      m.fail("link " + excerpt(link.name), "the wheel's collision radius and length must be finite and > 0");
    return s;
  }
  return {};
}

double spread(const std::array<double, 4>& v) {
  return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
}

}  // namespace

UrdfRobot read_urdf_robot(const std::string& path, const UrdfSource& src, const std::string& yaml,
                          double wheel_radius, double wheel_width) {
  Model m;
  m.file = path;
  const std::string xml = read_input_file(path, "", kMaxTextFileBytes);
  m.urdf = parse(xml, path);
  UrdfRobot out;
  out.content_hash = content_digest(xml);  // of the bytes parsed, not of a later read
  out.name = m.urdf->getName();
  out.base_link = pick_base(m, src, yaml);
  place_links(m, out.base_link);
  const auto wheels = pick_wheels(m, src, yaml);

  // Wheels: centres, axles, shapes.
  std::array<Eigen::Vector3d, 4> centre;
  std::array<WheelShape, 4> shape;
  std::size_t shaped = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    const urdf::Joint& j = *wheels[k];
    out.wheel_joints.push_back(j.name);
    const Eigen::Isometry3d& t = m.pose.at(j.child_link_name);
    centre[k] = t.translation();
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!axis.allFinite() || axis.norm() == 0) m.fail("joint " + excerpt(j.name), "axis is not a direction");
    const Eigen::Vector3d axle = t.linear() * axis.normalized();
    if (!(std::fabs(axle.y()) > 0.99))
      m.fail("joint " + excerpt(j.name), "a wheel's axle must point along the base link's y axis (left)");
    shape[k] = wheel_shape(m, *m.urdf->getLink(j.child_link_name), axle);
    shaped += shape[k].found;
  }
  if (shaped != 0 && shaped != 4)
    m.fail("wheel joints", "some wheel links have a cylinder or sphere collision and some not: give all four or none");
  const auto at = [&](auto f) {
    std::array<double, 4> v{};
    for (std::size_t k = 0; k < 4; ++k) v[k] = f(k);
    return v;
  };
  if (spread(at([&](std::size_t k) { return centre[k].z(); })) > kTolerance)
    m.fail("wheel joints", "the four wheel centres are not at one height in the base link's frame");
  const double track_front = centre[0].y() - centre[1].y(), track_rear = centre[2].y() - centre[3].y();
  const double base_left = centre[0].x() - centre[2].x(), base_right = centre[1].x() - centre[3].x();
  if (std::fabs(track_front - track_rear) > kTolerance || std::fabs(base_left - base_right) > kTolerance)
    m.fail("wheel joints", "the wheel centres are not a rectangle (front track " + num(track_front) + " m, rear " +
                               num(track_rear) + " m; wheelbase left " + num(base_left) + " m, right " +
                               num(base_right) + " m)");
  out.values["track"] = (track_front + track_rear) / 2;
  out.values["wheelbase"] = (base_left + base_right) / 2;
  if (shaped == 4) {
    if (spread(at([&](std::size_t k) { return shape[k].radius; })) > kTolerance)
      m.fail("wheel joints", "the wheels' collision radii differ: the simulator has one radius");
    wheel_radius = (shape[0].radius + shape[1].radius + shape[2].radius + shape[3].radius) / 4;
    out.values["wheel_radius"] = wheel_radius;
    if (shape[0].width > 0) {
      wheel_width = (shape[0].width + shape[1].width + shape[2].width + shape[3].width) / 4;
      out.values["wheel_width"] = wheel_width;
    }
  }
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (const auto& c : centre) middle += c / 4.0;
  const double ground = middle.z() - wheel_radius;  // the contact plane in the base link's frame

  // Body box: the chassis's collision boxes, widened over the wheels (RobotSpec's body
  // is the footprint over the wheels, as the Scout's datasheet size is).
  Eigen::AlignedBox3d body;
  for (const std::string& name : chassis_links(m, out.base_link)) {
    const auto l = m.urdf->getLink(name);
    if (!l) continue;
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::BOX) continue;
      const urdf::Vector3& d = static_cast<const urdf::Box&>(*c->geometry).dim;
      const Eigen::Vector3d half(d.x / 2, d.y / 2, d.z / 2);
      if (!half.allFinite() || !(half.minCoeff() > 0)) m.fail("link " + excerpt(name), "a collision box needs sizes > 0");
      const Eigen::Isometry3d t = m.pose.at(name) * transform(c->origin);
      for (int corner = 0; corner < 8; ++corner)
        body.extend(t * Eigen::Vector3d(corner & 1 ? half.x() : -half.x(), corner & 2 ? half.y() : -half.y(),
                                        corner & 4 ? half.z() : -half.z()));
    }
  }
  if (!body.isEmpty()) {
    for (const auto& c : centre) {
      body.extend(Eigen::Vector3d(c.x() - wheel_radius, c.y() - wheel_width / 2, body.min().z()));
      body.extend(Eigen::Vector3d(c.x() + wheel_radius, c.y() + wheel_width / 2, body.min().z()));
    }
    if (!(body.min().z() > ground))
      m.fail("link " + excerpt(out.base_link), "the chassis's collision boxes reach below the wheels' contact plane");
    out.values["body_length"] = body.sizes().x();
    out.values["body_width"] = body.sizes().y();
    out.values["body_height"] = body.max().z() - ground;
    out.values["ground_clearance"] = body.min().z() - ground;
  }

  // Mass, centre of mass and inertia of every link together.
  double mass = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  std::vector<urdf::LinkSharedPtr> links;
  m.urdf->getLinks(links);
  for (const auto& l : links) {
    if (!l->inertial) continue;
    const double mk = l->inertial->mass;
    const Eigen::Vector3d c = m.pose.at(l->name) * transform(l->inertial->origin).translation();
    if (!(std::isfinite(mk) && mk >= 0) || !c.allFinite())
      m.fail("link " + excerpt(l->name), "inertial mass and origin must be finite, the mass >= 0");
    mass += mk;
    moment += mk * c;
  }
  if (mass > 0) {
    const Eigen::Vector3d com = moment / mass;
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (const auto& l : links) {
      if (!l->inertial) continue;
      const urdf::Inertial& in = *l->inertial;
      Eigen::Matrix3d ik;
      ik << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (!ik.allFinite()) m.fail("link " + excerpt(l->name), "inertia must be finite");
      const Eigen::Isometry3d t = m.pose.at(l->name) * transform(in.origin);
      const Eigen::Vector3d r = t.translation() - com;  // parallel axes
      inertia += t.linear() * ik * t.linear().transpose() +
                 in.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    out.values["mass"] = mass;
    out.values["com_height"] = com.z() - ground;
    out.inertia = {inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1), inertia(0, 2), inertia(1, 2)};
    out.com_offset = {com.x() - middle.x(), com.y() - middle.y()};
  }
  return out;
}

}  // namespace capbench
