// Model::setPhysicsParameters (model.h): parameters changed between steps give, bit for bit, what
// a model built with them and restored to the same state gives; keys that are not estimable
// physics parameters, or values out of range, are refused and leave the model as it was.
#include <gtest/gtest.h>

#include "seaice/model/engine/model.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

Scene box(const std::vector<std::string>& more = {}) {
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/twin-box.toml", more);
}

TEST(ModelParameters, ChangedBetweenStepsEqualsAModelBuiltWithThem) {
  const SceneOverrides changed = {{"physics.air_drag_coefficient", "0.0016"},
                                  {"physics.ice_strength_pstar", "9000"}};
  Model a(box(), ModelOptions{.threads = 1});
  a.advanceTo(86400.0);
  Model b(box({"physics.air_drag_coefficient=0.0016", "physics.ice_strength_pstar=9000"}),
          ModelOptions{.threads = 1});
  b.restore(a.state());
  a.setPhysicsParameters(changed);
  EXPECT_DOUBLE_EQ(a.scene().number("physics.air_drag_coefficient"), 0.0016);
  a.advanceTo(2 * 86400.0);
  b.advanceTo(2 * 86400.0);
  ASSERT_EQ(a.cells().size(), b.cells().size());
  for (std::size_t i = 0; i < a.cells().size(); ++i) {
    EXPECT_EQ(a.cells().x[i], b.cells().x[i]);
    EXPECT_EQ(a.cells().u[i], b.cells().u[i]);
  }
  // And the change matters: the unchanged model drifts elsewhere.
  Model c(box(), ModelOptions{.threads = 1});
  c.advanceTo(2 * 86400.0);
  EXPECT_NE(a.cells().x[0], c.cells().x[0]);
}

TEST(ModelParameters, RefusesKeysThatAreNoEstimablePhysicsParameter) {
  Model a(box(), ModelOptions{.threads = 1});
  EXPECT_THROW(a.setPhysicsParameters({{"physics.rheology", "\"none\""}}), SceneError);
  EXPECT_THROW(a.setPhysicsParameters({{"numerics.sph_length_km", "100"}}), SceneError);
  EXPECT_THROW(a.setPhysicsParameters({{"physics.air_drag_coefficient", "-1"}}), SceneError);
  EXPECT_DOUBLE_EQ(a.scene().number("physics.air_drag_coefficient"), 0.0012);
}

}  // namespace
}  // namespace seaice
