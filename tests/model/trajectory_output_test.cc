// cells.nc writer: records read back with the NetCDF C API, value by value, plus the CF attributes,
// the indexed ragged array, the temporary-file discipline, reopening and error messages.
#include "seaice/model/io/trajectory_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>
#include "seaice/model/io/netcdf_file.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TrajectoryOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("seaice_trajectory_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// Values of a cell at a record, distinct per cell and record, so any mix-up shows.
struct CellValues {
  double x, y, u, v, area, ice_volume, ice_area, wind_u, wind_v, lon, lat;
  std::int32_t tracer;
};
CellValues valuesOf(std::int64_t id, int record) {
  const double k = static_cast<double>(id), r = record;
  CellValues c;
  c.x = 1.0e5 * k + 1.0e3 * r + 0.125;     // m
  c.y = -2.0e5 * k + 7.0e3 * r;            // m
  c.u = 0.01 * k - 0.003 * r;              // m/s
  c.v = -0.02 * k + 0.001 * r;             // m/s
  c.area = 2.5e9 + 1.0e7 * k + 1.0e6 * r;  // m^2
  c.ice_volume = 3.0e9 + 1.0e8 * k;        // m^3
  // Cell 11 is fully covered (compactness exactly 1), the others partly.
  c.ice_area = id == 11 ? c.area : 0.8 * c.area - 1.0e6 * r;  // m^2
  c.wind_u = 5.0 + k;                                         // m/s
  c.wind_v = -3.0 + 0.5 * r;                                  // m/s
  c.lon = -45.0 + k;                                          // degrees
  c.lat = 80.0 + 0.1 * r;                                     // degrees
  c.tracer = static_cast<std::int32_t>(id % 3);
  return c;
}

struct Record {
  IceCells cells;
  std::vector<double> wind_u, wind_v, lon, lat;
  TrajectoryExtras extras() const { return {wind_u, wind_v, lon, lat, {}, {}, {}}; }
};
Record makeRecord(const std::vector<std::int64_t>& ids, int record) {
  Record rec;
  for (std::int64_t id : ids) {
    const CellValues c = valuesOf(id, record);
    rec.cells.push_back(id, c.x, c.y, c.u, c.v, c.area, c.ice_volume, c.ice_area, 0.0, c.tracer);
    rec.wind_u.push_back(c.wind_u);
    rec.wind_v.push_back(c.wind_v);
    rec.lon.push_back(c.lon);
    rec.lat.push_back(c.lat);
  }
  return rec;
}

// Reading helpers over the project's NetCDF wrapper; failures throw.
class NcFile {
 public:
  explicit NcFile(const std::string& path) : file_(path, netcdf::Mode::kRead) {}
  const netcdf::File& file() const { return file_; }
  bool hasVariable(const std::string& name) const { return file_.variable(name).has_value(); }
  std::size_t dimension(const std::string& name) const {
    const auto dimension = file_.dimension(name);
    EXPECT_TRUE(dimension.has_value()) << name;
    return dimension ? dimension->length : 0;
  }
  template <class T>
  std::vector<T> values(const std::string& name, netcdf::Type expected_type) const {
    const netcdf::Variable var = file_.requireVariable(name);
    EXPECT_EQ(var.type(), expected_type) << name;
    EXPECT_EQ(var.dimensions().size(), 1u) << name;
    return var.read<T>();
  }
  std::vector<double> doubles(const std::string& name) const {
    return values<double>(name, netcdf::Type::kDouble);
  }
  // Empty when the attribute is absent.
  std::string text(const std::string& variable, const std::string& attribute) const {
    const auto read = [&](const netcdf::AttributeHolder& owner) {
      const auto info = owner.attribute(attribute);
      if (!info) return std::string();
      EXPECT_EQ(info->type, netcdf::Type::kChar) << variable << ":" << attribute;
      return owner.text(attribute).value_or("");
    };
    if (variable.empty()) return read(file_);
    return read(file_.requireVariable(variable));
  }
  std::vector<std::string> variableNames() const {
    std::vector<std::string> names;
    for (const netcdf::Variable& v : file_.variables()) names.push_back(v.name());
    return names;
  }

 private:
  netcdf::File file_;
};

// Checks every record of a file against valuesOf(), given which cells each record held.
void expectRecords(const NcFile& file, const std::vector<std::vector<std::int64_t>>& records,
                   const std::vector<double>& times, bool geographic) {
  std::size_t total = 0;
  for (const auto& r : records) total += r.size();
  ASSERT_EQ(file.dimension("obs"), total);

  const auto time = file.doubles("time");
  const auto cell_id = file.values<std::int64_t>("cell_id", netcdf::Type::kInt64);
  const auto trajectory_index = file.values<int>("trajectory_index", netcdf::Type::kInt);
  const auto trajectory_id = file.values<std::int64_t>("trajectory_id", netcdf::Type::kInt64);
  const auto tracer = file.values<int>("tracer", netcdf::Type::kInt);
  const auto x = file.doubles("x"), y = file.doubles("y"), u = file.doubles("u"),
             v = file.doubles("v"), area = file.doubles("area"),
             ice_volume = file.doubles("ice_volume"), thickness = file.doubles("thickness"),
             compactness = file.doubles("compactness"), wind_u = file.doubles("wind_u"),
             wind_v = file.doubles("wind_v");
  std::vector<double> lon, lat;
  if (geographic) {
    lon = file.doubles("lon");
    lat = file.doubles("lat");
  }

  // Trajectories are numbered in order of first appearance, each cell exactly once.
  std::vector<std::int64_t> first_seen;
  for (const auto& r : records)
    for (std::int64_t id : r)
      if (std::find(first_seen.begin(), first_seen.end(), id) == first_seen.end())
        first_seen.push_back(id);
  ASSERT_EQ(trajectory_id, first_seen);
  ASSERT_EQ(file.dimension("trajectory"), first_seen.size());

  std::size_t k = 0;
  for (std::size_t r = 0; r < records.size(); ++r) {
    for (std::int64_t id : records[r]) {
      SCOPED_TRACE("record " + std::to_string(r) + " cell " + std::to_string(id));
      const CellValues c = valuesOf(id, static_cast<int>(r));
      EXPECT_EQ(time[k], times[r]);
      EXPECT_EQ(cell_id[k], id);
      ASSERT_GE(trajectory_index[k], 0);
      ASSERT_LT(static_cast<std::size_t>(trajectory_index[k]), trajectory_id.size());
      EXPECT_EQ(trajectory_id[trajectory_index[k]], id);
      EXPECT_EQ(x[k], c.x);
      EXPECT_EQ(y[k], c.y);
      EXPECT_EQ(u[k], c.u);
      EXPECT_EQ(v[k], c.v);
      EXPECT_EQ(area[k], c.area);
      EXPECT_EQ(ice_volume[k], c.ice_volume);
      EXPECT_EQ(thickness[k], c.ice_volume / c.area);  // same operation, so exact
      EXPECT_EQ(compactness[k], std::min(1.0, c.ice_area / c.area));
      EXPECT_EQ(tracer[k], c.tracer);
      EXPECT_EQ(wind_u[k], c.wind_u);
      EXPECT_EQ(wind_v[k], c.wind_v);
      if (geographic) {
        EXPECT_EQ(lon[k], c.lon);
        EXPECT_EQ(lat[k], c.lat);
      }
      ++k;
    }
  }
}

const std::vector<std::vector<std::int64_t>> kRecords = {
    {10, 11, 12},
    {11, 12, 13},  // 10 removed, 13 created
    {13, 11, 14},  // 12 removed, 14 created, order changed
};
const std::vector<double> kTimes = {0.0, 86400.0, 172800.0};  // s

void writeRecords(TrajectoryWriter& writer, std::size_t first, std::size_t last) {
  for (std::size_t r = first; r < last; ++r) {
    const Record rec = makeRecord(kRecords[r], static_cast<int>(r));
    writer.append(kTimes[r], rec.cells, rec.extras());
  }
}

TEST_F(TrajectoryOutputTest, ThreeRecordsReadBackValueByValue) {
  const std::string file_path = path("cells.nc");
  TrajectoryOutputOptions options;
  options.scene_name = "unit test";
  {
    TrajectoryWriter writer(file_path, options);
    writeRecords(writer, 0, 3);
    EXPECT_FALSE(fs::exists(file_path)) << "no final file while writing";
    EXPECT_TRUE(fs::exists(file_path + ".tmp"));
    writer.close();
  }
  EXPECT_TRUE(fs::exists(file_path));
  EXPECT_FALSE(fs::exists(file_path + ".tmp"));

  NcFile file(file_path);
  expectRecords(file, kRecords, kTimes, false);
  EXPECT_FALSE(file.hasVariable("lon"));
  EXPECT_FALSE(file.hasVariable("lat"));
  EXPECT_FALSE(file.hasVariable("crs"));
}

TEST_F(TrajectoryOutputTest, CfAttributesOnEveryVariableAndGlobally) {
  const std::string file_path = path("cells.nc");
  TrajectoryOutputOptions options;
  options.scene_name = "standard";
  options.start_date = "2024-01-01 00:00:00";
  options.output_interval = 43200.0;
  {
    TrajectoryWriter writer(file_path, options);
    writeRecords(writer, 0, 1);
    writer.close();
  }
  NcFile file(file_path);
  EXPECT_EQ(file.file().format(), netcdf::Format::kNetcdf4);

  EXPECT_EQ(file.text("", "Conventions"), "CF-1.8");
  EXPECT_EQ(file.text("", "featureType"), "trajectory");
  EXPECT_EQ(file.text("", "scene"), "standard");
  EXPECT_EQ(file.text("", "projection"), "cartesian");
  EXPECT_EQ(file.text("", "source"), "seaice Lagrangian SPH model (Lindsay and Stern 2003)");
  EXPECT_FALSE(file.text("", "title").empty());
  EXPECT_FALSE(file.text("", "history").empty());
  EXPECT_EQ(file.file().values<double>("output_interval_seconds"), std::vector<double>{43200.0});

  // Identifiers and categories carry no units (CF: units only for quantities).
  const std::set<std::string> without_units = {"cell_id", "trajectory_index", "trajectory_id",
                                               "tracer"};
  const auto names = file.variableNames();
  EXPECT_EQ(names.size(), 18u);  // with u_mean, v_mean, mean_velocity_interval
  for (const std::string& name : names) {
    EXPECT_FALSE(file.text(name, "long_name").empty()) << name << " has no long_name";
    if (!without_units.count(name)) {
      EXPECT_FALSE(file.text(name, "units").empty()) << name << " has no units";
    }
  }
  const std::map<std::string, std::string> units = {{"time", "seconds since 2024-01-01 00:00:00"},
                                                    {"x", "m"},
                                                    {"y", "m"},
                                                    {"u", "m s-1"},
                                                    {"v", "m s-1"},
                                                    {"u_mean", "m s-1"},
                                                    {"v_mean", "m s-1"},
                                                    {"mean_velocity_interval", "s"},
                                                    {"thickness", "m"},
                                                    {"compactness", "1"},
                                                    {"area", "m2"},
                                                    {"ice_volume", "m3"},
                                                    {"wind_u", "m s-1"},
                                                    {"wind_v", "m s-1"}};
  for (const auto& [name, unit] : units) EXPECT_EQ(file.text(name, "units"), unit) << name;
  EXPECT_EQ(file.text("time", "standard_name"), "time");
  EXPECT_EQ(file.text("time", "calendar"), "standard");
  EXPECT_EQ(file.text("x", "standard_name"), "projection_x_coordinate");
  EXPECT_EQ(file.text("y", "standard_name"), "projection_y_coordinate");
  EXPECT_EQ(file.text("compactness", "standard_name"), "sea_ice_area_fraction");
  EXPECT_EQ(file.text("thickness", "standard_name"), "");  // CF's is the floe thickness
  EXPECT_EQ(file.text("thickness", "long_name"), "mean ice thickness (ice volume per cell area)");
  EXPECT_NE(file.text("u", "long_name").find("model plane"), std::string::npos);
  EXPECT_EQ(file.text("trajectory_index", "instance_dimension"), "trajectory");
  EXPECT_EQ(file.text("trajectory_id", "cf_role"), "trajectory_id");
  EXPECT_EQ(file.text("thickness", "coordinates"), "time y x");

  // Both dimensions are unlimited; data variables are compressed with the shuffle filter.
  EXPECT_EQ(file.file().unlimitedDimensions().size(), 2u);
  // Identifiers, indices, time and compactness are compressed; full-entropy real fields are not.
  for (const char* name : {"cell_id", "trajectory_index", "trajectory_id", "time"}) {
    const netcdf::Compression compression = file.file().requireVariable(name).compression();
    EXPECT_TRUE(compression.shuffle) << name;
    EXPECT_EQ(compression.level, 1) << name;
  }
  EXPECT_EQ(file.file().requireVariable("x").chunks(), std::vector<std::size_t>{65536u});
}

TEST_F(TrajectoryOutputTest, GeographicAndPolarStereographic) {
  const std::string file_path = path("cells.nc");
  TrajectoryOutputOptions options;
  options.scene_name = "arctic";
  options.projection = "EPSG:3413";
  options.geographic = true;
  {
    TrajectoryWriter writer(file_path, options);
    writeRecords(writer, 0, 3);
    writer.close();
  }
  NcFile file(file_path);
  expectRecords(file, kRecords, kTimes, true);
  EXPECT_EQ(file.text("lon", "units"), "degrees_east");
  EXPECT_EQ(file.text("lat", "units"), "degrees_north");
  EXPECT_EQ(file.text("lon", "standard_name"), "longitude");
  EXPECT_EQ(file.text("lat", "standard_name"), "latitude");
  EXPECT_EQ(file.text("thickness", "coordinates"), "time lat lon");
  EXPECT_EQ(file.text("thickness", "grid_mapping"), "crs");
  EXPECT_EQ(file.text("crs", "grid_mapping_name"), "polar_stereographic");
  EXPECT_EQ(file.file().requireVariable("crs").numbers("straight_vertical_longitude_from_pole"),
            std::vector<double>{-45.0});
}

TEST_F(TrajectoryOutputTest, DestroyedUnclosedLeavesNoFile) {
  const std::string file_path = path("cells.nc");
  {
    TrajectoryWriter writer(file_path, TrajectoryOutputOptions{});
    writeRecords(writer, 0, 2);
    EXPECT_TRUE(fs::exists(file_path + ".tmp"));
  }
  EXPECT_FALSE(fs::exists(file_path));
  EXPECT_FALSE(fs::exists(file_path + ".tmp"));
}

TEST_F(TrajectoryOutputTest, ReopenAppendsAndKeepsTrajectoryIndices) {
  const std::string file_path = path("cells.nc");
  TrajectoryOutputOptions options;
  options.scene_name = "restarted";
  options.start_date = "2024-03-01 00:00:00";
  options.geographic = true;
  {
    TrajectoryWriter writer(file_path, options);
    writeRecords(writer, 0, 2);
    writer.close();
  }
  {
    auto writer = TrajectoryWriter::reopen(file_path);
    EXPECT_TRUE(fs::exists(file_path + ".tmp"));
    writeRecords(*writer, 2, 3);
    // Time must advance past the file's last record.
    const Record rec = makeRecord(kRecords[2], 2);
    EXPECT_THROW(writer->append(kTimes[1], rec.cells, rec.extras()), std::invalid_argument);
    writer->close();
  }
  EXPECT_FALSE(fs::exists(file_path + ".tmp"));
  {
    NcFile file(file_path);
    expectRecords(file, kRecords, kTimes, true);  // as if written in one go
    EXPECT_EQ(file.text("", "scene"), "restarted");
    EXPECT_EQ(file.text("time", "units"), "seconds since 2024-03-01 00:00:00");
  }

  // A reopened writer destroyed unclosed leaves the file as it was.
  const auto size_before = fs::file_size(file_path);
  {
    auto writer = TrajectoryWriter::reopen(file_path);
    const Record rec = makeRecord({11, 99}, 3);
    writer->append(3 * 86400.0, rec.cells, rec.extras());
  }
  EXPECT_FALSE(fs::exists(file_path + ".tmp"));
  EXPECT_EQ(fs::file_size(file_path), size_before);
  NcFile file(file_path);
  expectRecords(file, kRecords, kTimes, true);
}

TEST_F(TrajectoryOutputTest, ErrorsNameTheFile) {
  // A regular file where a directory should be: unwritable even for root.
  const std::string blocker = path("not_a_directory");
  std::ofstream(blocker) << "x";
  const std::string file_path = blocker + "/cells.nc";
  try {
    TrajectoryWriter writer(file_path, TrajectoryOutputOptions{});
    FAIL() << "creating " << file_path << " should fail";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(file_path), std::string::npos) << error.what();
  }

  try {
    TrajectoryWriter::reopen(path("missing.nc"));
    FAIL() << "reopening a missing file should fail";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("missing.nc"), std::string::npos) << error.what();
  }

  TrajectoryWriter writer(path("cells.nc"), TrajectoryOutputOptions{});
  Record rec = makeRecord({1, 2}, 0);
  rec.wind_u.pop_back();
  try {
    writer.append(0.0, rec.cells, rec.extras());
    FAIL() << "a short wind_u should be refused";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("wind_u"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("cells.nc"), std::string::npos) << error.what();
  }
}

TEST_F(TrajectoryOutputTest, EmptyRecordsAreAllowed) {
  const std::string file_path = path("cells.nc");
  {
    TrajectoryWriter writer(file_path, TrajectoryOutputOptions{});
    const Record empty = makeRecord({}, 0);
    writer.append(0.0, empty.cells, empty.extras());
    writer.close();
  }
  NcFile file(file_path);
  EXPECT_EQ(file.dimension("obs"), 0u);
  EXPECT_EQ(file.dimension("trajectory"), 0u);
}

// Appending 100k cells per record: timing is reported, not asserted (benchmarks measure speed).
TEST_F(TrajectoryOutputTest, HundredThousandCellsPerRecord) {
  const std::string file_path = path("cells.nc");
  constexpr std::size_t kCells = 100000;
  constexpr int kRecordCount = 5;
  Record rec;
  for (std::size_t i = 0; i < kCells; ++i) {
    const double s = static_cast<double>(i);
    rec.cells.push_back(static_cast<std::int64_t>(i), 1.0e3 * s, -5.0e2 * s, 0.1 + 1e-6 * s, -0.05,
                        2.5e9, 2.5e9 * (1.0 + 1e-6 * s), 2.4e9, 0.0,
                        static_cast<std::int32_t>(i % 4));
    rec.wind_u.push_back(5.0 + 1e-5 * s);
    rec.wind_v.push_back(-2.0);
  }
  TrajectoryWriter writer(file_path, TrajectoryOutputOptions{});
  double slowest = 0.0;  // s
  for (int r = 0; r < kRecordCount; ++r) {
    for (std::size_t i = 0; i < kCells; ++i) rec.cells.x[i] += 1.0;  // cells move
    // Every record drops one cell and adds a new one, as cell management does.
    rec.cells.id[static_cast<std::size_t>(r)] = static_cast<std::int64_t>(kCells + r);
    const auto start = std::chrono::steady_clock::now();
    writer.append(86400.0 * r, rec.cells, rec.extras());
    slowest = std::max(
        slowest, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const auto start = std::chrono::steady_clock::now();
  writer.close();
  const double close_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("append of %zu cells: slowest record %.4f s; close %.4f s; file %.1f MB\n", kCells,
              slowest, close_time, fs::file_size(file_path) / 1.0e6);
  NcFile file(file_path);
  EXPECT_EQ(file.dimension("obs"), kCells * kRecordCount);
  EXPECT_EQ(file.dimension("trajectory"), kCells + kRecordCount - 1);
}

}  // namespace
}  // namespace seaice
