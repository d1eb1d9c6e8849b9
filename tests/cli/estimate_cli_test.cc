// End-to-end tests of `seaice estimate` and `seaice twin`: bad input (an unknown or not estimable
// parameter, no buoys in the window) exits non-zero with a message naming it and leaves no
// estimate.json / twin.json; a short twin writes twin.json with the keys; the current
// correction's settings are scene keys (listed, range-checked, the flags their overrides); a twin
// with a truth current the estimator does not see recovers it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_shell.h"

namespace {

namespace fs = std::filesystem;

using Result = seaice::testing::ShellResult;

Result run(const std::string& args) { return seaice::testing::seaice(args); }

std::string scenePath(const std::string& name) {
  return std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/" + name;
}
std::string buoys() { return std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h"; }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_cli_estimate_" + name);
  fs::remove_all(p);
  return p;
}

// A refusal before anything runs: exit 2, the message names `what`, and `written` (the command's
// result file) does not exist.
void expectRefused(const Result& r, const std::string& what, const fs::path& written) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(written)) << written;
}

TEST(EstimateCli, UnknownParameterIsRefusedByName) {
  const fs::path out = scratch("unknown");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag --days 1 --output " + out.string());
  expectRefused(r, "'physics.air_drag'", out / "estimate.json");
}

TEST(EstimateCli, NegativeBootstrapIsRefusedByName) {
  const fs::path out = scratch("bad_bootstrap");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag_coefficient --bootstrap -5 --days 1 --output " +
                       out.string());
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--bootstrap"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
}

TEST(EstimateCli, NotEstimableParameterIsRefusedByName) {
  const fs::path out = scratch("not_estimable");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag_coefficient,physics.ice_density_kg_per_m3" +
                       " --days 1 --output " + out.string());
  expectRefused(r, "'physics.ice_density_kg_per_m3' is not an estimable parameter",
                out / "estimate.json");
}

TEST(EstimateCli, NoBuoysInTheWindowIsRefused) {
  // The 2024 buoys and a run in 2023.
  const fs::path out = scratch("no_buoys");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag_coefficient --days 1 --output " + out.string() +
                       " --set 'scene.start_date=\"2023-01-01\"'");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no buoy"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
}

TEST(EstimateCli, NothingToEstimateIsRefused) {
  // Neither --params nor --current-correction.
  const fs::path out = scratch("nothing");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --days 1 --output " + out.string());
  expectRefused(r, "no parameters to estimate", out / "estimate.json");
}

TEST(EstimateCli, BadCorrectionExtentIsRefused) {
  const fs::path out = scratch("bad_extent");
  const Result r =
      run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
          " --current-correction --correction-extent-km 0,100,5 --days 1 --output " + out.string());
  expectRefused(r, "x_min,x_max,y_min,y_max", out / "estimate.json");
}

TEST(TwinCli, NotEstimableParameterIsRefused) {
  const fs::path out = scratch("twin_bad");
  const Result r = run("twin " + scenePath("twin-box.toml") +
                       " --params physics.ice_density_kg_per_m3 --days 1 --output " + out.string());
  expectRefused(r, "physics.ice_density_kg_per_m3", out / "twin.json");
}

// A key of --params without a --start value would start at its truth (the estimate then looks
// better than it is): refused, naming the key, before anything runs.
TEST(TwinCli, AParameterWithoutAStartIsRefusedNamingIt) {
  const fs::path out = scratch("twin_no_start");
  const Result r =
      run("twin " + scenePath("twin-box.toml") + " --truth physics.air_drag_coefficient=0.0015" +
          " --start physics.air_drag_coefficient=0.001" +
          " --params physics.air_drag_coefficient,physics.ice_strength_pstar" +
          " --days 1 --window-days 1 --output " + out.string());
  expectRefused(r, "physics.ice_strength_pstar has no value in --start", out / "twin.json");
}

// With --prior, a truth at the key's default is the prior's centre: twin.json says so.
TEST(TwinCli, APriorCentredOnTheTruthIsNamed) {
  const fs::path out = scratch("twin_prior");
  const Result r =
      run("twin " + scenePath("twin-box.toml") + " --start physics.air_drag_coefficient=0.00084" +
          " --params physics.air_drag_coefficient --prior --days 1 --window-days 1" +
          " --bootstrap 0 --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "twin.json");
  const auto j = nlohmann::json::parse(in);
  bool named = false;
  for (const auto& w : j["uncertainty"]["warnings"]) {
    named |= w.get<std::string>().find("the prior is centred on the truth") != std::string::npos;
  }
  EXPECT_TRUE(named) << j["uncertainty"]["warnings"].dump();
}

TEST(TwinCli, ShortTwinWritesTwinJson) {
  const fs::path out = scratch("twin_good");
  const Result r =
      run("twin " + scenePath("twin-box.toml") + " --truth physics.air_drag_coefficient=0.0012" +
          " --start physics.air_drag_coefficient=0.00084" +
          " --params physics.air_drag_coefficient --days 1 --window-days 1" +
          " --threads 2 --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "twin.json");
  const auto j = nlohmann::json::parse(in);
  const auto& p = j["parameters"]["physics.air_drag_coefficient"];
  EXPECT_EQ(p["truth"].get<double>(), 0.0012);
  EXPECT_EQ(p["start"].get<double>(), 0.00084);
  EXPECT_NEAR(p["estimate"].get<double>(), 0.0012, 0.03 * 0.0012);
  EXPECT_GT(p["std_error"].get<double>(), 0.0);
  for (const char* key : {"cost_initial", "cost_final", "iterations", "converged",
                          "singular_values", "correlation", "nudging", "uncertainty"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_GT(p["std_error_clustered"].get<double>(), 0.0);
  EXPECT_GT(p["bootstrap_std_error"].get<double>(), 0.0);
  EXPECT_EQ(j["uncertainty"]["bootstrap_replicates"].get<int>() +
                j["uncertainty"]["bootstrap_failed"].get<int>(),
            2000);
  EXPECT_TRUE(j["uncertainty"]["warnings"].is_array());
  EXPECT_FALSE(fs::exists(out / "twin.json.tmp"));
}

TEST(EstimateCli, CorrectionSettingsAreSceneKeysWithRangeChecks) {
  const Result keys = run("scene-keys");
  ASSERT_EQ(keys.exit_code, 0) << keys.output;
  for (const char* key :
       {"assimilation.correction_spacing_km", "assimilation.correction_width_factor",
        "assimilation.correction_sd_m_per_s", "assimilation.correction_difference_sd_m_per_s",
        "assimilation.correction_x_min_km", "assimilation.correction_y_max_km"}) {
    EXPECT_NE(keys.output.find(key), std::string::npos) << key;
  }
  // Out of range by --set, and by a flag (applied as the same key), refused naming the key.
  const fs::path out = scratch("bad_spacing");
  for (const std::string& option : {std::string("--set assimilation.correction_width_factor=0"),
                                    std::string("--correction-spacing-km 20000")}) {
    const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                         " --current-correction " + option + " --days 1 --output " + out.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(option.find("width") != std::string::npos
                                ? "assimilation.correction_width_factor"
                                : "assimilation.correction_spacing_km"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(out / "estimate.json"));
  }
  // An inverted box, refused naming the keys.
  const Result inverted =
      run("twin " + scenePath("twin-box.toml") + " --current-correction" +
          " --correction-extent-km 800,100,0,1000 --days 1 --output " + out.string());
  expectRefused(inverted, "assimilation.correction_x_max_km", out / "twin.json");
}

TEST(TwinCli, EnsembleWithoutParametersIsRefused) {
  const fs::path out = scratch("ensemble_no_params");
  const Result r = run("twin " + scenePath("twin-box.toml") +
                       " --current-correction --ensemble 2 --days 1 --output " + out.string());
  expectRefused(r, "--ensemble needs --params", out / "twin.json");
}

TEST(TwinCli, BadTruthCurrentIsRefused) {
  const fs::path out = scratch("bad_truth_current");
  for (const std::string value : {"0.05", "0.05,x", "2,0"}) {
    const Result r =
        run("twin " + scenePath("twin-box.toml") + " --current-correction --truth-current " +
            value + " --days 1 --output " + out.string());
    EXPECT_EQ(r.exit_code, 2) << value << "\n" << r.output;
    EXPECT_NE(r.output.find("--truth-current"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "twin.json"));
  }
}

// The twin of the current correction from the command line: the truth run has a uniform current of
// (0.05, -0.03) m/s that neither the estimation's model nor its start knows (the scene has none);
// RGPS-like points every 3 days, one 3-day window; a 2 x 2 grid on the domain's corners
// (--correction-spacing-km 1000) with R = 2 S (correction_width_factor 2). A uniform field is
// outside the span of Gaussians, so the nodes (the box's corners, 100+ km from any point) carry
// a representation error; the mean field over the observed points is what the data constrain.
// Measured (load 6.6): mean (0.04984, -0.02996) m/s, -0.79 and +0.18 standard errors (0.0002 m/s);
// nodes 5.5% off in RMS; 10 iterations, 76 runs, 14.5 s.
TEST(TwinCli, CurrentTwinRecoversATruthCurrentTheEstimatorDoesNotSee) {
  const fs::path out = scratch("twin_current");
  const Result r = run(
      "twin " + scenePath("twin-box.toml") + " --current-correction --truth-current 0.05,-0.03" +
      " --correction-spacing-km 1000 --set assimilation.correction_width_factor=2" +
      " --rgps --days 3 --window-days 3 --threads 2 --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "twin.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["settings"]["truth_current"].get<std::string>(), "uniform");
  // The estimator's start does not see the current: its misfit is far above the noise.
  const double residuals = j["residuals"].get<double>();
  EXPECT_GT(j["data_cost_initial"].get<double>() / residuals, 10.0);
  EXPECT_LT(j["data_cost_final"].get<double>() / residuals, 1.0);  // chi^2 / 2m; noise: 0.5
  const auto& grid = j["current_correction"]["grid"];
  EXPECT_EQ(grid["nx"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(grid["radius_m"].get<double>(), 2.0e6);
  const auto& twin = j["current_correction"]["twin"];
  const auto& mean = twin["mean_over_points"];
  EXPECT_NEAR(mean["truth_u_m_per_s"].get<double>(), 0.05, 1e-12);  // a mean of 0.05s
  for (const char* c : {"u", "v"}) {
    const double truth = mean[std::string("truth_") + c + "_m_per_s"].get<double>();
    const double estimate = mean[std::string(c) + "_m_per_s"].get<double>();
    const double sd = mean[std::string(c) + "_std_error_m_per_s"].get<double>();
    EXPECT_NEAR(estimate, truth, 0.02 * std::abs(truth)) << c;  // within 2%
    EXPECT_GT(sd, 0.0) << c;
    EXPECT_LT(std::abs(estimate - truth), 2.0 * sd) << c;  // the truth inside 2 standard errors
  }
  // At the nodes: within 10% (measured 5.5%), the representation error of a uniform field.
  EXPECT_LT(twin["error_rms_at_nodes_m_per_s"].get<double>(),
            0.1 * twin["truth_rms_at_nodes_m_per_s"].get<double>());
}

// The noise ensemble: 5 more realisations of the synthetic buoys' noise (seeds + 1..5), each
// estimated from the same start. The members must differ (the seeds reach the noise), their mean
// recover the truth, and their spread be of the size of the formal standard error (the model is
// perfect and the noise what the whitening states, so the two measure the same sampling error;
// with 6 realisations a sample sd is within a factor 0.5-1.6 of the true one at 95%, hence the
// bounds 1/3 and 3). Measured: see docs/estimation.md (ensemble).
TEST(TwinCli, NoiseEnsembleSpreadMatchesTheStandardError) {
  const fs::path out = scratch("twin_ensemble");
  const Result r =
      run("twin " + scenePath("twin-box.toml") + " --truth physics.air_drag_coefficient=0.0012" +
          " --start physics.air_drag_coefficient=0.00084" +
          " --params physics.air_drag_coefficient --days 1 --window-days 1 --ensemble 5" +
          " --threads 2 --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "twin.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["ensemble"]["realisations"].get<int>(), 6);
  const auto& p = j["parameters"]["physics.air_drag_coefficient"];
  const auto members = p["ensemble_estimates"].get<std::vector<double>>();
  ASSERT_EQ(members.size(), 6u);
  EXPECT_EQ(members[0], p["estimate"].get<double>());
  for (std::size_t k = 1; k < members.size(); ++k) EXPECT_NE(members[k], members[k - 1]) << k;
  EXPECT_NEAR(p["ensemble_mean"].get<double>(), 0.0012, 0.03 * 0.0012);
  const double ratio = p["ensemble_std_over_std_error"].get<double>();
  EXPECT_GT(ratio, 1.0 / 3.0);
  EXPECT_LT(ratio, 3.0);
  // The errors clustered by buoy measure the same sampling error here (same bounds).
  const double clustered_ratio = p["ensemble_std_over_std_error_clustered"].get<double>();
  EXPECT_GT(clustered_ratio, 1.0 / 3.0);
  EXPECT_LT(clustered_ratio, 3.0);
  EXPECT_GT(p["std_error_clustered"].get<double>(), 0.0);
  std::cout << "ensemble: mean " << p["ensemble_mean"] << " sd " << p["ensemble_std"] << " formal "
            << p["std_error"] << " ratio " << ratio << ", clustered "
            << p["ensemble_mean_std_error_clustered"] << " ratio " << clustered_ratio << "\n";
}

}  // namespace
