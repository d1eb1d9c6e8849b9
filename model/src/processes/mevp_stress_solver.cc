// The modified EVP stress solver (stress_solver.h, MevpStressSolver): backward-Euler outer steps
// with the exact inertial rotation, subcycles in blocks until the residual targets are met, the
// active set of cells still moving, and the residual check. The explicit reference and the factory
// are in stress_solver.cc.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "seaice/model/core/threads.h"
#include "seaice/model/numerics/sph.h"
#include "seaice/model/processes/stress_solver.h"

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
  if (!(cell_residual_target >= 0.0))
    return fail("numerics.mevp_cell_residual_target must be >= 0");
  if (!(stagnation_ratio > 0.0 && stagnation_ratio <= 1.0))
    return fail("numerics.mevp_stagnation_ratio must be in (0, 1]");
  if (stagnation_blocks < 1) return fail("mEVP stagnation_blocks must be >= 1");
  if ((residual_target > 0.0 || cell_residual_target > 0.0) && max_subcycles < subcycles) {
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
  const Eigen::Vector2d water_turning = equation.waterTurning();  // the drag law's R_beta
  const double cos_w = water_turning.x(), sin_w = water_turning.y();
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
  // Continue from the stresses of the previous call (the same cells, no full step between).
  const bool resume = with_stress && stresses_valid_ && stress_cells_ == n;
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
  vp_stress_.resize(4 * n);
  viscous_.resize(4 * n);
  cell_residual_.resize(n);
  div_x_.resize(n);
  div_y_.resize(n);

  // The exact Coriolis rotation of each cell over an outer step (f is fixed over the call).
  inertia_.resize(n);
  half_turn_.resize(n);
  position_old_.resize(n);
  position_new_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double theta = coriolis[i] * dt;  // rad
    if (!(std::abs(theta) < std::numbers::pi)) {
      std::ostringstream msg;
      msg << "mEVP solver: the outer step of " << dt
          << " s turns the inertial oscillation by f dt = " << theta
          << " rad, at least pi (f = " << coriolis[i]
          << " 1/s); lower numerics.mevp_outer_step_s below "
          << std::numbers::pi / std::abs(coriolis[i]) << " s";
      throw std::runtime_error(msg.str());
    }
    const InertialRotation rotation = inertialRotation(theta);
    inertia_[i] = rotation.inertia;
    half_turn_[i] = 0.5 * theta;
    position_old_[i] = rotation.position_old;
    position_new_[i] = rotation.position_new;
  }

  const StressDivergence& form = equation.stressForm();
  const bool consistent = form.gathers();
  // The stresses and their divergence for the current iterate u_, v_ (N/m^2). With `relax` the
  // stored stresses are relaxed toward sigma_VP(u) by 1/alpha; without, sigma_VP(u) goes to
  // vp_stress_ (the residual check) and the stored stresses are left alone.
  auto cell_stress_divergence = [&](std::size_t i, bool relax) {
    const auto list = lists.of(i);
    const std::size_t base = 4 * static_cast<std::size_t>(operator_.offsets[i]);
    const double ui = u_[i], vi = v_[i];
    StressTensor* s = relax ? &stress_[4 * i] : &vp_stress_[4 * i];
    Eigen::Matrix2d grads[4];
    stressPointVelocityGradients(
        list, ui, vi, operator_.bx.data() + base, operator_.by.data() + base,
        [this](std::int32_t k) {
          return std::pair{u_[k], v_[k]};
        },
        grads);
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
        s[p].xx += (target[p].xx - s[p].xx) * inv_alpha;
        s[p].yy += (target[p].yy - s[p].yy) * inv_alpha;
        s[p].xy += (target[p].xy - s[p].xy) * inv_alpha;
      }
    } else {
      for (int p = 0; p < 4; ++p) s[p] = target[p];
    }
    // The parts of the stresses that the force reads; a gathering form's force needs its
    // neighbours' new parts too, so it waits until every cell's are in.
    form.cellParts(operator_, i, s, &viscous_[4 * i]);
    if (consistent) return;
    const Eigen::Vector2d div = form.force(operator_, viscous_, i);
    div_x_[i] = div.x();
    div_y_[i] = div.y();
  };
  auto stress_divergence = [&](bool relax) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
      cell_stress_divergence(static_cast<std::size_t>(ii), relax);
    }
    if (consistent) {
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t kk = 0; kk < count; ++kk) {
        const std::size_t k = static_cast<std::size_t>(kk);
        const Eigen::Vector2d force = form.force(operator_, viscous_, k);
        div_x_[k] = force.x();
        div_y_[k] = force.y();
      }
    }
  };

  // Per-cell scratch of the residual checks, summed in a fixed order (any thread count).
  std::vector<double> residual2(n), scale2(n), sorted(n);
  const double target = options_.residual_target, cell_target = options_.cell_residual_target;
  const bool targets = target > 0.0 || cell_target > 0.0;

  for (int outer = 0; outer < outer_steps; ++outer) {
    const double t_next = outer + 1 == outer_steps ? t_end : t + dt;
    for (std::size_t i = 0; i < n; ++i) {
      u_old_[i] = u_[i] = y[4 * i + 2];
      v_old_[i] = v_[i] = y[4 * i + 3];
    }
    // The relaxation at the outer step's start state, implicit below (velocity_relaxation.h).
    const bool nudged = equation.hasVelocityRelaxation();
    if (nudged) equation.evaluateRelaxation(t, y.data(), relax_rate_, relax_u_, relax_v_);
    // Forces of the outer step at its end (backward Euler) and at its start positions, and the
    // walls there.
    equation.velocityIndependentForces(t_next, y.data(), fx_, fy_);
    // The fastest a cell may move into its wall over this outer step: with the trapezoidal
    // position update (which the exact rotation's is to within f dt / 12 of the velocity) it then
    // stops at the contact band instead of crossing it (and the wall) within one step; in the
    // band, not at all.
    wall_limit_.assign(n, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < n; ++i) {
      const Wall* wall = equation.wall(i);
      if (wall == nullptr) continue;
      const Eigen::Vector2d& normal = wall->normal;
      const double gap = wall->gap;                                                // m
      const double start = y[4 * i + 2] * normal.x() + y[4 * i + 3] * normal.y();  // m/s
      wall_limit_[i] = gap <= 0.0 ? 0.0 : std::max(0.0, 2.0 * gap / dt - start);
    }
    if (with_stress) {
      const bool carried = outer > 0 || resume;
      if (carried) previous_strength_ = operator_.strength;
      equation.buildStressPointOperator(y.data(), operator_);
      if (carried) {
        // At fixed strain rates sigma_VP is proportional to the strength P at its point (zeta,
        // eta and the pressure all are), so the carried stresses follow the new strengths (a
        // retessellation, the continuity) at once instead of over alpha subcycles.
        for (std::size_t q = 0; q < stress_.size(); ++q) {
          const double before = previous_strength_[q], now = operator_.strength[q];  // N/m
          const double ratio = before > 0.0 ? now / before : 0.0;
          stress_[q].xx *= ratio;
          stress_[q].yy *= ratio;
          stress_[q].xy *= ratio;
        }
      }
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
      if (outer == 0 && !resume) {
        // A full step's stresses start from sigma_VP(u^n).
        stress_divergence(false);
        stress_ = vp_stress_;
      }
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
    // The cells a subcycle updates: all, or after a check the active set (those not yet
    // converged and their neighbours) with, for the energy-consistent form, the cells whose
    // stresses their forces gather (stress_set_).
    all_cells_ = true;
    auto subcycle = [&] {
      const std::ptrdiff_t updated =
          all_cells_ ? count : static_cast<std::ptrdiff_t>(active_.size());
      if (with_stress && consistent) {
        const std::ptrdiff_t stressed =
            all_cells_ ? count : static_cast<std::ptrdiff_t>(stress_set_.size());
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::ptrdiff_t ii = 0; ii < stressed; ++ii) {
          cell_stress_divergence(
              all_cells_ ? static_cast<std::size_t>(ii) : static_cast<std::size_t>(stress_set_[ii]),
              true);
        }
      }
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t ii = 0; ii < updated; ++ii) {
        const std::size_t i =
            all_cells_ ? static_cast<std::size_t>(ii) : static_cast<std::size_t>(active_[ii]);
        if (with_stress && !consistent) cell_stress_divergence(i, true);
        if (with_stress && consistent) {
          const Eigen::Vector2d force = form.force(operator_, viscous_, i);
          div_x_[i] = force.x();
          div_y_[i] = force.y();
        }
        const double m_dt = mass[i] / dt;                            // kg/(m^2 s)
        const double beta = relaxation_[2 * i + 1];                  // 1
        const double c = equation.waterDragFactor(i, u_[i], v_[i]);  // kg/(m^2 s)
        // (beta + phi^-1) u^{p+1} - tau_w(u^{p+1}) = beta u^p + conj(phi^-1) u^n + forces, with
        // tau_w = c R_beta (U_w - u) linearised about u^p by Newton's rule: d tau_w / du =
        // -R_beta (c I + c n n^T), n the unit relative velocity (U_w - u^p) / |U_w - u^p|. The
        // rotation-scaling part is [[diagonal, -off], [off, diagonal]] (i u = k x u); the rank-one
        // part c R_beta n n^T makes the quadratic drag converge in a few subcycles, where a Picard
        // linearisation (c alone) oscillates about the drag balance of thin ice and shrinks the
        // error by only about 1 - (beta + 1) m / (c dt) a subcycle.
        const double turn = m_dt * half_turn_[i];  // kg/(m^2 s), m f / 2
        double diagonal = (beta + inertia_[i]) * m_dt + c * cos_w;
        const double off = c * sin_w + turn;
        double rhs_x = m_dt * (beta * u_[i] + inertia_[i] * u_old_[i]) + turn * v_old_[i] +
                       div_x_[i] + fx_[i] + c * (cos_w * current_u[i] - sin_w * current_v[i]);
        double rhs_y = m_dt * (beta * v_[i] + inertia_[i] * v_old_[i]) - turn * u_old_[i] +
                       div_y_[i] + fy_[i] + c * (cos_w * current_v[i] + sin_w * current_u[i]);
        if (nudged) {
          // m r (u* - u^{p+1}), implicit in u^{p+1}.
          const double mr = mass[i] * relax_rate_[i];  // kg/(m^2 s)
          diagonal += mr;
          rhs_x += mr * relax_u_[i];
          rhs_y += mr * relax_v_[i];
        }
        // M = [[diagonal, -off], [off, diagonal]] + c (R_beta n) n^T.
        double m00 = diagonal, m01 = -off, m10 = off, m11 = diagonal;
        {
          const double rx = current_u[i] - u_[i], ry = current_v[i] - v_[i];  // m/s
          const double speed = std::hypot(rx, ry);
          if (speed > 0.0) {
            const double nx = rx / speed, ny = ry / speed;
            const double wx = cos_w * nx - sin_w * ny, wy = sin_w * nx + cos_w * ny;  // R n
            m00 += c * wx * nx;
            m01 += c * wx * ny;
            m10 += c * wy * nx;
            m11 += c * wy * ny;
            const double along = nx * u_[i] + ny * v_[i];  // m/s, n . u^p
            rhs_x += c * wx * along;
            rhs_y += c * wy * along;
          }
        }
        const double det = m00 * m11 - m01 * m10;
        u_next_[i] = (m11 * rhs_x - m01 * rhs_y) / det;
        v_next_[i] = (m00 * rhs_y - m10 * rhs_x) / det;
        if (const Wall* wall = equation.wall(i)) {
          // The wall takes the normal force lambda n (lambda <= 0) that keeps the cell out of
          // the contact band: M u = rhs + lambda n with n . u = limit, so u = u0 + lambda M^-1 n
          // and u = u0 - (n . u0 - limit) M^-1 n / (n . M^-1 n).
          const Eigen::Vector2d& normal = wall->normal;
          const double into = u_next_[i] * normal.x() + v_next_[i] * normal.y();  // m/s
          if (into > wall_limit_[i]) {
            const double excess = into - wall_limit_[i];                    // m/s
            const double gx = (m11 * normal.x() - m01 * normal.y()) / det;  // M^-1 n
            const double gy = (m00 * normal.y() - m10 * normal.x()) / det;
            const double gn = gx * normal.x() + gy * normal.y();
            u_next_[i] -= excess * gx / gn;
            v_next_[i] -= excess * gy / gn;
          }
        }
      }
      std::swap(u_, u_next_);
      std::swap(v_, v_next_);
      ++stats.subcycles;
    };

    // The convergence check: the residual of the converged equation at the iterate u_, globally
    // relative to the size of the forces in the balance (air and other velocity-independent
    // forces, water drag, stress, Coriolis, relaxation) and for every cell relative to its own
    // (cell_residual_). It computes sigma_VP(u_) into vp_stress_ and leaves the relaxed stresses,
    // so a check does not change the iteration. NaN where anything is not finite.
    struct Check {
      double global = 0.0;    // 1
      double cell_p95 = 0.0;  // 1
    };
    auto check = [&]() -> Check {
      if (with_stress) stress_divergence(false);
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
        const std::size_t i = static_cast<std::size_t>(ii);
        const double m_dt = mass[i] / dt;
        const Eigen::Vector2d water = equation.waterStress(i, u_[i], v_[i]);  // N/m^2
        const double water_x = water.x(), water_y = water.y();
        // The Coriolis force of the scheme, -m f k x (u^{n+1} + u^n) / 2.
        const double turn = m_dt * half_turn_[i];
        const double coriolis_x = turn * (v_[i] + v_old_[i]);
        const double coriolis_y = -turn * (u_[i] + u_old_[i]);
        double force_x = fx_[i] + water_x + coriolis_x + div_x_[i];
        double force_y = fy_[i] + water_y + coriolis_y + div_y_[i];
        double scale = fx_[i] * fx_[i] + fy_[i] * fy_[i] + water_x * water_x + water_y * water_y +
                       coriolis_x * coriolis_x + coriolis_y * coriolis_y + div_x_[i] * div_x_[i] +
                       div_y_[i] * div_y_[i];
        if (nudged) {
          const double relax_x = mass[i] * relax_rate_[i] * (relax_u_[i] - u_[i]);
          const double relax_y = mass[i] * relax_rate_[i] * (relax_v_[i] - v_[i]);
          force_x += relax_x;
          force_y += relax_y;
          scale += relax_x * relax_x + relax_y * relax_y;
        }
        double res_x = m_dt * inertia_[i] * (u_[i] - u_old_[i]) - force_x;
        double res_y = m_dt * inertia_[i] * (v_[i] - v_old_[i]) - force_y;
        if (const Wall* wall = equation.wall(i)) {
          // On the constraint the wall's push (normal, away from the land) is part of the balance.
          const Eigen::Vector2d& normal = wall->normal;
          const double on_wall = u_[i] * normal.x() + v_[i] * normal.y();
          const double along = res_x * normal.x() + res_y * normal.y();
          if (on_wall > wall_limit_[i] - 1e-12 && along < 0.0) {
            res_x -= along * normal.x();
            res_y -= along * normal.y();
          }
        }
        residual2[i] = res_x * res_x + res_y * res_y;
        scale2[i] = scale;
        // A cell on which no force acts (no wind, drag, Coriolis or stress: a free translation)
        // is measured against its momentum per outer step m |u| / dt instead, so that the rounding
        // of its velocity update reads as what it is; with neither, any residual is infinite.
        const double momentum2 = m_dt * m_dt * (u_[i] * u_[i] + v_[i] * v_[i]);  // (N/m^2)^2
        cell_residual_[i] = scale > 0.0          ? std::sqrt(residual2[i] / scale)
                            : momentum2 > 0.0    ? std::sqrt(residual2[i] / momentum2)
                            : residual2[i] > 0.0 ? std::numeric_limits<double>::infinity()
                                                 : 0.0;
      }
      double residual_sum = 0.0, scale_sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        residual_sum += residual2[i];
        scale_sum += scale2[i];
      }
      Check result;
      if (!std::isfinite(residual_sum) || !std::isfinite(scale_sum)) {
        result.global = result.cell_p95 = std::nan("");
        return result;
      }
      result.global = scale_sum > 0.0 ? std::sqrt(residual_sum / scale_sum) : 0.0;
      sorted.assign(cell_residual_.begin(), cell_residual_.end());
      const std::size_t rank = (95 * n + 99) / 100 - 1;  // the ceil(0.95 n)-th smallest
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank),
                       sorted.end());
      result.cell_p95 = sorted[rank];
      return result;
    };

    // Blocks of `subcycles` subcycles, each followed by a check; with a target, blocks follow
    // until it is met, until a block no longer lowers the residual, or until max_subcycles.
    Check last;
    bool met = !targets, stagnated = false;
    // The residual of mEVP falls in steps, may rise for a block, and where the ice is stiff sits
    // near 1 for about alpha subcycles (its relaxation time) before it falls. Stagnation is no new
    // best by the factor stagnation_ratio over stagnation_blocks blocks and over 2 alpha_max
    // subcycles, whichever is longer.
    double best_progress = std::numeric_limits<double>::infinity();
    int since_best = 0;  // subcycles
    for (int done = 0;;) {
      for (int cycle = 0; cycle < options_.subcycles; ++cycle) subcycle();
      done += options_.subcycles;
      last = check();
      if (!targets || !std::isfinite(last.global)) break;
      met = !(last.global > target && target > 0.0) &&
            !(last.cell_p95 > cell_target && cell_target > 0.0);
      if (met) break;
      selectActiveCells(equation, residual2, scale2, target, cell_target);
      const double progress = std::max(target > 0.0 ? last.global / target : 0.0,
                                       cell_target > 0.0 ? last.cell_p95 / cell_target : 0.0);
      double alpha_now = 0.0;
      if (with_stress) {
        for (std::size_t i = 0; i < n; ++i) alpha_now = std::max(alpha_now, relaxation_[2 * i]);
      }
      if (progress < options_.stagnation_ratio * best_progress) {
        best_progress = progress;
        since_best = 0;
      } else {
        since_best += options_.subcycles;
        const double window = std::max(
            static_cast<double>(options_.stagnation_blocks * options_.subcycles), 2.0 * alpha_now);
        if (since_best >= window) {
          stagnated = true;
          break;
        }
      }
      if (done + options_.subcycles > options_.max_subcycles) break;
    }
    if (!std::isfinite(last.global)) {
      std::ostringstream msg;
      msg << "mEVP solver diverged at t = " << t << " s (outer step " << dt
          << " s): non-finite velocities; lower numerics.mevp_outer_step_s or raise "
             "numerics.mevp_alpha / mevp_beta";
      throw std::runtime_error(msg.str());
    }
    // The largest alpha the subcycles ended with, and the residuals at u^{n+1}.
    if (with_stress) {
      for (std::size_t i = 0; i < n; ++i)
        stats.alpha_max = std::max(stats.alpha_max, relaxation_[2 * i]);
    }
    stats.residual_max = std::max(stats.residual_max, last.global);
    stats.residual_sum += last.global;
    for (std::size_t i = 0; i < n; ++i) {
      stats.cell_residuals.add(cell_residual_[i]);
      stats.cell_residual_max = std::max(stats.cell_residual_max, cell_residual_[i]);
    }
    if (!met) ++stats.unconverged_steps;
    if (stagnated) ++stats.stagnated_steps;

    for (std::size_t i = 0; i < n; ++i) {
      // x^{n+1} = x^n + dt [(phi - g e^{-i theta}) u^n + g u^{n+1}] (complex positions).
      const std::complex<double> displacement =
          dt * (position_old_[i] * std::complex<double>(u_old_[i], v_old_[i]) +
                position_new_[i] * std::complex<double>(u_[i], v_[i]));
      y[4 * i] += displacement.real();
      y[4 * i + 1] += displacement.imag();
      y[4 * i + 2] = u_[i];
      y[4 * i + 3] = v_[i];
    }
    t = t_next;
    ++stats.steps;
    if (after_step) after_step(t, dt, y.data());
  }
  stresses_valid_ = with_stress;
  stress_cells_ = n;
  return stats;
}

void MevpStressSolver::selectActiveCells(const MomentumEquation& equation,
                                         const std::vector<double>& residual2,
                                         const std::vector<double>& scale2, double target,
                                         double cell_target) {
  // Active: a cell whose own relative residual is above half the cell target, or whose residual
  // is more than half the global target's share of the mean force. Then its neighbours (both ways
  // of the lists), so that the cells around an unconverged one still answer it; frozen cells keep
  // their velocities (u_ and u_next_ are equal for them) and stresses.
  const std::size_t n = equation.iceCount();
  const NeighbourLists& lists = equation.neighbourLists();
  double scale_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) scale_sum += scale2[i];
  const double absolute2 = 0.25 * target * target * scale_sum / static_cast<double>(n);
  std::vector<char>& flag = active_flag_;
  flag.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool own = cell_target > 0.0 && !(cell_residual_[i] <= 0.5 * cell_target);
    const bool share = target > 0.0 && !(residual2[i] <= absolute2);
    if (own || share) flag[i] = 1;
  }
  // One ring of neighbours, both ways.
  std::vector<char> grown = flag;
  for (std::size_t i = 0; i < n; ++i) {
    for (const std::int32_t k : lists.of(i)) {
      const auto j = static_cast<std::size_t>(k);
      if (j >= n) continue;
      if (flag[i]) grown[j] = 1;
      if (flag[j]) grown[i] = 1;
    }
  }
  active_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (grown[i]) {
      active_.push_back(static_cast<std::int32_t>(i));
    } else {
      u_next_[i] = u_[i];  // frozen: both buffers hold its velocity through the swaps
      v_next_[i] = v_[i];
    }
  }
  // The stresses the active cells' forces need: their own (centred form), or those of every cell
  // whose list holds an active cell (energy-consistent: the force gathers them).
  stress_set_.clear();
  if (equation.stressForm().gathers()) {
    std::vector<char> stressed(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (grown[i]) {
        stressed[i] = 1;
        continue;
      }
      for (const std::int32_t k : lists.of(i)) {
        const auto j = static_cast<std::size_t>(k);
        if (j < n && grown[j]) {
          stressed[i] = 1;
          break;
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (stressed[i]) stress_set_.push_back(static_cast<std::int32_t>(i));
  }
  all_cells_ = active_.size() == n;
}

}  // namespace seaice
