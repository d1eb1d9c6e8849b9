// Voronoi cell areas: partition of the domain, exact lattice cells, an independent half-plane
// construction, and the degenerate cases (1 or 2 generators, collinear, coincident, outside).
#include "seaice/model/numerics/voronoi.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace seaice {
namespace {

double sum(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0);
}

// Reference cell: the domain intersected with the half-planes nearer g_i than g_j, for all j,
// built without any triangulation. O(n) per cell.
double bruteForceCellArea(const std::vector<Point2>& generators, std::size_t i,
                          const Polygon& domain) {
  std::vector<Point2> cell = domain.vertices;
  const Point2& gi = generators[i];
  for (std::size_t j = 0; j < generators.size(); ++j) {
    const Point2& gj = generators[j];
    if (j == i || gj == gi) continue;
    // Keep points with n.x <= c, n = gj - gi, c = n.(gi + gj) / 2.
    const Point2 normal = gj - gi;
    const double c = normal.dot(0.5 * (gi + gj));
    std::vector<Point2> next;
    for (std::size_t a = 0; a < cell.size(); ++a) {
      const Point2& p = cell[a];
      const Point2& q = cell[(a + 1) % cell.size()];
      const double sp = c - normal.dot(p), sq = c - normal.dot(q);
      if (sp >= 0) next.push_back(p);
      if ((sp >= 0) != (sq >= 0)) next.push_back(p + sp / (sp - sq) * (q - p));
    }
    cell.swap(next);
  }
  return Polygon{cell}.area();
}

std::vector<Point2> randomPoints(int n, double x_min, double y_min, double x_max, double y_max,
                                 unsigned seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> ux(x_min, x_max), uy(y_min, y_max);
  std::vector<Point2> points;
  for (int i = 0; i < n; ++i) points.emplace_back(ux(random), uy(random));
  return points;
}

TEST(VoronoiTest, RandomPointsPartitionRectangleAndMatchHalfPlaneConstruction) {
  const Polygon domain = Polygon::rectangle(-1.0e6, 0.0, 1.0e6, 1.0e6);  // m
  const std::vector<Point2> points = randomPoints(2000, -1.0e6, 0.0, 1.0e6, 1.0e6, 1);
  const std::vector<double> areas = voronoiCellAreas(points, domain);
  ASSERT_EQ(areas.size(), points.size());
  EXPECT_NEAR(sum(areas) / domain.area(), 1.0, 1e-9);
  for (double a : areas) EXPECT_GT(a, 0.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < points.size(); i += 40) {
    const double expected = bruteForceCellArea(points, i, domain);
    EXPECT_NEAR(areas[i], expected, 1e-9 * expected) << "generator " << i;
    worst = std::max(worst, std::abs(areas[i] - expected) / expected);
  }
  std::cout << "[voronoi] 2000 random points: |sum / domain - 1| = "
            << std::abs(sum(areas) / domain.area() - 1.0)
            << ", worst relative difference from the half-plane construction " << worst << "\n";
}

TEST(VoronoiTest, LatticeCellsAreSpacingSquared) {
  const double spacing = 100.0e3;  // m
  std::vector<Point2> points;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 20; ++j) points.emplace_back(i * spacing, j * spacing);
  }
  // Domain edges half a spacing outside the lattice: every cell is a full square. Cocircular
  // lattice quadruples are the worst case for the Delaunay dual (zero-length Voronoi edges).
  const Polygon domain =
      Polygon::rectangle(-0.5 * spacing, -0.5 * spacing, 29.5 * spacing, 19.5 * spacing);
  const std::vector<double> areas = voronoiCellAreas(points, domain);
  double worst = 0.0;
  for (double a : areas) {
    EXPECT_NEAR(a, spacing * spacing, 1e-9 * spacing * spacing);
    worst = std::max(worst, std::abs(a / (spacing * spacing) - 1.0));
  }
  std::cout << "[voronoi] 30 x 20 lattice: worst |area / spacing^2 - 1| = " << worst << "\n";
  EXPECT_NEAR(sum(areas) / domain.area(), 1.0, 1e-9);
  // A larger domain: interior cells stay squares, boundary cells take the rest, total preserved.
  const Polygon big = Polygon::rectangle(-3.0e5, -3.0e5, 3.2e6, 2.2e6);
  const std::vector<double> big_areas = voronoiCellAreas(points, big);
  EXPECT_NEAR(sum(big_areas) / big.area(), 1.0, 1e-9);
  for (int i = 1; i < 29; ++i) {
    for (int j = 1; j < 19; ++j) {
      EXPECT_NEAR(big_areas[i * 20 + j], spacing * spacing, 1e-9 * spacing * spacing);
    }
  }
}

TEST(VoronoiTest, NonSquareConvexDomainsIncludingClockwise) {
  // A hexagon-like convex polygon in polar-stereographic-size coordinates.
  const Polygon domain{{Point2(0, -2.0e6), Point2(1.5e6, -1.0e6), Point2(2.0e6, 0.8e6),
                        Point2(0.3e6, 2.0e6), Point2(-1.6e6, 1.2e6), Point2(-1.8e6, -0.9e6)}};
  std::vector<Point2> points;
  for (const Point2& p : randomPoints(4000, -2.0e6, -2.0e6, 2.0e6, 2.0e6, 3)) {
    if (domain.contains(p)) points.push_back(p);
  }
  const std::vector<double> areas = voronoiCellAreas(points, domain);
  EXPECT_NEAR(sum(areas) / domain.area(), 1.0, 1e-9);
  for (std::size_t i = 0; i < points.size(); i += 50) {
    EXPECT_NEAR(areas[i], bruteForceCellArea(points, i, domain), 1e-9 * areas[i]);
  }
  Polygon clockwise = domain;
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  const std::vector<double> areas_cw = voronoiCellAreas(points, clockwise);
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_NEAR(areas_cw[i], areas[i], 1e-9 * areas[i]);
  // A triangle.
  const Polygon triangle{{Point2(0, 0), Point2(3.0e6, 0), Point2(1.0e6, 2.0e6)}};
  std::vector<Point2> inside;
  for (const Point2& p : randomPoints(1000, 0, 0, 3.0e6, 2.0e6, 4)) {
    if (triangle.contains(p)) inside.push_back(p);
  }
  EXPECT_NEAR(sum(voronoiCellAreas(inside, triangle)) / triangle.area(), 1.0, 1e-9);
}

TEST(VoronoiTest, OneAndTwoGeneratorsAndCollinearSets) {
  const Polygon unit = Polygon::rectangle(0.0, 0.0, 1.0e5, 1.0e5);  // m
  const double total = 1.0e10;                                      // m^2
  const std::vector<Point2> one = {Point2(2.0e4, 7.0e4)};
  EXPECT_NEAR(voronoiCellAreas(one, unit)[0], total, 1e-9 * total);
  // Two generators split by the bisector x = 40 km.
  const std::vector<Point2> two = {Point2(2.0e4, 2.0e4), Point2(6.0e4, 2.0e4)};
  const std::vector<double> a2 = voronoiCellAreas(two, unit);
  EXPECT_NEAR(a2[0], 0.4 * total, 1e-9 * total);
  EXPECT_NEAR(a2[1], 0.6 * total, 1e-9 * total);
  // A diagonal pair: the bisector is the other diagonal, half each.
  const std::vector<Point2> diagonal = {Point2(2.0e4, 2.0e4), Point2(8.0e4, 8.0e4)};
  const std::vector<double> ad = voronoiCellAreas(diagonal, unit);
  EXPECT_NEAR(ad[0], 0.5 * total, 1e-9 * total);
  EXPECT_NEAR(ad[1], 0.5 * total, 1e-9 * total);
  // Five collinear generators: strips of width 20 km.
  std::vector<Point2> line;
  for (int i = 0; i < 5; ++i) line.emplace_back((2 * i + 1) * 1.0e4, 5.0e4);
  for (double a : voronoiCellAreas(line, unit)) EXPECT_NEAR(a, 0.2 * total, 1e-9 * total);
  EXPECT_TRUE(voronoiCellAreas(std::vector<Point2>{}, unit).empty());
}

// The open-water faces (numerics.free_edge_pressure) against the circle they approximate: the
// reach disc is a regular 32-gon inscribed in it, whose inscribed circle is cos(pi/32) = 0.9952 of
// the radius, so a chord differs by at most 0.5% from the circle's.
TEST(VoronoiTest, OpenWaterFacesOfALoneCellAPairAndACellAtACoast) {
  const Polygon big = Polygon::rectangle(-5.0e5, -5.0e5, 5.0e5, 5.0e5);  // m
  const double reach = 3.0e4;                                              // m
  std::vector<Point2> faces;
  // Alone in its disc: the sides of a closed polygon sum to zero (no net push).
  const std::vector<Point2> one = {Point2(1.0e4, -2.0e4)};
  const std::vector<double> r1 = {reach};
  const std::vector<double> a1 = voronoiCellAreas(one, big, nullptr, r1, &faces);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_LT(faces[0].norm(), 1e-9 * reach);
  EXPECT_NEAR(a1[0], 16.0 * reach * reach * std::sin(2.0 * std::numbers::pi / 32.0),
              1e-9 * reach * reach);
  // A pair 20 km apart: each one's open face is its whole disc boundary but the shared chord,
  // so it points away from the other with the chord's length, 2 sqrt(R^2 - (D/2)^2) = 56.6 km.
  const double half = 1.0e4;  // m
  const std::vector<Point2> two = {Point2(-half, 0.0), Point2(half, 0.0)};
  const std::vector<double> r2 = {reach, reach};
  const std::vector<double> a2 = voronoiCellAreas(two, big, nullptr, r2, &faces);
  const double chord = 2.0 * std::sqrt(reach * reach - half * half);  // m
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_NEAR(faces[0].x(), -chord, 0.005 * chord);
  EXPECT_NEAR(faces[1].x(), chord, 0.005 * chord);
  EXPECT_NEAR(faces[0].y(), 0.0, 1e-9 * reach);
  EXPECT_NEAR(faces[1].y(), 0.0, 1e-9 * reach);
  // Asking for the faces does not change the areas.
  const std::vector<double> plain = voronoiCellAreas(two, big, nullptr, r2);
  EXPECT_EQ(a2, plain);
  // Without a reach there is no disc and so no open face.
  voronoiCellAreas(two, big, nullptr, {}, &faces);
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_EQ(faces[0], Point2::Zero());
  // Land east of x = 0 (1 km pixels): a cell 5 km west of the coast has its open face on the
  // disc's western arc only, which for the circle is (-2 R sin(theta0), 0) with
  // cos(theta0) = 5 / 30; the 32-gon's sides are whole or not, so the tolerance is one side.
  const LandCover land([](const Point2& p) { return p.x() > 0.0; },
                       Eigen::AlignedBox2d(Point2(-1.0e5, -1.0e5), Point2(1.0e5, 1.0e5)), 1.0e3);
  const std::vector<Point2> coast_cell = {Point2(-5.0e3, 0.0)};
  voronoiCellAreas(coast_cell, big, &land, r1, &faces);
  const double theta0 = std::acos(5.0 / 30.0);
  const double side = 2.0 * reach * std::sin(std::numbers::pi / 32.0);  // m, 5.9 km
  EXPECT_NEAR(faces[0].x(), -2.0 * reach * std::sin(theta0), side);
  EXPECT_NEAR(faces[0].y(), 0.0, 1e-9 * reach);
}

TEST(VoronoiTest, CoincidentGeneratorsShareTheirCell) {
  const Polygon unit = Polygon::rectangle(0.0, 0.0, 1.0e5, 1.0e5);
  const double total = 1.0e10;
  const std::vector<Point2> points = {Point2(2.0e4, 5.0e4), Point2(6.0e4, 5.0e4),
                                      Point2(2.0e4, 5.0e4), Point2(2.0e4, 5.0e4)};
  const std::vector<double> areas = voronoiCellAreas(points, unit);
  EXPECT_NEAR(areas[1], 0.6 * total, 1e-9 * total);
  for (int i : {0, 2, 3}) EXPECT_NEAR(areas[i], 0.4 * total / 3.0, 1e-9 * total);
  // All generators coincident.
  const std::vector<Point2> same = {Point2(1.0, 2.0), Point2(1.0, 2.0)};
  for (double a : voronoiCellAreas(same, unit)) EXPECT_NEAR(a, 0.5 * total, 1e-9 * total);
  // Duplicates inside a random set keep the partition.
  std::vector<Point2> random = randomPoints(500, 0, 0, 1.0e5, 1.0e5, 5);
  for (int i = 0; i < 50; ++i) random.push_back(random[i * 3]);
  const std::vector<double> ra = voronoiCellAreas(random, unit);
  EXPECT_NEAR(sum(ra) / total, 1.0, 1e-9);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(ra[500 + i], ra[i * 3]);
}

TEST(VoronoiTest, GeneratorsOutsideTheDomain) {
  const Polygon unit = Polygon::rectangle(0.0, 0.0, 1.0e5, 1.0e5);
  const double total = 1.0e10;
  // Far outside: its cell misses the domain.
  const std::vector<Point2> far = {Point2(5.0e4, 5.0e4), Point2(2.0e5, 5.0e4)};
  const std::vector<double> af = voronoiCellAreas(far, unit);
  EXPECT_NEAR(af[0], total, 1e-9 * total);
  EXPECT_NEAR(af[1], 0.0, 1e-9 * total);
  // Just outside: the bisector x = 85 km gives it a 15 km strip.
  const std::vector<Point2> near = {Point2(5.0e4, 5.0e4), Point2(1.2e5, 5.0e4)};
  const std::vector<double> an = voronoiCellAreas(near, unit);
  EXPECT_NEAR(an[0], 0.85 * total, 1e-9 * total);
  EXPECT_NEAR(an[1], 0.15 * total, 1e-9 * total);
  // Very far away (1000 domain sizes): the sentinels scale with the generators' extent.
  const std::vector<Point2> very_far = {Point2(5.0e4, 5.0e4), Point2(1.0e8, -3.0e8)};
  const std::vector<double> av = voronoiCellAreas(very_far, unit);
  EXPECT_NEAR(av[0], total, 1e-9 * total);
  EXPECT_NEAR(av[1], 0.0, 1e-9 * total);
}

TEST(VoronoiTest, RejectsNonConvexOrEmptyDomainsAndNonFiniteGenerators) {
  const std::vector<Point2> points = {Point2(0.5, 0.5)};
  const Polygon l{
      {Point2(0, 0), Point2(2, 0), Point2(2, 1), Point2(1, 1), Point2(1, 2), Point2(0, 2)}};
  EXPECT_THROW(voronoiCellAreas(points, l), std::invalid_argument);
  const Polygon flat{{Point2(0, 0), Point2(1, 0), Point2(2, 0)}};
  EXPECT_THROW(voronoiCellAreas(points, flat), std::invalid_argument);
  EXPECT_THROW(voronoiCellAreas(points, Polygon{}), std::invalid_argument);
  const std::vector<Point2> bad = {Point2(0.5, NAN)};
  EXPECT_THROW(voronoiCellAreas(bad, Polygon::rectangle(0, 0, 1, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
