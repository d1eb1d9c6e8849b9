#include "seaice/model/inputs/motion_climatology.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace seaice {

static_assert(std::endian::native == std::endian::little,
              "NSIDC-0116 reader assumes a little-endian host (the files are little-endian int16)");
static_assert(sizeof(MotionClimatology::Cell) == 6, "Cell must match the file's int16 triples");

namespace {
constexpr double kVelocityUnit = 1.0e-3;  // m/s per file unit (0.1 cm/s)
}

MotionClimatology::MotionClimatology(const std::string& directory) : ease_(kEaseGridNorthCrs) {
  const size_t per_month = static_cast<size_t>(kGridSize) * kGridSize;
  cells_.resize(per_month * 12);
  for (int month = 1; month <= 12; ++month) {
    char name[64];
    std::snprintf(name, sizeof(name), "/icemotion.grid.monthlyclim.%02d.n.v3.bin", month);
    const std::string path = directory + name;
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw std::runtime_error("NSIDC-0116: cannot open " + path);
    const auto size = static_cast<size_t>(in.tellg());
    const size_t expected = per_month * sizeof(Cell);
    if (size != expected) {
      throw std::runtime_error("NSIDC-0116: " + path + " has " + std::to_string(size) +
                               " bytes, expected " + std::to_string(expected) +
                               " (361 x 361 x 3 int16)");
    }
    in.seekg(0);
    in.read(reinterpret_cast<char*>(cells_.data() + (month - 1) * per_month),
            static_cast<std::streamsize>(expected));
    if (!in) throw std::runtime_error("NSIDC-0116: read error in " + path);
  }
}

std::string MotionClimatology::defaultDirectory() {
  return std::string(SEAICE_SOURCE_DIR) + "/data/nsidc-0116-monthly-climatology";
}

void MotionClimatology::checkMonth(int month) const {
  if (month < 1 || month > 12) {
    throw std::out_of_range("NSIDC-0116: month " + std::to_string(month) + " outside 1..12");
  }
}

const MotionClimatology::Cell& MotionClimatology::cell(int month, int row, int column) const {
  checkMonth(month);
  if (row < 0 || row >= kGridSize || column < 0 || column >= kGridSize) {
    throw std::out_of_range("NSIDC-0116: cell (" + std::to_string(row) + ", " +
                            std::to_string(column) + ") outside the 361 x 361 grid");
  }
  return cells_[(static_cast<size_t>(month - 1) * kGridSize + row) * kGridSize + column];
}

Point2 MotionClimatology::cellCentre(int row, int column) const {
  return {(column - kPoleIndex) * kCellSize, (kPoleIndex - row) * kCellSize};
}

LonLat MotionClimatology::cellLonLat(int row, int column) const {
  return ease_.inverse(cellCentre(row, column));
}

std::optional<Eigen::Vector2d> MotionClimatology::velocityEaseGrid(int month, double lon_deg,
                                                                   double lat_deg) const {
  checkMonth(month);
  const Point2 xy = ease_.forward(lon_deg, lat_deg);  // m
  const double column = kPoleIndex + xy.x() / kCellSize;
  const double row = kPoleIndex - xy.y() / kCellSize;
  const int column0 = static_cast<int>(std::floor(column));
  const int row0 = static_cast<int>(std::floor(row));
  const double fc = column - column0, fr = row - row0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weights = 0.0;
  for (int dr = 0; dr <= 1; ++dr) {
    for (int dc = 0; dc <= 1; ++dc) {
      const int r = row0 + dr, c = column0 + dc;
      if (r < 0 || r >= kGridSize || c < 0 || c >= kGridSize) continue;
      const double weight = (dr ? fr : 1.0 - fr) * (dc ? fc : 1.0 - fc);
      const Cell& value = cell(month, r, c);
      if (value.n <= 0 || weight <= 0.0) continue;
      sum += weight * Eigen::Vector2d(value.u, value.v);
      weights += weight;
    }
  }
  if (weights <= 0.0) return std::nullopt;
  return Eigen::Vector2d(sum / weights * kVelocityUnit);
}

std::optional<Eigen::Vector2d> MotionClimatology::velocityEastNorth(int month, double lon_deg,
                                                                    double lat_deg) const {
  const auto grid = velocityEaseGrid(month, lon_deg, lat_deg);
  if (!grid) return std::nullopt;
  return ease_.gridToEastNorth(*grid, lon_deg, lat_deg);
}

}  // namespace seaice
