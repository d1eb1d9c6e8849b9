#include "seaice/model/geometry/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace seaice {
namespace {

double cross(const Point2& a, const Point2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Closest point to p on the segment [a, b].
Point2 nearestOnSegment(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const double length2 = ab.squaredNorm();  // m^2
  if (length2 == 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + t * ab;
}

// True if p lies on the segment [a, b] (to rounding relative to the segment length).
bool onSegment(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const double scale = std::max({ab.norm(), (p - a).norm(), 1e-300});  // m
  if (std::abs(cross(ab, p - a)) > 1e-12 * scale * scale) return false;
  const double t = (p - a).dot(ab);
  return t >= -1e-12 * scale * scale && t <= ab.squaredNorm() + 1e-12 * scale * scale;
}

}  // namespace

double signedArea(std::span<const Point2> vertices) {
  const std::size_t n = vertices.size();
  if (n < 3) return 0.0;
  double twice_area = 0.0;  // m^2
  const Point2& origin = vertices[0];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    twice_area += cross(vertices[i] - origin, vertices[i + 1] - origin);
  }
  return 0.5 * twice_area;
}

double Polygon::area() const { return signedArea(vertices); }

bool Polygon::contains(const Point2& p) const {
  const std::size_t n = vertices.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = vertices[i];
    const Point2& b = vertices[j];
    if (onSegment(p, a, b)) return true;
    if (rayCrossesEdge(p, a, b)) inside = !inside;
  }
  return inside;
}

bool Polygon::isConvex() const {
  // Convex and simple: all turns have the same sign (collinear vertices allowed) and the total
  // turning is one full turn, which rules out self-intersecting stars such as a pentagram.
  const std::size_t n = vertices.size();
  if (n < 3) return false;
  int sign = 0;
  double turning = 0.0;  // rad
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 e1 = vertices[(i + 1) % n] - vertices[i];
    const Point2 e2 = vertices[(i + 2) % n] - vertices[(i + 1) % n];
    if (e1.squaredNorm() == 0.0 || e2.squaredNorm() == 0.0) return false;  // repeated vertex
    const double c = cross(e1, e2);
    const double scale = e1.norm() * e2.norm();
    if (std::abs(c) > 1e-12 * scale) {
      const int s = c > 0.0 ? 1 : -1;
      if (sign != 0 && s != sign) return false;
      sign = s;
    } else if (e1.dot(e2) < 0.0) {
      return false;  // the boundary doubles back on itself
    }
    turning += std::atan2(c, e1.dot(e2));
  }
  if (sign == 0) return false;  // all vertices collinear: no area
  return std::abs(std::abs(turning) - 2.0 * std::numbers::pi) < 1e-6;
}

Point2 Polygon::nearestBoundaryPoint(const Point2& p) const {
  const std::size_t n = vertices.size();
  if (n == 0) throw std::invalid_argument("Polygon::nearestBoundaryPoint: polygon has no vertices");
  if (n == 1) return vertices[0];
  Point2 best = vertices[0];
  double best_distance2 = std::numeric_limits<double>::infinity();  // m^2
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 candidate = nearestOnSegment(p, vertices[i], vertices[(i + 1) % n]);
    const double d2 = (candidate - p).squaredNorm();
    if (d2 < best_distance2) {
      best_distance2 = d2;
      best = candidate;
    }
  }
  return best;
}

double Polygon::distanceToBoundary(const Point2& p) const {
  return (nearestBoundaryPoint(p) - p).norm();
}

Polygon Polygon::rectangle(double x_min, double y_min, double x_max, double y_max) {
  if (!(x_max > x_min) || !(y_max > y_min) || !std::isfinite(x_min) || !std::isfinite(x_max) ||
      !std::isfinite(y_min) || !std::isfinite(y_max)) {
    throw std::invalid_argument(
        "Polygon::rectangle: need finite x_min < x_max and y_min < y_max, got x [" +
        std::to_string(x_min) + ", " + std::to_string(x_max) + "], y [" + std::to_string(y_min) +
        ", " + std::to_string(y_max) + "] m");
  }
  return Polygon{
      {Point2(x_min, y_min), Point2(x_max, y_min), Point2(x_max, y_max), Point2(x_min, y_max)}};
}

}  // namespace seaice
