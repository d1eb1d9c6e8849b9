// The observed displacements of a cycle, for the cycled analysis and the ensemble filter
// (cycled_analysis.h (1) and (1')): which pairs of fixes are analysed, the fix intervals a run
// carries points for, and the cycled analysis's carried points.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/observations/positions.h"

namespace seaice {

bool CycledAnalysisSettings::isFixInterval(double gap) const {
  // The rule of the validation's fix intervals (positions.h), with the cycle as shortest.
  return FixIntervalSettings{max_gap, cycle, max_fix_interval}.isFixInterval(gap);
}

std::vector<CarriedFixInterval> carriedFixIntervals(const ObservationSet& observations,
                                                    const CycledAnalysisSettings& settings,
                                                    double start, double first, double end) {
  std::vector<CarriedFixInterval> out;
  if (settings.max_fix_interval <= 0.0) return out;
  for (std::size_t k = 0; k < observations.trajectories.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    for (std::size_t i = 1; i < t.size(); ++i) {
      const double ta = t.time[i - 1], tb = t.time[i];
      if (!settings.isFixInterval(tb - ta) || ta < first - 1e-6 || tb > end + 1e-6) continue;
      // The start of the cycle (t_k, t_k + T] that holds t_b.
      const double cycle_start =
          start + (std::ceil((tb - start) / settings.cycle - 1e-9) - 1.0) * settings.cycle;
      if (ta >= cycle_start - 1e-6) continue;  // begins in that cycle: the forecast starts it
      out.push_back({k, i, cycle_start});
    }
  }
  return out;
}

std::vector<CycleDisplacement> cycleDisplacements(const ObservationSet& observations,
                                                  const CycledAnalysisSettings& settings,
                                                  const std::vector<CarriedFixInterval>& carried,
                                                  double t0, double t1) {
  std::vector<CycleDisplacement> out;
  for (std::size_t k = 0; k < observations.trajectories.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    CycleDisplacement e;
    e.trajectory = k;
    e.used = t.used;
    if (t.positionAt(t0, settings.max_gap, e.start_x, e.start_y) &&
        t.positionAt(t1, settings.max_gap, e.end_x, e.end_y)) {
      e.start_time = t0;
      e.end_time = t1;
      e.interval = t1 - t0;
      out.push_back(e);
      continue;
    }
    if (settings.max_fix_interval <= 0.0) continue;
    const auto after_t0 = std::upper_bound(t.time.begin(), t.time.end(), t0 + 1e-6);
    for (auto it = std::max(after_t0, t.time.begin() + 1); it != t.time.end() && *it <= t1 + 1e-6;
         ++it) {
      const auto i = static_cast<std::size_t>(it - t.time.begin());
      const double ta = t.time[i - 1], tb = t.time[i];
      if (!settings.isFixInterval(tb - ta)) continue;
      e.start_time = ta;
      e.start_x = t.x[i - 1];
      e.start_y = t.y[i - 1];
      e.end_time = tb;
      e.end_x = t.x[i];
      e.end_y = t.y[i];
      e.interval = tb - ta;
      e.carried = -1;
      if (ta < t0 - 1e-6) {
        const auto at = std::lower_bound(carried.begin(), carried.end(), std::make_pair(k, i),
                                         [](const CarriedFixInterval& a, const auto& key) {
                                           return std::make_pair(a.trajectory, a.fix) < key;
                                         });
        if (at == carried.end() || at->trajectory != k || at->fix != i) continue;
        e.carried = static_cast<long>(at - carried.begin());
      }
      out.push_back(e);
    }
  }
  return out;
}

void CycledAnalysis::startCarriedPoints(const Model& model) {
  const double first = model.time();
  carried_points_ = std::make_unique<PassivePointTracker>(settings_.model_operator);
  carried_fixes_ = carriedFixIntervals(observations_, settings_, start_, first, end_);
  if (settings_.max_fix_interval <= 0.0) {
    // Say what is left out: a user of RGPS-style data would otherwise see nothing analysed.
    // The intervals the rule would take with no upper bound.
    CycledAnalysisSettings unbounded = settings_;
    unbounded.max_fix_interval = std::numeric_limits<double>::infinity();
    long intervals = 0, buoys = 0;
    for (const ObservedTrajectory& t : observations_.trajectories) {
      if (!t.used) continue;
      long n = 0;
      for (std::size_t i = 1; i < t.size(); ++i) {
        if (unbounded.isFixInterval(t.time[i] - t.time[i - 1]) && t.time[i] > first) ++n;
      }
      intervals += n;
      buoys += n > 0 ? 1 : 0;
    }
    if (intervals > 0) {
      spdlog::warn(
          "cycled analysis: {} intervals of {} used buoys between fixes more than max_gap_hours "
          "and at least a cycle apart are not analysed (assimilation."
          "analysis_max_fix_interval_days = 0); set it (RGPS-style data: 6) to analyse them",
          intervals, buoys);
    }
  }
  for (const CarriedFixInterval& c : carried_fixes_) {
    const ObservedTrajectory& t = observations_.trajectories[c.trajectory];
    carried_points_->add(
        {t.id, t.time[c.fix - 1], t.x[c.fix - 1], t.y[c.fix - 1], {c.cycle_start}});
  }
  if (!carried_fixes_.empty()) carried_points_->start(first, model.cells());
}

}  // namespace seaice
