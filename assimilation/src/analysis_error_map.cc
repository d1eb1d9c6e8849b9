// The cycled analysis's error estimate (analysis_error_map.h).
#include "seaice/assimilation/analysis_error_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace seaice {

namespace {

// Re(E P E^*) with E = [I, gamma I]: the quadratic form phi^T (.) phi of h P h^* (phi real, so
// only the Hermitian matrix's real part contributes).
Eigen::MatrixXd combined(const Eigen::MatrixXcd& p, std::complex<double> gamma, int n) {
  const Eigen::MatrixXcd m = p.topLeftCorner(n, n) + std::conj(gamma) * p.topRightCorner(n, n) +
                             gamma * p.bottomLeftCorner(n, n) +
                             std::norm(gamma) * p.bottomRightCorner(n, n);
  return m.real();
}

// The basis functions that matter at a point: within 5 R (exp(-12.5) of the peak).
constexpr double kReach = 5.0;

// phi^T m phi over the centres `near` (phi: their basis values).
double quadraticForm(const Eigen::MatrixXd& m, const std::vector<int>& near,
                     const std::vector<double>& phi) {
  double sum = 0.0;
  for (std::size_t a = 0; a < near.size(); ++a) {
    for (std::size_t b = 0; b < near.size(); ++b) sum += phi[a] * m(near[a], near[b]) * phi[b];
  }
  return sum;
}

}  // namespace

AnalysisErrorModel::AnalysisErrorModel(const CurrentCorrectionGrid& grid,
                                       const Eigen::MatrixXcd& posterior,
                                       const Eigen::MatrixXcd& no_information,
                                       std::complex<double> wind_response,
                                       double background_variance, double unresolved_variance)
    : grid_(grid), background_(background_variance), unresolved_(unresolved_variance) {
  const int n = grid.centres();
  if (posterior.rows() != 2 * n || posterior.cols() != 2 * n || no_information.rows() != 2 * n ||
      no_information.cols() != 2 * n) {
    throw std::invalid_argument("analysis error model: covariances are not 2n x 2n");
  }
  if (!(background_variance >= 0.0) || !(unresolved_variance >= 0.0)) {
    throw std::invalid_argument("analysis error model: variances must be >= 0");
  }
  posterior_ = combined(posterior, wind_response, n);
  no_information_ = combined(no_information, wind_response, n);
  current_posterior_ = posterior.topLeftCorner(n, n).real();
  wind_posterior_ = posterior.bottomRightCorner(n, n).real();
}

double AnalysisErrorModel::variance(double x, double y) const {
  std::vector<int> near;
  std::vector<double> phi;
  grid_.basisNear(x, y, kReach, near, phi);
  return fromQuadraticForms(quadraticForm(posterior_, near, phi),
                            quadraticForm(no_information_, near, phi));
}

double AnalysisErrorModel::fromQuadraticForms(double after, double before) const {
  const double share = before > 0.0 ? std::clamp(after / before, 0.0, 1.0) : 1.0;
  return unresolved_ + background_ * share;
}

std::vector<double> AnalysisErrorModel::onRaster(const GridSpec& raster) const {
  return rasters(raster).variance;
}

AnalysisErrorRasters AnalysisErrorModel::rasters(const GridSpec& raster) const {
  AnalysisErrorRasters out;
  const std::size_t points = static_cast<std::size_t>(raster.nx) * raster.ny;
  out.variance.resize(points);
  out.corrections.current.resize(points);
  out.corrections.wind.resize(points);
  std::vector<int> near;
  std::vector<double> phi;
  for (int j = 0; j < raster.ny; ++j) {
    for (int i = 0; i < raster.nx; ++i) {
      grid_.basisNear(raster.x0 + i * raster.spacing, raster.y0 + j * raster.spacing, kReach, near,
                      phi);
      const std::size_t g = static_cast<std::size_t>(j) * raster.nx + i;
      out.variance[g] = fromQuadraticForms(quadraticForm(posterior_, near, phi),
                                           quadraticForm(no_information_, near, phi));
      out.corrections.current[g] = std::max(0.0, quadraticForm(current_posterior_, near, phi));
      out.corrections.wind[g] = std::max(0.0, quadraticForm(wind_posterior_, near, phi));
    }
  }
  return out;
}

GridSpec analysisErrorRaster(const CurrentCorrectionGrid& grid) {
  const double margin = 3.0 * grid.radius();                       // m
  const double spacing = 0.5 * grid.radius() / grid.width_factor;  // m, half the centres' spacing
  return gridCovering(grid.x_min - margin, grid.x_max + margin, grid.y_min - margin,
                      grid.y_max + margin, spacing);
}

}  // namespace seaice
