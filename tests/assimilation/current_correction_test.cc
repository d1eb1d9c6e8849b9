// The current correction (current_correction.h): the radial-basis field against its formula, its
// smoothness prior's Jacobian with ceres::GradientChecker, and the model hook
// (ModelInputs::withCurrentCorrection) against a scene whose current already holds the correction;
// the grid settings as [assimilation] scene keys (currentCorrectionSettings).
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

// The grid settings come from the scene: the schema's defaults (those EstimateOptions had before
// they became keys), values set by --set, and the range and box checks naming the key.
TEST(CurrentCorrectionSettings, AreTheSceneKeysWithTheirDefaultsAndChecks) {
  const Scene defaults = parseScene("", "defaults");
  const CurrentCorrectionSettings d = currentCorrectionSettings(defaults);
  EXPECT_DOUBLE_EQ(d.spacing, 500e3);
  EXPECT_TRUE(d.extent.empty());
  const CurrentCorrectionGrid declared;
  EXPECT_DOUBLE_EQ(d.prior.width_factor, declared.width_factor);
  EXPECT_DOUBLE_EQ(d.prior.sigma_amplitude, declared.sigma_amplitude);
  EXPECT_DOUBLE_EQ(d.prior.sigma_difference, declared.sigma_difference);

  const Scene set =
      withOverrides(defaults, {{"assimilation.correction_spacing_km", "250"},
                               {"assimilation.correction_width_factor", "1.5"},
                               {"assimilation.correction_sd_m_per_s", "0.05"},
                               {"assimilation.correction_difference_sd_m_per_s", "0.01"},
                               {"assimilation.correction_x_min_km", "-100"},
                               {"assimilation.correction_x_max_km", "400"},
                               {"assimilation.correction_y_min_km", "0"},
                               {"assimilation.correction_y_max_km", "250"}});
  const CurrentCorrectionSettings s = currentCorrectionSettings(set);
  EXPECT_DOUBLE_EQ(s.spacing, 250e3);
  EXPECT_DOUBLE_EQ(s.prior.width_factor, 1.5);
  EXPECT_DOUBLE_EQ(s.prior.sigma_amplitude, 0.05);
  EXPECT_DOUBLE_EQ(s.prior.sigma_difference, 0.01);
  ASSERT_EQ(s.extent.size(), 4u);
  // 500 km / 250 km + 1 = 3 centres in x, 2 in y; R = 1.5 x 250 km.
  const CurrentCorrectionGrid g = correctionGridFor(s, {});
  EXPECT_EQ(g.nx, 3);
  EXPECT_EQ(g.ny, 2);
  EXPECT_DOUBLE_EQ(g.x_min, -100e3);
  EXPECT_DOUBLE_EQ(g.y_max, 250e3);
  EXPECT_DOUBLE_EQ(g.radius(), 375e3);
  EXPECT_DOUBLE_EQ(g.sigma_amplitude, 0.05);
  // Without an extent the fallback box is covered.
  const CurrentCorrectionGrid f = correctionGridFor(d, {0.0, 1.0e6, 0.0, 1.0e6});
  EXPECT_EQ(f.nx, 3);
  EXPECT_EQ(f.ny, 3);

  // Out of range: the scene refuses it, naming the key.
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"assimilation.correction_spacing_km", "0"},
           {"assimilation.correction_width_factor", "20"},
           {"assimilation.correction_sd_m_per_s", "2"},
           {"assimilation.correction_difference_sd_m_per_s", "0"}}) {
    try {
      withOverrides(defaults, {{key, value}});
      ADD_FAILURE() << key << " = " << value << " was accepted";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  }
  // An empty box: refused by currentCorrectionSettings, naming the keys.
  const Scene inverted = withOverrides(defaults, {{"assimilation.correction_x_min_km", "500"},
                                                  {"assimilation.correction_x_max_km", "100"}});
  try {
    currentCorrectionSettings(inverted);
    ADD_FAILURE() << "an inverted box was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("assimilation.correction_x_max_km"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace seaice
