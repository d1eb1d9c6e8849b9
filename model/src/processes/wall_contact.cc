// The walls as contacts of the momentum equation (dynamics.h, numerics.wall_contact_fraction):
// each cell's nearest wall from the coastal cells in its list, and the projection that stops a
// cell's motion into a wall it touches. The solvers impose the contact: mEVP in its per-cell
// velocity update (mevp_stress_solver.cc), the explicit solver through evaluate() and stopAtWalls().
#include <algorithm>
#include <cmath>
#include <limits>

#include "seaice/model/processes/dynamics.h"

namespace seaice {

void MomentumEquation::updateWallContacts(const double* y) {
  if (!(wall_contact_fraction_ > 0.0)) return;
  wall_seen_.assign(ice_count_, 0);
  wall_nx_.assign(ice_count_, 0.0);
  wall_ny_.assign(ice_count_, 0.0);
  wall_gap_.assign(ice_count_, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < ice_count_; ++i) {
    if (!has_coast_[i]) continue;
    const double x = y[4 * i], yy = y[4 * i + 1];
    // The coastal cells of the list, weighted by 1/r^2: their weighted mean and the direction of
    // their weighted spread (the wall's tangent where they lie on a line).
    double sw = 0.0, mx = 0.0, my = 0.0, sx = 0.0, sy = 0.0;  // weights (1/m^2), first moments
    for (const std::int32_t k : neighbours_->of(i)) {
      if (static_cast<std::size_t>(k) < ice_count_) continue;
      const double ex = px_[k] - x, ey = py_[k] - yy;
      const double r2 = ex * ex + ey * ey;
      if (!(r2 > 0.0)) continue;
      const double w = 1.0 / r2;
      sw += w;
      mx += w * ex;
      my += w * ey;
      sx += w * ex / std::sqrt(r2);
      sy += w * ey / std::sqrt(r2);
    }
    if (!(sw > 0.0)) continue;
    mx /= sw;
    my /= sw;
    double cxx = 0.0, cxy = 0.0, cyy = 0.0;  // m^2, weighted covariance about the mean
    for (const std::int32_t k : neighbours_->of(i)) {
      if (static_cast<std::size_t>(k) < ice_count_) continue;
      const double ex = px_[k] - x, ey = py_[k] - yy;
      const double r2 = ex * ex + ey * ey;
      if (!(r2 > 0.0)) continue;
      const double w = 1.0 / r2 / sw;
      cxx += w * (ex - mx) * (ex - mx);
      cxy += w * (ex - mx) * (ey - my);
      cyy += w * (ey - my) * (ey - my);
    }
    const double half_difference = 0.5 * (cxx - cyy);
    const double radius = std::hypot(half_difference, cxy);
    const double mean_spread = 0.5 * (cxx + cyy);
    double nx, ny;
    if (radius > 0.5 * mean_spread && mean_spread > 0.0) {
      // Elongated (smallest eigenvalue below a third of the largest): a coast line, whose normal
      // is exact for a straight coast wherever the cell is along it, turned toward the coast.
      const double angle = 0.5 * std::atan2(cxy, half_difference);  // rad, of the tangent
      nx = -std::sin(angle);
      ny = std::cos(angle);
      if (nx * mx + ny * my < 0.0) {
        nx = -nx;
        ny = -ny;
      }
    } else {
      // A corner or a single coastal cell: the weighted sum of the unit vectors toward them.
      const double norm = std::hypot(sx, sy);
      if (!(norm > 0.0)) continue;
      nx = sx / norm;
      ny = sy / norm;
    }
    double distance = std::numeric_limits<double>::infinity();  // m
    for (const std::int32_t k : neighbours_->of(i)) {
      if (static_cast<std::size_t>(k) < ice_count_) continue;
      const double along = (px_[k] - x) * nx + (py_[k] - yy) * ny;
      if (along > 0.0) distance = std::min(distance, along);
    }
    if (!std::isfinite(distance)) continue;
    const double spacing = stressOffset(i) / stress_offset_fraction_;  // m
    wall_seen_[i] = 1;
    wall_nx_[i] = nx;
    wall_ny_[i] = ny;
    wall_gap_[i] = distance - wall_contact_fraction_ * spacing;
  }
}

std::size_t MomentumEquation::stopAtWalls(double* y) {
  if (!(wall_contact_fraction_ > 0.0)) return 0;
  updateWallContacts(y);
  std::size_t stopped = 0;
  for (std::size_t i = 0; i < ice_count_; ++i) {
    if (!touchesWall(i)) continue;
    const double into = y[4 * i + 2] * wall_nx_[i] + y[4 * i + 3] * wall_ny_[i];  // m/s
    if (into > 0.0) {
      y[4 * i + 2] -= into * wall_nx_[i];
      y[4 * i + 3] -= into * wall_ny_[i];
      ++stopped;
    }
  }
  return stopped;
}

}  // namespace seaice
