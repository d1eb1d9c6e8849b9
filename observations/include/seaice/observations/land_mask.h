#pragma once
// Land mask for the on-land QC rule. (Geographic <-> model-plane conversion is the model's
// MapProjection, seaice/model/geometry/projection.h.)
#include <string>
#include <vector>

namespace seaice {

// GSHHG land polygons (lon/lat) from an ESRI shapefile, e.g. Debian python-cartopy-data's
// /usr/share/cartopy/data/shapefiles/gshhs/c/GSHHS_c_L1.shp, for the on-land QC rule. Even-odd
// point-in-polygon in lon/lat (adequate for flagging a buoy position on land; not for distances).
class LandMask {
 public:
  static constexpr const char* kDefaultPath =
      "/usr/share/cartopy/data/shapefiles/gshhs/c/GSHHS_c_L1.shp";
  // Reads polygons whose bounding box reaches north of min_latitude_deg. Throws
  // std::runtime_error naming the file when it cannot be read.
  explicit LandMask(const std::string& path, double min_latitude_deg = 40.0);
  bool isLand(double lon_deg, double lat_deg) const;
  std::size_t polygonCount() const { return rings_.size(); }

 private:
  struct Ring {
    std::vector<double> lon, lat;  // degrees
    double lon_min, lon_max, lat_min, lat_max;
  };
  std::vector<Ring> rings_;
};

}  // namespace seaice
