// Land inside convex polygons (land_cover.h): exact for land made of whole pixels, within a pixel
// of the truth for a slanted coast, continuous as a polygon moves, and the Voronoi cells' water
// areas adding up to the domain's water.
#include "seaice/model/geometry/land_cover.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "seaice/model/numerics/voronoi.h"

namespace seaice {
namespace {

// Area of a convex polygon on the side x <= a of a vertical line, by clipping: the reference.
double areaLeftOf(const std::vector<Point2>& polygon, double a) {
  std::vector<Point2> out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& p = polygon[i];
    const Point2& q = polygon[(i + 1) % n];
    if (p.x() <= a) out.push_back(p);
    if ((p.x() <= a) != (q.x() <= a)) out.push_back(p + (a - p.x()) / (q.x() - p.x()) * (q - p));
  }
  Polygon clipped{out};
  return std::abs(clipped.area());
}

std::vector<Point2> regularPolygon(const Point2& centre, double radius, int sides, double turn) {
  std::vector<Point2> p;
  for (int k = 0; k < sides; ++k) {
    const double angle = turn + 2.0 * std::numbers::pi * k / sides;
    p.emplace_back(centre.x() + radius * std::cos(angle), centre.y() + radius * std::sin(angle));
  }
  return p;
}

const Eigen::AlignedBox2d kBox(Point2(0.0, 0.0), Point2(100.0e3, 80.0e3));  // m

TEST(LandCover, HalfPlaneOnPixelEdgesIsExact) {
  // Land x < 40 km, pixels of 2 km: the coast is a pixel edge, so every pixel is wholly land or
  // water and the land in any polygon is its part left of the line.
  const double a = 40.0e3;  // m
  LandCover land([&](const Point2& p) { return p.x() < a; }, kBox, 2.0e3);
  EXPECT_TRUE(land.hasLand());
  EXPECT_NEAR(land.totalLandArea(), a * 80.0e3, 1e-9 * a * 80.0e3);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> cx(10.0e3, 90.0e3), cy(15.0e3, 65.0e3), rr(1.0e3, 14.0e3),
      turn(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<Point2> polygon =
        regularPolygon({cx(random), cy(random)}, rr(random), 3 + trial % 7, turn(random));
    const double expected = areaLeftOf(polygon, a);
    EXPECT_NEAR(land.landAreaIn(polygon), expected, 1e-6 * (1.0 + expected)) << trial;
  }
  // Orientation does not matter.
  std::vector<Point2> square{
      {30.0e3, 10.0e3}, {50.0e3, 10.0e3}, {50.0e3, 30.0e3}, {30.0e3, 30.0e3}};
  const double ccw = land.landAreaIn(square);
  std::reverse(square.begin(), square.end());
  EXPECT_NEAR(land.landAreaIn(square), ccw, 1e-6);
  EXPECT_NEAR(ccw, 10.0e3 * 20.0e3, 1e-3);
}

TEST(LandCover, SlantedCoastWithinAPixel) {
  // Land below the line y = 0.37 x + 11 km: pixels the coast crosses hold their 4 x 4 sampled
  // fraction, so the land in a polygon is within (pixel side) x (coast length inside it) / 4.
  const double r = 2.0e3;  // m
  const auto below = [](const Point2& p) { return p.y() < 0.37 * p.x() + 11.0e3; };
  LandCover land(below, kBox, r);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> cx(20.0e3, 80.0e3), cy(20.0e3, 50.0e3), rr(5.0e3, 20.0e3);
  for (int trial = 0; trial < 50; ++trial) {
    const double radius = rr(random);  // m
    const std::vector<Point2> polygon = regularPolygon({cx(random), cy(random)}, radius, 6, 0.1);
    // Reference by fine sampling (0.1 km).
    double reference = 0.0;
    Eigen::AlignedBox2d box;
    for (const Point2& p : polygon) box.extend(p);
    const double step = 100.0;  // m
    const Polygon shape{polygon};
    for (double y = box.min().y() + 0.5 * step; y < box.max().y(); y += step) {
      for (double x = box.min().x() + 0.5 * step; x < box.max().x(); x += step) {
        if (below({x, y}) && shape.contains({x, y})) reference += step * step;
      }
    }
    // The coast inside the polygon is at most its diameter 2 R long (times 1.1 for the slope
    // across pixels); the sampled fractions err by at most a quarter pixel across it, the fine
    // reference by a sample step.
    const double chord = 2.2 * radius;  // m
    const double tolerance = 0.25 * r * chord + step * chord;
    EXPECT_NEAR(land.landAreaIn(polygon), reference, tolerance) << trial;
  }
}

TEST(LandCover, ContinuousAsAPolygonMoves) {
  // A disc-shaped island; a hexagon slid across its coast in 1 m steps changes its land by at
  // most (perimeter x 1 m): no jumps when an edge crosses a pixel.
  const Point2 island(50.0e3, 40.0e3);
  LandCover land([&](const Point2& p) { return (p - island).norm() < 15.0e3; }, kBox, 2.0e3);
  const double radius = 8.0e3;            // m
  const double perimeter = 6.0 * radius;  // m, of the regular hexagon
  double previous = land.landAreaIn(regularPolygon({25.0e3, 40.0e3}, radius, 6, 0.3));
  for (int k = 1; k <= 4000; ++k) {
    const double x = 25.0e3 + k * 1.0;  // m
    const double now = land.landAreaIn(regularPolygon({x, 40.0e3}, radius, 6, 0.3));
    ASSERT_LE(std::abs(now - previous), perimeter * 1.0 + 1e-6) << x;
    previous = now;
  }
  // The island's area from the raster is within 1% of pi R^2.
  const double disc = std::numbers::pi * 15.0e3 * 15.0e3;
  EXPECT_NEAR(land.totalLandArea(), disc, 0.01 * disc);
}

TEST(LandCover, VoronoiWaterAreasAddUpToTheWater) {
  // Land x < 40 km in a 100 x 80 km domain; random generators in the water: the cells' water
  // areas sum to the water area, and a cell wholly in the water keeps its full Voronoi area.
  const double a = 40.0e3;  // m
  LandCover land([&](const Point2& p) { return p.x() < a; }, kBox, 2.0e3);
  const Polygon domain = Polygon::rectangle(0.0, 0.0, 100.0e3, 80.0e3);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> ux(a, 100.0e3), uy(0.0, 80.0e3);
  std::vector<Point2> generators;
  for (int k = 0; k < 60; ++k) generators.emplace_back(ux(random), uy(random));
  const std::vector<double> water = voronoiCellAreas(generators, domain, &land);
  const std::vector<double> full = voronoiCellAreas(generators, domain);
  const double total = std::accumulate(water.begin(), water.end(), 0.0);
  EXPECT_NEAR(total, (100.0e3 - a) * 80.0e3, 1e-6 * total);
  int untouched = 0;
  for (std::size_t k = 0; k < generators.size(); ++k) {
    EXPECT_LE(water[k], full[k] + 1e-6);
    if (generators[k].x() > a + 30.0e3) {
      // Far from the coast: the Voronoi cell cannot reach it with 60 cells in 60 x 80 km.
      EXPECT_NEAR(water[k], full[k], 1e-6 * full[k]);
      ++untouched;
    }
  }
  EXPECT_GT(untouched, 0);
}

TEST(LandCover, RefusesBadRasters) {
  const auto none = [](const Point2&) { return false; };
  EXPECT_THROW(LandCover(none, kBox, 0.0), std::invalid_argument);
  EXPECT_THROW(LandCover(none, kBox, std::nan("")), std::invalid_argument);
  EXPECT_THROW(LandCover(none, kBox, 1.0), std::invalid_argument);  // 8e9 pixels
  EXPECT_THROW(LandCover(none, Eigen::AlignedBox2d(), 1.0e3), std::invalid_argument);
  const LandCover empty(none, kBox, 5.0e3);
  EXPECT_FALSE(empty.hasLand());
  EXPECT_EQ(empty.landAreaIn(regularPolygon({50.0e3, 40.0e3}, 10.0e3, 5, 0.0)), 0.0);
}

}  // namespace
}  // namespace seaice
