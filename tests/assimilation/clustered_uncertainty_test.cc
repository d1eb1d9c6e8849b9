// The cluster-robust covariance and the one-step cluster bootstrap (clustered_uncertainty.h),
// against analytic variances of linear problems.
#include "seaice/assimilation/clustered_uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace seaice {
namespace {

// The mean model y_i = mu with whitened residuals r_i = mu_hat - y_i (J = 1): G clusters of k
// observations, each cluster sharing an offset of sd `shared` on top of unit independent noise.
// `estimate` receives mu_hat, the mean of y.
ClusteredProblem meanProblem(int clusters, int size, double shared, std::mt19937_64& generator,
                             double* estimate = nullptr) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const int m = clusters * size;
  Eigen::VectorXd y(m);
  ClusteredProblem p;
  for (int g = 0; g < clusters; ++g) {
    const double offset = shared * normal(generator);
    for (int i = 0; i < size; ++i) {
      y[g * size + i] = offset + normal(generator);
      p.cluster.push_back(g);
    }
  }
  p.jacobian = Eigen::MatrixXd::Ones(m, 1);
  p.residuals = Eigen::VectorXd::Constant(m, y.mean()) - y;
  if (estimate) *estimate = y.mean();
  return p;
}

// Independent unit-variance residuals: the clustered covariance is the formal one, up to the
// sampling of its meat (relative sd about sqrt(2 / G) = 7% at G = 400 for each variance).
TEST(ClusteredUncertainty, IndependentResidualsGiveTheFormalCovariance) {
  std::mt19937_64 generator(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int clusters = 400, size = 5, m = clusters * size;
  ClusteredProblem p;
  p.jacobian.resize(m, 2);
  Eigen::VectorXd y(m);
  for (int i = 0; i < m; ++i) {
    const double x = -1.0 + 2.0 * (i % 17) / 16.0;
    p.jacobian(i, 0) = 1.0;
    p.jacobian(i, 1) = x;
    y[i] = 0.3 + 0.7 * x + normal(generator);
    p.cluster.push_back(i / size);
  }
  // Least squares: J^T (J theta - y) = 0.
  const Eigen::VectorXd theta = p.jacobian.colPivHouseholderQr().solve(y);
  p.residuals = p.jacobian * theta - y;
  const ClusteredUncertainty u = clusteredUncertainty(p, 0, 1);
  ASSERT_TRUE(u.valid);
  EXPECT_EQ(u.clusters, clusters);
  const Eigen::MatrixXd formal = (p.jacobian.transpose() * p.jacobian).inverse();
  EXPECT_LT((u.formal_covariance - formal).norm(), 1e-12 * formal.norm());
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(u.covariance(j, j) / formal(j, j), 1.0, 0.25) << "variance " << j;
  }
  EXPECT_TRUE(u.steps.empty());
}

// Correlated residuals: with G equal clusters of k and a shared offset of sd s_c, the variance
// of the mean is (k s_c^2 + 1) / (G k), 11x the formal 1 / (G k) here; CR1 with centred scores
// is exactly unbiased for this model, so its average over 400 data sets must be within 5%
// (its own relative sd is about sqrt(2 / (G - 1)) / sqrt(400) = 1%). The spread of the estimates
// themselves agrees within 15% (7% sd of a 400-sample variance).
TEST(ClusteredUncertainty, CorrelatedResidualsGiveTheTrueVarianceOfTheMean) {
  std::mt19937_64 generator(11);
  const int clusters = 50, size = 10, sets = 400;
  const double shared = 1.0;
  const double truth = (size * shared * shared + 1.0) / (clusters * size);
  double mean_variance = 0.0, sum = 0.0, sum2 = 0.0;
  for (int s = 0; s < sets; ++s) {
    double mu_hat = 0.0;
    const ClusteredProblem p = meanProblem(clusters, size, shared, generator, &mu_hat);
    const ClusteredUncertainty u = clusteredUncertainty(p, 0, 1);
    ASSERT_TRUE(u.valid);
    EXPECT_NEAR(u.formal_covariance(0, 0), 1.0 / (clusters * size), 1e-15);
    mean_variance += u.covariance(0, 0) / sets;
    sum += mu_hat;  // the truth is 0
    sum2 += mu_hat * mu_hat;
  }
  EXPECT_NEAR(mean_variance / truth, 1.0, 0.05);
  const double spread = sum2 / sets - (sum / sets) * (sum / sets);
  EXPECT_NEAR(spread / truth, 1.0, 0.15);
}

// The one-step bootstrap of a linear model is the bootstrap itself. For the mean with equal
// clusters the replicate is the count-weighted mean of the cluster means, whose variance over
// the multinomial is (G - 1) / G times CR1's; 20 000 replicates resolve a variance to 1%.
TEST(ClusteredUncertainty, BootstrapOfTheMeanHasTheClusteredVariance) {
  std::mt19937_64 generator(17);
  const int clusters = 40, size = 6, replicates = 20000;
  const ClusteredProblem p = meanProblem(clusters, size, 0.8, generator);
  const ClusteredUncertainty u = clusteredUncertainty(p, replicates, 20240101);
  ASSERT_TRUE(u.valid);
  ASSERT_EQ(static_cast<int>(u.steps.size()), replicates);
  EXPECT_EQ(u.failed_replicates, 0);
  double sum = 0.0, sum2 = 0.0;
  for (const auto& step : u.steps) {
    sum += step[0];
    sum2 += step[0] * step[0];
  }
  const double mean = sum / replicates;
  const double variance = sum2 / replicates - mean * mean;
  const double expected = (clusters - 1.0) / clusters * u.covariance(0, 0);
  EXPECT_NEAR(variance / expected, 1.0, 0.04);
  EXPECT_LT(std::abs(mean), 4.0 * std::sqrt(expected / replicates));
  // Deterministic: the same seed gives the same replicates, another seed others.
  const ClusteredUncertainty same = clusteredUncertainty(p, 10, 20240101);
  const ClusteredUncertainty other = clusteredUncertainty(p, 10, 20240102);
  for (int b = 0; b < 10; ++b) EXPECT_EQ(same.steps[b][0], u.steps[b][0]);
  EXPECT_NE(other.steps[0][0], u.steps[0][0]);
}

// With a prior, a direction the data do not see keeps exactly the prior's variance: the data
// constrain only a + b, the prior is N(0, sd_p^2 I), so along (1, -1) / sqrt(2) the clustered
// covariance is H^-1 H_p H^-1 = sd_p^2.
TEST(ClusteredUncertainty, ADirectionTheDataDoNotSeeKeepsThePriorVariance) {
  std::mt19937_64 generator(19);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int m = 60;
  const double prior_sd = 0.5;
  ClusteredProblem p;
  p.jacobian.resize(m, 2);
  for (int i = 0; i < m; ++i) {
    p.jacobian(i, 0) = p.jacobian(i, 1) = 1.0 + 0.1 * (i % 3);
    p.cluster.push_back(i / 4);
  }
  p.residuals = Eigen::VectorXd(m);
  for (int i = 0; i < m; ++i) p.residuals[i] = 2.0 * normal(generator);
  p.prior_hessian = Eigen::MatrixXd::Identity(2, 2) / (prior_sd * prior_sd);
  p.prior_gradient = Eigen::VectorXd::Zero(2);
  const ClusteredUncertainty u = clusteredUncertainty(p, 100, 3);
  ASSERT_TRUE(u.valid);
  const Eigen::Vector2d unseen(1.0 / std::sqrt(2.0), -1.0 / std::sqrt(2.0));
  EXPECT_NEAR(unseen.dot(u.covariance * unseen), prior_sd * prior_sd, 1e-12);
  EXPECT_NEAR(unseen.dot(u.formal_covariance * unseen), prior_sd * prior_sd, 1e-12);
  // The bootstrap never moves along it (the resampled scores are all along (1, 1)).
  for (const auto& step : u.steps) EXPECT_NEAR(unseen.dot(step), 0.0, 1e-12);
}

// A resample that leaves out every cluster constraining one control is singular and counted as
// failed: two clusters, each seeing one of two controls, miss one of them with probability 1/2.
TEST(ClusteredUncertainty, ResamplesThatLoseAControlAreCountedAsFailed) {
  ClusteredProblem p;
  p.jacobian = Eigen::MatrixXd::Zero(4, 2);
  p.jacobian(0, 0) = p.jacobian(1, 0) = 1.0;
  p.jacobian(2, 1) = p.jacobian(3, 1) = 1.0;
  p.residuals = Eigen::Vector4d(0.5, -0.5, 0.25, -0.25);
  p.cluster = {0, 0, 1, 1};
  const int replicates = 1000;
  const ClusteredUncertainty u = clusteredUncertainty(p, replicates, 5);
  ASSERT_TRUE(u.valid);
  EXPECT_EQ(static_cast<int>(u.steps.size()) + u.failed_replicates, replicates);
  // Binomial(1000, 1/2): sd 16.
  EXPECT_GT(u.failed_replicates, 420);
  EXPECT_LT(u.failed_replicates, 580);
}

TEST(ClusteredUncertainty, BadSizesAreRefusedAndOneClusterIsNotValid) {
  ClusteredProblem p;
  p.jacobian = Eigen::MatrixXd::Ones(3, 1);
  p.residuals = Eigen::VectorXd::Zero(2);
  p.cluster = {0, 0, 0};
  EXPECT_THROW(clusteredUncertainty(p, 0, 1), std::invalid_argument);
  p.residuals = Eigen::VectorXd::Zero(3);
  p.prior_hessian = Eigen::MatrixXd::Identity(2, 2);
  p.prior_gradient = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(clusteredUncertainty(p, 0, 1), std::invalid_argument);
  p.prior_hessian.resize(0, 0);
  p.prior_gradient.resize(0);
  p.cluster = {0, -1, 0};
  EXPECT_THROW(clusteredUncertainty(p, 0, 1), std::invalid_argument);
  p.cluster = {0, 0, 0};
  EXPECT_FALSE(clusteredUncertainty(p, 10, 1).valid);  // one cluster: no spread to measure
}

}  // namespace
}  // namespace seaice
