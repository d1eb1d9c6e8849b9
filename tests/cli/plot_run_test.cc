// End-to-end tests of experiments/scripts/plot_run.py (the run figures, docs/figures.md) on small
// run directories written here with the model's own TrajectoryWriter, and of its EPSG:3413
// projection (experiments/scripts/map_geometry.py, numpy) against PROJ via MapProjection.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_shell.h"
#include "seaice/model/core/cell_state.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/trajectory_output.h"

namespace {

namespace fs = std::filesystem;
namespace netcdf = seaice::netcdf;

constexpr const char* kPython = "/usr/bin/python3";
constexpr double kDay = 86400.0;  // s

using Result = seaice::testing::ShellResult;
using seaice::testing::shell;

std::string script(const std::string& name) {
  return std::string(SEAICE_SOURCE_DIR) + "/experiments/scripts/" + name;
}

Result plotRun(const std::string& args) {
  return shell(std::string(kPython) + " " + script("plot_run.py") + " " + args);
}

bool pythonAvailable() {
  return shell(std::string(kPython) + " -c 'import matplotlib, netCDF4, numpy, scipy'").exit_code ==
         0;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_plot_run_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A lattice of cells drifting in solid-body rotation about (cx, cy), one record a day.
struct SyntheticRun {
  double centre_x, centre_y;  // m
  double half_width;          // m
  double spacing;             // m
  double angular_speed;       // rad/s
  int records;                // daily outputs
};

void writeCells(const fs::path& dir, const SyntheticRun& run, bool polar) {
  seaice::TrajectoryOutputOptions options;
  options.scene_name = polar ? "synthetic-arctic" : "synthetic-box";
  options.start_date = "2024-03-01 00:00:00";
  options.output_interval = kDay;
  options.projection = polar ? "EPSG:3413" : "cartesian";
  options.geographic = polar;
  const seaice::MapProjection projection("EPSG:3413");
  seaice::TrajectoryWriter writer((dir / "cells.nc").string(), options);
  const int per_side = static_cast<int>(2.0 * run.half_width / run.spacing) + 1;
  for (int record = 0; record < run.records; ++record) {
    const double time = record * kDay;              // s
    const double angle = run.angular_speed * time;  // rad
    seaice::IceCells cells;
    std::int64_t id = 0;
    for (int i = 0; i < per_side; ++i) {
      for (int j = 0; j < per_side; ++j, ++id) {
        const double dx = -run.half_width + i * run.spacing;            // m
        const double dy = -run.half_width + j * run.spacing;            // m
        const double rx = dx * std::cos(angle) - dy * std::sin(angle);  // m
        const double ry = dx * std::sin(angle) + dy * std::cos(angle);  // m
        const double area = run.spacing * run.spacing;                  // m^2
        const double thickness = 1.0 + 2.0 * (i + 1.0) / per_side;      // m
        const double compactness = 0.5 + 0.5 * (j + 1.0) / per_side;
        cells.push_back(id, run.centre_x + rx, run.centre_y + ry, -run.angular_speed * ry,
                        run.angular_speed * rx, area, thickness * area, compactness * area, 0.0, 0);
      }
    }
    const std::vector<double> wind(cells.size(), 0.0);  // m/s
    std::vector<double> lon(cells.size()), lat(cells.size());
    if (polar) {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        const auto geographic = projection.inverse({cells.x[k], cells.y[k]});
        lon[k] = geographic.lon_deg;
        lat[k] = geographic.lat_deg;
      }
    }
    writer.append(time, cells, {wind, wind, lon, lat, {}, {}, {}});
  }
  writer.close();
}

void writeSceneToml(const fs::path& dir, double half_width_km) {
  std::ofstream out(dir / "scene.toml");
  out << "[scene]\nname = \"synthetic-box\"\n[domain]\nx_min_km = " << -half_width_km
      << "\nx_max_km = " << half_width_km << "\ny_min_km = " << -half_width_km
      << "\ny_max_km = " << half_width_km << "\n";
}

// Only the /coast group of a restart file: the part the plotting script reads.
void writeCoastRestart(const fs::path& path, const std::vector<double>& x,
                       const std::vector<double>& y) {
  netcdf::File file(path.string(), netcdf::Mode::kCreate);
  const netcdf::Group group = file.defineGroup("coast");
  const netcdf::Dimension dim = group.defineDimension("coast", x.size());
  const netcdf::Variable x_var = group.defineVariable("x", netcdf::Type::kDouble, {dim});
  const netcdf::Variable y_var = group.defineVariable("y", netcdf::Type::kDouble, {dim});
  x_var.write(x);
  y_var.write(y);
  file.close();
}

// A PNG under its final name, with the PNG signature and more than 10 kB (a figure with data;
// an empty matplotlib canvas of this size is a few kB).
void expectFigure(const fs::path& path) {
  ASSERT_TRUE(fs::exists(path)) << path;
  EXPECT_GT(fs::file_size(path), 10000u) << path;
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> header{};
  in.read(header.data(), header.size());
  const std::array<char, 8> png = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  EXPECT_EQ(header, png) << path << " is not a PNG";
  EXPECT_FALSE(fs::exists(path.string() + ".tmp")) << "left behind: " << path << ".tmp";
}

class PlotRun : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!pythonAvailable()) GTEST_SKIP() << kPython << " lacks matplotlib, netCDF4, numpy or scipy";
  }
};

TEST_F(PlotRun, ProjectionMatchesProj) {
  // lon, lat (degrees): the pole, the true-scale latitude, the central meridian, all quadrants.
  const std::vector<std::array<double, 2>> points = {{0.0, 90.0},    {-45.0, 70.0},  {0.0, 70.0},
                                                     {135.0, 80.0},  {-150.0, 75.0}, {100.0, 60.0},
                                                     {-100.0, 45.0}, {20.0, 85.5},   {170.0, 30.0}};
  std::ostringstream args;
  args.precision(17);
  for (const auto& p : points) args << " " << p[0] << "," << p[1];
  const Result r = shell(std::string(kPython) + " " + script("map_geometry.py") + args.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const seaice::MapProjection projection("EPSG:3413");
  std::istringstream lines(r.output);
  for (const auto& p : points) {
    double lon, lat, x, y;
    ASSERT_TRUE(lines >> lon >> lat >> x >> y) << r.output;
    const auto expected = projection.forward(p[0], p[1]);
    // Same ellipsoidal formulas as PROJ's stere: agreement to rounding (1 mm asked).
    EXPECT_NEAR(x, expected.x(), 1e-3) << "lon " << p[0] << " lat " << p[1];
    EXPECT_NEAR(y, expected.y(), 1e-3) << "lon " << p[0] << " lat " << p[1];
  }
}

TEST_F(PlotRun, CartesianRunWithCoastGivesEveryFigure) {
  const fs::path dir = scratch("box");
  // 600 km box, 50 km lattice, a full turn in 100 days, 5 daily outputs: shorter than 10 days.
  writeCells(dir, {0.0, 0.0, 300.0e3, 50.0e3, 2.0 * M_PI / (100.0 * kDay), 5}, false);
  writeSceneToml(dir, 500.0);
  std::vector<double> coast_x, coast_y;  // m
  for (int k = -50; k <= 50; ++k) {
    coast_x.push_back(k * 10.0e3);
    coast_y.push_back(-500.0e3);
  }
  writeCoastRestart(dir / "restart_2024-03-05T000000.nc", coast_x, coast_y);
  const Result r = plotRun(dir.string() + " --grid-km 100 --dates 2024-03-02,2024-03-05");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path figures = dir / "figures";
  for (const char* name : {"trajectories_10day.png", "trajectories_30day_mean_velocity.png",
                           "thickness_2024-03-02.png", "compactness_2024-03-02.png",
                           "thickness_2024-03-05.png", "compactness_2024-03-05.png"}) {
    expectFigure(figures / name);
  }
}

TEST_F(PlotRun, PolarRunGivesEveryFigureInOutputDirectory) {
  const fs::path dir = scratch("arctic");
  // Cells over the Beaufort Sea (x -1000 km, y 500 km in EPSG:3413), 12 daily outputs.
  writeCells(dir, {-1000.0e3, 500.0e3, 600.0e3, 100.0e3, 2.0 * M_PI / (60.0 * kDay), 12}, true);
  const fs::path figures = dir / "elsewhere";
  const Result r = plotRun(dir.string() + " --output " + figures.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Default dates: the first and the last output.
  for (const char* name : {"trajectories_10day.png", "trajectories_30day_mean_velocity.png",
                           "thickness_2024-03-01.png", "compactness_2024-03-01.png",
                           "thickness_2024-03-12.png", "compactness_2024-03-12.png"}) {
    expectFigure(figures / name);
  }
}

TEST_F(PlotRun, MissingRunDirectoryIsNamed) {
  const fs::path dir = fs::temp_directory_path() / "seaice_plot_run_no_such_dir";
  fs::remove_all(dir);
  const Result r = plotRun(dir.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(dir.string()), std::string::npos) << r.output;
}

TEST_F(PlotRun, DirectoryWithoutCellsIsNotARun) {
  const fs::path dir = scratch("not_a_run");
  const Result r = plotRun(dir.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find((dir / "cells.nc").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a run directory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "figures"));
}

TEST_F(PlotRun, CorruptCellsFileIsNamed) {
  const fs::path dir = scratch("corrupt");
  std::ofstream(dir / "cells.nc") << "not netcdf";
  const Result r = plotRun(dir.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find((dir / "cells.nc").string()), std::string::npos) << r.output;
}

TEST_F(PlotRun, BadDatesAreNamed) {
  const fs::path dir = scratch("bad_dates");
  writeCells(dir, {0.0, 0.0, 200.0e3, 50.0e3, 1.0e-6, 3}, false);
  Result r = plotRun(dir.string() + " --dates 2024-13-45");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--dates"), std::string::npos) << r.output;
  r = plotRun(dir.string() + " --dates 2030-01-01");  // after the run's 3 days
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("outside the run"), std::string::npos) << r.output;
  r = plotRun(dir.string() + " --grid-km -5");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--grid-km"), std::string::npos) << r.output;
}

}  // namespace
