// Daily gridded velocity and deformation (gridded_daily.h).
#include "seaice/assimilation/gridded_daily.h"

#include "cf_raster.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include "seaice/model/engine/cell_field.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/observations/model_run.h"

namespace seaice {

bool GridSpec::IsValid(std::string* error) const {
  if (!(spacing > 0.0) || nx < 1 || ny < 1 || !std::isfinite(x0) || !std::isfinite(y0)) {
    if (error) *error = "grid: spacing must be > 0 and the grid at least 1 x 1 points";
    return false;
  }
  return true;
}

bool GriddingSettings::IsValid(std::string* error) const {
  if (!(length > 0.0) || !(coverage_radius > 0.0) || min_cells < 3) {
    if (error) *error = "gridding: length and coverage radius must be > 0, min_cells >= 3";
    return false;
  }
  return true;
}

GridSpec gridCovering(double x_min, double x_max, double y_min, double y_max, double spacing) {
  GridSpec g;
  g.spacing = spacing;
  g.x0 = std::floor(x_min / spacing) * spacing;
  g.y0 = std::floor(y_min / spacing) * spacing;
  g.nx = static_cast<int>(std::floor((x_max - g.x0) / spacing + 1e-9)) + 1;
  g.ny = static_cast<int>(std::floor((y_max - g.y0) / spacing + 1e-9)) + 1;
  return g;
}

GriddedFields gridCells(const GridSpec& grid, const GriddingSettings& settings,
                        const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& area, const std::vector<double>& u,
                        const std::vector<double>& v) {
  std::string error;
  if (!grid.IsValid(&error) || !settings.IsValid(&error)) throw std::invalid_argument(error);
  const std::size_t n = x.size();
  if (y.size() != n || area.size() != n || u.size() != n || v.size() != n) {
    throw std::invalid_argument("gridCells: cell arrays differ in length");
  }
  const std::size_t points = static_cast<std::size_t>(grid.nx) * grid.ny;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GriddedFields f;
  f.u.assign(points, nan);
  f.v.assign(points, nan);
  f.divergence.assign(points, nan);
  f.vorticity.assign(points, nan);
  f.shear.assign(points, nan);
  f.count.assign(points, 0);
  if (n == 0) return f;
  // The sums run over the cells within 3 L (cell_field.h).
  const CellField field(x, y, area, settings.length);
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const std::size_t g = static_cast<std::size_t>(j) * grid.nx + i;
      const double px = grid.x0 + i * grid.spacing, py = grid.y0 + j * grid.spacing;
      const std::size_t near = field.cellsWithin(px, py, settings.coverage_radius);
      if (static_cast<int>(near) < settings.min_cells) continue;
      const CellField::Velocity at = field.velocity(px, py, u, v);
      if (!at.valid) continue;
      const Eigen::Matrix2d& grad = at.gradient;
      const double ux = grad(0, 0), uy = grad(0, 1), vx = grad(1, 0), vy = grad(1, 1);  // 1/s
      f.u[g] = at.u;
      f.v[g] = at.v;
      f.divergence[g] = ux + vy;
      f.vorticity[g] = vx - uy;
      f.shear[g] = std::hypot(ux - vy, uy + vx);
      f.count[g] = static_cast<int>(near);
    }
  }
  return f;
}

std::vector<double> gridScalar(const GridSpec& grid, const GriddingSettings& settings,
                               const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& area, const std::vector<double>& values) {
  std::string error;
  if (!grid.IsValid(&error) || !settings.IsValid(&error)) throw std::invalid_argument(error);
  const std::size_t n = x.size();
  if (y.size() != n || area.size() != n || values.size() != n) {
    throw std::invalid_argument("gridScalar: cell arrays differ in length");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out(static_cast<std::size_t>(grid.nx) * grid.ny, nan);
  if (n == 0) return out;
  const CellField field(x, y, area, settings.length);
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const double px = grid.x0 + i * grid.spacing, py = grid.y0 + j * grid.spacing;
      if (static_cast<int>(field.cellsWithin(px, py, settings.coverage_radius)) <
          settings.min_cells) {
        continue;
      }
      out[static_cast<std::size_t>(j) * grid.nx + i] = field.value(px, py, values);
    }
  }
  return out;
}

double VelocityErrorMaps::at(long day, double x, double y) const {
  const auto it = variance.find(day);
  if (it == variance.end()) return std::numeric_limits<double>::quiet_NaN();
  const double fi = (x - raster.x0) / raster.spacing, fj = (y - raster.y0) / raster.spacing;
  if (!(fi >= 0.0) || !(fj >= 0.0) || fi > raster.nx - 1 || fj > raster.ny - 1) {
    return outside.at(day);
  }
  const int i = std::min(static_cast<int>(fi), std::max(raster.nx - 2, 0));
  const int j = std::min(static_cast<int>(fj), std::max(raster.ny - 2, 0));
  const double s = std::min(fi - i, 1.0), t = std::min(fj - j, 1.0);
  const auto value = [&](int a, int b) {
    a = std::min(a, raster.nx - 1);
    b = std::min(b, raster.ny - 1);
    return it->second[static_cast<std::size_t>(b) * raster.nx + a];
  };
  return (1 - s) * (1 - t) * value(i, j) + s * (1 - t) * value(i + 1, j) +
         (1 - s) * t * value(i, j + 1) + s * t * value(i + 1, j + 1);
}

void writeGriddedDaily(const std::string& run_directory, const std::string& path,
                       const Scene& scene, double spacing, const GriddingSettings& settings,
                       const VelocityErrorMaps* errors, const EnsembleDailyFields* members) {
  using netcdf::Type;
  const ModelRun run = ModelRun::read(run_directory, ModelVelocityKind::kDisplacement);
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  for (const auto& [day, field] : run.days()) {
    for (std::size_t k = 0; k < field.size(); ++k) {
      x_min = std::min(x_min, field.x[k]);
      x_max = std::max(x_max, field.x[k]);
      y_min = std::min(y_min, field.y[k]);
      y_max = std::max(y_max, field.y[k]);
    }
  }
  if (run.days().empty() || !std::isfinite(x_min)) {
    throw std::runtime_error(run_directory +
                             "/cells.nc: no UTC day is covered by cells (a run of "
                             "at least one whole day is needed for " +
                             path + ")");
  }
  const GridSpec grid = gridCovering(x_min, x_max, y_min, y_max, spacing);
  // A failed write removes the temporary (atomic_file.h).
  writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
    const std::string tmp = temporary.string();
    netcdf::File file(tmp, netcdf::Mode::kCreate);
    const netcdf::Dimension dim_t = file.defineDimension("time", netcdf::kUnlimited);
    const netcdf::Dimension dim_y = file.defineDimension("y", static_cast<std::size_t>(grid.ny));
    const netcdf::Dimension dim_x = file.defineDimension("x", static_cast<std::size_t>(grid.nx));
    auto def = [&](const char* name, Type type, const std::vector<netcdf::Dimension>& dims,
                   const std::string& units, const std::string& long_name) {
      const netcdf::Variable var = file.defineVariable(name, type, dims);
      if (!units.empty()) var.putText("units", units);
      var.putText("long_name", long_name);
      return var;
    };
    const netcdf::Variable var_t =
        def("time", Type::kDouble, {dim_t}, "days since 1970-01-01 00:00:00",
            "12 UTC of the day whose mean velocity (00 to 24 UTC) is gridded");
    var_t.putText("standard_name", "time");
    var_t.putText("calendar", "standard");
    const CfRaster coordinates = defineCfRaster(file, dim_y, dim_x, run.projection());
    const std::vector<netcdf::Dimension> dims3 = {dim_t, dim_y, dim_x};
    const double fill = 9.96921e36;
    auto def3 = [&](const char* name, const std::string& units, const std::string& long_name) {
      const netcdf::Variable var = def(name, Type::kDouble, dims3, units, long_name);
      var.setFill(fill);
      markCfRasterField(var, coordinates);
      return var;
    };
    const netcdf::Variable var_u =
        def3("u", "m/s", "daily mean ice velocity, x component (SPH, 100 km)");
    const netcdf::Variable var_v =
        def3("v", "m/s", "daily mean ice velocity, y component (SPH, 100 km)");
    const netcdf::Variable var_div =
        def3("divergence", "1/s", "du/dx + dv/dy (corrected SPH gradient)");
    const netcdf::Variable var_shear =
        def3("shear", "1/s", "sqrt((du/dx - dv/dy)^2 + (du/dy + dv/dx)^2)");
    const netcdf::Variable var_vort = def3("vorticity", "1/s", "dv/dx - du/dy");
    const netcdf::Variable var_h = def3("thickness", "m", "daily mean ice thickness (SPH)");
    var_h.putText("standard_name", "sea_ice_thickness");
    const netcdf::Variable var_a =
        def3("compactness", "1", "daily mean ice concentration, the cells' compactness (SPH)");
    var_a.putText("standard_name", "sea_ice_area_fraction");
    std::optional<netcdf::Variable> var_error;
    if (errors != nullptr) {
      var_error = def3("velocity_error", "m/s",
                       "the analysis's error estimate: standard deviation of each daily velocity "
                       "component's error (analysis_error_map.h)");
      var_u.putText("ancillary_variables", "velocity_error");
      var_v.putText("ancillary_variables", "velocity_error");
    }
    // The ensemble's mean and sd of each field, in the order of EnsembleStatistics.
    const char* const kEnsembleFields[] = {"u",         "v",         "divergence", "shear",
                                           "vorticity", "thickness", "compactness"};
    const char* const kEnsembleUnits[] = {"m/s", "m/s", "1/s", "1/s", "1/s", "m", "1"};
    std::vector<netcdf::Variable> var_ensemble;  // mean, sd of each field
    if (members != nullptr) {
      for (int q = 0; q < 7; ++q) {
        for (const char* statistic : {"mean", "sd"}) {
          const std::string name = std::string(kEnsembleFields[q]) + "_ensemble_" + statistic;
          var_ensemble.push_back(def3(
              name.c_str(), kEnsembleUnits[q],
              std::string("ensemble ") + (statistic[0] == 'm' ? "mean" : "standard deviation") +
                  " of " + kEnsembleFields[q] + " over the members (ensemble_analysis.h)"));
        }
      }
    }
    const netcdf::Variable var_count =
        def("cell_count", Type::kInt, dims3, "1",
            "cells within the coverage radius of the grid point (0: not filled)");
    markCfRasterField(var_count, coordinates);
    file.putText("Conventions", "CF-1.8");
    file.putText("title", "Daily gridded ice velocity and deformation of " + scene.info.name);
    file.putText("source", run_directory + "/cells.nc");
    file.put("sph_length_and_coverage_radius_m",
             std::vector<double>{settings.length, settings.coverage_radius});
    file.endDefinitions();

    writeCfRaster(coordinates, grid, run.projection());
    std::vector<double> xs(grid.nx), ys(grid.ny);
    for (int i = 0; i < grid.nx; ++i) xs[i] = grid.x0 + i * grid.spacing;
    for (int j = 0; j < grid.ny; ++j) ys[j] = grid.y0 + j * grid.spacing;
    std::size_t record = 0;
    for (const auto& [day, field] : run.days()) {
      const GriddedFields f =
          gridCells(grid, settings, field.x, field.y, field.area, field.u, field.v);
      const double t = static_cast<double>(day) + 0.5;
      var_t.write({record}, {1}, &t);
      const std::vector<std::size_t> start = {record, 0, 0};
      const std::vector<std::size_t> count = {1, static_cast<std::size_t>(grid.ny),
                                              static_cast<std::size_t>(grid.nx)};
      auto put = [&](const netcdf::Variable& var, std::vector<double> values) {
        for (double& value : values)
          if (!std::isfinite(value)) value = fill;
        var.write(start, count, values.data());
      };
      put(var_u, f.u);
      put(var_v, f.v);
      put(var_div, f.divergence);
      put(var_shear, f.shear);
      put(var_vort, f.vorticity);
      put(var_h, gridScalar(grid, settings, field.x, field.y, field.area, field.thickness));
      put(var_a, gridScalar(grid, settings, field.x, field.y, field.area, field.compactness));
      if (var_error) {
        std::vector<double> sd(f.u.size(), std::numeric_limits<double>::quiet_NaN());
        for (int j = 0; j < grid.ny; ++j) {
          for (int i = 0; i < grid.nx; ++i) {
            const std::size_t g = static_cast<std::size_t>(j) * grid.nx + i;
            if (!std::isfinite(f.u[g])) continue;  // where the analysis has a velocity
            sd[g] = std::sqrt(errors->at(day, xs[i], ys[j]));
          }
        }
        put(*var_error, sd);
      }
      if (members != nullptr) {
        // Each member's seven fields on the grid, then their mean and sd per point over the
        // members that fill it (at least two).
        const auto found = members->days.find(day);
        const std::size_t points = f.u.size();
        std::vector<std::vector<double>> sum(7, std::vector<double>(points, 0.0));
        std::vector<std::vector<double>> sum2 = sum;
        std::vector<std::vector<int>> n(7, std::vector<int>(points, 0));
        if (found != members->days.end()) {
          for (const DailyModelField& m : found->second) {
            const GriddedFields g = gridCells(grid, settings, m.x, m.y, m.area, m.u, m.v);
            const std::vector<double>* values[7] = {&g.u,         &g.v,    &g.divergence, &g.shear,
                                                    &g.vorticity, nullptr, nullptr};
            const std::vector<double> h = gridScalar(grid, settings, m.x, m.y, m.area, m.thickness);
            const std::vector<double> a =
                gridScalar(grid, settings, m.x, m.y, m.area, m.compactness);
            values[5] = &h;
            values[6] = &a;
            for (int q = 0; q < 7; ++q) {
              for (std::size_t p = 0; p < points; ++p) {
                const double value = (*values[q])[p];
                if (!std::isfinite(value)) continue;
                sum[q][p] += value;
                sum2[q][p] += value * value;
                ++n[q][p];
              }
            }
          }
        }
        for (int q = 0; q < 7; ++q) {
          std::vector<double> mean(points, std::numeric_limits<double>::quiet_NaN()), sd = mean;
          for (std::size_t p = 0; p < points; ++p) {
            if (n[q][p] < 2) continue;
            mean[p] = sum[q][p] / n[q][p];
            sd[p] = std::sqrt(
                std::max(0.0, (sum2[q][p] - n[q][p] * mean[p] * mean[p]) / (n[q][p] - 1)));
          }
          put(var_ensemble[2 * q], mean);
          put(var_ensemble[2 * q + 1], sd);
        }
      }
      var_count.write(start, count, f.count.data());
      ++record;
    }
    file.close();
  });
}

void writeSceneGriddedDaily(const std::string& run_directory, const Scene& scene,
                            const VelocityErrorMaps* errors, const EnsembleDailyFields* members) {
  GriddingSettings gridding;
  gridding.length = scene.number("assimilation.interpolation_length_km") * 1e3;  // m
  gridding.coverage_radius = 1.5 * scene.numerics.initial_spacing;
  const double spacing = scene.number("assimilation.grid_spacing_km") > 0.0
                             ? scene.number("assimilation.grid_spacing_km") * 1e3
                             : scene.numerics.initial_spacing;
  writeGriddedDaily(run_directory, run_directory + "/gridded_daily.nc", scene, spacing, gridding,
                    errors, members);
}

}  // namespace seaice
