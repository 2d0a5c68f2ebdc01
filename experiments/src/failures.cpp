#include "capbench/experiments/failures.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/table.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- the .npy/.npz writer

namespace npz {

namespace {

// Little endian whatever the host: numpy reads the dtype's '<' literally.
void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
}

std::size_t elements(const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  return n;
}

// The item size of the dtypes this writer makes: '<f8', '<i8' and '<U{n}'.
std::size_t item_size(const std::string& dtype) {
  if (dtype == "<f8" || dtype == "<i8") return 8;
  if (dtype.size() > 2 && dtype.compare(0, 2, "<U") == 0) return 4 * std::stoul(dtype.substr(2));
  throw std::logic_error("npz: unsupported dtype " + dtype);
}

// Python's repr of a shape tuple: (), (3,), (2, 3).
std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

// The code points of UTF-8 text; a byte that starts no valid sequence becomes U+FFFD, so
// that a string never fails the export (summary.json strings are valid UTF-8 anyway).
std::vector<std::uint32_t> code_points(const std::string& s) {
  std::vector<std::uint32_t> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b0 = static_cast<unsigned char>(s[i]);
    const int len = b0 < 0x80 ? 1 : (b0 >> 5) == 0x6 ? 2 : (b0 >> 4) == 0xe ? 3 : (b0 >> 3) == 0x1e ? 4 : 0;
    std::uint32_t cp = len == 1 ? b0 : len == 2 ? (b0 & 0x1f) : len == 3 ? (b0 & 0x0f) : (b0 & 0x07);
    bool ok = len > 0 && i + len <= s.size();
    for (int k = 1; ok && k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      ok = (b >> 6) == 0x2;
      cp = (cp << 6) | (b & 0x3f);
    }
    // Overlong forms, surrogates and values past U+10FFFF are not UTF-8.
    static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    ok = ok && cp >= kMin[len] && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff);
    out.push_back(ok ? cp : 0xfffd);
    i += ok ? static_cast<std::size_t>(len) : 1;
  }
  return out;
}

}  // namespace

Array float64(std::string name, std::vector<std::size_t> shape, const std::vector<double>& values) {
  Array a{std::move(name), "<f8", std::move(shape), {}};
  a.data.reserve(values.size() * 8);
  for (double v : values) put_le(a.data, std::bit_cast<std::uint64_t>(v), 8);
  return a;
}

Array int64(std::string name, const std::vector<std::int64_t>& values) {
  Array a{std::move(name), "<i8", {values.size()}, {}};
  a.data.reserve(values.size() * 8);
  for (std::int64_t v : values) put_le(a.data, static_cast<std::uint64_t>(v), 8);
  return a;
}

Array unicode(std::string name, const std::vector<std::string>& utf8) {
  std::vector<std::vector<std::uint32_t>> strings;
  std::size_t width = 1;  // numpy has no '<U0'
  for (const std::string& s : utf8) {
    strings.push_back(code_points(s));
    width = std::max(width, strings.back().size());
  }
  Array a{std::move(name), "<U" + std::to_string(width), {utf8.size()}, {}};
  a.data.reserve(utf8.size() * width * 4);
  for (const auto& s : strings)
    for (std::size_t k = 0; k < width; ++k) put_le(a.data, k < s.size() ? s[k] : 0, 4);
  return a;
}

std::string npy(const Array& a) {
  if (a.data.size() != elements(a.shape) * item_size(a.dtype))
    throw std::logic_error("npz: array " + a.name + " has " + std::to_string(a.data.size()) + " bytes for shape " +
                           shape_text(a.shape));
  std::string header = "{'descr': '" + a.dtype + "', 'fortran_order': False, 'shape': " + shape_text(a.shape) + ", }";
  // Magic (6), version (2) and header length (2) before it; the header ends in '\n' and
  // is padded with spaces so that the data starts at a multiple of 64 bytes, as numpy
  // itself writes it (the format asks for 16 at least).
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  if (header.size() > 0xffff) throw std::logic_error("npz: header of " + a.name + " too long for format 1.0");
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  put_le(out, header.size(), 2);
  out += header;
  out += a.data;
  return out;
}

std::uint32_t crc32(std::string_view bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (const char b : bytes) c = table[(c ^ static_cast<unsigned char>(b)) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::string archive(const std::vector<Array>& arrays) {
  // Stored entries (method 0), version 2.0, MS-DOS time 00:00 of 1980-01-01 (date 0x21).
  constexpr std::uint64_t kVersion = 20, kDosDate = 0x21, kMax32 = 0xffffffffu;
  if (arrays.size() >= 0xffff) throw std::length_error("npz: too many arrays for a ZIP without Zip64");
  std::string out, central;
  for (const Array& a : arrays) {
    const std::string name = a.name + ".npy";
    const std::string data = npy(a);
    const std::uint64_t offset = out.size();
    if (data.size() >= kMax32 || offset + 30 + name.size() + data.size() >= kMax32)
      throw std::length_error("npz: the archive would pass the 4 GiB a ZIP without Zip64 holds (at array " + a.name +
                              ")");
    const std::uint32_t crc = crc32(data);
    // The fields the local header and the central directory entry share.
    std::string common;
    put_le(common, kVersion, 2);  // version needed to extract
    put_le(common, 0, 2);         // flags
    put_le(common, 0, 2);         // method: stored
    put_le(common, 0, 2);         // time
    put_le(common, kDosDate, 2);  // date
    put_le(common, crc, 4);
    put_le(common, data.size(), 4);  // compressed size
    put_le(common, data.size(), 4);  // uncompressed size
    put_le(common, name.size(), 2);
    put_le(common, 0, 2);  // extra field length

    put_le(out, 0x04034b50, 4);
    out += common + name + data;

    put_le(central, 0x02014b50, 4);
    put_le(central, kVersion, 2);  // version made by
    central += common;
    put_le(central, 0, 2);  // comment length
    put_le(central, 0, 2);  // disk number
    put_le(central, 0, 2);  // internal attributes
    put_le(central, 0, 4);  // external attributes
    put_le(central, offset, 4);
    central += name;
  }
  const std::uint64_t central_offset = out.size();
  if (central_offset + central.size() + 22 >= kMax32)
    throw std::length_error("npz: the archive would pass the 4 GiB a ZIP without Zip64 holds");
  out += central;
  put_le(out, 0x06054b50, 4);  // end of central directory
  put_le(out, 0, 2);           // this disk
  put_le(out, 0, 2);           // the disk the directory starts on
  put_le(out, arrays.size(), 2);
  put_le(out, arrays.size(), 2);
  put_le(out, central.size(), 4);
  put_le(out, central_offset, 4);
  put_le(out, 0, 2);  // comment length
  return out;
}

}  // namespace npz

// ---------------------------------------------------------------- the failures

namespace {

// Far beyond any episode's log (50 Hz for an hour is about 25 MB), and a bound on what
// one file can make the export hold.
constexpr std::uintmax_t kMaxSeriesBytes = 256u << 20;
// The log writes 9 significant digits: a row this close to the window's start is in it.
constexpr double kTimeSlack_s = 1e-6;

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> cells_of(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trimmed(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// The rows of one timeseries.csv, every column a number. NaN and infinities are kept
// (a diverged state is data); t must be finite and must not go back.
struct Series {
  std::string file;
  std::vector<std::string> columns;
  std::size_t rows = 0;
  std::vector<double> values;  // rows x columns, row major
  int column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return static_cast<int>(c);
    throw InputError(file, name, "column missing (expected the header episode_output.cpp writes)", 1);
  }
  double at(std::size_t row, int col) const { return values[row * columns.size() + static_cast<std::size_t>(col)]; }
};

// With header_only, the columns alone (the file is still read whole: it is small).
Series read_series(const std::string& path, bool header_only = false) {
  const std::string text = read_input_file(path, "timeseries.csv", kMaxSeriesBytes);
  Series s;
  s.file = path;
  int line_no = 0, t_col = -1;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trimmed(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string_view> cells = cells_of(line);
    if (s.columns.empty()) {
      for (const std::string_view c : cells) {
        if (c.empty()) throw InputError(path, "", "header has an empty column name", line_no);
        s.columns.emplace_back(c);
      }
      t_col = s.column("t");
      (void)s.column("x");
      (void)s.column("y");
      if (header_only) break;
      continue;
    }
    if (cells.size() != s.columns.size())
      throw InputError(path, "", "row has " + std::to_string(cells.size()) + " fields, the header " +
                                     std::to_string(s.columns.size()), line_no);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0.0;
      const char* first = cells[c].data();
      const char* last = first + cells[c].size();
      const auto [ptr, ec] = std::from_chars(first, last, v);
      if (cells[c].empty() || ec != std::errc() || ptr != last)
        throw InputError(path, excerpt(s.columns[c]), "'" + excerpt(std::string(cells[c])) + "' is not a number",
                         line_no);
      s.values.push_back(v);
    }
    ++s.rows;
    const double t = s.at(s.rows - 1, t_col);
    if (!std::isfinite(t)) throw InputError(path, "t", "is not finite", line_no);
    if (s.rows > 1 && t < s.at(s.rows - 2, t_col)) throw InputError(path, "t", "goes backwards in time", line_no);
  }
  if (s.columns.empty()) throw InputError(path, "", "is empty (no header row)");
  return s;
}

std::string text_field(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.contains(key) || !j[key].is_string()) throw InputError(file, key, "missing or not a string");
  return j[key].get<std::string>();
}

// What the archive says about one failed episode.
struct Failure {
  std::string id, status, detail, world, task, planner, global, global_source;
  std::int64_t repetition = 0;
  double end_time_s = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> window;  // series_length x C
  std::size_t series_length = 0;
  // The patch: the grid sample nearest to the last (x, y) is (ci, cj) of `heights`.
  const Heightfield* heights = nullptr;
  double ci = 0.0, cj = 0.0;  // doubles: a position far off the map overflows no int
  int patch_size = 0;
};

Failure failure_of(const EpisodeSummary& e) {
  const nlohmann::json& j = e.json;
  const std::string& f = e.file;
  Failure r;
  r.id = j.contains("episode_id") && j["episode_id"].is_string() ? j["episode_id"].get<std::string>()
                                                                 : fs::path(f).parent_path().filename().string();
  r.status = text_field(j, "status", f);
  if (j.contains("detail") && !j["detail"].is_null()) r.detail = text_field(j, "detail", f);
  r.world = text_field(j, "world", f);
  r.task = text_field(j, "task", f);
  r.planner = text_field(j, "planner", f);
  r.global = text_field(j, "global", f);
  r.global_source = r.global;
  if (j.contains("global_plan") && j["global_plan"].is_object() && j["global_plan"].contains("source"))
    r.global_source = text_field(j["global_plan"], "source", f);
  if (j.contains("repetition")) {
    if (!j["repetition"].is_number_integer()) throw InputError(f, "repetition", "not an integer");
    r.repetition = j["repetition"].get<std::int64_t>();
  }
  if (j.contains("metrics") && j["metrics"].is_object() && j["metrics"].contains("episode_time_s") &&
      j["metrics"]["episode_time_s"].is_number())
    r.end_time_s = j["metrics"]["episode_time_s"].get<double>();
  return r;
}

bool failed(const EpisodeSummary& e) {
  if (!e.json.contains("success") || !e.json["success"].is_boolean())
    throw InputError(e.file, "success", "missing or not a boolean");
  return !e.json["success"].get<bool>();
}

// The worlds of the run's episodes, each loaded once, with the hash of what was loaded.
class WorldCache {
 public:
  // The mapped heights of the summary's world; InputError when its world_file is not
  // found or no longer holds the world the episode ran on.
  const Heightfield& heights_of(const EpisodeSummary& e) {
    const std::string recorded_file = text_field(e.json, "world_file", e.file);
    const std::string file = resolve(recorded_file, e.file);
    auto it = worlds_.find(file);
    if (it == worlds_.end()) {
      const World w = load_world(file);
      it = worlds_.emplace(file, Loaded{w.mapped_heights(), world_content_hash(w)}).first;
    }
    const std::string recorded = text_field(e.json, "world_hash", e.file);
    if (recorded != it->second.hash)
      throw InputError(e.file, "world_hash",
                       "'" + excerpt(recorded) + "', but world_file '" + excerpt(recorded_file) +
                           "' now holds a world of hash " + it->second.hash + " (changed since the run?)");
    return it->second.heights;
  }

 private:
  struct Loaded {
    Heightfield heights;
    std::string hash;
  };

  // As a replay finds it (resolve_recorded_file), made absolute: the key of the cache.
  static std::string resolve(const std::string& recorded, const std::string& summary) {
    return fs::absolute(resolve_recorded_file(recorded, summary, "world_file", "")).lexically_normal().string();
  }

  std::map<std::string, Loaded> worlds_;
};

// The episode's time series window and where its patch lies. `columns` is the header
// every series must share (set by the first).
void read_failure_series(Failure& r, const EpisodeSummary& e, std::vector<std::string>& columns,
                         std::string& columns_file, WorldCache& worlds) {
  const fs::path file = fs::path(e.file).parent_path() / "timeseries.csv";
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  const Series s = read_series(file.string());
  if (columns.empty()) {
    columns = s.columns;
    columns_file = s.file;
  } else if (s.columns != columns) {
    throw InputError(s.file, "", "header differs from that of " + columns_file +
                                     " (every time series of the archive shares its columns)", 1);
  }
  if (s.rows == 0) return;
  const int ct = s.column("t"), cx = s.column("x"), cy = s.column("y");
  const double t_from = s.at(s.rows - 1, ct) - kFailureWindow_s - kTimeSlack_s;
  std::size_t first = s.rows - 1;
  while (first > 0 && s.at(first - 1, ct) >= t_from) --first;
  r.series_length = s.rows - first;
  r.window.assign(s.values.begin() + static_cast<std::ptrdiff_t>(first * s.columns.size()), s.values.end());

  const double x = s.at(s.rows - 1, cx), y = s.at(s.rows - 1, cy);
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  r.heights = &worlds.heights_of(e);
  const GridGeometry& g = r.heights->geometry();
  r.ci = std::round((x - g.origin_x) / g.resolution);
  r.cj = std::round((y - g.origin_y) / g.resolution);
  r.patch_size = 2 * static_cast<int>(std::lround(kFailurePatchSide_m / 2 / g.resolution)) + 1;
}

// patch (N, P, P), patch_origin (N, 2), patch_resolution (N,): the layout of failures.hpp.
void put_patches(const std::vector<Failure>& fails, std::size_t p, std::vector<npz::Array>& out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> patch(fails.size() * p * p, nan), origin(fails.size() * 2, nan), res(fails.size(), nan);
  for (std::size_t k = 0; k < fails.size(); ++k) {
    const Failure& f = fails[k];
    if (!f.heights) continue;
    const GridGeometry& g = f.heights->geometry();
    const int half = (f.patch_size - 1) / 2;
    res[k] = g.resolution;
    origin[2 * k] = g.origin_x + (f.ci - half) * g.resolution;
    origin[2 * k + 1] = g.origin_y + (f.cj - half) * g.resolution;
    for (int r = 0; r < f.patch_size; ++r) {
      const double j = f.cj - half + r;
      if (j < 0 || j >= g.ny) continue;
      for (int c = 0; c < f.patch_size; ++c) {
        const double i = f.ci - half + c;
        if (i >= 0 && i < g.nx)
          patch[(k * p + static_cast<std::size_t>(r)) * p + static_cast<std::size_t>(c)] =
              f.heights->at(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  out.push_back(npz::float64("patch", {fails.size(), p, p}, patch));
  out.push_back(npz::float64("patch_origin", {fails.size(), 2}, origin));
  out.push_back(npz::float64("patch_resolution", {fails.size()}, res));
}

}  // namespace

FailureArchive failures_npz(const std::string& dir) {
  const std::vector<EpisodeSummary> summaries = load_episode_summaries(dir);
  FailureArchive result;
  result.episodes = summaries.size();
  std::vector<Failure> fails;
  std::vector<std::string> columns;
  std::string columns_file;
  WorldCache worlds;
  for (const EpisodeSummary& e : summaries) {
    if (!failed(e)) continue;
    Failure r = failure_of(e);
    read_failure_series(r, e, columns, columns_file, worlds);
    if (r.series_length == 0) ++result.without_series;
    fails.push_back(std::move(r));
  }
  result.failures = fails.size();
  // Without a failure that has one, the columns of the run's first time series, so that
  // archives of the same runs share series_columns (and C) even when N = 0.
  for (std::size_t k = 0; columns.empty() && k < summaries.size(); ++k) {
    const fs::path file = fs::path(summaries[k].file).parent_path() / "timeseries.csv";
    std::error_code ec;
    if (fs::exists(file, ec)) columns = read_series(file.string(), true).columns;
  }

  const std::size_t n = fails.size(), c = columns.size();
  std::size_t k_rows = 0, p = 0;
  for (const Failure& f : fails) {
    k_rows = std::max(k_rows, f.series_length);
    p = std::max(p, static_cast<std::size_t>(f.patch_size));
  }
  // Refused before the arrays are made: the archive is held in memory and a ZIP without
  // Zip64 stops at 4 GiB (a world of millimetre cells would make patches of 8001^2).
  const double bytes = 8.0 * n * (static_cast<double>(k_rows) * c + static_cast<double>(p) * p);
  if (bytes >= 4.0e9)
    throw std::length_error("the failures archive of " + dir + " would hold " + std::to_string(bytes / 1e9) +
                            " GB of series and patches, more than the 4 GiB of a ZIP without Zip64");

  const auto strings = [&fails](const char* name, std::string Failure::*field) {
    std::vector<std::string> v;
    for (const Failure& f : fails) v.push_back(f.*field);
    return npz::unicode(name, v);
  };
  std::vector<npz::Array> arrays{strings("episode_id", &Failure::id),
                                 strings("status", &Failure::status),
                                 strings("detail", &Failure::detail),
                                 strings("world", &Failure::world),
                                 strings("task", &Failure::task),
                                 strings("planner", &Failure::planner),
                                 strings("global", &Failure::global),
                                 strings("global_source", &Failure::global_source)};
  std::vector<std::int64_t> repetition, series_length, patch_size;
  std::vector<double> end_time, series(n * k_rows * c, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < n; ++k) {
    const Failure& f = fails[k];
    repetition.push_back(f.repetition);
    end_time.push_back(f.end_time_s);
    series_length.push_back(static_cast<std::int64_t>(f.series_length));
    patch_size.push_back(f.patch_size);
    std::copy(f.window.begin(), f.window.end(), series.begin() + static_cast<std::ptrdiff_t>(k * k_rows * c));
  }
  arrays.push_back(npz::int64("repetition", repetition));
  arrays.push_back(npz::float64("end_time_s", {n}, end_time));
  arrays.push_back(npz::unicode("series_columns", columns));
  arrays.push_back(npz::float64("series", {n, k_rows, c}, series));
  arrays.push_back(npz::int64("series_length", series_length));
  put_patches(fails, p, arrays);
  arrays.push_back(npz::int64("patch_size", patch_size));
  result.npz = npz::archive(arrays);
  return result;
}

}  // namespace capbench
