// Deformation of buoy triangles (triangle_deformation.h): exact for linear velocity fields, the
// triangles those of a Delaunay triangulation filtered by side and angle, and the skill of a model
// that deforms at half the observed rate.
#include "seaice/observations/triangle_deformation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "seaice/model/numerics/voronoi.h"

namespace seaice {
namespace {

constexpr double kRate = 1e-6;  // 1/s, about 0.09 per day

TEST(TriangleDeformation, LinearFieldsAreExact) {
  const std::array<double, 3> x{0.0, 100e3, 30e3}, y{0.0, 20e3, 90e3};
  struct Case {
    double ux, uy, vx, vy;  // the velocity gradient
    double divergence, shear, vorticity;
  };
  for (const Case& c : {Case{kRate, 0.0, 0.0, kRate, 2 * kRate, 0.0, 0.0},      // expansion
                        Case{0.0, -kRate, kRate, 0.0, 0.0, 0.0, 2 * kRate},     // rotation
                        Case{0.0, kRate, kRate, 0.0, 0.0, 2 * kRate, 0.0},      // pure shear
                        Case{kRate, 0.0, 0.0, -kRate, 0.0, 2 * kRate, 0.0}}) {  // stretching
    std::array<double, 3> u, v;
    for (int i = 0; i < 3; ++i) {
      u[i] = 0.05 + c.ux * x[i] + c.uy * y[i];
      v[i] = -0.02 + c.vx * x[i] + c.vy * y[i];
    }
    const Deformation d = linearDeformation(x, y, u, v);
    EXPECT_NEAR(d.divergence, c.divergence, 1e-15);
    EXPECT_NEAR(d.shear, c.shear, 1e-15);
    EXPECT_NEAR(d.vorticity, c.vorticity, 1e-15);
  }
  EXPECT_THROW(linearDeformation({0.0, 1e3, 2e3}, {0.0, 1e3, 2e3}, {0, 0, 0}, {0, 0, 0}),
               std::invalid_argument);
}

TEST(TriangleDeformation, DelaunayOfAConvexPentagonHasThreeTriangles) {
  const std::vector<Point2> square{{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.1}, {0.0, 1.1}, {0.5, 3.0}};
  const auto triangles = delaunayTriangles(square);
  // Five points all on the hull: 2 n - 2 - hull = 3 triangles.
  ASSERT_EQ(triangles.size(), 3u);
  for (const auto& t : triangles) {
    EXPECT_LT(t[0], t[1]);
    EXPECT_LT(t[1], t[2]);
  }
}

// A 6 x 6 lattice of buoys 100 km apart for two days in an expanding and shearing field; the
// model has half of each gradient. Every Delaunay triangle of the lattice (right isosceles: sides
// 100 and 141 km, angles 45 and 90 deg) is kept; the diagonals of 141 km are dropped at a 120 km
// maximum side.
TEST(TriangleDeformation, TrianglesAndSkillOfAHalfRateModel) {
  std::vector<VelocityPair> pairs;
  for (long day : {19723L, 19724L}) {
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        VelocityPair p;
        p.id = std::to_string(i) + "-" + std::to_string(j);
        p.day = day;
        // Jitter that keeps every triangle well shaped (and the triangulation unique).
        p.x = i * 100e3 + 3e3 * ((i * 7 + j * 3) % 5);
        p.y = j * 100e3 + 2e3 * ((i * 3 + j * 5) % 4);
        const double scale = day == 19723L ? 1.0 : 2.0;
        p.buoy_u = scale * (kRate * p.x + 0.5 * kRate * p.y);
        p.buoy_v = scale * (0.5 * kRate * p.x);
        p.model_u = 0.5 * p.buoy_u;
        p.model_v = 0.5 * p.buoy_v;
        pairs.push_back(p);
      }
    }
  }
  TriangleSettings all;
  all.max_side = 200e3;
  const auto triangles = triangleDeformations(pairs, all);
  // Every day: 2 (n - 1)^2 = 50 triangles of a 6 x 6 lattice.
  ASSERT_EQ(triangles.size(), 100u);
  for (const TriangleDeformation& t : triangles) {
    const double scale = t.day == 19723L ? 1.0 : 2.0;
    EXPECT_NEAR(t.observed_divergence, scale * kRate, 1e-15);
    EXPECT_NEAR(t.observed_shear, scale * std::hypot(kRate, kRate), 1e-15);
    EXPECT_NEAR(t.model_divergence, 0.5 * t.observed_divergence, 1e-15);
    EXPECT_NEAR(t.model_shear, 0.5 * t.observed_shear, 1e-15);
    EXPECT_GT(t.area, 0.4 * 100e3 * 100e3);
  }
  const TriangleSkill skill = triangleSkill(triangles);
  EXPECT_EQ(skill.divergence.triangles, 100);
  EXPECT_NEAR(skill.divergence.mean_observed, 1.5 * kRate, 1e-15);
  EXPECT_NEAR(skill.divergence.mean_model, 0.75 * kRate, 1e-15);
  // RMS of -observed / 2: sqrt((0.25 + 1) / 2) kRate / ... = 0.5 sqrt(2.5) kRate.
  EXPECT_NEAR(skill.divergence.rms_difference, 0.5 * std::sqrt(2.5) * kRate, 1e-15);
  EXPECT_NEAR(skill.divergence.correlation, 1.0, 1e-9);
  EXPECT_NEAR(skill.shear.correlation, 1.0, 1e-9);
  // Sides over 120 km (the diagonals) drop every triangle of the lattice.
  TriangleSettings short_sides;
  short_sides.max_side = 120e3;
  EXPECT_TRUE(triangleDeformations(pairs, short_sides).empty());
  TriangleSettings bad;
  bad.max_side = 10e3;
  EXPECT_THROW(triangleDeformations(pairs, bad), std::invalid_argument);
}

// The line integral around a polygon: on a triangle the linear field's gradient, on a skewed
// quadrilateral exact for linear fields, in either orientation.
TEST(TriangleDeformation, PolygonLineIntegralIsExactForLinearFields) {
  const std::vector<double> x{0.0, 12e3, 14e3, -1e3}, y{0.0, 1e3, 11e3, 9e3};
  struct Case {
    double ux, uy, vx, vy, divergence, shear, vorticity;
  };
  for (const Case& c : {Case{kRate, 0.0, 0.0, kRate, 2 * kRate, 0.0, 0.0},
                        Case{0.0, -kRate, kRate, 0.0, 0.0, 0.0, 2 * kRate},
                        Case{0.0, kRate, kRate, 0.0, 0.0, 2 * kRate, 0.0},
                        Case{kRate, 0.3 * kRate, -0.2 * kRate, -kRate, 0.0,
                             std::hypot(2 * kRate, 0.1 * kRate), -0.5 * kRate}}) {
    std::vector<double> u, v;
    for (std::size_t i = 0; i < x.size(); ++i) {
      u.push_back(0.05 + c.ux * x[i] + c.uy * y[i]);
      v.push_back(-0.02 + c.vx * x[i] + c.vy * y[i]);
    }
    const Deformation quad = polygonDeformation(x, y, u, v);
    EXPECT_NEAR(quad.divergence, c.divergence, 1e-15);
    EXPECT_NEAR(quad.shear, c.shear, 1e-15);
    EXPECT_NEAR(quad.vorticity, c.vorticity, 1e-15);
    const std::vector<double> rx(x.rbegin(), x.rend()), ry(y.rbegin(), y.rend()),
        ru(u.rbegin(), u.rend()), rv(v.rbegin(), v.rend());
    EXPECT_NEAR(polygonDeformation(rx, ry, ru, rv).divergence, c.divergence, 1e-15);
    const Deformation triangle = polygonDeformation({x[0], x[1], x[2]}, {y[0], y[1], y[2]},
                                                    {u[0], u[1], u[2]}, {v[0], v[1], v[2]});
    const Deformation linear = linearDeformation({x[0], x[1], x[2]}, {y[0], y[1], y[2]},
                                                 {u[0], u[1], u[2]}, {v[0], v[1], v[2]});
    EXPECT_NEAR(triangle.divergence, linear.divergence, 1e-15);
    EXPECT_NEAR(triangle.shear, linear.shear, 1e-15);
  }
  EXPECT_THROW(polygonDeformation({0.0, 1e3, 2e3}, {0.0, 1e3, 2e3}, {0, 0, 0}, {0, 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(polygonDeformation({0.0, 1e3}, {0.0, 1e3}, {0, 0}, {0, 0}), std::invalid_argument);
}

// RGPS-style cells: a 5 x 5 lattice of points 10 km apart, turned by 20 deg and sheared by 10%
// (a lattice as it deformed), in a field that diverges and shears; the model has half of each
// gradient. Each group gives its (5 - 1)^2 = 16 cells, each with the field's deformation; a point
// missing from the middle takes its 4 cells; a far point and a 100 km buoy triangle make none.
TEST(TriangleDeformation, CellsOfADeformedLattice) {
  std::vector<VelocityPair> pairs;
  const double turn = 20.0 * M_PI / 180.0;
  for (long group : {0L, 1L}) {
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 5; ++j) {
        if (group == 1 && i == 2 && j == 2) continue;
        const double a = i * 10e3 + 0.1 * j * 10e3, b = j * 10e3;
        VelocityPair p;
        p.id = std::to_string(i) + "-" + std::to_string(j);
        p.day = group;
        p.x = 500e3 + std::cos(turn) * a - std::sin(turn) * b;
        p.y = -200e3 + std::sin(turn) * a + std::cos(turn) * b;
        p.buoy_u = 0.1 + kRate * p.x + 0.5 * kRate * p.y;
        p.buoy_v = 0.5 * kRate * p.x;
        p.model_u = 0.05 + 0.5 * (p.buoy_u - 0.1);
        p.model_v = 0.5 * p.buoy_v;
        pairs.push_back(p);
      }
    }
    for (const auto& [x, y] : {std::pair{900e3, 900e3}, {0.0, 0.0}, {100e3, 0.0}, {50e3, 90e3}}) {
      VelocityPair far;
      far.id = "far" + std::to_string(x);
      far.day = group;
      far.x = x;
      far.y = y;
      pairs.push_back(far);
    }
  }
  const auto cells = cellDeformations(pairs);
  long first = 0, second = 0;
  for (const TriangleDeformation& c : cells) {
    ASSERT_EQ(c.ids.size(), 4u);
    for (const std::string& id : c.ids) EXPECT_EQ(id.find("far"), std::string::npos);
    (c.day == 0 ? first : second) += 1;
    EXPECT_NEAR(c.observed_divergence, kRate, 1e-14);
    EXPECT_NEAR(c.observed_shear, std::hypot(kRate, kRate), 1e-14);
    EXPECT_NEAR(c.model_divergence, 0.5 * kRate, 1e-14);
    EXPECT_NEAR(c.model_shear, 0.5 * std::hypot(kRate, kRate), 1e-14);
    EXPECT_NEAR(c.area, 10e3 * 10e3, 1.0);  // a shear keeps the area
  }
  EXPECT_EQ(first, 16);
  EXPECT_EQ(second, 12);
  EXPECT_EQ(triangleSkill(cells).divergence.triangles, 28);
  CellSettings bad;
  bad.tolerance = 0.6;
  EXPECT_THROW(cellDeformations(pairs, bad), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
