#pragma once
// The particles of a full step as the terms of the momentum equation read them (dynamics.h owns
// the arrays): the ice cells [0, ice_count), then the fixed coastal cells, and each ice cell's
// neighbour list (indices into that order). The spans stay valid until the equation's next
// setCells or setLocalSpacing, which hand the terms a new set.
#include <cstddef>
#include <span>

#include "seaice/model/numerics/neighbours.h"

namespace seaice {

struct ParticleSet {
  std::size_t ice_count = 0;
  std::span<const double> x, y;  // m, ice then coastal cells
  std::span<const double> area;  // m^2, ice then coastal cells
  const NeighbourLists* neighbours = nullptr;
  std::span<const char> has_coast;  // per ice cell: a coastal cell is in its list
  std::span<const double> spacing;  // m, per ice cell: its local initial spacing

  bool isCoastal(std::int32_t k) const { return static_cast<std::size_t>(k) >= ice_count; }
};

}  // namespace seaice
