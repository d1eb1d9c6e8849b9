#pragma once
// `seaice validate`: model drift against buoy drift, with baselines, as metrics.json, qc.json,
// report.md and figures (docs/validation-methods.md).
//
// Pipeline: read the buoys (trajectory.h) -> drop excluded ids -> quality control (qc.h) -> 00/12
// UTC positions and daily velocities (positions.h) -> keep days within [from, to] -> the model's
// daily velocity over the same 00-24 UTC interval at each buoy-day by SPH interpolation
// (model_run.h; displacement or instantaneous velocity), for every run and the
// free-drift run -> keep the buoy-days every run covers (so every run and baseline is scored on
// exactly the same observations) -> statistics (statistics.h) for each run and for the baselines:
// free drift (a run with rheology off), the linear geostrophic-wind model (fitted per 160 km x
// month bin, wind from the first run's cells), zero motion, and the NSIDC-0116 monthly motion
// climatology at the buoy (climatology_baseline.h); and the divergence and shear of triangles of
// buoys against the model's over the same triangles and days (triangle_deformation.h). With
// max_fix_interval > 0, the same rows again at the observations' own intervals where they have no
// daily velocity (RGPS-style fixes every 1-6 days; positions.h, "Fix intervals").
#include <string>
#include <vector>

#include "seaice/model/inputs/motion_climatology.h"
#include "seaice/observations/buoy_selection.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/positions.h"
#include "seaice/observations/qc.h"
#include "seaice/observations/statistics.h"
#include "seaice/observations/trajectory.h"
#include "seaice/observations/triangle_deformation.h"

namespace seaice {

struct ValidateOptions {
  std::vector<std::string> runs;  // run directories (RUNDIR/cells.nc); the first is `model`
  std::string buoys;              // directory of IABP CSV, a CSV, or a trajectory .nc
  std::string output;             // output directory (created)
  // The buoys scored: those `selection` uses (buoy_selection.h: --exclude-buoys, --split K/N).
  BuoySelection selection;
  std::string from;            // first day, "YYYY-MM-DD"; empty = open
  std::string to;              // last day (inclusive), "YYYY-MM-DD"; empty = open
  std::string free_drift_run;  // empty = no free-drift baseline (null in metrics)
  // NSIDC-0116 monthly climatology directory; empty or absent = no climatology baseline (null).
  std::string climatology_directory = MotionClimatology::defaultDirectory();
  std::string projection = "EPSG:3413";  // the runs' plane
  ModelOperatorSettings model_operator;  // SPH interpolation, 100 km
  // The model velocity compared with the buoys (model_run.h): the displacement over the buoys'
  // day (cells.nc u_mean, v_mean; default) or the written instantaneous velocity (u, v), both over
  // 00 to 24 UTC.
  ModelVelocityKind model_velocity = ModelVelocityKind::kDisplacement;
  QcSettings qc;
  FixedTimeSettings fixed_times;
  SkillSettings skill;
  TriangleSettings triangles;  // deformation of buoy triangles (triangle_deformation.h)
  // D (s): also score each pair of consecutive records further apart than fixed_times.max_gap, at
  // least a day and at most D apart, by its mean velocity over its own interval (RGPS-style
  // points; metrics.json "fix_intervals", validate_fix_intervals.h); 0: daily velocities only.
  double max_fix_interval = 0.0;
  FixIntervalSettings fixIntervalSettings() const {
    return {fixed_times.max_gap, 86400.0, max_fix_interval};
  }
  CsvColumnMapping csv_mapping;  // for generic CSV buoy files
  bool figures = true;
  std::string python = "/usr/bin/python3";
  std::string figure_script;  // empty = experiments/scripts/validation_figures.py
  int time_series_buoys = 3;  // long-lived buoys shown in the time-series figure

  bool IsValid(std::string* error) const;
};

// Runs the validation and writes DIR/metrics.json, DIR/qc.json, DIR/report.md, DIR/pairs.csv and
// DIR/figures/*.png (each under a temporary name, then renamed). Returns 0 on success, 2 for
// invalid options, 1 for a failure (the message is logged with spdlog).
int runValidation(const ValidateOptions& options);
// The same, for callers that report the error themselves (a sweep's member row): throws
// std::invalid_argument (the IsValid message) for invalid options, std::runtime_error for a
// failure.
void runValidationOrThrow(const ValidateOptions& options);

}  // namespace seaice
