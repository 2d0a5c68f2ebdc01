#include "capbench/render/geometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/Geometry>

namespace capbench::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

Rgb lerp(const Rgb& a, const Rgb& b, double t) {
  const float u = static_cast<float>(std::clamp(t, 0.0, 1.0));
  return {a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u};
}

// Indices 0, s, 2s, ... and always the last one, so the decimated mesh keeps the
// grid's full extent.
std::vector<int> decimated_indices(int n, int s) {
  std::vector<int> out;
  for (int i = 0; i < n - 1; i += s) out.push_back(i);
  out.push_back(n - 1);
  return out;
}

std::size_t decimated_triangles(const GridGeometry& g, int s) {
  const std::size_t cx = decimated_indices(g.nx, s).size() - 1;
  const std::size_t cy = decimated_indices(g.ny, s).size() - 1;
  return 2 * cx * cy;
}

// Any unit vector perpendicular to `n`.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(a).normalized();
}

}  // namespace

void Mesh::add_vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgb& c) {
  vertices.push_back({{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
                      {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
                      {c[0], c[1], c[2]}});
}

void Mesh::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  indices.push_back(a);
  indices.push_back(b);
  indices.push_back(c);
}

int terrain_stride(const GridGeometry& grid, int budget) {
  assert(budget >= 2);
  int s = 1;
  while (decimated_triangles(grid, s) > static_cast<std::size_t>(budget) && (s < grid.nx - 1 || s < grid.ny - 1)) ++s;
  return s;
}

Mesh terrain_mesh(const Heightfield& terrain, double hazard_slope_deg, int budget, const Style& style) {
  const GridGeometry& g = terrain.geometry();
  Mesh m;
  if (g.nx < 2 || g.ny < 2) return m;
  const int s = terrain_stride(g, budget);
  const std::vector<int> is = decimated_indices(g.nx, s);
  const std::vector<int> js = decimated_indices(g.ny, s);

  std::vector<double> slope_deg(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      slope_deg[static_cast<std::size_t>(j) * g.nx + i] = std::atan(terrain.sample_gradient(i, j).norm()) * 180.0 / kPi;

  const int half = s / 2;
  m.vertices.reserve(is.size() * js.size());
  for (std::size_t b = 0; b < js.size(); ++b) {
    const int j = js[b];
    for (std::size_t a = 0; a < is.size(); ++a) {
      const int i = is[a];
      double worst = 0.0;
      for (int jj = std::max(0, j - half); jj <= std::min(g.ny - 1, j + half); ++jj)
        for (int ii = std::max(0, i - half); ii <= std::min(g.nx - 1, i + half); ++ii)
          worst = std::max(worst, slope_deg[static_cast<std::size_t>(jj) * g.nx + ii]);
      const Rgb c = worst > hazard_slope_deg ? style.terrain_hazard
                                             : lerp(style.terrain_flat, style.terrain_steep, worst / hazard_slope_deg);
      // Normal of the decimated surface: central differences over its neighbours.
      const int i0 = is[a == 0 ? 0 : a - 1], i1 = is[std::min(a + 1, is.size() - 1)];
      const int j0 = js[b == 0 ? 0 : b - 1], j1 = js[std::min(b + 1, js.size() - 1)];
      const double dzdx = (terrain.at(i1, j) - terrain.at(i0, j)) / ((i1 - i0) * g.resolution);
      const double dzdy = (terrain.at(i, j1) - terrain.at(i, j0)) / ((j1 - j0) * g.resolution);
      m.add_vertex({g.x_of(i), g.y_of(j), terrain.at(i, j)}, Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized(), c);
    }
  }
  const auto w = static_cast<std::uint32_t>(is.size());
  m.indices.reserve(decimated_triangles(g, s) * 3);
  for (std::uint32_t b = 0; b + 1 < js.size(); ++b)
    for (std::uint32_t a = 0; a + 1 < w; ++a) {
      const std::uint32_t v00 = b * w + a, v10 = v00 + 1, v01 = v00 + w, v11 = v01 + 1;
      m.add_triangle(v00, v10, v11);
      m.add_triangle(v00, v11, v01);
    }
  return m;
}

void add_box(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation,
             const Eigen::Vector3d& half_extents, const Rgb& colour) {
  // One quad per face with its own normal, so faces are lit flat.
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const auto base = static_cast<std::uint32_t>(m.vertices.size());
      const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (const auto& c : corners) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p[axis] = sign * half_extents[axis];
        p[u] = c[0] * half_extents[u];
        p[v] = c[1] * half_extents[v];
        m.add_vertex(centre + rotation * p, rotation * n, colour);
      }
      if (sign > 0) {
        m.add_triangle(base, base + 1, base + 2);
        m.add_triangle(base, base + 2, base + 3);
      } else {
        m.add_triangle(base, base + 2, base + 1);
        m.add_triangle(base, base + 3, base + 2);
      }
    }
}

void add_frustum(Mesh& m, const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double length,
                 double radius_base, double radius_top, int segments, const Rgb& colour) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d e1 = perpendicular(a), e2 = a.cross(e1);
  const Eigen::Vector3d top = base + a * length;
  // Side: the normal tilts by the cone's half angle.
  const double tilt = (radius_base - radius_top) / length;
  const auto side0 = static_cast<std::uint32_t>(m.vertices.size());
  for (int k = 0; k <= segments; ++k) {
    const double t = 2.0 * kPi * k / segments;
    const Eigen::Vector3d r = std::cos(t) * e1 + std::sin(t) * e2;
    const Eigen::Vector3d n = (r + tilt * a).normalized();
    m.add_vertex(base + radius_base * r, n, colour);
    m.add_vertex(top + radius_top * r, n, colour);
  }
  for (int k = 0; k < segments; ++k) {
    const std::uint32_t b0 = side0 + 2 * k, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    m.add_triangle(b0, b1, t1);
    m.add_triangle(b0, t1, t0);
  }
  // Caps.
  for (int end = 0; end < 2; ++end) {
    const double r = end == 0 ? radius_base : radius_top;
    if (r <= 0.0) continue;
    const Eigen::Vector3d c = end == 0 ? base : top;
    const Eigen::Vector3d n = end == 0 ? Eigen::Vector3d(-a) : a;
    const auto centre = static_cast<std::uint32_t>(m.vertices.size());
    m.add_vertex(c, n, colour);
    for (int k = 0; k <= segments; ++k) {
      const double t = 2.0 * kPi * k / segments;
      m.add_vertex(c + r * (std::cos(t) * e1 + std::sin(t) * e2), n, colour);
    }
    for (int k = 0; k < segments; ++k) {
      if (end == 0)
        m.add_triangle(centre, centre + 2 + k, centre + 1 + k);
      else
        m.add_triangle(centre, centre + 1 + k, centre + 2 + k);
    }
  }
}

void add_robot(Mesh& m, const RobotBody& r, const Style& style) {
  const Eigen::Matrix3d& R = r.rotation;
  const Eigen::Vector3d& p = r.position;
  // The body sits between the wheels, from half the wheel radius up to the top.
  const double bottom = 0.5 * r.wheel_radius;
  const double inner_width = std::max(0.05, r.track - r.wheel_width);
  const Eigen::Vector3d half(0.5 * r.body_length, 0.5 * inner_width, 0.5 * (r.body_height - bottom));
  add_box(m, p + R * Eigen::Vector3d(0, 0, bottom + half.z()), R, half, style.robot_body);
  // A dark stripe across the front of the top, so the heading reads in any view.
  const Eigen::Vector3d stripe(0.08 * r.body_length, 0.5 * inner_width, 0.01);
  add_box(m, p + R * Eigen::Vector3d(half.x() - stripe.x(), 0, r.body_height + stripe.z()), R, stripe,
          style.robot_wheel);
  for (int fx = -1; fx <= 1; fx += 2)
    for (int fy = -1; fy <= 1; fy += 2) {
      const Eigen::Vector3d c(0.5 * fx * r.wheelbase, 0.5 * fy * r.track, r.wheel_radius);
      const Eigen::Vector3d base = p + R * (c - Eigen::Vector3d(0, 0.5 * r.wheel_width, 0));
      add_frustum(m, base, R.col(1), r.wheel_width, r.wheel_radius, r.wheel_radius, 20, style.robot_wheel);
    }
}

void add_simple_tree(Mesh& m, const Tree& tree, double ground_z, const Style& style) {
  const Eigen::Vector3d base(tree.x, tree.y, ground_z - 0.2);  // sunk a little, for slopes
  const double h = tree.height + 0.2;
  add_frustum(m, base, Eigen::Vector3d::UnitZ(), 0.55 * h, tree.radius, 0.8 * tree.radius, 12, style.bark);
  const double crown_r = std::max(4.0 * tree.radius, 0.22 * tree.height);
  add_frustum(m, base + Eigen::Vector3d(0, 0, 0.3 * h), Eigen::Vector3d::UnitZ(), 0.7 * h, crown_r, 0.0, 16,
              style.foliage);
}

void add_ribbon(Mesh& m, const std::vector<Eigen::Vector3d>& pts, double width, const Rgb& colour) {
  if (pts.size() < 2) return;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Mitre-free: each point gets the side vector of the mean of its two segments.
  const auto first = static_cast<std::uint32_t>(m.vertices.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Eigen::Vector3d d0 = k > 0 ? Eigen::Vector3d(pts[k] - pts[k - 1]) : Eigen::Vector3d(pts[1] - pts[0]);
    const Eigen::Vector3d d1 = k + 1 < pts.size() ? Eigen::Vector3d(pts[k + 1] - pts[k]) : d0;
    Eigen::Vector3d d = d0.normalized() + d1.normalized();
    d.z() = 0.0;
    if (d.norm() < 1e-9) d = Eigen::Vector3d(d0.x(), d0.y(), 0.0);
    if (d.norm() < 1e-9) d = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d side = up.cross(d).normalized() * (0.5 * width);
    m.add_vertex(pts[k] + side, up, colour);
    m.add_vertex(pts[k] - side, up, colour);
  }
  for (std::uint32_t k = 0; k + 1 < pts.size(); ++k) {
    const std::uint32_t l0 = first + 2 * k, r0 = l0 + 1, l1 = l0 + 2, r1 = l0 + 3;
    m.add_triangle(r0, r1, l1);
    m.add_triangle(r0, l1, l0);
  }
}

Eigen::Vector3d heading_in_plane(double yaw, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  // The point above (cos, sin) on the plane through the origin: z solves n . d = 0.
  const Eigen::Vector3d d(std::cos(yaw), std::sin(yaw), -(n.x() * std::cos(yaw) + n.y() * std::sin(yaw)) / n.z());
  return d.normalized();
}

void add_arrow(Mesh& m, const Eigen::Vector3d& base, double yaw, const Eigen::Vector3d& normal, double length,
               double width, const Rgb& colour) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d f = heading_in_plane(yaw, n);
  const Eigen::Vector3d s = n.cross(f);
  const double shaft = 0.65 * length;
  const auto b = static_cast<std::uint32_t>(m.vertices.size());
  const double hw = 0.5 * width, head = 1.4 * width;
  m.add_vertex(base - s * hw, n, colour);
  m.add_vertex(base + s * hw, n, colour);
  m.add_vertex(base + f * shaft + s * hw, n, colour);
  m.add_vertex(base + f * shaft - s * hw, n, colour);
  m.add_vertex(base + f * shaft - s * head, n, colour);
  m.add_vertex(base + f * shaft + s * head, n, colour);
  m.add_vertex(base + f * length, n, colour);
  // Counter-clockwise seen from the normal's side (s = n x f points left of f).
  m.add_triangle(b, b + 3, b + 2);
  m.add_triangle(b, b + 2, b + 1);
  m.add_triangle(b + 4, b + 6, b + 5);
}

void add_pie(Mesh& m, const Pie& pie, int rim_segments, const Style& style) {
  const std::size_t n_sectors = pie.sector_traversable.size();
  if (n_sectors == 0) return;
  const Eigen::Vector3d n = pie.normal.normalized();
  const int per_sector = std::max(2, static_cast<int>((rim_segments + n_sectors - 1) / n_sectors));
  const double rim_inner = 0.93 * pie.radius;
  for (std::size_t k = 0; k < n_sectors; ++k) {
    const Rgb& c = pie.sector_traversable[k] ? style.pie_ok : style.pie_bad;
    const auto centre = static_cast<std::uint32_t>(m.vertices.size());
    m.add_vertex(pie.centre, n, c);
    for (int q = 0; q <= per_sector; ++q) {
      const double yaw = 2.0 * kPi * (static_cast<double>(k) + static_cast<double>(q) / per_sector) / n_sectors;
      m.add_vertex(pie.centre + rim_inner * heading_in_plane(yaw, n), n, c);
    }
    for (int q = 0; q < per_sector; ++q) m.add_triangle(centre, centre + 1 + q, centre + 2 + q);
  }
  // Rim ring.
  const int ring = per_sector * static_cast<int>(n_sectors);
  const auto r0 = static_cast<std::uint32_t>(m.vertices.size());
  for (int q = 0; q <= ring; ++q) {
    const Eigen::Vector3d d = heading_in_plane(2.0 * kPi * q / ring, n);
    m.add_vertex(pie.centre + rim_inner * d, n, style.pie_rim);
    m.add_vertex(pie.centre + pie.radius * d, n, style.pie_rim);
  }
  for (int q = 0; q < ring; ++q) {
    const std::uint32_t i0 = r0 + 2 * q, o0 = i0 + 1, i1 = i0 + 2, o1 = i0 + 3;
    m.add_triangle(i0, o0, o1);
    m.add_triangle(i0, o1, i1);
  }
}

std::vector<Eigen::Vector3d> drape(const std::vector<Eigen::Vector3d>& points, const Heightfield* terrain,
                                   double spacing, double lift) {
  std::vector<Eigen::Vector3d> out;
  auto put = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d q = p;
    q.z() = (terrain && !terrain->empty() ? terrain->height(p.x(), p.y()) : p.z()) + lift;
    out.push_back(q);
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k > 0) {
      const Eigen::Vector3d& a = points[k - 1];
      const Eigen::Vector3d& b = points[k];
      const int steps = static_cast<int>(std::ceil((b - a).head<2>().norm() / spacing));
      for (int q = 1; q < steps; ++q) put(a + (b - a) * (static_cast<double>(q) / steps));
    }
    put(points[k]);
  }
  return out;
}

}  // namespace capbench::render
