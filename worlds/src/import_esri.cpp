// ESRI ASCII grid (.asc) reader. The header gives ncols, nrows, the lower-left corner
// or centre, cellsize and an optional NODATA_value; rows follow from the north edge.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "capbench/worlds/error.hpp"
#include "import_internal.hpp"

namespace capbench::detail {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return std::tolower(c); });
  return r;
}

}  // namespace

Heightfield import_esri(const std::string& path, const ImportOptions& options, ImportReport* report) {
  const std::string text = read_whole_file(path, "terrain.file");
  if (text.empty()) throw InputError(path, "ncols", "empty file: no ESRI header");

  // Lines, with their 1-based numbers for messages.
  std::vector<std::string_view> lines;
  for (std::size_t b = 0; b < text.size();) {
    std::size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    std::string_view l(text.data() + b, e - b);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back(l);
    b = e + 1;
  }

  std::map<std::string, std::pair<double, int>> header;  // key -> (value, line)
  std::size_t li = 0;
  for (; li < lines.size(); ++li) {
    const auto tok = split_ws(lines[li]);
    if (tok.empty()) continue;
    const char c = tok[0][0];
    const std::string key = lower(tok[0]);
    const bool number_like = std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
                             key == "nan" || key == "inf" || key == "infinity";
    if (number_like) break;  // the data begins
    const int line = static_cast<int>(li + 1);
    static const char* known[] = {"ncols", "nrows", "xllcorner", "xllcenter", "yllcorner", "yllcenter",
                                  "cellsize", "nodata_value"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) == std::end(known))
      throw InputError(path, std::string(tok[0]), "unknown ESRI header key", line);
    double v = 0.0;
    if (tok.size() != 2 || !parse_double(tok[1], v))
      throw InputError(path, key, "expects one number", line);
    if (!std::isfinite(v) && key != "nodata_value") throw InputError(path, key, "must be finite", line);
    if (!header.emplace(key, std::make_pair(v, line)).second) throw InputError(path, key, "given twice", line);
  }
  auto need = [&](const std::string& k) -> std::pair<double, int> {
    auto it = header.find(k);
    if (it == header.end()) throw InputError(path, k, "missing from the ESRI header");
    return it->second;
  };
  const auto [ncols_d, ncols_line] = need("ncols");
  const auto [nrows_d, nrows_line] = need("nrows");
  if (!(ncols_d >= 2 && ncols_d == std::floor(ncols_d) && ncols_d <= 1e6))
    throw InputError(path, "ncols", "must be an integer >= 2", ncols_line);
  if (!(nrows_d >= 2 && nrows_d == std::floor(nrows_d) && nrows_d <= 1e6))
    throw InputError(path, "nrows", "must be an integer >= 2", nrows_line);
  const auto [cell, cell_line] = need("cellsize");
  if (!(cell > 0)) throw InputError(path, "cellsize", "must be > 0", cell_line);
  const bool xc = header.count("xllcenter"), xk = header.count("xllcorner");
  const bool yc = header.count("yllcenter"), yk = header.count("yllcorner");
  if (xc == xk) throw InputError(path, "xllcorner", "give exactly one of xllcorner and xllcenter");
  if (yc == yk) throw InputError(path, "yllcorner", "give exactly one of yllcorner and yllcenter");
  // Our samples are cell centres, so a corner moves half a cell inwards.
  const double x0 = xc ? header["xllcenter"].first : header["xllcorner"].first + 0.5 * cell;
  const double y0 = yc ? header["yllcenter"].first : header["yllcorner"].first + 0.5 * cell;
  const bool has_nodata = header.count("nodata_value");
  const double nodata = has_nodata ? header["nodata_value"].first : 0.0;

  const int ncols = static_cast<int>(ncols_d), nrows = static_cast<int>(nrows_d);
  SourceRaster src;
  src.x0 = x0;
  src.y0 = y0;
  src.dx = src.dy = cell;
  src.nx = ncols;
  src.ny = nrows;
  const std::size_t n = static_cast<std::size_t>(ncols) * nrows;

  // Rows normally sit one per line; a writer that wraps long rows is accepted as long
  // as the total count is right, but a line-per-row file with the wrong width names ncols.
  std::vector<std::pair<std::string_view, int>> values;
  std::vector<std::size_t> per_line;
  std::vector<int> line_no;
  // A value takes at least two bytes (a digit and a separator): a header that claims
  // more samples than the file can hold must not reserve them (ncols 1e6 x nrows 1e6).
  values.reserve(std::min(n, text.size() / 2 + 1));
  for (; li < lines.size(); ++li) {
    const auto tok = split_ws(lines[li]);
    if (tok.empty()) continue;
    per_line.push_back(tok.size());
    line_no.push_back(static_cast<int>(li + 1));
    for (auto t : tok) values.emplace_back(t, static_cast<int>(li + 1));
  }
  if (per_line.size() == static_cast<std::size_t>(nrows)) {
    for (std::size_t r = 0; r < per_line.size(); ++r)
      if (per_line[r] != static_cast<std::size_t>(ncols)) {
        std::ostringstream s;
        s << "= " << ncols << " but row " << r + 1 << " has " << per_line[r] << " values";
        throw InputError(path, "ncols", s.str(), line_no[r]);
      }
  }
  if (values.size() != n) {
    std::ostringstream s;
    s << "expected ncols x nrows = " << ncols << " x " << nrows << " = " << n << " values, found " << values.size()
      << (values.size() < n ? " (truncated?)" : "");
    throw InputError(path, values.size() < n ? "nrows" : "ncols", s.str());
  }
  // Allocated only now that the file has shown it holds n values: a short header can
  // claim 1e6 x 1e6 of them.
  src.z.assign(n, 0.0);
  src.valid.assign(n, 0);
  std::size_t k = 0;
  for (int r = 0; r < nrows; ++r) {
    const int j = nrows - 1 - r;
    for (int i = 0; i < ncols; ++i, ++k) {
      double v = 0.0;
      if (!parse_double(values[k].first, v))
        throw InputError(path, "data", "'" + std::string(values[k].first) + "' is not a number", values[k].second);
      const std::size_t s = static_cast<std::size_t>(j) * ncols + i;
      if (has_nodata && (v == nodata || (std::isnan(nodata) && std::isnan(v)))) continue;
      if (!std::isfinite(v))
        throw InputError(path, "data", "'" + std::string(values[k].first) + "' is not a finite height",
                         values[k].second);
      src.z[s] = v;
      src.valid[s] = 1;
    }
  }

  report->format = "esri";
  report->source_points = n;
  report->source_resolution = cell;
  const double res = options.resolution > 0 ? options.resolution : cell;
  GridGeometry target;
  if (res == cell) {
    target.origin_x = x0;
    target.origin_y = y0;
    target.resolution = cell;
    target.nx = ncols;
    target.ny = nrows;
  } else {
    target = grid_over(x0, y0, x0 + (ncols - 1) * cell, y0 + (nrows - 1) * cell, res);
  }
  check_grid_size(target, path);
  PartialGrid g;
  if (res == cell) {
    g.geometry = target;
    g.z = std::move(src.z);
    g.valid = std::move(src.valid);
  } else {
    g = resample_raster(src, target);
  }
  return finish_grid(std::move(g), options, path, report);
}

}  // namespace capbench::detail
