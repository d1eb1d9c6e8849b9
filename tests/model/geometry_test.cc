// Polygon area, containment, convexity and boundary distance against hand-computed values.
#include "seaice/model/geometry/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace seaice {
namespace {

Polygon lShape() {
  // An L of three unit squares: area 3 (m^2), counter-clockwise, non-convex at (1, 1).
  return Polygon{
      {Point2(0, 0), Point2(2, 0), Point2(2, 1), Point2(1, 1), Point2(1, 2), Point2(0, 2)}};
}

TEST(PolygonTest, AreaOfRectangleTriangleAndLShape) {
  EXPECT_DOUBLE_EQ(Polygon::rectangle(-1.0, 2.0, 3.0, 5.0).area(), 12.0);
  const Polygon triangle{{Point2(0, 0), Point2(4, 0), Point2(0, 3)}};
  EXPECT_DOUBLE_EQ(triangle.area(), 6.0);
  EXPECT_DOUBLE_EQ(lShape().area(), 3.0);
  // Clockwise order gives the negative area.
  const Polygon clockwise{{Point2(0, 0), Point2(0, 3), Point2(4, 0)}};
  EXPECT_DOUBLE_EQ(clockwise.area(), -6.0);
  // Far from the origin (polar-stereographic coordinates of order 1e6 m) the area stays exact.
  EXPECT_DOUBLE_EQ(Polygon::rectangle(3.0e6, 3.0e6, 3.0e6 + 25.0e3, 3.0e6 + 100.0e3).area(), 2.5e9);
  EXPECT_EQ(Polygon{}.area(), 0.0);
}

TEST(PolygonTest, ContainsInteriorEdgeVertexAndExterior) {
  const Polygon l = lShape();
  EXPECT_TRUE(l.contains(Point2(0.5, 0.5)));
  EXPECT_TRUE(l.contains(Point2(1.5, 0.5)));
  EXPECT_TRUE(l.contains(Point2(0.5, 1.5)));
  EXPECT_FALSE(l.contains(Point2(1.5, 1.5)));  // the notch
  EXPECT_FALSE(l.contains(Point2(-0.1, 0.5)));
  EXPECT_FALSE(l.contains(Point2(2.5, 0.5)));
  EXPECT_TRUE(l.contains(Point2(1.0, 1.5)));  // on an edge of the notch
  EXPECT_TRUE(l.contains(Point2(2.0, 0.5)));  // on the right edge
  EXPECT_TRUE(l.contains(Point2(1.0, 1.0)));  // reflex vertex
  EXPECT_TRUE(l.contains(Point2(0.0, 0.0)));  // convex vertex
  EXPECT_FALSE(Polygon{}.contains(Point2(0, 0)));
}

TEST(PolygonTest, Convexity) {
  EXPECT_TRUE(Polygon::rectangle(0, 0, 1, 1).isConvex());
  EXPECT_FALSE(lShape().isConvex());
  // Clockwise convex polygons are convex too.
  EXPECT_TRUE((Polygon{{Point2(0, 0), Point2(0, 3), Point2(4, 0)}}).isConvex());
  // A collinear extra vertex on an edge keeps the polygon convex.
  EXPECT_TRUE(
      (Polygon{{Point2(0, 0), Point2(1, 0), Point2(2, 0), Point2(2, 2), Point2(0, 2)}}).isConvex());
  // A pentagram turns the same way at every vertex but winds twice: not convex.
  Polygon star;
  for (int i = 0; i < 5; ++i) {
    const double angle = 2.0 * M_PI * (2 * i) / 5.0;
    star.vertices.emplace_back(std::cos(angle), std::sin(angle));
  }
  EXPECT_FALSE(star.isConvex());
  EXPECT_FALSE((Polygon{{Point2(0, 0), Point2(1, 1), Point2(2, 2)}}).isConvex());  // no area
  EXPECT_FALSE((Polygon{{Point2(0, 0), Point2(1, 0)}}).isConvex());
}

TEST(PolygonTest, NearestBoundaryPointAndDistance) {
  const Polygon square = Polygon::rectangle(0, 0, 10, 10);
  // Inside: the nearest edge is the left one.
  EXPECT_TRUE(square.nearestBoundaryPoint(Point2(2, 5)).isApprox(Point2(0, 5)));
  EXPECT_DOUBLE_EQ(square.distanceToBoundary(Point2(2, 5)), 2.0);
  // Outside beyond a corner: the corner, at distance 5 (3-4-5 triangle).
  EXPECT_TRUE(square.nearestBoundaryPoint(Point2(13, 14)).isApprox(Point2(10, 10)));
  EXPECT_DOUBLE_EQ(square.distanceToBoundary(Point2(13, 14)), 5.0);
  // Outside facing an edge.
  EXPECT_DOUBLE_EQ(square.distanceToBoundary(Point2(5, -7)), 7.0);
  // On the boundary.
  EXPECT_DOUBLE_EQ(square.distanceToBoundary(Point2(10, 3)), 0.0);
  // The notch of the L: from (1.5, 1.5) the reflex corner (1, 1) is at sqrt(0.5), the notch edges
  // at 0.5.
  EXPECT_DOUBLE_EQ(lShape().distanceToBoundary(Point2(1.5, 1.5)), 0.5);
  EXPECT_DOUBLE_EQ(lShape().distanceToBoundary(Point2(1.25, 1.5)), 0.25);
  EXPECT_THROW(Polygon{}.nearestBoundaryPoint(Point2(0, 0)), std::invalid_argument);
}

TEST(PolygonTest, RectangleRejectsEmptyOrNonFiniteBounds) {
  EXPECT_THROW(Polygon::rectangle(1, 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(Polygon::rectangle(0, 0, 1, 0), std::invalid_argument);
  EXPECT_THROW(Polygon::rectangle(0, 0, NAN, 1), std::invalid_argument);
  const Polygon r = Polygon::rectangle(0, 0, 2, 1);
  ASSERT_EQ(r.vertices.size(), 4u);
  EXPECT_GT(r.area(), 0.0);  // counter-clockwise
}

}  // namespace
}  // namespace seaice
