#pragma once
// `seaice validate`'s interpolation baselines (interpolation_baseline.h) on the scored buoy-days:
// internal to the observations library (validate.cc).
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seaice/observations/interpolation_baseline.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/positions.h"
#include "seaice/observations/statistics.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

// The analysis buoy-days of both baselines and their fits (interpolation_baseline.h).
struct BaselineAnalysis {
  // "other buoys": the buoys the selection leaves out (a split's other parts, the excluded ones);
  // "leave-one-buoy-out": without a selection, every scored buoy from all the others.
  std::string kind;
  std::vector<BuoyDayVelocity> days;
  std::size_t buoys = 0;
  InterpolationFit velocity_fit, innovation_fit;
};

// `scored`: the first run's pairs at the scored buoy-days. `others`: the buoys outside the
// selection, already quality-controlled (empty: leave-one-buoy-out among the scored). Their daily
// velocities within [from, to) (s since epoch) where the first run covers them, with the first
// run's velocity there, are the analysis buoy-days, and so are `interval_days` (their fix
// intervals' days, validate_fix_intervals.h: of `others`, or of the scored buoys without a
// selection). Throws std::invalid_argument when no day has two analysis buoys (nothing to fit on).
BaselineAnalysis baselineAnalysis(const std::vector<VelocityPair>& scored,
                                  const std::vector<Trajectory>& others,
                                  const ModelVelocityOperator& first_run,
                                  const MapProjection& projection,
                                  const FixedTimeSettings& fixed_times, double from, double to,
                                  const std::vector<BuoyDayVelocity>& interval_days);

struct InterpolationBaselines {
  std::string analysis;  // BaselineAnalysis::kind
  std::size_t analysis_buoys = 0, analysis_buoy_days = 0;
  InterpolationFit velocity_fit, innovation_fit;
  std::vector<VelocityPair> velocity_pairs;    // the targets, the interpolation as model
  std::vector<VelocityPair> innovation_pairs;  // the targets, model + interpolated innovation
  std::size_t velocity_without_analysis = 0, innovation_without_analysis = 0;
};

// Both baselines at `targets` (buoy-days with the first run's velocity as model) from the
// analysis (each target from the analysis buoy-days of its day and another buoy).
InterpolationBaselines interpolationBaselines(const std::vector<VelocityPair>& targets,
                                              const BaselineAnalysis& analysis);

// The pairs with model_u, model_v replaced by `model` (one per pair, m/s).
std::vector<VelocityPair> withModelVelocities(std::vector<VelocityPair> pairs,
                                              const std::vector<std::array<double, 2>>& model);

// metrics.json's fields of a baseline beyond its statistics: how it was made and fitted.
nlohmann::json interpolationFitJson(const InterpolationBaselines& baselines, bool innovations);
// report.md's row name of the velocity interpolation, and its note on the two rows.
std::string interpolationRowLabel(const InterpolationBaselines& baselines);
std::string interpolationNote(const InterpolationBaselines& baselines);

}  // namespace seaice
