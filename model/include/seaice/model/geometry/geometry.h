#pragma once
// Plane geometry shared by the model and the observation layers: points and polygons in the model
// plane (m). The Arctic scene's plane is polar stereographic north (EPSG:3413); idealized scenes
// use a plain Cartesian plane.
#include <Eigen/Core>
#include <span>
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

// The signed area (m^2, positive counter-clockwise) of a polygon given by its vertices, first not
// repeated at the end: the shoelace formula relative to the first vertex, which limits
// cancellation at large coordinates. The one implementation (Polygon::area, the Voronoi cells,
// the land cover's pixel pieces).
double signedArea(std::span<const Point2> vertices);

// One Sutherland-Hodgman pass: keeps the part of the convex `polygon` where side.value(p) >= 0,
// with side.crossing(p, q, value_p, value_q) the point where the edge from p to q crosses the
// line value = 0. Each caller keeps its own crossing formula (a general half-plane in the Voronoi
// clipping, an axis-parallel line placed exactly in the land cover). `scratch` avoids an
// allocation per pass. The one implementation of the clipping.
template <class Side>
void clipToHalfPlane(std::vector<Point2>& polygon, const Side& side, std::vector<Point2>& scratch) {
  scratch.clear();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& p = polygon[i];
    const Point2& q = polygon[(i + 1) % n];
    const double value_p = side.value(p), value_q = side.value(q);
    const bool p_in = value_p >= 0.0, q_in = value_q >= 0.0;
    if (p_in) scratch.push_back(p);
    if (p_in != q_in) scratch.push_back(side.crossing(p, q, value_p, value_q));
  }
  polygon.swap(scratch);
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
