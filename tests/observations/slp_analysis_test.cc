// SLP analysis: OI recovers an analytic pressure field sampled at synthetic and real buoy
// positions; the geostrophic wind of analytic fields matches its formula; loader QC counts;
// NetCDF output.
#include "seaice/observations/slp_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/time_utils.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

// Analytic SLP (Pa) on the plane: 1010 hPa, a linear gradient of 6 hPa per 1000 km along x and
// -4 hPa per 1000 km along y, and a Gaussian low of depth 25 hPa, radius 900 km, centred at
// (400 km, -300 km).
struct AnalyticPressure {
  double p0 = 1010e2;                    // Pa
  double a = 6e2 / 1e6, b = -4e2 / 1e6;  // Pa/m
  double depth = 25e2;                   // Pa
  double radius = 900e3;                 // m
  double cx = 400e3, cy = -300e3;        // m
  double operator()(double x, double y) const {
    const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
    return p0 + a * x + b * y - depth * std::exp(-0.5 * r2 / (radius * radius));
  }
  Eigen::Vector2d gradient(double x, double y) const {  // Pa/m (grid metres)
    const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
    const double g = depth * std::exp(-0.5 * r2 / (radius * radius)) / (radius * radius);
    return {a + g * (x - cx), b + g * (y - cy)};
  }
};

struct RecoveryError {
  double rms = 0.0, max = 0.0;  // Pa
  std::size_t points = 0;
};

// Error of the analysis on grid points whose analysis error is below `covered` (the data-covered
// area as the OI itself sees it).
RecoveryError recoveryError(const SlpAnalysisResult& result, const AnalyticPressure& truth,
                            double covered /* Pa */) {
  RecoveryError e;
  const DailySlpField& day = result.days.at(0);
  for (std::size_t j = 0; j < result.grid.ny(); ++j)
    for (std::size_t i = 0; i < result.grid.nx(); ++i) {
      const auto jj = static_cast<Eigen::Index>(j), ii = static_cast<Eigen::Index>(i);
      if (day.slp_error(jj, ii) > covered) continue;
      const double diff = day.slp(jj, ii) - truth(result.grid.x[i], result.grid.y[j]);
      e.rms += diff * diff;
      e.max = std::max(e.max, std::abs(diff));
      ++e.points;
    }
  if (e.points) e.rms = std::sqrt(e.rms / static_cast<double>(e.points));
  return e;
}

const double kDay = daysFromDateString("2024-03-15") * 86400.0;  // s

TEST(SlpAnalysis, SingleObservationMatchesOiFormula) {
  // One observation: analysis at it = b + sb^2/(sb^2+so^2) d, error^2 = sb^2 so^2/(sb^2+so^2).
  const double sb2 = 64e4, so2 = 1e4;  // Pa^2
  OptimalInterpolation oi(CovarianceModel::kSoar, 850e3, sb2);
  std::vector<PointObservation> obs = {{100e3, 200e3, 1000e2, so2}};
  Eigen::VectorXd analysis, error;
  const double background = 1013e2;  // Pa
  oi.analyse(obs, {}, background, {1.0}, {Point2(100e3, 200e3), Point2(950e3, 200e3)}, {1.0, 1.0},
             &analysis, &error);
  const double gain = sb2 / (sb2 + so2);
  EXPECT_NEAR(analysis(0), background + gain * (1000e2 - background), 1e-9);
  EXPECT_NEAR(error(0), std::sqrt(sb2 * so2 / (sb2 + so2)), 1e-9);
  // At one length scale the SOAR correlation is 2/e.
  const double rho = 2.0 / std::exp(1.0);
  EXPECT_NEAR(analysis(1), background + rho * gain * (1000e2 - background), 1e-9);
  EXPECT_NEAR(error(1), std::sqrt(sb2 - rho * rho * sb2 * sb2 / (sb2 + so2)), 1e-9);
}

TEST(SlpAnalysis, RecoversAnalyticFieldAtSyntheticPositions) {
  // 90 buoys uniformly over a disc of 2200 km around the pole (fixed seed), 24 hourly records
  // each at a fixed position, exact pressures.
  const MapProjection projection;
  const AnalyticPressure truth;
  std::mt19937 rng(20240315);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<PressureObservation> observations;
  for (int k = 0; k < 90; ++k) {
    const double r = 2200e3 * std::sqrt(unit(rng)), theta = 2.0 * M_PI * unit(rng);  // m, rad
    const Point2 xy(r * std::cos(theta), r * std::sin(theta));
    const LonLat ll = projection.inverse(xy);
    for (int hour = 0; hour < 24; ++hour) {
      PressureObservation o;
      o.unix_time = kDay + hour * 3600.0;
      o.lon_deg = ll.lon_deg;
      o.lat_deg = ll.lat_deg;
      o.pressure = truth(xy.x(), xy.y());
      o.buoy_id = std::to_string(k);
      observations.push_back(o);
    }
  }
  SlpAnalysisOptions options;
  const SlpAnalysisResult result =
      analyseDailySlp(observations, "2024-03-15", "2024-03-16", options);
  ASSERT_EQ(result.days.size(), 1u);
  EXPECT_EQ(result.days[0].n_obs, 90u);
  EXPECT_EQ(result.days[0].n_rejected, 0u);
  // Covered area: analysis error below 2 hPa (a quarter of sigma_b). Measured: RMS 0.35 hPa,
  // max 2.2 hPa over 1558 grid points (the field spans 40 hPa there).
  const RecoveryError e = recoveryError(result, truth, 2e2);
  std::cout << "synthetic positions: RMS " << e.rms / 100 << " hPa, max " << e.max / 100
            << " hPa over " << e.points << " grid points\n";
  EXPECT_GT(e.points, 1200u);
  EXPECT_LT(e.rms, 0.5e2);
  EXPECT_LT(e.max, 3.0e2);
}

TEST(SlpAnalysis, RecoversAnalyticFieldAtRealBuoyPositions) {
  const std::string dir = std::string(SEAICE_SHARED_DATA_DIR) + "/iabp-2024";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "IABP 2024 buoy data not found at " << dir;
  std::vector<PressureObservation> observations =
      loadIabpPressureObservations(dir, "2024-03-15", "2024-03-16", PressureSource::kMeasured);
  ASSERT_GT(observations.size(), 500u);
  const MapProjection projection;
  const AnalyticPressure truth;
  for (PressureObservation& o : observations) {
    const Point2 xy = projection.forward(o.lon_deg, o.lat_deg);
    o.pressure = truth(xy.x(), xy.y());
  }
  const SlpAnalysisResult result =
      analyseDailySlp(observations, "2024-03-15", "2024-03-16", SlpAnalysisOptions{});
  ASSERT_EQ(result.days.size(), 1u);
  // Covered area as above. Measured on 2024-03-15 (68 buoys): RMS 0.63 hPa, max 3.1 hPa over
  // 959 grid points.
  const RecoveryError e = recoveryError(result, truth, 2e2);
  std::cout << "real positions 2024-03-15: " << result.days[0].n_obs << " buoys, RMS "
            << e.rms / 100 << " hPa, max " << e.max / 100 << " hPa over " << e.points
            << " grid points\n";
  EXPECT_GT(e.points, 600u);
  EXPECT_LT(e.rms, 0.8e2);
  EXPECT_LT(e.max, 4.0e2);
}

TEST(SlpAnalysis, BuddyCheckRejectsTheCorruptedObservation) {
  const AnalyticPressure truth;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-1500e3, 1500e3);
  std::vector<PointObservation> obs;
  for (int k = 0; k < 60; ++k) {
    const double x = coord(rng), y = coord(rng);
    obs.push_back({x, y, truth(x, y), 1e4});
  }
  obs[17].value += 12e2;  // a 12 hPa error: inside the background check, far outside buddies
  OptimalInterpolation oi(CovarianceModel::kSoar, 850e3, 64e4);
  double mean = 0.0;
  for (const auto& o : obs) mean += o.value / static_cast<double>(obs.size());
  std::size_t n_background = 0, n_buddy = 0;
  const std::vector<bool> rejected = oi.qualityControl(
      obs, mean, std::vector<double>(obs.size(), 1.0), 4.0, 5.0, &n_background, &n_buddy);
  EXPECT_EQ(n_background, 0u);
  EXPECT_EQ(n_buddy, 1u);
  EXPECT_TRUE(rejected[17]);
}

TEST(GeostrophicWind, LinearPressureWithConstantCoriolisIsExact) {
  SlpAnalysisOptions options;
  options.extent = 1000e3;
  const SlpGrid base = makeSlpGrid(options, MapProjection());
  SlpGrid grid = base;
  grid.coriolis.setConstant(1.4e-4);  // 1/s
  grid.scale_factor.setConstant(1.0);
  const double a = 2e-3, b = -1e-3;  // Pa/m
  Eigen::MatrixXd p(grid.ny(), grid.nx());
  for (std::size_t j = 0; j < grid.ny(); ++j)
    for (std::size_t i = 0; i < grid.nx(); ++i)
      p(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) =
          1e5 + a * grid.x[i] + b * grid.y[j];
  Eigen::MatrixXd ug, vg;
  geostrophicWind(grid, p, 1.3, 20.0, &ug, &vg);
  const double expected_u = -b / (1.3 * 1.4e-4), expected_v = a / (1.3 * 1.4e-4);  // m/s
  EXPECT_NEAR((ug.array() - expected_u).abs().maxCoeff(), 0.0, 1e-9);              // edges included
  EXPECT_NEAR((vg.array() - expected_v).abs().maxCoeff(), 0.0, 1e-9);
}

TEST(GeostrophicWind, GaussianLowMatchesFormulaToSecondOrder) {
  // Real f and map scale factor; G = m/(rho f) k x grad p with the analytic gradient. Centred
  // differences have error (h^2/6) p''': with h = 100 km, R = 900 km below 1 % of max |G|.
  const SlpGrid grid = makeSlpGrid(SlpAnalysisOptions{}, MapProjection());
  const AnalyticPressure truth;
  Eigen::MatrixXd p(grid.ny(), grid.nx());
  for (std::size_t j = 0; j < grid.ny(); ++j)
    for (std::size_t i = 0; i < grid.nx(); ++i)
      p(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = truth(grid.x[i], grid.y[j]);
  Eigen::MatrixXd ug, vg;
  geostrophicWind(grid, p, 1.3, 20.0, &ug, &vg);
  double max_error = 0.0, max_speed = 0.0;  // m/s
  for (std::size_t j = 1; j + 1 < grid.ny(); ++j)
    for (std::size_t i = 1; i + 1 < grid.nx(); ++i) {
      const auto jj = static_cast<Eigen::Index>(j), ii = static_cast<Eigen::Index>(i);
      const Eigen::Vector2d g = truth.gradient(grid.x[i], grid.y[j]);
      const double factor = grid.scale_factor(jj, ii) / (1.3 * grid.coriolis(jj, ii));
      const Eigen::Vector2d expected(-factor * g.y(), factor * g.x());
      max_error = std::max(max_error, (Eigen::Vector2d(ug(jj, ii), vg(jj, ii)) - expected).norm());
      max_speed = std::max(max_speed, expected.norm());
    }
  std::cout << "Gaussian low: max |G| " << max_speed << " m/s, max error " << max_error << " m/s\n";
  EXPECT_GT(max_speed, 10.0);
  EXPECT_LT(max_error, 0.01 * max_speed);  // measured 0.047 of 12.8 m/s (0.37 %)
}

TEST(GeostrophicWind, ScaleFactorOfEpsg3413) {
  const MapProjection projection;
  // True scale at the standard parallel 70 N; at the pole k0 = 0.9700 (ellipsoidal value, Snyder
  // 1987 eq. 21-34 with t_c of 70 N).
  EXPECT_NEAR(projectionScaleFactor(projection, 10.0, 70.0), 1.0, 1e-5);
  EXPECT_NEAR(projectionScaleFactor(projection, -100.0, 89.9999), 0.9700, 5e-4);
  EXPECT_GT(projectionScaleFactor(projection, 0.0, 55.0), 1.05);
}

fs::path makeTempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("seaice_slp_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(PressureLoader, QualityControlCounts) {
  const fs::path dir = makeTempDir("qc");
  {
    std::ofstream out(dir / "12345.csv");
    out << "BuoyID,Year,Hour,Min,DOY,POS_DOY,Lat,Lon,BP,Ts,Ta,iIceC,iBP,iTs,iTa_2m,iWindE_0Layer,"
           "iWindN_0Layer\n";
    // line 2: good (both values)
    out << "12345,2024,0,0,75.0,75.0,85.0,10.0,1012.5,-999,-20,1,1012.0,-20,-20,3.0,-1.0\n";
    // line 3: BP missing
    out << "12345,2024,1,0,75.0417,75.0417,85.0,10.1,-999,-999,-20,1,1011.0,-20,-20,3.0,-1.0\n";
    // line 4: latitude sentinel
    out << "12345,2024,2,0,75.0833,75.0833,119.715,10.2,1012,-999,-20,1,1011.0,-20,-20,3,-1\n";
    // line 5: implausible BP (850 hPa)
    out << "12345,2024,3,0,75.125,75.125,85.0,10.3,850.0,-999,-20,1,1011.0,-20,-20,3,-1\n";
    // line 6: repeated time (same as line 5)
    out << "12345,2024,3,0,75.125,75.125,85.0,10.3,1012.0,-999,-20,1,1011.0,-20,-20,3,-1\n";
    // line 7: too few fields
    out << "12345,2024,4,0,75.1667,75.1667,85.0\n";
    // line 8: not a number
    out << "12345,2024,5,0,75.2083,75.2083,85.0,abc,1012.0,-999,-20,1,1011.0,-20,-20,3,-1\n";
    // line 9: outside the period (the next day)
    out << "12345,2024,0,0,76.0,76.0,85.0,10.3,1012.0,-999,-20,1,1011.0,-20,-20,3,-1\n";
  }
  PressureQcCounts counts;
  const auto obs = loadIabpPressureObservations(dir.string(), "2024-03-15", "2024-03-16",
                                                PressureSource::kBoth, &counts);
  EXPECT_EQ(counts.files, 1u);
  EXPECT_EQ(counts.rows, 8u);
  EXPECT_EQ(counts.unreadable_rows, 2u);
  EXPECT_EQ(counts.invalid_position, 1u);
  EXPECT_EQ(counts.non_increasing_time, 1u);
  EXPECT_EQ(counts.outside_period, 1u);
  EXPECT_EQ(counts.missing_pressure, 1u);      // line 3 BP
  EXPECT_EQ(counts.implausible_pressure, 1u);  // line 5 BP
  EXPECT_EQ(counts.accepted, 4u);              // line 2 BP, iBP; line 3 iBP; line 5 iBP
  ASSERT_EQ(obs.size(), 4u);
  EXPECT_DOUBLE_EQ(obs[0].pressure, 101250.0);
  EXPECT_FALSE(obs[0].from_reanalysis);
  EXPECT_TRUE(obs[1].from_reanalysis);
  EXPECT_DOUBLE_EQ(obs[0].wind_east, 3.0);
  // 2024-03-15 is DOY 75.
  EXPECT_DOUBLE_EQ(obs[0].unix_time, kDay);
  ASSERT_EQ(counts.messages.size(), 2u);
  EXPECT_NE(counts.messages[0].find("12345.csv:7"), std::string::npos) << counts.messages[0];
  EXPECT_NE(counts.messages[1].find("12345.csv:8: unreadable Lon"), std::string::npos)
      << counts.messages[1];

  const auto measured = loadIabpPressureObservations(dir.string(), "2024-03-15", "2024-03-16",
                                                     PressureSource::kMeasured);
  EXPECT_EQ(measured.size(), 1u);
  fs::remove_all(dir);
}

TEST(PressureLoader, MalformedFileIsNamed) {
  const fs::path dir = makeTempDir("bad");
  { std::ofstream(dir / "999.csv") << "BuoyID,Year,DOY,Lat,Lon\n1,2024,1.0,80,0\n"; }
  try {
    loadIabpPressureObservations(dir.string(), "2024-01-01", "2024-01-02");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("999.csv:1: header lacks column BP"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(loadIabpPressureObservations((dir / "none").string(), "2024-01-01", "2024-01-02"),
               std::runtime_error);
  EXPECT_THROW(parsePressureSource("ERA5"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(SlpNetcdf, WritesCfFileAndRenames) {
  const fs::path dir = makeTempDir("nc");
  SlpAnalysisOptions options;
  options.extent = 500e3;
  std::vector<PressureObservation> observations;
  for (int hour = 0; hour < 24; ++hour)
    observations.push_back({kDay + hour * 3600.0, 0.0, 88.0, 1005e2, "a", 1.0, 2.0, false});
  const SlpAnalysisResult result =
      analyseDailySlp(observations, "2024-03-15", "2024-03-17", options);
  const std::string path = (dir / "slp.nc").string();
  writeSlpNetcdf(path, result, "2024-03-15", options, "test");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  {
    const netcdf::File file(path, netcdf::Mode::kRead);
    ASSERT_TRUE(file.dimension("time").has_value());
    EXPECT_EQ(file.dimension("time")->length, 2u);
    ASSERT_TRUE(file.dimension("x").has_value());
    EXPECT_EQ(file.dimension("x")->length, 11u);
    const netcdf::Variable slp_var = file.requireVariable("slp");
    EXPECT_EQ(slp_var.text("units"), "Pa");
    EXPECT_EQ(slp_var.text("grid_mapping"), "crs");
    const std::vector<float> slp = slp_var.read<float>();
    ASSERT_EQ(slp.size(), 2u * 11u * 11u);
    // Day 1: one buoy, background = its value, so the field is flat at 1005 hPa; day 2: no data,
    // climatology 1013 hPa.
    EXPECT_NEAR(slp[60], 1005e2, 0.25);
    EXPECT_NEAR(slp[121 + 60], 1013e2, 0.25);
    EXPECT_EQ(file.requireVariable("time").read<double>(), (std::vector<double>{0.5, 1.5}));
    EXPECT_EQ(file.requireVariable("crs").numbers("standard_parallel"), std::vector<double>{70.0});
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seaice
