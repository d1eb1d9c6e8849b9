// Identical twins of the ensemble filter (ensemble_twin.h: `seaice ensemble-twin`, the LETKF of
// ensemble_analysis.h) on the twin box (experiments/scenes/twin-box.toml): 20 members, 10 daily
// cycles, C_a and alpha analysed. The truth has parameters away from the scene's (C_a 0.0015
// against 0.0012, alpha 24 deg against 30). Synthetic buoys from the truth (a 150 km lattice,
// hourly fixes, 250 m noise) are split 1/2 by id; the members start from the registry priors
// centred on the scene's values, and sigma_o is the fixes' own error over a day (sqrt(2) 250 m /
// 1 d = 0.004 m/s) rounded up to 0.005 m/s.
//  - With the truth's forcing known (no wind or current error in truth or members), the filter
//    must find the parameters: C_a within 1%, alpha within 0.5 deg; their spread held at its floor.
//  - With a wind error: the truth's wind has one realisation of the error model the members
//    assume (0.5 m/s per component, 500 km, AR(1) with 2 days), three realisations. In a uniform
//    wind the box-mean of a wind error is a drag and turning error, so 10 days hold C_a to about
//    5% (docs/ensemble.md); the test asks each realisation for C_a within 10% and alpha within
//    4 deg, each truth within 2.5 ensemble sds, the spread-skill ratio after the spin-up within
//    0.7-1.6 at the withheld buoys and the mean run's withheld RMS below 0.4 of the free run's,
//    and over the three an RMS error of at most 5% and 2.5 deg. (Six realisations, measured, are in
//    docs/ensemble.md: the 5% and 3 deg hold for most, not all.)
// Besides: the ensemble does not depend on the threads that run its members; and it analyses
// RGPS-style fixes (every 1.5-3 days at any hour) through their own intervals.
#include "seaice/assimilation/ensemble_twin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "irregular_fixes.h"
#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

constexpr double kTruthDrag = 0.0015;   // against the scene's 0.0012
constexpr double kTruthTurning = 24.0;  // deg, against 30

Scene twinScene(double wind_sd, const std::vector<std::string>& more = {}) {
  std::vector<std::string> keys = {
      "scene.duration_days=10", "ensemble.observation_sd_m_per_s=0.005",
      "ensemble.wind_sd_m_per_s=" + std::to_string(wind_sd), "ensemble.current_sd_m_per_s=0"};
  keys.insert(keys.end(), more.begin(), more.end());
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/twin-box.toml", keys);
}

EnsembleTwinResult runTwin(double wind_sd, std::uint64_t seed, const std::string& name) {
  EnsembleTwinOptions options;
  options.truth = {{"physics.air_drag_coefficient", std::to_string(kTruthDrag)},
                   {"physics.air_turning_angle_deg", std::to_string(kTruthTurning)}};
  options.truth_seed = seed;
  options.members = 20;
  options.output = (fs::temp_directory_path() / ("seaice_ensemble_twin_" + name)).string();
  fs::remove_all(options.output);
  EnsembleTwinResult r = runEnsembleTwin(twinScene(wind_sd), options);
  const EnsembleAnalysis& e = *r.run.ensemble;
  const EnsembleCycle& last = e.cycles().back();
  std::printf(
      "ensemble twin %s: C_a %.6f +- %.6f (truth %.4f), alpha %.2f +- %.2f deg (truth %.1f); "
      "spread-skill used %.2f withheld %.2f; withheld RMS free %.4f, mean run %.4f, "
      "interpolation %.4f, free + innovations %.4f m/s\n",
      name.c_str(), last.parameter_mean[0], last.parameter_sd[0], kTruthDrag,
      last.parameter_mean[1], last.parameter_sd[1], kTruthTurning, e.spreadSkillRatio(true),
      e.spreadSkillRatio(false), r.run.free_withheld.rms, r.run.nudged_withheld.rms,
      r.run.withheld_rms_interpolation, r.run.withheld_rms_free_plus_innovations);
  return r;
}

TEST(EnsembleTwin, FindsTheParametersWhenTheForcingIsKnown) {
  const EnsembleTwinResult twin = runTwin(0.0, 0, "known-forcing");
  const EnsembleAnalysis& e = *twin.run.ensemble;
  ASSERT_EQ(e.cycles().size(), 10u);
  ASSERT_EQ(e.parameters().size(), 2u);  // the default: C_a, alpha
  const EnsembleCycle& last = e.cycles().back();
  EXPECT_NEAR(last.parameter_mean[0], kTruthDrag, 0.01 * kTruthDrag);
  EXPECT_NEAR(last.parameter_mean[1], kTruthTurning, 0.5);
  // Their spread stops at its floor, a tenth of the prior sd (ln 0.05 for C_a, 1 deg for alpha),
  // where without it ten cycles of exact forcing leave a fifth of that.
  EXPECT_GT(last.parameter_sd[0] / last.parameter_mean[0], 0.04);
  EXPECT_NEAR(last.parameter_sd[1], 1.0, 0.02);
  // The first cycle starts from the priors: its forecast misses by far more than the last.
  EXPECT_GT(e.cycles().front().forecast_withheld.rmse, 2.0 * last.forecast_withheld.rmse);
  EXPECT_LT(twin.run.nudged_withheld.rms, 0.4 * twin.run.free_withheld.rms);
  // assimilation.json and ensemble_twin.json carry the keys and every cycle.
  std::ifstream in(fs::temp_directory_path() / "seaice_ensemble_twin_known-forcing" /
                   "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "letkf");
  EXPECT_DOUBLE_EQ(j["ensemble"]["spread_skill_ratio_withheld"].get<double>(),
                   e.spreadSkillRatio(false));
  EXPECT_DOUBLE_EQ(j["ensemble"]["spread_skill_ratio_used"].get<double>(),
                   e.spreadSkillRatio(true));
  EXPECT_EQ(j["ensemble"]["cycles"].size(), 10u);
  EXPECT_EQ(j["ensemble"]["cycles"][9]["member_parameters"].size(), 20u);
  long ranked = 0;
  for (const auto& n : j["ensemble"]["rank_histogram_withheld"]) ranked += n.get<long>();
  EXPECT_EQ(j["ensemble"]["rank_histogram_withheld"].size(), 21u);
  EXPECT_GT(ranked, 0);
  std::ifstream twin_in(fs::temp_directory_path() / "seaice_ensemble_twin_known-forcing" /
                        "ensemble_twin.json");
  const auto t = nlohmann::json::parse(twin_in);
  EXPECT_EQ(t["parameters"][0]["key"], "physics.air_drag_coefficient");
  EXPECT_DOUBLE_EQ(t["parameters"][0]["truth"].get<double>(), kTruthDrag);
  EXPECT_DOUBLE_EQ(t["parameters"][0]["estimate"].get<double>(), last.parameter_mean[0]);
}

TEST(EnsembleTwin, WithAWindErrorItsSpreadCoversTheTruth) {
  double drag2 = 0.0, turning2 = 0.0;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const EnsembleTwinResult twin = runTwin(0.5, seed, "wind-" + std::to_string(seed));
    const EnsembleAnalysis& e = *twin.run.ensemble;
    const EnsembleCycle& last = e.cycles().back();
    const double drag = last.parameter_mean[0], turning = last.parameter_mean[1];
    EXPECT_NEAR(drag, kTruthDrag, 0.10 * kTruthDrag) << seed;
    EXPECT_NEAR(turning, kTruthTurning, 4.0) << seed;
    EXPECT_LT(std::abs(drag - kTruthDrag), 2.5 * last.parameter_sd[0]) << seed;
    EXPECT_LT(std::abs(turning - kTruthTurning), 2.5 * last.parameter_sd[1]) << seed;
    EXPECT_GE(e.spreadSkillRatio(false), 0.7) << seed;
    EXPECT_LE(e.spreadSkillRatio(false), 1.6) << seed;
    EXPECT_LT(twin.run.nudged_withheld.rms, 0.4 * twin.run.free_withheld.rms) << seed;
    drag2 += std::pow(drag / kTruthDrag - 1.0, 2) / 3.0;
    turning2 += std::pow(turning - kTruthTurning, 2) / 3.0;
  }
  EXPECT_LT(std::sqrt(drag2), 0.05);
  EXPECT_LT(std::sqrt(turning2), 2.5);
}

// The members' runs, the analysis and every draw do not depend on how many threads run the
// members: two ensembles of 6 members over 3 days (with perturbed initial thickness), on 1 and 2
// threads, agree bit for bit; and the members differ.
TEST(EnsembleAnalysis, DoesNotDependOnTheThreads) {
  const Scene scene =
      twinScene(0.5, {"scene.duration_days=3", "ensemble.thickness_sd_fraction=0.2"});
  const auto base = ModelInputs::load(scene);
  Model truth(withOverrides(scene, {{"physics.air_drag_coefficient", "0.0015"}}), base,
              ModelOptions{.threads = 1});
  ObservationSet observations =
      syntheticObservations(truth, 3.0 * 86400.0, SyntheticBuoySettings{}, ObservationErrors{});
  EnsembleSettings settings = EnsembleSettings::fromScene(scene);
  settings.members = 6;
  std::vector<std::vector<double>> parameters[2];
  std::vector<double> scores[2];
  for (int t = 0; t < 2; ++t) {
    EnsembleAnalysis ensemble(scene, observations, base, settings, 0.0, 3.0 * 86400.0, t + 1);
    Model mean(scene, ensemble.inputs(), ModelOptions{.threads = 1});
    for (int day = 0; day < 3; ++day) {
      ensemble.analyse(mean);
      mean.setPhysicsParameters(ensemble.meanParameters());
      mean.advanceTo((day + 1) * 86400.0);
    }
    for (const EnsembleCycle& c : ensemble.cycles()) {
      parameters[t].insert(parameters[t].end(), c.member_parameters.begin(),
                           c.member_parameters.end());
      scores[t].push_back(c.analysis_used.rmse);
      scores[t].push_back(c.forecast_used.spread);
    }
  }
  EXPECT_EQ(parameters[0], parameters[1]);
  EXPECT_EQ(scores[0], scores[1]);
  EXPECT_NE(parameters[0][0], parameters[0][1]);
}

// Fixes at irregular times (cycled_analysis.h (1')): the known-forcing twin over 10 days with the
// used buoys thinned to a fix every 1.5-3 days (irregular_fixes.h), 8 members. Without fix
// intervals (the default) no cycle has a used buoy and the parameters keep their prior mean;
// with intervals of up to 4 days every member carries a point from each interval's first fix and
// the filter holds C_a within 3% and alpha within 1 deg over the last four cycles, and halves the
// withheld forecast error; on 1 and 2 threads bit for bit.
TEST(EnsembleAnalysis, AnalysesFixesAtIrregularTimes) {
  constexpr int kIrregularDays = 10;
  const Scene scene = twinScene(0.0, {"scene.duration_days=" + std::to_string(kIrregularDays)});
  const auto base = ModelInputs::load(scene);
  Model truth(
      withOverrides(scene, {{"physics.air_drag_coefficient", std::to_string(kTruthDrag)},
                            {"physics.air_turning_angle_deg", std::to_string(kTruthTurning)}}),
      base, ModelOptions{.threads = 1});
  ObservationSet observations = syntheticObservations(truth, kIrregularDays * 86400.0,
                                                      SyntheticBuoySettings{}, ObservationErrors{});
  BuoySelection split;
  split.split_part = 1;
  split.split_parts = 2;
  applySelection(observations, split);
  testing::thinUsedToIrregularFixes(observations);
  const auto run = [&](double max_fix_interval_days, int threads) {
    EnsembleSettings settings = EnsembleSettings::fromScene(scene);
    settings.members = 8;
    settings.cycling.max_fix_interval = max_fix_interval_days * 86400.0;
    EnsembleAnalysis ensemble(scene, observations, base, settings, 0.0, kIrregularDays * 86400.0,
                              threads);
    Model mean(scene, ensemble.inputs(), ModelOptions{.threads = 1});
    for (int day = 0; day < kIrregularDays; ++day) {
      ensemble.analyse(mean);
      mean.setPhysicsParameters(ensemble.meanParameters());
      mean.advanceTo((day + 1) * 86400.0);
    }
    return ensemble.cycles();
  };
  const std::vector<EnsembleCycle> none = run(0.0, 2);
  for (const EnsembleCycle& c : none) {
    EXPECT_FALSE(c.analysed) << c.time;
    EXPECT_EQ(c.forecast_used.count, 0) << c.time;
  }
  // The parameters keep the prior ensemble's mean (the arithmetic mean of a lognormal C_a).
  EXPECT_DOUBLE_EQ(none.back().parameter_mean[0], none.front().parameter_forecast_mean[0]);
  EXPECT_DOUBLE_EQ(none.back().parameter_mean[1], none.front().parameter_forecast_mean[1]);
  const std::vector<EnsembleCycle> fixes = run(4.0, 2);
  long used = 0, analysed = 0;
  for (const EnsembleCycle& c : fixes) {
    used += c.forecast_used.count;
    analysed += c.analysed ? 1 : 0;
  }
  EXPECT_GT(used, 20);
  EXPECT_GE(analysed, 4);
  const EnsembleCycle& last = fixes.back();
  std::printf(
      "irregular fixes in the ensemble: %ld used intervals, %ld cycles analysed; C_a %.6f "
      "(truth %.4f), alpha %.2f deg (truth %.1f); withheld forecast RMSE %.4f -> %.4f\n",
      used, analysed, last.parameter_mean[0], kTruthDrag, last.parameter_mean[1], kTruthTurning,
      none.back().forecast_withheld.rmse, last.forecast_withheld.rmse);
  // Measured: C_a -0.3%, alpha +0.1 deg; the last four cycles within 1.4% and 0.6 deg.
  for (std::size_t c = fixes.size() - 4; c < fixes.size(); ++c) {
    EXPECT_NEAR(fixes[c].parameter_mean[0], kTruthDrag, 0.03 * kTruthDrag) << c;
    EXPECT_NEAR(fixes[c].parameter_mean[1], kTruthTurning, 1.0) << c;
  }
  EXPECT_LT(last.forecast_withheld.rmse, 0.5 * none.back().forecast_withheld.rmse);
  const std::vector<EnsembleCycle> one_thread = run(4.0, 1);
  ASSERT_EQ(one_thread.size(), fixes.size());
  for (std::size_t c = 0; c < fixes.size(); ++c) {
    EXPECT_EQ(one_thread[c].member_parameters, fixes[c].member_parameters) << c;
    EXPECT_EQ(one_thread[c].analysis_used.count, fixes[c].analysis_used.count) << c;
    if (fixes[c].analysed) {
      EXPECT_EQ(one_thread[c].analysis_used.rmse, fixes[c].analysis_used.rmse) << c;
    }
  }
}

// The adaptive inflation's bookkeeping: each forecast takes the value the previous cycle's
// innovations left, and a forecast whose new perturbations have lambda times the variance is wider
// than the same forecast without (the two ensembles are the same up to that cycle: same draws) by
// about sqrt(lambda): here the wind perturbation is white between cycles (tau_w 0.01 d, so the
// forecast's perturbation is all new), the only one (no current, no parameters), and the ice's
// response to it nearly linear. Members with a small wind spread (0.1 m/s) against a truth with
// another drag, and a fast inflation (sd 1), 6 members, 3 days.
TEST(EnsembleAnalysis, AdaptiveInflationWidensTheNextForecast) {
  const Scene scene = twinScene(
      0.1,
      {"scene.duration_days=3", "ensemble.parameters=", "assimilation.analysis_wind_days=0.01"});
  const auto base = ModelInputs::load(scene);
  Model truth(withOverrides(scene, {{"physics.air_drag_coefficient", "0.0015"}}), base,
              ModelOptions{.threads = 1});
  ObservationSet observations =
      syntheticObservations(truth, 3.0 * 86400.0, SyntheticBuoySettings{}, ObservationErrors{});
  std::vector<EnsembleCycle> cycles[2];
  for (int adaptive = 0; adaptive < 2; ++adaptive) {
    EnsembleSettings settings = EnsembleSettings::fromScene(scene);
    settings.members = 6;
    settings.adaptive_inflation = adaptive ? "global" : "off";
    settings.adaptive_inflation_sd = 1.0;
    EnsembleAnalysis ensemble(scene, observations, base, settings, 0.0, 3.0 * 86400.0, 2);
    Model mean(scene, ensemble.inputs(), ModelOptions{.threads = 1});
    for (int day = 0; day < 3; ++day) {
      ensemble.analyse(mean);
      mean.setPhysicsParameters(ensemble.meanParameters());
      mean.advanceTo((day + 1) * 86400.0);
    }
    cycles[adaptive] = ensemble.cycles();
  }
  ASSERT_EQ(cycles[1].size(), 3u);
  EXPECT_DOUBLE_EQ(cycles[1][0].inflation, 1.0);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(cycles[0][c].inflation, 1.0);
    EXPECT_TRUE(std::isfinite(cycles[1][c].inflation_observed));
    EXPECT_GE(cycles[1][c].inflation_updated, 1.0);
    if (c > 0) {
      EXPECT_DOUBLE_EQ(cycles[1][c].inflation, cycles[1][c - 1].inflation_updated);
    }
  }
  const double lambda = cycles[1][1].inflation;
  EXPECT_GT(lambda, 1.2);
  EXPECT_EQ(cycles[1][0].forecast_used.spread, cycles[0][0].forecast_used.spread);
  const double widening = cycles[1][1].forecast_used.spread / cycles[0][1].forecast_used.spread;
  std::printf("adaptive inflation %.3f widens the next forecast's spread %.3f times\n", lambda,
              widening);
  EXPECT_NEAR(widening, std::sqrt(lambda), 0.1 * (std::sqrt(lambda) - 1.0));
}

}  // namespace
}  // namespace seaice
