// Terrain import: format dispatch, shared grid helpers, and the ESRI ASCII writer.
#include "capbench/worlds/importers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "capbench/worlds/error.hpp"
#include "import_internal.hpp"

namespace fs = std::filesystem;

namespace capbench {

TerrainFormat terrain_format_from_name(const std::string& name, const std::string& file, const std::string& field) {
  if (name == "auto") return TerrainFormat::kAuto;
  if (name == "png") return TerrainFormat::kPng;
  if (name == "mesh") return TerrainFormat::kMesh;
  if (name == "pcd") return TerrainFormat::kPcd;
  if (name == "esri" || name == "asc") return TerrainFormat::kEsriAscii;
  throw InputError(file, field, "unknown terrain format '" + name + "' (known: auto, png, mesh, pcd, esri)");
}

namespace detail {

// Guards against a resolution that would ask for more memory than any terrain needs.
constexpr double kMaxSamples = 2.0e8;

GridGeometry grid_over(double x_min, double y_min, double x_max, double y_max, double resolution) {
  GridGeometry g;
  g.origin_x = x_min;
  g.origin_y = y_min;
  g.resolution = resolution;
  // A cloud that spans 1e30 m has more samples than an int holds (converting that is
  // undefined): such a count becomes 0, which check_grid_size refuses.
  const auto count = [resolution](double span) {
    const double c = std::floor(span / resolution + 1e-9) + 1;
    return std::isfinite(c) && c >= 1 && c <= 2.0e9 ? static_cast<int>(c) : 0;
  };
  g.nx = count(x_max - x_min);
  g.ny = count(y_max - y_min);
  return g;
}

void check_grid_size(const GridGeometry& g, const std::string& file) {
  const double n = static_cast<double>(g.nx) * static_cast<double>(g.ny);
  if (!(g.resolution > 0.0) || g.nx < 1 || g.ny < 1 || !(n <= kMaxSamples)) {
    std::ostringstream s;
    s << "= " << g.resolution << " m gives " << g.nx << " x " << g.ny << " samples (at most " << kMaxSamples
      << " allowed)";
    throw InputError(file, "resolution", s.str());
  }
}

PartialGrid resample_raster(const SourceRaster& src, const GridGeometry& target) {
  PartialGrid out;
  out.geometry = target;
  const std::size_t n = static_cast<std::size_t>(target.nx) * target.ny;
  out.z.assign(n, 0.0);
  out.valid.assign(n, 0);
  for (int j = 0; j < target.ny; ++j) {
    const double fy = std::clamp((target.y_of(j) - src.y0) / src.dy, 0.0, static_cast<double>(src.ny - 1));
    const int j0 = std::min(static_cast<int>(fy), std::max(0, src.ny - 2));
    const int j1 = std::min(j0 + 1, src.ny - 1);
    const double ty = fy - j0;
    for (int i = 0; i < target.nx; ++i) {
      const double fx = std::clamp((target.x_of(i) - src.x0) / src.dx, 0.0, static_cast<double>(src.nx - 1));
      const int i0 = std::min(static_cast<int>(fx), std::max(0, src.nx - 2));
      const int i1 = std::min(i0 + 1, src.nx - 1);
      const double tx = fx - i0;
      const int ci[4] = {i0, i1, i0, i1}, cj[4] = {j0, j0, j1, j1};
      const double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
      double acc = 0.0, wsum = 0.0, best_w = -1.0, best_z = 0.0;
      bool all = true;
      for (int k = 0; k < 4; ++k) {
        const std::size_t s = static_cast<std::size_t>(cj[k]) * src.nx + ci[k];
        if (!src.valid[s]) {
          all = false;
          continue;
        }
        acc += w[k] * src.z[s];
        wsum += w[k];
        if (w[k] > best_w) best_w = w[k], best_z = src.z[s];
      }
      const std::size_t o = static_cast<std::size_t>(j) * target.nx + i;
      if (all) {
        out.z[o] = acc;
        out.valid[o] = 1;
      } else if (best_w >= 0.0) {
        out.z[o] = best_z;
        out.valid[o] = 1;
      }
      (void)wsum;
    }
  }
  return out;
}

std::size_t fill_holes(PartialGrid& g, const std::string& file) {
  const int nx = g.geometry.nx, ny = g.geometry.ny;
  std::size_t missing = 0;
  for (auto v : g.valid) missing += v == 0;
  if (missing == g.valid.size()) throw InputError(file, "data", "no usable terrain samples (every cell is empty)");
  const std::size_t filled = missing;
  if (missing == 0) return 0;
  // Ring by ring: every hole with a valid 8-neighbour takes their mean, the whole ring
  // committed at once so that the scan order cannot matter. Only the holes next to the
  // last ring are looked at again (a frontier), so the work is linear in the grid; a
  // rescan of the whole grid per ring was quadratic on a long strip with a few points
  // (fuzz finding pcd-slow-binary-9-points: 5 x 262145 cells, minutes).
  const auto neighbours = [nx, ny](std::size_t s, auto&& f) {
    const int i = static_cast<int>(s % static_cast<std::size_t>(nx)), j = static_cast<int>(s / static_cast<std::size_t>(nx));
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, b = j + dj;
        if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= nx || b >= ny) continue;
        f(static_cast<std::size_t>(b) * nx + a);
      }
  };
  std::vector<std::uint8_t> queued(g.valid.size(), 0);
  std::vector<std::size_t> front;
  for (std::size_t s = 0; s < g.valid.size(); ++s) {
    if (g.valid[s]) continue;
    bool touches = false;
    neighbours(s, [&](std::size_t t) { touches = touches || g.valid[t]; });
    if (touches) front.push_back(s), queued[s] = 1;
  }
  std::vector<double> vals;
  std::vector<std::size_t> next;
  while (!front.empty()) {
    // The scan order of the old full-grid pass, so sums round identically.
    std::sort(front.begin(), front.end());
    vals.resize(front.size());
    for (std::size_t k = 0; k < front.size(); ++k) {
      double sum = 0.0;
      int cnt = 0;
      neighbours(front[k], [&](std::size_t t) {
        if (g.valid[t]) sum += g.z[t], ++cnt;
      });
      vals[k] = sum / cnt;
    }
    for (std::size_t k = 0; k < front.size(); ++k) {
      g.z[front[k]] = vals[k];
      g.valid[front[k]] = 1;
    }
    missing -= front.size();
    next.clear();
    for (const std::size_t s : front)
      neighbours(s, [&](std::size_t t) {
        if (!g.valid[t] && !queued[t]) next.push_back(t), queued[t] = 1;
      });
    front.swap(next);
  }
  return filled;
}

Heightfield finish_grid(PartialGrid g, const ImportOptions& options, const std::string& file, ImportReport* report) {
  const std::size_t filled = fill_holes(g, file);
  if (report) report->holes_filled = filled;
  if (options.origin) {
    g.geometry.origin_x = (*options.origin)[0];
    g.geometry.origin_y = (*options.origin)[1];
  }
  return Heightfield(g.geometry, std::move(g.z), file);
}

std::string read_whole_file(const std::string& path, const std::string& field) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, field, "file not found");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, field, "is not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, field, "cannot be opened");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw InputError(path, field, "cannot be read");
  return ss.str();
}

bool parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

bool parse_long(std::string_view token, long& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t b = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

}  // namespace detail

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

TerrainFormat format_from_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".png") return TerrainFormat::kPng;
  if (ext == ".dae" || ext == ".obj" || ext == ".stl" || ext == ".ply") return TerrainFormat::kMesh;
  if (ext == ".pcd") return TerrainFormat::kPcd;
  if (ext == ".asc") return TerrainFormat::kEsriAscii;
  throw InputError(path, "format",
                   "cannot tell the terrain format from the extension '" + ext +
                       "' (known: .png, .dae, .obj, .stl, .ply, .pcd, .asc; or give the format)");
}

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

Heightfield import_terrain(const std::string& path, const ImportOptions& options, ImportReport* report) {
  if (!(options.resolution >= 0.0) || !std::isfinite(options.resolution))
    throw InputError(path, "resolution", "= " + number(options.resolution) + ": must be >= 0 (0: the source's own)");
  if (!(options.ground_band > 0.0) || !std::isfinite(options.ground_band))
    throw InputError(path, "ground_band", "= " + number(options.ground_band) + ": must be > 0");
  if (options.ground_min_points < 1)
    throw InputError(path, "ground_min_points", "= " + std::to_string(options.ground_min_points) + ": must be >= 1");
  if (!(options.ground_max_slope_deg > 0.0 && options.ground_max_slope_deg < 90.0))
    throw InputError(path, "ground_max_slope_deg", "= " + number(options.ground_max_slope_deg) + ": must be in (0, 90)");
  if (!(options.ground_filter_radius >= 0.0) || !std::isfinite(options.ground_filter_radius))
    throw InputError(path, "ground_filter_radius", "= " + number(options.ground_filter_radius) + ": must be >= 0");
  if (options.size && !((*options.size)[0] > 0.0 && (*options.size)[1] > 0.0 && std::isfinite((*options.size)[0]) &&
                        std::isfinite((*options.size)[1])))
    throw InputError(path, "size", "both sides must be finite and > 0");
  if (options.z_range && !(std::isfinite((*options.z_range)[0]) && std::isfinite((*options.z_range)[1]) &&
                           (*options.z_range)[1] >= (*options.z_range)[0]))
    throw InputError(path, "z_range", "must be finite with max >= min");
  if (options.origin && !(std::isfinite((*options.origin)[0]) && std::isfinite((*options.origin)[1])))
    throw InputError(path, "origin", "must be finite");
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "terrain.file", "file not found");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "terrain.file", "is not a regular file");

  ImportReport local;
  ImportReport* rep = report ? report : &local;
  *rep = ImportReport{};
  const TerrainFormat f = options.format == TerrainFormat::kAuto ? format_from_extension(path) : options.format;
  switch (f) {
    case TerrainFormat::kPng: return detail::import_png(path, options, rep);
    case TerrainFormat::kMesh: return detail::import_mesh(path, options, rep);
    case TerrainFormat::kPcd: return detail::import_pcd(path, options, rep);
    case TerrainFormat::kEsriAscii: return detail::import_esri(path, options, rep);
    case TerrainFormat::kAuto: break;
  }
  throw InputError(path, "format", "no importer for this format");
}

void write_esri_ascii(const Heightfield& hf, const std::string& path) {
  const auto& g = hf.geometry();
  // Shortest round-trip decimal forms: reading back gives the same doubles bit for bit.
  std::string text;
  text.reserve(static_cast<std::size_t>(g.nx) * g.ny * 12 + 256);
  text += "ncols " + std::to_string(g.nx) + "\n";
  text += "nrows " + std::to_string(g.ny) + "\n";
  text += "xllcenter " + number(g.origin_x) + "\n";
  text += "yllcenter " + number(g.origin_y) + "\n";
  text += "cellsize " + number(g.resolution) + "\n";
  char buf[64];
  for (int j = g.ny - 1; j >= 0; --j) {  // the first row is the north (+y) edge
    for (int i = 0; i < g.nx; ++i) {
      const auto r = std::to_chars(buf, buf + sizeof buf, hf.at(i, j));
      if (i) text += ' ';
      text.append(buf, r.ptr);
    }
    text += '\n';
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw InputError(path, "", "cannot be written");
    f << text;
    f.flush();
    if (!f) {
      f.close();
      std::remove(tmp.c_str());
      throw InputError(path, "", "cannot be written (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "", "cannot be written: " + ec.message());
  }
}

}  // namespace capbench
