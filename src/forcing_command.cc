// `seaice forcing slp --buoys DIR --start DATE --end DATE --output FILE.nc [options]`: daily SLP
// analysis by optimal interpolation of IABP buoy pressures and the geostrophic wind
// (seaice/observations/slp_analysis.h, docs/forcing-slp.md).
#include "forcing_command.h"

#ifdef SEAICE_HAVE_OBSERVATIONS  // the analysis is in the observations library

#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <memory>

#include "seaice/observations/slp_analysis.h"

namespace seaice::cli {

void addForcingCommand(CLI::App& app, int& exit_code) {
  auto* forcing = app.add_subcommand("forcing", "build forcing files from data");
  forcing->require_subcommand(1);

  struct Args {
    std::string buoys, start, end, output, source = "BP", covariance = "soar";
    double grid_spacing_km = 100.0, length_scale_km = 850.0, extent_km = 3000.0;
    double background_error_hpa = 8.0, measured_error_hpa = 1.0, reanalysis_error_hpa = 0.7;
    double air_density = 1.3;
    bool wind = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  auto* slp = forcing->add_subcommand(
      "slp",
      "daily sea-level pressure (optimal interpolation of buoy pressures) and geostrophic "
      "wind on a polar stereographic grid, CF-NetCDF");
  slp->add_option("--buoys", args->buoys, "directory of IABP buoy CSV files")->required();
  slp->add_option("--start", args->start, "first day, YYYY-MM-DD")->required();
  slp->add_option("--end", args->end, "day after the last, YYYY-MM-DD (exclusive)")->required();
  slp->add_option("--output,-o", args->output, "output NetCDF file")->required();
  slp->add_option("--source", args->source,
                  "pressure column: BP (measured), iBP (reanalysis), both")
      ->capture_default_str();
  slp->add_option("--grid-spacing-km", args->grid_spacing_km, "grid spacing (km)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--extent-km", args->extent_km, "grid half width: x, y in [-E, E] (km)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--length-scale-km", args->length_scale_km, "covariance length scale L (km)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--covariance", args->covariance, "covariance model: gaussian or soar")
      ->capture_default_str();
  slp->add_option("--background-error-hpa", args->background_error_hpa,
                  "background error standard deviation (hPa)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--bp-error-hpa", args->measured_error_hpa,
                  "error standard deviation of a daily BP mean (hPa)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--ibp-error-hpa", args->reanalysis_error_hpa,
                  "error standard deviation of a daily iBP mean (hPa)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_option("--air-density", args->air_density, "air density rho_a (kg/m^3)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  slp->add_flag("--wind", args->wind,
                "also grid the reanalysis near-surface wind at the buoys (wind_u, wind_v)");
  slp->add_flag("--quiet,-q", args->quiet, "no summary lines");
  slp->callback([args, &exit_code] {
    try {
      const auto started = std::chrono::steady_clock::now();
      SlpAnalysisOptions options;
      options.extent = args->extent_km * 1e3;              // m
      options.grid_spacing = args->grid_spacing_km * 1e3;  // m
      options.length_scale = args->length_scale_km * 1e3;  // m
      options.covariance = parseCovarianceModel(args->covariance);
      options.background_error_std = args->background_error_hpa * 1e2;  // Pa
      options.measured_error_std = args->measured_error_hpa * 1e2;      // Pa
      options.reanalysis_error_std = args->reanalysis_error_hpa * 1e2;  // Pa
      options.air_density = args->air_density;                          // kg/m^3
      options.analyse_wind = args->wind;
      std::string why;
      if (!options.IsValid(&why)) throw std::invalid_argument(why);
      const PressureSource source = parsePressureSource(args->source);
      PressureQcCounts counts;
      const std::vector<PressureObservation> observations =
          loadIabpPressureObservations(args->buoys, args->start, args->end, source, &counts);
      for (const std::string& message : counts.messages) spdlog::warn("skipped {}", message);
      const SlpAnalysisResult result =
          analyseDailySlp(observations, args->start, args->end, options, counts);
      std::string history = "seaice forcing slp --buoys " + args->buoys + " --start " +
                            args->start + " --end " + args->end + " --source " + args->source +
                            " --grid-spacing-km " + std::to_string(args->grid_spacing_km) +
                            " --extent-km " + std::to_string(args->extent_km) +
                            " --length-scale-km " + std::to_string(args->length_scale_km) +
                            " --covariance " + args->covariance;
      if (args->wind) history += " --wind";
      writeSlpNetcdf(args->output, result, args->start, options, history);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (!args->quiet) {
        const PressureQcCounts& c = result.counts;
        std::cout << "files " << c.files << ", rows " << c.rows << ", unreadable "
                  << c.unreadable_rows << ", invalid position " << c.invalid_position
                  << ", non-increasing time " << c.non_increasing_time << ", on land " << c.on_land
                  << ", spike " << c.spike << ", stationary (kept) " << c.stationary
                  << ", in too-short tracks " << c.too_short << ", outside period "
                  << c.outside_period << "\n"
                  << "pressure values: missing " << c.missing_pressure << ", implausible "
                  << c.implausible_pressure << ", accepted " << c.accepted << "\n"
                  << "buoy-day means: " << c.daily_observations << " (dropped for < "
                  << options.min_daily_values << " records: " << c.too_few_daily_values
                  << "), rejected by background check " << c.background_rejected
                  << ", by cross-validation " << c.buddy_rejected << "\n"
                  << result.days.size() << " daily analyses written to " << args->output << " in "
                  << seconds << " s\n";
      }
      exit_code = 0;
    } catch (const std::exception& e) {
      spdlog::error("forcing slp failed: {}", e.what());
      exit_code = 1;
    }
  });
}

}  // namespace seaice::cli

#endif  // SEAICE_HAVE_OBSERVATIONS
