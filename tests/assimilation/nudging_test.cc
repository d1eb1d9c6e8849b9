// BuoyNudging (nudging.h) term by term: the observed velocity over the centred window (1), the
// Gaussian spreading and rate (2)-(3) in both forms, withheld buoys and uncovered windows
// ignored, and the settings read from the scene's [assimilation] keys.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "seaice/assimilation/nudging.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

constexpr double kHour = 3600.0;
constexpr double kBuoyU = 0.12, kBuoyV = -0.04;  // m/s

// A buoy on a straight line through (x0, y0) at t = 0, hourly fixes from -2 to +3 days.
ObservedTrajectory straightBuoy(const std::string& id, double x0, double y0, bool used = true) {
  ObservedTrajectory t;
  t.id = id;
  t.used = used;
  for (double time = -2 * 86400.0; time <= 3 * 86400.0; time += kHour) {
    t.time.push_back(time);
    t.x.push_back(x0 + kBuoyU * time);
    t.y.push_back(y0 + kBuoyV * time);
  }
  return t;
}

NudgingSettings settings(const std::string& form) {
  NudgingSettings s;
  s.form = form;
  s.radius = 300e3;
  s.time_scale = 2 * kHour;
  return s;
}

struct Field {
  std::vector<double> x, y, u, v, area, rate, tu, tv;
};

// Cells on a line along x through the buoy's position at t = 0, at 0, R/2, R, 2R, 4R from it,
// with a uniform model velocity (0.02, 0.01) m/s on a 50 km lattice around the buoy so the
// SPH velocity at the buoy is defined.
Field cellsAround(double bx, double by) {
  Field f;
  for (double dx = -500e3; dx <= 1300e3; dx += 50e3) {
    for (double dy = -300e3; dy <= 300e3; dy += 50e3) {
      f.x.push_back(bx + dx);
      f.y.push_back(by + dy);
    }
  }
  const std::size_t n = f.x.size();
  f.u.assign(n, 0.02);
  f.v.assign(n, 0.01);
  f.area.assign(n, 2500e6);
  f.rate.assign(n, -1.0);
  f.tu.assign(n, -1.0);
  f.tv.assign(n, -1.0);
  return f;
}

void evaluate(const BuoyNudging& nudging, double t, Field& f) {
  nudging.evaluate(t, f.x, f.y, f.u, f.v, f.area, f.rate, f.tu, f.tv);
}

TEST(Nudging, ObservedVelocityIsTheWindowDisplacement) {
  ObservationSet set;
  set.trajectories.push_back(straightBuoy("a", 100e3, 200e3));
  const BuoyNudging nudging(set, settings("target"));
  double px, py, u, v;
  ASSERT_TRUE(nudging.observedVelocity(0, 0.5 * kHour, px, py, u, v));
  EXPECT_NEAR(u, kBuoyU, 1e-12);
  EXPECT_NEAR(v, kBuoyV, 1e-12);
  EXPECT_NEAR(px, 100e3 + kBuoyU * 0.5 * kHour, 1e-6);
  // The window (24 h) must lie inside the fixes: the record ends at +3 days.
  EXPECT_TRUE(nudging.observedVelocity(0, 2.5 * 86400.0, px, py, u, v));
  EXPECT_FALSE(nudging.observedVelocity(0, 2.6 * 86400.0, px, py, u, v));
}

TEST(Nudging, TargetFormRelaxesToTheObservedVelocityWithGaussianRates) {
  ObservationSet set;
  set.trajectories.push_back(straightBuoy("a", 0.0, 0.0));
  const NudgingSettings s = settings("target");
  const BuoyNudging nudging(set, s);
  Field f = cellsAround(0.0, 0.0);
  evaluate(nudging, 0.0, f);
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double r2 = f.x[i] * f.x[i] + f.y[i] * f.y[i];
    if (r2 >= 9.0 * s.radius * s.radius) {
      EXPECT_EQ(f.rate[i], 0.0);
      continue;
    }
    EXPECT_NEAR(f.rate[i], std::exp(-r2 / (s.radius * s.radius)) / s.time_scale, 1e-18);
    EXPECT_NEAR(f.tu[i], kBuoyU, 1e-12);
    EXPECT_NEAR(f.tv[i], kBuoyV, 1e-12);
  }
}

TEST(Nudging, InnovationFormShiftsTheModelByTheMisfitAtTheBuoy) {
  ObservationSet set;
  set.trajectories.push_back(straightBuoy("a", 0.0, 0.0));
  const NudgingSettings s = settings("innovation");
  const BuoyNudging nudging(set, s);
  Field f = cellsAround(0.0, 0.0);
  // A non-uniform model field: the increment is the misfit at the buoy (the SPH velocity
  // there), the same for every cell, so each cell's own deviation is kept.
  for (std::size_t i = 0; i < f.x.size(); ++i) f.u[i] = 0.02 + 1e-8 * f.y[i];
  evaluate(nudging, 0.0, f);
  // The lattice is symmetric in y about the buoy: the SPH velocity there is (0.02, 0.01).
  const double du = kBuoyU - 0.02, dv = kBuoyV - 0.01;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double r2 = f.x[i] * f.x[i] + f.y[i] * f.y[i];
    if (r2 >= 9.0 * s.radius * s.radius) {
      EXPECT_EQ(f.rate[i], 0.0);
      EXPECT_EQ(f.tu[i], f.u[i]);
      continue;
    }
    EXPECT_NEAR(f.rate[i], std::exp(-r2 / (s.radius * s.radius)) / s.time_scale, 1e-18);
    EXPECT_NEAR(f.tu[i] - f.u[i], du, 1e-9);
    EXPECT_NEAR(f.tv[i] - f.v[i], dv, 1e-9);
  }
}

TEST(Nudging, OverlappingBuoysAreAveragedAndWithheldOnesIgnored) {
  ObservationSet set;
  set.trajectories.push_back(straightBuoy("a", 0.0, 0.0));
  ObservedTrajectory b = straightBuoy("b", 200e3, 0.0);
  for (double& x : b.x) x = 200e3;  // stationary
  for (double& y : b.y) y = 0.0;
  set.trajectories.push_back(b);
  set.trajectories.push_back(straightBuoy("withheld", 100e3, 0.0, false));
  const NudgingSettings s = settings("target");
  const BuoyNudging nudging(set, s);
  Field f = cellsAround(0.0, 0.0);
  evaluate(nudging, 0.0, f);
  // Every cell is checked: beyond 3 R of both buoys nothing, within 3 R of one of them that one
  // alone (b is at rest, so its target is zero), within 3 R of both the weighted mean.
  std::size_t both = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double ra2 = f.x[i] * f.x[i] + f.y[i] * f.y[i];
    const double xb = f.x[i] - 200e3;
    const double rb2 = xb * xb + f.y[i] * f.y[i];
    const double wa = std::exp(-ra2 / (s.radius * s.radius));
    const double wb = std::exp(-rb2 / (s.radius * s.radius));
    const bool a_cut = ra2 >= 9 * s.radius * s.radius, b_cut = rb2 >= 9 * s.radius * s.radius;
    if (a_cut && b_cut) {
      EXPECT_EQ(f.rate[i], 0.0) << "cell " << i;
    } else if (a_cut) {
      EXPECT_NEAR(f.rate[i], std::min(1.0, wb) / s.time_scale, 1e-15) << "cell " << i;
      EXPECT_NEAR(f.tu[i], 0.0, 1e-12) << "cell " << i;
      EXPECT_NEAR(f.tv[i], 0.0, 1e-12) << "cell " << i;
    } else if (b_cut) {
      EXPECT_NEAR(f.rate[i], std::min(1.0, wa) / s.time_scale, 1e-15) << "cell " << i;
      EXPECT_NEAR(f.tu[i], kBuoyU, 1e-12) << "cell " << i;
      EXPECT_NEAR(f.tv[i], kBuoyV, 1e-12) << "cell " << i;
    } else {
      ++both;
      EXPECT_NEAR(f.rate[i], std::min(1.0, wa + wb) / s.time_scale, 1e-15) << "cell " << i;
      EXPECT_NEAR(f.tu[i], wa * kBuoyU / (wa + wb), 1e-12) << "cell " << i;
      EXPECT_NEAR(f.tv[i], wa * kBuoyV / (wa + wb), 1e-12) << "cell " << i;
    }
  }
  EXPECT_GT(both, 100u);
}

TEST(Nudging, SettingsComeFromTheSceneKeys) {
  const Scene scene =
      loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml",
                {"assimilation.radius_km=450", "assimilation.time_scale_hours=0.5",
                 "assimilation.nudging_form=\"target\"", "assimilation.position_relaxation=true"});
  const NudgingSettings s = NudgingSettings::fromScene(scene);
  EXPECT_EQ(s.radius, 450e3);
  EXPECT_EQ(s.time_scale, 1800.0);
  EXPECT_EQ(s.form, "target");
  EXPECT_TRUE(s.position_relaxation);
  EXPECT_EQ(s.velocity_window, 86400.0);  // the schema's default
  EXPECT_THROW(loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml",
                         {"assimilation.radius_kms=450"}),
               SceneError);
  EXPECT_THROW(loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml",
                         {"assimilation.position_error_m=100"}),
               SceneError);
  // Position relaxation needs the passive points.
  ObservationSet set;
  set.trajectories.push_back(straightBuoy("a", 0.0, 0.0));
  EXPECT_THROW(BuoyNudging(set, s), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
