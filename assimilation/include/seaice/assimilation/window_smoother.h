#pragma once
// The smoother of the cycled analysis (`--mode smoother`; docs/assimilation.md, "Smoother"): Ceres
// estimates the wind and ocean-current correction fields of every cycle of a window (default 10
// cycles, windows every 5) against every observed displacement in it, with the filter's forecast
// at the window's start as background and smoothness priors in space and time, so that the
// corrections of a cycle also use the observations after it.
//
// Controls: the departures delta_k of every cycle k0..k1 of the window from the filter's
// analysis, in the eigenvectors of cycle k's correlation of B: z_k = z^a_k + U_k delta_k per
// field, one Ceres parameter block per cycle and mode j (Re, Im of the current's and of the
// wind's coefficient). With B_k = diag(v_c g_k, v_w g_k) (cycled_analysis.h; v the coefficients'
// variance with the cycle's inflation lambda, g their correlation scaled to a unit field at the
// grid's centre) and g_k = U_k diag(mu) U_k^T, the modes are independent a priori, so the priors
// below are diagonal in them and hold B's correlations exactly: a field's large scales keep their
// variance (a prior on white coefficients with a penalty on neighbours' differences gives the
// uniform mode a tenth of it at the correlation lengths the filter fits). Residuals, all linear in
// delta (a sparse linear least-squares problem, solved by Levenberg-Marquardt with the sparse
// normal Cholesky solver in one or two iterations):
//   observations, at each used buoy b of cycle k (cycled_analysis.h (1)-(2), linearised about the
//     filter's analysis run, which ran with z^a_k and left the misfit d^a_b = observed minus
//     analysis displacement per time):
//       (d^a_b - beta_k s_b phi_b^T U_k (delta^c_k + gamma_k delta^w_k)) / sqrt(R_k),
//     s_b the share of the buoy's observed interval in the cycle (1 but for the fix intervals of
//     cycled_analysis.h (1'));
//   time, the AR(1) model of the corrections (cycled_analysis.h (2)): e_k = z_k - a z_{k-1} has
//     the covariance (1 - a^2) v_k g_k, so for k > k0 each mode j of cycle k gives
//       (u_j^T (z^a_k - a z^a_{k-1}) + delta_kj - a u_j^T U_{k-1} delta_{k-1}) / sqrt((1 - a^2) v_k
//       mu_j),
//     one block per mode where the two cycles share g (U_k^T U_{k-1} = I), one dense block where
//     the filter's covariance fit changed it;
//   background at k0, what the observations before the window say: z_k0 against the filter's
//     forecast z^f_k0 with the filter's P^f in the kept modes (SmootherCycle::forecast_in_modes,
//     whitened by its Cholesky factor), or where the filter did not keep it, P^f taken as S g S,
//     S the diagonal that gives P^f's own variances (S_i^2 = P^f_ii / g_ii): B's correlations
//     with the variances that the observations so far have left, whitened as
//     diag(mu)^-1/2 U^T S^-1 (z_k0 - z^f_k0) (one dense block either way).
// An unanalysed cycle has the modes of its neighbour in the window; the modes beyond
// `mode_variance_fraction` of g's trace are left out (their prior variance is negligible). Each
// cycle's smoothed corrections come from the window in whose middle it lies (windows overlap by
// window - stride cycles; the first and last cycles from the first and last windows), so every
// cycle is estimated with observations on both sides where the run has them. With one window over
// every cycle and the filter's P^f at the first, this is the fixed-interval Kalman smoother of the
// filter's linear model (window_smoother_test.cc holds it to the Rauch-Tung-Striebel recursion).
#include <Eigen/Core>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/current_correction.h"

namespace seaice {

// A correlation matrix's eigenvectors (columns, orthonormal) and eigenvalues, largest first,
// those above 1e-12 of the largest (a Gaussian correlation of close centres is singular to
// rounding and has negative ones).
struct CorrelationModes {
  Eigen::MatrixXd vectors;   // centres x modes
  Eigen::VectorXd values;    // mu_j
  Eigen::VectorXd diagonal;  // g_ii, the correlation's own diagonal
};
std::shared_ptr<const CorrelationModes> correlationModes(const Eigen::MatrixXd& g);
// How many of the modes, largest first, hold `fraction` of their sum.
int keptModes(const CorrelationModes& modes, double fraction);

// What the filter knew of one cycle.
struct SmootherCycle {
  double time = 0.0;                     // s, t_k
  Eigen::VectorXcd analysis, forecast;   // m/s, z^a_k and z^f_k (2n: current, then wind)
  Eigen::VectorXd forecast_sd;           // m/s per component, sqrt(diag P^f_k) (2n)
  double a_current = 1.0, a_wind = 1.0;  // A over the step into this cycle
  // m^2/s^2 per component, v of B = diag(v_c g, v_w g), with the cycle's inflation.
  double current_variance = 0.0, wind_variance = 0.0;
  // The eigenvectors and eigenvalues of g (correlationModes); nullptr: none kept (the smoother
  // takes a later cycle's within the window).
  std::shared_ptr<const CorrelationModes> modes;
  // P^f in the kept modes of `modes` (U^T P^f U, current's modes then the wind's; complex,
  // Hermitian): the window's background when the window starts here; nullptr: S g S instead.
  std::shared_ptr<const Eigen::MatrixXcd> forecast_in_modes;
  std::complex<double> response{1.0, 0.0};       // beta
  std::complex<double> wind_response{0.0, 0.0};  // gamma
  double observation_variance = 0.0;             // m^2/s^2 per component, R_k
  struct Misfit {
    double x = 0.0, y = 0.0;                // m, the innovation's position
    std::complex<double> misfit{0.0, 0.0};  // m/s, d^a_b
    double share = 1.0;  // of the observed interval in the cycle (cycled_analysis.h (1'))
  };
  std::vector<Misfit> observations;  // used buoys; empty: not analysed (no observation term)
  bool analysed = false;             // false: the priors alone (z^a = z^f)
};

struct WindowSmootherSettings {
  double mode_variance_fraction = 0.99;  // of g's trace kept in the window's modes
  int window_cycles = 10;                // k1 - k0 + 1
  int stride_cycles = 5;                 // between window starts
  int max_iterations = 10;
  // Runs of the model with the smoothed corrections, each relinearising the next smoothing about
  // itself (CycledAnalysis::beginSmoothedCycle; the last run is the product).
  int outer_iterations = 2;
  bool IsValid(std::string* error) const;
};

struct WindowSolve {
  int first = 0, last = 0;  // cycles k0, k1
  bool converged = false;   // Ceres's termination was CONVERGENCE
  std::string termination;  // Ceres's message
  int iterations = 0;
  double cost_initial = 0.0,
         cost_final = 0.0;  // 1/2 sum of squared residuals, at z^a and at the end
  long observations = 0;
  int modes = 0;  // of B's correlation at the window's first cycle, kept
};

struct SmootherResult {
  std::vector<Eigen::VectorXcd> smoothed;  // m/s, z^s_k for every cycle
  std::vector<WindowSolve> windows;
  int unconverged = 0;  // windows Ceres did not converge on (their cycles keep z^a)
};

// Throws std::invalid_argument for invalid settings or cycles whose sizes do not fit the grid.
SmootherResult smoothCorrections(const CurrentCorrectionGrid& grid,
                                 const std::vector<SmootherCycle>& cycles,
                                 const WindowSmootherSettings& settings = {});

}  // namespace seaice
