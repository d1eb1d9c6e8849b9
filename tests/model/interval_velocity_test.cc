// cells.nc's mean velocity over the output interval (interval_velocity.h): hand-built cases with
// exact answers, the CF attributes of the written variables, and a run with cell creation and
// merging that must continue bit for bit through a restart at a time that is not an output time.
#include "seaice/model/engine/interval_velocity.h"

#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/restart.h"
#include "seaice/model/io/trajectory_output.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;
constexpr double kMissing = IntervalVelocityTracker::kMissing;

void expectSameBits(const std::vector<double>& a, const std::vector<double>& b, const char* name) {
  ASSERT_EQ(a.size(), b.size()) << name;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << name;
}

IceCells cellsAt(const std::vector<std::int64_t>& ids, const std::vector<double>& x,
                 const std::vector<double>& y) {
  IceCells cells;
  for (std::size_t i = 0; i < ids.size(); ++i)
    cells.push_back(ids[i], x[i], y[i], 0.0, 0.0, 1e10, 1e10, 1e10, 0.0, 0);
  return cells;
}

TEST(IntervalVelocity, DisplacementOverIntervalAndFromBirth) {
  IntervalVelocityTracker tracker;
  std::vector<double> u, v, period;
  // First record at t = 0: no previous record, so every value is missing.
  tracker.record(0.0, cellsAt({1, 2}, {0.0, 1000.0}, {0.0, 0.0}), u, v, period);
  EXPECT_EQ(u, std::vector<double>(2, kMissing));
  EXPECT_EQ(v, std::vector<double>(2, kMissing));
  EXPECT_EQ(period, std::vector<double>(2, kMissing));
  // A step at 6 h: cell 3 is born at (5000, 7000); cell 2 is gone.
  tracker.observe(21600.0, cellsAt({1, 3}, {100.0, 5000.0}, {50.0, 7000.0}));
  // Record at 12 h: cell 1 moved (4320, -8640) m since 0 h; cell 3 moved (2160, 1080) m since its
  // birth at 6 h; cell 4 appears at the record itself (born in the last step): missing.
  tracker.record(43200.0, cellsAt({1, 3, 4}, {4320.0, 7160.0, 0.0}, {-8640.0, 8080.0, 0.0}), u, v,
                 period);
  ASSERT_EQ(u.size(), 3u);
  EXPECT_DOUBLE_EQ(u[0], 0.1);
  EXPECT_DOUBLE_EQ(v[0], -0.2);
  EXPECT_DOUBLE_EQ(period[0], 43200.0);
  EXPECT_DOUBLE_EQ(u[1], 0.1);
  EXPECT_DOUBLE_EQ(v[1], 0.05);
  EXPECT_DOUBLE_EQ(period[1], 21600.0);
  EXPECT_EQ(u[2], kMissing);
  EXPECT_EQ(v[2], kMissing);
  EXPECT_EQ(period[2], kMissing);
  // The next interval starts at the 12 h record, for every cell.
  tracker.record(86400.0, cellsAt({4, 1}, {-864.0, 4320.0}, {432.0, -8640.0}), u, v, period);
  EXPECT_DOUBLE_EQ(u[0], -0.02);
  EXPECT_DOUBLE_EQ(v[0], 0.01);
  EXPECT_EQ(u[1], 0.0);
  EXPECT_EQ(v[1], 0.0);
  EXPECT_DOUBLE_EQ(period[1], 43200.0);
  // Only the live cells are kept: cell 3 is gone.
  const IntervalAnchors anchors = tracker.anchors(cellsAt({1, 4}, {0.0, 0.0}, {0.0, 0.0}));
  EXPECT_EQ(anchors.id, (std::vector<std::int64_t>{1, 4}));
  EXPECT_EQ(anchors.time, (std::vector<double>{86400.0, 86400.0}));
}

TEST(IntervalVelocity, RestoreContinuesAndRefusesRepeatedIds) {
  IntervalVelocityTracker a;
  std::vector<double> u, v, period;
  a.record(0.0, cellsAt({7}, {0.0}, {0.0}), u, v, period);
  a.observe(100.0, cellsAt({7, 8}, {10.0, 50.0}, {0.0, 60.0}));
  IntervalVelocityTracker b;
  b.restore(a.anchors(cellsAt({7, 8}, {10.0, 50.0}, {0.0, 60.0})));
  std::vector<double> ub, vb, pb;
  const IceCells later = cellsAt({7, 8}, {30.0, 70.0}, {20.0, 100.0});
  a.record(200.0, later, u, v, period);
  b.record(200.0, later, ub, vb, pb);
  EXPECT_EQ(u, ub);
  EXPECT_EQ(v, vb);
  EXPECT_EQ(period, pb);
  EXPECT_DOUBLE_EQ(u[1], 0.2);  // (70 - 50) m / 100 s since the birth at 100 s
  EXPECT_DOUBLE_EQ(v[1], 0.4);

  IntervalAnchors repeated;
  repeated.id = {3, 3};
  repeated.x = repeated.y = repeated.time = {0.0, 1.0};
  try {
    b.restore(repeated);
    FAIL() << "repeated ids accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell id 3"), std::string::npos) << e.what();
  }
  repeated.id = {3};
  EXPECT_THROW(b.restore(repeated), std::invalid_argument);
}

TEST(IntervalVelocity, AnchorsRoundTripThroughARestartFileBitForBit) {
  const fs::path dir = fs::temp_directory_path() / ("seaice_anchor_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "restart.nc").string();
  RestartState state;
  state.output_anchors.id = {5, -2, 1LL << 40};
  state.output_anchors.x = {0.1, -1e300, 5e-324};  // a subnormal survives too
  state.output_anchors.y = {-0.0, 3.0, 1.0 / 3.0};
  state.output_anchors.time = {43200.0, 0.0, 86400.5};
  writeRestart(path, state);
  const IntervalAnchors back = readRestart(path).output_anchors;
  EXPECT_EQ(back.id, state.output_anchors.id);
  expectSameBits(back.x, state.output_anchors.x, "x");
  expectSameBits(back.y, state.output_anchors.y, "y");
  expectSameBits(back.time, state.output_anchors.time, "time");
  state.output_anchors.time.pop_back();
  EXPECT_THROW(writeRestart(path, state), std::invalid_argument);
  state.output_anchors = {};
  writeRestart(path, state);
  EXPECT_EQ(readRestart(path).output_anchors.size(), 0u);
  fs::remove_all(dir);
}

// --- reading cells.nc back ---

struct CellsFile {
  std::map<std::string, std::vector<double>> real;
  std::vector<long long> id;
  std::map<std::string, std::map<std::string, std::string>> text;  // variable -> attribute
  std::map<std::string, double> fill;                              // variable -> _FillValue
};

CellsFile readCells(const std::string& path) {
  const netcdf::File file(path, netcdf::Mode::kRead);
  CellsFile out;
  for (const char* name :
       {"time", "x", "y", "u", "v", "u_mean", "v_mean", "mean_velocity_interval"}) {
    const netcdf::Variable var = file.requireVariable(name);
    out.real[name] = var.read<double>();
    for (const char* attribute : {"units", "long_name", "standard_name", "cell_methods"})
      out.text[name][attribute] = var.text(attribute).value_or("");
    if (const std::vector<double> fill = var.numbers("_FillValue"); !fill.empty())
      out.fill[name] = fill[0];
  }
  out.id = file.requireVariable("cell_id").read<long long>();
  return out;
}

TEST(IntervalVelocity, WriterDefinesCfAttributesAndWritesMissingWhenAbsent) {
  const fs::path dir = fs::temp_directory_path() / ("seaice_interval_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "cells.nc").string();
  {
    TrajectoryWriter writer(path, TrajectoryOutputOptions{});
    const IceCells cells = cellsAt({1, 2}, {0.0, 1.0}, {0.0, 1.0});
    const std::vector<double> zero(2, 0.0), u_mean = {0.25, kMissing}, v_mean = {-0.5, kMissing},
                                            interval = {3600.0, kMissing};
    TrajectoryExtras with;
    with.wind_u = with.wind_v = zero;
    with.u_mean = u_mean;
    with.v_mean = v_mean;
    with.mean_velocity_interval = interval;
    writer.append(0.0, cells, with);
    TrajectoryExtras without;  // no mean velocities given: all missing
    without.wind_u = without.wind_v = zero;
    writer.append(3600.0, cells, without);
    writer.close();
  }
  const CellsFile f = readCells(path);
  EXPECT_EQ(f.real.at("u_mean"), (std::vector<double>{0.25, kMissing, kMissing, kMissing}));
  EXPECT_EQ(f.real.at("v_mean"), (std::vector<double>{-0.5, kMissing, kMissing, kMissing}));
  EXPECT_EQ(f.real.at("mean_velocity_interval"),
            (std::vector<double>{3600.0, kMissing, kMissing, kMissing}));
  for (const char* name : {"u_mean", "v_mean", "mean_velocity_interval"}) {
    ASSERT_TRUE(f.fill.count(name)) << name;
    EXPECT_EQ(f.fill.at(name), kMissing) << name;
  }
  EXPECT_EQ(f.fill.count("u"), 0u);
  EXPECT_EQ(f.text.at("u_mean").at("units"), "m s-1");
  EXPECT_EQ(f.text.at("mean_velocity_interval").at("units"), "s");
  EXPECT_EQ(f.text.at("u_mean").at("cell_methods"), "time: mean");
  EXPECT_EQ(f.text.at("u").at("cell_methods"), "time: point");
  EXPECT_EQ(f.text.at("u_mean").at("standard_name"), "sea_ice_x_velocity");
  EXPECT_NE(f.text.at("u").at("long_name").find("instantaneous"), std::string::npos);
  EXPECT_NE(f.text.at("u_mean").at("long_name").find("mean ice velocity over the preceding"),
            std::string::npos);
  fs::remove_all(dir);
}

// A closed box with the ice pushed into one corner: cells are removed, merged and created in the
// open water left behind, so every case of the bookkeeping occurs.
const char* kBoxScene = R"(
[scene]
name = "box"
start_date = "2000-01-01"
duration_days = 10.0
[forcing.wind]
u_m_per_s = 15.0
v_m_per_s = 10.0
[output]
interval_hours = 24.0
[domain]
x_max_km = 800.0
y_max_km = 800.0
west = "wall"
east = "wall"
south = "wall"
north = "wall"
)";

TEST(IntervalVelocity, RunMatchesItsTrajectoryAndContinuesBitForBitThroughARestart) {
  const fs::path base =
      fs::temp_directory_path() / ("seaice_interval_run_" + std::to_string(getpid()));
  fs::remove_all(base);
  const Scene scene = parseScene(kBoxScene, "box", {});
  omp_set_num_threads(1);
  SimulationOptions whole;
  whole.output_dir = (base / "whole").string();
  whole.quiet = true;
  runSimulation(scene, whole);
  // Split at 5.5 days, half a day after the day-5 record: the cells born in between must keep
  // their birth positions through the restart file.
  SimulationOptions first = whole;
  first.output_dir = (base / "split").string();
  first.days = 5.5;
  runSimulation(scene, first);
  SimulationOptions second = first;
  second.days = 4.5;
  second.restart_file = (base / "split" / "restart_2000-01-06T120000.nc").string();
  ASSERT_TRUE(fs::exists(second.restart_file));
  EXPECT_GT(readRestart(second.restart_file).output_anchors.size(), 0u);
  runSimulation(scene, second);

  const CellsFile a = readCells((base / "whole" / "cells.nc").string());
  const CellsFile b = readCells((base / "split" / "cells.nc").string());
  ASSERT_EQ(a.id, b.id);
  for (const auto& [name, values] : a.real) expectSameBits(values, b.real.at(name), name.c_str());

  // Against the file's own trajectory: the displacement since the cell's previous record over the
  // time since then; a first record at t = 0 is missing; a first record later is a cell born
  // inside the interval, averaged over less than the interval.
  const auto& t = a.real.at("time");
  const auto& x = a.real.at("x");
  const auto& y = a.real.at("y");
  const auto& um = a.real.at("u_mean");
  const auto& vm = a.real.at("v_mean");
  const auto& period = a.real.at("mean_velocity_interval");
  std::map<long long, std::size_t> previous;
  long checked = 0, born_inside = 0, born_at_record = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto it = previous.find(a.id[i]);
    if (it != previous.end()) {
      const std::size_t p = it->second;
      const double dt = t[i] - t[p];
      ASSERT_EQ(period[i], dt) << "record " << i;
      EXPECT_NEAR(um[i], (x[i] - x[p]) / dt, 1e-12) << "record " << i;
      EXPECT_NEAR(vm[i], (y[i] - y[p]) / dt, 1e-12) << "record " << i;
      ++checked;
    } else if (t[i] == 0.0) {
      EXPECT_EQ(um[i], kMissing);
      EXPECT_EQ(period[i], kMissing);
    } else if (period[i] == kMissing) {
      EXPECT_EQ(um[i], kMissing);  // born in the step that ends at the record
      ++born_at_record;
    } else {
      EXPECT_GT(period[i], 0.0);
      EXPECT_LT(period[i], 86400.0);
      EXPECT_TRUE(std::isfinite(um[i]) && std::isfinite(vm[i]));
      ++born_inside;
    }
    previous[a.id[i]] = i;
  }
  std::cout << checked << " records checked against their displacement, " << born_inside
            << " born inside an interval, " << born_at_record << " born at a record\n";
  EXPECT_GT(checked, 100);
  EXPECT_GT(born_inside + born_at_record, 0);
  fs::remove_all(base);
}

}  // namespace
}  // namespace seaice
