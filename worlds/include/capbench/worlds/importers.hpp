#pragma once
// Importers of real terrain files into heightfields, and writers of our own.
#include <optional>
#include <string>
#include <vector>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

enum class TerrainFormat { kAuto, kPng, kMesh, kPcd, kEsriAscii };

struct ImportOptions {
  TerrainFormat format = TerrainFormat::kAuto;  // kAuto: from the file extension
  double resolution = 0.0;                      // [m] output spacing; 0: the source's own
  // PNG (Gazebo's convention): the image spans size [m] in x and y and maps grey 0..max
  // to z_range [m]. Ignored by the other formats.
  std::optional<std::array<double, 2>> size;
  std::optional<std::array<double, 2>> z_range;
  std::optional<std::array<double, 2>> origin;  // [m] overrides the grid origin
};

struct ImportReport {
  std::string format;        // "png8", "png16", "mesh", "pcd-ascii", "pcd-binary", "esri"
  std::size_t source_points = 0;  // pixels, vertices or points read
  std::size_t holes_filled = 0;   // output samples that had no data and were filled
  std::string up_axis;       // meshes: the up axis the file declared ("Y_UP", ...)
};

// Throws InputError(path, field, rule) for a missing, truncated or corrupt file.
Heightfield import_terrain(const std::string& path, const ImportOptions& options, ImportReport* report = nullptr);

TerrainFormat terrain_format_from_name(const std::string& name, const std::string& file, const std::string& field);

// Obstacles from the model poses of a Gazebo SDF world: every model that is not the
// ground becomes a tree; trunk radius from its mesh where present, else default_radius.
std::vector<Tree> import_sdf_obstacles(const std::string& sdf_path, double default_radius = 0.2,
                                       const Heightfield* ground = nullptr);

// ESRI ASCII grid with enough digits to round-trip to 1e-6 m; written atomically.
void write_esri_ascii(const Heightfield& hf, const std::string& path);

}  // namespace capbench
