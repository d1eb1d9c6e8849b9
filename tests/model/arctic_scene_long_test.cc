// The 10-day run of arctic-2024 (label `long`: about two minutes on 2 cores).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>

#include "seaice/model/engine/model.h"

namespace seaice {
namespace {

TEST(ArcticSceneLong, TenDays) {
  if (!std::filesystem::exists(kGshhgBinnedLowPath)) GTEST_SKIP() << "GSHHG absent";
  omp_set_num_threads(2);
  Model model(loadScene(std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml"));
  const std::size_t n0 = model.cells().size();
  const double v0 = model.iceVolume();
  for (int s = 0; s < 20; ++s) model.step();
  const IceCells& c = model.cells();
  double mean_speed = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_TRUE(std::isfinite(c.x[i]) && std::isfinite(c.u[i]) && std::isfinite(c.v[i]));
    mean_speed += std::hypot(c.u[i], c.v[i]);
  }
  mean_speed /= static_cast<double>(c.size());
  std::cout << "arctic-2024 10 days: cells " << n0 << " -> " << c.size() << ", mean speed "
            << mean_speed << " m/s, volume " << v0 << " -> " << model.iceVolume() << " m^3\n";
  EXPECT_GT(c.size(), n0 / 2);
  EXPECT_LT(c.size(), 2 * n0);
  EXPECT_GT(mean_speed, 0.01);
  EXPECT_LT(mean_speed, 0.3);
  EXPECT_NEAR(model.iceVolume() - v0, model.budget().total(), 1e-9 * v0);
}

}  // namespace
}  // namespace seaice
