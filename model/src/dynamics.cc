#include "seaice/model/dynamics.h"

#include <Eigen/Dense>
#include <cmath>

#include "seaice/model/threads.h"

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
      stress_offset_(scene.numerics.stress_point_offset_fraction * scene.numerics.initial_spacing),
      stress_offset_fraction_(scene.numerics.stress_point_offset_fraction),
      initial_spacing_(scene.numerics.initial_spacing),
      adaptive_length_(scene.numerics.adaptive_sph_length),
      rheology_(rheology),
      wind_(wind),
      current_(current) {}

void MomentumEquation::setCells(const IceCells& cells, const CoastCells& coast,
                                const NeighbourLists& neighbours,
                                std::span<const double> coriolis) {
  ice_count_ = cells.size();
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

Eigen::Vector2d MomentumEquation::waterStress(const Eigen::Vector2d& current,
                                              const Eigen::Vector2d& velocity,
                                              double compactness) const {
  const Eigen::Vector2d relative = current - velocity;
  const double scale = physics_.water_density * physics_.water_drag_coefficient * relative.norm() *
                       (physics_.stresses_scaled_by_compactness ? compactness : 1.0);
  const double c = std::cos(physics_.water_turning_angle),
               s = std::sin(physics_.water_turning_angle);
  return scale * (c * relative + s * perp(relative));
}

// SPH velocity gradient at (px, py) in difference form about cell i's own velocity (paper eq. 5),
// together with the Shepard-interpolated thickness and compactness there.
Eigen::Matrix2d MomentumEquation::velocityGradient(std::size_t i, double px, double py,
                                                   double& h_at, double& a_at) const {
  const auto list = neighbours_->of(i);
  const double ui = pu_[i], vi = pv_[i];
  double gxx = 0, gxy = 0, gyx = 0, gyy = 0;  // 1/s
  double mxx = 0, mxy = 0, myx = 0, myy = 0;  // 1, correction matrix
  double wsum = 0, hsum = 0, asum = 0;
  const Kernel& kernel = cellKernel(i);
  for (const std::int32_t k : list) {
    const double dx = px - px_[k];
    const double dy = py - py_[k];
    double w, g;
    kernel.evaluate(dx * dx + dy * dy, w, g);
    const double aw = parea_[k] * w;
    wsum += aw;
    hsum += aw * ph_[k];
    asum += aw * pa_[k];
    const double ag = parea_[k] * g;  // grad_p W = g (p - r_k)
    const double du = pu_[k] - ui, dv = pv_[k] - vi;
    gxx += du * ag * dx;
    gxy += du * ag * dy;
    gyx += dv * ag * dx;
    gyy += dv * ag * dy;
    if (corrected_gradient_) {
      const double rx = px_[k] - px_[i], ry = py_[k] - py_[i];
      mxx += rx * ag * dx;
      mxy += rx * ag * dy;
      myx += ry * ag * dx;
      myy += ry * ag * dy;
    }
  }
  h_at = wsum > 0.0 ? hsum / wsum : 0.0;
  a_at = wsum > 0.0 ? std::min(1.0, asum / wsum) : 0.0;
  Eigen::Matrix2d grad;
  grad << gxx, gxy, gyx, gyy;
  if (corrected_gradient_) {
    Eigen::Matrix2d m;
    m << mxx, mxy, myx, myy;
    const double det = m.determinant();
    if (std::abs(det) > 1e-6) grad = grad * m.inverse();
  }
  return grad;
}

template <bool kCorrected, bool kGaussian>
void MomentumEquation::stressPointGradients(std::size_t i, double d, Eigen::Matrix2d grad[4],
                                            double h_at[4], double a_at[4]) const {
  const auto list = neighbours_->of(i);
  const PackedParticle& self = packed_[i];
  const double ui = self.u, vi = self.v;
  const double qx[4] = {self.x + d, self.x + -d, self.x + 0.0, self.x + 0.0};  // m
  const double qy[4] = {self.y + 0.0, self.y + 0.0, self.y + d, self.y + -d};  // m
  double gxx[4] = {}, gxy[4] = {}, gyx[4] = {}, gyy[4] = {};                   // 1/s
  double mxx[4] = {}, mxy[4] = {}, myx[4] = {}, myy[4] = {};  // 1, correction matrix
  double wsum[4] = {}, hsum[4] = {}, asum[4] = {};
  // Gaussian: the stress point q = r_i + o has |q - r_k|^2 = |r_i - r_k|^2 + 2 o.(r_i - r_k) + d^2,
  // so W(q) = W0 exp(-/+ 2 d (x_i - x_k) / L^2) for o = (+-d, 0) (same in y) with
  // W0 = norm exp(-(|r_i - r_k|^2 + d^2) / L^2): three exponentials and two divisions instead of
  // four exponentials; equal to the direct form to rounding (a few ulp).
  const Kernel& kernel = cellKernel(i);
  const double inv_l = 1.0 / kernel.smoothingLength();  // 1/m
  const double inv_l2 = inv_l * inv_l;                  // 1/m^2
  const double norm = kernel.value(0.0);                // 1/m^2, W(0)
  for (const std::int32_t k : list) {
    const PackedParticle& nb = packed_[k];
    const double du = nb.u - ui, dv = nb.v - vi;
    const double rx = nb.x - self.x, ry = nb.y - self.y;
    double wp[4];
    bool factored = false;
    if constexpr (kGaussian) {
      const double cx = self.x - nb.x, cy = self.y - nb.y;         // m
      const double centre = (cx * cx + cy * cy + d * d) * inv_l2;  // 1
      const double sx = 2.0 * d * cx * inv_l2, sy = 2.0 * d * cy * inv_l2;
      // Keep every factor finite and normal (else fall back to the direct form).
      if (centre < 600.0 && std::abs(sx) < 300.0 && std::abs(sy) < 300.0) {
        const double w0 = norm * std::exp(-centre);
        const double ex = std::exp(sx), ey = std::exp(sy);
        wp[0] = w0 / ex;
        wp[1] = w0 * ex;
        wp[2] = w0 / ey;
        wp[3] = w0 * ey;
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
      const double aw = nb.area * w;
      wsum[p] += aw;
      hsum[p] += aw * nb.h;
      asum[p] += aw * nb.a;
      const double ag = nb.area * g;  // grad_p W = g (p - r_k)
      gxx[p] += du * ag * dx;
      gxy[p] += du * ag * dy;
      gyx[p] += dv * ag * dx;
      gyy[p] += dv * ag * dy;
      if constexpr (kCorrected) {
        mxx[p] += rx * ag * dx;
        mxy[p] += rx * ag * dy;
        myx[p] += ry * ag * dx;
        myy[p] += ry * ag * dy;
      }
    }
  }
  for (int p = 0; p < 4; ++p) {
    h_at[p] = wsum[p] > 0.0 ? hsum[p] / wsum[p] : 0.0;
    a_at[p] = wsum[p] > 0.0 ? std::min(1.0, asum[p] / wsum[p]) : 0.0;
    grad[p] << gxx[p], gxy[p], gyx[p], gyy[p];
    if constexpr (kCorrected) {
      Eigen::Matrix2d m;
      m << mxx[p], mxy[p], myx[p], myy[p];
      const double det = m.determinant();
      if (std::abs(det) > 1e-6) grad[p] = grad[p] * m.inverse();
    }
  }
}

void MomentumEquation::evaluate(double t, const double* y, double* dydt) {
  ++evaluations_;
  loadPositions(y);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
  bool refresh_wind = !(wind_cached_ && wind_.isSteady());
  bool refresh_current = !(current_cached_ && current_.isSteady());
  // Fields that may not be sampled from several threads (PROJ contexts) are sampled here, serially.
  auto sample_serially = [&](const VectorField& field, std::vector<double>& fu,
                             std::vector<double>& fv) {
    for (std::size_t i = 0; i < ice_count_; ++i) {
      const Eigen::Vector2d value = field.at(px_[i], py_[i], t);
      fu[i] = value.x();
      fv[i] = value.y();
    }
  };
  if (refresh_wind && !wind_.isThreadSafe()) {
    sample_serially(wind_, wind_u_, wind_v_);
    refresh_wind = false;
  }
  if (refresh_current && !current_.isThreadSafe()) {
    sample_serially(current_, current_u_, current_v_);
    refresh_current = false;
  }
  const bool with_stress = rheology_.active();
  const bool tilt = physics_.sea_surface_tilt == "geostrophic";
  const bool gaussian = kernel_.type() == KernelType::kGaussian;
  // Pack the particles for the neighbour loops: one cache line per neighbour load.
  const std::size_t total = px_.size();
  packed_.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    packed_[k] = {px_[k], py_[k], pu_[k], pv_[k], parea_[k], ph_[k], pa_[k], 0.0};
  }

#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double x = px_[i], yy = py_[i];
    const Eigen::Vector2d velocity(pu_[i], pv_[i]);
    if (refresh_wind) {
      const Eigen::Vector2d w = wind_.at(x, yy, t);
      wind_u_[i] = w.x();
      wind_v_[i] = w.y();
    }
    if (refresh_current) {
      const Eigen::Vector2d c = current_.at(x, yy, t);
      current_u_[i] = c.x();
      current_v_[i] = c.y();
    }
    const Eigen::Vector2d current(current_u_[i], current_v_[i]);
    const double compactness = pa_[i];
    Eigen::Vector2d force = airStress({wind_u_[i], wind_v_[i]}, compactness) +
                            waterStress(current, velocity, compactness);  // N/m^2

    if (with_stress) {
      // Stress at the four points (+d, 0), (-d, 0), (0, +d), (0, -d) (paper: "Stress gradients"),
      // d a quarter of the cell's local initial spacing.
      const double d = cell_offsets_.empty() ? stress_offset_ : cell_offsets_[i];
      StressTensor s[4];
      Eigen::Matrix2d grad[4];
      double h_at[4], a_at[4];
      if (gaussian) {
        if (corrected_gradient_) {
          stressPointGradients<true, true>(i, d, grad, h_at, a_at);
        } else {
          stressPointGradients<false, true>(i, d, grad, h_at, a_at);
        }
      } else if (corrected_gradient_) {
        stressPointGradients<true, false>(i, d, grad, h_at, a_at);
      } else {
        stressPointGradients<false, false>(i, d, grad, h_at, a_at);
      }
      for (int p = 0; p < 4; ++p) {
        s[p] = rheology_.stress(grad[p], rheology_.strength(h_at[p], a_at[p]));
      }
      const double inv2d = 0.5 / d;
      force.x() += (s[0].xx - s[1].xx) * inv2d + (s[2].xy - s[3].xy) * inv2d;
      force.y() += (s[0].xy - s[1].xy) * inv2d + (s[2].yy - s[3].yy) * inv2d;
    }

    // Repulsive coastal force from the nearest coastal cell among the neighbours: magnitude
    // F_coast exp(-r / L_coast), directed away from it.
    if (physics_.coastal_force > 0.0 && has_coast_[i]) {
      double best = std::numeric_limits<double>::infinity();
      std::int32_t nearest = -1;
      for (const std::int32_t k : neighbours_->of(i)) {
        if (static_cast<std::size_t>(k) < ice_count_) continue;
        const double r2 = (px_[k] - x) * (px_[k] - x) + (py_[k] - yy) * (py_[k] - yy);
        if (r2 < best) {
          best = r2;
          nearest = k;
        }
      }
      if (nearest >= 0 && best > 0.0) {
        const double r = std::sqrt(best);
        const double magnitude =
            physics_.coastal_force * std::exp(-r / physics_.coastal_force_length);
        force.x() += magnitude * (x - px_[nearest]) / r;
        force.y() += magnitude * (yy - py_[nearest]) / r;
      }
    }

    const double m = mass_[i];
    const double f = coriolis_[i];
    Eigen::Vector2d accel = force / m + f * Eigen::Vector2d(velocity.y(), -velocity.x());
    if (tilt) accel += f * perp(current);  // -g grad H = f k x U_w
    dydt[4 * i] = velocity.x();
    dydt[4 * i + 1] = velocity.y();
    dydt[4 * i + 2] = accel.x();
    dydt[4 * i + 3] = accel.y();
  }
  wind_cached_ = true;
  current_cached_ = true;
}

void MomentumEquation::setLocalSpacing(std::span<const double> spacing) {
  cell_kernels_.clear();
  cell_offsets_.clear();
  if (spacing.empty()) return;
  cell_offsets_.reserve(spacing.size());
  for (const double s : spacing) {
    cell_offsets_.push_back(stress_offset_fraction_ * s);
    if (adaptive_length_) {
      cell_kernels_.emplace_back(kernel_.type(), kernel_.smoothingLength() * s / initial_spacing_);
    }
  }
}

void MomentumEquation::divergence(const double* y, std::span<double> div) {
  loadPositions(y);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ice_count_);
#pragma omp parallel for schedule(static) num_threads(resolvedThreadCount(threads_))
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    double h_at, a_at;
    const Eigen::Matrix2d grad = velocityGradient(i, px_[i], py_[i], h_at, a_at);
    div[i] = grad(0, 0) + grad(1, 1);
  }
}

}  // namespace seaice
