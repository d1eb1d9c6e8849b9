// corrections.nc (correction_fields_output.h).
#include "seaice/assimilation/correction_fields_output.h"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "cf_raster.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/time_utils.h"

namespace seaice {

std::vector<std::complex<double>> correctionOnRaster(const CurrentCorrectionGrid& grid,
                                                     const Eigen::VectorXcd& coefficients,
                                                     const GridSpec& raster) {
  if (coefficients.size() != grid.centres()) {
    throw std::invalid_argument("correction on a raster: " + std::to_string(coefficients.size()) +
                                " coefficients for " + std::to_string(grid.centres()) + " centres");
  }
  std::vector<std::complex<double>> out(static_cast<std::size_t>(raster.nx) * raster.ny);
  std::vector<int> near;
  std::vector<double> phi;
  for (int j = 0; j < raster.ny; ++j) {
    for (int i = 0; i < raster.nx; ++i) {
      grid.basisNear(raster.x0 + i * raster.spacing, raster.y0 + j * raster.spacing, 5.0, near,
                     phi);
      std::complex<double> sum(0.0, 0.0);
      for (std::size_t a = 0; a < near.size(); ++a) sum += coefficients(near[a]) * phi[a];
      out[static_cast<std::size_t>(j) * raster.nx + i] = sum;
    }
  }
  return out;
}

void writeCorrectionFields(const std::string& path, const CorrectionFields& fields,
                           const std::string& projection, const std::string& start_date,
                           const std::string& scene_name) {
  const int n = fields.grid.centres();
  const std::size_t points = static_cast<std::size_t>(fields.raster.nx) * fields.raster.ny;
  for (const CorrectionFieldsCycle& c : fields.cycles) {
    if (c.coefficients.size() != 2 * n || (c.analysed && (c.variances.current.size() != points ||
                                                          c.variances.wind.size() != points))) {
      throw std::invalid_argument(path + ": a cycle's coefficients or error maps do not fit the " +
                                  std::to_string(n) + " centres and " + std::to_string(points) +
                                  " raster points");
    }
  }
  const double start_day = static_cast<double>(daysFromDateString(start_date));  // since epoch
  writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
    using netcdf::Type;
    netcdf::File file(temporary.string(), netcdf::Mode::kCreate);
    const netcdf::Dimension dim_t = file.defineDimension("time", netcdf::kUnlimited);
    const netcdf::Dimension dim_bounds = file.defineDimension("nv", 2);
    const netcdf::Dimension dim_y =
        file.defineDimension("y", static_cast<std::size_t>(fields.raster.ny));
    const netcdf::Dimension dim_x =
        file.defineDimension("x", static_cast<std::size_t>(fields.raster.nx));
    const netcdf::Variable var_t = file.defineVariable("time", Type::kDouble, {dim_t});
    var_t.putText("units", "days since 1970-01-01 00:00:00");
    var_t.putText("standard_name", "time");
    var_t.putText("calendar", "standard");
    var_t.putText("long_name", "start of the analysis cycle the corrections act over");
    var_t.putText("bounds", "time_bnds");
    const netcdf::Variable var_bounds =
        file.defineVariable("time_bnds", Type::kDouble, {dim_t, dim_bounds});
    var_bounds.putText("units", "days since 1970-01-01 00:00:00");
    const netcdf::Variable var_analysed = file.defineVariable("analysed", Type::kInt, {dim_t});
    var_analysed.putText("long_name",
                         "1: the cycle was analysed; 0: too few innovations, the fields carried "
                         "over and no error estimate");
    std::optional<netcdf::Variable> scale_drag, scale_turning;
    if (fields.wind_scaled) {
      scale_drag = file.defineVariable("wind_scale_drag_factor", Type::kDouble, {dim_t});
      scale_drag->putText("units", "1");
      scale_drag->putText("long_name",
                          "|1 + epsilon|^2: the factor of the air stress's drag from the analysed "
                          "scale of the wind, (1 + epsilon) W");
      scale_turning = file.defineVariable("wind_scale_turning", Type::kDouble, {dim_t});
      scale_turning->putText("units", "degree");
      scale_turning->putText(
          "long_name", "-arg(1 + epsilon): the analysed turn of the wind, clockwise positive");
    }
    const CfRaster coordinates = defineCfRaster(file, dim_y, dim_x, projection);
    const double fill = 9.96921e36;
    auto def = [&](const char* name, const std::string& long_name) {
      const netcdf::Variable var = file.defineVariable(name, Type::kDouble, {dim_t, dim_y, dim_x});
      var.putText("units", "m/s");
      var.putText("long_name", long_name);
      var.setFill(fill);
      markCfRasterField(var, coordinates);
      return var;
    };
    const netcdf::Variable current_u =
        def("current_correction_u", "correction added to the ocean current, x component");
    const netcdf::Variable current_v =
        def("current_correction_v", "correction added to the ocean current, y component");
    const netcdf::Variable wind_u =
        def("wind_correction_u", "correction added to the 10 m wind, x component");
    const netcdf::Variable wind_v =
        def("wind_correction_v", "correction added to the 10 m wind, y component");
    const netcdf::Variable current_error =
        def("current_correction_error",
            "the filter's error estimate of the current correction: standard deviation of each "
            "component (sqrt(phi^T Re(P^a) phi))");
    const netcdf::Variable wind_error =
        def("wind_correction_error",
            "the filter's error estimate of the wind correction: standard deviation of each "
            "component (sqrt(phi^T Re(P^a) phi))");
    for (const auto& var : {current_u, current_v}) {
      var.putText("ancillary_variables", "current_correction_error");
    }
    for (const auto& var : {wind_u, wind_v})
      var.putText("ancillary_variables", "wind_correction_error");
    file.putText("Conventions", "CF-1.8");
    file.putText("title", "Analysed wind and ocean-current corrections of " + scene_name);
    file.putText("analysis_mode", fields.mode);
    file.putText("errors",
                 fields.mode == "smoother"
                     ? "the filter's analysis errors (the smoother's own covariance is not "
                       "computed; for a linear-Gaussian model it is at most the filter's)"
                     : "the filter's analysis errors");
    file.put("basis_centre_spacing_m",
             std::vector<double>{fields.grid.spacingX(), fields.grid.spacingY()});
    file.put("basis_radius_m", fields.grid.radius());
    file.put("cycle_seconds", fields.cycle);
    file.endDefinitions();

    writeCfRaster(coordinates, fields.raster, projection);
    const std::vector<std::size_t> count = {1, static_cast<std::size_t>(fields.raster.ny),
                                            static_cast<std::size_t>(fields.raster.nx)};
    std::vector<double> re(points), im(points);
    for (std::size_t record = 0; record < fields.cycles.size(); ++record) {
      const CorrectionFieldsCycle& c = fields.cycles[record];
      const double t = start_day + c.time / 86400.0;
      var_t.write({record}, {1}, &t);
      const double bounds[2] = {t, t + fields.cycle / 86400.0};
      var_bounds.write({record, 0}, {1, 2}, bounds);
      const int analysed = c.analysed ? 1 : 0;
      var_analysed.write({record}, {1}, &analysed);
      if (fields.wind_scaled) {
        const double drag = std::norm(c.wind_scale);
        const double turning = -std::arg(c.wind_scale) * 180.0 / M_PI;
        scale_drag->write({record}, {1}, &drag);
        scale_turning->write({record}, {1}, &turning);
      }
      const std::vector<std::size_t> start = {record, 0, 0};
      for (int field = 0; field < 2; ++field) {
        const std::vector<std::complex<double>> values =
            correctionOnRaster(fields.grid, c.coefficients.segment(field * n, n), fields.raster);
        for (std::size_t p = 0; p < points; ++p) {
          re[p] = values[p].real();
          im[p] = values[p].imag();
        }
        (field == 0 ? current_u : wind_u).write(start, count, re.data());
        (field == 0 ? current_v : wind_v).write(start, count, im.data());
      }
      for (int field = 0; field < 2; ++field) {
        const std::vector<double>& variance = field == 0 ? c.variances.current : c.variances.wind;
        for (std::size_t p = 0; p < points; ++p) {
          re[p] = c.analysed ? std::sqrt(variance[p]) : fill;
        }
        (field == 0 ? current_error : wind_error).write(start, count, re.data());
      }
    }
    file.close();
  });
}

}  // namespace seaice
