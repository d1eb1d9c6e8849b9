// The model's projected land mask (shore, distance to the coast) and the observations' lon/lat
// land mask (buoy QC) have different names, so one translation unit can use both.
#include <gtest/gtest.h>

#include <filesystem>

#include "seaice/model/geometry/coastline.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/observations/land_mask.h"

namespace seaice {
namespace {

TEST(BothLandMasks, AgreeOnKnownPointsInOneTranslationUnit) {
  if (!std::filesystem::exists(LandMask::kDefaultPath) ||
      !std::filesystem::exists(kGshhgBinnedLowPath)) {
    GTEST_SKIP() << "GSHHG data absent (python-cartopy-data, gmt-gshhg-low)";
  }
  const LandMask geographic(LandMask::kDefaultPath);
  const MapProjection projection("EPSG:3413");
  const ProjectedLandMask projected = ProjectedLandMask::fromGshhgBinned(projection);
  struct Place {
    double lon, lat;
    bool land;
  };
  for (const Place& p : {Place{-40.0, 72.0, true}, Place{100.0, 65.0, true},
                         Place{-150.0, 75.0, false}, Place{0.0, 85.0, false}}) {
    EXPECT_EQ(geographic.isLand(p.lon, p.lat), p.land) << p.lon << " " << p.lat;
    EXPECT_EQ(projected.isLand(projection.forward(p.lon, p.lat)), p.land) << p.lon << " " << p.lat;
  }
}

}  // namespace
}  // namespace seaice
