// The free-edge condition of the momentum equation (dynamics.h, numerics.free_edge_pressure):
// each cell's Voronoi face on open water, handed over by the model after every tessellation
// (voronoi.h), and the outward push of the cell's pressure across it (docs/physics.md, the free
// edge). The force is velocity-independent, so both solvers add it with the wind.
#include <stdexcept>
#include <string>

#include "seaice/model/processes/dynamics.h"

namespace seaice {

void MomentumEquation::setOpenWaterFaces(std::span<const Point2> faces) {
  open_face_x_.clear();
  open_face_y_.clear();
  if (faces.empty()) return;
  if (faces.size() != ice_count_) {
    throw std::invalid_argument(
        "MomentumEquation::setOpenWaterFaces: " + std::to_string(faces.size()) + " faces for " +
        std::to_string(ice_count_) + " ice cells");
  }
  open_face_x_.resize(ice_count_);
  open_face_y_.resize(ice_count_);
  for (std::size_t i = 0; i < ice_count_; ++i) {
    open_face_x_[i] = faces[i].x();
    open_face_y_[i] = faces[i].y();
  }
}

// The finite-volume view of the pressure force on a cell, -(1/a) sum over its faces of pi n l
// with pi = P/2: the stress-point differences take pi on every face from the ice around it, and
// so, at an ice edge, from ice that is not there (the interpolation extrapolates or clamps). On
// the open-water face pi is 0 (Hibler 1979: P -> 0 at the edge), which adds +pi_i S / a.
Eigen::Vector2d MomentumEquation::freeEdgeForce(std::size_t i) const {
  if (open_face_x_.empty() || !rheology_.active()) return Eigen::Vector2d::Zero();
  const double sx = open_face_x_[i], sy = open_face_y_[i];  // m
  if (sx == 0.0 && sy == 0.0) return Eigen::Vector2d::Zero();
  const double half_strength = 0.5 * rheology_.strength(ph_[i], pa_[i]);  // N/m
  return {half_strength * sx / parea_[i], half_strength * sy / parea_[i]};
}

}  // namespace seaice
