// `seaice validate`'s skill blocks and table rows (validate_tables.h).
#include "validate_tables.h"

#include <cmath>
#include <cstdio>

namespace seaice {

namespace {
nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json skillMetricsJson(const SkillMetrics& s) {
  return {{"n_observations", s.n_observations},
          {"mean_buoy_speed_m_per_s", number(s.mean_buoy_speed)},
          {"mean_model_speed_m_per_s", number(s.mean_model_speed)},
          {"speed_bias_fraction", number(s.speed_bias_fraction)},
          {"angle_bias_deg", number(s.angle_bias_deg)},
          {"angle_bias_speed_weighted_deg", number(s.angle_bias_speed_weighted_deg)},
          {"angle_bias_vector_deg", number(s.angle_bias_vector_deg)},
          {"n_angles", s.n_angles},
          {"rms_vector_difference_m_per_s", number(s.rms_vector_difference)},
          {"vector_correlation", number(s.vector_correlation)},
          {"median_binned_r2", number(s.median_binned_r2)},
          {"n_bins", s.n_bins}};
}

std::string tableCell(double value, int precision) {
  if (!std::isfinite(value)) return "n/a";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", precision, value);
  return buffer;
}

const char* const kSkillTableHeader =
    "| run | n | mean buoy speed (m/s) | mean model speed (m/s) | mean speed bias (fraction of "
    "mean) | mean angle bias (deg) | angle bias, buoy-speed weighted (deg) | angle bias, vector "
    "phase (deg) | RMS difference (m/s) | vector correlation | median R^2 | "
    "bins |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";

std::string skillTableRow(const std::string& name, const SkillMetrics& s) {
  return "| " + name + " | " + std::to_string(s.n_observations) + " | " +
         tableCell(s.mean_buoy_speed, 3) + " | " + tableCell(s.mean_model_speed, 3) + " | " +
         tableCell(s.speed_bias_fraction, 3) + " | " + tableCell(s.angle_bias_deg, 1) + " | " +
         tableCell(s.angle_bias_speed_weighted_deg, 1) + " | " +
         tableCell(s.angle_bias_vector_deg, 1) + " | " + tableCell(s.rms_vector_difference, 3) +
         " | " + tableCell(s.vector_correlation, 3) + " | " + tableCell(s.median_binned_r2, 3) +
         " | " + std::to_string(s.n_bins) + " |\n";
}

}  // namespace seaice
