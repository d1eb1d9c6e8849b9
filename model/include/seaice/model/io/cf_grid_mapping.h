#pragma once
// The CF-1.8 grid mapping of the model plane (CF conventions, appendix F), one copy for every
// file the project writes on it (cells.nc, gridded_daily.nc).
#include <string>

#include "seaice/model/io/netcdf_file.h"

namespace seaice {

// Puts on `crs` (a scalar grid-mapping variable, in define mode) the CF attributes of
// `projection` ("EPSG:3413": NSIDC polar stereographic north on WGS 84) and returns true; for
// any other plane (idealized scenes: "cartesian") puts only a long_name and returns false.
bool putCfGridMapping(const netcdf::Variable& crs, const std::string& projection);

}  // namespace seaice
