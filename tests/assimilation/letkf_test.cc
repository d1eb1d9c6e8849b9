// The LETKF's ensemble-space analysis (letkf.h) against closed forms: Gaspari-Cohn's published
// values, the Kalman filter with the ensemble's own covariance (the ETKF is exact in the
// ensemble's subspace for a linear observation operator), inflation, no observations, and the
// relaxation to prior spread.
#include "seaice/assimilation/letkf.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace seaice {
namespace {

TEST(GaspariCohn, PublishedValuesAndCompactSupport) {
  EXPECT_DOUBLE_EQ(gaspariCohn(0.0, 100.0), 1.0);
  EXPECT_NEAR(gaspariCohn(100.0, 100.0), 5.0 / 24.0, 1e-15);  // both branches meet at r = 1
  EXPECT_NEAR(gaspariCohn(100.0 * (1.0 - 1e-12), 100.0), gaspariCohn(100.0 * (1.0 + 1e-12), 100.0),
              1e-10);
  EXPECT_EQ(gaspariCohn(200.0, 100.0), 0.0);
  EXPECT_EQ(gaspariCohn(350.0, 100.0), 0.0);
  EXPECT_NEAR(gaspariCohn(-50.0, 100.0), gaspariCohn(50.0, 100.0), 0.0);
  // r = 1/2: -1/128 + 1/32 + 5/64 - 5/12 + 1 (eq. 4.10's first branch by hand).
  EXPECT_NEAR(gaspariCohn(50.0, 100.0), -1.0 / 128 + 1.0 / 32 + 5.0 / 64 - 5.0 / 12 + 1.0, 1e-15);
  // r = 3/2: 1/12 r^5 - 1/2 r^4 + 5/8 r^3 + 5/3 r^2 - 5 r + 4 - 2/(3 r) by hand.
  const double r = 1.5;
  EXPECT_NEAR(gaspariCohn(150.0, 100.0),
              std::pow(r, 5) / 12 - std::pow(r, 4) / 2 + 5 * std::pow(r, 3) / 8 + 5 * r * r / 3 -
                  5 * r + 4 - 2 / (3 * r),
              1e-15);
  double last = 1.0;
  for (double d = 1.0; d < 200.0; d += 1.0) {
    EXPECT_LE(gaspariCohn(d, 100.0), last);
    last = gaspariCohn(d, 100.0);
  }
  EXPECT_THROW(gaspariCohn(1.0, 0.0), std::invalid_argument);
}

struct Ensemble {
  Eigen::MatrixXd x;  // n x k
  Eigen::MatrixXd h;  // p x n
  Eigen::VectorXd y, r;
};

Ensemble randomEnsemble(int n, int k, int p, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Ensemble e;
  e.x.resize(n, k);
  e.h.resize(p, n);
  e.y.resize(p);
  e.r.resize(p);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) e.x(i, j) = (i + 1) * normal(rng) + 0.3 * i;
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j) e.h(i, j) = normal(rng);
  for (int i = 0; i < p; ++i) {
    e.y(i) = normal(rng) * 3.0;
    e.r(i) = 0.5 + 0.25 * i;  // variances
  }
  return e;
}

// The analysis ensemble of every state variable through the transform.
Eigen::MatrixXd analyse(const Ensemble& e, double inflation) {
  const Eigen::MatrixXd yb = e.h * e.x;
  const Eigen::VectorXd ybar = yb.rowwise().mean();
  const Eigen::MatrixXd y = yb.colwise() - ybar;
  const Eigen::MatrixXd t = letkfTransform(y, e.y - ybar, e.r.cwiseInverse(), inflation);
  Eigen::MatrixXd xa(e.x.rows(), e.x.cols());
  for (Eigen::Index i = 0; i < e.x.rows(); ++i) {
    xa.row(i) = applyTransform(e.x.row(i).transpose(), t).transpose();
  }
  return xa;
}

void expectKalman(const Ensemble& e, double inflation, const Eigen::MatrixXd& xa) {
  const double k = static_cast<double>(e.x.cols());
  const Eigen::VectorXd xbar = e.x.rowwise().mean();
  const Eigen::MatrixXd xp = e.x.colwise() - xbar;
  const Eigen::MatrixXd pf = inflation * xp * xp.transpose() / (k - 1.0);
  const Eigen::MatrixXd s = e.h * pf * e.h.transpose() + Eigen::MatrixXd(e.r.asDiagonal());
  const Eigen::MatrixXd gain = pf * e.h.transpose() * s.inverse();
  const Eigen::VectorXd mean = xbar + gain * (e.y - e.h * xbar);
  const Eigen::MatrixXd pa = (Eigen::MatrixXd::Identity(e.x.rows(), e.x.rows()) - gain * e.h) * pf;
  const Eigen::VectorXd xa_bar = xa.rowwise().mean();
  const Eigen::MatrixXd xap = xa.colwise() - xa_bar;
  const Eigen::MatrixXd pa_ensemble = xap * xap.transpose() / (k - 1.0);
  EXPECT_LT((xa_bar - mean).norm(), 1e-10 * (1.0 + mean.norm()));
  EXPECT_LT((pa_ensemble - pa).norm(), 1e-10 * (1.0 + pa.norm()));
}

TEST(Letkf, EqualsTheKalmanFilterWithTheEnsembleCovariance) {
  // More members than variables (the sample covariance has full rank) and fewer: the identity
  // holds in the ensemble's subspace either way.
  for (const auto& [n, k, p] : {std::tuple{4, 10, 3}, std::tuple{12, 6, 5}}) {
    const Ensemble e = randomEnsemble(n, k, p, 7u + static_cast<unsigned>(n));
    expectKalman(e, 1.0, analyse(e, 1.0));
  }
}

TEST(Letkf, InflationEqualsAKalmanFilterWithTheInflatedCovariance) {
  const Ensemble e = randomEnsemble(5, 12, 4, 11u);
  expectKalman(e, 1.7, analyse(e, 1.7));
}

// Multiple data assimilation (ensemble_analysis.h, "Iterations"): N_a analyses of the same
// observations with N_a R, each from the ensemble the previous one left (a linear model: the
// next Y is H of the updated members), give the one analysis with R: the same mean and covariance
// to 1e-10, for N_a = 2 and 3, more and fewer members than variables.
TEST(Letkf, MultipleDataAssimilationEqualsOneAnalysisForALinearModel) {
  for (const auto& [n, k, p] : {std::tuple{4, 10, 3}, std::tuple{12, 6, 5}}) {
    for (const int steps : {2, 3}) {
      Ensemble e = randomEnsemble(n, k, p, 19u + static_cast<unsigned>(n));
      const Ensemble original = e;
      e.r *= static_cast<double>(steps);
      for (int step = 0; step < steps; ++step) e.x = analyse(e, 1.0);
      expectKalman(original, 1.0, e.x);
    }
  }
}

TEST(Letkf, WithoutObservationsTheForecastIsKeptAndInflated) {
  const Ensemble e = randomEnsemble(3, 8, 2, 3u);
  const Eigen::MatrixXd y = (e.h * e.x).colwise() - (e.h * e.x).rowwise().mean();
  const Eigen::MatrixXd none =
      letkfTransform(y, Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2), 1.44);
  EXPECT_LT((none - 1.2 * Eigen::MatrixXd::Identity(8, 8)).norm(), 1e-12);
  const Eigen::MatrixXd empty =
      letkfTransform(Eigen::MatrixXd(0, 8), Eigen::VectorXd(0), Eigen::VectorXd(0), 1.0);
  EXPECT_LT((empty - Eigen::MatrixXd::Identity(8, 8)).norm(), 1e-12);
  EXPECT_THROW(letkfTransform(y, Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2), 1.0),
               std::invalid_argument);
  EXPECT_THROW(letkfTransform(y, Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(2), 0.9),
               std::invalid_argument);
}

TEST(Letkf, RelaxationToPriorSpread) {
  Eigen::VectorXd f(5), a(5);
  f << 1.0, 2.0, 3.0, 4.0, 5.0;  // sd sqrt(2.5)
  a << 2.9, 3.0, 3.1, 3.2, 3.3;  // sd sqrt(0.025)
  const auto sd = [](const Eigen::VectorXd& v) {
    return std::sqrt((v.array() - v.mean()).square().sum() / (v.size() - 1.0));
  };
  for (const double alpha : {0.0, 0.5, 1.0}) {
    const Eigen::VectorXd r = relaxToPriorSpread(f, a, alpha);
    EXPECT_NEAR(r.mean(), a.mean(), 1e-14);
    EXPECT_NEAR(sd(r), (1.0 - alpha) * sd(a) + alpha * sd(f), 1e-13) << alpha;
  }
  const Eigen::VectorXd flat = Eigen::VectorXd::Constant(5, 2.0);
  EXPECT_EQ(relaxToPriorSpread(f, flat, 0.5), flat);
}

// Miyoshi (2011)'s Gaussian update by hand: carried 1.5 (variance 0.01), d^T d = 300, T = 100,
// tr R = 100, p = 200: lambda^o = 1.5 (300 - 100) / 100 = 3, v^o = (2 / 200) (1.5 * 200 / 100)^2
// = 0.09, lambda^a = (0.09 * 1.5 + 0.01 * 3) / 0.1 = 1.65; clipped by the bounds; kept without
// observations.
TEST(AdaptiveInflation, GaussianUpdateByHand) {
  InflationUpdate u = updateInflation(1.5, 0.01, 300.0, 100.0, 100.0, 200, 1.0, 5.0);
  EXPECT_NEAR(u.observed, 3.0, 1e-14);
  EXPECT_NEAR(u.observed_variance, 0.09, 1e-14);
  EXPECT_NEAR(u.updated, 1.65, 1e-14);
  EXPECT_DOUBLE_EQ(updateInflation(1.5, 0.01, 300.0, 100.0, 100.0, 200, 1.0, 1.6).updated, 1.6);
  EXPECT_DOUBLE_EQ(updateInflation(1.5, 0.01, 50.0, 100.0, 100.0, 200, 1.0, 5.0).updated,
                   std::max(1.0, (0.09 * 1.5 + 0.01 * 1.5 * (50.0 - 100.0) / 100.0) / 0.1));
  u = updateInflation(1.5, 0.01, 300.0, 100.0, 100.0, 0, 1.0, 5.0);
  EXPECT_DOUBLE_EQ(u.updated, 1.5);
  EXPECT_TRUE(std::isnan(u.observed));
  EXPECT_THROW(updateInflation(0.5, 0.01, 1.0, 1.0, 1.0, 1, 1.0, 5.0), std::invalid_argument);
  EXPECT_THROW(updateInflation(1.5, 0.0, 1.0, 1.0, 1.0, 1, 1.0, 5.0), std::invalid_argument);
}

// Cycled on a linear ensemble whose uninflated forecast variance is 1 per observation while the
// innovations have variance lambda_true + sigma_o^2 (100 Gaussian innovations per cycle), the
// update finds lambda_true: the mean of cycles 200-699 within 3% of it (its sampling sd there is
// about 0.5%). An over-dispersed ensemble (lambda_true 0.5) stays at the lower bound 1.
TEST(AdaptiveInflation, FindsTheInflationOfALinearEnsemble) {
  const long p = 100;
  const double observation_variance = 0.5;  // per observation
  for (const double truth : {2.5, 1.3, 0.5}) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0.0, 1.0);
    double lambda = 1.0, sum = 0.0;
    int n = 0;
    for (int cycle = 0; cycle < 700; ++cycle) {
      double energy = 0.0;
      for (long i = 0; i < p; ++i) {
        energy += std::pow(std::sqrt(truth + observation_variance) * normal(rng), 2);
      }
      lambda = updateInflation(lambda, 0.05 * 0.05, energy, lambda * p, observation_variance * p, p,
                               1.0, 10.0)
                   .updated;
      if (cycle >= 200) {
        sum += lambda;
        ++n;
      }
    }
    std::printf("truth %g mean %.4f\n", truth, sum / n);
    EXPECT_NEAR(sum / n, std::max(1.0, truth), 0.03 * std::max(1.0, truth)) << truth;
    if (truth < 1.0) {
      EXPECT_LT(sum / n, 1.01);
    }
  }
}

}  // namespace
}  // namespace seaice
