#pragma once
// Standard errors of a least-squares estimate that do not assume independent residuals: the
// cluster-robust (sandwich) covariance and a one-step bootstrap over clusters (docs/estimation.md,
// "Error bars that say when they cannot be trusted").
//
// Why. The estimation's formal covariance (J^T J + H_p)^-1 holds when the whitened residuals are
// independent with unit variance. With real buoys they are not: a wind or current error the model
// does not have moves every fix of one buoy the same way for days, so the residuals of one
// trajectory are correlated and its information is counted many times over. The twin ensemble
// showed formal errors 2.3x too small for the turning angle and P* even on synthetic data
// (docs/estimation.md). Treating each trajectory as one independent cluster g of residuals, with
// score s_g = J_g^T r_g and the prior's Hessian H_p and gradient g_p (zero without a prior):
//
//   H = sum_g J_g^T J_g + H_p
//   M = G / (G - 1) sum_g (s_g - s_mean)(s_g - s_mean)^T      (CR1; s_mean = (1/G) sum_g s_g)
//   V = H^-1 (M + H_p) H^-1                                   (clustered covariance)
//
// (Liang and Zeger 1986; Cameron and Miller 2015 with their G/(G-1) factor.) Centring the
// scores makes V the variance of the estimate's linearised response to resampling the clusters,
// so it also holds when the prior keeps sum_g s_g away from zero. With independent unit-variance
// residuals E[M] = J^T J and V is the formal (J^T J + H_p)^-1 up to sampling; their ratio is the
// check.
//
// The one-step bootstrap draws G clusters with replacement (multinomial counts w_g, GSL's
// gsl_ran_multinomial on gsl_rng_mt19937 from `seed`, so replicates are the same on every
// machine) and takes one Gauss-Newton step from the estimate on the reweighted problem:
//
//   delta_b = -(sum_g w_g J_g^T J_g + H_p)^-1 (sum_g w_g s_g + g_p)
//
// (the linearised, "one-step" bootstrap of Davison and Hinkley 1997; exact for a
// linear model). It costs no model runs; it misses the cost's curvature beyond the Jacobian, which
// a full re-estimation per replicate would see. A replicate whose Hessian is numerically singular
// (a resample without the clusters that constrain some combination) is counted as failed.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace seaice {

struct ClusteredProblem {
  Eigen::MatrixXd jacobian;        // m x n: the whitened data Jacobian at the estimate
  Eigen::VectorXd residuals;       // m: the whitened data residuals there
  std::vector<int> cluster;        // m: the cluster (0..G-1) of each residual
  Eigen::MatrixXd prior_hessian;   // n x n: J_p^T J_p; empty (0 x 0) when there is no prior
  Eigen::VectorXd prior_gradient;  // n: J_p^T r_p; empty when there is no prior
};

struct ClusteredUncertainty {
  int clusters = 0;                    // G
  bool valid = false;                  // H was regular and G >= 2
  Eigen::MatrixXd covariance;          // n x n: V
  Eigen::MatrixXd formal_covariance;   // n x n: H^-1
  std::vector<Eigen::VectorXd> steps;  // the bootstrap replicates' delta_b (z_b = z + delta_b)
  int failed_replicates = 0;
};

// Throws std::invalid_argument when the sizes do not agree or a cluster index is negative.
ClusteredUncertainty clusteredUncertainty(const ClusteredProblem& problem, int replicates,
                                          std::uint64_t seed);

}  // namespace seaice
