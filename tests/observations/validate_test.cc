// End-to-end validation on crafted model runs and buoys with exact answers, and the model-run
// reader's daily means.
#include "seaice/observations/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model_run_writer.h"
#include "seaice/observations/time.h"
#include "validation_case.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;
using testing::CellRecord;

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Cell 7 accelerates, x(t) = 1000 m + c t + a t^2 / 2 (c = 0.1 m/s, a = 1e-6 m/s^2), and its
// written instantaneous velocity is half the true one (as smoothing near a coast makes it).
// Records every 12 h from Jan 1 00 UTC to Jan 3 00 UTC. By hand, for Jan 1 (t from 0 to 1 day):
//   displacement   (x(24 h) - x(0)) / 1 day = c + a 12 h = 0.1432 m/s
//                  = (u_mean(12 h) + u_mean(24 h)) / 2 = (0.1216 + 0.1648) / 2
//   instantaneous  (u(0) + 2 u(12 h) + u(24 h)) / 4 = (0.05 + 0.1432 + 0.0932) / 4 = 0.0716 m/s
//                  (the old mean of the 00 and 12 UTC records would give 0.0608, centred at 06 UTC)
//   position       (x(0) + 2 x(12 h) + x(24 h)) / 4 = (1000 + 12506.24 + 13372.48) / 4 = 6719.68 m
// and for Jan 2: displacement (0.208 + 0.2512) / 2 = 0.2296 m/s, instantaneous
// (0.0932 + 0.2296 + 0.1364) / 4 = 0.1148 m/s. Cell 8 is born at 30 h (first record at 36 h, mean
// over 6 h): it covers no whole day. Cell 9 lacks the mean velocity at 24 h (its file restarted):
// only the instantaneous field has it on Jan 1.
std::vector<CellRecord> acceleratingRecords() {
  const double c = 0.1, a = 1e-6;
  auto x = [&](double t) { return 1000.0 + c * t + 0.5 * a * t * t; };
  std::vector<CellRecord> records;
  for (int k = 0; k <= 4; ++k) {
    const double t = k * 43200.0;
    CellRecord r{.time = t, .cell_id = 7, .x = x(t), .y = 2000.0, .u = 0.5 * (c + a * t), .v = 0.0};
    r.area = k == 1 ? 7e9 : 5e9;
    r.wind_u = 1.0;
    r.wind_v = k == 1 ? 4.0 : 2.0;
    if (k > 0) {
      r.u_mean = (x(t) - x(t - 43200.0)) / 43200.0;
      r.v_mean = 0.0;
      r.mean_velocity_interval = 43200.0;
    }
    records.push_back(r);
    if (k <= 2) {
      CellRecord still{.time = t, .cell_id = 9, .x = 90000.0, .y = 2000.0, .u = 0.0, .v = 0.0};
      if (k == 1) {
        still.u_mean = still.v_mean = 0.0;
        still.mean_velocity_interval = 43200.0;
      }
      records.push_back(still);
    }
    if (k >= 3) {
      CellRecord born{.time = t,
                      .cell_id = 8,
                      .x = 50000.0 + 0.3 * (t - 108000.0),
                      .y = 0.0,
                      .u = 0.3,
                      .v = 0.0};
      born.u_mean = 0.3;
      born.v_mean = 0.0;
      born.mean_velocity_interval = k == 3 ? 21600.0 : 43200.0;
      records.push_back(born);
    }
  }
  return records;
}

TEST(ModelRun, DailyVelocityCoversZeroToTwentyFourUtcAsTheBuoys) {
  const fs::path dir = fs::temp_directory_path() / "seaice_model_run_test";
  fs::remove_all(dir);
  testing::writeCellsNc(dir.string(), acceleratingRecords());
  const long jan1 = dayIndex(unixTime({2024, 1, 1}));

  const ModelRun displacement = ModelRun::read(dir.string());
  EXPECT_EQ(displacement.velocityKind(), ModelVelocityKind::kDisplacement);
  EXPECT_EQ(displacement.projection(), "EPSG:3413");
  EXPECT_DOUBLE_EQ(displacement.outputInterval(), 43200.0);
  ASSERT_EQ(displacement.days().size(), 2u);  // Jan 1 and 2; Jan 3 has only its 00 UTC record
  const DailyModelField* day1 = displacement.day(jan1);
  ASSERT_NE(day1, nullptr);
  ASSERT_EQ(day1->size(), 1u);  // cell 9 has no mean velocity at 24 h
  EXPECT_EQ(day1->cell_id[0], 7);
  EXPECT_NEAR(day1->u[0], 0.1432, 1e-14);
  EXPECT_EQ(day1->v[0], 0.0);
  EXPECT_NEAR(day1->x[0], 6719.68, 1e-9);
  EXPECT_DOUBLE_EQ(day1->area[0], 6e9);
  EXPECT_DOUBLE_EQ(day1->wind_v[0], 3.0);
  const DailyModelField* day2 = displacement.day(jan1 + 1);
  ASSERT_NE(day2, nullptr);
  ASSERT_EQ(day2->size(), 1u);  // cell 8, born at 30 h, does not cover the day
  EXPECT_NEAR(day2->u[0], 0.2296, 1e-14);
  EXPECT_EQ(displacement.day(jan1 + 2), nullptr);

  const ModelRun instantaneous = ModelRun::read(dir.string(), ModelVelocityKind::kInstantaneous);
  const DailyModelField* inst1 = instantaneous.day(jan1);
  ASSERT_NE(inst1, nullptr);
  ASSERT_EQ(inst1->size(), 2u);  // cells 7 and 9
  EXPECT_EQ(inst1->cell_id[0], 7);
  EXPECT_NEAR(inst1->u[0], 0.0716, 1e-14);
  EXPECT_NEAR(inst1->x[0], 6719.68, 1e-9);
  EXPECT_EQ(inst1->cell_id[1], 9);
  EXPECT_NEAR(instantaneous.day(jan1 + 1)->u[0], 0.1148, 1e-14);

  EXPECT_EQ(modelVelocityKindFromString("instantaneous"), ModelVelocityKind::kInstantaneous);
  EXPECT_THROW(modelVelocityKindFromString("daily-mean"), std::invalid_argument);
  fs::remove_all(dir);
  EXPECT_THROW(ModelRun::read(dir.string()), std::runtime_error);
}

TEST(ModelRun, RefusesFilesWithoutMeanVelocityOrWithAnIntervalThatDoesNotDivideADay) {
  const fs::path dir = fs::temp_directory_path() / "seaice_model_run_refusal_test";
  fs::remove_all(dir);
  testing::writeCellsNc(dir.string(), acceleratingRecords(), "2024-01-01 00:00:00", 43200.0, true,
                        /*with_mean_velocity=*/false);
  try {
    ModelRun::read(dir.string());
    FAIL() << "a file without u_mean was read for displacement velocities";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("cells.nc: missing variable 'u_mean'"), std::string::npos) << message;
    EXPECT_NE(message.find("--model-velocity instantaneous"), std::string::npos) << message;
  }
  EXPECT_EQ(ModelRun::read(dir.string(), ModelVelocityKind::kInstantaneous).days().size(), 2u);
  testing::writeCellsNc(dir.string(), acceleratingRecords(), "2024-01-01 00:00:00", 5 * 3600.0);
  try {
    ModelRun::read(dir.string());
    FAIL() << "a 5 h output interval was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("output_interval_seconds"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ModelOperator, ReproducesAUniformFieldAndRefusesUncoveredPoints) {
  const fs::path dir = fs::temp_directory_path() / "seaice_model_operator_test";
  writeUniformRun(dir.string(), 1.0);
  const ModelRun run = ModelRun::read(dir.string());
  const ModelVelocityOperator op(run, ModelOperatorSettings{});
  const long day = dayIndex(unixTime({2024, 3, 5}));
  const ModelSample s = op.at(day, -967e3, 1023e3);
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.u, kIce.x(), 1e-15);
  EXPECT_NEAR(s.v, kIce.y(), 1e-15);
  EXPECT_FALSE(op.at(day, 5e6, 0.0).valid);              // 4000+ km from any cell
  EXPECT_FALSE(op.at(day + 100, -967e3, 1023e3).valid);  // no such day
  fs::remove_all(dir);
}

TEST_F(ValidateTest, MatchingModelScoresPerfectlyAndBaselinesAsExpected) {
  ValidateOptions o = options();
  o.free_drift_run = (root_ / "free").string();
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  ASSERT_EQ(runValidation(o), 0);
  for (const char* name : {"metrics.json", "qc.json", "report.md", "pairs.csv", "bins.csv"}) {
    EXPECT_TRUE(fs::exists(root_ / "out" / name)) << name;
    EXPECT_FALSE(fs::exists(root_ / "out" / (std::string(name) + ".tmp"))) << name;
  }
  const auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["n_buoys"], 2);
  EXPECT_EQ(metrics["n_observations"], 14);  // Mar 2-8 for each of A and B
  const auto& model = metrics["model"];
  const double speed = kIce.norm();
  EXPECT_NEAR(model["mean_buoy_speed_m_per_s"].get<double>(), speed, 1e-9);
  EXPECT_NEAR(model["mean_model_speed_m_per_s"].get<double>(), speed, 1e-9);
  EXPECT_NEAR(model["rms_vector_difference_m_per_s"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(model["speed_bias_fraction"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(model["angle_bias_deg"].get<double>(), 0.0, 1e-5);
  // A constant velocity: the correlation and the binned fits are undefined (null), not 1.
  EXPECT_TRUE(model["vector_correlation"].is_null());
  const auto& baselines = metrics["baselines"];
  EXPECT_NEAR(baselines["free_drift"]["speed_bias_fraction"].get<double>(), 0.1, 1e-7);
  EXPECT_NEAR(baselines["free_drift"]["rms_vector_difference_m_per_s"].get<double>(), 0.1 * speed,
              1e-9);
  EXPECT_NEAR(baselines["zero"]["rms_vector_difference_m_per_s"].get<double>(), speed, 1e-9);
  EXPECT_NEAR(baselines["zero"]["speed_bias_fraction"].get<double>(), -1.0, 1e-12);
  EXPECT_TRUE(baselines["zero"]["angle_bias_deg"].is_null());
  EXPECT_NEAR(baselines["linear_geostrophic"]["rms_vector_difference_m_per_s"].get<double>(), 0.0,
              1e-9);
  EXPECT_TRUE(baselines.contains("climatology"));
  if (std::filesystem::exists(MotionClimatology::defaultDirectory() +
                              "/icemotion.grid.monthlyclim.01.n.v3.bin")) {
    // Scored on the same buoy-days as the model (its own values: climatology_baseline_test.cc).
    ASSERT_TRUE(baselines["climatology"].is_object());
    EXPECT_EQ(baselines["climatology"]["n_observations"], model["n_observations"]);
    EXPECT_NEAR(baselines["climatology"]["mean_buoy_speed_m_per_s"].get<double>(), speed, 1e-9);
    EXPECT_GT(baselines["climatology"]["rms_vector_difference_m_per_s"].get<double>(), 0.0);
  }

  const auto qc = readJson(root_ / "out" / "qc.json");
  EXPECT_EQ(qc["excluded_by_request"], nlohmann::json::array({"EXCLUDED"}));
  EXPECT_FALSE(qc["per_buoy"].contains("EXCLUDED"));
  EXPECT_EQ(qc["per_buoy"]["A"]["validation"]["used"], 7);
  EXPECT_EQ(qc["per_buoy"]["A"]["input"], 360);
  std::ifstream report(root_ / "out" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| zero motion | 14 |"), std::string::npos);
  EXPECT_NE(text.find("free drift"), std::string::npos);
}

// The interpolation baselines (interpolation_baseline.h): with one buoy outside the selection no
// day has two analysis buoys, so there is nothing to fit and both are null; without a selection
// each scored buoy is interpolated from the other, which on a uniform drift matching the model is
// exact for the velocities and leaves the model unchanged for the innovations.
TEST_F(ValidateTest, InterpolationBaselinesAreNullWithoutTwoAnalysisBuoysAndExactOnUniformDrift) {
  ValidateOptions o = options();
  ASSERT_EQ(runValidation(o), 0);
  auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_TRUE(metrics["baselines"]["interpolation"].is_null());
  EXPECT_TRUE(metrics["baselines"]["model_plus_interpolated_innovations"].is_null());

  o.selection.exclude.clear();
  o.output = (root_ / "out-loo").string();
  ASSERT_EQ(runValidation(o), 0);
  metrics = readJson(root_ / "out-loo" / "metrics.json");
  for (const char* key : {"interpolation", "model_plus_interpolated_innovations"}) {
    const auto& b = metrics["baselines"][key];
    ASSERT_TRUE(b.is_object()) << key;
    EXPECT_EQ(b["analysis"], "leave-one-buoy-out") << key;
    EXPECT_EQ(b["n_observations"], metrics["model"]["n_observations"]) << key;
    EXPECT_EQ(b["n_without_analysis"], 0) << key;
    EXPECT_NEAR(b["rms_vector_difference_m_per_s"].get<double>(), 0.0, 1e-12) << key;
    EXPECT_GT(b["length_m"].get<double>(), 0.0) << key;
  }
  std::ifstream report(root_ / "out-loo" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("interpolated innovations"), std::string::npos);
}

TEST_F(ValidateTest, DisplacementVelocityMatchesTheBuoysDayAndInstantaneousIsHalf) {
  writeAcceleratingRun((root_ / "accelerating").string());
  writeTrajectoriesNetcdf(
      (root_ / "accelerating_buoys.nc").string(),
      {acceleratingBuoy("A", -1000e3, 1000e3), acceleratingBuoy("B", -980e3, 1020e3)});
  ValidateOptions o = options();
  o.runs = {(root_ / "accelerating").string()};
  o.buoys = (root_ / "accelerating_buoys.nc").string();
  o.climatology_directory.clear();
  ASSERT_EQ(runValidation(o), 0);
  auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["model_velocity"], "displacement");
  EXPECT_EQ(metrics["settings"]["model_velocity"], "displacement");
  EXPECT_EQ(metrics["n_observations"], 14);
  const double buoy_speed = metrics["model"]["mean_buoy_speed_m_per_s"].get<double>();
  // Mean over Mar 2-8 of |c + a (t_d + 12 h)|, t_d = 1..7 days after Mar 1.
  double expected_speed = 0.0;
  for (int d = 1; d <= 7; ++d)
    expected_speed += (kStart + kAcceleration * (d * 86400.0 + 43200.0)).norm() / 7.0;
  EXPECT_NEAR(buoy_speed, expected_speed, 1e-9);
  EXPECT_NEAR(metrics["model"]["speed_bias_fraction"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(metrics["model"]["rms_vector_difference_m_per_s"].get<double>(), 0.0, 1e-8);
  EXPECT_NEAR(metrics["model"]["angle_bias_deg"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(metrics["model"]["angle_bias_speed_weighted_deg"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(metrics["model"]["angle_bias_vector_deg"].get<double>(), 0.0, 1e-5);
  std::ifstream report(root_ / "out" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("**Model velocity: displacement**"), std::string::npos);
  EXPECT_NE(text.find("the paper's \"mean angle bias\" of Tables 2 and 3"), std::string::npos);

  o.model_velocity = ModelVelocityKind::kInstantaneous;
  ASSERT_EQ(runValidation(o), 0);
  metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_EQ(metrics["model_velocity"], "instantaneous");
  EXPECT_EQ(metrics["n_observations"], 14);
  EXPECT_NEAR(metrics["model"]["speed_bias_fraction"].get<double>(), -0.5, 1e-7);
  EXPECT_NEAR(metrics["model"]["mean_model_speed_m_per_s"].get<double>(), 0.5 * expected_speed,
              1e-9);
  EXPECT_NEAR(metrics["model"]["angle_bias_deg"].get<double>(), 0.0, 1e-5);
  std::ifstream report2(root_ / "out" / "report.md");
  const std::string text2((std::istreambuf_iterator<char>(report2)),
                          std::istreambuf_iterator<char>());
  EXPECT_NE(text2.find("**Model velocity: instantaneous**"), std::string::npos);
}

TEST_F(ValidateTest, WithoutFreeDriftTheBaselineIsNullAndSeveralRunsAreListed) {
  ValidateOptions o = options();
  o.runs.push_back((root_ / "free").string());  // a second run, side by side
  ASSERT_EQ(runValidation(o), 0);
  const auto metrics = readJson(root_ / "out" / "metrics.json");
  EXPECT_TRUE(metrics["baselines"]["free_drift"].is_null());
  ASSERT_EQ(metrics["runs"].size(), 2u);
  EXPECT_NEAR(metrics["runs"][1]["speed_bias_fraction"].get<double>(), 0.1, 1e-7);
  std::ifstream report(root_ / "out" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("no `--free-drift-run`"), std::string::npos);
}

TEST_F(ValidateTest, InvalidOptionsAreRejectedWithAReason) {
  std::string error;
  ValidateOptions o = options();
  o.runs = {(root_ / "missing").string()};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("missing/cells.nc"), std::string::npos);
  EXPECT_EQ(runValidation(o), 2);
  o = options();
  o.from = "2024-03-09";
  EXPECT_FALSE(o.IsValid(&error));
  o = options();
  o.model_operator.interpolation_length = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_FALSE(fs::exists(root_ / "out" / "metrics.json"));
}

}  // namespace
}  // namespace seaice
