#pragma once
// SPH sums over a neighbour set (paper eqs. 2, 4, 5).
//
// These are the building blocks the dynamics, the smoothing and the buoy operator share. Each takes
// the evaluation point p, the neighbour indices, and the particle arrays (positions in m, areas in
// m^2). Interpolation is Shepard-normalised (divided by sum a_k W) so that it reproduces constants
// near boundaries and in sparse regions.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>

#include "seaice/model/numerics/kernel.h"

namespace seaice {

struct ParticleView {
  std::span<const double> x;     // m
  std::span<const double> y;     // m
  std::span<const double> area;  // m^2
};

// Shepard-normalised interpolation sum_k f_k a_k W / sum_k a_k W (paper eq. 2, normalised).
// Returns `fallback` if the weight sum is zero (no neighbour within the kernel's support).
double sphInterpolate(const Kernel& kernel, double px /* m */, double py /* m */,
                      std::span<const std::int32_t> neighbours, const ParticleView& particles,
                      std::span<const double> field, double fallback);

// Velocity gradient in difference form (paper eq. 5) at point p with reference velocity
// (u_ref, v_ref): G(r, c) = d u_r / d x_c, i.e. [[du/dx, du/dy], [dv/dx, dv/dy]] (1/s).
Eigen::Matrix2d sphVelocityGradient(const Kernel& kernel, double px, double py, double u_ref,
                                    double v_ref, std::span<const std::int32_t> neighbours,
                                    const ParticleView& particles, std::span<const double> u,
                                    std::span<const double> v);

// The same with the first-order gradient correction (Bonet and Lok 1999): the kernel gradient is
// multiplied by the inverse of M = sum_k a_k (r_k - p) (x) grad W, so that linear fields are
// reproduced exactly on any particle arrangement. Falls back to the uncorrected form when M is
// singular (fewer than three non-collinear neighbours).
Eigen::Matrix2d sphVelocityGradientCorrected(const Kernel& kernel, double px, double py,
                                             double u_ref, double v_ref,
                                             std::span<const std::int32_t> neighbours,
                                             const ParticleView& particles,
                                             std::span<const double> u, std::span<const double> v);

// The velocity gradients (1/s) at a cell's four stress points from their precomputed kernel
// weights: G_p = sum_j (u_j - u_self) (x) (bx_p[j], by_p[j]), the weights of point p for the
// j-th neighbour at bx[p * n + j], by[p * n + j] (n = neighbours.size(); the stress-point
// operator of the dynamics, paper eq. 5 at the points of "Stress gradients"). `velocity(k)`
// returns neighbour k's velocity (m/s) as a pair. One pass over the neighbours, each velocity
// difference loaded once for the four points; each sum accumulates in neighbour order. The one
// implementation for the explicit right-hand side, the mEVP subcycles and the stresses written out.
template <class Velocity>
void stressPointVelocityGradients(std::span<const std::int32_t> neighbours, double u_self,
                                  double v_self, const double* bx, const double* by,
                                  const Velocity& velocity, Eigen::Matrix2d grad[4]) {
  const std::size_t n = neighbours.size();
  double gxx[4] = {}, gxy[4] = {}, gyx[4] = {}, gyy[4] = {};  // 1/s
  for (std::size_t j = 0; j < n; ++j) {
    const auto [u, v] = velocity(neighbours[j]);
    const double du = u - u_self, dv = v - v_self;  // m/s
    for (int p = 0; p < 4; ++p) {
      gxx[p] += du * bx[p * n + j];
      gxy[p] += du * by[p * n + j];
      gyx[p] += dv * bx[p * n + j];
      gyy[p] += dv * by[p * n + j];
    }
  }
  for (int p = 0; p < 4; ++p) grad[p] << gxx[p], gxy[p], gyx[p], gyy[p];
}

// The inverse of a Bonet-Lok moment matrix M, or false when M is singular (fewer than three
// non-collinear neighbours): |det M| <= 1e-10 |M|^2, or not finite. One test for every corrected
// sum (dynamics, smoothing, observation operators).
bool invertMomentMatrix(const Eigen::Matrix2d& moment, Eigen::Matrix2d& inverse);

}  // namespace seaice
