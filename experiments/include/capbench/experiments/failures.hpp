#pragma once
// The failures of a run folder as one NumPy archive, for a Python user with numpy alone:
// `d = numpy.load(FILE)` gives the arrays below (`capbench export-failures DIR --out FILE`).
//
// The archive is a .npz: an uncompressed (stored) ZIP of .npy files, format version 1.0,
// every number little endian, every array in C order. It holds one entry per episode of
// DIR whose summary.json says "success": false, sorted by episode id; N is their number.
//
//   name              dtype  shape      content
//   episode_id        <U{n}  (N,)       summary "episode_id" (else the folder's name)
//   status            <U{n}  (N,)       summary "status": timeout, tipped_over, ...
//   detail            <U{n}  (N,)       summary "detail" ("" where it has none)
//   world             <U{n}  (N,)       summary "world" (the world's name)
//   task              <U{n}  (N,)       summary "task"
//   planner           <U{n}  (N,)       summary "planner" (the planner entry's name)
//   global            <U{n}  (N,)       summary "global" (the global source entry's name)
//   global_source     <U{n}  (N,)       summary "global_plan.source" (else "global")
//   repetition        <i8    (N,)       summary "repetition" (0 where it has none)
//   end_time_s        <f8    (N,)       [s] metrics.episode_time_s; NaN where null (an
//                                       episode that never drove: invalid_start, ...)
//   series_columns    <U{n}  (C,)       the header of timeseries.csv, as read from the
//                                       files: t [s], x, y, z [m], roll, pitch, yaw [rad],
//                                       v, cmd_v [m/s], omega, cmd_omega [rad/s],
//                                       stability_margin [rad], H (1: heading
//                                       traversable, 0: not) today (EpisodeSample,
//                                       metrics.hpp); every series must share it; where
//                                       no failure has one, the header of the run's
//                                       first timeseries.csv; C = 0 where it has none
//   series            <f8    (N, K, C)  the rows of each timeseries.csv with
//                                       t >= t_last - 10 s (t_last: its last row's t,
//                                       which is the episode's end; 1e-6 s of slack for
//                                       the log's 9 digits), in file order; K = the most
//                                       rows any window has; a shorter window is padded
//                                       with NaN at the END (rows series_length[k]..K-1);
//                                       a NaN or inf the log holds (a diverged state)
//                                       is kept as it is
//   series_length     <i8    (N,)       the valid rows of series[k]; 0 for an episode
//                                       without timeseries.csv or without rows in it
//                                       (a run copied with summaries only): all NaN
//   patch             <f8    (N, P, P)  [m] the world's mapped heights (trees burnt in,
//                                       World::mapped_heights) on a square of side 8 m
//                                       centred on the grid sample nearest to the
//                                       episode's last (x, y), at the world's own
//                                       resolution: patch[k, r, c] is the sample at
//                                       x = patch_origin[k, 0] + c * res,
//                                       y = patch_origin[k, 1] + r * res (row index = y,
//                                       column index = x); NaN off the map. Its side is
//                                       patch_size[k] = 2 * round(4 m / res) + 1 (odd; the
//                                       sample nearest to the last position is
//                                       patch[k, (size-1)/2, (size-1)/2]);
//                                       P = the largest patch_size, a smaller patch (a
//                                       world of coarser resolution) padded with NaN at
//                                       the END of both axes
//   patch_size        <i8    (N,)       the valid side of patch[k]; 0 where there is no
//                                       patch: no time series, or a non-finite last (x, y)
//   patch_origin      <f8    (N, 2)     [m] (x, y) of patch[k, 0, 0]; NaN where
//                                       patch_size is 0
//   patch_resolution  <f8    (N,)       [m] the world's sample spacing; NaN where
//                                       patch_size is 0
//
// Strings are numpy unicode ('<U{n}': n UCS-4 code points per element, zero padded,
// n = the longest string of the array, at least 1). With no failure every array has N = 0
// (shapes (0,), (0, 0, C), (0, 0, 0), (0, 2)).
//
// The world of an episode is its summary's world_file, relative to the working directory
// or to the folder of the experiment file DIR/run.json names (as `capbench episode
// --replay` resolves it), loaded once per file; its content hash must equal the
// summary's world_hash, so that a patch never shows a world the episode did not run on.
// Bad input (a summary without a field, a malformed timeseries.csv, time series with
// different headers, a missing or changed world) throws InputError naming the file and
// the field; the archive is built whole in memory, so nothing is written before that.
// An archive past 4 GiB (the ZIP limit without Zip64) is refused with std::length_error.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace capbench {

// The window of time series before an episode's end, and the side of the terrain square
// around its last position.
constexpr double kFailureWindow_s = 10.0;  // [s]
constexpr double kFailurePatchSide_m = 8.0;  // [m]

struct FailureArchive {
  std::string npz;                 // the archive's bytes
  std::size_t episodes = 0;        // episodes in DIR
  std::size_t failures = 0;        // N: those that did not reach the goal
  std::size_t without_series = 0;  // failures without timeseries.csv (or with no rows)
};

// The archive of the failures of the run folder DIR (the format above).
FailureArchive failures_npz(const std::string& dir);

// The .npy and .npz writer the archive is made with.
namespace npz {

// One array: its name in the archive (without ".npy"), numpy's dtype descriptor, its
// shape and its elements' bytes in C order.
struct Array {
  std::string name;
  std::string dtype;  // "<f8", "<i8", "<U7"
  std::vector<std::size_t> shape;
  std::string data;
};

Array float64(std::string name, std::vector<std::size_t> shape, const std::vector<double>& values);
Array int64(std::string name, const std::vector<std::int64_t>& values);
// UTF-8 strings as '<U{n}' (n the most code points, at least 1); an invalid UTF-8 byte
// becomes U+FFFD.
Array unicode(std::string name, const std::vector<std::string>& utf8);

// The .npy file (format version 1.0: magic, header dict padded to a multiple of 64
// bytes, data). Throws std::logic_error when the data does not fill the shape.
std::string npy(const Array& a);

// The .npz file: a stored ZIP of "<name>.npy" for each array, in the order given, with a
// fixed date (1980-01-01), so that the same arrays make the same bytes. Throws
// std::length_error past what a ZIP without its Zip64 extension holds (4 GiB, 65535
// entries).
std::string archive(const std::vector<Array>& arrays);

// ZIP's CRC-32 (ISO 3309 / IEEE 802.3, reflected, as zlib's crc32).
std::uint32_t crc32(std::string_view bytes);

}  // namespace npz

}  // namespace capbench
