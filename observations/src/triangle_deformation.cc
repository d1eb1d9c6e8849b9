// Deformation of observed triangles against the model's (triangle_deformation.h).
#include "seaice/observations/triangle_deformation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "seaice/model/numerics/voronoi.h"

namespace seaice {

bool TriangleSettings::IsValid(std::string* error) const {
  if (!(min_side >= 0.0) || !(max_side > min_side) || !(min_angle_deg >= 0.0) ||
      !(min_angle_deg < 60.0)) {
    if (error) *error = "triangles: need 0 <= min_side < max_side and 0 <= min_angle < 60 deg";
    return false;
  }
  return true;
}

Deformation linearDeformation(const std::array<double, 3>& x, const std::array<double, 3>& y,
                              const std::array<double, 3>& u, const std::array<double, 3>& v) {
  Eigen::Matrix2d d;
  d << x[1] - x[0], x[2] - x[0], y[1] - y[0], y[2] - y[0];
  const double scale = std::max(d.cwiseAbs().maxCoeff(), 1e-300);
  if (std::abs(d.determinant()) <= 1e-12 * scale * scale) {
    throw std::invalid_argument("linearDeformation: the three points are collinear");
  }
  Eigen::Matrix2d du;
  du << u[1] - u[0], u[2] - u[0], v[1] - v[0], v[2] - v[0];
  const Eigen::Matrix2d g = du * d.inverse();  // [du/dx du/dy; dv/dx dv/dy]
  Deformation out;
  out.divergence = g(0, 0) + g(1, 1);
  out.shear = std::hypot(g(0, 0) - g(1, 1), g(0, 1) + g(1, 0));
  out.vorticity = g(1, 0) - g(0, 1);
  return out;
}

namespace {

// The smallest interior angle of the triangle (radians).
double smallestAngle(const std::array<double, 3>& x, const std::array<double, 3>& y) {
  double smallest = M_PI;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double ax = x[j] - x[i], ay = y[j] - y[i], bx = x[k] - x[i], by = y[k] - y[i];
    smallest = std::min(smallest, std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by));
  }
  return smallest;
}

// The observed and model deformation of the polygon of pairs[vertices[i]] (in order) of one day
// or group, by `gradient` (x, y, u, v of the vertices -> Deformation), and its area.
template <class Gradient>
TriangleDeformation polygonRecord(const std::vector<VelocityPair>& pairs,
                                  const std::vector<std::size_t>& vertices, long day,
                                  const Gradient& gradient) {
  std::vector<double> x, y, u, v, mu, mv;
  TriangleDeformation d;
  d.day = day;
  for (std::size_t k : vertices) {
    const VelocityPair& pair = pairs[k];
    x.push_back(pair.x);
    y.push_back(pair.y);
    u.push_back(pair.buoy_u);
    v.push_back(pair.buoy_v);
    mu.push_back(pair.model_u);
    mv.push_back(pair.model_v);
    d.ids.push_back(pair.id);
  }
  double area = 0.0;  // m^2, signed
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t j = (i + 1) % x.size();
    area += 0.5 * (x[i] * y[j] - x[j] * y[i]);
  }
  d.area = std::abs(area);
  const Deformation observed = gradient(x, y, u, v);
  const Deformation model = gradient(x, y, mu, mv);
  d.observed_divergence = observed.divergence;
  d.observed_shear = observed.shear;
  d.model_divergence = model.divergence;
  d.model_shear = model.shear;
  return d;
}

// The rows of `pairs` by UTC day: the observations one polygon's vertices can share.
std::map<long, std::vector<std::size_t>> rowsByDay(const std::vector<VelocityPair>& pairs) {
  std::map<long, std::vector<std::size_t>> by_day;
  for (std::size_t i = 0; i < pairs.size(); ++i) by_day[pairs[i].day].push_back(i);
  return by_day;
}

}  // namespace

std::vector<TriangleDeformation> triangleDeformations(const std::vector<VelocityPair>& pairs,
                                                      const TriangleSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  const std::map<long, std::vector<std::size_t>> by_day = rowsByDay(pairs);
  const double min_angle = settings.min_angle_deg * M_PI / 180.0;
  std::vector<TriangleDeformation> out;
  for (const auto& [day, rows] : by_day) {
    if (rows.size() < 3) continue;
    std::vector<Point2> points;
    for (std::size_t r : rows) points.push_back({pairs[r].x, pairs[r].y});
    for (const std::array<int, 3>& t : delaunayTriangles(points)) {
      const std::vector<std::size_t> vertices{rows[t[0]], rows[t[1]], rows[t[2]]};
      std::array<double, 3> x, y;
      for (int i = 0; i < 3; ++i) {
        x[i] = pairs[vertices[i]].x;
        y[i] = pairs[vertices[i]].y;
      }
      bool sides_ok = true;
      for (int i = 0; i < 3; ++i) {
        const double side = std::hypot(x[(i + 1) % 3] - x[i], y[(i + 1) % 3] - y[i]);
        if (side < settings.min_side || side > settings.max_side) sides_ok = false;
      }
      if (!sides_ok || smallestAngle(x, y) < min_angle) continue;
      out.push_back(polygonRecord(pairs, vertices, day,
                                  [](const std::vector<double>& px, const std::vector<double>& py,
                                     const std::vector<double>& pu, const std::vector<double>& pv) {
                                    return linearDeformation(
                                        {px[0], px[1], px[2]}, {py[0], py[1], py[2]},
                                        {pu[0], pu[1], pu[2]}, {pv[0], pv[1], pv[2]});
                                  }));
    }
  }
  return out;
}

Deformation polygonDeformation(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& u, const std::vector<double>& v) {
  const std::size_t n = x.size();
  if (n < 3 || y.size() != n || u.size() != n || v.size() != n) {
    throw std::invalid_argument(
        "polygonDeformation: need 3 or more vertices, each with x, y, u, v");
  }
  double area = 0.0, ux = 0.0, uy = 0.0, vx = 0.0, vy = 0.0, extent = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    area += 0.5 * (x[i] * y[j] - x[j] * y[i]);
    ux += 0.5 * (u[i] + u[j]) * dy;
    uy -= 0.5 * (u[i] + u[j]) * dx;
    vx += 0.5 * (v[i] + v[j]) * dy;
    vy -= 0.5 * (v[i] + v[j]) * dx;
    extent = std::max(extent, std::hypot(dx, dy));
  }
  if (!(std::abs(area) > 1e-12 * extent * extent)) {
    throw std::invalid_argument("polygonDeformation: the polygon has no area");
  }
  ux /= area;
  uy /= area;
  vx /= area;
  vy /= area;
  Deformation out;
  out.divergence = ux + vy;
  out.shear = std::hypot(ux - vy, uy + vx);
  out.vorticity = vx - uy;
  return out;
}

bool CellSettings::IsValid(std::string* error) const {
  if (!(tolerance > 0.0 && tolerance < 0.5) || !(min_side > 0.0) || !(max_side > min_side)) {
    if (error) *error = "cells: need 0 < tolerance < 0.5 and 0 < min_side < max_side";
    return false;
  }
  return true;
}

std::vector<TriangleDeformation> cellDeformations(const std::vector<VelocityPair>& pairs,
                                                  const CellSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<TriangleDeformation> out;
  for (const auto& [day, rows] : rowsByDay(pairs)) {
    const std::size_t n = rows.size();
    if (n < 4) continue;
    const auto at = [&](std::size_t a) {
      return Eigen::Vector2d(pairs[rows[a]].x, pairs[rows[a]].y);
    };
    // The lattice spacing: the median nearest-neighbour distance (brute force: an image pair's
    // points of one validation are hundreds, not millions).
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = 0; b < n; ++b) {
        if (a != b) nearest[a] = std::min(nearest[a], (at(a) - at(b)).norm());
      }
    }
    std::vector<double> sorted = nearest;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double spacing = sorted[n / 2];  // m
    if (!(spacing >= settings.min_side && spacing <= settings.max_side)) continue;
    const double tol = settings.tolerance * spacing;
    // Each point's lattice neighbours: at a side's length.
    std::vector<std::vector<std::size_t>> neighbours(n);
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = 0; b < n; ++b) {
        const double d = (at(a) - at(b)).norm();
        if (a != b && std::abs(d - spacing) <= tol) neighbours[a].push_back(b);
      }
    }
    std::set<std::array<std::size_t, 4>> seen;
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q : neighbours[p]) {
        for (std::size_t r : neighbours[p]) {
          const Eigen::Vector2d e1 = at(q) - at(p), e2 = at(r) - at(p);
          const double cross = e1.x() * e2.y() - e1.y() * e2.x();
          const double angle = std::atan2(cross, e1.dot(e2));  // from q to r, counter-clockwise
          if (!(angle >= M_PI / 3.0 && angle <= 2.0 * M_PI / 3.0)) continue;
          const Eigen::Vector2d corner = at(q) + e2;
          std::size_t t = n;
          double best = tol;
          for (std::size_t c : neighbours[q]) {
            const double d = (at(c) - corner).norm();
            if (c != p && c != r && d <= best) {
              best = d;
              t = c;
            }
          }
          if (t == n) continue;
          std::array<std::size_t, 4> key{p, q, t, r};
          std::sort(key.begin(), key.end());
          if (!seen.insert(key).second) continue;  // found from another corner
          out.push_back(
              polygonRecord(pairs, {rows[p], rows[q], rows[t], rows[r]}, day, polygonDeformation));
        }
      }
    }
  }
  return out;
}

namespace {

DeformationSkill skillOf(const std::vector<double>& observed, const std::vector<double>& model) {
  DeformationSkill s;
  const std::size_t n = observed.size();
  s.triangles = static_cast<long>(n);
  if (n == 0) {
    s.mean_observed = s.mean_model = s.rms_difference = s.correlation =
        std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double so = 0.0, sm = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    so += observed[i];
    sm += model[i];
    sd += (model[i] - observed[i]) * (model[i] - observed[i]);
  }
  s.mean_observed = so / n;
  s.mean_model = sm / n;
  s.rms_difference = std::sqrt(sd / n);
  double cov = 0.0, vo = 0.0, vm = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    cov += (observed[i] - s.mean_observed) * (model[i] - s.mean_model);
    vo += std::pow(observed[i] - s.mean_observed, 2);
    vm += std::pow(model[i] - s.mean_model, 2);
  }
  s.correlation = n >= 3 && vo > 0.0 && vm > 0.0 ? cov / std::sqrt(vo * vm)
                                                 : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace

TriangleSkill triangleSkill(const std::vector<TriangleDeformation>& triangles) {
  std::vector<double> od, md, os, ms;
  for (const TriangleDeformation& t : triangles) {
    od.push_back(t.observed_divergence);
    md.push_back(t.model_divergence);
    os.push_back(t.observed_shear);
    ms.push_back(t.model_shear);
  }
  return {skillOf(od, md), skillOf(os, ms)};
}

}  // namespace seaice
