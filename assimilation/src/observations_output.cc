#include "seaice/assimilation/observations_output.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "seaice/model/atomic_file.h"
#include "seaice/observations/netcdf_file.h"

namespace seaice {

void writeObservationsNetcdf(const std::string& path, const ObservationSet& observations,
                             const std::vector<ModelCounterpart>& model, const Scene& scene,
                             const MapProjection* projection) {
  using netcdf::check;
  const auto& set = observations.trajectories;
  if (model.size() != set.size()) {
    throw std::invalid_argument(path + ": one model counterpart per trajectory expected");
  }
  std::size_t total = 0;
  for (std::size_t k = 0; k < set.size(); ++k) {
    if (model[k].x.size() != set[k].size() || model[k].y.size() != set[k].size()) {
      throw std::invalid_argument(path + ": model counterpart of '" + set[k].id +
                                  "' differs in length from its observations");
    }
    total += set[k].size();
  }
  constexpr double kFill = 9.96921e36;  // NetCDF's default double fill
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> time, x, y, lat, lon, mx, my, mlat, mlon;
  for (std::size_t k = 0; k < set.size(); ++k) {
    const ObservedTrajectory& t = set[k];
    for (std::size_t j = 0; j < t.size(); ++j) {
      time.push_back(t.time[j]);
      x.push_back(t.x[j]);
      y.push_back(t.y[j]);
      lat.push_back(t.latitude.size() == t.size() ? t.latitude[j] : nan);
      lon.push_back(t.longitude.size() == t.size() ? t.longitude[j] : nan);
      const double px = model[k].x[j], py = model[k].y[j];
      mx.push_back(px);
      my.push_back(py);
      if (projection != nullptr && std::isfinite(px) && std::isfinite(py)) {
        const LonLat ll = projection->inverse(Point2(px, py));
        mlat.push_back(ll.lat_deg);
        mlon.push_back(ll.lon_deg);
      } else {
        mlat.push_back(nan);
        mlon.push_back(nan);
      }
    }
  }
  for (auto* values : {&lat, &lon, &mx, &my, &mlat, &mlon}) {
    for (double& v : *values)
      if (!std::isfinite(v)) v = kFill;
  }

  const std::string tmp = temporaryPath(path).string();
  {
    netcdf::File file(tmp, NC_NETCDF4 | NC_CLOBBER, true);
    const int nc = file.id();
    int dim_traj, dim_obs;
    check(nc_def_dim(nc, "trajectory", set.size(), &dim_traj), tmp, "dimension trajectory");
    check(nc_def_dim(nc, "obs", total, &dim_obs), tmp, "dimension obs");
    file.putText(NC_GLOBAL, "Conventions", "CF-1.8");
    file.putText(NC_GLOBAL, "featureType", "trajectory");
    file.putText(NC_GLOBAL, "title", "observed trajectories and their model counterparts");
    file.putText(NC_GLOBAL, "scene", scene.info.name);
    file.putText(NC_GLOBAL, "projection", projection ? scene.domain.projection : "cartesian");
    int v_id, v_used, v_rows;
    check(nc_def_var(nc, "trajectory_id", NC_STRING, 1, &dim_traj, &v_id), tmp, "trajectory_id");
    file.putText(v_id, "cf_role", "trajectory_id");
    file.putText(v_id, "long_name", "observed platform id (buoy id)");
    check(nc_def_var(nc, "used", NC_BYTE, 1, &dim_traj, &v_used), tmp, "used");
    file.putText(v_used, "long_name", "1: assimilated, 0: withheld (scored only)");
    check(nc_def_var(nc, "rowSize", NC_INT, 1, &dim_traj, &v_rows), tmp, "rowSize");
    file.putText(v_rows, "sample_dimension", "obs");
    file.putText(v_rows, "long_name", "number of observations for this trajectory");
    int v_time;
    check(nc_def_var(nc, "time", NC_DOUBLE, 1, &dim_obs, &v_time), tmp, "time");
    file.putText(v_time, "standard_name", "time");
    file.putText(v_time, "units", "seconds since " + scene.info.start_date + " 00:00:00");
    file.putText(v_time, "calendar", "standard");
    struct Field {
      const char* name;
      const char* standard_name;
      const char* long_name;
      const char* units;
      const std::vector<double>* values;
      int var = -1;
    };
    std::vector<Field> fields = {
        {"lat", "latitude", "observed latitude", "degrees_north", &lat},
        {"lon", "longitude", "observed longitude", "degrees_east", &lon},
        {"x", "projection_x_coordinate", "observed x in the model plane", "m", &x},
        {"y", "projection_y_coordinate", "observed y in the model plane", "m", &y},
        {"model_lat", "", "latitude of the model's passive point at the observation time",
         "degrees_north", &mlat},
        {"model_lon", "", "longitude of the model's passive point at the observation time",
         "degrees_east", &mlon},
        {"model_x", "", "x of the model's passive point at the observation time", "m", &mx},
        {"model_y", "", "y of the model's passive point at the observation time", "m", &my},
    };
    for (Field& f : fields) {
      check(nc_def_var(nc, f.name, NC_DOUBLE, 1, &dim_obs, &f.var), tmp, f.name);
      if (*f.standard_name) file.putText(f.var, "standard_name", f.standard_name);
      file.putText(f.var, "long_name", f.long_name);
      file.putText(f.var, "units", f.units);
      check(nc_def_var_fill(nc, f.var, NC_FILL, &kFill), tmp, f.name);
    }
    file.putText(v_time, "coordinates", "time lat lon");
    check(nc_enddef(nc), tmp, "enddef");
    std::vector<const char*> ids;
    std::vector<signed char> used;
    std::vector<int> rows;
    for (const auto& t : set) {
      ids.push_back(t.id.c_str());
      used.push_back(t.used ? 1 : 0);
      rows.push_back(static_cast<int>(t.size()));
    }
    if (!set.empty()) {
      check(nc_put_var_string(nc, v_id, ids.data()), tmp, "write trajectory_id");
      check(nc_put_var_schar(nc, v_used, used.data()), tmp, "write used");
      check(nc_put_var_int(nc, v_rows, rows.data()), tmp, "write rowSize");
    }
    if (total > 0) {
      check(nc_put_var_double(nc, v_time, time.data()), tmp, "write time");
      for (const Field& f : fields) {
        check(nc_put_var_double(nc, f.var, f.values->data()), tmp, std::string("write ") + f.name);
      }
    }
    file.close();
  }
  moveIntoPlace(tmp, path);
}

}  // namespace seaice
