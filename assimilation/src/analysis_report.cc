// assimilation.json's "analysis" block (analysis_report.h).
#include "analysis_report.h"

#include <cmath>

namespace seaice {

nlohmann::ordered_json cycledAnalysisJson(const CycledAnalysis& analysis) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  const CycledAnalysisSettings& s = analysis.settings();
  const CurrentCorrectionGrid& g = analysis.grid();
  nlohmann::ordered_json j;
  j["mode"] = "filter";
  j["method"] =
      "cycled Kalman analysis of wind and ocean-current corrections on a radial basis, "
      "covariances from the innovations (" +
      std::string(s.covariance == "cross-validation" ? "cross-validated"
                                                     : "Hollingsworth-Loennberg") +
      "), applied over each cycle (cycled_analysis.h, docs/assimilation.md)";
  j["settings"] = {
      {"cycle_hours", s.cycle / 3600.0},     {"spacing_km", s.spacing / 1e3},
      {"width_factor", s.width_factor},      {"current_days", s.current_time / 86400.0},
      {"wind_days", s.wind_time / 86400.0},  {"current_fraction", s.current_fraction},
      {"history_days", s.history / 86400.0}, {"covariance", s.covariance}};
  j["settings"]["nugget_floor"] = s.nugget_floor;
  if (s.wind_scale_sd > 0.0) {
    j["settings"]["wind_scale_sd"] = s.wind_scale_sd;
    j["settings"]["wind_scale_days"] = s.wind_scale_time / 86400.0;
  }
  j["grid"] = {
      {"nx", g.nx},         {"ny", g.ny},         {"x_min_m", g.x_min},    {"x_max_m", g.x_max},
      {"y_min_m", g.y_min}, {"y_max_m", g.y_max}, {"radius_m", g.radius()}};
  // The one-cycle forecast over the run (each cycle forecast from the previous analysis).
  double su = 0.0, sw = 0.0;
  long nu = 0, nw = 0;
  for (const CycleInnovation& d : analysis.innovations()) {
    (d.used ? su : sw) += d.u * d.u + d.v * d.v;
    ++(d.used ? nu : nw);
  }
  j["forecast"] = {
      {"lead_hours", s.cycle / 3600.0},
      {"used", {{"count", nu}, {"rms_m_per_s", number(nu ? std::sqrt(su / nu) : NAN)}}},
      {"withheld", {{"count", nw}, {"rms_m_per_s", number(nw ? std::sqrt(sw / nw) : NAN)}}}};
  nlohmann::ordered_json cycles = nlohmann::ordered_json::array();
  for (const CycleDiagnostics& c : analysis.cycles()) {
    nlohmann::ordered_json e;
    e["time_s"] = c.time;
    e["analysed"] = c.analysed;
    e["used"] = c.used;
    e["withheld"] = c.withheld;
    e["forecast_rms_used_m_per_s"] = number(c.forecast_rms_used);
    e["forecast_rms_withheld_m_per_s"] = number(c.forecast_rms_withheld);
    e["chi2_per_observation"] = number(c.chi2_per_observation);
    e["background_sd_m_per_s"] = std::sqrt(c.covariance.background_variance);
    e["uniform_sd_m_per_s"] = std::sqrt(c.covariance.uniform_variance);
    e["short_sd_m_per_s"] = std::sqrt(c.covariance.short_variance);
    e["short_length_m"] = c.covariance.short_length;
    e["length_m"] = c.covariance.length;
    e["nugget_sd_m_per_s"] = std::sqrt(c.covariance.observation_variance);
    e["cross_validation_rms_m_per_s"] = number(c.covariance.cross_validation_rms);
    e["observation_sd_m_per_s"] = std::sqrt(c.observation_variance);
    e["background_lag_correlation"] = number(c.covariance.background_lag_correlation);
    e["current_fraction"] = c.current_fraction;
    e["wind_factor"] = std::abs(c.wind_response);
    e["wind_turning_deg"] = -std::arg(c.wind_response) * 180.0 / M_PI;  // clockwise positive
    e["current_correction_rms_m_per_s"] = c.current_rms;
    e["wind_correction_rms_m_per_s"] = c.wind_rms;
    e["inflation"] = c.inflation;
    if (s.wind_scale_sd > 0.0) {
      // The analysed wind scale 1 + epsilon: the stress's drag factor |1 + epsilon|^2 and the
      // wind's rotation (clockwise positive, as the turning above).
      e["wind_scale_drag_factor"] = std::norm(c.wind_scale);
      e["wind_scale_turning_deg"] = -std::arg(c.wind_scale) * 180.0 / M_PI;
      e["wind_scale_sd"] = number(c.wind_scale_sd);
    }
    e["outer_misfit_rms_m_per_s"] = c.outer_misfit_rms;
    e["outer_iterations_worse"] = c.outer_iterations_worse;
    e["response"] = std::abs(c.response);
    e["response_turning_deg"] = -std::arg(c.response) * 180.0 / M_PI;
    e["analysis_rms_used_m_per_s"] = number(c.analysis_rms_used);
    e["analysis_rms_withheld_m_per_s"] = number(c.analysis_rms_withheld);
    e["desroziers_observation_sd_m_per_s"] = number(
        c.desroziers_observation_variance >= 0.0 ? std::sqrt(c.desroziers_observation_variance)
                                                 : NAN);
    cycles.push_back(e);
  }
  j["cycles"] = cycles;
  // Whether the error estimate (analysis_error_map.h) can be trusted: at the used and the withheld
  // buoys, sqrt of the mean of (observed minus analysis displacement)^2 per component over its
  // expected variance. 1: the error bars are right; above 1 they are too small by that factor
  // (at the used buoys the analysis fitted the data, so below 1 is expected there).
  {
    double sum[2] = {0.0, 0.0};
    long count[2] = {0, 0};
    for (const CycleInnovation& d : analysis.innovations()) {
      if (!std::isfinite(d.analysis_u) || !(d.expected_analysis_variance > 0.0)) continue;
      const int k = d.used ? 0 : 1;
      sum[k] += 0.5 * (d.analysis_u * d.analysis_u + d.analysis_v * d.analysis_v) /
                d.expected_analysis_variance;
      ++count[k];
    }
    const auto ratio = [&](int k) { return number(count[k] ? std::sqrt(sum[k] / count[k]) : NAN); };
    j["error_calibration"] = {
        {"definition",
         "sqrt(mean(|observed - analysis displacement / cycle|^2 / 2 / expected variance)); 1: "
         "the velocity_error of gridded_daily.nc is right, > 1: too small by that factor"},
        {"used", {{"count", count[0]}, {"ratio", ratio(0)}}},
        {"withheld", {{"count", count[1]}, {"ratio", ratio(1)}}}};
  }
  if (const SmootherResult* smoothed = analysis.smoothed()) {
    nlohmann::ordered_json windows = nlohmann::ordered_json::array();
    for (const WindowSolve& w : smoothed->windows) {
      windows.push_back({{"first_cycle", w.first},
                         {"last_cycle", w.last},
                         {"converged", w.converged},
                         {"iterations", w.iterations},
                         {"observations", w.observations},
                         {"modes", w.modes},
                         {"cost_initial", w.cost_initial},
                         {"cost_final", w.cost_final},
                         {"termination", w.termination}});
    }
    j["smoother"] = {{"method",
                      "Ceres over overlapping windows of the correction fields against every "
                      "observed displacement in them, the filter's forecast as background, the "
                      "corrections' AR(1) prior with B's correlations, in B's eigenvectors "
                      "(window_smoother.h)"},
                     {"window_cycles", s.smoother.window_cycles},
                     {"mode_variance_fraction", s.smoother.mode_variance_fraction},
                     {"stride_cycles", s.smoother.stride_cycles},
                     {"unconverged_windows", smoothed->unconverged},
                     {"outer_iterations", s.smoother.outer_iterations},
                     {"outer_misfit_rms_used_m_per_s", analysis.smoothedMisfitRms()},
                     {"windows", windows}};
  }
  int worse = 0;
  for (const CycleDiagnostics& c : analysis.cycles()) worse += c.outer_iterations_worse;
  j["outer_iterations_worse"] = worse;
  return j;
}

}  // namespace seaice
