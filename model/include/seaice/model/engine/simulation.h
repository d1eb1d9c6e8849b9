#pragma once
// A Simulation runs a Model over a time window: the clock and stop condition, the output writers
// (cells.nc, restart files, summary.json, scene.toml), progress reports and the callbacks that let
// other programs follow the run (Oceananigans' split of Model and Simulation).
#include <functional>
#include <memory>
#include <string>

#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// Above this mean relative residual (summary.json mevp_residual_mean) an mEVP run ends with a
// warning that its velocities are not the viscous-plastic solution. The centred form plateaus at
// 0.14 in the Arctic and 0.28-0.34 on the stability box; strong ice at rest reaches 0.99.
inline constexpr double kMevpUnconvergedResidual = 0.5;  // 1

struct SimulationOptions {
  std::string output_dir;
  double days = -1.0;        // length of this run (day); < 0: the scene's duration
  std::string restart_file;  // continue from this restart file ("" = fresh start)
  int threads = 0;           // OpenMP threads (0 = OpenMP's default)
  bool quiet = false;        // no progress lines
  // "" = none; else a one-line text file rewritten (whole, through its temporary) after a full
  // step at most every 10 s of wall time and at the end: the model date, the days done of the
  // run's, substeps, cells and the wall time left at the rate so far. How a quiet run (a sweep's
  // member, `seaice sweep` sets DIR/members/NAME/progress.txt) is followed while it runs.
  std::string progress_file;
  // Shared immutable inputs (nullptr: loaded for this run alone); the assimilation's runs share
  // them.
  std::shared_ptr<const ModelInputs> inputs;
};

// The length of a run (day): `days`, or the scene's duration where `days` < 0. The model advances
// in whole full steps (Model::step), so a length that is no whole number of
// numerics.full_step_days is refused with SceneError naming --days or scene.duration_days (a
// Simulation checks before it makes its output directory; a sweep, for every member before any
// runs).
double runLengthDays(const Scene& scene, double days);

// The model time (s since the scene start) a restart file continues from, for callers that line
// runs up before they start them (an assimilation and its free run). Throws std::runtime_error
// naming the file and the missing or malformed variable.
double restartTime(const std::string& restart_file);

struct SimulationResult {
  double model_days = 0.0;
  double wall_seconds = 0.0;
  std::string summary_path;
};

// One run of a scene into an output directory with the `seaice run` contract: scene.toml,
// cells.nc every output.interval, restart files every output.restart_interval and at the end,
// summary.json last (its presence says the run is complete). Programs that run a modified model
// with the same outputs (`seaice assimilate`'s nudged run, the estimation's passive points) set the
// model up through model() before run() and follow it through the callbacks.
class Simulation {
 public:
  using ModelCallback = std::function<void(const Model&)>;
  using RestartCallback = std::function<void(const Model&, const std::string& path)>;

  // Creates the output directory, removes a stale summary.json, and builds the model: fresh, or
  // from options.restart_file. Throws std::runtime_error (or SceneError) naming what failed, and
  // SceneError for a run length that is no whole number of full steps (numerics.full_step_days).
  Simulation(const Scene& scene, SimulationOptions options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // The model, for setup before run() (a velocity relaxation, the start of passive points).
  Model& model();
  // Called at every accepted substep (Model::advanceTo's observer).
  void onSubstep(SubstepObserver observer);
  // Called after every full step, before its output.
  void onStep(ModelCallback callback);
  // Called after each cells.nc record is appended (the initial record included).
  void onOutput(ModelCallback callback);
  // Called after each restart file is written (the final one included), with its path.
  void onRestart(RestartCallback callback);
  // Runs to the end of the window once; throws on failure, leaving no summary.json.
  SimulationResult run();

 private:
  struct Run;
  std::unique_ptr<Run> run_;
};

// Simulation(scene, options).run().
SimulationResult runSimulation(const Scene& scene, const SimulationOptions& options);

}  // namespace seaice
