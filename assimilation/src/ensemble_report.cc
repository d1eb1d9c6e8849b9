// assimilation.json's "ensemble" block (analysis_report.h).
#include <cmath>

#include "analysis_report.h"

namespace seaice {

nlohmann::ordered_json ensembleJson(const EnsembleAnalysis& ensemble) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  const auto scores = [&](const EnsembleScores& s) {
    return nlohmann::ordered_json{
        {"count", s.count}, {"rmse_m_per_s", number(s.rmse)}, {"spread_m_per_s", number(s.spread)}};
  };
  const EnsembleSettings& s = ensemble.settings();
  const CurrentCorrectionGrid& g = ensemble.grid();
  nlohmann::ordered_json j;
  j["method"] =
      "local ensemble transform Kalman filter (Hunt et al. 2007) of wind and ocean-current "
      "corrections on a radial basis and of physics parameters by state augmentation; each "
      "member reruns the cycle with its analysis (ensemble_analysis.h, docs/ensemble.md)";
  j["members"] = s.members;
  j["settings"] = {{"seed", s.seed},
                   {"parameters", s.parameters},
                   {"wind_sd_m_per_s", s.wind_sd},
                   {"current_sd_m_per_s", s.current_sd},
                   {"perturbation_length_km", s.perturbation_length / 1e3},
                   {"thickness_sd_fraction", s.thickness_sd_fraction},
                   {"localisation_km", s.localisation / 1e3},
                   {"inflation", s.inflation},
                   {"adaptive_inflation", s.adaptive_inflation},
                   {"adaptive_inflation_sd", s.adaptive_inflation_sd},
                   {"adaptive_inflation_max", s.adaptive_inflation_max},
                   {"relaxation_to_prior_spread", s.relaxation},
                   {"observation_sd_m_per_s", s.observation_sd},
                   {"iterations", s.iterations},
                   {"parameter_relaxation_to_prior_spread", s.parameter_relaxation},
                   {"parameter_analysis", s.parameter_analysis},
                   {"parameter_sd_floor", s.parameter_sd_floor},
                   {"diagnostics_spinup_days", s.spinup / 86400.0},
                   {"cycle_hours", s.cycling.cycle / 3600.0},
                   {"spacing_km", s.cycling.spacing / 1e3},
                   {"current_days", s.cycling.current_time / 86400.0},
                   {"wind_days", s.cycling.wind_time / 86400.0}};
  j["grid"] = {
      {"nx", g.nx},         {"ny", g.ny},         {"x_min_m", g.x_min},    {"x_max_m", g.x_max},
      {"y_min_m", g.y_min}, {"y_max_m", g.y_max}, {"radius_m", g.radius()}};
  // The keys: the forecast's total spread (ensemble and observation error) over the RMSE
  // of its mean, over the cycles after the spin-up; the ensemble's spread alone beside it.
  j["spread_skill_ratio_used"] = number(ensemble.spreadSkillRatio(true));
  j["spread_skill_ratio_withheld"] = number(ensemble.spreadSkillRatio(false));
  j["ensemble_spread_skill_ratio_used"] = number(ensemble.spreadSkillRatio(true, true));
  j["ensemble_spread_skill_ratio_withheld"] = number(ensemble.spreadSkillRatio(false, true));
  j["rank_histogram_used"] = ensemble.rankHistogram(true);
  j["rank_histogram_withheld"] = ensemble.rankHistogram(false);
  nlohmann::ordered_json parameters = nlohmann::ordered_json::array();
  for (std::size_t p = 0; p < ensemble.parameters().size(); ++p) {
    const EstimableParameter& e = ensemble.parameters()[p];
    nlohmann::ordered_json one = {{"key", e.key},
                                  {"units", e.units},
                                  {"scene_value", ensemble.parameterCentre()[p]},
                                  {"prior_sd", e.prior_sd},
                                  {"log_space", e.log_space}};
    if (!ensemble.cycles().empty()) {
      one["final_mean"] = ensemble.cycles().back().parameter_mean[p];
      one["final_sd"] = ensemble.cycles().back().parameter_sd[p];
    }
    parameters.push_back(one);
  }
  j["parameters"] = parameters;
  nlohmann::ordered_json cycles = nlohmann::ordered_json::array();
  for (const EnsembleCycle& c : ensemble.cycles()) {
    nlohmann::ordered_json one;
    one["time_s"] = c.time;
    one["analysed"] = c.analysed;
    one["local_regions"] = c.local_regions;
    one["forecast"] = {{"used", scores(c.forecast_used)},
                       {"withheld", scores(c.forecast_withheld)}};
    one["analysis"] = {{"used", scores(c.analysis_used)},
                       {"withheld", scores(c.analysis_withheld)}};
    one["desroziers_observation_sd_m_per_s"] = number(c.desroziers_observation_sd);
    nlohmann::ordered_json steps = nlohmann::ordered_json::array();
    for (const double v : c.iteration_used_rmse) steps.push_back(number(v));
    one["iteration_used_rmse_m_per_s"] = steps;
    one["inflation"] = c.inflation;
    one["inflation_observed"] = number(c.inflation_observed);
    one["inflation_updated"] = c.inflation_updated;
    one["parameter_forecast_mean"] = c.parameter_forecast_mean;
    one["parameter_forecast_sd"] = c.parameter_forecast_sd;
    one["parameter_mean"] = c.parameter_mean;
    one["parameter_sd"] = c.parameter_sd;
    one["member_parameters"] = c.member_parameters;
    one["current_rms_m_per_s"] = c.current_rms;
    one["current_spread_m_per_s"] = c.current_spread;
    one["wind_rms_m_per_s"] = c.wind_rms;
    one["wind_spread_m_per_s"] = c.wind_spread;
    one["wall_seconds"] = c.wall_seconds;
    cycles.push_back(one);
  }
  j["cycles"] = cycles;
  return j;
}

}  // namespace seaice
