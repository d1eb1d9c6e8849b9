// Daily gridded velocity and deformation (gridded_daily.h).
#include "seaice/assimilation/gridded_daily.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "seaice/model/atomic_file.h"
#include "seaice/model/kernel.h"
#include "seaice/model/neighbours.h"
#include "seaice/model/sph.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/netcdf_file.h"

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
  const Kernel kernel(KernelType::kGaussian, settings.length);
  // The sums run over the cells within 3 L (weights below 1.2e-4 of the centre's are left out).
  const double support = 3.0 * settings.length;  // m
  const NeighbourSearch search(x, y);
  const ParticleView particles{x, y, area};
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const std::size_t g = static_cast<std::size_t>(j) * grid.nx + i;
      const double px = grid.x0 + i * grid.spacing, py = grid.y0 + j * grid.spacing;
      const std::vector<std::int32_t> near = search.withinRadius(px, py, settings.coverage_radius);
      if (static_cast<int>(near.size()) < settings.min_cells) continue;
      const std::vector<std::int32_t> list = search.withinRadius(px, py, support);
      const double up = sphInterpolate(kernel, px, py, list, particles, u, nan);
      const double vp = sphInterpolate(kernel, px, py, list, particles, v, nan);
      if (!std::isfinite(up) || !std::isfinite(vp)) continue;
      const Eigen::Matrix2d grad =
          sphVelocityGradientCorrected(kernel, px, py, up, vp, list, particles, u, v);
      const double ux = grad(0, 0), uy = grad(0, 1), vx = grad(1, 0), vy = grad(1, 1);  // 1/s
      f.u[g] = up;
      f.v[g] = vp;
      f.divergence[g] = ux + vy;
      f.vorticity[g] = vx - uy;
      f.shear[g] = std::hypot(ux - vy, uy + vx);
      f.count[g] = static_cast<int>(near.size());
    }
  }
  return f;
}

void writeGriddedDaily(const std::string& run_directory, const std::string& path,
                       const Scene& scene, double spacing, const GriddingSettings& settings) {
  using netcdf::check;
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
  const std::string tmp = temporaryPath(path).string();
  {
    netcdf::File file(tmp, NC_NETCDF4 | NC_CLOBBER, true);
    const int nc = file.id();
    int dim_t, dim_y, dim_x;
    check(nc_def_dim(nc, "time", NC_UNLIMITED, &dim_t), tmp, "dimension time");
    check(nc_def_dim(nc, "y", static_cast<std::size_t>(grid.ny), &dim_y), tmp, "dimension y");
    check(nc_def_dim(nc, "x", static_cast<std::size_t>(grid.nx), &dim_x), tmp, "dimension x");
    auto def = [&](const char* name, nc_type type, std::vector<int> dims, const std::string& units,
                   const std::string& long_name) {
      int var;
      check(nc_def_var(nc, name, type, static_cast<int>(dims.size()), dims.data(), &var), tmp,
            std::string("variable ") + name);
      if (!units.empty()) file.putText(var, "units", units);
      file.putText(var, "long_name", long_name);
      return var;
    };
    const int var_t = def("time", NC_DOUBLE, {dim_t}, "days since 1970-01-01 00:00:00",
                          "12 UTC of the day whose mean velocity (00 to 24 UTC) is gridded");
    file.putText(var_t, "standard_name", "time");
    file.putText(var_t, "calendar", "standard");
    const int var_x = def("x", NC_DOUBLE, {dim_x}, "m", "x of the model plane");
    file.putText(var_x, "standard_name", "projection_x_coordinate");
    const int var_y = def("y", NC_DOUBLE, {dim_y}, "m", "y of the model plane");
    file.putText(var_y, "standard_name", "projection_y_coordinate");
    int var_crs;
    check(nc_def_var(nc, "crs", NC_INT, 0, nullptr, &var_crs), tmp, "variable crs");
    file.putText(var_crs, "long_name", "model plane");
    file.putText(var_crs, "crs_name", run.projection());
    const std::vector<int> dims3 = {dim_t, dim_y, dim_x};
    const double fill = 9.96921e36;
    auto def3 = [&](const char* name, const std::string& units, const std::string& long_name) {
      const int var = def(name, NC_DOUBLE, dims3, units, long_name);
      check(nc_def_var_fill(nc, var, 0, &fill), tmp, std::string("fill of ") + name);
      file.putText(var, "grid_mapping", "crs");
      return var;
    };
    const int var_u = def3("u", "m/s", "daily mean ice velocity, x component (SPH, 100 km)");
    const int var_v = def3("v", "m/s", "daily mean ice velocity, y component (SPH, 100 km)");
    const int var_div = def3("divergence", "1/s", "du/dx + dv/dy (corrected SPH gradient)");
    const int var_shear = def3("shear", "1/s", "sqrt((du/dx - dv/dy)^2 + (du/dy + dv/dx)^2)");
    const int var_vort = def3("vorticity", "1/s", "dv/dx - du/dy");
    const int var_count = def("cell_count", NC_INT, dims3, "1",
                              "cells within the coverage radius of the grid point (0: not filled)");
    file.putText(var_count, "grid_mapping", "crs");
    nc_put_att_text(nc, NC_GLOBAL, "Conventions", 6, "CF-1.8");
    const std::string title = "Daily gridded ice velocity and deformation of " + scene.info.name;
    check(nc_put_att_text(nc, NC_GLOBAL, "title", title.size(), title.c_str()), tmp, "title");
    const std::string source = run_directory + "/cells.nc";
    check(nc_put_att_text(nc, NC_GLOBAL, "source", source.size(), source.c_str()), tmp, "source");
    const double lengths[2] = {settings.length, settings.coverage_radius};
    check(
        nc_put_att_double(nc, NC_GLOBAL, "sph_length_and_coverage_radius_m", NC_DOUBLE, 2, lengths),
        tmp, "attributes");
    check(nc_enddef(nc), tmp, "enddef");

    std::vector<double> xs(grid.nx), ys(grid.ny);
    for (int i = 0; i < grid.nx; ++i) xs[i] = grid.x0 + i * grid.spacing;
    for (int j = 0; j < grid.ny; ++j) ys[j] = grid.y0 + j * grid.spacing;
    check(nc_put_var_double(nc, var_x, xs.data()), tmp, "write x");
    check(nc_put_var_double(nc, var_y, ys.data()), tmp, "write y");
    const int zero = 0;
    check(nc_put_var_int(nc, var_crs, &zero), tmp, "write crs");
    std::size_t record = 0;
    for (const auto& [day, field] : run.days()) {
      const GriddedFields f =
          gridCells(grid, settings, field.x, field.y, field.area, field.u, field.v);
      const double t = static_cast<double>(day) + 0.5;
      const std::size_t start1[1] = {record}, count1[1] = {1};
      check(nc_put_vara_double(nc, var_t, start1, count1, &t), tmp, "write time");
      const std::size_t start[3] = {record, 0, 0};
      const std::size_t count[3] = {1, static_cast<std::size_t>(grid.ny),
                                    static_cast<std::size_t>(grid.nx)};
      auto put = [&](int var, std::vector<double> values, const char* name) {
        for (double& value : values)
          if (!std::isfinite(value)) value = fill;
        check(nc_put_vara_double(nc, var, start, count, values.data()), tmp,
              std::string("write ") + name);
      };
      put(var_u, f.u, "u");
      put(var_v, f.v, "v");
      put(var_div, f.divergence, "divergence");
      put(var_shear, f.shear, "shear");
      put(var_vort, f.vorticity, "vorticity");
      check(nc_put_vara_int(nc, var_count, start, count, f.count.data()), tmp, "write cell_count");
      ++record;
    }
    file.close();
  }
  moveIntoPlace(tmp, path);
}

}  // namespace seaice
