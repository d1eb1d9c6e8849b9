#include "seaice/model/numerics/sph.h"

#include <Eigen/LU>
#include <cmath>

namespace seaice {
namespace {

// B = sum_k a_k (u_k - u_ref) (x) grad_p W(p - r_k) and M = sum_k a_k (r_k - p) (x) grad_p W, with
// grad_p W(|p - r_k|) = g (p - r_k) (kernel.h). B alone is the difference form of paper eq. 5
// (Gutfraind and Savage 1997a); B M^-1 is the corrected form of Bonet and Lok (1999).
struct GradientSums {
  Eigen::Matrix2d velocity_sum = Eigen::Matrix2d::Zero();  // 1/s
  Eigen::Matrix2d moment_sum = Eigen::Matrix2d::Zero();    // dimensionless
};

GradientSums gradientSums(const Kernel& kernel, double px, double py, double u_ref, double v_ref,
                          std::span<const std::int32_t> neighbours, const ParticleView& particles,
                          std::span<const double> u, std::span<const double> v, bool with_moments) {
  GradientSums sums;
  for (const std::int32_t k : neighbours) {
    const double dx = px - particles.x[k];  // m, p - r_k
    const double dy = py - particles.y[k];  // m
    double w, g;
    kernel.evaluate(dx * dx + dy * dy, w, g);
    const double weight = particles.area[k] * g;             // 1/m^2
    const Eigen::Vector2d grad_w(weight * dx, weight * dy);  // a_k grad_p W, 1/m
    const Eigen::Vector2d du(u[k] - u_ref, v[k] - v_ref);    // m/s
    sums.velocity_sum += du * grad_w.transpose();
    if (with_moments) sums.moment_sum += Eigen::Vector2d(-dx, -dy) * grad_w.transpose();
  }
  return sums;
}

}  // namespace

double sphInterpolate(const Kernel& kernel, double px, double py,
                      std::span<const std::int32_t> neighbours, const ParticleView& particles,
                      std::span<const double> field, double fallback) {
  double weighted_sum = 0.0;  // [field]
  double weight_sum = 0.0;    // dimensionless, sum a_k W
  for (const std::int32_t k : neighbours) {
    const double dx = px - particles.x[k];  // m
    const double dy = py - particles.y[k];  // m
    const double weight = particles.area[k] * kernel.value(dx * dx + dy * dy);
    weighted_sum += weight * field[k];
    weight_sum += weight;
  }
  if (!(weight_sum > 0.0)) return fallback;
  return weighted_sum / weight_sum;
}

Eigen::Matrix2d sphVelocityGradient(const Kernel& kernel, double px, double py, double u_ref,
                                    double v_ref, std::span<const std::int32_t> neighbours,
                                    const ParticleView& particles, std::span<const double> u,
                                    std::span<const double> v) {
  return gradientSums(kernel, px, py, u_ref, v_ref, neighbours, particles, u, v, false)
      .velocity_sum;
}

Eigen::Matrix2d sphVelocityGradientCorrected(const Kernel& kernel, double px, double py,
                                             double u_ref, double v_ref,
                                             std::span<const std::int32_t> neighbours,
                                             const ParticleView& particles,
                                             std::span<const double> u, std::span<const double> v) {
  const GradientSums sums =
      gradientSums(kernel, px, py, u_ref, v_ref, neighbours, particles, u, v, true);
  Eigen::Matrix2d inverse;
  if (!invertMomentMatrix(sums.moment_sum, inverse)) return sums.velocity_sum;
  // For u = u_ref + G (r - p): B = G M, hence B M^-1 = G exactly.
  return sums.velocity_sum * inverse;
}

bool invertMomentMatrix(const Eigen::Matrix2d& moment, Eigen::Matrix2d& inverse) {
  // M is symmetric positive semi-definite for kernels with dW/dr <= 0; it is singular when the
  // neighbours are fewer than three or collinear. Compare det M with its scale, |M|^2.
  const double det = moment.determinant();
  const double scale = moment.squaredNorm();
  if (!(scale > 0.0) || !(std::abs(det) > 1e-10 * scale) || !std::isfinite(det)) return false;
  inverse = moment.inverse();
  return true;
}

}  // namespace seaice
