#pragma once
// PIOMAS monthly mean effective ice thickness (Zhang and Rothrock 2003), the 1993 file heff.H1993
// with its curvilinear grid (latgrid.dat, longrid.dat), as shipped in data/piomas-1993/.
//
// Format: 12 months x 120 x 360 little-endian float32, effective thickness (ice volume per unit
// area, m), month-major then row-major; the grid files hold 43200 whitespace-separated degrees
// each. A file of any other size is refused.
//
// Interpolation to an arbitrary point: the grid is curvilinear, so the cells with ice (h > 0) of
// each month are put in a kd-tree in the model plane and the thickness at a point is the
// inverse-distance-weighted (power 2) mean of the `neighbour_count` nearest ice cells. Land and
// open water are both 0 in the file and cannot be told apart, so zero cells are ignored as
// neighbours; instead a point whose nearest ice cell is farther than `open_water_distance` is open
// water (thickness 0). A point within 1 m of a cell centre gets that cell's value.
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/projection.h"

namespace seaice {

struct PiomasOptions {
  int neighbour_count = 4;              // ice cells in the inverse-distance mean
  double open_water_distance = 60.0e3;  // m; PIOMAS cells are about 20-40 km across
  bool IsValid(std::string* error) const;
};

class PiomasThickness {
 public:
  static constexpr int kMonths = 12;
  static constexpr int kRows = 120;
  static constexpr int kColumns = 360;

  // directory holds heff.H1993, latgrid.dat and longrid.dat. Throws std::runtime_error naming the
  // file for a missing, short or malformed file, std::invalid_argument for invalid options.
  PiomasThickness(const std::string& directory, const MapProjection& projection,
                  PiomasOptions options = {});
  ~PiomasThickness();
  PiomasThickness(PiomasThickness&&) noexcept;
  PiomasThickness& operator=(PiomasThickness&&) noexcept;

  // The default folder in the source tree (data/piomas-1993).
  static std::string defaultDirectory();

  // Raw grid access, month 1..12.
  double cellThickness(int month, int row, int column) const;  // m
  double cellLatitude(int row, int column) const;              // degrees
  double cellLongitude(int row, int column) const;             // degrees
  const Point2& cellPosition(int row, int column) const;       // m, model plane

  // Mean over all 43200 cells, zeros included (the README's sanity figure).
  double gridMean(int month) const;     // m
  double gridMaximum(int month) const;  // m

  // Thickness at a point for a month (see the header comment for the method).
  double thicknessAt(int month, const Point2& xy /* m */) const;        // m
  double thicknessAt(int month, double lon_deg, double lat_deg) const;  // m

 private:
  struct MonthTree;
  size_t index(int row, int column) const;
  void checkMonth(int month) const;
  PiomasOptions options_;
  MapProjection projection_;
  std::vector<float> thickness_;              // m, [month][row][column]
  std::vector<double> latitude_, longitude_;  // degrees
  std::vector<Point2> position_;              // m
  std::vector<std::unique_ptr<MonthTree>> trees_;
};

}  // namespace seaice
