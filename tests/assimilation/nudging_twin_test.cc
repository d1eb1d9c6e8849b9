// A small identical-twin test of the nudging (assimilate.h) on the Hunke (2001) box at 80 km:
// walls on all sides, a rotating wind that drives the ice against them (rheology active). The
// truth has the air drag coefficient 0.0012, the model 0.0006: half the wind stress. Synthetic
// buoys from the truth (a 150 km lattice, hourly fixes with 250 m noise, fixed seed) are split
// 1/2 by id; nudging toward one half must cut the daily-velocity RMS at the other half by at least
// 30% against the free model over the same 3 days (the target; measured margin stated
// below). With the position relaxation (TRAM) on, the used buoys' passive points end closer to
// the observed positions than without it.
#include <gtest/gtest.h>

#include <cstdio>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

constexpr double kDays = 3.0;

Scene boxScene(const std::vector<std::string>& more) {
  std::vector<std::string> keys = {"numerics.initial_spacing_km=80", "numerics.coast_spacing_km=40",
                                   "numerics.sph_length_km=120", "numerics.smoothing_length_km=80",
                                   "scene.duration_days=3"};
  keys.insert(keys.end(), more.begin(), more.end());
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/hunke2001-box.toml", keys);
}

ObservationSet twinObservations(const Scene& truth_scene) {
  Model truth(truth_scene, ModelOptions{.threads = 1});
  SyntheticBuoySettings buoys;  // 150 km lattice, hourly, 250 m noise, fixed seed
  ObservationErrors errors;
  ObservationSet set = syntheticObservations(truth, kDays * 86400.0, buoys, errors);
  BuoySelection split;
  split.split_part = 1;
  split.split_parts = 2;
  applySelection(set, split);
  return set;
}

AssimilationResult assimilate(const ObservationSet& observations,
                              const std::vector<std::string>& keys, const std::string& name) {
  const Scene model_scene = boxScene(keys);
  AssimilateOptions options;
  options.output = (fs::temp_directory_path() / ("seaice_nudging_twin_" + name)).string();
  fs::remove_all(options.output);
  options.days = kDays;
  options.threads = 1;
  options.selection.split_part = 1;
  options.selection.split_parts = 2;
  return runAssimilation(model_scene, observations, options);
}

TEST(NudgingTwin, NudgingHalfTheBuoysCutsTheWithheldErrorOnTheBox) {
  const ObservationSet observations =
      twinObservations(boxScene({"physics.air_drag_coefficient=0.0012"}));
  ASSERT_GE(observations.usedCount(), 8u);
  ASSERT_GE(observations.withheldCount(), 8u);
  const std::vector<std::string> model = {"physics.air_drag_coefficient=0.0006",
                                          "assimilation.time_scale_hours=0.25",
                                          "assimilation.radius_km=300"};
  const AssimilationResult r = assimilate(observations, model, "plain");
  ASSERT_GT(r.free_withheld.count, 20);
  EXPECT_EQ(r.free_withheld.count, r.nudged_withheld.count);  // the same buoy-days
  // The free model is wrong by much more than the observations' noise (0.004 m/s per day).
  EXPECT_GT(r.free_withheld.rms, 0.01);
  EXPECT_GE(r.reduction_withheld, 0.30) << r.free_withheld.rms << " -> " << r.nudged_withheld.rms;
  EXPECT_LT(r.nudged_used.rms, r.free_used.rms);

  // Every output of the command, and assimilation.json's headline numbers.
  const fs::path dir = fs::temp_directory_path() / "seaice_nudging_twin_plain";
  for (const char* f :
       {"cells.nc", "summary.json", "scene.toml", "observations.nc", "gridded_daily.nc",
        "assimilation.json", "free/cells.nc", "free/summary.json", "free/observations.nc"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream in(dir / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["withheld_rms_free_m_per_s"].get<double>(), r.free_withheld.rms);
  EXPECT_DOUBLE_EQ(j["withheld_rms_nudged_m_per_s"].get<double>(), r.nudged_withheld.rms);
  EXPECT_EQ(j["observations"]["used_count"].get<std::size_t>(), observations.usedCount());
  EXPECT_EQ(j["daily"].size(), 3u);
  EXPECT_EQ(j["settings"]["assimilation.radius_km"].get<double>(), 300.0);
  // The statistical baselines on the same withheld buoy-days, from the used buoys alone: the
  // truth's drift is smooth on the box, so interpolating the used buoys beats a free run with half
  // the drag, and correcting that run by its interpolated innovations does too.
  ASSERT_TRUE(j["baselines"].is_object());
  for (const char* key : {"interpolation", "free_plus_interpolated_innovations"}) {
    EXPECT_EQ(j["baselines"][key]["buoy_days"].get<long>(), r.free_withheld.count) << key;
    EXPECT_GT(j["baselines"][key]["length_m"].get<double>(), 0.0) << key;
  }
  EXPECT_DOUBLE_EQ(j["baselines"]["interpolation"]["withheld_rms_m_per_s"].get<double>(),
                   r.withheld_rms_interpolation);
  EXPECT_LT(r.withheld_rms_interpolation, r.free_withheld.rms);
  EXPECT_LT(r.withheld_rms_free_plus_innovations, r.free_withheld.rms);
  std::printf("withheld RMS: free %.4f, nudged %.4f, interpolation %.4f, free + innovations %.4f\n",
              r.free_withheld.rms, r.nudged_withheld.rms, r.withheld_rms_interpolation,
              r.withheld_rms_free_plus_innovations);

  // TRAM: the corrective velocity toward the observed positions brings the used buoys' passive
  // points closer to them.
  std::vector<std::string> tram = model;
  tram.push_back("assimilation.position_relaxation=true");
  tram.push_back("assimilation.position_time_scale_hours=6");
  const AssimilationResult p = assimilate(observations, tram, "tram");
  EXPECT_LT(p.position_rms_nudged_used, r.position_rms_nudged_used)
      << r.position_rms_nudged_used << " -> " << p.position_rms_nudged_used;
  EXPECT_GE(p.reduction_withheld, 0.30);
}

}  // namespace
}  // namespace seaice
