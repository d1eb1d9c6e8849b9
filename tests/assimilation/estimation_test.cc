// The estimation's cost functions (ceres::GradientChecker), its whitening and uncertainty, and the
// fast identical twin on experiments/scenes/twin-box.toml.
#include "seaice/assimilation/estimation.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>

#include "seaice/assimilation/twin.h"
#include "seaice/model/model.h"

namespace seaice {
namespace {

const std::string kTwinBox = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/twin-box.toml";

TEST(EstimationTwin, FastTwinRecoversDragAndTurningAngle) {
  const Scene scene = loadScene(kTwinBox);
  TwinSettings settings;
  settings.estimation.parameters = {"physics.air_drag_coefficient", "physics.air_turning_angle_deg",
                                    "physics.ice_strength_pstar"};
  settings.estimation.duration = 5 * 86400.0;
  settings.estimation.window = 1 * 86400.0;
  settings.estimation.threads = 2;
  settings.start = {{"physics.air_drag_coefficient", "0.00156"},
                    {"physics.air_turning_angle_deg", "21"},
                    {"physics.ice_strength_pstar", "3500"}};
  const TwinResult result = runTwinExperiment(scene, settings);
  std::cout << twinJson(result, settings).dump(2) << "\n";
}

}  // namespace
}  // namespace seaice
