// The modified-EVP stress solver (stress_solver.h): implicit drag and Coriolis in free drift,
// convergence toward the viscous-plastic solution with the subcycles, agreement with the explicit
// reference on the Hunke (2001) box, a lone cell's convergence rate, and thread-count independence.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "hunke_box.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/processes/stress_solver.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {
using namespace hunke_box;

// Steady free drift of 1 cm ice under a 20 m/s wind: the water-drag time scale rho h / (rho_w C_w
// |u|) is about 10 s, yet the implicit update is stable at one-hour steps and its steady state is
// the analytic balance (backward Euler has the exact steady state). The balance is solved by the
// scene's own forces: the residual of the explicit right-hand side at the mEVP velocity.
TEST(Mevp, ThinIceFreeDriftIsStableAtHourStepsAndBalanced) {
  const std::vector<std::string> settings = {"scene.duration_days=2",
                                             "initial.thickness_m=0.01",
                                             "forcing.wind.u_m_per_s=20",
                                             "forcing.wind.v_m_per_s=0",
                                             "physics.minimum_inertial_thickness_m=0.001",
                                             "numerics.stress_solver=mevp",
                                             "numerics.mevp_outer_step_s=3600"};
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml", settings);
  const Model model = runDays(scene, 2.0);
  const auto& c = model.cells();
  ASSERT_GT(c.size(), 10u);
  // The explicit tendency at the final state is the net force: zero at the balance.
  auto wind = makeWindField(scene, nullptr);
  auto current = makeCurrentField(scene, nullptr);
  auto rheology = makeRheology(scene.physics);
  MomentumEquation equation(scene, *rheology, *wind, *current);
  NeighbourLists lists;
  lists.offsets.push_back(0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    lists.indices.push_back(static_cast<std::int32_t>(i));
    lists.offsets.push_back(static_cast<std::int32_t>(i + 1));
  }
  const double f = 2.0 * 7.2921e-5 * std::sin(scene.physics.coriolis_latitude);
  std::vector<double> coriolis(c.size(), f);
  equation.setCells(c, model.coast(), lists, coriolis);
  std::vector<double> y(4 * c.size()), dydt(4 * c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    y[4 * i] = c.x[i];
    y[4 * i + 1] = c.y[i];
    y[4 * i + 2] = c.u[i];
    y[4 * i + 3] = c.v[i];
  }
  equation.evaluate(model.time(), y.data(), dydt.data());
  double worst_acceleration = 0.0;  // m/s^2
  int interior = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    // Interior cells only: at the open edges the Voronoi reset after the last integration changed
    // the cells' area, hence their mass and the Coriolis term of the balance.
    const auto& d = scene.domain;
    const double margin = 2.0 * scene.numerics.initial_spacing;  // m
    if (c.x[i] < d.x_min + margin || c.x[i] > d.x_max - margin || c.y[i] < d.y_min + margin ||
        c.y[i] > d.y_max - margin) {
      continue;
    }
    ++interior;
    worst_acceleration = std::max(worst_acceleration, std::hypot(dydt[4 * i + 2], dydt[4 * i + 3]));
  }
  const double speed = meanSpeed(c);
  std::printf("thin-ice free drift: %.4f m/s, worst residual acceleration %.2e m/s^2\n", speed,
              worst_acceleration);
  EXPECT_GT(interior, 50);
  EXPECT_GT(speed, 0.2);  // about 2% of the wind for thin ice
  // A residual of 1e-7 m/s^2 would change the velocity by 1 mm/s in 3 hours: balanced.
  EXPECT_LT(worst_acceleration, 1e-7);
}

// The residual falls with the subcycles, and the converged mEVP (the default targets) matches the
// explicit solver at a tenth of the paper's velocity tolerance cell by cell after a day of the
// coarse box: the RMS of |u_mEVP - u_explicit| over the cells is under 5% of the RMS speed
// (measured 0.0018 of 0.1265 m/s, 1.4%), and the mean speeds agree within 2%.
TEST(Mevp, ResidualFallsWithSubcyclesAndMatchesExplicitReferenceCellByCell) {
  const Convergence c = convergenceAgainstExplicit("", 1.0);
  EXPECT_LT(c.residual_many, 0.5 * c.residual_few);
  EXPECT_LT(c.residual_many, 0.01);
  EXPECT_LE(c.residual_adaptive, 0.01);
  EXPECT_LT(c.rms_difference, 0.05 * c.rms_speed_reference);
  EXPECT_NEAR(c.speed_adaptive / c.speed_reference, 1.0, 0.02);
}

void checkThreadIndependence(const Scene& scene) {
  omp_set_num_threads(1);
  const Model one = runDays(scene, 1.0);
  omp_set_num_threads(2);
  const Model two = runDays(scene, 1.0);
  ASSERT_EQ(one.cells().size(), two.cells().size());
  for (std::size_t i = 0; i < one.cells().size(); ++i) {
    ASSERT_EQ(std::memcmp(&one.cells().u[i], &two.cells().u[i], sizeof(double)), 0) << i;
    ASSERT_EQ(std::memcmp(&one.cells().x[i], &two.cells().x[i], sizeof(double)), 0) << i;
  }
}

TEST(Mevp, CentredResultsDoNotDependOnTheThreadCount) {
  checkThreadIndependence(coarseHunkeBox({"numerics.stress_divergence=centred"}));
}

// The energy-consistent force (the default) gathers each cell's force from its neighbours' stress
// points in a fixed order, so it too is bit-identical on 1 and 2 threads.
TEST(Mevp, EnergyConsistentResultsDoNotDependOnTheThreadCount) {
  checkThreadIndependence(coarseHunkeBox({"numerics.stress_divergence=energy-consistent"}));
}

// The channel-arch pack has a free edge upwind from the start, and the scene sets the
// energy-consistent force and the free edge (numerics.free_edge_pressure).
TEST(Mevp, FreeEdgeResultsDoNotDependOnTheThreadCount) {
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/channel-arch.toml");
  ASSERT_TRUE(scene.numerics.free_edge_pressure);
  checkThreadIndependence(scene);
}

// A cell alone in a 60 km box (the stability study's case): its Voronoi area is the box's water,
// so the floe touches both walls, the wind presses it into the corner, and the walls hold it.
// Without ice neighbours its iteration is the velocity relaxation with the wall's constraint and
// the Newton-linearised drag; it converges within two blocks (60 subcycles) of most outer steps.
TEST(Mevp, ALoneCellInACornerIsHeldAndConverges) {
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/stability/box.toml",
                                {"domain.x_max_km=60", "domain.y_max_km=60"});
  Model model(scene);
  ASSERT_EQ(model.cells().size(), 1u);
  const double x0 = model.cells().x[0], y0 = model.cells().y[0];  // m
  model.advanceTo(86400.0);
  const double moved = std::hypot(model.cells().x[0] - x0, model.cells().y[0] - y0);  // m
  const RunCounters& c = model.counters();
  const double per_step = static_cast<double>(c.mevp_subcycles) / c.substeps_accepted;
  std::printf("lone cell: moved %.1f m, residual max %.2e, %.1f subcycles an outer step\n", moved,
              c.mevp_residual_max, per_step);
  EXPECT_LT(moved, 1000.0);                                             // held
  EXPECT_LT(std::hypot(model.cells().u[0], model.cells().v[0]), 1e-3);  // m/s
  EXPECT_LE(c.mevp_residual_max, scene.numerics.mevp_residual_target);
  EXPECT_EQ(c.mevp_unconverged_steps, 0);
  EXPECT_LE(per_step, 120.0);
}

// The stresses carry over between outer steps (Bouillon et al. 2013; Kimmritz et al. 2015): two
// outer steps in one call equal one call per outer step, bit for bit, and the second call does
// start from the stored stresses (starting it afresh, as a new full step does, differs).
TEST(Mevp, AnOuterStepStartedFromTheStoredStressesEqualsTheContinuedIteration) {
  const Scene scene =
      coarseHunkeBox({"numerics.stress_divergence=energy-consistent",
                      "numerics.free_edge_pressure=true", "numerics.mevp_subcycles=60"});
  Model spun_up(scene, ModelOptions{.threads = 1});
  spun_up.advanceTo(scene.numerics.full_step);  // moving, strained ice
  const ModelState state = spun_up.state();
  auto rheology = makeRheology(scene.physics);
  auto wind = makeWindField(scene, nullptr);
  auto current = makeCurrentField(scene, nullptr);
  const double f = scene.physics.coriolis_parameter;  // 1/s
  const double dt = scene.numerics.mevp_outer_step;   // s
  // Two outer steps from the spun-up state, cut into `calls` advance() calls.
  auto advance = [&](int calls, bool fresh_second_call) {
    MomentumEquation equation(scene, *rheology, *wind, *current);
    equation.setThreadCount(1);
    equation.setCells(state.cells, state.coast, state.neighbours,
                      std::vector<double>(state.cells.size(), f));
    MevpStressSolver::Options options;
    options.outer_step = dt;
    options.subcycles = 60;
    options.stability_factor = calibratedStabilityFactor("energy-consistent");
    MevpStressSolver solver(options);
    std::vector<double> y(4 * state.cells.size());
    for (std::size_t i = 0; i < state.cells.size(); ++i) {
      y[4 * i] = state.cells.x[i];
      y[4 * i + 1] = state.cells.y[i];
      y[4 * i + 2] = state.cells.u[i];
      y[4 * i + 3] = state.cells.v[i];
    }
    double t = state.time, step = 0.0;
    if (calls == 1) {
      solver.advance(equation, t, state.time + 2.0 * dt, y, step, {});
    } else {
      solver.advance(equation, t, state.time + dt, y, step, {});
      if (fresh_second_call) solver.beginFullStep();
      solver.advance(equation, t, state.time + 2.0 * dt, y, step, {});
    }
    return y;
  };
  const std::vector<double> continued = advance(1, false), resumed = advance(2, false),
                            restarted = advance(2, true);
  ASSERT_EQ(continued.size(), resumed.size());
  EXPECT_EQ(std::memcmp(continued.data(), resumed.data(), continued.size() * sizeof(double)), 0);
  double difference = 0.0;  // m/s
  for (std::size_t k = 2; k < continued.size(); k += 4)
    difference = std::max(difference, std::abs(continued[k] - restarted[k]));
  std::printf("carry-over: resumed == continued; restarted from sigma_VP differs by %.2e m/s\n",
              difference);
  EXPECT_GT(difference, 1e-9);
}

// The residual targets (numerics.mevp_residual_target, _cell_residual_target): blocks of
// numerics.mevp_subcycles follow until every outer step's global residual and the 95th percentile
// of its cells' are at most their targets. The 20 m pack at the viscosity cap ends a fixed 120
// subcycles at a residual of 0.80 and converges with the targets in about 600 an outer step; a
// target with no room for a second block is the fixed count bit for bit; the checks between blocks
// change nothing; a maximum below the block is refused, naming both keys.
TEST(Mevp, TheResidualTargetsAddSubcyclesUntilEveryOuterStepConverges) {
  auto scene = [&](std::vector<std::string> more) {
    more.push_back("initial.thickness_m=20");
    return loadScene(SEAICE_SOURCE_DIR "/experiments/stability/box.toml", more);
  };
  const std::vector<std::string> no_targets = {"numerics.mevp_residual_target=0",
                                               "numerics.mevp_cell_residual_target=0"};
  auto fixed = [&](int subcycles) {
    std::vector<std::string> s = no_targets;
    s.push_back("numerics.mevp_subcycles=" + std::to_string(subcycles));
    return scene(s);
  };
  auto run = [](const Scene& s) {
    Model model(s, ModelOptions{.threads = 1});
    model.advanceTo(s.numerics.full_step);
    return model;
  };
  auto per_step = [](const Model& m) {
    return static_cast<double>(m.counters().mevp_subcycles) /
           static_cast<double>(m.counters().substeps_accepted);
  };

  const Model fixed_120 = run(fixed(120));
  const Model targeted = run(scene({}));
  const double fixed_mean = fixed_120.counters().mevp_residual_sum / 6.0;  // 6 outer steps of 2 h
  std::printf(
      "20 m pack: residual %.3f at 120 subcycles; %.1f subcycles an outer step for the "
      "targets, worst %.4f\n",
      fixed_mean, per_step(targeted), targeted.counters().mevp_residual_max);
  EXPECT_GT(fixed_mean, 0.5);
  EXPECT_LE(targeted.counters().mevp_residual_max, 0.01);
  EXPECT_LE(targeted.counters().mevp_cell_residuals.quantile(0.95), 0.04 * 1.13);  // bin edge
  EXPECT_EQ(targeted.counters().mevp_unconverged_steps, 0);
  EXPECT_GT(per_step(targeted), 240.0);

  const Model no_room = run(scene({"numerics.mevp_max_subcycles=30"}));
  const Model fixed_30 = run(fixed(30));
  ASSERT_EQ(no_room.cells().size(), fixed_30.cells().size());
  EXPECT_GT(no_room.counters().mevp_unconverged_steps, 0);  // the targets were not reached
  for (std::size_t i = 0; i < no_room.cells().size(); ++i) {
    ASSERT_EQ(std::memcmp(&no_room.cells().u[i], &fixed_30.cells().u[i], sizeof(double)), 0);
    ASSERT_EQ(std::memcmp(&no_room.cells().x[i], &fixed_30.cells().x[i], sizeof(double)), 0);
  }

  // A check leaves the iteration as it was: four blocks of 120 with three failed checks between
  // them are 480 subcycles in one block, bit for bit.
  const Model checked =
      run(scene({"numerics.mevp_residual_target=1e-9", "numerics.mevp_cell_residual_target=0",
                 "numerics.mevp_subcycles=120", "numerics.mevp_max_subcycles=480"}));
  const Model straight = run(fixed(480));
  EXPECT_EQ(checked.counters().mevp_subcycles, straight.counters().mevp_subcycles);
  for (std::size_t i = 0; i < checked.cells().size(); ++i) {
    ASSERT_EQ(std::memcmp(&checked.cells().u[i], &straight.cells().u[i], sizeof(double)), 0);
  }

  try {
    run(scene({"numerics.mevp_subcycles=120", "numerics.mevp_max_subcycles=100"}));
    ADD_FAILURE() << "a maximum below the subcycles was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("numerics.mevp_max_subcycles (100)"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("numerics.mevp_subcycles (120)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace seaice

namespace seaice {
namespace {
using namespace hunke_box;

// The stress-point operator of the default (corrected) gradient reproduces the gradient of a
// linear velocity field exactly at every stress point of a jittered lattice, the moment matrix
// being taken about the cell (r_k - r_i) with the cell's own velocity as reference: for
// u = u0 + G r, u_k - u_i = G (r_k - r_i), so B = G M and B M^-1 = G.
TEST(StressPointOperator, CorrectedWeightsAreExactForLinearVelocity) {
  const Scene scene = coarseHunkeBox({"physics.coast_lends_strength=false"});
  Model model(scene);
  IceCells cells = model.cells();
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> jitter(-15.0e3, 15.0e3);  // m
  Eigen::Matrix2d g;
  g << 2.0e-7, -1.0e-7, 0.5e-7, -3.0e-7;  // 1/s
  for (std::size_t i = 0; i < cells.size(); ++i) {
    cells.x[i] += jitter(random);
    cells.y[i] += jitter(random);
    const Eigen::Vector2d u =
        Eigen::Vector2d(0.05, -0.02) + g * Eigen::Vector2d(cells.x[i], cells.y[i]);
    cells.u[i] = u.x();
    cells.v[i] = u.y();
  }
  std::vector<double> x(cells.x), y(cells.y);
  NeighbourLists lists = NeighbourSearch(x, y).nearestLists(x, y, scene.numerics.neighbours + 1);
  auto wind = makeWindField(scene, nullptr);
  auto current = makeCurrentField(scene, nullptr);
  auto rheology = makeRheology(scene.physics);
  MomentumEquation equation(scene, *rheology, *wind, *current);
  equation.setCells(cells, CoastCells{}, lists, std::vector<double>(cells.size(), 0.0));
  std::vector<double> state(4 * cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    state[4 * i] = cells.x[i];
    state[4 * i + 1] = cells.y[i];
  }
  StressPointOperator op;
  equation.buildStressPointOperator(state.data(), op);
  double worst = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto list = lists.of(i);
    for (int p = 0; p < 4; ++p) {
      Eigen::Matrix2d grad = Eigen::Matrix2d::Zero();
      for (std::size_t j = 0; j < list.size(); ++j) {
        const std::size_t w = 4 * op.offsets[i] + p * list.size() + j;
        const double du = cells.u[list[j]] - cells.u[i], dv = cells.v[list[j]] - cells.v[i];
        grad += Eigen::Vector2d(du, dv) * Eigen::RowVector2d(op.bx[w], op.by[w]);
      }
      worst = std::max(worst, (grad - g).norm() / g.norm());
    }
  }
  std::printf("stress-point gradient of a linear field, jittered lattice: worst relative %.2e\n",
              worst);
  EXPECT_LT(worst, 1e-10);
}

}  // namespace
}  // namespace seaice
