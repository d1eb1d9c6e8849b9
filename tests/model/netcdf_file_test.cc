// The project's NetCDF wrapper (seaice/model/io/netcdf_file.h): round trips of every type it
// serves, slabs along unlimited dimensions, fill values, strings, groups, and errors that name the
// file and the variable.
#include "seaice/model/io/netcdf_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <thread>
#include <vector>

namespace seaice {
namespace {

namespace fs = std::filesystem;
using netcdf::Type;

class NetcdfFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("seaice_netcdf_file_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// Expects f() to throw netcdf::Error whose message holds every one of `parts`.
template <class F>
void expectErrorNaming(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const netcdf::Error& error) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos)
          << "'" << error.what() << "' does not name " << part;
  }
}

TEST_F(NetcdfFileTest, EveryTypeRoundTripsExactly) {
  const std::string file_path = path("types.nc");
  const std::vector<double> reals = {0.1, -1e300, std::numeric_limits<double>::denorm_min()};
  const std::vector<float> floats = {0.1f, -3.25e38f, 1.0f};
  const std::vector<int> ints = {std::numeric_limits<int>::min(), 0, 7};
  const std::vector<short> shorts = {-32768, 1, 32767};
  const std::vector<signed char> bytes = {-128, 0, 127};
  const std::vector<std::int64_t> int64s = {std::numeric_limits<std::int64_t>::min(), 1,
                                            (std::int64_t{1} << 62) + 1};
  const std::vector<std::string> strings = {"buoy 300534", "", "ünïcode"};
  {
    netcdf::File file(file_path, netcdf::Mode::kCreate);
    const netcdf::Dimension n = file.defineDimension("n", 3);
    file.defineVariable("d", Type::kDouble, {n});
    file.defineVariable("f", Type::kFloat, {n});
    file.defineVariable("i", Type::kInt, {n});
    file.defineVariable("s", Type::kShort, {n});
    file.defineVariable("b", Type::kByte, {n});
    file.defineVariable("l", Type::kInt64, {n});
    file.defineVariable("t", Type::kString, {n});
    file.put("int64_attribute", std::int64_t{-9007199254740993});  // not a double
    file.put("doubles_attribute", std::vector<double>{1.5, -2.25});
    file.putText("title", "types");
    file.endDefinitions();
    file.requireVariable("d").write(reals);
    file.requireVariable("f").write(floats);
    file.requireVariable("i").write(ints);
    file.requireVariable("s").write(shorts);
    file.requireVariable("b").write(bytes);
    file.requireVariable("l").write(int64s);
    file.requireVariable("t").writeStrings(strings);
    file.close();
  }
  const netcdf::File file(file_path, netcdf::Mode::kRead);
  EXPECT_EQ(file.format(), netcdf::Format::kNetcdf4);
  EXPECT_EQ(file.requireVariable("d").read<double>(), reals);
  EXPECT_EQ(file.requireVariable("f").read<float>(), floats);
  EXPECT_EQ(file.requireVariable("i").read<int>(), ints);
  EXPECT_EQ(file.requireVariable("s").read<short>(), shorts);
  EXPECT_EQ(file.requireVariable("b").read<signed char>(), bytes);
  EXPECT_EQ(file.requireVariable("l").read<std::int64_t>(), int64s);
  EXPECT_EQ(file.requireVariable("t").readStrings(), strings);
  EXPECT_EQ(file.requireVariable("l").type(), Type::kInt64);
  EXPECT_EQ(file.values<std::int64_t>("int64_attribute"),
            std::vector<std::int64_t>{-9007199254740993});
  EXPECT_EQ(file.numbers("doubles_attribute"), (std::vector<double>{1.5, -2.25}));
  EXPECT_EQ(file.text("title"), "types");
  EXPECT_FALSE(file.text("absent").has_value());
  EXPECT_TRUE(file.numbers("title").empty());  // text is not a number
  EXPECT_EQ(file.attributeNames(),
            (std::vector<std::string>{"int64_attribute", "doubles_attribute", "title"}));
  // NetCDF converts between types on reading: ints read as doubles exactly.
  EXPECT_EQ(file.requireVariable("i").read<double>(),
            (std::vector<double>{-2147483648.0, 0.0, 7.0}));
}

TEST_F(NetcdfFileTest, SlabsAppendAlongAnUnlimitedDimension) {
  const std::string file_path = path("slabs.nc");
  {
    netcdf::File file(file_path, netcdf::Mode::kCreate);
    const netcdf::Dimension time = file.defineDimension("time", netcdf::kUnlimited);
    const netcdf::Dimension x = file.defineDimension("x", 2);
    const netcdf::Variable field = file.defineVariable("field", Type::kDouble, {time, x});
    field.setChunking({1, 2});
    field.setDeflate(true, 3);
    field.setFill(-1.0);
    file.endDefinitions();
    for (std::size_t k = 0; k < 3; ++k) {
      const double row[2] = {10.0 * k, 10.0 * k + 1};
      field.write({k, 0}, {1, 2}, row);
    }
    field.write({3, 0}, {0, 2}, static_cast<const double*>(nullptr));  // nothing to write
    // Record 4 written at x = 1 only: x = 0 of it and record 3 hold the fill value.
    const double last = 41.0;
    field.write({4, 1}, {1, 1}, &last);
    file.close();
  }
  netcdf::File file(file_path, netcdf::Mode::kWrite);
  const std::vector<netcdf::Dimension> unlimited = file.unlimitedDimensions();
  ASSERT_EQ(unlimited.size(), 1u);
  EXPECT_EQ(unlimited[0].name, "time");
  EXPECT_EQ(unlimited[0].length, 5u);
  const netcdf::Variable field = file.requireVariable("field");
  EXPECT_EQ(field.size(), 10u);
  EXPECT_EQ(field.chunks(), (std::vector<std::size_t>{1, 2}));
  EXPECT_TRUE(field.compression().shuffle);
  EXPECT_EQ(field.compression().level, 3);
  EXPECT_EQ(field.read<double>(), (std::vector<double>{0, 1, 10, 11, 20, 21, -1, -1, -1, 41}));
  const std::vector<double> missing = field.readMissingAsNaN();
  EXPECT_TRUE(std::isnan(missing[6]) && std::isnan(missing[8]));
  EXPECT_EQ(missing[9], 41.0);
  double middle[2];
  field.read({1, 0}, {1, 2}, middle);
  EXPECT_EQ(middle[0], 10.0);
  EXPECT_EQ(middle[1], 11.0);
  expectErrorNaming([&] { field.length(); }, {file_path, "field", "not 1-D"});
  file.close();
}

TEST_F(NetcdfFileTest, GroupsHoldTheirOwnDimensionsVariablesAndAttributes) {
  const std::string file_path = path("groups.nc");
  {
    netcdf::File file(file_path, netcdf::Mode::kCreate);
    const netcdf::Group cells = file.defineGroup("cells");
    const netcdf::Dimension cell = cells.defineDimension("cell", 2);
    const netcdf::Variable id = cells.defineVariable("id", Type::kInt64, {cell});
    cells.put("count", 2);
    file.endDefinitions();
    id.write(std::vector<std::int64_t>{4, 5});
    file.close();
  }
  const netcdf::File file(file_path, netcdf::Mode::kRead);
  EXPECT_FALSE(file.group("coast").has_value());
  const auto cells = file.group("cells");
  ASSERT_TRUE(cells.has_value());
  EXPECT_EQ(cells->name(), "cells");
  ASSERT_EQ(file.groups().size(), 1u);
  EXPECT_EQ(cells->dimensions().size(), 1u);
  EXPECT_FALSE(file.dimension("cell").has_value());  // not the root's
  EXPECT_EQ(cells->requireVariable("id").read<std::int64_t>(), (std::vector<std::int64_t>{4, 5}));
  EXPECT_EQ(cells->values<int>("count"), std::vector<int>{2});
  // Messages name the group path of a variable.
  expectErrorNaming([&] { cells->requireVariable("x"); }, {file_path, "cells/x"});
  expectErrorNaming([&] { cells->values<int>("absent"); }, {file_path, "absent"});
}

TEST_F(NetcdfFileTest, ErrorsNameTheFileTheVariableAndTheContext) {
  const std::string absent = path("absent.nc");
  expectErrorNaming([&] { netcdf::File(absent, netcdf::Mode::kRead, "reader: "); },
                    {"reader: ", absent, "cannot open", "No such file"});
  const std::string file_path = path("errors.nc");
  netcdf::File file(file_path, netcdf::Mode::kCreate, "writer: ");
  const netcdf::Dimension n = file.defineDimension("n", 2);
  const netcdf::Variable v = file.defineVariable("v", Type::kDouble, {n});
  expectErrorNaming([&] { file.defineVariable("v", Type::kDouble, {n}); },
                    {"writer: ", file_path, "defining variable 'v'"});
  file.endDefinitions();
  expectErrorNaming([&] { v.write(std::vector<double>{1.0}); }, {file_path, "'v'", "1 values"});
  expectErrorNaming([&] { file.defineDimension("n", 3); },
                    {file_path, "defining dimension 'n'"});  // the name is taken
  file.close();
  // A handle outlives its file's closing only to report that.
  expectErrorNaming([&] { v.read<double>(); }, {file_path, "variable 'v'"});
}

TEST_F(NetcdfFileTest, ClassicFilesAndTheirFormat) {
  const std::string file_path = path("classic.nc");
  {
    netcdf::File file(file_path, netcdf::Mode::kCreateClassic);
    const netcdf::Dimension n = file.defineDimension("n", 3);
    file.defineVariable("s", Type::kShort, {n});
    file.endDefinitions();
    file.requireVariable("s").write(std::vector<short>{1, 2, 3});
    file.close();
  }
  const netcdf::File file(file_path, netcdf::Mode::kRead);
  EXPECT_EQ(file.format(), netcdf::Format::kClassic);
  EXPECT_EQ(file.typeSize(Type::kShort), 2u);
  EXPECT_EQ(file.requireVariable("s").read<int>(), (std::vector<int>{1, 2, 3}));
}

// Debian's NetCDF is not thread-safe; the wrapper's lock makes concurrent files safe (this test
// crashed in NC_create before the lock existed).
TEST_F(NetcdfFileTest, ThreadsWriteAndReadTheirOwnFilesAtOnce) {
  constexpr int kThreads = 4, kFiles = 10;
  std::vector<std::thread> threads;
  std::vector<int> good(kThreads, 0);
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int f = 0; f < kFiles; ++f) {
        const std::string file_path = path(std::to_string(t) + "_" + std::to_string(f) + ".nc");
        const std::vector<double> values(1000, t + 0.001 * f);
        {
          netcdf::File file(file_path, netcdf::Mode::kCreate);
          const netcdf::Dimension n = file.defineDimension("n", values.size());
          file.defineVariable("v", Type::kDouble, {n});
          file.endDefinitions();
          file.requireVariable("v").write(values);
          file.close();
        }
        const netcdf::File file(file_path, netcdf::Mode::kRead);
        if (file.requireVariable("v").read<double>() == values) ++good[t];
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(good[t], kFiles) << "thread " << t;
}

}  // namespace
}  // namespace seaice
