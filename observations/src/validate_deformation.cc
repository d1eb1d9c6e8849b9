// `seaice validate`'s deformation of observed triangles (validate_deformation.h).
#include "validate_deformation.h"

#include <cmath>
#include <sstream>

#include "seaice/observations/time.h"

namespace seaice {

namespace {

nlohmann::ordered_json orNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json skillJson(const DeformationSkill& s) {
  return {{"mean_observed_per_s", orNull(s.mean_observed)},
          {"mean_model_per_s", orNull(s.mean_model)},
          {"rms_difference_per_s", orNull(s.rms_difference)},
          {"correlation", orNull(s.correlation)}};
}

std::string perDay(const nlohmann::ordered_json& v) {
  if (!v.is_number()) return "n/a";
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << v.get<double>() * 86400.0;
  return s.str();
}

std::string plain(const nlohmann::ordered_json& v) {
  if (!v.is_number()) return "n/a";
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << v.get<double>();
  return s.str();
}

}  // namespace

nlohmann::ordered_json deformationJson(const std::vector<std::vector<VelocityPair>>& run_pairs,
                                       const std::vector<std::string>& runs,
                                       const TriangleSettings& settings,
                                       const CellSettings* cells) {
  nlohmann::ordered_json j;
  j["method"] =
      "Delaunay triangles of each day's scored buoys, velocity linear over each (divergence and "
      "shear of the buoys' and of the model's daily velocities at the same buoy-days; "
      "triangle_deformation.h, docs/validation-methods.md)";
  j["settings"] = {{"min_side_m", settings.min_side},
                   {"max_side_m", settings.max_side},
                   {"min_angle_deg", settings.min_angle_deg}};
  if (cells != nullptr) {
    j["settings"]["cell_tolerance"] = cells->tolerance;
    j["settings"]["cell_min_side_m"] = cells->min_side;
    j["settings"]["cell_max_side_m"] = cells->max_side;
  }
  const auto block = [](const std::vector<TriangleDeformation>& polygons, const char* count) {
    const TriangleSkill skill = triangleSkill(polygons);
    double area = 0.0;
    for (const TriangleDeformation& t : polygons) area += t.area;
    return nlohmann::ordered_json{
        {count, static_cast<long>(polygons.size())},
        {"mean_area_km2", polygons.empty() ? nlohmann::ordered_json(nullptr)
                                           : nlohmann::ordered_json(area / polygons.size() / 1e6)},
        {"divergence", skillJson(skill.divergence)},
        {"shear", skillJson(skill.shear)}};
  };
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::size_t r = 0; r < run_pairs.size(); ++r) {
    nlohmann::ordered_json run = {{"run", r < runs.size() ? runs[r] : std::string()}};
    run.update(block(triangleDeformations(run_pairs[r], settings), "triangles"));
    if (cells != nullptr) run["cells"] = block(cellDeformations(run_pairs[r], *cells), "cells");
    list.push_back(run);
  }
  j["runs"] = list;
  return j;
}

std::string deformationSection(const nlohmann::ordered_json& deformation) {
  std::ostringstream md;
  const auto& s = deformation["settings"];
  md << "## Deformation of buoy triangles\n\n"
     << "Each day's scored buoys joined by a Delaunay triangulation, triangles with sides "
     << s["min_side_m"].get<double>() / 1e3 << "-" << s["max_side_m"].get<double>() / 1e3
     << " km and angles of at least " << s["min_angle_deg"].get<double>()
     << " deg; over each, the velocity taken linear: divergence and shear of the buoys' daily "
        "velocities and of the model's at the same buoy-days (per day, 1/day). A model that "
        "drifts right but deforms wrong shows here.\n\n"
     << deformationTable(deformation) << "\n";
  return md.str();
}

std::string deformationTable(const nlohmann::ordered_json& deformation, const std::string& what) {
  const bool cells = what == "cells";
  std::ostringstream md;
  md << "| run | " << what
     << " | divergence: observed mean | model mean | RMS difference | "
        "correlation | shear: observed mean | model mean | RMS difference | correlation |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& entry : deformation["runs"]) {
    const auto& run = cells ? entry["cells"] : entry;
    const auto& d = run["divergence"];
    const auto& h = run["shear"];
    md << "| `" << entry["run"].get<std::string>() << "` | " << run[what].get<long>() << " | "
       << perDay(d["mean_observed_per_s"]) << " | " << perDay(d["mean_model_per_s"]) << " | "
       << perDay(d["rms_difference_per_s"]) << " | " << plain(d["correlation"]) << " | "
       << perDay(h["mean_observed_per_s"]) << " | " << perDay(h["mean_model_per_s"]) << " | "
       << perDay(h["rms_difference_per_s"]) << " | " << plain(h["correlation"]) << " |\n";
  }
  return md.str();
}

std::string deformationCsv(const std::vector<VelocityPair>& pairs,
                           const TriangleSettings& settings) {
  std::ostringstream csv;
  csv.precision(10);
  csv << "date,id_1,id_2,id_3,area_m2,observed_divergence_per_s,model_divergence_per_s,"
         "observed_shear_per_s,model_shear_per_s\n";
  for (const TriangleDeformation& t : triangleDeformations(pairs, settings)) {
    csv << formatIsoDate(static_cast<double>(t.day) * 86400.0) << ',' << t.ids[0] << ',' << t.ids[1]
        << ',' << t.ids[2] << ',' << t.area << ',' << t.observed_divergence << ','
        << t.model_divergence << ',' << t.observed_shear << ',' << t.model_shear << '\n';
  }
  return csv.str();
}

}  // namespace seaice
