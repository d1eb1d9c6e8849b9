// The NetCDF writer of the daily SLP analysis (slp_analysis.h; docs/forcing-slp.md).
#include "seaice/observations/slp_analysis.h"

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

#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/observations/land_mask.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

// ---------------------------------------------------------------------------------------------
// NetCDF output
// ---------------------------------------------------------------------------------------------

void writeSlpNetcdf(const std::string& path, const SlpAnalysisResult& result,
                    const std::string& start_date, const SlpAnalysisOptions& options,
                    const std::string& history) {
  using netcdf::Type;
  const std::string tmp = temporaryPath(path).string();
  try {
    netcdf::File file(tmp, netcdf::Mode::kCreate);
    const SlpGrid& grid = result.grid;
    const std::size_t nt = result.days.size(), ny = grid.ny(), nx = grid.nx();
    const netcdf::Dimension time_dim = file.defineDimension("time", nt);
    const netcdf::Dimension y_dim = file.defineDimension("y", ny);
    const netcdf::Dimension x_dim = file.defineDimension("x", nx);
    const netcdf::Dimension nv_dim = file.defineDimension("nv", 2);
    auto define = [&](const std::string& name, Type type, std::vector<netcdf::Dimension> dims,
                      const std::string& units, const std::string& long_name,
                      const std::string& standard_name) {
      const netcdf::Variable var = file.defineVariable(name, type, dims);
      if (dims.size() == 3) {
        var.setChunking({1, ny, nx});
        var.setDeflate(true, 5);
      }
      if (!units.empty()) var.putText("units", units);
      var.putText("long_name", long_name);
      if (!standard_name.empty()) var.putText("standard_name", standard_name);
      return var;
    };
    const bool stereographic = options.crs == "EPSG:3413";
    const std::string reference = "days since " + start_date + " 00:00:00";
    const netcdf::Variable time_var = define("time", Type::kDouble, {time_dim}, reference,
                                             "centre of the UTC day of the daily analysis", "time");
    time_var.putText("calendar", "standard");
    time_var.putText("axis", "T");
    time_var.putText("bounds", "time_bnds");
    const netcdf::Variable bnds_var = define("time_bnds", Type::kDouble, {time_dim, nv_dim},
                                             reference, "UTC day averaged by the analysis", "");
    const netcdf::Variable y_var = define("y", Type::kDouble, {y_dim}, "m",
                                          "y coordinate of projection", "projection_y_coordinate");
    y_var.putText("axis", "Y");
    const netcdf::Variable x_var = define("x", Type::kDouble, {x_dim}, "m",
                                          "x coordinate of projection", "projection_x_coordinate");
    x_var.putText("axis", "X");
    const netcdf::Variable lat_var =
        define("lat", Type::kDouble, {y_dim, x_dim}, "degrees_north", "latitude", "latitude");
    const netcdf::Variable lon_var =
        define("lon", Type::kDouble, {y_dim, x_dim}, "degrees_east", "longitude", "longitude");
    const netcdf::Variable crs =
        define("crs", Type::kInt, {}, "", "coordinate reference system", "");
    if (stereographic) {
      crs.putText("grid_mapping_name", "polar_stereographic");
      crs.put("latitude_of_projection_origin", 90.0);
      crs.put("straight_vertical_longitude_from_pole", -45.0);
      crs.put("standard_parallel", 70.0);
      crs.put("false_easting", 0.0);
      crs.put("false_northing", 0.0);
      crs.put("semi_major_axis", 6378137.0);
      crs.put("inverse_flattening", 298.257223563);
      crs.putText("epsg_code", "EPSG:3413");
    } else {
      crs.putText("crs", options.crs);
    }
    const netcdf::Variable n_obs_var =
        define("n_obs", Type::kInt, {time_dim}, "1",
               "number of buoy-day pressure means used by the analysis", "");
    const netcdf::Variable n_rej_var =
        define("n_rejected", Type::kInt, {time_dim}, "1",
               "number of buoy-day pressure means rejected by quality control", "");
    const netcdf::Variable bg_var =
        define("slp_background", Type::kDouble, {time_dim}, "Pa",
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
    std::vector<netcdf::Variable> field_vars;
    const float fill = netcdf::kDefaultFillFloat;
    for (const Field& f : fields) {
      const netcdf::Variable var = define(f.name, Type::kFloat, {time_dim, y_dim, x_dim}, f.units,
                                          f.long_name, f.standard_name);
      var.setFill(fill);
      var.setQuantize(f.bits);
      var.putText("coordinates", "lat lon");
      var.putText("grid_mapping", "crs");
      field_vars.push_back(var);
    }

    file.putText("Conventions", "CF-1.8");
    file.putText("title", "Daily sea-level pressure and geostrophic wind from IABP buoy pressures");
    file.putText("source",
                 "optimal interpolation of daily buoy-mean pressures (seaice forcing slp); data: "
                 "International Arctic Buoy Programme");
    file.putText("history", history);
    file.putText("references", "docs/forcing-slp.md");
    file.putText("covariance_model",
                 options.covariance == CovarianceModel::kGaussian ? "gaussian" : "soar");
    file.put("length_scale_m", options.length_scale);
    file.put("background_error_std_Pa", options.background_error_std);
    file.put("measured_error_std_Pa", options.measured_error_std);
    file.put("reanalysis_error_std_Pa", options.reanalysis_error_std);
    file.put("air_density_kg_m-3", options.air_density);
    file.endDefinitions();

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
    time_var.write(time);
    bnds_var.write(bounds);
    n_obs_var.write(n_obs);
    n_rej_var.write(n_rej);
    bg_var.write(n_bg);
    x_var.write(grid.x);
    y_var.write(grid.y);
    // Eigen is column-major; NetCDF wants (y, x) with x fastest.
    auto rowMajor = [&](const Eigen::MatrixXd& m) {
      std::vector<double> out(ny * nx);
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i)
          out[j * nx + i] = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
      return out;
    };
    lat_var.write(rowMajor(grid.lat_deg));
    lon_var.write(rowMajor(grid.lon_deg));
    crs.write(std::vector<int>{0});
    std::vector<float> slab(ny * nx);
    for (std::size_t f = 0; f < fields.size(); ++f) {
      for (std::size_t k = 0; k < nt; ++k) {
        const Eigen::MatrixXd& m = result.days[k].*(fields[f].member);
        for (std::size_t j = 0; j < ny; ++j)
          for (std::size_t i = 0; i < nx; ++i) {
            const double v = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
            slab[j * nx + i] = std::isfinite(v) ? static_cast<float>(v) : fill;
          }
        field_vars[f].write({k, 0, 0}, {1, ny, nx}, slab.data());
      }
    }
    file.close();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  moveIntoPlace(tmp, path);
}

}  // namespace seaice
