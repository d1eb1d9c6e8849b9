// The interpolation baselines (interpolation_baseline.h) against closed forms and brute force.
#include "seaice/observations/interpolation_baseline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace seaice {
namespace {

BuoyDayVelocity buoyDay(const std::string& id, long day, double x, double y, double u, double v,
                        double model_u = 0.0, double model_v = 0.0) {
  return {id, day, x, y, u, v, model_u, model_v};
}

double correlation(double dx, double dy, double length) {
  return std::exp(-(dx * dx + dy * dy) / (length * length));
}

TEST(InterpolationBaseline, OneBuoyGivesItsVelocityAndItsInnovationDecaysWithDistance) {
  const std::vector<BuoyDayVelocity> analysis = {buoyDay("a", 10, 0.0, 0.0, 0.1, -0.05, 0.07, 0.0)};
  const InterpolationFit fit{300e3, 0.1, 0.0, 0};
  const std::vector<BuoyDayVelocity> targets = {buoyDay("t", 10, 200e3, 0.0, 0.0, 0.0, 0.02, 0.01)};
  // Velocities about the day's mean: one buoy is its own mean, so the field is its velocity.
  const auto velocity =
      interpolateAt(targets, analysis, InterpolatedQuantity::kVelocity, fit, nullptr);
  EXPECT_NEAR(velocity[0][0], 0.1, 1e-15);
  EXPECT_NEAR(velocity[0][1], -0.05, 1e-15);
  // Innovations about zero: model + c(d) / (1 + r) (b - m_b), d = 200 km.
  const double w = correlation(200e3, 0.0, 300e3) / 1.1;
  const auto innovation =
      interpolateAt(targets, analysis, InterpolatedQuantity::kInnovation, fit, nullptr);
  EXPECT_NEAR(innovation[0][0], 0.02 + w * (0.1 - 0.07), 1e-15);
  EXPECT_NEAR(innovation[0][1], 0.01 + w * (-0.05 - 0.0), 1e-15);
}

TEST(InterpolationBaseline, MatchesTheNormalEquationsSolvedByHand) {
  const std::vector<BuoyDayVelocity> analysis = {
      buoyDay("a", 3, 0.0, 0.0, 0.10, 0.02), buoyDay("b", 3, 150e3, 50e3, 0.04, -0.01),
      buoyDay("c", 3, -80e3, 220e3, 0.07, 0.05), buoyDay("other-day", 4, 0.0, 0.0, 9.0, 9.0)};
  const InterpolationFit fit{200e3, 0.3, 0.0, 0};
  const std::vector<BuoyDayVelocity> targets = {buoyDay("t", 3, 60e3, 90e3, 0.0, 0.0)};
  std::size_t missing = 99;
  const auto p = interpolateAt(targets, analysis, InterpolatedQuantity::kVelocity, fit, &missing);
  EXPECT_EQ(missing, 0u);
  // By hand: the three buoys of day 3 about their mean.
  Eigen::Matrix3d a;
  Eigen::Vector3d c;
  Eigen::Matrix<double, 3, 2> y;
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 3; ++l) {
      a(k, l) = correlation(analysis[k].x - analysis[l].x, analysis[k].y - analysis[l].y, 200e3) +
                (k == l ? 0.3 : 0.0);
    }
    c(k) = correlation(60e3 - analysis[k].x, 90e3 - analysis[k].y, 200e3);
    y.row(k) << analysis[k].u, analysis[k].v;
  }
  const Eigen::RowVector2d mean = y.colwise().mean();
  const Eigen::RowVector2d expected = mean + c.transpose() * a.inverse() * (y.rowwise() - mean);
  EXPECT_NEAR(p[0][0], expected.x(), 1e-14);
  EXPECT_NEAR(p[0][1], expected.y(), 1e-14);
  // A day without analysis buoys gets the background: zero motion for velocities.
  const auto none = interpolateAt({buoyDay("t", 5, 0.0, 0.0, 0.0, 0.0, 0.3, 0.4)}, analysis,
                                  InterpolatedQuantity::kVelocity, fit, &missing);
  EXPECT_EQ(missing, 1u);
  EXPECT_EQ(none[0][0], 0.0);
  const auto model = interpolateAt({buoyDay("t", 5, 0.0, 0.0, 0.0, 0.0, 0.3, 0.4)}, analysis,
                                   InterpolatedQuantity::kInnovation, fit, &missing);
  EXPECT_EQ(model[0][0], 0.3);
  EXPECT_EQ(model[0][1], 0.4);
}

// Scored at the analysis buoys themselves, each buoy is left out of its own prediction; and the
// cross-validation's closed form equals leaving each buoy out by hand (innovations, whose
// background does not depend on the buoys).
TEST(InterpolationBaseline, LeavesTheScoredBuoyOutAndCrossValidatesExactly) {
  std::vector<BuoyDayVelocity> day;
  for (int k = 0; k < 6; ++k) {
    const double x = 120e3 * k - 300e3, y = 70e3 * ((k * 5) % 6) - 200e3;  // m
    // A smooth innovation field: a 0.05 m/s current error varying over 1000 km.
    std::string id = "b";
    id += std::to_string(k);
    day.push_back(
        buoyDay(id, 7, x, y, 0.1 + 0.05 * std::cos(x / 1e6), 0.0, 0.1, -0.03 * std::sin(y / 1e6)));
  }
  const InterpolationFit fit = fitInterpolation(day, InterpolatedQuantity::kInnovation);
  EXPECT_EQ(fit.buoy_days, day.size());
  const auto loo = interpolateAt(day, day, InterpolatedQuantity::kInnovation, fit, nullptr);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < day.size(); ++i) {
    std::vector<BuoyDayVelocity> others = day;
    others.erase(others.begin() + static_cast<long>(i));
    const auto alone =
        interpolateAt({day[i]}, others, InterpolatedQuantity::kInnovation, fit, nullptr);
    EXPECT_NEAR(loo[i][0], alone[0][0], 1e-14);
    EXPECT_NEAR(loo[i][1], alone[0][1], 1e-14);
    sum2 += std::pow(day[i].u - alone[0][0], 2) + std::pow(day[i].v - alone[0][1], 2);
  }
  EXPECT_NEAR(fit.rms_cross_validation, std::sqrt(sum2 / static_cast<double>(day.size())), 1e-12);
  // The smooth field wants a long length scale.
  EXPECT_GE(fit.length, 300e3);
  EXPECT_THROW(fitInterpolation({day[0]}, InterpolatedQuantity::kVelocity), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
