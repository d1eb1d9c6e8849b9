// The model's prognostic state (model.h): copied out (state(), copyStateTo(), the restart's
// restartState()) and restored in place (restore(), checked whole before anything changes).
#include <cstdint>
#include <stdexcept>
#include <string>

#include "seaice/model/engine/model.h"

namespace seaice {

void Model::copyStateTo(ModelState& s) const {
  s.time = time_;
  s.cells = cells_;
  s.coast = coast_;
  s.neighbours = neighbours_;
  s.neighbours_built_time = neighbours_built_time_;
  s.suggested_substep = substep_;
  s.next_cell_id = next_id_;
  s.ice_volume_start = volume_start_;
  s.budget = budget_;
  s.counters = counters_;
  s.gate_transports = gate_transports_;
}

ModelState Model::state() const {
  ModelState s;
  copyStateTo(s);
  return s;
}

RestartState Model::restartState() const {
  RestartState r;
  copyStateTo(r);
  r.scene_toml = scene_.resolved_toml;
  return r;
}

void Model::restore(const ModelState& s) {
  // Checked first, so that a refused state leaves the model as it was.
  const std::size_t n = s.cells.size();
  bool consistent = s.coast.x.size() == s.coast.y.size();
  for (const std::size_t size :
       {s.cells.id.size(), s.cells.x.size(), s.cells.y.size(), s.cells.u.size(), s.cells.v.size(),
        s.cells.area.size(), s.cells.ice_volume.size(), s.cells.ice_area.size(),
        s.cells.snow_volume.size(), s.cells.tracer.size()}) {
    consistent = consistent && size == n;
  }
  if (!consistent) throw std::invalid_argument("Model::restore: cell arrays differ in length");
  const auto& offsets = s.neighbours.offsets;
  bool lists_ok = offsets.empty()
                      ? s.neighbours.indices.empty()
                      : offsets.front() == 0 &&
                            static_cast<std::size_t>(offsets.back()) == s.neighbours.indices.size();
  for (std::size_t q = 1; lists_ok && q < offsets.size(); ++q)
    lists_ok = offsets[q] >= offsets[q - 1];
  if (!lists_ok) throw std::invalid_argument("Model::restore: malformed neighbour offsets");
  const std::size_t points = n + s.coast.size();
  for (const std::int32_t k : s.neighbours.indices) {
    if (k < 0 || static_cast<std::size_t>(k) >= points) {
      throw std::invalid_argument("Model::restore: neighbour index " + std::to_string(k) +
                                  " outside the " + std::to_string(points) + " cells");
    }
  }
  // A state without gate totals (restart format 2) starts the scene's gates at zero.
  const bool gates_from_state = !s.gate_transports.empty() || scene_.gates.empty();
  if (gates_from_state) {
    bool same_gates = s.gate_transports.size() == scene_.gates.size();
    for (std::size_t g = 0; same_gates && g < scene_.gates.size(); ++g) {
      same_gates = s.gate_transports[g].name == scene_.gates[g].name;
    }
    if (!same_gates) {
      throw std::invalid_argument("Model::restore: the state's flux gates are not the scene's");
    }
  }
  time_ = s.time;
  cells_ = s.cells;
  coast_ = s.coast;
  neighbours_ = s.neighbours;
  neighbours_built_time_ = s.neighbours_built_time;
  neighbours_valid_ = neighbours_.queryCount() == cells_.size();
  substep_ = s.suggested_substep;
  next_id_ = s.next_cell_id;
  volume_start_ = s.ice_volume_start;
  budget_ = s.budget;
  counters_ = s.counters;
  if (gates_from_state) {
    gate_transports_ = s.gate_transports;
  } else {
    for (auto& g : gate_transports_) g.area = g.volume = 0.0;
  }
}

}  // namespace seaice
