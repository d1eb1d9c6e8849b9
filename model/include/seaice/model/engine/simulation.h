#pragma once
// A Simulation runs a Model over a time window: the clock and stop condition, the output writers
// (cells.nc, restart files, summary.json, scene.toml), progress reports (Oceananigans' split of
// Model and Simulation).
#include <functional>
#include <memory>
#include <string>

#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct SimulationOptions {
  std::string output_dir;
  double days = -1.0;        // length of this run (day); < 0: the scene's duration
  std::string restart_file;  // continue from this restart file ("" = fresh start)
  int threads = 0;           // OpenMP threads (0 = OpenMP's default)
  bool quiet = false;        // no progress lines

  // For programs that run a modified model with the same outputs (the assimilation's nudged run,
  // `seaice assimilate`); all empty for `seaice run`.
  std::shared_ptr<const ModelInputs> inputs;  // shared inputs (nullptr: loaded for this run alone)
  std::function<void(Model&)> setup;          // once the model is built, before the first step
  SubstepObserver observer;                   // every accepted substep (Model::advanceTo)
  std::function<void(const Model&)> after_step;  // after every full step, before its output
};

struct SimulationResult {
  double model_days = 0.0;
  double wall_seconds = 0.0;
  std::string summary_path;
};

// Runs the scene; throws std::runtime_error (or SceneError) on failure, leaving no summary.json.
SimulationResult runSimulation(const Scene& scene, const SimulationOptions& options);

}  // namespace seaice
