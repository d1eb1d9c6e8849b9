// Validation statistics against hand-built cases with exact answers.
#include "seaice/observations/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "seaice/observations/time.h"

namespace seaice {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// n buoy velocities of varied speed and direction in one 160 km bin and one month, and a model
// given by `model_of`.
template <typename ModelOf>
std::vector<VelocityPair> pairsInOneBin(int n, ModelOf model_of, double month_start = 0.0) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> speed(0.02, 0.3),
      angle(-std::numbers::pi, std::numbers::pi), offset(1e3, 150e3);
  const double start = month_start > 0.0 ? month_start : unixTime({2024, 3, 1});
  std::vector<VelocityPair> pairs;
  for (int i = 0; i < n; ++i) {
    VelocityPair p;
    p.id = "b";
    p.time = start + i * 3600.0;
    p.x = offset(rng);
    p.y = offset(rng);
    const std::complex<double> b = std::polar(speed(rng), angle(rng));
    const std::complex<double> m = model_of(b);
    p.buoy_u = b.real();
    p.buoy_v = b.imag();
    p.model_u = m.real();
    p.model_v = m.imag();
    pairs.push_back(p);
  }
  return pairs;
}

TEST(Statistics, ModelRotatedTenDegreesCounterClockwiseGivesAngleBiasTen) {
  const auto rotation = std::polar(1.0, 10.0 * kDeg);
  const auto pairs = pairsInOneBin(50, [&](std::complex<double> b) { return rotation * b; });
  const SkillMetrics s = computeSkill(pairs, SkillSettings{});
  EXPECT_NEAR(s.angle_bias_deg, 10.0, 1e-10);
  EXPECT_EQ(s.n_angles, 50);
  EXPECT_NEAR(s.speed_bias_fraction, 0.0, 1e-12);
  EXPECT_NEAR(s.vector_correlation, 1.0, 1e-12);  // a rotation is a perfect complex correlation
  EXPECT_NEAR(s.median_binned_r2, 1.0, 1e-12);
  // Clockwise rotation: negative bias.
  const auto cw =
      pairsInOneBin(50, [](std::complex<double> b) { return std::polar(1.0, -25.0 * kDeg) * b; });
  EXPECT_NEAR(computeSkill(cw, SkillSettings{}).angle_bias_deg, -25.0, 1e-10);
}

// Three buoy-days, by hand: a fast one turned +30 deg, a slow one turned -60 deg, and one below
// the angle threshold (left out of the two angle means, in the vector phase with weight ~0).
//   unweighted      (30 - 60) / 2 = -15 deg
//   speed weighted  (0.2 * 30 + 0.02 * (-60)) / 0.22 = 4.8 / 0.22 = 21.8181... deg
//   vector phase    arg(0.2 * 0.2 e^{i30} + 0.02 * 0.01 e^{-i60} + 0.002 * 0.002 e^{i90})
TEST(Statistics, ThreeAngleBiasesMatchHandComputedValues) {
  auto pair = [](std::complex<double> b, std::complex<double> m) {
    VelocityPair p;
    p.time = unixTime({2024, 3, 1});
    p.buoy_u = b.real();
    p.buoy_v = b.imag();
    p.model_u = m.real();
    p.model_v = m.imag();
    return p;
  };
  const std::complex<double> b1 = std::polar(0.2, 10.0 * kDeg), b2 = std::polar(0.02, 100.0 * kDeg),
                             b3 = std::polar(0.002, 0.0);
  const std::vector<VelocityPair> pairs = {
      pair(b1, std::polar(0.2, 40.0 * kDeg)), pair(b2, std::polar(0.01, 40.0 * kDeg)),
      pair(b3, std::polar(0.002, 90.0 * kDeg))};  // 0.002 m/s < angle_min_speed (0.005 m/s)
  const SkillMetrics s = computeSkill(pairs, SkillSettings{});
  EXPECT_EQ(s.n_angles, 2);
  EXPECT_NEAR(s.angle_bias_deg, -15.0, 1e-12);
  EXPECT_NEAR(s.angle_bias_speed_weighted_deg, 4.8 / 0.22, 1e-12);
  const double re = 0.04 * std::cos(30.0 * kDeg) + 0.0002 * std::cos(-60.0 * kDeg) + 0.0,
               im = 0.04 * std::sin(30.0 * kDeg) + 0.0002 * std::sin(-60.0 * kDeg) + 0.000004;
  EXPECT_NEAR(s.angle_bias_vector_deg, std::atan2(im, re) / kDeg, 1e-12);
  EXPECT_NEAR(s.angle_bias_vector_deg, 29.7185, 1e-4);  // the value, to read in the test
  // A pure rotation: all three agree.
  const auto rotated =
      pairsInOneBin(30, [](std::complex<double> b) { return std::polar(0.8, -12.0 * kDeg) * b; });
  const SkillMetrics r = computeSkill(rotated, SkillSettings{});
  EXPECT_NEAR(r.angle_bias_deg, -12.0, 1e-10);
  EXPECT_NEAR(r.angle_bias_speed_weighted_deg, -12.0, 1e-10);
  EXPECT_NEAR(r.angle_bias_vector_deg, -12.0, 1e-10);
  // No model motion: all three undefined.
  const SkillMetrics z = computeSkill(
      pairsInOneBin(5, [](std::complex<double>) { return std::complex<double>(0.0); }), {});
  EXPECT_TRUE(std::isnan(z.angle_bias_speed_weighted_deg));
  EXPECT_TRUE(std::isnan(z.angle_bias_vector_deg));
}

TEST(Statistics, ModelTenPercentFasterGivesSpeedBiasPointOneAndKnownRms) {
  const auto pairs = pairsInOneBin(40, [](std::complex<double> b) { return 1.1 * b; });
  const SkillMetrics s = computeSkill(pairs, SkillSettings{});
  EXPECT_NEAR(s.speed_bias_fraction, 0.1, 1e-12);
  // |m - b| = 0.1 |b|, so RMS = 0.1 sqrt(<|b|^2>).
  double sum_b2 = 0.0;
  for (const auto& p : pairs) sum_b2 += p.buoy_u * p.buoy_u + p.buoy_v * p.buoy_v;
  EXPECT_NEAR(s.rms_vector_difference, 0.1 * std::sqrt(sum_b2 / pairs.size()), 1e-14);
  EXPECT_NEAR(s.angle_bias_deg, 0.0, 1e-10);
  EXPECT_NEAR(s.mean_model_speed / s.mean_buoy_speed, 1.1, 1e-12);
}

TEST(Statistics, IdenticalSeriesGiveRmsZeroAndRSquaredOne) {
  const auto pairs = pairsInOneBin(30, [](std::complex<double> b) { return b; });
  const SkillMetrics s = computeSkill(pairs, SkillSettings{});
  EXPECT_EQ(s.rms_vector_difference, 0.0);
  EXPECT_NEAR(s.median_binned_r2, 1.0, 1e-12);
  EXPECT_EQ(s.n_bins, 1);
  EXPECT_NEAR(s.vector_correlation, 1.0, 1e-12);
  EXPECT_EQ(s.speed_bias_fraction, 0.0);
}

TEST(Statistics, BinWithNineObservationsIsExcludedAndTenIncluded) {
  SkillSettings settings;
  auto nine = pairsInOneBin(9, [](std::complex<double> b) { return b; });
  EXPECT_EQ(computeSkill(nine, settings).n_bins, 0);
  EXPECT_TRUE(std::isnan(computeSkill(nine, settings).median_binned_r2));
  auto ten = pairsInOneBin(10, [](std::complex<double> b) { return b; });
  EXPECT_EQ(computeSkill(ten, settings).n_bins, 1);
  // Nine in April (another bin by month) next to ten in March: one bin only.
  auto april = pairsInOneBin(
      9, [](std::complex<double> b) { return 0.5 * b; }, unixTime({2024, 4, 2}));
  ten.insert(ten.end(), april.begin(), april.end());
  const SkillMetrics s = computeSkill(ten, settings);
  EXPECT_EQ(s.n_bins, 1);
  EXPECT_NEAR(s.median_binned_r2, 1.0, 1e-12);
}

TEST(Statistics, BinsAreSquaresOfTheSetSize) {
  VelocityPair p;
  p.time = unixTime({2024, 7, 15, 12});
  p.x = -1.0;
  p.y = 320e3;
  const BinKey key = binOf(p, 160e3);
  EXPECT_EQ(key.ix, -1);
  EXPECT_EQ(key.iy, 2);
  EXPECT_EQ(key.year, 2024);
  EXPECT_EQ(key.month, 7);
}

TEST(Statistics, BinnedRSquaredEqualsSquaredComplexCorrelationAndMedianOverBins) {
  // Model = buoy + independent noise in three bins with different noise levels.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<VelocityPair> all;
  std::vector<double> expected_r2;
  const double sigmas[] = {0.01, 0.05, 0.2};  // m/s
  for (int bin = 0; bin < 3; ++bin) {
    auto pairs = pairsInOneBin(25, [&](std::complex<double> b) {
      return b + sigmas[bin] * std::complex<double>(noise(rng), noise(rng));
    });
    std::vector<std::complex<double>> b, m;
    for (auto& p : pairs) {
      p.x += bin * 160e3 * 2;  // separate squares
      b.emplace_back(p.buoy_u, p.buoy_v);
      m.emplace_back(p.model_u, p.model_v);
    }
    const double rho = vectorCorrelation(b, m);
    const ComplexFit fit = complexLinearFit(m, b, true);
    EXPECT_NEAR(fit.r2, rho * rho, 1e-12);
    expected_r2.push_back(fit.r2);
    all.insert(all.end(), pairs.begin(), pairs.end());
  }
  std::sort(expected_r2.begin(), expected_r2.end());
  const SkillMetrics s = computeSkill(all, SkillSettings{});
  EXPECT_EQ(s.n_bins, 3);
  EXPECT_NEAR(s.median_binned_r2, expected_r2[1], 1e-14);
  EXPECT_GT(expected_r2[2], expected_r2[0]);
}

TEST(Statistics, ComplexFitRecoversSlopeAndIntercept) {
  const std::complex<double> slope = std::polar(0.02, -30.0 * kDeg), intercept(0.01, -0.02);
  std::vector<std::complex<double>> wind, ice;
  for (int i = 0; i < 20; ++i) {
    wind.emplace_back(5.0 * std::cos(i * 0.7), 3.0 * std::sin(i * 1.3) + 1.0);
    ice.push_back(intercept + slope * wind.back());
  }
  const ComplexFit fit = complexLinearFit(wind, ice, true);
  EXPECT_NEAR(std::abs(fit.slope - slope), 0.0, 1e-14);
  EXPECT_NEAR(std::abs(fit.intercept - intercept), 0.0, 1e-14);
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
}

TEST(Statistics, LinearGeostrophicModelRecoversPerBinCoefficients) {
  // Two bins with different wind factors; buoy = c_bin * wind exactly.
  const std::complex<double> c1 = std::polar(0.02, -25.0 * kDeg),
                             c2 = std::polar(0.01, -40.0 * kDeg);
  auto bin1 = pairsInOneBin(12, [&](std::complex<double> b) { return b / c1; });  // model = wind
  auto bin2 = pairsInOneBin(15, [&](std::complex<double> b) { return b / c2; });
  for (auto& p : bin2) p.x += 3 * 160e3;  // the next-but-two square
  bin1.insert(bin1.end(), bin2.begin(), bin2.end());
  const auto predicted = linearGeostrophicModel(bin1, SkillSettings{});
  const SkillMetrics s = computeSkill(predicted, SkillSettings{});
  EXPECT_NEAR(s.rms_vector_difference, 0.0, 1e-14);
  EXPECT_NEAR(s.median_binned_r2, 1.0, 1e-12);
}

TEST(Statistics, ZeroModelHasNoAngleAndNoCorrelation) {
  const auto pairs =
      pairsInOneBin(20, [](std::complex<double>) { return std::complex<double>(0.0); });
  const SkillMetrics s = computeSkill(pairs, SkillSettings{});
  EXPECT_TRUE(std::isnan(s.angle_bias_deg));
  EXPECT_EQ(s.n_angles, 0);
  EXPECT_TRUE(std::isnan(s.vector_correlation));
  EXPECT_EQ(s.speed_bias_fraction, -1.0);
  EXPECT_NEAR(
      s.rms_vector_difference * s.rms_vector_difference,
      [&] {
        double sum = 0.0;
        for (const auto& p : pairs) sum += p.buoy_u * p.buoy_u + p.buoy_v * p.buoy_v;
        return sum / pairs.size();
      }(),
      1e-15);
  EXPECT_EQ(s.median_binned_r2, 0.0);  // a constant predictor explains nothing
}

TEST(Statistics, BreakdownsSplitByMonthSeasonAndRegion) {
  auto march = pairsInOneBin(10, [](std::complex<double> b) { return b; });
  auto june = pairsInOneBin(
      12, [](std::complex<double> b) { return b; }, unixTime({2024, 6, 3}));
  for (auto& p : june) p.latitude = 86.0;
  for (auto& p : march) {
    p.latitude = 75.0;
    p.longitude = -150.0;
  }
  march.insert(march.end(), june.begin(), june.end());
  const auto months = skillByMonth(march, SkillSettings{});
  ASSERT_EQ(months.size(), 2u);
  EXPECT_EQ(months.at("2024-03").n_observations, 10);
  EXPECT_EQ(months.at("2024-06").n_observations, 12);
  const auto seasons = skillBySeason(march, SkillSettings{});
  EXPECT_EQ(seasons.at("2024-MAM").n_observations, 10);
  EXPECT_EQ(seasons.at("2024-JJA").n_observations, 12);
  const auto regions = skillByRegion(march, SkillSettings{});
  EXPECT_EQ(regions.at("beaufort_chukchi").n_observations, 10);
  EXPECT_EQ(regions.at("central_arctic").n_observations, 12);
}

}  // namespace
}  // namespace seaice
