#pragma once
// Derived buoy quantities: positions at fixed UTC times and daily velocities, in the model plane
// and in east/north components.
//
// Positions at fixed times (00 and 12 UTC by default) are linear interpolations in the model plane
// between the two records that bracket the time, and only when those records are at most max_gap
// apart (a record exactly at the time is used as it is). Daily velocity for day D is the centred
// difference (P(D+1 00 UTC) - P(D 00 UTC)) / 1 day, placed at D 12 UTC with the 12 UTC position:
// the mean velocity over the day, which is what the model's daily-mean velocity is compared with.
#include <span>
#include <string>
#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

// The position at time t (s) of records at `time` (s, increasing) with plane coordinates x, y
// (m): a record exactly at t as it is; otherwise linear in the plane between the two records
// that bracket t, when they are at most max_gap (s) apart. False outside the records or inside a
// longer gap. The one implementation of the rule: the fixed-time positions below (validation)
// and the assimilation layer's observed trajectories (nudging, estimation, scoring).
bool interpolatedPosition(std::span<const double> time, std::span<const double> x,
                          std::span<const double> y, double t, double max_gap, double& px,
                          double& py);

// The daily velocity of the day that starts at `day_start` (s; 00 UTC), by the rule above, from
// any position source `position(t, x, y) -> bool` (m, model plane): the displacement from 00 to
// 24 UTC over one day, placed at the 12 UTC position. False when any of the three positions is
// missing. The one implementation of the rule: dailyVelocities below (epoch time) and the
// assimilation layer's scoring (the model clock).
template <class PositionAt>
bool dailyVelocityOf(const PositionAt& position, double day_start, double& x, double& y, double& u,
                     double& v) {
  constexpr double day = 86400.0;  // s
  double x0, y0, x1, y1;
  if (!position(day_start, x0, y0) || !position(day_start + day, x1, y1) ||
      !position(day_start + 0.5 * day, x, y)) {
    return false;
  }
  u = (x1 - x0) / day;  // m/s
  v = (y1 - y0) / day;  // m/s
  return true;
}

struct FixedTimeSettings {
  double interval = 12.0 * 3600.0;  // s between fixed times (a divisor of a day)
  double max_gap = 12.0 * 3600.0;   // s, longest record gap bridged by interpolation
  bool IsValid(std::string* error) const;
};

struct FixedTimePositions {
  std::string id;
  std::vector<double> time;                 // s since epoch, multiples of the interval
  std::vector<double> x, y;                 // m, model plane
  std::vector<double> longitude, latitude;  // degrees
};

FixedTimePositions positionsAtFixedTimes(const Trajectory& trajectory,
                                         const MapProjection& projection,
                                         const FixedTimeSettings& settings);

struct DailyVelocity {
  std::string id;
  double time;                 // s since epoch, 12 UTC of the day
  long day;                    // days since epoch
  double x, y;                 // m, model plane, position at 12 UTC
  double longitude, latitude;  // degrees
  double u, v;                 // m/s, model-plane components
  double u_east, v_north;      // m/s, east/north components
};

// Needs fixed times at 00 and 12 UTC (interval dividing 12 h); days missing any of the three
// positions are skipped.
std::vector<DailyVelocity> dailyVelocities(const FixedTimePositions& positions,
                                           const MapProjection& projection);

// Fix intervals: observations as they come (RGPS-style points observed every 1-6 days at any hour,
// or a buoy's longer gaps). Two consecutive records further apart than max_gap (so that the
// fixed-time positions above do not bridge them), at least min_interval and at most max_interval
// apart, observe the mean velocity over their own interval, (p_b - p_a) / (t_b - t_a).
struct FixIntervalSettings {
  double max_gap = 12.0 * 3600.0;  // s, the fixed-time rule's longest bridged gap
  double min_interval = 86400.0;   // s, shortest interval (a shorter one holds sub-daily motion)
  double max_interval = 0.0;       // s, D, longest interval (0: no fix intervals)
  bool isFixInterval(double gap) const;  // > max_gap, >= min_interval, <= max_interval
  bool IsValid(std::string* error) const;
};

struct FixInterval {
  std::string id;
  double start = 0.0, end = 0.0;  // s since epoch, t_a and t_b
  double x0 = 0.0, y0 = 0.0;      // m, model plane, p_a
  double x1 = 0.0, y1 = 0.0;      // m, model plane, p_b
  double u = 0.0, v = 0.0;        // m/s, (p_b - p_a) / (t_b - t_a)
  double duration() const { return end - start; }
  double xAt(double share) const { return x0 + share * (x1 - x0); }  // m, linear along
  double yAt(double share) const { return y0 + share * (y1 - y0); }  // m
};

// The trajectory's fix intervals in time order (records projected to the plane).
std::vector<FixInterval> fixIntervals(const Trajectory& trajectory, const MapProjection& projection,
                                      const FixIntervalSettings& settings);

// The UTC days of [t_a, t_b) (s on a clock whose day 0 starts at 00 UTC: epoch or model time).
struct IntervalDay {
  long day = 0;         // days on that clock
  double share = 0.0;   // (t - t_a) / (t_b - t_a) at the point of the day taken
  double weight = 0.0;  // the day's weight
};
// The days whose noon lies in [t_a, t_b), each at its noon, weight 1: one value per day, for an
// interval's velocity used as a day's observation (the baselines' analysis buoy-days).
std::vector<IntervalDay> noonsOfInterval(double start, double end);
// Every day that [t_a, t_b) overlaps, at its overlap's midpoint, weighted by the overlap's share of
// the interval (the weights sum to 1): the interval mean of a quantity given per day (the model's
// daily fields) is sum weight_d q_d(p(share_d)). Exact for a uniform field whose velocity is linear
// in time when the interval is a whole number of days (the partial first and last days cancel).
std::vector<IntervalDay> daysOfInterval(double start, double end);

}  // namespace seaice
