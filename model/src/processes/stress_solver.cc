// The stress solvers (stress_solver.h): the exact inertial rotation of the implicit step, the
// explicit adaptive Runge-Kutta reference, and the factory that picks one by name. The modified EVP
// solver is in mevp_stress_solver.cc.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "seaice/model/core/threads.h"
#include "seaice/model/numerics/sph.h"
#include "seaice/model/processes/stress_solver.h"
#include "seaice/model/scene/named_choice.h"

namespace seaice {

namespace {

// theta - sin(theta) without the cancellation of the difference at small theta.
double thetaMinusSine(double theta) {
  if (std::abs(theta) < 1e-2) {
    const double t2 = theta * theta;
    return theta * t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
  }
  return theta - std::sin(theta);
}

}  // namespace

InertialRotation inertialRotation(double theta) {
  InertialRotation r;
  if (theta == 0.0) return r;  // no rotation: inertia 1, the trapezoidal rule
  using complex = std::complex<double>;
  const double half = 0.5 * theta;
  r.inertia = half / std::tan(half);
  const complex rotation = std::polar(1.0, -theta);  // e^{-i theta}
  const complex phi =
      (std::sin(half) / half) * std::polar(1.0, -half);  // (1 - e^{-i theta})/(i theta)
  const double s = std::sin(half);
  // g = (1 - phi) / (i theta phi) = (e^{-i theta} - 1 + i theta) / (i theta (1 - e^{-i theta})),
  // with e^{-i theta} - 1 = -2 sin^2(theta/2) - i sin(theta).
  const complex numerator(-2.0 * s * s, thetaMinusSine(theta));
  const complex one_minus_rotation(2.0 * s * s, std::sin(theta));
  const complex g = numerator / (complex(0.0, theta) * one_minus_rotation);
  r.position_new = g;
  r.position_old = phi - g * rotation;
  return r;
}

ExplicitStressSolver::ExplicitStressSolver(const AdaptiveIntegrator::Options& options)
    : integrator_(options) {}

StressSolverStats ExplicitStressSolver::advance(MomentumEquation& equation, double& t, double t_end,
                                                std::vector<double>& y, double& step,
                                                const AfterStep& after_step) {
  OdeSystem system;
  system.dimension = equation.dimension();
  system.rhs = [&equation](double time, const double* state, double* rate) {
    equation.evaluate(time, state, rate);
  };
  // Walls in contact stop the motion into them (dynamics.h).
  system.after_accept = [&equation](double* state) { equation.stopAtWalls(state); };
  const IntegrationStats s = integrator_.integrate(system, t, t_end, y, step, after_step);
  StressSolverStats stats;
  stats.steps = s.accepted;
  stats.rejected = s.rejected;
  return stats;
}

namespace {

using StressSolverMaker = std::unique_ptr<StressSolver> (*)(const NumericsParameters&);

// The one list of stress solvers: name and how to build it.
constexpr NamedChoice<StressSolverMaker> kStressSolvers[] = {
    {"mevp",
     [](const NumericsParameters& n) -> std::unique_ptr<StressSolver> {
       MevpStressSolver::Options o;
       o.outer_step = n.mevp_outer_step;
       o.subcycles = n.mevp_subcycles;
       o.residual_target = n.mevp_residual_target;
       o.cell_residual_target = n.mevp_cell_residual_target;
       o.stagnation_ratio = n.mevp_stagnation_ratio;
       o.max_subcycles = n.mevp_max_subcycles;
       o.alpha = n.mevp_alpha;
       o.beta = n.mevp_beta;
       o.stability_factor = n.mevp_stability_factor > 0.0
                                ? n.mevp_stability_factor
                                : calibratedStabilityFactor(n.stress_divergence);
       return std::make_unique<MevpStressSolver>(o);
     }},
    {"explicit",
     [](const NumericsParameters& n) -> std::unique_ptr<StressSolver> {
       AdaptiveIntegrator::Options o;
       o.stepper = n.integrator;
       o.position_tolerance = n.position_tolerance;
       o.velocity_tolerance = n.velocity_tolerance;
       o.max_substeps = n.max_substeps_per_full_step;
       return std::make_unique<ExplicitStressSolver>(o);
     }},
};

}  // namespace

std::vector<std::string> stressSolverNames() { return choiceNames(kStressSolvers); }

std::unique_ptr<StressSolver> makeStressSolver(const Scene& scene) {
  const auto& n = scene.numerics;
  if (const auto* make = findChoice(kStressSolvers, n.stress_solver)) return (*make)(n);
  throw SceneError("numerics.stress_solver = \"" + n.stress_solver +
                   "\" is not one of: " + choiceList(kStressSolvers));
}

}  // namespace seaice
