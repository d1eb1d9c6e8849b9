#pragma once
// Observed trajectories carried in the model as passive points (the paper's closing section: cells
// tied to buoy and RGPS trajectories). A point starts at an observed position and time and moves
// with the SPH-interpolated ice velocity; it is not a cell, so it keeps its identity through the
// merging, removal and creation of cells. Its model position is recorded at the requested
// (observation) times, integrated along the path at every substep of the model, not sampled at
// full steps.
//
// Integration: the tracker is the model's SubstepObserver (Model::advanceTo). Between two views at
// t_a and t_b the velocity at a fixed point is linear in time, U(p, t) = (1 - s) U_a(p) + s U_b(p),
// s = (t - t_a) / (t_b - t_a), where U_a and U_b are Shepard-normalised SPH interpolations of
// cell velocities (sphInterpolate through SphObservationOperator: Gaussian kernel, L = 100 km by
// default, the paper's buoy operator). A point moves from t0 to t1 inside [t_a, t_b] by Heun's
// rule p1 = p0 + dt/2 (U(p0, t0) + U(p0 + dt U(p0, t0), t1)), exact for a uniform field linear in
// time; a point whose start or requested time falls inside the interval is stepped exactly to it.
// A model's view carries the state each cell started the substep from (SubstepView::start_x ...):
// U_a is then the start velocities at the start positions and U_b the velocities
// 2 (x_b - x_a) / dt - u_a at the end positions, so that the trapezoid of the two is each cell's
// own displacement (the solver's position rule: the exact inertial rotation of mEVP, the
// Runge-Kutta step), and a point on a uniformly moving pack stays on its cell whatever the solver.
// Views without a start state (fields given at fixed points) use the previous view as U_a. The
// first interval of a run starts from start(): the model's cells before advanceTo. Between the
// last view of a full step and the first of the next (after cell management) the cell sets
// differ; each field is interpolated on its own, so nothing assumes the ids match.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/core/cell_state.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/observation_operator.h"

namespace seaice {

struct PassivePoint {
  std::string label;        // the observed id (buoy id; with a window suffix for estimation)
  double start_time = 0.0;  // s since the scene start
  double start_x = 0.0, start_y = 0.0;  // m, model plane
  std::vector<double> times;  // s since the scene start, increasing, >= start_time: recorded here
};

struct TrackedPosition {
  double time = 0.0;        // s since the scene start
  double x = 0.0, y = 0.0;  // m, model plane
  // Covered by ice cells (within the operator's coverage radius) at every evaluation since the
  // point started; once false it stays false and the point stops moving.
  bool valid = false;
};

class PassivePointTracker {
 public:
  explicit PassivePointTracker(const ObservationOperatorSettings& settings = {});
  ~PassivePointTracker();
  PassivePointTracker(PassivePointTracker&&) noexcept;
  PassivePointTracker& operator=(PassivePointTracker&&) noexcept;

  // Adds a point; returns its index. Throws std::invalid_argument for unsorted times or times
  // before the start.
  std::size_t add(PassivePoint point);
  std::size_t size() const;
  const PassivePoint& point(std::size_t index) const;

  // The field at the start of the tracked period: the model's cells at time `time` (call before
  // the first advanceTo the tracker observes, and again to restart it after restore()).
  void start(double time, const IceCells& cells);
  // Forgets every point's progress (positions, records): the points start again when the clock
  // reaches their start times. The field and the clock are those of the last start()/observe().
  void reset();
  // Advances the points to the view's time (the observer of Model::advanceTo).
  void observe(const SubstepView& view);
  SubstepObserver observer();

  double time() const;  // s, the time the points have reached
  // The positions recorded so far at point `index`'s requested times, in order.
  const std::vector<TrackedPosition>& recorded(std::size_t index) const;
  // The point's current position (valid false before its start time or once uncovered).
  TrackedPosition current(std::size_t index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seaice
