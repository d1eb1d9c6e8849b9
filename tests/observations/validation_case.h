#pragma once
// Test helpers shared by validate_test.cc, validate_fix_intervals_test.cc and
// validate_figures_long_test.cc: crafted runs with a uniform velocity field (still, or
// accelerating) and buoys that move exactly with it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <complex>
#include <filesystem>

#include "model_run_writer.h"
#include "seaice/model/engine/interval_velocity.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/trajectory_output.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"
#include "seaice/observations/validate.h"

namespace seaice {

namespace fs = std::filesystem;
using testing::CellRecord;

inline const Eigen::Vector2d kIce(0.08, -0.05);  // m/s, uniform model-plane ice velocity
inline const std::complex<double> kWindFactor = std::polar(0.02, -0.5);  // ice = factor * wind

// Cells on a 50 km lattice around the buoys, moving at `scale` x kIce from their lattice positions
// at Mar 1 00 UTC (so instantaneous and displacement velocities agree), records at 00 and 12 UTC
// for Mar 1-14 2024, the first record without a mean velocity (as the model writes it).
inline void writeUniformRun(const std::string& dir, double scale) {
  std::vector<CellRecord> records;
  const double day0 = 60.0 * 86400.0;  // Mar 1 from the Jan 1 reference (2024 is a leap year)
  for (int step = 0; step < 28; ++step) {
    long long id = 0;
    const Eigen::Vector2d shift = scale * kIce * (step * 43200.0);
    for (int i = -8; i <= 8; ++i) {
      for (int j = -8; j <= 8; ++j) {
        CellRecord r;
        r.time = day0 + step * 43200.0;
        r.cell_id = id++;
        r.x = -1000e3 + i * 50e3 + shift.x();
        r.y = 1000e3 + j * 50e3 + shift.y();
        r.u = scale * kIce.x();
        r.v = scale * kIce.y();
        if (step > 0) {
          r.u_mean = r.u;
          r.v_mean = r.v;
          r.mean_velocity_interval = 43200.0;
        }
        const std::complex<double> wind = std::complex<double>(kIce.x(), kIce.y()) / kWindFactor;
        r.wind_u = wind.real();
        r.wind_v = wind.imag();
        records.push_back(r);
      }
    }
  }
  testing::writeCellsNc(dir, records);
}

// A buoy moving at exactly kIce in the plane from (x0, y0), hourly, Feb 29 to Mar 15.
inline Trajectory planeBuoy(const std::string& id, double x0, double y0) {
  const MapProjection projection;
  Trajectory t;
  t.id = id;
  const double t0 = unixTime({2024, 2, 29});
  for (int h = 0; h < 24 * 15; ++h) {
    const Point2 p = Point2(x0, y0) + kIce * (h * 3600.0);
    const LonLat geographic = projection.inverse(p);
    t.append(t0 + h * 3600.0, geographic.lat_deg, geographic.lon_deg);
  }
  return t;
}

// An accelerating uniform ice field, p(t) = p0 + c t + a t^2 / 2 from Mar 1 00 UTC (records every
// 12 h to Mar 15 00 UTC), written by the model's own cells.nc writer and interval tracker, with the
// instantaneous velocity written at half its true value (as the coastal smoothing does), and
// buoys that move exactly with the ice. The buoys' daily velocity is c + a (t_d + 12 h); the
// displacement velocity is the same, exactly (speed bias 0, RMS 0); the instantaneous velocity,
// time-averaged over the same day, is half of it (speed bias -0.5, RMS half the mean buoy speed,
// as every day points the same way).
inline const Eigen::Vector2d kStart(0.05, -0.03);        // m/s at Mar 1 00 UTC
inline const Eigen::Vector2d kAcceleration(2e-7, 1e-7);  // m/s^2

inline Eigen::Vector2d acceleratedShift(double seconds_since_march) {
  return kStart * seconds_since_march +
         0.5 * kAcceleration * seconds_since_march * seconds_since_march;
}

inline void writeAcceleratingRun(const std::string& dir) {
  fs::create_directories(dir);
  TrajectoryOutputOptions options;
  options.start_date = "2024-03-01 00:00:00";
  options.projection = "EPSG:3413";
  options.output_interval = 43200.0;
  TrajectoryWriter writer(dir + "/cells.nc", options);
  IntervalVelocityTracker tracker;
  for (int step = 0; step <= 28; ++step) {
    const double t = step * 43200.0;
    const Eigen::Vector2d shift = acceleratedShift(t), velocity = kStart + kAcceleration * t;
    IceCells cells;
    std::int64_t id = 0;
    for (int i = -8; i <= 8; ++i)
      for (int j = -8; j <= 8; ++j)
        cells.push_back(id++, -1000e3 + i * 50e3 + shift.x(), 1000e3 + j * 50e3 + shift.y(),
                        0.5 * velocity.x(), 0.5 * velocity.y(), 2.5e9, 5e9, 2.5e9, 0.0, 0);
    std::vector<double> wind(cells.size(), 5.0), u_mean, v_mean, interval;
    tracker.record(t, cells, u_mean, v_mean, interval);
    TrajectoryExtras extras;
    extras.wind_u = extras.wind_v = wind;
    extras.u_mean = u_mean;
    extras.v_mean = v_mean;
    extras.mean_velocity_interval = interval;
    writer.append(t, cells, extras);
  }
  writer.close();
}

// A buoy moving with that ice from (x0, y0) at Mar 1 00 UTC, with records every `step_hours` from
// `first_hour` (hours after Mar 1 00 UTC) while before `end_hour`: hourly from Feb 29 by default,
// or RGPS-style fixes days apart.
inline Trajectory acceleratingBuoy(const std::string& id, double x0, double y0,
                                   double first_hour = -24.0, double step_hours = 1.0,
                                   double end_hour = 24.0 * 15) {
  const MapProjection projection;
  Trajectory t;
  t.id = id;
  const double march = unixTime({2024, 3, 1});
  for (double h = first_hour; h < end_hour; h += step_hours) {
    const Point2 p = Point2(x0, y0) + acceleratedShift(h * 3600.0);
    const LonLat geographic = projection.inverse(p);
    t.append(march + h * 3600.0, geographic.lat_deg, geographic.lon_deg);
  }
  return t;
}

class ValidateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("seaice_validate_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    writeUniformRun((root_ / "run").string(), 1.0);
    writeUniformRun((root_ / "free").string(), 1.1);
    // Open sea north of the East Siberian Sea (77.5 N, 180 E), away from any land.
    writeTrajectoriesNetcdf((root_ / "buoys.nc").string(),
                            {planeBuoy("A", -1000e3, 1000e3), planeBuoy("B", -980e3, 1020e3),
                             planeBuoy("EXCLUDED", -1020e3, 980e3)});
  }
  void TearDown() override { fs::remove_all(root_); }
  ValidateOptions options() const {
    ValidateOptions o;
    o.runs = {(root_ / "run").string()};
    o.buoys = (root_ / "buoys.nc").string();
    o.output = (root_ / "out").string();
    o.selection.exclude = {"EXCLUDED"};
    o.from = "2024-03-02";
    o.to = "2024-03-08";
    o.figures = false;
    return o;
  }
  fs::path root_;
};

}  // namespace seaice
