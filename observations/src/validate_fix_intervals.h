#pragma once
// `seaice validate`'s scores at the observations' own intervals (`--max-fix-interval-days D`;
// positions.h, "Fix intervals"): internal to the observations library (validate.cc).
//
// RGPS-style points observed every 1-6 days at any hour, and a buoy's gaps longer than the
// fixed-time rule bridges, give no daily velocity. Each of their fix intervals (t_a, p_a) ->
// (t_b, p_b), at least a day and at most D long, is scored instead by its mean velocity
// (p_b - p_a) / (t_b - t_a), against the model's mean over the same interval along the straight
// path between the fixes,
//   u_model = sum_d w_d u_d(p(s_d)),
// over every UTC day d that the interval overlaps: the day's field (model_run.h), weighted by the
// overlap's share w_d of the interval, at the position of the overlap's midpoint (daysOfInterval).
// Every row is scored on the same intervals (those every run covers on every day): the runs, free
// drift, zero motion, the NSIDC-0116 climatology and both interpolation baselines
// (validate_interpolation.h), each per day at the same points and weighted the same way; the
// baselines' analysis holds the fix intervals' days (fixIntervalBuoyDays) beside the daily
// velocities. Deformation: Delaunay triangles (triangle_deformation.h) of the intervals that share
// their start and their end within `same_time_tolerance` (the points of one RGPS image pair), the
// interval mean velocities linear over each: the mean divergence and shear over the interval,
// observed and the model's.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seaice/model/inputs/motion_climatology.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/positions.h"
#include "seaice/observations/statistics.h"
#include "seaice/observations/trajectory.h"
#include "seaice/observations/triangle_deformation.h"
#include "validate_interpolation.h"

namespace seaice {

struct FixIntervalScoring {
  FixIntervalSettings settings;                       // max_interval > 0
  double from = -1e300, to = 1e300;                   // s since epoch: intervals inside [from, to)
  std::vector<const ModelVelocityOperator*> runs;     // the first is `model`
  std::vector<std::string> run_names;                 // their directories
  const ModelVelocityOperator* free_drift = nullptr;  // null: no free-drift row
  std::string free_drift_name;
  const MotionClimatology* climatology = nullptr;   // null: no climatology row
  const BaselineAnalysis* interpolation = nullptr;  // null: no interpolation rows
  const MapProjection* projection = nullptr;
  SkillSettings skill;
  TriangleSettings triangles;
  double same_time_tolerance = 3.0 * 3600.0;  // s, fixes of one image pair
};

struct FixIntervalScores {
  std::size_t intervals = 0;  // scored
  nlohmann::json json;        // metrics.json "fix_intervals"
  std::string markdown;       // report.md's section
  std::string csv;            // fix_intervals.csv: one row per scored interval
};

// Scores the fix intervals of the (quality-controlled, selected) trajectories.
FixIntervalScores scoreFixIntervals(const std::vector<Trajectory>& trajectories,
                                    const FixIntervalScoring& scoring);

// The fix intervals' days as analysis buoy-days of the interpolation baselines: on every day whose
// noon lies in an interval inside [from, to) (noonsOfInterval; a day with a daily velocity never
// does), the interval's mean velocity at its noon position, with the first run's velocity there
// where the run covers it. Empty when settings.max_interval is 0.
std::vector<BuoyDayVelocity> fixIntervalBuoyDays(const std::vector<Trajectory>& trajectories,
                                                 const FixIntervalSettings& settings,
                                                 const MapProjection& projection,
                                                 const ModelVelocityOperator& first_run,
                                                 double from, double to);

}  // namespace seaice
