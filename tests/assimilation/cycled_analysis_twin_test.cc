// Identical twins of the cycled analysis (`seaice assimilate --method analysis`, cycled_analysis.h)
// on the Hunke (2001) box at 80 km. The truth's wind has a known error field added: a Gaussian
// bump of (3, -2) m/s at the peak, 500 km wide, off the box's centre; the model runs the scene's
// wind. Synthetic buoys from the truth (a 150 km lattice, hourly fixes, 250 m noise) are split 1/2
// by id. With the whole background variance given to the wind correction (the error is steady, so
// its memory cannot tell it from a current error: analysis_current_fraction = 0), the analysis
// must recover the wind error where the buoys see it, within 20% RMS over the used buoys, and cut
// the daily-velocity RMS at the withheld buoys by at least 50% against the free run (the issue's
// twin targets). The truth with a current error instead, analysed as a current correction, must
// be recovered the same way. And with the used buoys observed RGPS-style (a fix every 1.5-3
// days at any hour, cycled_analysis.h (1')) the analysis must still cut the withheld error.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "irregular_fixes.h"
#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/forecast.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

constexpr double kDays = 6.0;

Scene boxScene(const std::vector<std::string>& more = {}) {
  std::vector<std::string> keys = {"numerics.initial_spacing_km=80", "numerics.coast_spacing_km=40",
                                   "numerics.sph_length_km=120", "numerics.smoothing_length_km=80",
                                   "scene.duration_days=6"};
  keys.insert(keys.end(), more.begin(), more.end());
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/hunke2001-box.toml", keys);
}

// The error field: one basis function of a 3 x 3 grid over the box, off centre.
std::shared_ptr<CycledCorrectionField> errorField(const Scene& scene, std::complex<double> peak) {
  const double x0 = scene.number("domain.x_min_km") * 1e3,
               x1 = scene.number("domain.x_max_km") * 1e3;
  const double y0 = scene.number("domain.y_min_km") * 1e3,
               y1 = scene.number("domain.y_max_km") * 1e3;
  CurrentCorrectionGrid grid;
  grid.x_min = x0;
  grid.x_max = x1;
  grid.y_min = y0;
  grid.y_max = y1;
  grid.nx = grid.ny = 3;
  grid.width_factor = 500e3 / (0.5 * (x1 - x0));
  auto field = std::make_shared<CycledCorrectionField>("truth-error", grid);
  std::vector<std::complex<double>> c(9, {0.0, 0.0});
  c[3] = peak;  // the west-centre node
  field->set(c);
  return field;
}

// The split the twins use: part 1 of 2 of the synthetic buoys' ids used, the rest withheld.
BuoySelection halfSplit() {
  BuoySelection split;
  split.split_part = 1;
  split.split_parts = 2;
  return split;
}

// The synthetic buoys of a truth whose wind (or current) has `error` added, split by halfSplit().
ObservationSet truthObservations(const Scene& scene, const std::shared_ptr<const ModelInputs>& base,
                                 const std::shared_ptr<const VectorField>& error, bool wind_error) {
  const auto truth_inputs = wind_error ? ModelInputs::withForcingCorrections(base, error, nullptr)
                                       : ModelInputs::withForcingCorrections(base, nullptr, error);
  Model truth(scene, truth_inputs, ModelOptions{.threads = 1});
  ObservationSet observations =
      syntheticObservations(truth, kDays * 86400.0, SyntheticBuoySettings{}, ObservationErrors{});
  applySelection(observations, halfSplit());
  return observations;
}

// `seaice assimilate`'s analysis of `observations` with `model_scene` over the twin's days, half
// the buoys used (halfSplit), output in the temporary folder seaice_analysis_twin_NAME.
AssimilationResult runAnalysis(const Scene& model_scene, const ObservationSet& observations,
                               const std::string& name,
                               const std::shared_ptr<const ModelInputs>& base) {
  AssimilateOptions options;
  options.method = "analysis";
  options.output = (fs::temp_directory_path() / ("seaice_analysis_twin_" + name)).string();
  fs::remove_all(options.output);
  options.days = kDays;
  options.threads = 1;
  options.selection = halfSplit();
  return runAssimilation(model_scene, observations, options, base);
}

struct Twin {
  AssimilationResult result;
  double truth_rms = 0.0, error_rms = 0.0;  // m/s, at the used buoys' last-cycle positions
};

// `irregular`: the used buoys thinned (irregular_fixes.h), analysed with fix intervals of
// up to `max_fix_interval_days` (0: not analysed).
Twin runTwin(bool wind_error, const std::string& name, bool irregular = false,
             double max_fix_interval_days = 0.0) {
  const Scene scene = boxScene();
  const auto base = ModelInputs::load(scene);
  const auto error = errorField(
      scene, wind_error ? std::complex<double>(3.0, -2.0) : std::complex<double>(0.06, -0.04));
  ObservationSet observations = truthObservations(scene, base, error, wind_error);
  if (irregular) testing::thinUsedToIrregularFixes(observations);

  const Scene model_scene = boxScene(
      {"assimilation.method=analysis",
       std::string("assimilation.analysis_current_fraction=") + (wind_error ? "0" : "1"),
       "assimilation.analysis_max_fix_interval_days=" + std::to_string(max_fix_interval_days)});
  Twin twin;
  twin.result = runAnalysis(model_scene, observations, name, base);
  // The analysed field against the truth's at the used buoys of the last cycle.
  const CycledAnalysis& analysis = *twin.result.analysis;
  const CycledCorrectionField& analysed =
      wind_error ? analysis.windCorrection() : analysis.currentCorrection();
  const long last = analysis.innovations().back().cycle;
  // The analysed wind error is the additive field plus the wind scale's part epsilon W (the
  // scene's wind at the middle of the last cycle).
  const std::complex<double> epsilon = analysis.cycles().back().wind_scale - 1.0;
  const double t_mid = (static_cast<double>(last) + 0.5) * analysis.settings().cycle;
  double s_truth = 0.0, s_error = 0.0;
  long n = 0;
  for (const CycleInnovation& e : analysis.innovations()) {
    if ((!irregular && e.cycle != last) || !e.used) continue;
    Eigen::Vector2d a = analysed.exactAt(e.x, e.y);
    if (wind_error) {
      const Eigen::Vector2d w = base->wind().at(e.x, e.y, t_mid);
      const std::complex<double> scaled = epsilon * std::complex<double>(w.x(), w.y());
      a += Eigen::Vector2d(scaled.real(), scaled.imag());
    }
    const Eigen::Vector2d t = error->exactAt(e.x, e.y);
    s_truth += t.squaredNorm();
    s_error += (a - t).squaredNorm();
    ++n;
  }
  twin.truth_rms = n > 0 ? std::sqrt(s_truth / n) : 0.0;
  twin.error_rms = n > 0 ? std::sqrt(s_error / n) : 0.0;
  return twin;
}

TEST(CycledAnalysisTwin, RecoversAWindErrorAndHalvesTheWithheldError) {
  const Twin twin = runTwin(true, "wind");
  const AssimilationResult& r = twin.result;
  ASSERT_GT(r.free_withheld.count, 40);
  EXPECT_EQ(r.free_withheld.count, r.nudged_withheld.count);
  EXPECT_GT(r.free_withheld.rms, 0.01);  // the error matters: 0.004 m/s is the fixes' noise
  EXPECT_GE(r.reduction_withheld, 0.5) << r.free_withheld.rms << " -> " << r.nudged_withheld.rms;
  EXPECT_LT(twin.error_rms, 0.2 * twin.truth_rms) << twin.error_rms << " of " << twin.truth_rms;
  std::printf(
      "wind twin: withheld RMS free %.4f, analysis %.4f (%.0f%%); wind error %.3f of %.3f "
      "m/s RMS at the used buoys\n",
      r.free_withheld.rms, r.nudged_withheld.rms, -100.0 * r.reduction_withheld, twin.error_rms,
      twin.truth_rms);
  // assimilation.json says what made it and carries every cycle.
  std::ifstream in(fs::temp_directory_path() / "seaice_analysis_twin_wind" / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "analysis");
  EXPECT_EQ(j["mode"], "filter");
  EXPECT_DOUBLE_EQ(j["withheld_rms_analysis_m_per_s"].get<double>(), r.nudged_withheld.rms);
  ASSERT_EQ(j["analysis"]["cycles"].size(), 6u);
  for (const auto& cycle : j["analysis"]["cycles"]) {
    EXPECT_TRUE(cycle["analysed"].get<bool>());
    EXPECT_GT(cycle["chi2_per_observation"].get<double>(), 0.0);
    // The outer iteration reduces the misfit at the used buoys below the forecast's.
    const auto& misfit = cycle["outer_misfit_rms_m_per_s"];
    ASSERT_EQ(misfit.size(), 2u);
    EXPECT_LT(misfit[1].get<double>(), misfit[0].get<double>());
  }
  EXPECT_EQ(j["analysis"]["outer_iterations_worse"].get<int>(), 0);
}

TEST(CycledAnalysisTwin, RecoversACurrentError) {
  const Twin twin = runTwin(false, "current");
  const AssimilationResult& r = twin.result;
  EXPECT_GT(r.free_withheld.rms, 0.01);
  EXPECT_GE(r.reduction_withheld, 0.5) << r.free_withheld.rms << " -> " << r.nudged_withheld.rms;
  EXPECT_LT(twin.error_rms, 0.2 * twin.truth_rms) << twin.error_rms << " of " << twin.truth_rms;
  std::printf(
      "current twin: withheld RMS free %.4f, analysis %.4f (%.0f%%); current error %.4f of "
      "%.4f m/s RMS at the used buoys\n",
      r.free_withheld.rms, r.nudged_withheld.rms, -100.0 * r.reduction_withheld, twin.error_rms,
      twin.truth_rms);
}

// The wind twin with the used buoys observed every 1.5-3 days at any hour: without fix intervals
// (the default) no cycle has a used buoy observed at both its ends, so nothing is analysed; with
// intervals of up to 4 days every fix interval is analysed in the cycle it ends in, and the
// analysis cuts the withheld daily-velocity error by at least 30% (measured 44%; hourly buoys
// 72%, above) and recovers the wind error within 40% RMS over the cycles' used buoys (0.54 of
// 1.84 m/s, the first cycle's unanalysed error included).
TEST(CycledAnalysisTwin, AnalysesFixesAtIrregularTimes) {
  const Twin none = runTwin(true, "irregular_off", true, 0.0);
  EXPECT_EQ(none.result.analysis->innovations().size() > 0, true);  // the withheld buoys' scores
  for (const CycleDiagnostics& c : none.result.analysis->cycles()) {
    EXPECT_EQ(c.used, 0) << c.time;
    EXPECT_FALSE(c.analysed) << c.time;
  }
  // Nothing analysed: the analysis run is the free run but for its correction fields (zero, but
  // not steady, so the model samples the current at every stage instead of once per step).
  EXPECT_NEAR(none.result.reduction_withheld, 0.0, 0.05);

  const Twin twin = runTwin(true, "irregular", true, 4.0);
  const AssimilationResult& r = twin.result;
  long used = 0, carried = 0;
  for (const CycleInnovation& e : r.analysis->innovations()) {
    if (!e.used) {
      EXPECT_DOUBLE_EQ(e.interval, 86400.0);  // hourly buoys: the cycle
      EXPECT_DOUBLE_EQ(e.share, 1.0);
      continue;
    }
    ++used;
    // A fix interval of the thinning, ending in its cycle: (1').
    EXPECT_TRUE(std::abs(e.interval - 1.5 * 86400.0) < 1.0 ||
                std::abs(e.interval - 2.25 * 86400.0) < 1.0 ||
                std::abs(e.interval - 3.0 * 86400.0) < 1.0)
        << e.interval;
    EXPECT_GT(e.end_time, e.cycle * 86400.0);
    EXPECT_LE(e.end_time, (e.cycle + 1) * 86400.0 + 1e-6);
    EXPECT_NEAR(e.share, (e.end_time - e.start_time) / e.interval, 1e-12);
    EXPECT_GT(e.share, 0.0);
    EXPECT_LE(e.share, 1.0 / 1.5 + 1e-12);             // at most one day of the shortest interval
    if (e.start_time == e.cycle * 86400.0) ++carried;  // began before the cycle
  }
  EXPECT_GT(used, 20);
  EXPECT_GT(carried, used / 2);
  long analysed = 0;
  for (const CycleDiagnostics& c : r.analysis->cycles()) analysed += c.analysed ? 1 : 0;
  EXPECT_GE(analysed, 4);
  EXPECT_EQ(r.free_withheld.count, none.result.free_withheld.count);
  EXPECT_GE(r.reduction_withheld, 0.3) << r.free_withheld.rms << " -> " << r.nudged_withheld.rms;
  EXPECT_LT(twin.error_rms, 0.4 * twin.truth_rms) << twin.error_rms << " of " << twin.truth_rms;
  // The baselines take the used buoys' fix intervals (assimilation_scores.h usedFixIntervalDays):
  // without them the thinned buoys have no daily velocity, and there is no baseline at all.
  EXPECT_FALSE(std::isfinite(none.result.withheld_rms_interpolation));
  ASSERT_TRUE(std::isfinite(r.withheld_rms_interpolation));
  ASSERT_TRUE(std::isfinite(r.withheld_rms_free_plus_innovations));
  std::printf(
      "irregular fixes: baselines at the withheld buoys: interpolation %.4f, free run + "
      "interpolated innovations %.4f m/s\n",
      r.withheld_rms_interpolation, r.withheld_rms_free_plus_innovations);
  std::printf(
      "irregular fixes: %ld used intervals (%ld begun before their cycle), %ld cycles analysed; "
      "withheld RMS free %.4f, analysis %.4f (%.0f%%); wind error %.3f of %.3f m/s\n",
      used, carried, analysed, r.free_withheld.rms, r.nudged_withheld.rms,
      -100.0 * r.reduction_withheld, twin.error_rms, twin.truth_rms);
}

// A wind whose drag and turning are wrong: the truth's wind is (1 + epsilon) W, scaled by 0.85 and
// turned 11.5 deg anticlockwise, in the box's cyclone-driven wind W, which changes direction
// through the run. The analysis of the wind scale (analysis_wind_scale_sd 0.3) recovers 1 +
// epsilon within 0.05 by the last cycle and cuts the withheld error by at least 50%; it does
// better than the same analysis without it, whose additive wind correction must be re-learnt as
// the wind turns.
TEST(CycledAnalysisTwin, RecoversAWindScaleThatFollowsTheWeather) {
  const Scene scene = boxScene();
  const auto base = ModelInputs::load(scene);
  const std::complex<double> truth = std::polar(0.85, 0.2);  // 1 + epsilon
  auto error = std::make_shared<WindScaleField>(base->sharedWind());
  error->set(truth - 1.0);
  const ObservationSet observations = truthObservations(scene, base, error, true);
  const auto run = [&](const std::string& name, const std::string& scale_sd) {
    return runAnalysis(boxScene({"assimilation.method=analysis",
                                 "assimilation.analysis_wind_scale_sd=" + scale_sd}),
                       observations, name, base);
  };
  const AssimilationResult with = run("scale", "0.3");
  const AssimilationResult without = run("no_scale", "0");
  ASSERT_GT(with.free_withheld.count, 40);
  EXPECT_GT(with.free_withheld.rms, 0.01);
  const CycleDiagnostics& last = with.analysis->cycles().back();
  ASSERT_TRUE(last.analysed);
  EXPECT_LT(std::abs(last.wind_scale - truth), 0.05) << last.wind_scale << " against " << truth;
  EXPECT_GT(last.wind_scale_sd, 0.0);
  EXPECT_LT(last.wind_scale_sd, 0.3);
  EXPECT_GE(with.reduction_withheld, 0.5)
      << with.free_withheld.rms << " -> " << with.nudged_withheld.rms;
  EXPECT_LT(with.nudged_withheld.rms, without.nudged_withheld.rms);
  for (const CycleDiagnostics& c : without.analysis->cycles()) {
    EXPECT_EQ(c.wind_scale, std::complex<double>(1.0, 0.0));  // not analysed: absent
  }
  std::printf(
      "wind scale twin: 1 + epsilon %.3f at %.1f deg (truth 0.850 at 11.5), sd %.3f; withheld RMS "
      "free %.4f, analysis %.4f, without the scale %.4f m/s\n",
      std::abs(last.wind_scale), std::arg(last.wind_scale) * 180.0 / M_PI, last.wind_scale_sd,
      with.free_withheld.rms, with.nudged_withheld.rms, without.nudged_withheld.rms);
  std::ifstream in(fs::temp_directory_path() / "seaice_analysis_twin_scale" / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["analysis"]["cycles"].back()["wind_scale_drag_factor"].get<double>(),
              std::norm(last.wind_scale), 1e-12);
  EXPECT_DOUBLE_EQ(j["analysis"]["settings"]["wind_scale_sd"].get<double>(), 0.3);
}

// Forecasts from the analysis of the current-error twin (forecast.h): the error is steady, so the
// analysed current carries over and every lead beats the free run by far; persistence of a
// rotating wind's drift does worse than both. The table's rows score the same buoy-days.
TEST(CycledAnalysisTwin, ForecastsBeatTheFreeRunAndPersistence) {
  const Scene scene = boxScene({"assimilation.analysis_current_fraction=1"});
  const auto base = ModelInputs::load(scene);
  const ObservationSet observations =
      truthObservations(scene, base, errorField(scene, std::complex<double>(0.06, -0.04)), false);
  ForecastOptions options;
  options.output = (fs::temp_directory_path() / "seaice_analysis_twin_forecast").string();
  fs::remove_all(options.output);
  options.days = 4.0;
  options.lead_days = 2;
  options.threads = 1;
  options.figure = false;
  const ForecastResult r = runForecasts(scene, observations, options, base);
  ASSERT_EQ(r.leads.size(), 2u);
  EXPECT_TRUE(r.scored_withheld);
  for (const LeadScore& lead : r.leads) {
    EXPECT_GT(lead.buoy_days, 40) << lead.lead_days;
    EXPECT_LT(lead.rms_forecast, 0.5 * lead.rms_free) << lead.lead_days;
    EXPECT_LT(lead.rms_forecast, lead.rms_persistence) << lead.lead_days;
    EXPECT_FALSE(std::isfinite(lead.rms_climatology));  // an idealized plane has none
    std::printf("lead %d: %ld buoy-days, forecast %.4f, persistence %.4f, free %.4f m/s\n",
                lead.lead_days, lead.buoy_days, lead.rms_forecast, lead.rms_persistence,
                lead.rms_free);
  }
  std::ifstream in(fs::path(options.output) / "forecast.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["leads"].size(), 2u);
  EXPECT_EQ(j["leads"][1]["lead_days"], 2);
  EXPECT_DOUBLE_EQ(j["leads"][0]["rms_forecast_m_per_s"].get<double>(), r.leads[0].rms_forecast);
  EXPECT_TRUE(j["leads"][0]["rms_climatology_m_per_s"].is_null());
  EXPECT_EQ(j["scored_at"], "withheld");
  EXPECT_EQ(j["analysis"]["cycles"].size(), 4u);
  EXPECT_TRUE(fs::exists(fs::path(options.output) / "report.md"));
}

}  // namespace
}  // namespace seaice
