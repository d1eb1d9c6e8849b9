// `seaice run SCENE.toml --output DIR [--days D] [--threads N] [--restart FILE] [--set k=v]...`
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addRunCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, output, restart;
    double days = -1.0;
    int threads = 0;
    bool quiet = false;
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  auto* run =
      app.add_subcommand("run", "run a scene and write cells.nc, restarts and summary.json");
  run->add_option("scene", args->scene, "scene file (TOML)")->required();
  run->add_option("--output,-o", args->output, "output directory")->required();
  run->add_option("--days", args->days, "length of this run in days (default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--threads", args->threads, "OpenMP threads")->check(CLI::PositiveNumber);
  run->add_option("--restart", args->restart, "continue from this restart file");
  run->add_option("--set", args->sets, "override a scene key: section.key=value (repeatable)");
  run->add_flag("--quiet,-q", args->quiet, "no progress lines");
  run->callback([args, &exit_code] {
    exit_code = runCommand("run", [&] {
      const Scene scene = loadScene(args->scene, args->sets);
      SimulationOptions options;
      options.output_dir = args->output;
      options.days = args->days;
      options.restart_file = args->restart;
      options.threads = args->threads;
      options.quiet = args->quiet;
      const SimulationResult result = runSimulation(scene, options);
      std::cout << "outputs in " << args->output << " (summary: " << result.summary_path << ")\n";
    });
  });
}

void addSceneKeysCommand(CLI::App& app, int& exit_code) {
  auto* keys = app.add_subcommand("scene-keys", "list every scene key with default, range, units");
  keys->callback([&exit_code] {
    std::cout << describeSceneKeys();
    exit_code = 0;
  });
}

}  // namespace seaice::cli
