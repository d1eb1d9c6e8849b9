#include "seaice/observations/positions.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "seaice/observations/time.h"

namespace seaice {

bool interpolatedPosition(std::span<const double> time, std::span<const double> x,
                          std::span<const double> y, double t, double max_gap, double& px,
                          double& py) {
  if (time.empty() || t < time.front() || t > time.back()) return false;
  const std::size_t k =
      static_cast<std::size_t>(std::lower_bound(time.begin(), time.end(), t) - time.begin());
  if (time[k] == t) {
    px = x[k];
    py = y[k];
    return true;
  }
  const double dt = time[k] - time[k - 1];  // s
  if (dt > max_gap) return false;
  const double s = (t - time[k - 1]) / dt;
  px = x[k - 1] + s * (x[k] - x[k - 1]);
  py = y[k - 1] + s * (y[k] - y[k - 1]);
  return true;
}

bool FixedTimeSettings::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(interval > 0.0) || std::fmod(kSecondsPerDay, interval) != 0.0) {
    return fail("fixed-time interval must be a positive divisor of a day (s)");
  }
  if (!(max_gap > 0.0)) return fail("fixed-time max_gap must be > 0 s");
  return true;
}

FixedTimePositions positionsAtFixedTimes(const Trajectory& t, const MapProjection& projection,
                                         const FixedTimeSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  FixedTimePositions out;
  out.id = t.id;
  const std::size_t n = t.size();
  if (n == 0) return out;
  std::vector<double> plane_x(n), plane_y(n);  // m
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 p = projection.forward(t.longitude[i], t.latitude[i]);
    plane_x[i] = p.x();
    plane_y[i] = p.y();
  }
  const double first = std::ceil(t.time.front() / settings.interval) * settings.interval;
  for (double ft = first; ft <= t.time.back(); ft += settings.interval) {
    Point2 p;
    if (!interpolatedPosition(t.time, plane_x, plane_y, ft, settings.max_gap, p.x(), p.y())) {
      continue;  // inside a gap
    }
    const LonLat geographic = projection.inverse(p);
    out.time.push_back(ft);
    out.x.push_back(p.x());
    out.y.push_back(p.y());
    out.longitude.push_back(geographic.lon_deg);
    out.latitude.push_back(geographic.lat_deg);
  }
  return out;
}

std::vector<DailyVelocity> dailyVelocities(const FixedTimePositions& positions,
                                           const MapProjection& projection) {
  std::map<long long, std::size_t> at;  // time in s -> index
  for (std::size_t i = 0; i < positions.time.size(); ++i) {
    at[std::llround(positions.time[i])] = i;
  }
  std::vector<DailyVelocity> out;
  // The position at a fixed time, or false where the fixed times have none.
  auto position = [&](double t, double& x, double& y) {
    const auto found = at.find(std::llround(t));
    if (found == at.end()) return false;
    x = positions.x[found->second];
    y = positions.y[found->second];
    return true;
  };
  for (const auto& [seconds, i0] : at) {
    if (seconds % 86400 != 0) continue;
    DailyVelocity d;
    if (!dailyVelocityOf(position, positions.time[i0], d.x, d.y, d.u, d.v)) continue;
    const std::size_t i1 = at.at(seconds + 43200);  // the 12 UTC position
    d.id = positions.id;
    d.time = positions.time[i1];
    d.day = dayIndex(positions.time[i0]);
    d.longitude = positions.longitude[i1];
    d.latitude = positions.latitude[i1];
    const Eigen::Vector2d en = projection.gridToEastNorth({d.u, d.v}, d.longitude, d.latitude);
    d.u_east = en.x();
    d.v_north = en.y();
    out.push_back(d);
  }
  return out;
}

bool FixIntervalSettings::isFixInterval(double gap) const {
  return max_interval > 0.0 && gap > max_gap && gap >= min_interval && gap <= max_interval;
}

bool FixIntervalSettings::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(max_gap > 0.0)) return fail("fix intervals: max_gap must be > 0 s");
  if (!(min_interval > 0.0)) return fail("fix intervals: min_interval must be > 0 s");
  if (!(max_interval >= 0.0) || !std::isfinite(max_interval)) {
    return fail("fix intervals: the longest interval must be >= 0 s (0: none)");
  }
  if (max_interval > 0.0 && max_interval < min_interval) {
    return fail("fix intervals: the longest interval is shorter than the shortest (1 day)");
  }
  return true;
}

std::vector<FixInterval> fixIntervals(const Trajectory& t, const MapProjection& projection,
                                      const FixIntervalSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<FixInterval> out;
  if (settings.max_interval <= 0.0) return out;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!settings.isFixInterval(t.time[i] - t.time[i - 1])) continue;
    const Point2 a = projection.forward(t.longitude[i - 1], t.latitude[i - 1]);
    const Point2 b = projection.forward(t.longitude[i], t.latitude[i]);
    FixInterval f;
    f.id = t.id;
    f.start = t.time[i - 1];
    f.end = t.time[i];
    f.x0 = a.x();
    f.y0 = a.y();
    f.x1 = b.x();
    f.y1 = b.y();
    f.u = (f.x1 - f.x0) / f.duration();
    f.v = (f.y1 - f.y0) / f.duration();
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<IntervalDay> noonsOfInterval(double start, double end) {
  std::vector<IntervalDay> out;
  for (long d = static_cast<long>(std::ceil((start - 43200.0) / kSecondsPerDay - 1e-9));
       d * kSecondsPerDay + 43200.0 < end; ++d) {
    out.push_back({d, (d * kSecondsPerDay + 43200.0 - start) / (end - start), 1.0});
  }
  return out;
}

std::vector<IntervalDay> daysOfInterval(double start, double end) {
  std::vector<IntervalDay> out;
  const double length = end - start;  // s
  for (long d = static_cast<long>(std::floor(start / kSecondsPerDay)); d * kSecondsPerDay < end;
       ++d) {
    const double from = std::max(start, d * kSecondsPerDay);
    const double to = std::min(end, (d + 1) * kSecondsPerDay);
    if (to <= from) continue;
    out.push_back({d, (0.5 * (from + to) - start) / length, (to - from) / length});
  }
  return out;
}

}  // namespace seaice
