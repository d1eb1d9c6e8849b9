#pragma once
// The smoother of the cycled analysis (`--mode smoother`; docs/assimilation.md, "Smoother"): Ceres
// estimates the wind and ocean-current correction fields of every cycle of a window (default 6
// cycles, windows every 3) against every observed displacement in it, with the filter's forecast
// at the window's start as background and smoothness priors in space and time, so that the
// corrections of a cycle also use the observations after it.
//
// Controls: the complex coefficients z_k = [c_k; w_k] (current, wind; n centres of the
// corrections' grid each) of the cycles k0..k1 of the window, as a long and a short component
// (below), one Ceres parameter block per cycle, centre and component (Re c, Im c, Re w, Im w).
// Residuals, all linear in z (so the problem is a sparse linear least-squares problem, solved by
// Levenberg-Marquardt with the sparse normal Cholesky solver in one or two iterations):
//   observations, at each used buoy b of cycle k (cycled_analysis.h (1)-(2), linearised about the
//     filter's analysis run, which ran with z^a_k and left the misfit d^a_b = observed minus
//     analysis displacement per time):
//       (d^a_b - s_b beta_k phi_b^T [(c_k - c^a_k) + gamma_k (w_k - w^a_k)]) / sqrt(R_k),
//     s_b the share of the buoy's observed interval in the cycle (1 but for the fix intervals of
//     cycled_analysis.h (1'));
//   background at k0: the long part against z^f_k0 and the short part against 0, with sd^f
//     sqrt(1 - f_s) and sd^f sqrt(f_s), sd^f the filter's forecast standard deviation of each
//     coefficient (sqrt of P^f's diagonal): what the observations before the window say;
//   time, the AR(1) model of the corrections (cycled_analysis.h): e_k = z_k - A_k z_{k-1} for
//     k > k0, each field's e over sqrt(1 - a^2) sigma (sigma its coefficients' prior sd, from B);
//   space: B has two parts (cycled_analysis.h: a short scale, nearly white on the coefficients,
//     and a basin-scale part), so z_k = l_k + s_k, two components with their own priors: the
//     short one's AR(1) innovation white with the short share f_s of the variance, the long one's
//     with the rest, (1 - f_s), and the difference of neighbouring centres (x and y) over
//     sqrt(2 (1 - rho)) times its sd, rho the long part's correlation at one spacing: a Gaussian
//     Markov random field whose precision holds the long part's smoothness.
// Each cycle's smoothed corrections come from the window in whose middle it lies (windows overlap
// by window - stride cycles; the first and last cycles from the first and last windows), so every
// cycle is estimated with observations on both sides where the run has them.
#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "seaice/assimilation/current_correction.h"

namespace seaice {

// What the filter knew of one cycle.
struct SmootherCycle {
  double time = 0.0;                       // s, t_k
  Eigen::VectorXcd analysis, forecast;     // m/s, z^a_k and z^f_k (2n: current, then wind)
  Eigen::VectorXd forecast_sd;             // m/s per component, sqrt(diag P^f_k) (2n)
  double a_current = 1.0, a_wind = 1.0;    // A over the step into this cycle
  double current_sd = 0.0, wind_sd = 0.0;  // m/s, the coefficients' prior sd (B's diagonal)
  // B's short-scale share of that variance (the part nearly white on the coefficients), and the
  // rest's correlation rho at one centre spacing.
  double short_share = 0.0;
  double neighbour_correlation = 0.0;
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
  int window_cycles = 6;  // k1 - k0 + 1
  int stride_cycles = 3;  // between window starts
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
