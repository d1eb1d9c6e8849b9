#pragma once
// Plane geometry shared by the model and the observation layers: points and polygons in the model
// plane (m). The Arctic scene's plane is polar stereographic north (EPSG:3413); idealized scenes
// use a plain Cartesian plane.
#include <Eigen/Core>
#include <vector>

namespace seaice {

using Point2 = Eigen::Vector2d;  // m

// The even-odd rule's test for one edge (a, b): whether the ray from p towards +x crosses it (the
// edge spans p's y, half-open at the upper end, and crosses right of p). A point is inside a ring
// when an odd number of its edges are crossed. The one implementation behind every
// point-in-polygon test of the project (polygons, coast regions, land masks in the plane and in
// longitude/latitude).
inline bool rayCrossesEdge(const Point2& p, const Point2& a, const Point2& b) {
  if ((a.y() > p.y()) == (b.y() > p.y())) return false;
  const double x_cross = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
  return p.x() < x_cross;
}

// A simple polygon, counter-clockwise, first vertex not repeated at the end.
struct Polygon {
  std::vector<Point2> vertices;

  double area() const;                   // m^2, positive for counter-clockwise
  bool contains(const Point2& p) const;  // even-odd rule; points on an edge count as inside
  bool isConvex() const;
  Point2 nearestBoundaryPoint(const Point2& p) const;
  double distanceToBoundary(const Point2& p) const;  // m

  static Polygon rectangle(double x_min, double y_min, double x_max, double y_max);  // m
};

}  // namespace seaice
