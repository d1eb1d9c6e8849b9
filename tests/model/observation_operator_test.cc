// The in-memory observation operator (observation_operator.h) against fields whose answer is
// exact: uniform translation (interval means, varying from one interval to the next), uniform
// acceleration (instantaneous snapshots, Heun's rule is exact for velocity linear in time), a
// linear field at the centre of a point-symmetric lattice; coverage and bad input.
#include "seaice/model/engine/observation_operator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace seaice {
namespace {

constexpr double kSpacing = 50e3;  // m
constexpr int kHalf = 12;          // lattice of (2 kHalf + 1)^2 cells centred on the origin

// A lattice of cells translated by (dx, dy), each with velocity f(x, y) at its lattice position.
template <class F>
CellSnapshot lattice(double time, double dx, double dy, F&& velocity) {
  CellSnapshot s;
  s.time = time;
  std::int64_t id = 0;
  for (int j = -kHalf; j <= kHalf; ++j)
    for (int i = -kHalf; i <= kHalf; ++i) {
      const double x = i * kSpacing, y = j * kSpacing;
      const auto [u, v] = velocity(x, y);
      s.id.push_back(id++);
      s.x.push_back(x + dx);
      s.y.push_back(y + dy);
      s.u.push_back(u);
      s.v.push_back(v);
      s.area.push_back(kSpacing * kSpacing);
    }
  return s;
}

std::pair<double, double> uniform(double u, double v) { return {u, v}; }

TEST(ObservationOperator, UniformTranslationWithIntervalMeansIsExact) {
  // 0-12 h at (0.1, -0.05) m/s, 12-24 h at (0.2, 0.03) m/s: cells.nc's u_mean at 12 h and 24 h.
  SphObservationOperator op({}, SnapshotVelocity::kIntervalMean);
  const double h = 3600.0;
  op.add(lattice(0.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); }));
  op.add(lattice(12 * h, 0.1 * 12 * h, -0.05 * 12 * h,
                 [](double, double) { return uniform(0.1, -0.05); }));
  op.add(lattice(24 * h, 0.3 * 12 * h, -0.02 * 12 * h,
                 [](double, double) { return uniform(0.2, 0.03); }));
  const double x0 = 12e3, y0 = -31e3;
  const PointPosition day = op.advect(x0, y0, 0.0, 24 * h);
  ASSERT_TRUE(day.valid);
  EXPECT_NEAR(day.x, x0 + 0.1 * 12 * h + 0.2 * 12 * h, 1e-6);
  EXPECT_NEAR(day.y, y0 - 0.05 * 12 * h + 0.03 * 12 * h, 1e-6);
  // From 06 to 18 UTC: half of each interval.
  const PointPosition part = op.advect(x0, y0, 6 * h, 18 * h);
  ASSERT_TRUE(part.valid);
  EXPECT_NEAR(part.x, x0 + 0.1 * 6 * h + 0.2 * 6 * h, 1e-6);
  EXPECT_NEAR(part.y, y0 - 0.05 * 6 * h + 0.03 * 6 * h, 1e-6);
  // The velocity at a time is the mean of the interval that holds it.
  const PointVelocity at = op.velocityAt(7 * h, x0, y0);
  ASSERT_TRUE(at.valid);
  EXPECT_NEAR(at.u, 0.1, 1e-14);
  EXPECT_NEAR(at.v, -0.05, 1e-14);
  const PointVelocity at12 = op.velocityAt(12 * h, x0, y0);
  EXPECT_NEAR(at12.u, 0.1, 1e-14);  // 12 h closes the first interval
  EXPECT_NEAR(op.velocityAt(std::size_t{2}, x0, y0).u, 0.2, 1e-14);
  // Zero-length advection returns the start.
  const PointPosition none = op.advect(x0, y0, 5 * h, 5 * h);
  EXPECT_TRUE(none.valid);
  EXPECT_EQ(none.x, x0);
}

TEST(ObservationOperator, UniformAccelerationWithInstantaneousSnapshotsIsExact) {
  // u(t) = a t: snapshots every 6 h, position x0 + a t^2 / 2.
  const double a = 2e-6, b = -1e-6, h = 3600.0;  // m/s^2
  SphObservationOperator op({}, SnapshotVelocity::kInstantaneous);
  for (int k = 0; k <= 4; ++k) {
    const double t = 6 * h * k;
    op.add(lattice(t, 0.5 * a * t * t, 0.5 * b * t * t,
                   [&](double, double) { return uniform(a * t, b * t); }));
  }
  const double x0 = -40e3, y0 = 20e3;
  const PointPosition p = op.advect(x0, y0, 3 * h, 21 * h);
  ASSERT_TRUE(p.valid);
  const double t0 = 3 * h, t1 = 21 * h;
  EXPECT_NEAR(p.x, x0 + 0.5 * a * (t1 * t1 - t0 * t0), 1e-6);
  EXPECT_NEAR(p.y, y0 + 0.5 * b * (t1 * t1 - t0 * t0), 1e-6);
  const PointVelocity v = op.velocityAt(9 * h, x0, y0);  // between snapshots: linear in time
  ASSERT_TRUE(v.valid);
  EXPECT_NEAR(v.u, a * 9 * h, 1e-14);
  EXPECT_NEAR(v.v, b * 9 * h, 1e-14);
}

TEST(ObservationOperator, LinearFieldAtTheCentreOfASymmetricLatticeIsExact) {
  // u = c + A x: the Shepard sum's first moment vanishes at the lattice centre, so the linear
  // part cancels exactly there (and at any node whose neighbourhood within the kernel's support
  // is point-symmetric).
  auto linear = [](double x, double y) { return uniform(0.05 + 1e-7 * x - 2e-7 * y, 3e-7 * x); };
  SphObservationOperator op({}, SnapshotVelocity::kInstantaneous);
  op.add(lattice(0.0, 0.0, 0.0, linear));
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {kSpacing, 0.0}}) {
    const PointVelocity v = op.velocityAt(std::size_t{0}, x, y);
    ASSERT_TRUE(v.valid);
    const auto [u_exact, v_exact] = linear(x, y);
    EXPECT_NEAR(v.u, u_exact, 1e-12) << x;
    EXPECT_NEAR(v.v, v_exact, 1e-12) << x;
  }
  // Any per-cell field with the same weights: x itself at the centre.
  const CellSnapshot& s = op.snapshot(0);
  EXPECT_NEAR(op.interpolate(0, 0.0, 0.0, s.x), 0.0, 1e-6);
}

TEST(ObservationOperator, PointsFarFromEveryCellAreNotCovered) {
  ObservationOperatorSettings settings;
  settings.coverage_radius = 60e3;
  SphObservationOperator op(settings, SnapshotVelocity::kIntervalMean);
  op.add(lattice(0.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); }));
  op.add(lattice(86400.0, 8640.0, 0.0, [](double, double) { return uniform(0.1, 0.0); }));
  const double edge = kHalf * kSpacing;
  EXPECT_TRUE(op.velocityAt(std::size_t{1}, edge + 8640.0 + 50e3, 0.0).valid);
  EXPECT_FALSE(op.velocityAt(std::size_t{1}, edge + 8640.0 + 70e3, 0.0).valid);
  EXPECT_TRUE(std::isnan(op.interpolate(1, edge + 200e3, 0.0, op.snapshot(1).u)));
  // Advected out of the pack: not valid.
  EXPECT_FALSE(op.advect(edge + 8640.0 + 70e3, 0.0, 0.0, 86400.0).valid);
}

TEST(ObservationOperator, RefusesBadInput) {
  SphObservationOperator op({}, SnapshotVelocity::kInstantaneous);
  CellSnapshot s = lattice(10.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); });
  s.area.pop_back();
  try {
    op.add(s);
    FAIL() << "short area accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("area has"), std::string::npos) << e.what();
  }
  op.add(lattice(10.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); }));
  try {
    op.add(lattice(10.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); }));
    FAIL() << "repeated time accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not after"), std::string::npos) << e.what();
  }
  EXPECT_THROW(op.velocityAt(5.0, 0.0, 0.0), std::out_of_range);  // one snapshot only
  op.add(lattice(20.0, 0.0, 0.0, [](double, double) { return uniform(0.0, 0.0); }));
  EXPECT_THROW(op.advect(0.0, 0.0, 15.0, 25.0), std::out_of_range);
  EXPECT_THROW(op.advect(0.0, 0.0, 15.0, 12.0), std::invalid_argument);
  EXPECT_THROW(op.interpolate(0, 0.0, 0.0, std::vector<double>(3, 0.0)), std::invalid_argument);
  ObservationOperatorSettings bad;
  bad.interpolation_length = 0.0;
  EXPECT_THROW(SphObservationOperator(bad, SnapshotVelocity::kInstantaneous),
               std::invalid_argument);
}

}  // namespace
}  // namespace seaice
