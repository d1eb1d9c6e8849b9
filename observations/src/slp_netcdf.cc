// The NetCDF writer of the daily SLP analysis (slp_analysis.h; docs/forcing-slp.md).
#include "seaice/observations/slp_analysis.h"

#include <netcdf.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "seaice/model/atomic_file.h"
#include "seaice/model/netcdf_lock.h"
#include "seaice/model/time_utils.h"
#include "seaice/observations/land_mask.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

// ---------------------------------------------------------------------------------------------
// NetCDF output
// ---------------------------------------------------------------------------------------------

namespace {

class NcWriter {
  NetcdfLock lock_;  // held while the file is open (seaice/model/netcdf_lock.h)

 public:
  explicit NcWriter(std::string path) : path_(std::move(path)) {}
  void check(int status, const std::string& what, const std::string& variable) const {
    if (status != NC_NOERR)
      throw std::runtime_error(path_ + ": " + what + " (" + variable + "): " + nc_strerror(status));
  }
  void text(int ncid, int varid, const std::string& name, const std::string& value,
            const std::string& variable) const {
    check(nc_put_att_text(ncid, varid, name.c_str(), value.size(), value.c_str()),
          "writing attribute " + name, variable);
  }
  void number(int ncid, int varid, const std::string& name, double value,
              const std::string& variable) const {
    check(nc_put_att_double(ncid, varid, name.c_str(), NC_DOUBLE, 1, &value),
          "writing attribute " + name, variable);
  }

 private:
  std::string path_;
};

}  // namespace

void writeSlpNetcdf(const std::string& path, const SlpAnalysisResult& result,
                    const std::string& start_date, const SlpAnalysisOptions& options,
                    const std::string& history) {
  const std::string tmp = temporaryPath(path).string();
  NcWriter w(tmp);
  int ncid = -1;
  w.check(nc_create(tmp.c_str(), NC_NETCDF4 | NC_CLOBBER, &ncid), "creating file", "-");
  try {
    const SlpGrid& grid = result.grid;
    const std::size_t nt = result.days.size(), ny = grid.ny(), nx = grid.nx();
    int time_dim, y_dim, x_dim, nv_dim;
    w.check(nc_def_dim(ncid, "time", nt, &time_dim), "defining dimension", "time");
    w.check(nc_def_dim(ncid, "y", ny, &y_dim), "defining dimension", "y");
    w.check(nc_def_dim(ncid, "x", nx, &x_dim), "defining dimension", "x");
    w.check(nc_def_dim(ncid, "nv", 2, &nv_dim), "defining dimension", "nv");
    auto define = [&](const std::string& name, nc_type type, std::vector<int> dims,
                      const std::string& units, const std::string& long_name,
                      const std::string& standard_name) {
      int varid;
      w.check(
          nc_def_var(ncid, name.c_str(), type, static_cast<int>(dims.size()), dims.data(), &varid),
          "defining variable", name);
      if (dims.size() == 3) {
        const std::size_t chunk[3] = {1, ny, nx};
        w.check(nc_def_var_chunking(ncid, varid, NC_CHUNKED, chunk), "setting chunking", name);
        w.check(nc_def_var_deflate(ncid, varid, 1, 1, 5), "setting compression", name);
      }
      if (!units.empty()) w.text(ncid, varid, "units", units, name);
      w.text(ncid, varid, "long_name", long_name, name);
      if (!standard_name.empty()) w.text(ncid, varid, "standard_name", standard_name, name);
      return varid;
    };
    const bool stereographic = options.crs == "EPSG:3413";
    const std::string reference = "days since " + start_date + " 00:00:00";
    const int time_id = define("time", NC_DOUBLE, {time_dim}, reference,
                               "centre of the UTC day of the daily analysis", "time");
    w.text(ncid, time_id, "calendar", "standard", "time");
    w.text(ncid, time_id, "axis", "T", "time");
    w.text(ncid, time_id, "bounds", "time_bnds", "time");
    const int bnds_id = define("time_bnds", NC_DOUBLE, {time_dim, nv_dim}, reference,
                               "UTC day averaged by the analysis", "");
    const int y_id = define("y", NC_DOUBLE, {y_dim}, "m", "y coordinate of projection",
                            "projection_y_coordinate");
    w.text(ncid, y_id, "axis", "Y", "y");
    const int x_id = define("x", NC_DOUBLE, {x_dim}, "m", "x coordinate of projection",
                            "projection_x_coordinate");
    w.text(ncid, x_id, "axis", "X", "x");
    const int lat_id =
        define("lat", NC_DOUBLE, {y_dim, x_dim}, "degrees_north", "latitude", "latitude");
    const int lon_id =
        define("lon", NC_DOUBLE, {y_dim, x_dim}, "degrees_east", "longitude", "longitude");
    const int crs_id = define("crs", NC_INT, {}, "", "coordinate reference system", "");
    if (stereographic) {
      w.text(ncid, crs_id, "grid_mapping_name", "polar_stereographic", "crs");
      w.number(ncid, crs_id, "latitude_of_projection_origin", 90.0, "crs");
      w.number(ncid, crs_id, "straight_vertical_longitude_from_pole", -45.0, "crs");
      w.number(ncid, crs_id, "standard_parallel", 70.0, "crs");
      w.number(ncid, crs_id, "false_easting", 0.0, "crs");
      w.number(ncid, crs_id, "false_northing", 0.0, "crs");
      w.number(ncid, crs_id, "semi_major_axis", 6378137.0, "crs");
      w.number(ncid, crs_id, "inverse_flattening", 298.257223563, "crs");
      w.text(ncid, crs_id, "epsg_code", "EPSG:3413", "crs");
    } else {
      w.text(ncid, crs_id, "crs", options.crs, "crs");
    }
    const int n_obs_id = define("n_obs", NC_INT, {time_dim}, "1",
                                "number of buoy-day pressure means used by the analysis", "");
    const int n_rej_id =
        define("n_rejected", NC_INT, {time_dim}, "1",
               "number of buoy-day pressure means rejected by quality control", "");
    const int bg_id = define("slp_background", NC_DOUBLE, {time_dim}, "Pa",
                             "background (mean of the day's accepted buoy pressures)", "");

    // Lossy BitRound quantisation keeps `bits` mantissa bits (relative error <= 2^-(bits+1)), so
    // the fields compress well: slp 17 bits (<= 0.25 Pa below 1.31e5 Pa), winds 10 bits
    // (<= 0.008 m/s below 32 m/s), the error 8 bits (0.2 %).
    struct Field {
      std::string name, units, long_name, standard_name;
      Eigen::MatrixXd DailySlpField::*member;
      int bits = 10;
    };
    std::vector<Field> fields = {
        {"slp", "Pa", "sea-level pressure, optimal interpolation of buoy pressures",
         "air_pressure_at_mean_sea_level", &DailySlpField::slp, 17},
        {"slp_error", "Pa", "analysis error standard deviation of slp (OI formula)", "",
         &DailySlpField::slp_error, 8},
        {"ug", "m s-1",
         "geostrophic wind, component along the grid x axis (model plane, not eastward)", "",
         &DailySlpField::ug},
        {"vg", "m s-1",
         "geostrophic wind, component along the grid y axis (model plane, not northward)", "",
         &DailySlpField::vg},
        {"ug_east", "m s-1", "geostrophic wind, eastward component", "", &DailySlpField::ug_east},
        {"vg_north", "m s-1", "geostrophic wind, northward component", "",
         &DailySlpField::vg_north},
    };
    if (options.analyse_wind) {
      fields.push_back({"wind_u", "m s-1",
                        "reanalysis near-surface wind at the buoys (iWindE/N_0Layer) by optimal "
                        "interpolation, grid x component",
                        "", &DailySlpField::wind_u});
      fields.push_back({"wind_v", "m s-1",
                        "reanalysis near-surface wind at the buoys (iWindE/N_0Layer) by optimal "
                        "interpolation, grid y component",
                        "", &DailySlpField::wind_v});
    }
    std::vector<int> field_ids;
    const float fill = NC_FILL_FLOAT;
    for (const Field& f : fields) {
      const int id =
          define(f.name, NC_FLOAT, {time_dim, y_dim, x_dim}, f.units, f.long_name, f.standard_name);
      w.check(nc_def_var_fill(ncid, id, 0, &fill), "setting fill value", f.name);
      w.check(nc_def_var_quantize(ncid, id, NC_QUANTIZE_BITROUND, f.bits), "setting quantisation",
              f.name);
      w.text(ncid, id, "coordinates", "lat lon", f.name);
      w.text(ncid, id, "grid_mapping", "crs", f.name);
      field_ids.push_back(id);
    }

    w.text(ncid, NC_GLOBAL, "Conventions", "CF-1.8", "global");
    w.text(ncid, NC_GLOBAL, "title",
           "Daily sea-level pressure and geostrophic wind from IABP buoy pressures", "global");
    w.text(ncid, NC_GLOBAL, "source",
           "optimal interpolation of daily buoy-mean pressures (seaice forcing slp); data: "
           "International Arctic Buoy Programme",
           "global");
    w.text(ncid, NC_GLOBAL, "history", history, "global");
    w.text(ncid, NC_GLOBAL, "references", "docs/forcing-slp.md", "global");
    w.text(ncid, NC_GLOBAL, "covariance_model",
           options.covariance == CovarianceModel::kGaussian ? "gaussian" : "soar", "global");
    w.number(ncid, NC_GLOBAL, "length_scale_m", options.length_scale, "global");
    w.number(ncid, NC_GLOBAL, "background_error_std_Pa", options.background_error_std, "global");
    w.number(ncid, NC_GLOBAL, "measured_error_std_Pa", options.measured_error_std, "global");
    w.number(ncid, NC_GLOBAL, "reanalysis_error_std_Pa", options.reanalysis_error_std, "global");
    w.number(ncid, NC_GLOBAL, "air_density_kg_m-3", options.air_density, "global");
    w.check(nc_enddef(ncid), "leaving define mode", "-");

    std::vector<double> time(nt), bounds(2 * nt), n_bg(nt);
    std::vector<int> n_obs(nt), n_rej(nt);
    const double start = static_cast<double>(daysFromDateString(start_date)) * kSecondsPerDay;
    for (std::size_t k = 0; k < nt; ++k) {
      const double day = (result.days[k].day_start_unix - start) / kSecondsPerDay;
      time[k] = day + 0.5;
      bounds[2 * k] = day;
      bounds[2 * k + 1] = day + 1.0;
      n_obs[k] = static_cast<int>(result.days[k].n_obs);
      n_rej[k] = static_cast<int>(result.days[k].n_rejected);
      n_bg[k] = result.days[k].background;
    }
    if (nt > 0) {
      w.check(nc_put_var_double(ncid, time_id, time.data()), "writing", "time");
      w.check(nc_put_var_double(ncid, bnds_id, bounds.data()), "writing", "time_bnds");
      w.check(nc_put_var_int(ncid, n_obs_id, n_obs.data()), "writing", "n_obs");
      w.check(nc_put_var_int(ncid, n_rej_id, n_rej.data()), "writing", "n_rejected");
      w.check(nc_put_var_double(ncid, bg_id, n_bg.data()), "writing", "slp_background");
    }
    w.check(nc_put_var_double(ncid, x_id, grid.x.data()), "writing", "x");
    w.check(nc_put_var_double(ncid, y_id, grid.y.data()), "writing", "y");
    // Eigen is column-major; NetCDF wants (y, x) with x fastest.
    auto rowMajor = [&](const Eigen::MatrixXd& m) {
      std::vector<double> out(ny * nx);
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i)
          out[j * nx + i] = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
      return out;
    };
    w.check(nc_put_var_double(ncid, lat_id, rowMajor(grid.lat_deg).data()), "writing", "lat");
    w.check(nc_put_var_double(ncid, lon_id, rowMajor(grid.lon_deg).data()), "writing", "lon");
    const int crs_value = 0;
    w.check(nc_put_var_int(ncid, crs_id, &crs_value), "writing", "crs");
    std::vector<float> slab(ny * nx);
    for (std::size_t f = 0; f < fields.size(); ++f) {
      for (std::size_t k = 0; k < nt; ++k) {
        const Eigen::MatrixXd& m = result.days[k].*(fields[f].member);
        for (std::size_t j = 0; j < ny; ++j)
          for (std::size_t i = 0; i < nx; ++i) {
            const double v = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
            slab[j * nx + i] = std::isfinite(v) ? static_cast<float>(v) : fill;
          }
        const std::size_t origin[3] = {k, 0, 0}, count[3] = {1, ny, nx};
        w.check(nc_put_vara_float(ncid, field_ids[f], origin, count, slab.data()), "writing",
                fields[f].name);
      }
    }
    w.check(nc_close(ncid), "closing", "-");
    ncid = -1;
  } catch (...) {
    if (ncid >= 0) nc_close(ncid);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  moveIntoPlace(tmp, path);
}

}  // namespace seaice
