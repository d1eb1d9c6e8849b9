#include "seaice/assimilation/observed_trajectories.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "seaice/model/io/time_utils.h"
#include "seaice/observations/positions.h"

namespace seaice {

bool ObservationErrors::IsValid(std::string* error) const {
  // The fixes of IABP buoys and RGPS points are good to 200-300 m; a smaller error would make the
  // whitened residuals claim a precision the data do not have.
  if (!(position >= 200.0) || !std::isfinite(position)) {
    if (error) *error = "observation position error must be at least 200 m (IABP/RGPS: 200-300 m)";
    return false;
  }
  return true;
}

bool ObservedTrajectory::positionAt(double t, double max_gap, double& px, double& py) const {
  return interpolatedPosition(time, x, y, t, max_gap, px, py);
}

std::size_t ObservationSet::usedCount() const {
  return static_cast<std::size_t>(std::count_if(trajectories.begin(), trajectories.end(),
                                                [](const auto& t) { return t.used; }));
}

std::size_t ObservationSet::withheldCount() const { return trajectories.size() - usedCount(); }

std::vector<std::string> ObservationSet::usedIds() const {
  std::vector<std::string> ids;
  for (const auto& t : trajectories)
    if (t.used) ids.push_back(t.id);
  return ids;
}

std::vector<std::string> ObservationSet::withheldIds() const {
  std::vector<std::string> ids;
  for (const auto& t : trajectories)
    if (!t.used) ids.push_back(t.id);
  return ids;
}

bool ObservationLoadOptions::IsValid(std::string* error) const {
  if (buoys.empty()) {
    if (error) *error = "no buoy source given";
    return false;
  }
  if (!(end > begin)) {
    if (error) *error = "the observation window is empty (end <= begin)";
    return false;
  }
  if (min_records < 2) {
    if (error) *error = "min_records must be at least 2";
    return false;
  }
  return selection.IsValid(error) && qc.IsValid(error) && csv_mapping.IsValid(error) &&
         errors.IsValid(error);
}

ObservationSet loadObservations(const ObservationLoadOptions& options, const Scene& scene,
                                const MapProjection& projection) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(options.buoys + ": " + error);
  std::vector<ReadIssue> issues;
  std::vector<Trajectory> raw = readTrajectorySource(options.buoys, options.csv_mapping, &issues);
  if (raw.empty()) {
    std::string message = options.buoys + ": no buoy trajectories could be read";
    if (!issues.empty())
      message += " (" + issues.front().file + ": " + issues.front().message + ")";
    throw std::runtime_error(message);
  }
  // The scene clock: s since 00 UTC of the scene's start date.
  const double epoch_of_start = unixTime(scene.info.start_date, 0.0);  // s since 1970
  const double first = epoch_of_start + options.begin, last = epoch_of_start + options.end;
  // Cut to the window first (with a margin for QC's spike and stationarity tests), then QC.
  const double margin = options.qc.stationary_window;
  for (auto& trajectory : raw) {
    std::vector<bool> keep(trajectory.size());
    for (std::size_t k = 0; k < trajectory.size(); ++k) {
      keep[k] = trajectory.time[k] >= first - margin && trajectory.time[k] <= last + margin;
    }
    trajectory.keepOnly(keep);
  }
  std::erase_if(raw, [](const Trajectory& t) { return t.size() == 0; });
  qualityControl(raw, options.qc);

  ObservationSet set;
  set.errors = options.errors;
  for (const auto& trajectory : raw) {
    ObservedTrajectory observed;
    observed.id = trajectory.id;
    observed.used = options.selection.uses(trajectory.id);
    for (std::size_t k = 0; k < trajectory.size(); ++k) {
      const double t = trajectory.time[k];
      if (t < first || t > last) continue;
      const Point2 p = projection.forward(trajectory.longitude[k], trajectory.latitude[k]);
      observed.time.push_back(t - epoch_of_start);
      observed.x.push_back(p.x());
      observed.y.push_back(p.y());
      observed.longitude.push_back(trajectory.longitude[k]);
      observed.latitude.push_back(trajectory.latitude[k]);
    }
    if (static_cast<int>(observed.size()) >= options.min_records) {
      set.trajectories.push_back(std::move(observed));
    }
  }
  std::sort(set.trajectories.begin(), set.trajectories.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  // Two sources may carry the same buoy: a repeated id would be tracked twice and counted twice.
  for (std::size_t k = 1; k < set.trajectories.size(); ++k) {
    if (set.trajectories[k].id == set.trajectories[k - 1].id) {
      throw std::runtime_error(options.buoys + ": buoy id '" + set.trajectories[k].id +
                               "' appears in more than one trajectory");
    }
  }
  if (set.trajectories.empty()) {
    throw std::runtime_error(options.buoys + ": no buoy has " +
                             std::to_string(options.min_records) +
                             " records inside the assimilation window after quality control");
  }
  return set;
}

}  // namespace seaice
