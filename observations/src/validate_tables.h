#pragma once
// `seaice validate`'s skill block of metrics.json and row of report.md's tables, shared by the
// daily and the fix-interval scores: internal to the observations library.
#include <nlohmann/json.hpp>
#include <string>

#include "seaice/observations/statistics.h"

namespace seaice {

// metrics.json's block of one run or baseline (NaN as null).
nlohmann::json skillMetricsJson(const SkillMetrics& s);
// A number with `precision` decimals, "n/a" when not finite.
std::string tableCell(double value, int precision);
// report.md's table of runs and baselines: its header and one row.
extern const char* const kSkillTableHeader;
std::string skillTableRow(const std::string& name, const SkillMetrics& s);

}  // namespace seaice
