// `seaice ensemble-twin SCENE.toml --output DIR [--truth K=V,...] [--truth-seed S] [--days D]
//  [--members N] [--set k=v]...`: parses and calls runEnsembleTwin (assimilation/ensemble_twin.h),
// which does the work.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/ensemble_twin.h"
#include "seaice/assimilation/twin.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addEnsembleTwinCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, output, truth;
    std::uint64_t truth_seed = 0;
    double days = -1.0;
    int members = 0;
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "ensemble-twin",
      "identical twin of the ensemble filter: a truth with other parameters (and, with "
      "--truth-seed, a realisation of the members' forcing errors) makes synthetic buoys, half of "
      "which `assimilate --method letkf` uses; writes DIR (the assimilate outputs) and "
      "DIR/ensemble_twin.json");
  cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
  cmd->add_option("--output,-o", args->output, "output directory")->required();
  cmd->add_option("--truth", args->truth, "keys of the truth run: KEY=VALUE[,KEY=VALUE...]");
  cmd->add_option("--truth-seed", args->truth_seed,
                  "seed of the truth's forcing errors (a realisation of the scene's [ensemble] "
                  "error model); 0 (default): none");
  cmd->add_option("--days", args->days, "length in days (default: the scene's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--members", args->members, "members (default: the scene's ensemble.members)");
  cmd->add_option("--set", args->sets, "override a scene key: section.key=value (repeatable)");
  cmd->callback([args, &exit_code] {
    exit_code = runCommand("ensemble-twin", [&] {
      EnsembleTwinOptions options;
      options.output = args->output;
      options.truth = args->truth.empty() ? SceneOverrides{} : parseKeyValueList(args->truth);
      options.truth_seed = args->truth_seed;
      options.days = args->days;
      options.members = args->members;
      const Scene scene = loadScene(args->scene, args->sets);
      const EnsembleTwinResult r = runEnsembleTwin(scene, options);
      const EnsembleAnalysis& e = *r.run.ensemble;
      for (std::size_t p = 0; p < e.parameters().size(); ++p) {
        std::cout << e.parameters()[p].key << ": truth " << r.truth[p] << ", ensemble "
                  << e.cycles().back().parameter_mean[p] << " +- "
                  << e.cycles().back().parameter_sd[p] << "\n";
      }
      std::cout << "spread-skill ratio at the withheld buoys " << e.spreadSkillRatio(false)
                << "; ensemble_twin.json in " << args->output << "\n";
    });
  });
}

}  // namespace seaice::cli
