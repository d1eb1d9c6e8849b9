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
//    are relaxed over numerics.mevp_subcycles pseudo-time subcycles p:
//
//      sigma^{p+1} = sigma^p + (sigma_VP(u^p) - sigma^p) / alpha                    (K15 eq. 7)
//      beta (u^{p+1} - u^p) = -(u^{p+1} - u^n)
//                             + dt / m [div sigma^{p+1} + tau_a + tau_w(u^{p+1})
//                                       - m f k x u^{p+1} + F_coast + tilt]          (K15 eq. 8)
//
//    with the water drag linearised about u^p, c R_beta (U_w - u^{p+1}), c = rho_w C_w |U_w - u^p|,
//    so that drag and Coriolis are implicit in a 2x2 solve per cell and per subcycle. Converged
//    (p -> infinity) it is the backward-Euler step of the viscous-plastic equation; drag and
//    Coriolis are implicit for every rheology, free drift included. alpha and beta are the scene's
//    smallest values or, where the local stiffness gamma = zeta dt / (m d) max_p sum_j |b_pj|
//    needs more for stability (Kimmritz et al. 2016: alpha beta > gamma), sqrt(c gamma) per cell
//    and subcycle, with zeta the cell's current bulk viscosity (Rheology::bulkViscosity) and
//    c = numerics.mevp_stability_factor (their adaptive aEVP). A fixed alpha from the viscosity
//    cap instead is either unstable where the cap binds (ridging-1d) or leaves 0.75 m/s of noise
//    (hunke2001-box): docs/performance.md. Positions follow the trapezoidal rule,
//    x^{n+1} = x^n + dt (u^n + u^{n+1}) / 2.
//    The stresses of a cell persist over the outer steps of a full step and start each full step
//    from sigma_VP(u) (so restarts need no stress state). After each outer step the residual
//    |m (u^{n+1} - u^n) / dt - F(u^{n+1})| of the converged (backward-Euler VP) equation is
//    measured relative to the forces in the balance (RunCounters::mevp_residual_max and _sum,
//    summary.json mevp_residual_mean): the stated convergence check.
//    A velocity relaxation r (u* - u) (velocity_relaxation.h, the assimilation's nudging) is
//    evaluated once per outer step at its start state and treated implicitly with the drag and
//    Coriolis: m r on the diagonal, m r u* on the right-hand side.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/numerics/integrator.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// What a solver did over one advance() call.
struct StressSolverStats {
  long long steps = 0;        // accepted substeps (explicit) or outer steps (mevp)
  long long rejected = 0;     // rejected substeps (explicit)
  long long subcycles = 0;    // mEVP subcycles
  double residual_max = 0.0;  // largest relative VP residual after an outer step (mevp)
  double residual_sum = 0.0;  // sum of the relative VP residuals of the outer steps (mevp)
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
  // adaptive substep (s) from one call to the next. Throws std::runtime_error on failure.
  virtual StressSolverStats advance(MomentumEquation& equation, double& t, double t_end,
                                    std::vector<double>& y, double& step,
                                    const AfterStep& after_step) = 0;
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
    int subcycles = 120;         // 1
    // > 0: after each block of `subcycles`, the VP residual is checked, and blocks follow until
    // it is at most this or max_subcycles would be passed (a pack at the viscosity cap needs
    // about 5 alpha subcycles, docs/stability.md); 0: `subcycles` exactly.
    double residual_target = 0.0;       // 1
    int max_subcycles = 20000;          // 1, per outer step
    double alpha = 1.0;                 // 1, smallest stress relaxation
    double beta = 1.0;                  // 1, smallest velocity relaxation
    double viscosity_cap = 2.5e8;       // s, zeta_max / P, for the stiffness estimate
    double ellipse_aspect_ratio = 2.0;  // 1
    double stability_factor = 1.0;      // 1, c in alpha = beta = max(alpha, sqrt(c gamma))
    bool IsValid(std::string* error) const;
  };
  explicit MevpStressSolver(const Options& options);
  std::string name() const override { return "mevp"; }
  StressSolverStats advance(MomentumEquation& equation, double& t, double t_end,
                            std::vector<double>& y, double& step,
                            const AfterStep& after_step) override;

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
  std::vector<StressTensor> stress_;     // N/m, 4 per cell
  std::vector<StressTensor> iterated_;   // N/m, stress_ kept over a residual check
  std::vector<double> div_x_, div_y_;    // N/m^2
  // The velocity relaxation of the outer step (velocity_relaxation.h), at its start state.
  std::vector<double> relax_rate_;         // 1/s
  std::vector<double> relax_u_, relax_v_;  // m/s
};

// The names makeStressSolver accepts (numerics.stress_solver's choices).
std::vector<std::string> stressSolverNames();
std::unique_ptr<StressSolver> makeStressSolver(const Scene& scene);

}  // namespace seaice
