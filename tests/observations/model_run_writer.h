#pragma once
// Test helper: writes a RUNDIR/cells.nc in the model's output contract (CF-1.8 trajectory,
// indexed ragged) so the validation can be tested on crafted runs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "seaice/model/io/netcdf_file.h"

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

constexpr double kCellsFill = netcdf::kDefaultFillDouble;

inline void writeCellsNc(const std::string& run_dir, const std::vector<CellRecord>& records,
                         const std::string& reference = "2024-01-01 00:00:00",
                         double output_interval = 43200.0, bool with_wind = true,
                         bool with_mean_velocity = true) {
  std::filesystem::create_directories(run_dir);
  const std::string path = run_dir + "/cells.nc";
  using netcdf::Type;
  netcdf::File file(path, netcdf::Mode::kCreate);
  const netcdf::Dimension obs = file.defineDimension("obs", netcdf::kUnlimited);
  std::vector<long long> ids;
  for (const auto& r : records) {
    if (std::find(ids.begin(), ids.end(), r.cell_id) == ids.end()) ids.push_back(r.cell_id);
  }
  const netcdf::Dimension traj = file.defineDimension("trajectory", ids.size());
  file.putText("Conventions", "CF-1.8");
  file.putText("featureType", "trajectory");
  file.putText("projection", "EPSG:3413");
  file.put("output_interval_seconds", output_interval);
  const netcdf::Variable v_time = file.defineVariable("time", Type::kDouble, {obs});
  v_time.putText("units", "seconds since " + reference);
  const netcdf::Variable v_cell = file.defineVariable("cell_id", Type::kInt64, {obs});
  const netcdf::Variable v_index = file.defineVariable("trajectory_index", Type::kInt, {obs});
  v_index.putText("instance_dimension", "trajectory");
  const netcdf::Variable v_tid = file.defineVariable("trajectory_id", Type::kInt64, {traj});
  v_tid.putText("cf_role", "trajectory_id");
  std::vector<std::string> names = {"x", "y", "u", "v", "thickness", "compactness", "area"};
  if (with_wind) {
    names.push_back("wind_u");
    names.push_back("wind_v");
  }
  if (with_mean_velocity) {
    for (const char* name : {"u_mean", "v_mean", "mean_velocity_interval"}) names.push_back(name);
  }
  std::vector<netcdf::Variable> vars;
  for (std::size_t k = 0; k < names.size(); ++k) {
    vars.push_back(file.defineVariable(names[k], Type::kDouble, {obs}));
    if (names[k] == "u_mean" || names[k] == "v_mean" || names[k] == "mean_velocity_interval")
      vars.back().put("_FillValue", kCellsFill);
  }
  file.endDefinitions();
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
  v_time.write({0}, {n}, t.data());
  v_cell.write({0}, {n}, cell.data());
  v_index.write({0}, {n}, index.data());
  for (std::size_t k = 0; k < names.size(); ++k) vars[k].write({0}, {n}, columns[k].data());
  v_tid.write(ids);
  file.close();
}

}  // namespace seaice::testing
