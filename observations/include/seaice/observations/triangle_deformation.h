#pragma once
// Deformation of observed triangles against the model's (`seaice validate`, metrics.json
// "deformation"; docs/validation-methods.md). Each UTC day, the buoys scored that day (their daily
// velocity and 12 UTC position, positions.h) are joined by a Delaunay triangulation
// (delaunayTriangles, voronoi.h); a triangle is kept when every side is between min_side and
// max_side and every angle at least min_angle (a sliver's gradient is dominated by position
// error). Over a triangle the velocity is taken linear (the line integral of u . n around it, as in
// buoy-array studies: Hutchings et al. 2011; Itkin et al. 2017), so from its vertices p_i with
// velocities u_i (i = 0, 1, 2):
//   [du/dx du/dy; dv/dx dv/dy] = [u_1 - u_0, u_2 - u_0; v_1 - v_0, v_2 - v_0] *
//                                [x_1 - x_0, x_2 - x_0; y_1 - y_0, y_2 - y_0]^-1,
//   divergence = du/dx + dv/dy,  shear = sqrt((du/dx - dv/dy)^2 + (du/dy + dv/dx)^2)   (1/s),
// once with the buoys' daily velocities and once with the model's at the same buoy-days (the
// pairs' model_u, model_v: the model's daily displacement velocity SPH-interpolated to the buoy),
// so the two are over the same triangles and intervals.
#include <array>
#include <string>
#include <vector>

#include "seaice/observations/statistics.h"

namespace seaice {

struct TriangleSettings {
  double min_side = 20e3;       // m
  double max_side = 400e3;      // m
  double min_angle_deg = 15.0;  // degrees
  bool IsValid(std::string* error) const;
};

// A triangle's, or a lattice cell's (below), observed and model deformation.
struct TriangleDeformation {
  long day = 0;                  // days since epoch (or group)
  std::vector<std::string> ids;  // the vertices' buoys (3; a cell's 4, counter-clockwise)
  double area = 0.0;             // m^2
  double observed_divergence = 0.0, observed_shear = 0.0;  // 1/s
  double model_divergence = 0.0, model_shear = 0.0;        // 1/s
};

// The velocity gradient of the linear field through three points (x, y in m, u, v in m/s), and
// from it divergence and shear (1/s). Throws std::invalid_argument for collinear points.
struct Deformation {
  double divergence = 0.0, shear = 0.0, vorticity = 0.0;  // 1/s
};
Deformation linearDeformation(const std::array<double, 3>& x, const std::array<double, 3>& y,
                              const std::array<double, 3>& u, const std::array<double, 3>& v);

// The velocity gradient of a polygon (x, y in m, counter-clockwise or clockwise, u, v in m/s at
// its vertices) by the line integral around it (Green's theorem, the trapezoidal rule on each
// side, as the RGPS deformation product computes its cells' gradients; Kwok et al. 2008, JGR
// 113, C08010):
//   du/dx = (1/A) sum_i (u_i + u_{i+1}) / 2 (y_{i+1} - y_i),
//   du/dy = -(1/A) sum_i (u_i + u_{i+1}) / 2 (x_{i+1} - x_i),  the same for v,
// A the polygon's signed area. Exact for a linear field; for a triangle it is linearDeformation.
// Throws std::invalid_argument for fewer than 3 vertices, unequal sizes or a zero area.
Deformation polygonDeformation(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& u, const std::vector<double>& v);

// RGPS-style cells: the quadrilaterals of points that lie on a lattice (RGPS's gridpoints start
// on a 10 km grid and its deformation product follows the cells they bound). In a group, the
// lattice spacing s is the median distance to the nearest neighbour; a cell is four points p, q,
// t, r, counter-clockwise, with q - p and r - p sides of s (1 +- tolerance) at 90 +- 30 deg, and
// t within tolerance s of p + (q - p) + (r - p) (a parallelogram: the lattice as it deformed).
struct CellSettings {
  double tolerance = 0.3;   // of s
  double min_side = 1e3;    // m, lattices finer than this are not cells
  double max_side = 100e3;  // m, nor coarser (buoy arrays are triangulated instead)
  bool IsValid(std::string* error) const;
};

// The cells of every group (VelocityPair::day) of `pairs`, observed and model deformation by
// polygonDeformation. Throws std::invalid_argument for invalid settings.
std::vector<TriangleDeformation> cellDeformations(const std::vector<VelocityPair>& pairs,
                                                  const CellSettings& settings = {});

// The triangles of every day of `pairs` (one entry per buoy-day), observed and model deformation.
// Throws std::invalid_argument for invalid settings.
std::vector<TriangleDeformation> triangleDeformations(const std::vector<VelocityPair>& pairs,
                                                      const TriangleSettings& settings = {});

// Model against observed over the triangles: per quantity the count, mean observed and model,
// the RMS of model minus observed, and the correlation (NaN with fewer than 3 triangles).
struct DeformationSkill {
  long triangles = 0;
  double mean_observed = 0.0, mean_model = 0.0;  // 1/s
  double rms_difference = 0.0;                   // 1/s
  double correlation = 0.0;
};
struct TriangleSkill {
  DeformationSkill divergence, shear;
};
TriangleSkill triangleSkill(const std::vector<TriangleDeformation>& triangles);

}  // namespace seaice
