#pragma once
// Gridded forcing fields from CF-NetCDF files (winds, pressure, thickness, ...), read whole into
// memory at construction and sampled at model-plane points and model times.
//
// Grids: 1-D longitude/latitude coordinate variables (a global longitude axis wraps), or 1-D
// projected x/y coordinates (m or km) in a CRS the caller names. Axes may ascend or descend.
// Variable dimensions: x, y, optionally time (CF "<unit> since <date>", unit second/minute/hour/day
// in singular or plural, calendar standard/gregorian/proleptic_gregorian or absent) and any number
// of dimensions of length 1. Axes are found by name (when the caller gives it) or by CF attributes
// (units degrees_east/degrees_north, axis X/Y/T, units containing " since ").
// Values: _FillValue, missing_value and valid_min/valid_max/valid_range mark missing data (NaN);
// scale_factor/add_offset are applied; the file's units are converted to the caller's SI units
// (m/s, Pa, m, K, 1) or refused.
// Interpolation: bilinear in the grid's own coordinates (lon/lat degrees or x/y), linear in time;
// vectors are interpolated component-wise in the file's frame (east/north on lon/lat grids, grid
// axes on projected grids), then rotated to the model plane at the point.
// Errors (std::runtime_error) name the file and variable: file unreadable or truncated, variable or
// axis missing, unknown units or calendar, a time outside the file, a point outside a regional
// grid, and NaN (missing data) in the field at the requested point.
//
// Threads: sampling is const and safe from many threads at once (MapProjection gives each thread
// its own PROJ context; nothing is cached on use).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/projection.h"

namespace seaice {

// Seconds since 1970-01-01 00:00:00 UTC of "YYYY-MM-DD[ T]hh[:mm[:ss[.s]]][Z| UTC]" (proleptic
// Gregorian calendar). Throws std::invalid_argument naming the text.
double parseUtcTime(const std::string& text);  // s

struct GriddedFieldSpec {
  std::string path;
  std::vector<std::string> variables;         // one name (scalar) or two (vector: x/east, y/north)
  std::string units = "m/s";                  // wanted SI units: "m/s", "Pa", "m", "K" or "1"
  std::string epoch = "1970-01-01 00:00:00";  // the caller's time zero (scene start), UTC
  std::string x_axis, y_axis, time_axis;      // coordinate names; empty: found from CF attributes
  std::string grid_crs;  // empty: a lon/lat grid; else the CRS of a projected x/y grid
  bool IsValid(std::string* error) const;
};

class GriddedField;  // shared reader, in gridded_field.cc

class GriddedScalarField {
 public:
  GriddedScalarField(const GriddedFieldSpec& spec, const MapProjection& plane);
  ~GriddedScalarField();
  GriddedScalarField(GriddedScalarField&&) noexcept;
  GriddedScalarField& operator=(GriddedScalarField&&) noexcept;

  // Value in spec.units at a plane point (m) and time (s since spec.epoch); throws as above.
  double at(const Point2& xy, double time) const;
  // Times of the file's records (s since spec.epoch); empty for a field without a time axis.
  const std::vector<double>& times() const;

 private:
  std::unique_ptr<GriddedField> field_;
};

class GriddedVectorField {
 public:
  GriddedVectorField(const GriddedFieldSpec& spec, const MapProjection& plane);
  ~GriddedVectorField();
  GriddedVectorField(GriddedVectorField&&) noexcept;
  GriddedVectorField& operator=(GriddedVectorField&&) noexcept;

  // Vector in model-plane grid components (spec.units) at a plane point (m) and time (s).
  Eigen::Vector2d at(const Point2& xy, double time) const;
  const std::vector<double>& times() const;

 private:
  std::unique_ptr<GriddedField> field_;
};

}  // namespace seaice
