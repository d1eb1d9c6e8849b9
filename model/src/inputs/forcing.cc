#include "seaice/model/inputs/forcing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace seaice {

SumField::SumField(std::shared_ptr<const VectorField> a, std::shared_ptr<const VectorField> b)
    : a_(std::move(a)), b_(std::move(b)) {
  if (!a_ || !b_) throw std::invalid_argument("SumField: null field");
}

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kHunkeCells = 80.0;  // grid cells across the box in CICE's box2001
}  // namespace

Eigen::Vector2d Hunke2001Wind::at(double x, double y, double t) const {
  // Continuous grid indices such that cell centres (i - 1/2) dx map back to integer i.
  const double i = (x - x0_) / side_ * kHunkeCells + 0.5;
  const double j = (y - y0_) / side_ * kHunkeCells + 0.5;
  const double temporal = std::sin(2.0 * kPi * t / period_) - 3.0;
  return {5.0 + temporal * std::sin(2.0 * kPi * i / kHunkeCells) * std::sin(kPi * j / kHunkeCells),
          5.0 + temporal * std::sin(kPi * i / kHunkeCells) * std::sin(2.0 * kPi * j / kHunkeCells)};
}

Eigen::Vector2d Hunke2001Current::at(double x, double y, double) const {
  const double i = (x - x0_) / side_ * kHunkeCells + 0.5;
  const double j = (y - y0_) / side_ * kHunkeCells + 0.5;
  return {0.2 * j / kHunkeCells - 0.1, -0.2 * i / kHunkeCells + 0.1};
}

Eigen::Vector2d Mehlmann2021Wind::at(double x, double y, double t) const {
  constexpr double kDecayLength = 100.0e3;               // m
  constexpr double kCentreSpeed = 51.2e3 / 86400.0;      // m/s, per coordinate
  constexpr double kRotation = 72.0 * kPi / 180.0;       // rad, convergent rotation
  const double centre = 0.5 * side_ + kCentreSpeed * t;  // m, from the south-west corner
  const double dx = (x - x0_) - centre;
  const double dy = (y - y0_) - centre;
  const double r = std::hypot(dx, dy);
  // |U| = amplitude (r / R) e^{1 - r/R}: peak `amplitude` at r = R.
  const double scale = amplitude_ * std::exp(1.0 - r / kDecayLength) / kDecayLength;
  return {-scale * (std::cos(kRotation) * dx + std::sin(kRotation) * dy),
          -scale * (-std::sin(kRotation) * dx + std::cos(kRotation) * dy)};
}

Eigen::Vector2d Mehlmann2021Current::at(double x, double y, double) const {
  const double xr = (x - x0_) / side_;
  const double yr = (y - y0_) / side_;
  return {0.01 * (2.0 * yr - 1.0), 0.01 * (1.0 - 2.0 * xr)};
}

ArcticCirculationCurrent::ArcticCirculationCurrent(const MapProjection& plane, double gyre_speed,
                                                   double drift_speed)
    : gyre_centre_(plane.forward(-150.0, 75.0)),
      drift_start_(plane.forward(140.0, 78.0)),
      drift_end_(plane.forward(0.0, 80.0)),
      gyre_speed_(gyre_speed),
      drift_speed_(drift_speed) {}

Eigen::Vector2d ArcticCirculationCurrent::at(double x, double y, double) const {
  constexpr double kGyreRadius = 400.0e3;  // m
  constexpr double kDriftWidth = 300.0e3;  // m
  const Point2 p(x, y);
  // Gyre: clockwise (anticyclonic) rotation, -k x (p - c).
  const Point2 r = p - gyre_centre_;
  const double scale = gyre_speed_ * std::exp(1.0 - r.norm() / kGyreRadius) / kGyreRadius;
  Eigen::Vector2d velocity(scale * r.y(), -scale * r.x());
  // Drift: along the axis, Gaussian across it, tapered beyond the ends.
  const Point2 axis = drift_end_ - drift_start_;
  const double length = axis.norm();
  const Point2 along = axis / length;
  const double s = (p - drift_start_).dot(along);  // m along the axis
  const double d =
      std::abs(along.x() * (p - drift_start_).y() - along.y() * (p - drift_start_).x());
  const double beyond = s < 0.0 ? -s : (s > length ? s - length : 0.0);  // m
  const double taper = std::max(0.0, 1.0 - beyond / kDriftWidth);
  velocity += drift_speed_ * std::exp(-(d * d) / (kDriftWidth * kDriftWidth)) * taper * along;
  return velocity;
}

GriddedForcingField::GriddedForcingField(const VectorForcingParameters& parameters,
                                         const std::string& start_date, const MapProjection& plane)
    : scale_(parameters.scale), path_(parameters.file) {
  GriddedFieldSpec spec;
  spec.path = parameters.file;
  spec.variables = {parameters.u_variable, parameters.v_variable};
  spec.units = "m/s";
  spec.epoch = start_date + " 00:00:00";
  spec.grid_crs = parameters.grid_crs;
  field_ = std::make_unique<GriddedVectorField>(spec, plane);
  const auto& times = field_->times();
  if (times.empty()) {
    first_ = last_ = 0.0;
    tolerance_ = std::numeric_limits<double>::infinity();  // a steady field
  } else {
    first_ = times.front();
    last_ = times.back();
    tolerance_ = times.size() > 1 ? 0.5 * (last_ - first_) / double(times.size() - 1) : 43200.0;
  }
}

GriddedForcingField::~GriddedForcingField() = default;

void GriddedForcingField::checkCoverage(double t_begin, double t_end) const {
  if (t_begin < first_ - tolerance_ - 1e-6 || t_end > last_ + tolerance_ + 1e-6) {
    throw std::runtime_error("gridded forcing " + path_ + ": model times " +
                             std::to_string(t_begin) + " .. " + std::to_string(t_end) +
                             " s since the scene start are outside the file's " +
                             std::to_string(first_) + " .. " + std::to_string(last_) + " s");
  }
}

Eigen::Vector2d GriddedForcingField::at(double x, double y, double t) const {
  // Called from OpenMP loops, where an exception cannot propagate: a point outside the grid or a
  // missing value becomes NaN, which the integrator reports as a non-finite tendency.
  try {
    return scale_ * field_->at(Point2(x, y), std::clamp(t, first_, last_));
  } catch (const std::exception&) {
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }
}

namespace {
std::unique_ptr<VectorField> makeField(const Scene& scene, const VectorForcingParameters& f,
                                       bool wind, const MapProjection* plane) {
  if (f.type == "gridded") {
    if (plane == nullptr) {
      throw SceneError(std::string(wind ? "forcing.wind" : "forcing.current") +
                       ".type = \"gridded\" needs a map-projected domain (domain.type = "
                       "\"coastline\")");
    }
    return std::make_unique<GriddedForcingField>(f, scene.info.start_date, *plane);
  }
  if (f.type == "arctic-circulation") {
    if (wind || plane == nullptr) {
      throw SceneError(
          "forcing.current.type = \"arctic-circulation\" is an ocean current for "
          "map-projected (domain.type = \"coastline\") scenes");
    }
    return std::make_unique<ArcticCirculationCurrent>(*plane, f.gyre_speed, f.drift_speed);
  }
  const auto& d = scene.frame;  // analytic fields' origin and side (scene.h)
  const double side = d.side;
  if (f.type == "zero") return std::make_unique<UniformField>(0.0, 0.0);
  if (f.type == "uniform") return std::make_unique<UniformField>(f.u, f.v);
  if (f.type == "hunke2001") {
    if (wind) return std::make_unique<Hunke2001Wind>(d.x0, d.y0, side, f.period);
    return std::make_unique<Hunke2001Current>(d.x0, d.y0, side);
  }
  if (f.type == "mehlmann2021") {
    if (wind) return std::make_unique<Mehlmann2021Wind>(d.x0, d.y0, side, f.amplitude);
    return std::make_unique<Mehlmann2021Current>(d.x0, d.y0, side);
  }
  throw SceneError(std::string(wind ? "forcing.wind.type" : "forcing.current.type") + " = \"" +
                   f.type + "\" is not available for this scene");
}
}  // namespace

std::unique_ptr<VectorField> makeWindField(const Scene& scene, const MapProjection* plane) {
  return makeField(scene, scene.wind, true, plane);
}
std::unique_ptr<VectorField> makeCurrentField(const Scene& scene, const MapProjection* plane) {
  return makeField(scene, scene.current, false, plane);
}

}  // namespace seaice
