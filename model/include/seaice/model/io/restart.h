#pragma once
// Restart files: everything needed to continue a run bit for bit (NetCDF-4, one group per part).
#include <cstdint>
#include <string>
#include <vector>

#include "seaice/model/core/budget.h"
#include "seaice/model/core/cell_state.h"
#include "seaice/model/engine/interval_velocity.h"
#include "seaice/model/numerics/neighbours.h"

namespace seaice {

// Net ice transport through one of the scene's flux gates ([[gates]]) since the scene start,
// positive to the right of the gate's direction (e.g. southward through Fram Strait).
struct GateTransport {
  std::string name;
  double area = 0.0;    // m^2 of ice
  double volume = 0.0;  // m^3 of ice
};

// Everything a Model needs to continue bit for bit: what Model::state() gives and
// Model::restore() takes back, and the model's part of a restart file.
struct ModelState {
  double time = 0.0;  // s since the scene start
  IceCells cells;
  CoastCells coast;
  NeighbourLists neighbours;           // lists of the ice cells into [ice cells..., coast cells...]
  double neighbours_built_time = 0.0;  // s since the scene start
  double suggested_substep = 0.0;      // s, the adaptive integrator's next step size
  std::int64_t next_cell_id = 0;
  double ice_volume_start = 0.0;  // m^3, at the start of the whole run (not of this segment)
  VolumeBudget budget;
  RunCounters counters;
  std::vector<GateTransport> gate_transports;  // one per scene gate, in the scene's order
};

// A restart file: the model state plus the simulation's clock and the scene it ran.
struct RestartState : ModelState {
  std::string scene_toml;         // the fully resolved scene the run used
  double next_output_time = 0.0;  // s since the scene start
  // The Simulation's cells.nc bookkeeping: where each live cell's current output interval starts
  // (interval_velocity.h). Optional in a file (older files lack it: empty).
  IntervalAnchors output_anchors;
};

// Writes `path` atomically (to path + ".tmp", then renamed). Throws std::runtime_error naming the
// file and the NetCDF error.
void writeRestart(const std::string& path, const RestartState& state);
// Throws std::runtime_error naming the file and the missing or malformed variable.
RestartState readRestart(const std::string& path);

}  // namespace seaice
