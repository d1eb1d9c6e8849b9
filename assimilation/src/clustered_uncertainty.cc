// The cluster-robust covariance and the one-step cluster bootstrap (clustered_uncertainty.h).
#include "seaice/assimilation/clustered_uncertainty.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

namespace seaice {

namespace {

// A symmetric positive definite matrix's inverse, or nothing when its condition number is beyond
// what a double resolves (a combination of controls no resampled cluster constrains).
bool invertSymmetric(const Eigen::MatrixXd& a, Eigen::MatrixXd& inverse) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(a);
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd values = eigen.eigenvalues();  // ascending
  const double largest = values[values.size() - 1];
  if (!(largest > 0.0) || !(values[0] > 1e-12 * largest)) return false;
  inverse =
      eigen.eigenvectors() * values.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  return true;
}

struct RngDeleter {
  void operator()(gsl_rng* r) const { gsl_rng_free(r); }
};

}  // namespace

ClusteredUncertainty clusteredUncertainty(const ClusteredProblem& problem, int replicates,
                                          std::uint64_t seed) {
  const Eigen::Index m = problem.jacobian.rows();
  const Eigen::Index n = problem.jacobian.cols();
  if (problem.residuals.size() != m || static_cast<Eigen::Index>(problem.cluster.size()) != m) {
    throw std::invalid_argument("clustered uncertainty: " + std::to_string(m) + " Jacobian rows, " +
                                std::to_string(problem.residuals.size()) + " residuals and " +
                                std::to_string(problem.cluster.size()) +
                                " cluster indices must agree");
  }
  const bool prior = problem.prior_hessian.size() > 0;
  if (prior && (problem.prior_hessian.rows() != n || problem.prior_hessian.cols() != n ||
                problem.prior_gradient.size() != n)) {
    throw std::invalid_argument("clustered uncertainty: the prior's Hessian must be " +
                                std::to_string(n) + " x " + std::to_string(n) +
                                " and its gradient of length " + std::to_string(n));
  }
  if (replicates < 0) {
    throw std::invalid_argument("clustered uncertainty: replicates must be >= 0");
  }
  int clusters = 0;
  for (const int g : problem.cluster) {
    if (g < 0) throw std::invalid_argument("clustered uncertainty: negative cluster index");
    clusters = std::max(clusters, g + 1);
  }
  const Eigen::MatrixXd prior_hessian = prior ? problem.prior_hessian : Eigen::MatrixXd::Zero(n, n);
  const Eigen::VectorXd prior_gradient = prior ? problem.prior_gradient : Eigen::VectorXd::Zero(n);

  // Each cluster's Hessian J_g^T J_g and score J_g^T r_g (clusters need not be contiguous).
  std::vector<Eigen::MatrixXd> hessians(clusters, Eigen::MatrixXd::Zero(n, n));
  std::vector<Eigen::VectorXd> scores(clusters, Eigen::VectorXd::Zero(n));
  for (Eigen::Index i = 0; i < m; ++i) {
    const int g = problem.cluster[i];
    const Eigen::VectorXd row = problem.jacobian.row(i).transpose();
    hessians[g].noalias() += row * row.transpose();
    scores[g].noalias() += row * problem.residuals[i];
  }

  ClusteredUncertainty result;
  result.clusters = clusters;
  Eigen::MatrixXd hessian = prior_hessian;
  Eigen::VectorXd mean_score = Eigen::VectorXd::Zero(n);
  for (int g = 0; g < clusters; ++g) {
    hessian += hessians[g];
    mean_score += scores[g];
  }
  if (clusters < 2 || !invertSymmetric(hessian, result.formal_covariance)) return result;
  mean_score /= static_cast<double>(clusters);
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(n, n);
  for (int g = 0; g < clusters; ++g) {
    const Eigen::VectorXd d = scores[g] - mean_score;
    meat.noalias() += d * d.transpose();
  }
  meat *= static_cast<double>(clusters) / static_cast<double>(clusters - 1);
  result.covariance = result.formal_covariance * (meat + prior_hessian) * result.formal_covariance;
  result.valid = true;

  const std::unique_ptr<gsl_rng, RngDeleter> rng(gsl_rng_alloc(gsl_rng_mt19937));
  // gsl_rng_set takes an unsigned long; the seed's low 32 bits are what mt19937 uses.
  gsl_rng_set(rng.get(), static_cast<unsigned long>(seed));
  const std::vector<double> equal(clusters, 1.0);
  std::vector<unsigned int> counts(clusters);
  for (int b = 0; b < replicates; ++b) {
    gsl_ran_multinomial(rng.get(), static_cast<std::size_t>(clusters),
                        static_cast<unsigned int>(clusters), equal.data(), counts.data());
    Eigen::MatrixXd h = prior_hessian;
    Eigen::VectorXd gradient = prior_gradient;
    for (int g = 0; g < clusters; ++g) {
      if (counts[g] == 0) continue;
      h += static_cast<double>(counts[g]) * hessians[g];
      gradient += static_cast<double>(counts[g]) * scores[g];
    }
    Eigen::MatrixXd inverse;
    if (!invertSymmetric(h, inverse)) {
      ++result.failed_replicates;
      continue;
    }
    result.steps.push_back(-inverse * gradient);
  }
  return result;
}

}  // namespace seaice
