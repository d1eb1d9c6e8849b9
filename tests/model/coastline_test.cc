#include "seaice/model/geometry/coastline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

namespace seaice {
namespace {

namespace fs = std::filesystem;

double percentile(std::vector<double> values, double fraction) {
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(fraction * (values.size() - 1))];
}

// Distance from p to the nearest edge of the rings, by brute force.
double bruteForceDistance(const std::vector<std::vector<Point2>>& rings, const Point2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& ring : rings)
    for (size_t i = 0; i < ring.size(); ++i) {
      const Point2 a = ring[i], b = ring[(i + 1) % ring.size()];
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - p).norm());
    }
  return best;
}

TEST(ProjectedLandMask, MatchesBruteForceOnSyntheticStarPolygons) {
  // Three star-shaped islands (non-convex), one crossing the lookup-grid edge.
  std::vector<std::vector<Point2>> rings;
  std::mt19937 random(42);
  std::uniform_real_distribution<double> radius(150e3, 400e3);
  for (const Point2& centre : {Point2(0, 0), Point2(900e3, -300e3), Point2(1900e3, 1900e3)}) {
    std::vector<Point2> ring;
    for (int k = 0; k < 37; ++k) {
      const double angle = 2 * std::numbers::pi * k / 37;
      ring.push_back(centre + radius(random) * Point2(std::cos(angle), std::sin(angle)));
    }
    rings.push_back(ring);
  }
  ProjectedLandMaskOptions options;
  options.lookup_half_width = 2000e3;
  options.lookup_cell_size = 40e3;
  ProjectedLandMask mask(rings, options);
  std::uniform_real_distribution<double> coordinate(-700e3, 2500e3);
  int land = 0;
  for (int i = 0; i < 20000; ++i) {
    const Point2 p(coordinate(random), coordinate(random));
    const bool expected = mask.isLandBruteForce(p);
    ASSERT_EQ(mask.isLand(p), expected) << p.transpose();
    land += expected;
    if (i % 10 == 0) {
      EXPECT_NEAR(mask.distanceToCoast(p), bruteForceDistance(rings, p), 1e-6) << p.transpose();
    }
  }
  EXPECT_GT(land, 500);  // the test exercises both answers
}

class RealCoast : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kGshhgCrudeLandShapefile))
      GTEST_SKIP() << "python-cartopy-data absent: " << kGshhgCrudeLandShapefile;
    if (!fs::exists(kGshhgBinnedLowPath))
      GTEST_SKIP() << "gmt-gshhg-low absent: " << kGshhgBinnedLowPath;
  }
  MapProjection projection_;
};

TEST_F(RealCoast, CrudeShapefileMask) {
  // The crude polygons are jagged (Spitsbergen has 26 vertices, and 78.5 N 16 E falls in a notch
  // of Isfjorden there), so only large features are checked.
  const ProjectedLandMask mask = ProjectedLandMask::fromShapefile(projection_);
  EXPECT_TRUE(mask.isLand(projection_.forward(-40.0, 75.0)));   // Greenland interior
  EXPECT_TRUE(mask.isLand(projection_.forward(100.0, 65.0)));   // central Siberia
  EXPECT_FALSE(mask.isLand(projection_.forward(0.0, 90.0)));    // North Pole
  EXPECT_FALSE(mask.isLand(projection_.forward(150.0, 80.0)));  // Arctic Ocean north of Siberia
}

TEST_F(RealCoast, KnownLandAndOceanPoints) {
  const auto build_start = std::chrono::steady_clock::now();
  const ProjectedLandMask mask = ProjectedLandMask::fromGshhgBinned(projection_);
  std::printf(
      "ProjectedLandMask from binned GSHHG low built in %.3f s\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count());
  EXPECT_TRUE(mask.isLand(projection_.forward(-40.0, 75.0)));  // Greenland interior
  // Svalbard: 78.5 N 16 E lies on the shore of Nordfjorden (0.5 km from the coast in GSHHG
  // intermediate, 1.9 km into the fjord in low resolution), so the low-resolution check uses
  // Spitsbergen's interior at 78.7 N 17 E and the intermediate file checks 78.5 N 16 E itself.
  EXPECT_TRUE(mask.isLand(projection_.forward(17.0, 78.7)));  // Svalbard (Spitsbergen)
  EXPECT_LT(mask.distanceToCoast(projection_.forward(16.0, 78.5)), 3e3);
  EXPECT_TRUE(mask.isLand(projection_.forward(100.0, 65.0)));    // central Siberia
  EXPECT_FALSE(mask.isLand(projection_.forward(0.0, 90.0)));     // North Pole
  EXPECT_FALSE(mask.isLand(projection_.forward(150.0, 80.0)));   // Arctic Ocean north of Siberia
  EXPECT_FALSE(mask.isLand(projection_.forward(-150.0, 75.0)));  // Beaufort Sea
  // Greenland's interior is several hundred km from its coast; the pole is ~700 km from land.
  EXPECT_GT(mask.distanceToCoast(projection_.forward(-40.0, 75.0)), 200e3);
  EXPECT_GT(mask.distanceToCoast(projection_.forward(0.0, 90.0)), 600e3);
  EXPECT_LT(mask.distanceToCoast(projection_.forward(0.0, 90.0)), 900e3);

  // Fast path equals the exact test, and 100k queries are timed (reported, not asserted).
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-4000e3, 4000e3);
  std::vector<Point2> points(100000);
  for (auto& p : points) p = Point2(coordinate(random), coordinate(random));
  const auto start = std::chrono::steady_clock::now();
  int land = 0;
  for (const auto& p : points) land += mask.isLand(p);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("ProjectedLandMask: %zu edges, 100000 isLand queries in %.4f s (%d land)\n",
              mask.edgeCount(), seconds, land);
  RecordProperty("isLand_100k_seconds", std::to_string(seconds));
  for (size_t i = 0; i < points.size(); i += 50) {
    ASSERT_EQ(mask.isLand(points[i]), mask.isLandBruteForce(points[i])) << points[i].transpose();
  }
}

TEST_F(RealCoast, IntermediateResolutionSvalbard) {
  const std::string path = "/usr/share/gmt-gshhg/binned_GSHHS_i.nc";
  if (!fs::exists(path)) GTEST_SKIP() << "GSHHG intermediate absent: " << path;
  ProjectedLandMaskOptions options;
  options.min_latitude_deg = 70.0;  // only the far north, to keep the test fast
  const ProjectedLandMask mask = ProjectedLandMask::fromGshhgBinned(projection_, path, options);
  EXPECT_TRUE(mask.isLand(projection_.forward(16.0, 78.5)));
  EXPECT_TRUE(mask.isLand(projection_.forward(-40.0, 75.0)));
  EXPECT_FALSE(mask.isLand(projection_.forward(150.0, 80.0)));
}

TEST_F(RealCoast, CoastalCellsEvery25KilometresNorthOf60) {
  CoastRegion region;
  region.min_latitude_deg = 60.0;
  const double spacing = 25e3;  // m
  const CoastalCells cells = coastalCells(projection_, region, spacing);
  std::vector<double> consecutive;  // m
  for (const auto& run : cells.runs)
    for (size_t i = 1; i < run.size(); ++i) consecutive.push_back((run[i] - run[i - 1]).norm());
  const std::vector<Point2> all = cells.all();
  ASSERT_GT(all.size(), 2000u);
  const double median = percentile(consecutive, 0.5);
  const double p95 = percentile(consecutive, 0.95);
  const double p05 = percentile(consecutive, 0.05);
  std::printf(
      "coastal cells: %zu points in %zu runs; consecutive spacing p05 %.0f, median %.0f, "
      "p95 %.0f m\n",
      all.size(), cells.runs.size(), p05, median, p95);
  EXPECT_NEAR(median, spacing, 0.1 * spacing);
  EXPECT_NEAR(p95, spacing, 0.1 * spacing);
  // No two points closer than half the spacing (brute force over all pairs in a sorted sweep).
  std::vector<Point2> sorted = all;
  std::sort(sorted.begin(), sorted.end(),
            [](const Point2& a, const Point2& b) { return a.x() < b.x(); });
  double closest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < sorted.size(); ++i)
    for (size_t j = i + 1; j < sorted.size() && sorted[j].x() - sorted[i].x() < closest; ++j)
      closest = std::min(closest, (sorted[j] - sorted[i]).norm());
  EXPECT_GE(closest, 0.5 * spacing);
  // Every point is north of 60 N, and lies on the coast of the (coarser) land polygons.
  const ProjectedLandMask mask = ProjectedLandMask::fromGshhgBinned(projection_);
  std::vector<double> offsets;
  for (const auto& p : all) {
    EXPECT_GE(projection_.inverse(p).lat_deg, 60.0 - 1e-9);
    offsets.push_back(mask.distanceToCoast(p));
  }
  std::printf(
      "distance from coast points to the land mask's coast: median %.0f m, "
      "p95 %.0f m\n",
      percentile(offsets, 0.5), percentile(offsets, 0.95));
  // Same coastline; the mask follows edges straight in lon/lat, the cells chords in the plane.
  EXPECT_LT(percentile(offsets, 0.95), 1e3);
}

TEST_F(RealCoast, RegionPolygonRestrictsThePoints) {
  CoastRegion region;
  region.min_latitude_deg = 50.0;
  // A square of 1000 km around Svalbard's centre.
  const Point2 svalbard = projection_.forward(17.0, 78.5);
  for (const Point2& corner :
       {Point2(-5e5, -5e5), Point2(5e5, -5e5), Point2(5e5, 5e5), Point2(-5e5, 5e5)})
    region.polygon.push_back(svalbard + corner);
  const auto points = coastalCellPositions(projection_, region);
  ASSERT_GT(points.size(), 50u);
  for (const auto& p : points) {
    EXPECT_LE(std::abs(p.x() - svalbard.x()), 5e5);
    EXPECT_LE(std::abs(p.y() - svalbard.y()), 5e5);
  }
}

TEST(Coastline, MissingFileNamed) {
  try {
    readGshhgCoastlines("/nonexistent/binned_GSHHS_l.nc");
    FAIL();
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/binned_GSHHS_l.nc"), std::string::npos);
  }
  EXPECT_THROW(ProjectedLandMask::fromShapefile(MapProjection(), "/nonexistent/x.shp"),
               std::runtime_error);
}

}  // namespace
}  // namespace seaice
