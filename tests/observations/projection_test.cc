// The properties of the model's MapProjection that the observation layer relies on (EPSG:3413
// known points, inverse round trip, east/north <-> plane rotation against finite differences of the
// projection along the parallel and the meridian, and the analytic angle lon + 45 deg).
#include "seaice/model/geometry/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace seaice {
namespace {

TEST(Projection, Epsg3413KnownPoints) {
  const MapProjection projection;
  const Point2 pole = projection.forward(0.0, 90.0);
  EXPECT_NEAR(pole.x(), 0.0, 1e-6);
  EXPECT_NEAR(pole.y(), 0.0, 1e-6);
  // On the central meridian (-45 E) points lie on the negative y axis; at 135 E on the positive.
  const Point2 p = projection.forward(-45.0, 70.0);
  EXPECT_NEAR(p.x(), 0.0, 1e-6);
  EXPECT_LT(p.y(), -2e6);
  EXPECT_GT(projection.forward(135.0, 70.0).y(), 2e6);
  // True scale at 70 N: a 0.01 degree step along the parallel is R cos(70) * step in the plane
  // (WGS84 radius of the parallel, N cos(phi)).
  const double a = 6378137.0, e2 = 0.00669437999014;
  const double phi = 70.0 * std::numbers::pi / 180.0;
  const double parallel_radius =
      a * std::cos(phi) / std::sqrt(1.0 - e2 * std::sin(phi) * std::sin(phi));
  const double step = 0.01;
  const double plane =
      (projection.forward(10.0 + step, 70.0) - projection.forward(10.0, 70.0)).norm();
  EXPECT_NEAR(plane / (parallel_radius * step * std::numbers::pi / 180.0), 1.0, 1e-6);
}

TEST(Projection, InverseRoundTrips) {
  const MapProjection projection;
  for (double lon = -180.0; lon < 180.0; lon += 37.0) {
    for (double lat = 60.0; lat < 90.0; lat += 7.3) {
      const LonLat back = projection.inverse(projection.forward(lon, lat));
      EXPECT_NEAR(back.lat_deg, lat, 1e-9);
      EXPECT_NEAR(std::remainder(back.lon_deg - lon, 360.0), 0.0, 1e-9);
    }
  }
}

TEST(Projection, RotationMatchesFiniteDifferencesOfTheProjection) {
  const MapProjection projection;
  const double h = 1e-5;  // degrees
  double worst = 0.0;
  for (double lon = -180.0; lon < 180.0; lon += 15.0) {
    for (double lat = 62.0; lat < 89.6; lat += 3.0) {
      // Plane directions of unit east and unit north by finite differences.
      Eigen::Vector2d east = projection.forward(lon + h, lat) - projection.forward(lon - h, lat);
      Eigen::Vector2d north = projection.forward(lon, lat + h) - projection.forward(lon, lat - h);
      east.normalize();
      north.normalize();
      const Eigen::Vector2d e = projection.eastNorthToGrid({1.0, 0.0}, lon, lat);
      const Eigen::Vector2d n = projection.eastNorthToGrid({0.0, 1.0}, lon, lat);
      worst = std::max({worst, (e - east).norm(), (n - north).norm()});
      // The finite-difference angle agrees with the analytic one, lon - lon_0 = lon + 45 deg.
      EXPECT_NEAR(std::remainder(projection.gridRotationAngle(lon, lat) -
                                     (lon + 45.0) * std::numbers::pi / 180.0,
                                 2.0 * std::numbers::pi),
                  0.0, 1e-6);
      // Round trip.
      const Eigen::Vector2d v(0.13, -0.07);  // m/s
      EXPECT_NEAR(
          (projection.gridToEastNorth(projection.eastNorthToGrid(v, lon, lat), lon, lat) - v)
              .norm(),
          0.0, 1e-15);
    }
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace seaice
