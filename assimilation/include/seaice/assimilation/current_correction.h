#pragma once
// A low-dimensional correction of the ocean current, estimated from trajectories (issue: the
// largest 2024 drift errors lie along the East Greenland Current, where the scene has no current
// at all). The correction is steady and made of Gaussian radial basis functions centred on a
// coarse regular grid of the model plane,
//   dU(p) = sum_k c_k phi_k(p),  phi_k(p) = exp(-|p - p_k|^2 / (2 R^2)),
// with one coefficient pair c_k = (a_k, b_k) (m/s) per centre; R is the grid spacing times
// `width_factor`, so neighbouring functions overlap and the field has no ripple at the grid
// scale. It enters the model through ModelInputs::withCurrentCorrection.
//
// The prior keeps it smooth and small (a Gaussian Markov random field on the grid):
//   r_smooth = (c_k - c_l) / sigma_difference  for every pair of grid neighbours (k, l),
//   r_size   = c_k / sigma_amplitude            for every centre,
// both components alike. The residuals are linear in the coefficients, so their Jacobian is
// constant (SmoothnessPrior, a ceres::CostFunction, checked with ceres::GradientChecker).
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/inputs/forcing.h"
#include "seaice/model/scene/scene.h"

namespace ceres {
class CostFunction;
}

namespace seaice {

struct CurrentCorrectionGrid {
  double x_min = 0.0, x_max = 1.0e6;  // m, centres span [x_min, x_max]
  double y_min = 0.0, y_max = 1.0e6;  // m
  int nx = 3, ny = 3;                 // centres per direction (>= 1)
  double width_factor = 1.0;          // R / grid spacing
  double sigma_difference = 0.02;     // m/s, prior difference of neighbouring coefficients
  double sigma_amplitude = 0.1;       // m/s, prior size of a coefficient
  bool IsValid(std::string* error) const;
  int centres() const { return nx * ny; }
  int coefficients() const { return 2 * nx * ny; }  // a_0..a_{K-1}, then b_0..b_{K-1}
  double spacingX() const;                          // m
  double spacingY() const;                          // m
  double radius() const;                            // m, R
  double centreX(int k) const;                      // m
  double centreY(int k) const;                      // m
  // phi_k(x, y) = exp(-|p - p_k|^2 / (2 R^2)) at p = (x, y) (m), the one evaluation of the basis:
  // the correction field (RadialBasisCurrent) and the twins' standard errors of it.
  double basis(int k, double x, double y) const;  // 1
  // The centres within `reach` R of (x, y) and their phi there (the rest are below
  // exp(-reach^2 / 2) of the peak): what a sum over the basis at one point needs.
  void basisNear(double x, double y, double reach, std::vector<int>& centres,
                 std::vector<double>& phi) const;
};

class RadialBasisCurrent final : public VectorField {
 public:
  // Throws std::invalid_argument for an invalid grid or a coefficient count other than
  // grid.coefficients().
  RadialBasisCurrent(const CurrentCorrectionGrid& grid, std::vector<double> coefficients);
  std::string name() const override { return "radial-basis-correction"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  bool isSteady() const override { return true; }
  const std::vector<double>& coefficients() const { return coefficients_; }
  const CurrentCorrectionGrid& grid() const { return grid_; }

 private:
  CurrentCorrectionGrid grid_;
  std::vector<double> coefficients_;  // m/s
};

// A grid of centres `spacing` apart covering [x_min, x_max] x [y_min, y_max] (m): n = round(extent
// / spacing) + 1 centres per direction (at least 1), centred on the box, so the spacing is exact
// and the centres overhang the box by at most half a spacing. Width factor and prior sds from
// `prior`. Throws std::invalid_argument for a non-positive spacing or an empty box.
CurrentCorrectionGrid correctionGridCovering(double x_min, double x_max, double y_min, double y_max,
                                             double spacing,
                                             const CurrentCorrectionGrid& prior = {});

// The correction's settings as a scene holds them, the `[assimilation]` keys correction_* (listed
// by `seaice scene-keys`; their ranges are checked when the scene is read): the centre spacing S,
// the box to cover (empty when the four correction_*_km keys are all 0: the caller chooses, e.g.
// the observed positions' box), and in `prior` the width factor and the two prior sds.
struct CurrentCorrectionSettings {
  double spacing = 500e3;       // m, S
  std::vector<double> extent;   // m, x_min, x_max, y_min, y_max; empty: not given
  CurrentCorrectionGrid prior;  // width_factor, sigma_difference, sigma_amplitude (extent unused)
};
// Throws std::invalid_argument naming the keys for an empty box (x_max < x_min or y_max < y_min).
CurrentCorrectionSettings currentCorrectionSettings(const Scene& scene);
// The grid of `settings` over its extent, or over `fallback` (m, x_min, x_max, y_min, y_max) when
// it has none.
CurrentCorrectionGrid correctionGridFor(const CurrentCorrectionSettings& settings,
                                        const std::vector<double>& fallback);

// The prior residuals above for one parameter block of grid.coefficients() values; the caller owns
// the returned cost function (give it to a ceres::Problem, which takes ownership).
ceres::CostFunction* newSmoothnessPrior(const CurrentCorrectionGrid& grid);
// The number of prior residuals: 2 x (neighbour pairs + centres).
int smoothnessPriorResiduals(const CurrentCorrectionGrid& grid);

}  // namespace seaice
