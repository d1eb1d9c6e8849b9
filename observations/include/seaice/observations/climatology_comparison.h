#pragma once
// Monthly mean model drift against the NSIDC-0116 monthly motion climatology (the study
// experiments/climatology; seaice/model/inputs/motion_climatology.h for the data set).
//
// Comparison points: the centres of every `stride`-th cell of the climatology's 25 km EASE-Grid
// North (stride 4: a 100 km grid), where the climatology has a value for the month. At each point
// and calendar month of the run:
// - model: the mean over the month's days of the model's daily velocity at the point (the
//   validation's daily fields and SPH operator, model_run.h, 100 km Gaussian), over the days on
//   which the point is covered by ice cells; the point enters only when it is covered on at least
//   `min_day_fraction` of the month's days in the run;
// - climatology: its velocity at the point (bilinear over cells with data), rotated from east/north
//   into the model plane.
// Per month: the number of points, the mean speeds, the vector RMS difference
// sqrt(mean |u_model - u_clim|^2), the speed ratio (mean model speed / mean climatology speed) and
// the vector correlation over the points (statistics.h: the complex correlation's magnitude), i.e.
// how well the model reproduces the month's spatial drift pattern.
//
// The run may be of any year: a climatological run (FNOC monthly winds) compares its months with
// the climatology's calendar months.
#include <string>
#include <vector>

#include "seaice/model/inputs/motion_climatology.h"
#include "seaice/observations/model_run.h"

namespace seaice {

struct ClimatologyComparisonOptions {
  std::string run;     // run directory (RUNDIR/cells.nc)
  std::string output;  // directory for climatology.json and climatology_points.csv (created)
  std::string climatology_directory = MotionClimatology::defaultDirectory();
  std::string projection = "EPSG:3413";  // the run's plane
  int stride = 4;                        // EASE-Grid cells between comparison points
  double min_day_fraction = 0.8;         // of the month's days in the run, covered
  ModelVelocityKind model_velocity = ModelVelocityKind::kDisplacement;
  ModelOperatorSettings model_operator;
  bool IsValid(std::string* error) const;
};

struct MonthlyDriftComparison {
  int year = 0, month = 0;
  int days = 0;  // days of the month in the run
  long points = 0;
  double model_speed = 0.0;         // m/s, mean over points of |mean model velocity|
  double climatology_speed = 0.0;   // m/s
  double rms_difference = 0.0;      // m/s
  double speed_ratio = 0.0;         // 1
  double vector_correlation = 0.0;  // 1
};

struct ComparisonPoint {
  int year = 0, month = 0;
  double longitude = 0.0, latitude = 0.0;           // degrees
  double x = 0.0, y = 0.0;                          // m, model plane
  double model_u = 0.0, model_v = 0.0;              // m/s, plane components
  double climatology_u = 0.0, climatology_v = 0.0;  // m/s
};

struct ClimatologyComparison {
  std::vector<MonthlyDriftComparison> months;
  std::vector<ComparisonPoint> points;
  MonthlyDriftComparison all;  // every point of every month together (year, month 0)
};

// Throws std::runtime_error naming the file on unreadable input.
ClimatologyComparison compareWithClimatology(const ModelRun& run,
                                             const ClimatologyComparisonOptions& options);

// Reads the run, compares, writes DIR/climatology.json and DIR/climatology_points.csv (temporary
// names, then renamed). Returns 0, 2 for invalid options, 1 for a failure (logged).
int runClimatologyComparison(const ClimatologyComparisonOptions& options);

}  // namespace seaice
