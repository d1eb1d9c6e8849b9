#pragma once
// assimilation.json's "analysis" block for `seaice assimilate --method analysis`
// (cycled_analysis.h): the settings, the grid, every cycle's innovation statistics, fitted
// covariances and analysed corrections, and the one-cycle forecast's scores over the run.
#include <nlohmann/json.hpp>

#include "seaice/assimilation/cycled_analysis.h"

namespace seaice {

nlohmann::ordered_json cycledAnalysisJson(const CycledAnalysis& analysis);

}  // namespace seaice
