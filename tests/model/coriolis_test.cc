// Coriolis in time: an inertial oscillation keeps its radius and period with every stress solver
// (stress_solver.h: the mEVP outer step rotates the velocity exactly; the explicit solver
// integrates it with its error control), and the exact rotation's coefficients.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "seaice/model/engine/model.h"
#include "seaice/model/processes/stress_solver.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

constexpr double kDay = 86400.0;  // s

// Free drift without any drag or wind: m du/dt = -m f k x u. From u0 the velocity turns clockwise
// at f, u(t) = R(-f t) u0, and the position runs round the circle of radius |u0| / f about
// x0 - k x u0 / f. Five periods in three days (f = 10 pi / 3 days), u0 = (1, 0) m/s.
struct InertialResult {
  double worst_radius_error = 0.0;  // 1, relative, any sample
  double worst_phase_error = 0.0;   // rad, any sample
  double final_speed_error = 0.0;   // 1, relative
  int samples = 0;
};

InertialResult inertialCircle(const std::vector<std::string>& solver) {
  const double f = 10.0 * std::numbers::pi / (3.0 * kDay);  // 1/s
  std::vector<std::string> settings = {"physics.air_drag_coefficient=0",
                                       "physics.water_drag=none",
                                       "physics.coriolis=constant",
                                       "physics.coriolis_parameter_per_s=" + std::to_string(f),
                                       "forcing.wind.u_m_per_s=0",
                                       "forcing.current.v_m_per_s=0",
                                       "initial.u_m_per_s=1"};
  settings.insert(settings.end(), solver.begin(), solver.end());
  const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/free-drift.toml", settings);
  const double f_exact = scene.physics.coriolis_parameter;  // the scene's, as parsed
  Model model(scene);
  const std::size_t n = model.cells().size();
  const std::vector<double> x0 = model.cells().x, y0 = model.cells().y;
  const double speed0 = 1.0, radius = speed0 / f_exact;  // m/s, m
  InertialResult result;
  // The analytic circle: centre x0 - k x u0 / f = (x0, y0 - u0 / f), angle of (x - c) from the
  // centre pi/2 - f t (clockwise).
  auto check = [&](double t, std::span<const double> x, std::span<const double> y) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = x[i] - x0[i], dy = y[i] - (y0[i] - radius);
      const double r = std::hypot(dx, dy);
      result.worst_radius_error = std::max(result.worst_radius_error, std::abs(r / radius - 1.0));
      const double expected = 0.5 * std::numbers::pi - f_exact * t;
      const double phase = std::remainder(std::atan2(dy, dx) - expected, 2.0 * std::numbers::pi);
      result.worst_phase_error = std::max(result.worst_phase_error, std::abs(phase));
    }
    ++result.samples;
  };
  model.advanceTo(3.0 * kDay, [&](const SubstepView& view) { check(view.time, view.x, view.y); });
  for (std::size_t i = 0; i < n; ++i) {
    const double speed = std::hypot(model.cells().u[i], model.cells().v[i]);
    result.final_speed_error = std::max(result.final_speed_error, std::abs(speed / speed0 - 1.0));
  }
  return result;
}

// Radius within 1% at every sample over five periods, and the phase within 1% of a period after
// five (period 2 pi / f within 1%), for both solvers.
TEST(Coriolis, AnInertialOscillationKeepsItsRadiusAndPeriodWithEverySolver) {
  for (const char* solver : {"mevp", "explicit"}) {
    const InertialResult r = inertialCircle({std::string("numerics.stress_solver=") + solver});
    std::printf(
        "%s: %d samples, worst radius error %.2e, worst phase error %.2e rad, speed error %.2e\n",
        solver, r.samples, r.worst_radius_error, r.worst_phase_error, r.final_speed_error);
    EXPECT_GT(r.samples, 30) << solver;
    EXPECT_LT(r.worst_radius_error, 0.01) << solver;
    EXPECT_LT(r.worst_phase_error, 0.01 * 2.0 * std::numbers::pi * 5.0) << solver;
    EXPECT_LT(r.final_speed_error, 0.01) << solver;
  }
}

// The mEVP outer step is exact at any f dt below pi: four-hour outer steps (f dt = 1.75) keep
// the circle to rounding once the iteration has converged (a fixed 120 subcycles; the default
// targets stop it at a relative residual of 0.01 after 30, which leaves 3.5e-8).
TEST(Coriolis, TheMevpRotationIsExactAtLongOuterSteps) {
  const InertialResult r =
      inertialCircle({"numerics.stress_solver=mevp", "numerics.mevp_outer_step_s=14400",
                      "numerics.mevp_subcycles=120", "numerics.mevp_residual_target=0",
                      "numerics.mevp_cell_residual_target=0"});
  std::printf("mevp, 4 h outer steps: worst radius error %.2e, phase error %.2e rad\n",
              r.worst_radius_error, r.worst_phase_error);
  EXPECT_LT(r.worst_radius_error, 1e-9);
  EXPECT_LT(r.worst_phase_error, 1e-9);
}

// The coefficients against their small-angle series and the identities they satisfy: phi^-1 =
// (theta/2) cot(theta/2) + i theta/2 turns (a - i b) / (a + i b) into e^{-i theta}, and the
// position weights integrate the inertial motion exactly and reduce to the trapezoidal rule.
TEST(Coriolis, TheExactRotationCoefficients) {
  using complex = std::complex<double>;
  const InertialRotation none = inertialRotation(0.0);
  EXPECT_EQ(none.inertia, 1.0);
  EXPECT_EQ(none.position_old, complex(0.5, 0.0));
  EXPECT_EQ(none.position_new, complex(0.5, 0.0));
  for (const double theta : {1e-8, 1e-4, 5e-3, 0.2, 1.0, 2.1, 3.0, -1.0}) {
    const InertialRotation r = inertialRotation(theta);
    const complex a_plus(r.inertia, 0.5 * theta), a_minus(r.inertia, -0.5 * theta);
    const complex turn = a_minus / a_plus;
    EXPECT_NEAR(std::abs(turn - std::polar(1.0, -theta)), 0.0, 1e-14) << theta;
    // Inertial motion from u0 = 1: x(dt) / dt = (1 - e^{-i theta}) / (i theta).
    // = sinc(theta/2) e^{-i theta/2}, without the cancellation of 1 - cos(theta).
    const complex exact = std::sin(0.5 * theta) / (0.5 * theta) * std::polar(1.0, -0.5 * theta);
    const complex scheme = r.position_old + r.position_new * std::polar(1.0, -theta);
    EXPECT_NEAR(std::abs(scheme - exact), 0.0, 1e-12) << theta;
    // Steady motion (u^{n+1} = u^n = 1, which a constant force keeps) moves by dt exactly.
    EXPECT_NEAR(std::abs(r.position_old + r.position_new - 1.0), 0.0, 1e-12) << theta;
    if (std::abs(theta) < 1e-3) {
      // Series: inertia 1 - theta^2/12, g = 1/2 + i theta/12.
      EXPECT_NEAR(r.inertia, 1.0 - theta * theta / 12.0, 1e-12);
      EXPECT_NEAR(std::abs(r.position_new - complex(0.5, theta / 12.0)), 0.0, 1e-10);
    }
  }
}

}  // namespace
}  // namespace seaice
