#include "seaice/model/numerics/kernel.h"

#include <stdexcept>

namespace seaice {

Kernel::Kernel(KernelType type, double smoothing_length) : type_(type), length_(smoothing_length) {
  if (!(smoothing_length > 0.0) || !std::isfinite(smoothing_length)) {
    throw std::invalid_argument("kernel smoothing length must be positive and finite, got " +
                                std::to_string(smoothing_length) + " m");
  }
  inv_l_ = 1.0 / length_;
  inv_l2_ = inv_l_ * inv_l_;
  const double pi = std::numbers::pi;
  switch (type_) {
    case KernelType::kGaussian:
      norm_ = inv_l2_ / pi;
      break;
    case KernelType::kWendlandC2:
      norm_ = 7.0 * inv_l2_ / (4.0 * pi);
      break;
    case KernelType::kCubicSpline:
      norm_ = 10.0 * inv_l2_ / (7.0 * pi);
      break;
  }
}

Kernel Kernel::fromName(const std::string& name, double smoothing_length) {
  if (name == "gaussian") return Kernel(KernelType::kGaussian, smoothing_length);
  if (name == "wendland-c2") return Kernel(KernelType::kWendlandC2, smoothing_length);
  if (name == "cubic-spline") return Kernel(KernelType::kCubicSpline, smoothing_length);
  throw std::invalid_argument("unknown kernel \"" + name +
                              "\" (expected one of: gaussian, wendland-c2, cubic-spline)");
}

std::vector<std::string> Kernel::names() { return {"gaussian", "wendland-c2", "cubic-spline"}; }

std::string Kernel::name() const {
  switch (type_) {
    case KernelType::kGaussian:
      return "gaussian";
    case KernelType::kWendlandC2:
      return "wendland-c2";
    case KernelType::kCubicSpline:
      return "cubic-spline";
  }
  return "unknown";
}

double Kernel::supportRadius() const {
  // exp(-q^2) < 1e-12 for q > sqrt(12 ln 10) = 5.26.
  if (type_ == KernelType::kGaussian) return 5.26 * length_;
  return 2.0 * length_;
}

}  // namespace seaice
