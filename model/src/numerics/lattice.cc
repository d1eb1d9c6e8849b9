#include "seaice/model/numerics/lattice.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seaice {

// Lattice points of a spacing over a rectangle, half a spacing in from its sides.
namespace {
void addLattice(double x_min, double y_min, double x_max, double y_max, double dx,
                std::vector<Point2>& points) {
  const int nx = std::max(1, static_cast<int>(std::floor((x_max - x_min) / dx + 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::floor((y_max - y_min) / dx + 1e-9)));
  const double x0 = x_min + 0.5 * ((x_max - x_min) - (nx - 1) * dx);
  const double y0 = y_min + 0.5 * ((y_max - y_min) - (ny - 1) * dx);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) points.emplace_back(x0 + i * dx, y0 + j * dx);
  }
}
}  // namespace

std::vector<Point2> cellLattice(const Scene& scene, const Polygon& tessellation_domain) {
  double x_min = scene.domain.x_min, x_max = scene.domain.x_max;
  double y_min = scene.domain.y_min, y_max = scene.domain.y_max;
  if (scene.domain.type == "coastline") {
    x_min = y_min = std::numeric_limits<double>::infinity();
    x_max = y_max = -x_min;
    for (const auto& v : tessellation_domain.vertices) {
      x_min = std::min(x_min, v.x());
      x_max = std::max(x_max, v.x());
      y_min = std::min(y_min, v.y());
      y_max = std::max(y_max, v.y());
    }
  }
  const double dx = scene.numerics.initial_spacing;
  std::vector<Point2> coarse, points;
  addLattice(x_min, y_min, x_max, y_max, dx, coarse);
  for (const Point2& p : coarse) {
    if (scene.localSpacing(p) >= dx) points.push_back(p);
  }
  for (const auto& r : scene.refinements) {
    std::vector<Point2> fine;
    const auto& v = r.region.vertices;  // a rectangle: v[0] lower left, v[2] upper right
    addLattice(std::max(v[0].x(), x_min), std::max(v[0].y(), y_min), std::min(v[2].x(), x_max),
               std::min(v[2].y(), y_max), r.spacing, fine);
    for (const Point2& p : fine) {
      if (scene.localSpacing(p) == r.spacing) points.push_back(p);
    }
  }
  return points;
}

}  // namespace seaice
