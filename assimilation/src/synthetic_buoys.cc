#include "seaice/assimilation/synthetic_buoys.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>

#include "seaice/assimilation/passive_points.h"

namespace seaice {

namespace {

// Lattice points over the ice cells' bounding box that lie within half a spacing of an ice cell
// and at least `margin` from the box's edges (the domain's walls when the ice fills it) and from
// every coastal cell.
std::vector<Point2> latticeOverIce(const IceCells& cells, const CoastCells& coast, double spacing,
                                   double margin) {
  std::vector<Point2> points;
  if (cells.size() == 0) return points;
  const auto [x_lo, x_hi] = std::minmax_element(cells.x.begin(), cells.x.end());
  const auto [y_lo, y_hi] = std::minmax_element(cells.y.begin(), cells.y.end());
  const double x0 = *x_lo + margin, x1 = *x_hi - margin;
  const double y0 = *y_lo + margin, y1 = *y_hi - margin;
  const double reach2 = 0.25 * spacing * spacing;  // m^2, (spacing / 2)^2
  for (double y = y0; y <= y1 + 1e-6; y += spacing) {
    for (double x = x0; x <= x1 + 1e-6; x += spacing) {
      bool near_ice = false;
      for (std::size_t i = 0; i < cells.size() && !near_ice; ++i) {
        const double dx = cells.x[i] - x, dy = cells.y[i] - y;
        near_ice = dx * dx + dy * dy <= reach2;
      }
      bool near_coast = false;
      for (std::size_t j = 0; j < coast.size() && !near_coast; ++j) {
        const double dx = coast.x[j] - x, dy = coast.y[j] - y;
        near_coast = dx * dx + dy * dy < margin * margin;
      }
      if (near_ice && !near_coast) points.emplace_back(x, y);
    }
  }
  return points;
}

}  // namespace

bool SyntheticBuoySettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "synthetic buoys: " + message;
    return false;
  };
  if (layout != "lattice" && layout != "cells") return fail("layout must be lattice or cells");
  if (!(spacing > 0.0) || !(rgps_spacing > 0.0)) return fail("spacings must be positive");
  if (!(margin >= 0.0)) return fail("margin must not be negative");
  if (layout == "cells" && count < 1) return fail("count must be at least 1");
  if (!(interval > 0.0) || !(rgps_interval > 0.0)) return fail("intervals must be positive");
  if (!(noise >= 0.0)) return fail("noise must not be negative");
  return true;
}

ObservationSet syntheticObservations(Model& truth, double duration,
                                     const SyntheticBuoySettings& settings,
                                     const ObservationErrors& errors) {
  std::string error;
  if (!settings.IsValid(&error) || !errors.IsValid(&error)) throw std::invalid_argument(error);
  if (!(duration > 0.0)) throw std::invalid_argument("synthetic buoys: duration must be positive");
  const double t0 = truth.time(), t1 = t0 + duration;                                  // s
  const double interval = settings.rgps ? settings.rgps_interval : settings.interval;  // s

  std::vector<Point2> starts;
  if (settings.rgps) {
    starts = latticeOverIce(truth.cells(), truth.coast(), settings.rgps_spacing, settings.margin);
  } else if (settings.layout == "lattice") {
    starts = latticeOverIce(truth.cells(), truth.coast(), settings.spacing, settings.margin);
  } else {
    const IceCells& cells = truth.cells();
    const std::size_t stride =
        std::max<std::size_t>(1, cells.size() / static_cast<std::size_t>(settings.count));
    for (std::size_t i = 0; i < cells.size(); i += stride)
      starts.emplace_back(cells.x[i], cells.y[i]);
  }
  if (starts.empty()) throw std::runtime_error("synthetic buoys: the layout holds no ice");

  PassivePointTracker tracker;
  std::vector<double> times;
  for (double t = t0; t <= t1 + 1e-6; t += interval) times.push_back(std::min(t, t1));
  for (std::size_t k = 0; k < starts.size(); ++k) {
    char label[32];
    std::snprintf(label, sizeof label, "syn%04zu", k);
    tracker.add(PassivePoint{label, t0, starts[k].x(), starts[k].y(), times});
  }
  tracker.start(t0, truth.cells());
  truth.advanceTo(t1, tracker.observer());

  // Noise drawn point by point and fix by fix in a fixed order from one seeded generator, so the
  // set depends only on the seed (and on libstdc++'s normal_distribution).
  std::mt19937_64 generator(settings.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  ObservationSet set;
  set.errors = errors;
  for (std::size_t k = 0; k < tracker.size(); ++k) {
    ObservedTrajectory trajectory;
    trajectory.id = tracker.point(k).label;
    for (const TrackedPosition& p : tracker.recorded(k)) {
      const double nx = settings.noise * normal(generator), ny = settings.noise * normal(generator);
      if (!p.valid) continue;
      trajectory.time.push_back(p.time);
      trajectory.x.push_back(p.x + nx);
      trajectory.y.push_back(p.y + ny);
      double lon = std::numeric_limits<double>::quiet_NaN(), lat = lon;
      if (const MapProjection* projection = truth.projection()) {
        const LonLat ll = projection->inverse(Point2(p.x + nx, p.y + ny));
        lon = ll.lon_deg;
        lat = ll.lat_deg;
      }
      trajectory.longitude.push_back(lon);
      trajectory.latitude.push_back(lat);
    }
    if (trajectory.size() >= 2) set.trajectories.push_back(std::move(trajectory));
  }
  return set;
}

void applySelection(ObservationSet& observations, const BuoySelection& selection) {
  for (auto& trajectory : observations.trajectories)
    trajectory.used = selection.uses(trajectory.id);
}

}  // namespace seaice
