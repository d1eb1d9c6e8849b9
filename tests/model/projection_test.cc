#include "seaice/model/geometry/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

namespace seaice {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;  // rad

// Polar stereographic north with standard parallel 70 N and central meridian 45 W on WGS84,
// written out from Snyder (1987, "Map projections - a working manual", eqs. 15-9, 14-15, 21-33,
// 21-34), independently of PROJ.
Point2 snyderPolarStereographic(double lon_deg, double lat_deg) {
  const double a = 6378137.0;  // m
  const double flattening = 1.0 / 298.257223563;
  const double e = std::sqrt(flattening * (2.0 - flattening));
  auto t = [e](double phi) {
    return std::tan(std::numbers::pi / 4.0 - phi / 2.0) /
           std::pow((1.0 - e * std::sin(phi)) / (1.0 + e * std::sin(phi)), e / 2.0);
  };
  const double phi_c = 70.0 * kDegree;
  const double m_c = std::cos(phi_c) / std::sqrt(1.0 - e * e * std::sin(phi_c) * std::sin(phi_c));
  const double rho = a * m_c * t(lat_deg * kDegree) / t(phi_c);  // m
  const double dlon = (lon_deg + 45.0) * kDegree;
  return {rho * std::sin(dlon), -rho * std::cos(dlon)};
}

TEST(MapProjection, PoleMapsToOrigin) {
  MapProjection projection;
  const Point2 pole = projection.forward(0.0, 90.0);
  EXPECT_NEAR(pole.x(), 0.0, 1e-6);
  EXPECT_NEAR(pole.y(), 0.0, 1e-6);
}

TEST(MapProjection, MatchesHandComputedPolarStereographicToOneMetre) {
  MapProjection projection;
  for (const auto& [lon, lat] : std::vector<std::pair<double, double>>{
           {0.0, 70.0}, {-45.0, 60.0}, {135.0, 85.0}, {-150.0, 75.5}, {100.0, 50.0}}) {
    const Point2 expected = snyderPolarStereographic(lon, lat);
    const Point2 got = projection.forward(lon, lat);
    EXPECT_NEAR(got.x(), expected.x(), 1.0) << lon << " " << lat;
    EXPECT_NEAR(got.y(), expected.y(), 1.0) << lon << " " << lat;
  }
  // Lon is the first argument (axis order normalised): 45 W lies on the negative y axis.
  EXPECT_NEAR(projection.forward(-45.0, 70.0).x(), 0.0, 1e-6);
  EXPECT_LT(projection.forward(-45.0, 70.0).y(), -2e6);
}

TEST(MapProjection, RoundTripToOneMillimetre) {
  MapProjection projection;
  std::mt19937 random(1234);
  std::uniform_real_distribution<double> lon(-180.0, 180.0), lat(50.0, 89.999);
  std::vector<LonLat> points;
  for (int i = 0; i < 5000; ++i) points.push_back({lon(random), lat(random)});
  const std::vector<Point2> xy = projection.forward(points);
  const std::vector<LonLat> back = projection.inverse(xy);
  ASSERT_EQ(back.size(), points.size());
  double worst = 0.0;  // m
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(xy[i], projection.forward(points[i]));  // batch and single agree
    worst = std::max(worst, (projection.forward(back[i]) - xy[i]).norm());
    // Latitude error in metres along the meridian, longitude error scaled by cos(lat).
    const double lat_error = std::abs(back[i].lat_deg - points[i].lat_deg) * kDegree * 6.4e6;
    double dlon = std::remainder(back[i].lon_deg - points[i].lon_deg, 360.0);
    const double lon_error =
        std::abs(dlon) * kDegree * 6.4e6 * std::cos(points[i].lat_deg * kDegree);
    EXPECT_LT(lat_error, 1e-3);
    EXPECT_LT(lon_error, 1e-3);
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(MapProjection, VectorRotationMatchesFiniteDifferencesOfForward) {
  MapProjection projection;
  for (double lon : {0.0, 90.0, 180.0, -45.0, -135.0}) {
    for (double lat : {55.0, 70.0, 88.0}) {
      // Independent check: east and north unit vectors from finite differences (0.01 degree).
      const double h = 0.01;
      const Point2 east_fd =
          (projection.forward(lon + h, lat) - projection.forward(lon - h, lat)).normalized();
      const Point2 north_fd =
          (projection.forward(lon, lat + h) - projection.forward(lon, lat - h)).normalized();
      const Eigen::Vector2d east = projection.eastNorthToGrid({1.0, 0.0}, lon, lat);
      const Eigen::Vector2d north = projection.eastNorthToGrid({0.0, 1.0}, lon, lat);
      EXPECT_NEAR((east - east_fd).norm(), 0.0, 1e-6) << lon << " " << lat;
      EXPECT_NEAR((north - north_fd).norm(), 0.0, 1e-6) << lon << " " << lat;
      // Polar stereographic north: the angle is lon - lon_0 (lon_0 = -45).
      const double expected = std::remainder((lon + 45.0) * kDegree, 2 * std::numbers::pi);
      EXPECT_NEAR(
          std::remainder(projection.gridRotationAngle(lon, lat) - expected, 2 * std::numbers::pi),
          0.0, 1e-9);
      // Inverse rotation and length preservation.
      const Eigen::Vector2d v(3.0, -4.0);
      const Eigen::Vector2d g = projection.eastNorthToGrid(v, lon, lat);
      EXPECT_NEAR(g.norm(), 5.0, 1e-12);
      EXPECT_NEAR((projection.gridToEastNorth(g, lon, lat) - v).norm(), 0.0, 1e-12);
    }
  }
}

TEST(MapProjection, CopiesAreIndependentAndOtherCrsWorks) {
  MapProjection original;
  MapProjection copy = original;
  EXPECT_EQ(copy.forward(10.0, 80.0), original.forward(10.0, 80.0));
  MapProjection ease("+proj=laea +lat_0=90 +lon_0=0 +R=6371228 +units=m");
  EXPECT_NEAR(ease.forward(0.0, 90.0).norm(), 0.0, 1e-6);
  EXPECT_THROW(MapProjection("EPSG:999999"), std::invalid_argument);
}

// One instance used from several threads at once (each gets its own PROJ context) gives exactly
// the numbers of the serial calls.
TEST(MapProjection, OneInstanceServesManyThreadsWithTheSerialResults) {
  const MapProjection projection("EPSG:3413");
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> lon(-180.0, 180.0), lat(50.0, 89.0);
  std::vector<LonLat> points(2000);
  for (auto& p : points) p = {lon(random), lat(random)};
  auto transform = [&](std::vector<double>& out) {
    out.clear();
    for (const LonLat& p : points) {
      const Point2 xy = projection.forward(p);
      const LonLat back = projection.inverse(xy);
      out.insert(out.end(), {xy.x(), xy.y(), back.lon_deg, back.lat_deg,
                             projection.gridRotationAngle(p.lon_deg, p.lat_deg)});
    }
  };
  std::vector<double> serial;
  transform(serial);
  std::vector<std::vector<double>> threaded(4);
  std::vector<std::thread> threads;
  for (auto& out : threaded) threads.emplace_back(transform, std::ref(out));
  for (auto& t : threads) t.join();
  for (const auto& out : threaded) EXPECT_EQ(out, serial);
}

TEST(MapProjection, CoriolisParameter) {
  EXPECT_NEAR(MapProjection::coriolisParameter(90.0), 1.45842e-4, 1e-9);
  EXPECT_NEAR(MapProjection::coriolisParameter(30.0), 7.2921e-5, 1e-12);
  EXPECT_NEAR(MapProjection::coriolisParameter(0.0), 0.0, 1e-15);
}

}  // namespace
}  // namespace seaice
