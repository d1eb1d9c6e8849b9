// Ice arch in a channel (experiments/scenes/channel-arch.toml, docs/scenes.md): a 100 km long pack
// upstream of a 60 km gap between two headlands, wind along the channel. For weak wind the pack
// jams in the funnel and no ice passes the gap; for strong wind the arch breaks and ice streams
// through. Measured as the ice volume more than one cell spacing past the constriction after 3
// days, relative to the volume free drift would carry through the gap in that time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene_checks.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

double passedOverFreeDriftFlux(double wind_speed /* m/s */,
                               const std::string& stress_divergence = "centred",
                               bool free_edge_pressure = false) {
  const Scene scene = loadScene(
      SEAICE_SOURCE_DIR "/experiments/scenes/channel-arch.toml",
      {"forcing.wind.u_m_per_s=" + std::to_string(wind_speed),
       "numerics.stress_divergence=" + stress_divergence,
       std::string("numerics.free_edge_pressure=") + (free_edge_pressure ? "true" : "false")});
  Model model(scene);
  while (model.time() < scene.info.duration - 1.0) model.step();
  const auto& p = scene.physics;
  const double free_drift = wind_speed * std::sqrt(p.air_density * p.air_drag_coefficient /
                                                   (p.water_density * p.water_drag_coefficient));
  const double flux = free_drift * scene.initial.thickness * scene.domain.constriction_gap *
                      scene.info.duration;  // m^3, free drift through the gap
  const auto& c = model.cells();
  double passed = 0.0;  // m^3, still in the domain past the gap
  double speed = 0.0;   // m/s, mean over those cells
  int n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    // Past the throat by more than a cell spacing: the cells of a holding arch sit in the throat.
    if (c.x[i] <= scene.domain.constriction_x + scene.numerics.initial_spacing) continue;
    passed += c.ice_volume[i];
    speed += std::hypot(c.u[i], c.v[i]);
    ++n;
  }
  passed -= model.budget().left_domain;  // ice that went on through the open east side
  const double ratio = passed / flux;
  std::printf(
      "channel-arch U = %.1f m/s, %s%s: %d cells past the gap (mean speed / free drift %.3f), "
      "passed volume / free-drift gap flux = %.3f\n",
      wind_speed, stress_divergence.c_str(), free_edge_pressure ? ", free edge" : "", n,
      n > 0 ? speed / n / free_drift : 0.0, ratio);
  return ratio;
}

TEST(ChannelArch, HoldsForWeakWind) { EXPECT_LT(passedOverFreeDriftFlux(2.0), 0.05); }

TEST(ChannelArch, BreaksForStrongWind) { EXPECT_GT(passedOverFreeDriftFlux(20.0), 0.3); }

// The energy-consistent stress force (numerics.stress_divergence) holds and breaks the same way.
TEST(ChannelArch, EnergyConsistentHoldsForWeakWindAndBreaksForStrong) {
  EXPECT_LT(passedOverFreeDriftFlux(2.0, "energy-consistent"), 0.05);
  EXPECT_GT(passedOverFreeDriftFlux(20.0, "energy-consistent"), 0.3);
}

// And with the free-edge condition (numerics.free_edge_pressure), as ridging-1d runs: the pack's
// upwind edge and the ice streaming out of the gap are free edges.
TEST(ChannelArch, EnergyConsistentWithFreeEdgeHoldsForWeakWindAndBreaksForStrong) {
  EXPECT_LT(passedOverFreeDriftFlux(2.0, "energy-consistent", true), 0.05);
  EXPECT_GT(passedOverFreeDriftFlux(20.0, "energy-consistent", true), 0.3);
}

// RMS daily displacement speed (m/s) of all cells over days 5-10 at U = 2 m/s, where the arch
// holds and the ice should be at rest.
double restMotion(const std::vector<std::string>& settings) {
  std::vector<std::string> all = {"forcing.wind.u_m_per_s=2", "scene.duration_days=10"};
  all.insert(all.end(), settings.begin(), settings.end());
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/channel-arch.toml", all);
  Model model(scene);
  test::DailyDisplacement moved;
  double next_sample = 5.0 * 86400.0;  // s
  while (model.time() < scene.info.duration - 1.0) {
    model.step();
    if (model.time() < next_sample - 1.0) continue;
    next_sample += 86400.0;
    moved.sample(model.cells());
  }
  EXPECT_GT(moved.count(), 100u);
  return moved.rms();
}

// The held pack at rest (docs/scenes.md, open problems item 5): with the scene's energy-consistent
// force and free edge the RMS daily displacement speed is 0.012 m/s (the upwind edge spreading
// under its own pressure); with the paper's centred differences the pack creeps on at 0.059 m/s.
TEST(ChannelArch, HeldPackIsAtRestWithTheEnergyConsistentForce) {
  const double scene_settings = restMotion({});
  const double centred =
      restMotion({"numerics.stress_divergence=centred", "numerics.free_edge_pressure=false"});
  std::printf(
      "channel-arch at rest, days 5-10: RMS displacement %.4f m/s (scene), %.4f (centred)\n",
      scene_settings, centred);
  EXPECT_LT(scene_settings, 0.025);
  EXPECT_GT(centred, 0.04);
}

// The headlands are land: the free edge needs the land cover to tell them from open water, which
// the paper's tessellation with coastal generators does not use, so that combination is refused.
TEST(ChannelArch, FreeEdgeWithCoastalGeneratorsIsRefusedWhereThereIsLand) {
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/channel-arch.toml",
                                {"numerics.voronoi_coastal_cells=true"});
  try {
    Model model(scene);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("numerics.free_edge_pressure"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace seaice
