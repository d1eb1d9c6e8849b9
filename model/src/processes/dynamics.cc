#include "seaice/model/processes/dynamics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "seaice/model/numerics/sph.h"

#include "seaice/model/core/threads.h"

namespace seaice {

namespace {
// k x (a, b) = (-b, a): the vertical unit vector crossed with a horizontal vector.
inline Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }
}  // namespace

MomentumEquation::MomentumEquation(const Scene& scene, const Rheology& rheology,
                                   const VectorField& wind, const VectorField& current)
    : physics_(scene.physics),
      kernel_(Kernel::fromName(scene.numerics.kernel, scene.numerics.sph_length)),
      corrected_gradient_(scene.numerics.gradient == "corrected"),
      linear_interpolation_(scene.numerics.stress_point_interpolation == "linear"),
      coast_lends_strength_(scene.physics.coast_lends_strength),
      stress_offset_(scene.numerics.stress_point_offset_fraction * scene.numerics.initial_spacing),
      stress_offset_fraction_(scene.numerics.stress_point_offset_fraction),
      initial_spacing_(scene.numerics.initial_spacing),
      adaptive_length_(scene.numerics.adaptive_sph_length),
      rheology_(rheology),
      wind_(wind),
      current_(current),
      water_drag_(makeWaterDrag(scene.physics)),
      // One coastal treatment (physics.coast_treatment): the other one is absent.
      coast_(makeCoastTreatment(scene)),
      free_edge_(scene.numerics.free_edge_pressure && rheology.active()
                     ? std::make_unique<FreeEdge>()
                     : nullptr),
      stress_form_(makeStressDivergence(scene.numerics.stress_divergence, scene.physics)) {}

void MomentumEquation::setCells(const IceCells& cells, const CoastCells& coast,
                                const NeighbourLists& neighbours,
                                std::span<const double> coriolis) {
  ice_count_ = cells.size();
  if (free_edge_) free_edge_->clear();  // the faces belong to the previous particle set
  const std::size_t total = ice_count_ + coast.size();
  px_.resize(total);
  py_.resize(total);
  pu_.assign(total, 0.0);
  pv_.assign(total, 0.0);
  parea_.resize(total);
  ph_.resize(total);
  pa_.resize(total);
  for (std::size_t k = 0; k < coast.size(); ++k) {
    px_[ice_count_ + k] = coast.x[k];
    py_[ice_count_ + k] = coast.y[k];
    parea_[ice_count_ + k] = coast.area;
    ph_[ice_count_ + k] = coast.thickness;
    pa_[ice_count_ + k] = coast.compactness;
  }
  for (std::size_t i = 0; i < ice_count_; ++i) {
    px_[i] = cells.x[i];
    py_[i] = cells.y[i];
    pu_[i] = cells.u[i];
    pv_[i] = cells.v[i];
  }
  coriolis_.assign(coriolis.begin(), coriolis.end());
  neighbours_ = &neighbours;
  // Which cells can feel the coastal force: only those with a coastal cell among their neighbours
  // (fixed for the full step, since the lists are), so the others skip the search.
  has_coast_.assign(ice_count_, 0);
  for (std::size_t i = 0; i < ice_count_; ++i) {
    for (const std::int32_t k : neighbours.of(i)) {
      if (static_cast<std::size_t>(k) >= ice_count_) {
        has_coast_[i] = 1;
        break;
      }
    }
  }
  shareSpacing();
  stress_form_->setParticles(particleSet());
  wind_cached_ = current_cached_ = false;
  wind_u_.assign(ice_count_, 0.0);
  wind_v_.assign(ice_count_, 0.0);
  current_u_.assign(ice_count_, 0.0);
  current_v_.assign(ice_count_, 0.0);
  updateMaterial(cells);
}

void MomentumEquation::updateMaterial(const IceCells& cells) {
  mass_.resize(ice_count_);
  for (std::size_t i = 0; i < ice_count_; ++i) {
    parea_[i] = cells.area[i];
    ph_[i] = cells.thickness(i);
    pa_[i] = cells.compactness(i);
    const double snow = cells.area[i] > 0.0 ? cells.snow_volume[i] / cells.area[i] : 0.0;  // m
    mass_[i] = physics_.ice_density * std::max(ph_[i], physics_.minimum_inertial_thickness) +
               physics_.snow_density * snow;
  }
}

void MomentumEquation::loadPositions(const double* y) {
  for (std::size_t i = 0; i < ice_count_; ++i) {
    px_[i] = y[4 * i];
    py_[i] = y[4 * i + 1];
    pu_[i] = y[4 * i + 2];
    pv_[i] = y[4 * i + 3];
  }
}

Eigen::Vector2d MomentumEquation::airStress(const Eigen::Vector2d& wind, double compactness) const {
  const double scale = physics_.air_density * physics_.air_drag_coefficient * wind.norm() *
                       (physics_.stresses_scaled_by_compactness ? compactness : 1.0);
  const double c = std::cos(physics_.air_turning_angle), s = std::sin(physics_.air_turning_angle);
  return scale * (c * wind + s * perp(wind));
}

Eigen::Vector2d MomentumEquation::waterStress(std::size_t i, double u, double v) const {
  return waterStress({current_u_[i], current_v_[i]}, {u, v}, pa_[i]);
}

void MomentumEquation::shareSpacing() {
  spacing_.resize(ice_count_);
  for (std::size_t i = 0; i < ice_count_; ++i)
    spacing_[i] = stressOffset(i) / stress_offset_fraction_;
  if (coast_) coast_->setParticles(particleSet());
}

void MomentumEquation::setOpenWaterFaces(std::span<const Point2> faces) {
  if (free_edge_) free_edge_->setOpenWaterFaces(faces, ice_count_);
}

std::size_t MomentumEquation::stopAtWalls(double* y) {
  if (!coast_ || !coast_->hasWalls()) return 0;  // a force alone has nothing to stop
  coast_->update(y);
  std::size_t stopped = 0;
  for (std::size_t i = 0; i < ice_count_; ++i) {
    const Wall* w = coast_->wall(i);
    if (w == nullptr || !w->touched()) continue;
    const double into = y[4 * i + 2] * w->normal.x() + y[4 * i + 3] * w->normal.y();  // m/s
    if (into > 0.0) {
      y[4 * i + 2] -= into * w->normal.x();
      y[4 * i + 3] -= into * w->normal.y();
      ++stopped;
    }
  }
  return stopped;
}

// SPH velocity gradient at cell i in difference form about its own velocity (paper eq. 5),
// Bonet-Lok corrected with numerics.gradient = "corrected": the sums of numerics/sph.h over the
// cell's neighbours (ice and coastal particles) with the cell's own kernel.
Eigen::Matrix2d MomentumEquation::velocityGradient(std::size_t i) const {
  const ParticleView particles{px_, py_, parea_};
  const auto neighbours = neighbours_->of(i);
  return corrected_gradient_ ? sphVelocityGradientCorrected(cellKernel(i), px_[i], py_[i], pu_[i],
                                                            pv_[i], neighbours, particles, pu_, pv_)
                             : sphVelocityGradient(cellKernel(i), px_[i], py_[i], pu_[i], pv_[i],
                                                   neighbours, particles, pu_, pv_);
}

template <bool kCorrected, bool kGaussian>
void MomentumEquation::stressPointWeights(std::size_t i, double d, double* bx, double* by,
                                          double h_at[4], double a_at[4]) const {
  const auto list = neighbours_->of(i);
  const std::size_t len = list.size();
  const PackedParticle& self = packed_[i];
  const double qx[4] = {self.x + d, self.x + -d, self.x + 0.0, self.x + 0.0};  // m
  const double qy[4] = {self.y + 0.0, self.y + 0.0, self.y + d, self.y + -d};  // m
  double mxx[4] = {}, mxy[4] = {}, myx[4] = {}, myy[4] = {};  // 1, correction matrix
  // Interpolation sums of h and A: sum a W, sum a W f and, for the linear correction, the first
  // and second moments of a W about the stress point, sum a W f (r_k - q).
  double w0[4] = {}, wh[4] = {}, wa[4] = {};
  double w1x[4] = {}, w1y[4] = {}, w2xx[4] = {}, w2xy[4] = {}, w2yy[4] = {};
  double whx[4] = {}, why[4] = {}, wax[4] = {}, way[4] = {};
  double h_min = std::numeric_limits<double>::infinity(), h_max = -h_min;
  double a_min = h_min, a_max = -h_min;
  // Gaussian: the stress point q = r_i + o has |q - r_k|^2 = |r_i - r_k|^2 + 2 o.(r_i - r_k) + d^2,
  // so W(q) = W0 exp(-/+ 2 d (x_i - x_k) / L^2) for o = (+-d, 0) (same in y) with
  // W0 = norm exp(-(|r_i - r_k|^2 + d^2) / L^2): three exponentials and two divisions instead of
  // four exponentials; equal to the direct form to rounding (a few ulp).
  const Kernel& kernel = cellKernel(i);
  const double inv_l = 1.0 / kernel.smoothingLength();  // 1/m
  const double inv_l2 = inv_l * inv_l;                  // 1/m^2
  const double norm = kernel.value(0.0);                // 1/m^2, W(0)
  for (std::size_t j = 0; j < len; ++j) {
    const std::int32_t k = list[j];
    const PackedParticle& nb = packed_[k];
    const double rx = nb.x - self.x, ry = nb.y - self.y;
    // Coastal cells are the wall (velocity 0 in the strain rates); they lend no strength unless
    // physics.coast_lends_strength (the paper's choice; docs/physics.md).
    const bool strength_source = coast_lends_strength_ || static_cast<std::size_t>(k) < ice_count_;
    if (strength_source) {
      h_min = std::min(h_min, nb.h);
      h_max = std::max(h_max, nb.h);
      a_min = std::min(a_min, nb.a);
      a_max = std::max(a_max, nb.a);
    }
    double wp[4];
    bool factored = false;
    if constexpr (kGaussian) {
      const double cx = self.x - nb.x, cy = self.y - nb.y;         // m
      const double centre = (cx * cx + cy * cy + d * d) * inv_l2;  // 1
      const double sx = 2.0 * d * cx * inv_l2, sy = 2.0 * d * cy * inv_l2;
      // Keep every factor finite and normal (else fall back to the direct form).
      if (centre < 600.0 && std::abs(sx) < 300.0 && std::abs(sy) < 300.0) {
        const double w0f = norm * std::exp(-centre);
        const double ex = std::exp(sx), ey = std::exp(sy);
        wp[0] = w0f / ex;
        wp[1] = w0f * ex;
        wp[2] = w0f / ey;
        wp[3] = w0f * ey;
        factored = true;
      }
    }
    for (int p = 0; p < 4; ++p) {
      const double dx = qx[p] - nb.x;
      const double dy = qy[p] - nb.y;
      double w, g;
      if (kGaussian && factored) {
        w = wp[p];
        g = -2.0 * inv_l2 * w;
      } else {
        kernel.evaluate(dx * dx + dy * dy, w, g);
      }
      if (strength_source) {
        const double aw = nb.area * w;
        w0[p] += aw;
        wh[p] += aw * nb.h;
        wa[p] += aw * nb.a;
        if (linear_interpolation_) {
          // r_k - q = -(dx, dy)
          w1x[p] -= aw * dx;
          w1y[p] -= aw * dy;
          w2xx[p] += aw * dx * dx;
          w2xy[p] += aw * dx * dy;
          w2yy[p] += aw * dy * dy;
          whx[p] -= aw * nb.h * dx;
          why[p] -= aw * nb.h * dy;
          wax[p] -= aw * nb.a * dx;
          way[p] -= aw * nb.a * dy;
        }
      }
      const double ag = nb.area * g;  // grad_p W = g (p - r_k)
      bx[p * len + j] = ag * dx;
      by[p * len + j] = ag * dy;
      if constexpr (kCorrected) {
        mxx[p] += rx * ag * dx;
        mxy[p] += rx * ag * dy;
        myx[p] += ry * ag * dx;
        myy[p] += ry * ag * dy;
      }
    }
  }
  for (int p = 0; p < 4; ++p) {
    double h = w0[p] > 0.0 ? wh[p] / w0[p] : 0.0;
    double a = w0[p] > 0.0 ? wa[p] / w0[p] : 0.0;
    if (linear_interpolation_ && w0[p] > 0.0) {
      // Linearly corrected weights psi_k = a_k W_k (c0 + c1 . (r_k - q)) with sum psi_k = 1 and
      // sum psi_k (r_k - q) = 0 (Liu et al. 1995), so that linear h and A are reproduced exactly:
      // c1 = -c0 M2^-1 m1, c0 = 1 / (m0 - m1 . M2^-1 m1). Kept within the range of the
      // contributing values, so that a one-sided stencil at a coast cannot invent strength.
      Eigen::Matrix2d m2;
      m2 << w2xx[p], w2xy[p], w2xy[p], w2yy[p];
      Eigen::Matrix2d m2_inverse;
      if (invertMomentMatrix(m2, m2_inverse)) {
        const Eigen::Vector2d m1(w1x[p], w1y[p]);
        const Eigen::Vector2d c = m2_inverse * m1;
        const double denominator = w0[p] - m1.dot(c);
        if (denominator > 1e-12 * w0[p]) {
          h = (wh[p] - c.dot(Eigen::Vector2d(whx[p], why[p]))) / denominator;
          a = (wa[p] - c.dot(Eigen::Vector2d(wax[p], way[p]))) / denominator;
          h = std::clamp(h, h_min, h_max);
          a = std::clamp(a, a_min, a_max);
        }
      }
    }
    h_at[p] = h;
    a_at[p] = std::min(1.0, a);
    if constexpr (kCorrected) {
      Eigen::Matrix2d m;
      m << mxx[p], mxy[p], myx[p], myy[p];
      Eigen::Matrix2d mi;
      if (invertMomentMatrix(m, mi)) {
        // G = B M^-1: each weight vector b becomes M^-T b.
        double* bxp = bx + p * len;
        double* byp = by + p * len;
        for (std::size_t j = 0; j < len; ++j) {
          const double x = bxp[j], y = byp[j];
          bxp[j] = x * mi(0, 0) + y * mi(1, 0);
          byp[j] = x * mi(0, 1) + y * mi(1, 1);
        }
      }
    }
  }
}

void MomentumEquation::stressPointWeightsDispatch(std::size_t i, double d, double* bx, double* by,
                                                  double h_at[4], double a_at[4]) const {
  if (kernel_.type() == KernelType::kGaussian) {
    if (corrected_gradient_) {
      stressPointWeights<true, true>(i, d, bx, by, h_at, a_at);
    } else {
      stressPointWeights<false, true>(i, d, bx, by, h_at, a_at);
    }
  } else if (corrected_gradient_) {
    stressPointWeights<true, false>(i, d, bx, by, h_at, a_at);
  } else {
    stressPointWeights<false, false>(i, d, bx, by, h_at, a_at);
  }
}

void MomentumEquation::stressPointGradients(std::size_t i, const double* bx, const double* by,
                                            Eigen::Matrix2d grad[4]) const {
  stressPointVelocityGradients(
      neighbours_->of(i), packed_[i].u, packed_[i].v, bx, by,
      [this](std::int32_t k) {
        return std::pair{packed_[k].u, packed_[k].v};
      },
      grad);
}

void MomentumEquation::packParticles() {
  const std::size_t total = px_.size();
  packed_.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    packed_[k] = {px_[k], py_[k], pu_[k], pv_[k], parea_[k], ph_[k], pa_[k], 0.0};
  }
}

void MomentumEquation::sampleForcing(double t) {
  const bool refresh_wind = !(wind_cached_ && wind_.isSteady());
  const bool refresh_current = !(current_cached_ && current_.isSteady());
  auto sample = [&](const VectorField& field, std::vector<double>& fu, std::vector<double>& fv) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
    auto at = [&](std::ptrdiff_t ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Eigen::Vector2d value = field.at(px_[i], py_[i], t);
      fu[i] = value.x();
      fv[i] = value.y();
    };
    // Fields that may not be sampled from several threads (PROJ contexts) are sampled serially.
    if (field.isThreadSafe()) {
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
      for (std::ptrdiff_t ii = 0; ii < n; ++ii) at(ii);
    } else {
      for (std::ptrdiff_t ii = 0; ii < n; ++ii) at(ii);
    }
  };
  if (refresh_wind) sample(wind_, wind_u_, wind_v_);
  if (refresh_current) sample(current_, current_u_, current_v_);
  wind_cached_ = true;
  current_cached_ = true;
}

void MomentumEquation::velocityIndependentForces(double t, const double* y, std::span<double> fx,
                                                 std::span<double> fy) {
  loadPositions(y);
  if (coast_) coast_->update(y);
  sampleForcing(t);
  const bool tilt = physics_.sea_surface_tilt == "geostrophic";
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    Eigen::Vector2d force =
        airStress({wind_u_[i], wind_v_[i]}, pa_[i]) + coastForce(i) + freeEdgeForce(i);
    // -m g grad H = m f k x U_w
    if (tilt) force += mass_[i] * coriolis_[i] * perp({current_u_[i], current_v_[i]});
    fx[i] = force.x();
    fy[i] = force.y();
  }
}

void MomentumEquation::buildStressPointOperator(const double* y, StressPointOperator& op) {
  loadPositions(y);
  packParticles();
  fillStressPointOperator(op);
}

void MomentumEquation::fillStressPointOperator(StressPointOperator& op) {
  const NeighbourLists& lists = *neighbours_;
  op.offsets.assign(lists.offsets.begin(), lists.offsets.end());
  const std::size_t total = 4 * static_cast<std::size_t>(lists.offsets[ice_count_]);
  op.bx.resize(total);
  op.by.resize(total);
  op.strength.resize(4 * ice_count_);
  op.offset.resize(ice_count_);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double d = stressOffset(i);
    const std::size_t base = 4 * static_cast<std::size_t>(lists.offsets[i]);
    double h_at[4], a_at[4];
    stressPointWeightsDispatch(i, d, op.bx.data() + base, op.by.data() + base, h_at, a_at);
    for (int p = 0; p < 4; ++p) op.strength[4 * i + p] = rheology_.strength(h_at[p], a_at[p]);
    op.offset[i] = d;
  }
  stress_form_->completeOperator(op, resolvedThreadCount(threads_));
}

void MomentumEquation::evaluate(double t, const double* y, double* dydt) {
  ++evaluations_;
  loadPositions(y);
  if (coast_) coast_->update(y);
  sampleForcing(t);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
  const bool with_stress = rheology_.active();
  const bool tilt = physics_.sea_surface_tilt == "geostrophic";
  // Pack the particles for the neighbour loops: one cache line per neighbour load.
  packParticles();
  // The relaxation at this stage's time and state (velocity_relaxation.h): a tendency r (u* - u).
  const bool relax = relaxation_ != nullptr;
  if (relax) evaluateRelaxation(t, y, relax_rate_, relax_u_, relax_v_);
  if (with_stress) {
    // Every cell's stresses first: a gathering form's force reads its neighbours' stress points.
    fillStressPointOperator(evaluate_operator_);
    evaluate_stress_.resize(4 * ice_count_);
    const StressPointOperator& op = evaluate_operator_;
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const std::size_t base = 4 * static_cast<std::size_t>(op.offsets[i]);
      Eigen::Matrix2d grad[4];
      stressPointGradients(i, op.bx.data() + base, op.by.data() + base, grad);
      for (int p = 0; p < 4; ++p) {
        evaluate_stress_[4 * i + p] = rheology_.stress(grad[p], op.strength[4 * i + p], nullptr);
      }
    }
    stress_fx_.resize(ice_count_);
    stress_fy_.resize(ice_count_);
    stressForces(op, evaluate_stress_, stress_fx_, stress_fy_);
  }

#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Eigen::Vector2d velocity(pu_[i], pv_[i]);
    const Eigen::Vector2d current(current_u_[i], current_v_[i]);
    const double compactness = pa_[i];
    Eigen::Vector2d force = airStress({wind_u_[i], wind_v_[i]}, compactness) +
                            waterStress(current, velocity, compactness) + coastForce(i) +
                            freeEdgeForce(i);  // N/m^2
    if (with_stress) force += Eigen::Vector2d(stress_fx_[i], stress_fy_[i]);
    const double m = mass_[i];
    const double f = coriolis_[i];
    Eigen::Vector2d accel = force / m + f * Eigen::Vector2d(velocity.y(), -velocity.x());
    if (tilt) accel += f * perp(current);  // -g grad H = f k x U_w
    if (relax) {
      accel +=
          relax_rate_[i] * Eigen::Vector2d(relax_u_[i] - velocity.x(), relax_v_[i] - velocity.y());
    }
    Eigen::Vector2d rate_of_position = velocity;
    if (const Wall* w = wall(i); w != nullptr && w->touched()) {
      // On the wall (moving into it or resting on it) the wall takes the motion and the
      // acceleration into it: the projected dynamics of a one-sided contact.
      const Eigen::Vector2d& normal = w->normal;
      const double into = velocity.dot(normal);  // m/s
      if (into >= 0.0) {
        rate_of_position -= into * normal;
        const double pushed = accel.dot(normal);  // m/s^2
        if (pushed > 0.0) accel -= pushed * normal;
      }
    }
    dydt[4 * i] = rate_of_position.x();
    dydt[4 * i + 1] = rate_of_position.y();
    dydt[4 * i + 2] = accel.x();
    dydt[4 * i + 3] = accel.y();
  }
}

void MomentumEquation::stressForces(const StressPointOperator& op,
                                    std::span<const StressTensor> stress, std::span<double> fx,
                                    std::span<double> fy) const {
  stress_form_->forces(op, stress, viscous_stress_, fx, fy, resolvedThreadCount(threads_));
}

void MomentumEquation::evaluateRelaxation(double t, const double* y, std::vector<double>& rate,
                                          std::vector<double>& target_u,
                                          std::vector<double>& target_v) {
  const std::size_t n = ice_count_;
  rate.assign(n, 0.0);
  target_u.assign(n, 0.0);
  target_v.assign(n, 0.0);
  if (relaxation_ == nullptr || n == 0) return;
  loadPositions(y);
  relaxation_->evaluate(
      t, std::span<const double>(px_.data(), n), std::span<const double>(py_.data(), n),
      std::span<const double>(pu_.data(), n), std::span<const double>(pv_.data(), n),
      std::span<const double>(parea_.data(), n), rate, target_u, target_v);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(rate[i] >= 0.0) || !std::isfinite(rate[i]) || !std::isfinite(target_u[i]) ||
        !std::isfinite(target_v[i])) {
      std::ostringstream msg;
      msg << "velocity relaxation at t = " << t << " s: cell " << i << " has rate " << rate[i]
          << " 1/s and target (" << target_u[i] << ", " << target_v[i]
          << ") m/s (a rate must be finite and >= 0, a target finite)";
      throw std::runtime_error(msg.str());
    }
  }
}

void MomentumEquation::setLocalSpacing(std::span<const double> spacing) {
  cell_kernels_.clear();
  cell_offsets_.clear();
  if (spacing.empty()) {
    shareSpacing();
    return;
  }
  cell_offsets_.reserve(spacing.size());
  for (const double s : spacing) {
    cell_offsets_.push_back(stress_offset_fraction_ * s);
    if (adaptive_length_) {
      cell_kernels_.emplace_back(kernel_.type(), kernel_.smoothingLength() * s / initial_spacing_);
    }
  }
  shareSpacing();
}

void MomentumEquation::divergence(const double* y, std::span<double> div) {
  loadPositions(y);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Eigen::Matrix2d grad = velocityGradient(i);
    div[i] = grad(0, 0) + grad(1, 1);
  }
}

}  // namespace seaice
