// The ensemble filter's adaptive inflation (ensemble.adaptive_inflation, letkf.h updateInflation)
// on an under-dispersed identical twin: the twin box (experiments/scenes/twin-box.toml), 20
// members, 30 daily cycles, C_a and alpha analysed, truth parameters away from the scene's (C_a
// 0.0015, alpha 24 deg). The truth's wind has a realisation of the members' error model with an
// sd of 1 m/s per component, the members assume 0.5 m/s: their wind spread is a quarter of the
// variance it should be. Measured (docs/ensemble.md): without adaptive inflation the spread-skill
// ratio at the withheld buoys is 0.65; with it 0.74, the inflation reaching about 2.3, and the
// mean run's withheld RMS 0.0092 against 0.0097 m/s. The test asks for a ratio below 0.7 without
// and within 0.7-1.3 with it, an inflation above 1.5 at the end, and a mean run no worse.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/ensemble_twin.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

EnsembleTwinResult underDispersedTwin(const std::string& adaptive) {
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/twin-box.toml",
                                {"scene.duration_days=30", "ensemble.observation_sd_m_per_s=0.005",
                                 "ensemble.wind_sd_m_per_s=0.5", "ensemble.current_sd_m_per_s=0",
                                 "ensemble.adaptive_inflation=" + adaptive});
  EnsembleTwinOptions options;
  options.truth = {{"physics.air_drag_coefficient", "0.0015"},
                   {"physics.air_turning_angle_deg", "24"},
                   {"ensemble.wind_sd_m_per_s", "1.0"}};
  options.truth_seed = 1;
  options.members = 20;
  options.output = (fs::temp_directory_path() / ("seaice_ensemble_inflation_" + adaptive)).string();
  fs::remove_all(options.output);
  EnsembleTwinResult r = runEnsembleTwin(scene, options);
  const EnsembleAnalysis& e = *r.run.ensemble;
  std::printf(
      "adaptive inflation %s: spread-skill withheld %.2f, inflation %.2f, mean run %.4f m/s\n",
      adaptive.c_str(), e.spreadSkillRatio(false), e.cycles().back().inflation_updated,
      r.run.nudged_withheld.rms);
  return r;
}

TEST(EnsembleInflation, AdaptiveInflationRestoresTheSpreadOfAnUnderDispersedTwin) {
  const EnsembleTwinResult fixed = underDispersedTwin("off");
  const EnsembleTwinResult adaptive = underDispersedTwin("global");
  const EnsembleAnalysis& f = *fixed.run.ensemble;
  const EnsembleAnalysis& a = *adaptive.run.ensemble;
  EXPECT_LT(f.spreadSkillRatio(false), 0.7);
  EXPECT_GE(a.spreadSkillRatio(false), 0.7);
  EXPECT_LE(a.spreadSkillRatio(false), 1.3);
  EXPECT_DOUBLE_EQ(f.cycles().back().inflation_updated, 1.0);
  EXPECT_GT(a.cycles().back().inflation_updated, 1.5);
  EXPECT_LE(adaptive.run.nudged_withheld.rms, fixed.run.nudged_withheld.rms);
}

}  // namespace
}  // namespace seaice
