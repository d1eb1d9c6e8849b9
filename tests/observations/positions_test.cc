// Fixed-time positions and daily velocities on tracks with exact answers.
#include "seaice/observations/positions.h"

#include <gtest/gtest.h>

#include "seaice/observations/time.h"

namespace seaice {
namespace {

// A track moving at constant plane velocity (u, v), sampled every `step` seconds from t0.
Trajectory planeTrack(const MapProjection& projection, double t0, double step, int count,
                      Point2 start, Eigen::Vector2d velocity) {
  Trajectory t;
  t.id = "line";
  for (int i = 0; i < count; ++i) {
    const Point2 p = start + velocity * (i * step);
    const LonLat geographic = projection.inverse(p);
    t.append(t0 + i * step, geographic.lat_deg, geographic.lon_deg);
  }
  return t;
}

TEST(Positions, ConstantVelocityTrackGivesExactDailyVelocity) {
  const MapProjection projection;
  const Eigen::Vector2d velocity(0.08, -0.05);        // m/s
  const double t0 = unixTime({2024, 3, 1}) - 1800.0;  // records at hh:30
  const Trajectory t = planeTrack(projection, t0, 3600.0, 24 * 5, {200e3, -300e3}, velocity);
  const auto fixed = positionsAtFixedTimes(t, projection, FixedTimeSettings{});
  ASSERT_EQ(fixed.time.size(), 10u);  // 00 and 12 UTC from Mar 1 00 to Mar 5 12
  EXPECT_DOUBLE_EQ(fixed.time[0], unixTime({2024, 3, 1}));
  const auto daily = dailyVelocities(fixed, projection);
  ASSERT_EQ(daily.size(), 4u);
  for (const auto& d : daily) {
    EXPECT_NEAR(d.u, velocity.x(), 1e-9);
    EXPECT_NEAR(d.v, velocity.y(), 1e-9);
    EXPECT_DOUBLE_EQ(d.time, static_cast<double>(d.day) * 86400.0 + 43200.0);
    const Eigen::Vector2d en =
        projection.eastNorthToGrid({d.u_east, d.v_north}, d.longitude, d.latitude);
    EXPECT_NEAR((en - velocity).norm(), 0.0, 1e-12);
    const Point2 expected = Point2(200e3, -300e3) + velocity * (d.time - t0);
    EXPECT_NEAR(d.x, expected.x(), 1e-6);
    EXPECT_NEAR(d.y, expected.y(), 1e-6);
  }
}

TEST(Positions, InterpolationNeverBridgesALongGap) {
  const MapProjection projection;
  Trajectory t =
      planeTrack(projection, unixTime({2024, 4, 1}), 6 * 3600.0, 12, {0.0, -1e6}, {0.1, 0.0});
  // Remove the records between 18 UTC on day 1 and 18 UTC on day 2: a 24 h gap.
  std::vector<bool> keep(t.size(), true);
  keep[4] = keep[5] = keep[6] = false;
  t.keepOnly(keep);
  FixedTimeSettings settings;
  settings.max_gap = 12 * 3600.0;
  const auto fixed = positionsAtFixedTimes(t, projection, settings);
  for (double time : fixed.time) {
    EXPECT_FALSE(time > unixTime({2024, 4, 1, 18}) && time < unixTime({2024, 4, 2, 18}))
        << formatIsoTime(time);
  }
  // Left: Apr 1 00-18, Apr 2 18, Apr 3 00-18 UTC; fixed times Apr 1 00, 12 and Apr 3 00, 12.
  EXPECT_EQ(fixed.time.size(), 4u);
  EXPECT_TRUE(dailyVelocities(fixed, projection).empty());  // no day has 00, 12 and next 00
  settings.max_gap = 30 * 3600.0;
  // Bridging 24 h fills Apr 2 00 and 12 UTC: days Apr 1 and Apr 2 get velocities.
  EXPECT_EQ(dailyVelocities(positionsAtFixedTimes(t, projection, settings), projection).size(), 2u);
}

// The position rule itself: a record at t as it is, linear between bracketing records up to
// max_gap apart, nothing outside the records or across a longer gap.
TEST(Positions, InterpolatedPositionUsesRecordsInterpolatesAndRefusesGaps) {
  const std::vector<double> time = {0.0, 3600.0, 7200.0, 50000.0};                          // s
  const std::vector<double> x = {0.0, 100.0, 300.0, 1000.0}, y = {10.0, 20.0, 40.0, 50.0};  // m
  double px = -1.0, py = -1.0;
  ASSERT_TRUE(interpolatedPosition(time, x, y, 3600.0, 12 * 3600.0, px, py));
  EXPECT_EQ(px, 100.0);
  EXPECT_EQ(py, 20.0);
  ASSERT_TRUE(interpolatedPosition(time, x, y, 5400.0, 12 * 3600.0, px, py));
  EXPECT_DOUBLE_EQ(px, 200.0);
  EXPECT_DOUBLE_EQ(py, 30.0);
  EXPECT_TRUE(interpolatedPosition(time, x, y, 20000.0, 12 * 3600.0, px, py));  // 42 800 s gap
  EXPECT_FALSE(interpolatedPosition(time, x, y, 20000.0, 6 * 3600.0, px, py));
  EXPECT_TRUE(interpolatedPosition(time, x, y, 50000.0, 1.0, px, py));  // a record: any gap
  EXPECT_FALSE(interpolatedPosition(time, x, y, -1.0, 12 * 3600.0, px, py));
  EXPECT_FALSE(interpolatedPosition(time, x, y, 50001.0, 12 * 3600.0, px, py));
  EXPECT_FALSE(interpolatedPosition({}, {}, {}, 0.0, 12 * 3600.0, px, py));
}

}  // namespace
}  // namespace seaice
