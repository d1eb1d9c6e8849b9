// `seaice reanalysis SCENE.toml --buoys PATH --output DIR [--days D] [--folds K]
//  [--region-folds R] [--region-block-km S] [--mode filter|smoother]
//  [--method analysis|letkf [--members N]] [--exclude-buoys FILE|LIST]
//  [--set k=v]... [--threads N]`: parses
// and calls runReanalysis (assimilation/reanalysis.h), which does the work.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "seaice/assimilation/reanalysis.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addReanalysisCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, buoys, output, mode = "filter", method = "analysis", exclude;
    double days = -1.0;
    int folds = 5, region_folds = 2, threads = 0, members = 0;
    double region_block_km = 500.0;
    double max_fix_interval_days = 0.0;
    bool quiet = false, no_figure = false;
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "reanalysis",
      "the cycled analysis with every buoy (DIR, a run directory) and K cross-validation analyses "
      "each withholding one fold (DIR/folds/k); writes DIR/reanalysis.json and DIR/report.md");
  cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
  cmd->add_option("--buoys", args->buoys, "buoys: IABP CSV directory, CSV or trajectory .nc")
      ->required();
  cmd->add_option("--output,-o", args->output, "output directory")->required();
  cmd->add_option("--days", args->days, "length in days (default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--folds", args->folds, "cross-validation folds K (0: the product alone)");
  cmd->add_option("--region-folds", args->region_folds,
                  "leave-region-out folds R (0: none): each withholds one group of blocks");
  cmd->add_option("--region-block-km", args->region_block_km,
                  "side of the leave-region-out blocks (km)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mode", args->mode,
                  "filter (default: the observations up to each cycle) or smoother (Ceres over "
                  "windows, with the observations after each cycle too)");
  cmd->add_option("--method", args->method,
                  "analysis (default: the cycled analysis) or letkf (the ensemble filter)");
  cmd->add_option("--members", args->members,
                  "with --method letkf: members (default: the scene's ensemble.members)");
  cmd->add_option("--exclude-buoys", args->exclude,
                  "buoys never used, scored: a file of ids or a comma-separated list");
  cmd->add_option("--max-fix-interval-days", args->max_fix_interval_days,
                  "also score each fold's withheld buoys at their own fix intervals of 1 to D "
                  "days, pooled (default 0: off)");
  cmd->add_option("--threads", args->threads,
                  "threads in all (default: the machine's cores): N analyses at a time")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", args->sets, "override a scene key: section.key=value (repeatable)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress lines");
  cmd->add_flag("--no-figure", args->no_figure,
                "no DIR/reanalysis_monthly.png and reanalysis_maps.png");
  cmd->callback([args, &exit_code] {
    exit_code = runCommand("reanalysis", [&] {
      ReanalysisOptions options;
      options.buoys = args->buoys;
      options.output = args->output;
      options.days = args->days;
      options.folds = args->folds;
      options.region_folds = args->region_folds;
      options.region_block_size = args->region_block_km * 1e3;
      options.max_fix_interval = args->max_fix_interval_days * 86400.0;  // s
      options.mode = args->mode;
      options.method = args->method;
      options.members = args->members;
      options.threads = args->threads;
      options.quiet = args->quiet;
      options.figure = !args->no_figure;
      if (!args->exclude.empty()) options.selection.exclude = parseBuoyList(args->exclude);
      std::string error;
      if (!options.IsValid(&error)) throw std::invalid_argument(error);
      const Scene scene = loadScene(args->scene, args->sets);
      const ReanalysisResult result = runReanalysis(scene, options);
      std::cout << "reanalysis in " << args->output << "; withheld RMS over the folds "
                << result.pooled.rms_withheld << " m/s (free run " << result.pooled.rms_free
                << ")\n";
    });
  });
}

}  // namespace seaice::cli
