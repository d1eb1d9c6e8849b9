// End-to-end tests of the ensemble filter's commands: `seaice assimilate --method letkf` on two
// days of the pan-Arctic 2024 scene with the project's 6-hourly IABP subset writes the ensemble's
// diagnostics and its mean and sd of every gridded field; `seaice reanalysis --method letkf`
// cross-validates it; `seaice ensemble-twin` writes its twin; bad combinations are refused with
// exit 2 and a message naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_shell.h"
#include "seaice/model/io/netcdf_file.h"

namespace {

namespace fs = std::filesystem;

using Result = seaice::testing::ShellResult;

Result run(const std::string& args) { return seaice::testing::seaice(args); }

const std::string kScene = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml";
const std::string kBuoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_ensemble_cli_" + name);
  fs::remove_all(p);
  return p;
}

TEST(EnsembleCli, AssimilateWritesTheEnsembleAndItsGriddedSpread) {
  const fs::path out = scratch("assimilate");
  const Result r = run("assimilate " + kScene + " --buoys " + kBuoys + " --output " + out.string() +
                       " --days 2 --split 1/2 --method letkf --members 4 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "letkf");
  EXPECT_EQ(j["ensemble"]["members"].get<int>(), 4);
  ASSERT_EQ(j["ensemble"]["cycles"].size(), 2u);
  for (const auto& cycle : j["ensemble"]["cycles"]) {
    EXPECT_TRUE(cycle["analysed"].get<bool>());
    EXPECT_GT(cycle["forecast"]["used"]["count"].get<int>(), 3);
    EXPECT_GT(cycle["forecast"]["used"]["spread_m_per_s"].get<double>(), 0.0);
    EXPECT_EQ(cycle["member_parameters"].size(), 4u);
  }
  // Two days are inside the 3-day spin-up: no spread-skill ratio yet (null), said so.
  EXPECT_TRUE(j["ensemble"]["spread_skill_ratio_withheld"].is_null());
  EXPECT_TRUE(fs::exists(out / "free" / "cells.nc"));
  // gridded_daily.nc: the ensemble's mean and sd of every field where the mean run has one.
  const seaice::netcdf::File grid((out / "gridded_daily.nc").string(), seaice::netcdf::Mode::kRead);
  const auto u = grid.requireVariable("u").read<double>();
  const auto sd = grid.requireVariable("u_ensemble_sd").read<double>();
  const auto h_sd = grid.requireVariable("thickness_ensemble_sd").read<double>();
  for (const char* field : {"v", "divergence", "shear", "vorticity", "compactness"}) {
    EXPECT_TRUE(grid.variable(std::string(field) + "_ensemble_mean")) << field;
  }
  ASSERT_EQ(sd.size(), u.size());
  long spread = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (sd[k] > 1e30) continue;
    EXPECT_GE(sd[k], 0.0);
    EXPECT_LT(sd[k], 0.5);
    EXPECT_LT(h_sd[k], 5.0);
    if (sd[k] > 1e-4) ++spread;
  }
  EXPECT_GT(spread, 100);  // the members differ
}

TEST(EnsembleCli, ReanalysisCrossValidatesTheEnsemble) {
  const fs::path out = scratch("reanalysis");
  const Result r = run("reanalysis " + kScene + " --buoys " + kBuoys + " --output " + out.string() +
                       " --days 1 --folds 2 --region-folds 0 --method letkf --members 3 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "reanalysis.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "letkf");
  ASSERT_EQ(j["folds"].size(), 2u);
  for (const char* f :
       {"assimilation.json", "folds/1/assimilation.json", "folds/2/assimilation.json"}) {
    std::ifstream fold_in(out / f);
    const auto fold = nlohmann::json::parse(fold_in);
    EXPECT_EQ(fold["ensemble"]["members"].get<int>(), 3) << f;
  }
}

TEST(EnsembleCli, TwinWritesTruthAndEstimate) {
  const fs::path out = scratch("twin");
  const Result r = run("ensemble-twin " + std::string(SEAICE_SOURCE_DIR) +
                       "/experiments/scenes/twin-box.toml --output " + out.string() +
                       " --days 2 --members 4 --truth physics.air_drag_coefficient=0.0015"
                       " --truth-seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "ensemble_twin.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["parameters"][0]["key"], "physics.air_drag_coefficient");
  EXPECT_DOUBLE_EQ(j["parameters"][0]["truth"].get<double>(), 0.0015);
  EXPECT_DOUBLE_EQ(j["parameters"][1]["truth"].get<double>(), 30.0);  // not in --truth
  EXPECT_GT(j["truth_forcing_error"]["wind_sd_m_per_s"].get<double>(), 0.0);
  EXPECT_TRUE(std::isfinite(j["parameters"][0]["estimate"].get<double>()));
}

// The members across two MPI ranks give the serial run's ensemble and mean run bit for bit; only
// rank 0's directory remains.
TEST(EnsembleCli, TwoRanksGiveTheSerialEnsemble) {
  const std::string args = "assimilate " + kScene + " --buoys " + kBuoys +
                           " --days 2 --split 1/2 --method letkf --members 4 -q --threads 1";
  const fs::path serial = scratch("serial"), ranks = scratch("ranks");
  const Result one = run(args + " --output " + serial.string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const Result two = seaice::testing::seaiceOnRanks(2, args + " --output " + ranks.string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto ensemble = [](const fs::path& dir) {
    std::ifstream in(dir / "assimilation.json");
    nlohmann::json e = nlohmann::json::parse(in)["ensemble"];
    for (auto& cycle : e["cycles"]) cycle.erase("wall_seconds");
    return e;
  };
  EXPECT_EQ(ensemble(serial), ensemble(ranks));
  const auto bytes = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(serial / "cells.nc"), bytes(ranks / "cells.nc"));
  EXPECT_FALSE(fs::exists(ranks / ".rank-1"));
}

TEST(EnsembleCli, BadCombinationsAreRefused) {
  const std::string buoys = " --buoys " + kBuoys + " --days 1 -q";
  for (const auto& [args, names] : std::vector<std::pair<std::string, std::string>>{
           {"assimilate " + kScene + buoys + " --method letkf --members 1", "--members"},
           {"assimilate " + kScene + buoys + " --members 4", "--members"},
           {"assimilate " + kScene + buoys + " --method kalman", "--method"},
           {"reanalysis " + kScene + buoys + " --method letkf --mode smoother", "smoother"},
           {"assimilate " + kScene + buoys +
                " --method letkf --set ensemble.parameters=\"physics.rheology\"",
            "physics.rheology"}}) {
    const fs::path out = scratch("bad");
    const Result r = run(args + " --output " + out.string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out / "assimilation.json"));
    EXPECT_FALSE(fs::exists(out / "reanalysis.json"));
  }
}

}  // namespace
