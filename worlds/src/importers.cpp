// Placeholder until the importers land (issue 2, item 7): format names only.
#include "capbench/worlds/importers.hpp"

#include "capbench/worlds/error.hpp"

namespace capbench {

TerrainFormat terrain_format_from_name(const std::string& name, const std::string& file, const std::string& field) {
  if (name == "auto") return TerrainFormat::kAuto;
  if (name == "png") return TerrainFormat::kPng;
  if (name == "mesh") return TerrainFormat::kMesh;
  if (name == "pcd") return TerrainFormat::kPcd;
  if (name == "esri" || name == "asc") return TerrainFormat::kEsriAscii;
  throw InputError(file, field, "unknown terrain format '" + name + "' (known: auto, png, mesh, pcd, esri)");
}

Heightfield import_terrain(const std::string& path, const ImportOptions&, ImportReport*) {
  throw InputError(path, "terrain.file", "terrain import is not built yet");
}

}  // namespace capbench
