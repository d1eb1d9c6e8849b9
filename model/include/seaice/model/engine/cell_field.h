#pragma once
// Fields of a set of cells evaluated anywhere: the SPH sums of the model (seaice/model/numerics/
// sph.h) for products on a grid and other consumers outside the model (gridded_daily.h), through
// the engine rather than the numerics. Gaussian kernel of length L:
// - value(p, f): the Shepard-normalised interpolation sum_k f_k a_k W / sum_k a_k W (paper eq. 2,
//   normalised) over the cells within 3 L of p (weights below 1.2e-4 of the centre's left out);
//   NaN where no cell lies within 3 L;
// - velocity(p, u, v): that interpolation of u and v and the first-order-corrected velocity
//   gradient at p about it (sphVelocityGradientCorrected: exact for a linear field);
// - cellsWithin(p, r): how many cells lie within r of p (a product's coverage rule).
#include <Eigen/Dense>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace seaice {

class CellField {
 public:
  // Keeps views of x, y and area (m, m, m^2): they must outlive the field.
  CellField(std::span<const double> x, std::span<const double> y, std::span<const double> area,
            double length /* m */);
  ~CellField();
  CellField(const CellField&) = delete;
  CellField& operator=(const CellField&) = delete;

  std::size_t cellsWithin(double px, double py, double radius /* m */) const;
  double value(double px, double py, std::span<const double> values) const;
  struct Velocity {
    bool valid = false;                                  // both components finite
    double u = 0.0, v = 0.0;                             // m/s
    Eigen::Matrix2d gradient = Eigen::Matrix2d::Zero();  // [[du/dx, du/dy], [dv/dx, dv/dy]], 1/s
  };
  Velocity velocity(double px, double py, std::span<const double> u,
                    std::span<const double> v) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seaice
