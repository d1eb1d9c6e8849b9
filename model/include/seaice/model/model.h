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
//     excluded) with the SPH kernel of length `numerics.smoothing_length_km`;
//  6. thermodynamics (growth table, Hibler 1979 two-level);
//  7. cell management: remove cells without ice, merge cells closer than the merge distance,
//     create cells in freezing open-water gaps.
// Every change of the total ice volume is booked in the VolumeBudget.
#include <memory>
#include <vector>

#include "seaice/model/budget.h"
#include "seaice/model/cell_state.h"
#include "seaice/model/dynamics.h"
#include "seaice/model/forcing.h"
#include "seaice/model/integrator.h"
#include "seaice/model/neighbours.h"
#include "seaice/model/piomas.h"
#include "seaice/model/projection.h"
#include "seaice/model/restart.h"
#include "seaice/model/rheology.h"
#include "seaice/model/scene.h"
#include "seaice/model/shore.h"
#include "seaice/model/stress_solver.h"
#include "seaice/model/thermodynamics.h"

namespace seaice {

class Model {
 public:
  // A fresh start from the scene's initial state.
  explicit Model(const Scene& scene);
  // A continuation from a restart file's state (the scene must be the one the restart was made
  // with).
  Model(const Scene& scene, const RestartState& restart);

  void step();  // one full step

  double time() const { return time_; }  // s since the scene start
  const Scene& scene() const { return scene_; }
  const IceCells& cells() const { return cells_; }
  const CoastCells& coast() const { return coast_; }
  const VolumeBudget& budget() const { return budget_; }
  const RunCounters& counters() const { return counters_; }
  double iceVolume() const;                                // m^3
  double iceVolumeStart() const { return volume_start_; }  // m^3
  // Wind (m/s, model-plane) at each cell at the current time, for output.
  void windAtCells(std::vector<double>& u, std::vector<double>& v) const;
  // Longitude and latitude (deg) of each cell; only for map-projected scenes.
  void lonLatAtCells(std::vector<double>& lon, std::vector<double>& lat) const;
  const MapProjection* projection() const { return projection_.get(); }

  // Net ice transport through each of the scene's flux gates since this Model was built,
  // positive to the right of the gate's direction (e.g. southward through Fram Strait).
  struct GateTransport {
    std::string name;
    double area = 0.0;    // m^2 of ice
    double volume = 0.0;  // m^3 of ice
  };
  const std::vector<GateTransport>& gateTransports() const { return gate_transports_; }

  RestartState restartState() const;

 private:
  void buildProcesses();
  void initialiseCells();
  void rebuildNeighbours();
  void integrateFullStep();
  void applyBoundaries();
  void resetAreasFromVoronoi();
  void smoothFields();
  void applyThermodynamics();
  void manageCells();
  double timeOfYear() const;                  // s since Jan 1 00:00 UTC of the current model year
  int month() const;                          // 1..12, calendar month of the current model time
  std::vector<Point2> lattice() const;        // initial/creation lattice, refinements included
  std::vector<double> localSpacings() const;  // m, each cell's local initial spacing
  void bookGateCrossings(const std::vector<double>& x0, const std::vector<double>& y0);
  std::vector<double> coriolisAtCells() const;

  Scene scene_;
  std::unique_ptr<MapProjection> projection_;  // map-projected scenes only
  std::unique_ptr<PiomasThickness> piomas_;    // PIOMAS starts and creation masks only
  std::unique_ptr<Shore> shore_;
  std::unique_ptr<Rheology> rheology_;
  std::unique_ptr<VectorField> wind_, current_;
  std::unique_ptr<Thermodynamics> thermodynamics_;
  std::unique_ptr<MomentumEquation> equation_;
  std::unique_ptr<StressSolver> solver_;

  double time_ = 0.0;  // s
  IceCells cells_;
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
};

}  // namespace seaice
