#include "seaice/model/inputs/piomas.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace seaice {
namespace {

namespace fs = std::filesystem;

const std::string kDirectory = std::string(SEAICE_SOURCE_DIR) + "/data/piomas-1993";

class Piomas : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kDirectory + "/heff.H1993")) return;
    piomas_ = new PiomasThickness(kDirectory, MapProjection());
  }
  static void TearDownTestSuite() {
    delete piomas_;
    piomas_ = nullptr;
  }
  void SetUp() override {
    if (piomas_ == nullptr) GTEST_SKIP() << "PIOMAS data absent: " << kDirectory;
  }
  static PiomasThickness* piomas_;
};
PiomasThickness* Piomas::piomas_ = nullptr;

TEST_F(Piomas, SanityFiguresOfTheReadme) {
  for (int month = 1; month <= 12; ++month) {
    // The README rounds: the largest monthly maximum is 7.0036 m (February).
    EXPECT_GE(piomas_->gridMaximum(month), 3.95) << month;
    EXPECT_LE(piomas_->gridMaximum(month), 7.05) << month;
  }
  EXPECT_NEAR(piomas_->gridMean(1), 0.72, 0.01);
  EXPECT_NEAR(piomas_->gridMean(9), 0.40, 0.01);
  // The grid spans about 49 to 90 N.
  EXPECT_NEAR(piomas_->cellLatitude(0, 0), 48.99, 1e-9);
}

TEST_F(Piomas, InterpolationHitsNodesAndIsBoundedByNeighbours) {
  int checked = 0;
  for (int row = 10; row < 120; row += 7) {
    for (int column = 0; column < 360; column += 13) {
      const double h = piomas_->cellThickness(3, row, column);
      if (h <= 0.0) continue;
      // At a node the value is the node's (float32 precision).
      EXPECT_NEAR(piomas_->thicknessAt(3, piomas_->cellPosition(row, column)), h, 1e-6);
      // Through lon/lat as well.
      EXPECT_NEAR(piomas_->thicknessAt(3, piomas_->cellLongitude(row, column),
                                       piomas_->cellLatitude(row, column)),
                  h, 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  // Central Arctic in March: thick ice, inside the monthly range.
  const double pole = piomas_->thicknessAt(3, 0.0, 89.0);
  EXPECT_GT(pole, 1.5);
  EXPECT_LT(pole, piomas_->gridMaximum(3));
  // North Atlantic south of Iceland, September: open water, far from any ice cell.
  EXPECT_EQ(piomas_->thicknessAt(9, -20.0, 58.0), 0.0);
}

TEST_F(Piomas, RejectsBadMonthAndCell) {
  EXPECT_THROW(piomas_->thicknessAt(0, 0.0, 89.0), std::out_of_range);
  EXPECT_THROW(piomas_->cellThickness(13, 0, 0), std::out_of_range);
  EXPECT_THROW(piomas_->cellThickness(1, 120, 0), std::out_of_range);
}

TEST(PiomasFiles, TruncatedFileRefusedWithItsName) {
  if (!fs::exists(kDirectory + "/heff.H1993")) GTEST_SKIP() << "PIOMAS data absent: " << kDirectory;
  const fs::path dir = fs::temp_directory_path() / "seaice_piomas_truncated_test";
  fs::create_directories(dir);
  for (const char* name : {"latgrid.dat", "longrid.dat"}) {
    fs::copy_file(kDirectory + "/" + name, dir / name, fs::copy_options::overwrite_existing);
  }
  {
    std::ifstream in(kDirectory + "/heff.H1993", std::ios::binary);
    std::vector<char> bytes(2073600 - 1000);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream out(dir / "heff.H1993", std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    PiomasThickness piomas(dir.string(), MapProjection());
    FAIL() << "truncated file accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("heff.H1993"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("2072600"), std::string::npos) << error.what();
  }
  // A grid file with a value missing is refused too.
  fs::copy_file(kDirectory + "/heff.H1993", dir / "heff.H1993",
                fs::copy_options::overwrite_existing);
  {
    std::ofstream out(dir / "latgrid.dat", std::ios::trunc);
    out << "48.99 49.0\n";
  }
  EXPECT_THROW(PiomasThickness(dir.string(), MapProjection()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seaice
