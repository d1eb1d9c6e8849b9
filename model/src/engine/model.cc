#include "seaice/model/engine/model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "seaice/model/core/threads.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/model/numerics/lattice.h"
#include "seaice/model/processes/initial_state.h"

namespace seaice {

Model::Model(const Scene& scene, ModelOptions options)
    : Model(scene, ModelInputs::load(scene), options) {}

Model::Model(const Scene& scene, std::shared_ptr<const ModelInputs> inputs, ModelOptions options)
    : scene_(scene), threads_(resolvedThreadCount(options.threads)), inputs_(std::move(inputs)) {
  buildProcesses();
  buildGates();
  substep_ = scene_.numerics.initial_substep;
  const auto& coast = inputs_->coastalCellPositions();
  coast_.x.clear();
  coast_.y.clear();
  for (const auto& p : coast) {
    coast_.x.push_back(p.x());
    coast_.y.push_back(p.y());
  }
  coast_.thickness = scene_.physics.coast_thickness;
  // A coastal cell stands for one coast spacing of wall one lattice row deep, unless the scene sets
  // its area (the paper: 2500 km^2, which is this rule at 25 km and 100 km).
  coast_.area = scene_.physics.coast_cell_area > 0.0
                    ? scene_.physics.coast_cell_area
                    : scene_.numerics.coast_spacing * scene_.numerics.initial_spacing;
  initialiseCells();
  volume_start_ = iceVolume();
}

Model::Model(const Scene& scene, const RestartState& r, ModelOptions options)
    : scene_(scene),
      threads_(resolvedThreadCount(options.threads)),
      inputs_(ModelInputs::load(scene)) {
  buildProcesses();
  buildGates();
  restore(r);
}

void Model::buildProcesses() {
  if (!inputs_) throw std::invalid_argument("Model: no inputs");
  inputs_->checkServes(scene_);
  projection_ = inputs_->projection();
  piomas_ = inputs_->piomas();
  shore_ = &inputs_->shore();
  wind_ = &inputs_->wind();
  current_ = &inputs_->current();
  rheology_ = makeRheology(scene_.physics);
  coriolis_ = makeCoriolis(scene_.physics, projection_);
  ThermodynamicsOptions thermo;
  thermo.new_ice_thickness = scene_.physics.new_ice_thickness;
  thermo.table_path = scene_.physics.growth_table_file;
  thermodynamics_ = makeThermodynamics(scene_.physics.thermodynamics, thermo);
  equation_ = std::make_unique<MomentumEquation>(scene_, *rheology_, *wind_, *current_);
  equation_->setThreadCount(threads_);
  solver_ = makeStressSolver(scene_);
  smoothing_ = makeSmoothing(scene_, threads_);
  cell_management_ = makeCellManagement(scene_);
  if (scene_.physics.ice_fields == "held-in-place") {
    const int start_month = std::stoi(scene_.info.start_date.substr(5, 2));
    held_state_ = makeInitialState(scene_, piomas_, start_month);
  }
}

void Model::buildGates() {
  for (const auto& gate : scene_.gates) {
    if (!projection_) throw SceneError("[[gates]] need a map-projected domain");
    gate_segments_.emplace_back(projection_->forward(gate.lon1, gate.lat1),
                                projection_->forward(gate.lon2, gate.lat2));
    gate_transports_.push_back({gate.name, 0.0, 0.0});
  }
}

void Model::snapshotHeldFields() {
  if (scene_.physics.ice_fields != "held-with-cells") return;
  const std::size_t n = cells_.size();
  held_h_.resize(n);
  held_a_.resize(n);
  held_snow_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    held_h_[i] = cells_.thickness(i);
    held_a_[i] = cells_.compactness(i);
    held_snow_[i] = cells_.area[i] > 0.0 ? cells_.snow_volume[i] / cells_.area[i] : 0.0;
  }
}

void Model::holdIceFields() {
  const std::string& mode = scene_.physics.ice_fields;
  if (mode == "advected") return;
  const double before = iceVolume();
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    double h, a, snow;  // m, 1, m
    if (held_state_) {
      const InitialIce ice = held_state_->iceAt({cells_.x[i], cells_.y[i]});
      h = ice.thickness;
      a = std::min(1.0, ice.compactness);
      snow = scene_.initial.snow_thickness * a;
    } else {
      h = held_h_[i];
      a = held_a_[i];
      snow = held_snow_[i];
    }
    cells_.ice_volume[i] = h * cells_.area[i];
    cells_.ice_area[i] = a * cells_.area[i];
    cells_.snow_volume[i] = snow * cells_.area[i];
  }
  budget_.held += iceVolume() - before;
}

void Model::setVelocityRelaxation(std::shared_ptr<const VelocityRelaxation> relaxation) {
  relaxation_ = std::move(relaxation);
  equation_->setVelocityRelaxation(relaxation_.get());
}

std::vector<double> Model::localSpacings() const {
  std::vector<double> spacing(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    spacing[i] = scene_.localSpacing({cells_.x[i], cells_.y[i]});
  }
  return spacing;
}

int Model::month() const {
  return std::stoi(formatDateTime(scene_.info.start_date, time_).substr(5, 2));
}

void Model::initialiseCells() {
  const auto& init = scene_.initial;
  const std::unique_ptr<InitialState> initial = makeInitialState(scene_, piomas_, month());
  std::vector<Point2> positions;
  for (const Point2& p : cellLattice(scene_, shore_->tessellationDomain())) {
    if (shore_->classify(p) != Shore::Place::kWater) continue;
    if (!init.ice_region.contains(p)) continue;
    if (shore_->distanceToCoastline(p) < init.coast_distance_fraction * scene_.localSpacing(p)) {
      continue;  // real coast: no cell starts closer to land than this
    }
    if (!initial->hasIce(p)) continue;  // open water in PIOMAS
    // Keep half a coastal spacing off the coast, so no cell starts on a coastal cell.
    bool near_coast = false;
    for (std::size_t k = 0; k < coast_.size() && !near_coast; ++k) {
      near_coast = std::hypot(coast_.x[k] - p.x(), coast_.y[k] - p.y()) <
                   0.5 * scene_.numerics.coast_spacing;
    }
    if (!near_coast) positions.push_back(p);
  }
  cells_ = IceCells{};
  for (const auto& p : positions) {
    const InitialIce ice = initial->iceAt(p);
    const int tracer = scene_.tracerAt(p);
    // Area is set from the Voronoi tessellation below; h and A are what the scene prescribes.
    cells_.push_back(next_id_++, p.x(), p.y(), init.u, init.v, 1.0, ice.thickness, ice.compactness,
                     init.snow_thickness * ice.compactness, tracer);
  }
  // Initial areas from the tessellation, so that h and A start exactly as prescribed.
  const std::vector<double> h0 = cells_.ice_volume, a0 = cells_.ice_area, s0 = cells_.snow_volume;
  resetAreasFromVoronoi();
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    cells_.ice_volume[i] = h0[i] * cells_.area[i];
    cells_.ice_area[i] = a0[i] * cells_.area[i];
    cells_.snow_volume[i] = s0[i] * cells_.area[i];
  }
}

double Model::iceVolume() const {
  double total = 0.0;
  for (double v : cells_.ice_volume) total += v;
  return total;
}

double Model::timeOfYear() const { return secondsSinceYearStart(scene_.info.start_date, time_); }

// Each ice cell's list: itself and its N nearest ice cells, then (numerics.coast_neighbours > 0)
// its nearest coastal cells, so that a coast cannot crowd ice cells out of the SPH sums. With
// numerics.coast_neighbours = 0 ice and coastal cells compete for the N places (the paper).
void Model::rebuildNeighbours() {
  const std::size_t n = cells_.size();
  const int ice_neighbours = scene_.numerics.neighbours + 1;  // self + N_neibs
  const int coast_neighbours = scene_.numerics.coast_neighbours;
  const std::span<const double> qx(cells_.x.data(), n), qy(cells_.y.data(), n);
  if (n == 0) {
    neighbours_ = NeighbourLists{{0}, {}};
  } else if (coast_neighbours == 0 || coast_.size() == 0) {
    std::vector<double> x(cells_.x), y(cells_.y);
    x.insert(x.end(), coast_.x.begin(), coast_.x.end());
    y.insert(y.end(), coast_.y.begin(), coast_.y.end());
    neighbours_ = NeighbourSearch(x, y).nearestLists(qx, qy, ice_neighbours, threads_);
  } else {
    const NeighbourLists ice =
        NeighbourSearch(cells_.x, cells_.y).nearestLists(qx, qy, ice_neighbours, threads_);
    const NeighbourLists coast =
        NeighbourSearch(coast_.x, coast_.y).nearestLists(qx, qy, coast_neighbours, threads_);
    // Only coastal cells that matter: within the reach of the cell's farthest ice neighbour plus
    // one SPH length (beyond that the kernel weight is below e^-1 of the farthest ice one's).
    const double reach = scene_.numerics.sph_length;  // m
    NeighbourLists merged;
    merged.offsets.reserve(n + 1);
    merged.offsets.push_back(0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto own = ice.of(i);
      merged.indices.insert(merged.indices.end(), own.begin(), own.end());
      const std::int32_t far = own.back();
      const double limit =
          std::hypot(cells_.x[far] - cells_.x[i], cells_.y[far] - cells_.y[i]) + reach;
      for (const std::int32_t k : coast.of(i)) {
        if (std::hypot(coast_.x[k] - cells_.x[i], coast_.y[k] - cells_.y[i]) > limit) break;
        merged.indices.push_back(static_cast<std::int32_t>(n) + k);
      }
      merged.offsets.push_back(static_cast<std::int32_t>(merged.indices.size()));
    }
    neighbours_ = std::move(merged);
  }
  neighbours_built_time_ = time_;
  neighbours_valid_ = true;
}

void Model::integrateFullStep() {
  const std::size_t n = cells_.size();
  const double t_end = time_ + scene_.numerics.full_step;
  equation_->setCells(cells_, coast_, neighbours_, coriolis_->atCells(cells_));
  if (!scene_.refinements.empty()) equation_->setLocalSpacing(localSpacings());
  if (scene_.numerics.free_edge_pressure && n > 0) refreshOpenWaterFaces();
  std::vector<double> y(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    y[4 * i] = cells_.x[i];
    y[4 * i + 1] = cells_.y[i];
    y[4 * i + 2] = cells_.u[i];
    y[4 * i + 3] = cells_.v[i];
  }
  std::vector<double> div(n);
  if (substep_observer_ != nullptr) {  // the first view's start state
    observed_x_.assign(cells_.x.begin(), cells_.x.end());
    observed_y_.assign(cells_.y.begin(), cells_.y.end());
    observed_u_.assign(cells_.u.begin(), cells_.u.end());
    observed_v_.assign(cells_.v.begin(), cells_.v.end());
  }
  // Hibler (1979) continuity in Lagrangian form after each accepted substep: the cell area follows
  // the SPH divergence, da/dt = a div u (integrated exactly over the substep as a exp(div dt));
  // ice volume and ice area are carried, so h = V/a, and A = A_ice/a is capped at 1 by ridging.
  // The SPH divergence does not see a cell moving against its neighbours (the kernel-gradient sum
  // of a symmetric neighbourhood vanishes), so such motion meets no pressure until the areas are
  // retessellated; once per full step (the paper) that delay drives a two-full-step oscillation of
  // cells at rest (docs/scenes.md, ridging-1d). Every numerics.voronoi_update_hours within the
  // full step the areas are therefore taken from the tessellation of the current positions
  // (resetAreasFromVoronoi, which hands any ice area a cell no longer holds to its neighbours'
  // open water: area_exchange.h). h = V/a answering the new areas at once is the point of the
  // retessellation. Velocities (in the solver's state) are untouched.
  const double voronoi_interval = scene_.numerics.voronoi_update_interval;  // s, 0: full step only
  double last_tessellation = time_;                                         // s
  auto after_step = [&](double t_substep, double dt, const double* state) {
    if (voronoi_interval > 0.0 && t_substep - last_tessellation >= voronoi_interval - 1e-6 &&
        t_substep < t_end - 1e-6) {
      // The positions of the substep (the end of the full step copies the whole state anyway).
      for (std::size_t i = 0; i < n; ++i) {
        cells_.x[i] = state[4 * i];
        cells_.y[i] = state[4 * i + 1];
      }
      snapshotHeldFields();
      resetAreasFromVoronoi();
      holdIceFields();
      if (scene_.numerics.free_edge_pressure) equation_->setOpenWaterFaces(open_water_faces_);
      last_tessellation = t_substep;
    } else {
      snapshotHeldFields();
      equation_->divergence(state, div);
      for (std::size_t i = 0; i < n; ++i) {
        cells_.area[i] *= std::exp(div[i] * dt);
        cells_.ice_area[i] = std::min(cells_.ice_area[i], cells_.area[i]);
      }
      if (held_state_) {  // held in place: h and A where the cell is now
        for (std::size_t i = 0; i < n; ++i) {
          cells_.x[i] = state[4 * i];
          cells_.y[i] = state[4 * i + 1];
        }
      }
      holdIceFields();
    }
    equation_->updateMaterial(cells_);
    notifySubstep(t_substep, state);
  };
  double t = time_;
  const long long evaluations_before = equation_->evaluations();
  solver_->beginFullStep();  // the cells, lists and velocities changed since the last call
  const StressSolverStats stats = solver_->advance(*equation_, t, t_end, y, substep_, after_step);
  counters_.substeps_accepted += stats.steps;
  counters_.substeps_rejected += stats.rejected;
  counters_.mevp_subcycles += stats.subcycles;
  counters_.mevp_residual_max = std::max(counters_.mevp_residual_max, stats.residual_max);
  counters_.mevp_residual_sum += stats.residual_sum;
  counters_.mevp_alpha_max = std::max(counters_.mevp_alpha_max, stats.alpha_max);
  counters_.mevp_cell_residuals += stats.cell_residuals;
  counters_.mevp_cell_residual_max =
      std::max(counters_.mevp_cell_residual_max, stats.cell_residual_max);
  counters_.mevp_unconverged_steps += stats.unconverged_steps;
  counters_.mevp_stagnated_steps += stats.stagnated_steps;
  counters_.rhs_evaluations += equation_->evaluations() - evaluations_before;
  for (std::size_t i = 0; i < n; ++i) {
    cells_.x[i] = y[4 * i];
    cells_.y[i] = y[4 * i + 1];
    cells_.u[i] = y[4 * i + 2];
    cells_.v[i] = y[4 * i + 3];
  }
}

void Model::applyBoundaries() {
  std::vector<char> remove(cells_.size(), 0);
  bool any = false;
  const double margin = 0.25 * scene_.numerics.coast_spacing;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const Point2 p(cells_.x[i], cells_.y[i]);
    switch (shore_->classify(p)) {
      case Shore::Place::kWater:
        break;
      case Shore::Place::kOutside:
        remove[i] = 1;
        any = true;
        budget_.left_domain -= cells_.ice_volume[i];
        ++counters_.cells_left_domain;
        break;
      case Shore::Place::kLand: {
        // Returned to the water and stopped: the coast takes the momentum, the ice is kept. A cell
        // that cannot be returned (a ragged coast) is removed and its ice booked as `on_land`.
        const Point2 q = shore_->returnToWater(p, margin);
        if (shore_->classify(q) != Shore::Place::kWater) {
          remove[i] = 1;
          any = true;
          budget_.on_land -= cells_.ice_volume[i];
          ++counters_.cells_on_land;
          break;
        }
        cells_.x[i] = q.x();
        cells_.y[i] = q.y();
        cells_.u[i] = 0.0;
        cells_.v[i] = 0.0;
        ++counters_.cells_on_land;
        break;
      }
    }
  }
  if (any) {
    cells_.eraseIf(remove);
    neighbours_valid_ = false;
  }
}

// Smoothing of velocity, thickness and compactness (smoothing.h); its exchanges leave the rounding
// of the ice volume, booked as dynamics.
void Model::smoothFields() {
  if (!smoothing_) return;  // numerics.smoothing_length_km = 0
  const bool adaptive = scene_.numerics.adaptive_sph_length && !scene_.refinements.empty();
  const double before = iceVolume();
  smoothing_->apply(cells_, coast_, neighbours_,
                    adaptive ? localSpacings() : std::vector<double>{});
  budget_.dynamics += iceVolume() - before;
}

void Model::applyThermodynamics() {
  if (!thermodynamics_) return;  // physics.thermodynamics = "none"
  const double toy = timeOfYear();
  const double dt = scene_.numerics.full_step;
  double change = 0.0;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const ThermodynamicChange c =
        thermodynamics_->step(cells_.ice_volume[i], cells_.ice_area[i], cells_.area[i], toy, dt);
    cells_.ice_volume[i] += c.volume_change;
    cells_.ice_area[i] = std::clamp(cells_.ice_area[i] + c.ice_area_change, 0.0, cells_.area[i]);
    if (cells_.ice_volume[i] < 0.0) cells_.ice_volume[i] = 0.0;
    change += c.volume_change;
  }
  budget_.thermodynamics += change;
}

void Model::manageCells() {
  if (!cell_management_) return;  // cells.management = "none"
  const CellManagementInputs in{
      scene_,  coast_,  *shore_,
      piomas_, month(), thermodynamics_ ? thermodynamics_->openWaterGrowthRate(timeOfYear()) : 0.0};
  if (cell_management_->apply(in, cells_, {next_id_, budget_, counters_})) {
    neighbours_valid_ = false;
  }
}

void Model::step() {
  copyStateTo(rollback_);
  try {
    advanceOneFullStep();
  } catch (...) {
    restore(rollback_);
    throw;
  }
}

void Model::advanceTo(double time, const SubstepObserver& observer) {
  const double step = scene_.numerics.full_step;
  const double steps = (time - time_) / step;
  const double whole = std::round(steps);
  if (!std::isfinite(steps)) {
    throw std::invalid_argument("Model::advanceTo: time " + std::to_string(time) +
                                " s is not finite");
  }
  if (!(steps > -1e-6)) {
    throw std::invalid_argument("Model::advanceTo: time " + std::to_string(time) +
                                " s lies before the model time " + std::to_string(time_) + " s");
  }
  if (!(std::abs(steps - whole) <= 1e-6)) {
    throw std::invalid_argument("Model::advanceTo: time " + std::to_string(time) +
                                " s is not on the full-step grid (" + std::to_string(time_) +
                                " s + k x " + std::to_string(step) +
                                " s, numerics.full_step_days)");
  }
  copyStateTo(rollback_);
  substep_observer_ = observer ? &observer : nullptr;
  try {
    for (long long k = 0; k < static_cast<long long>(whole); ++k) advanceOneFullStep();
  } catch (...) {
    substep_observer_ = nullptr;
    restore(rollback_);
    throw;
  }
  substep_observer_ = nullptr;
}

void Model::notifySubstep(double time, const double* state) {
  if (substep_observer_ == nullptr) return;
  const std::size_t n = cells_.size();
  // observed_x_ ... hold the state at this substep's start: the last view's, or the full step's
  // start (integrateFullStep).
  observed_x0_.swap(observed_x_);
  observed_y0_.swap(observed_y_);
  observed_u0_.swap(observed_u_);
  observed_v0_.swap(observed_v_);
  observed_x_.resize(n);
  observed_y_.resize(n);
  observed_u_.resize(n);
  observed_v_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    observed_x_[i] = state[4 * i];
    observed_y_[i] = state[4 * i + 1];
    observed_u_[i] = state[4 * i + 2];
    observed_v_[i] = state[4 * i + 3];
  }
  notifySubstep(SubstepView{time, cells_.id, observed_x_, observed_y_, observed_u_, observed_v_,
                            cells_.area, observed_x0_, observed_y0_, observed_u0_, observed_v0_});
}

void Model::notifySubstep(const SubstepView& view) const {
  if (substep_observer_ != nullptr) (*substep_observer_)(view);
}

void Model::advanceOneFullStep() {
  if (!neighbours_valid_ || neighbours_.queryCount() != cells_.size() ||
      time_ - neighbours_built_time_ >= scene_.numerics.neighbour_update - 1e-6) {
    rebuildNeighbours();
  }
  // Integration, boundaries and the Voronoi reset carry each cell's ice volume unchanged; only
  // export through open boundaries changes the total, and is booked there.
  wind_->checkCoverage(time_, time_ + scene_.numerics.full_step);
  current_->checkCoverage(time_, time_ + scene_.numerics.full_step);
  const std::vector<double> x_before = cells_.x, y_before = cells_.y;
  integrateFullStep();
  bookGateCrossings(x_before, y_before);
  applyBoundaries();
  if (!neighbours_valid_) rebuildNeighbours();  // the area exchange and smoothing use the lists
  snapshotHeldFields();
  resetAreasFromVoronoi();
  smoothFields();
  holdIceFields();
  applyThermodynamics();
  manageCells();
  time_ += scene_.numerics.full_step;
  ++counters_.full_steps;
  // Leave every step with valid lists, so that a restart from here continues bit for bit.
  if (!neighbours_valid_ || neighbours_.queryCount() != cells_.size()) rebuildNeighbours();
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    counters_.max_speed = std::max(counters_.max_speed, std::hypot(cells_.u[i], cells_.v[i]));
  }
}

// Ice crossing each gate during the integration: a cell whose path from its start to its end
// position intersects the gate carries its ice area and volume across, signed by the side it ends
// on (positive: to the right of the gate's direction).
void Model::bookGateCrossings(const std::vector<double>& x0, const std::vector<double>& y0) {
  auto cross = [](const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); };
  for (std::size_t g = 0; g < gate_segments_.size(); ++g) {
    const Point2 a = gate_segments_[g].first, b = gate_segments_[g].second;
    const Point2 gate = b - a;
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const Point2 p(x0[i], y0[i]), q(cells_.x[i], cells_.y[i]);
      const double sp = cross(gate, p - a), sq = cross(gate, q - a);
      if ((sp > 0.0) == (sq > 0.0)) continue;  // same side of the gate's line
      const Point2 path = q - p;
      const double sa = cross(path, a - p), sb = cross(path, b - p);
      if ((sa > 0.0) == (sb > 0.0)) continue;     // crossed the line outside the gate
      const double sign = sq < 0.0 ? 1.0 : -1.0;  // right of a->b is negative cross product
      gate_transports_[g].area += sign * std::min(cells_.ice_area[i], cells_.area[i]);
      gate_transports_[g].volume += sign * cells_.ice_volume[i];
    }
  }
}

void Model::lonLatAtCells(std::vector<double>& lon, std::vector<double>& lat) const {
  lon.resize(cells_.size());
  lat.resize(cells_.size());
  if (!projection_) return;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const LonLat ll = projection_->inverse({cells_.x[i], cells_.y[i]});
    lon[i] = ll.lon_deg;
    lat[i] = ll.lat_deg;
  }
}

void Model::windAtCells(std::vector<double>& u, std::vector<double>& v) const {
  u.resize(cells_.size());
  v.resize(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const Eigen::Vector2d w = wind_->at(cells_.x[i], cells_.y[i], time_);
    u[i] = w.x();
    v[i] = w.y();
  }
}

}  // namespace seaice
