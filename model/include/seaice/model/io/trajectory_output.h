#pragma once
// cells.nc: the cells' trajectories as a CF-1.8 trajectory NetCDF-4 file (indexed ragged array,
// since cells appear and disappear). The layout is a contract read by `seaice validate` and the
// plotting scripts; docs/output.md describes it.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "seaice/model/core/cell_state.h"

namespace seaice {

struct TrajectoryOutputOptions {
  std::string scene_name;
  std::string start_date = "2000-01-01 00:00:00";  // CF time origin: "seconds since <start_date>"
  std::string projection = "cartesian";            // or "EPSG:3413"
  double output_interval = 86400.0;                // s
  bool geographic = false;                         // write lon/lat variables
};

// Per-record extras that are not part of IceCells.
struct TrajectoryExtras {
  std::span<const double> wind_u, wind_v;  // m/s, forcing wind at the cells, model-plane components
  std::span<const double> lon, lat;        // degrees; used only when options.geographic
  // Mean velocity over the preceding output interval (displacement / interval, m/s) and the
  // length of that interval (s), interval_velocity.h; IntervalVelocityTracker::kMissing where
  // undefined. Empty: every value is written as missing.
  std::span<const double> u_mean, v_mean, mean_velocity_interval;
};

class TrajectoryWriter {
 public:
  // Creates `path + ".tmp"`; close() renames it to `path`. If the writer is destroyed without
  // close(), the temporary file is removed, so no half-written cells.nc is ever left.
  TrajectoryWriter(const std::string& path, const TrajectoryOutputOptions& options);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  // Appends one record per cell at `time` (s since the start).
  void append(double time, const IceCells& cells, const TrajectoryExtras& extras);
  void close();

  // Reopens an existing, closed cells.nc to append (a restarted run continues the same file).
  static std::unique_ptr<TrajectoryWriter> reopen(const std::string& path);

 private:
  TrajectoryWriter() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seaice
