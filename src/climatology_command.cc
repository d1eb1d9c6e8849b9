// `seaice compare-climatology --run RUNDIR --output DIR [--stride N] [--model-velocity ...]`:
// monthly mean model drift against the NSIDC-0116 monthly motion climatology.
#include "commands.h"
#include "seaice/observations/climatology_comparison.h"

namespace seaice::cli {

void addClimatologyCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ClimatologyComparisonOptions>();
  auto* cmd = app.add_subcommand(
      "compare-climatology", "monthly mean model drift against the NSIDC-0116 motion climatology");
  cmd->add_option("--run", options->run, "run directory (RUNDIR/cells.nc)")->required();
  cmd->add_option("--output,-o", options->output, "output directory")->required();
  cmd->add_option("--climatology", options->climatology_directory,
                  "NSIDC-0116 monthly climatology directory");
  cmd->add_option("--stride", options->stride,
                  "EASE-Grid cells (25 km) between comparison points (default 4: 100 km)");
  cmd->add_option("--min-day-fraction", options->min_day_fraction,
                  "fraction of a month's days a point must be covered by ice cells");
  auto velocity = std::make_shared<std::string>("displacement");
  cmd->add_option("--model-velocity", *velocity,
                  "displacement (cells.nc u_mean/v_mean, default) or instantaneous (u/v)")
      ->check(CLI::IsMember({"displacement", "instantaneous"}));
  cmd->callback([options, velocity, &exit_code] {
    options->model_velocity = modelVelocityKindFromString(*velocity);
    exit_code = runClimatologyComparison(*options);
  });
}

}  // namespace seaice::cli
