#pragma once
// corrections.nc: the wind and ocean-current correction fields the cycled analysis's run used
// over each cycle, with the filter's error estimate of each (cycled_analysis.h; docs/output.md).
// For cycle k (from t_k, for T), at every point p of the analysis's error raster
// (analysisErrorRaster: the centres' box with 3 R around it, at half their spacing):
//   current_correction_u + i current_correction_v = sum_l c_l phi_l(p)   (m/s, model plane; added
//                                                                        to the ocean current),
//   wind_correction_u + i wind_correction_v       = sum_l w_l phi_l(p)   (m/s; added to the 10 m
//                                                                        wind),
//   current_correction_error = sqrt(phi(p)^T Re(P^a_ww) phi(p)), wind_correction_error likewise
//   (m/s per component), from the filter's analysis covariance P^a of the cycle.
// Sums over the centres within 5 R of p (the others below exp(-12.5) of their peak). In the
// smoother's product the fields are the smoothed ones and the errors still the filter's: the
// smoother's own covariance is not computed (for a linear-Gaussian model it is at most the
// filter's). A cycle that was not analysed (too few innovations) has its carried-over fields and
// no error (fill values). With the wind's analysed scale (cycled_analysis.h, WindScaleField), the
// wind the run used was (1 + epsilon) W + the wind correction: wind_scale_drag_factor(time) =
// |1 + epsilon|^2 and wind_scale_turning(time) = -arg(1 + epsilon) (degrees, clockwise positive).
#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "seaice/assimilation/analysis_error_map.h"
#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/gridded_daily.h"

namespace seaice {

struct CorrectionFieldsCycle {
  double time = 0.0;              // s since the scene clock's 0, t_k
  bool analysed = false;          // false: no error estimate
  Eigen::VectorXcd coefficients;  // m/s, 2n: the current's, then the wind's
  CorrectionVariances variances;  // m^2/s^2 per component on the raster (empty: not analysed)
  std::complex<double> wind_scale{1.0, 0.0};  // 1 + epsilon (with CorrectionFields::wind_scaled)
};

struct CorrectionFields {
  CurrentCorrectionGrid grid;
  GridSpec raster;
  double cycle = 86400.0;       // s, T
  std::string mode = "filter";  // or "smoother": which analysis made the fields
  bool wind_scaled = false;     // the wind's scale was analysed: write it
  std::vector<CorrectionFieldsCycle> cycles;
};

// sum_l coefficients_l phi_l(p) at every point p of `raster` (row-major [j * nx + i]), over the
// centres within 5 R. Throws std::invalid_argument unless there is one coefficient per centre.
std::vector<std::complex<double>> correctionOnRaster(const CurrentCorrectionGrid& grid,
                                                     const Eigen::VectorXcd& coefficients,
                                                     const GridSpec& raster);

// Writes `fields` to `path` (CF-1.8, atomically: a failed write leaves no file). `projection` is
// the model plane's ("EPSG:3413" or "cartesian"), `start_date` the scene's (YYYY-MM-DD: the
// clock's 0 at 00 UTC). Throws std::invalid_argument for sizes that do not fit the grid and
// raster, std::runtime_error when the file cannot be written.
void writeCorrectionFields(const std::string& path, const CorrectionFields& fields,
                           const std::string& projection, const std::string& start_date,
                           const std::string& scene_name);

}  // namespace seaice
