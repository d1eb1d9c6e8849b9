#pragma once
// Adaptive explicit Runge-Kutta integration of the cells' [x, y, u, v] by GSL's odeiv2 (paper
// section 2, "Time stepping": RKF45 with per-component absolute tolerances, 25 m in position and
// 1e-4 m/s in velocity). The steppers rkf45, rk2, rk4, rkck and rk8pd are selectable by name.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace seaice {

// The system integrated: y' = rhs(t, y) of `dimension` components, [x, y, u, v] per cell (the
// tolerances' layout), and a hook called on y after every accepted substep, before after_step
// (the momentum equation stops the motion into walls there).
struct OdeSystem {
  std::size_t dimension = 0;
  std::function<void(double, const double*, double*)> rhs;  // (t, y, dy/dt)
  std::function<void(double*)> after_accept;                // may be empty
};

struct IntegrationStats {
  long long accepted = 0;
  long long rejected = 0;
};

class AdaptiveIntegrator {
 public:
  struct Options {
    std::string stepper = "rkf45";
    double position_tolerance = 25.0;    // m
    double velocity_tolerance = 1.0e-4;  // m/s
    long long max_substeps = 200000;     // per call of integrate()
    bool IsValid(std::string* error) const;
  };
  explicit AdaptiveIntegrator(const Options& options);
  // The stepper names Options::stepper accepts (numerics.integrator's choices).
  static std::vector<std::string> stepperNames();

  // Integrates y from t to t_end, calling after_step(t, dt, y) after every accepted substep (the
  // model updates area, compactness and thickness there). `step` carries the adaptive step size (s)
  // in and out. Throws std::runtime_error if GSL fails or max_substeps is exceeded.
  IntegrationStats integrate(const OdeSystem& system, double& t, double t_end,
                             std::vector<double>& y, double& step,
                             const std::function<void(double, double, const double*)>& after_step);

 private:
  Options options_;
};

}  // namespace seaice
