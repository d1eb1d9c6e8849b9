#include "seaice/model/processes/thermodynamics.h"
#include "seaice/model/io/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "seaice/model/scene/named_choice.h"

namespace seaice {
namespace {

constexpr std::array<int, GrowthTable::kMonths> kDaysInMonth = {31, 28, 31, 30, 31, 30,
                                                                31, 31, 30, 31, 30, 31};

// Mid-month times of the 365-day year of the table, s since Jan 1 00:00.
constexpr std::array<double, GrowthTable::kMonths> midMonthTimes() {
  std::array<double, GrowthTable::kMonths> times{};
  int days_before = 0;
  for (int m = 0; m < GrowthTable::kMonths; ++m) {
    times[m] = (days_before + 0.5 * kDaysInMonth[m]) * GrowthTable::kSecondsPerDay;
    days_before += kDaysInMonth[m];
  }
  return times;
}
constexpr std::array<double, GrowthTable::kMonths> kMidMonthTimes = midMonthTimes();

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(trimWhitespace(cell));
  // getline drops a trailing empty cell ("1,2,"): keep it so the column count is honest.
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

// Parses a finite number filling the whole cell; names the column and the defect otherwise.
double parseNumber(const std::string& cell, const std::string& path, int line,
                   const std::string& column) {
  if (cell.empty()) fail(path, line, "empty cell in column " + column);
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) {
    fail(path, line, "non-numeric cell '" + cell + "' in column " + column);
  }
  if (std::isnan(value)) fail(path, line, "NaN in column " + column);
  if (!std::isfinite(value)) fail(path, line, "infinite value '" + cell + "' in column " + column);
  return value;
}

std::string describeLevel(std::size_t index) { return "thickness level " + std::to_string(index); }

}  // namespace

// ------------------------------------------------------------------------------------------------
// GrowthTable

GrowthTable::GrowthTable(std::vector<double> thickness_levels,
                         std::array<std::vector<double>, kMonths> rates)
    : levels_(std::move(thickness_levels)), rates_(std::move(rates)) {
  std::string error;
  if (!IsValid(&error)) throw std::invalid_argument("GrowthTable: " + error);
}

bool GrowthTable::IsValid(std::string* error) const {
  auto reject = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (levels_.size() < 2) {
    return reject("thickness_levels needs at least 2 levels (open water 0 m and one ice level)");
  }
  if (levels_.front() != 0.0) return reject("thickness_levels[0] must be 0 m (open water)");
  for (std::size_t i = 1; i < levels_.size(); ++i) {
    if (!std::isfinite(levels_[i]) || !(levels_[i] > levels_[i - 1])) {
      return reject("thickness_levels must be finite and strictly increasing (" + describeLevel(i) +
                    ")");
    }
  }
  for (int month = 0; month < kMonths; ++month) {
    const auto& row = rates_[month];
    if (row.size() != levels_.size()) {
      return reject("rates[" + std::to_string(month) + "] has " + std::to_string(row.size()) +
                    " values for " + std::to_string(levels_.size()) + " thickness levels");
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!std::isfinite(row[i])) {
        return reject("rates[" + std::to_string(month) + "][" + std::to_string(i) +
                      "] is not finite");
      }
    }
  }
  return true;
}

GrowthTable GrowthTable::constant(double rate) {
  std::array<std::vector<double>, kMonths> rates;
  rates.fill({rate, rate});
  return GrowthTable({0.0, 1.0}, rates);
}

GrowthTable GrowthTable::fromFile(const std::string& path) {
  std::ifstream input(path);
  if (!input) throw std::runtime_error(path + ": cannot open growth-rate table");

  std::vector<double> levels;                      // m
  std::array<std::vector<double>, kMonths> rates;  // m/s
  std::array<int, kMonths> month_line{};           // line of each month's row, 0 = not seen
  bool have_header = false;
  std::vector<std::string> header_cells;  // the header row's text, for error messages
  std::string raw;
  int line_number = 0;
  while (std::getline(input, raw)) {
    ++line_number;
    const std::string line = trimWhitespace(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string> cells = splitCells(line);
    if (!have_header) {
      std::string first = cells.front();
      std::transform(first.begin(), first.end(), first.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (first != "month") {
        fail(path, line_number,
             "header row must start with 'month', found '" + cells.front() + "'");
      }
      if (cells.size() < 3) {
        fail(path, line_number,
             "header row needs at least 2 thickness levels (0 m open water and one ice level)");
      }
      for (std::size_t i = 1; i < cells.size(); ++i) {
        const double level = parseNumber(cells[i], path, line_number, describeLevel(i - 1));
        if (i == 1 && level != 0.0) {
          fail(path, line_number,
               "first thickness level must be 0 m (open water), found " + cells[i]);
        }
        if (i > 1 && !(level > levels.back())) {
          fail(path, line_number,
               "thickness levels must be strictly increasing: " + describeLevel(i - 1) + " = " +
                   cells[i] + " m after " + cells[i - 1] + " m");
        }
        levels.push_back(level);
      }
      header_cells = cells;
      have_header = true;
      continue;
    }
    if (cells.size() != levels.size() + 1) {
      fail(path, line_number,
           "expected " + std::to_string(levels.size() + 1) + " columns (month and " +
               std::to_string(levels.size()) + " rates), found " + std::to_string(cells.size()));
    }
    int month = 0;
    const std::string& month_cell = cells.front();
    const auto [end, status] =
        std::from_chars(month_cell.data(), month_cell.data() + month_cell.size(), month);
    if (status != std::errc() || end != month_cell.data() + month_cell.size()) {
      fail(path, line_number, "month '" + month_cell + "' is not an integer 1..12");
    }
    if (month < 1 || month > kMonths) {
      fail(path, line_number, "month " + month_cell + " out of range 1..12");
    }
    if (month_line[month - 1] != 0) {
      fail(path, line_number,
           "month " + month_cell + " repeated (first on line " +
               std::to_string(month_line[month - 1]) + ")");
    }
    month_line[month - 1] = line_number;
    auto& row = rates[month - 1];
    for (std::size_t i = 1; i < cells.size(); ++i) {
      const double cm_per_day =
          parseNumber(cells[i], path, line_number,
                      "rate at " + describeLevel(i - 1) + " (" + header_cells[i] + " m)");
      row.push_back(cm_per_day * kCentimetresPerDayToMetresPerSecond);
    }
  }
  if (!have_header) fail(path, line_number, "end of file before the header row");
  std::string missing;
  for (int month = 0; month < kMonths; ++month) {
    if (month_line[month] == 0)
      missing += (missing.empty() ? "" : ", ") + std::to_string(month + 1);
  }
  if (!missing.empty()) fail(path, line_number, "end of file with months missing: " + missing);
  return GrowthTable(std::move(levels), std::move(rates));
}

std::string GrowthTable::defaultTablePath() {
  return std::string(SEAICE_SOURCE_DIR) + "/data/growth-table/default_growth_table.csv";
}

GrowthTable GrowthTable::defaultTable(const std::string& path) {
  return fromFile(path.empty() ? defaultTablePath() : path);
}

double GrowthTable::midMonthTime(int month) {
  if (month < 0 || month >= kMonths) {
    throw std::invalid_argument("GrowthTable::midMonthTime: month " + std::to_string(month) +
                                " out of range 0..11");
  }
  return kMidMonthTimes[month];
}

double GrowthTable::monthRate(int month, double thickness) const {
  const auto& row = rates_.at(month);
  if (!(thickness > 0.0)) return row.front();  // also NaN -> open water; callers check inputs
  if (thickness >= levels_.back()) return row.back();  // constant extrapolation
  const auto upper = std::upper_bound(levels_.begin(), levels_.end(), thickness);
  const std::size_t k = static_cast<std::size_t>(upper - levels_.begin());  // levels_[k-1] <= h
  const double weight = (thickness - levels_[k - 1]) / (levels_[k] - levels_[k - 1]);
  return (1.0 - weight) * row[k - 1] + weight * row[k];
}

double GrowthTable::rate(double thickness, double time_of_year) const {
  double t = std::fmod(time_of_year, kYearLength);
  if (t < 0.0) t += kYearLength;
  // Find the mid-months bracketing t; before Jan's or after Dec's mid-month, wrap across the year.
  const auto after = std::upper_bound(kMidMonthTimes.begin(), kMidMonthTimes.end(), t);
  const int lower = after == kMidMonthTimes.begin()
                        ? kMonths - 1
                        : static_cast<int>(after - kMidMonthTimes.begin()) - 1;
  const int upper = (lower + 1) % kMonths;
  double t_lower = kMidMonthTimes[lower];
  double t_upper = kMidMonthTimes[upper];
  if (t < t_lower) t_lower -= kYearLength;  // t in [0, mid-Jan): lower = Dec of the previous year
  if (t_upper <= t_lower) t_upper += kYearLength;
  const double weight = (t - t_lower) / (t_upper - t_lower);
  return (1.0 - weight) * monthRate(lower, thickness) + weight * monthRate(upper, thickness);
}

// ------------------------------------------------------------------------------------------------
// Options and implementations

bool ThermodynamicsOptions::IsValid(std::string* error) const {
  auto reject = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!std::isfinite(new_ice_thickness) || !(new_ice_thickness > 0.0)) {
    return reject("thermodynamics.new_ice_thickness must be > 0 m, got " +
                  std::to_string(new_ice_thickness));
  }
  if (substeps < 1) {
    return reject("thermodynamics.substeps must be >= 1, got " + std::to_string(substeps));
  }
  if (table.has_value() && !table->IsValid(error)) return false;
  return true;
}

GrowthTableThermodynamics::GrowthTableThermodynamics(GrowthTable table, double new_ice_thickness,
                                                     int substeps)
    : table_(std::move(table)), new_ice_thickness_(new_ice_thickness), substeps_(substeps) {
  std::string error;
  if (!IsValid(&error)) throw std::invalid_argument("GrowthTableThermodynamics: " + error);
}

bool GrowthTableThermodynamics::IsValid(std::string* error) const {
  ThermodynamicsOptions options;
  options.new_ice_thickness = new_ice_thickness_;
  options.substeps = substeps_;
  if (!options.IsValid(error)) return false;
  return table_.IsValid(error);
}

double GrowthTableThermodynamics::openWaterGrowthRate(double time_of_year) const {
  return table_.rate(0.0, time_of_year);
}

double GrowthTableThermodynamics::thicknessSource(double mean_thickness, double compactness,
                                                  double time_of_year) const {
  // Hibler (1979) eq. 16: S_h = f(h/A) A + (1 - A) f(0). With A = 0 there is no ice-covered part.
  const double open_water = table_.rate(0.0, time_of_year);
  if (!(compactness > 0.0)) return open_water;
  const double ice_part_thickness = mean_thickness / compactness;  // m
  return table_.rate(ice_part_thickness, time_of_year) * compactness +
         (1.0 - compactness) * open_water;
}

double GrowthTableThermodynamics::compactnessSource(double mean_thickness, double compactness,
                                                    double time_of_year) const {
  // Hibler (1979) eq. 17: freezing of open water closes leads at rate f(0)/h0 (1 - A); melting
  // opens them, (A / 2h) min(S_h, 0). At h = 0 the melt term has no ice to act on (step() sets the
  // area to zero when no volume is left).
  const double open_water = table_.rate(0.0, time_of_year);
  double source = open_water > 0.0 ? open_water / new_ice_thickness_ * (1.0 - compactness) : 0.0;
  if (mean_thickness > 0.0) {
    const double thickness_source = thicknessSource(mean_thickness, compactness, time_of_year);
    source += compactness / (2.0 * mean_thickness) * std::min(thickness_source, 0.0);
  }
  return source;
}

ThermodynamicChange GrowthTableThermodynamics::step(double ice_volume, double ice_area,
                                                    double cell_area, double time_of_year,
                                                    double dt) const {
  if (!std::isfinite(ice_volume) || ice_volume < 0.0) {
    throw std::invalid_argument("thermodynamics step: ice_volume must be finite and >= 0, got " +
                                std::to_string(ice_volume));
  }
  if (!std::isfinite(cell_area) || !(cell_area > 0.0)) {
    throw std::invalid_argument("thermodynamics step: cell_area must be finite and > 0, got " +
                                std::to_string(cell_area));
  }
  if (!std::isfinite(ice_area) || ice_area < 0.0) {
    throw std::invalid_argument("thermodynamics step: ice_area must be finite and >= 0, got " +
                                std::to_string(ice_area));
  }
  if (!std::isfinite(dt) || dt < 0.0 || !std::isfinite(time_of_year)) {
    throw std::invalid_argument(
        "thermodynamics step: dt must be finite and >= 0 and time_of_year "
        "finite, got dt = " +
        std::to_string(dt));
  }
  // Explicit (forward Euler) in `substeps` equal parts. The changes are accumulated directly (not
  // as new minus old) so that a single step that stays positive changes V by exactly S_h a dt.
  const double sub_dt = dt / substeps_;  // s
  ThermodynamicChange change;
  double area = std::min(ice_area, cell_area);  // m^2, current ice-covered area
  change.ice_area_change = area - ice_area;     // non-zero only if the input exceeded the cell
  for (int k = 0; k < substeps_; ++k) {
    const double volume = ice_volume + change.volume_change;  // m^3
    const double mean_thickness = volume / cell_area;         // m
    const double compactness = area / cell_area;              // 1
    const double thickness_source = thicknessSource(mean_thickness, compactness, time_of_year);
    const double compactness_source = compactnessSource(mean_thickness, compactness, time_of_year);

    const double volume_step = thickness_source * cell_area * sub_dt;  // m^3
    if (volume + volume_step > 0.0) {
      change.volume_change += volume_step;
    } else {
      change.volume_change = -ice_volume;  // melted out: no negative volume
    }
    double new_area = std::clamp(area + compactness_source * cell_area * sub_dt, 0.0, cell_area);
    if (ice_volume + change.volume_change <= 0.0) new_area = 0.0;  // no ice left, no ice area
    change.ice_area_change += new_area - area;
    area = new_area;
  }
  return change;
}

namespace {

using ThermodynamicsMaker = std::unique_ptr<Thermodynamics> (*)(const ThermodynamicsOptions&);

// The one list of thermodynamics: name and how to build it.
constexpr NamedChoice<ThermodynamicsMaker> kThermodynamics[] = {
    {"growth-table",
     [](const ThermodynamicsOptions& options) -> std::unique_ptr<Thermodynamics> {
       std::string error;
       if (!options.IsValid(&error)) throw std::invalid_argument(error);
       GrowthTable table = options.table.has_value()
                               ? *options.table
                               : GrowthTable::defaultTable(options.table_path);
       return std::make_unique<GrowthTableThermodynamics>(
           std::move(table), options.new_ice_thickness, options.substeps);
     }},
    // Off: absent (nullptr), so it costs nothing.
    {"none",
     [](const ThermodynamicsOptions&) -> std::unique_ptr<Thermodynamics> { return nullptr; }},
};

}  // namespace

std::vector<std::string> thermodynamicsNames() { return choiceNames(kThermodynamics); }

std::unique_ptr<Thermodynamics> makeThermodynamics(const std::string& name,
                                                   const ThermodynamicsOptions& options) {
  if (const auto* make = findChoice(kThermodynamics, name)) return (*make)(options);
  throw std::invalid_argument("thermodynamics.model: unknown name '" + name +
                              "' (expected one of: " + choiceList(kThermodynamics) + ")");
}

}  // namespace seaice
