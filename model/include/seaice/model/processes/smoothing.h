#pragma once
// Smoothing of the cell fields once per full step (paper section 2, "Velocity smoothing"): the
// velocity is replaced by its SPH interpolation with the coastal cells (velocity 0) included, and
// thickness and compactness by their SPH average over the ice cells only, written as exchanges
// between pairs of cells so that ice volume, ice area and snow are conserved to rounding (the
// paper does not say how it keeps them). Chosen by numerics.smoothing_length_km: 0 switches it
// off, and a model without smoothing holds none (nullptr).
#include <memory>
#include <span>
#include <string>

#include "seaice/model/core/cell_state.h"
#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

class Smoothing {
 public:
  virtual ~Smoothing() = default;
  virtual std::string name() const = 0;
  // Smooths u, v, ice volume, ice area and snow of `cells` in place over each cell's neighbour
  // list (indices into [ice..., coast...]). local_spacing: each ice cell's local initial spacing
  // (m) where the scene has refinement regions, else empty.
  virtual void apply(IceCells& cells, const CoastCells& coast, const NeighbourLists& neighbours,
                     std::span<const double> local_spacing) const = 0;
};

// The paper's SPH smoothing over the neighbour lists of the dynamics (sph.h's interpolation).
class SphSmoothing final : public Smoothing {
 public:
  struct Options {
    double length = 100.0e3;          // m, L_smth (paper: 100 km)
    std::string kernel = "gaussian";  // numerics.kernel
    // With local spacings, the length follows each cell's spacing: L_smth x spacing / Delta x.
    bool adaptive_length = false;
    double initial_spacing = 100.0e3;  // m, Delta x
    int threads = 1;                   // OpenMP threads; results do not depend on it

    bool IsValid(std::string* error) const;
  };
  // Throws std::invalid_argument for invalid options.
  explicit SphSmoothing(Options options);

  std::string name() const override { return "sph"; }
  void apply(IceCells& cells, const CoastCells& coast, const NeighbourLists& neighbours,
             std::span<const double> local_spacing) const override;

 private:
  Options options_;
  Kernel kernel_;  // at length
};

// SphSmoothing with the scene's numerics, or nullptr when numerics.smoothing_length_km is 0.
std::unique_ptr<Smoothing> makeSmoothing(const Scene& scene, int threads);

}  // namespace seaice
