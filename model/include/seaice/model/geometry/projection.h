#pragma once
// Map projection between geographic coordinates (degrees, WGS84) and the model plane (m), through
// PROJ. The pan-Arctic scene's plane is NSIDC polar stereographic north, EPSG:3413 (true scale at
// 70 N, central meridian 45 W); any projected CRS PROJ knows can be named instead.
//
// Vector rotation. A vector given by east/north components at a point (wind, ice velocity) has grid
// components rotated by the angle between grid north (+y) and true north at that point. That angle
// is derived here from the projection itself: the local north direction is the derivative of
// forward() along the meridian (central differences, 1e-4 degree), east is north turned clockwise
// by 90 degrees (EPSG:3413 is conformal, so the two are orthogonal in the plane). For polar
// stereographic north with central meridian lon_0 the angle is lon - lon_0, which the tests check.
//
// Threads: PROJ contexts are not thread-safe, so a MapProjection gives each thread its own: the
// thread that built it uses the instance's PJ_CONTEXT and PJ, and any other thread a context and
// transformation for the same CRS of its own, built on first use (a few ms) and kept for the
// thread's life. One instance may therefore be used from any number of threads at once.
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "seaice/model/geometry/geometry.h"

typedef struct PJconsts PJ;  // PROJ's transformation object (proj.h)

namespace seaice {

struct LonLat {
  double lon_deg = 0.0;  // degrees east
  double lat_deg = 0.0;  // degrees north
};

class MapProjection {
 public:
  // target_crs: anything proj_create_crs_to_crs accepts ("EPSG:3413", a PROJ string, WKT). The
  // source is always EPSG:4326 with axes normalised to lon, lat. Throws std::invalid_argument
  // naming the CRS when PROJ cannot build the transformation.
  explicit MapProjection(const std::string& target_crs = "EPSG:3413");
  MapProjection(const MapProjection& other);
  MapProjection& operator=(const MapProjection& other);
  MapProjection(MapProjection&&) noexcept;
  MapProjection& operator=(MapProjection&&) noexcept;
  ~MapProjection();

  const std::string& crs() const { return crs_; }

  // Throws std::runtime_error naming the point when PROJ fails (non-finite result).
  Point2 forward(double lon_deg, double lat_deg) const;  // m
  Point2 forward(const LonLat& lon_lat) const { return forward(lon_lat.lon_deg, lon_lat.lat_deg); }
  LonLat inverse(const Point2& xy /* m */) const;
  std::vector<Point2> forward(const std::vector<LonLat>& lon_lat) const;
  std::vector<LonLat> inverse(const std::vector<Point2>& xy) const;

  // Angle (rad) from true north to grid north at the point, counter-clockwise positive: a vector
  // with east/north components (e, n) has grid components R(angle) (e, n).
  double gridRotationAngle(double lon_deg, double lat_deg) const;  // rad
  Eigen::Vector2d eastNorthToGrid(const Eigen::Vector2d& east_north, double lon_deg,
                                  double lat_deg) const;
  Eigen::Vector2d gridToEastNorth(const Eigen::Vector2d& grid, double lon_deg,
                                  double lat_deg) const;

  // Coriolis parameter f = 2 Omega sin(lat).
  static constexpr double kEarthRotationRate = 7.2921e-5;  // 1/s
  static double coriolisParameter(double lat_deg);         // 1/s

 private:
  struct Impl;
  PJ* transform() const;  // the calling thread's transformation
  std::string crs_;
  std::unique_ptr<Impl> impl_;
  std::thread::id owner_;  // the thread that uses impl_
};

}  // namespace seaice
