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
// cores). With --region-folds R (default 2; 0: none) R more analyses, each withholding the
// buoy-days in one group of --region-block-km blocks (region_blocks.h: the leave-region-out
// score), in DIR/regions/r, pooled as the folds are (reanalysis.json `regions[]`,
// `region_pooled`, `region_monthly`). Then DIR/reanalysis.json, last: per fold
// (`folds[]`: fold, used, withheld, buoy_days, rms_withheld_m_per_s, rms_free_m_per_s,
// rms_interpolation_m_per_s, rms_free_plus_oi_m_per_s), pooled over the folds (every buoy scored
// once, by the analysis that did not use it) in all and per month against the free run and the
// two statistical baselines; and DIR/report.md with the tables.
//
// --method letkf makes every analysis the ensemble filter (ensemble_analysis.h): the product in
// DIR is the ensemble-mean run, and each analysis's assimilation.json has the ensemble's
// diagnostics (spread-skill ratios at its used and withheld buoys).
//
// --mode smoother makes every analysis a smoother (window_smoother.h; the filter's run in each
// analysis's filter/ folder); the default is the filter, which scores better than the smoother as
// built (docs/assimilation.md, "Smoother"). A failure leaves no reanalysis.json.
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
  // R leave-region-out folds (region_blocks.h; 0: none), each withholding one group of blocks.
  int region_folds = 2;
  double region_block_size = 500e3;  // m
  std::string mode = "smoother";     // or "filter" (assimilation.analysis_mode)
  // "analysis" (cycled_analysis.h) or "letkf" (ensemble_analysis.h, `members` members; 0: the
  // scene's ensemble.members): the analyses then run one at a time, their members side by side on
  // the threads.
  std::string method = "analysis";
  int members = 0;
  BuoySelection selection;  // --exclude-buoys only (a split is what the folds are)
  int threads = 0;          // 0: the machine's cores
  bool quiet = true;
  // --max-fix-interval-days D (s here): each fold by id also scores its withheld buoys at their own
  // fix intervals of 1 to D days (`seaice assimilate --max-fix-interval-days`), pooled over the
  // folds in reanalysis.json's "fix_intervals"; 0 (the default): daily velocities only.
  double max_fix_interval = 0.0;
  // DIR/reanalysis_monthly.png and reanalysis_maps.png in report.md, through /usr/bin/python3
  // with matplotlib and netCDF4 (experiments/scripts/reanalysis_figures.py).
  bool figure = true;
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
  FoldScore pooled;                // over every fold's withheld buoy-days (fold 0)
  std::vector<FoldScore> regions;  // the region folds, 1..R
  FoldScore region_pooled;         // over every region fold's withheld buoy-days
  double wall_seconds = 0.0;
};

// Throws std::invalid_argument for invalid options, SceneError for scene problems,
// std::runtime_error for failures.
ReanalysisResult runReanalysis(const Scene& scene, const ReanalysisOptions& options);

}  // namespace seaice
