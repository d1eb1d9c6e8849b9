// cells.nc writer: records read back with the NetCDF C API, value by value, plus the CF attributes,
// the indexed ragged array, the temporary-file discipline, reopening and error messages.
#include "seaice/model/trajectory_output.h"

#include <gtest/gtest.h>
#include <netcdf.h>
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

// Reading helpers on the NetCDF C API; failures are test failures.
class NcFile {
 public:
  explicit NcFile(const std::string& path) {
    const int status = nc_open(path.c_str(), NC_NOWRITE, &ncid_);
    if (status != NC_NOERR) throw std::runtime_error(path + ": " + nc_strerror(status));
  }
  ~NcFile() { nc_close(ncid_); }
  int id() const { return ncid_; }
  bool hasVariable(const std::string& name) const {
    int varid;
    return nc_inq_varid(ncid_, name.c_str(), &varid) == NC_NOERR;
  }
  int varid(const std::string& name) const {
    int varid;
    EXPECT_EQ(nc_inq_varid(ncid_, name.c_str(), &varid), NC_NOERR) << name;
    return varid;
  }
  std::size_t dimension(const std::string& name) const {
    int dimid;
    std::size_t length = 0;
    EXPECT_EQ(nc_inq_dimid(ncid_, name.c_str(), &dimid), NC_NOERR) << name;
    EXPECT_EQ(nc_inq_dimlen(ncid_, dimid, &length), NC_NOERR) << name;
    return length;
  }
  template <class T>
  std::vector<T> values(const std::string& name, nc_type expected_type) const {
    const int var = varid(name);
    nc_type type;
    EXPECT_EQ(nc_inq_vartype(ncid_, var, &type), NC_NOERR);
    EXPECT_EQ(type, expected_type) << name;
    int dimid;
    std::size_t length;
    EXPECT_EQ(nc_inq_vardimid(ncid_, var, &dimid), NC_NOERR);
    EXPECT_EQ(nc_inq_dimlen(ncid_, dimid, &length), NC_NOERR);
    std::vector<T> out(length);
    if (length > 0) {
      EXPECT_EQ(nc_get_var(ncid_, var, out.data()), NC_NOERR) << name;
    }
    return out;
  }
  std::vector<double> doubles(const std::string& name) const {
    return values<double>(name, NC_DOUBLE);
  }
  // Empty when the attribute is absent.
  std::string text(const std::string& variable, const std::string& attribute) const {
    const int var = variable.empty() ? NC_GLOBAL : varid(variable);
    nc_type type;
    std::size_t length;
    if (nc_inq_att(ncid_, var, attribute.c_str(), &type, &length) != NC_NOERR) return {};
    EXPECT_EQ(type, NC_CHAR) << variable << ":" << attribute;
    std::string value(length, '\0');
    EXPECT_EQ(nc_get_att_text(ncid_, var, attribute.c_str(), value.data()), NC_NOERR);
    return value;
  }
  std::vector<std::string> variableNames() const {
    int count;
    EXPECT_EQ(nc_inq_nvars(ncid_, &count), NC_NOERR);
    std::vector<std::string> names;
    for (int v = 0; v < count; ++v) {
      char name[NC_MAX_NAME + 1];
      EXPECT_EQ(nc_inq_varname(ncid_, v, name), NC_NOERR);
      names.emplace_back(name);
    }
    return names;
  }

 private:
  int ncid_ = -1;
};

// Checks every record of a file against valuesOf(), given which cells each record held.
void expectRecords(const NcFile& file, const std::vector<std::vector<std::int64_t>>& records,
                   const std::vector<double>& times, bool geographic) {
  std::size_t total = 0;
  for (const auto& r : records) total += r.size();
  ASSERT_EQ(file.dimension("obs"), total);

  const auto time = file.doubles("time");
  const auto cell_id = file.values<std::int64_t>("cell_id", NC_INT64);
  const auto trajectory_index = file.values<int>("trajectory_index", NC_INT);
  const auto trajectory_id = file.values<std::int64_t>("trajectory_id", NC_INT64);
  const auto tracer = file.values<int>("tracer", NC_INT);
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
  int format;
  ASSERT_EQ(nc_inq_format(file.id(), &format), NC_NOERR);
  EXPECT_EQ(format, NC_FORMAT_NETCDF4);

  EXPECT_EQ(file.text("", "Conventions"), "CF-1.8");
  EXPECT_EQ(file.text("", "featureType"), "trajectory");
  EXPECT_EQ(file.text("", "scene"), "standard");
  EXPECT_EQ(file.text("", "projection"), "cartesian");
  EXPECT_EQ(file.text("", "source"), "seaice Lagrangian SPH model (Lindsay and Stern 2003)");
  EXPECT_FALSE(file.text("", "title").empty());
  EXPECT_FALSE(file.text("", "history").empty());
  double interval = 0.0;
  ASSERT_EQ(nc_get_att_double(file.id(), NC_GLOBAL, "output_interval_seconds", &interval),
            NC_NOERR);
  EXPECT_EQ(interval, 43200.0);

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
  int unlimited_count;
  int unlimited[NC_MAX_DIMS];
  ASSERT_EQ(nc_inq_unlimdims(file.id(), &unlimited_count, unlimited), NC_NOERR);
  EXPECT_EQ(unlimited_count, 2);
  // Identifiers, indices, time and compactness are compressed; full-entropy real fields are not.
  for (const char* name : {"cell_id", "trajectory_index", "trajectory_id", "time"}) {
    int shuffle, deflate, level;
    ASSERT_EQ(nc_inq_var_deflate(file.id(), file.varid(name), &shuffle, &deflate, &level),
              NC_NOERR);
    EXPECT_EQ(shuffle, 1) << name;
    EXPECT_EQ(deflate, 1) << name;
    EXPECT_EQ(level, 1) << name;
  }
  size_t chunk = 0;
  int storage;
  ASSERT_EQ(nc_inq_var_chunking(file.id(), file.varid("x"), &storage, &chunk), NC_NOERR);
  EXPECT_EQ(storage, NC_CHUNKED);
  EXPECT_EQ(chunk, 65536u);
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
  double central_meridian = 0.0;
  ASSERT_EQ(nc_get_att_double(file.id(), file.varid("crs"), "straight_vertical_longitude_from_pole",
                              &central_meridian),
            NC_NOERR);
  EXPECT_EQ(central_meridian, -45.0);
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
