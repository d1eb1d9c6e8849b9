// `seaice forecast SCENE.toml --buoys PATH --output DIR [--days D] [--lead-days N]
//  [--exclude-buoys FILE|LIST] [--split K/N] [--set k=v]... [--threads N]`: parses and calls
// runForecasts (assimilation/forecast.h), which does the work.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "seaice/assimilation/forecast.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addForecastCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, buoys, output, exclude, split;
    double days = -1.0;
    int lead_days = 3, threads = 0;
    bool quiet = false, no_figure = false;
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "forecast",
      "forecasts of 1 to N days from the cycled analysis at every day, scored at the withheld "
      "buoys against persistence, the free run and climatology; writes DIR/forecast.json and "
      "DIR/report.md");
  cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
  cmd->add_option("--buoys", args->buoys, "buoys: IABP CSV directory, CSV or trajectory .nc")
      ->required();
  cmd->add_option("--output,-o", args->output, "output directory")->required();
  cmd->add_option("--days", args->days, "days of analysis (default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--lead-days", args->lead_days, "longest lead time N in days (default 3)");
  cmd->add_option("--exclude-buoys", args->exclude,
                  "buoys never used: a file of ids or a comma-separated list");
  cmd->add_option("--split", args->split,
                  "use only part K of a deterministic N-way split of the buoy ids (K/N)");
  cmd->add_option("--threads", args->threads, "OpenMP threads of each model")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", args->sets, "override a scene key: section.key=value (repeatable)");
  cmd->add_flag("--no-figure", args->no_figure, "no DIR/forecast_rms.png");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress lines");
  cmd->callback([args, &exit_code] {
    exit_code = runCommand("forecast", [&] {
      ForecastOptions options;
      options.buoys = args->buoys;
      options.output = args->output;
      options.days = args->days;
      options.lead_days = args->lead_days;
      options.threads = args->threads;
      options.quiet = args->quiet;
      options.figure = !args->no_figure;
      if (!args->exclude.empty()) options.selection.exclude = parseBuoyList(args->exclude);
      if (!args->split.empty()) parseSplit(args->split, options.selection);
      std::string error;
      if (!options.IsValid(&error)) throw std::invalid_argument(error);
      const Scene scene = loadScene(args->scene, args->sets);
      const ForecastResult result = runForecasts(scene, options);
      std::cout << "forecast.json in " << args->output << "; lead 1 day RMS "
                << result.leads.front().rms_forecast << " m/s (persistence "
                << result.leads.front().rms_persistence << ", free run "
                << result.leads.front().rms_free << ")\n";
    });
  });
}

}  // namespace seaice::cli
