#pragma once
// The cross-validated season product: `seaice reanalysis SCENE --buoys PATH --output DIR
// [--days D] [--folds K] [--mode filter] [--exclude-buoys ...] [--threads N]`
// (docs/assimilation.md, "Reanalysis").
//
// Runs the cycled analysis (cycled_analysis.h, `seaice assimilate --method analysis`) with every
// buoy given (those of --exclude-buoys withheld and scored) into DIR, a run directory with the
// `seaice run` contract (cells.nc, summary.json, restarts; `seaice validate --run DIR` scores it
// at any buoys), the free run in DIR/free, observations.nc, gridded_daily.nc and
// assimilation.json; and K more analyses, each withholding one fold of the buoys (the
// deterministic K-way split by id, `--split k/K`) and scored on it, in DIR/folds/k. The free run
// is the same for all: it runs once, first, into DIR/free (N threads), and every analysis is
// scored against it (AssimilateOptions::free_run; DIR/free has no observations.nc then). The K + 1
// analyses go side by side, N at a time on one thread each (N = --threads, default the machine's
// cores). Then DIR/reanalysis.json, last: per fold
// (`folds[]`: fold, used, withheld, buoy_days, rms_withheld_m_per_s, rms_free_m_per_s,
// rms_interpolation_m_per_s, rms_free_plus_oi_m_per_s), pooled over the folds (every buoy scored
// once, by the analysis that did not use it) in all and per month against the free run and the
// two statistical baselines; and DIR/report.md with the tables.
//
// Only the filter exists (--mode smoother is refused until it is built). A failure leaves no
// reanalysis.json.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct ReanalysisOptions {
  std::string buoys;   // buoy source
  std::string output;  // DIR
  double days = -1.0;  // < 0: the scene's duration
  int folds = 5;       // K (0: no cross-validation, the product alone)
  std::string mode = "filter";
  BuoySelection selection;  // --exclude-buoys only (a split is what the folds are)
  int threads = 0;          // 0: the machine's cores
  bool quiet = true;
  bool IsValid(std::string* error) const;
};

struct FoldScore {
  int fold = 0;
  std::size_t used = 0, withheld = 0;
  long buoy_days = 0;
  double rms_withheld = 0.0, rms_free = 0.0;                            // m/s
  double rms_interpolation = std::numeric_limits<double>::quiet_NaN();  // m/s
  double rms_free_plus_oi = std::numeric_limits<double>::quiet_NaN();   // m/s
};

struct ReanalysisResult {
  std::vector<FoldScore> folds;
  FoldScore pooled;  // over every fold's withheld buoy-days (fold 0)
  double wall_seconds = 0.0;
};

// Throws std::invalid_argument for invalid options, SceneError for scene problems,
// std::runtime_error for failures.
ReanalysisResult runReanalysis(const Scene& scene, const ReanalysisOptions& options);

}  // namespace seaice
