#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "seaice/model/atomic_file.h"
#include "seaice/observations/netcdf_file.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

namespace {

bool anyFinite(const std::vector<Trajectory>& set, std::vector<double> Trajectory::*member) {
  for (const auto& t : set) {
    for (double v : t.*member) {
      if (std::isfinite(v)) return true;
    }
  }
  return false;
}

}  // namespace

void writeTrajectoriesNetcdf(const std::string& path, const std::vector<Trajectory>& set) {
  using netcdf::check;
  const std::string tmp = temporaryPath(path).string();
  {
    netcdf::File file(tmp, NC_NETCDF4 | NC_CLOBBER, true);
    const int nc = file.id();
    std::size_t total = 0;
    for (const auto& t : set) total += t.size();
    int dim_traj, dim_obs;
    check(nc_def_dim(nc, "trajectory", set.size(), &dim_traj), tmp, "dimension trajectory");
    check(nc_def_dim(nc, "obs", total, &dim_obs), tmp, "dimension obs");
    file.putText(NC_GLOBAL, "Conventions", "CF-1.8");
    file.putText(NC_GLOBAL, "featureType", "trajectory");
    int v_id, v_rows, v_time, v_lat, v_lon;
    check(nc_def_var(nc, "trajectory_id", NC_STRING, 1, &dim_traj, &v_id), tmp, "trajectory_id");
    file.putText(v_id, "cf_role", "trajectory_id");
    check(nc_def_var(nc, "rowSize", NC_INT, 1, &dim_traj, &v_rows), tmp, "rowSize");
    file.putText(v_rows, "sample_dimension", "obs");
    file.putText(v_rows, "long_name", "number of observations for this trajectory");
    check(nc_def_var(nc, "time", NC_DOUBLE, 1, &dim_obs, &v_time), tmp, "time");
    file.putText(v_time, "standard_name", "time");
    file.putText(v_time, "units", "seconds since 1970-01-01 00:00:00");
    file.putText(v_time, "calendar", "standard");
    check(nc_def_var(nc, "lat", NC_DOUBLE, 1, &dim_obs, &v_lat), tmp, "lat");
    file.putText(v_lat, "standard_name", "latitude");
    file.putText(v_lat, "units", "degrees_north");
    check(nc_def_var(nc, "lon", NC_DOUBLE, 1, &dim_obs, &v_lon), tmp, "lon");
    file.putText(v_lon, "standard_name", "longitude");
    file.putText(v_lon, "units", "degrees_east");
    file.putText(v_time, "coordinates", "time lat lon");
    struct Optional {
      const char* name;
      std::vector<double> Trajectory::*member;
      const char* standard_name;
      const char* units;
      int var = -1;
    };
    std::vector<Optional> optional = {
        {"pressure", &Trajectory::pressure, "air_pressure", "Pa"},
        {"wind_east", &Trajectory::wind_east, "eastward_wind", "m s-1"},
        {"wind_north", &Trajectory::wind_north, "northward_wind", "m s-1"}};
    for (auto& o : optional) {
      if (!anyFinite(set, o.member)) continue;
      check(nc_def_var(nc, o.name, NC_DOUBLE, 1, &dim_obs, &o.var), tmp, o.name);
      file.putText(o.var, "standard_name", o.standard_name);
      file.putText(o.var, "units", o.units);
      file.putText(o.var, "coordinates", "time lat lon");
      const double fill = std::nan("");
      check(nc_put_att_double(nc, o.var, "_FillValue", NC_DOUBLE, 1, &fill), tmp, o.name);
    }
    check(nc_enddef(nc), tmp, "enddef");

    std::vector<const char*> ids;
    std::vector<int> rows;
    std::vector<double> time, lat, lon;
    for (const auto& t : set) {
      ids.push_back(t.id.c_str());
      rows.push_back(static_cast<int>(t.size()));
      time.insert(time.end(), t.time.begin(), t.time.end());
      lat.insert(lat.end(), t.latitude.begin(), t.latitude.end());
      lon.insert(lon.end(), t.longitude.begin(), t.longitude.end());
    }
    if (!set.empty()) {
      check(nc_put_var_string(nc, v_id, ids.data()), tmp, "write trajectory_id");
      check(nc_put_var_int(nc, v_rows, rows.data()), tmp, "write rowSize");
    }
    if (total > 0) {
      check(nc_put_var_double(nc, v_time, time.data()), tmp, "write time");
      check(nc_put_var_double(nc, v_lat, lat.data()), tmp, "write lat");
      check(nc_put_var_double(nc, v_lon, lon.data()), tmp, "write lon");
      for (const auto& o : optional) {
        if (o.var < 0) continue;
        std::vector<double> values;
        for (const auto& t : set) {
          const auto& column = t.*o.member;
          if (column.size() == t.size()) {
            values.insert(values.end(), column.begin(), column.end());
          } else {
            values.insert(values.end(), t.size(), std::nan(""));
          }
        }
        check(nc_put_var_double(nc, o.var, values.data()), tmp, std::string("write ") + o.name);
      }
    }
    file.close();
  }
  moveIntoPlace(tmp, path);
}

std::vector<Trajectory> readTrajectoriesNetcdf(const std::string& path) {
  netcdf::File file(path, NC_NOWRITE, false);
  const int nc = file.id();
  const auto feature = file.textAttribute(NC_GLOBAL, "featureType");
  if (feature && *feature != "trajectory") {
    throw std::runtime_error(path + ": featureType is '" + *feature + "', not 'trajectory'");
  }
  std::vector<double> time = netcdf::readCfTimes(file, path);
  const std::string lat_name = file.variable("lat") ? "lat" : "latitude";
  const std::string lon_name = file.variable("lon") ? "lon" : "longitude";
  const std::vector<double> lat = file.readDoubles(lat_name);
  const std::vector<double> lon = file.readDoubles(lon_name);
  if (lat.size() != time.size() || lon.size() != time.size()) {
    throw std::runtime_error(path + ": lat/lon and time differ in length");
  }
  auto optional = [&](const char* name) {
    return file.variable(name) ? file.readDoubles(name)
                               : std::vector<double>(time.size(), kMissing);
  };
  const auto pressure = optional("pressure");
  const auto wind_east = optional("wind_east");
  const auto wind_north = optional("wind_north");

  // Instance ids: a variable with cf_role = trajectory_id (string or integer), else 0..n-1.
  std::vector<std::string> ids;
  int nvars;
  netcdf::check(nc_inq_nvars(nc, &nvars), path, "variables");
  int v_rows = -1, v_index = -1;
  for (int v = 0; v < nvars; ++v) {
    if (file.textAttribute(v, "sample_dimension")) v_rows = v;
    if (file.textAttribute(v, "instance_dimension")) v_index = v;
    const auto role = file.textAttribute(v, "cf_role");
    if (role && *role == "trajectory_id") {
      nc_type type;
      netcdf::check(nc_inq_vartype(nc, v, &type), path, "trajectory_id");
      const std::size_t n = file.variableLength(v, "trajectory_id");
      if (type == NC_STRING) {
        std::vector<char*> values(n, nullptr);
        if (n) netcdf::check(nc_get_var_string(nc, v, values.data()), path, "trajectory_id");
        for (char* s : values) ids.emplace_back(s ? s : "");
        if (n) nc_free_string(n, values.data());
      } else {
        std::vector<long long> values(n);
        if (n) netcdf::check(nc_get_var_longlong(nc, v, values.data()), path, "trajectory_id");
        for (long long value : values) ids.push_back(std::to_string(value));
      }
    }
  }
  std::vector<long long> owner(time.size());
  std::size_t count = ids.size();
  if (v_rows >= 0) {
    std::vector<long long> rows(file.variableLength(v_rows, "rowSize"));
    if (!rows.empty()) netcdf::check(nc_get_var_longlong(nc, v_rows, rows.data()), path, "rowSize");
    std::size_t at = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k] < 0 || at + rows[k] > time.size()) {
        throw std::runtime_error(path + ": rowSize exceeds the obs dimension at trajectory " +
                                 std::to_string(k));
      }
      std::fill(owner.begin() + at, owner.begin() + at + rows[k], static_cast<long long>(k));
      at += rows[k];
    }
    if (at != time.size()) throw std::runtime_error(path + ": rowSize does not sum to obs");
    count = std::max(count, rows.size());
  } else if (v_index >= 0) {
    if (!time.empty()) netcdf::check(nc_get_var_longlong(nc, v_index, owner.data()), path, "index");
    for (long long k : owner) {
      if (k < 0) throw std::runtime_error(path + ": negative trajectory index");
      count = std::max(count, static_cast<std::size_t>(k) + 1);
    }
  } else {
    throw std::runtime_error(path +
                             ": neither a rowSize (sample_dimension) nor an index "
                             "(instance_dimension) variable: not a ragged trajectory file");
  }
  std::vector<Trajectory> set(count);
  for (std::size_t k = 0; k < count; ++k) set[k].id = k < ids.size() ? ids[k] : std::to_string(k);
  for (std::size_t i = 0; i < time.size(); ++i) {
    set[owner[i]].append(time[i], lat[i], lon[i], pressure[i], wind_east[i], wind_north[i], 0);
  }
  return set;
}

}  // namespace seaice
