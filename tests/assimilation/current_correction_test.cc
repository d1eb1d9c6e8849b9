// The current correction (current_correction.h): the radial-basis field against its formula, its
// smoothness prior's Jacobian with ceres::GradientChecker, and the model hook
// (ModelInputs::withCurrentCorrection) against a scene whose current already holds the correction.
#include "seaice/assimilation/current_correction.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"

namespace seaice {
namespace {

CurrentCorrectionGrid grid3x2() {
  CurrentCorrectionGrid g;
  g.x_min = 0.0;
  g.x_max = 1.0e6;
  g.y_min = 0.0;
  g.y_max = 5.0e5;
  g.nx = 3;
  g.ny = 2;
  return g;
}

TEST(RadialBasisCurrent, IsTheSumOfGaussiansOnTheGrid) {
  const CurrentCorrectionGrid g = grid3x2();
  EXPECT_DOUBLE_EQ(g.radius(), 5.0e5);  // the larger spacing (x: 500 km, y: 500 km)
  std::vector<double> c(g.coefficients(), 0.0);
  c[4] = 0.1;                  // a at centre 4: (500 km, 500 km)
  c[g.centres() + 0] = -0.05;  // b at centre 0: (0, 0)
  const RadialBasisCurrent field(g, c);
  const Eigen::Vector2d at_centre = field.at(5.0e5, 5.0e5, 0.0);
  EXPECT_NEAR(at_centre.x(), 0.1, 1e-15);
  const double r2 = 5.0e5 * 5.0e5 + 5.0e5 * 5.0e5;  // m^2 from centre 0
  EXPECT_NEAR(at_centre.y(), -0.05 * std::exp(-r2 / (2.0 * 5.0e5 * 5.0e5)), 1e-15);
  // One radius east of centre 4: exp(-1/2).
  EXPECT_NEAR(field.at(1.0e6, 5.0e5, 0.0).x(), 0.1 * std::exp(-0.5), 1e-15);
  EXPECT_TRUE(field.isSteady());
  EXPECT_THROW(RadialBasisCurrent(g, std::vector<double>(5, 0.0)), std::invalid_argument);
  CurrentCorrectionGrid bad = g;
  bad.nx = 0;
  EXPECT_THROW(RadialBasisCurrent(bad, {}), std::invalid_argument);
}

TEST(SmoothnessPrior, ResidualsAndJacobianPassTheGradientChecker) {
  const CurrentCorrectionGrid g = grid3x2();
  // 3 x 2 grid: 2 x 2 east pairs + 3 north pairs = 7 pairs, 6 centres; two components.
  EXPECT_EQ(smoothnessPriorResiduals(g), 2 * (7 + 6));
  std::unique_ptr<ceres::CostFunction> cost(newSmoothnessPrior(g));
  ASSERT_EQ(cost->num_residuals(), 26);
  std::vector<double> c(g.coefficients());
  std::mt19937_64 generator(7);
  std::normal_distribution<double> normal(0.0, 0.05);
  for (double& value : c) value = normal(generator);
  const double* parameters[] = {c.data()};
  std::vector<double> residuals(26);
  ASSERT_TRUE(cost->Evaluate(parameters, residuals.data(), nullptr));
  // The first residual: (a_0 - a_1) / sigma_difference; the 5th: a_0 ... see neighbourPairs'
  // order (east then north per centre): pairs (0,1), (0,3), (1,2), (1,4), (2,5), (3,4), (4,5).
  EXPECT_NEAR(residuals[0], (c[0] - c[1]) / g.sigma_difference, 1e-12);
  EXPECT_NEAR(residuals[1], (c[0] - c[3]) / g.sigma_difference, 1e-12);
  EXPECT_NEAR(residuals[7], c[0] / g.sigma_amplitude, 1e-12);
  EXPECT_NEAR(residuals[13], (c[6] - c[7]) / g.sigma_difference, 1e-12);
  ceres::NumericDiffOptions options;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, options);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results)) << results.error_log;
}

TEST(CurrentCorrection, ModelWithCorrectedInputsEqualsTheSceneWithThatCurrent) {
  // The free-drift scene has a current of (0, 0.05) m/s; a uniform correction of (0.03, -0.02)
  // must give the same run as the scene with a current of (0.03, 0.03).
  const std::string path = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/free-drift.toml";
  const Scene scene = loadScene(path, {"scene.duration_days=1"});
  const Scene with_current =
      loadScene(path, {"scene.duration_days=1", "forcing.current.u_m_per_s=0.03",
                       "forcing.current.v_m_per_s=0.03"});
  const auto base = ModelInputs::load(scene);
  const auto corrected =
      ModelInputs::withCurrentCorrection(base, std::make_shared<UniformField>(0.03, -0.02));
  EXPECT_EQ(&corrected->shore(), &base->shore());  // shared, not copied
  Model a(scene, corrected, ModelOptions{.threads = 1});
  Model b(with_current, ModelOptions{.threads = 1});
  a.advanceTo(86400.0);
  b.advanceTo(86400.0);
  ASSERT_EQ(a.cells().size(), b.cells().size());
  for (std::size_t i = 0; i < a.cells().size(); ++i) {
    EXPECT_NEAR(a.cells().x[i], b.cells().x[i], 1e-6);  // m: 0.05 + -0.02 rounds like 0.03
    EXPECT_NEAR(a.cells().v[i], b.cells().v[i], 1e-12);
  }
  Model uncorrected(scene, base, ModelOptions{.threads = 1});
  uncorrected.advanceTo(86400.0);
  EXPECT_GT(std::abs(uncorrected.cells().x[0] - a.cells().x[0]), 100.0);  // m: it mattered
  EXPECT_THROW(ModelInputs::withCurrentCorrection(base, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
