// Monthly drift against the NSIDC-0116 climatology (climatology_comparison.h) on a crafted run:
// a lattice of cells moving uniformly, so the model's monthly mean at every covered point is that
// velocity exactly and the statistics can be recomputed by hand from the points.
#include "seaice/observations/climatology_comparison.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model_run_writer.h"

namespace seaice {
namespace {

const double kU = 0.05, kV = -0.02;  // m/s, plane components

std::string uniformRun() {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "seaice_climatology_comparison_run").string();
  std::vector<testing::CellRecord> records;
  long long id = 0;
  for (double y0 = -1.0e6; y0 <= 1.0e6; y0 += 1.0e5) {
    for (double x0 = -1.0e6; x0 <= 1.0e6; x0 += 1.0e5, ++id) {
      for (int k = 0; k <= 20; ++k) {  // 10 days, 12-hourly
        const double t = 43200.0 * k;
        testing::CellRecord r{t, id, x0 + kU * t, y0 + kV * t, kU, kV};
        r.area = 1e10;
        if (k > 0) {
          r.u_mean = kU;
          r.v_mean = kV;
          r.mean_velocity_interval = 43200.0;
        }
        records.push_back(r);
      }
    }
  }
  testing::writeCellsNc(dir, records);
  return dir;
}

TEST(ClimatologyComparison, UniformDriftAgainstTheJanuaryClimatology) {
  ClimatologyComparisonOptions options;
  options.run = uniformRun();
  options.output = options.run + "/comparison";
  const ModelRun run = ModelRun::read(options.run);
  const ClimatologyComparison c = compareWithClimatology(run, options);
  ASSERT_EQ(c.months.size(), 1u);
  const MonthlyDriftComparison& january = c.months[0];
  EXPECT_EQ(january.year, 2024);
  EXPECT_EQ(january.month, 1);
  EXPECT_EQ(january.days, 10);
  // The lattice spans 2000 km (moving 43 km east, 17 km south): 100 km points inside it, about
  // (2000 / 100)^2 minus the land and the climatology's gaps, and no point beyond its reach.
  ASSERT_GT(january.points, 150);
  ASSERT_EQ(static_cast<std::size_t>(january.points), c.points.size());
  double squared = 0.0, clim_speed = 0.0;
  for (const ComparisonPoint& p : c.points) {
    EXPECT_NEAR(p.model_u, kU, 1e-12);  // Shepard interpolation of a uniform field
    EXPECT_NEAR(p.model_v, kV, 1e-12);
    EXPECT_LT(std::max(std::abs(p.x), std::abs(p.y)), 1.0e6 + 2.0e5 + 5e4);  // coverage 200 km
    squared += std::pow(p.model_u - p.climatology_u, 2) + std::pow(p.model_v - p.climatology_v, 2);
    clim_speed += std::hypot(p.climatology_u, p.climatology_v);
  }
  const double n = static_cast<double>(c.points.size());
  EXPECT_NEAR(january.rms_difference, std::sqrt(squared / n), 1e-12);
  EXPECT_NEAR(january.model_speed, std::hypot(kU, kV), 1e-12);
  EXPECT_NEAR(january.climatology_speed, clim_speed / n, 1e-12);
  EXPECT_NEAR(january.speed_ratio, std::hypot(kU, kV) / (clim_speed / n), 1e-12);
  // A spatially constant model field has no pattern to correlate.
  EXPECT_TRUE(std::isnan(january.vector_correlation));
  // January climatological drift in the central Arctic: a few cm/s (NSIDC-0116).
  EXPECT_GT(january.climatology_speed, 0.01);
  EXPECT_LT(january.climatology_speed, 0.08);

  ASSERT_EQ(runClimatologyComparison(options), 0);
  std::ifstream in(options.output + "/climatology.json");
  const auto json = nlohmann::json::parse(in);
  EXPECT_EQ(json["months"].size(), 1u);
  EXPECT_NEAR(json["all"]["rms_difference_m_per_s"].get<double>(), january.rms_difference, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(options.output + "/climatology_points.csv"));
  std::filesystem::remove_all(options.run);
}

TEST(ClimatologyComparison, BadInputIsRefused) {
  ClimatologyComparisonOptions options;
  options.output = "/tmp/seaice_never_written";
  EXPECT_EQ(runClimatologyComparison(options), 2);  // no run
  options.run = "/no/such/run";
  EXPECT_EQ(runClimatologyComparison(options), 1);
  options.stride = 0;
  EXPECT_EQ(runClimatologyComparison(options), 2);
  EXPECT_FALSE(std::filesystem::exists(options.output));
}

}  // namespace
}  // namespace seaice
