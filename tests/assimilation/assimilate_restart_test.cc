// `seaice assimilate --restart` (assimilate.h, AssimilateOptions::restart_file): a nudged run of 2
// days equals 1 day, then a continuation from that run's restart files for 1 more day, bit for
// bit: the final restart states of the nudged and of the free run (every cell's position,
// velocity, area, volume, the counters), and the second day's innovation statistics in
// assimilation.json. Bit-identical is the right tolerance: the model's restart continues bit for
// bit (restart_test.cc) and the nudging is a function of the time, the cells and the observations
// only (no state of its own), so nothing may round differently. On the Hunke (2001) box with
// synthetic buoys from a truth with twice the model's air drag (as nudging_twin_test.cc), the
// nudging active throughout. Also: the position relaxation (TRAM), which follows passive points
// that a restart file does not hold, is refused with --restart, naming the key; a missing restart
// file is refused naming the flag.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../model/state_checks.h"
#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/io/restart.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

Scene boxScene(const std::vector<std::string>& more) {
  std::vector<std::string> keys = {"numerics.initial_spacing_km=80", "numerics.coast_spacing_km=40",
                                   "numerics.sph_length_km=120", "numerics.smoothing_length_km=80",
                                   "scene.duration_days=2"};
  keys.insert(keys.end(), more.begin(), more.end());
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/hunke2001-box.toml", keys);
}

const std::vector<std::string> kModel = {"physics.air_drag_coefficient=0.0006",
                                         "assimilation.time_scale_hours=0.25"};

ObservationSet observations() {
  Model truth(boxScene({"physics.air_drag_coefficient=0.0012"}), ModelOptions{.threads = 1});
  // 3 days: the velocity window (24 h centred) needs fixes half a day past the run's end.
  ObservationSet set =
      syntheticObservations(truth, 3 * 86400.0, SyntheticBuoySettings{}, ObservationErrors{});
  BuoySelection split;
  split.split_part = 1;
  split.split_parts = 2;
  applySelection(set, split);
  return set;
}

AssimilateOptions options(const std::string& name, double days) {
  AssimilateOptions o;
  o.output = (fs::temp_directory_path() / ("seaice_assimilate_restart_" + name)).string();
  fs::remove_all(o.output);
  o.days = days;
  o.threads = 1;
  o.selection.split_part = 1;
  o.selection.split_parts = 2;
  return o;
}

// The single restart file of `dir` at the latest time.
std::string lastRestart(const fs::path& dir) {
  std::string last;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("restart_", 0) == 0 && entry.path().extension() == ".nc") {
      if (last.empty() || entry.path().string() > last) last = entry.path().string();
    }
  }
  return last;
}

// The two restart files' states, every member bit for bit (tests/model/state_checks.h).
void expectSameState(const std::string& a_path, const std::string& b_path) {
  const RestartState a = readRestart(a_path), b = readRestart(b_path);
  testing_support::expectSameState(a, b);
  testing_support::expectSameBits(a.next_output_time, b.next_output_time, "next_output_time");
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(AssimilateRestart, TwoDaysEqualOneDayThenARestartForOneMore) {
  const ObservationSet obs = observations();
  const Scene scene = boxScene(kModel);
  const AssimilateOptions whole = options("whole", 2.0);
  const AssimilationResult a = runAssimilation(scene, obs, whole);
  const AssimilateOptions first = options("first", 1.0);
  runAssimilation(scene, obs, first);
  AssimilateOptions second = options("second", 1.0);
  second.restart_file = lastRestart(first.output);
  ASSERT_FALSE(second.restart_file.empty());
  const AssimilationResult c = runAssimilation(scene, obs, second);

  // The nudging did something over the second day: the nudged and free runs differ there.
  EXPECT_GT(a.free_withheld.rms, a.nudged_withheld.rms);
  expectSameState(lastRestart(whole.output), lastRestart(second.output));
  expectSameState(lastRestart(fs::path(whole.output) / "free"),
                  lastRestart(fs::path(second.output) / "free"));

  // The second day's innovation statistics, the same numbers.
  const auto ja = readJson(fs::path(whole.output) / "assimilation.json");
  const auto jc = readJson(fs::path(second.output) / "assimilation.json");
  ASSERT_EQ(ja["daily"].size(), 2u);
  ASSERT_EQ(jc["daily"].size(), 1u);
  EXPECT_EQ(ja["daily"][1]["day"], jc["daily"][0]["day"]);
  for (const char* run : {"free", "nudged"}) {
    for (const char* group : {"used", "withheld"}) {
      const auto& x = ja["daily"][1][run][group];
      const auto& y = jc["daily"][0][run][group];
      EXPECT_GT(x["count"].get<long>(), 0) << run << " " << group;
      EXPECT_EQ(x["count"], y["count"]) << run << " " << group;
      EXPECT_EQ(x["rms_m_per_s"].get<double>(), y["rms_m_per_s"].get<double>())
          << run << " " << group;
    }
  }
  EXPECT_EQ(jc["start"], ja["daily"][1]["day"].get<std::string>() + "T00:00:00");
  EXPECT_EQ(jc["restart"]["nudged"].get<std::string>(), second.restart_file);
  EXPECT_EQ(jc["restart"]["free"].get<std::string>(),
            (fs::path(first.output) / "free" / fs::path(second.restart_file).filename()).string());
  EXPECT_EQ(c.used, a.used);
}

TEST(AssimilateRestart, PositionRelaxationAndMissingFilesAreRefused) {
  const ObservationSet obs = observations();
  const AssimilateOptions first = options("tram_first", 1.0);
  runAssimilation(boxScene(kModel), obs, first);
  AssimilateOptions second = options("tram_second", 1.0);
  second.restart_file = lastRestart(first.output);
  std::vector<std::string> tram = kModel;
  tram.push_back("assimilation.position_relaxation=true");
  try {
    runAssimilation(boxScene(tram), obs, second);
    ADD_FAILURE() << "TRAM with --restart was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("assimilation.position_relaxation"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(second.output) / "assimilation.json"));
  AssimilateOptions missing = options("missing", 1.0);
  missing.restart_file = "/nonexistent/restart_x.nc";
  std::string error;
  EXPECT_FALSE(missing.IsValid(&error));
  EXPECT_NE(error.find("--restart /nonexistent/restart_x.nc"), std::string::npos) << error;
  missing.restart_file.clear();
  missing.free_restart_file = second.restart_file;
  EXPECT_FALSE(missing.IsValid(&error));
  EXPECT_NE(error.find("--free-restart needs --restart"), std::string::npos) << error;
}

}  // namespace
}  // namespace seaice
