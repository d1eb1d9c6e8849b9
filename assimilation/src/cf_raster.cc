// The CF coordinates of a raster in the model plane (cf_raster.h).
#include "cf_raster.h"

#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/cf_grid_mapping.h"

namespace seaice {

CfRaster defineCfRaster(netcdf::File& file, const netcdf::Dimension& dim_y,
                        const netcdf::Dimension& dim_x, const std::string& projection) {
  using netcdf::Type;
  auto def = [&](const char* name, const std::vector<netcdf::Dimension>& dims, const char* units,
                 const char* long_name, const char* standard_name) {
    const netcdf::Variable var = file.defineVariable(name, Type::kDouble, dims);
    var.putText("units", units);
    var.putText("long_name", long_name);
    var.putText("standard_name", standard_name);
    return var;
  };
  CfRaster out{def("x", {dim_x}, "m", "x of the model plane", "projection_x_coordinate"),
               def("y", {dim_y}, "m", "y of the model plane", "projection_y_coordinate"),
               file.defineVariable("crs", Type::kInt, {}),
               std::nullopt,
               std::nullopt,
               false};
  out.mapped = putCfGridMapping(out.crs, projection);
  if (out.mapped) {
    out.lat = def("lat", {dim_y, dim_x}, "degrees_north", "latitude", "latitude");
    out.lon = def("lon", {dim_y, dim_x}, "degrees_east", "longitude", "longitude");
  }
  return out;
}

void markCfRasterField(const netcdf::Variable& field, const CfRaster& raster) {
  field.putText("grid_mapping", "crs");
  if (raster.mapped) field.putText("coordinates", "lat lon");
}

void writeCfRaster(const CfRaster& raster, const GridSpec& grid, const std::string& projection) {
  std::vector<double> xs(grid.nx), ys(grid.ny);
  for (int i = 0; i < grid.nx; ++i) xs[i] = grid.x0 + i * grid.spacing;
  for (int j = 0; j < grid.ny; ++j) ys[j] = grid.y0 + j * grid.spacing;
  raster.x.write(xs);
  raster.y.write(ys);
  raster.crs.write(std::vector<int>{0});
  if (!raster.mapped) return;
  const MapProjection map(projection);
  std::vector<double> lat(static_cast<std::size_t>(grid.nx) * grid.ny), lon(lat.size());
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const LonLat ll = map.inverse({xs[i], ys[j]});
      lat[static_cast<std::size_t>(j) * grid.nx + i] = ll.lat_deg;
      lon[static_cast<std::size_t>(j) * grid.nx + i] = ll.lon_deg;
    }
  }
  raster.lat->write(lat);
  raster.lon->write(lon);
}

}  // namespace seaice
