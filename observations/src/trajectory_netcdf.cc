#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>

#include "seaice/model/io/atomic_file.h"
#include "seaice/observations/cf_trajectory_file.h"
#include "seaice/observations/netcdf_columns.h"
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
  using netcdf::Type;
  // A failed write removes the temporary (atomic_file.h).
  writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
    const std::string tmp = temporary.string();
    netcdf::File file(tmp, netcdf::Mode::kCreate);
    std::size_t total = 0;
    for (const auto& t : set) total += t.size();
    const CfTrajectoryFrame frame =
        defineCfTrajectoryFrame(file, set.size(), total, "seconds since 1970-01-01 00:00:00");
    const netcdf::Variable v_lat = file.defineVariable("lat", Type::kDouble, {frame.obs});
    v_lat.putText("standard_name", "latitude");
    v_lat.putText("units", "degrees_north");
    const netcdf::Variable v_lon = file.defineVariable("lon", Type::kDouble, {frame.obs});
    v_lon.putText("standard_name", "longitude");
    v_lon.putText("units", "degrees_east");
    frame.time.putText("coordinates", "time lat lon");
    struct Optional {
      const char* name;
      std::vector<double> Trajectory::*member;
      const char* standard_name;
      const char* units;
      std::optional<netcdf::Variable> var = std::nullopt;
    };
    std::vector<Optional> optional = {
        {"pressure", &Trajectory::pressure, "air_pressure", "Pa"},
        {"wind_east", &Trajectory::wind_east, "eastward_wind", "m s-1"},
        {"wind_north", &Trajectory::wind_north, "northward_wind", "m s-1"}};
    for (auto& o : optional) {
      if (!anyFinite(set, o.member)) continue;
      o.var = file.defineVariable(o.name, Type::kDouble, {frame.obs});
      o.var->putText("standard_name", o.standard_name);
      o.var->putText("units", o.units);
      o.var->putText("coordinates", "time lat lon");
      o.var->put("_FillValue", std::nan(""));
    }
    file.endDefinitions();

    std::vector<std::string> ids;
    std::vector<int> rows;
    std::vector<double> time, lat, lon;
    for (const auto& t : set) {
      ids.push_back(t.id);
      rows.push_back(static_cast<int>(t.size()));
      time.insert(time.end(), t.time.begin(), t.time.end());
      lat.insert(lat.end(), t.latitude.begin(), t.latitude.end());
      lon.insert(lon.end(), t.longitude.begin(), t.longitude.end());
    }
    frame.trajectory_id.writeStrings(ids);
    frame.row_size.write(rows);
    frame.time.write(time);
    v_lat.write(lat);
    v_lon.write(lon);
    for (const auto& o : optional) {
      if (!o.var) continue;
      std::vector<double> values;
      for (const auto& t : set) {
        const auto& column = t.*o.member;
        if (column.size() == t.size()) {
          values.insert(values.end(), column.begin(), column.end());
        } else {
          values.insert(values.end(), t.size(), std::nan(""));
        }
      }
      o.var->write(values);
    }
    file.close();
  });
}

std::vector<Trajectory> readTrajectoriesNetcdf(const std::string& path) {
  const netcdf::File file(path, netcdf::Mode::kRead);
  const auto feature = file.text("featureType");
  if (feature && *feature != "trajectory") {
    throw std::runtime_error(path + ": featureType is '" + *feature + "', not 'trajectory'");
  }
  std::vector<double> time = netcdf::readCfTimes(file);
  const std::string lat_name = file.variable("lat") ? "lat" : "latitude";
  const std::string lon_name = file.variable("lon") ? "lon" : "longitude";
  const std::vector<double> lat = netcdf::readColumn(file, lat_name);
  const std::vector<double> lon = netcdf::readColumn(file, lon_name);
  if (lat.size() != time.size() || lon.size() != time.size()) {
    throw std::runtime_error(path + ": lat/lon and time differ in length");
  }
  auto optional = [&](const char* name) {
    return file.variable(name) ? netcdf::readColumn(file, name)
                               : std::vector<double>(time.size(), kMissing);
  };
  const auto pressure = optional("pressure");
  const auto wind_east = optional("wind_east");
  const auto wind_north = optional("wind_north");

  // Instance ids: a variable with cf_role = trajectory_id (string or integer), else 0..n-1.
  std::vector<std::string> ids;
  std::optional<netcdf::Variable> v_rows, v_index;
  for (const netcdf::Variable& v : file.variables()) {
    if (v.text("sample_dimension")) v_rows = v;
    if (v.text("instance_dimension")) v_index = v;
    const auto role = v.text("cf_role");
    if (role && *role == "trajectory_id") {
      v.length();  // throws when not 1-D
      if (v.type() == netcdf::Type::kString) {
        ids = v.readStrings();
      } else {
        for (long long value : v.read<long long>()) ids.push_back(std::to_string(value));
      }
    }
  }
  std::vector<long long> owner(time.size());
  std::size_t count = ids.size();
  if (v_rows) {
    v_rows->length();  // throws when not 1-D
    const std::vector<long long> rows = v_rows->read<long long>();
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
  } else if (v_index) {
    owner = v_index->read<long long>();
    if (owner.size() != time.size())
      throw std::runtime_error(path + ": the trajectory index differs in length from time");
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
