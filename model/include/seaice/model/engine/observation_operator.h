#pragma once
// The in-memory observation operator: what an instrument sees of a sequence of model cell
// snapshots. One implementation serves `seaice validate` (velocity at a buoy) and the
// assimilation layer (velocity at a place and time, the position of a passive point advected
// with the model's velocity, a displacement over an interval).
//
// Velocity at a point: the Shepard-normalised SPH interpolation of the cells' velocities
// (sphInterpolate, seaice/model/numerics/sph.h; paper eq. 2 normalised),
//   u(p) = sum_k u_k a_k W(|p - x_k|, L) / sum_k a_k W(|p - x_k|, L),
// over the cells within the kernel's support (NeighbourSearch), Gaussian kernel, L = 100 km by
// default (the paper's buoy operator, "Validation and sensitivity tests"). A point is covered only
// when a cell lies within coverage_radius of it. The interpolation reproduces a uniform field
// exactly, and a linear one exactly where the neighbourhood is point-symmetric about p (interior of
// a regular lattice); elsewhere its error is that of the zeroth-order SPH sum.
//
// What a snapshot's velocity means decides how it is used between snapshots:
// - kInstantaneous: the velocity at the snapshot time (cells.nc `u`, `v`); between snapshots k-1
//   and k the field is linear in time at fixed points, and a passive point moves by Heun's rule
//   p1 = p0 + dt/2 (U(p0, t0) + U(p0 + dt U(p0, t0), t1)), exact for a uniform field that is
//   linear in time.
// - kIntervalMean: the mean velocity over (t_{k-1}, t_k] (cells.nc `u_mean`, `v_mean`:
//   displacement / interval); inside that interval each cell moves on the straight line
//   x_k(t) = x_k(t_k) - (t_k - t) u_k, and a passive point moves by the midpoint rule with the
//   field of those moving cells, exact for a uniform field (any variation from one interval to the
//   next).
// One step is taken per snapshot interval (or the part of it inside [t0, t1]).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "seaice/model/core/cell_state.h"
#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"

namespace seaice {

struct CellSnapshot {
  double time = 0.0;  // s (any origin, the same for all snapshots and queries)
  std::vector<std::int64_t> id;
  std::vector<double> x, y;  // m, model plane
  std::vector<double> u, v;  // m/s, model-plane components
  std::vector<double> area;  // m^2, the SPH weights
  std::size_t size() const { return id.size(); }
  // The instantaneous state of a model's ice cells.
  static CellSnapshot fromCells(double time, const IceCells& cells);
};

enum class SnapshotVelocity { kInstantaneous, kIntervalMean };

struct ObservationOperatorSettings {
  std::string kernel = "gaussian";
  double interpolation_length = 100e3;  // m (paper: 100 km)
  double coverage_radius = 200e3;       // m, a cell must lie this close for a point to be covered
  bool IsValid(std::string* error) const;
};

struct PointVelocity {
  bool valid = false;       // covered (and finite)
  double u = 0.0, v = 0.0;  // m/s
};

struct PointPosition {
  bool valid = false;       // covered at every evaluation along the way
  double x = 0.0, y = 0.0;  // m
};

// One step of Heun's rule from t0 to t1 (s) for a passive point at p in the velocity field
// `velocity(t, x, y) -> PointVelocity`: p1 = p0 + dt/2 (U(p0, t0) + U(p0 + dt U(p0, t0), t1)),
// exact for a uniform field linear in time. A field that does not cover an evaluation leaves the
// point where it was and invalid: a point that leaves the ice stops where it was last covered.
// The one implementation of the rule: SphObservationOperator::advect (kInstantaneous) and the
// assimilation layer's passive points (passive_points.h).
template <class Velocity>
PointPosition heunStep(const Velocity& velocity, const PointPosition& p, double t0, double t1) {
  const double dt = t1 - t0;  // s
  const PointVelocity a = velocity(t0, p.x, p.y);
  if (!a.valid) return {false, p.x, p.y};
  const PointVelocity b = velocity(t1, p.x + dt * a.u, p.y + dt * a.v);
  if (!b.valid) return {false, p.x, p.y};
  return {p.valid, p.x + 0.5 * dt * (a.u + b.u), p.y + 0.5 * dt * (a.v + b.v)};
}

class SphObservationOperator {
 public:
  // Throws std::invalid_argument when the settings are not valid.
  SphObservationOperator(const ObservationOperatorSettings& settings, SnapshotVelocity meaning);
  ~SphObservationOperator();
  SphObservationOperator(SphObservationOperator&&) noexcept;
  SphObservationOperator& operator=(SphObservationOperator&&) noexcept;

  // Appends a snapshot; times must increase strictly. Throws std::invalid_argument naming the
  // array that differs in length or the time that does not increase.
  void add(CellSnapshot snapshot);
  std::size_t size() const { return snapshots_.size(); }
  const CellSnapshot& snapshot(std::size_t k) const;
  SnapshotVelocity meaning() const { return meaning_; }

  // Velocity of snapshot k interpolated at (x, y) m.
  PointVelocity velocityAt(std::size_t k, double x, double y) const;
  // Any per-cell field of snapshot k (one value per cell, e.g. the wind) at (x, y), with the same
  // weights; NaN when not covered.
  double interpolate(std::size_t k, double x, double y, std::span<const double> field) const;
  // Velocity at (x, y) m and time t (s) within [first, last snapshot time]: kInstantaneous linear
  // in time between the bracketing snapshots; kIntervalMean the snapshot whose interval holds t
  // (at a snapshot time, that snapshot), with the cells moved back along their interval.
  PointVelocity velocityAt(double time, double x, double y) const;
  // The position at t1 of a passive point at (x0, y0) at t0 (t0 <= t1, both within the snapshots'
  // times; for kIntervalMean t0 may not precede the second snapshot's interval, i.e. t0 >= first).
  PointPosition advect(double x0, double y0, double t0, double t1) const;

 private:
  struct Indexed;  // a snapshot and its neighbour search
  // The field of snapshot k with its cells at time t (kIntervalMean: moved back along their
  // interval; kInstantaneous: t is ignored).
  PointVelocity fieldAt(std::size_t k, double t, double x, double y) const;
  std::size_t intervalOf(double time) const;  // k >= 1 with t in (t_{k-1}, t_k]

  ObservationOperatorSettings settings_;
  SnapshotVelocity meaning_;
  Kernel kernel_;
  std::vector<std::unique_ptr<Indexed>> snapshots_;
};

}  // namespace seaice
