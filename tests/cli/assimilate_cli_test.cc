// End-to-end tests of `seaice assimilate`: one day of the pan-Arctic 2024 scene nudged toward
// half of the project's 6-hourly IABP subset (data/iabp-2024-6h) writes every output, and bad
// input (a missing buoys file, a bad --split, an unknown --set key) exits non-zero with a
// message naming the problem and leaves no assimilation.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_shell.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/netcdf_file.h"

namespace {

namespace fs = std::filesystem;

using Result = seaice::testing::ShellResult;

Result run(const std::string& args) { return seaice::testing::seaice(args); }

const std::string kScene = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/arctic-2024.toml";
const std::string kBuoys = std::string(SEAICE_SOURCE_DIR) + "/data/iabp-2024-6h";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_assimilate_cli_" + name);
  fs::remove_all(p);
  return p;
}

// Runs from the source directory: the scene's data paths are relative to it.
std::string command(const std::string& args) {
  return "assimilate " + kScene + " " + args + " -q --threads 1";
}

// Debian's cdo and xarray (scripts/packages.txt) read a gridded file on the map: cdo finds the
// grid mapping and a curvilinear grid, xarray the 2-D lat/lon as coordinates of `field`.
void expectMappedForCdoAndXarray(const fs::path& path, const std::string& field) {
  const Result cdo = seaice::testing::shell("cdo sinfo " + path.string() + " 2>&1");
  ASSERT_EQ(cdo.exit_code, 0) << cdo.output;
  EXPECT_NE(cdo.output.find("mapping : polar_stereographic"), std::string::npos) << cdo.output;
  EXPECT_NE(cdo.output.find("curvilinear"), std::string::npos) << cdo.output;
  const Result xr = seaice::testing::shell(
      "/usr/bin/python3 -c \"import xarray; d = xarray.open_dataset('" + path.string() +
      "'); print(sorted(d." + field + ".coords), d." + field + ".dims)\" 2>&1");
  ASSERT_EQ(xr.exit_code, 0) << xr.output;
  EXPECT_NE(xr.output.find("['lat', 'lon', 'time', 'x', 'y'] ('time', 'y', 'x')"),
            std::string::npos)
      << xr.output;
}

TEST(AssimilateCli, OneDayWritesEveryOutput) {
  const fs::path out = scratch("good");
  const Result r =
      run(command("--buoys " + kBuoys + " --output " + out.string() + " --days 1 --split 1/2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"cells.nc", "summary.json", "scene.toml", "restart_2024-01-02T000000.nc", "observations.nc",
        "gridded_daily.nc", "assimilation.json", "free/cells.nc", "free/summary.json",
        "free/scene.toml", "free/restart_2024-01-02T000000.nc", "free/observations.nc"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << "left behind: " << entry.path();
  }
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_GT(j["observations"]["used_count"].get<int>(), 10);
  EXPECT_GT(j["observations"]["withheld_count"].get<int>(), 10);
  EXPECT_EQ(j["observations"]["split"], "1/2");
  EXPECT_EQ(j["daily"].size(), 1u);
  EXPECT_GT(j["innovations"]["free"]["withheld"]["count"].get<int>(), 5);
  EXPECT_TRUE(j["settings"].contains("assimilation.time_scale_hours"));
  // gridded_daily.nc carries the CF grid mapping of the plane and 2-D lat/lon (what `cdo sinfo`
  // and xarray need to place it): the first grid point's lat/lon is the projection's inverse.
  {
    const seaice::netcdf::File grid((out / "gridded_daily.nc").string(),
                                    seaice::netcdf::Mode::kRead);
    const auto crs = grid.requireVariable("crs");
    EXPECT_EQ(crs.text("grid_mapping_name").value_or(""), "polar_stereographic");
    EXPECT_EQ(crs.numbers("straight_vertical_longitude_from_pole"), std::vector<double>{-45.0});
    EXPECT_EQ(grid.requireVariable("u").text("coordinates").value_or(""), "lat lon");
    const auto x = grid.requireVariable("x").read<double>();
    const auto y = grid.requireVariable("y").read<double>();
    const auto lat = grid.requireVariable("lat").read<double>();
    const auto lon = grid.requireVariable("lon").read<double>();
    ASSERT_EQ(lat.size(), x.size() * y.size());
    const seaice::LonLat first = seaice::MapProjection("EPSG:3413").inverse({x[0], y[0]});
    EXPECT_NEAR(lat[0], first.lat_deg, 1e-9);
    EXPECT_NEAR(lon[0], first.lon_deg, 1e-9);
    const seaice::LonLat last = seaice::MapProjection("EPSG:3413").inverse({x.back(), y.back()});
    EXPECT_NEAR(lat.back(), last.lat_deg, 1e-9);
  }
  // ... and Debian's cdo and xarray (scripts/packages.txt) read it so: cdo finds the mapping, and
  // xarray the 2-D lat/lon as coordinates of u.
  expectMappedForCdoAndXarray(out / "gridded_daily.nc", "u");
  // The nudged scene is written with its [assimilation] settings.
  std::ifstream scene(out / "scene.toml");
  const std::string text((std::istreambuf_iterator<char>(scene)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("[assimilation]"), std::string::npos);
}

// The 6-hourly buoys with every record from 2 January 00 UTC to 3 January 12 UTC removed: no buoy
// has a daily velocity on 2 and 3 January, and each has a fix interval of 1.5 days or more across
// the outage.
fs::path outageBuoys() {
  const fs::path buoys = scratch("outage_buoys");
  fs::create_directories(buoys);
  for (const auto& entry : fs::directory_iterator(kBuoys)) {
    if (entry.path().extension() != ".csv") continue;  // the provenance notes
    std::ifstream in(entry.path());
    std::ofstream out(buoys / entry.path().filename());
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    while (std::getline(in, line)) {
      // BuoyID,Year,Hour,Min,DOY,...: DOY 2.0 is 2 January 00 UTC.
      std::size_t at = 0;
      for (int comma = 0; comma < 4; ++comma) at = line.find(',', at) + 1;
      const double doy = std::stod(line.substr(at));
      if (doy > 2.0 && doy < 3.5) continue;
      out << line << "\n";
    }
  }
  return buoys;
}

// The withheld buoys at their own fix intervals (--max-fix-interval-days): each interval across the
// outage is scored for the product, the free run and the baselines from the used buoys, as `seaice
// validate` scores them. D under a day, or a negative D, is refused before anything runs.
TEST(AssimilateCli, ScoresTheWithheldBuoysAtTheirFixIntervals) {
  const fs::path buoys = outageBuoys();
  const fs::path out = scratch("fix_intervals");
  const Result r = run(command("--buoys " + buoys.string() + " --output " + out.string() +
                               " --days 5 --split 1/2 --max-fix-interval-days 3"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("fix_intervals_withheld")) << j.dump();
  const auto& f = j["fix_intervals_withheld"];
  EXPECT_EQ(f["max_interval_days"].get<double>(), 3.0);
  EXPECT_TRUE(fs::exists(out / "validation-withheld" / "metrics.json"));
  const auto& scores = f["scores"];
  EXPECT_GT(scores["n_intervals"].get<int>(), 10) << scores.dump();
  EXPECT_GE(scores["mean_interval_days"].get<double>(), 1.5);
  ASSERT_EQ(scores["runs"].size(), 2u);
  for (const auto& run : scores["runs"]) {
    EXPECT_GT(run["rms_vector_difference_m_per_s"].get<double>(), 0.0) << run.dump();
  }
  EXPECT_TRUE(scores["baselines"]["interpolation"].is_object()) << scores["baselines"].dump();
  for (const char* bad : {"0.5", "-1"}) {
    const fs::path refused = scratch("fix_intervals_refused");
    const Result b = run(command("--buoys " + buoys.string() + " --output " + refused.string() +
                                 " --days 1 --max-fix-interval-days " + bad));
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.output;
    EXPECT_NE(b.output.find("--max-fix-interval-days"), std::string::npos) << b.output;
    EXPECT_FALSE(fs::exists(refused / "assimilation.json"));
  }
}

TEST(AssimilateCli, MissingBuoysFileIsRefused) {
  const fs::path out = scratch("missing");
  const Result r =
      run(command("--buoys /nonexistent/buoys.csv --output " + out.string() + " --days 1"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/buoys.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "assimilation.json"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(AssimilateCli, BadSplitIsRefused) {
  const fs::path out = scratch("split");
  const Result r =
      run(command("--buoys " + kBuoys + " --output " + out.string() + " --days 1 --split 3/2"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("3/2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(AssimilateCli, UnknownSetKeyIsRefused) {
  const fs::path out = scratch("set");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 1 --set assimilation.radius=300"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("assimilation.radius"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

std::string fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// --restart on the 2024 Arctic with the real buoys: 1 day, then 1 more from its restart files,
// against 2 days in one go. The day-2 restart files of the nudged and the free run are the same
// bytes, and so is the second day's entry of assimilation.json (measured: both hold).
TEST(AssimilateCli, RestartContinuesBitForBit) {
  const fs::path first = scratch("restart_first"), second = scratch("restart_second"),
                 whole = scratch("restart_whole");
  const std::string common = "--buoys " + kBuoys + " --split 1/2 --days ";
  ASSERT_EQ(run(command(common + "1 --output " + first.string())).exit_code, 0);
  const fs::path restart = first / "restart_2024-01-02T000000.nc";
  const Result r =
      run(command(common + "1 --restart " + restart.string() + " --output " + second.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run(command(common + "2 --output " + whole.string())).exit_code, 0);
  for (const char* f : {"restart_2024-01-03T000000.nc", "free/restart_2024-01-03T000000.nc"}) {
    ASSERT_TRUE(fs::exists(second / f)) << f;
    EXPECT_TRUE(fileBytes(second / f) == fileBytes(whole / f)) << f << " differs";
  }
  std::ifstream in_second(second / "assimilation.json"), in_whole(whole / "assimilation.json");
  const auto js = nlohmann::json::parse(in_second), jw = nlohmann::json::parse(in_whole);
  EXPECT_EQ(js["start"], "2024-01-02T00:00:00");
  EXPECT_EQ(js["restart"]["free"], (first / "free" / "restart_2024-01-02T000000.nc").string());
  ASSERT_EQ(js["daily"].size(), 1u);
  ASSERT_EQ(jw["daily"].size(), 2u);
  EXPECT_EQ(js["daily"][0], jw["daily"][1]);
  EXPECT_GT(js["daily"][0]["nudged"]["used"]["count"].get<int>(), 10);
}

TEST(AssimilateCli, MissingRestartIsRefused) {
  const fs::path out = scratch("restart_missing");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 1 --restart /nonexistent/restart.nc"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--restart /nonexistent/restart.nc"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "assimilation.json"));
}

// The cycled analysis over two days: both cycles in assimilation.json, its run named "analysis".
TEST(AssimilateCli, AnalysisWritesItsCycles) {
  const fs::path out = scratch("analysis");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 2 --split 1/2 --method analysis"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "analysis");
  EXPECT_EQ(j["mode"], "filter");
  EXPECT_TRUE(j.contains("withheld_rms_analysis_m_per_s"));
  EXPECT_FALSE(j.contains("withheld_rms_nudged_m_per_s"));
  ASSERT_EQ(j["analysis"]["cycles"].size(), 2u);
  EXPECT_EQ(j["analysis"]["cycles"][1]["time_s"].get<double>(), 86400.0);
  EXPECT_GT(j["analysis"]["forecast"]["withheld"]["count"].get<int>(), 5);
  EXPECT_GT(j["daily"][1]["analysis"]["withheld"]["count"].get<int>(), 5);
  EXPECT_TRUE(fs::exists(out / "free" / "cells.nc"));
  // The error estimate's calibration at the withheld buoys is reported (a ratio near 1 when the
  // error bars are right).
  EXPECT_GT(j["analysis"]["error_calibration"]["withheld"]["count"].get<int>(), 5);
  EXPECT_GT(j["analysis"]["error_calibration"]["withheld"]["ratio"].get<double>(), 0.0);
  // gridded_daily.nc: thickness and compactness of the analysis, and its velocity error, a
  // standard deviation between the fixes' own (0.004 m/s over a day) and the free run's error.
  const seaice::netcdf::File grid((out / "gridded_daily.nc").string(), seaice::netcdf::Mode::kRead);
  EXPECT_EQ(grid.requireVariable("u").text("ancillary_variables").value_or(""), "velocity_error");
  const auto u = grid.requireVariable("u").read<double>();
  const auto h = grid.requireVariable("thickness").read<double>();
  const auto a = grid.requireVariable("compactness").read<double>();
  const auto e = grid.requireVariable("velocity_error").read<double>();
  ASSERT_EQ(e.size(), u.size());
  long filled = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (u[k] > 1e30) {
      EXPECT_GT(e[k], 1e30) << "an error only where there is a velocity";
      continue;
    }
    ++filled;
    EXPECT_GT(h[k], 0.0);
    EXPECT_LT(h[k], 10.0);
    EXPECT_GT(a[k], 0.0);
    EXPECT_LE(a[k], 1.0 + 1e-9);
    EXPECT_GT(e[k], 0.004);
    EXPECT_LT(e[k], 0.2);
  }
  EXPECT_GT(filled, 100);
  // corrections.nc: the fields of both cycles, the analysed ones with their error (between 0 and
  // the prior's largest sd, 0.2 m/s for the current), and nothing beside the free run.
  const seaice::netcdf::File corrections((out / "corrections.nc").string(),
                                         seaice::netcdf::Mode::kRead);
  EXPECT_EQ(corrections.text("analysis_mode").value_or(""), "filter");
  EXPECT_EQ(corrections.requireVariable("time").read<double>().size(), 2u);
  // The wind's analysed scale (on by default): a drag factor near 1 for each cycle.
  for (double drag : corrections.requireVariable("wind_scale_drag_factor").read<double>()) {
    EXPECT_GT(drag, 0.5);
    EXPECT_LT(drag, 1.5);
  }
  const auto current = corrections.requireVariable("current_correction_u").read<double>();
  const auto current_error =
      corrections.requireVariable("current_correction_error").readMissingAsNaN();
  const auto analysed = corrections.requireVariable("analysed").read<int>();
  double largest = 0.0, smallest_error = 1.0, largest_error = 0.0;
  for (double c : current) largest = std::max(largest, std::abs(c));
  const std::size_t per_cycle = current.size() / 2;
  for (std::size_t k = 0; k < current_error.size(); ++k) {
    if (analysed[k / per_cycle] == 0) continue;
    smallest_error = std::min(smallest_error, current_error[k]);
    largest_error = std::max(largest_error, current_error[k]);
  }
  EXPECT_GT(largest, 1e-3);
  EXPECT_LT(largest, 1.0);
  EXPECT_GE(smallest_error, 0.0);
  EXPECT_LE(largest_error, 0.2 + 1e-9);
  EXPECT_GT(largest_error, smallest_error) << "smaller near the buoys";
  EXPECT_FALSE(fs::exists(out / "free" / "corrections.nc"));
  expectMappedForCdoAndXarray(out / "corrections.nc", "current_correction_u");
  EXPECT_FALSE(fs::exists(out / "free" / "gridded_daily.nc") &&
               seaice::netcdf::File((out / "free" / "gridded_daily.nc").string(),
                                    seaice::netcdf::Mode::kRead)
                   .variable("velocity_error"));
}

// --mode smoother: the filter's run in DIR/filter, the product a run with the corrections Ceres
// smoothed over the window (every window converged), scored beside the filter on its buoy-days.
TEST(AssimilateCli, SmootherWritesTheFilterAndTheSmoothedRun) {
  const fs::path out = scratch("smoother");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 3 --split 1/2 --method analysis --mode smoother"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "filter" / "cells.nc"));
  EXPECT_TRUE(fs::exists(out / "cells.nc"));
  std::ifstream in(out / "assimilation.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["mode"], "smoother");
  const auto& smoother = j["analysis"]["smoother"];
  EXPECT_EQ(smoother["unconverged_windows"].get<int>(), 0);
  ASSERT_GE(smoother["windows"].size(), 1u);
  for (const auto& w : smoother["windows"]) {
    EXPECT_TRUE(w["converged"].get<bool>()) << w.dump();
    EXPECT_LE(w["cost_final"].get<double>(), w["cost_initial"].get<double>());
    EXPECT_GT(w["observations"].get<long>(), 10);
  }
  EXPECT_GT(j["filter"]["withheld"]["count"].get<long>(), 5);
  EXPECT_GT(j["withheld_rms_analysis_m_per_s"].get<double>(), 0.0);
  // Each run's corrections beside it: the smoothed ones differ from the filter's.
  const seaice::netcdf::File smoothed((out / "corrections.nc").string(),
                                      seaice::netcdf::Mode::kRead);
  const seaice::netcdf::File filtered((out / "filter" / "corrections.nc").string(),
                                      seaice::netcdf::Mode::kRead);
  EXPECT_EQ(smoothed.text("analysis_mode").value_or(""), "smoother");
  EXPECT_EQ(filtered.text("analysis_mode").value_or(""), "filter");
  EXPECT_NE(smoothed.requireVariable("wind_correction_u").read<double>(),
            filtered.requireVariable("wind_correction_u").read<double>());
  // --mode without the analysis, or an unknown mode, is refused before anything runs.
  for (const std::string& bad : {std::string(" --method nudging --mode smoother"),
                                 std::string(" --method analysis --mode x")}) {
    const fs::path bad_out = scratch("smoother_bad");
    const Result refused =
        run(command("--buoys " + kBuoys + " --output " + bad_out.string() + " --days 1" + bad));
    EXPECT_EQ(refused.exit_code, 2) << bad << refused.output;
    EXPECT_FALSE(fs::exists(bad_out / "assimilation.json"));
  }
}

TEST(AssimilateCli, AnalysisWithRestartIsRefused) {
  const fs::path out = scratch("analysis_restart");
  const Result r = run(command("--buoys " + kBuoys + " --output " + out.string() +
                               " --days 1 --method analysis --restart " + kScene));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--restart with --method analysis"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "assimilation.json"));
}

// `seaice forecast` over three days of the real scene: one lead day, every baseline (climatology
// included: a map-projected scene), report.md; a bad --lead-days is refused before anything runs.
TEST(ForecastCli, ThreeDaysWriteOneLead) {
  const fs::path out = scratch("forecast");
  const Result r = run("forecast " + kScene + " --buoys " + kBuoys + " --output " + out.string() +
                       " --days 3 --lead-days 1 --split 1/2 --no-figure -q --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "forecast.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["leads"].size(), 1u);
  EXPECT_GT(j["leads"][0]["buoy_days"].get<int>(), 5);
  for (const char* key : {"rms_forecast_m_per_s", "rms_persistence_m_per_s", "rms_free_m_per_s",
                          "rms_climatology_m_per_s"}) {
    EXPECT_GT(j["leads"][0][key].get<double>(), 0.0) << key;
  }
  EXPECT_TRUE(fs::exists(out / "report.md"));
}

TEST(ForecastCli, BadLeadDaysAreRefused) {
  const fs::path out = scratch("forecast_bad");
  const Result r = run("forecast " + kScene + " --buoys " + kBuoys + " --output " + out.string() +
                       " --days 2 --lead-days 0 -q");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--lead-days"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "forecast.json"));
}

// `seaice reanalysis` over two days with two folds: the product (every buoy used) is a run
// directory, each fold withholds its half, and together the folds score every buoy once.
TEST(ReanalysisCli, TwoFoldsScoreEveryBuoyOnce) {
  const fs::path out = scratch("reanalysis");
  const Result r = run("reanalysis " + kScene + " --buoys " + kBuoys + " --output " + out.string() +
                       " --days 2 --folds 2 --region-folds 2 -q --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"cells.nc", "summary.json", "assimilation.json", "gridded_daily.nc", "free/cells.nc",
        "report.md", "folds/1/assimilation.json", "folds/2/assimilation.json",
        "regions/1/assimilation.json", "regions/2/assimilation.json", "corrections.nc",
        "folds/1/corrections.nc"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // The report's figures, where /usr/bin/python3 can draw them (the project's test machines can:
  // scripts/packages.txt), and the report names them.
  std::ifstream report_in(out / "report.md");
  const std::string report((std::istreambuf_iterator<char>(report_in)),
                           std::istreambuf_iterator<char>());
  if (std::system("/usr/bin/python3 -c 'import matplotlib, netCDF4' 2>/dev/null") == 0) {
    EXPECT_TRUE(fs::exists(out / "reanalysis_monthly.png"));
    EXPECT_TRUE(fs::exists(out / "reanalysis_maps.png"));
    EXPECT_NE(report.find("(reanalysis_maps.png)"), std::string::npos) << report;
  } else {
    EXPECT_NE(report.find("No figures"), std::string::npos) << report;
  }
  std::ifstream in(out / "reanalysis.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["mode"], "filter");
  ASSERT_EQ(j["folds"].size(), 2u);
  std::ifstream product_in(out / "assimilation.json");
  const auto product = nlohmann::json::parse(product_in);
  EXPECT_EQ(product["observations"]["withheld_count"].get<long>(), 0);
  long withheld = 0, buoy_days = 0;
  for (const auto& fold : j["folds"]) {
    // A fold withholds one part of two: fewer withheld than used is not what it must be, the
    // halves are near equal.
    EXPECT_GT(fold["used"].get<long>(), 0);
    withheld += fold["withheld"].get<long>();
    buoy_days += fold["buoy_days"].get<long>();
    for (const char* key : {"rms_withheld_m_per_s", "rms_free_m_per_s", "rms_interpolation_m_per_s",
                            "rms_free_plus_oi_m_per_s"}) {
      EXPECT_GT(fold[key].get<double>(), 0.0) << key;
    }
  }
  EXPECT_EQ(withheld, product["observations"]["used_count"].get<long>());
  EXPECT_EQ(j["pooled"]["buoy_days"].get<long>(), buoy_days);
  ASSERT_EQ(j["monthly"].size(), 1u);
  EXPECT_EQ(j["monthly"][0]["month"], "2024-01");
  // The two region folds withhold complementary groups of 500 km blocks: together they score
  // every buoy-day the folds by id score, once.
  ASSERT_EQ(j["regions"].size(), 2u);
  long region_days = 0;
  for (const auto& region : j["regions"]) {
    EXPECT_GT(region["buoy_days"].get<long>(), 0);
    EXPECT_GT(region["rms_withheld_m_per_s"].get<double>(), 0.0);
    region_days += region["buoy_days"].get<long>();
  }
  EXPECT_EQ(region_days, buoy_days);
  EXPECT_EQ(j["region_pooled"]["buoy_days"].get<long>(), buoy_days);
  ASSERT_EQ(j["region_monthly"].size(), 1u);
}

// The analyses of a reanalysis across two MPI ranks (job j on rank j % 2, member_runner.h): the
// same reanalysis.json as on threads in one process but for the wall time and the rank count,
// every job's directory written, and no rank's scratch left.
// Each fold's withheld buoys at their fix intervals (--max-fix-interval-days), pooled over the
// folds: every interval once, the pooled RMS between the folds'.
TEST(ReanalysisCli, PoolsTheFoldsFixIntervals) {
  const fs::path out = scratch("reanalysis_fix_intervals");
  const Result r = run("reanalysis " + kScene + " --buoys " + outageBuoys().string() +
                       " --output " + out.string() +
                       " --days 5 --folds 2 --region-folds 0 --max-fix-interval-days 3 -q "
                       "--threads 2 --no-figure");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "reanalysis.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("fix_intervals")) << j.dump();
  const auto& fix = j["fix_intervals"];
  ASSERT_EQ(fix["folds"].size(), 2u);
  long intervals = 0;
  double lowest = 1e9, highest = 0.0;
  for (const auto& fold : fix["folds"]) {
    std::ifstream fold_in(out / "folds" / std::to_string(fold["fold"].get<int>()) /
                          "assimilation.json");
    const auto a = nlohmann::json::parse(fold_in);
    EXPECT_EQ(fold["intervals"], a["fix_intervals_withheld"]["scores"]["n_intervals"]);
    intervals += fold["intervals"].get<long>();
    lowest = std::min(lowest, fold["analysis_rms_m_per_s"].get<double>());
    highest = std::max(highest, fold["analysis_rms_m_per_s"].get<double>());
  }
  EXPECT_GT(intervals, 20);
  EXPECT_EQ(fix["intervals"].get<long>(), intervals);
  EXPECT_GE(fix["analysis_rms_m_per_s"].get<double>(), lowest);
  EXPECT_LE(fix["analysis_rms_m_per_s"].get<double>(), highest);
  for (const char* key : {"free_rms_m_per_s", "interpolation_rms_m_per_s",
                          "free_plus_interpolated_innovations_rms_m_per_s"}) {
    EXPECT_GT(fix[key].get<double>(), 0.0) << key;
  }
  std::ifstream report(out / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Withheld buoys at their fix intervals"), std::string::npos);
}

TEST(ReanalysisCli, TwoRanksGiveTheThreadedResult) {
  const std::string args = "reanalysis " + kScene + " --buoys " + kBuoys +
                           " --days 2 --folds 2 --region-folds 0 -q --threads 1 --no-figure";
  const fs::path threaded = scratch("reanalysis_threads"), ranks = scratch("reanalysis_ranks");
  const Result one = run(args + " --output " + threaded.string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const Result two = seaice::testing::seaiceOnRanks(2, args + " --output " + ranks.string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto scores = [](const fs::path& dir) {
    std::ifstream in(dir / "reanalysis.json");
    nlohmann::json j = nlohmann::json::parse(in);
    for (const char* key : {"wall_seconds", "ranks", "product"}) j.erase(key);
    for (const char* runs : {"folds", "regions"}) {
      for (auto& run : j[runs]) run.erase("run_directory");
    }
    return j;
  };
  const nlohmann::json a = scores(threaded), b = scores(ranks);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["folds"].size(), 2u);
  std::ifstream in(ranks / "reanalysis.json");
  EXPECT_EQ(nlohmann::json::parse(in)["ranks"].get<int>(), 2);
  for (const char* f :
       {"assimilation.json", "folds/1/assimilation.json", "folds/2/assimilation.json"}) {
    EXPECT_TRUE(fs::exists(ranks / f)) << f;
  }
}

TEST(ReanalysisCli, BadModeAndOneFoldAreRefused) {
  for (const std::string& bad : {std::string("--mode kalman"), std::string("--folds 1")}) {
    const fs::path out = scratch("reanalysis_bad");
    const Result r = run("reanalysis " + kScene + " --buoys " + kBuoys + " --output " +
                         out.string() + " --days 2 -q " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "reanalysis.json"));
  }
}

}  // namespace
