#pragma once
// The lattice cells start on and are created on (paper: "The cells are initially given positions
// in a square grid"): spacing Delta x (numerics.initial_spacing_km) over the domain's bounding box,
// half a spacing in from its sides, and in each refinement region its own finer lattice instead
// (LS03 "future work": variable density). Points on land are kept: the caller classifies them. A
// coastline domain's bounding box is that of the shore's tessellation domain
// (Shore::tessellationDomain), which the caller passes.
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

std::vector<Point2> cellLattice(const Scene& scene,
                                const Polygon& tessellation_domain);  // m, model plane

}  // namespace seaice
