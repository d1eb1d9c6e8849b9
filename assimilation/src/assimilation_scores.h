#pragma once
// The scores of `seaice assimilate` (assimilate.cc): the buoy-days scored in the assimilating and
// the free run, the statistical baselines at the withheld ones, and the statistics' JSON.
// Internal to the assimilation library.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/observations_output.h"
#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/observation_operator.h"
#include "seaice/model/scene/scene.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/statistics.h"

namespace seaice {

// One buoy-day scored in both runs.
struct ScoredDay {
  std::size_t trajectory = 0;
  long model_day = 0;  // days since the scene start
  VelocityPair free, nudged;
};

// RMS over the used (or withheld) trajectories of the distance between the last observed position
// in the run and the passive point's model position then (m; 0 when none).
double finalPositionRms(const ObservationSet& observations,
                        const std::vector<ModelCounterpart>& model, bool used);
// Every trajectory's observed daily velocity on every day of the run with both runs' model daily
// velocity there, where both cover the buoy (positions.h's rule on the model plane).
std::vector<ScoredDay> scoreDays(const Scene& scene, const ObservationSet& observations,
                                 long first_day, double days, const std::string& nudged_dir,
                                 const std::string& free_dir,
                                 const ObservationOperatorSettings& operator_settings);
// The used buoys' fix intervals of an analysis that takes them (cycled_analysis.h (1'),
// `settings.isFixInterval`) as the baselines' daily velocities: on each day of the run that a used
// trajectory has no daily velocity for (not in `scored`) and whose noon lies inside one of its fix
// intervals, the interval's mean velocity at the noon position (linear along the interval), with
// the free run's daily velocity there (where it covers the buoy). The simplest statistical use of
// RGPS-style observations: each interval's drift on the days it spans. Empty when the settings
// take no fix intervals.
std::vector<ScoredDay> usedFixIntervalDays(const Scene& scene, const ObservationSet& observations,
                                           long first_day, double days, const std::string& free_dir,
                                           const ObservationOperatorSettings& operator_settings,
                                           const CycledAnalysisSettings& settings,
                                           const std::vector<ScoredDay>& scored);
// The statistical baselines at the withheld buoy-days from the used ones (and from
// `used_intervals`, usedFixIntervalDays), into `result` and as assimilation.json's "baselines"
// (null when nothing is withheld or no day has two used buoys).
nlohmann::ordered_json withheldBaselines(const std::vector<ScoredDay>& scored,
                                         const ObservationSet& observations,
                                         AssimilationResult& result,
                                         const std::vector<ScoredDay>& used_intervals = {});
// Count, mean and RMS of buoy minus model velocity.
InnovationStatistics statistics(const std::vector<const VelocityPair*>& pairs);
nlohmann::ordered_json toJson(const InnovationStatistics& s);
// The skill metrics (statistics.h) of the pairs, as assimilation.json's "skill" entries.
nlohmann::ordered_json skillJson(const std::vector<const VelocityPair*>& pairs);

}  // namespace seaice
