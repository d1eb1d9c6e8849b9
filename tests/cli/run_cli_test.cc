// End-to-end tests of `seaice run`: outputs of a good run, and refusal of bad scene input with a
// message naming the key, a non-zero exit and no summary.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_shell.h"
#include "seaice/model/scene/scene.h"

namespace {

namespace fs = std::filesystem;

using Result = seaice::testing::ShellResult;

Result run(const std::string& args) { return seaice::testing::seaice(args); }

std::string scene() {
  return std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/free-drift.toml";
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_cli_" + name);
  fs::remove_all(p);
  return p;
}

TEST(RunCli, GoodRunWritesEveryOutput) {
  const fs::path out = scratch("good");
  const Result r = run("run " + scene() + " --output " + out.string() + " --days 1 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"cells.nc", "summary.json", "scene.toml", "restart_2024-01-02T000000.nc"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << "left behind: " << entry.path();
  }
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key :
       {"scene", "model_days", "full_steps", "substeps_accepted", "substeps_rejected",
        "rhs_evaluations", "wall_seconds", "cells_start", "cells_end", "coast_cells",
        "ice_volume_start_m3", "ice_volume_end_m3", "volume_budget", "max_speed_m_per_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(j["model_days"].get<double>(), 1.0);
  EXPECT_EQ(j["full_steps"].get<int>(), 2);
  EXPECT_EQ(j["cells_start"].get<int>(), 400);
  // The resolved scene reproduces the run: it parses, holds every default, and resolves to itself.
  const seaice::Scene resolved = seaice::loadScene((out / "scene.toml").string());
  EXPECT_EQ(resolved.physics.water_drag_coefficient, 0.0055);
  EXPECT_EQ(resolved.numerics.kernel, "gaussian");
  EXPECT_EQ(resolved.info.name, "free-drift");
  EXPECT_EQ(seaice::loadScene(scene()).resolved_toml, resolved.resolved_toml);
  fs::remove_all(out);
}

TEST(RunCli, SetOverridesAKey) {
  const fs::path out = scratch("set");
  const Result r =
      run("run " + scene() + " --output " + out.string() +
          " --days 0.5 -q --set forcing.wind.u_m_per_s=12 --set numerics.kernel=wendland-c2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const seaice::Scene resolved = seaice::loadScene((out / "scene.toml").string());
  EXPECT_EQ(resolved.wind.u, 12.0);
  EXPECT_EQ(resolved.numerics.kernel, "wendland-c2");
  fs::remove_all(out);
}

// --threads reaches the model (a model option, reported in summary.json).
TEST(RunCli, ThreadsOptionReachesTheModel) {
  const fs::path out = scratch("threads");
  const Result r =
      run("run " + scene() + " --output " + out.string() + " --days 0.5 -q --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in)["threads"].get<int>(), 2);
  fs::remove_all(out);
}

struct BadInput {
  const char* name;
  std::string args;   // after the scene
  std::string named;  // what the message must name
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

class RunCliRefuses : public ::testing::TestWithParam<BadInput> {};

TEST_P(RunCliRefuses, WithANamedErrorAndNoSummary) {
  const fs::path out = scratch(GetParam().name);
  const Result r = run("run " + scene() + " --output " + out.string() + " " + GetParam().args);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(GetParam().named), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "cells.nc"));
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(
    Issue, RunCliRefuses,
    ::testing::Values(
        BadInput{"unknown_key", "--set physics.no_such_thing=1", "physics.no_such_thing"},
        BadInput{"wrong_type", "--set numerics.neighbours=\\\"many\\\"", "numerics.neighbours"},
        BadInput{"out_of_range", "--set physics.water_drag_coefficient=5",
                 "physics.water_drag_coefficient"},
        BadInput{"unknown_choice", "--set numerics.integrator=euler", "numerics.integrator"},
        BadInput{"bad_date", "--set scene.start_date=2024-13-01", "scene.start_date"},
        BadInput{"missing_restart", "--restart /nonexistent/restart.nc", "/nonexistent/restart.nc"},
        BadInput{"days_off_the_full_step_grid", "--days 0.3", "numerics.full_step_days"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RunCli, MissingSceneFileIsNamed) {
  const fs::path out = scratch("missing");
  const Result r = run("run /nonexistent/scene.toml --output " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/scene.toml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(RunCli, SyntaxErrorNamesTheLine) {
  const fs::path dir = scratch("syntax");
  fs::create_directories(dir);
  std::ofstream(dir / "bad.toml") << "[scene]\nname = \"x\"\nduration_days = = 3\n";
  const Result r =
      run("run " + (dir / "bad.toml").string() + " --output " + (dir / "out").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("line 3"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// --split K/N scores complementary halves: the buoy-days of 1/2 and 2/2 add up to the unsplit
// run's, and each half names the other's buoys as excluded by request (qc.json).
TEST(ValidateCli, SplitHalvesAreComplementary) {
  const fs::path out = scratch("validate_split");
  const std::string arctic =
      std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml";
  const std::string buoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";
  ASSERT_EQ(run("run " + arctic + " --days 2 -q --output " + (out / "run").string()).exit_code, 0);
  auto read = [&](const std::string& name, const char* file) {
    std::ifstream in(out / name / file);
    return nlohmann::json::parse(in);
  };
  auto validate = [&](const std::string& name, const std::string& extra) {
    const Result r = run("validate --run " + (out / "run").string() + " --buoys " + buoys +
                         " --output " + (out / name).string() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read(name, "metrics.json");
  };
  const auto all = validate("all", "");
  const auto first = validate("first", " --split 1/2");
  const auto second = validate("second", " --split 2/2");
  auto count = [](const nlohmann::json& j) { return j["model"]["n_observations"].get<int>(); };
  EXPECT_GT(count(first), 0);
  EXPECT_GT(count(second), 0);
  EXPECT_EQ(count(first) + count(second), count(all));
  const auto excluded_first =
      read("first", "qc.json")["excluded_by_request"].get<std::vector<std::string>>();
  const auto excluded_second =
      read("second", "qc.json")["excluded_by_request"].get<std::vector<std::string>>();
  EXPECT_FALSE(excluded_first.empty());
  for (const auto& id : excluded_first) {
    EXPECT_EQ(std::count(excluded_second.begin(), excluded_second.end(), id), 0) << id;
  }
  const Result bad = run("validate --run " + (out / "run").string() + " --buoys " + buoys +
                         " --output " + (out / "bad").string() + " --split 3/2");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--split '3/2'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out / "bad" / "metrics.json"));
  fs::remove_all(out);
}

TEST(ValidateCli, UnknownModelVelocityIsRefusedByName) {
  const fs::path out = scratch("validate_velocity");
  const Result r = run("validate --run /nonexistent --buoys /nonexistent --output " + out.string() +
                       " --model-velocity daily-mean");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--model-velocity"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
}

}  // namespace
