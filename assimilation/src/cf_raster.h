#pragma once
// The CF-1.8 coordinates of a raster in the model plane, one copy for every gridded file the
// assimilation writes (gridded_daily.nc, corrections.nc): x and y as projection coordinates,
// `crs` with the grid mapping cells.nc writes (cf_grid_mapping.h) and, on a map, 2-D `lat` and
// `lon` auxiliary coordinates, so that cdo and xarray place the fields.
#include <optional>
#include <string>

#include "seaice/assimilation/gridded_daily.h"
#include "seaice/model/io/netcdf_file.h"

namespace seaice {

struct CfRaster {
  netcdf::Variable x, y, crs;
  std::optional<netcdf::Variable> lat, lon;  // on a map only
  bool mapped = false;
};

// Defines x(x), y(y), crs and lat(y, x), lon(y, x) in `file` (define mode); `projection` is the
// model plane's ("EPSG:3413" or "cartesian").
CfRaster defineCfRaster(netcdf::File& file, const netcdf::Dimension& dim_y,
                        const netcdf::Dimension& dim_x, const std::string& projection);
// Gives a field on the raster its grid_mapping and, on a map, its coordinates attribute.
void markCfRasterField(const netcdf::Variable& field, const CfRaster& raster);
// Writes the coordinates of `grid` (data mode).
void writeCfRaster(const CfRaster& raster, const GridSpec& grid, const std::string& projection);

}  // namespace seaice
