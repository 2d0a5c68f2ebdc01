#pragma once
// CPU-side triangle meshes for the renderer: the terrain at a level of detail, the
// robot, trees, ribbons, arrows and pies. Pure functions of their inputs, so they are
// testable without a GL context.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "capbench/render/renderer.hpp"
#include "capbench/render/scene.hpp"

namespace capbench::render {

struct Vertex {
  float position[3];
  float normal[3];
  float colour[3];
};

struct Mesh {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangles
  std::size_t triangle_count() const { return indices.size() / 3; }
  bool empty() const { return indices.empty(); }
  void add_vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgb& c);
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
};

// Smallest integer stride s >= 1 at which the decimated grid (every s-th sample,
// the last row and column always kept) has at most `budget` triangles.
int terrain_stride(const GridGeometry& grid, int budget);

// The terrain decimated to `budget` triangles. Vertices lie on samples (exact
// heights); colours come from the steepest sample slope in each vertex's block, so
// hazards narrower than the stride stay visible; normals are those of the decimated
// surface, for lighting that matches the drawn shape.
Mesh terrain_mesh(const Heightfield& terrain, double hazard_slope_deg, int budget, const Style& style);

// Closed solids, outward normals. `rotation` columns are the solid's axes.
void add_box(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation,
             const Eigen::Vector3d& half_extents, const Rgb& colour);
// A cylinder (or a cone frustum when radius_top != radius_base) from `base` along `axis`.
void add_frustum(Mesh& m, const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double length,
                 double radius_base, double radius_top, int segments, const Rgb& colour);
void add_robot(Mesh& m, const RobotBody& robot, const Style& style);
// Trunk cylinder and a conical crown, standing on the ground at `ground_z`.
void add_simple_tree(Mesh& m, const Tree& tree, double ground_z, const Style& style);

// A flat ribbon of `width` [m] along a polyline, facing +z.
void add_ribbon(Mesh& m, const std::vector<Eigen::Vector3d>& points, double width, const Rgb& colour);
// A flat arrow from `base` along heading `yaw` in the plane with `normal`.
void add_arrow(Mesh& m, const Eigen::Vector3d& base, double yaw, const Eigen::Vector3d& normal, double length,
               double width, const Rgb& colour);
// The pie's sectors (see Pie) and a thin rim, `rim_segments` triangles around.
void add_pie(Mesh& m, const Pie& pie, int rim_segments, const Style& style);
// The unit direction in the plane with `normal` whose projection onto the xy plane
// has heading `yaw`.
Eigen::Vector3d heading_in_plane(double yaw, const Eigen::Vector3d& normal);

// A polyline resampled to at most `spacing` [m] between points and draped on the
// terrain at `lift` [m] above it (or lifted from the given z without terrain).
std::vector<Eigen::Vector3d> drape(const std::vector<Eigen::Vector3d>& points, const Heightfield* terrain,
                                   double spacing, double lift);

// A mesh file read through assimp, turned Z-up when `y_up` (assimp returns COLLADA
// Y-up), with its lowest point at z = 0. Bark-like materials (names with bark, trunk
// or wood) are drawn in style.bark, coloured materials in their diffuse colour, grey
// ones in style.foliage. Throws InputError(path, "mesh", ...) when it cannot be read.
Mesh load_mesh(const std::string& path, bool y_up, const Style& style);

}  // namespace capbench::render
