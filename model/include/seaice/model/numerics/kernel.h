#pragma once
// SPH smoothing kernels in two dimensions (paper eqs. 1-4).
//
// A kernel W(r, L) is radially symmetric with unit integral over the plane (paper eq. 3). The model
// evaluates it in the inner loop of every right-hand-side evaluation, so Kernel is a small value
// type whose evaluation inlines; the method is chosen by name (scene key `numerics.kernel`).
//
// All kernels take the squared distance r^2 (m^2) to avoid a square root where the form allows it,
// and return both W (1/m^2) and the gradient factor g = (1/r) dW/dr (1/m^4), so that
//   grad_i W(|r_i - r_k|) = g * (r_i - r_k).
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace seaice {

enum class KernelType {
  kGaussian,     // Monaghan (1992): W = exp(-q^2) / (pi L^2), q = r / L; unbounded support.
  kWendlandC2,   // Wendland (1995) C2 in 2-D: W = 7/(4 pi L^2) (1 - q/2)^4 (2q + 1), q < 2.
  kCubicSpline,  // Monaghan and Lattanzio (1985) M4 spline in 2-D: sigma = 10 / (7 pi L^2), q < 2.
};

class Kernel {
 public:
  Kernel(KernelType type, double smoothing_length /* m */);

  // Builds a kernel from its scene name ("gaussian", "wendland-c2", "cubic-spline"); throws
  // std::invalid_argument naming the accepted names otherwise.
  static Kernel fromName(const std::string& name, double smoothing_length /* m */);
  static std::vector<std::string> names();

  KernelType type() const { return type_; }
  std::string name() const;
  double smoothingLength() const { return length_; }  // m
  // Radius beyond which W is zero (compact kernels) or below 1e-12 of W(0) (Gaussian).
  double supportRadius() const;  // m

  double value(double r2 /* m^2 */) const {  // 1/m^2
    double w, g;
    evaluate(r2, w, g);
    return w;
  }

  // W and (1/r) dW/dr at squared distance r2.
  void evaluate(double r2 /* m^2 */, double& w /* 1/m^2 */, double& g /* 1/m^4 */) const {
    switch (type_) {
      case KernelType::kGaussian: {
        w = norm_ * std::exp(-r2 * inv_l2_);
        g = -2.0 * inv_l2_ * w;
        return;
      }
      case KernelType::kWendlandC2: {
        const double q = std::sqrt(r2) * inv_l_;
        if (q >= 2.0) {
          w = 0.0;
          g = 0.0;
          return;
        }
        const double t = 1.0 - 0.5 * q;
        const double t3 = t * t * t;
        w = norm_ * t3 * t * (2.0 * q + 1.0);
        // dW/dq = norm * (-5 q) t^3; (1/r) dW/dr = dW/dq / (q L^2).
        g = -5.0 * norm_ * t3 * inv_l2_;
        return;
      }
      case KernelType::kCubicSpline: {
        const double r = std::sqrt(r2);
        const double q = r * inv_l_;
        if (q >= 2.0) {
          w = 0.0;
          g = 0.0;
          return;
        }
        if (q < 1.0) {
          w = norm_ * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
          g = norm_ * (-3.0 + 2.25 * q) * inv_l2_;  // (1/r) d/dr of the polynomial
        } else {
          const double t = 2.0 - q;
          w = norm_ * 0.25 * t * t * t;
          g = (q > 0.0) ? -norm_ * 0.75 * t * t * inv_l_ / r : 0.0;
        }
        return;
      }
    }
    w = 0.0;
    g = 0.0;
  }

 private:
  KernelType type_;
  double length_;  // m
  double inv_l_;   // 1/m
  double inv_l2_;  // 1/m^2
  double norm_;    // 1/m^2, the 2-D normalisation constant
};

}  // namespace seaice
