// Property tests over every kernel (SPlisHSPlasH style): normalisation (paper eq. 3), gradient
// factor against finite differences, antisymmetry, zero gradient sum on a lattice, monotonicity,
// compact support, and rejection of bad input.
#include "seaice/model/numerics/kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>

namespace seaice {
namespace {

constexpr double kLength = 150.0e3;  // m, the paper's L

// Composite Simpson rule of 2 pi r W(r) over [0, R]; an even number of intervals puts the cubic
// spline's break point q = 1 on a node.
double planeIntegral(const Kernel& kernel, double outer_radius, int intervals) {
  const double h = outer_radius / intervals;  // m
  double sum = 0.0;
  for (int i = 0; i <= intervals; ++i) {
    const double r = i * h;
    const double weight = (i == 0 || i == intervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += weight * 2.0 * std::numbers::pi * r * kernel.value(r * r);
  }
  return sum * h / 3.0;
}

// sum_k a_k grad_p W(p - r_k) over a square lattice of spacing `spacing` wide enough to cover the
// support, in units of 1/L (dimensionless after multiplying by L).
Eigen::Vector2d latticeGradientSum(const Kernel& kernel, double spacing, double px, double py) {
  const int reach = static_cast<int>(std::ceil(kernel.supportRadius() / spacing)) + 2;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const double dx = px - i * spacing;
      const double dy = py - j * spacing;
      double w, g;
      kernel.evaluate(dx * dx + dy * dy, w, g);
      sum += spacing * spacing * g * Eigen::Vector2d(dx, dy);
    }
  }
  return sum;
}

TEST(KernelTest, UnitIntegralOverThePlane) {
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    const double integral = planeIntegral(kernel, kernel.supportRadius(), 20000);
    std::cout << "[kernel] " << name << ": integral of W over the plane = " << integral
              << " (|error| " << std::abs(integral - 1.0) << ")\n";
    EXPECT_NEAR(integral, 1.0, 1e-6) << name;
  }
}

TEST(KernelTest, GradientFactorMatchesFiniteDifferenceOfValue) {
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    const double step = 1e-5 * kLength;  // m
    double worst = 0.0;
    for (double q = 0.05; q < 1.96; q += 0.01) {
      if (std::abs(q - 1.0) < 0.02) continue;  // the cubic spline's break point
      const double r = q * kLength;
      double w, g;
      kernel.evaluate(r * r, w, g);
      const double rp = r + step, rm = r - step;
      const double derivative = (kernel.value(rp * rp) - kernel.value(rm * rm)) / (2.0 * step);
      const double g_fd = derivative / r;  // (1/r) dW/dr, 1/m^4
      const double relative = std::abs(g_fd - g) / std::abs(g);
      worst = std::max(worst, relative);
      EXPECT_LT(relative, 1e-6) << name << " at q = " << q;
    }
    std::cout << "[kernel] " << name
              << ": worst relative gradient-factor error vs finite difference " << worst << "\n";
  }
}

TEST(KernelTest, GradientIsAntisymmetric) {
  std::mt19937_64 random(20240611);
  std::uniform_real_distribution<double> coordinate(-2.0 * kLength, 2.0 * kLength);
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    for (int trial = 0; trial < 1000; ++trial) {
      const Eigen::Vector2d ri(coordinate(random), coordinate(random));
      const Eigen::Vector2d rk(coordinate(random), coordinate(random));
      double wik, gik, wki, gki;
      kernel.evaluate((ri - rk).squaredNorm(), wik, gik);
      kernel.evaluate((rk - ri).squaredNorm(), wki, gki);
      const Eigen::Vector2d grad_i = gik * (ri - rk);  // grad_i W_ik
      const Eigen::Vector2d grad_k = gki * (rk - ri);  // grad_k W_ki
      EXPECT_EQ(wik, wki) << name;
      EXPECT_EQ(grad_i.x(), -grad_k.x()) << name;
      EXPECT_EQ(grad_i.y(), -grad_k.y()) << name;
    }
  }
}

TEST(KernelTest, GradientSumVanishesOnRegularLattice) {
  // At a lattice point the sum cancels by symmetry (rounding only). Away from lattice points it
  // is a quadrature of grad integral W = 0: the Gaussian's error is spectrally small, the compact
  // kernels' error is set by their smoothness (stated tolerances, measured values printed).
  const double spacing = 100.0e3;  // m, the paper's initial cell spacing
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    const double at_node = latticeGradientSum(kernel, spacing, 0.0, 0.0).norm() * kLength;
    const double off_node =
        latticeGradientSum(kernel, spacing, 0.3 * spacing, 0.1 * spacing).norm() * kLength;
    const double stress_point =
        latticeGradientSum(kernel, spacing, 0.25 * spacing, 0.0).norm() * kLength;
    std::cout << "[kernel] " << name << ": L |sum a_k grad W| on a lattice (spacing/L = 2/3): node "
              << at_node << ", off-node (0.3, 0.1) " << off_node << ", stress point (0.25, 0) "
              << stress_point << "\n";
    EXPECT_LT(at_node, 1e-13) << name;
    // Gaussian: the leading Poisson-summation alias term, ~ (2 pi L / h) exp(-(pi L / h)^2) ~ 1e-8.
    const double off_node_tolerance = name == "gaussian" ? 2e-8 : 0.05;
    EXPECT_LT(off_node, off_node_tolerance) << name;
    EXPECT_LT(stress_point, off_node_tolerance) << name;
  }
}

TEST(KernelTest, NonNegativeNonIncreasingAndCompact) {
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    double previous = kernel.value(0.0);
    EXPECT_GT(previous, 0.0) << name;
    for (double q = 0.001; q < 6.0; q += 0.001) {
      const double r = q * kLength;
      const double w = kernel.value(r * r);
      EXPECT_GE(w, 0.0) << name << " at q = " << q;
      EXPECT_LE(w, previous) << name << " at q = " << q;
      previous = w;
    }
    if (kernel.type() != KernelType::kGaussian) {
      EXPECT_EQ(kernel.supportRadius(), 2.0 * kLength) << name;
      for (double q : {2.0, 2.0 + 1e-12, 2.5, 10.0}) {
        const double r = q * kLength;
        double w, g;
        kernel.evaluate(r * r, w, g);
        EXPECT_EQ(w, 0.0) << name << " at q = " << q;
        EXPECT_EQ(g, 0.0) << name << " at q = " << q;
      }
    } else {
      const double r = kernel.supportRadius();
      EXPECT_LT(kernel.value(r * r), 1e-12 * kernel.value(0.0));
    }
  }
}

TEST(KernelTest, RejectsUnknownNamesAndNonPositiveLengths) {
  EXPECT_THROW(Kernel::fromName("quintic", kLength), std::invalid_argument);
  EXPECT_THROW(Kernel::fromName("Gaussian", kLength), std::invalid_argument);
  EXPECT_THROW(Kernel::fromName("", kLength), std::invalid_argument);
  for (const std::string& name : Kernel::names()) {
    EXPECT_EQ(Kernel::fromName(name, kLength).name(), name);
    for (double length :
         {0.0, -1.0, -kLength, std::nan(""), std::numeric_limits<double>::infinity()}) {
      EXPECT_THROW(Kernel::fromName(name, length), std::invalid_argument) << name << " " << length;
    }
  }
}

}  // namespace
}  // namespace seaice
