#pragma once
// assimilation.json's "analysis" block for `seaice assimilate --method analysis`
// (cycled_analysis.h): the settings, the grid, every cycle's innovation statistics, fitted
// covariances and analysed corrections, and the one-cycle forecast's scores over the run.
#include <nlohmann/json.hpp>

#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/ensemble_analysis.h"

namespace seaice {

nlohmann::ordered_json cycledAnalysisJson(const CycledAnalysis& analysis);
// assimilation.json's "ensemble" block for --method letkf (ensemble_analysis.h): the settings,
// the spread-skill ratios, rank histograms, and per cycle the scores and the parameters.
nlohmann::ordered_json ensembleJson(const EnsembleAnalysis& ensemble);

}  // namespace seaice
