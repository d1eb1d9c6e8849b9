#pragma once
// The free edge of the ice (`numerics.free_edge_pressure`; absent when false): the pressure P/2 of
// a cell has no counterpart across its Voronoi face on open water, so the cell is pushed outward by
// P/2 S / a, S the face's outward normal times its length and a the cell's area (docs/physics.md,
// the free edge). The force is velocity-independent: both solvers add it with the wind.
//
// Why: the finite-volume view of the pressure force on a cell is -(1/a) sum over its faces of
// pi n l with pi = P/2. The stress-point differences take pi on every face from the ice around it,
// and so, at an ice edge, from ice that is not there (the interpolation extrapolates or clamps). On
// the open-water face pi is 0 (Hibler 1979: P -> 0 at the edge), which adds +pi_i S / a.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "seaice/model/geometry/geometry.h"

namespace seaice {

class FreeEdge {
 public:
  // Each ice cell's face on open water (outward normal x length, m; voronoi.h), after every
  // tessellation; empty: none yet (no force). Throws std::invalid_argument for a count other than
  // `ice_count`.
  void setOpenWaterFaces(std::span<const Point2> faces, std::size_t ice_count);
  void clear();  // the faces belonged to the previous particle set
  // The force (N/m^2) on ice cell i of strength P (N/m) and area a (m^2).
  Eigen::Vector2d force(std::size_t i, double strength, double area) const {
    if (face_x_.empty()) return Eigen::Vector2d::Zero();
    const double sx = face_x_[i], sy = face_y_[i];  // m
    if (sx == 0.0 && sy == 0.0) return Eigen::Vector2d::Zero();
    const double half_strength = 0.5 * strength;  // N/m
    return {half_strength * sx / area, half_strength * sy / area};
  }

 private:
  std::vector<double> face_x_, face_y_;  // m, per ice cell
};

}  // namespace seaice
