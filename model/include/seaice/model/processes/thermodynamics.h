#pragma once
// Thermodynamics of the two-level (open water + ice) model of Hibler (1979), driven by a season-
// and thickness-dependent ice growth-rate table (the paper, section 2: "uses a seasonally dependent
// ice-growth rate determined from the ice-growth table of Thorndike et al. (1975)").
//
// The published Thorndike et al. (1975) numbers are not available to the project. The shipped
// default table (data/growth-table/default_growth_table.csv) is computed by a zero-layer
// thermodynamic model (Semtner 1976) forced by IABP 2024 monthly air temperatures;
// docs/thermodynamics.md gives the method. Any other table is read from a file in the same CSV
// format (GrowthTable::fromFile).
//
// Growth rate f(h, t): m/s of ice thickness, positive = growth, negative = melt, for ice of
// thickness h (m) at time of year t (s since Jan 1 00:00). The table holds one row per month (the
// value at mid-month of a 365-day year) and one column per thickness level (strictly increasing,
// the first 0 m = open water). f is linear in h between levels and constant beyond the last level;
// linear in t between mid-months, periodically across December -> January.
//
// Hibler (1979) two-level sources for one cell, mean thickness h = V / a (m), compactness A = a_ice
// / a:
//   S_h = f(h/A, t) A + (1 - A) f(0, t)                                    (thickness, m/s)
//   S_A = (f(0, t) / h0) (1 - A)   if f(0, t) > 0, else 0
//         + (A / (2 h)) min(S_h, 0)                                        (compactness, 1/s)
// (Hibler 1979, eqs. 16-17; h0 = new-ice thickness, 0.1 m in the paper's Table 1). h/A is the
// thickness of the ice-covered part. The first term of S_A closes leads when open water freezes;
// the second opens them when the ice melts, so that melting ice loses area in proportion to its
// volume loss.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace seaice {

class GrowthTable {
 public:
  static constexpr int kMonths = 12;
  static constexpr double kSecondsPerDay = 86400.0;              // s
  static constexpr double kYearLength = 365.0 * kSecondsPerDay;  // s, period of the table
  static constexpr double kCentimetresPerDayToMetresPerSecond = 0.01 / kSecondsPerDay;

  // thickness_levels: m, strictly increasing, first exactly 0; rates[month][level]: m/s, finite.
  // Throws std::invalid_argument naming the offending entry.
  GrowthTable(std::vector<double> thickness_levels /* m */,
              std::array<std::vector<double>, kMonths> rates /* m/s */);

  // A table whose rate is the same for every thickness and month (for tests and idealised scenes).
  static GrowthTable constant(double rate /* m/s */);

  // Reads the CSV format of docs/thermodynamics.md:
  //   '#' lines (and blank lines) are comments;
  //   header row: "month", then the thickness levels in m (strictly increasing, first 0);
  //   12 rows "month,rate1,rate2,..." with month 1..12 (each once, any order) and rates in cm/day.
  // Throws std::runtime_error "PATH:LINE: what" for a missing file, wrong column counts,
  // non-numeric cells, NaN or infinite cells, non-increasing thicknesses, months out of range,
  // repeated or missing.
  static GrowthTable fromFile(const std::string& path);

  // The shipped table (SEAICE_SOURCE_DIR "/data/growth-table/default_growth_table.csv"), or the
  // file at `path` when it is not empty.
  static GrowthTable defaultTable(const std::string& path = "");
  static std::string defaultTablePath();

  // f(h, t) in m/s. Thickness below 0 is treated as 0; t is taken modulo kYearLength (a leap year's
  // Dec 31 therefore reads as Jan 1 of the table, an error of at most one day's change).
  double rate(double thickness /* m */, double time_of_year /* s */) const;  // m/s
  // Linear-in-thickness value of one month's row (month 0..11).
  double monthRate(int month, double thickness /* m */) const;  // m/s

  // Mid-month time of month 0..11 in the 365-day year of the table.
  static double midMonthTime(int month);  // s since Jan 1 00:00

  const std::vector<double>& thicknessLevels() const { return levels_; }               // m
  const std::vector<double>& monthRates(int month) const { return rates_.at(month); }  // m/s

  bool IsValid(std::string* error) const;

 private:
  std::vector<double> levels_;                      // m
  std::array<std::vector<double>, kMonths> rates_;  // m/s
};

// The change of a cell's conserved quantities over one thermodynamic step.
struct ThermodynamicChange {
  double volume_change = 0.0;    // m^3, new ice volume minus old
  double ice_area_change = 0.0;  // m^2, new ice-covered area minus old
};

// One interface per process (DESIGN.md); implementations are chosen by name in the scene file.
class Thermodynamics {
 public:
  virtual ~Thermodynamics() = default;
  virtual std::string name() const = 0;

  // Change of one cell over dt (s) at time of year t (s since Jan 1 00:00):
  //   ice_volume V (m^3, >= 0), ice_area a_ice (m^2, in [0, cell_area]), cell_area a (m^2, > 0).
  // The result keeps V + volume_change >= 0 and a_ice + ice_area_change in [0, a].
  // Throws std::invalid_argument for negative or non-finite inputs.
  virtual ThermodynamicChange step(double ice_volume /* m^3 */, double ice_area /* m^2 */,
                                   double cell_area /* m^2 */, double time_of_year /* s */,
                                   double dt /* s */) const = 0;

  // f(0, t): growth rate of open water (m/s); the model creates cells in open water where it is >
  // 0.
  virtual double openWaterGrowthRate(double time_of_year /* s */) const = 0;

  virtual bool IsValid(std::string* error) const = 0;
};

// Options for makeThermodynamics. Only "growth-table" reads them.
struct ThermodynamicsOptions {
  double new_ice_thickness = 0.1;  // m, h0 of Hibler (1979) eq. 16 (paper Table 1: 0.1 m)
  // Number of equal explicit (forward Euler) sub-steps per step. 1 = one explicit step over dt,
  // which is what the paper's scheme does once per full step; more sub-steps re-evaluate f(h/A) and
  // A as they change (for long steps or very thin ice).
  int substeps = 1;
  std::string table_path;            // CSV file of the table; empty = the shipped default table
  std::optional<GrowthTable> table;  // when set, used instead of table_path

  bool IsValid(std::string* error) const;
};

// Hibler (1979) two-level thermodynamics with a growth-rate table (the paper's scheme).
class GrowthTableThermodynamics final : public Thermodynamics {
 public:
  // Throws std::invalid_argument if the options are invalid.
  GrowthTableThermodynamics(GrowthTable table, double new_ice_thickness /* m */, int substeps = 1);

  std::string name() const override { return "growth-table"; }
  ThermodynamicChange step(double ice_volume /* m^3 */, double ice_area /* m^2 */,
                           double cell_area /* m^2 */, double time_of_year /* s */,
                           double dt /* s */) const override;
  double openWaterGrowthRate(double time_of_year /* s */) const override;  // m/s
  bool IsValid(std::string* error) const override;

  // Hibler (1979) sources at mean thickness h (m) and compactness A (1) (see the file comment).
  double thicknessSource(double mean_thickness /* m */, double compactness,
                         double time_of_year /* s */) const;  // m/s
  double compactnessSource(double mean_thickness /* m */, double compactness,
                           double time_of_year /* s */) const;  // 1/s

  const GrowthTable& table() const { return table_; }
  int substeps() const { return substeps_; }

 private:
  GrowthTable table_;
  double new_ice_thickness_;  // m, h0
  int substeps_;
};

// The names makeThermodynamics accepts (physics.thermodynamics's choices).
std::vector<std::string> thermodynamicsNames();

// Chooses the thermodynamics by its scene name: "growth-table", or "none" for none (nullptr: a
// process that is off is absent). Throws std::invalid_argument naming the accepted names, or the
// invalid option.
std::unique_ptr<Thermodynamics> makeThermodynamics(const std::string& name,
                                                   const ThermodynamicsOptions& options);

}  // namespace seaice
