#pragma once
// Daily ice velocity and deformation on a regular grid of the scene's plane
// (DIR/gridded_daily.nc of `seaice assimilate`): the cells' daily velocities (the validation's
// daily fields, model_run.h: each cell's displacement over the UTC day) interpolated to the grid
// points by SPH, and their gradients by the corrected SPH gradient.
//
// At a grid point p, with the cells k within 3 L (Gaussian kernel of length L; the weights left
// out are below 1.2e-4 of the centre's):
//   u(p) = sum_k a_k W_k u_k / sum_k a_k W_k                     (Shepard-normalised, sph.h)
//   grad u(p) = sum_k a_k (u_k - u(p)) grad W_k M^-1,  M = sum_k a_k (x_k - p) (x) grad W_k
// (difference form about u(p), Bonet and Lok 1999 correction: exact for linear fields wherever
// the interpolated u(p) is, i.e. where the neighbourhood is point-symmetric about p), and
//   divergence = du/dx + dv/dy,  vorticity = dv/dx - du/dy,
//   shear = sqrt((du/dx - dv/dy)^2 + (du/dy + dv/dx)^2)                    (1/s).
// A grid point is filled only when at least `min_cells` cells lie within `coverage_radius` of it
// (so the gradient's moment matrix is well posed); its count is that number of cells (0 where
// not filled).
#include <map>
#include <string>
#include <vector>

#include "seaice/model/scene/scene.h"
#include "seaice/observations/model_run.h"

namespace seaice {

struct GridSpec {
  double x0 = 0.0, y0 = 0.0;  // m, first grid point (model plane)
  double spacing = 100e3;     // m
  int nx = 0, ny = 0;
  bool IsValid(std::string* error) const;
};

struct GriddingSettings {
  double length = 100e3;           // m, Gaussian kernel length L
  double coverage_radius = 150e3;  // m
  int min_cells = 3;               // cells within coverage_radius for a filled point
  bool IsValid(std::string* error) const;
};

// One day's fields, row-major [j * nx + i] (j along y); NaN where not filled.
struct GriddedFields {
  std::vector<double> u, v;                          // m/s
  std::vector<double> divergence, vorticity, shear;  // 1/s
  std::vector<int> count;                            // cells in the sums
};

// A scalar of the cells (thickness, compactness) on the grid by the same Shepard-normalised SPH
// interpolation, on the points gridCells fills (NaN elsewhere).
std::vector<double> gridScalar(const GridSpec& grid, const GriddingSettings& settings,
                               const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& area, const std::vector<double>& values);

// An analysis's error estimate of the daily velocity (analysis_error_map.h), per UTC day: the
// per-component error variance on a raster, and its value beyond the raster.
struct VelocityErrorMaps {
  GridSpec raster;
  std::map<long, std::vector<double>> variance;  // m^2/s^2, by day since epoch, row-major
  std::map<long, double> outside;                // m^2/s^2, by day
  // Bilinear on the raster, `outside` beyond it; NaN for a day without a map.
  double at(long day, double x, double y) const;
};

// An ensemble's members' daily fields (ensemble_analysis.h): by UTC day since epoch, one field per
// member (cells that cover the whole day: position, area, thickness and compactness the mean of
// the day's two ends, velocity the displacement over the day).
struct EnsembleDailyFields {
  std::map<long, std::vector<DailyModelField>> days;
};

// The fields of one set of cells (x, y in m, area in m^2, u, v in m/s) on the grid.
GriddedFields gridCells(const GridSpec& grid, const GriddingSettings& settings,
                        const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& area, const std::vector<double>& u,
                        const std::vector<double>& v);

// A grid covering the box [x_min, x_max] x [y_min, y_max] (m) at `spacing`, points on multiples of
// the spacing.
GridSpec gridCovering(double x_min, double x_max, double y_min, double y_max, double spacing);

// Reads RUN_DIR/cells.nc, grids every UTC day that cells cover, and writes PATH (CF-1.8: x, y in
// m, time in days since the scene's start date at 12 UTC of each day, u, v, divergence, shear,
// vorticity, thickness, compactness, cell_count on (time, y, x), and with `errors` velocity_error
// (the standard deviation of each velocity component's error, u's and v's ancillary variable);
// with `members` the ensemble mean and standard deviation of each of the seven fields over the
// members that fill a grid point, <field>_ensemble_mean and <field>_ensemble_sd (at least two
// members; the day's members gridded on the same grid);
// the scene's CRS as CF grid mapping, cf_grid_mapping.h,
// and on a map 2-D lat/lon as the fields' auxiliary coordinates), via PATH.tmp. The grid
// covers the cells of all days at `spacing`. Throws std::runtime_error naming the file.
void writeGriddedDaily(const std::string& run_directory, const std::string& path,
                       const Scene& scene, double spacing, const GriddingSettings& settings,
                       const VelocityErrorMaps* errors = nullptr,
                       const EnsembleDailyFields* members = nullptr);

// writeGriddedDaily into RUN_DIR/gridded_daily.nc with the scene's [assimilation] settings: the
// spacing assimilation.grid_spacing_km (0: numerics.initial_spacing_km), the kernel length
// assimilation.interpolation_length_km, coverage within 1.5 initial spacings.
void writeSceneGriddedDaily(const std::string& run_directory, const Scene& scene,
                            const VelocityErrorMaps* errors = nullptr,
                            const EnsembleDailyFields* members = nullptr);

}  // namespace seaice
