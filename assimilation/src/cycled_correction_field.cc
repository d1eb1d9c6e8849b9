// The analysed correction fields (cycled_analysis.h): CycledCorrectionField on its raster, the
// grid of an analysis and its coefficients' correlation and draw factor, and the wind scale.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "seaice/assimilation/cycled_analysis.h"

namespace seaice {

CycledCorrectionField::CycledCorrectionField(std::string name, const CurrentCorrectionGrid& grid)
    : name_(std::move(name)), grid_(grid), coefficients_(grid.centres()) {
  const double margin = 3.0 * grid_.radius();  // m
  step_ = std::min(grid_.radius(), std::max(grid_.spacingX(), grid_.spacingY())) / 5.0;
  if (!(step_ > 0.0)) step_ = grid_.radius() / 5.0;
  x0_ = grid_.x_min - margin;
  y0_ = grid_.y_min - margin;
  nx_ = static_cast<int>(std::ceil((grid_.x_max + margin - x0_) / step_)) + 1;
  ny_ = static_cast<int>(std::ceil((grid_.y_max + margin - y0_) / step_)) + 1;
  raster_.assign(static_cast<std::size_t>(nx_) * ny_, {0.0, 0.0});
}

Eigen::Vector2d CycledCorrectionField::exactAt(double x, double y) const {
  std::complex<double> value(0.0, 0.0);
  for (int k = 0; k < grid_.centres(); ++k) value += coefficients_[k] * grid_.basis(k, x, y);
  return {value.real(), value.imag()};
}

void CycledCorrectionField::set(const std::vector<std::complex<double>>& coefficients) {
  if (static_cast<int>(coefficients.size()) != grid_.centres()) {
    throw std::invalid_argument(name_ + ": " + std::to_string(coefficients.size()) +
                                " coefficients for " + std::to_string(grid_.centres()) +
                                " centres");
  }
  coefficients_ = coefficients;
  // Each centre touches the raster nodes within 4 R (exp(-8) = 3e-4 of its peak beyond).
  std::fill(raster_.begin(), raster_.end(), std::complex<double>(0.0, 0.0));
  const double reach = 4.0 * grid_.radius();  // m
  for (int k = 0; k < grid_.centres(); ++k) {
    if (coefficients_[k] == std::complex<double>(0.0, 0.0)) continue;
    const double cx = grid_.centreX(k), cy = grid_.centreY(k);
    const int i0 = std::max(0, static_cast<int>(std::floor((cx - reach - x0_) / step_)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::ceil((cx + reach - x0_) / step_)));
    const int j0 = std::max(0, static_cast<int>(std::floor((cy - reach - y0_) / step_)));
    const int j1 = std::min(ny_ - 1, static_cast<int>(std::ceil((cy + reach - y0_) / step_)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        raster_[static_cast<std::size_t>(j) * nx_ + i] +=
            coefficients_[k] * grid_.basis(k, x0_ + i * step_, y0_ + j * step_);
      }
    }
  }
}

Eigen::Vector2d CycledCorrectionField::at(double x, double y, double) const {
  const double fx = (x - x0_) / step_, fy = (y - y0_) / step_;
  if (!(fx >= 0.0) || !(fy >= 0.0) || fx >= nx_ - 1 || fy >= ny_ - 1) return {0.0, 0.0};
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double sx = fx - i, sy = fy - j;
  const auto node = [&](int a, int b) { return raster_[static_cast<std::size_t>(b) * nx_ + a]; };
  const std::complex<double> value = (1.0 - sy) * ((1.0 - sx) * node(i, j) + sx * node(i + 1, j)) +
                                     sy * ((1.0 - sx) * node(i, j + 1) + sx * node(i + 1, j + 1));
  return {value.real(), value.imag()};
}

CurrentCorrectionGrid analysisCorrectionGrid(const ObservationSet& observations, double start,
                                             double end, double spacing, double width_factor) {
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, y_min = x_min,
         y_max = -x_min;
  for (const ObservedTrajectory& t : observations.trajectories) {
    if (!t.used) continue;
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (t.time[j] < start || t.time[j] > end) continue;
      x_min = std::min(x_min, t.x[j]);
      x_max = std::max(x_max, t.x[j]);
      y_min = std::min(y_min, t.y[j]);
      y_max = std::max(y_max, t.y[j]);
    }
  }
  if (!(x_max >= x_min)) throw std::invalid_argument("cycled analysis: no used buoy in the run");
  CurrentCorrectionGrid prior;
  prior.width_factor = width_factor;
  return correctionGridCovering(x_min - spacing, x_max + spacing, y_min - spacing, y_max + spacing,
                                spacing, prior);
}

CoefficientCorrelation coefficientCorrelation(const CurrentCorrectionGrid& grid, double spacing,
                                              double field_length) {
  const int centres = grid.centres();
  const double radius = grid.radius();
  const double lc2 = std::max(field_length * field_length - 2.0 * radius * radius,
                              0.25 * spacing * spacing);  // m^2
  CoefficientCorrelation out;
  out.term.resize(centres, centres);
  for (int k = 0; k < centres; ++k) {
    for (int l = 0; l < centres; ++l) {
      const double dx = grid.centreX(k) - grid.centreX(l);
      const double dy = grid.centreY(k) - grid.centreY(l);
      out.term(k, l) = std::exp(-(dx * dx + dy * dy) / (2.0 * lc2));
    }
  }
  const double cx = 0.5 * (grid.x_min + grid.x_max), cy = 0.5 * (grid.y_min + grid.y_max);
  Eigen::VectorXd phi(centres);
  for (int k = 0; k < centres; ++k) phi(k) = grid.basis(k, cx, cy);
  out.centre_variance = phi.dot(out.term * phi);
  return out;
}

Eigen::MatrixXd coefficientDrawFactor(const CurrentCorrectionGrid& grid, double spacing,
                                      double field_length) {
  const CoefficientCorrelation c = coefficientCorrelation(grid, spacing, field_length);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(c.term / c.centre_variance);
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

WindScaleField::WindScaleField(std::shared_ptr<const VectorField> wind) : wind_(std::move(wind)) {
  if (!wind_) throw std::invalid_argument("WindScaleField: no wind");
}

Eigen::Vector2d WindScaleField::at(double x, double y, double t) const {
  const Eigen::Vector2d w = wind_->at(x, y, t);
  const std::complex<double> scaled = epsilon_ * std::complex<double>(w.x(), w.y());
  return {scaled.real(), scaled.imag()};
}

}  // namespace seaice
