// `seaice validate --run RUNDIR --buoys PATH --output DIR [--exclude-buoys FILE|LIST] [--split K/N]
// [--from DATE --to DATE] [--model-velocity displacement|instantaneous]
// [--max-fix-interval-days D]`
#include <spdlog/spdlog.h>

#include <stdexcept>

#include "commands.h"
#include "seaice/observations/buoy_selection.h"
#include "seaice/observations/validate.h"

namespace seaice::cli {

void addValidateCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ValidateOptions>();
  auto exclude = std::make_shared<std::string>();
  auto split = std::make_shared<std::string>();
  auto* cmd =
      app.add_subcommand("validate", "compare model runs with buoy drift (paper section 3)");
  cmd->add_option("--run", options->runs, "run directory (repeat to compare runs side by side)")
      ->required();
  cmd->add_option("--buoys", options->buoys, "IABP CSV folder or file, or CF trajectory .nc")
      ->required();
  cmd->add_option("--output,-o", options->output, "output directory")->required();
  cmd->add_option("--exclude-buoys", *exclude,
                  "buoys left out: a file of ids or a comma-separated list");
  cmd->add_option("--split", *split,
                  "score only part K of a deterministic N-way split of the buoy ids (K/N)");
  cmd->add_option("--from", options->from, "first day (YYYY-MM-DD, inclusive)");
  cmd->add_option("--to", options->to, "last day (YYYY-MM-DD, inclusive)");
  cmd->add_option("--free-drift-run", options->free_drift_run,
                  "run directory of the same scene with physics.rheology=none (baseline)");
  cmd->add_option("--interpolation-length-km", options->model_operator.interpolation_length,
                  "SPH length of the model-to-buoy operator (km)")
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 1e3); });
  auto velocity = std::make_shared<std::string>("displacement");
  cmd->add_option("--model-velocity", *velocity,
                  "model velocity compared with the buoys' daily displacement: displacement "
                  "(cells.nc u_mean/v_mean, default) or instantaneous (u/v)")
      ->check(CLI::IsMember({"displacement", "instantaneous"}));
  auto max_fix_interval_days = std::make_shared<double>(0.0);
  cmd->add_option("--max-fix-interval-days", *max_fix_interval_days,
                  "also score records further apart than 12 h (RGPS-style fixes) by their mean "
                  "velocity over intervals of 1 to D days (0: daily velocities only)");
  cmd->callback([options, exclude, split, velocity, max_fix_interval_days, &exit_code] {
    options->model_velocity = modelVelocityKindFromString(*velocity);
    options->max_fix_interval = *max_fix_interval_days * 86400.0;  // s
    try {
      if (!exclude->empty()) options->selection.exclude = parseBuoyList(*exclude);
      if (!split->empty()) parseSplit(*split, options->selection);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      exit_code = 2;
      return;
    }
    exit_code = runValidation(*options);
  });
}

}  // namespace seaice::cli
