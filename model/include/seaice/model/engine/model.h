#pragma once
// The Lagrangian ice model: state plus physics, advanced one full step at a time (paper section 2).
//
// A full step (0.5 day in the standard case) does, in order:
//  1. rebuild the neighbour lists if `numerics.neighbour_update_days` have passed;
//  2. integrate [x, y, u, v] of all ice cells with the adaptive Runge-Kutta stepper, updating each
//     cell's area from the SPH divergence after every accepted substep (Hibler 1979 continuity:
//     da/dt = a div u; ice volume and ice area are carried, so h = V / a and A = min(1, A_ice /
//     a));
//  3. apply the boundaries: cells through an open side are removed and booked as export; cells
//     pushed onto land or through a wall are returned to the water and counted;
//  4. reset each cell's area to its Voronoi area (bounded by the coastal cells and the domain);
//  5. smooth velocity (coastal cells included) and thickness and compactness (coastal cells
//     excluded) with the SPH kernel of length `numerics.smoothing_length_km` (smoothing.h);
//  6. thermodynamics (growth table, Hibler 1979 two-level; thermodynamics.h);
//  7. cell management: remove cells without ice, merge cells closer than the merge distance,
//     create cells in freezing open-water gaps (cell_management.h).
// A process that is off (smoothing length 0, thermodynamics or cells.management "none") is absent.
// Every change of the total ice volume is booked in the VolumeBudget.
//
// The engine interface (docs/engine.md): advanceTo() with an observer of every accepted substep,
// state() / restore() in place, immutable inputs shared between models (ModelInputs), and the
// thread count as a model option.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "seaice/model/core/budget.h"
#include "seaice/model/core/cell_state.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/inputs/piomas.h"
#include "seaice/model/io/restart.h"
#include "seaice/model/numerics/integrator.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/cell_management.h"
#include "seaice/model/processes/coriolis.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/processes/initial_state.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/processes/shore.h"
#include "seaice/model/processes/smoothing.h"
#include "seaice/model/processes/stress_solver.h"
#include "seaice/model/processes/thermodynamics.h"
#include "seaice/model/processes/velocity_relaxation.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// A read-only view of the ice cells at one accepted substep of the time integration: the GSL
// integrator's accepted substeps, or the outer steps of a stress solver without them. The spans
// are valid only during the observer's call. Cells are in the model's order; cell management
// changes the set only between full steps, so within one full step every view has the same ids.
struct SubstepView {
  double time = 0.0;                 // s since the scene start
  std::span<const std::int64_t> id;  // cell ids (IceCells::id)
  std::span<const double> x, y;      // m, model plane
  std::span<const double> u, v;      // m/s, model plane
  std::span<const double> area;      // m^2, each cell's area at this substep (the SPH weights)
  // Each cell's position (m) and velocity (m/s) at the start of the substep, as the solver took
  // them: with x, y they give the solver's own displacement over the substep (the Runge-Kutta
  // step, or the mEVP outer step's exact inertial rotation), which observers that move points
  // with the ice follow (passive_points.h). Empty in views that do not come from a model.
  std::span<const double> start_x, start_y;
  std::span<const double> start_u, start_v;
};
using SubstepObserver = std::function<void(const SubstepView&)>;

struct ModelOptions {
  // OpenMP threads of this model's parallel loops (num_threads clauses; no process-wide
  // setting is touched). 0: OpenMP's default (OMP_NUM_THREADS, else the cores) at construction.
  // Results do not depend on it.
  int threads = 0;
};

// Threads: one Model must not be called from two threads at once; different Models, on shared
// inputs or not, may run in different threads at the same time (docs/engine.md).
class Model {
 public:
  // A fresh start from the scene's initial state, loading the scene's inputs for this model alone.
  explicit Model(const Scene& scene, ModelOptions options = {});
  // A fresh start on inputs loaded once and shared with other models. Throws SceneError naming the
  // key when the scene differs from the one the inputs were loaded from in a way that matters to
  // them (ModelInputs::checkServes).
  Model(const Scene& scene, std::shared_ptr<const ModelInputs> inputs, ModelOptions options = {});
  // A continuation from a restart file's state (the scene must be the one the restart was made
  // with).
  Model(const Scene& scene, const RestartState& restart, ModelOptions options = {});

  void step();  // one full step; on an exception the state is as before the call
  // Advances whole full steps until time() == time (s since the scene start), calling `observer`
  // (if set) after every accepted substep with the cells at that substep; the last call is at
  // exactly `time`. Throws std::invalid_argument for a time before time() or off the full-step
  // grid (time() + k numerics.full_step_days, to within 1e-6 of a step). On any exception the
  // model's state is as before the call (the observer may have seen substeps of the failed call).
  void advanceTo(double time, const SubstepObserver& observer = {});

  // The prognostic state (everything a restart file holds of the model), copied; no file I/O.
  ModelState state() const;
  // The same into `target`, reusing its buffers (no allocation once they are large enough).
  void copyStateTo(ModelState& target) const;
  // Makes `state` the model's state, in place. The state must come from a model of the same scene
  // (or one differing only in parameters); throws std::invalid_argument, leaving the model
  // unchanged, when its arrays are inconsistent or its gates are not the scene's.
  void restore(const ModelState& state);

  // A Newtonian relaxation of the ice velocities, du/dt += r (u* - u) (velocity_relaxation.h:
  // the assimilation's nudging), from the next step on; nullptr (the default) removes it, and a
  // model without one evaluates nothing of it (bit-identical to a model that never had one). The
  // relaxation is not part of the state: restarts and restore() keep whatever is set.
  void setVelocityRelaxation(std::shared_ptr<const VelocityRelaxation> relaxation);

  // Sets estimable physics parameters (estimable_parameters.h: keys "physics.*", values in the
  // keys' units) anew from the next step on, the state unchanged: the processes are built again
  // from the scene with these values, as a model built with them and restored to this state would
  // be (bit for bit). What an ensemble filter's parameter analysis and its mean run use between
  // cycles. Call between steps only. Throws SceneError naming the key for a key that is not an
  // estimable physics parameter or a value out of its range; the model is then unchanged.
  void setPhysicsParameters(const SceneOverrides& values);

  int threads() const { return threads_; }
  const std::shared_ptr<const ModelInputs>& inputs() const { return inputs_; }

  double time() const { return time_; }  // s since the scene start
  const Scene& scene() const { return scene_; }
  const IceCells& cells() const { return cells_; }
  const CoastCells& coast() const { return coast_; }
  const VolumeBudget& budget() const { return budget_; }
  const RunCounters& counters() const { return counters_; }
  double iceVolume() const;  // m^3
  // Wind (m/s, model-plane) at each cell at the current time, for output.
  void windAtCells(std::vector<double>& u, std::vector<double>& v) const;
  // Longitude and latitude (deg) of each cell; only for map-projected scenes.
  void lonLatAtCells(std::vector<double>& lon, std::vector<double>& lat) const;
  const MapProjection* projection() const { return projection_; }

  // Net ice transport through each of the scene's flux gates since the scene start (restarts
  // carry it on), positive to the right of the gate's direction.
  using GateTransport = seaice::GateTransport;
  const std::vector<GateTransport>& gateTransports() const { return gate_transports_; }

  RestartState restartState() const;

 private:
  void buildProcesses();  // the processes and solvers of scene_ (not its gates)
  void buildGates();
  void advanceOneFullStep();  // step() without the rollback
  // Call after every accepted substep (or outer step of a stress solver without substeps): passes
  // the cells to the observer of the running advanceTo(), if any. Either from the integrator's
  // y = [x0, y0, u0, v0, x1, ...] or from a view of separate arrays.
  void notifySubstep(double time, const double* interleaved_state);
  void notifySubstep(const SubstepView& view) const;
  void initialiseCells();
  void rebuildNeighbours();
  void integrateFullStep();
  void applyBoundaries();
  // The areas from the tessellation of the current positions; with valid neighbour lists, the ice
  // area a cell no longer holds goes to its neighbours' open water (area_exchange.h), else it is
  // capped.
  void resetAreasFromVoronoi();
  // The Voronoi areas of the cells at (x, y) (m^2, at least 1% of the nominal), and, with
  // numerics.free_edge_pressure, their open-water faces into open_water_faces_.
  std::vector<double> tessellate(std::span<const double> x, std::span<const double> y);  // m
  // open_water_faces_ for the current positions: kept if the last tessellation was of exactly
  // these positions (the reset at the end of the previous full step, unless cells were managed or
  // the state restored since), else tessellated again; then handed to the equation.
  void refreshOpenWaterFaces();
  void smoothFields();
  // physics.ice_fields: what a held cell keeps, read before an area change (held-with-cells), and
  // the hold after it (no-ops for "advected"); the volume it changes is booked as budget_.held.
  void snapshotHeldFields();
  void holdIceFields();
  void applyThermodynamics();
  void manageCells();
  double timeOfYear() const;                  // s since Jan 1 00:00 UTC of the current model year
  int month() const;                          // 1..12, calendar month of the current model time
  std::vector<double> localSpacings() const;  // m, each cell's local initial spacing
  void bookGateCrossings(const std::vector<double>& x0, const std::vector<double>& y0);

  Scene scene_;
  int threads_ = 1;
  std::shared_ptr<const ModelInputs> inputs_;
  // Borrowed from inputs_:
  const MapProjection* projection_ = nullptr;  // map-projected scenes only
  const PiomasThickness* piomas_ = nullptr;    // PIOMAS starts and creation masks only
  const Shore* shore_ = nullptr;
  const VectorField* wind_ = nullptr;
  const VectorField* current_ = nullptr;
  std::unique_ptr<Rheology> rheology_;
  std::unique_ptr<Coriolis> coriolis_;
  std::unique_ptr<Thermodynamics> thermodynamics_;  // nullptr: thermodynamics off
  std::unique_ptr<MomentumEquation> equation_;
  std::unique_ptr<StressSolver> solver_;
  std::unique_ptr<Smoothing> smoothing_;                  // nullptr: smoothing off
  std::unique_ptr<CellManagement> cell_management_;       // nullptr: cells.management = "none"
  std::shared_ptr<const VelocityRelaxation> relaxation_;  // nullptr: none
  std::unique_ptr<InitialState> held_state_;         // physics.ice_fields = "held-in-place" only
  std::vector<double> held_h_, held_a_, held_snow_;  // m, 1, m: "held-with-cells" snapshot

  double time_ = 0.0;  // s
  IceCells cells_;
  // Each cell's Voronoi face on open water at the last tessellation (numerics.free_edge_pressure;
  // derived from the positions, so not part of the state: every full step checks them).
  std::vector<Point2> open_water_faces_;         // m
  std::vector<double> faces_at_x_, faces_at_y_;  // m, the positions they were computed at
  CoastCells coast_;
  NeighbourLists neighbours_;
  double neighbours_built_time_ = 0.0;  // s
  bool neighbours_valid_ = false;
  double substep_ = 60.0;  // s
  std::int64_t next_id_ = 0;
  double volume_start_ = 0.0;  // m^3
  VolumeBudget budget_;
  RunCounters counters_;
  std::vector<std::pair<Point2, Point2>> gate_segments_;  // m, model plane
  std::vector<GateTransport> gate_transports_;

  const SubstepObserver* substep_observer_ = nullptr;  // during advanceTo() only
  std::vector<double> observed_x_, observed_y_, observed_u_, observed_v_;  // the view's buffers
  std::vector<double> observed_x0_, observed_y0_, observed_u0_, observed_v0_;
  ModelState rollback_;  // the state before the running step(), for a failure
};

}  // namespace seaice
