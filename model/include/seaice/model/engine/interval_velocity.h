#pragma once
// The velocity consistent with the written trajectory: for each cell and output record, the mean
// velocity over the preceding output interval, displacement / interval, measured from the cell's
// previous record (or from its birth, for a cell created inside the interval). This is what a buoy
// measures (its daily velocity is a displacement over a day), unlike the instantaneous velocity
// after a full step, which the velocity smoothing (coastal zeros included), the new cells at rest
// and the cells returned from land at rest bias low near coasts (issue 7, section 1).
//
// The Simulation calls observe() after every full step (so that a cell born inside an interval is
// anchored at its birth position and time) and record() at every output time. The anchors are
// written to and read from restart files, so that a restarted run continues bit for bit.
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "seaice/model/core/cell_state.h"

namespace seaice {

// Where and when each live cell was last recorded (or born): the start of its current interval.
struct IntervalAnchors {
  std::vector<std::int64_t> id;
  std::vector<double> x, y;  // m, model plane
  std::vector<double> time;  // s since the scene start
  std::size_t size() const { return id.size(); }
};

class IntervalVelocityTracker {
 public:
  // Value written where the mean velocity is undefined (the first record of a cell, or a cell born
  // at the record's own time): CF _FillValue of cells.nc, NetCDF's default double fill.
  static constexpr double kMissing = 9.9692099683868690e+36;

  // Anchors every cell not seen before at its current position and `time` (s): its birth.
  void observe(double time, const IceCells& cells);

  // At an output record at `time` (s): fills, per cell, the mean velocity (m/s) since its anchor
  // and the length of that period (s), kMissing where the period is zero (a cell first seen now),
  // then moves every anchor to the record and forgets the cells that are gone. Calls observe()
  // first, so a cell never seen before gets kMissing.
  void record(double time, const IceCells& cells, std::vector<double>& u_mean,
              std::vector<double>& v_mean, std::vector<double>& period);

  // The anchors of the given (live) cells, in their order, for a restart file.
  IntervalAnchors anchors(const IceCells& cells) const;
  // Replaces the state by restart-file anchors; throws std::invalid_argument on repeated ids or
  // arrays of different lengths.
  void restore(const IntervalAnchors& anchors);

 private:
  struct Anchor {
    double x, y;  // m
    double time;  // s
  };
  std::unordered_map<std::int64_t, Anchor> anchors_;
  std::unordered_map<std::int64_t, Anchor> next_;  // scratch for record()
};

}  // namespace seaice
