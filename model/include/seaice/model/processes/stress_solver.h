#pragma once
// How the momentum equation (dynamics.h) is advanced over a full step, chosen by name with the
// scene key numerics.stress_solver:
//
//  - "explicit": the paper's scheme. GSL's adaptive Runge-Kutta integrates [x, y, u, v] of every
//    cell with all forces explicit (integrator.h). Its substep is bounded by the viscous time scale
//    zeta / (rho h L^2) and by the water-drag time scale of thin ice, so a model day costs
//    thousands of right-hand-side evaluations. Kept as the reference.
//  - "mevp": the modified elastic-viscous-plastic solver (Bouillon et al. 2013, Ocean Modell. 69,
//    1-12; Kimmritz et al. 2015, J. Comput. Phys. 296, 90-100; 2016, Ocean Modell. 101, 59-67) on
//    the particles' stress points. The full step is cut into outer steps of about
//    numerics.mevp_outer_step_s. In each outer step the kernel weights and ice strengths at the
//    stress points are computed once (StressPointOperator) and the stored stresses and velocities
//    are relaxed over pseudo-time subcycles p:
//
//      sigma^{p+1} = sigma^p + (sigma_VP(u^p) - sigma^p) / alpha                    (K15 eq. 7)
//      beta (u^{p+1} - u^p) = -[phi^-1 u^{p+1} - conj(phi^-1) u^n]
//                             + dt / m [div sigma^{p+1} + tau_a + tau_w(u^{p+1})
//                                       + F_coast + tilt]                             (K15 eq. 8)
//
//    written with complex velocities u = u_x + i u_y (i u = k x u). The water drag is linearised
//    about u^p, c R_beta (U_w - u^{p+1}), c = rho_w C_w |U_w - u^p|, so drag and Coriolis are
//    implicit in a 2x2 solve per cell and subcycle. Coriolis is integrated exactly: with
//    theta = f dt, phi(theta) = (1 - e^{-i theta}) / (i theta) and
//    phi^-1 = (theta/2) cot(theta/2) + i theta/2, the converged outer step is
//      u^{n+1} = e^{-i theta} u^n + phi dt F(u^{n+1}) / m,
//    the exact solution of m du/dt = F - m f k x u for F held at its end value (exponential
//    Euler): an inertial oscillation keeps its speed and period at any step, and steady free
//    drift is exact. For theta -> 0 it is Crank-Nicolson in the Coriolis term. Positions follow
//    the same exact integral, x^{n+1} = x^n + dt [(phi - g e^{-i theta}) u^n + g u^{n+1}],
//    g = (1 - phi) / (i theta phi), which is the trapezoidal rule for theta -> 0 and the exact
//    inertial circle. f dt must stay below pi (numerics.mevp_outer_step_s).
//    alpha and beta are the scene's smallest values or, where the local stiffness
//    gamma = zeta dt / (m d) max_p sum_j |b_pj| needs more for stability (Kimmritz et al. 2016:
//    alpha beta > gamma), sqrt(c gamma) per cell and subcycle, with zeta the cell's current bulk
//    viscosity (Rheology::bulkViscosity) and c = numerics.mevp_stability_factor, calibrated per
//    stress-divergence form from the operator's spectrum (docs/numerics.md).
//    The stresses of a cell persist over the outer steps of a full step (each outer step starts
//    from the last relaxed iterate, Bouillon et al. 2013, scaled at each stress point by the
//    change of the ice strength there: sigma_VP is proportional to P at fixed strain rates) and
//    start each full step from sigma_VP(u) (so restarts need no stress state).
//    Subcycles run in blocks of numerics.mevp_subcycles. After each block the residual
//    |m (phi^-1 u^{n+1} - conj(phi^-1) u^n) / dt - F(u^{n+1})| of the converged equation is
//    measured, globally relative to the forces in the balance and for every cell relative to its
//    own forces; blocks follow until the global residual is at most numerics.mevp_residual_target
//    and the 95th percentile of the cells' at most numerics.mevp_cell_residual_target, until a
//    block no longer lowers them (stagnation: more subcycles would not help), or until
//    numerics.mevp_max_subcycles. Checks do not change the iteration. After a check that
//    missed the targets, the next block updates only the cells not yet converged (a relative
//    residual above half the cell target, or above half the global target's share of the mean
//    force) and one ring of neighbours around them, with the stresses their forces need; the
//    others keep their velocities, so slack ice does not pay for stiff ice. The run's counters and
//    summary.json report the residuals (mevp_residual_mean, mevp_cell_residual_p95 and _max) and
//    the outer steps that ended above the targets.
//    A velocity relaxation r (u* - u) (velocity_relaxation.h, the assimilation's nudging) is
//    evaluated once per outer step at its start state and treated implicitly with the drag and
//    Coriolis: m r on the diagonal, m r u* on the right-hand side.
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/core/residual_histogram.h"
#include "seaice/model/numerics/integrator.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// What a solver did over one advance() call.
struct StressSolverStats {
  long long steps = 0;        // accepted substeps (explicit) or outer steps (mevp)
  long long rejected = 0;     // rejected substeps (explicit)
  long long subcycles = 0;    // mEVP subcycles
  double residual_max = 0.0;  // largest global relative VP residual after an outer step (mevp)
  double residual_sum = 0.0;  // sum of the global relative VP residuals of the outer steps (mevp)
  // Every cell's own relative residual after every outer step (mevp), and the largest.
  ResidualHistogram cell_residuals;
  double cell_residual_max = 0.0;
  // Outer steps that ended above a residual target: at numerics.mevp_max_subcycles, or because
  // a block no longer lowered the residual (stagnated; counted in both).
  long long unconverged_steps = 0;
  long long stagnated_steps = 0;
  // The largest stress relaxation alpha of an outer step's last subcycle (mevp; 1): the adaptive
  // one where the ice is stiff. A pack at the viscosity cap needs about 5 alpha subcycles to
  // converge (docs/stability.md), so this says how many a run needed.
  double alpha_max = 0.0;
};

class StressSolver {
 public:
  virtual ~StressSolver() = default;
  virtual std::string name() const = 0;
  // Called after every accepted step with (t, dt, y): the model updates areas there and observers
  // sample trajectories.
  using AfterStep = std::function<void(double, double, const double*)>;
  // Advances y = [x, y, u, v] per cell from t to t_end. `step` carries the explicit solver's
  // adaptive substep (s) from one call to the next. A solver with an internal state (the mEVP
  // stresses) continues from it when the call follows another one for the same cells and
  // neighbour lists without beginFullStep() between them. Throws std::runtime_error on failure.
  virtual StressSolverStats advance(MomentumEquation& equation, double& t, double t_end,
                                    std::vector<double>& y, double& step,
                                    const AfterStep& after_step) = 0;
  // The cells or their velocities changed outside the solver (a new full step): forget any
  // internal state.
  virtual void beginFullStep() {}
};

// GSL's adaptive Runge-Kutta on the full explicit equation (the paper's scheme).
class ExplicitStressSolver final : public StressSolver {
 public:
  explicit ExplicitStressSolver(const AdaptiveIntegrator::Options& options);
  std::string name() const override { return "explicit"; }
  StressSolverStats advance(MomentumEquation& equation, double& t, double t_end,
                            std::vector<double>& y, double& step,
                            const AfterStep& after_step) override;

 private:
  AdaptiveIntegrator integrator_;
};

class MevpStressSolver final : public StressSolver {
 public:
  struct Options {
    double outer_step = 7200.0;  // s, longest outer step
    int subcycles = 30;          // 1, per block; the residual is checked after each block
    // Blocks follow until the global relative residual is at most residual_target and the 95th
    // percentile of the cells' own relative residuals at most cell_residual_target (a target of
    // 0 is not checked; both 0: exactly one block), until no new best of max(global / target,
    // percentile / cell target) by the factor stagnation_ratio has come for stagnation_blocks
    // blocks and for twice the largest alpha in subcycles (stiff ice relaxes over about alpha),
    // or until max_subcycles would be passed.
    double residual_target = 0.01;       // 1
    double cell_residual_target = 0.04;  // 1
    double stagnation_ratio = 0.95;      // 1
    int stagnation_blocks = 3;           // 1
    int max_subcycles = 20000;           // 1, per outer step
    double alpha = 1.0;                  // 1, smallest stress relaxation
    double beta = 1.0;                   // 1, smallest velocity relaxation
    double stability_factor = 1.0;       // 1, c in alpha = beta = max(alpha, sqrt(c gamma))
    bool IsValid(std::string* error) const;
  };
  explicit MevpStressSolver(const Options& options);
  std::string name() const override { return "mevp"; }
  StressSolverStats advance(MomentumEquation& equation, double& t, double t_end,
                            std::vector<double>& y, double& step,
                            const AfterStep& after_step) override;
  void beginFullStep() override { stresses_valid_ = false; }
  // The stored (relaxed) stresses after the last call, 4 per cell (N/m).
  const std::vector<StressTensor>& stresses() const { return stress_; }

 private:
  Options options_;
  StressPointOperator operator_;
  std::vector<double> fx_, fy_;          // N/m^2, velocity-independent forces
  std::vector<double> u_, v_;            // m/s, current iterate, ice then coast (0)
  std::vector<double> u_next_, v_next_;  // m/s, next iterate, ice then coast (0)
  std::vector<double> u_old_, v_old_;    // m/s, u^n
  std::vector<double> relaxation_;       // 1, alpha (= beta) per cell
  std::vector<double> stiffness_;        // s/kg, gamma_i / zeta_i per cell
  std::vector<double> wall_limit_;       // m/s, the most a cell may move into its wall
  // Per cell, the exact Coriolis rotation of the outer step (theta = f dt): the real part of
  // phi^-1, theta / 2, and the complex position weights of u^n and u^{n+1}.
  std::vector<double> inertia_, half_turn_;
  std::vector<std::complex<double>> position_old_, position_new_;
  std::vector<StressTensor> stress_;       // N/m, 4 per cell, the relaxed iterate
  std::vector<StressTensor> vp_stress_;    // N/m, 4 per cell, sigma_VP(u) of a residual check
  std::vector<StressTensor> viscous_;      // N/m, 4 per cell, the parts the force form reads
  std::vector<double> previous_strength_;  // N/m, the last outer step's P at the stress points
  std::vector<double> cell_residual_;      // 1, each cell's relative residual at the last check
  std::vector<double> div_x_, div_y_;      // N/m^2
  // The stored stresses belong to the cells and lists of the last call (beginFullStep resets).
  bool stresses_valid_ = false;
  std::size_t stress_cells_ = 0;
  // After a check that did not meet the targets: the cells the next block updates (active_),
  // the cells whose stresses it relaxes (stress_set_, energy-consistent form), or all_cells_.
  void selectActiveCells(const MomentumEquation& equation, const std::vector<double>& residual2,
                         const std::vector<double>& scale2, double target, double cell_target);
  bool all_cells_ = true;
  std::vector<std::int32_t> active_, stress_set_;
  std::vector<char> active_flag_;
  // The velocity relaxation of the outer step (velocity_relaxation.h), at its start state.
  std::vector<double> relax_rate_;         // 1/s
  std::vector<double> relax_u_, relax_v_;  // m/s
};

// The coefficients of the exact Coriolis rotation over a step with theta = f dt (rad; |theta| <
// pi), for stress_solver.h's outer step: the real part of phi^-1 ((theta/2) cot(theta/2)), and
// the weights of u^n and u^{n+1} in the position update.
struct InertialRotation {
  double inertia = 1.0;
  std::complex<double> position_old{0.5, 0.0}, position_new{0.5, 0.0};
};
InertialRotation inertialRotation(double theta);

// The names makeStressSolver accepts (numerics.stress_solver's choices).
std::vector<std::string> stressSolverNames();
std::unique_ptr<StressSolver> makeStressSolver(const Scene& scene);

}  // namespace seaice
