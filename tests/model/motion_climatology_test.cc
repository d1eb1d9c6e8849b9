#include "seaice/model/inputs/motion_climatology.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace seaice {
namespace {

namespace fs = std::filesystem;

const std::string kDirectory = MotionClimatology::defaultDirectory();

bool dataPresent() { return fs::exists(kDirectory + "/icemotion.grid.monthlyclim.01.n.v3.bin"); }

TEST(MotionClimatology, CheckValueAtThePole) {
  if (!dataPresent()) GTEST_SKIP() << "NSIDC-0116 data absent: " << kDirectory;
  MotionClimatology climatology(kDirectory);
  const auto& pole = climatology.cell(1, 180, 180);
  EXPECT_EQ(pole.u, -18);
  EXPECT_EQ(pole.v, -5);
  EXPECT_EQ(pole.n, 37);
  // At the pole cell centre the grid velocity is the cell's, in m/s.
  const auto grid = climatology.velocityEaseGrid(1, 0.0, 90.0);
  ASSERT_TRUE(grid);
  EXPECT_NEAR(grid->x(), -0.018, 1e-12);
  EXPECT_NEAR(grid->y(), -0.005, 1e-12);
}

TEST(MotionClimatology, GridGeometryMatchesTheDocumentedCorners) {
  if (!dataPresent()) GTEST_SKIP() << "NSIDC-0116 data absent: " << kDirectory;
  MotionClimatology climatology(kDirectory);
  // EASE-Grid North: 180 meridian at the top centre, 0 at the bottom centre, 90 E on the right;
  // corners at 225 E (upper left), 135 E (upper right), 315 E (lower left), 45 E (lower right),
  // southern bound about 29.7 N (NSIDC's spatial coverage).
  EXPECT_NEAR(std::abs(climatology.cellLonLat(0, 180).lon_deg), 180.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(360, 180).lon_deg, 0.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(180, 360).lon_deg, 90.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(0, 0).lon_deg, -135.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(0, 360).lon_deg, 135.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(360, 0).lon_deg, -45.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(360, 360).lon_deg, 45.0, 1e-9);
  EXPECT_NEAR(climatology.cellLonLat(0, 0).lat_deg, 29.7, 0.3);
  EXPECT_NEAR(climatology.cellLonLat(180, 180).lat_deg, 90.0, 1e-9);
}

TEST(MotionClimatology, KnownCirculationAfterRotation) {
  if (!dataPresent()) GTEST_SKIP() << "NSIDC-0116 data absent: " << kDirectory;
  MotionClimatology climatology(kDirectory);
  // Fram Strait outflow (79.5 N, 5 W): southward, several cm/s.
  const auto fram = climatology.velocityEastNorth(1, -5.0, 79.5);
  ASSERT_TRUE(fram);
  EXPECT_LT(fram->y(), -0.05);
  EXPECT_LT(std::abs(fram->x()), std::abs(fram->y()));
  // Beaufort Gyre (75 N, 150 W): anticyclonic, so westward.
  const auto beaufort = climatology.velocityEastNorth(1, -150.0, 75.0);
  ASSERT_TRUE(beaufort);
  EXPECT_LT(beaufort->x(), -0.005);
  // Speed is preserved by the rotation.
  EXPECT_NEAR(fram->norm(), climatology.velocityEaseGrid(1, -5.0, 79.5)->norm(), 1e-12);
  // Central Siberia (65 N, 100 E) is land: no estimate.
  EXPECT_FALSE(climatology.velocityEastNorth(1, 100.0, 65.0));
}

TEST(MotionClimatology, BilinearBetweenCells) {
  if (!dataPresent()) GTEST_SKIP() << "NSIDC-0116 data absent: " << kDirectory;
  MotionClimatology climatology(kDirectory);
  // Midway between four valid cells near the pole: the mean of the four (grid components).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int r : {180, 181})
    for (int c : {182, 183}) {
      const auto& cell = climatology.cell(2, r, c);
      ASSERT_GT(cell.n, 0);
      mean += 0.25e-3 * Eigen::Vector2d(cell.u, cell.v);
    }
  const Point2 centre = 0.5 * (climatology.cellCentre(180, 182) + climatology.cellCentre(181, 183));
  MapProjection ease(MotionClimatology::kEaseGridNorthCrs);
  const LonLat where = ease.inverse(centre);
  const auto got = climatology.velocityEaseGrid(2, where.lon_deg, where.lat_deg);
  ASSERT_TRUE(got);
  EXPECT_NEAR((*got - mean).norm(), 0.0, 1e-9);
}

TEST(MotionClimatology, ShortFileRefusedWithItsName) {
  if (!dataPresent()) GTEST_SKIP() << "NSIDC-0116 data absent: " << kDirectory;
  const fs::path dir = fs::temp_directory_path() / "seaice_motion_climatology_short_test";
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(kDirectory)) {
    if (entry.path().extension() == ".bin")
      fs::copy_file(entry.path(), dir / entry.path().filename(),
                    fs::copy_options::overwrite_existing);
  }
  fs::resize_file(dir / "icemotion.grid.monthlyclim.07.n.v3.bin", 1000);
  try {
    MotionClimatology climatology(dir.string());
    FAIL() << "short file accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("monthlyclim.07"), std::string::npos) << error.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seaice
