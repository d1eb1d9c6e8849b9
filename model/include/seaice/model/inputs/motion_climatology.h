#pragma once
// NSIDC-0116 v3 monthly climatology of sea-ice motion on the original 25 km EASE-Grid North
// (Tschudi et al., NSIDC Polar Pathfinder), as shipped in data/nsidc-0116-monthly-climatology/.
//
// Format: per month a file icemotion.grid.monthlyclim.MM.n.v3.bin of 361 x 361 cells, row-major,
// each three little-endian int16 (u, v, n): u and v in 0.1 cm/s along the grid's x and y axes, n a
// count (0: no estimate).
//
// Grid geometry (checked against NSIDC's documentation, see docs/data.md): Lambert azimuthal
// equal-area on a sphere, R = 6371.228 km, "+proj=laea +lat_0=90 +lon_0=0 +R=6371228 +units=m";
// cells 25.067525 km; cell (row 180, column 180) is centred on the pole; column increases with x
// (towards 90 E), row increases downwards, i.e. with -y (the 0 meridian points to the bottom of the
// grid, 180 to the top): x = (column - 180) * cell, y = (180 - row) * cell. u is positive along +x
// (increasing column), v along +y (towards the top, decreasing row); NSIDC states u, v are grid
// components, not east/north. The data confirm it: rotated this way, January ice leaves Fram
// Strait southwards and circles the Beaufort Gyre westwards (see the tests).
//
// Interpolation: bilinear in the grid over the four surrounding cells, using only cells with n > 0
// (weights renormalised); grid components are interpolated, then rotated to east/north at the
// point (well behaved through the pole). No valid neighbour: no value.
//
// Threads: holds a MapProjection (one PROJ context), so one instance per thread.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/projection.h"

namespace seaice {

class MotionClimatology {
 public:
  static constexpr int kGridSize = 361;
  static constexpr int kPoleIndex = 180;
  static constexpr double kCellSize = 25067.525;  // m
  static constexpr const char* kEaseGridNorthCrs =
      "+proj=laea +lat_0=90 +lon_0=0 +R=6371228 +units=m";

  struct Cell {
    std::int16_t u = 0;  // 0.1 cm/s along grid x
    std::int16_t v = 0;  // 0.1 cm/s along grid y
    std::int16_t n = 0;  // count; 0: no estimate
  };

  // Reads all twelve months from directory. Throws std::runtime_error naming the file when one is
  // missing or not 361 * 361 * 6 bytes long.
  explicit MotionClimatology(const std::string& directory);
  static std::string defaultDirectory();  // data/nsidc-0116-monthly-climatology in the source tree

  const Cell& cell(int month, int row, int column) const;  // month 1..12
  // Cell centre in the EASE-Grid plane (m) and in lon/lat.
  Point2 cellCentre(int row, int column) const;  // m
  LonLat cellLonLat(int row, int column) const;

  // Ice velocity at a point, east/north components (m/s); nullopt where no neighbour has data.
  std::optional<Eigen::Vector2d> velocityEastNorth(int month, double lon_deg,
                                                   double lat_deg) const;  // m/s
  // Same in grid components of the EASE plane (m/s).
  std::optional<Eigen::Vector2d> velocityEaseGrid(int month, double lon_deg,
                                                  double lat_deg) const;  // m/s

 private:
  void checkMonth(int month) const;
  MapProjection ease_;
  std::vector<Cell> cells_;  // [month][row][column]
};

}  // namespace seaice
