#include "seaice/observations/land_mask.h"

#include <shapefil.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "seaice/model/geometry/geometry.h"

namespace seaice {

LandMask::LandMask(const std::string& path, double min_latitude_deg) {
  SHPHandle handle = SHPOpen(path.c_str(), "rb");
  if (!handle) throw std::runtime_error(path + ": cannot open land-mask shapefile");
  int count = 0, type = 0;
  double min_bound[4], max_bound[4];
  SHPGetInfo(handle, &count, &type, min_bound, max_bound);
  for (int i = 0; i < count; ++i) {
    SHPObject* shape = SHPReadObject(handle, i);
    if (!shape) continue;
    if (shape->dfYMax >= min_latitude_deg && shape->nVertices > 2) {
      for (int part = 0; part < std::max(shape->nParts, 1); ++part) {
        const int begin = shape->nParts ? shape->panPartStart[part] : 0;
        const int end = (shape->nParts && part + 1 < shape->nParts) ? shape->panPartStart[part + 1]
                                                                    : shape->nVertices;
        Ring ring;
        ring.lon.assign(shape->padfX + begin, shape->padfX + end);
        ring.lat.assign(shape->padfY + begin, shape->padfY + end);
        if (ring.lon.size() < 3) continue;
        ring.lon_min = *std::min_element(ring.lon.begin(), ring.lon.end());
        ring.lon_max = *std::max_element(ring.lon.begin(), ring.lon.end());
        ring.lat_min = *std::min_element(ring.lat.begin(), ring.lat.end());
        ring.lat_max = *std::max_element(ring.lat.begin(), ring.lat.end());
        rings_.push_back(std::move(ring));
      }
    }
    SHPDestroyObject(shape);
  }
  SHPClose(handle);
  if (rings_.empty()) throw std::runtime_error(path + ": no land polygons north of the cut-off");
}

bool LandMask::isLand(double lon_deg, double lat_deg) const {
  double lon = std::fmod(lon_deg + 180.0, 360.0);
  if (lon < 0.0) lon += 360.0;
  lon -= 180.0;
  bool inside = false;
  for (const Ring& ring : rings_) {
    if (lat_deg < ring.lat_min || lat_deg > ring.lat_max || lon < ring.lon_min ||
        lon > ring.lon_max) {
      continue;
    }
    // The even-odd edge test of the model's geometry, with (lon, lat) as (x, y).
    const Point2 p(lon, lat_deg);
    const std::size_t n = ring.lon.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      if (rayCrossesEdge(p, {ring.lon[j], ring.lat[j]}, {ring.lon[i], ring.lat[i]})) {
        inside = !inside;
      }
    }
  }
  return inside;
}

}  // namespace seaice
