#pragma once
// RGPS-style observation times for the twins of the cycled analysis and the ensemble filter
// (cycled_analysis.h (1')): the used buoys of a synthetic set thinned to irregular fixes.
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include "seaice/assimilation/observed_trajectories.h"

namespace seaice::testing {

// Buoy j (its rank among the used ones) keeps its first fix at hour 5 j mod 24 (and 7 minutes),
// then one every 1.5, 2.25 or 3 days in turn (positions interpolated from the hourly truth
// fixes, which carry the noise); the withheld buoys keep their hourly fixes, for the daily scores.
inline void thinUsedToIrregularFixes(ObservationSet& observations) {
  const std::array<double, 3> intervals = {1.5 * 86400.0, 2.25 * 86400.0, 3.0 * 86400.0};
  int j = 0;
  for (ObservedTrajectory& t : observations.trajectories) {
    if (!t.used) continue;
    ObservedTrajectory thin = t;
    thin.time.clear();
    thin.x.clear();
    thin.y.clear();
    thin.longitude.clear();
    thin.latitude.clear();
    int step = j;
    for (double when = ((5 * j) % 24) * 3600.0 + 420.0; when <= t.time.back(); ++step) {
      double x, y;
      if (t.positionAt(when, 2.0 * 3600.0, x, y)) {
        thin.time.push_back(when);
        thin.x.push_back(x);
        thin.y.push_back(y);
        thin.longitude.push_back(std::nan(""));
        thin.latitude.push_back(std::nan(""));
      }
      when += intervals[static_cast<std::size_t>(step) % intervals.size()];
    }
    t = std::move(thin);
    ++j;
  }
}

}  // namespace seaice::testing
