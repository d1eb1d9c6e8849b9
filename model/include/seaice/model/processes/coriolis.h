#pragma once
// The Coriolis parameter f of each ice cell (`physics.coriolis`), chosen by name:
//   constant  f = physics.coriolis_parameter_per_s when set (> 0), else 2 Omega sin(latitude) at
//             physics.coriolis_latitude_deg (the paper's idealized cases and the Hunke box)
//   latitude  f = 2 Omega sin(latitude) of each cell, from the map projection, at the start of the
//             full step (a cell moves a few tens of km in a full step: < 0.1% change in f)
// The momentum equation uses f in the Coriolis term -rho h f k x u (paper eq. 1).
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/core/cell_state.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

class Coriolis {
 public:
  virtual ~Coriolis() = default;
  virtual std::string name() const = 0;
  // f (1/s) of every cell, in the cells' order.
  virtual std::vector<double> atCells(const IceCells& cells) const = 0;
};

// The names makeCoriolis accepts.
std::vector<std::string> coriolisNames();

// `projection` (latitude only) must outlive the result. Throws SceneError for an unknown name or
// a latitude-dependent f without a map projection.
std::unique_ptr<Coriolis> makeCoriolis(const PhysicsParameters& physics,
                                       const MapProjection* projection);

}  // namespace seaice
