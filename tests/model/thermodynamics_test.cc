// Tests of the growth-rate table and Hibler (1979) two-level thermodynamics.
#include "seaice/model/processes/thermodynamics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <unistd.h>

namespace seaice {
namespace {

constexpr double kDay = 86400.0;           // s
constexpr double kCmPerDay = 0.01 / kDay;  // m/s per cm/day
constexpr double kCellArea = 625.0e6;      // m^2, a 25 km x 25 km cell
constexpr double kFullStep = 0.5 * kDay;   // s, the model's full step

// A table with different, known values at every node: rate[m][k] = (m + 1) - 0.5 k^2 + 0.1 m k
// (cm/day).
double nodeValue(int month, int level) {
  return (month + 1) - 0.5 * level * level + 0.1 * month * level;  // cm/day
}
const std::vector<double> kLevels = {0.0, 0.1, 0.5, 1.0, 3.0};  // m

GrowthTable makeKnownTable() {
  std::array<std::vector<double>, GrowthTable::kMonths> rates;
  for (int m = 0; m < GrowthTable::kMonths; ++m) {
    for (std::size_t k = 0; k < kLevels.size(); ++k) {
      rates[m].push_back(nodeValue(m, static_cast<int>(k)) * kCmPerDay);
    }
  }
  return GrowthTable(kLevels, rates);
}

TEST(GrowthTable, ExactAtNodes) {
  const GrowthTable table = makeKnownTable();
  for (int m = 0; m < GrowthTable::kMonths; ++m) {
    for (std::size_t k = 0; k < kLevels.size(); ++k) {
      const double expected = nodeValue(m, static_cast<int>(k)) * kCmPerDay;
      EXPECT_NEAR(table.rate(kLevels[k], GrowthTable::midMonthTime(m)), expected,
                  1e-15 * std::abs(expected) + 1e-22)
          << "month " << m << " level " << k;
    }
  }
}

TEST(GrowthTable, LinearInThicknessBetweenLevels) {
  const GrowthTable table = makeKnownTable();
  const int month = 4;
  const double t = GrowthTable::midMonthTime(month);
  for (std::size_t k = 0; k + 1 < kLevels.size(); ++k) {
    for (double w : {0.25, 0.5, 0.9}) {
      const double h = (1.0 - w) * kLevels[k] + w * kLevels[k + 1];
      const double expected = ((1.0 - w) * nodeValue(month, static_cast<int>(k)) +
                               w * nodeValue(month, static_cast<int>(k) + 1)) *
                              kCmPerDay;
      EXPECT_NEAR(table.rate(h, t), expected, 1e-12 * kCmPerDay) << "h = " << h;
    }
  }
  // Constant beyond the last level, open water below 0.
  EXPECT_EQ(table.rate(10.0, t), table.rate(3.0, t));
  EXPECT_EQ(table.rate(-1.0, t), table.rate(0.0, t));
}

TEST(GrowthTable, LinearInTimeBetweenMidMonths) {
  const GrowthTable table = makeKnownTable();
  for (int m = 0; m + 1 < GrowthTable::kMonths; ++m) {
    const double t0 = GrowthTable::midMonthTime(m);
    const double t1 = GrowthTable::midMonthTime(m + 1);
    const double w = 0.3;
    const double expected = ((1.0 - w) * nodeValue(m, 2) + w * nodeValue(m + 1, 2)) * kCmPerDay;
    EXPECT_NEAR(table.rate(0.5, t0 + w * (t1 - t0)), expected, 1e-12 * kCmPerDay) << "month " << m;
  }
}

TEST(GrowthTable, PeriodicAcrossTheYearEnd) {
  const GrowthTable table = makeKnownTable();
  const double year = GrowthTable::kYearLength;
  // Jan 1 00:00 lies halfway between mid-December (day 349.5) and mid-January (day 15.5).
  const double expected = 0.5 * (nodeValue(11, 1) + nodeValue(0, 1)) * kCmPerDay;
  EXPECT_NEAR(table.rate(0.1, 0.0), expected, 1e-12 * kCmPerDay);
  // Dec 24 12:00 (day 358.5) is 9 of 31 days from mid-December towards mid-January.
  const double w = 9.0 / 31.0;
  EXPECT_NEAR(table.rate(0.1, 358.5 * kDay),
              ((1.0 - w) * nodeValue(11, 1) + w * nodeValue(0, 1)) * kCmPerDay, 1e-12 * kCmPerDay);
  // Continuous across the year end and periodic.
  EXPECT_NEAR(table.rate(0.1, year - 1.0), table.rate(0.1, 0.0), 1e-5 * kCmPerDay);
  for (double t : {0.0, 10.0 * kDay, 200.0 * kDay, 360.0 * kDay}) {
    EXPECT_NEAR(table.rate(0.7, t + year), table.rate(0.7, t), 1e-12 * kCmPerDay);
    EXPECT_NEAR(table.rate(0.7, t - year), table.rate(0.7, t), 1e-12 * kCmPerDay);
  }
}

TEST(GrowthTable, ConstructorRejectsBadTables) {
  std::array<std::vector<double>, GrowthTable::kMonths> rates;
  rates.fill({1.0, 1.0});
  EXPECT_THROW(GrowthTable({0.1, 1.0}, rates), std::invalid_argument);  // no open water level
  EXPECT_THROW(GrowthTable({0.0, 0.0}, rates), std::invalid_argument);  // not increasing
  rates[3] = {1.0};
  EXPECT_THROW(GrowthTable({0.0, 1.0}, rates), std::invalid_argument);  // short row
  rates[3] = {1.0, std::nan("")};
  EXPECT_THROW(GrowthTable({0.0, 1.0}, rates), std::invalid_argument);  // NaN
}

// ------------------------------------------------------------------------------------------------
// File reader

class GrowthTableFile : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("seaice_growth_table_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (directory_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // A valid file: comments, header, 12 months; `replace_line` (1-based data month) substitutes a
  // row.
  static std::string validText(int replace_month = 0, const std::string& replacement = "") {
    std::ostringstream text;
    text << "# test table\n# units: thickness m, rate cm/day\n\nmonth,0,0.5,2\n";
    for (int m = 1; m <= 12; ++m) {
      if (m == replace_month) {
        if (!replacement.empty()) text << replacement << "\n";
        continue;
      }
      text << m << "," << 10 + m << "," << m << "," << -0.5 * m << "\n";
    }
    return text.str();
  }

  // Expects fromFile to throw a std::runtime_error whose message has "path:line:" and `fragment`.
  void expectError(const std::string& path, int line, const std::string& fragment) {
    try {
      GrowthTable::fromFile(path);
      FAIL() << "no error for " << path;
    } catch (const std::runtime_error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path + ":" + std::to_string(line) + ":"), std::string::npos)
          << message;
      EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
  }

  std::filesystem::path directory_;
};

TEST_F(GrowthTableFile, ReadsAValidFileInCentimetresPerDay) {
  // Windows line ends and spaces around cells are accepted.
  std::string text = validText();
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += " \r";
    crlf += c;
  }
  const GrowthTable table = GrowthTable::fromFile(write("valid.csv", crlf));
  ASSERT_EQ(table.thicknessLevels(), (std::vector<double>{0.0, 0.5, 2.0}));
  for (int m = 0; m < 12; ++m) {
    EXPECT_NEAR(table.monthRates(m)[0], (11 + m) * kCmPerDay, 1e-18);
    EXPECT_NEAR(table.monthRates(m)[1], (m + 1) * kCmPerDay, 1e-18);
    EXPECT_NEAR(table.monthRates(m)[2], -0.5 * (m + 1) * kCmPerDay, 1e-18);
  }
}

TEST_F(GrowthTableFile, NamesFileAndLineOfEachDefect) {
  // Lines: 1-2 comments, 3 blank, 4 header, 5.. months 1..12 (month m on line 4 + m).
  expectError(write("columns.csv", validText(3, "3,1,2")), 7, "expected 4 columns");
  expectError(write("columns_long.csv", validText(5, "5,1,2,3,4")), 9, "found 5");
  expectError(write("text.csv", validText(2, "2,1,abc,3")), 6, "non-numeric cell 'abc'");
  expectError(write("nan.csv", validText(8, "8,1,nan,3")), 12, "NaN");
  expectError(write("inf.csv", validText(8, "8,1,inf,3")), 12, "infinite");
  expectError(write("empty_cell.csv", validText(8, "8,1,,3")), 12, "empty cell");
  expectError(write("month_text.csv", validText(4, "April,1,2,3")), 8, "not an integer");
  expectError(write("month_range.csv", validText(4, "13,1,2,3")), 8, "out of range");
  expectError(write("repeat.csv", validText(6, "5,1,2,3")), 10, "repeated (first on line 9)");
  // Month 7 left out: 11 data rows, the last on line 15.
  expectError(write("missing.csv", validText(7)), 15, "months missing: 7");

  const std::string rows = validText().substr(validText().find("1,11"));
  expectError(write("decreasing.csv", "month,0,2,1\n" + rows), 1, "strictly increasing");
  expectError(write("equal.csv", "month,0,1,1\n" + rows), 1, "strictly increasing");
  expectError(write("first.csv", "month,0.1,1,2\n" + rows), 1, "must be 0 m");
  expectError(write("header_nan.csv", "month,0,nan,2\n" + rows), 1, "NaN");
  expectError(write("header_word.csv", "thickness,0,1,2\n" + rows), 1, "must start with 'month'");
  expectError(write("empty.csv", "# only comments\n"), 1, "before the header");

  EXPECT_THROW(GrowthTable::fromFile((directory_ / "absent.csv").string()), std::runtime_error);
}

// ------------------------------------------------------------------------------------------------
// The shipped default table

TEST(DefaultGrowthTable, IsMarkedAsNotThorndikeAndHasTheSeasonalShape) {
  std::ifstream file(GrowthTable::defaultTablePath());
  ASSERT_TRUE(file) << GrowthTable::defaultTablePath();
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("NOT THE THORNDIKE ET AL. (1975) TABLE"), std::string::npos);

  const GrowthTable table = GrowthTable::defaultTable();
  const std::vector<double>& levels = table.thicknessLevels();
  ASSERT_GE(levels.size(), 5u);
  EXPECT_EQ(levels.front(), 0.0);
  for (int month : {0, 1, 2, 10, 11}) {  // Nov-Mar
    const std::vector<double>& row = table.monthRates(month);
    for (std::size_t k = 0; k < row.size(); ++k) {
      EXPECT_GT(row[k], 0.0) << "winter month " << month << " level " << k;
      if (k > 0) {
        EXPECT_LT(row[k], row[k - 1]) << "thin ice must grow faster, month " << month;
      }
    }
    EXPECT_GT(row.front(), 5.0 * table.monthRate(month, 3.0)) << "open water vs 3 m ice";
  }
  for (int month : {5, 6}) {  // Jun, Jul: everything melts
    for (double rate : table.monthRates(month)) EXPECT_LT(rate, 0.0) << "summer month " << month;
  }
  // An equilibrium exists: over a year thin ice gains and thick ice loses.
  auto annual_change = [&](double h) {
    double sum = 0.0;
    for (int day = 0; day < 365; ++day) sum += table.rate(h, (day + 0.5) * kDay) * kDay;
    return sum;  // m
  };
  EXPECT_GT(annual_change(0.5), 0.0);
  EXPECT_LT(annual_change(6.0), 0.0);
}

// ------------------------------------------------------------------------------------------------
// Hibler (1979) two-level thermodynamics

TEST(GrowthTableThermodynamics, SourcesFollowHiblerEquations) {
  const GrowthTable table = makeKnownTable();
  const GrowthTableThermodynamics thermo(table, 0.1);
  const double t = GrowthTable::midMonthTime(6);  // July: rates 7 - 0.5 k^2 + 0.6 k cm/day
  const double h = 0.3, compactness = 0.6;        // ice part 0.5 m = level 2
  const double f0 = nodeValue(6, 0) * kCmPerDay, f_ice = nodeValue(6, 2) * kCmPerDay;
  const double thickness_source = f_ice * compactness + (1.0 - compactness) * f0;
  EXPECT_NEAR(thermo.thicknessSource(h, compactness, t), thickness_source, 1e-20);
  const double expected_area_source =
      f0 / 0.1 * (1.0 - compactness) + compactness / (2.0 * h) * std::min(thickness_source, 0.0);
  EXPECT_NEAR(thermo.compactnessSource(h, compactness, t), expected_area_source, 1e-18);
  EXPECT_EQ(thermo.openWaterGrowthRate(t), f0);

  // January, ice part 3 m (level 4, rate 1 - 8 = -7 cm/day), open water +1 cm/day: S_h < 0, so
  // both S_A terms act.
  const double january = GrowthTable::midMonthTime(0);
  const double f0_jan = nodeValue(0, 0) * kCmPerDay, f_thick = nodeValue(0, 4) * kCmPerDay;
  const double melting_source = f_thick * 0.5 + 0.5 * f0_jan;  // h = 1.5 m, A = 0.5
  ASSERT_LT(melting_source, 0.0);
  EXPECT_NEAR(thermo.thicknessSource(1.5, 0.5, january), melting_source, 1e-20);
  EXPECT_NEAR(thermo.compactnessSource(1.5, 0.5, january),
              f0_jan / 0.1 * 0.5 + 0.5 / (2.0 * 1.5) * melting_source, 1e-18);
}

TEST(GrowthTableThermodynamics, VolumeChangeIsExactlyThicknessSourceTimesAreaTimesStep) {
  const GrowthTableThermodynamics thermo(GrowthTable::defaultTable(), 0.1);
  for (int month = 0; month < 12; ++month) {
    const double t = GrowthTable::midMonthTime(month);
    const double volume = 2.0 * kCellArea, ice_area = 0.9 * kCellArea;  // h = 2 m, A = 0.9
    const ThermodynamicChange change = thermo.step(volume, ice_area, kCellArea, t, kFullStep);
    const double expected = thermo.thicknessSource(2.0, 0.9, t) * kCellArea * kFullStep;
    EXPECT_EQ(change.volume_change, expected) << "month " << month;
    EXPECT_GT(volume + change.volume_change, 0.0);
  }
}

TEST(GrowthTableThermodynamics, CompactnessStaysInUnitIntervalAndVolumeNonNegative) {
  const GrowthTableThermodynamics thermo(GrowthTable::defaultTable(), 0.1);
  std::mt19937 random(20240101);
  std::uniform_real_distribution<double> thickness(0.0, 5.0), fraction(0.0, 1.0),
      time(0.0, GrowthTable::kYearLength), step(0.0, 10.0 * kDay);
  for (int trial = 0; trial < 20000; ++trial) {
    const double compactness = trial % 10 == 0 ? 1.0 : fraction(random);
    const double volume = (trial % 7 == 0 ? 0.0 : thickness(random)) * kCellArea;
    const double ice_area = compactness * kCellArea;
    const ThermodynamicChange change =
        thermo.step(volume, ice_area, kCellArea, time(random), step(random));
    const double new_volume = volume + change.volume_change;
    const double new_area = ice_area + change.ice_area_change;
    ASSERT_GE(new_volume, 0.0);
    ASSERT_GE(new_area, -1e-9 * kCellArea);
    ASSERT_LE(new_area, kCellArea * (1.0 + 1e-15));
    if (new_volume == 0.0) {
      ASSERT_EQ(new_area, 0.0);
    }
  }
}

TEST(GrowthTableThermodynamics, MeltedOutCellHasZeroVolumeNotNegative) {
  const GrowthTableThermodynamics thermo(GrowthTable::defaultTable(), 0.1);
  const double july = GrowthTable::midMonthTime(6);
  const double volume = 0.001 * kCellArea, ice_area = 0.5 * kCellArea;  // 1 mm mean thickness
  const ThermodynamicChange change = thermo.step(volume, ice_area, kCellArea, july, kFullStep);
  EXPECT_EQ(volume + change.volume_change, 0.0);
  EXPECT_EQ(ice_area + change.ice_area_change, 0.0);
}

TEST(GrowthTableThermodynamics, ConstantGrowthGivesLinearThicknessAndGeometricLeadClosing) {
  // f = r for every h and t: S_h = r A + (1 - A) r = r, so V_n = V_0 + n r a dt exactly in
  // arithmetic; S_A = (r / h0)(1 - A), so explicit Euler gives 1 - A_n = (1 - A_0)(1 - r dt /
  // h0)^n.
  const double rate = 2.0 * kCmPerDay, h0 = 0.1;
  const GrowthTableThermodynamics thermo(GrowthTable::constant(rate), h0);
  double volume = 0.2 * kCellArea, ice_area = 0.3 * kCellArea;
  const double volume0 = volume, open0 = 1.0 - 0.3;
  for (int n = 1; n <= 60; ++n) {
    const ThermodynamicChange change = thermo.step(volume, ice_area, kCellArea, 1.0e6, kFullStep);
    volume += change.volume_change;
    ice_area += change.ice_area_change;
    EXPECT_NEAR(volume, volume0 + n * rate * kCellArea * kFullStep, 1e-12 * volume);
    EXPECT_NEAR(1.0 - ice_area / kCellArea, open0 * std::pow(1.0 - rate * kFullStep / h0, n),
                1e-12);
  }
  // Constant melt -r: the volume falls linearly to zero and stays there.
  const GrowthTableThermodynamics melt(GrowthTable::constant(-rate), h0);
  volume = 0.1 * kCellArea;
  ice_area = kCellArea;
  for (int n = 1; n <= 20; ++n) {
    const ThermodynamicChange change = melt.step(volume, ice_area, kCellArea, 0.0, kFullStep);
    volume += change.volume_change;
    ice_area += change.ice_area_change;
    EXPECT_NEAR(volume, std::max(0.0, 0.1 - n * rate * kFullStep) * kCellArea, 1e-9 * kCellArea);
  }
  EXPECT_EQ(volume, 0.0);
  EXPECT_EQ(ice_area, 0.0);
}

TEST(GrowthTableThermodynamics, SubstepsEqualRepeatedShortSteps) {
  const GrowthTable table = GrowthTable::defaultTable();
  const GrowthTableThermodynamics one(table, 0.1, 1), four(table, 0.1, 4);
  const double t = GrowthTable::midMonthTime(9);
  const double volume0 = 0.05 * kCellArea, area0 = 0.4 * kCellArea;
  const ThermodynamicChange sub = four.step(volume0, area0, kCellArea, t, kFullStep);
  double volume = volume0, area = area0;
  for (int k = 0; k < 4; ++k) {
    const ThermodynamicChange change = one.step(volume, area, kCellArea, t, kFullStep / 4);
    volume += change.volume_change;
    area += change.ice_area_change;
  }
  EXPECT_NEAR(volume0 + sub.volume_change, volume, 1e-9 * volume);
  EXPECT_NEAR(area0 + sub.ice_area_change, area, 1e-9 * kCellArea);
}

TEST(GrowthTableThermodynamics, RejectsBadInput) {
  const GrowthTableThermodynamics thermo(GrowthTable::constant(0.0), 0.1);
  EXPECT_THROW(thermo.step(-1.0, 0.0, kCellArea, 0.0, kFullStep), std::invalid_argument);
  EXPECT_THROW(thermo.step(1.0, 0.0, 0.0, 0.0, kFullStep), std::invalid_argument);
  EXPECT_THROW(thermo.step(1.0, std::nan(""), kCellArea, 0.0, kFullStep), std::invalid_argument);
  EXPECT_THROW(thermo.step(1.0, 0.0, kCellArea, 0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(GrowthTableThermodynamics(GrowthTable::constant(0.0), 0.0), std::invalid_argument);
  EXPECT_THROW(GrowthTableThermodynamics(GrowthTable::constant(0.0), 0.1, 0),
               std::invalid_argument);
}

TEST(Thermodynamics, NoneIsAbsent) {
  // A process that is off is absent: the model then skips thermodynamics and never freezes open
  // water (model_test.cc runs scenes with physics.thermodynamics = "none").
  EXPECT_EQ(makeThermodynamics("none", ThermodynamicsOptions{}), nullptr);
}

TEST(Thermodynamics, FactoryByName) {
  ThermodynamicsOptions options;
  const auto shipped = makeThermodynamics("growth-table", options);
  EXPECT_EQ(shipped->name(), "growth-table");
  EXPECT_GT(shipped->openWaterGrowthRate(GrowthTable::midMonthTime(0)), 0.0);

  options.table = GrowthTable::constant(3.0 * kCmPerDay);
  EXPECT_EQ(makeThermodynamics("growth-table", options)->openWaterGrowthRate(0.0), 3.0 * kCmPerDay);

  options.new_ice_thickness = -0.1;
  try {
    makeThermodynamics("growth-table", options);
    FAIL() << "no error for a negative new-ice thickness";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("new_ice_thickness"), std::string::npos);
  }
  try {
    makeThermodynamics("thorndike", ThermodynamicsOptions{});
    FAIL() << "no error for an unknown name";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'thorndike'"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("growth-table"), std::string::npos);
  }
  ThermodynamicsOptions missing;
  missing.table_path = "/nonexistent/table.csv";
  EXPECT_THROW(makeThermodynamics("growth-table", missing), std::runtime_error);
}

}  // namespace
}  // namespace seaice
