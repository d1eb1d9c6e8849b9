#include "seaice/assimilation/passive_points.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace seaice {

namespace {

struct PointProgress {
  bool started = false;
  bool valid = true;
  double x = 0.0, y = 0.0;    // m
  std::size_t next_time = 0;  // first requested time not yet recorded
};

}  // namespace

struct PassivePointTracker::Impl {
  ObservationOperatorSettings settings;
  std::vector<PassivePoint> points;
  std::vector<std::vector<TrackedPosition>> recorded;
  std::vector<PointProgress> progress;
  double time = std::numeric_limits<double>::quiet_NaN();  // s
  // The velocity field at `time` (one snapshot), and the one being stepped to.
  std::unique_ptr<SphObservationOperator> field;

  static std::unique_ptr<SphObservationOperator> makeField(const ObservationOperatorSettings& s,
                                                           CellSnapshot snapshot) {
    auto op = std::make_unique<SphObservationOperator>(s, SnapshotVelocity::kInstantaneous);
    op->add(std::move(snapshot));
    return op;
  }
};

PassivePointTracker::PassivePointTracker(const ObservationOperatorSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument("passive points: " + error);
  impl_->settings = settings;
}

PassivePointTracker::~PassivePointTracker() = default;
PassivePointTracker::PassivePointTracker(PassivePointTracker&&) noexcept = default;
PassivePointTracker& PassivePointTracker::operator=(PassivePointTracker&&) noexcept = default;

std::size_t PassivePointTracker::add(PassivePoint point) {
  for (std::size_t k = 0; k < point.times.size(); ++k) {
    if (!(point.times[k] >= point.start_time) ||
        (k > 0 && !(point.times[k] > point.times[k - 1]))) {
      throw std::invalid_argument("passive point '" + point.label +
                                  "': requested times must increase and not precede its start");
    }
  }
  if (!std::isfinite(point.start_x) || !std::isfinite(point.start_y)) {
    throw std::invalid_argument("passive point '" + point.label + "': start position not finite");
  }
  impl_->points.push_back(std::move(point));
  impl_->recorded.emplace_back();
  impl_->progress.emplace_back();
  return impl_->points.size() - 1;
}

std::size_t PassivePointTracker::size() const { return impl_->points.size(); }
const PassivePoint& PassivePointTracker::point(std::size_t index) const {
  return impl_->points.at(index);
}

void PassivePointTracker::start(double time, const IceCells& cells) {
  impl_->field = Impl::makeField(impl_->settings, CellSnapshot::fromCells(time, cells));
  impl_->time = time;
}

void PassivePointTracker::reset() {
  for (auto& r : impl_->recorded) r.clear();
  for (auto& p : impl_->progress) p = PointProgress{};
}

SubstepObserver PassivePointTracker::observer() {
  return [this](const SubstepView& view) { observe(view); };
}

double PassivePointTracker::time() const { return impl_->time; }

const std::vector<TrackedPosition>& PassivePointTracker::recorded(std::size_t index) const {
  return impl_->recorded.at(index);
}

TrackedPosition PassivePointTracker::current(std::size_t index) const {
  const PointProgress& p = impl_->progress.at(index);
  return TrackedPosition{impl_->time, p.x, p.y, p.started && p.valid};
}

void PassivePointTracker::observe(const SubstepView& view) {
  Impl& m = *impl_;
  if (!m.field) throw std::logic_error("passive points: start() must precede the first view");
  const double t_a = m.time, t_b = view.time;  // s
  if (!(t_b > t_a)) throw std::invalid_argument("passive points: view times must increase");
  auto snapshotOf = [&](double time, std::span<const double> x, std::span<const double> y,
                        std::span<const double> u, std::span<const double> v) {
    CellSnapshot snapshot;
    snapshot.time = time;
    snapshot.id.assign(view.id.begin(), view.id.end());
    snapshot.x.assign(x.begin(), x.end());
    snapshot.y.assign(y.begin(), y.end());
    snapshot.u.assign(u.begin(), u.end());
    snapshot.v.assign(v.begin(), v.end());
    snapshot.area.assign(view.area.begin(), view.area.end());
    return snapshot;
  };
  // A model's view carries the state the solver started the substep from. The point then moves
  // between the cells' start positions with their start velocities and their end positions with
  // u_b' = 2 (x_b - x_a) / dt - u_a, whose trapezoid is each cell's own displacement over the
  // substep (the solver's position rule, whatever it is): a point on a uniformly moving pack stays
  // on its cell. Views without it (fields given at fixed points) use the last view and u_b.
  const bool with_start = view.start_x.size() == view.id.size() && !view.id.empty();
  std::unique_ptr<SphObservationOperator> start_field, next;
  if (with_start) {
    const double dt = t_b - t_a;  // s
    std::vector<double> u_end(view.id.size()), v_end(view.id.size());
    for (std::size_t i = 0; i < view.id.size(); ++i) {
      u_end[i] = 2.0 * (view.x[i] - view.start_x[i]) / dt - view.start_u[i];
      v_end[i] = 2.0 * (view.y[i] - view.start_y[i]) / dt - view.start_v[i];
    }
    start_field = Impl::makeField(
        m.settings, snapshotOf(t_a, view.start_x, view.start_y, view.start_u, view.start_v));
    next = Impl::makeField(m.settings, snapshotOf(t_b, view.x, view.y, u_end, v_end));
  } else {
    next = Impl::makeField(m.settings, snapshotOf(t_b, view.x, view.y, view.u, view.v));
  }
  const SphObservationOperator& field_a = with_start ? *start_field : *m.field;
  const SphObservationOperator& field_b = *next;

  // Velocity at a fixed point, linear in time between the two fields; a field with zero weight
  // need not cover the point.
  auto velocity = [&](double t, double x, double y) {
    const double s = (t - t_a) / (t_b - t_a);
    PointVelocity out{true, 0.0, 0.0};
    if (s < 1.0) {
      const PointVelocity a = field_a.velocityAt(std::size_t{0}, x, y);
      if (!a.valid) return PointVelocity{};
      out.u += (1.0 - s) * a.u;
      out.v += (1.0 - s) * a.v;
    }
    if (s > 0.0) {
      const PointVelocity b = field_b.velocityAt(std::size_t{0}, x, y);
      if (!b.valid) return PointVelocity{};
      out.u += s * b.u;
      out.v += s * b.v;
    }
    return out;
  };
  // Heun's rule (heunStep, observation_operator.h) from t0 to t1 inside [t_a, t_b]; a point that
  // leaves the ice stops where it was last covered.
  auto stepPoint = [&](PointProgress& p, double t0, double t1) {
    if (!p.valid || t1 - t0 <= 0.0) return;
    const PointPosition next = heunStep(velocity, PointPosition{true, p.x, p.y}, t0, t1);
    p.valid = next.valid;
    p.x = next.x;
    p.y = next.y;
  };

  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const PassivePoint& point = m.points[k];
    PointProgress& p = m.progress[k];
    double t = t_a;  // s, where point k is now
    if (!p.started) {
      if (point.start_time > t_b) continue;
      // A point whose start precedes the tracked period starts when the tracking does.
      t = std::max(point.start_time, t_a);
      p.started = true;
      p.valid = true;
      p.x = point.start_x;
      p.y = point.start_y;
    }
    auto& records = m.recorded[k];
    while (p.next_time < point.times.size() && point.times[p.next_time] <= t_b) {
      const double t_record = std::max(point.times[p.next_time], t);
      stepPoint(p, t, t_record);
      t = t_record;
      records.push_back(TrackedPosition{point.times[p.next_time], p.x, p.y, p.valid});
      ++p.next_time;
    }
    stepPoint(p, t, t_b);
  }
  m.field = std::move(next);
  m.time = t_b;
}

}  // namespace seaice
