// 1-D ridging (docs/scenes.md, "ridging-1d"): the plastic balance d(P/2)/dx = tau_a of Hibler
// (1979) at rest, with P = P* h (A = 1, C = 0), checked on the momentum right-hand side of the
// model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "seaice/model/inputs/forcing.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/numerics/voronoi.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

const std::string kScene = SEAICE_SOURCE_DIR "/experiments/scenes/ridging-1d.toml";

// Air stress of the scene's uniform wind with no turning: rho_a C_g |U| U (N/m^2).
double airStress(const Scene& s) {
  return s.physics.air_density * s.physics.air_drag_coefficient * std::abs(s.wind.u) * s.wind.u;
}

// Lays a square lattice of the scene's spacing over a strip far wider than the kernel, with the
// analytic profile h(x) = (2 tau_a / P*) (x - x_edge) at rest, and returns the net force per unit
// area (N/m^2) on each cell: m du/dt from the model's right-hand side.
struct Lattice {
  IceCells cells;
  std::vector<double> force_x, force_y;  // N/m^2
};

// With open_water_faces, the cells' Voronoi faces on open water (reach discs of the scene's
// fraction of the spacing) are handed to the equation, as the model does for
// numerics.free_edge_pressure; the areas stay dx^2.
Lattice restingProfile(const Scene& scene, double slope /* 1 */, double x_edge /* m */, int nx,
                       int ny, double h_offset = 0.0 /* m */, bool open_water_faces = false) {
  Lattice out;
  const double dx = scene.numerics.initial_spacing;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
      const double h = h_offset + slope * (x - x_edge);
      out.cells.push_back(i + nx * j, x, y, 0.0, 0.0, dx * dx, h * dx * dx, dx * dx, 0.0, 0);
    }
  }
  const auto rheology = makeRheology(scene.physics);
  const auto wind = makeWindField(scene);
  const auto current = makeCurrentField(scene);
  MomentumEquation equation(scene, *rheology, *wind, *current);
  CoastCells coast;  // none: the strip is wide enough that its ends are not used
  NeighbourSearch search(out.cells.x, out.cells.y);
  const NeighbourLists lists =
      search.nearestLists(out.cells.x, out.cells.y, scene.numerics.neighbours + 1);
  const std::vector<double> coriolis(out.cells.size(), 0.0);
  equation.setCells(out.cells, coast, lists, coriolis);
  const std::size_t n = out.cells.size();
  if (open_water_faces) {
    std::vector<Point2> positions, faces;
    for (std::size_t k = 0; k < n; ++k) positions.emplace_back(out.cells.x[k], out.cells.y[k]);
    const std::vector<double> reach(n, scene.numerics.voronoi_reach_fraction * dx);
    const Polygon far = Polygon::rectangle(-1.0e7, -1.0e7, 1.0e7, 1.0e7);
    voronoiCellAreas(positions, far, nullptr, reach, &faces);
    equation.setOpenWaterFaces(faces);
  }
  std::vector<double> y(4 * n), dydt(4 * n);
  for (std::size_t k = 0; k < n; ++k) {
    y[4 * k] = out.cells.x[k];
    y[4 * k + 1] = out.cells.y[k];
  }
  equation.evaluate(0.0, y.data(), dydt.data());
  for (std::size_t k = 0; k < n; ++k) {
    const double m = scene.physics.ice_density *
                     std::max(out.cells.thickness(k), scene.physics.minimum_inertial_thickness);
    out.force_x.push_back(m * dydt[4 * k + 2]);
    out.force_y.push_back(m * dydt[4 * k + 3]);
  }
  return out;
}

// At rest the VP stress is -P/2 I, so the analytic profile with slope 2 tau_a / P* is in balance:
// the net force on interior cells (2 kernel lengths from the strip's ends) is below 5% of tau_a.
TEST(Ridging1D, AnalyticProfileIsAtRestInTheInterior) {
  const Scene scene = loadScene(kScene);
  const double tau = airStress(scene);
  const double slope = 2.0 * tau / scene.physics.ice_strength_pstar;
  const int nx = 40, ny = 20;
  const double dx = scene.numerics.initial_spacing, margin = 2.0 * scene.numerics.sph_length + dx;
  const Lattice lattice = restingProfile(scene, slope, -200.0e3, nx, ny);
  double worst = 0.0;
  int checked = 0;
  for (std::size_t k = 0; k < lattice.cells.size(); ++k) {
    const double x = lattice.cells.x[k], y = lattice.cells.y[k];
    if (x < margin || x > nx * dx - margin || y < margin || y > ny * dx - margin) continue;
    worst = std::max(worst, std::hypot(lattice.force_x[k], lattice.force_y[k]) / tau);
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 0.05) << "net force / tau_a on the analytic profile";
  std::printf("analytic profile: worst interior |net force| / tau_a = %.4f over %d cells\n", worst,
              checked);
}

// At rest the viscous part of the stress vanishes, so the energy-consistent force of the stresses
// (numerics.stress_divergence) is the centred pressure difference alone: the same forces on every
// cell, edges included, to round-off.
TEST(Ridging1D, EnergyConsistentFormGivesTheSameForcesAtRest) {
  const Scene centred = loadScene(kScene, {"numerics.stress_divergence=centred"});
  const Scene consistent = loadScene(kScene, {"numerics.stress_divergence=energy-consistent"});
  const double tau = airStress(centred);
  const double slope = 2.0 * tau / centred.physics.ice_strength_pstar;
  const Lattice a = restingProfile(centred, slope, -200.0e3, 40, 20);
  const Lattice b = restingProfile(consistent, slope, -200.0e3, 40, 20);
  ASSERT_EQ(a.force_x.size(), b.force_x.size());
  for (std::size_t k = 0; k < a.force_x.size(); ++k) {
    EXPECT_NEAR(a.force_x[k], b.force_x[k], 1e-9 * tau) << k;
    EXPECT_NEAR(a.force_y[k], b.force_y[k], 1e-9 * tau) << k;
  }
}

// The free-edge condition (numerics.free_edge_pressure): a uniform slab at rest without wind,
// h = 1 m, P = P* h. The stress-point differences see no gradient anywhere (the linear
// interpolation reproduces a constant), so without the condition no cell feels a force, edges
// included: the edge is not felt. With it, a cell of the west column (not a corner) has the open
// face (-dx, 0) exactly (its Voronoi cell's other sides are the bisector x + dx/2 and two
// horizontal sides that cancel), so it is pushed west by P/2 dx / dx^2 = P* h / (2 dx); interior
// cells feel nothing, and the forces on the whole slab sum to zero (its boundary is closed).
TEST(Ridging1D, FreeEdgeOfASlabIsPushedOutwardByHalfItsStrengthPerSpacing) {
  for (const char* form : {"centred", "energy-consistent"}) {
    const std::vector<std::string> calm = {"forcing.wind.u_m_per_s=0",
                                           std::string("numerics.stress_divergence=") + form,
                                           "numerics.free_edge_pressure=true"};
    const Scene scene = loadScene(kScene, calm);
    const int nx = 12, ny = 12;
    const double dx = scene.numerics.initial_spacing;                         // m
    const double push = scene.physics.ice_strength_pstar * 1.0 / (2.0 * dx);  // N/m^2
    const Lattice without = restingProfile(scene, 0.0, 0.0, nx, ny, 1.0, false);
    const Lattice with = restingProfile(scene, 0.0, 0.0, nx, ny, 1.0, true);
    double total_x = 0.0, total_y = 0.0;  // N/m^2 x m^2 / dx^2
    for (std::size_t k = 0; k < with.cells.size(); ++k) {
      EXPECT_LT(std::hypot(without.force_x[k], without.force_y[k]), 1e-9 * push) << form << k;
      total_x += with.force_x[k];
      total_y += with.force_y[k];
      const int i = static_cast<int>(k) % nx, j = static_cast<int>(k) / nx;
      if (j == 0 || j == ny - 1) continue;  // corners and the other edges' columns
      if (i == 0) {
        EXPECT_NEAR(with.force_x[k], -push, 1e-6 * push) << form << " west edge, row " << j;
        EXPECT_NEAR(with.force_y[k], 0.0, 1e-6 * push) << form << " west edge, row " << j;
      } else if (i > 0 && i < nx - 1) {
        EXPECT_LT(std::hypot(with.force_x[k], with.force_y[k]), 1e-9 * push) << form << k;
      }
    }
    EXPECT_LT(std::hypot(total_x, total_y), 1e-6 * push) << form;
  }
}

// The open faces are where the reach disc clips a cell, so the condition without a reach is
// refused, naming both keys.
TEST(Ridging1D, FreeEdgeWithoutAReachIsRefused) {
  try {
    loadScene(kScene, {"numerics.voronoi_reach_fraction=0"});
    ADD_FAILURE() << "expected a SceneError";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("numerics.free_edge_pressure"), std::string::npos) << what;
    EXPECT_NE(what.find("numerics.voronoi_reach_fraction"), std::string::npos) << what;
  }
}

// Mean net force / tau_a over the interior of the analytic profile: 1 - (model pressure force /
// tau_a), zero when the pressure gradient is exact.
double meanInteriorImbalance(const Scene& scene) {
  const double tau = airStress(scene);
  const double slope = 2.0 * tau / scene.physics.ice_strength_pstar;
  const int nx = 40, ny = 20;
  const double dx = scene.numerics.initial_spacing, margin = 2.0 * scene.numerics.sph_length + dx;
  const Lattice lattice = restingProfile(scene, slope, -200.0e3, nx, ny);
  double sum = 0.0;
  int checked = 0;
  for (std::size_t k = 0; k < lattice.cells.size(); ++k) {
    const double x = lattice.cells.x[k], y = lattice.cells.y[k];
    if (x < margin || x > nx * dx - margin || y < margin || y > ny * dx - margin) continue;
    sum += lattice.force_x[k] / tau;
    ++checked;
  }
  EXPECT_GT(checked, 50);
  return sum / checked;
}

// With the paper's 20 neighbours and Shepard interpolation of h at the stress points, the list of
// a cell holds the Gaussian only out to ~1.7 L and the interpolation (over cell i's list, not the
// point's own) is pulled toward h_i: the pressure gradient comes out ~15% low and the analytic
// profile is not at rest. The linearly corrected interpolation (the default) reproduces the
// linear profile exactly, so 20 neighbours suffice (docs/numerics-sph.md).
TEST(Ridging1D, TwentyNeighboursWithShepardUnderestimateThePressureGradient) {
  const double shepard = meanInteriorImbalance(
      loadScene(kScene, {"numerics.neighbours=20", "numerics.stress_point_interpolation=shepard"}));
  const double linear = meanInteriorImbalance(
      loadScene(kScene, {"numerics.neighbours=20", "numerics.stress_point_interpolation=linear"}));
  std::printf("20 neighbours: mean interior net force / tau_a = %.4f (Shepard), %.2e (linear)\n",
              shepard, linear);
  EXPECT_GT(shepard, 0.10);
  EXPECT_LT(shepard, 0.20);
  EXPECT_LT(std::abs(linear), 0.01);
}

// The same lattice with twice the analytic slope is pushed back against the wind by tau_a: the
// check above can fail.
TEST(Ridging1D, SteeperProfileIsPushedUpwind) {
  const Scene scene = loadScene(kScene);
  const double tau = airStress(scene);
  const double slope = 4.0 * tau / scene.physics.ice_strength_pstar;
  const int nx = 40, ny = 20;
  const double dx = scene.numerics.initial_spacing, margin = 2.0 * scene.numerics.sph_length + dx;
  const Lattice lattice = restingProfile(scene, slope, -200.0e3, nx, ny);
  for (std::size_t k = 0; k < lattice.cells.size(); ++k) {
    const double x = lattice.cells.x[k], y = lattice.cells.y[k];
    if (x < margin || x > nx * dx - margin || y < margin || y > ny * dx - margin) continue;
    EXPECT_NEAR(lattice.force_x[k] / tau, -1.0, 0.05);
  }
}

}  // namespace
}  // namespace seaice
