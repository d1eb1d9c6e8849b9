// `seaice assimilate SCENE.toml --buoys PATH --output DIR [--days D]
//  [--method nudging|analysis|letkf [--members N]]
//  [--exclude-buoys FILE|LIST] [--split K/N] [--set k=v]... [--threads N]
//  [--restart FILE [--free-restart FILE]]`: parses and calls
// runAssimilation (assimilation/assimilate.h), which does the work.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "seaice/assimilation/assimilate.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addAssimilateCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, buoys, output, method = "nudging", mode, exclude, split, restart,
                                      free_restart;
    double days = -1.0;
    double max_fix_interval_days = 0.0;
    int threads = 0, members = 0;
    bool quiet = false;
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "assimilate",
      "assimilate observed buoys (nudging, the cycled analysis of wind and current corrections, "
      "or the ensemble filter); writes the assimilating run (DIR), the free run (DIR/free), "
      "observations.nc, "
      "gridded_daily.nc and assimilation.json");
  cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
  cmd->add_option("--buoys", args->buoys, "buoys: IABP CSV directory, CSV or trajectory .nc")
      ->required();
  cmd->add_option("--output,-o", args->output, "output directory")->required();
  cmd->add_option("--days", args->days, "length of the run in days (default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--method", args->method,
                  "assimilation method: nudging, analysis (cycled Kalman analysis of wind and "
                  "current corrections) or letkf (the ensemble filter of [ensemble])");
  cmd->add_option("--members", args->members,
                  "with --method letkf: ensemble members (default: the scene's ensemble.members)");
  cmd->add_option("--mode", args->mode,
                  "with --method analysis: filter (observations up to each cycle) or smoother "
                  "(Ceres over windows with the later ones too; default: the scene's "
                  "assimilation.analysis_mode)");
  cmd->add_option("--exclude-buoys", args->exclude,
                  "buoys never used: a file of ids or a comma-separated list");
  cmd->add_option("--split", args->split,
                  "use only part K of a deterministic N-way split of the buoy ids (K/N)");
  cmd->add_option("--max-fix-interval-days", args->max_fix_interval_days,
                  "also score the withheld buoys at their own fix intervals of 1 to D days "
                  "(RGPS-style points, outages) as `seaice validate` does (default 0: off)");
  cmd->add_option("--threads", args->threads, "OpenMP threads of each of the two models")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", args->sets, "override a scene key: section.key=value (repeatable)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress lines");
  cmd->add_option("--restart", args->restart,
                  "continue the nudged run from this restart file (seaice assimilate or run) for "
                  "--days more days");
  cmd->add_option(
      "--free-restart", args->free_restart,
      "the free run's restart (default: FILE's namesake in free/ beside it, else FILE)");
  cmd->callback([args, &exit_code] {
    exit_code = runCommand("assimilate", [&] {
      AssimilateOptions options;
      options.buoys = args->buoys;
      options.output = args->output;
      options.days = args->days;
      options.max_fix_interval = args->max_fix_interval_days * 86400.0;  // s
      options.method = args->method;
      options.threads = args->threads;
      options.members = args->members;
      options.quiet = args->quiet;
      options.restart_file = args->restart;
      options.free_restart_file = args->free_restart;
      if (!args->exclude.empty()) options.selection.exclude = parseBuoyList(args->exclude);
      if (!args->split.empty()) parseSplit(args->split, options.selection);
      std::string error;
      if (!options.IsValid(&error)) throw std::invalid_argument(error);
      std::vector<std::string> sets = args->sets;
      if (!args->mode.empty()) {
        if (args->mode != "filter" && args->mode != "smoother") {
          throw std::invalid_argument("--mode " + args->mode + ": filter or smoother");
        }
        if (args->method != "analysis") {
          throw std::invalid_argument("--mode needs --method analysis (nudging has no mode)");
        }
        sets.push_back("assimilation.analysis_mode=\"" + args->mode + "\"");
      }
      const Scene scene = loadScene(args->scene, sets);
      const AssimilationResult result = runAssimilation(scene, options);
      std::cout << "outputs in " << args->output << " (" << args->method << "), " << args->output
                << "/free (free run); withheld daily-velocity RMS " << result.free_withheld.rms
                << " -> " << result.nudged_withheld.rms << " m/s\n";
    });
  });
}

}  // namespace seaice::cli
