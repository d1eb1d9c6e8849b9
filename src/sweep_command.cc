// `seaice sweep SCENE.toml --vary KEY=V1,V2,... [--vary ...] [--members FILE] --output DIR
// [--days D] [--validate-buoys PATH] [--exclude-buoys FILE|LIST] [--threads N]
// [--model-threads M] [--set k=v]...` (assimilation/include/seaice/assimilation/sweep.h)
#ifdef SEAICE_HAVE_ASSIMILATION
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <thread>

#include "commands.h"
#include "seaice/assimilation/member_runner.h"
#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/assimilation/sweep.h"
#include "seaice/model/scene/scene.h"

namespace seaice::cli {

void addSweepCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, members, exclude, split;
    std::vector<std::string> vary, sets;
    SweepOptions options;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "sweep", "run a scene as independent members with keys varied (threads or mpirun ranks)");
  cmd->add_option("scene", args->scene, "base scene file (TOML)")->required();
  cmd->add_option("--vary", args->vary,
                  "KEY=V1,V2,...: a scene key and its values (repeatable; every combination)");
  cmd->add_option("--members", args->members,
                  "CSV of members: a header of keys, one member per row (empty = scene's value)");
  cmd->add_option("--output,-o", args->options.output, "output directory")->required();
  cmd->add_option("--days", args->options.days, "length of each member's run in days")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--validate-buoys", args->options.validate_buoys,
                  "validate every member against these buoys (as seaice validate --buoys)");
  cmd->add_option("--exclude-buoys", args->exclude,
                  "buoys left out of the validation: a file of ids or a comma-separated list");
  cmd->add_option("--split", args->split,
                  "validate on part K of a deterministic N-way split of the buoy ids only (K/N)");
  // Members at once: the machine's cores unless told (results do not depend on it).
  args->options.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cmd->add_option("--threads", args->options.threads,
                  "members at once on each rank (default: the machine's cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--model-threads", args->options.model_threads,
                  "OpenMP threads inside each member (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", args->sets, "override a key of the base scene: section.key=value");
  cmd->callback([args, &exit_code] {
    // Input first (every error here is the user's: exit 2), then the members.
    Scene base;
    std::vector<std::string> columns;
    std::vector<SweepMember> members;
    try {
      if (args->vary.empty() && args->members.empty()) {
        throw std::invalid_argument("sweep: give --vary KEY=V1,V2,... or --members FILE");
      }
      std::vector<SweepAxis> axes;
      for (const auto& text : args->vary) axes.push_back(parseSweepAxis(text));
      if (!args->exclude.empty()) args->options.selection.exclude = parseBuoyList(args->exclude);
      if (!args->split.empty()) parseSplit(args->split, args->options.selection);
      base = loadScene(args->scene, args->sets);
      members = sweepMembers(axes, args->members, &columns);
    } catch (const SceneError& e) {
      spdlog::error("scene refused: {}", e.what());
      exit_code = 2;
      return;
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      exit_code = 2;
      return;
    }
    exit_code = runCommand("sweep", [&] {
      const std::vector<SweepRow> rows = runSweep(base, members, columns, args->options);
      std::size_t failed = 0;
      for (const auto& row : rows) failed += row.ok ? 0 : 1;
      if (MpiSession::rank() == 0) {
        if (failed > 0) spdlog::warn("sweep: {} of {} members failed", failed, rows.size());
        std::cout << "sweep of " << rows.size() << " members: " << args->options.output
                  << "/sweep.csv\n";
      }
    });
  });
}

}  // namespace seaice::cli

#endif  // SEAICE_HAVE_ASSIMILATION
