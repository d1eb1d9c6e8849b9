#include "seaice/model/inputs/piomas.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "seaice/model/numerics/neighbours.h"

namespace seaice {

static_assert(std::endian::native == std::endian::little,
              "PIOMAS reader assumes a little-endian host (the file is little-endian float32)");

struct PiomasThickness::MonthTree {
  std::vector<size_t> cell;  // search index -> grid index
  std::vector<double> x, y;  // m, the ice-covered grid cells' centres
  NeighbourSearch search;    // over (x, y): ties by index, so lookups are deterministic
  MonthTree(std::vector<size_t> cells, std::vector<double> xs, std::vector<double> ys)
      : cell(std::move(cells)), x(std::move(xs)), y(std::move(ys)), search(x, y) {}
};

bool PiomasOptions::IsValid(std::string* error) const {
  if (neighbour_count < 1) {
    if (error) *error = "PiomasOptions.neighbour_count must be >= 1";
    return false;
  }
  if (!(open_water_distance > 0.0)) {
    if (error) *error = "PiomasOptions.open_water_distance must be > 0 m";
    return false;
  }
  return true;
}

namespace {

std::vector<double> readGridFile(const std::string& path, size_t expected) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("PIOMAS: cannot open grid file " + path);
  std::vector<double> values;
  values.reserve(expected);
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(value)) {
      throw std::runtime_error("PIOMAS: grid file " + path + ": value " +
                               std::to_string(values.size() + 1) + " is not a number: '" + token +
                               "'");
    }
    values.push_back(value);
  }
  if (values.size() != expected) {
    throw std::runtime_error("PIOMAS: grid file " + path + " holds " +
                             std::to_string(values.size()) + " values, expected " +
                             std::to_string(expected));
  }
  return values;
}

}  // namespace

PiomasThickness::PiomasThickness(const std::string& directory, const MapProjection& projection,
                                 PiomasOptions options)
    : options_(options), projection_(projection) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  const size_t cells = static_cast<size_t>(kRows) * kColumns;
  const std::string heff_path = directory + "/heff.H1993";
  {
    std::ifstream in(heff_path, std::ios::binary | std::ios::ate);
    if (!in) throw std::runtime_error("PIOMAS: cannot open " + heff_path);
    const auto size = static_cast<size_t>(in.tellg());
    const size_t expected = cells * kMonths * sizeof(float);
    if (size != expected) {
      throw std::runtime_error("PIOMAS: " + heff_path + " has " + std::to_string(size) +
                               " bytes, expected " + std::to_string(expected) +
                               " (12 x 120 x 360 float32); truncated or not a PIOMAS file");
    }
    in.seekg(0);
    thickness_.resize(cells * kMonths);
    in.read(reinterpret_cast<char*>(thickness_.data()), static_cast<std::streamsize>(expected));
    if (!in) throw std::runtime_error("PIOMAS: read error in " + heff_path);
  }
  for (size_t i = 0; i < thickness_.size(); ++i) {
    if (!std::isfinite(thickness_[i]) || thickness_[i] < 0.0f || thickness_[i] > 100.0f) {
      throw std::runtime_error("PIOMAS: " + heff_path + ": implausible thickness " +
                               std::to_string(thickness_[i]) + " m at value " + std::to_string(i));
    }
  }
  latitude_ = readGridFile(directory + "/latgrid.dat", cells);
  longitude_ = readGridFile(directory + "/longrid.dat", cells);
  std::vector<LonLat> lon_lat(cells);
  for (size_t i = 0; i < cells; ++i) lon_lat[i] = {longitude_[i], latitude_[i]};
  position_ = projection_.forward(lon_lat);

  for (int month = 1; month <= kMonths; ++month) {
    std::vector<size_t> ice_cells;
    std::vector<double> xs, ys;
    for (size_t i = 0; i < cells; ++i) {
      if (thickness_[(month - 1) * cells + i] > 0.0f) {
        ice_cells.push_back(i);
        xs.push_back(position_[i].x());
        ys.push_back(position_[i].y());
      }
    }
    trees_.push_back(
        std::make_unique<MonthTree>(std::move(ice_cells), std::move(xs), std::move(ys)));
  }
}

PiomasThickness::~PiomasThickness() = default;
PiomasThickness::PiomasThickness(PiomasThickness&&) noexcept = default;
PiomasThickness& PiomasThickness::operator=(PiomasThickness&&) noexcept = default;

std::string PiomasThickness::defaultDirectory() {
  return std::string(SEAICE_SOURCE_DIR) + "/data/piomas-1993";
}

size_t PiomasThickness::index(int row, int column) const {
  if (row < 0 || row >= kRows || column < 0 || column >= kColumns) {
    throw std::out_of_range("PIOMAS: cell (" + std::to_string(row) + ", " + std::to_string(column) +
                            ") outside the 120 x 360 grid");
  }
  return static_cast<size_t>(row) * kColumns + column;
}

void PiomasThickness::checkMonth(int month) const {
  if (month < 1 || month > kMonths) {
    throw std::out_of_range("PIOMAS: month " + std::to_string(month) + " outside 1..12");
  }
}

double PiomasThickness::cellThickness(int month, int row, int column) const {
  checkMonth(month);
  return thickness_[(month - 1) * static_cast<size_t>(kRows) * kColumns + index(row, column)];
}
double PiomasThickness::cellLatitude(int row, int column) const {
  return latitude_[index(row, column)];
}
double PiomasThickness::cellLongitude(int row, int column) const {
  return longitude_[index(row, column)];
}
const Point2& PiomasThickness::cellPosition(int row, int column) const {
  return position_[index(row, column)];
}

double PiomasThickness::gridMean(int month) const {
  checkMonth(month);
  const size_t cells = static_cast<size_t>(kRows) * kColumns;
  double sum = 0.0;
  for (size_t i = 0; i < cells; ++i) sum += thickness_[(month - 1) * cells + i];
  return sum / static_cast<double>(cells);
}

double PiomasThickness::gridMaximum(int month) const {
  checkMonth(month);
  const size_t cells = static_cast<size_t>(kRows) * kColumns;
  const auto begin = thickness_.begin() + static_cast<std::ptrdiff_t>((month - 1) * cells);
  return *std::max_element(begin, begin + static_cast<std::ptrdiff_t>(cells));
}

double PiomasThickness::thicknessAt(int month, const Point2& xy) const {
  checkMonth(month);
  const MonthTree& month_tree = *trees_[month - 1];
  if (month_tree.search.size() == 0) return 0.0;
  const std::vector<std::int32_t> found =
      month_tree.search.nearest(xy.x(), xy.y(), options_.neighbour_count);
  std::vector<double> squared(found.size());  // m^2
  for (size_t k = 0; k < found.size(); ++k) {
    const double dx = month_tree.x[found[k]] - xy.x(), dy = month_tree.y[found[k]] - xy.y();
    squared[k] = dx * dx + dy * dy;
  }
  if (found.empty() || std::sqrt(squared[0]) > options_.open_water_distance) return 0.0;
  const size_t cells = static_cast<size_t>(kRows) * kColumns;
  const float* month_values = thickness_.data() + (month - 1) * cells;
  if (squared[0] < 1.0) return month_values[month_tree.cell[found[0]]];  // within 1 m of a centre
  double weighted = 0.0, weights = 0.0;
  for (size_t k = 0; k < found.size(); ++k) {
    const double weight = 1.0 / squared[k];  // 1/m^2, inverse distance squared
    weighted += weight * month_values[month_tree.cell[found[k]]];
    weights += weight;
  }
  return weighted / weights;
}

double PiomasThickness::thicknessAt(int month, double lon_deg, double lat_deg) const {
  return thicknessAt(month, projection_.forward(lon_deg, lat_deg));
}

}  // namespace seaice
