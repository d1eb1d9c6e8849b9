#pragma once
// A Newtonian relaxation (nudging) term of the ice velocities, the hook through which the
// assimilation layer pulls the model toward observed drift (assimilation/nudging.h):
//
//   du_i/dt = ... + r_i (u*_i - u_i),                                              (N1)
//
// per ice cell i, with a rate r_i >= 0 (1/s) and a target velocity u*_i (m/s) that the
// implementation computes from the time and the cells' positions and velocities. r_i = 0 leaves a
// cell free. A model without a relaxation (Model::setVelocityRelaxation(nullptr), the default)
// evaluates nothing and gives bit-identical results to a model that never had the hook.
//
// How the solvers treat it (stress_solver.h):
//  - explicit (RKF45): (N1) is a tendency of every right-hand-side evaluation, evaluated at the
//    stage's t, positions and velocities;
//  - mevp: evaluated once per outer step at the outer step's start state, then implicit in the
//    per-cell 2x2 solve: m r is added to the diagonal and m r u* to the right-hand side, so the
//    converged step is backward Euler for (N1) with r and u* frozen over the outer step
//    (unconditionally stable for any r dt).
#include <span>

namespace seaice {

class VelocityRelaxation {
 public:
  virtual ~VelocityRelaxation() = default;
  // Fills, for the n ice cells at time t (s since the scene start) with positions x, y (m, model
  // plane), velocities u, v (m/s) and areas (m^2, the SPH weights), the relaxation rate (1/s,
  // >= 0, finite) and the target velocity (m/s) of each cell. All spans have length n. Called from
  // the model's thread only (outside its parallel loops); it must not keep the spans.
  virtual void evaluate(double t, std::span<const double> x, std::span<const double> y,
                        std::span<const double> u, std::span<const double> v,
                        std::span<const double> area, std::span<double> rate,
                        std::span<double> target_u, std::span<double> target_v) const = 0;
};

}  // namespace seaice
