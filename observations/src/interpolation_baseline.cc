#include "seaice/observations/interpolation_baseline.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace seaice {
namespace {

using DayObservations = std::vector<const BuoyDayVelocity*>;

std::map<long, DayObservations> byDay(const std::vector<BuoyDayVelocity>& observations) {
  std::map<long, DayObservations> days;
  for (const auto& o : observations) days[o.day].push_back(&o);
  return days;
}

// The interpolated values of one buoy-day (m/s): the velocity or the innovation.
Eigen::RowVector2d valueOf(const BuoyDayVelocity& o, InterpolatedQuantity quantity) {
  if (quantity == InterpolatedQuantity::kVelocity) return {o.u, o.v};
  return {o.u - o.model_u, o.v - o.model_v};
}

double correlation(double dx, double dy, double length) {
  return std::exp(-(dx * dx + dy * dy) / (length * length));
}

// A = C + r I over the day's buoys.
Eigen::MatrixXd covariance(const DayObservations& obs, double length, double noise_ratio) {
  const Eigen::Index n = static_cast<Eigen::Index>(obs.size());
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index l = 0; l < n; ++l) {
      a(k, l) = correlation(obs[k]->x - obs[l]->x, obs[k]->y - obs[l]->y, length);
    }
    a(k, k) += noise_ratio;
  }
  return a;
}

// The background m (1 x 2) and the values y - m (n x 2) of the day's buoys.
Eigen::MatrixXd centredValues(const DayObservations& obs, InterpolatedQuantity quantity,
                              Eigen::RowVector2d& background) {
  const Eigen::Index n = static_cast<Eigen::Index>(obs.size());
  Eigen::MatrixXd y(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) y.row(k) = valueOf(*obs[k], quantity);
  background = quantity == InterpolatedQuantity::kVelocity ? Eigen::RowVector2d(y.colwise().mean())
                                                           : Eigen::RowVector2d::Zero();
  return y.rowwise() - background;
}

// The interpolation of one day's buoys, ready to evaluate anywhere.
struct DayInterpolation {
  DayObservations obs;
  Eigen::RowVector2d background;
  Eigen::MatrixXd weights;  // n x 2, A^-1 (y - m)
  DayInterpolation(DayObservations observations, InterpolatedQuantity quantity,
                   const InterpolationFit& fit)
      : obs(std::move(observations)) {
    const Eigen::MatrixXd centred = centredValues(obs, quantity, background);
    weights = covariance(obs, fit.length, fit.noise_ratio).ldlt().solve(centred);
  }
  Eigen::RowVector2d at(double x, double y, double length) const {
    Eigen::RowVector2d value = background;
    for (std::size_t k = 0; k < obs.size(); ++k) {
      value += correlation(x - obs[k]->x, y - obs[k]->y, length) *
               weights.row(static_cast<Eigen::Index>(k));
    }
    return value;
  }
};

}  // namespace

InterpolationFit fitInterpolation(const std::vector<BuoyDayVelocity>& analysis,
                                  InterpolatedQuantity quantity) {
  const auto days = byDay(analysis);
  InterpolationFit best;
  best.rms_cross_validation = std::numeric_limits<double>::infinity();
  for (const double length : kInterpolationLengths) {
    for (const double noise_ratio : kInterpolationNoiseRatios) {
      double sum2 = 0.0;  // m^2/s^2
      std::size_t count = 0;
      for (const auto& [day, obs] : days) {
        if (obs.size() < 2) continue;
        Eigen::RowVector2d background;
        const Eigen::MatrixXd centred = centredValues(obs, quantity, background);
        const Eigen::MatrixXd a = covariance(obs, length, noise_ratio);
        const Eigen::MatrixXd inverse =
            a.ldlt().solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()));
        const Eigen::MatrixXd alpha = inverse * centred;
        for (Eigen::Index i = 0; i < alpha.rows(); ++i) {
          sum2 += alpha.row(i).squaredNorm() / (inverse(i, i) * inverse(i, i));
          ++count;
        }
      }
      if (count == 0) {
        throw std::invalid_argument(
            "interpolation baseline: no day has two analysis buoys to cross-validate on");
      }
      const double rms = std::sqrt(sum2 / static_cast<double>(count));
      if (rms < best.rms_cross_validation) {
        best = {length, noise_ratio, rms, count};
      }
    }
  }
  return best;
}

std::vector<std::array<double, 2>> interpolateAt(const std::vector<BuoyDayVelocity>& targets,
                                                 const std::vector<BuoyDayVelocity>& analysis,
                                                 InterpolatedQuantity quantity,
                                                 const InterpolationFit& fit,
                                                 std::size_t* without_analysis) {
  const auto days = byDay(analysis);
  std::map<long, DayInterpolation> whole_days;  // a target whose buoy is not among the day's
  std::vector<std::array<double, 2>> out;
  out.reserve(targets.size());
  std::size_t missing = 0;
  for (const auto& t : targets) {
    const Eigen::RowVector2d model(t.model_u, t.model_v);
    const Eigen::RowVector2d background =
        quantity == InterpolatedQuantity::kVelocity ? Eigen::RowVector2d::Zero() : model;
    const auto day = days.find(t.day);
    DayObservations others;
    bool own_buoy_there = false;
    if (day != days.end()) {
      for (const BuoyDayVelocity* o : day->second) {
        if (o->buoy == t.buoy) {
          own_buoy_there = true;
        } else {
          others.push_back(o);
        }
      }
    }
    if (others.empty()) {
      ++missing;
      out.push_back({background.x(), background.y()});
      continue;
    }
    Eigen::RowVector2d value;
    if (own_buoy_there) {
      value = DayInterpolation(others, quantity, fit).at(t.x, t.y, fit.length);
    } else {
      auto cached = whole_days.find(t.day);
      if (cached == whole_days.end()) {
        cached = whole_days.emplace(t.day, DayInterpolation(day->second, quantity, fit)).first;
      }
      value = cached->second.at(t.x, t.y, fit.length);
    }
    if (quantity == InterpolatedQuantity::kInnovation) value += model;
    out.push_back({value.x(), value.y()});
  }
  if (without_analysis) *without_analysis = missing;
  return out;
}

}  // namespace seaice
