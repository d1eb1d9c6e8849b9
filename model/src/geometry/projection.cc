#include "seaice/model/geometry/projection.h"

#include <proj.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

namespace seaice {

struct MapProjection::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* transform = nullptr;  // EPSG:4326 (lon, lat after normalisation) -> target CRS

  explicit Impl(const std::string& crs) {
    context = proj_context_create();
    if (context == nullptr) throw std::runtime_error("MapProjection: proj_context_create failed");
    PJ* raw = proj_create_crs_to_crs(context, "EPSG:4326", crs.c_str(), nullptr);
    if (raw == nullptr) {
      const std::string message = proj_context_errno_string(context, proj_context_errno(context));
      proj_context_destroy(context);
      throw std::invalid_argument("MapProjection: PROJ cannot build EPSG:4326 -> '" + crs +
                                  "': " + message);
    }
    // EPSG:4326 is latitude-first; normalising makes the input (lon, lat) in degrees.
    transform = proj_normalize_for_visualization(context, raw);
    proj_destroy(raw);
    if (transform == nullptr) {
      proj_context_destroy(context);
      throw std::invalid_argument("MapProjection: cannot normalise axis order for '" + crs + "'");
    }
  }
  ~Impl() {
    proj_destroy(transform);
    proj_context_destroy(context);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

MapProjection::MapProjection(const std::string& target_crs)
    : crs_(target_crs),
      impl_(std::make_unique<Impl>(target_crs)),
      owner_(std::this_thread::get_id()) {}
MapProjection::MapProjection(const MapProjection& other)
    : crs_(other.crs_),
      impl_(std::make_unique<Impl>(other.crs_)),
      owner_(std::this_thread::get_id()) {}
MapProjection& MapProjection::operator=(const MapProjection& other) {
  if (this != &other) {
    impl_ = std::make_unique<Impl>(other.crs_);
    crs_ = other.crs_;
    owner_ = std::this_thread::get_id();
  }
  return *this;
}
MapProjection::MapProjection(MapProjection&&) noexcept = default;
MapProjection& MapProjection::operator=(MapProjection&&) noexcept = default;
MapProjection::~MapProjection() = default;

// The thread that built this instance uses its own context; every other thread uses a context of
// its own for the same CRS, built on its first use and kept until the thread ends. The result of a
// transformation does not depend on the context, so which one serves a call changes no number.
PJ* MapProjection::transform() const {
  if (std::this_thread::get_id() == owner_) return impl_->transform;
  thread_local std::unordered_map<std::string, std::unique_ptr<Impl>> per_thread;
  std::unique_ptr<Impl>& own = per_thread[crs_];
  if (!own) own = std::make_unique<Impl>(crs_);
  return own->transform;
}

Point2 MapProjection::forward(double lon_deg, double lat_deg) const {
  PJ_COORD out = proj_trans(transform(), PJ_FWD, proj_coord(lon_deg, lat_deg, 0, 0));
  if (!std::isfinite(out.xy.x) || !std::isfinite(out.xy.y)) {
    std::ostringstream message;
    message << "MapProjection(" << crs_ << ")::forward failed at lon " << lon_deg << ", lat "
            << lat_deg;
    throw std::runtime_error(message.str());
  }
  return {out.xy.x, out.xy.y};
}

LonLat MapProjection::inverse(const Point2& xy) const {
  PJ_COORD out = proj_trans(transform(), PJ_INV, proj_coord(xy.x(), xy.y(), 0, 0));
  if (!std::isfinite(out.lp.lam) || !std::isfinite(out.lp.phi)) {
    std::ostringstream message;
    message << "MapProjection(" << crs_ << ")::inverse failed at x " << xy.x() << " m, y " << xy.y()
            << " m";
    throw std::runtime_error(message.str());
  }
  return {out.lp.lam, out.lp.phi};
}

std::vector<Point2> MapProjection::forward(const std::vector<LonLat>& lon_lat) const {
  std::vector<double> x(lon_lat.size()), y(lon_lat.size());
  for (size_t i = 0; i < lon_lat.size(); ++i) {
    x[i] = lon_lat[i].lon_deg;
    y[i] = lon_lat[i].lat_deg;
  }
  proj_trans_generic(transform(), PJ_FWD, x.data(), sizeof(double), x.size(), y.data(),
                     sizeof(double), y.size(), nullptr, 0, 0, nullptr, 0, 0);
  std::vector<Point2> out(lon_lat.size());
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      return std::vector<Point2>{forward(lon_lat[i])};  // throws with the point named
    }
    out[i] = {x[i], y[i]};
  }
  return out;
}

std::vector<LonLat> MapProjection::inverse(const std::vector<Point2>& xy) const {
  std::vector<double> x(xy.size()), y(xy.size());
  for (size_t i = 0; i < xy.size(); ++i) {
    x[i] = xy[i].x();
    y[i] = xy[i].y();
  }
  proj_trans_generic(transform(), PJ_INV, x.data(), sizeof(double), x.size(), y.data(),
                     sizeof(double), y.size(), nullptr, 0, 0, nullptr, 0, 0);
  std::vector<LonLat> out(xy.size());
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      return std::vector<LonLat>{inverse(xy[i])};  // throws with the point named
    }
    out[i] = {x[i], y[i]};
  }
  return out;
}

double MapProjection::gridRotationAngle(double lon_deg, double lat_deg) const {
  // North direction in the plane from the derivative along the meridian; one-sided at the poles.
  constexpr double kStep = 1e-4;  // degrees
  const double lat_high = std::min(lat_deg + kStep, 90.0);
  const double lat_low = std::max(lat_deg - kStep, -90.0);
  const Point2 north = forward(lon_deg, lat_high) - forward(lon_deg, lat_low);  // m
  // Grid north (0, 1) rotated by -angle is true north: north = (-sin(angle), cos(angle)).
  return std::atan2(-north.x(), north.y());
}

Eigen::Vector2d MapProjection::eastNorthToGrid(const Eigen::Vector2d& east_north, double lon_deg,
                                               double lat_deg) const {
  const double angle = gridRotationAngle(lon_deg, lat_deg);  // rad
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * east_north.x() - s * east_north.y(), s * east_north.x() + c * east_north.y()};
}

Eigen::Vector2d MapProjection::gridToEastNorth(const Eigen::Vector2d& grid, double lon_deg,
                                               double lat_deg) const {
  const double angle = gridRotationAngle(lon_deg, lat_deg);  // rad
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * grid.x() + s * grid.y(), -s * grid.x() + c * grid.y()};
}

double MapProjection::coriolisParameter(double lat_deg) {
  return 2.0 * kEarthRotationRate * std::sin(lat_deg * std::numbers::pi / 180.0);
}

}  // namespace seaice
