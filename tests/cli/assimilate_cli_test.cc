// End-to-end tests of `seaice assimilate`: one day of the pan-Arctic 2024 scene nudged toward
// half of the project's 6-hourly IABP subset (data/iabp-2024-6h) writes every output, and bad
// input (a missing buoys file, a bad --split, an unknown --set key) exits non-zero with a
// message naming the problem and leaves no assimilation.json.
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

const std::string kScene = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml";
const std::string kBuoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_assimilate_cli_" + name);
  fs::remove_all(p);
  return p;
}

// Runs from the source directory: the scene's data paths are relative to it.
std::string command(const std::string& args) {
  return "assimilate " + kScene + " " + args + " -q --threads 1";
}

TEST(AssimilateCli, OneDayWritesEveryOutput) {
  const fs::path out = scratch("good");
  const Result r =
      run(command("--buoys " + kBuoys + " --output " + out.string() + " --days 1 --split 1/2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"cells.nc", "summary.json", "scene.toml", "restart_2024-01-02T000000.nc", "observations.nc",
        "gridded_daily.nc", "assimilation.json", "free/cells.nc", "free/summary.json",
        "free/scene.toml", "free/restart_2024-01-02T000000.nc", "free/observations.nc"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << "left behind: " << entry.path();
  }
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_GT(j["observations"]["used_count"].get<int>(), 10);
  EXPECT_GT(j["observations"]["withheld_count"].get<int>(), 10);
  EXPECT_EQ(j["observations"]["split"], "1/2");
  EXPECT_EQ(j["daily"].size(), 1u);
  EXPECT_GT(j["innovations"]["free"]["withheld"]["count"].get<int>(), 5);
  EXPECT_TRUE(j["settings"].contains("assimilation.time_scale_hours"));
  // The nudged scene is written with its [assimilation] settings.
  std::ifstream scene(out / "scene.toml");
  const std::string text((std::istreambuf_iterator<char>(scene)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("[assimilation]"), std::string::npos);
}

TEST(AssimilateCli, MissingBuoysFileIsRefused) {
  const fs::path out = scratch("missing");
  const Result r =
      run(command("--buoys /nonexistent/buoys.csv --output " + out.string() + " --days 1"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/buoys.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "assimilation.json"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(AssimilateCli, BadSplitIsRefused) {
  const fs::path out = scratch("split");
  const Result r =
      run(command("--buoys " + kBuoys + " --output " + out.string() + " --days 1 --split 3/2"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("3/2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(AssimilateCli, UnknownSetKeyIsRefused) {
  const fs::path out = scratch("set");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 1 --set assimilation.radius=300"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("assimilation.radius"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
