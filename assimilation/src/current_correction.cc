#include "seaice/assimilation/current_correction.h"

#include <ceres/cost_function.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace seaice {

namespace {

// The grid-neighbour pairs (k, l), k < l: east and north neighbours of every centre.
std::vector<std::pair<int, int>> neighbourPairs(const CurrentCorrectionGrid& g) {
  std::vector<std::pair<int, int>> pairs;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const int k = j * g.nx + i;
      if (i + 1 < g.nx) pairs.emplace_back(k, k + 1);
      if (j + 1 < g.ny) pairs.emplace_back(k, k + g.nx);
    }
  }
  return pairs;
}

// Linear residuals r = A c with a constant A (stored densely: a few hundred by a few tens).
class SmoothnessPriorCost final : public ceres::CostFunction {
 public:
  explicit SmoothnessPriorCost(const CurrentCorrectionGrid& grid) : n_(grid.coefficients()) {
    const int centres = grid.centres();
    const auto pairs = neighbourPairs(grid);
    for (int component = 0; component < 2; ++component) {
      const int offset = component * centres;
      for (const auto& [k, l] : pairs) {
        std::vector<double> row(n_, 0.0);
        row[offset + k] = 1.0 / grid.sigma_difference;
        row[offset + l] = -1.0 / grid.sigma_difference;
        rows_.push_back(std::move(row));
      }
      for (int k = 0; k < centres; ++k) {
        std::vector<double> row(n_, 0.0);
        row[offset + k] = 1.0 / grid.sigma_amplitude;
        rows_.push_back(std::move(row));
      }
    }
    set_num_residuals(static_cast<int>(rows_.size()));
    mutable_parameter_block_sizes()->push_back(n_);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* c = parameters[0];
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      double sum = 0.0;
      for (int q = 0; q < n_; ++q) sum += rows_[r][q] * c[q];
      residuals[r] = sum;
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        for (int q = 0; q < n_; ++q) jacobians[0][r * n_ + q] = rows_[r][q];
      }
    }
    return true;
  }

 private:
  int n_;
  std::vector<std::vector<double>> rows_;  // 1/(m/s)
};

}  // namespace

bool CurrentCorrectionGrid::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "current correction grid: " + message;
    return false;
  };
  if (nx < 1 || ny < 1) return fail("nx and ny must be at least 1");
  if (!(x_max >= x_min) || !(y_max >= y_min)) return fail("the grid's extent is empty");
  if ((nx > 1 && !(x_max > x_min)) || (ny > 1 && !(y_max > y_min))) {
    return fail("several centres need an extent");
  }
  if (!(width_factor > 0.0)) return fail("width_factor must be positive");
  if (!(sigma_difference > 0.0) || !(sigma_amplitude > 0.0)) {
    return fail("prior standard deviations must be positive");
  }
  return true;
}

double CurrentCorrectionGrid::spacingX() const { return nx > 1 ? (x_max - x_min) / (nx - 1) : 0.0; }
double CurrentCorrectionGrid::spacingY() const { return ny > 1 ? (y_max - y_min) / (ny - 1) : 0.0; }
double CurrentCorrectionGrid::radius() const {
  // One centre in a direction: the extent of the other one sets the scale (a single centre: the
  // larger side).
  double spacing = std::max(spacingX(), spacingY());
  if (spacing <= 0.0) spacing = std::max(x_max - x_min, y_max - y_min);
  if (spacing <= 0.0) spacing = 1.0e6;  // m, a point grid: a broad bump
  return width_factor * spacing;
}
double CurrentCorrectionGrid::centreX(int k) const { return x_min + (k % nx) * spacingX(); }
double CurrentCorrectionGrid::centreY(int k) const { return y_min + (k / nx) * spacingY(); }

double CurrentCorrectionGrid::basis(int k, double x, double y) const {
  const double r = radius();                          // m
  const double inverse_two_r2 = 1.0 / (2.0 * r * r);  // 1/m^2
  const double dx = x - centreX(k), dy = y - centreY(k);
  return std::exp(-(dx * dx + dy * dy) * inverse_two_r2);
}

void CurrentCorrectionGrid::basisNear(double x, double y, double reach, std::vector<int>& centres,
                                      std::vector<double>& phi) const {
  centres.clear();
  phi.clear();
  const double r = radius();                          // m
  const double cutoff2 = std::pow(reach * r, 2);      // m^2
  const double inverse_two_r2 = 1.0 / (2.0 * r * r);  // 1/m^2
  const double sx = spacingX(), sy = spacingY();      // m
  // The columns and rows within reach R (the grid is regular): phi is separable, exp(-dx^2 /
  // 2R^2) exp(-dy^2 / 2R^2), one exponential per column and per row.
  const auto range = [&](double p, double origin, double step, int count, int& first, int& last) {
    if (!(step > 0.0)) {
      first = 0;
      last = count - 1;
      return;
    }
    first = std::max(0, static_cast<int>(std::ceil((p - reach * r - origin) / step)));
    last = std::min(count - 1, static_cast<int>(std::floor((p + reach * r - origin) / step)));
  };
  int i0, i1, j0, j1;
  range(x, x_min, sx, nx, i0, i1);
  range(y, y_min, sy, ny, j0, j1);
  if (i0 > i1 || j0 > j1) return;
  double column_factor[64];
  const bool cached = i1 - i0 < 64;
  if (cached) {
    for (int i = i0; i <= i1; ++i) {
      const double dx = x - (x_min + i * sx);
      column_factor[i - i0] = std::exp(-dx * dx * inverse_two_r2);
    }
  }
  for (int j = j0; j <= j1; ++j) {
    const double dy = y - (y_min + j * sy);
    const double row_factor = std::exp(-dy * dy * inverse_two_r2);
    for (int i = i0; i <= i1; ++i) {
      const double dx = x - (x_min + i * sx);
      if (dx * dx + dy * dy > cutoff2) continue;
      centres.push_back(j * nx + i);
      phi.push_back(row_factor *
                    (cached ? column_factor[i - i0] : std::exp(-dx * dx * inverse_two_r2)));
    }
  }
}

CurrentCorrectionGrid correctionGridCovering(double x_min, double x_max, double y_min, double y_max,
                                             double spacing, const CurrentCorrectionGrid& prior) {
  if (!(spacing > 0.0)) throw std::invalid_argument("current correction: spacing must be > 0");
  if (!(x_max >= x_min) || !(y_max >= y_min)) {
    throw std::invalid_argument("current correction: the box to cover is empty");
  }
  CurrentCorrectionGrid g = prior;
  auto place = [spacing](double lo, double hi, double& first, double& last, int& count) {
    count = static_cast<int>(std::lround((hi - lo) / spacing)) + 1;
    const double centre = 0.5 * (lo + hi), half = 0.5 * (count - 1) * spacing;
    first = centre - half;
    last = centre + half;
  };
  place(x_min, x_max, g.x_min, g.x_max, g.nx);
  place(y_min, y_max, g.y_min, g.y_max, g.ny);
  return g;
}

CurrentCorrectionSettings currentCorrectionSettings(const Scene& scene) {
  CurrentCorrectionSettings s;
  s.spacing = scene.number("assimilation.correction_spacing_km") * 1e3;
  s.prior.width_factor = scene.number("assimilation.correction_width_factor");
  s.prior.sigma_amplitude = scene.number("assimilation.correction_sd_m_per_s");
  s.prior.sigma_difference = scene.number("assimilation.correction_difference_sd_m_per_s");
  const std::vector<double> box = {scene.number("assimilation.correction_x_min_km") * 1e3,
                                   scene.number("assimilation.correction_x_max_km") * 1e3,
                                   scene.number("assimilation.correction_y_min_km") * 1e3,
                                   scene.number("assimilation.correction_y_max_km") * 1e3};
  if (box[0] == 0.0 && box[1] == 0.0 && box[2] == 0.0 && box[3] == 0.0) return s;
  if (!(box[1] >= box[0])) {
    throw std::invalid_argument(
        "assimilation.correction_x_max_km must not be below assimilation.correction_x_min_km");
  }
  if (!(box[3] >= box[2])) {
    throw std::invalid_argument(
        "assimilation.correction_y_max_km must not be below assimilation.correction_y_min_km");
  }
  s.extent = box;
  return s;
}

CurrentCorrectionGrid correctionGridFor(const CurrentCorrectionSettings& settings,
                                        const std::vector<double>& fallback) {
  const std::vector<double>& box = settings.extent.empty() ? fallback : settings.extent;
  if (box.size() != 4) throw std::invalid_argument("current correction: no box to cover");
  return correctionGridCovering(box[0], box[1], box[2], box[3], settings.spacing, settings.prior);
}

int smoothnessPriorResiduals(const CurrentCorrectionGrid& grid) {
  return 2 * static_cast<int>(neighbourPairs(grid).size() + grid.centres());
}

ceres::CostFunction* newSmoothnessPrior(const CurrentCorrectionGrid& grid) {
  std::string error;
  if (!grid.IsValid(&error)) throw std::invalid_argument(error);
  return new SmoothnessPriorCost(grid);
}

RadialBasisCurrent::RadialBasisCurrent(const CurrentCorrectionGrid& grid,
                                       std::vector<double> coefficients)
    : grid_(grid), coefficients_(std::move(coefficients)) {
  std::string error;
  if (!grid_.IsValid(&error)) throw std::invalid_argument(error);
  if (static_cast<int>(coefficients_.size()) != grid_.coefficients()) {
    throw std::invalid_argument("current correction: " + std::to_string(coefficients_.size()) +
                                " coefficients for a grid of " +
                                std::to_string(grid_.coefficients()));
  }
  for (double c : coefficients_) {
    if (!std::isfinite(c))
      throw std::invalid_argument("current correction: a coefficient is not finite");
  }
}

Eigen::Vector2d RadialBasisCurrent::at(double x, double y, double) const {
  const int centres = grid_.centres();
  Eigen::Vector2d value(0.0, 0.0);
  for (int k = 0; k < centres; ++k) {
    const double phi = grid_.basis(k, x, y);
    value.x() += coefficients_[k] * phi;
    value.y() += coefficients_[centres + k] * phi;
  }
  return value;
}

}  // namespace seaice
