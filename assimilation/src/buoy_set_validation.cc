// `seaice validate` of runs on one set of buoys (buoy_set_validation.h).
#include "seaice/assimilation/buoy_set_validation.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "seaice/model/io/time_utils.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"
#include "seaice/observations/validate.h"

namespace seaice {

namespace fs = std::filesystem;

nlohmann::json validateBuoySet(const Scene& scene, const BuoySetValidation& validation) {
  ValidateOptions v;
  v.runs = validation.runs;
  v.buoys = validation.buoys;
  v.output = validation.output;
  v.selection.exclude = validation.exclude;
  v.from = formatIsoDate(unixTime(scene.info.start_date, validation.from));
  // validate's `to` is the last whole buoy-day (00 to 24 UTC) that ends by `to`.
  v.to = formatIsoDate(unixTime(scene.info.start_date, validation.to - 86400.0));
  v.projection = scene.domain.projection;
  v.max_fix_interval = validation.max_fix_interval;
  v.figures = false;
  const int code = runValidation(v);
  if (code != 0) {
    throw std::runtime_error(v.output + ": seaice validate failed (exit " + std::to_string(code) +
                             ")");
  }
  std::ifstream file(fs::path(v.output) / "metrics.json");
  return nlohmann::json::parse(file);
}

std::vector<std::string> idsOutside(const std::string& buoys, const std::vector<std::string>& ids) {
  std::vector<ReadIssue> issues;
  std::set<std::string> all;
  for (const auto& t : readTrajectorySource(buoys, CsvColumnMapping{}, &issues)) all.insert(t.id);
  const std::set<std::string> inside(ids.begin(), ids.end());
  std::vector<std::string> outside;
  for (const auto& id : all) {
    if (!inside.count(id)) outside.push_back(id);
  }
  return outside;
}

}  // namespace seaice
