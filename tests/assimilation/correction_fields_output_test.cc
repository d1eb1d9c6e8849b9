// corrections.nc (correction_fields_output.h): the fields on the raster against the basis summed
// over every centre, each field's error variance against phi^T Re(P) phi by brute force, and the
// file read back (values, fill where a cycle was not analysed, CF time bounds and grid mapping, the
// wind's scale where it was analysed),
// with bad sizes refused before anything is written.
#include "seaice/assimilation/correction_fields_output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <random>

#include "seaice/model/io/netcdf_file.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

CurrentCorrectionGrid grid4x3() {
  CurrentCorrectionGrid grid;
  grid.x_min = 0.0;
  grid.x_max = 450e3;
  grid.y_min = -150e3;
  grid.y_max = 150e3;
  grid.nx = 4;
  grid.ny = 3;  // 150 km apart
  grid.width_factor = 1.0;
  return grid;
}

Eigen::VectorXcd randomCoefficients(int n, unsigned seed, double size) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0.0, size);
  Eigen::VectorXcd z(n);
  for (int k = 0; k < n; ++k) z(k) = {normal(random), normal(random)};
  return z;
}

// A Hermitian positive definite covariance over [current; wind] (2n x 2n) with cross terms.
Eigen::MatrixXcd randomCovariance(int n, unsigned seed) {
  Eigen::MatrixXcd a(2 * n, 2 * n);
  for (int k = 0; k < 2 * n; ++k) a.col(k) = randomCoefficients(2 * n, seed + k, 1.0);
  return a * a.adjoint() * 1e-3 + Eigen::MatrixXcd::Identity(2 * n, 2 * n) * 1e-4;
}

// The sums run over the centres within 5 R: the rest are below exp(-12.5) = 3.7e-6 of their peak.
TEST(CorrectionFieldsOutput, FieldIsTheBasisSumOverEveryCentre) {
  const CurrentCorrectionGrid grid = grid4x3();
  const GridSpec raster = analysisErrorRaster(grid);
  const Eigen::VectorXcd z = randomCoefficients(grid.centres(), 7, 0.05);
  const std::vector<std::complex<double>> field = correctionOnRaster(grid, z, raster);
  ASSERT_EQ(field.size(), static_cast<std::size_t>(raster.nx * raster.ny));
  double largest = 0.0;
  for (int j = 0; j < raster.ny; ++j) {
    for (int i = 0; i < raster.nx; ++i) {
      const double x = raster.x0 + i * raster.spacing, y = raster.y0 + j * raster.spacing;
      std::complex<double> exact(0.0, 0.0);
      for (int k = 0; k < grid.centres(); ++k) exact += z(k) * grid.basis(k, x, y);
      const std::complex<double> got = field[static_cast<std::size_t>(j) * raster.nx + i];
      EXPECT_NEAR(std::abs(got - exact), 0.0, 4e-6 * z.cwiseAbs().sum()) << i << " " << j;
      largest = std::max(largest, std::abs(exact));
    }
  }
  EXPECT_GT(largest, 0.01);
  EXPECT_THROW(correctionOnRaster(grid, Eigen::VectorXcd::Zero(3), raster), std::invalid_argument);
}

TEST(CorrectionFieldsOutput, ErrorVariancesAreEachFieldsQuadraticForm) {
  const CurrentCorrectionGrid grid = grid4x3();
  const int n = grid.centres();
  const GridSpec raster = analysisErrorRaster(grid);
  const Eigen::MatrixXcd p = randomCovariance(n, 3);
  const AnalysisErrorModel model(grid, p, p, {0.02, -0.01}, 1e-3, 1e-4);
  const CorrectionVariances v = model.rasters(raster).corrections;
  ASSERT_EQ(v.current.size(), static_cast<std::size_t>(raster.nx * raster.ny));
  for (int j = 0; j < raster.ny; j += 3) {
    for (int i = 0; i < raster.nx; i += 3) {
      const double x = raster.x0 + i * raster.spacing, y = raster.y0 + j * raster.spacing;
      Eigen::VectorXd phi(n);
      for (int k = 0; k < n; ++k) phi(k) = grid.basis(k, x, y);
      const double current = phi.dot(p.topLeftCorner(n, n).real() * phi);
      const double wind = phi.dot(p.bottomRightCorner(n, n).real() * phi);
      const std::size_t g = static_cast<std::size_t>(j) * raster.nx + i;
      const double scale = 1e-5 * p.cwiseAbs().maxCoeff() * phi.cwiseAbs().sum();
      EXPECT_NEAR(v.current[g], current, scale) << i << " " << j;
      EXPECT_NEAR(v.wind[g], wind, scale) << i << " " << j;
    }
  }
}

CorrectionFields twoCycles() {
  CorrectionFields fields;
  fields.grid = grid4x3();
  fields.raster = analysisErrorRaster(fields.grid);
  fields.cycle = 43200.0;
  const int n = fields.grid.centres();
  const Eigen::MatrixXcd p = randomCovariance(n, 5);
  const AnalysisErrorModel model(fields.grid, p, p, {0.02, 0.0}, 1e-3, 1e-4);
  CorrectionFieldsCycle analysed;
  analysed.time = 86400.0;
  analysed.analysed = true;
  analysed.coefficients = randomCoefficients(2 * n, 11, 0.05);
  analysed.variances = model.rasters(fields.raster).corrections;
  CorrectionFieldsCycle carried;
  carried.time = 129600.0;
  carried.coefficients = 0.5 * analysed.coefficients;
  fields.cycles = {analysed, carried};
  return fields;
}

TEST(CorrectionFieldsOutput, FileHoldsTheFieldsTheirErrorsAndCfCoordinates) {
  const fs::path path = fs::temp_directory_path() / "seaice_corrections_test.nc";
  fs::remove(path);
  const CorrectionFields fields = twoCycles();
  writeCorrectionFields(path.string(), fields, "EPSG:3413", "2024-01-01", "test");
  const netcdf::File file(path.string(), netcdf::Mode::kRead);
  EXPECT_EQ(file.text("Conventions").value_or(""), "CF-1.8");
  EXPECT_EQ(file.text("analysis_mode").value_or(""), "filter");
  EXPECT_EQ(file.requireVariable("crs").text("grid_mapping_name").value_or(""),
            "polar_stereographic");
  EXPECT_TRUE(file.variable("lat").has_value());
  // 2024-01-01 is day 19723 since 1970; the cycles start 1 and 1.5 days later, half a day long.
  const std::vector<double> time = file.requireVariable("time").read<double>();
  ASSERT_EQ(time.size(), 2u);
  EXPECT_DOUBLE_EQ(time[0], 19724.0);
  EXPECT_DOUBLE_EQ(time[1], 19724.5);
  const std::vector<double> bounds = file.requireVariable("time_bnds").read<double>();
  EXPECT_DOUBLE_EQ(bounds[3], 19725.0);
  EXPECT_EQ(file.requireVariable("analysed").read<int>(), (std::vector<int>{1, 0}));
  const int n = fields.grid.centres();
  const std::size_t points = static_cast<std::size_t>(fields.raster.nx) * fields.raster.ny;
  const std::vector<double> wind_v = file.requireVariable("wind_correction_v").read<double>();
  const std::vector<double> current_u = file.requireVariable("current_correction_u").read<double>();
  const std::vector<double> current_error =
      file.requireVariable("current_correction_error").readMissingAsNaN();
  ASSERT_EQ(wind_v.size(), 2 * points);
  const std::vector<std::complex<double>> wind =
      correctionOnRaster(fields.grid, fields.cycles[0].coefficients.segment(n, n), fields.raster);
  const std::vector<std::complex<double>> current =
      correctionOnRaster(fields.grid, fields.cycles[1].coefficients.segment(0, n), fields.raster);
  for (std::size_t g = 0; g < points; g += 7) {
    EXPECT_DOUBLE_EQ(wind_v[g], wind[g].imag());
    EXPECT_DOUBLE_EQ(current_u[points + g], current[g].real());
    EXPECT_DOUBLE_EQ(current_error[g], std::sqrt(fields.cycles[0].variances.current[g]));
    EXPECT_TRUE(std::isnan(current_error[points + g])) << "no error for a cycle not analysed";
  }
  EXPECT_FALSE(file.variable("wind_scale_drag_factor").has_value());  // not analysed: absent
  // An idealized plane has no grid mapping and no lat/lon; the wind's scale 0.9 turned 10 deg
  // anticlockwise is a drag factor 0.81 and a turning of -10 deg (clockwise positive).
  CorrectionFields scaled = fields;
  scaled.wind_scaled = true;
  scaled.cycles[0].wind_scale = std::polar(0.9, 10.0 * M_PI / 180.0);
  writeCorrectionFields(path.string(), scaled, "cartesian", "2024-01-01", "test");
  const netcdf::File plane(path.string(), netcdf::Mode::kRead);
  EXPECT_FALSE(plane.requireVariable("crs").text("grid_mapping_name").has_value());
  EXPECT_FALSE(plane.variable("lat").has_value());
  const std::vector<double> drag = plane.requireVariable("wind_scale_drag_factor").read<double>();
  const std::vector<double> turning = plane.requireVariable("wind_scale_turning").read<double>();
  ASSERT_EQ(drag.size(), 2u);
  EXPECT_NEAR(drag[0], 0.81, 1e-12);
  EXPECT_NEAR(turning[0], -10.0, 1e-12);
  EXPECT_DOUBLE_EQ(drag[1], 1.0);
  EXPECT_DOUBLE_EQ(turning[1], 0.0);
  fs::remove(path);
}

TEST(CorrectionFieldsOutput, SizesThatDoNotFitAreRefusedAndNothingIsWritten) {
  const fs::path path = fs::temp_directory_path() / "seaice_corrections_bad_test.nc";
  fs::remove(path);
  CorrectionFields fields = twoCycles();
  fields.cycles[0].variances.wind.pop_back();
  EXPECT_THROW(writeCorrectionFields(path.string(), fields, "EPSG:3413", "2024-01-01", "test"),
               std::invalid_argument);
  fields = twoCycles();
  fields.cycles[1].coefficients = Eigen::VectorXcd::Zero(5);
  EXPECT_THROW(writeCorrectionFields(path.string(), fields, "EPSG:3413", "2024-01-01", "test"),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace seaice
