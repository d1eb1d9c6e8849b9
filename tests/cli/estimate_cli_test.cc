// End-to-end tests of `seaice estimate` and `seaice twin`: bad input (an unknown or not estimable
// parameter, no buoys in the window) exits non-zero with a message naming it and leaves no
// estimate.json / twin.json; a short twin writes twin.json with the keys.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

TEST(EstimateCli, UnknownParameterIsRefusedByName) {
  const fs::path out = scratch("unknown");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag --days 1 --output " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'physics.air_drag'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
}

TEST(EstimateCli, NotEstimableParameterIsRefusedByName) {
  const fs::path out = scratch("not_estimable");
  const Result r = run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
                       " --params physics.air_drag_coefficient,physics.ice_density_kg_per_m3" +
                       " --days 1 --output " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'physics.ice_density_kg_per_m3' is not an estimable parameter"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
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
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no parameters to estimate"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
}

TEST(EstimateCli, BadCorrectionExtentIsRefused) {
  const fs::path out = scratch("bad_extent");
  const Result r =
      run("estimate " + scenePath("arctic-2024.toml") + " --buoys " + buoys() +
          " --current-correction --correction-extent-km 0,100,5 --days 1 --output " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("x_min,x_max,y_min,y_max"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "estimate.json"));
}

TEST(TwinCli, NotEstimableParameterIsRefused) {
  const fs::path out = scratch("twin_bad");
  const Result r = run("twin " + scenePath("twin-box.toml") +
                       " --params physics.ice_density_kg_per_m3 --days 1 --output " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("physics.ice_density_kg_per_m3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "twin.json"));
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
                          "singular_values", "correlation", "nudging"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_FALSE(fs::exists(out / "twin.json.tmp"));
}

}  // namespace
