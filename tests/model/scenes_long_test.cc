// Full-length idealized scenes (label long): ridging-1d against its analytic profile, the Hunke
// (2001) box for 10 days and the Mehlmann et al. (2021) cyclone for 2 days at full resolution.
// Results: docs/scenes.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "scene_checks.h"

namespace seaice {
namespace {

const std::string kScenes = SEAICE_SOURCE_DIR "/experiments/scenes/";

// ridging-1d: the steady state is the analytic h(x) = (2 tau_a / P*) (x - x_edge), with x_edge
// fixed by the ice volume. The scene uses the energy-consistent stress force and the free-edge
// condition (docs/scenes.md): without the first the ice never comes to rest (growing viscous modes,
// RMS displacement speed 0.076 m/s over days 31-50), without the second the edge is not felt and
// the pack creeps into the wall as a block. Checks, on the daily states of the last 20 of the 50
// days, in the band 2 L from the side walls, from 2 L beyond the front to 2 L from the coast:
// - the pooled least-squares slope within 5% of 2 tau_a / P*;
// - the mean h in each of 5 bins along x within 5% of the analytic line, its edge from the volume
//   (not fitted: the centred form's pack lies 5-13% above it, with a cliff at 176 km);
// - the edge fitted at the analytic slope within 10 km of the volume's;
// - the RMS of the cells' daily displacement speed below 0.03 m/s: ice at rest is at rest.
TEST(Ridging1DLong, SteadyStateWithinFivePercentOfAnalyticProfileAndAtRest) {
  const Scene scene = loadScene(kScenes + "ridging-1d.toml");
  const auto& d = scene.domain;
  const double tau =
      scene.physics.air_density * scene.physics.air_drag_coefficient * scene.wind.u * scene.wind.u;
  const double slope = 2.0 * tau / scene.physics.ice_strength_pstar;  // 1
  const double width = d.y_max - d.y_min;                             // m
  const double margin = 2.0 * scene.numerics.sph_length;              // m
  Model model(scene);
  const double volume_edge = d.x_max - std::sqrt(2.0 * model.iceVolume() / (width * slope));  // m
  const double x_lo = volume_edge + 2.0 * margin, x_hi = d.x_max - margin;                    // m
  const double average_from = scene.info.duration - 20.0 * 86400.0;                           // s
  std::vector<double> xs, hs;  // m, m: pooled interior samples
  test::DailyDisplacement moved;
  double next_sample = average_from;
  while (model.time() < scene.info.duration - 1.0) {
    model.step();
    if (model.time() < next_sample - 1.0) continue;
    next_sample += 86400.0;
    const auto& c = model.cells();
    moved.sample(c);
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c.y[i] < d.y_min + margin || c.y[i] > d.y_max - margin) continue;
      if (c.x[i] < x_lo || c.x[i] > x_hi) continue;
      xs.push_back(c.x[i]);
      hs.push_back(c.thickness(i));
    }
  }
  ASSERT_GT(xs.size(), 200u);
  ASSERT_GT(moved.count(), 1000u);
  const double n = xs.size();
  double sx = 0, sh = 0, sxx = 0, sxh = 0, edge = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    sx += xs[k];
    sh += hs[k];
    sxx += xs[k] * xs[k];
    sxh += xs[k] * hs[k];
    edge += (xs[k] - hs[k] / slope) / n;
  }
  const double fitted_slope = (n * sxh - sx * sh) / (n * sxx - sx * sx);
  const double rms_moved = moved.rms();  // m/s
  std::printf(
      "ridging-1d: fitted edge %.1f km (volume-derived %.1f km), %zu samples, pooled "
      "slope / analytic %.4f, RMS daily displacement speed %.4f m/s\n",
      edge * 1e-3, volume_edge * 1e-3, xs.size(), fitted_slope / slope, rms_moved);
  EXPECT_NEAR(fitted_slope / slope, 1.0, 0.05);
  EXPECT_NEAR(edge, volume_edge, 10.0e3);
  EXPECT_LT(rms_moved, 0.03);
  const int bins = 5;
  for (int b = 0; b < bins; ++b) {
    const double lo = x_lo + b * (x_hi - x_lo) / bins, hi = lo + (x_hi - x_lo) / bins;
    double mx = 0, mh = 0;
    int count = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (xs[k] < lo || xs[k] >= hi) continue;
      mx += xs[k];
      mh += hs[k];
      ++count;
    }
    ASSERT_GT(count, 10) << "bin " << b;
    mx /= count;
    mh /= count;
    const double expected = slope * (mx - volume_edge);
    std::printf("  x %.0f-%.0f km: mean h %.4f m, analytic %.4f m (%+.2f%%)\n", lo * 1e-3,
                hi * 1e-3, mh, expected, 100.0 * (mh / expected - 1.0));
    EXPECT_NEAR(mh / expected, 1.0, 0.05) << "bin " << b;
  }
}

// The paper's setting: areas retessellated once per full step.
TEST(Hunke2001BoxLong, TenDaysAt16kmKeepInvariants) {
  const Scene scene =
      loadScene(kScenes + "hunke2001-box.toml", {"numerics.voronoi_update_hours=0"});
  const auto stats = test::runAndCheck(scene, 1.0);
  EXPECT_GT(stats.mean_speed, 0.01);
}

// With the areas retessellated every 2 h the 16 km box once reached 8 m/s on day 10: the cells
// crowded in the east wall's contact band had their compactness jump between 0.35 and 1 at each
// retessellation (the ice area capped at the new area), a pressure contrast of 0 against
// 700 kN/m; the compactness is now smoothed after every retessellation (docs/scenes.md).
TEST(Hunke2001BoxLong, TenDaysAt16kmWithTwoHourRetessellationKeepInvariants) {
  // 2 h is the default since session 6; set here so that the test keeps its meaning.
  const Scene scene =
      loadScene(kScenes + "hunke2001-box.toml", {"numerics.voronoi_update_hours=2"});
  const auto stats = test::runAndCheck(scene, 1.0);
  EXPECT_NEAR(stats.mean_speed, 0.115, 0.0115);  // CICE's day-10 mean, within 10%
  EXPECT_LT(stats.max_thickness, 15.0);
}

TEST(Mehlmann2021CycloneLong, TwoDaysAt8kmKeepInvariants) {
  const Scene scene = loadScene(kScenes + "mehlmann2021-cyclone.toml");
  const auto stats = test::runAndCheck(scene, 1.0);
  EXPECT_GT(stats.mean_speed, 0.005);
}

}  // namespace
}  // namespace seaice
