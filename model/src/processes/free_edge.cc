// The free edge of the ice (free_edge.h).
#include "seaice/model/processes/free_edge.h"

#include <stdexcept>
#include <string>

namespace seaice {

void FreeEdge::setOpenWaterFaces(std::span<const Point2> faces, std::size_t ice_count) {
  clear();
  if (faces.empty()) return;
  if (faces.size() != ice_count) {
    throw std::invalid_argument("FreeEdge::setOpenWaterFaces: " + std::to_string(faces.size()) +
                                " faces for " + std::to_string(ice_count) + " ice cells");
  }
  face_x_.resize(ice_count);
  face_y_.resize(ice_count);
  for (std::size_t i = 0; i < ice_count; ++i) {
    face_x_[i] = faces[i].x();
    face_y_[i] = faces[i].y();
  }
}

void FreeEdge::clear() {
  face_x_.clear();
  face_y_.clear();
}

}  // namespace seaice
