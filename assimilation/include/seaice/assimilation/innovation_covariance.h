#pragma once
// Background- and observation-error covariances estimated from innovations (observed minus model
// velocity over an analysis cycle at each buoy), the Hollingsworth and Loennberg (1986) method:
// observation errors of different buoys are uncorrelated, so the covariance of two buoys'
// innovations in the same cycle, as a function of their distance r > 0, is the background (model
// and forcing) error covariance alone; extrapolated to r = 0 it gives the background variance,
// and the rest of the innovations' variance at r = 0 is the observation (and unresolved
// small-scale) error, the "nugget".
//
// Per velocity component (u and v pooled, errors taken isotropic and the two components
// uncorrelated), with second moments about zero (the forcing errors a correction field estimates
// have a mean, and a correction's prior has mean zero, so the mean is part of what it covers):
//   C(r) = <(u_i u_j + v_i v_j) / 2> over pairs i != j of one cycle at distance r (binned),
//   C(r) ~ s_1 g(r; L_1) + s_2 g(r; L_2) + c,  g(r; L) = exp(-r^2 / (2 L^2)),  for r > 0
//          (weighted least squares over the bins, the weights the pair counts; L_1 < L_2 / 2 on
//          a log grid, s_1, s_2, c >= 0 in closed form for each pair),
//   sigma_b^2 = s_1 + s_2 + c,  sigma_o^2 = <(u_i^2 + v_i^2) / 2> - sigma_b^2  (at least
//          `min_observation_variance`).
// Two scales because the drift errors have two: the buoys' close neighbours share a local error
// (a few hundred km: the ice's own response, a front of the wind) that one Gaussian cannot hold
// together with the basin-scale error of the forcing; fitted with one, L stretches to the long
// scale and the short-scale part is taken for observation error.
// The constant c is the part of the error shared by the whole network (a wind factor or a mean
// drift that is wrong everywhere): without it the Gaussian alone stretches L to cover it, and the
// local errors the buoys resolve are then spread too far (`offset` = false fits s alone).
// The memory of the errors: the correlation of one buoy's innovations one cycle apart, rho, is
// that of the background part times its share of the variance, so the background's lag-one
// correlation is rho_b = rho C(0) / sigma_b^2 (clipped to [0, 1]).
//
// Cross-validation (crossValidatedInnovationCovariance), the same model fitted instead by what it
// predicts: one Gaussian C(r) = sigma_b^2 exp(-r^2 / L_cv^2) (g(r; L_cv / sqrt 2) above) and the
// nugget r sigma_b^2, the (L_cv, r) of the grid of interpolation_baseline.h that best predicts
// each buoy's innovation from the other buoys' of the same cycle (leave one buoy out; the fit of
// the statistical baseline every analysis is scored against, fitInterpolation), and
// sigma_b^2 = C(0) / (1 + r). No binning and no extrapolation to r = 0: the nugget is what the
// neighbours cannot predict, not a difference of two estimates of C(0), and the length is the one
// that interpolates best between the buoys, which is what an analysis is for.
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace seaice {

// One innovation: a buoy's observed minus the model's velocity over one cycle.
struct Innovation {
  long cycle = 0;              // analysis cycle index
  std::size_t trajectory = 0;  // which buoy (pairs within one buoy are not used in space)
  double x = 0.0, y = 0.0;     // m, model plane, the middle of the cycle's observed displacement
  double u = 0.0, v = 0.0;     // m/s
};

struct InnovationCovarianceSettings {
  double bin_width = 100e3;               // m, distance bins of C(r)
  double max_distance = 2000e3;           // m, pairs farther apart are not binned
  double min_length = 50e3;               // m, the L grid's range
  double max_length = 3000e3;             // m
  double min_observation_variance = 0.0;  // m^2/s^2, floor of sigma_o^2
  bool offset = true;                     // fit the constant c
  bool two_scales = true;                 // fit s_1 g(r; L_1) (false: s_2 g(r; L_2) + c only)
  bool IsValid(std::string* error) const;
};

struct CovarianceBin {
  double distance = 0.0;    // m, mean distance of the bin's pairs
  double covariance = 0.0;  // m^2/s^2, C(r)
  long pairs = 0;
};

struct InnovationCovarianceFit {
  double background_variance = 0.0;   // m^2/s^2, sigma_b^2 = s + c per component
  double uniform_variance = 0.0;      // m^2/s^2, c
  double short_variance = 0.0;        // m^2/s^2, s_1 (0: one scale fitted best)
  double short_length = 0.0;          // m, L_1 (0: one scale)
  double length = 0.0;                // m, L_2 (the one scale when s_1 = 0)
  double observation_variance = 0.0;  // m^2/s^2, sigma_o^2 per component
  double total_variance = 0.0;        // m^2/s^2, C(0), per component
  // rho_b above; NaN when no buoy has innovations in two consecutive cycles.
  double background_lag_correlation = 0.0;
  long innovations = 0, pairs = 0, lag_pairs = 0;
  // Cross-validation only: the leave-one-buoy-out vector RMS at the fit (m/s; NaN otherwise).
  double cross_validation_rms = std::numeric_limits<double>::quiet_NaN();
  std::vector<CovarianceBin> bins;
};

// Throws std::invalid_argument for invalid settings, or fewer than 3 innovations or 2 non-empty
// bins (nothing to fit).
InnovationCovarianceFit fitInnovationCovariance(std::span<const Innovation> innovations,
                                                const InnovationCovarianceSettings& settings = {});
// By cross-validation (above): s_1 = c = 0, L = L_cv / sqrt 2, sigma_o^2 at least
// settings.min_observation_variance, no bins; the lag correlation as above. Throws
// std::invalid_argument for invalid settings, fewer than 3 innovations or no cycle with two buoys.
InnovationCovarianceFit crossValidatedInnovationCovariance(
    std::span<const Innovation> innovations, const InnovationCovarianceSettings& settings = {});
// rho_b of the fit's background variance (background_lag_correlation, lag_pairs).
void setBackgroundLagCorrelation(std::span<const Innovation> innovations,
                                 InnovationCovarianceFit& fit);

}  // namespace seaice
