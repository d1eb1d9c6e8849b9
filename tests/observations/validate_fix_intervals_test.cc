// Observations at their own intervals (RGPS-style fixes days apart): the fix-interval rule and its
// days (positions.h), and `seaice validate --max-fix-interval-days` on a crafted accelerating run
// where every score has an exact answer.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "seaice/observations/positions.h"
#include "seaice/observations/rgps_lagrangian.h"
#include "seaice/observations/time.h"
#include "seaice/observations/validate.h"
#include "validation_case.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;
constexpr double kHour = 3600.0, kDay = 86400.0;  // s

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// A 3-day interval from 16:20 UTC: four days overlapped, weighted by their hours in it
// (7 h 40 min, 24, 24, 16 h 20 min of 72 h), each at its overlap's midpoint; three noons.
TEST(FixIntervalDays, OverlapWeightsSumToOneAndNoonsAreOnePerDay) {
  const double start = 10 * kDay + 16 * kHour + 20 * 60.0, end = start + 3 * kDay;  // s
  const auto days = daysOfInterval(start, end);
  ASSERT_EQ(days.size(), 4u);
  const double hours[] = {7.0 + 40.0 / 60.0, 24.0, 24.0, 16.0 + 20.0 / 60.0};
  double sum = 0.0, mean_time = 0.0;  // 1, s
  for (std::size_t i = 0; i < days.size(); ++i) {
    EXPECT_EQ(days[i].day, 10 + static_cast<long>(i));
    EXPECT_NEAR(days[i].weight, hours[i] / 72.0, 1e-12);
    sum += days[i].weight;
    mean_time += days[i].weight * (days[i].day * kDay + 0.5 * kDay);  // the day's centre
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(days[0].share, 0.5 * hours[0] / 72.0, 1e-12);
  EXPECT_NEAR(days[3].share, 1.0 - 0.5 * hours[3] / 72.0, 1e-12);
  // A whole number of days: the weighted day centres average to the interval's midpoint, so a
  // velocity linear in time is averaged exactly from daily means.
  EXPECT_NEAR(mean_time, 0.5 * (start + end), 1e-6);

  const auto noons = noonsOfInterval(start, end);
  ASSERT_EQ(noons.size(), 3u);
  for (std::size_t i = 0; i < noons.size(); ++i) {
    EXPECT_EQ(noons[i].day, 11 + static_cast<long>(i));
    EXPECT_NEAR(noons[i].share, ((11.5 + i) * kDay - start) / (end - start), 1e-12);
  }
  // A noon at the start is in, at the end is out: consecutive intervals share no day.
  EXPECT_EQ(noonsOfInterval(2.5 * kDay, 4.5 * kDay).front().day, 2);
  EXPECT_EQ(noonsOfInterval(2.5 * kDay, 4.5 * kDay).back().day, 3);
}

TEST(FixIntervalDays, TheRuleTakesGapsLongerThanMaxGapFromADayToD) {
  FixIntervalSettings settings;                    // 12 h, 1 day, D = 0
  EXPECT_FALSE(settings.isFixInterval(2 * kDay));  // D = 0: none
  settings.max_interval = 6 * kDay;
  EXPECT_TRUE(settings.isFixInterval(kDay));
  EXPECT_TRUE(settings.isFixInterval(6 * kDay));
  EXPECT_FALSE(settings.isFixInterval(6 * kDay + 1.0));
  EXPECT_FALSE(settings.isFixInterval(18 * kHour));  // under a day
  settings.min_interval = 6 * kHour;
  EXPECT_TRUE(settings.isFixInterval(18 * kHour));
  EXPECT_FALSE(settings.isFixInterval(12 * kHour));  // bridged by the fixed-time rule
  std::string error;
  settings.max_interval = 2 * kHour;
  EXPECT_FALSE(settings.IsValid(&error));
  EXPECT_NE(error.find("shorter than the shortest"), std::string::npos) << error;

  // A trajectory with fixes 3 days apart and one gap of 7 days: the 3-day ones, in order.
  Trajectory t = acceleratingBuoy("R", -1000e3, 1000e3, 16.0, 72.0, 24.0 * 14);
  const double last = t.time.back();
  const LonLat where{t.longitude.back(), t.latitude.back()};
  t.append(last + 7 * kDay, where.lat_deg, where.lon_deg);
  settings = FixIntervalSettings{};
  settings.max_interval = 6 * kDay;
  const auto intervals = fixIntervals(t, MapProjection(), settings);
  ASSERT_EQ(intervals.size(), t.size() - 2);
  for (const FixInterval& f : intervals) EXPECT_NEAR(f.duration(), 3 * kDay, 1e-6);
}

// Buoys A, B, C observed together every 3 days from Mar 1 16:20 (an RGPS image pair's points,
// four intervals each), D every 2 days from Mar 2 04:00 (six), E with one 7-day gap (longer than
// D = 6 days: not scored), all moving exactly with the accelerating ice; H hourly (daily velocities
// only). The model's interval mean is exact (whole-day intervals, velocity linear in time), so the
// displacement run scores RMS 0 and the instantaneous one speed bias -0.5; the triangle A-B-C
// gives one triangle per interval, undeformed in both; the interpolation of the excluded B and C
// predicts each day from the interval of theirs whose noon it is, and zero motion where none.
TEST_F(ValidateTest, FixIntervalsAreScoredAtTheirOwnIntervalsWithExactAnswers) {
  writeAcceleratingRun((root_ / "accelerating").string());
  const double first = 16.0 + 20.0 / 60.0;  // h after Mar 1 00 UTC
  writeTrajectoriesNetcdf((root_ / "fixes.nc").string(),
                          {acceleratingBuoy("A", -1000e3, 1000e3, first, 72.0, 24.0 * 14),
                           acceleratingBuoy("B", -900e3, 1000e3, first, 72.0, 24.0 * 14),
                           acceleratingBuoy("C", -950e3, 1080e3, first, 72.0, 24.0 * 14),
                           acceleratingBuoy("D", -1000e3, 900e3, 28.0, 48.0, 24.0 * 14 + 1),
                           acceleratingBuoy("E", -1050e3, 950e3, 10.0, 7 * 24.0, 24.0 * 14),
                           acceleratingBuoy("H", -1050e3, 1050e3)});
  ValidateOptions o = options();
  o.runs = {(root_ / "accelerating").string()};
  o.buoys = (root_ / "fixes.nc").string();
  o.selection.exclude = {"B", "C"};
  o.from = "2024-03-01";
  o.to = "2024-03-14";
  o.climatology_directory.clear();
  ASSERT_EQ(runValidation(o), 0);
  auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_TRUE(metrics["fix_intervals"].is_null());  // D = 0: daily velocities only
  EXPECT_FALSE(fs::exists(root_ / "out" / "fix_intervals.csv"));
  EXPECT_EQ(metrics["n_buoys"], 1);  // H

  o.max_fix_interval = 6 * kDay;
  o.selection.exclude.clear();
  ASSERT_EQ(runValidation(o), 0);  // leave-one-buoy-out
  metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["fix_intervals"]["n_intervals"], 3 * 4 + 6);
  EXPECT_EQ(metrics["fix_intervals"]["deformation"]["runs"][0]["triangles"], 4);

  o.selection.exclude = {"B", "C"};
  ASSERT_EQ(runValidation(o), 0);
  metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["n_buoys"], 1);  // the daily section is unchanged
  const auto& f = metrics["fix_intervals"];
  ASSERT_TRUE(f.is_object());
  EXPECT_EQ(f["n_intervals"], 4 + 6);  // A and D
  EXPECT_EQ(f["n_buoys"], 2);
  EXPECT_NEAR(f["mean_interval_days"].get<double>(), (4 * 3.0 + 6 * 2.0) / 10, 1e-9);
  // The observed interval velocities, c + a t_mid, and the interpolation's prediction: per day of
  // the interval, B's (= C's) interval velocity whose noon the day is, or zero.
  struct Fixes {
    double first, step;  // h
    int count;
  };
  const auto velocityOver = [](double from_h, double to_h) {
    return (kStart + kAcceleration * (0.5 * (from_h + to_h) * kHour)).eval();
  };
  double speed_sum = 0.0, oi_sum2 = 0.0;
  const double march = unixTime({2024, 3, 1});
  for (const Fixes& fixes : {Fixes{first, 72.0, 4}, Fixes{28.0, 48.0, 6}}) {
    for (int i = 0; i < fixes.count; ++i) {
      const double a = fixes.first + i * fixes.step, b = a + fixes.step;  // h
      const Eigen::Vector2d observed = velocityOver(a, b);
      speed_sum += observed.norm();
      Eigen::Vector2d predicted = Eigen::Vector2d::Zero();
      for (const IntervalDay& d : daysOfInterval(march + a * kHour, march + b * kHour)) {
        const double noon_h = (d.day * kDay + 12 * kHour - march) / kHour;
        const int k = static_cast<int>(std::floor((noon_h - first) / 72.0));
        if (k >= 0 && k < 4)
          predicted += d.weight * velocityOver(first + 72.0 * k, first + 72.0 * (k + 1));
      }
      oi_sum2 += (observed - predicted).squaredNorm();
    }
  }
  const auto& model = f["model"];
  EXPECT_NEAR(model["mean_buoy_speed_m_per_s"].get<double>(), speed_sum / 10, 1e-9);
  EXPECT_NEAR(model["rms_vector_difference_m_per_s"].get<double>(), 0.0, 1e-8);
  EXPECT_NEAR(model["speed_bias_fraction"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(f["baselines"]["zero"]["rms_vector_difference_m_per_s"].get<double>(), std::sqrt([&] {
                double s2 = 0.0;
                for (int i = 0; i < 4; ++i)
                  s2 += velocityOver(first + 72.0 * i, first + 72.0 * (i + 1)).squaredNorm();
                for (int i = 0; i < 6; ++i)
                  s2 += velocityOver(28.0 + 48.0 * i, 28.0 + 48.0 * (i + 1)).squaredNorm();
                return s2 / 10;
              }()),
              1e-9);
  const auto& oi = f["baselines"]["interpolation"];
  ASSERT_TRUE(oi.is_object());
  EXPECT_EQ(oi["analysis"], "other buoys");
  EXPECT_EQ(oi["analysis_buoys"], 2);
  EXPECT_EQ(oi["analysis_buoy_days"], 2 * 12);  // B and C: the noons of Mar 2 to Mar 13
  EXPECT_NEAR(oi["rms_vector_difference_m_per_s"].get<double>(), std::sqrt(oi_sum2 / 10), 1e-9);
  EXPECT_TRUE(f["baselines"]["model_plus_interpolated_innovations"].is_object());
  EXPECT_TRUE(f["baselines"]["climatology"].is_null());
  // A alone in its group, D alone in its: no triangle.
  EXPECT_EQ(f["deformation"]["runs"][0]["triangles"], 0);
  EXPECT_TRUE(fs::exists(root_ / "out" / "fix_intervals.csv"));
  std::ifstream report(root_ / "out" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("## Fix intervals: observations at their own times"), std::string::npos);

  o.model_velocity = ModelVelocityKind::kInstantaneous;
  ASSERT_EQ(runValidation(o), 0);
  metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_NEAR(metrics["fix_intervals"]["model"]["speed_bias_fraction"].get<double>(), -0.5, 1e-7);
}

// The same RGPS-style points as an RGPS Lagrangian Ice Motion Product (.LP, rgps_lagrangian.h),
// the format those observations come in: read by their extension, scored at their intervals,
// exact as from the trajectory NetCDF.
TEST_F(ValidateTest, AnRgpsLagrangianProductIsScoredAtItsFixIntervals) {
  writeAcceleratingRun((root_ / "accelerating").string());
  const double first = 16.0 + 20.0 / 60.0;  // h after Mar 1 00 UTC
  writeRgpsLagrangian((root_ / "R1000_24061016.LP").string(),
                      {acceleratingBuoy("rgps-1", -1000e3, 1000e3, first, 72.0, 24.0 * 14),
                       acceleratingBuoy("rgps-2", -900e3, 1000e3, first, 72.0, 24.0 * 14),
                       acceleratingBuoy("rgps-3", -950e3, 1080e3, first, 72.0, 24.0 * 14),
                       acceleratingBuoy("rgps-4", -1000e3, 900e3, 28.0, 48.0, 24.0 * 14 + 1)});
  ValidateOptions o = options();
  o.runs = {(root_ / "accelerating").string()};
  o.buoys = (root_ / "R1000_24061016.LP").string();
  o.selection.exclude.clear();
  o.from = "2024-03-01";
  o.to = "2024-03-14";
  o.climatology_directory.clear();
  o.max_fix_interval = 6 * kDay;
  ASSERT_EQ(runValidation(o), 0);
  const auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["n_observations"], 0);  // no daily velocity at all
  const auto& f = metrics["fix_intervals"];
  EXPECT_EQ(f["n_intervals"], 3 * 4 + 6);
  EXPECT_EQ(f["n_buoys"], 4);
  EXPECT_NEAR(f["model"]["rms_vector_difference_m_per_s"].get<double>(), 0.0, 1e-8);
  EXPECT_EQ(f["baselines"]["interpolation"]["analysis"], "leave-one-buoy-out");
  const auto& triangles = f["deformation"]["runs"][0];
  EXPECT_EQ(triangles["triangles"], 4);  // rgps-1, 2, 3 at each of their 4 intervals
  EXPECT_NEAR(triangles["divergence"]["mean_observed_per_s"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(triangles["divergence"]["rms_difference_per_s"].get<double>(), 0.0, 1e-12);
  // Three points 100 km apart are no lattice: no RGPS-style cell (cellDeformations' tests).
  EXPECT_EQ(triangles["cells"]["cells"], 0);
}

TEST_F(ValidateTest, AFixIntervalLimitUnderADayIsRefused) {
  ValidateOptions o = options();
  o.max_fix_interval = 0.5 * kDay;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("fix intervals"), std::string::npos) << error;
  EXPECT_EQ(runValidation(o), 2);
}

}  // namespace
}  // namespace seaice
