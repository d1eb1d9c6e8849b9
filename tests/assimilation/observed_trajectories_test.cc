// Observed trajectories in the model frame (observed_trajectories.h): the deterministic split and
// exclusion lists, interpolation, loading the real 2024 buoys, and observations.nc.
#include "seaice/assimilation/observed_trajectories.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "seaice/assimilation/observations_output.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/io/netcdf_file.h"

namespace seaice {
namespace {

TEST(BuoySelection, SplitIsTheFnv1aHashOfTheIdAndComplementary) {
  // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (the published test vector), which is even: part 1 of 2.
  EXPECT_EQ(splitPartOf("a", 2), 1);
  EXPECT_EQ(splitPartOf("a", 3), static_cast<int>(0xaf63dc4c8601ec8cull % 3) + 1);
  BuoySelection first, second;
  parseSplit("1/2", first);
  parseSplit("2/2", second);
  int in_first = 0;
  for (int k = 0; k < 200; ++k) {
    const std::string id = "30023406" + std::to_string(1000 + k);
    EXPECT_NE(first.uses(id), second.uses(id)) << id;
    in_first += first.uses(id) ? 1 : 0;
  }
  EXPECT_GT(in_first, 70);  // a fair split of 200 ids: 100 +- 30 (3 sigma is 21)
  EXPECT_LT(in_first, 130);
  first.exclude = {"30023406" + std::to_string(1000)};
  EXPECT_FALSE(first.uses(first.exclude[0]));
}

// A cross-validation fold withholds one part of K and uses the others: each id is withheld by
// exactly one of the K folds.
TEST(BuoySelection, FoldsWithholdOnePartEach) {
  const int parts = 5;
  for (int k = 0; k < 100; ++k) {
    const std::string id = "30023406" + std::to_string(2000 + k);
    int withheld_by = 0;
    for (int fold = 1; fold <= parts; ++fold) {
      BuoySelection selection;
      selection.split_part = fold;
      selection.split_parts = parts;
      selection.withhold_part = true;
      withheld_by += selection.uses(id) ? 0 : 1;
      EXPECT_EQ(selection.uses(id), splitPartOf(id, parts) != fold) << id;
    }
    EXPECT_EQ(withheld_by, 1) << id;
  }
}

TEST(BuoySelection, ParsesListsFilesAndRefusesBadSplits) {
  EXPECT_EQ(parseBuoyList("a, b,c"), (std::vector<std::string>{"a", "b", "c"}));
  const auto path = std::filesystem::temp_directory_path() / "seaice_buoy_list_test.txt";
  {
    std::ofstream out(path);
    out << "# withheld\n300234060330560\n145803, 300025010923700  # two more\n\n";
  }
  EXPECT_EQ(parseBuoyList(path.string()),
            (std::vector<std::string>{"300234060330560", "145803", "300025010923700"}));
  std::filesystem::remove(path);
  EXPECT_THROW(parseBuoyList("/no/such/list.txt"), std::runtime_error);
  BuoySelection s;
  for (const char* bad : {"1", "0/2", "3/2", "1/0", "a/b", "1/2x", "/2"}) {
    EXPECT_THROW(parseSplit(bad, s), std::invalid_argument) << bad;
  }
}

TEST(ObservedTrajectory, PositionIsInterpolatedOnlyAcrossShortGaps) {
  ObservedTrajectory t;
  t.time = {0.0, 3600.0, 50000.0};
  t.x = {0.0, 360.0, 1000.0};
  t.y = {0.0, -36.0, 0.0};
  double x = 0, y = 0;
  ASSERT_TRUE(t.positionAt(1800.0, 6 * 3600.0, x, y));
  EXPECT_DOUBLE_EQ(x, 180.0);
  EXPECT_DOUBLE_EQ(y, -18.0);
  EXPECT_TRUE(t.positionAt(50000.0, 6 * 3600.0, x, y));
  EXPECT_DOUBLE_EQ(x, 1000.0);
  EXPECT_FALSE(t.positionAt(20000.0, 6 * 3600.0, x, y));  // a 13 h gap
  EXPECT_FALSE(t.positionAt(-1.0, 6 * 3600.0, x, y));
}

TEST(ObservationSet, LoadsTheReal2024BuoysOnTheSceneClockAndPlane) {
  const Scene scene =
      loadScene(std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml");
  const auto inputs = ModelInputs::load(scene);
  ASSERT_NE(inputs->projection(), nullptr);
  ObservationLoadOptions options;
  options.buoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";
  options.begin = 0.0;
  options.end = 5 * 86400.0;
  parseSplit("1/2", options.selection);
  const ObservationSet set = loadObservations(options, scene, *inputs->projection());
  ASSERT_GT(set.trajectories.size(), 20u);
  EXPECT_GT(set.usedCount(), 5u);
  EXPECT_GT(set.withheldCount(), 5u);
  EXPECT_EQ(set.usedCount() + set.withheldCount(), set.trajectories.size());
  for (std::size_t k = 0; k < set.trajectories.size(); ++k) {
    const ObservedTrajectory& t = set.trajectories[k];
    if (k > 0) {
      EXPECT_LT(set.trajectories[k - 1].id, t.id);
    }
    EXPECT_EQ(t.used, splitPartOf(t.id, 2) == 1);
    for (std::size_t j = 0; j < t.size(); ++j) {
      EXPECT_GE(t.time[j], 0.0);
      EXPECT_LE(t.time[j], 5 * 86400.0);
      if (j > 0) {
        EXPECT_GT(t.time[j], t.time[j - 1]);
      }
      const Point2 p = inputs->projection()->forward(t.longitude[j], t.latitude[j]);
      EXPECT_NEAR(p.x(), t.x[j], 1e-6);
      EXPECT_NEAR(p.y(), t.y[j], 1e-6);
    }
  }
  options.buoys = "/no/such/buoys";
  EXPECT_THROW(loadObservations(options, scene, *inputs->projection()), std::runtime_error);
  options.buoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";
  options.errors.position = 100.0;  // below the IABP/RGPS error
  EXPECT_THROW(loadObservations(options, scene, *inputs->projection()), std::invalid_argument);
}

TEST(ObservationsOutput, WritesObservedAndModelPositionsAsCfTrajectories) {
  ObservationSet set;
  ObservedTrajectory a;
  a.id = "buoy-a";
  a.time = {0.0, 3600.0};
  a.x = {1.0, 2.0};
  a.y = {3.0, 4.0};
  a.longitude = {std::nan(""), std::nan("")};
  a.latitude = a.longitude;
  ObservedTrajectory b = a;
  b.id = "buoy-b";
  b.used = false;
  b.time = {7200.0};
  b.x = {5.0};
  b.y = {6.0};
  b.longitude = {std::nan("")};
  b.latitude = b.longitude;
  set.trajectories = {a, b};
  const std::vector<ModelCounterpart> model = {{{1.5, std::nan("")}, {3.5, std::nan("")}},
                                               {{5.5}, {6.5}}};
  const Scene scene = parseScene("[scene]\nstart_date = \"2024-01-01\"\n", "inline");
  const auto path = std::filesystem::temp_directory_path() / "seaice_observations_test.nc";
  writeObservationsNetcdf(path.string(), set, model, scene, nullptr);
  {
    const netcdf::File file(path.string(), netcdf::Mode::kRead);
    const std::vector<double> mx = file.requireVariable("model_x").read<double>();
    ASSERT_EQ(mx.size(), 3u);
    EXPECT_DOUBLE_EQ(mx[0], 1.5);
    EXPECT_GT(mx[1], 1e36);  // _FillValue: not tracked
    EXPECT_DOUBLE_EQ(mx[2], 5.5);
    const std::vector<signed char> used = file.requireVariable("used").read<signed char>();
    ASSERT_EQ(used.size(), 2u);
    EXPECT_EQ(used[0], 1);
    EXPECT_EQ(used[1], 0);
  }
  std::filesystem::remove(path);
  EXPECT_THROW(writeObservationsNetcdf(path.string(), set, {model[0]}, scene, nullptr),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace seaice
