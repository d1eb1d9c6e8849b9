#pragma once
// `seaice validate` (validate.h) of an assimilation's or an estimation's runs on one set of buoys,
// the used or the withheld: the one set of options `seaice estimate` and `seaice assimilate`
// validate with, and the buoy ids that select a set.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seaice/model/scene/scene.h"

namespace seaice {

struct BuoySetValidation {
  std::vector<std::string> runs;     // run directories (RUNDIR/cells.nc); the first is `model`
  std::string buoys;                 // the buoy source the runs assimilated from
  std::vector<std::string> exclude;  // every buoy id of the source outside the set
  std::string output;                // the validation's directory
  double from = 0.0;                 // s since the scene start: the first day scored
  double to = 0.0;                   // s since the scene start: the end of the last whole day
  double max_fix_interval = 0.0;     // s, validate's D (`--max-fix-interval-days`); 0: daily only
};

// Runs the validation (no figures) and returns its metrics.json. Throws std::runtime_error naming
// the directory when the validation fails.
nlohmann::json validateBuoySet(const Scene& scene, const BuoySetValidation& validation);

// Every buoy id of the source `buoys` that is not in `ids`, sorted.
std::vector<std::string> idsOutside(const std::string& buoys, const std::vector<std::string>& ids);

}  // namespace seaice
