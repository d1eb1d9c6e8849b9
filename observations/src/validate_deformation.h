#pragma once
// `seaice validate`'s deformation of observed triangles (triangle_deformation.h) in metrics.json
// and report.md: internal to the observations library (validate.cc).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seaice/observations/statistics.h"
#include "seaice/observations/triangle_deformation.h"

namespace seaice {

// metrics.json "deformation": the settings, and per run (its scored pairs, in `runs` order) the
// triangles' count and the divergence and shear skill; the first run's triangles also per day
// count only (the figures and anyone redoing the statistics read deformation.csv).
// With `cells`, each run also gets "cells" (cellDeformations: count, mean area, skill) and the
// settings "cell_tolerance".
nlohmann::ordered_json deformationJson(const std::vector<std::vector<VelocityPair>>& run_pairs,
                                       const std::vector<std::string>& runs,
                                       const TriangleSettings& settings,
                                       const CellSettings* cells = nullptr);
// report.md's section from that block.
std::string deformationSection(const nlohmann::ordered_json& deformation);
// Its table of runs (divergence and shear: observed and model mean, RMS difference, correlation).
// `what` "triangles" (the default) or "cells" (deformationJson with cells).
std::string deformationTable(const nlohmann::ordered_json& deformation,
                             const std::string& what = "triangles");
// deformation.csv of the first run: day, the three ids, area, observed and model divergence and
// shear.
std::string deformationCsv(const std::vector<VelocityPair>& pairs,
                           const TriangleSettings& settings);

}  // namespace seaice
