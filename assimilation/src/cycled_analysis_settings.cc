// The cycled analysis's settings from the scene's [assimilation] keys, and the cycle's full step
// (cycled_analysis.h).
#include "seaice/assimilation/cycled_analysis.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "seaice/assimilation/nudging.h"

namespace seaice {

bool CycledAnalysisSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "cycled analysis: " + m;
    return false;
  };
  if (!(cycle > 0.0)) return fail("the cycle must be positive");
  if (!(spacing > 0.0) || !(width_factor > 0.0)) return fail("spacing and width must be > 0");
  if (!(current_time > 0.0) || !(wind_time > 0.0)) return fail("decorrelation times must be > 0");
  if (current_fraction > 1.0) return fail("the current fraction must be at most 1");
  if (!(history >= cycle)) return fail("the covariance history must hold at least one cycle");
  if (iterations < 1) return fail("at least one iteration");
  if (!(current_sd_max > 0.0) || !(wind_sd_max > 0.0)) return fail("the sd caps must be > 0");
  if (!(nugget_floor >= 0.0 && nugget_floor <= 1.0)) return fail("the nugget floor is in [0, 1]");
  if (!(wind_scale_sd >= 0.0) || !(wind_scale_time > 0.0)) {
    return fail("the wind scale's sd must be >= 0 and its time > 0");
  }
  if (!(max_gap > 0.0) || !(position_error > 0.0)) return fail("gap and error must be > 0");
  if (!(max_fix_interval >= 0.0)) return fail("the longest fix interval must be >= 0");
  if (mode != "filter" && mode != "smoother") return fail("mode " + mode + ": filter or smoother");
  if (covariance != "cross-validation" && covariance != "hollingsworth-loennberg") {
    return fail("covariance " + covariance + ": cross-validation or hollingsworth-loennberg");
  }
  std::string why;
  if (mode == "smoother" && !smoother.IsValid(&why)) return fail(why);
  return true;
}

CycledAnalysisSettings CycledAnalysisSettings::fromScene(const Scene& scene) {
  CycledAnalysisSettings s;
  s.cycle = scene.number("assimilation.analysis_cycle_hours") * 3600.0;
  s.spacing = scene.number("assimilation.analysis_spacing_km") * 1e3;
  s.width_factor = scene.number("assimilation.correction_width_factor");
  s.current_time = scene.number("assimilation.analysis_current_days") * 86400.0;
  s.wind_time = scene.number("assimilation.analysis_wind_days") * 86400.0;
  s.current_fraction = scene.number("assimilation.analysis_current_fraction");
  s.history = scene.number("assimilation.analysis_history_days") * 86400.0;
  s.covariance = scene.text("assimilation.analysis_covariance");
  s.iterations = static_cast<int>(scene.number("assimilation.analysis_iterations"));
  s.current_sd_max = scene.number("assimilation.analysis_current_sd_max_m_per_s");
  s.wind_sd_max = scene.number("assimilation.analysis_wind_sd_max_m_per_s");
  s.nugget_floor = scene.number("assimilation.analysis_nugget_floor");
  s.wind_scale_sd = scene.number("assimilation.analysis_wind_scale_sd");
  s.wind_scale_time = scene.number("assimilation.analysis_wind_scale_days") * 86400.0;
  s.max_gap = scene.number("assimilation.max_gap_hours") * 3600.0;
  s.max_fix_interval = scene.number("assimilation.analysis_max_fix_interval_days") * 86400.0;
  s.position_error = scene.number("assimilation.position_error_m");
  s.model_operator = NudgingSettings::fromScene(scene).model_operator;
  s.mode = scene.text("assimilation.analysis_mode");
  s.smoother.window_cycles = static_cast<int>(
      std::lround(scene.number("assimilation.smoother_window_days") * 86400.0 / s.cycle));
  s.smoother.stride_cycles = static_cast<int>(
      std::lround(scene.number("assimilation.smoother_stride_days") * 86400.0 / s.cycle));
  s.smoother.outer_iterations =
      static_cast<int>(std::lround(scene.number("assimilation.smoother_outer_iterations")));
  s.smoother.mode_variance_fraction = scene.number("assimilation.smoother_mode_variance_fraction");
  return s;
}

double cycleFullStep(const Scene& scene, double cycle) {
  const double full_step = scene.number("numerics.full_step_days") * 86400.0;  // s
  const double steps = cycle / full_step;
  if (std::abs(steps - std::round(steps)) > 1e-6 || std::round(steps) < 1.0) {
    throw std::invalid_argument(
        "assimilation.analysis_cycle_hours = " + std::to_string(cycle / 3600.0) +
        " is no whole number of full steps (numerics.full_step_days = " +
        std::to_string(full_step / 86400.0) + ")");
  }
  return full_step;
}

}  // namespace seaice
