#pragma once
// Terrain generators. The analytic ones have closed-form heights and gradients for
// tests; the scene generators (hilliness, forest) use only arithmetic and sqrt on
// our own seeded noise, so their heights are identical on every machine.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

class YamlReader;

// A surface z = f(x, y) with its exact gradient.
class Surface {
 public:
  virtual ~Surface() = default;
  virtual double height(double x, double y) const = 0;
  virtual Eigen::Vector2d gradient(double x, double y) const = 0;
  Eigen::Vector3d normal(double x, double y) const;
};

struct GeneratedTerrain {
  Heightfield ground;
  std::vector<Tree> trees;
  std::shared_ptr<const Surface> surface;  // closed form, where one exists
};

// Samples a surface on a grid of `size` [m] starting at the origin.
Heightfield sample_surface(const Surface& s, double size_x, double size_y, double resolution,
                           double origin_x = 0.0, double origin_y = 0.0);

// Builds the terrain named by `terrain.generator`; reads (and validates) the keys of
// that generator from `r`. Known: plane, sine, gaussian_hill, saddle, hilliness, forest,
// craters, ridges, terraces, mixture (a sum of the others).
GeneratedTerrain generate_terrain(const YamlReader& r);

std::vector<std::string> generator_names();

}  // namespace capbench
