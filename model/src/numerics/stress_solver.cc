// The stress solvers (stress_solver.h): the modified EVP solver on the particles' stress points,
// the explicit adaptive Runge-Kutta reference, and the factory that picks one by name.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "seaice/model/engine/threads.h"
#include "seaice/model/numerics/stress_solver.h"
#include "seaice/model/scene/named_choice.h"

namespace seaice {

bool MevpStressSolver::Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(outer_step > 0.0)) return fail("numerics.mevp_outer_step_s must be > 0");
  if (subcycles < 1) return fail("numerics.mevp_subcycles must be >= 1");
  if (!(alpha >= 1.0) || !(beta >= 1.0)) return fail("numerics.mevp_alpha and _beta must be >= 1");
  if (!(stability_factor > 0.0)) return fail("numerics.mevp_stability_factor must be > 0");
  if (!(residual_target >= 0.0)) return fail("numerics.mevp_residual_target must be >= 0");
  if (residual_target > 0.0 && max_subcycles < subcycles) {
    return fail("numerics.mevp_max_subcycles (" + std::to_string(max_subcycles) +
                ") must be at least numerics.mevp_subcycles (" + std::to_string(subcycles) +
                ") with a residual target");
  }
  return true;
}

MevpStressSolver::MevpStressSolver(const Options& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("mEVP solver: " + error);
}

StressSolverStats MevpStressSolver::advance(MomentumEquation& equation, double& t, double t_end,
                                            std::vector<double>& y, double& /*step*/,
                                            const AfterStep& after_step) {
  StressSolverStats stats;
  const std::size_t n = equation.iceCount();
  if (n == 0 || !(t_end > t)) {
    t = t_end;
    return stats;
  }
  const std::size_t particles = equation.particleCount();
  const NeighbourLists& lists = equation.neighbourLists();
  const Rheology& rheology = equation.rheology();
  const bool with_stress = rheology.active();
  const PhysicsParameters& physics = equation.physics();
  const double cos_w = std::cos(physics.water_turning_angle);
  const double sin_w = std::sin(physics.water_turning_angle);
  const std::span<const double> mass = equation.mass();
  const std::span<const double> coriolis = equation.coriolis();
  const std::span<const double> current_u = equation.currentU();
  const std::span<const double> current_v = equation.currentV();
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
  const int threads =
      resolvedThreadCount(equation.threadCount());  // the model's, not the process's

  const int outer_steps =
      std::max(1, static_cast<int>(std::ceil((t_end - t) / options_.outer_step - 1e-9)));
  const double dt = (t_end - t) / outer_steps;  // s
  fx_.resize(n);
  fy_.resize(n);
  u_.assign(particles, 0.0);  // coastal cells stay at rest
  v_.assign(particles, 0.0);
  u_next_.assign(particles, 0.0);  // the coastal entries stay 0 through the swaps
  v_next_.assign(particles, 0.0);
  u_old_.resize(n);
  v_old_.resize(n);
  relaxation_.resize(2 * n);
  stiffness_.resize(n);
  stress_.resize(4 * n);
  div_x_.resize(n);
  div_y_.resize(n);

  const bool consistent = equation.energyConsistentStress();
  // The stresses sigma_VP(u) and their divergence for the current iterate u_, v_ (N/m^2); with
  // `relax`, the stored stresses are relaxed toward them by 1/alpha instead of replaced.
  auto cell_stress_divergence = [&](std::size_t i, bool relax) {
    const auto list = lists.of(i);
    const std::size_t len = list.size();
    const std::size_t base = 4 * static_cast<std::size_t>(operator_.offsets[i]);
    const double ui = u_[i], vi = v_[i];
    StressTensor s[4];
    Eigen::Matrix2d grads[4];
    // One pass over the neighbours, each velocity difference loaded once for the four points.
    const double* bx = operator_.bx.data() + base;
    const double* by = operator_.by.data() + base;
    double gxx[4] = {}, gxy[4] = {}, gyx[4] = {}, gyy[4] = {};  // 1/s
    for (std::size_t j = 0; j < len; ++j) {
      const double du = u_[list[j]] - ui, dv = v_[list[j]] - vi;
      for (int p = 0; p < 4; ++p) {
        gxx[p] += du * bx[p * len + j];
        gxy[p] += du * by[p * len + j];
        gyx[p] += dv * bx[p * len + j];
        gyy[p] += dv * by[p * len + j];
      }
    }
    for (int p = 0; p < 4; ++p) grads[p] << gxx[p], gxy[p], gyx[p], gyy[p];
    StressTensor target[4];
    double zeta = 0.0;  // kg/s, at the cell's stiffest stress point
    for (int p = 0; p < 4; ++p) {
      double point_zeta = 0.0;
      target[p] = rheology.stress(grads[p], operator_.strength[4 * i + p], &point_zeta);
      zeta = std::max(zeta, point_zeta);
    }
    if (relax) {
      // alpha = beta = max(scene's, sqrt(c gamma)) from the cell's current stiffness
      // (Kimmritz et al. 2016), so that alpha beta > gamma wherever the ice is stiff.
      const double adaptive = std::sqrt(options_.stability_factor * zeta * stiffness_[i]);
      relaxation_[2 * i] = std::max(options_.alpha, adaptive);
      relaxation_[2 * i + 1] = std::max(options_.beta, adaptive);
      const double inv_alpha = 1.0 / relaxation_[2 * i];
      for (int p = 0; p < 4; ++p) {
        StressTensor& stored = stress_[4 * i + p];
        stored.xx += (target[p].xx - stored.xx) * inv_alpha;
        stored.yy += (target[p].yy - stored.yy) * inv_alpha;
        stored.xy += (target[p].xy - stored.xy) * inv_alpha;
        s[p] = stored;
      }
    } else {
      for (int p = 0; p < 4; ++p) s[p] = stress_[4 * i + p] = target[p];
    }
    if (consistent) return;  // the force gathers the neighbours' stresses: stressForces
    const Eigen::Vector2d div = MomentumEquation::stressDivergence(s, operator_.offset[i]);
    div_x_[i] = div.x();
    div_y_[i] = div.y();
  };
  auto stress_divergence = [&](bool relax) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
      cell_stress_divergence(static_cast<std::size_t>(ii), relax);
    }
    if (consistent) equation.stressForces(operator_, stress_, div_x_, div_y_);
  };

  for (int outer = 0; outer < outer_steps; ++outer) {
    const double t_next = outer + 1 == outer_steps ? t_end : t + dt;
    for (std::size_t i = 0; i < n; ++i) {
      u_old_[i] = u_[i] = y[4 * i + 2];
      v_old_[i] = v_[i] = y[4 * i + 3];
    }
    // The relaxation at the outer step's start state, implicit below (velocity_relaxation.h).
    const bool nudged = equation.hasVelocityRelaxation();
    if (nudged) equation.evaluateRelaxation(t, y.data(), relax_rate_, relax_u_, relax_v_);
    // Forces of the outer step at its end (backward Euler) and at its start positions.
    equation.velocityIndependentForces(t_next, y.data(), fx_, fy_);
    equation.updateWallContacts(y.data());
    // The fastest a cell may move into its wall over this outer step: with the trapezoidal
    // position update it then stops at the contact band instead of crossing it (and the wall)
    // within one step; in the band, not at all.
    wall_limit_.assign(n, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < n; ++i) {
      if (!equation.seesWall(i)) continue;
      const Eigen::Vector2d normal = equation.wallNormal(i);
      const double gap = equation.wallGap(i);                                      // m
      const double start = y[4 * i + 2] * normal.x() + y[4 * i + 3] * normal.y();  // m/s
      wall_limit_[i] = gap <= 0.0 ? 0.0 : std::max(0.0, 2.0 * gap / dt - start);
    }
    if (with_stress) {
      equation.buildStressPointOperator(y.data(), operator_);
      // The stiffness weight of each cell, w_i / (m_i d_i) with w_i = max_p sum_j |b_pj| (1/m):
      // gamma_i = zeta_i dt w_i / (m_i d_i) for the cell's current bulk viscosity zeta_i.
      for (std::size_t i = 0; i < n; ++i) {
        const auto len = lists.of(i).size();
        const std::size_t base = 4 * static_cast<std::size_t>(operator_.offsets[i]);
        double weight = 0.0;
        for (int p = 0; p < 4; ++p) {
          double sum = 0.0;
          for (std::size_t j = 0; j < len; ++j) {
            const double bx = operator_.bx[base + p * len + j],
                         by = operator_.by[base + p * len + j];
            sum += std::sqrt(bx * bx + by * by);
          }
          weight = std::max(weight, sum);
        }
        stiffness_[i] = dt * weight / (mass[i] * operator_.offset[i]);
      }
      if (outer == 0) stress_divergence(false);  // the stresses start from sigma_VP(u^n)
    } else {
      for (std::size_t i = 0; i < n; ++i) relaxation_[2 * i + 1] = options_.beta;
      std::fill(stiffness_.begin(), stiffness_.end(), 0.0);
      std::fill(div_x_.begin(), div_x_.end(), 0.0);
      std::fill(div_y_.begin(), div_y_.end(), 0.0);
    }

    // One parallel loop per subcycle: a cell's new stresses need its neighbours' velocities of the
    // previous subcycle only (u_), and its new velocity only its own stresses, so the two updates
    // run cell by cell into u_next_, which then becomes u_.
    // With the energy-consistent force a cell's force needs its neighbours' new stresses: the
    // stresses of every cell first, then the velocities.
    auto subcycle = [&] {
      if (with_stress && consistent) stress_divergence(true);
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
        const std::size_t i = static_cast<std::size_t>(ii);
        if (with_stress && !consistent) cell_stress_divergence(i, true);
        const double m = mass[i];                                    // kg/m^2
        const double beta = relaxation_[2 * i + 1];                  // 1
        const double c = equation.waterDragFactor(i, u_[i], v_[i]);  // kg/(m^2 s)
        const double mf = m * coriolis[i];                           // kg/(m^2 s)
        double diagonal = (beta + 1.0) * m / dt + c * cos_w;
        const double off = c * sin_w + mf;  // [[d, -off], [off, d]]
        double rhs_x = m / dt * (beta * u_[i] + u_old_[i]) + div_x_[i] + fx_[i] +
                       c * (cos_w * current_u[i] - sin_w * current_v[i]);
        double rhs_y = m / dt * (beta * v_[i] + v_old_[i]) + div_y_[i] + fy_[i] +
                       c * (cos_w * current_v[i] + sin_w * current_u[i]);
        if (nudged) {
          // m r (u* - u^{p+1}), implicit in u^{p+1}.
          const double mr = m * relax_rate_[i];  // kg/(m^2 s)
          diagonal += mr;
          rhs_x += mr * relax_u_[i];
          rhs_y += mr * relax_v_[i];
        }
        const double det = diagonal * diagonal + off * off;
        u_next_[i] = (diagonal * rhs_x + off * rhs_y) / det;
        v_next_[i] = (diagonal * rhs_y - off * rhs_x) / det;
        if (equation.seesWall(i)) {
          // The wall takes the normal force lambda n (lambda <= 0) that keeps the cell out of
          // the contact band: M u = rhs + lambda n with n . u = limit, so u = u0 + lambda M^-1 n
          // and lambda = -(n . u0 - limit) det / diagonal (M = [[diagonal, -off], [off,
          // diagonal]]).
          const Eigen::Vector2d normal = equation.wallNormal(i);
          const double into = u_next_[i] * normal.x() + v_next_[i] * normal.y();  // m/s
          if (into > wall_limit_[i]) {
            const double excess = into - wall_limit_[i];  // m/s
            const double ratio = off / diagonal;
            u_next_[i] -= excess * (normal.x() + ratio * normal.y());
            v_next_[i] -= excess * (normal.y() - ratio * normal.x());
          }
        }
      }
      std::swap(u_, u_next_);
      std::swap(v_, v_next_);
      ++stats.subcycles;
    };

    // The convergence check: the residual of the backward-Euler VP equation at the iterate u_,
    // relative to the size of the forces in the balance; div_x_, div_y_ must be those of
    // sigma_VP(u_) (stress_divergence(false)). NaN where anything is not finite.
    auto relative_residual = [&]() -> double {
      double residual2 = 0.0, scale2 = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double m = mass[i];
        const double c = equation.waterDragFactor(i, u_[i], v_[i]);
        const double rx = current_u[i] - u_[i], ry = current_v[i] - v_[i];
        const double water_x = c * (cos_w * rx - sin_w * ry);
        const double water_y = c * (cos_w * ry + sin_w * rx);
        double force_x = fx_[i] + water_x + m * coriolis[i] * v_[i] + div_x_[i];
        double force_y = fy_[i] + water_y - m * coriolis[i] * u_[i] + div_y_[i];
        if (nudged) {
          const double relax_x = m * relax_rate_[i] * (relax_u_[i] - u_[i]);
          const double relax_y = m * relax_rate_[i] * (relax_v_[i] - v_[i]);
          force_x += relax_x;
          force_y += relax_y;
          scale2 += relax_x * relax_x + relax_y * relax_y;
        }
        double res_x = m * (u_[i] - u_old_[i]) / dt - force_x;
        double res_y = m * (v_[i] - v_old_[i]) / dt - force_y;
        if (equation.seesWall(i)) {
          // On the constraint the wall's push (normal, away from the land) is part of the balance.
          const Eigen::Vector2d normal = equation.wallNormal(i);
          const double on_wall = u_[i] * normal.x() + v_[i] * normal.y();
          const double along = res_x * normal.x() + res_y * normal.y();
          if (on_wall > wall_limit_[i] - 1e-12 && along < 0.0) {
            res_x -= along * normal.x();
            res_y -= along * normal.y();
          }
        }
        residual2 += res_x * res_x + res_y * res_y;
        scale2 += fx_[i] * fx_[i] + fy_[i] * fy_[i] + water_x * water_x + water_y * water_y +
                  div_x_[i] * div_x_[i] + div_y_[i] * div_y_[i];
      }
      if (!std::isfinite(residual2) || !std::isfinite(scale2)) return std::nan("");
      return scale2 > 0.0 ? std::sqrt(residual2 / scale2) : 0.0;
    };

    // Blocks of `subcycles` subcycles; with a residual target, more blocks until the residual is
    // at most the target. A check computes sigma_VP(u_) over the relaxed stresses, which are put
    // back if the iteration goes on, so that a check does not change the iteration.
    double relative = 0.0;
    bool checked = false;  // `relative` is that of the final iterate
    for (int done = 0;;) {
      for (int cycle = 0; cycle < options_.subcycles; ++cycle) subcycle();
      done += options_.subcycles;
      if (!(options_.residual_target > 0.0) || done + options_.subcycles > options_.max_subcycles)
        break;
      if (with_stress) {
        iterated_ = stress_;
        stress_divergence(false);
      }
      relative = relative_residual();
      if (!(relative > options_.residual_target)) {  // converged, or not finite
        checked = true;
        break;
      }
      if (with_stress) std::swap(stress_, iterated_);
    }
    // The largest alpha the subcycles ended with, and the residual at u^{n+1}.
    if (with_stress) {
      for (std::size_t i = 0; i < n; ++i)
        stats.alpha_max = std::max(stats.alpha_max, relaxation_[2 * i]);
    }
    if (!checked) {
      if (with_stress) stress_divergence(false);
      relative = relative_residual();
    }
    if (!std::isfinite(relative)) {
      std::ostringstream msg;
      msg << "mEVP solver diverged at t = " << t << " s (outer step " << dt
          << " s): non-finite velocities; lower numerics.mevp_outer_step_s or raise "
             "numerics.mevp_alpha / mevp_beta";
      throw std::runtime_error(msg.str());
    }
    stats.residual_max = std::max(stats.residual_max, relative);
    stats.residual_sum += relative;

    for (std::size_t i = 0; i < n; ++i) {
      y[4 * i] += 0.5 * dt * (u_old_[i] + u_[i]);
      y[4 * i + 1] += 0.5 * dt * (v_old_[i] + v_[i]);
      y[4 * i + 2] = u_[i];
      y[4 * i + 3] = v_[i];
    }
    t = t_next;
    ++stats.steps;
    if (after_step) after_step(t, dt, y.data());
  }
  return stats;
}

ExplicitStressSolver::ExplicitStressSolver(const AdaptiveIntegrator::Options& options)
    : integrator_(options) {}

StressSolverStats ExplicitStressSolver::advance(MomentumEquation& equation, double& t, double t_end,
                                                std::vector<double>& y, double& step,
                                                const AfterStep& after_step) {
  const IntegrationStats s = integrator_.integrate(equation, t, t_end, y, step, after_step);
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
       o.max_subcycles = n.mevp_max_subcycles;
       o.alpha = n.mevp_alpha;
       o.beta = n.mevp_beta;
       o.stability_factor = n.mevp_stability_factor;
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
