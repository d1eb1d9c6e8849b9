#pragma once
// Forcing fields: wind and ocean current as functions of position and time (paper section 2,
// "Forcings": "The winds and currents are linearly interpolated to cell locations").
//
// One interface; implementations chosen by name in the scene (`forcing.wind.type`,
// `forcing.current.type`): uniform fields, the analytic fields of the idealized benchmark scenes,
// and gridded NetCDF fields for real scenes.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/inputs/gridded_field.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

class VectorField {
 public:
  virtual ~VectorField() = default;
  virtual std::string name() const = 0;
  // Field value (m/s, model-plane components) at position (x, y) (m) and time t (s since the
  // scene start).
  virtual Eigen::Vector2d at(double x, double y, double t) const = 0;
  // True when the field does not depend on time (lets the model skip re-evaluation).
  virtual bool isSteady() const { return false; }
  // Throws std::runtime_error naming the source if the field has no data for [t_begin, t_end]
  // (s since the scene start); the model calls it before every full step.
  virtual void checkCoverage(double /*t_begin*/, double /*t_end*/) const {}
  // False when at() must not be called from several threads at once (the model then samples the
  // field serially).
  virtual bool isThreadSafe() const { return true; }
};

// The sum of two fields, a(x, t) + b(x, t): a scene's field plus an estimated correction.
class SumField final : public VectorField {
 public:
  SumField(std::shared_ptr<const VectorField> a, std::shared_ptr<const VectorField> b);
  std::string name() const override { return a_->name() + "+" + b_->name(); }
  Eigen::Vector2d at(double x, double y, double t) const override {
    return a_->at(x, y, t) + b_->at(x, y, t);
  }
  bool isSteady() const override { return a_->isSteady() && b_->isSteady(); }
  void checkCoverage(double t_begin, double t_end) const override {
    a_->checkCoverage(t_begin, t_end);
    b_->checkCoverage(t_begin, t_end);
  }
  bool isThreadSafe() const override { return a_->isThreadSafe() && b_->isThreadSafe(); }

 private:
  std::shared_ptr<const VectorField> a_, b_;
};

class UniformField final : public VectorField {
 public:
  UniformField(double u /* m/s */, double v /* m/s */) : value_(u, v) {}
  std::string name() const override { return "uniform"; }
  Eigen::Vector2d at(double, double, double) const override { return value_; }
  bool isSteady() const override { return true; }

 private:
  Eigen::Vector2d value_;  // m/s
};

// Hunke (2001) box test as in CICE's `box2001` configuration: on a square of side L with grid index
// i = x / dx + 1/2 (dx = 16 km, L = 80 dx), wind
//   u = 5 + (sin(2 pi t / T) - 3) sin(2 pi i / 80) sin(pi j / 80),
//   v = 5 + (sin(2 pi t / T) - 3) sin(pi i / 80) sin(2 pi j / 80)   (m/s),
// and ocean current u = 0.2 j/80 - 0.1, v = -0.2 i/80 + 0.1 (m/s). x, y measured from the box's
// south-west corner (the domain's x_min, y_min).
class Hunke2001Wind final : public VectorField {
 public:
  Hunke2001Wind(double x0, double y0, double side /* m */, double period /* s */)
      : x0_(x0), y0_(y0), side_(side), period_(period) {}
  std::string name() const override { return "hunke2001"; }
  Eigen::Vector2d at(double x, double y, double t) const override;

 private:
  double x0_, y0_, side_, period_;
};

class Hunke2001Current final : public VectorField {
 public:
  Hunke2001Current(double x0, double y0, double side /* m */) : x0_(x0), y0_(y0), side_(side) {}
  std::string name() const override { return "hunke2001"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  bool isSteady() const override { return true; }

 private:
  double x0_, y0_, side_;
};

// Mehlmann et al. (2021, GMD 14, 6613-6639), section 4.1: a cyclone crossing a 512 km box.
// Centre m(t) moves from the box centre along the diagonal at 51.2 km/day; the wind
//   U = s(r) R(omega) (m - r)   with   s(r) = amplitude/(100 km e^{-1}) ... see forcing.cc
// is rotated by omega = 72 degrees (convergent) and decays as exp(-r / 100 km).
class Mehlmann2021Wind final : public VectorField {
 public:
  Mehlmann2021Wind(double x0, double y0, double side /* m */, double amplitude /* m/s */)
      : x0_(x0), y0_(y0), side_(side), amplitude_(amplitude) {}
  std::string name() const override { return "mehlmann2021"; }
  Eigen::Vector2d at(double x, double y, double t) const override;

 private:
  double x0_, y0_, side_, amplitude_;
};

class Mehlmann2021Current final : public VectorField {
 public:
  Mehlmann2021Current(double x0, double y0, double side /* m */) : x0_(x0), y0_(y0), side_(side) {}
  std::string name() const override { return "mehlmann2021"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  bool isSteady() const override { return true; }

 private:
  double x0_, y0_, side_;
};

// A documented analytic stand-in for the Arctic's mean surface circulation, for scenes where no
// real current field exists (none does here): the anticyclonic Beaufort Gyre and the Transpolar
// Drift.
//  - Gyre: clockwise rotation about (150 W, 75 N) with speed V_g (r/R) e^{1 - r/R}, R = 400 km
//    (peak V_g at R; V_g = 3 cm/s by default);
//  - Drift: a jet from (140 E, 78 N) across the pole to Fram Strait (0 E, 80 N), speed V_t along
//  its
//    axis times exp(-(d/W)^2), W = 300 km, d the distance from the axis, tapered to zero over 300
//    km beyond its two ends (V_t = 2 cm/s by default).
// Magnitudes are representative of the observed mean surface circulation (a few cm/s), not fitted
// to any data set. Steady. Components in the model plane.
class ArcticCirculationCurrent final : public VectorField {
 public:
  ArcticCirculationCurrent(const MapProjection& plane, double gyre_speed /* m/s */,
                           double drift_speed /* m/s */);
  std::string name() const override { return "arctic-circulation"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  bool isSteady() const override { return true; }

 private:
  Point2 gyre_centre_;               // m
  Point2 drift_start_, drift_end_;   // m
  double gyre_speed_, drift_speed_;  // m/s
};

// A CF-NetCDF gridded field (GriddedVectorField: bilinear in space, linear in time, rotated to the
// model plane), times measured from the scene start. Before the first and after the last time of
// the file the field is held at its end values for up to half a record interval (daily means are
// stamped at noon, so the first and last half day of their range are covered); further out it is
// an error naming the file.
class GriddedForcingField final : public VectorField {
 public:
  GriddedForcingField(const VectorForcingParameters& parameters, const std::string& start_date,
                      const MapProjection& plane);
  ~GriddedForcingField() override;
  std::string name() const override { return "gridded"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  void checkCoverage(double t_begin, double t_end) const override;
  // Grids in the model plane's own CRS are sampled without PROJ; others through MapProjection,
  // which gives each thread its own PROJ context, so sampling is thread-safe either way.

 private:
  std::unique_ptr<GriddedVectorField> field_;
  double scale_;         // 1
  double first_, last_;  // s since the scene start
  double tolerance_;     // s, how far beyond the ends values are held
  std::string path_;
};

// Builds the scene's wind or current field; throws SceneError for an unknown type. `plane` is
// needed for gridded fields.
std::unique_ptr<VectorField> makeWindField(const Scene& scene,
                                           const MapProjection* plane = nullptr);
std::unique_ptr<VectorField> makeCurrentField(const Scene& scene,
                                              const MapProjection* plane = nullptr);

}  // namespace seaice
