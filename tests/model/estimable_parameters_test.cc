// The estimable-parameter registry (estimable_parameters.h) against the scene schema.
#include "seaice/model/scene/estimable_parameters.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

TEST(EstimableParameters, TheIssuesKeysAreEstimableWithTheirSchemaDefaultsAsPriorMeans) {
  const Scene defaults = parseScene("", "defaults");
  std::set<std::string> keys;
  for (const auto& p : estimableParameters()) {
    keys.insert(p.key);
    SCOPED_TRACE(p.key);
    // The key exists and its default is the prior mean.
    EXPECT_DOUBLE_EQ(defaults.number(p.key), p.prior_mean);
    EXPECT_GT(p.prior_sd, 0.0);
    EXPECT_LT(p.lower, p.prior_mean);
    EXPECT_GT(p.upper, p.prior_mean);
    if (p.log_space) {
      EXPECT_GT(p.lower, 0.0);
    }
    // The bounds are values the scene accepts.
    EXPECT_NO_THROW(withOverrides(defaults, {{p.key, std::to_string(p.lower)}}));
    EXPECT_NO_THROW(withOverrides(defaults, {{p.key, std::to_string(p.upper)}}));
    const double z = p.toEstimationSpace(p.prior_mean);
    EXPECT_NEAR(p.fromEstimationSpace(z), p.prior_mean, 1e-15 * std::abs(p.prior_mean));
    EXPECT_EQ(p.log_space ? std::log(p.prior_mean) : p.prior_mean, z);
    EXPECT_FALSE(p.units.empty());
  }
  for (const char* key : {"physics.air_drag_coefficient", "physics.water_drag_coefficient",
                          "physics.air_turning_angle_deg", "physics.water_turning_angle_deg",
                          "physics.ice_strength_pstar", "physics.ellipse_aspect_ratio"}) {
    EXPECT_TRUE(keys.count(key)) << key;
  }
  EXPECT_TRUE(estimableParameter("physics.air_drag_coefficient").log_space);
  EXPECT_FALSE(estimableParameter("physics.air_turning_angle_deg").log_space);
}

TEST(EstimableParameters, UnknownAndNotEstimableKeysAreRefusedByName) {
  try {
    estimableParameter("physics.air_drag");
    FAIL() << "no exception";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("'physics.air_drag'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown"), std::string::npos) << e.what();
  }
  try {
    estimableParameter("physics.ice_density_kg_per_m3");
    FAIL() << "no exception";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'physics.ice_density_kg_per_m3' is not an estimable"), std::string::npos)
        << what;
    EXPECT_NE(what.find("physics.air_drag_coefficient"), std::string::npos) << what;
  }
}

TEST(EstimableParameters, SceneKeysListingMarksThem) {
  const std::string listing = describeSceneKeys();
  const auto line_start = listing.find("physics.ice_strength_pstar");
  ASSERT_NE(line_start, std::string::npos);
  const std::string line = listing.substr(line_start, listing.find('\n', line_start) - line_start);
  EXPECT_NE(line.find("(estimable: ln, prior sd 1"), std::string::npos) << line;
  const auto density = listing.find("physics.ice_density_kg_per_m3");
  EXPECT_EQ(listing.substr(density, listing.find('\n', density) - density).find("estimable"),
            std::string::npos);
}

}  // namespace
}  // namespace seaice
