// The Hollingsworth-Loennberg fit and the cross-validated one (innovation_covariance.h) recover
// the covariance that made their innovations, the Kalman update (cycled_analysis.h) equals the
// information form, and the analysed correction field's raster equals its exact sum.
#include "seaice/assimilation/innovation_covariance.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "seaice/assimilation/cycled_analysis.h"

namespace seaice {
namespace {

// 60 fixed buoys on a 3000 km square, 120 cycles: a field of covariance `covariance(r^2)` per
// component, AR(1) in time with lag correlation rho, plus white noise of sd `noise_sd`. By
// default a two-scale Gaussian field (s_1 = 1e-4 at 150 km, s_2 = 4e-4 at 700 km, per component)
// and noise of variance 1e-4: what the fit must give back.
double twoScales(double r2) {
  return 1e-4 * std::exp(-r2 / (2.0 * 150e3 * 150e3)) +
         4e-4 * std::exp(-r2 / (2.0 * 700e3 * 700e3));
}
std::vector<Innovation> syntheticInnovations(double rho, double (*covariance)(double) = twoScales,
                                             double noise_sd = 0.01) {
  std::mt19937_64 random(20240101);
  std::uniform_real_distribution<double> where(0.0, 3.0e6);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int buoys = 60, cycles = 120;
  std::vector<double> x(buoys), y(buoys);
  for (int i = 0; i < buoys; ++i) {
    x[i] = where(random);
    y[i] = where(random);
  }
  Eigen::MatrixXd c(buoys, buoys);
  for (int i = 0; i < buoys; ++i) {
    for (int j = 0; j < buoys; ++j) {
      const double r2 = std::pow(x[i] - x[j], 2) + std::pow(y[i] - y[j], 2);
      c(i, j) = covariance(r2);
    }
  }
  c.diagonal().array() += 1e-12;
  const Eigen::MatrixXd l = c.llt().matrixL();
  Eigen::VectorXd u = l * Eigen::VectorXd::NullaryExpr(buoys, [&] { return normal(random); });
  Eigen::VectorXd v = l * Eigen::VectorXd::NullaryExpr(buoys, [&] { return normal(random); });
  std::vector<Innovation> out;
  for (int k = 0; k < cycles; ++k) {
    if (k > 0) {
      const double keep = std::sqrt(1.0 - rho * rho);
      u = rho * u +
          keep * (l * Eigen::VectorXd::NullaryExpr(buoys, [&] { return normal(random); }));
      v = rho * v +
          keep * (l * Eigen::VectorXd::NullaryExpr(buoys, [&] { return normal(random); }));
    }
    for (int i = 0; i < buoys; ++i) {
      out.push_back({k, static_cast<std::size_t>(i), x[i], y[i], u(i) + noise_sd * normal(random),
                     v(i) + noise_sd * normal(random)});
    }
  }
  return out;
}

TEST(InnovationCovariance, RecoversTheVariancesLengthsAndMemoryOfATwoScaleField) {
  const std::vector<Innovation> innovations = syntheticInnovations(0.6);
  InnovationCovarianceSettings settings;
  settings.bin_width = 50e3;
  const InnovationCovarianceFit fit = fitInnovationCovariance(innovations, settings);
  // Sampling error of 120 correlated snapshots of 60 buoys: about 10% on the variances.
  EXPECT_NEAR(fit.total_variance, 6e-4, 0.15 * 6e-4);
  EXPECT_NEAR(fit.background_variance, 5e-4, 0.2 * 5e-4);
  EXPECT_NEAR(fit.observation_variance, 1e-4, 0.5e-4);
  EXPECT_NEAR(fit.length, 700e3, 0.25 * 700e3);
  EXPECT_GT(fit.short_variance, 0.3e-4);
  EXPECT_NEAR(fit.short_length, 150e3, 0.5 * 150e3);
  EXPECT_NEAR(fit.background_lag_correlation, 0.6, 0.12);
  EXPECT_EQ(fit.lag_pairs, 60L * 119L);
  EXPECT_GT(fit.pairs, 100000);
}

// Cross-validation on a one-scale field whose length and nugget lie on the interpolation grid
// (C(r) = 5e-4 exp(-r^2 / (450 km)^2), noise 5e-5: r = 0.1): it gives them back, the background
// and observation variances with them, and the memory as the binned fit does.
double oneScale(double r2) { return 5e-4 * std::exp(-r2 / (450e3 * 450e3)); }

TEST(InnovationCovariance, CrossValidationRecoversTheLengthAndNuggetOfAOneScaleField) {
  const std::vector<Innovation> innovations = syntheticInnovations(0.6, oneScale, std::sqrt(5e-5));
  const InnovationCovarianceFit fit = crossValidatedInnovationCovariance(innovations);
  EXPECT_NEAR(fit.length, 450e3 / std::sqrt(2.0), 1.0);  // the grid's 450 km, as g(r; L)
  EXPECT_NEAR(fit.background_variance, 5e-4, 0.2 * 5e-4);
  EXPECT_NEAR(fit.observation_variance, 5e-5, 0.5 * 5e-5);
  EXPECT_EQ(fit.short_variance, 0.0);
  EXPECT_EQ(fit.uniform_variance, 0.0);
  EXPECT_NEAR(fit.total_variance, fit.background_variance + fit.observation_variance, 1e-12);
  EXPECT_NEAR(fit.background_lag_correlation, 0.6, 0.12);
  EXPECT_GT(fit.cross_validation_rms, 0.0);
  // The nugget is at least the floor it is given.
  InnovationCovarianceSettings floor;
  floor.min_observation_variance = 2e-4;
  EXPECT_EQ(crossValidatedInnovationCovariance(innovations, floor).observation_variance, 2e-4);
  // One buoy per cycle: nothing to leave out.
  std::vector<Innovation> lonely;
  for (long k = 0; k < 5; ++k) lonely.push_back({k, 0, 0.0, 0.0, 0.1, 0.0});
  EXPECT_THROW(crossValidatedInnovationCovariance(lonely), std::invalid_argument);
}

TEST(InnovationCovariance, RefusesTooFewInnovations) {
  std::vector<Innovation> two = {{0, 0, 0.0, 0.0, 0.1, 0.0}, {0, 1, 1e5, 0.0, 0.1, 0.0}};
  EXPECT_THROW(fitInnovationCovariance(two), std::invalid_argument);
  InnovationCovarianceSettings bad;
  bad.bin_width = -1.0;
  EXPECT_THROW(fitInnovationCovariance(syntheticInnovations(0.0), bad), std::invalid_argument);
}

// The gain and posterior of kalmanUpdate against the information form, P^a = (P^-1 + H^* H / R)^-1
// and K = P^a H^* / R, on a random complex problem (agreement to rounding).
TEST(KalmanUpdate, EqualsTheInformationForm) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 6, m = 4;
  const auto complexMatrix = [&](int rows, int cols) {
    return Eigen::MatrixXcd::NullaryExpr(
        rows, cols, [&] { return std::complex<double>(normal(random), normal(random)); });
  };
  const Eigen::MatrixXcd a = complexMatrix(n, n);
  const Eigen::MatrixXcd prior = a * a.adjoint() + Eigen::MatrixXcd::Identity(n, n);
  const Eigen::MatrixXcd h = complexMatrix(m, n);
  const Eigen::VectorXcd d = complexMatrix(m, 1);
  const double r = 0.3;
  const KalmanUpdate update = kalmanUpdate(prior, h, r, d);
  const Eigen::MatrixXcd information = prior.inverse() + h.adjoint() * h / r;
  const Eigen::MatrixXcd posterior = information.inverse();
  EXPECT_LT((update.posterior - posterior).norm(), 1e-10 * posterior.norm());
  EXPECT_LT((update.gain - posterior * h.adjoint() / r).norm(), 1e-10 * update.gain.norm());
  const Eigen::MatrixXcd s = h * prior * h.adjoint() + r * Eigen::MatrixXcd::Identity(m, m);
  EXPECT_NEAR(update.chi2_per_component, (d.adjoint() * s.inverse() * d)(0).real() / (2.0 * m),
              1e-12);
  EXPECT_THROW(kalmanUpdate(prior, h, 0.0, d), std::invalid_argument);
}

// The raster of the analysed field against the exact basis sum: within 1% of the field's peak
// everywhere, and zero far outside.
TEST(CycledCorrectionField, RasterMatchesTheExactField) {
  const CurrentCorrectionGrid grid = correctionGridCovering(0.0, 1.0e6, 0.0, 0.6e6, 150e3);
  CycledCorrectionField field("test", grid);
  std::vector<std::complex<double>> c(grid.centres());
  std::mt19937_64 random(3);
  std::normal_distribution<double> normal(0.0, 0.05);
  for (auto& value : c) value = {normal(random), normal(random)};
  field.set(c);
  double peak = 0.0, worst = 0.0;
  for (double x = -3e5; x <= 1.3e6; x += 17e3) {
    for (double y = -3e5; y <= 0.9e6; y += 13e3) {
      const Eigen::Vector2d exact = field.exactAt(x, y);
      peak = std::max(peak, exact.norm());
      worst = std::max(worst, (field.at(x, y, 0.0) - exact).norm());
    }
  }
  EXPECT_LT(worst, 0.01 * peak) << worst << " of " << peak;
  EXPECT_EQ(field.at(-5e6, 0.0, 0.0), Eigen::Vector2d(0.0, 0.0));
  EXPECT_THROW(field.set({}), std::invalid_argument);
}

// The wind scale is the complex product epsilon W: at epsilon = 0.2 i a wind of (3, 4) m/s gives
// (-0.8, 0.6) m/s (0.2 times the wind turned 90 degrees anticlockwise), exactly; 0 gives nothing.
TEST(WindScaleField, IsTheComplexProductWithTheWind) {
  WindScaleField scale(std::make_shared<UniformField>(3.0, 4.0));
  EXPECT_EQ(scale.at(1e5, 2e5, 3600.0), Eigen::Vector2d(0.0, 0.0));
  scale.set({0.0, 0.2});
  const Eigen::Vector2d v = scale.at(1e5, 2e5, 3600.0);
  EXPECT_NEAR(v.x(), -0.8, 1e-15);
  EXPECT_NEAR(v.y(), 0.6, 1e-15);
  scale.set({-0.1, 0.0});
  EXPECT_NEAR(scale.at(0.0, 0.0, 0.0).y(), -0.4, 1e-15);
  EXPECT_THROW(WindScaleField(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
