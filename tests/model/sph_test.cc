// SPH interpolation and velocity gradients (paper eqs. 2, 5) on regular and jittered lattices with
// the paper's numerical parameters: spacing 100 km, Gaussian L = 150 km, 20 nearest neighbours.
// The achieved errors are printed ("[sph] ...") for docs/numerics-sph.md.
#include "seaice/model/numerics/sph.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/numerics/voronoi.h"

namespace seaice {
namespace {

constexpr double kSpacing = 100.0e3;  // m
constexpr double kLength = 150.0e3;   // m
// The paper's 20 neighbours, not counting the particle itself: a list built on the particles'
// own positions starts with the particle (distance 0, no contribution to eq. 5), so ask for 21.
// With k = 20 the lattice stencil loses one of the eight points at sqrt(5) spacings (tie broken by
// index) and becomes lopsided; RegularLatticeGaussianLinearField reports that case too.
constexpr int kNeighbours = 20;
constexpr int kListLength = kNeighbours + 1;
constexpr int kSide = 31;   // lattice points per side
constexpr int kMargin = 8;  // interior = at least 8 spacings from the lattice edge

struct Particles {
  std::vector<double> x, y, area;  // m, m, m^2
  std::vector<bool> interior;
  ParticleView view() const { return {x, y, area}; }
};

// A kSide x kSide lattice, optionally jittered uniformly by +-jitter * spacing (fixed seed), with
// Voronoi areas in the square half a spacing beyond the lattice.
Particles lattice(double jitter) {
  Particles p;
  std::mt19937_64 random(20240611);
  std::uniform_real_distribution<double> offset(-jitter, jitter);
  for (int i = 0; i < kSide; ++i) {
    for (int j = 0; j < kSide; ++j) {
      const double dx = jitter > 0.0 ? offset(random) : 0.0;
      const double dy = jitter > 0.0 ? offset(random) : 0.0;
      p.x.push_back((i + dx) * kSpacing);
      p.y.push_back((j + dy) * kSpacing);
      p.interior.push_back(i >= kMargin && i < kSide - kMargin && j >= kMargin &&
                           j < kSide - kMargin);
    }
  }
  std::vector<Point2> generators;
  for (std::size_t k = 0; k < p.x.size(); ++k) generators.emplace_back(p.x[k], p.y[k]);
  p.area = voronoiCellAreas(
      generators, Polygon::rectangle(-0.5 * kSpacing, -0.5 * kSpacing, (kSide - 0.5) * kSpacing,
                                     (kSide - 0.5) * kSpacing));
  return p;
}

// A velocity field with its exact gradient.
struct VelocityField {
  std::function<Eigen::Vector2d(double, double)> velocity;  // m/s
  std::function<Eigen::Matrix2d(double, double)> gradient;  // 1/s
};

VelocityField linearField() {
  Eigen::Matrix2d g;
  g << 2.0e-7, -1.0e-7, 1.5e-7, -0.5e-7;  // 1/s, typical pack-ice strain rates
  const Eigen::Vector2d u0(0.10, -0.05);  // m/s
  return {[=](double x, double y) -> Eigen::Vector2d { return u0 + g * Eigen::Vector2d(x, y); },
          [=](double, double) -> Eigen::Matrix2d { return g; }};
}

// A smooth non-linear field, wavelength 3000 km (basin-scale gyre), amplitude 0.1 m/s.
VelocityField waveField() {
  const double k = 2.0 * std::numbers::pi / 3.0e6;  // 1/m
  const double a = 0.1;                             // m/s
  return {[=](double x, double y) -> Eigen::Vector2d {
            return {a * std::sin(k * x) * std::cos(k * y),
                    -a * std::cos(k * x) * std::sin(0.7 * k * y)};
          },
          [=](double x, double y) -> Eigen::Matrix2d {
            Eigen::Matrix2d g;
            g << a * k * std::cos(k * x) * std::cos(k * y),
                -a * k * std::sin(k * x) * std::sin(k * y),
                a * k * std::sin(k * x) * std::sin(0.7 * k * y),
                -0.7 * a * k * std::cos(k * x) * std::cos(0.7 * k * y);
            return g;
          }};
}

// Error statistics of a gradient estimate over a set of evaluation points: the largest pointwise
// relative Frobenius error and the RMS error relative to the RMS exact gradient.
struct ErrorStats {
  double max_relative = 0.0;
  double sum_error2 = 0.0, sum_exact2 = 0.0;
  void add(const Eigen::Matrix2d& estimate, const Eigen::Matrix2d& exact) {
    const double error = (estimate - exact).norm();
    max_relative = std::max(max_relative, error / exact.norm());
    sum_error2 += error * error;
    sum_exact2 += exact.squaredNorm();
  }
  double rmsRelative() const { return std::sqrt(sum_error2 / sum_exact2); }
};

enum class Form { kDifference, kCorrected };
enum class Reference { kParticle, kExact, kInterpolated };

struct LatticeCase {
  Particles particles;
  std::vector<double> u, v;  // m/s
  NeighbourLists lists;
};

LatticeCase makeCase(double jitter, const VelocityField& field, int list_length = kListLength) {
  LatticeCase s{lattice(jitter), {}, {}, {}};
  for (std::size_t k = 0; k < s.particles.x.size(); ++k) {
    const Eigen::Vector2d vel = field.velocity(s.particles.x[k], s.particles.y[k]);
    s.u.push_back(vel.x());
    s.v.push_back(vel.y());
  }
  const NeighbourSearch search(s.particles.x, s.particles.y);
  s.lists = search.nearestLists(s.particles.x, s.particles.y, list_length);
  return s;
}

// Gradient errors at every interior particle (offset 0) or at its four stress points (offset
// spacing/4 along +-x, +-y), always with the particle's own neighbour list, as in the model.
ErrorStats gradientErrors(const LatticeCase& s, const VelocityField& field, const Kernel& kernel,
                          Form form, Reference reference, bool stress_points) {
  ErrorStats stats;
  const ParticleView view = s.particles.view();
  const std::vector<Eigen::Vector2d> offsets =
      stress_points ? std::vector<Eigen::Vector2d>{{0.25 * kSpacing, 0},
                                                   {-0.25 * kSpacing, 0},
                                                   {0, 0.25 * kSpacing},
                                                   {0, -0.25 * kSpacing}}
                    : std::vector<Eigen::Vector2d>{{0, 0}};
  for (std::size_t i = 0; i < s.particles.x.size(); ++i) {
    if (!s.particles.interior[i]) continue;
    const auto neighbours = s.lists.of(i);
    for (const Eigen::Vector2d& offset : offsets) {
      const double px = s.particles.x[i] + offset.x(), py = s.particles.y[i] + offset.y();
      double u_ref = s.u[i], v_ref = s.v[i];
      if (reference == Reference::kExact) {
        const Eigen::Vector2d exact = field.velocity(px, py);
        u_ref = exact.x();
        v_ref = exact.y();
      } else if (reference == Reference::kInterpolated) {
        u_ref = sphInterpolate(kernel, px, py, neighbours, view, s.u, 0.0);
        v_ref = sphInterpolate(kernel, px, py, neighbours, view, s.v, 0.0);
      }
      const Eigen::Matrix2d estimate =
          form == Form::kDifference
              ? sphVelocityGradient(kernel, px, py, u_ref, v_ref, neighbours, view, s.u, s.v)
              : sphVelocityGradientCorrected(kernel, px, py, u_ref, v_ref, neighbours, view, s.u,
                                             s.v);
      stats.add(estimate, field.gradient(px, py));
    }
  }
  return stats;
}

void report(const std::string& what, const ErrorStats& stats) {
  std::cout << "[sph] " << what << ": max relative error " << stats.max_relative
            << ", RMS relative " << stats.rmsRelative() << "\n";
}

const Kernel gaussian(KernelType::kGaussian, kLength);

TEST(SphGradientTest, RegularLatticeGaussianLinearField) {
  const VelocityField field = linearField();
  const LatticeCase s = makeCase(0.0, field);
  const ErrorStats difference =
      gradientErrors(s, field, gaussian, Form::kDifference, Reference::kParticle, false);
  report("regular lattice, linear field, difference form (eq. 5), 20 neighbours", difference);
  // On the lattice the 20 nearest offsets are (+-1,0),(0,+-1) | (+-1,+-1) | (+-2,0),(0,+-2) |
  // (+-2,+-1),(+-1,+-2) spacings, and eq. 5 gives exactly c G with
  // c = sum_k a (-g_k) dx_k^2, -g = 2 exp(-d^2/L^2) / (pi L^4): a truncation of the moment
  // integral of W (which is 1) at about 1.5 L. This checks eq. 5 independently of kernel.h.
  double c = 0.0;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      if ((i == 0 && j == 0) || (std::abs(i) == 2 && std::abs(j) == 2)) continue;
      const double dx = i * kSpacing, d2 = (i * i + j * j) * kSpacing * kSpacing;
      c += kSpacing * kSpacing * 2.0 * std::exp(-d2 / (kLength * kLength)) /
           (std::numbers::pi * std::pow(kLength, 4)) * dx * dx;
    }
  }
  std::cout << "[sph] regular lattice, 20 neighbours: eq. 5 returns c G with c = " << c << "\n";
  const ErrorStats scaled = [&] {
    ErrorStats st;
    const ParticleView view = s.particles.view();
    for (std::size_t i = 0; i < s.particles.x.size(); ++i) {
      if (!s.particles.interior[i]) continue;
      st.add(sphVelocityGradient(gaussian, s.particles.x[i], s.particles.y[i], s.u[i], s.v[i],
                                 s.lists.of(i), view, s.u, s.v),
             c * field.gradient(0, 0));
    }
    return st;
  }();
  EXPECT_LT(scaled.max_relative, 1e-8);
  EXPECT_NEAR(difference.max_relative, 1.0 - c, 1e-8);

  const LatticeCase self_included = makeCase(0.0, field, kNeighbours);
  report("regular lattice, linear field, difference form, k = 20 including the particle itself",
         gradientErrors(self_included, field, gaussian, Form::kDifference, Reference::kParticle,
                        false));
  report("regular lattice, linear field, corrected form, k = 20 including the particle itself",
         gradientErrors(self_included, field, gaussian, Form::kCorrected, Reference::kParticle,
                        false));

  // With every lattice point inside the Gaussian's support the sum is a converged quadrature of
  // the moment integral and eq. 5 is within 1 %.
  const NeighbourSearch search(s.particles.x, s.particles.y);
  ErrorStats full;
  const ParticleView view = s.particles.view();
  for (std::size_t i = 0; i < s.particles.x.size(); ++i) {
    if (!s.particles.interior[i]) continue;
    const double px = s.particles.x[i], py = s.particles.y[i];
    // Interior points are 8 spacings = 5.3 L from the edge, beyond the support radius 5.26 L.
    const auto neighbours = search.withinRadius(px, py, gaussian.supportRadius());
    full.add(sphVelocityGradient(gaussian, px, py, s.u[i], s.v[i], neighbours, view, s.u, s.v),
             field.gradient(px, py));
  }
  report("regular lattice, linear field, difference form, all neighbours within 5.26 L", full);
  EXPECT_LT(full.max_relative, 0.01);

  const ErrorStats corrected =
      gradientErrors(s, field, gaussian, Form::kCorrected, Reference::kParticle, false);
  report("regular lattice, linear field, corrected form, 20 neighbours", corrected);
  EXPECT_LT(corrected.max_relative, 1e-10);
}

TEST(SphGradientTest, JitteredLatticeCorrectedFormIsExactForLinearFields) {
  const VelocityField field = linearField();
  const LatticeCase s = makeCase(0.25, field);
  for (const std::string& name : Kernel::names()) {
    const Kernel kernel = Kernel::fromName(name, kLength);
    const ErrorStats difference =
        gradientErrors(s, field, kernel, Form::kDifference, Reference::kParticle, false);
    const ErrorStats corrected =
        gradientErrors(s, field, kernel, Form::kCorrected, Reference::kParticle, false);
    report("jittered lattice, linear field, " + name + ", difference form", difference);
    report("jittered lattice, linear field, " + name + ", corrected form", corrected);
    EXPECT_LT(corrected.max_relative, 1e-10) << name;
  }
}

TEST(SphGradientTest, JitteredLatticeSmoothField) {
  const VelocityField field = waveField();
  const LatticeCase s = makeCase(0.25, field);
  const ErrorStats difference =
      gradientErrors(s, field, gaussian, Form::kDifference, Reference::kParticle, false);
  const ErrorStats corrected =
      gradientErrors(s, field, gaussian, Form::kCorrected, Reference::kParticle, false);
  report("jittered lattice, 3000 km wave field, gaussian, difference form", difference);
  report("jittered lattice, 3000 km wave field, gaussian, corrected form", corrected);
  EXPECT_LT(corrected.rmsRelative(), 0.05);
}

TEST(SphGradientTest, StressPoints) {
  // The model evaluates strain rates a quarter spacing off each cell, with the cell's own
  // neighbour list. The reference velocity there is either the cell's (u_i), the SPH-interpolated
  // velocity, or (for the exactness check only) the exact one.
  const VelocityField field = linearField();
  for (double jitter : {0.0, 0.25}) {
    const LatticeCase s = makeCase(jitter, field);
    const std::string lattice_name = jitter > 0.0 ? "jittered" : "regular";
    for (Form form : {Form::kDifference, Form::kCorrected}) {
      for (Reference reference :
           {Reference::kParticle, Reference::kInterpolated, Reference::kExact}) {
        const ErrorStats stats = gradientErrors(s, field, gaussian, form, reference, true);
        const std::string ref_name = reference == Reference::kParticle       ? "u_ref = u_i"
                                     : reference == Reference::kInterpolated ? "u_ref = SPH u(p)"
                                                                             : "u_ref = exact u(p)";
        report(lattice_name + " lattice, stress points, linear field, " +
                   (form == Form::kDifference ? "difference form, " : "corrected form, ") +
                   ref_name,
               stats);
        if (form == Form::kCorrected && reference == Reference::kExact) {
          EXPECT_LT(stats.max_relative, 1e-10);
        }
        // The remaining error is (u(p) - u_ref) (x) S M^-1 with S = sum a_k grad W != 0 off the
        // particles: small when u_ref is the interpolated velocity (measured 1.4e-3 regular,
        // 1.1e-2 jittered).
        if (form == Form::kCorrected && reference == Reference::kInterpolated) {
          EXPECT_LT(stats.max_relative, 0.02);
        }
      }
    }
  }
}

TEST(SphInterpolateTest, ConstantsExactLinearFieldsToFirstOrder) {
  for (double jitter : {0.0, 0.25}) {
    const LatticeCase s = makeCase(jitter, linearField());
    const ParticleView view = s.particles.view();
    const std::vector<double> constant(s.particles.x.size(), 3.7);  // any unit
    // f = 1 + b.r, |b| = 1e-6 /m (so that f changes by 0.1 over a spacing).
    const Eigen::Vector2d b(0.6e-6, -0.8e-6);
    std::vector<double> linear;
    for (std::size_t k = 0; k < s.particles.x.size(); ++k) {
      linear.push_back(1.0 + b.dot(Eigen::Vector2d(s.particles.x[k], s.particles.y[k])));
    }
    double worst_constant = 0.0, worst_at_particles = 0.0, worst_at_stress_points = 0.0;
    for (std::size_t i = 0; i < s.particles.x.size(); ++i) {
      if (!s.particles.interior[i]) continue;
      const auto neighbours = s.lists.of(i);
      for (const Eigen::Vector2d& offset :
           {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.25 * kSpacing, 0),
            Eigen::Vector2d(-0.25 * kSpacing, 0), Eigen::Vector2d(0, 0.25 * kSpacing),
            Eigen::Vector2d(0, -0.25 * kSpacing)}) {
        const double px = s.particles.x[i] + offset.x(), py = s.particles.y[i] + offset.y();
        const double c = sphInterpolate(gaussian, px, py, neighbours, view, constant, -1.0);
        worst_constant = std::max(worst_constant, std::abs(c - 3.7) / 3.7);
        // Error in units of the field's change over one spacing, |b| h.
        const double f = sphInterpolate(gaussian, px, py, neighbours, view, linear, -1.0);
        const double error =
            std::abs(f - (1.0 + b.dot(Eigen::Vector2d(px, py)))) / (b.norm() * kSpacing);
        double& worst = offset.isZero() ? worst_at_particles : worst_at_stress_points;
        worst = std::max(worst, error);
      }
    }
    const std::string name = jitter > 0.0 ? "jittered" : "regular";
    std::cout << "[sph] " << name << " lattice interpolation: constant max relative error "
              << worst_constant << "; linear field max error / (|grad f| spacing): at particles "
              << worst_at_particles << ", at stress points " << worst_at_stress_points << "\n";
    EXPECT_LT(worst_constant, 1e-14);
    if (jitter == 0.0) {
      EXPECT_LT(worst_at_particles, 1e-12);  // symmetric neighbourhood: exact
    }
    EXPECT_LT(worst_at_particles, 0.1) << name;
    EXPECT_LT(worst_at_stress_points, 0.1) << name;
  }
}

TEST(SphInterpolateTest, FallbackAndCorrectedFallbackOnDegenerateNeighbourhoods) {
  const std::vector<double> x = {0.0, 1.0e5}, y = {0.0, 0.0}, area = {1.0e10, 1.0e10};
  const ParticleView view{x, y, area};
  const std::vector<double> f = {1.0, 2.0};
  const Kernel wendland(KernelType::kWendlandC2, kLength);
  const std::vector<std::int32_t> both = {0, 1};
  // Far beyond the compact support: no weight, so the fallback comes back.
  EXPECT_EQ(sphInterpolate(wendland, 1.0e7, 0.0, both, view, f, -5.0), -5.0);
  EXPECT_EQ(sphInterpolate(wendland, 0.0, 0.0, {}, view, f, -5.0), -5.0);
  // The evaluation point on the line through both neighbours, or a single neighbour: M has rank
  // one and the corrected form falls back to eq. 5.
  const std::vector<double> u = {0.0, 0.1}, v = {0.0, 0.0};
  const Eigen::Matrix2d plain =
      sphVelocityGradient(gaussian, 3.0e4, 0.0, 0.05, 0.0, both, view, u, v);
  const Eigen::Matrix2d corrected =
      sphVelocityGradientCorrected(gaussian, 3.0e4, 0.0, 0.05, 0.0, both, view, u, v);
  EXPECT_TRUE(corrected.allFinite());
  EXPECT_EQ(plain, corrected);
  EXPECT_GT(plain(0, 0), 0.0);  // u grows with x
  const std::vector<std::int32_t> one = {1};
  EXPECT_EQ(sphVelocityGradientCorrected(gaussian, 5.0e4, 1.0e4, 0.05, 0.0, one, view, u, v),
            sphVelocityGradient(gaussian, 5.0e4, 1.0e4, 0.05, 0.0, one, view, u, v));
  // Off the line the two neighbours span the plane and the correction applies: du/dx exact.
  const Eigen::Matrix2d spanning =
      sphVelocityGradientCorrected(gaussian, 5.0e4, 1.0e4, 0.05, 0.0, both, view, u, v);
  EXPECT_NEAR(spanning(0, 0), 0.1 / 1.0e5, 1e-12 * 0.1 / 1.0e5);
}

}  // namespace
}  // namespace seaice
