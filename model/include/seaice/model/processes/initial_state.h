#pragma once
// The initial ice of a scene (`initial.type`): thickness and compactness at each lattice point of
// the initial cells, one implementation per published setup, chosen by name.
//
//   uniform       h = initial.thickness_m, A = initial.compactness
//   hunke2001     A = x / L (0 at the west side of the analytic frame, 1 at the east), h = 2 A
//                 (CICE's box2001 test, Hunke 2001)
//   mehlmann2021  h = 0.3 + 0.005 (sin(0.06 x) + sin(0.03 y)) m, x, y in km from the frame's
//                 origin, A = 1 (Mehlmann et al. 2021, the cyclone benchmark)
//   piomas        h = initial.thickness_scale x the PIOMAS 1993 monthly mean thickness of the start
//                 month, A = min(1, h / initial.full_compactness_thickness_m) (docs/arctic.md);
//                 no cell where that thickness is below initial.minimum_ice_thickness_m
//
// Where cells start at all (water, the ice region, the distance from the coast) is the model's
// business (Model::initialiseCells); an initial state says what ice a start point holds.
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/inputs/piomas.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct InitialIce {
  double thickness = 0.0;    // m, cell mean
  double compactness = 0.0;  // 1
};

class InitialState {
 public:
  virtual ~InitialState() = default;
  virtual std::string name() const = 0;
  // False where the state holds no ice worth a cell (PIOMAS open water); true elsewhere.
  virtual bool hasIce(const Point2& /*p*/) const { return true; }
  virtual InitialIce iceAt(const Point2& p) const = 0;  // p in m, model plane
};

// The names makeInitialState accepts, in the order `seaice scene-keys` lists them.
std::vector<std::string> initialStateNames();

// The scene's initial state. `piomas` (PIOMAS starts only) must outlive it; `month` (1..12) is the
// calendar month of the start. Throws SceneError for an unknown name or a PIOMAS start without
// PIOMAS data.
std::unique_ptr<InitialState> makeInitialState(const Scene& scene, const PiomasThickness* piomas,
                                               int month);

}  // namespace seaice
