// Passive observation points (passive_points.h) against exact trajectories, and synthetic buoys
// (synthetic_buoys.h) from a truth run.
#include "seaice/assimilation/passive_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/model.h"

namespace seaice {
namespace {

// A regular lattice of cells (spacing 50 km over 1000 km) carrying the velocity field (u, v)(x, y).
struct Lattice {
  std::vector<std::int64_t> id;
  std::vector<double> x, y, u, v, area;
};

template <class Field>
Lattice lattice(Field field) {
  Lattice l;
  const double spacing = 50e3;  // m
  std::int64_t next = 0;
  for (double y = -500e3; y <= 500e3 + 1; y += spacing) {
    for (double x = -500e3; x <= 500e3 + 1; x += spacing) {
      const auto [u, v] = field(x, y);
      l.id.push_back(next++);
      l.x.push_back(x);
      l.y.push_back(y);
      l.u.push_back(u);
      l.v.push_back(v);
      l.area.push_back(spacing * spacing);
    }
  }
  return l;
}

IceCells cellsOf(const Lattice& l) {
  IceCells cells;
  for (std::size_t i = 0; i < l.id.size(); ++i) {
    cells.push_back(l.id[i], l.x[i], l.y[i], l.u[i], l.v[i], l.area[i], l.area[i], l.area[i], 0.0,
                    0);
  }
  return cells;
}

SubstepView viewOf(double time, const Lattice& l) {
  return SubstepView{time, l.id, l.x, l.y, l.u, l.v, l.area, {}, {}, {}, {}};  // no start state
}

TEST(PassivePoints, UniformFieldLinearInTimeIsIntegratedExactlyToRequestedTimes) {
  // U(t) = (0.1 + 1e-6 t, -0.05) m/s, uniform: the Shepard interpolation reproduces it exactly and
  // Heun's rule integrates a field linear in time exactly, also to times inside an interval.
  auto at = [](double t) {
    return lattice([t](double, double) { return std::pair{0.1 + 1e-6 * t, -0.05}; });
  };
  PassivePointTracker tracker;
  const std::vector<double> times = {1800.0, 3600.0, 9000.0, 10800.0};
  tracker.add(PassivePoint{"a", 0.0, 10e3, -20e3, times});
  tracker.add(PassivePoint{"late", 5400.0, 0.0, 0.0, {5400.0, 10800.0}});
  tracker.start(0.0, cellsOf(at(0.0)));
  for (double t = 3600.0; t <= 10800.0; t += 3600.0) tracker.observe(viewOf(t, at(t)));
  auto x_of = [](double t0, double t1) {  // integral of u from t0 to t1
    return 0.1 * (t1 - t0) + 0.5e-6 * (t1 * t1 - t0 * t0);
  };
  ASSERT_EQ(tracker.recorded(0).size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const TrackedPosition& p = tracker.recorded(0)[k];
    EXPECT_TRUE(p.valid);
    EXPECT_DOUBLE_EQ(p.time, times[k]);
    EXPECT_NEAR(p.x, 10e3 + x_of(0.0, times[k]), 1e-6);  // m
    EXPECT_NEAR(p.y, -20e3 - 0.05 * times[k], 1e-6);     // m
  }
  ASSERT_EQ(tracker.recorded(1).size(), 2u);
  EXPECT_NEAR(tracker.recorded(1)[0].x, 0.0, 1e-9);
  EXPECT_NEAR(tracker.recorded(1)[1].x, x_of(5400.0, 10800.0), 1e-6);
  EXPECT_DOUBLE_EQ(tracker.time(), 10800.0);
}

// Cell management between views, as the model's "full" management does at the end of a full step:
// from 1 h the two cells beside the point are merged into one new cell at their midpoint with
// their summed area, from 2 h a new cell is created in a gap near the point, from 3 h the
// lattice's last column is removed. The field is uniform and linear in time, which the Shepard
// interpolation reproduces on any set of cells, so the point must move exactly as on the
// unchanged lattice (to rounding) whatever the cells around it.
TEST(PassivePoints, MergedCreatedAndRemovedCellsLeaveAUniformFieldExact) {
  auto uniform = [](double t) {
    return lattice([t](double, double) { return std::pair{0.1 + 1e-6 * t, -0.05}; });
  };
  auto managed = [&](double t) {
    Lattice l = uniform(t);
    Lattice out;
    auto keep = [&](std::size_t i) {
      out.id.push_back(l.id[i]);
      out.x.push_back(l.x[i]);
      out.y.push_back(l.y[i]);
      out.u.push_back(l.u[i]);
      out.v.push_back(l.v[i]);
      out.area.push_back(l.area[i]);
    };
    double merged_area = 0.0;
    for (std::size_t i = 0; i < l.id.size(); ++i) {
      const bool beside_point = l.y[i] == 0.0 && (l.x[i] == 0.0 || l.x[i] == 50e3);
      const bool last_column = l.x[i] > 499e3;
      if (t >= 3600.0 && beside_point) {
        merged_area += l.area[i];
        continue;
      }
      if (t >= 3 * 3600.0 && last_column) continue;
      keep(i);
    }
    if (t >= 3600.0) {  // the merged cell, a new id
      out.id.push_back(100000);
      out.x.push_back(25e3);
      out.y.push_back(0.0);
      out.u.push_back(l.u[0]);
      out.v.push_back(l.v[0]);
      out.area.push_back(merged_area);
    }
    if (t >= 2 * 3600.0) {  // a created cell in the gap between (0, -50) and (50, -50) km
      out.id.push_back(100001);
      out.x.push_back(25e3);
      out.y.push_back(-25e3);
      out.u.push_back(l.u[0]);
      out.v.push_back(l.v[0]);
      out.area.push_back(0.25 * l.area[0]);
    }
    return out;
  };
  PassivePointTracker tracker;
  const std::vector<double> times = {1800.0, 5400.0, 9000.0, 14400.0};
  tracker.add(PassivePoint{"a", 0.0, 10e3, -20e3, times});
  tracker.start(0.0, cellsOf(managed(0.0)));
  for (double t = 3600.0; t <= 14400.0; t += 3600.0) {
    const Lattice l = managed(t);
    ASSERT_NE(l.id, uniform(t).id);  // the cells differ from the lattice's
    tracker.observe(viewOf(t, l));
  }
  auto x_of = [](double t0, double t1) { return 0.1 * (t1 - t0) + 0.5e-6 * (t1 * t1 - t0 * t0); };
  ASSERT_EQ(tracker.recorded(0).size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const TrackedPosition& p = tracker.recorded(0)[k];
    EXPECT_TRUE(p.valid) << k;
    EXPECT_NEAR(p.x, 10e3 + x_of(0.0, times[k]), 1e-6) << k;  // m
    EXPECT_NEAR(p.y, -20e3 - 0.05 * times[k], 1e-6) << k;     // m
  }
}

TEST(PassivePoints, SolidBodyRotationKeepsTheRadiusAndTurnsByTheAngle) {
  // u = -Omega y, v = Omega x: a circle of radius r at angular speed Omega. On the lattice's
  // interior the interpolation of a linear field is exact; Heun's rule with dt = 1 h and
  // Omega dt = 0.0036 has a relative error per step of (Omega dt)^3 / 6 in radius, so 24 steps
  // keep the radius to 1e-7 r and the angle to 1e-5 rad.
  const double omega = 1e-6;  // 1/s
  const Lattice field = lattice([omega](double x, double y) {
    return std::pair{-omega * y, omega * x};
  });
  PassivePointTracker tracker;
  const double r = 100e3;  // m
  tracker.add(PassivePoint{"ring", 0.0, r, 0.0, {86400.0}});
  tracker.start(0.0, cellsOf(field));
  for (int h = 1; h <= 24; ++h) tracker.observe(viewOf(3600.0 * h, field));
  const TrackedPosition& p = tracker.recorded(0).at(0);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(std::hypot(p.x, p.y), r, 1e-7 * r);
  EXPECT_NEAR(std::atan2(p.y, p.x), omega * 86400.0, 1e-5);
}

TEST(PassivePoints, PointOutsideTheIceIsInvalidAndStops) {
  const Lattice field = lattice([](double, double) { return std::pair{0.2, 0.0}; });
  PassivePointTracker tracker;  // coverage radius 200 km
  tracker.add(PassivePoint{"far", 0.0, 900e3, 0.0, {3600.0}});
  tracker.add(PassivePoint{"edge", 0.0, 640e3, 0.0, {3600.0, 7200.0}});
  tracker.start(0.0, cellsOf(field));
  tracker.observe(viewOf(3600.0, field));
  tracker.observe(viewOf(7200.0, field));
  EXPECT_FALSE(tracker.recorded(0).at(0).valid);
  EXPECT_DOUBLE_EQ(tracker.recorded(0).at(0).x, 900e3);
  // 640 km is 140 km beyond the last column: covered, then carried to 640 + 0.72 km.
  EXPECT_TRUE(tracker.recorded(1).at(1).valid);
  EXPECT_NEAR(tracker.recorded(1).at(1).x, 640e3 + 0.2 * 7200.0, 1e-6);
}

TEST(PassivePoints, RefusesUnsortedTimesAndViewsBeforeStart) {
  PassivePointTracker tracker;
  EXPECT_THROW(tracker.add(PassivePoint{"a", 100.0, 0.0, 0.0, {50.0}}), std::invalid_argument);
  EXPECT_THROW(tracker.add(PassivePoint{"b", 0.0, 0.0, 0.0, {20.0, 10.0}}), std::invalid_argument);
  const Lattice field = lattice([](double, double) { return std::pair{0.0, 0.0}; });
  EXPECT_THROW(tracker.observe(viewOf(10.0, field)), std::logic_error);
  tracker.start(10.0, cellsOf(field));
  EXPECT_THROW(tracker.observe(viewOf(10.0, field)), std::invalid_argument);
}

Scene freeDrift() {
  // Areas retessellated only at the end of each full step, so that the first full step keeps every
  // cell's area (the test's premise below).
  return loadScene(std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/free-drift.toml",
                   {"scene.duration_days=1", "numerics.voronoi_update_hours=0"});
}

TEST(PassivePoints, FollowTheCellsOfAFreeDriftModelThroughEverySubstep) {
  // Free drift under a uniform wind and current. During the first full step every cell has the same
  // velocity at every substep (the SPH divergence of a uniform field is zero, so no area, mass or
  // drag differs), the interpolation of a uniform field is exact, and the mEVP solver's
  // trapezoidal position update is Heun's rule on the same velocities: a point started on a cell
  // stays on it to rounding. After the Voronoi reset the edge cells have other areas and masses
  // and the field is no longer uniform (v from 0.0195 to 0.0247 m/s across the box, measured), so
  // over the second half day the point leaves the cell by about 20 m in 30 km.
  Model model(freeDrift(), ModelOptions{.threads = 1});
  const std::size_t centre = model.cells().size() / 2;
  const double x0 = model.cells().x[centre], y0 = model.cells().y[centre];
  PassivePointTracker tracker;
  tracker.add(PassivePoint{"on-cell", 0.0, x0, y0, {43200.0, 86400.0}});
  tracker.start(0.0, model.cells());
  int views = 0;
  model.advanceTo(43200.0, [&](const SubstepView& view) {
    ++views;
    tracker.observe(view);
  });
  ASSERT_EQ(views, 6);  // one view per 2 h mEVP outer step
  const TrackedPosition& half = tracker.recorded(0).at(0);
  ASSERT_TRUE(half.valid);
  EXPECT_GT(std::hypot(model.cells().x[centre] - x0, model.cells().y[centre] - y0), 5e3);
  EXPECT_NEAR(half.x, model.cells().x[centre], 1e-6);  // m
  EXPECT_NEAR(half.y, model.cells().y[centre], 1e-6);  // m
  model.advanceTo(86400.0, tracker.observer());
  const TrackedPosition& day = tracker.recorded(0).at(1);
  ASSERT_TRUE(day.valid);
  EXPECT_NEAR(day.x, model.cells().x[centre], 30.0);  // m
  EXPECT_NEAR(day.y, model.cells().y[centre], 30.0);  // m
}

// Passive points through the model's own cell management (cells.management = "full"): a pack in
// uniform translation at 0.2 m/s with no force on it (no wind, water drag, Coriolis or rheology)
// runs into the open water ahead, where cells form at rest every full step (creation), the thin
// ones go again (removal: cells.removal_thickness_m 0.1 m), and the pack's leading edge takes in
// those it reaches (merging, which conserves momentum). Every cell of the pack keeps its velocity,
// and the interpolation of a uniform field is exact on any set of cells, so a point inside the
// pack, far from its edges, moves at exactly 0.2 m/s while the cells, their order and their ids
// change around it at the end of every full step.
TEST(PassivePoints, FollowAUniformPackThroughTheModelsCellManagement) {
  const char* kScene = R"(
[scene]
name = "managed-translation"
start_date = "2024-01-01"
duration_days = 6.0
[physics]
rheology = "none"
thermodynamics = "growth-table"
water_drag = "none"
air_drag_coefficient = 0.0
coriolis = "constant"
coriolis_latitude_deg = 0.0
[numerics]
smoothing_length_km = 0.0
[cells]
management = "full"
removal_thickness_m = 0.1
[initial]
thickness_m = 2.0
compactness = 1.0
u_m_per_s = 0.2
ice_x_max_km = 1500.0
[forcing.wind]
u_m_per_s = 0.0
v_m_per_s = 0.0
[domain]
x_max_km = 2000.0
y_max_km = 2000.0
)";
  Model model(parseScene(kScene, "managed-translation"), ModelOptions{.threads = 1});
  const double speed = 0.2;                  // m/s
  const double x0 = 700.0e3, y0 = 1030.0e3;  // m, between cells, 800 km behind the leading edge
  std::vector<double> times;
  for (int day = 1; day <= 6; ++day) times.push_back(86400.0 * day);
  PassivePointTracker tracker;
  tracker.add(PassivePoint{"in-pack", 0.0, x0, y0, times});
  tracker.start(0.0, model.cells());
  model.advanceTo(6.0 * 86400.0, tracker.observer());
  const RunCounters& counters = model.counters();
  std::printf("cells created %lld, merged %lld, removed %lld\n", counters.cells_created,
              counters.cells_merged, counters.cells_removed);
  EXPECT_GT(counters.cells_created, 100);
  EXPECT_GT(counters.cells_merged, 5);
  EXPECT_GT(counters.cells_removed, 100);
  // A cell on which no force acts converges at once (its residual is the rounding of its update).
  EXPECT_EQ(counters.mevp_unconverged_steps, 0);
  ASSERT_EQ(tracker.recorded(0).size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const TrackedPosition& p = tracker.recorded(0)[k];
    EXPECT_TRUE(p.valid) << k;
    EXPECT_NEAR(p.x, x0 + speed * times[k], 1e-6) << k;  // m
    EXPECT_NEAR(p.y, y0, 1e-6) << k;                     // m
  }
}

TEST(SyntheticBuoys, TruthPositionsPlusNoiseOfTheStatedSize) {
  Model noiseless(freeDrift(), ModelOptions{.threads = 1});
  Model noisy(freeDrift(), ModelOptions{.threads = 1});
  SyntheticBuoySettings settings;
  settings.spacing = 300e3;
  settings.noise = 0.0;
  const ObservationErrors errors;
  const ObservationSet truth = syntheticObservations(noiseless, 86400.0, settings, errors);
  settings.noise = 250.0;
  const ObservationSet observed = syntheticObservations(noisy, 86400.0, settings, errors);
  ASSERT_EQ(truth.trajectories.size(), observed.trajectories.size());
  ASSERT_GE(truth.trajectories.size(), 9u);
  double sum2 = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < truth.trajectories.size(); ++k) {
    const auto& a = truth.trajectories[k];
    const auto& b = observed.trajectories[k];
    ASSERT_EQ(a.size(), 25u);  // hourly over one day, both ends
    EXPECT_EQ(a.id, b.id);
    for (std::size_t j = 0; j < a.size(); ++j) {
      sum2 += std::pow(b.x[j] - a.x[j], 2) + std::pow(b.y[j] - a.y[j], 2);
      n += 2;
    }
  }
  // The sample standard deviation of n >= 450 normal draws is within 4 / sqrt(2 n) of sigma with
  // probability > 0.9999; the draws are fixed by the seed anyway.
  EXPECT_NEAR(std::sqrt(sum2 / n), 250.0, 250.0 * 4.0 / std::sqrt(2.0 * n));
  EXPECT_THROW(syntheticObservations(noisy, 1000.0, settings, errors), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
