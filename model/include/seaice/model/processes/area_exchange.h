#pragma once
// Ice area after a retessellation (continuity, docs/physics.md). The areas of the cells are taken
// from the Voronoi tessellation of their positions, at the full step and every
// numerics.voronoi_update_hours; a cell's ice area and volume are carried. Where the new area is
// smaller than the cell's ice area (A > 1), the tessellation has given part of the cell's ice to
// its neighbours' cells: the partition moved, the ice did not. That ice goes, with its floes'
// volume and snow, to the neighbours whose new area holds open water, in proportion to
// room_j W_ij (room_j = a_j - a^ice_j), each taking at most its room; only what no neighbour can
// take is ridged (the ice area capped at the cell's area, the volume kept: h rises). Ice area and
// volume are then conserved to rounding wherever the pack has room, and the area noise of the
// tessellation neither ridges ice in one cell nor opens water in the next, where the
// thermodynamics would book it as growth.
#include "seaice/model/core/cell_state.h"
#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"

namespace seaice {

struct AreaExchange {
  double moved_ice_area = 0.0;   // m^2, given to neighbours
  double ridged_ice_area = 0.0;  // m^2, no neighbour had room: capped
};

// Passes over the cells' symmetric pairs (neighbours.h symmetricPairs of `neighbours`, whose
// first cells.size() queries are the ice cells) until no excess is left or `passes` are done,
// then the cap. The order of the cells does not change the result beyond rounding (each pass
// reads the state before it).
AreaExchange exchangeExcessIceArea(IceCells& cells, const NeighbourLists& neighbours,
                                   const Kernel& kernel, int passes = 3);

}  // namespace seaice
