// The smoother's Ceres problem (window_smoother.h) against the Rauch-Tung-Striebel smoother of the
// filter's linear model, and the smoother's use of later observations: on a linear twin
// the smoothed corrections of a window's first cycle are closer to the truth than the filter's.
#include "seaice/assimilation/window_smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "seaice/assimilation/cycled_analysis.h"

namespace seaice {
namespace {

// num x num centres over [0, extent]^2 (m), basis width one spacing.
CurrentCorrectionGrid squareGrid(double extent, int num) {
  CurrentCorrectionGrid grid;
  grid.x_min = grid.y_min = 0.0;
  grid.x_max = grid.y_max = extent;
  grid.nx = grid.ny = num;
  grid.width_factor = 1.0;
  return grid;
}

// The Gaussian correlation of a grid's coefficients at `length` (m), as B's correlation g.
Eigen::MatrixXd gaussianCorrelation(const CurrentCorrectionGrid& grid, double length) {
  const int n = grid.centres();
  Eigen::MatrixXd g(n, n);
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      g(k, l) = std::exp(-(std::pow(grid.centreX(k) - grid.centreX(l), 2) +
                           std::pow(grid.centreY(k) - grid.centreY(l), 2)) /
                         (2.0 * length * length));
    }
  }
  return g;
}

// One window over every cycle, the filter's own linear model (AR(1) corrections with B =
// diag(v_c g, v_w g), P^f = B at the first cycle, the observation operator beta [phi, gamma phi]
// with complex beta and gamma, so that the wind and the current are both seen and mixed): the
// smoother's least squares is the fixed-interval Kalman smoother, and its solution must equal the
// Rauch-Tung-Striebel recursion run backward over the filter's analyses.
// B's correlation length per cycle (m; a change of g between cycles takes the smoother's dense
// path, U_k^T U_{k-1} != I).
// With `first` > 0 the window starts at cycle `first`, after the filter's analyses: its background
// is the filter's P^f there (SmootherCycle::forecast_in_modes), and the smoother must equal the
// recursion over the cycles from `first` on (which needs only the filter's quantities there), and
// differ from it with the S g S approximation of P^f.
void expectRauchTungStriebel(const std::vector<double>& lengths, int first = 0) {
  const CurrentCorrectionGrid grid = squareGrid(450e3, 4);
  const int n = grid.centres();
  const double v_c = 0.03 * 0.03, v_w = 2.0 * 2.0;  // m^2/s^2 per component
  const double a_c = 0.9, a_w = 0.6, r = 2e-4;      // -, -, m^2/s^2
  const std::complex<double> beta(0.8, -0.1), gamma(0.015, -0.005);
  Eigen::VectorXd a(2 * n);
  a.head(n).setConstant(a_c);
  a.tail(n).setConstant(a_w);
  const Eigen::VectorXd keep = (1.0 - a.array().square()).sqrt().matrix();
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> where(-50e3, 500e3);
  const int k_count = static_cast<int>(lengths.size());
  std::vector<SmootherCycle> cycles;
  std::vector<Eigen::MatrixXcd> analysis_p, forecast_p;
  Eigen::VectorXcd z = Eigen::VectorXcd::Zero(2 * n);
  Eigen::MatrixXcd p;
  for (int k = 0; k < k_count; ++k) {
    SmootherCycle c;
    c.time = k * 86400.0;
    c.a_current = a_c;
    c.a_wind = a_w;
    const Eigen::MatrixXd g = gaussianCorrelation(grid, lengths[k]);
    const std::shared_ptr<const CorrelationModes> modes = correlationModes(g);
    ASSERT_EQ(modes->values.size(), n);
    Eigen::MatrixXcd b = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
    b.topLeftCorner(n, n) = v_c * g.cast<std::complex<double>>();
    b.bottomRightCorner(n, n) = v_w * g.cast<std::complex<double>>();
    const Eigen::VectorXcd zf = k == 0 ? z : Eigen::VectorXcd(a.asDiagonal() * z);
    const Eigen::MatrixXcd pf = k == 0
                                    ? b
                                    : Eigen::MatrixXcd(a.asDiagonal() * p * a.asDiagonal() +
                                                       keep.asDiagonal() * b * keep.asDiagonal());
    // The modes are g's: g = U diag(mu) U^T.
    EXPECT_LT((modes->vectors * modes->values.asDiagonal() * modes->vectors.transpose() - g).norm(),
              1e-10 * g.norm());
    const int m = 3;
    Eigen::MatrixXcd h(m, 2 * n);
    Eigen::VectorXcd y(m);
    for (int o = 0; o < m; ++o) {
      SmootherCycle::Misfit misfit;
      misfit.x = where(random);
      misfit.y = where(random);
      for (int i = 0; i < n; ++i) {
        const double phi = grid.basis(i, misfit.x, misfit.y);
        h(o, i) = beta * phi;
        h(o, n + i) = beta * gamma * phi;
      }
      y(o) = {0.05 * normal(random), 0.05 * normal(random)};
      c.observations.push_back(misfit);
    }
    const KalmanUpdate update = kalmanUpdate(pf, h, r, y - h * zf);
    z = zf + update.gain * (y - h * zf);
    p = update.posterior;
    for (int o = 0; o < m; ++o) c.observations[o].misfit = y(o) - (h.row(o) * z)(0);  // d^a
    c.analysis = z;
    c.forecast = zf;
    c.forecast_sd = pf.diagonal().real().cwiseSqrt();
    c.current_variance = v_c;
    c.wind_variance = v_w;
    c.modes = modes;
    c.response = beta;
    c.wind_response = gamma;
    c.observation_variance = r;
    c.analysed = true;
    cycles.push_back(c);
    analysis_p.push_back(p);
    forecast_p.push_back(pf);
  }
  // Rauch, Tung and Striebel (1965): z^s_k = z^a_k + P^a_k A (P^f_{k+1})^-1 (z^s_{k+1} -
  // z^f_{k+1}).
  std::vector<Eigen::VectorXcd> rts(k_count);
  rts[k_count - 1] = cycles[k_count - 1].analysis;
  for (int k = k_count - 2; k >= 0; --k) {
    const Eigen::MatrixXcd gain = analysis_p[k] * a.asDiagonal() * forecast_p[k + 1].inverse();
    rts[k] = cycles[k].analysis + gain * (rts[k + 1] - cycles[k + 1].forecast);
  }
  WindowSmootherSettings settings;
  settings.window_cycles = k_count - first;
  settings.stride_cycles = k_count - first;
  settings.mode_variance_fraction = 1.0;
  std::vector<SmootherCycle> window(cycles.begin() + first, cycles.end());
  const SmootherResult approximate = smoothCorrections(grid, window, settings);
  if (first > 0) {
    const Eigen::MatrixXd& vectors = window[0].modes->vectors;
    Eigen::MatrixXcd u = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
    u.topLeftCorner(n, n) = vectors.cast<std::complex<double>>();
    u.bottomRightCorner(n, n) = vectors.cast<std::complex<double>>();
    window[0].forecast_in_modes =
        std::make_shared<const Eigen::MatrixXcd>(u.adjoint() * forecast_p[first] * u);
  }
  const SmootherResult result = smoothCorrections(grid, window, settings);
  ASSERT_EQ(result.windows.size(), 1u);
  EXPECT_TRUE(result.windows[0].converged) << result.windows[0].termination;
  EXPECT_LT(result.windows[0].cost_final, result.windows[0].cost_initial);
  double approximation_error = 0.0;
  for (int k = first; k < k_count; ++k) {
    const Eigen::VectorXcd& smoothed = result.smoothed[k - first];
    const double scale_c = rts[k].head(n).norm(), scale_w = rts[k].tail(n).norm();
    EXPECT_LT((smoothed - rts[k]).head(n).norm(), 1e-7 * scale_c) << k;
    EXPECT_LT((smoothed - rts[k]).tail(n).norm(), 1e-7 * scale_w) << k;
    if (k + 1 < k_count) {  // the smoother did something: later observations moved it
      EXPECT_GT((rts[k] - cycles[k].analysis).norm(), 0.05 * cycles[k].analysis.norm()) << k;
    }
    approximation_error = std::max(
        approximation_error, (approximate.smoothed[k - first] - rts[k]).norm() / rts[k].norm());
  }
  if (first > 0) {
    EXPECT_GT(approximation_error, 1e-3);
  }
}

TEST(WindowSmoother, EqualsTheRauchTungStriebelSmootherOfTheFiltersModel) {
  expectRauchTungStriebel({200e3, 200e3, 200e3, 200e3, 200e3});
}

TEST(WindowSmoother, EqualsTheRauchTungStriebelSmootherWhenBsCorrelationChanges) {
  expectRauchTungStriebel({200e3, 200e3, 300e3, 300e3, 150e3});
}

TEST(WindowSmoother, EqualsTheRauchTungStriebelSmootherFromTheFiltersForecastCovariance) {
  expectRauchTungStriebel({200e3, 200e3, 200e3, 200e3, 200e3}, 2);
}

// A steady current correction (a = 1 in the truth) on a 5 x 5 grid seen by 4 new random buoys per
// cycle: the Kalman filter's first cycle has only its own 4 buoys, the smoother's first cycle all
// 24 of its window. The smoothed first cycle is closer to the truth; every window converges.
TEST(WindowSmoother, UsesLaterObservations) {
  const CurrentCorrectionGrid grid = squareGrid(600e3, 5);
  const int n = grid.centres();
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> where(0.0, 600e3);
  const double sigma = 0.05, r = 1e-6;  // m/s, m^2/s^2
  // B: Gaussian correlation of the coefficients at 300 km; the truth a draw from it.
  const Eigen::MatrixXd g = gaussianCorrelation(grid, 300e3);
  const std::shared_ptr<const CorrelationModes> modes = correlationModes(g);
  const Eigen::MatrixXd root =
      Eigen::LLT<Eigen::MatrixXd>(g + 1e-9 * Eigen::MatrixXd::Identity(n, n)).matrixL();
  Eigen::VectorXcd truth(2 * n);
  Eigen::VectorXd re(n), im(n);
  for (int k = 0; k < n; ++k) {
    re(k) = normal(random);
    im(k) = normal(random);
  }
  const Eigen::VectorXd tr = sigma * root * re, ti = sigma * root * im;
  for (int k = 0; k < n; ++k) {
    truth(k) = {tr(k), ti(k)};
    truth(n + k) = 0.0;
  }
  Eigen::MatrixXcd b = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
  b.topLeftCorner(n, n) = sigma * sigma * g.cast<std::complex<double>>();
  b.bottomRightCorner(n, n) = 1e-6 * Eigen::MatrixXcd::Identity(n, n);  // no wind error
  const double a = 0.999;
  Eigen::VectorXcd z = Eigen::VectorXcd::Zero(2 * n);
  Eigen::MatrixXcd p = b;
  std::vector<SmootherCycle> cycles;
  const int k_count = 6;
  for (int k = 0; k < k_count; ++k) {
    SmootherCycle c;
    c.time = k * 86400.0;
    const Eigen::VectorXcd zf = a * z;
    const Eigen::MatrixXcd pf = k == 0 ? b : Eigen::MatrixXcd(a * a * p + (1 - a * a) * b);
    Eigen::MatrixXcd h(4, 2 * n);
    Eigen::VectorXcd d(4);
    for (int q = 0; q < 4; ++q) {
      SmootherCycle::Misfit o;
      o.x = where(random);
      o.y = where(random);
      for (int i = 0; i < n; ++i) {
        h(q, i) = grid.basis(i, o.x, o.y);
        h(q, n + i) = 0.0;
      }
      const std::complex<double> observed =
          (h.row(q) * truth)(0) +
          std::complex<double>(std::sqrt(r) * normal(random), std::sqrt(r) * normal(random));
      d(q) = observed - (h.row(q) * zf)(0);
      c.observations.push_back(o);
      c.observations.back().misfit = observed;  // set to d^a below
    }
    const KalmanUpdate update = kalmanUpdate(pf, h, r, d);
    z = zf + update.gain * d;
    p = update.posterior;
    c.analysis = z;
    c.forecast = zf;
    c.forecast_sd = pf.diagonal().real().cwiseSqrt();
    for (int q = 0; q < 4; ++q) c.observations[q].misfit -= (h.row(q) * z)(0);  // d^a
    c.a_current = c.a_wind = a;
    c.current_variance = sigma * sigma;
    c.wind_variance = 1e-6;
    c.modes = modes;
    c.observation_variance = r;
    c.analysed = true;
    cycles.push_back(c);
  }
  WindowSmootherSettings settings;
  settings.window_cycles = 6;
  const SmootherResult result = smoothCorrections(grid, cycles, settings);
  EXPECT_EQ(result.unconverged, 0);
  const auto error = [&](const Eigen::VectorXcd& v) { return (v - truth).head(n).norm(); };
  const double filter_first = error(cycles[0].analysis), smoother_first = error(result.smoothed[0]);
  EXPECT_LT(smoother_first, 0.7 * filter_first) << smoother_first << " vs " << filter_first;
  std::printf("first cycle's current error: filter %.4f, smoother %.4f m/s (coefficient norm)\n",
              filter_first, smoother_first);
}

}  // namespace
}  // namespace seaice
