#include "seaice/model/inputs/gridded_field.h"
#include "seaice/model/io/text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/time_utils.h"

namespace seaice {

namespace {

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

struct UnitConversion {
  double factor = 1.0;
  double offset = 0.0;  // SI = factor * file + offset
};

// Conversion from a file's units to the wanted SI units; nullopt when unknown.
std::optional<UnitConversion> unitConversion(const std::string& file_units, const std::string& si) {
  std::string u = lower(trimWhitespace(file_units));
  static const std::map<std::string, std::map<std::string, UnitConversion>> table = {
      {"m/s",
       {{"m/s", {1, 0}},
        {"m s-1", {1, 0}},
        {"m s^-1", {1, 0}},
        {"m s**-1", {1, 0}},
        {"m.s-1", {1, 0}},
        {"m/sec", {1, 0}},
        {"meter/second", {1, 0}},
        {"meters/second", {1, 0}},
        {"meters per second", {1, 0}},
        {"cm/s", {0.01, 0}},
        {"cm s-1", {0.01, 0}}}},
      {"pa",
       {{"pa", {1, 0}},
        {"hpa", {100, 0}},
        {"mb", {100, 0}},
        {"mbar", {100, 0}},
        {"millibar", {100, 0}},
        {"millibars", {100, 0}}}},
      {"m",
       {{"m", {1, 0}},
        {"meter", {1, 0}},
        {"meters", {1, 0}},
        {"metre", {1, 0}},
        {"metres", {1, 0}},
        {"cm", {0.01, 0}}}},
      {"k",
       {{"k", {1, 0}},
        {"degk", {1, 0}},
        {"kelvin", {1, 0}},
        {"degc", {1, 273.15}},
        {"celsius", {1, 273.15}},
        {"degrees_c", {1, 273.15}},
        {"c", {1, 273.15}}}},
      {"1",
       {{"1", {1, 0}},
        {"", {1, 0}},
        {"fraction", {1, 0}},
        {"%", {0.01, 0}},
        {"percent", {0.01, 0}}}},
  };
  const auto wanted = table.find(lower(si));
  if (wanted == table.end()) return std::nullopt;
  const auto found = wanted->second.find(u);
  if (found == wanted->second.end()) return std::nullopt;
  return found->second;
}

// netCDF-3 files cut short open without complaint and read zeros past the end, so compare the
// file's size with the least its header promises: every variable's data, all records included.
void checkNotTruncated(const netcdf::File& file) {
  const netcdf::Format format = file.format();
  if (format != netcdf::Format::kClassic && format != netcdf::Format::k64BitOffset &&
      format != netcdf::Format::kCdf5) {
    return;  // HDF5-based files fail to open or read when truncated
  }
  unsigned long long needed = 0;  // bytes
  for (const netcdf::Variable& variable : file.variables())
    needed += static_cast<unsigned long long>(variable.size()) * file.typeSize(variable.type());
  std::error_code error;
  const auto size = std::filesystem::file_size(file.path(), error);
  if (!error && size < needed) {
    throw std::runtime_error("gridded field: " + file.path() +
                             " is truncated: " + std::to_string(size) +
                             " bytes, its header describes at least " + std::to_string(needed));
  }
}

struct Axis {
  std::vector<double> values;  // ascending after construction
  bool reversed = false;       // file order was descending
  bool periodic = false;       // a global longitude axis
  std::string name;

  // Lower index and fraction of v in the axis; false when outside.
  bool locate(double v, size_t& i, double& fraction) const {
    const size_t n = values.size();
    if (periodic) {
      const double period = 360.0;
      v = values[0] + std::fmod(std::fmod(v - values[0], period) + period, period);
      if (v >= values[n - 1]) {  // between the last node and the first one, 360 on
        i = n - 1;
        fraction = (v - values[n - 1]) / (values[0] + period - values[n - 1]);
        return true;
      }
    }
    if (n == 1) {
      i = 0;
      fraction = 0.0;
      return v == values[0];
    }
    if (v < values[0] || v > values[n - 1]) return false;
    i = static_cast<size_t>(std::upper_bound(values.begin(), values.end(), v) - values.begin());
    i = std::min(std::max<size_t>(i, 1), n - 1) - 1;
    fraction = (v - values[i]) / (values[i + 1] - values[i]);
    return true;
  }
  size_t next(size_t i) const { return (i + 1 < values.size()) ? i + 1 : (periodic ? 0 : i); }
};

}  // namespace

bool GriddedFieldSpec::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (path.empty()) return fail("gridded field: empty path");
  if (variables.empty() || variables.size() > 2)
    return fail("gridded field " + path + ": give one variable (scalar) or two (vector)");
  if (!unitConversion(units, units))
    return fail("gridded field " + path + ": unknown SI units '" + units +
                "' (m/s, Pa, m, K or 1)");
  return true;
}

double parseUtcTime(const std::string& text) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
  char separator = 0;
  const std::string t = trimWhitespace(text);
  int used = 0;
  const int fields = std::sscanf(t.c_str(), "%d-%d-%d%n", &year, &month, &day, &used);
  if (fields < 3) throw std::invalid_argument("cannot parse date-time '" + text + "'");
  std::string rest = t.substr(static_cast<size_t>(used));
  if (!rest.empty()) {
    separator = rest[0];
    if (separator != ' ' && separator != 'T') {
      throw std::invalid_argument("cannot parse date-time '" + text + "'");
    }
    rest = trimWhitespace(rest.substr(1));
    int consumed = 0;
    if (!rest.empty() && std::isdigit(static_cast<unsigned char>(rest[0]))) {
      const int n = std::sscanf(rest.c_str(), "%d:%d:%lf%n", &hour, &minute, &second, &consumed);
      if (n < 3) {
        second = 0.0;
        if (std::sscanf(rest.c_str(), "%d:%d%n", &hour, &minute, &consumed) < 2) {
          minute = 0;
          if (std::sscanf(rest.c_str(), "%d%n", &hour, &consumed) < 1) consumed = 0;
        }
      }
      rest = trimWhitespace(rest.substr(static_cast<size_t>(consumed)));
    }
    if (!(rest.empty() || rest == "Z" || rest == "UTC" || rest == "utc" || rest == "+00:00" ||
          rest == "0")) {
      throw std::invalid_argument("date-time '" + text + "': unsupported time zone '" + rest + "'");
    }
  }
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour < 0 || hour > 24 || minute < 0 ||
      minute > 59 || second < 0 || second >= 61) {
    throw std::invalid_argument("date-time '" + text + "' out of range");
  }
  return static_cast<double>(daysFromCivil(static_cast<int>(year), static_cast<int>(month),
                                           static_cast<int>(day))) *
             86400.0 +
         hour * 3600.0 + minute * 60.0 + second;
}

class GriddedField {
 public:
  GriddedField(const GriddedFieldSpec& spec, const MapProjection& plane)
      : spec_(spec), plane_(plane) {
    std::string error;
    if (!spec.IsValid(&error)) throw std::invalid_argument(error);
    // A projected grid in the model plane's own CRS needs no projection at all: points and vector
    // components are used as they are (no PROJ call, so sampling is also safe from many threads).
    same_plane_ = !spec.grid_crs.empty() && spec.grid_crs == plane.crs();
    if (!spec.grid_crs.empty() && !same_plane_) grid_projection_.emplace(spec.grid_crs);
    const netcdf::File file(spec.path, netcdf::Mode::kRead, "gridded field: ");
    checkNotTruncated(file);
    for (const std::string& name : spec.variables) readVariable(file, name);
  }

  const std::vector<double>& times() const { return times_; }
  size_t components() const { return data_.size(); }

  // Interpolated components in the file's frame at xy (m) and time (s); also returns lon/lat.
  std::vector<double> sample(const Point2& xy, double time, LonLat& where) const {
    double gx, gy;
    if (same_plane_) {
      where = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      gx = xy.x() / length_unit_;
      gy = xy.y() / length_unit_;
    } else {
      where = plane_.inverse(xy);
      gx = where.lon_deg;
      gy = where.lat_deg;
    }
    if (grid_projection_) {
      const Point2 g = grid_projection_->forward(where) / length_unit_;
      gx = g.x();
      gy = g.y();
    }
    size_t i = 0, j = 0, k = 0;
    double fx = 0, fy = 0, ft = 0;
    if (!x_.locate(gx, i, fx) || !y_.locate(gy, j, fy)) {
      std::ostringstream message;
      message << "gridded field: " << spec_.path << ": variable " << spec_.variables[0]
              << ": point (x " << xy.x() << " m, y " << xy.y() << " m; lon " << where.lon_deg
              << ", lat " << where.lat_deg << ") outside the grid";
      throw std::runtime_error(message.str());
    }
    if (!times_.empty() && !time_.locate(time, k, ft)) {
      std::ostringstream message;
      message << "gridded field: " << spec_.path << ": variable " << spec_.variables[0] << ": time "
              << time << " s since " << spec_.epoch << " outside the file's " << times_.front()
              << " .. " << times_.back() << " s";
      throw std::runtime_error(message.str());
    }
    const size_t nx = x_.values.size(), ny = y_.values.size();
    const size_t i1 = x_.next(i), j1 = y_.next(j), k1 = times_.empty() ? 0 : time_.next(k);
    std::vector<double> out(data_.size(), 0.0);
    for (size_t c = 0; c < data_.size(); ++c) {
      double value = 0.0;
      for (int dt = 0; dt <= 1; ++dt) {
        const double wt = dt ? ft : 1.0 - ft;
        if (wt == 0.0 && dt == 1) continue;
        const size_t kk = dt ? k1 : k;
        for (int dy = 0; dy <= 1; ++dy) {
          const double wy = dy ? fy : 1.0 - fy;
          if (wy == 0.0 && dy == 1) continue;
          for (int dx = 0; dx <= 1; ++dx) {
            const double wx = dx ? fx : 1.0 - fx;
            if (wx == 0.0 && dx == 1) continue;
            const double node = data_[c][(kk * ny + (dy ? j1 : j)) * nx + (dx ? i1 : i)];
            if (wt * wy * wx == 0.0) continue;
            if (std::isnan(node)) {
              std::ostringstream message;
              message << "gridded field: " << spec_.path << ": variable " << spec_.variables[c]
                      << ": missing value (NaN) at lon " << where.lon_deg << ", lat "
                      << where.lat_deg << ", time " << time << " s";
              throw std::runtime_error(message.str());
            }
            value += wt * wy * wx * node;
          }
        }
      }
      out[c] = value;
    }
    return out;
  }

  Eigen::Vector2d toPlane(const Eigen::Vector2d& file_vector, const LonLat& where) const {
    if (same_plane_) return file_vector;  // already model-plane components
    Eigen::Vector2d east_north = file_vector;
    if (grid_projection_) {
      east_north = grid_projection_->gridToEastNorth(file_vector, where.lon_deg, where.lat_deg);
    }
    return plane_.eastNorthToGrid(east_north, where.lon_deg, where.lat_deg);
  }

 private:
  [[noreturn]] void fail(const std::string& variable, const std::string& what) const {
    throw std::runtime_error("gridded field: " + spec_.path + ": variable " + variable + ": " +
                             what);
  }

  enum class Role { kX, kY, kTime, kSingleton };

  Role classify(const netcdf::File& file, const std::string& variable, const std::string& dim_name,
                size_t length) const {
    if (!spec_.x_axis.empty() && dim_name == spec_.x_axis) return Role::kX;
    if (!spec_.y_axis.empty() && dim_name == spec_.y_axis) return Role::kY;
    if (!spec_.time_axis.empty() && dim_name == spec_.time_axis) return Role::kTime;
    if (const auto coordinate = file.variable(dim_name)) {
      const std::string units = lower(coordinate->text("units").value_or(""));
      const std::string axis = lower(coordinate->text("axis").value_or(""));
      if (units.find(" since ") != std::string::npos || axis == "t") return Role::kTime;
      if (spec_.grid_crs.empty()) {
        if (units.rfind("degree", 0) == 0 && (units.find("east") != std::string::npos ||
                                              units == "degrees_e" || units == "degree_e")) {
          return Role::kX;
        }
        if (units.rfind("degree", 0) == 0 && (units.find("north") != std::string::npos ||
                                              units == "degrees_n" || units == "degree_n")) {
          return Role::kY;
        }
      }
      if (axis == "x") return Role::kX;
      if (axis == "y") return Role::kY;
    }
    if (length == 1) return Role::kSingleton;
    fail(variable, "cannot tell what dimension '" + dim_name +
                       "' is (no CF units/axis); name it in the field's x/y/time axis settings");
  }

  Axis readAxis(const netcdf::File& file, const std::string& variable, const std::string& name) {
    const auto coordinate = file.variable(name);
    if (!coordinate) fail(variable, "coordinate variable '" + name + "' missing");
    Axis axis;
    axis.name = name;
    axis.values = coordinate->read<double>();
    if (axis.values.empty()) fail(variable, "coordinate '" + name + "' is empty");
    for (double v : axis.values)
      if (!std::isfinite(v)) fail(variable, "coordinate '" + name + "' holds a non-finite value");
    if (axis.values.size() > 1 && axis.values[1] < axis.values[0]) {
      std::reverse(axis.values.begin(), axis.values.end());
      axis.reversed = true;
    }
    for (size_t i = 1; i < axis.values.size(); ++i) {
      if (!(axis.values[i] > axis.values[i - 1]))
        fail(variable, "coordinate '" + name + "' is not strictly monotonic");
    }
    return axis;
  }

  void readTimeAxis(const netcdf::File& file, const std::string& variable,
                    const std::string& name) {
    time_ = readAxis(file, variable, name);
    const netcdf::Variable coordinate = *file.variable(name);
    const std::string units = coordinate.text("units").value_or("");
    const size_t since = lower(units).find(" since ");
    if (since == std::string::npos)
      fail(variable,
           "time axis '" + name + "' units '" + units + "' are not '<unit> since <date>'");
    const std::string unit = lower(trimWhitespace(units.substr(0, since)));
    double seconds = 0.0;  // s per file unit
    if (unit == "second" || unit == "seconds" || unit == "sec" || unit == "secs" || unit == "s") {
      seconds = 1.0;
    } else if (unit == "minute" || unit == "minutes" || unit == "min" || unit == "mins") {
      seconds = 60.0;
    } else if (unit == "hour" || unit == "hours" || unit == "hr" || unit == "hrs" || unit == "h") {
      seconds = 3600.0;
    } else if (unit == "day" || unit == "days" || unit == "d") {
      seconds = 86400.0;
    } else {
      fail(variable,
           "time axis '" + name + "': unknown time unit '" + unit + "' in '" + units + "'");
    }
    const std::string calendar =
        lower(trimWhitespace(coordinate.text("calendar").value_or("standard")));
    if (calendar != "standard" && calendar != "gregorian" && calendar != "proleptic_gregorian") {
      fail(variable, "time axis '" + name + "': unsupported calendar '" + calendar +
                         "' (standard, gregorian or proleptic_gregorian)");
    }
    double origin = 0.0;  // s since 1970
    try {
      origin = parseUtcTime(units.substr(since + 7));
    } catch (const std::invalid_argument& error) {
      fail(variable, "time axis '" + name + "': " + error.what());
    }
    const double shift = origin - parseUtcTime(spec_.epoch);  // s
    for (double& t : time_.values) t = t * seconds + shift;
    times_ = time_.values;
  }

  void readVariable(const netcdf::File& file, const std::string& name) {
    const auto id = file.variable(name);
    if (!id) fail(name, "not found in the file");
    const std::vector<netcdf::Dimension> shape = id->dimensions();
    const int dims = static_cast<int>(shape.size());
    std::vector<Role> roles(dims);
    std::vector<size_t> lengths(dims);
    std::vector<std::string> dim_names(dims);
    int x_dim = -1, y_dim = -1, t_dim = -1;
    for (int d = 0; d < dims; ++d) {
      lengths[d] = shape[d].length;
      dim_names[d] = shape[d].name;
      roles[d] = classify(file, name, dim_names[d], lengths[d]);
      int& slot = roles[d] == Role::kX      ? x_dim
                  : roles[d] == Role::kY    ? y_dim
                  : roles[d] == Role::kTime ? t_dim
                                            : ignored_dimension_slot_;
      if (roles[d] != Role::kSingleton && slot >= 0)
        fail(name, "two dimensions play the same role ('" + dim_names[slot] + "', '" +
                       dim_names[d] + "')");
      slot = d;
    }
    if (x_dim < 0 || y_dim < 0) fail(name, "needs an x (longitude) and a y (latitude) dimension");
    if (data_.empty()) {
      x_ = readAxis(file, name, dim_names[x_dim]);
      y_ = readAxis(file, name, dim_names[y_dim]);
      if (grid_projection_ || same_plane_) {
        const std::string units =
            lower(trimWhitespace(file.variable(dim_names[x_dim])->text("units").value_or("m")));
        if (units == "km" || units == "kilometers" || units == "kilometres") {
          length_unit_ = 1000.0;
        } else if (units != "m" && units != "meter" && units != "meters" && units != "metre" &&
                   units != "metres") {
          fail(name, "projected x axis '" + dim_names[x_dim] + "' has units '" + units +
                         "' (m or km expected)");
        }
      } else {
        const double span = x_.values.back() - x_.values.front();
        const double step = x_.values.size() > 1 ? span / (x_.values.size() - 1) : 0.0;
        x_.periodic = x_.values.size() > 2 && std::abs(span + step - 360.0) < 1e-6 * 360.0;
      }
      if (t_dim >= 0) readTimeAxis(file, name, dim_names[t_dim]);
    } else if (x_.values.size() != lengths[x_dim] || y_.values.size() != lengths[y_dim] ||
               times_.size() != (t_dim >= 0 ? lengths[t_dim] : 0)) {
      fail(name, "grid differs from that of " + spec_.variables[0]);
    }

    const std::string units = id->text("units").value_or("");
    const auto conversion = unitConversion(units, spec_.units);
    if (!conversion) fail(name, "unknown units '" + units + "' (wanted " + spec_.units + ")");

    std::vector<double> raw = id->read<double>();
    std::vector<double> missing = id->numbers("_FillValue");
    for (double v : id->numbers("missing_value")) missing.push_back(v);
    double valid_min = -std::numeric_limits<double>::infinity();
    double valid_max = std::numeric_limits<double>::infinity();
    if (auto range = id->numbers("valid_range"); range.size() == 2) {
      valid_min = range[0];
      valid_max = range[1];
    }
    if (auto v = id->numbers("valid_min"); !v.empty()) valid_min = v[0];
    if (auto v = id->numbers("valid_max"); !v.empty()) valid_max = v[0];
    const auto scale = id->numbers("scale_factor");
    const auto offset = id->numbers("add_offset");
    const double scale_factor = scale.empty() ? 1.0 : scale[0];
    const double add_offset = offset.empty() ? 0.0 : offset[0];

    // Reorder into [time][y ascending][x ascending].
    const size_t nx = x_.values.size(), ny = y_.values.size();
    const size_t nt = std::max<size_t>(times_.size(), 1);
    std::vector<size_t> stride(dims, 1);
    for (int d = dims - 2; d >= 0; --d) stride[d] = stride[d + 1] * lengths[d + 1];
    std::vector<double> values(nt * ny * nx);
    for (size_t k = 0; k < nt; ++k) {
      const size_t fk = (t_dim >= 0 && time_.reversed) ? nt - 1 - k : k;
      for (size_t j = 0; j < ny; ++j) {
        const size_t fj = y_.reversed ? ny - 1 - j : j;
        for (size_t i = 0; i < nx; ++i) {
          const size_t fi = x_.reversed ? nx - 1 - i : i;
          size_t at = fj * stride[y_dim] + fi * stride[x_dim];
          if (t_dim >= 0) at += fk * stride[t_dim];
          const double r = raw[at];
          double v = std::numeric_limits<double>::quiet_NaN();
          const bool is_missing = std::isnan(r) || r < valid_min || r > valid_max ||
                                  std::find(missing.begin(), missing.end(), r) != missing.end();
          if (!is_missing)
            v = conversion->factor * (r * scale_factor + add_offset) + conversion->offset;
          values[(k * ny + j) * nx + i] = v;
        }
      }
    }
    data_.push_back(std::move(values));
  }

  GriddedFieldSpec spec_;
  MapProjection plane_;
  std::optional<MapProjection> grid_projection_;
  bool same_plane_ = false;   // the grid is in the model plane's CRS
  double length_unit_ = 1.0;  // m per projected-axis unit
  Axis x_, y_, time_;
  std::vector<double> times_;              // s since spec.epoch
  std::vector<std::vector<double>> data_;  // per component, [time][y][x], SI units, NaN missing
  int ignored_dimension_slot_ = -1;
};

GriddedScalarField::GriddedScalarField(const GriddedFieldSpec& spec, const MapProjection& plane) {
  if (spec.variables.size() != 1) {
    throw std::invalid_argument("gridded field " + spec.path +
                                ": a scalar field needs one variable");
  }
  field_ = std::make_unique<GriddedField>(spec, plane);
}
GriddedScalarField::~GriddedScalarField() = default;
GriddedScalarField::GriddedScalarField(GriddedScalarField&&) noexcept = default;
GriddedScalarField& GriddedScalarField::operator=(GriddedScalarField&&) noexcept = default;

double GriddedScalarField::at(const Point2& xy, double time) const {
  LonLat where;
  return field_->sample(xy, time, where)[0];
}
const std::vector<double>& GriddedScalarField::times() const { return field_->times(); }

GriddedVectorField::GriddedVectorField(const GriddedFieldSpec& spec, const MapProjection& plane) {
  if (spec.variables.size() != 2) {
    throw std::invalid_argument("gridded field " + spec.path +
                                ": a vector field needs two variables (x/east, y/north)");
  }
  field_ = std::make_unique<GriddedField>(spec, plane);
}
GriddedVectorField::~GriddedVectorField() = default;
GriddedVectorField::GriddedVectorField(GriddedVectorField&&) noexcept = default;
GriddedVectorField& GriddedVectorField::operator=(GriddedVectorField&&) noexcept = default;

Eigen::Vector2d GriddedVectorField::at(const Point2& xy, double time) const {
  LonLat where;
  const std::vector<double> components = field_->sample(xy, time, where);
  return field_->toPlane({components[0], components[1]}, where);
}
const std::vector<double>& GriddedVectorField::times() const { return field_->times(); }

}  // namespace seaice
