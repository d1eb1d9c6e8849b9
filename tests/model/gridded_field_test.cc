#include "seaice/model/inputs/gridded_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include "seaice/model/io/netcdf_file.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

struct TestGrid {
  std::vector<double> lon, lat, time;  // degrees, degrees, file time units
  std::string time_units = "days since 2000-01-01 00:00:00";
  std::string value_units = "m/s";
  std::vector<std::string> names = {"u", "v"};
  // value(component, lon, lat, file time)
  std::function<double(int, double, double, double)> value;
  bool with_fill = false;  // node (1, 1, 1) of "u" missing
};

fs::path writeFile(const std::string& name, const TestGrid& grid) {
  const fs::path path = fs::temp_directory_path() / ("seaice_gridded_" + name + ".nc");
  // A classic (CDF-1) file, as the FNOC winds are: the reader's truncation check applies to it.
  netcdf::File file(path.string(), netcdf::Mode::kCreateClassic);
  const netcdf::Dimension time_dim = file.defineDimension("time", grid.time.size());
  const netcdf::Dimension lat_dim = file.defineDimension("lat", grid.lat.size());
  const netcdf::Dimension lon_dim = file.defineDimension("lon", grid.lon.size());
  const netcdf::Variable lon_var = file.defineVariable("lon", netcdf::Type::kDouble, {lon_dim});
  const netcdf::Variable lat_var = file.defineVariable("lat", netcdf::Type::kDouble, {lat_dim});
  const netcdf::Variable time_var = file.defineVariable("time", netcdf::Type::kDouble, {time_dim});
  lon_var.putText("units", "degrees_east");
  lat_var.putText("units", "degrees_north");
  time_var.putText("units", grid.time_units);
  time_var.putText("calendar", "gregorian");
  std::vector<netcdf::Variable> vars;
  for (const auto& n : grid.names) {
    const netcdf::Variable var =
        file.defineVariable(n, netcdf::Type::kDouble, {time_dim, lat_dim, lon_dim});
    var.putText("units", grid.value_units);
    var.put("_FillValue", -999.0);
    vars.push_back(var);
  }
  file.endDefinitions();
  lon_var.write(grid.lon);
  lat_var.write(grid.lat);
  time_var.write(grid.time);
  for (size_t c = 0; c < vars.size(); ++c) {
    std::vector<double> values;
    for (size_t k = 0; k < grid.time.size(); ++k)
      for (size_t j = 0; j < grid.lat.size(); ++j)
        for (size_t i = 0; i < grid.lon.size(); ++i) {
          const bool hole = grid.with_fill && c == 0 && k == 1 && j == 1 && i == 1;
          values.push_back(
              hole ? -999.0
                   : grid.value(static_cast<int>(c), grid.lon[i], grid.lat[j], grid.time[k]));
        }
    vars[c].write(values);
  }
  file.close();
  return path;
}

// Bilinear in (lon, lat), linear in time: interpolation reproduces it exactly.
double analytic(int component, double lon, double lat, double t_days) {
  return component == 0 ? 2.0 + 0.1 * lon - 0.3 * lat + 0.01 * lon * lat + 0.5 * t_days
                        : -1.0 + 0.05 * lon + 0.2 * lat - 0.002 * lon * lat - 0.25 * t_days;
}

TestGrid regionalGrid() {
  TestGrid grid;
  for (double lon = -40; lon <= 40; lon += 5) grid.lon.push_back(lon);
  for (double lat = 90; lat >= 60; lat -= 2.5) grid.lat.push_back(lat);  // descending, like FNOC
  grid.time = {0.0, 1.0, 2.5, 4.0};
  grid.value = analytic;
  return grid;
}

GriddedFieldSpec spec(const fs::path& path, std::vector<std::string> names) {
  GriddedFieldSpec s;
  s.path = path.string();
  s.variables = std::move(names);
  s.epoch = "2000-01-01 12:00:00";  // file times are shifted by half a day
  return s;
}

TEST(GriddedField, ParsesUtcTimes) {
  EXPECT_EQ(parseUtcTime("1970-01-01 00:00:00"), 0.0);
  EXPECT_EQ(parseUtcTime("2000-03-01T00:00:00Z"), 951868800.0);
  EXPECT_EQ(parseUtcTime("1980-1-14 14:00"), 316706400.0);
  EXPECT_EQ(parseUtcTime("2024-01-01"), 1704067200.0);
  EXPECT_THROW(parseUtcTime("yesterday"), std::invalid_argument);
  EXPECT_THROW(parseUtcTime("2000-01-01 00:00:00 +05:00"), std::invalid_argument);
}

TEST(GriddedField, BilinearInSpaceLinearInTimeIsExact) {
  const fs::path path = writeFile("analytic", regionalGrid());
  MapProjection plane;
  GriddedScalarField scalar(spec(path, {"u"}), plane);
  GriddedVectorField vector(spec(path, {"u", "v"}), plane);
  ASSERT_EQ(scalar.times().size(), 4u);
  EXPECT_DOUBLE_EQ(scalar.times()[1], 0.5 * 86400.0);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> lon(-39.9, 39.9), lat(60.1, 89.0), days(0.5, 3.9);
  for (int n = 0; n < 500; ++n) {
    const double lo = lon(random), la = lat(random), d = days(random);
    const Point2 xy = plane.forward(lo, la);
    const LonLat back = plane.inverse(xy);
    const double time = (d - 0.5) * 86400.0;  // s since the spec's epoch
    EXPECT_NEAR(scalar.at(xy, time), analytic(0, back.lon_deg, back.lat_deg, d), 1e-9);
    const Eigen::Vector2d expected = plane.eastNorthToGrid(
        {analytic(0, back.lon_deg, back.lat_deg, d), analytic(1, back.lon_deg, back.lat_deg, d)},
        back.lon_deg, back.lat_deg);
    EXPECT_NEAR((vector.at(xy, time) - expected).norm(), 0.0, 1e-9);
  }
  fs::remove(path);
}

TEST(GriddedField, GlobalLongitudeWraps) {
  TestGrid grid;
  for (int i = 0; i < 144; ++i) grid.lon.push_back(2.5 * i);  // 0 .. 357.5
  grid.lat = {60, 70, 80};
  grid.time = {0, 1};
  grid.names = {"p"};
  grid.value_units = "hPa";
  grid.value = [](int, double lon, double, double) {
    return lon == 0.0 ? 1000.0 : 1010.0 + lon / 1000;
  };
  const fs::path path = writeFile("global", grid);
  MapProjection plane;
  GriddedFieldSpec s = spec(path, {"p"});
  s.units = "Pa";
  s.epoch = "2000-01-01";
  GriddedScalarField field(s, plane);
  // Midway between 357.5 E and 360 = 0 E, given as -1.25 E.
  const double expected = 100.0 * 0.5 * (1000.0 + 1010.0 + 0.3575);
  EXPECT_NEAR(field.at(plane.forward(-1.25, 70.0), 0.0), expected, 1e-6);
  EXPECT_NEAR(field.at(plane.forward(358.75, 70.0), 0.0), expected, 1e-6);
  fs::remove(path);
}

void expectError(const std::function<void()>& action, const std::vector<std::string>& words) {
  try {
    action();
    ADD_FAILURE() << "no exception";
  } catch (const std::exception& error) {
    for (const auto& word : words)
      EXPECT_NE(std::string(error.what()).find(word), std::string::npos)
          << "'" << word << "' not in: " << error.what();
  }
}

TEST(GriddedField, NamedErrors) {
  MapProjection plane;
  const fs::path path = writeFile("errors", regionalGrid());
  expectError([&] { GriddedScalarField(spec(path, {"wind"}), plane); },
              {path.string(), "wind", "not found"});
  {
    TestGrid grid = regionalGrid();
    grid.value_units = "furlongs/fortnight";
    const fs::path bad = writeFile("units", grid);
    expectError([&] { GriddedScalarField(spec(bad, {"u"}), plane); },
                {bad.string(), "u", "furlongs/fortnight"});
    fs::remove(bad);
  }
  {
    TestGrid grid = regionalGrid();
    grid.time_units = "fortnights since 2000-01-01";
    const fs::path bad = writeFile("timeunits", grid);
    expectError([&] { GriddedScalarField(spec(bad, {"u"}), plane); }, {bad.string(), "fortnights"});
    fs::remove(bad);
  }
  GriddedScalarField field(spec(path, {"u"}), plane);
  expectError([&] { field.at(plane.forward(0.0, 80.0), 10.0 * 86400.0); },
              {path.string(), "u", "outside the file"});
  expectError([&] { field.at(plane.forward(0.0, 80.0), -86400.0); }, {"outside the file"});
  expectError([&] { field.at(plane.forward(120.0, 80.0), 0.0); }, {"u", "outside the grid"});
  {
    TestGrid grid = regionalGrid();
    grid.with_fill = true;  // u at lon -35, lat 87.5, time 1 day is missing
    const fs::path holed = writeFile("fill", grid);
    GriddedScalarField holes(spec(holed, {"u"}), plane);
    const double near_hole_time = 0.75 * 86400.0;  // between file days 1 and 2.5, shifted
    expectError([&] { holes.at(plane.forward(-34.0, 87.0), near_hole_time); },
                {holed.string(), "u", "NaN"});
    // Far from the hole the field is fine.
    EXPECT_NO_THROW(holes.at(plane.forward(20.0, 70.0), near_hole_time));
    fs::remove(holed);
  }
  {
    const fs::path cut = fs::temp_directory_path() / "seaice_gridded_truncated.nc";
    fs::copy_file(path, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, fs::file_size(cut) / 2);
    expectError([&] { GriddedScalarField(spec(cut, {"u"}), plane); }, {cut.string()});
    fs::remove(cut);
  }
  expectError([&] { GriddedScalarField(spec("/nonexistent/winds.nc", {"u"}), plane); },
              {"/nonexistent/winds.nc"});
  fs::remove(path);
}

TEST(GriddedField, FnocMonthlyWindsLoadAndMatchTheFile) {
  const std::string path = "/usr/share/ferret-vis/data/monthly_navy_winds.cdf";
  if (!fs::exists(path)) GTEST_SKIP() << "ferret-datasets absent: " << path;
  MapProjection plane;
  GriddedFieldSpec s;
  s.path = path;
  s.variables = {"UWND", "VWND"};
  s.epoch = "1980-01-01 00:00:00";
  GriddedVectorField winds(s, plane);
  ASSERT_EQ(winds.times().size(), 132u);
  // TIME is "hour since 1980-01-14 14:00:00": the first record lies 13 days 14 h after the epoch.
  EXPECT_DOUBLE_EQ(winds.times()[0], (13 * 24 + 14 + 17598.0) * 3600.0);
  // A node: the 30 E column, the 70 N row, record 5; read the file directly.
  const netcdf::File file(path, netcdf::Mode::kRead);
  const std::vector<double> lon = file.requireVariable("FNOCX").read<double>();
  const std::vector<double> lat = file.requireVariable("FNOCY").read<double>();
  ASSERT_EQ(lon.size(), 144u);
  ASSERT_EQ(lat.size(), 73u);
  size_t i = 0, j = 0;
  while (std::abs(lon[i] - 30.0) > 1e-6) ++i;
  while (std::abs(lat[j] - 70.0) > 1e-6) ++j;
  float u = 0, v = 0;
  file.requireVariable("UWND").read({5, j, i}, {1, 1, 1}, &u);
  file.requireVariable("VWND").read({5, j, i}, {1, 1, 1}, &v);
  const Eigen::Vector2d expected = plane.eastNorthToGrid({u, v}, 30.0, 70.0);
  const Eigen::Vector2d got = winds.at(plane.forward(30.0, 70.0), winds.times()[5]);
  EXPECT_NEAR((got - expected).norm(), 0.0, 1e-6) << u << " " << v;
  EXPECT_GT(expected.norm(), 0.0);
}

}  // namespace
}  // namespace seaice
