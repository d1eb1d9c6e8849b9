// The linearised viscous operator of the momentum equation at rest (docs/scenes.md, open problems:
// the rest motion of ridging-1d; numerics.stress_divergence). In the viscous regime (Delta below
// Delta_min = 1 / cap) the stress is linear in the velocities, so du/dt = J u with all forcing off,
// and a mode with Re(lambda) > 0 grows at that rate whatever the solver. J comes from finite
// differences of the model's right-hand side for the cells in the interior of a square patch (the
// outer rows held at rest), on a perfect lattice and on a disordered one.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "seaice/model/inputs/forcing.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/stress_solver.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

const std::string kScene = SEAICE_SOURCE_DIR "/experiments/scenes/ridging-1d.toml";

// n x n cells of spacing dx (m), 1 m of ice, A = 1, at rest, each displaced by up to `disorder`
// spacings in x and y (fixed seed).
IceCells displacedLattice(double dx, int n, double disorder, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> shift(-disorder * dx, disorder * dx);
  IceCells cells;
  for (int k = 0; k < n * n; ++k) {
    const double x = (k % n + 0.5) * dx + shift(random), y = (k / n + 0.5) * dx + shift(random);
    cells.push_back(k, x, y, 0.0, 0.0, dx * dx, dx * dx, dx * dx, 0.0, 0);
  }
  return cells;
}

// The momentum equation of a scene over a set of cells without coast (the equation borrows the
// rheology and the fields, so they live here with it).
struct PatchEquation {
  PatchEquation(const Scene& scene, const IceCells& cells)
      : rheology(makeRheology(scene.physics)),
        wind(makeWindField(scene)),
        current(makeCurrentField(scene)),
        equation(scene, *rheology, *wind, *current),
        lists(NeighbourSearch(cells.x, cells.y)
                  .nearestLists(cells.x, cells.y, scene.numerics.neighbours + 1)) {
    equation.setCells(cells, CoastCells{}, lists, std::vector<double>(cells.size(), 0.0));
  }
  std::unique_ptr<Rheology> rheology;
  std::unique_ptr<VectorField> wind, current;
  MomentumEquation equation;
  NeighbourLists lists;
};

struct Patch {
  Eigen::MatrixXd jacobian;  // 1/s, d(du/dt)/du of the interior cells (u0, v0, u1, ...)
  Eigen::VectorXd weight;    // kg, a_k m_k of each row's cell: the mass-weighted product
  double viscous_scale;      // 1/s, zeta_max / (m dx^2): the operator's own rate
};

// Square lattice of n x n cells of the scene's spacing, 1 m of ice, A = 1, each cell displaced by
// up to `disorder` spacings in x and y (fixed seed), no wind, no current.
Patch viscousPatch(std::vector<std::string> overrides, double disorder, int n = 20) {
  overrides.push_back("forcing.wind.u_m_per_s=0");
  const Scene scene = loadScene(kScene, overrides);
  const double dx = scene.numerics.initial_spacing;  // m
  const IceCells cells = displacedLattice(dx, n, disorder, 12345);
  PatchEquation patch_equation(scene, cells);
  MomentumEquation& equation = patch_equation.equation;
  // Interior: more than one SPH length plus a spacing from the patch's edge.
  const double margin = scene.numerics.sph_length + dx;
  std::vector<std::size_t> inner;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (std::min({cells.x[k], cells.y[k], n * dx - cells.x[k], n * dx - cells.y[k]}) > margin) {
      inner.push_back(k);
    }
  }
  const std::size_t m = inner.size();
  std::vector<double> y(4 * cells.size(), 0.0), rest(4 * cells.size()), moved(4 * cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    y[4 * k] = cells.x[k];
    y[4 * k + 1] = cells.y[k];
  }
  equation.evaluate(0.0, y.data(), rest.data());
  const double eps = 1.0e-7;  // m/s: strain rates ~1e-11 1/s, far inside the viscous regime
  Patch patch{Eigen::MatrixXd(2 * m, 2 * m), Eigen::VectorXd(2 * m), 0.0};
  for (std::size_t c = 0; c < 2 * m; ++c) {
    const std::size_t slot = 4 * inner[c / 2] + 2 + c % 2;
    y[slot] = eps;
    equation.evaluate(0.0, y.data(), moved.data());
    y[slot] = 0.0;
    for (std::size_t r = 0; r < 2 * m; ++r) {
      const std::size_t row = 4 * inner[r / 2] + 2 + r % 2;
      patch.jacobian(r, c) = (moved[row] - rest[row]) / eps;
    }
  }
  const double mass = scene.physics.ice_density * 1.0;  // kg/m^2
  for (std::size_t r = 0; r < 2 * m; ++r) patch.weight[r] = cells.area[inner[r / 2]] * mass;
  const double zeta_max = scene.physics.ice_strength_pstar * scene.physics.viscosity_cap;  // kg/s
  patch.viscous_scale = zeta_max / (mass * dx * dx);
  return patch;
}

// Largest Re(lambda) of the patch's operator over its own rate.
double growthOverScale(const Patch& patch) {
  const Eigen::VectorXcd lambda =
      Eigen::EigenSolver<Eigen::MatrixXd>(patch.jacobian, false).eigenvalues();
  return lambda.real().maxCoeff() / patch.viscous_scale;
}

// The paper's centred differences (eq. 5 gradient, 40 neighbours, L = 1.5 dx, ridging-1d's cells):
// modes grow at 2.5% of zeta_max / (m dx^2) on the perfect lattice and 13% on one displaced by up
// to 0.2 dx, in proportion to the viscosity cap. At the scene's cap (1e4 s) that is an e-folding
// time of 40 min, which water drag balances near 0.1 m/s: the ridging-1d rest motion. This records
// the defect the energy-consistent form removes.
TEST(ViscousModes, CentredDifferencesHaveGrowingModesProportionalToTheViscosity) {
  const std::vector<std::string> centred = {"numerics.stress_divergence=centred",
                                            "numerics.gradient=standard", "numerics.neighbours=40"};
  std::vector<std::string> stiff = centred;
  stiff.push_back("physics.viscosity_cap_s=1e6");
  const double perfect = growthOverScale(viscousPatch(centred, 0.0));
  const Patch low = viscousPatch(centred, 0.2);
  const Patch high = viscousPatch(stiff, 0.2);
  const double disordered = growthOverScale(low), stiffer = growthOverScale(high);
  std::printf(
      "centred: growth / scale %.4f (perfect lattice), %.4f (disorder 0.2), %.4f (cap x100)\n",
      perfect, disordered, stiffer);
  EXPECT_GT(perfect, 0.01);
  EXPECT_GT(disordered, 0.1);
  EXPECT_LT(disordered, 0.3);
  EXPECT_NEAR(stiffer / disordered, 1.0, 1e-4);  // rate proportional to the cap (1e-6: round-off)
}

// The energy-consistent form: no mode grows (Re(lambda) <= 0 up to finite-difference round-off),
// with either gradient, 20 or 40 neighbours, on perfect and disordered lattices, and its operator
// is symmetric in the mass-weighted product, (a_k m_k) J_kl = (a_l m_l) J_lk.
TEST(ViscousModes, EnergyConsistentFormIsDissipativeAndSymmetric) {
  const std::vector<std::vector<std::string>> settings = {
      {"numerics.stress_divergence=energy-consistent", "numerics.gradient=standard",
       "numerics.neighbours=40"},
      {"numerics.stress_divergence=energy-consistent", "numerics.gradient=corrected",
       "numerics.neighbours=20"}};
  for (const auto& setting : settings) {
    for (const double disorder : {0.0, 0.2}) {
      const Patch patch = viscousPatch(setting, disorder);
      const double growth = growthOverScale(patch);
      const Eigen::MatrixXd weighted = patch.weight.asDiagonal() * patch.jacobian;
      const double asymmetry =
          (weighted - weighted.transpose()).cwiseAbs().maxCoeff() / weighted.cwiseAbs().maxCoeff();
      std::printf("%s, disorder %.1f: growth / scale %+.2e, asymmetry %.1e\n",
                  setting.back().c_str(), disorder, growth, asymmetry);
      EXPECT_LT(growth, 1e-6);
      EXPECT_LT(asymmetry, 1e-6);
    }
  }
}

// The viscous force of the energy-consistent form is a sum of internal forces: over a patch
// without coast and with uniform ice (no pressure gradient), sum_k a_k F_k = 0 for any
// velocities, viscous or plastic.
TEST(ViscousModes, EnergyConsistentForceConservesMomentum) {
  const Scene scene = loadScene(
      kScene, {"numerics.stress_divergence=energy-consistent", "forcing.wind.u_m_per_s=0"});
  const double dx = scene.numerics.initial_spacing;  // m
  IceCells cells = displacedLattice(dx, 14, 0.2, 7);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> speed(-0.2, 0.2);  // m/s
  for (std::size_t k = 0; k < cells.size(); ++k) {
    cells.u[k] = speed(random);
    cells.v[k] = speed(random);
  }
  PatchEquation patch(scene, cells);
  MomentumEquation& equation = patch.equation;
  for (const double scale : {1e-6, 1.0}) {  // viscous regime, plastic regime
    std::vector<double> y(4 * cells.size()), with_drag(4 * cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      y[4 * k] = cells.x[k];
      y[4 * k + 1] = cells.y[k];
      y[4 * k + 2] = scale * cells.u[k];
      y[4 * k + 3] = scale * cells.v[k];
    }
    equation.evaluate(0.0, y.data(), with_drag.data());
    double total_x = 0.0, total_y = 0.0, size = 0.0;  // N
    const double m = scene.physics.ice_density;       // kg/m^2 (1 m of ice)
    for (std::size_t k = 0; k < cells.size(); ++k) {
      // Remove the water drag (no current: tau_w = -rho_w C_w |u| u) to leave the stress force.
      const Eigen::Vector2d u(y[4 * k + 2], y[4 * k + 3]);
      const Eigen::Vector2d drag = equation.waterStress(Eigen::Vector2d::Zero(), u, 1.0);
      const double fx = m * with_drag[4 * k + 2] - drag.x(),
                   fy = m * with_drag[4 * k + 3] - drag.y();
      total_x += cells.area[k] * fx;
      total_y += cells.area[k] * fy;
      size += cells.area[k] * std::hypot(fx, fy);
    }
    std::printf("velocity scale %g: |sum a F| / sum |a F| = %.1e\n", scale,
                std::hypot(total_x, total_y) / size);
    EXPECT_LT(std::hypot(total_x, total_y), 1e-9 * size);
  }
}

}  // namespace
}  // namespace seaice

namespace seaice {
namespace {

// The ratio of the true stiffness of the viscous operator to the mEVP solver's per-cell estimate
// (mevp_stress_solver.cc): gamma_true / gamma_est = max |lambda(J)| / max_i (zeta_max w_i / (m_i d_i)),
// with w_i = max_p sum_j |b_pj| over the interior cells.
double stiffnessRatio(std::vector<std::string> overrides, double disorder) {
  const Patch patch = viscousPatch(overrides, disorder);
  overrides.push_back("forcing.wind.u_m_per_s=0");
  const Scene scene = loadScene(kScene, overrides);
  const double dx = scene.numerics.initial_spacing;  // m
  const int n = 20;
  const IceCells cells = displacedLattice(dx, n, disorder, 12345);
  PatchEquation patch_equation(scene, cells);
  std::vector<double> y(4 * cells.size(), 0.0);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    y[4 * k] = cells.x[k];
    y[4 * k + 1] = cells.y[k];
  }
  StressPointOperator op;
  patch_equation.equation.buildStressPointOperator(y.data(), op);
  const double margin = scene.numerics.sph_length + dx;
  const double mass = scene.physics.ice_density * 1.0;                                     // kg/m^2
  const double zeta_max = scene.physics.ice_strength_pstar * scene.physics.viscosity_cap;  // kg/s
  double estimate = 0.0;                                                                   // 1/s
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (std::min({cells.x[i], cells.y[i], n * dx - cells.x[i], n * dx - cells.y[i]}) <= margin)
      continue;
    const std::size_t len = patch_equation.lists.of(i).size();
    const std::size_t base = 4 * static_cast<std::size_t>(op.offsets[i]);
    double weight = 0.0;
    for (int p = 0; p < 4; ++p) {
      double sum = 0.0;
      for (std::size_t j = 0; j < len; ++j)
        sum += std::hypot(op.bx[base + p * len + j], op.by[base + p * len + j]);
      weight = std::max(weight, sum);
    }
    estimate = std::max(estimate, zeta_max * weight / (mass * op.offset[i]));
  }
  const Eigen::VectorXcd lambda =
      Eigen::EigenSolver<Eigen::MatrixXd>(patch.jacobian, false).eigenvalues();
  return lambda.cwiseAbs().maxCoeff() / estimate;
}

// With the replacement pressure the energy-consistent form puts the whole stress through the
// adjoint (stress_divergence.cc), whose power -sum_p A_p sigma_p : G_p = sum_k a_k F_k . u_k is
// never positive: sigma : e = zeta Delta (Delta - tr e) >= 0 (rheology.h). Checked for random
// velocities in the viscous and the plastic regime on a disordered lattice with uneven ice.
TEST(ViscousModes, EnergyConsistentWithReplacementPressureNeverCreatesEnergy) {
  const Scene scene =
      loadScene(kScene, {"numerics.stress_divergence=energy-consistent",
                         "physics.replacement_pressure=true", "numerics.free_edge_pressure=false",
                         "physics.viscosity_cap_s=2.5e8", "forcing.wind.u_m_per_s=0"});
  const double dx = scene.numerics.initial_spacing;  // m
  IceCells cells = displacedLattice(dx, 14, 0.2, 11);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> thickness(0.5, 2.0);  // m
  for (std::size_t k = 0; k < cells.size(); ++k)
    cells.ice_volume[k] = thickness(random) * cells.area[k];
  std::uniform_real_distribution<double> speed(-0.2, 0.2);  // m/s
  PatchEquation patch(scene, cells);
  MomentumEquation& equation = patch.equation;
  for (int trial = 0; trial < 6; ++trial) {
    const double scale = trial % 2 == 0 ? 1e-6 : 1.0;  // viscous, plastic
    std::vector<double> y(4 * cells.size()), rate(4 * cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      y[4 * k] = cells.x[k];
      y[4 * k + 1] = cells.y[k];
      y[4 * k + 2] = scale * speed(random);
      y[4 * k + 3] = scale * speed(random);
    }
    equation.evaluate(0.0, y.data(), rate.data());
    double power = 0.0, size = 0.0;  // W
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const Eigen::Vector2d u(y[4 * k + 2], y[4 * k + 3]);
      const Eigen::Vector2d drag = equation.waterStress(Eigen::Vector2d::Zero(), u, 1.0);
      const double m = equation.mass()[k];
      const Eigen::Vector2d force(m * rate[4 * k + 2] - drag.x(), m * rate[4 * k + 3] - drag.y());
      power += cells.area[k] * force.dot(u);
      size += cells.area[k] * force.norm() * u.norm();
    }
    std::printf("replacement pressure, velocity scale %g: stress power / sum |a F u| = %+.3e\n",
                scale, power / size);
    EXPECT_LT(power, 1e-12 * size) << trial;
    EXPECT_GT(size, 0.0);
  }
}

// numerics.mevp_stability_factor = 0 (the default) selects c = 4 gamma_true / gamma_est for the
// form (stress_solver.cc): the shipped value is the spectrum's ratio, at its largest over the
// perfect and the disordered lattice, times Kimmritz et al.'s (2016) safety multiple 4, rounded
// up by less than 10%.
TEST(ViscousModes, TheStabilityFactorIsCalibratedFromTheSpectrum) {
  for (const char* form : {"centred", "energy-consistent"}) {
    double largest = 0.0;
    for (const double disorder : {0.0, 0.2}) {
      const double ratio =
          stiffnessRatio({std::string("numerics.stress_divergence=") + form}, disorder);
      std::printf("%s, disorder %.1f: gamma_true / gamma_est = %.4f\n", form, disorder, ratio);
      largest = std::max(largest, ratio);
    }
    const double shipped = calibratedStabilityFactor(form);
    EXPECT_GE(shipped, 4.0 * largest) << form;
    EXPECT_LT(shipped, 1.1 * 4.0 * largest) << form;
  }
}

}  // namespace
}  // namespace seaice
