// The pan-Arctic 2024 scene on real data: initial state, one day of the full model, the budget.
// The 10-day run of the issue is in arctic_scene_long_test.cc (label `long`).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "seaice/model/engine/model.h"
#include "seaice/model/processes/shore.h"

namespace seaice {
namespace {

const std::string kScene = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml";

bool haveCoastline() { return std::filesystem::exists(kGshhgBinnedLowPath); }

TEST(ArcticScene, InitialCellsAreOnWaterAwayFromLandWithPiomasIce) {
  if (!haveCoastline()) GTEST_SKIP() << kGshhgBinnedLowPath << " absent (Debian gmt-gshhg-low)";
  const Scene scene = loadScene(kScene);
  const Model model(scene);
  const IceCells& c = model.cells();
  // PIOMAS January north of 65N on a 100 km lattice: several hundred cells, thousands of coastal
  // cells every 25 km.
  EXPECT_GT(c.size(), 500u);
  EXPECT_LT(c.size(), 1500u);
  EXPECT_GT(model.coast().size(), 2000u);
  const MapProjection& projection = *model.projection();
  const CoastlineShore shore(scene.domain, projection, scene.numerics.coast_spacing);
  double volume = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Point2 p(c.x[i], c.y[i]);
    ASSERT_FALSE(shore.landMask().isLand(p)) << "cell " << i << " starts on land";
    // Every ice cell starts at least half a spacing (50 km) from land.
    EXPECT_GE(shore.landMask().distanceToCoast(p), 0.5 * scene.numerics.initial_spacing - 1.0);
    EXPECT_GE(projection.inverse(p).lat_deg, 65.0);
    EXPECT_GT(c.thickness(i), 0.0);
    // The stored fields, not compactness(), which caps at 1: the ice area is finite, positive
    // and A = min(1, h / h_full) of the mean thickness, as docs/arctic.md prescribes (to rounding
    // of the products with the Voronoi area).
    ASSERT_TRUE(std::isfinite(c.ice_area[i]) && std::isfinite(c.area[i])) << "cell " << i;
    EXPECT_GT(c.ice_area[i], 0.0) << "cell " << i;
    const double prescribed =
        std::min(1.0, c.thickness(i) / scene.initial.full_compactness_thickness);
    EXPECT_NEAR(c.ice_area[i] / c.area[i], prescribed, 1e-12) << "cell " << i;
    volume += c.ice_volume[i];
  }
  // Arctic ice volume north of 65N in January: O(10^4) km^3 (PIOMAS 1993 winter: ~25,000 km^3
  // pan-Arctic).
  EXPECT_GT(volume, 8.0e12);
  EXPECT_LT(volume, 3.0e13);
}

TEST(ArcticScene, OneDayRunsWithAClosedBudgetAndPlausibleDrift) {
  if (!haveCoastline()) GTEST_SKIP() << kGshhgBinnedLowPath << " absent (Debian gmt-gshhg-low)";
  omp_set_num_threads(2);
  Model model(loadScene(kScene));
  const double v0 = model.iceVolume();
  for (int s = 0; s < 2; ++s) model.step();
  const IceCells& c = model.cells();
  double mean_speed = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_TRUE(std::isfinite(c.x[i]) && std::isfinite(c.u[i]) && std::isfinite(c.v[i]));
    ASSERT_TRUE(std::isfinite(c.ice_volume[i]));
    mean_speed += std::hypot(c.u[i], c.v[i]);
  }
  mean_speed /= static_cast<double>(c.size());
  std::cout << "arctic-2024 day 1: " << c.size() << " cells, mean speed " << mean_speed
            << " m/s, substeps " << model.counters().substeps_accepted << "\n";
  // Winter pack drift: a few cm/s on average (buoys: mean ~0.1 m/s).
  EXPECT_GT(mean_speed, 0.01);
  EXPECT_LT(mean_speed, 0.3);
  EXPECT_LT(model.counters().max_speed, 1.5);
  const double booked = model.budget().total();
  EXPECT_NEAR(model.iceVolume() - v0, booked, 1e-9 * v0);
  EXPECT_GT(model.budget().thermodynamics, 0.0);  // January: the ice grows
}

TEST(ArcticScene, ForcingOutsideTheFileIsRefusedNamingIt) {
  if (!haveCoastline()) GTEST_SKIP() << kGshhgBinnedLowPath << " absent (Debian gmt-gshhg-low)";
  Model model(loadScene(kScene, {"scene.start_date=\"2023-06-01\""}));
  try {
    model.step();
    FAIL() << "a start before the forcing file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("slp-iabp-2024.nc"), std::string::npos) << e.what();
  }
}

// The climatological variant: FNOC monthly winds on a longitude/latitude grid (sampled through
// PROJ, hence serially) drive the same Arctic scene.
TEST(ArcticScene, FnocClimatologySceneRuns) {
  const std::string fnoc = "/usr/share/ferret-vis/data/monthly_navy_winds.cdf";
  if (!haveCoastline() || !std::filesystem::exists(fnoc)) GTEST_SKIP() << fnoc << " absent";
  omp_set_num_threads(2);
  Model model(loadScene(std::string(SEAICE_SOURCE_DIR) +
                        "/experiments/scenes/arctic-fnoc-climatology.toml"));
  model.step();
  std::vector<double> wu, wv;
  model.windAtCells(wu, wv);
  double mean_wind = 0.0;
  for (std::size_t i = 0; i < wu.size(); ++i) {
    ASSERT_TRUE(std::isfinite(wu[i]) && std::isfinite(wv[i]));
    ASSERT_TRUE(std::isfinite(model.cells().u[i]));
    mean_wind += std::hypot(wu[i], wv[i]);
  }
  mean_wind /= static_cast<double>(wu.size());
  // Monthly mean January surface winds over the Arctic Ocean: a few m/s.
  EXPECT_GT(mean_wind, 0.5);
  EXPECT_LT(mean_wind, 15.0);
  EXPECT_LT(model.counters().max_speed, 1.0);
}

TEST(ArcticScene, MissingForcingFileIsRefusedNamingTheKey) {
  try {
    loadScene(kScene, {"forcing.wind.file=\"data/forcing/no-such-file.nc\""});
    FAIL() << "a missing forcing file was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("forcing.wind.file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace seaice

namespace seaice {
namespace {

// The analytic circulation: clockwise about the gyre centre with its peak at 400 km, and the
// drift along its axis towards Fram Strait.
TEST(ArcticCirculation, GyreIsAnticyclonicAndDriftPointsToFramStrait) {
  const MapProjection plane;
  const ArcticCirculationCurrent current(plane, 0.03, 0.02);
  const Point2 centre = plane.forward(-150.0, 75.0);
  // 400 km "east" of the centre in the plane: velocity is -k x r, i.e. (r.y, -r.x) direction.
  const Eigen::Vector2d at_peak = current.at(centre.x() + 400.0e3, centre.y(), 0.0);
  EXPECT_NEAR(at_peak.x(), 0.0, 2e-3);  // the drift adds at most a little here
  EXPECT_LT(at_peak.y(), -0.025);       // clockwise: southward in the plane at +x
  const Eigen::Vector2d at_centre = current.at(centre.x(), centre.y(), 0.0);
  EXPECT_LT(at_centre.norm(), 0.005);
  // On the drift axis, half way: speed ~ 2 cm/s towards Fram Strait.
  const Point2 a = plane.forward(140.0, 78.0), b = plane.forward(0.0, 80.0);
  const Point2 mid = 0.5 * (a + b);
  const Eigen::Vector2d on_axis = current.at(mid.x(), mid.y(), 0.0);
  EXPECT_GT(on_axis.dot((b - a).normalized()), 0.018);
  // Far away (Norwegian Sea): nearly nothing.
  const Point2 far = plane.forward(5.0, 66.0);
  EXPECT_LT(current.at(far.x(), far.y(), 0.0).norm(), 0.003);
}

}  // namespace
}  // namespace seaice
