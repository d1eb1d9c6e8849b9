// One cycle of the cycled analysis as CycledAnalysis::analyse() builds it, step by step
// (cycled_analysis.cc: the forecast and its innovations; cycled_analysis_update.cc: the
// covariances, the update and what the cycle keeps). Private to the library.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstddef>
#include <vector>

#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/innovation_covariance.h"
#include "seaice/model/engine/model.h"

namespace seaice {

struct CycledAnalysis::Filter {
  Eigen::VectorXcd z;  // m/s, [current coefficients; wind coefficients], z^a of the last cycle
  Eigen::MatrixXcd p;  // m^2/s^2 per component, its covariance (empty before the first cycle)
};

struct CycledAnalysis::Cycle {
  // The cycle [t0, t1] and its AR(1) factors (A2).
  double t0 = 0.0, t1 = 0.0, length = 0.0;  // s
  long index = 0;                           // k
  double a_current = 1.0, a_wind = 1.0;     // e^{-T/tau_w}, e^{-T/tau_a}
  double a_scale = 1.0;                     // e^{-T/tau_s}, of the wind scale
  Eigen::VectorXcd zf;                      // m/s (epsilon: 1), z^f = A z^a of the last cycle
  ModelState state;                         // the analysis model's at t0: each forecast's start
  // The displacements compared (geometry only), and the forecast's wind factor gamma.
  std::vector<CycleInnovation> segments;
  std::complex<double> gamma{0.0, 0.0};
  CycleDiagnostics diag;
  // The innovations (1): this cycle's rows of innovations_ from `first`; the used ones with the
  // forecast point of each, their operator (2) without beta, and d less what the past cycles'
  // corrections made of a fix interval's misfit (past_offset).
  std::size_t first = 0;
  std::vector<std::size_t> used_rows, point_of_row;
  Eigen::MatrixXcd h;                             // m x coefficients() (2n, or 2n + 1)
  Eigen::VectorXcd d;                             // m/s
  std::vector<std::complex<double>> past_offset;  // m/s
  long oldest = 0;                                // the newest cycle out of the history window
  InnovationCovarianceSettings fit_settings;      // with the cycle's floors of R
  // The background: the coefficients' correlation g, B, and each field's variance.
  Eigen::MatrixXd g;                                   // 1
  Eigen::MatrixXcd b;                                  // m^2/s^2 (epsilon's entry: 1)
  double current_variance = 0.0, wind_variance = 0.0;  // m^2/s^2
  // The update: P^f and the Kalman update with R.
  Eigen::MatrixXcd pf;  // m^2/s^2
  KalmanUpdate update;
  double observation_variance = 0.0;  // m^2/s^2 per component
};

}  // namespace seaice
