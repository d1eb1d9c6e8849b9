#pragma once
// Cell management once per full step (paper section 2): cells that hold no ice are removed, cells
// closer than a merge distance are merged (conserving volume, ice area and momentum), and new cells
// appear in open water that freezes. Chosen by cells.management: "full", or "none", for which a
// model holds no cell management at all (nullptr).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/core/budget.h"
#include "seaice/model/core/cell_state.h"
#include "seaice/model/geometry/geometry.h"
#include "seaice/model/inputs/piomas.h"
#include "seaice/model/processes/shore.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// What one full step's cell management reads besides the cells.
struct CellManagementInputs {
  const Scene& scene;  // creation lattice, local spacing and tracer region of a new cell
  const CoastCells& coast;
  const Shore& shore;
  const PiomasThickness* piomas = nullptr;  // needed with cells.creation_mask = "piomas"
  int month = 1;                            // 1..12, calendar month of the model time
  double open_water_growth_rate = 0.0;      // m/s, at the model time; > 0: new cells may appear
};

// What it changes besides the cells.
struct CellManagementOutputs {
  std::int64_t& next_id;  // id of the next new cell
  VolumeBudget& budget;   // cells_removed
  RunCounters& counters;  // cells_removed, cells_merged, cells_created
};

class CellManagement {
 public:
  virtual ~CellManagement() = default;
  virtual std::string name() const = 0;
  // Changes the set of cells; returns true when it changed (the neighbour lists are then stale).
  virtual bool apply(const CellManagementInputs& in, IceCells& cells,
                     CellManagementOutputs out) const = 0;
};

// Removal, merging and creation as the paper describes them; deterministic (pairs merge closest
// first, ties by index).
class FullCellManagement final : public CellManagement {
 public:
  struct Options {
    double removal_thickness = 1.0e-4;         // m, cells whose mean thickness falls below go
    double merge_distance_fraction = 0.2;      // of the local initial spacing
    double creation_distance_fraction = 0.75;  // of the local initial spacing: gap for a new cell
    bool creation_mask_piomas = false;         // new cells only where PIOMAS has ice
    double minimum_ice_thickness = 0.05;       // m, PIOMAS thinner counts as no ice
    double initial_spacing = 100.0e3;          // m, Delta x
    double ice_density = 917.0;                // kg/m^3, for the merged cell's momentum
    double snow_density = 330.0;               // kg/m^3

    bool IsValid(std::string* error) const;
  };
  // Throws std::invalid_argument for invalid options.
  explicit FullCellManagement(Options options);

  std::string name() const override { return "full"; }
  bool apply(const CellManagementInputs& in, IceCells& cells,
             CellManagementOutputs out) const override;

 private:
  void removeEmpty(IceCells& cells, CellManagementOutputs& out) const;
  long long mergeClose(const Scene& scene, IceCells& cells) const;  // returns the merges
  void createInOpenWater(const CellManagementInputs& in, IceCells& cells,
                         CellManagementOutputs& out) const;

  Options options_;
};

// The names of cells.management (the schema's choices).
std::vector<std::string> cellManagementNames();
// The scene's cell management, or nullptr for "none". Throws SceneError for an unknown name.
std::unique_ptr<CellManagement> makeCellManagement(const Scene& scene);

}  // namespace seaice
