#pragma once
// The cycled analysis's error estimate of the daily ice velocity at any point (cycled_analysis.h;
// gridded_daily.nc `velocity_error`). Per component (errors isotropic, components uncorrelated):
//   sigma_a^2(p) = sigma_u^2 + sigma_b^2 r(p),   r(p) = min(1, h_p P^a h_p^* / h_p lambda B h_p^*),
// where h_p = beta [phi(p)^T, gamma phi(p)^T] is the operator (2) of cycled_analysis.h at p,
// P^a the coefficients' analysis covariance, lambda B the covariance they have with no
// observation at all (the stationary variance of the AR(1) fields, inflated as this cycle's), so
// r is the share of the forcing-made error (sigma_b^2, the Hollingsworth-Loennberg background
// variance) that the observations so far leave at p: 1 far from every buoy, small next to one. The
// unresolved part sigma_u^2 is the observation variance R the cycle used less the fixes' own
// displacement error 2 sigma_fix^2 / T^2: the error at scales the corrections cannot hold (the
// nugget), which no analysis of these fields removes. beta cancels in r. Where phi is zero
// (beyond the corrections' grid) r = 1.
//
// Whether the estimate can be trusted is measured, not assumed: the analysis reports at the
// withheld buoys the ratio of the observed minus analysis displacement's variance to
// sigma_a^2 + 2 sigma_fix^2 / T^2 (analysis_report.h, `error_calibration`).
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/gridded_daily.h"

namespace seaice {

// The analysed correction fields' own error variances on a raster, per component (m^2/s^2,
// row-major [j * nx + i]): phi^T Re(P^a_ww) phi of the ocean current's (w) and phi^T Re(P^a_aa)
// phi of the 10 m wind's (a) (corrections.nc, correction_fields_output.h).
struct CorrectionVariances {
  std::vector<double> current, wind;
};

struct AnalysisErrorRasters {
  std::vector<double> variance;     // sigma_a^2
  CorrectionVariances corrections;  // the fields' own
};

class AnalysisErrorModel {
 public:
  // `posterior` and `no_information` are (2n x 2n) over [current; wind] coefficients of `grid`
  // (n centres), per component (m^2/s^2). Throws std::invalid_argument for other sizes or
  // negative variances.
  AnalysisErrorModel(const CurrentCorrectionGrid& grid, const Eigen::MatrixXcd& posterior,
                     const Eigen::MatrixXcd& no_information, std::complex<double> wind_response,
                     double background_variance, double unresolved_variance);
  // sigma_a^2 at (x, y) (m), per component (m^2/s^2).
  double variance(double x, double y) const;
  // sigma_a^2 where phi is zero (m^2/s^2): sigma_u^2 + sigma_b^2.
  double outsideVariance() const { return unresolved_ + background_; }
  // sigma_a^2 at every point of `raster`, row-major [j * nx + i].
  std::vector<double> onRaster(const GridSpec& raster) const;
  // sigma_a^2 and each correction field's own error variance (above) at every point of `raster`,
  // in one pass over the basis.
  AnalysisErrorRasters rasters(const GridSpec& raster) const;

 private:
  CurrentCorrectionGrid grid_;
  Eigen::MatrixXd posterior_, no_information_;  // Re(E P E^*), E = [I, gamma I] (n x n)
  // sigma_a^2 from h P^a h^* and h lambda B h^* at a point.
  double fromQuadraticForms(double after, double before) const;
  Eigen::MatrixXd current_posterior_, wind_posterior_;  // Re of P^a's diagonal blocks (n x n)
  double background_ = 0.0, unresolved_ = 0.0;          // m^2/s^2
};

// The raster the analysis keeps its error maps on: the grid's centres' box with 3 R around it,
// at half the centres' spacing.
GridSpec analysisErrorRaster(const CurrentCorrectionGrid& grid);

}  // namespace seaice
