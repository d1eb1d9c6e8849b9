#pragma once
// Test helper: writes a RUNDIR/cells.nc in the model's output contract (CF-1.8 trajectory,
// indexed ragged) so the validation can be tested on crafted runs.
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace seaice::testing {

struct CellRecord {
  double time;  // s since reference
  long long cell_id;
  double x, y, u, v;                  // m, m/s
  double area = 1e10;                 // m^2
  double wind_u = 0.0, wind_v = 0.0;  // m/s
  // Mean velocity over the preceding interval (m/s) and its length (s); NaN = missing (written as
  // the _FillValue).
  double u_mean = NAN, v_mean = NAN, mean_velocity_interval = NAN;
};

constexpr double kCellsFill = 9.9692099683868690e+36;  // NetCDF's default double fill

inline void ncCheck(int status, const char* what) {
  if (status != NC_NOERR) throw std::runtime_error(std::string(what) + ": " + nc_strerror(status));
}

inline void writeCellsNc(const std::string& run_dir, const std::vector<CellRecord>& records,
                         const std::string& reference = "2024-01-01 00:00:00",
                         double output_interval = 43200.0, bool with_wind = true,
                         bool with_mean_velocity = true) {
  std::filesystem::create_directories(run_dir);
  const std::string path = run_dir + "/cells.nc";
  int nc;
  ncCheck(nc_create(path.c_str(), NC_NETCDF4 | NC_CLOBBER, &nc), "create");
  int obs, traj;
  ncCheck(nc_def_dim(nc, "obs", NC_UNLIMITED, &obs), "obs");
  std::vector<long long> ids;
  for (const auto& r : records) {
    if (std::find(ids.begin(), ids.end(), r.cell_id) == ids.end()) ids.push_back(r.cell_id);
  }
  ncCheck(nc_def_dim(nc, "trajectory", ids.size(), &traj), "trajectory");
  auto text = [nc](int var, const char* name, const std::string& value) {
    ncCheck(nc_put_att_text(nc, var, name, value.size(), value.c_str()), name);
  };
  text(NC_GLOBAL, "Conventions", "CF-1.8");
  text(NC_GLOBAL, "featureType", "trajectory");
  text(NC_GLOBAL, "projection", "EPSG:3413");
  ncCheck(
      nc_put_att_double(nc, NC_GLOBAL, "output_interval_seconds", NC_DOUBLE, 1, &output_interval),
      "interval");
  int v_time, v_cell, v_index, v_tid;
  ncCheck(nc_def_var(nc, "time", NC_DOUBLE, 1, &obs, &v_time), "time");
  text(v_time, "units", "seconds since " + reference);
  ncCheck(nc_def_var(nc, "cell_id", NC_INT64, 1, &obs, &v_cell), "cell_id");
  ncCheck(nc_def_var(nc, "trajectory_index", NC_INT, 1, &obs, &v_index), "trajectory_index");
  text(v_index, "instance_dimension", "trajectory");
  ncCheck(nc_def_var(nc, "trajectory_id", NC_INT64, 1, &traj, &v_tid), "trajectory_id");
  text(v_tid, "cf_role", "trajectory_id");
  std::vector<std::string> names = {"x", "y", "u", "v", "thickness", "compactness", "area"};
  if (with_wind) {
    names.push_back("wind_u");
    names.push_back("wind_v");
  }
  if (with_mean_velocity) {
    for (const char* name : {"u_mean", "v_mean", "mean_velocity_interval"}) names.push_back(name);
  }
  std::vector<int> vars(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    ncCheck(nc_def_var(nc, names[k].c_str(), NC_DOUBLE, 1, &obs, &vars[k]), names[k].c_str());
    if (names[k] == "u_mean" || names[k] == "v_mean" || names[k] == "mean_velocity_interval")
      ncCheck(nc_put_att_double(nc, vars[k], "_FillValue", NC_DOUBLE, 1, &kCellsFill), "fill");
  }
  ncCheck(nc_enddef(nc), "enddef");
  const std::size_t n = records.size();
  std::vector<double> t(n);
  std::vector<long long> cell(n);
  std::vector<int> index(n);
  std::vector<std::vector<double>> columns(names.size(), std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = records[i];
    t[i] = r.time;
    cell[i] = r.cell_id;
    index[i] = static_cast<int>(std::find(ids.begin(), ids.end(), r.cell_id) - ids.begin());
    auto fill = [](double value) { return std::isnan(value) ? kCellsFill : value; };
    std::vector<double> values = {r.x, r.y, r.u, r.v, 2.0, 1.0, r.area};
    if (with_wind) {
      values.push_back(r.wind_u);
      values.push_back(r.wind_v);
    }
    if (with_mean_velocity) {
      values.push_back(fill(r.u_mean));
      values.push_back(fill(r.v_mean));
      values.push_back(fill(r.mean_velocity_interval));
    }
    for (std::size_t k = 0; k < names.size(); ++k) columns[k][i] = values[k];
  }
  const std::size_t start = 0;
  if (n > 0) {
    ncCheck(nc_put_vara_double(nc, v_time, &start, &n, t.data()), "time");
    ncCheck(nc_put_vara_longlong(nc, v_cell, &start, &n, cell.data()), "cell_id");
    ncCheck(nc_put_vara_int(nc, v_index, &start, &n, index.data()), "index");
    for (std::size_t k = 0; k < names.size(); ++k) {
      ncCheck(nc_put_vara_double(nc, vars[k], &start, &n, columns[k].data()), names[k].c_str());
    }
  }
  ncCheck(nc_put_var_longlong(nc, v_tid, ids.data()), "trajectory_id");
  ncCheck(nc_close(nc), "close");
}

}  // namespace seaice::testing
