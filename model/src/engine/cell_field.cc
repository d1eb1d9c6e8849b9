// Fields of a set of cells evaluated anywhere (cell_field.h).
#include "seaice/model/engine/cell_field.h"

#include <limits>

#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/numerics/sph.h"

namespace seaice {

struct CellField::Impl {
  Impl(std::span<const double> x, std::span<const double> y, std::span<const double> area,
       double length)
      : kernel(KernelType::kGaussian, length),
        support(3.0 * length),
        search(x, y),
        particles{x, y, area} {}
  Kernel kernel;
  double support;  // m, the sums' radius
  NeighbourSearch search;
  ParticleView particles;
};

CellField::CellField(std::span<const double> x, std::span<const double> y,
                     std::span<const double> area, double length)
    : impl_(std::make_unique<Impl>(x, y, area, length)) {}

CellField::~CellField() = default;

std::size_t CellField::cellsWithin(double px, double py, double radius) const {
  return impl_->search.withinRadius(px, py, radius).size();
}

double CellField::value(double px, double py, std::span<const double> values) const {
  const std::vector<std::int32_t> list = impl_->search.withinRadius(px, py, impl_->support);
  return sphInterpolate(impl_->kernel, px, py, list, impl_->particles, values,
                        std::numeric_limits<double>::quiet_NaN());
}

CellField::Velocity CellField::velocity(double px, double py, std::span<const double> u,
                                        std::span<const double> v) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::int32_t> list = impl_->search.withinRadius(px, py, impl_->support);
  Velocity out;
  out.u = sphInterpolate(impl_->kernel, px, py, list, impl_->particles, u, nan);
  out.v = sphInterpolate(impl_->kernel, px, py, list, impl_->particles, v, nan);
  out.valid = std::isfinite(out.u) && std::isfinite(out.v);
  if (out.valid) {
    out.gradient = sphVelocityGradientCorrected(impl_->kernel, px, py, out.u, out.v, list,
                                                impl_->particles, u, v);
  }
  return out;
}

}  // namespace seaice
