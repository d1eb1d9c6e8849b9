// The estimation of an ocean-current correction (estimation.h with
// EstimationSettings::current_correction): the displacement cost with coefficient controls through
// ceres::GradientChecker, joint controls (a key and coefficients) laid out in one z, and the twin
// on experiments/scenes/twin-box.toml whose truth has a known correction, observed RGPS-like every
// 3 days, recovered from zero correction.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/estimation.h"
#include "seaice/assimilation/twin.h"
#include "seaice/model/engine/model.h"

namespace seaice {
namespace {

const std::string kTwinBox = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/twin-box.toml";

// 2 x 2 centres on the corners of the 1000 km box: R = 1000 km, 8 coefficients.
CurrentCorrectionGrid cornerGrid() {
  CurrentCorrectionGrid g;
  g.x_min = 0.0;
  g.x_max = 1.0e6;
  g.y_min = 0.0;
  g.y_max = 1.0e6;
  g.nx = 2;
  g.ny = 2;
  return g;
}

// A truth correction in the grid's span: a = (0.06, 0.02, -0.02, 0.03), b = (0.04, -0.03, 0.02,
// 0.05) m/s (centres 0..3: SW, SE, NW, NE), differences of up to 0.08 m/s between neighbours.
std::vector<double> truthCoefficients() {
  return {0.06, 0.02, -0.02, 0.03, 0.04, -0.03, 0.02, 0.05};
}

TEST(CurrentEstimation, DisplacementCostWithCoefficientControlsPassesTheGradientChecker) {
  // Free drift, open box (smooth in every control), 2 days, hourly buoys on a 300 km lattice; the
  // truth has the correction, the problem's start none.
  const Scene scene = loadScene(
      kTwinBox, {"physics.rheology=\"none\"", "domain.east=\"open\"", "domain.north=\"open\""});
  const auto inputs = ModelInputs::load(scene);
  const CurrentCorrectionGrid grid = cornerGrid();
  Model truth(scene,
              ModelInputs::withCurrentCorrection(
                  inputs, std::make_shared<RadialBasisCurrent>(grid, truthCoefficients())),
              ModelOptions{.threads = 1});
  SyntheticBuoySettings buoys;
  buoys.spacing = 300e3;
  const ObservationSet observations =
      syntheticObservations(truth, 2 * 86400.0, buoys, ObservationErrors{});
  EstimationSettings settings;
  settings.parameters = {"physics.air_drag_coefficient"};
  settings.current_correction = grid;
  settings.duration = 2 * 86400.0;
  settings.window = 86400.0;
  settings.threads = 2;
  // Steps comparable to the checker's own: 0.1% in ln C_a, 2e-4 m/s in a coefficient.
  settings.finite_difference_fraction = 0.002;
  const DisplacementProblem problem(scene, inputs, observations, settings);
  ASSERT_EQ(problem.controlCount(), 9u);
  const auto names = problem.controlNames();
  EXPECT_EQ(names[0], "physics.air_drag_coefficient");
  EXPECT_EQ(names[1], "current_correction.u[0]");
  EXPECT_EQ(names[8], "current_correction.v[3]");
  EXPECT_DOUBLE_EQ(problem.finiteDifferenceSteps()[3], 0.002 * grid.sigma_amplitude);
  const auto cost = makeDisplacementCost(problem, /*enforce_bounds=*/false);
  ASSERT_EQ(cost->parameter_block_sizes()[0], 9);
  ceres::NumericDiffOptions options;
  // Ceres' step is relative to |z|: 2e-4 of ln C_a (0.0013), 0.1 of a coefficient (2-6e-3 m/s).
  options.relative_step_size = 2e-4;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, options);
  std::vector<double> z = {std::log(0.0013), 0.03, 0.01, -0.01, 0.02, 0.02, -0.02, 0.01, 0.03};
  const double* blocks[] = {z.data()};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks, 2e-3, &results)) << results.error_log;
  std::cout << "coefficient controls: maximum relative Jacobian error "
            << results.maximum_relative_error << "\n";
  // The residuals at the truth's coefficients and drag are the noise alone: chi^2 / m about 1.
  std::vector<double> at_truth = {std::log(0.0012)};
  for (double c : truthCoefficients()) at_truth.push_back(c);
  std::vector<double> r;
  problem.evaluate(at_truth, r, nullptr);
  double sum = 0.0;
  for (double v : r) sum += v * v;
  EXPECT_LT(sum / static_cast<double>(r.size()), 1.5);
  EXPECT_THROW(problem.evaluate({0.0}, r, nullptr), std::invalid_argument);
}

TEST(CurrentEstimation, SettingsWithOnlyACorrectionAreValid) {
  EstimationSettings s;
  std::string error;
  EXPECT_FALSE(s.IsValid(&error));
  s.current_correction = cornerGrid();
  EXPECT_TRUE(s.IsValid(&error)) << error;
  s.current_correction->nx = 0;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("current correction grid"), std::string::npos) << error;
}

// The twin: the truth has the correction above; RGPS-like points on a 50 km lattice observed only
// every 3 days (one window of 3 days: one displacement per point), 250 m noise; the estimation
// starts from zero correction with the default smoothness prior (0.02 m/s between neighbours,
// 0.1 m/s per coefficient) and must recover the field at the nodes.
TEST(CurrentEstimation, TwinRecoversAKnownCurrentFromPositionsEveryThreeDays) {
  const Scene scene = loadScene(kTwinBox);
  TwinSettings settings;
  const CurrentCorrectionGrid grid = cornerGrid();
  settings.truth_current = std::make_shared<RadialBasisCurrent>(grid, truthCoefficients());
  settings.estimation.current_correction = grid;
  settings.estimation.duration = 3 * 86400.0;
  settings.estimation.window = 3 * 86400.0;
  settings.estimation.function_tolerance = 1e-2;
  settings.estimation.parameter_tolerance = 1e-3;
  settings.estimation.threads = 2;
  settings.buoys.rgps = true;
  const TwinResult result = runTwinExperiment(scene, settings);
  ASSERT_TRUE(result.current_estimated);
  const auto& e = result.estimation;
  std::cout << "current twin: " << result.buoys << " points, truth RMS at the nodes "
            << result.current_truth_rms << " m/s, error RMS " << result.current_error_rms
            << " m/s, " << e.iterations << " iterations, " << e.model_runs << " runs, "
            << e.wall_seconds << " s, data cost " << e.data_cost_initial << " -> "
            << e.data_cost_final << " (" << e.residual_count << " residuals)\n";
  for (std::size_t k = 0; k < result.current_truth.size(); ++k) {
    std::cout << "  node " << k << " truth (" << result.current_truth[k].x() << ", "
              << result.current_truth[k].y() << ") estimate (" << result.current_estimate[k].x()
              << ", " << result.current_estimate[k].y() << ") +- ("
              << e.current_correction->std_error[k] << ", "
              << e.current_correction->std_error[k + grid.centres()] << ")\n";
  }
  // Measured 4.6% (0.0036 of 0.079 m/s; 3.6% before main's Voronoi change); the formal sd of a
  // coefficient is 0.004 m/s (5% of the truth RMS), so 10% allows about two of them.
  EXPECT_LT(result.current_error_rms, 0.1 * result.current_truth_rms);
  const auto json = twinJson(result, settings);
  EXPECT_DOUBLE_EQ(json["current_correction"]["twin"]["error_rms_at_nodes_m_per_s"].get<double>(),
                   result.current_error_rms);
  EXPECT_EQ(json["current_correction"]["nodes"].size(), 4u);
}

}  // namespace
}  // namespace seaice
