// The LETKF's ensemble-space analysis (letkf.h).
#include "seaice/assimilation/letkf.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace seaice {

double gaspariCohn(double distance, double half_width) {
  if (!(half_width > 0.0)) throw std::invalid_argument("gaspariCohn: half width must be > 0");
  const double r = std::abs(distance) / half_width;
  if (r >= 2.0) return 0.0;
  const double r2 = r * r, r3 = r2 * r, r4 = r3 * r, r5 = r4 * r;
  if (r <= 1.0) return -0.25 * r5 + 0.5 * r4 + 0.625 * r3 - 5.0 / 3.0 * r2 + 1.0;
  return r5 / 12.0 - 0.5 * r4 + 0.625 * r3 + 5.0 / 3.0 * r2 - 5.0 * r + 4.0 - 2.0 / (3.0 * r);
}

Eigen::MatrixXd letkfTransform(const Eigen::MatrixXd& perturbations,
                               const Eigen::VectorXd& departure,
                               const Eigen::VectorXd& inverse_variance, double inflation) {
  const Eigen::Index p = perturbations.rows(), k = perturbations.cols();
  if (k < 2) throw std::invalid_argument("letkfTransform: at least two members");
  if (departure.size() != p || inverse_variance.size() != p) {
    throw std::invalid_argument("letkfTransform: " + std::to_string(p) + " observations but " +
                                std::to_string(departure.size()) + " departures and " +
                                std::to_string(inverse_variance.size()) + " weights");
  }
  if (!(inflation >= 1.0)) throw std::invalid_argument("letkfTransform: inflation below 1");
  // C = Y^T R^-1 (k x p); Ptilde^-1 = (k - 1) I / rho + C Y, symmetric positive definite.
  const Eigen::MatrixXd c = perturbations.transpose() * inverse_variance.asDiagonal();
  Eigen::MatrixXd precision = c * perturbations;
  precision.diagonal().array() += static_cast<double>(k - 1) / inflation;
  precision = 0.5 * (precision + precision.transpose());
  // Ptilde and its symmetric square root from one eigendecomposition (Hunt et al. section 2.3).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(precision);
  if (eigen.info() != Eigen::Success || !(eigen.eigenvalues().minCoeff() > 0.0)) {
    throw std::runtime_error(
        "letkfTransform: the ensemble-space precision is not positive definite");
  }
  const Eigen::MatrixXd& v = eigen.eigenvectors();
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const Eigen::MatrixXd ptilde = v * lambda.cwiseInverse().asDiagonal() * v.transpose();
  const Eigen::MatrixXd w =
      v * (static_cast<double>(k - 1) * lambda.cwiseInverse()).cwiseSqrt().asDiagonal() *
      v.transpose();
  const Eigen::VectorXd wbar = ptilde * (c * departure);
  return w.colwise() + wbar;
}

Eigen::VectorXd applyTransform(const Eigen::VectorXd& forecast, const Eigen::MatrixXd& transform) {
  if (transform.rows() != forecast.size() || transform.cols() != forecast.size()) {
    throw std::invalid_argument("applyTransform: the transform is not members x members");
  }
  const double mean = forecast.mean();
  const Eigen::VectorXd perturbation = forecast.array() - mean;
  return (transform.transpose() * perturbation).array() + mean;
}

Eigen::VectorXd relaxToPriorSpread(const Eigen::VectorXd& forecast, const Eigen::VectorXd& analysis,
                                   double alpha) {
  if (forecast.size() != analysis.size() || forecast.size() < 2) {
    throw std::invalid_argument("relaxToPriorSpread: members differ in number or are fewer than 2");
  }
  const double k = static_cast<double>(forecast.size());
  const double mean_a = analysis.mean();
  const Eigen::VectorXd da = analysis.array() - mean_a;
  const double sigma_a = std::sqrt(da.squaredNorm() / (k - 1.0));
  if (!(sigma_a > 0.0)) return analysis;
  const double sigma_b =
      std::sqrt((forecast.array() - forecast.mean()).matrix().squaredNorm() / (k - 1.0));
  const double factor = alpha * (sigma_b - sigma_a) / sigma_a + 1.0;
  return (factor * da).array() + mean_a;
}

InflationUpdate updateInflation(double carried, double carried_variance, double innovation_energy,
                                double forecast_variance, double observation_variance,
                                long observations, double lower, double upper) {
  if (!(lower >= 0.0 && upper >= lower) || !(carried >= lower && carried <= upper) ||
      !(carried_variance > 0.0) || !(observation_variance >= 0.0)) {
    throw std::invalid_argument("updateInflation: the inflation " + std::to_string(carried) +
                                " must lie in [" + std::to_string(lower) + ", " +
                                std::to_string(upper) + "] with a positive variance and tr R >= 0");
  }
  InflationUpdate u;
  u.updated = carried;
  if (observations <= 0 || !(forecast_variance > 0.0)) {
    u.observed = u.observed_variance = std::numeric_limits<double>::quiet_NaN();
    return u;
  }
  const double p = static_cast<double>(observations);
  u.observed = carried * (innovation_energy - observation_variance) / forecast_variance;
  u.observed_variance =
      2.0 / p *
      std::pow(carried * (forecast_variance + observation_variance) / forecast_variance, 2);
  u.updated = std::clamp((u.observed_variance * carried + carried_variance * u.observed) /
                             (u.observed_variance + carried_variance),
                         lower, upper);
  return u;
}

}  // namespace seaice
