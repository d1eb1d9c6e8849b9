// Free drift (experiments/scenes/free-drift.toml): with no rheology and no coast, every cell's
// steady state is the analytic balance 0 = -m f k x u + tau_a(G) + tau_w(U_w - u), solved here by
// Newton iteration with the scene's mass, Coriolis parameter, drag coefficients and turning angles.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "seaice/model/engine/model.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

constexpr double kEarthRotation = 7.2921e-5;  // 1/s, as in model.cc

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double angle /* rad */) {
  return {std::cos(angle) * v.x() - std::sin(angle) * v.y(),
          std::sin(angle) * v.x() + std::cos(angle) * v.y()};
}

// Net force per unit area (N/m^2) on ice moving at u.
Eigen::Vector2d netForce(const Scene& s, const Eigen::Vector2d& u) {
  const auto& p = s.physics;
  const double f = p.coriolis_parameter > 0.0
                       ? p.coriolis_parameter
                       : 2.0 * kEarthRotation * std::sin(p.coriolis_latitude);
  const double m = p.ice_density * std::max(s.initial.thickness, p.minimum_inertial_thickness);
  const Eigen::Vector2d wind(s.wind.u, s.wind.v), current(s.current.u, s.current.v);
  const Eigen::Vector2d tau_a =
      p.air_density * p.air_drag_coefficient * wind.norm() * rotate(wind, p.air_turning_angle);
  const Eigen::Vector2d rel = current - u;
  const Eigen::Vector2d tau_w =
      p.water_density * p.water_drag_coefficient * rel.norm() * rotate(rel, p.water_turning_angle);
  const Eigen::Vector2d coriolis = -m * f * Eigen::Vector2d(-u.y(), u.x());  // -m f k x u
  return coriolis + tau_a + tau_w;
}

// Newton iteration with a finite-difference Jacobian; converges in a handful of steps from the
// wind-factor guess.
Eigen::Vector2d analyticFreeDrift(const Scene& s) {
  Eigen::Vector2d u = 0.02 * Eigen::Vector2d(s.wind.u, s.wind.v);
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = netForce(s, u);
    if (r.norm() < 1e-14) break;
    Eigen::Matrix2d jac;
    const double eps = 1e-7;  // m/s
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d du = Eigen::Vector2d::Zero();
      du[c] = eps;
      jac.col(c) = (netForce(s, u + du) - netForce(s, u - du)) / (2 * eps);
    }
    u -= jac.fullPivLu().solve(r);
  }
  return u;
}

TEST(FreeDrift, SteadyStateMatchesAnalyticBalance) {
  const Scene scene =
      loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml", {"scene.duration_days=2"});
  const Eigen::Vector2d expected = analyticFreeDrift(scene);
  ASSERT_LT(netForce(scene, expected).norm(), 1e-10);
  Model model(scene);
  while (model.time() < scene.info.duration - 1.0) model.step();
  const auto& c = model.cells();
  const auto& d = scene.domain;
  const double margin = 2.0 * scene.numerics.initial_spacing;  // m, interior cells only
  int checked = 0;
  double worst_speed = 0.0, worst_angle = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.x[i] < d.x_min + margin || c.x[i] > d.x_max - margin || c.y[i] < d.y_min + margin ||
        c.y[i] > d.y_max - margin) {
      continue;
    }
    const Eigen::Vector2d u(c.u[i], c.v[i]);
    const double speed_error = std::abs(u.norm() / expected.norm() - 1.0);
    const double angle_error =
        std::abs(std::atan2(u.x() * expected.y() - u.y() * expected.x(), u.dot(expected))) * 180.0 /
        std::numbers::pi;  // deg
    worst_speed = std::max(worst_speed, speed_error);
    worst_angle = std::max(worst_angle, angle_error);
    ++checked;
  }
  std::printf("free drift %.5f m/s at %.3f deg; worst speed error %.2e, direction error %.2e deg\n",
              expected.norm(), std::atan2(expected.y(), expected.x()) * 180.0 / std::numbers::pi,
              worst_speed, worst_angle);
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst_speed, 0.005);
  EXPECT_LT(worst_angle, 0.5);
}

}  // namespace
}  // namespace seaice
