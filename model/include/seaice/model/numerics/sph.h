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

// The inverse of a Bonet-Lok moment matrix M, or false when M is singular (fewer than three
// non-collinear neighbours): |det M| <= 1e-10 |M|^2, or not finite. One test for every corrected
// sum (dynamics, smoothing, observation operators).
bool invertMomentMatrix(const Eigen::Matrix2d& moment, Eigen::Matrix2d& inverse);

}  // namespace seaice
