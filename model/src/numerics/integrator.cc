#include "seaice/model/numerics/integrator.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace seaice {

namespace {
// The GSL steppers by scene name (numerics.integrator), the one list of them.
struct NamedStepper {
  const char* name;
  const gsl_odeiv2_step_type* const* type;  // GSL's stepper objects are globals: point to them
};
constexpr NamedStepper kSteppers[] = {{"rkf45", &gsl_odeiv2_step_rkf45},
                                      {"rk2", &gsl_odeiv2_step_rk2},
                                      {"rk4", &gsl_odeiv2_step_rk4},
                                      {"rkck", &gsl_odeiv2_step_rkck},
                                      {"rk8pd", &gsl_odeiv2_step_rk8pd}};

const gsl_odeiv2_step_type* stepperType(const std::string& name) {
  for (const NamedStepper& s : kSteppers) {
    if (name == s.name) return *s.type;
  }
  return nullptr;
}

struct RhsContext {
  const OdeSystem* system;
  long long bad_component = -1;  // first non-finite tendency, for the error message
};

int rhs(double t, const double y[], double dydt[], void* params) {
  auto* context = static_cast<RhsContext*>(params);
  context->system->rhs(t, y, dydt);
  for (std::size_t i = 0; i < context->system->dimension; ++i) {
    if (!std::isfinite(dydt[i])) {
      // A trial stage of a too-long step can overshoot a stiff cell (thin ice, quadratic drag) to
      // overflow. GSL_FAILURE (unlike GSL_EBADFUNC) makes evolve_apply retry with a shorter step;
      // only when the step falls below machine precision does the integration fail.
      context->bad_component = static_cast<long long>(i);
      return GSL_FAILURE;
    }
  }
  return GSL_SUCCESS;
}

struct StepDeleter {
  void operator()(gsl_odeiv2_step* s) const { gsl_odeiv2_step_free(s); }
};
struct ControlDeleter {
  void operator()(gsl_odeiv2_control* c) const { gsl_odeiv2_control_free(c); }
};
struct EvolveDeleter {
  void operator()(gsl_odeiv2_evolve* e) const { gsl_odeiv2_evolve_free(e); }
};
}  // namespace

std::vector<std::string> AdaptiveIntegrator::stepperNames() {
  std::vector<std::string> names;
  for (const NamedStepper& s : kSteppers) names.emplace_back(s.name);
  return names;
}

bool AdaptiveIntegrator::Options::IsValid(std::string* error) const {
  if (stepperType(stepper) == nullptr) {
    if (error) {
      std::string names;
      for (const std::string& name : stepperNames()) names += (names.empty() ? "" : ", ") + name;
      *error = "unknown integrator \"" + stepper + "\" (" + names + ")";
    }
    return false;
  }
  if (!(position_tolerance > 0.0) || !(velocity_tolerance > 0.0)) {
    if (error) *error = "integration tolerances must be positive";
    return false;
  }
  return true;
}

AdaptiveIntegrator::AdaptiveIntegrator(const Options& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  gsl_set_error_handler_off();  // errors come back as return codes and become exceptions here
}

IntegrationStats AdaptiveIntegrator::integrate(
    const OdeSystem& ode, double& t, double t_end, std::vector<double>& y, double& step,
    const std::function<void(double, double, const double*)>& after_step) {
  IntegrationStats stats;
  const std::size_t dim = ode.dimension;
  if (dim == 0) {
    t = t_end;
    return stats;
  }
  // Per-component absolute tolerances: D_i = eps_abs * scale_i with eps_abs = 1 and
  // scale = [e_x, e_x, e_u, e_u] per cell (gsl_odeiv2_control_scaled_new).
  std::vector<double> scale(dim);
  for (std::size_t i = 0; i < dim; i += 4) {
    scale[i] = scale[i + 1] = options_.position_tolerance;
    scale[i + 2] = scale[i + 3] = options_.velocity_tolerance;
  }
  std::unique_ptr<gsl_odeiv2_step, StepDeleter> stepper(
      gsl_odeiv2_step_alloc(stepperType(options_.stepper), dim));
  std::unique_ptr<gsl_odeiv2_control, ControlDeleter> control(
      gsl_odeiv2_control_scaled_new(1.0, 0.0, 0.0, 0.0, scale.data(), dim));
  std::unique_ptr<gsl_odeiv2_evolve, EvolveDeleter> evolve(gsl_odeiv2_evolve_alloc(dim));
  RhsContext context{&ode};
  gsl_odeiv2_system system{rhs, nullptr, dim, &context};

  while (t < t_end) {
    const double t_before = t;
    const int status = gsl_odeiv2_evolve_apply(evolve.get(), control.get(), stepper.get(), &system,
                                               &t, t_end, &step, y.data());
    if (status != GSL_SUCCESS) {
      std::ostringstream msg;
      msg << "time integration failed at t = " << t << " s with step " << step
          << " s: " << gsl_strerror(status)
          << (context.bad_component >= 0
                  ? " (non-finite tendency even at the shortest step: NaN or Inf in the forcing or "
                    "state)"
                  : "");
      if (context.bad_component >= 0) {
        static const char* names[4] = {"dx/dt", "dy/dt", "du/dt", "dv/dt"};
        msg << "; first at cell index " << context.bad_component / 4 << ", "
            << names[context.bad_component % 4] << ", position ("
            << y[context.bad_component / 4 * 4] << ", " << y[context.bad_component / 4 * 4 + 1]
            << ") m";
      }
      throw std::runtime_error(msg.str());
    }
    context.bad_component = -1;  // a retried stage that recovered is not an error
    ++stats.accepted;
    // The system's correction of an accepted state (the walls, dynamics.h); the next step starts
    // from it (GSL's explicit Runge-Kutta steppers keep no derivative from one apply to the next).
    if (ode.after_accept) ode.after_accept(y.data());
    if (after_step) after_step(t, t - t_before, y.data());
    if (stats.accepted > options_.max_substeps) {
      std::ostringstream msg;
      msg << "time integration needed more than " << options_.max_substeps
          << " substeps in one full step (t = " << t << " s, step " << step
          << " s); loosen numerics.*_tolerance or raise numerics.max_substeps_per_full_step";
      throw std::runtime_error(msg.str());
    }
  }
  stats.rejected = static_cast<long long>(evolve->failed_steps);
  return stats;
}

}  // namespace seaice
