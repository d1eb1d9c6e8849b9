// Nudging toward observed buoy drift (nudging.h; equations (1)-(4) there).
#include "seaice/assimilation/nudging.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace seaice {

bool NudgingSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (form != "innovation" && form != "target")
    return fail("assimilation.nudging_form must be \"innovation\" or \"target\", not \"" + form +
                "\"");
  if (!(velocity_window > 0.0)) return fail("assimilation.velocity_window_hours must be > 0");
  if (!(max_gap > 0.0)) return fail("assimilation.max_gap_hours must be > 0");
  if (!(radius > 0.0)) return fail("assimilation.radius_km must be > 0");
  if (!(time_scale > 0.0)) return fail("assimilation.time_scale_hours must be > 0");
  if (!(position_time_scale > 0.0))
    return fail("assimilation.position_time_scale_hours must be > 0");
  if (!(position_error >= 200.0)) return fail("assimilation.position_error_m must be >= 200");
  std::string sub;
  if (!model_operator.IsValid(&sub)) return fail("assimilation model operator: " + sub);
  return true;
}

NudgingSettings NudgingSettings::fromScene(const Scene& scene) {
  NudgingSettings s;
  s.form = scene.text("assimilation.nudging_form");
  s.velocity_window = scene.number("assimilation.velocity_window_hours") * 3600.0;
  s.max_gap = scene.number("assimilation.max_gap_hours") * 3600.0;
  s.radius = scene.number("assimilation.radius_km") * 1e3;
  s.time_scale = scene.number("assimilation.time_scale_hours") * 3600.0;
  s.model_operator.interpolation_length =
      scene.number("assimilation.interpolation_length_km") * 1e3;
  s.position_relaxation = scene.flag("assimilation.position_relaxation");
  s.position_time_scale = scene.number("assimilation.position_time_scale_hours") * 3600.0;
  s.position_error = scene.number("assimilation.position_error_m");
  return s;
}

BuoyNudging::BuoyNudging(const ObservationSet& observations, const NudgingSettings& settings,
                         const PassivePointTracker* tracker)
    : observations_(observations), settings_(settings), tracker_(tracker) {
  std::string error;
  if (!settings_.IsValid(&error)) throw std::invalid_argument("nudging: " + error);
  if (settings_.position_relaxation &&
      (tracker_ == nullptr || tracker_->size() != observations_.trajectories.size())) {
    throw std::invalid_argument(
        "nudging: position relaxation needs a passive-point tracker with one point per observed "
        "trajectory");
  }
}

bool BuoyNudging::observedVelocity(std::size_t k, double t, double& px, double& py, double& u,
                                   double& v) const {
  const ObservedTrajectory& b = observations_.trajectories[k];
  const double half = 0.5 * settings_.velocity_window;
  double x0, y0, x1, y1;
  if (!b.positionAt(t - half, settings_.max_gap, x0, y0)) return false;
  if (!b.positionAt(t + half, settings_.max_gap, x1, y1)) return false;
  if (!b.positionAt(t, settings_.max_gap, px, py)) return false;
  u = (x1 - x0) / settings_.velocity_window;  // (1)
  v = (y1 - y0) / settings_.velocity_window;
  return true;
}

void BuoyNudging::evaluate(double t, std::span<const double> x, std::span<const double> y,
                           std::span<const double> u, std::span<const double> v,
                           std::span<const double> area, std::span<double> rate,
                           std::span<double> target_u, std::span<double> target_v) const {
  const std::size_t n = x.size();
  std::fill(rate.begin(), rate.end(), 0.0);
  const bool innovation = settings_.form == "innovation";
  for (std::size_t i = 0; i < n; ++i) {
    target_u[i] = innovation ? u[i] : 0.0;
    target_v[i] = innovation ? v[i] : 0.0;
  }
  if (n == 0) return;

  // The model's velocity at the buoys: the validation's SPH operator over the cells at t.
  std::unique_ptr<SphObservationOperator> model_at;
  if (innovation) {
    CellSnapshot snapshot;
    snapshot.time = t;
    snapshot.id.resize(n);
    for (std::size_t i = 0; i < n; ++i) snapshot.id[i] = static_cast<std::int64_t>(i);
    snapshot.x.assign(x.begin(), x.end());
    snapshot.y.assign(y.begin(), y.end());
    snapshot.u.assign(u.begin(), u.end());
    snapshot.v.assign(v.begin(), v.end());
    snapshot.area.assign(area.begin(), area.end());
    model_at = std::make_unique<SphObservationOperator>(settings_.model_operator,
                                                        SnapshotVelocity::kInstantaneous);
    model_at->add(std::move(snapshot));
  }

  // Each used buoy's position and correction d_b (innovation) or corrected velocity (target).
  struct Active {
    double x, y;    // m
    double du, dv;  // m/s
  };
  std::vector<Active> active;
  const double delta = 2.0 * std::sqrt(2.0) * settings_.position_error;  // m, (4)
  for (std::size_t k = 0; k < observations_.trajectories.size(); ++k) {
    if (!observations_.trajectories[k].used) continue;
    double px, py, ou, ov;
    if (!observedVelocity(k, t, px, py, ou, ov)) continue;
    Active a{px, py, ou, ov};
    if (innovation) {
      const PointVelocity m = model_at->velocityAt(std::size_t{0}, px, py);
      if (!m.valid) continue;  // no ice near the buoy: nothing to correct
      a.du -= m.u;
      a.dv -= m.v;
    }
    if (settings_.position_relaxation) {
      const TrackedPosition q = tracker_->current(k);
      if (q.valid) {
        const double ex = px - q.x, ey = py - q.y;  // m
        const double e = std::hypot(ex, ey);
        if (e > delta) {
          const double gain = (1.0 - delta / e) / settings_.position_time_scale;  // 1/s
          a.du += gain * ex;
          a.dv += gain * ey;
        }
      }
    }
    active.push_back(a);
  }
  if (active.empty()) return;

  // (2), (3): Gaussian weights within 3 R, averaged corrections, rate min(1, S) / tau.
  const double inv_r2 = 1.0 / (settings_.radius * settings_.radius);  // 1/m^2
  const double cut2 = 9.0 * settings_.radius * settings_.radius;      // m^2
  const double inv_tau = 1.0 / settings_.time_scale;                  // 1/s
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0, su = 0.0, sv = 0.0;
    for (const Active& a : active) {
      const double dx = x[i] - a.x, dy = y[i] - a.y;
      const double r2 = dx * dx + dy * dy;
      if (r2 >= cut2) continue;
      const double w = std::exp(-r2 * inv_r2);
      s += w;
      su += w * a.du;
      sv += w * a.dv;
    }
    if (!(s > 0.0)) continue;
    rate[i] = std::min(1.0, s) * inv_tau;
    target_u[i] += su / s;
    target_v[i] += sv / s;
  }
}

}  // namespace seaice
