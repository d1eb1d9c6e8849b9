#include "seaice/model/engine/observation_operator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "seaice/model/numerics/sph.h"

namespace seaice {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string seconds(double t) { return std::to_string(t) + " s"; }
}  // namespace

CellSnapshot CellSnapshot::fromCells(double time, const IceCells& cells) {
  CellSnapshot s;
  s.time = time;
  s.id = cells.id;
  s.x = cells.x;
  s.y = cells.y;
  s.u = cells.u;
  s.v = cells.v;
  s.area = cells.area;
  return s;
}

bool ObservationOperatorSettings::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  try {
    Kernel::fromName(kernel, 1.0);
  } catch (const std::exception& e) {
    return fail(std::string("operator.kernel: ") + e.what());
  }
  if (!(interpolation_length > 0.0)) return fail("operator.interpolation_length must be > 0 m");
  if (!(coverage_radius > 0.0)) return fail("operator.coverage_radius must be > 0 m");
  return true;
}

struct SphObservationOperator::Indexed {
  CellSnapshot cells;
  NeighbourSearch search;
  double max_speed;  // m/s, bounds how far a cell moves back along its interval
  double interval;   // s, t_k - t_{k-1} (0 for the first snapshot)
  explicit Indexed(CellSnapshot s, double previous_time)
      : cells(std::move(s)),
        search(cells.x, cells.y),
        max_speed(0.0),
        interval(std::isfinite(previous_time) ? cells.time - previous_time : 0.0) {
    for (std::size_t i = 0; i < cells.size(); ++i)
      max_speed = std::max(max_speed, std::hypot(cells.u[i], cells.v[i]));
  }
};

SphObservationOperator::SphObservationOperator(const ObservationOperatorSettings& settings,
                                               SnapshotVelocity meaning)
    : settings_(settings), meaning_(meaning), kernel_([&] {
        std::string error;
        if (!settings.IsValid(&error)) throw std::invalid_argument(error);
        return Kernel::fromName(settings.kernel, settings.interpolation_length);
      }()) {}

SphObservationOperator::~SphObservationOperator() = default;
SphObservationOperator::SphObservationOperator(SphObservationOperator&&) noexcept = default;
SphObservationOperator& SphObservationOperator::operator=(SphObservationOperator&&) noexcept =
    default;

void SphObservationOperator::add(CellSnapshot s) {
  const std::size_t n = s.size();
  auto require = [&](std::size_t size, const char* name) {
    if (size != n)
      throw std::invalid_argument("observation operator: snapshot at " + seconds(s.time) + ": " +
                                  name + " has " + std::to_string(size) + " values for " +
                                  std::to_string(n) + " cells");
  };
  require(s.x.size(), "x");
  require(s.y.size(), "y");
  require(s.u.size(), "u");
  require(s.v.size(), "v");
  require(s.area.size(), "area");
  if (!std::isfinite(s.time))
    throw std::invalid_argument("observation operator: snapshot time is not finite");
  const double previous = snapshots_.empty() ? kNaN : snapshots_.back()->cells.time;
  if (!snapshots_.empty() && !(s.time > previous))
    throw std::invalid_argument("observation operator: snapshot at " + seconds(s.time) +
                                " is not after the previous one at " + seconds(previous));
  snapshots_.push_back(std::make_unique<Indexed>(std::move(s), previous));
}

const CellSnapshot& SphObservationOperator::snapshot(std::size_t k) const {
  return snapshots_.at(k)->cells;
}

PointVelocity SphObservationOperator::fieldAt(std::size_t k, double t, double x, double y) const {
  const Indexed& s = *snapshots_.at(k);
  const CellSnapshot& c = s.cells;
  PointVelocity out;
  if (c.size() == 0) return out;
  // Interval means: each cell on its straight path, back from t_k by (t_k - t).
  const double back = meaning_ == SnapshotVelocity::kIntervalMean ? std::max(0.0, c.time - t) : 0.0;
  const double reach =
      std::max(kernel_.supportRadius(), settings_.coverage_radius) + s.max_speed * back;
  const std::vector<std::int32_t> candidates = s.search.withinRadius(x, y, reach);
  std::vector<double> px, py, area, u, v;
  std::vector<std::int32_t> local;
  double nearest2 = std::numeric_limits<double>::infinity();
  for (const std::int32_t i : candidates) {
    const double cx = c.x[i] - back * c.u[i], cy = c.y[i] - back * c.v[i];
    nearest2 = std::min(nearest2, (cx - x) * (cx - x) + (cy - y) * (cy - y));
    local.push_back(static_cast<std::int32_t>(px.size()));
    px.push_back(cx);
    py.push_back(cy);
    area.push_back(c.area[i]);
    u.push_back(c.u[i]);
    v.push_back(c.v[i]);
  }
  if (nearest2 > settings_.coverage_radius * settings_.coverage_radius) return out;
  const ParticleView particles{px, py, area};
  out.u = sphInterpolate(kernel_, x, y, local, particles, u, kNaN);
  out.v = sphInterpolate(kernel_, x, y, local, particles, v, kNaN);
  out.valid = std::isfinite(out.u) && std::isfinite(out.v);
  return out;
}

PointVelocity SphObservationOperator::velocityAt(std::size_t k, double x, double y) const {
  return fieldAt(k, snapshots_.at(k)->cells.time, x, y);
}

double SphObservationOperator::interpolate(std::size_t k, double x, double y,
                                           std::span<const double> field) const {
  const Indexed& s = *snapshots_.at(k);
  const CellSnapshot& c = s.cells;
  if (field.size() != c.size())
    throw std::invalid_argument("observation operator: field has " + std::to_string(field.size()) +
                                " values for the " + std::to_string(c.size()) +
                                " cells of the snapshot at " + seconds(c.time));
  if (c.size() == 0) return kNaN;
  const std::vector<std::int32_t> nearest = s.search.nearest(x, y, 1);
  const double dx = c.x[nearest[0]] - x, dy = c.y[nearest[0]] - y;
  if (dx * dx + dy * dy > settings_.coverage_radius * settings_.coverage_radius) return kNaN;
  const std::vector<std::int32_t> neighbours = s.search.withinRadius(x, y, kernel_.supportRadius());
  return sphInterpolate(kernel_, x, y, neighbours, ParticleView{c.x, c.y, c.area}, field, kNaN);
}

std::size_t SphObservationOperator::intervalOf(double t) const {
  const std::size_t n = snapshots_.size();
  if (n < 2 || t < snapshots_.front()->cells.time || t > snapshots_.back()->cells.time)
    throw std::out_of_range(
        "observation operator: time " + seconds(t) + " is outside the snapshots" +
        (n == 0 ? std::string(" (none)")
                : " (" + seconds(snapshots_.front()->cells.time) + " to " +
                      seconds(snapshots_.back()->cells.time) + ", at least two needed)"));
  // First k with t_k >= t; t_0 belongs to the first interval.
  const auto it = std::lower_bound(snapshots_.begin(), snapshots_.end(), t,
                                   [](const auto& s, double time) { return s->cells.time < time; });
  return std::max<std::size_t>(1, static_cast<std::size_t>(it - snapshots_.begin()));
}

PointVelocity SphObservationOperator::velocityAt(double t, double x, double y) const {
  const std::size_t k = intervalOf(t);
  if (meaning_ == SnapshotVelocity::kIntervalMean) return fieldAt(k, t, x, y);
  const double t0 = snapshots_[k - 1]->cells.time, t1 = snapshots_[k]->cells.time;
  if (t == t1) return velocityAt(k, x, y);
  if (t == t0) return velocityAt(k - 1, x, y);
  const double w = (t - t0) / (t1 - t0);
  const PointVelocity a = velocityAt(k - 1, x, y), b = velocityAt(k, x, y);
  PointVelocity out;
  out.valid = a.valid && b.valid;
  out.u = (1.0 - w) * a.u + w * b.u;
  out.v = (1.0 - w) * a.v + w * b.v;
  return out;
}

PointPosition SphObservationOperator::advect(double x0, double y0, double t0, double t1) const {
  if (!(t1 >= t0))
    throw std::invalid_argument("observation operator: advection from " + seconds(t0) +
                                " to the earlier " + seconds(t1));
  intervalOf(t0);  // both ends must lie within the snapshots
  intervalOf(t1);
  PointPosition p{true, x0, y0};
  double ta = t0;
  while (ta < t1) {
    // The segment ends at the next snapshot time or at t1.
    const std::size_t k = intervalOf(std::nextafter(ta, t1));
    const double tb = std::min(t1, snapshots_[k]->cells.time);
    const double dt = tb - ta;
    if (meaning_ == SnapshotVelocity::kInstantaneous) {
      p = heunStep([this](double t, double x, double y) { return velocityAt(t, x, y); }, p, ta, tb);
    } else {
      const PointVelocity a = fieldAt(k, ta, p.x, p.y);
      const PointVelocity m = fieldAt(k, ta + 0.5 * dt, p.x + 0.5 * dt * a.u, p.y + 0.5 * dt * a.v);
      p.valid = p.valid && a.valid && m.valid;
      p.x += dt * m.u;
      p.y += dt * m.v;
    }
    if (!p.valid) return p;
    ta = tb;
  }
  return p;
}

}  // namespace seaice
