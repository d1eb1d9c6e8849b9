#include "seaice/model/processes/smoothing.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

#include "seaice/model/numerics/sph.h"

namespace seaice {

bool SphSmoothing::Options::IsValid(std::string* error) const {
  std::string problem;
  if (!(length > 0.0)) problem = "smoothing length must be positive";
  if (!(initial_spacing > 0.0)) problem = "initial spacing must be positive";
  if (threads < 0) problem = "threads must not be negative";
  if (!problem.empty() && error != nullptr) *error = "SphSmoothing: " + problem;
  return problem.empty();
}

namespace {
// Checked before the kernel is built from them.
SphSmoothing::Options checked(SphSmoothing::Options options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}
}  // namespace

SphSmoothing::SphSmoothing(Options options)
    : options_(checked(std::move(options))),
      kernel_(Kernel::fromName(options_.kernel, options_.length)) {}

void SphSmoothing::apply(IceCells& cells, const CoastCells& coast, const NeighbourLists& neighbours,
                         std::span<const double> local_spacing, SmoothedFields fields) const {
  const std::size_t n = cells.size();
  if (n == 0) return;
  const bool all = fields == SmoothedFields::kAll;  // else the compactness alone
  const bool adaptive = options_.adaptive_length && !local_spacing.empty();
  // The shared SPH interpolation (sph.h) over [ice..., coast...]: velocity with the coastal
  // cells at rest in the weights; thickness and compactness over the ice cells only, which a zero
  // area gives the coastal entries.
  const std::size_t total = n + coast.size();
  std::vector<double> px(total), py(total), area_all(total), area_ice(total, 0.0);
  std::vector<double> fu(total, 0.0), fv(total, 0.0), fh(total, 0.0), fa(total, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    px[i] = cells.x[i];
    py[i] = cells.y[i];
    area_all[i] = area_ice[i] = cells.area[i];
    fu[i] = cells.u[i];
    fv[i] = cells.v[i];
    fh[i] = cells.thickness(i);
    fa[i] = cells.compactness(i);
  }
  for (std::size_t k = 0; k < coast.size(); ++k) {
    px[n + k] = coast.x[k];
    py[n + k] = coast.y[k];
    area_all[n + k] = coast.area;
  }
  const ParticleView with_coast{px, py, area_all}, ice_only{px, py, area_ice};
  std::vector<double> u(n), v(n), h(n), a(n);
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) num_threads(options_.threads)
  for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    // With adaptive lengths the smoothing length follows the cell's local spacing too.
    const Kernel kernel =
        adaptive
            ? Kernel(kernel_.type(), options_.length * local_spacing[i] / options_.initial_spacing)
            : kernel_;
    const auto list = neighbours.of(i);
    if (all) {
      u[i] = sphInterpolate(kernel, px[i], py[i], list, with_coast, fu, fu[i]);
      v[i] = sphInterpolate(kernel, px[i], py[i], list, with_coast, fv, fv[i]);
      h[i] = sphInterpolate(kernel, px[i], py[i], list, ice_only, fh, fh[i]);
    }
    a[i] = sphInterpolate(kernel, px[i], py[i], list, ice_only, fa, fa[i]);
  }
  if (!all) {
    for (std::size_t i = 0; i < n; ++i) cells.ice_area[i] = std::min(a[i], 1.0) * cells.area[i];
    return;
  }
  double before = 0.0, after = 0.0;  // m^3
  for (double volume : cells.ice_volume) before += volume;
  for (std::size_t i = 0; i < n; ++i) after += h[i] * cells.area[i];
  const double scale = after > 0.0 ? before / after : 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    cells.u[i] = u[i];
    cells.v[i] = v[i];
    cells.ice_volume[i] = h[i] * cells.area[i] * scale;
    cells.ice_area[i] = std::min(a[i], 1.0) * cells.area[i];
  }
}

std::unique_ptr<Smoothing> makeSmoothing(const Scene& scene, int threads) {
  const auto& n = scene.numerics;
  if (!(n.smoothing_length > 0.0)) return nullptr;  // off: absent, costs nothing
  SphSmoothing::Options o;
  o.length = n.smoothing_length;
  o.kernel = n.kernel;
  o.adaptive_length = n.adaptive_sph_length;
  o.initial_spacing = n.initial_spacing;
  o.threads = threads;
  return std::make_unique<SphSmoothing>(std::move(o));
}

}  // namespace seaice
