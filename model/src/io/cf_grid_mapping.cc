#include "seaice/model/io/cf_grid_mapping.h"

#include <utility>

namespace seaice {

bool putCfGridMapping(const netcdf::Variable& crs, const std::string& projection) {
  if (projection != "EPSG:3413") {
    crs.putText("long_name", "model plane (" + projection + ")");
    return false;
  }
  crs.putText("grid_mapping_name", "polar_stereographic");
  crs.putText("long_name", "NSIDC sea ice polar stereographic north (EPSG:3413)");
  crs.putText("crs_wkt_id", "EPSG:3413");
  const std::pair<const char*, double> parameters[] = {
      {"straight_vertical_longitude_from_pole", -45.0},
      {"latitude_of_projection_origin", 90.0},
      {"standard_parallel", 70.0},
      {"false_easting", 0.0},
      {"false_northing", 0.0},
      {"semi_major_axis", 6378137.0},
      {"inverse_flattening", 298.257223563},
  };
  for (const auto& [name, value] : parameters) crs.put(name, value);
  return true;
}

}  // namespace seaice
