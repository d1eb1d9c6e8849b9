#pragma once
// `seaice assimilate SCENE.toml --buoys PATH --output DIR [--days D]
//  [--method nudging|analysis|letkf [--members N]] [--exclude-buoys FILE|LIST] [--split K/N]
//  [--set k=v]... [--threads N] [--restart FILE [--free-restart FILE]]`
// (docs/assimilation.md, nudging and the cycled analysis; docs/ensemble.md, the ensemble filter,
// whose mean run is the assimilating run here).
//
// Runs the scene twice on one set of shared inputs, at the same time in two threads: nudged toward
// the used buoys (nudging.h, settings under [assimilation]) into DIR, and free (no relaxation)
// into DIR/free. Both directories follow the `seaice run` contract (cells.nc, summary.json,
// scene.toml, restarts; `seaice validate` works on them). Every observed trajectory, used or
// withheld, is carried in both runs as a passive point (passive_points.h) from its first
// observation in the run. Then it writes
//  - DIR/observations.nc (and DIR/free/observations.nc): the observed trajectories, their used
//    flag and the model's positions of their passive points at the observation times
//    (observations_output.h);
//  - DIR/gridded_daily.nc (and DIR/free/gridded_daily.nc): daily u, v, divergence, shear,
//    vorticity and cell counts on the scene's plane (gridded_daily.h);
//  - DIR/assimilation.json, last: the observations used and withheld, the settings, and per UTC
//    day and over the run the statistics of observed minus model daily velocity (count, mean,
//    RMS) at the used and at the withheld buoys, for the free run (before) and the nudged run
//    (after), scored like `seaice validate` (model_run.h's daily fields and operator,
//    statistics.h's computeSkill) on the buoy-days both runs cover.
// A failure leaves no DIR/assimilation.json (it is removed first and written via a temporary
// name), so an incomplete directory never looks complete.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/nudging.h"
#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct AssimilateOptions {
  std::string buoys;   // buoy source (IABP CSV directory, CSV, trajectory .nc); for the CLI
  std::string output;  // DIR
  double days = -1.0;  // day; < 0: the scene's duration
  std::string method = "nudging";  // "nudging", "analysis" or "letkf"
  int members = 0;         // --members (letkf): ensemble members; 0: the scene's ensemble.members
  int member_threads = 0;  // letkf: members run at once (0: the machine's cores)
  // letkf: the members across MPI ranks when the program runs under mpirun (every rank then runs
  // this command; rank 0 writes DIR). Must be called from the thread that initialised MPI.
  bool member_mpi = true;
  BuoySelection selection;
  int threads = 0;    // OpenMP threads of each model (0: half the cores each, at least 1)
  bool quiet = true;  // no progress lines
  // --restart FILE: the nudged run continues from this restart file (of `seaice assimilate` or
  // `seaice run`; the scene must be the one it ran) for `days` more days. The free run continues
  // from `free_restart_file`, or when that is empty from FILE's namesake in the `free/` folder
  // beside FILE when there is one (a `seaice assimilate` directory), else from FILE itself.
  // The relaxation is stateless (a function of the time, the cells and the observations), so the
  // continuation is bit for bit; the passive points are not in a restart file, so they start
  // again at the buoys' first observations after the restart time (observations.nc), and the
  // position relaxation (TRAM), which depends on them, is refused with a restart.
  std::string restart_file;
  std::string free_restart_file;
  // A complete free run of the same scene and inputs (a `seaice run` directory) to score against
  // instead of running one (`seaice reanalysis` shares one between its folds). DIR/free is then
  // not written, and the free run's final passive-point positions are not known (NaN). Not with
  // --restart.
  std::string free_run;
  // --max-fix-interval-days D (s here): also score the withheld buoys at their own fix intervals
  // (RGPS-style points, outages; `seaice validate --max-fix-interval-days`), the product against
  // the free run and the baselines from the used buoys, into DIR/validation-withheld and
  // assimilation.json's "fix_intervals_withheld"; 0 (the default): daily velocities only. Needs
  // `buoys`.
  double max_fix_interval = 0.0;
  bool IsValid(std::string* error) const;
};

// What one day or the whole run gives at one group of buoys (observed minus model daily
// velocity).
struct InnovationStatistics {
  long count = 0;
  double mean_u = 0.0, mean_v = 0.0;  // m/s
  double rms = 0.0;                   // m/s, sqrt(<|b - m|^2>)
};

struct AssimilationResult {
  InnovationStatistics free_used, free_withheld, nudged_used, nudged_withheld;  // over the run
  double reduction_withheld = 0.0;  // 1 - rms nudged / rms free at the withheld buoys
  // RMS distance (m) between each buoy's observed position and its passive point's model position
  // at the buoy's last observation in the run.
  double position_rms_free_used = 0.0, position_rms_free_withheld = 0.0;
  double position_rms_nudged_used = 0.0, position_rms_nudged_withheld = 0.0;
  // The statistical baselines at the withheld buoy-days (interpolation_baseline.h), from the used
  // buoys alone: their daily velocities interpolated, and the free run plus their interpolated
  // innovations (m/s, RMS; NaN when nothing is withheld or no day has two used buoys).
  double withheld_rms_interpolation = std::numeric_limits<double>::quiet_NaN();
  double withheld_rms_free_plus_innovations = std::numeric_limits<double>::quiet_NaN();
  double wall_seconds = 0.0;        // s, everything
  double model_wall_seconds = 0.0;  // s, the two runs (in parallel)
  std::size_t used = 0, withheld = 0;
  // --method analysis: the analysis after the run (its cycles, innovations and the corrections of
  // the last cycle); null for nudging.
  std::shared_ptr<const CycledAnalysis> analysis;
  // --method letkf: the ensemble filter after the run; null otherwise.
  std::shared_ptr<const EnsembleAnalysis> ensemble;
};

// The time (s since the scene start) the run starts at: 0, or the restart file's time (throws
// std::invalid_argument naming --restart when it cannot be read).
double assimilationStartTime(const AssimilateOptions& options);

// The buoys of `options.buoys` over the run (plus half the velocity window on either side), on the
// scene's map projection; throws std::runtime_error when the scene is not map-projected or the
// source cannot be read.
ObservationSet loadAssimilationObservations(const Scene& scene, const ModelInputs& inputs,
                                            const AssimilateOptions& options);

// The whole command. `inputs` may be null (loaded here). Throws std::invalid_argument for invalid
// options or settings, SceneError for scene problems, std::runtime_error for failures.
AssimilationResult runAssimilation(const Scene& scene, const AssimilateOptions& options,
                                   std::shared_ptr<const ModelInputs> inputs = nullptr);
// The same with observations given (twin experiments: synthetic buoys on an idealized plane).
AssimilationResult runAssimilation(const Scene& scene, const ObservationSet& observations,
                                   const AssimilateOptions& options,
                                   std::shared_ptr<const ModelInputs> inputs = nullptr);

}  // namespace seaice
