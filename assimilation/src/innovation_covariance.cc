// Background and observation covariances from innovations (innovation_covariance.h).
#include "seaice/assimilation/innovation_covariance.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "seaice/observations/interpolation_baseline.h"

namespace seaice {

bool InnovationCovarianceSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "innovation covariance: " + m;
    return false;
  };
  if (!(bin_width > 0.0)) return fail("the bin width must be positive");
  if (!(max_distance > bin_width)) return fail("the largest distance must exceed one bin");
  if (!(min_length > 0.0) || !(max_length > min_length)) return fail("0 < min_length < max_length");
  if (!(min_observation_variance >= 0.0)) return fail("the observation variance floor is < 0");
  return true;
}

namespace {

// Both fits' start: the settings and the count checked, the count and C(0) per component.
InnovationCovarianceFit startedFit(std::span<const Innovation> innovations,
                                   const InnovationCovarianceSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  if (innovations.size() < 3) {
    throw std::invalid_argument("innovation covariance: fewer than 3 innovations");
  }
  InnovationCovarianceFit fit;
  fit.innovations = static_cast<long>(innovations.size());
  double sum0 = 0.0;  // m^2/s^2
  for (const Innovation& d : innovations) sum0 += 0.5 * (d.u * d.u + d.v * d.v);
  fit.total_variance = sum0 / static_cast<double>(innovations.size());
  return fit;
}

}  // namespace

InnovationCovarianceFit fitInnovationCovariance(std::span<const Innovation> innovations,
                                                const InnovationCovarianceSettings& settings) {
  InnovationCovarianceFit fit = startedFit(innovations, settings);

  // Pairs of different buoys within one cycle, binned by distance; pairs of one buoy in
  // consecutive cycles for the lag correlation.
  const std::size_t nbins =
      static_cast<std::size_t>(std::ceil(settings.max_distance / settings.bin_width));
  std::vector<double> bin_sum(nbins, 0.0), bin_distance(nbins, 0.0);
  std::vector<long> bin_count(nbins, 0);
  std::map<long, std::vector<const Innovation*>> by_cycle;
  for (const Innovation& d : innovations) by_cycle[d.cycle].push_back(&d);
  for (const auto& [cycle, group] : by_cycle) {
    for (std::size_t i = 0; i < group.size(); ++i) {
      for (std::size_t j = i + 1; j < group.size(); ++j) {
        if (group[i]->trajectory == group[j]->trajectory) continue;
        const double r = std::hypot(group[i]->x - group[j]->x, group[i]->y - group[j]->y);
        if (r >= settings.max_distance) continue;
        const std::size_t b = static_cast<std::size_t>(r / settings.bin_width);
        bin_sum[b] += 0.5 * (group[i]->u * group[j]->u + group[i]->v * group[j]->v);
        bin_distance[b] += r;
        ++bin_count[b];
        ++fit.pairs;
      }
    }
  }
  for (std::size_t b = 0; b < nbins; ++b) {
    if (bin_count[b] == 0) continue;
    fit.bins.push_back({bin_distance[b] / bin_count[b], bin_sum[b] / bin_count[b], bin_count[b]});
  }
  if (fit.bins.size() < 2) {
    throw std::invalid_argument("innovation covariance: fewer than 2 distance bins with pairs");
  }

  // For each pair L_1 < L_2 / 2 of a log grid (or L_1 alone), the weighted least-squares s_1, s_2,
  // c >= 0 (every subset of the three terms solved, the best one with no negative coefficient
  // kept), and the pair of the smallest weighted misfit.
  const int lengths = 48;
  const auto lengthAt = [&](int q) {
    return settings.min_length * std::pow(settings.max_length / settings.min_length,
                                          q / static_cast<double>(lengths - 1));
  };
  double best_misfit = std::numeric_limits<double>::infinity();
  const std::size_t nb = fit.bins.size();
  for (int q1 = 0; q1 < lengths; ++q1) {
    for (int q2 = settings.two_scales ? q1 : lengths; q2 <= lengths; ++q2) {
      const double l1 = lengthAt(q1);
      const bool second = q2 < lengths && lengthAt(q2) > 2.0 * l1;
      if (q2 < lengths && !second) continue;
      const double l2 = second ? lengthAt(q2) : 0.0;
      // Columns: g(r; L_1), g(r; L_2), 1.
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nb), 3);
      Eigen::VectorXd c(static_cast<Eigen::Index>(nb)), w(static_cast<Eigen::Index>(nb));
      for (std::size_t b = 0; b < nb; ++b) {
        const double r = fit.bins[b].distance;
        a(b, 0) = std::exp(-r * r / (2.0 * l1 * l1));
        if (second) a(b, 1) = std::exp(-r * r / (2.0 * l2 * l2));
        a(b, 2) = 1.0;
        c(b) = fit.bins[b].covariance;
        w(b) = std::sqrt(static_cast<double>(fit.bins[b].pairs));
      }
      for (int subset = 1; subset < 8; ++subset) {
        if ((subset & 2) && !second) continue;
        if ((subset & 4) && !settings.offset) continue;
        std::vector<int> columns;
        for (int col = 0; col < 3; ++col) {
          if (subset & (1 << col)) columns.push_back(col);
        }
        Eigen::MatrixXd as(static_cast<Eigen::Index>(nb),
                           static_cast<Eigen::Index>(columns.size()));
        for (std::size_t k = 0; k < columns.size(); ++k) {
          as.col(static_cast<Eigen::Index>(k)) = w.asDiagonal() * a.col(columns[k]);
        }
        const Eigen::VectorXd x = as.colPivHouseholderQr().solve(w.asDiagonal() * c);
        if ((x.array() < 0.0).any()) continue;
        const double misfit = (as * x - w.asDiagonal() * c).squaredNorm();
        if (misfit < best_misfit) {
          best_misfit = misfit;
          double coefficient[3] = {0.0, 0.0, 0.0};
          for (std::size_t k = 0; k < columns.size(); ++k) coefficient[columns[k]] = x(k);
          fit.short_variance = second ? coefficient[0] : 0.0;
          fit.short_length = second ? l1 : 0.0;
          fit.length = second ? l2 : l1;
          fit.uniform_variance = coefficient[2];
          fit.background_variance = coefficient[0] + coefficient[1] + coefficient[2];
        }
      }
    }
  }
  const double most = std::max(0.0, fit.total_variance - settings.min_observation_variance);
  if (fit.background_variance > most) {
    const double scale = most / fit.background_variance;
    fit.background_variance = most;
    fit.uniform_variance *= scale;
    fit.short_variance *= scale;
  }
  fit.observation_variance =
      std::max(settings.min_observation_variance, fit.total_variance - fit.background_variance);
  setBackgroundLagCorrelation(innovations, fit);
  return fit;
}

InnovationCovarianceFit crossValidatedInnovationCovariance(
    std::span<const Innovation> innovations, const InnovationCovarianceSettings& settings) {
  InnovationCovarianceFit fit = startedFit(innovations, settings);
  std::vector<BuoyDayVelocity> values;  // a cycle as the interpolation's day, a buoy as its buoy
  values.reserve(innovations.size());
  for (const Innovation& d : innovations) {
    values.push_back({std::to_string(d.trajectory), d.cycle, d.x, d.y, d.u, d.v, 0.0, 0.0});
  }
  // Throws std::invalid_argument when no cycle has two buoys.
  const InterpolationFit cv = fitInterpolation(values, InterpolatedQuantity::kInnovation);
  fit.length = cv.length / std::sqrt(2.0);  // exp(-r^2 / L_cv^2) = g(r; L_cv / sqrt 2)
  fit.background_variance = fit.total_variance / (1.0 + cv.noise_ratio);
  fit.observation_variance =
      std::max(settings.min_observation_variance, cv.noise_ratio * fit.background_variance);
  fit.cross_validation_rms = cv.rms_cross_validation;
  setBackgroundLagCorrelation(innovations, fit);
  return fit;
}

void setBackgroundLagCorrelation(std::span<const Innovation> innovations,
                                 InnovationCovarianceFit& fit) {
  fit.lag_pairs = 0;
  // The lag-one correlation of each buoy's innovations.
  std::map<std::pair<std::size_t, long>, const Innovation*> by_buoy;
  for (const Innovation& d : innovations) by_buoy[{d.trajectory, d.cycle}] = &d;
  double s01 = 0.0, s00 = 0.0, s11 = 0.0;
  for (const auto& [key, d] : by_buoy) {
    const auto next = by_buoy.find({key.first, key.second + 1});
    if (next == by_buoy.end()) continue;
    const Innovation& e = *next->second;
    s01 += d->u * e.u + d->v * e.v;
    s00 += d->u * d->u + d->v * d->v;
    s11 += e.u * e.u + e.v * e.v;
    ++fit.lag_pairs;
  }
  if (fit.lag_pairs == 0 || !(s00 > 0.0) || !(s11 > 0.0) || !(fit.background_variance > 0.0)) {
    fit.background_lag_correlation = std::numeric_limits<double>::quiet_NaN();
  } else {
    const double rho = s01 / std::sqrt(s00 * s11);
    fit.background_lag_correlation =
        std::clamp(rho * fit.total_variance / fit.background_variance, 0.0, 1.0);
  }
}

}  // namespace seaice
